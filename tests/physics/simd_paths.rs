//! Every instruction-set path of the hot loops gives the same bits (issue 17, item 1): a drop
//! window on a small bed with each path this CPU supports pinned, compared bit for bit on the
//! whole record and the final state of every particle.

use dem_core::prelude::*;
use dem_core::simd::{self, SimdPath};
use dem_scenarios::bed::BedConfig;
use dem_scenarios::drop::{DropConfig, DropRun};
use dem_scenarios::progress::Silent;

/// (time series, final positions and velocities of every body) of a 0.02 s drop at 16 µs
/// with predicted velocities (the fast preset's scheme) and one at 1 µs half-step.
fn drop_bits(bed: &World<Pc04Law>) -> Vec<u64> {
    let mut bits = Vec::new();
    for (dt, integrator) in [
        (16e-6, Integrator::PredictedVelocity),
        (1e-6, Integrator::HalfStepVelocity),
    ] {
        let cfg = DropConfig {
            duration_s: 0.02,
            dt_s: dt,
            integrator,
            pdf_times_s: vec![0.01],
            picture_times_s: vec![],
            ..DropConfig::default()
        };
        let copy = World::from_snapshot(bed.snapshot(), CellList::new()).unwrap();
        let mut run = DropRun::new(copy, cfg).unwrap();
        run.run(&mut Silent).unwrap();
        for s in &run.record().samples {
            bits.extend([s.t_s, s.depth_m, s.velocity_m_per_s, s.force_y_n].map(f64::to_bits));
        }
        let p = run.world().particles();
        for v in [&p.x, &p.y, &p.vx, &p.vy, &p.omega] {
            bits.extend(v.iter().map(|x| x.to_bits()));
        }
    }
    bits
}

#[test]
fn every_simd_path_gives_the_same_bits() {
    let bed = BedConfig::scaled(5, 30.0, 24.0)
        .prepare(&mut Silent)
        .expect("bed prepares");
    simd::force(Some(SimdPath::Generic)).unwrap();
    let generic = drop_bits(&bed);
    let mut compared = Vec::new();
    for path in SimdPath::ALL.into_iter().filter(|p| p.supported()) {
        simd::force(Some(path)).unwrap();
        assert_eq!(simd::active(), path);
        let bits = drop_bits(&bed);
        assert_eq!(bits.len(), generic.len());
        let first = bits.iter().zip(&generic).position(|(a, b)| a != b);
        assert!(
            first.is_none(),
            "{path:?} differs from generic at word {first:?}"
        );
        compared.push(path);
    }
    simd::force(None).unwrap();
    assert_eq!(simd::active(), SimdPath::detected());
    eprintln!("bit-identical paths on this CPU: {compared:?}");
    // the claim needs two paths compared: on an x86-64 CPU with AVX2 (every CI machine of
    // this project) the AVX2 path, and AVX-512 where the CPU has it, must have been among
    // them, read from the CPU here and not from `supported()`; elsewhere only the generic
    // path exists and the test says so
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            assert!(compared.contains(&SimdPath::Avx2), "{compared:?}");
            assert!(compared.len() >= 2, "{compared:?}");
        }
        if std::arch::is_x86_feature_detected!("avx512f") {
            assert!(compared.contains(&SimdPath::Avx512), "{compared:?}");
        }
    }
    if compared.len() < 2 {
        eprintln!("only the generic path exists on this CPU: nothing else to compare");
    }
    // a path the CPU lacks is refused, not run
    for path in SimdPath::ALL.into_iter().filter(|p| !p.supported()) {
        assert!(simd::force(Some(path)).is_err());
    }
}

//! I1 (bed preparation), I2 (null run), I3 (launch check) of physics §6 on a small bed
//! (30 d₁ × 24 d₁, ~560 grains, PC04 grains and law) so that CI stays fast; the full
//! 15 000-grain bed is a documented CLI run (docs/results/pc04_full).

use std::sync::OnceLock;

use dem_core::prelude::*;
use dem_scenarios::bed::{run_for, BedConfig};
use dem_scenarios::bed_metrics::{bed_metrics, surface_heights};
use dem_scenarios::drop::{DropConfig, DropRun};
use dem_scenarios::grains::M1_G_D1;
use dem_scenarios::progress::Silent;

const D1: f64 = 4.56e-3;

fn config() -> BedConfig {
    BedConfig::scaled(3, 30.0, 24.0)
}

fn bed() -> &'static World<Pc04Law> {
    static BED: OnceLock<World<Pc04Law>> = OnceLock::new();
    BED.get_or_init(|| config().prepare(&mut Silent).expect("bed prepares"))
}

fn copy(w: &World<Pc04Law>) -> World<Pc04Law> {
    World::from_snapshot(w.snapshot(), CellList::new()).unwrap()
}

#[test]
fn i1_bed_preparation_reaches_rest() {
    let mut w = copy(bed());
    let stats = w.observe_contacts(&mut NoObserver);
    let m = bed_metrics(
        w.particles(),
        config().width_m,
        stats.kernel.max_overlap.ratio,
    );
    assert_eq!(m.n_small + m.n_large, config().n_small + config().n_large);
    assert!(
        m.kinetic_energy_per_grain_over_m1gd1 < 1e-4,
        "KE/N = {:e} m1gd1",
        m.kinetic_energy_per_grain_over_m1gd1
    );
    assert!(
        m.max_overlap_ratio < 0.03,
        "max δ/R = {}",
        m.max_overlap_ratio
    );
    assert!(
        (0.80..0.87).contains(&m.area_fraction_bulk),
        "φ_bulk = {}",
        m.area_fraction_bulk
    );
    let h = m.height_over_d1_half_bulk;
    assert!((20.0..27.0).contains(&h), "H = {h} d1");
    assert!(
        (m.surface.half_bulk_m - m.surface.column_top_m).abs() < 1.0 * D1,
        "two surface definitions agree within d1: {:?}",
        m.surface
    );
    // segregation: the large-grain fraction in thin layers (4 d1 ≈ 1.8 cm, 5 or more of them
    // on this 24 d1 bed) within 3 binomial standard deviations of the overall fraction
    // (the spec's ±0.03 needs the full bed's ≈ 2 000 grains per 10 cm layer)
    let large = config().n_large as f64 / (config().n_small + config().n_large) as f64;
    let p = w.particles();
    let layer = 4.0 * D1;
    let top = m.surface.half_bulk_m;
    let layers = (top / layer).floor() as usize;
    assert!(layers >= 5, "{layers} layers below the surface");
    // per layer (grains, large grains), for the joint checks after the loop
    let mut counts: Vec<(f64, f64)> = Vec::new();
    for k in 0..layers {
        let (lo, hi) = (k as f64 * layer, (k + 1) as f64 * layer);
        let in_layer: Vec<usize> = (0..p.len())
            .filter(|&i| p.y[i] >= lo && p.y[i] < hi)
            .collect();
        let n = in_layer.len() as f64;
        let n_large = in_layer
            .iter()
            .filter(|&&i| p.species[i] == dem_scenarios::grains::SPECIES_LARGE)
            .count() as f64;
        let sigma = (large * (1.0 - large) / n).sqrt();
        let f = n_large / n;
        assert!(
            (f - large).abs() < 3.0 * sigma,
            "large fraction {f:.3} in layer {lo:.3}-{hi:.3} m ({n} grains), overall {large:.3} ± {sigma:.3}"
        );
        counts.push((n, n_large));
    }
    // 3σ per layer alone lets a steady trend through (each layer 2σ off, the top rich and
    // the bottom poor). Segregation is such a trend, so two joint checks that an unsegregated
    // (binomial) bed passes: the layers' z² sum within the χ² law's mean + 3 SD (L + 3√(2L),
    // about its 99 % point for 5–7 layers), and the upper half of the layers against the
    // lower half within 2.5 σ of their difference (two-sided 1.2 %), which sees a trend
    // of about 1σ per layer
    let z2: f64 = counts
        .iter()
        .map(|&(n, nl)| (nl / n - large).powi(2) / (large * (1.0 - large) / n))
        .sum();
    let l = layers as f64;
    assert!(
        z2 < l + 3.0 * (2.0 * l).sqrt(),
        "Σz² = {z2:.2} over {layers} layers"
    );
    let half = |part: &[(f64, f64)]| {
        let (n, nl) = part
            .iter()
            .fold((0.0, 0.0), |(a, b), &(n, nl)| (a + n, b + nl));
        (n, nl / n)
    };
    let ((n_lo, f_lo), (n_hi, f_hi)) = (half(&counts[..layers / 2]), half(&counts[layers / 2..]));
    let sigma_diff = (large * (1.0 - large) * (1.0 / n_lo + 1.0 / n_hi)).sqrt();
    assert!(
        (f_hi - f_lo).abs() < 2.5 * sigma_diff,
        "large fraction {f_hi:.3} above, {f_lo:.3} below (± {sigma_diff:.3})"
    );
    eprintln!("segregation: Σz² = {z2:.2} over {layers} layers, halves {f_lo:.3} / {f_hi:.3} ± {sigma_diff:.3}");
}

#[test]
fn i1_same_seed_same_bed_other_seed_other_bed() {
    let again = config().prepare(&mut Silent).unwrap();
    assert_eq!(
        again.particles(),
        bed().particles(),
        "seeded preparation is deterministic"
    );
    let other = BedConfig {
        seed: 4,
        ..config()
    }
    .fill()
    .unwrap();
    assert_ne!(other.x, config().fill().unwrap().x);
}

#[test]
fn i2_null_run_surface_holds() {
    let mut w = copy(bed());
    let width = config().width_m;
    let before = surface_heights(w.particles(), 0.0, width, D1);
    run_for(&mut w, 0.3).unwrap();
    let after = surface_heights(w.particles(), 0.0, width, D1);
    let sink = before.half_bulk_m - after.half_bulk_m;
    // neither sinks nor rises by a tenth of a grain (a rising surface is as wrong)
    assert!(
        sink.abs() < 0.1 * D1,
        "surface moved down by {:.3} d1",
        sink / D1
    );
    let ke = w.particles().kinetic_energy() / w.particles().len() as f64;
    assert!(ke < 1e-4 * M1_G_D1, "KE/N = {:e} m1gd1", ke / M1_G_D1);
}

#[test]
fn i3_launch_speed_at_first_contact() {
    for v0 in [1.12, 2.38, 4.0] {
        let cfg = DropConfig {
            v0_m_per_s: v0,
            duration_s: 2e-3,
            pdf_times_s: vec![],
            picture_times_s: vec![],
            ..DropConfig::default()
        };
        let mut run = DropRun::new(copy(bed()), cfg).unwrap();
        run.run(&mut Silent).unwrap();
        let v = run.record().impact_speed_m_per_s.unwrap();
        assert!((v / v0 - 1.0).abs() < 1e-3, "impact speed {v} for v0 {v0}");
        let first = run.record().samples[0];
        assert_eq!(first.t_s, 0.0);
        assert!(
            first.force_y_n > 0.0,
            "t = 0 is the first step with contact"
        );
        assert!(first.depth_m.abs() < 0.5 * D1, "z(0) = {} m", first.depth_m);
    }
}

#[test]
fn drop_records_and_reports_bad_input() {
    let bad = DropConfig {
        v0_m_per_s: -1.0,
        ..DropConfig::default()
    };
    let e = DropRun::new(copy(bed()), bad).err().unwrap().to_string();
    assert!(e.contains("v0_m_per_s") && e.contains("> 0"), "{e}");
    let off = DropConfig {
        impact_x_m: Some(0.001),
        ..DropConfig::default()
    };
    assert!(DropRun::new(copy(bed()), off)
        .err()
        .unwrap()
        .to_string()
        .contains("impact_x_m"));
    // a short drop records at the 10 µs cadence and sees the projectile decelerate
    let cfg = DropConfig {
        duration_s: 0.03,
        contact_window_s: [0.01, 0.012],
        ..DropConfig::default()
    };
    let mut run = DropRun::new(copy(bed()), cfg).unwrap();
    run.run(&mut Silent).unwrap();
    let r = run.record();
    assert_eq!(r.samples.len(), 3001);
    assert!((r.samples[1].t_s - 1e-5).abs() < 1e-12);
    assert!(r.samples.last().unwrap().velocity_m_per_s < 2.38);
    assert!(!r.projectile_contacts.is_empty());
    assert!(r
        .force_samples
        .iter()
        .any(|f| f.target_time_s == 0.02 && !f.normal_n.is_empty()));
    assert_eq!(
        r.pictures.len(),
        1,
        "one picture time (0.01 s) within 0.03 s"
    );
}

/// The drop is generic over the contact law and runs under the law it is given: `with_law`
/// under the bed's own law is `new`, bit for bit; under another PC04 law (two-sided damping)
/// it is `new` with that damping asked for, bit for bit, and not the bed's-law run (so the
/// law argument is what runs, not the bed's); under PC04's law plus a Cundall–Strack spring
/// it launches the same way (the impact speed is set before any contact, bit for bit) and
/// then follows another trajectory.
#[test]
fn a_drop_runs_under_any_law() {
    let cfg = DropConfig {
        duration_s: 0.02,
        pdf_times_s: vec![],
        picture_times_s: vec![],
        ..DropConfig::default()
    };
    let run = |mut d: DropRun<_>| {
        d.run(&mut Silent).unwrap();
        d
    };
    let plain = run(DropRun::new(copy(bed()), cfg.clone()).unwrap());
    let same = run(DropRun::with_law(copy(bed()), Pc04Law::paper(), cfg.clone()).unwrap());
    assert_eq!(plain.record().samples, same.record().samples);
    assert_eq!(*same.world().law(), Pc04Law::paper());
    // another law through with_law is what `new` runs when that law's damping is asked for
    let two_sided = Pc04Law {
        normal_damping: NormalDamping::TwoSided,
        ..Pc04Law::paper()
    };
    let other = run(DropRun::with_law(copy(bed()), two_sided, cfg.clone()).unwrap());
    let asked = DropConfig {
        normal_damping: Some(NormalDamping::TwoSided),
        ..cfg.clone()
    };
    let asked = run(DropRun::new(copy(bed()), asked).unwrap());
    assert_eq!(*other.world().law(), two_sided);
    assert_eq!(other.record().samples, asked.record().samples);
    assert_ne!(other.record().samples, plain.record().samples);
    let mut cs =
        DropRun::with_law(copy(bed()), CundallStrackLaw::paper_with_spring(), cfg).unwrap();
    cs.run(&mut Silent).unwrap();
    let v = cs.record().impact_speed_m_per_s.unwrap();
    assert!((v / 2.38 - 1.0).abs() < 1e-3, "impact speed {v}");
    assert_eq!(
        v.to_bits(),
        plain.record().impact_speed_m_per_s.unwrap().to_bits(),
        "the launch does not depend on the law"
    );
    let (a, b) = (plain.record(), cs.record());
    assert_eq!(a.samples.len(), b.samples.len());
    assert!(
        a.samples.last().unwrap().depth_m != b.samples.last().unwrap().depth_m,
        "the spring's static friction changes the penetration"
    );
    assert!(cs.world().law().tangential_stiffness() > 0.0);
}

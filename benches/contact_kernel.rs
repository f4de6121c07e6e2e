//! Contact kernel: ns per candidate pair on the settled bed, for both normal-damping variants,
//! pair by pair (`pair_forces`, the observed path) and blocked (`pair_forces_blocked`, the
//! hot path). Both give the same bits; the bench measures what the blocking buys.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use dem_core::contact_kernel::{
    pair_forces, pair_forces_blocked, KernelInput, KernelOutput, KernelStats,
};
use dem_core::prelude::*;

mod common;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("contact_kernel");
    for (name, damping) in [
        ("loading", NormalDamping::Loading),
        ("two_sided", NormalDamping::TwoSided),
    ] {
        let law = Pc04Law::paper().with_normal_damping(damping);
        let world = common::bed_world(law);
        let p = world.particles().clone();
        let pairs = world.neighbors().pair_input();
        let n = p.len();
        let (mut fx, mut fy, mut tq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let input = KernelInput {
            offset: 0,
            x: &p.x,
            y: &p.y,
            vx: &p.vx,
            vy: &p.vy,
            omega: &p.omega,
            radius: &p.radius,
            inv_mass: &p.inv_mass,
            species: &p.species,
        };
        let mut stats = KernelStats::default();
        let mut out = KernelOutput {
            fx: &mut fx,
            fy: &mut fy,
            torque: &mut tq,
        };
        pair_forces(&law, &input, &mut out, &pairs, &mut NoObserver, &mut stats);
        eprintln!(
            "{name}: {} candidate pairs, {} touching",
            pairs.pairs.len(),
            stats.pair_contacts
        );
        group.throughput(Throughput::Elements(pairs.pairs.len() as u64));
        group.bench_function(format!("{name}/pair_by_pair"), |b| {
            b.iter(|| {
                let mut s = KernelStats::default();
                pair_forces(&law, &input, &mut out, &pairs, &mut NoObserver, &mut s);
                s.pair_contacts
            })
        });
        group.bench_function(format!("{name}/blocked"), |b| {
            b.iter(|| {
                let mut s = KernelStats::default();
                pair_forces_blocked(&law, &input, &mut out, &pairs, &mut &[][..], &mut s);
                s.pair_contacts
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

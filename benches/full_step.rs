//! One full step on the settled 15 000-disk bed at dt = 1 µs (throughput in particle-steps).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use dem_core::prelude::*;

mod common;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("full_step");
    group.sample_size(30);
    for (name, damping) in [
        ("loading", NormalDamping::Loading),
        ("two_sided", NormalDamping::TwoSided),
    ] {
        let mut world = common::bed_world(Pc04Law::paper().with_normal_damping(damping));
        group.throughput(Throughput::Elements(world.particles().len() as u64));
        group.bench_function(name, |b| b.iter(|| world.step().unwrap()));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

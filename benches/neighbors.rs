//! Neighbour-list build on the settled bed: cell list vs parry2d BVH (skin 0.5 mm), plus the
//! full Verlet rebuild (broad phase + canonical sort + wall candidates).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use dem_core::prelude::*;

mod common;

fn bench(c: &mut Criterion) {
    let p = common::settled_bed();
    let skin = 5e-4;
    let mut group = c.benchmark_group("neighbor_build");
    group.throughput(Throughput::Elements(p.len() as u64));
    let mut out = Vec::new();
    let mut cells = CellList::new();
    group.bench_function("cell_list", |b| {
        b.iter(|| {
            out.clear();
            cells.candidate_pairs(&p, skin, &mut out);
            out.len()
        })
    });
    let mut bvh = ParryBvh::new();
    group.bench_function("parry_bvh", |b| {
        b.iter(|| {
            out.clear();
            bvh.candidate_pairs(&p, skin, &mut out);
            out.len()
        })
    });
    let walls = open_box(common::WIDTH);
    let mut verlet = VerletList::new(CellList::new(), skin);
    group.bench_function("verlet_rebuild_cell_list", |b| {
        b.iter(|| verlet.rebuild(&p, &walls))
    });
    let mut verlet = VerletList::new(ParryBvh::new(), skin);
    group.bench_function("verlet_rebuild_parry_bvh", |b| {
        b.iter(|| verlet.rebuild(&p, &walls))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

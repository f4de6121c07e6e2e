//! Invariants of the engine that used to hold only by luck (issue 18, class 10), each made a
//! checked error or impossible by construction.

use dem_core::contact_kernel::{
    pair_forces_blocked, KernelInput, KernelOutput, KernelStats, PairForce, PairInput,
};
use dem_core::prelude::*;

/// A cross pair (its j beyond the kernel's range) with no precomputed force left is counted,
/// not dropped silently; a step turns the count into an internal error.
#[test]
fn a_short_cross_pair_buffer_is_counted() {
    // particle 0 in the range, particle 1 (touching it) beyond: pair [0, 1] is a cross pair
    let x = [0.0];
    let zero = [0.0];
    let radius = [1e-3];
    let inv_mass = [1.0];
    let species = [0u16];
    let inp = KernelInput {
        offset: 0,
        x: &x,
        y: &zero,
        vx: &zero,
        vy: &zero,
        omega: &zero,
        radius: &radius,
        inv_mass: &inv_mass,
        species: &species,
    };
    let (mut fx, mut fy, mut tq) = ([0.0], [0.0], [0.0]);
    let mut out = KernelOutput {
        fx: &mut fx,
        fy: &mut fy,
        torque: &mut tq,
    };
    let pairs = PairInput {
        pairs: &[[0, 1]],
        reduced_mass: &[0.5],
        inv_min_radius: &[1e3],
    };
    let law = Pc04Law::paper();
    let mut stats = KernelStats::default();
    let mut cross: &[PairForce] = &[];
    pair_forces_blocked(&law, &inp, &mut out, &pairs, &mut cross, &mut stats);
    assert_eq!(stats.unmatched_cross_pairs, 1);
    // with its force supplied, the i side is added and nothing is unmatched
    let supplied = [PairForce {
        fx: 0.25,
        fy: 0.0,
        ti: 0.0,
        tj: 0.0,
    }];
    let mut cross: &[PairForce] = &supplied;
    let mut stats = KernelStats::default();
    pair_forces_blocked(&law, &inp, &mut out, &pairs, &mut cross, &mut stats);
    assert_eq!(stats.unmatched_cross_pairs, 0);
    assert!(cross.is_empty());
    assert_eq!(fx[0], 0.25);
}

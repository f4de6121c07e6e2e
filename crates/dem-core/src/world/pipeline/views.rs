//! The particle store cut into the views a step's stages take: the integrator's mutable
//! state and constants ([`RangeState`], [`RangeConst`]) and the kernel's read-only input.

use crate::contact_kernel::KernelInput;
use crate::integrate::{Integrator, RangeConst, RangeState};
use crate::neighbors::{BroadPhase, VerletList};
use crate::params::SimParams;
use crate::particles::Particles;

/// Per-particle data that does not change during a step (whole-store slices).
#[derive(Clone, Copy)]
pub(crate) struct StepConstants<'a> {
    pub radius: &'a [f64],
    pub inv_mass: &'a [f64],
    pub species: &'a [u16],
}

impl<'a> StepConstants<'a> {
    /// The constants of the whole store.
    pub fn of(p: &'a Particles) -> Self {
        Self {
            radius: &p.radius,
            inv_mass: &p.inv_mass,
            species: &p.species,
        }
    }
}

/// What the integrator and the kernel see of the store during a step.
pub(crate) struct StoreViews<'a> {
    pub state: RangeState<'a>,
    pub consts: RangeConst<'a>,
    pub constants: StepConstants<'a>,
}

/// Splits the store into the mutable state and the constant data a pass needs; `frozen`
/// is what the integrator treats as immobile (the store's `fixed`, or fixed-or-asleep).
pub(crate) fn split_particles<'a, B: BroadPhase>(
    p: &'a mut Particles,
    predicted: &'a mut [Vec<f64>; 3],
    neighbors: &'a VerletList<B>,
    params: &SimParams,
    body_acceleration: &'a [Vec<f64>; 2],
    frozen: Option<&'a [bool]>,
) -> StoreViews<'a> {
    let Particles {
        x,
        y,
        vx,
        vy,
        omega,
        fx,
        fy,
        torque,
        radius,
        mass,
        inv_mass,
        inertia,
        inv_inertia,
        species,
        fixed,
        ..
    } = p;
    let (rx, ry) = neighbors.reference_positions();
    let n = x.len();
    let [px, py, pw] = predicted;
    let state = RangeState {
        x,
        y,
        vx,
        vy,
        omega,
        fx,
        fy,
        torque,
        predicted: (px.len() == n && params.integrator == Integrator::PredictedVelocity)
            .then_some([&mut px[..], &mut py[..], &mut pw[..]]),
    };
    let have_reference = rx.len() == n;
    let consts = RangeConst {
        mass,
        inv_mass,
        inertia,
        inv_inertia,
        immobile: frozen.unwrap_or(fixed),
        reference_x: if have_reference { rx } else { &[] },
        reference_y: if have_reference { ry } else { &[] },
        limit_sq: neighbors.rebuild_displacement_sq(),
        dt: params.dt,
        gravity: params.gravity,
        body_acceleration_x: &body_acceleration[0],
        body_acceleration_y: &body_acceleration[1],
        drag: params.drag_rate,
    };
    let constants = StepConstants {
        radius,
        inv_mass,
        species,
    };
    StoreViews {
        state,
        consts,
        constants,
    }
}

/// The kernel's view of a range: positions and the velocities the forces use (the
/// predicted ones when present). Takes the fields apart so the forces can be borrowed
/// mutably beside it.
pub(crate) fn kernel_input<'a>(
    offset: usize,
    (x, y): (&'a [f64], &'a [f64]),
    (vx, vy, omega): (&'a [f64], &'a [f64], &'a [f64]),
    predicted: &'a Option<[&mut [f64]; 3]>,
    d: &StepConstants<'a>,
) -> KernelInput<'a> {
    let n = x.len();
    let (vx, vy, omega): (&[f64], &[f64], &[f64]) = match predicted {
        Some([px, py, pw]) => (px, py, pw),
        None => (vx, vy, omega),
    };
    KernelInput {
        offset,
        x,
        y,
        vx,
        vy,
        omega,
        radius: &d.radius[offset..offset + n],
        inv_mass: &d.inv_mass[offset..offset + n],
        species: &d.species[offset..offset + n],
    }
}

/// The kernel's view of the whole store at its current velocities.
pub(crate) fn store_input(p: &Particles) -> KernelInput<'_> {
    kernel_input(
        0,
        (&p.x, &p.y),
        (&p.vx, &p.vy, &p.omega),
        &None,
        &StepConstants::of(p),
    )
}

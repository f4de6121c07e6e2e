//! Time integration: velocity Verlet (kick–drift–kick) for translation and rotation.

use serde::{Deserialize, Serialize};

/// Integration scheme (`physics-spec.md` §1.6).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Integrator {
    /// Velocity Verlet with forces evaluated from the half-step velocities (as LAMMPS
    /// `nve/sphere`); identical to symplectic Euler / leapfrog. First order in Δt for
    /// velocity-dependent forces. Default.
    #[default]
    HalfStepVelocity,
    /// Velocity Verlet with forces evaluated from the predicted velocity v½ + ½Δt F_old/m:
    /// removes the O(Δt) bias of damped contacts.
    PredictedVelocity,
}

/// First half kick and drift: v ← v + ½Δt F/m, x ← x + Δt v (same for ω with τ/I). Fixed
/// particles are skipped.
#[allow(clippy::too_many_arguments)]
pub(crate) fn kick_drift(
    dt: f64,
    x: &mut [f64],
    y: &mut [f64],
    vx: &mut [f64],
    vy: &mut [f64],
    omega: &mut [f64],
    fx: &[f64],
    fy: &[f64],
    torque: &[f64],
    inv_mass: &[f64],
    inv_inertia: &[f64],
    fixed: &[bool],
) {
    let half = 0.5 * dt;
    for i in 0..x.len() {
        if fixed[i] {
            continue;
        }
        vx[i] += half * fx[i] * inv_mass[i];
        vy[i] += half * fy[i] * inv_mass[i];
        omega[i] += half * torque[i] * inv_inertia[i];
        x[i] += dt * vx[i];
        y[i] += dt * vy[i];
    }
}

/// Second half kick: v ← v + ½Δt F/m, ω ← ω + ½Δt τ/I.
#[allow(clippy::too_many_arguments)]
pub(crate) fn kick(
    dt: f64,
    vx: &mut [f64],
    vy: &mut [f64],
    omega: &mut [f64],
    fx: &[f64],
    fy: &[f64],
    torque: &[f64],
    inv_mass: &[f64],
    inv_inertia: &[f64],
    fixed: &[bool],
) {
    let half = 0.5 * dt;
    for i in 0..vx.len() {
        if fixed[i] {
            continue;
        }
        vx[i] += half * fx[i] * inv_mass[i];
        vy[i] += half * fy[i] * inv_mass[i];
        omega[i] += half * torque[i] * inv_inertia[i];
    }
}

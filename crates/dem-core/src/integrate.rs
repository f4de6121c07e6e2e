//! Time integration: velocity Verlet (kick–drift–kick) for translation and rotation.
//!
//! A step is split into two passes over the particles, each run per thread range (see
//! [`crate::parallel`]):
//!
//! * [`drift_range`]: half kick into the half-step velocity v½ = v + ½Δt F/m (ω likewise),
//!   drift x += Δt v½, and the Verlet-list displacement test;
//! * [`kick_range`]: after the forces, v = v½ + ½Δt F/m.
//!
//! The arithmetic is exactly that of the textbook in-place form, so results do not depend on
//! the split.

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

/// Read-only inputs of the drift pass (whole-store slices, indexed by particle).
pub(crate) struct DriftInput<'a> {
    /// Time step, s.
    pub dt: f64,
    /// Full-step velocities and forces of the last evaluation.
    pub vx: &'a [f64],
    pub vy: &'a [f64],
    pub omega: &'a [f64],
    pub fx: &'a [f64],
    pub fy: &'a [f64],
    pub torque: &'a [f64],
    pub inv_mass: &'a [f64],
    pub inv_inertia: &'a [f64],
    pub fixed: &'a [bool],
    /// Reference positions of the neighbour list, if it has any for these particles.
    pub reference: Option<(&'a [f64], &'a [f64])>,
    /// Squared displacement that forces a rebuild, m².
    pub limit_sq: f64,
}

/// Outputs of the drift pass for one range of particles.
pub(crate) struct DriftOutput<'a> {
    /// Positions (updated in place).
    pub position: [&'a mut [f64]; 2],
    /// Half-step velocities v½ (x, y, ω).
    pub half: [&'a mut [f64]; 3],
    /// Predicted velocities v½ + ½Δt F/m, for [`Integrator::PredictedVelocity`].
    pub predicted: Option<[&'a mut [f64]; 3]>,
}

/// Half kick and drift of particles `start .. start + len`; returns whether one of them moved
/// more than the rebuild limit from its reference position (or has no reference). Fixed
/// particles keep their position and velocity.
pub(crate) fn drift_range(inp: &DriftInput<'_>, start: usize, out: DriftOutput<'_>) -> bool {
    let half = 0.5 * inp.dt;
    let dt = inp.dt;
    let DriftOutput {
        position: [x, y],
        half: [hx, hy, hw],
        predicted,
    } = out;
    let len = x.len();
    let end = start + len;
    let (vx, vy, w) = (
        &inp.vx[start..end],
        &inp.vy[start..end],
        &inp.omega[start..end],
    );
    let (fx, fy, tq) = (
        &inp.fx[start..end],
        &inp.fy[start..end],
        &inp.torque[start..end],
    );
    let (im, ii, fixed) = (
        &inp.inv_mass[start..end],
        &inp.inv_inertia[start..end],
        &inp.fixed[start..end],
    );
    let (y, hx, hy, hw) = (&mut y[..len], &mut hx[..len], &mut hy[..len], &mut hw[..len]);
    for k in 0..len {
        let moving = !fixed[k];
        let ux = vx[k] + half * fx[k] * im[k];
        let uy = vy[k] + half * fy[k] * im[k];
        let uw = w[k] + half * tq[k] * ii[k];
        hx[k] = if moving { ux } else { vx[k] };
        hy[k] = if moving { uy } else { vy[k] };
        hw[k] = if moving { uw } else { w[k] };
        x[k] = if moving { x[k] + dt * ux } else { x[k] };
        y[k] = if moving { y[k] + dt * uy } else { y[k] };
    }
    if let Some([px, py, pw]) = predicted {
        let (px, py, pw) = (&mut px[..len], &mut py[..len], &mut pw[..len]);
        for k in 0..len {
            let moving = !fixed[k];
            px[k] = if moving { hx[k] + half * fx[k] * im[k] } else { hx[k] };
            py[k] = if moving { hy[k] + half * fy[k] * im[k] } else { hy[k] };
            pw[k] = if moving { hw[k] + half * tq[k] * ii[k] } else { hw[k] };
        }
    }
    match inp.reference {
        Some((rx, ry)) => {
            let (rx, ry) = (&rx[start..end], &ry[start..end]);
            let mut exceeded = false;
            for k in 0..len {
                let dx = x[k] - rx[k];
                let dy = y[k] - ry[k];
                // NaN also counts as exceeded (the guard reports it after the step)
                exceeded |= !(dx * dx + dy * dy <= inp.limit_sq);
            }
            exceeded
        }
        None => true,
    }
}

/// Second half kick of particles `start .. start + len`: v = v½ + ½Δt F/m, ω likewise; `force`
/// holds the new forces of these particles only.
pub(crate) fn kick_range(
    half_dt: f64,
    start: usize,
    half: [&[f64]; 3],
    force: [&[f64]; 3],
    inv_mass: &[f64],
    inv_inertia: &[f64],
    fixed: &[bool],
    velocity: [&mut [f64]; 3],
) {
    let [vx, vy, w] = velocity;
    let len = vx.len();
    let end = start + len;
    let (hx, hy, hw) = (&half[0][start..end], &half[1][start..end], &half[2][start..end]);
    let (fx, fy, tq) = (&force[0][..len], &force[1][..len], &force[2][..len]);
    let (im, ii, fixed) = (
        &inv_mass[start..end],
        &inv_inertia[start..end],
        &fixed[start..end],
    );
    let (vy, w) = (&mut vy[..len], &mut w[..len]);
    for k in 0..len {
        let moving = !fixed[k];
        vx[k] = if moving { hx[k] + half_dt * fx[k] * im[k] } else { hx[k] };
        vy[k] = if moving { hy[k] + half_dt * fy[k] * im[k] } else { hy[k] };
        w[k] = if moving { hw[k] + half_dt * tq[k] * ii[k] } else { hw[k] };
    }
}

/// True when any value is NaN or infinite (branch-free over the exponent bits).
#[inline]
pub(crate) fn any_non_finite(values: &[f64]) -> bool {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    let mut bad = 0u64;
    for v in values {
        bad |= ((v.to_bits() & EXPONENT) == EXPONENT) as u64;
    }
    bad != 0
}

//! The contact kernel: geometry of every candidate pair, the law, and force accumulation.

use crate::law::{ContactKinematics, ContactLaw};
use crate::neighbors::WallCandidate;
use crate::observe::{Body, ContactObserver, ContactRecord};
use crate::walls::Wall;

/// Read-only per-particle inputs of one force evaluation (SoA slices of equal length).
pub struct KernelInput<'a> {
    /// Centre x, m.
    pub x: &'a [f64],
    /// Centre y, m.
    pub y: &'a [f64],
    /// Velocity x used for the forces, m/s.
    pub vx: &'a [f64],
    /// Velocity y used for the forces, m/s.
    pub vy: &'a [f64],
    /// Angular velocity used for the forces, rad/s.
    pub omega: &'a [f64],
    /// Radius, m.
    pub radius: &'a [f64],
    /// Inverse mass, 1/kg.
    pub inv_mass: &'a [f64],
    /// Species tag.
    pub species: &'a [u16],
}

/// Force accumulators (N, N, N m), one entry per particle.
pub struct KernelOutput<'a> {
    /// x force.
    pub fx: &'a mut [f64],
    /// y force.
    pub fy: &'a mut [f64],
    /// torque about +z.
    pub torque: &'a mut [f64],
}

/// Largest overlap of an evaluation, relative to the smaller radius of its pair.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OverlapExtreme {
    /// max δ / min(Rᵢ, Rⱼ).
    pub ratio: f64,
    /// δ of that contact, m.
    pub overlap: f64,
    /// Particle i of that contact.
    pub i: u32,
    /// The other body.
    pub j: Option<Body>,
}

/// Counters of one force evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KernelStats {
    /// Touching particle–particle contacts.
    pub pair_contacts: usize,
    /// Touching particle–wall contacts.
    pub wall_contacts: usize,
    /// Largest relative overlap.
    pub max_overlap: OverlapExtreme,
}

/// Adds the forces of all touching candidate pairs to `out`.
///
/// Geometry and sign conventions of `physics-spec.md` §1.2: n̂ from j to i, t̂ = ẑ × n̂, lever
/// arms ℓ = R − δ/2, slip v_t = (vᵢ − vⱼ)·t̂ − (ℓᵢωᵢ + ℓⱼωⱼ); torques −ℓF_t on both bodies.
#[inline]
pub fn pair_forces<L: ContactLaw, O: ContactObserver>(
    law: &L,
    inp: &KernelInput<'_>,
    out: &mut KernelOutput<'_>,
    pairs: &[[u32; 2]],
    observer: &mut O,
    stats: &mut KernelStats,
) {
    for &[a, b] in pairs {
        let (i, j) = (a as usize, b as usize);
        let dx = inp.x[i] - inp.x[j];
        let dy = inp.y[i] - inp.y[j];
        let ri = inp.radius[i];
        let rj = inp.radius[j];
        let sum = ri + rj;
        let d2 = dx * dx + dy * dy;
        if d2 >= sum * sum {
            continue;
        }
        let d = d2.sqrt();
        let inv_d = 1.0 / d;
        let nx = dx * inv_d;
        let ny = dy * inv_d;
        let overlap = sum - d;
        let li = ri - 0.5 * overlap;
        let lj = rj - 0.5 * overlap;
        let dvx = inp.vx[i] - inp.vx[j];
        let dvy = inp.vy[i] - inp.vy[j];
        let normal_velocity = dvx * nx + dvy * ny;
        let tangential_velocity = -dvx * ny + dvy * nx - (li * inp.omega[i] + lj * inp.omega[j]);
        let reduced_mass = 1.0 / (inp.inv_mass[i] + inp.inv_mass[j]);
        let kin = ContactKinematics {
            overlap,
            normal_velocity,
            tangential_velocity,
            reduced_mass,
            species_i: inp.species[i],
            species_j: inp.species[j],
        };
        let f = law.force(&kin);
        let fx = f.normal * nx - f.tangential * ny;
        let fy = f.normal * ny + f.tangential * nx;
        out.fx[i] += fx;
        out.fy[i] += fy;
        out.fx[j] -= fx;
        out.fy[j] -= fy;
        out.torque[i] -= li * f.tangential;
        out.torque[j] -= lj * f.tangential;
        stats.pair_contacts += 1;
        let smaller = ri.min(rj);
        // compare by multiplication; divide only for a new maximum (rare)
        if overlap > stats.max_overlap.ratio * smaller {
            stats.max_overlap = OverlapExtreme {
                ratio: overlap / smaller,
                overlap,
                i: a,
                j: Some(Body::Particle(b)),
            };
        }
        if O::ENABLED {
            observer.contact(&ContactRecord {
                i: a,
                j: Body::Particle(b),
                point: [inp.x[i] - li * nx, inp.y[i] - li * ny],
                normal: [nx, ny],
                overlap,
                normal_velocity,
                tangential_velocity,
                force: f,
            });
        }
    }
}

/// Adds the forces of all touching particle–wall candidates to `out` (walls are immobile, of
/// infinite mass; the reduced mass is the particle's).
#[inline]
pub fn wall_forces<L: ContactLaw, O: ContactObserver>(
    law: &L,
    inp: &KernelInput<'_>,
    out: &mut KernelOutput<'_>,
    walls: &[Wall],
    candidates: &[WallCandidate],
    observer: &mut O,
    stats: &mut KernelStats,
) {
    for c in candidates {
        let i = c.particle as usize;
        let wall = &walls[c.wall as usize];
        let ri = inp.radius[i];
        let overlap = ri - wall.signed_distance(inp.x[i], inp.y[i]);
        if overlap <= 0.0 {
            continue;
        }
        let (nx, ny) = (wall.normal.x, wall.normal.y);
        let li = ri - 0.5 * overlap;
        let normal_velocity = inp.vx[i] * nx + inp.vy[i] * ny;
        let tangential_velocity = -inp.vx[i] * ny + inp.vy[i] * nx - li * inp.omega[i];
        let kin = ContactKinematics {
            overlap,
            normal_velocity,
            tangential_velocity,
            reduced_mass: 1.0 / inp.inv_mass[i],
            species_i: inp.species[i],
            species_j: u16::MAX,
        };
        let f = law.force(&kin);
        out.fx[i] += f.normal * nx - f.tangential * ny;
        out.fy[i] += f.normal * ny + f.tangential * nx;
        out.torque[i] -= li * f.tangential;
        stats.wall_contacts += 1;
        if overlap > stats.max_overlap.ratio * ri {
            stats.max_overlap = OverlapExtreme {
                ratio: overlap / ri,
                overlap,
                i: c.particle,
                j: Some(Body::Wall(c.wall)),
            };
        }
        if O::ENABLED {
            observer.contact(&ContactRecord {
                i: c.particle,
                j: Body::Wall(c.wall),
                point: [inp.x[i] - li * nx, inp.y[i] - li * ny],
                normal: [nx, ny],
                overlap,
                normal_velocity,
                tangential_velocity,
                force: f,
            });
        }
    }
}

//! The contact observers of a drop's observed steps, one per figure: the force-chain picture
//! (Fig. 1), each grain's force on the projectile (Fig. 4) and the grain–grain forces for the
//! half-disk P(F) sample (Fig. 5), and [`StepRecorders`], which feeds one step's contacts to
//! those a step needs.

use dem_core::observe::{Body, ContactObserver, ContactRecord};
use dem_core::particles::Particles;

use super::record::{ForcePicture, ForceSample, ProjectileContact};

/// Σ |F_n| over each particle's contacts at one step (Fig. 1).
pub(super) struct PictureRecorder {
    /// Per particle index, N.
    force_sum_n: Vec<f64>,
}

impl PictureRecorder {
    /// For a store of `n` particles.
    pub fn new(n: usize) -> Self {
        Self {
            force_sum_n: vec![0.0; n],
        }
    }

    /// Adds the contact `c` to both its particles (`other`: j when it is a particle).
    fn add(&mut self, c: &ContactRecord, other: Option<u32>) {
        self.force_sum_n[c.i as usize] += c.force.normal.abs();
        if let Some(j) = other {
            self.force_sum_n[j as usize] += c.force.normal.abs();
        }
    }

    /// The picture at time `t` (s) of the particles `p`.
    pub fn picture(self, t: f64, p: &Particles) -> ForcePicture {
        ForcePicture {
            t_s: t,
            x_m: p.x.clone(),
            y_m: p.y.clone(),
            radius_m: p.radius.clone(),
            species: p.species.clone(),
            force_sum_n: self.force_sum_n,
        }
    }
}

/// Each grain's y force on the projectile at one step (Fig. 4).
pub(super) struct ProjectileContactRecorder {
    /// (grain index, F_y on the projectile in N), in contact order.
    forces: Vec<(u32, f64)>,
}

impl ProjectileContactRecorder {
    /// No contact yet.
    pub fn new() -> Self {
        Self { forces: Vec::new() }
    }

    /// Adds the contact `c` of the projectile (index `projectile`) with `other` (j when it is
    /// a particle); a wall contact is not a grain's.
    fn add(&mut self, c: &ContactRecord, other: Option<u32>, projectile: u32) {
        let fy = c.force_on_i()[1];
        let (grain, f) = if c.i == projectile {
            (other, fy)
        } else {
            (Some(c.i), -fy)
        };
        if let Some(g) = grain {
            self.forces.push((g, f));
        }
    }

    /// The contacts at time `t` (s) and projectile depth `depth_m` (m), grains named by their
    /// stable `ids`.
    pub fn contacts(self, t: f64, depth_m: f64, ids: &[u32]) -> Vec<ProjectileContact> {
        self.forces
            .into_iter()
            .map(|(g, f)| ProjectileContact {
                t_s: t,
                grain_id: ids[g as usize],
                force_y_n: f,
                depth_m,
            })
            .collect()
    }
}

/// The grain–grain contacts of one step, for the P(F) sample in the 1.5 D half-disk below
/// the projectile (Fig. 5).
pub(super) struct HalfDiskForceRecorder {
    /// (contact point in m, F_n with damping in N, elastic part kδ in N), in contact order.
    contacts: Vec<([f64; 2], f64, f64)>,
}

impl HalfDiskForceRecorder {
    /// No contact yet.
    pub fn new() -> Self {
        Self {
            contacts: Vec::new(),
        }
    }

    /// Adds the grain–grain contact `c`.
    fn add(&mut self, c: &ContactRecord) {
        self.contacts
            .push((c.point, c.force.normal, c.force.normal_elastic));
    }

    /// The snapshot at time `t` (s), pooled into the P(F) time `target` (s): the contacts
    /// whose point lies in the half-disk of radius 3 R below the bottom of the projectile
    /// (index `k` of `p`).
    pub fn sample(self, target: f64, t: f64, p: &Particles, k: usize) -> ForceSample {
        let (bx, by) = (p.x[k], p.y[k] - p.radius[k]);
        let r = 3.0 * p.radius[k];
        let mut sample = ForceSample {
            target_time_s: target,
            t_s: t,
            normal_n: Vec::new(),
            elastic_n: Vec::new(),
        };
        for ([x, y], f, e) in self.contacts {
            if y <= by && (x - bx).powi(2) + (y - by).powi(2) <= r * r {
                sample.normal_n.push(f);
                sample.elastic_n.push(e);
            }
        }
        sample
    }
}

/// The recorders one observed step feeds: the projectile's contacts go to `projectile`'s
/// recorder (if any), every other particle–particle contact to the half-disk one (if any),
/// and every contact to the picture (if any). With neither a picture nor a half-disk sample,
/// only the projectile's contacts are observed, on the engine's fast, threaded path.
pub(super) struct StepRecorders {
    /// Index of the projectile.
    pub projectile: u32,
    /// Fig. 1, at a picture time.
    pub picture: Option<PictureRecorder>,
    /// Fig. 4, inside its window.
    pub on_projectile: Option<ProjectileContactRecorder>,
    /// Fig. 5, at a P(F) snapshot.
    pub half_disk: Option<HalfDiskForceRecorder>,
}

impl ContactObserver for StepRecorders {
    #[inline]
    fn contact(&mut self, c: &ContactRecord) {
        let other = match c.j {
            Body::Particle(j) => Some(j),
            Body::Wall(_) => None,
        };
        if let Some(picture) = &mut self.picture {
            picture.add(c, other);
        }
        if c.i == self.projectile || other == Some(self.projectile) {
            if let Some(on_projectile) = &mut self.on_projectile {
                on_projectile.add(c, other, self.projectile);
            }
        } else if let (Some(half_disk), Some(_)) = (&mut self.half_disk, other) {
            half_disk.add(c);
        }
    }

    fn only_particle(&self) -> Option<u32> {
        (self.picture.is_none() && self.half_disk.is_none()).then_some(self.projectile)
    }
}

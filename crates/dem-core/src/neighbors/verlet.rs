//! Verlet neighbour list with a skin.

use super::BroadPhase;
use crate::contact_kernel::PairInput;
use crate::particles::Particles;
use crate::walls::Wall;

/// A particle that may touch a wall before the next rebuild.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WallCandidate {
    /// Particle index.
    pub particle: u32,
    /// Wall index.
    pub wall: u32,
}

/// Candidate pairs found by a broad phase with a skin, reused until some particle has moved
/// more than half the skin since the last rebuild (then no pair can have come into contact
/// unseen).
#[derive(Clone)]
pub struct VerletList<B> {
    broad_phase: B,
    skin: f64,
    pairs: Vec<[u32; 2]>,
    reduced_mass: Vec<f64>,
    inv_min_radius: Vec<f64>,
    wall_candidates: Vec<WallCandidate>,
    reference_x: Vec<f64>,
    reference_y: Vec<f64>,
    rebuilds: u64,
}

impl<B: BroadPhase> VerletList<B> {
    /// A list using `broad_phase` with skin `skin` (m, ≥ 0). Empty until the first update.
    pub fn new(broad_phase: B, skin: f64) -> Self {
        Self {
            broad_phase,
            skin,
            pairs: Vec::new(),
            reduced_mass: Vec::new(),
            inv_min_radius: Vec::new(),
            wall_candidates: Vec::new(),
            reference_x: Vec::new(),
            reference_y: Vec::new(),
            rebuilds: 0,
        }
    }

    /// Skin, m.
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// Changes the skin (m); forces a rebuild at the next update.
    pub fn set_skin(&mut self, skin: f64) {
        self.skin = skin;
        self.invalidate();
    }

    /// The broad phase, taking the list apart.
    pub fn into_broad_phase(self) -> B {
        self.broad_phase
    }

    /// The broad phase in use.
    pub fn broad_phase(&self) -> &B {
        &self.broad_phase
    }

    /// Candidate particle pairs, i < j, sorted.
    pub fn pairs(&self) -> &[[u32; 2]] {
        &self.pairs
    }

    /// The pairs with their per-pair constants (reduced mass, inverse smaller radius),
    /// computed at the rebuild.
    pub fn pair_input(&self) -> PairInput<'_> {
        PairInput {
            pairs: &self.pairs,
            reduced_mass: &self.reduced_mass,
            inv_min_radius: &self.inv_min_radius,
        }
    }

    /// Reference positions (x, y) of the last rebuild, m.
    pub fn reference_positions(&self) -> (&[f64], &[f64]) {
        (&self.reference_x, &self.reference_y)
    }

    /// Squared displacement (m²) beyond which a particle forces a rebuild: (skin / 2)².
    pub fn rebuild_displacement_sq(&self) -> f64 {
        0.25 * self.skin * self.skin
    }

    /// Candidate particle–wall contacts, sorted by particle then wall.
    pub fn wall_candidates(&self) -> &[WallCandidate] {
        &self.wall_candidates
    }

    /// Number of rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// Forces a rebuild at the next update.
    pub fn invalidate(&mut self) {
        self.reference_x.clear();
        self.reference_y.clear();
    }

    /// True when some particle moved more than half the skin since the last rebuild (or the
    /// particle count changed).
    pub fn needs_rebuild(&self, p: &Particles) -> bool {
        if self.reference_x.len() != p.len() {
            return true;
        }
        let limit = self.rebuild_displacement_sq();
        let mut worst: f64 = 0.0;
        for ((&x, &y), (&rx, &ry)) in
            p.x.iter()
                .zip(&p.y)
                .zip(self.reference_x.iter().zip(&self.reference_y))
        {
            let dx = x - rx;
            let dy = y - ry;
            worst = worst.max(dx * dx + dy * dy);
        }
        // A NaN position also forces a rebuild (and is caught by the guard after the step).
        worst > limit || worst.is_nan()
    }

    /// Rebuilds the list if needed; returns whether it did.
    pub fn update(&mut self, p: &Particles, walls: &[Wall]) -> bool {
        if !self.needs_rebuild(p) {
            return false;
        }
        self.rebuild(p, walls);
        true
    }

    /// Rebuilds unconditionally.
    pub fn rebuild(&mut self, p: &Particles, walls: &[Wall]) {
        self.pairs.clear();
        self.broad_phase
            .candidate_pairs(p, self.skin, &mut self.pairs);
        self.pairs
            .sort_unstable_by_key(|&[i, j]| ((i as u64) << 32) | j as u64);
        self.pairs.dedup();
        self.reduced_mass.clear();
        self.inv_min_radius.clear();
        for &[i, j] in &self.pairs {
            let (i, j) = (i as usize, j as usize);
            self.reduced_mass
                .push(1.0 / (p.inv_mass[i] + p.inv_mass[j]));
            self.inv_min_radius.push(1.0 / p.radius[i].min(p.radius[j]));
        }
        self.wall_candidates.clear();
        for i in 0..p.len() {
            for (w, wall) in walls.iter().enumerate() {
                if wall.signed_distance(p.x[i], p.y[i]) < p.radius[i] + self.skin {
                    self.wall_candidates.push(WallCandidate {
                        particle: i as u32,
                        wall: w as u32,
                    });
                }
            }
        }
        self.reference_x.clear();
        self.reference_x.extend_from_slice(&p.x);
        self.reference_y.clear();
        self.reference_y.extend_from_slice(&p.y);
        self.rebuilds += 1;
    }
}

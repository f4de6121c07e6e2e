//! The contact kernel: geometry of every candidate pair, the law, and force accumulation.
//!
//! Two paths compute the same forces with the same floating-point operations, so they give
//! the same bits:
//!
//! * [`pair_forces`] — pair by pair, reporting each touching contact to an observer;
//! * [`pair_forces_blocked`] — the hot path: pairs are processed in blocks of [`BLOCK`]; the
//!   particle data of a block is gathered into contiguous arrays, the forces of the whole
//!   block are computed in one branch-free loop (which the compiler vectorises), and then
//!   added to the particles in pair order.
//!
//! Every particle receives its pair contributions in the order of the canonical pair list
//! (sorted by i, then j), whichever path or thread computes them: that is what makes results
//! independent of the thread count (see [`crate::parallel`]).

use crate::law::{ContactForce, ContactKinematics, ContactLaw};
use crate::neighbors::WallCandidate;
use crate::observe::{Body, ContactObserver, ContactRecord};
use crate::walls::Wall;

/// Pairs per block of the blocked kernel (the block's arrays stay in L1).
pub const BLOCK: usize = 64;

/// Read-only per-particle inputs of one force evaluation (SoA slices of equal length).
#[derive(Clone, Copy)]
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
    /// Inverse mass, 1/kg (walls use the particle's mass as the reduced mass).
    pub inv_mass: &'a [f64],
    /// Species tag.
    pub species: &'a [u16],
}

impl KernelInput<'_> {
    /// Number of particles (checks that every slice has the same length).
    fn len(&self) -> usize {
        let n = self.x.len();
        assert!(
            self.y.len() == n
                && self.vx.len() == n
                && self.vy.len() == n
                && self.omega.len() == n
                && self.radius.len() == n
                && self.inv_mass.len() == n
                && self.species.len() == n,
            "KernelInput slices must have equal lengths"
        );
        n
    }
}

/// The candidate pairs of a force evaluation and their per-pair constants.
#[derive(Clone, Copy)]
pub struct PairInput<'a> {
    /// Candidate pairs `[i, j]`, i < j, in canonical (sorted) order.
    pub pairs: &'a [[u32; 2]],
    /// Reduced mass of each pair, kg: `1 / (1/mᵢ + 1/mⱼ)`.
    pub reduced_mass: &'a [f64],
    /// `1 / min(Rᵢ, Rⱼ)` of each pair, 1/m (for the overlap ratio).
    pub inv_min_radius: &'a [f64],
}

/// Force accumulators (N, N, N m) of the particles `offset .. offset + fx.len()`.
pub struct KernelOutput<'a> {
    /// Index of the first particle these slices hold.
    pub offset: usize,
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
    /// Largest relative overlap. The blocked kernel fills in only `ratio`; the bodies are
    /// looked up (with [`locate_extreme`]) when they are needed.
    pub max_overlap: OverlapExtreme,
}

impl KernelStats {
    /// Combines the counters of two disjoint parts of one evaluation (`self` first). The result
    /// does not depend on how the evaluation was split.
    pub fn merge(self, later: KernelStats) -> KernelStats {
        KernelStats {
            pair_contacts: self.pair_contacts + later.pair_contacts,
            wall_contacts: self.wall_contacts + later.wall_contacts,
            max_overlap: if later.max_overlap.ratio > self.max_overlap.ratio {
                later.max_overlap
            } else {
                self.max_overlap
            },
        }
    }
}

/// Geometry and force of one candidate pair (spec §1.2 conventions).
#[derive(Clone, Copy)]
struct PairContact {
    touching: bool,
    nx: f64,
    ny: f64,
    overlap: f64,
    li: f64,
    lj: f64,
    normal_velocity: f64,
    tangential_velocity: f64,
    force: ContactForce,
}

/// The state of the two particles of a pair, as the kernel reads it.
#[derive(Clone, Copy)]
struct PairState {
    xi: f64,
    yi: f64,
    vxi: f64,
    vyi: f64,
    wi: f64,
    ri: f64,
    si: u16,
    xj: f64,
    yj: f64,
    vxj: f64,
    vyj: f64,
    wj: f64,
    rj: f64,
    sj: u16,
    reduced_mass: f64,
}

impl PairState {
    #[inline(always)]
    fn gather(inp: &KernelInput<'_>, i: usize, j: usize, reduced_mass: f64) -> Self {
        Self {
            xi: inp.x[i],
            yi: inp.y[i],
            vxi: inp.vx[i],
            vyi: inp.vy[i],
            wi: inp.omega[i],
            ri: inp.radius[i],
            si: inp.species[i],
            xj: inp.x[j],
            yj: inp.y[j],
            vxj: inp.vx[j],
            vyj: inp.vy[j],
            wj: inp.omega[j],
            rj: inp.radius[j],
            sj: inp.species[j],
            reduced_mass,
        }
    }
}

/// n̂ from j to i, t̂ = ẑ × n̂, lever arms ℓ = R − δ/2, slip v_t = (vᵢ − vⱼ)·t̂ − (ℓᵢωᵢ + ℓⱼωⱼ).
/// Computed for every candidate; the result is meaningful only when `touching`.
#[inline(always)]
fn pair_contact<L: ContactLaw>(law: &L, s: &PairState) -> PairContact {
    let dx = s.xi - s.xj;
    let dy = s.yi - s.yj;
    let sum = s.ri + s.rj;
    let d2 = dx * dx + dy * dy;
    let touching = d2 < sum * sum;
    let d = d2.sqrt();
    let inv_d = 1.0 / d;
    let nx = dx * inv_d;
    let ny = dy * inv_d;
    let overlap = sum - d;
    let li = s.ri - 0.5 * overlap;
    let lj = s.rj - 0.5 * overlap;
    let dvx = s.vxi - s.vxj;
    let dvy = s.vyi - s.vyj;
    let normal_velocity = dvx * nx + dvy * ny;
    let tangential_velocity = -dvx * ny + dvy * nx - (li * s.wi + lj * s.wj);
    let force = law.force(&ContactKinematics {
        overlap,
        normal_velocity,
        tangential_velocity,
        reduced_mass: s.reduced_mass,
        species_i: s.si,
        species_j: s.sj,
    });
    PairContact {
        touching,
        nx,
        ny,
        overlap,
        li,
        lj,
        normal_velocity,
        tangential_velocity,
        force,
    }
}

/// Adds the forces of all touching candidate pairs to `out`, reporting each to `observer`.
///
/// Every pair must have i in the output range; the j side is added only when j is in it too.
/// Geometry and sign conventions of `physics-spec.md` §1.2: n̂ from j to i, t̂ = ẑ × n̂, lever
/// arms ℓ = R − δ/2, slip v_t = (vᵢ − vⱼ)·t̂ − (ℓᵢωᵢ + ℓⱼωⱼ); torques −ℓF_t on both bodies.
pub fn pair_forces<L: ContactLaw, O: ContactObserver>(
    law: &L,
    inp: &KernelInput<'_>,
    out: &mut KernelOutput<'_>,
    pairs: &PairInput<'_>,
    observer: &mut O,
    stats: &mut KernelStats,
) {
    let _ = inp.len();
    let (lo, hi) = (out.offset, out.offset + out.fx.len());
    for (k, &[a, b]) in pairs.pairs.iter().enumerate() {
        let (i, j) = (a as usize, b as usize);
        let s = PairState::gather(inp, i, j, pairs.reduced_mass[k]);
        let c = pair_contact(law, &s);
        if !c.touching {
            continue;
        }
        let f = c.force;
        let fx = f.normal * c.nx - f.tangential * c.ny;
        let fy = f.normal * c.ny + f.tangential * c.nx;
        let (ti, tj) = (c.li * f.tangential, c.lj * f.tangential);
        out.fx[i - lo] += fx;
        out.fy[i - lo] += fy;
        out.torque[i - lo] -= ti;
        if j < hi {
            out.fx[j - lo] -= fx;
            out.fy[j - lo] -= fy;
            out.torque[j - lo] -= tj;
        }
        stats.pair_contacts += 1;
        let ratio = c.overlap * pairs.inv_min_radius[k];
        if ratio > stats.max_overlap.ratio {
            stats.max_overlap = OverlapExtreme {
                ratio,
                overlap: c.overlap,
                i: a,
                j: Some(Body::Particle(b)),
            };
        }
        if O::ENABLED {
            observer.contact(&ContactRecord {
                i: a,
                j: Body::Particle(b),
                point: [s.xi - c.li * c.nx, s.yi - c.li * c.ny],
                normal: [c.nx, c.ny],
                overlap: c.overlap,
                normal_velocity: c.normal_velocity,
                tangential_velocity: c.tangential_velocity,
                force: f,
            });
        }
    }
}

/// Which sides of each pair a blocked evaluation adds to the output.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Sides {
    /// i is in the output range; j is added when it is in the range too.
    Own,
    /// Only j, which is in the output range (i belongs to an earlier range).
    JOnly,
}

/// One block's computed forces (structure of arrays, zero for pairs that do not touch).
struct Block {
    fx: [f64; BLOCK],
    fy: [f64; BLOCK],
    ti: [f64; BLOCK],
    tj: [f64; BLOCK],
    ratio: [f64; BLOCK],
    pairs: [[u32; 2]; BLOCK],
    mr: [f64; BLOCK],
    inv_r: [f64; BLOCK],
}

impl Block {
    fn new() -> Self {
        let z = [0.0; BLOCK];
        Self {
            fx: z,
            fy: z,
            ti: z,
            tj: z,
            ratio: z,
            pairs: [[0; 2]; BLOCK],
            mr: z,
            inv_r: z,
        }
    }

    /// Forces of `pairs` (at most [`BLOCK`]) into the block's arrays; returns the number of
    /// touching pairs and the largest overlap ratio. Branch-free with clamped indices (so no
    /// bounds check is left in the loop): the compiler vectorises it with gathers.
    #[inline(always)]
    fn compute<L: ContactLaw>(
        &mut self,
        law: &L,
        inp: &KernelInput<'_>,
        pairs: &[[u32; 2]],
        reduced_mass: &[f64],
        inv_min_radius: &[f64],
    ) -> (usize, f64) {
        let len = pairs.len();
        assert!(len <= BLOCK && reduced_mass.len() == len && inv_min_radius.len() == len);
        let n = inp.x.len();
        if n == 0 {
            return (0, 0.0);
        }
        let last = n - 1;
        let mut touching = 0usize;
        for k in 0..len {
            let [a, b] = pairs[k];
            // valid lists have a, b < n already; clamping proves it to the compiler
            let (i, j) = ((a as usize).min(last), (b as usize).min(last));
            let s = PairState::gather(inp, i, j, reduced_mass[k]);
            let c = pair_contact(law, &s);
            let f = c.force;
            let on = c.touching;
            self.fx[k] = if on {
                f.normal * c.nx - f.tangential * c.ny
            } else {
                0.0
            };
            self.fy[k] = if on {
                f.normal * c.ny + f.tangential * c.nx
            } else {
                0.0
            };
            self.ti[k] = if on { c.li * f.tangential } else { 0.0 };
            self.tj[k] = if on { c.lj * f.tangential } else { 0.0 };
            self.ratio[k] = if on { c.overlap * inv_min_radius[k] } else { 0.0 };
            touching += on as usize;
        }
        // a separate loop: an ordered max reduction would keep the loop above from vectorising
        let mut max_ratio = 0.0f64;
        for &r in &self.ratio[..len] {
            max_ratio = if r > max_ratio { r } else { max_ratio };
        }
        (touching, max_ratio)
    }
}

/// The hot path: the same forces as [`pair_forces`] (bit for bit), computed a block at a time.
///
/// `selection` lists the pairs to evaluate as indices into `pairs` (increasing), or is `None`
/// for all of them. With [`Sides::Own`] each i must lie in the output range; with
/// [`Sides::JOnly`] each j must. Only `stats.max_overlap.ratio` is set; see
/// [`locate_extreme`] for the bodies.
pub fn pair_forces_blocked<L: ContactLaw>(
    law: &L,
    inp: &KernelInput<'_>,
    out: &mut KernelOutput<'_>,
    pairs: &PairInput<'_>,
    selection: Option<&[u32]>,
    sides: Sides,
    stats: &mut KernelStats,
) {
    let n = inp.len();
    // Equal lengths let the compiler merge the bounds checks of the gathers.
    let inp = KernelInput {
        x: &inp.x[..n],
        y: &inp.y[..n],
        vx: &inp.vx[..n],
        vy: &inp.vy[..n],
        omega: &inp.omega[..n],
        radius: &inp.radius[..n],
        inv_mass: &inp.inv_mass[..n],
        species: &inp.species[..n],
    };
    let m = out.fx.len();
    let (fx, fy, tq) = (&mut out.fx[..m], &mut out.fy[..m], &mut out.torque[..m]);
    let (lo, hi) = (out.offset, out.offset + m);
    let count = selection.map_or(pairs.pairs.len(), <[u32]>::len);
    let mut block = Block::new();
    let mut start = 0;
    while start < count {
        let len = BLOCK.min(count - start);
        let (touching, ratio) = match selection {
            None => {
                let r = start..start + len;
                block.compute(
                    law,
                    &inp,
                    &pairs.pairs[r.clone()],
                    &pairs.reduced_mass[r.clone()],
                    &pairs.inv_min_radius[r],
                )
            }
            Some(sel) => {
                for (k, &p) in sel[start..start + len].iter().enumerate() {
                    let p = p as usize;
                    block.pairs[k] = pairs.pairs[p];
                    block.mr[k] = pairs.reduced_mass[p];
                    block.inv_r[k] = pairs.inv_min_radius[p];
                }
                let (sp, mr, ir) = (block.pairs, block.mr, block.inv_r);
                block.compute(law, &inp, &sp[..len], &mr[..len], &ir[..len])
            }
        };
        stats.pair_contacts += touching;
        if ratio > stats.max_overlap.ratio {
            stats.max_overlap.ratio = ratio;
        }
        let block_pairs = match selection {
            None => &pairs.pairs[start..start + len],
            Some(_) => &block.pairs[..len],
        };
        for (k, &[a, b]) in block_pairs.iter().enumerate() {
            let (i, j) = (a as usize, b as usize);
            if sides == Sides::Own {
                fx[i - lo] += block.fx[k];
                fy[i - lo] += block.fy[k];
                tq[i - lo] -= block.ti[k];
            }
            if j < hi {
                fx[j - lo] -= block.fx[k];
                fy[j - lo] -= block.fy[k];
                tq[j - lo] -= block.tj[k];
            }
        }
        start += len;
    }
}

/// Finds the first touching pair (in list order) whose overlap ratio equals `ratio` (as found
/// by [`pair_forces_blocked`]), with the same arithmetic. For error messages.
pub fn locate_extreme<L: ContactLaw>(
    law: &L,
    inp: &KernelInput<'_>,
    pairs: &PairInput<'_>,
    ratio: f64,
) -> Option<OverlapExtreme> {
    pairs
        .pairs
        .iter()
        .enumerate()
        .find_map(|(k, &[a, b])| {
            let s = PairState::gather(inp, a as usize, b as usize, pairs.reduced_mass[k]);
            let c = pair_contact(law, &s);
            (c.touching && c.overlap * pairs.inv_min_radius[k] == ratio).then_some(
                OverlapExtreme {
                    ratio,
                    overlap: c.overlap,
                    i: a,
                    j: Some(Body::Particle(b)),
                },
            )
        })
}

/// Adds the forces of touching particle–wall candidates to `out` (walls are immobile, of
/// infinite mass; the reduced mass is the particle's). Every candidate's particle must lie in
/// the output range.
pub fn wall_forces<L: ContactLaw, O: ContactObserver>(
    law: &L,
    inp: &KernelInput<'_>,
    out: &mut KernelOutput<'_>,
    walls: &[Wall],
    candidates: &[WallCandidate],
    observer: &mut O,
    stats: &mut KernelStats,
) {
    let lo = out.offset;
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
        out.fx[i - lo] += f.normal * nx - f.tangential * ny;
        out.fy[i - lo] += f.normal * ny + f.tangential * nx;
        out.torque[i - lo] -= li * f.tangential;
        stats.wall_contacts += 1;
        let ratio = overlap / ri;
        if ratio > stats.max_overlap.ratio {
            stats.max_overlap = OverlapExtreme {
                ratio,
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

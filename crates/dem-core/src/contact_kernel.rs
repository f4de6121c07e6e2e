//! The contact kernel: geometry of every candidate pair, the law, and force accumulation.
//!
//! Two paths compute the same forces with the same floating-point operations, so they give
//! the same bits:
//!
//! * [`pair_forces`] — pair by pair, reporting each touching contact to an observer;
//! * [`pair_forces_blocked`] — the hot path: pairs are processed in blocks of [`BLOCK`]; the
//!   forces of a whole block are computed in one branch-free loop (which the compiler
//!   vectorises, with gathers), and then added to the particles in pair order.
//!
//! Every particle receives its pair contributions in the order of the canonical pair list
//! (sorted by i, then j), whichever path or thread computes them: that is what makes results
//! independent of the thread count (see [`crate::parallel`]).
//!
//! The kernels work on a *range* of particles `offset .. offset + len`: the input and output
//! slices hold those particles only, and every pair must have its i in the range. A pair whose
//! j lies beyond the range (a *cross* pair, see [`crate::parallel`]) is not computed here: its
//! force was computed beforehand from the whole store ([`pair_forces_selected`]) and is passed
//! in; only its i side is added.

use crate::law::{ContactForce, ContactKinematics, ContactLaw};
use crate::neighbors::WallCandidate;
use crate::observe::{Body, ContactObserver, ContactRecord};
use crate::walls::Wall;

/// Pairs per block of the blocked kernel (the block's arrays stay in L1).
pub const BLOCK: usize = 64;

/// Read-only inputs of the particles `offset .. offset + x.len()` (SoA slices of equal length).
#[derive(Clone, Copy)]
pub struct KernelInput<'a> {
    /// Index of the first particle the slices hold.
    pub offset: usize,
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
    #[inline]
    pub fn len(&self) -> usize {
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

    /// True when the input holds no particle.
    #[cfg_attr(not(feature = "internals"), allow(dead_code))]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The same input with every slice cut to exactly `len()` entries (lets the compiler merge
    /// the bounds checks of the gathers).
    #[inline(always)]
    fn exact(&self) -> Self {
        let n = self.len();
        KernelInput {
            offset: self.offset,
            x: &self.x[..n],
            y: &self.y[..n],
            vx: &self.vx[..n],
            vy: &self.vy[..n],
            omega: &self.omega[..n],
            radius: &self.radius[..n],
            inv_mass: &self.inv_mass[..n],
            species: &self.species[..n],
        }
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

impl<'a> PairInput<'a> {
    /// The pairs `range` of the list.
    pub fn slice(&self, range: std::ops::Range<usize>) -> PairInput<'a> {
        PairInput {
            pairs: &self.pairs[range.clone()],
            reduced_mass: &self.reduced_mass[range.clone()],
            inv_min_radius: &self.inv_min_radius[range],
        }
    }
}

/// Force accumulators (N, N, N m) of the same particles as the [`KernelInput`].
pub struct KernelOutput<'a> {
    /// x force.
    pub fx: &'a mut [f64],
    /// y force.
    pub fy: &'a mut [f64],
    /// torque about +z.
    pub torque: &'a mut [f64],
}

/// The force of one pair as the kernel adds it: (fx, fy) on i (j gets the opposite) and the
/// torques −`ti` on i and −`tj` on j (N, N m). Zero for a pair that does not touch.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairForce {
    /// x force on i, N.
    pub fx: f64,
    /// y force on i, N.
    pub fy: f64,
    /// ℓᵢ F_t, N m (the torque on i is its negative).
    pub ti: f64,
    /// ℓⱼ F_t, N m (the torque on j is its negative).
    pub tj: f64,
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
    /// Largest relative overlap. The kernels fill in only `ratio`; the bodies are looked up
    /// when they are needed (a step that stops on the overlap limit names them).
    pub max_overlap: OverlapExtreme,
    /// Cross pairs met without a precomputed force left to take (always 0 unless the caller's
    /// cross-pair buffer is short: a step reports it as an internal error, never drops the
    /// force silently).
    pub unmatched_cross_pairs: usize,
}

impl KernelStats {
    /// Combines the counters of two disjoint parts of one evaluation (`self` first). The result
    /// does not depend on how the evaluation was split.
    pub fn merge(self, later: KernelStats) -> KernelStats {
        KernelStats {
            pair_contacts: self.pair_contacts + later.pair_contacts,
            wall_contacts: self.wall_contacts + later.wall_contacts,
            unmatched_cross_pairs: self.unmatched_cross_pairs + later.unmatched_cross_pairs,
            max_overlap: if later.max_overlap.ratio > self.max_overlap.ratio {
                later.max_overlap
            } else {
                self.max_overlap
            },
        }
    }

    fn note_ratio(&mut self, ratio: f64) {
        if ratio > self.max_overlap.ratio {
            self.max_overlap = OverlapExtreme {
                ratio,
                ..OverlapExtreme::default()
            };
        }
    }
}

/// Geometry and force of one candidate pair ([physics §1.2 conventions](crate::physics)).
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

impl PairContact {
    /// The observer's view of this contact between particles `a` and `b` (indices).
    fn record(&self, s: &PairState, a: u32, b: u32) -> ContactRecord {
        ContactRecord {
            i: a,
            j: Body::Particle(b),
            point: [s.xi - self.li * self.nx, s.yi - self.li * self.ny],
            normal: [self.nx, self.ny],
            overlap: self.overlap,
            normal_velocity: self.normal_velocity,
            tangential_velocity: self.tangential_velocity,
            force: self.force,
        }
    }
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
        // i, j are relative to the input's offset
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
    pair_contact_with(s, |kin, _| law.force(kin))
}

/// [`pair_contact`] with the force computed by `force(kinematics, touching)`.
#[inline(always)]
fn pair_contact_with(
    s: &PairState,
    force: impl FnOnce(&ContactKinematics, bool) -> ContactForce,
) -> PairContact {
    relative_contact(&s.relative(), force)
}

/// What the contact of a pair depends on: j's state relative to i's, the radii, the reduced
/// mass and the species. Every path computes a contact from this, with the same operations.
#[derive(Clone, Copy)]
struct RelativeState {
    dx: f64,
    dy: f64,
    ri: f64,
    rj: f64,
    dvx: f64,
    dvy: f64,
    wi: f64,
    wj: f64,
    reduced_mass: f64,
    si: u16,
    sj: u16,
}

impl PairState {
    #[inline(always)]
    fn relative(&self) -> RelativeState {
        RelativeState {
            dx: self.xi - self.xj,
            dy: self.yi - self.yj,
            ri: self.ri,
            rj: self.rj,
            dvx: self.vxi - self.vxj,
            dvy: self.vyi - self.vyj,
            wi: self.wi,
            wj: self.wj,
            reduced_mass: self.reduced_mass,
            si: self.si,
            sj: self.sj,
        }
    }
}

/// The contact of a pair from its [`RelativeState`] (straight-line arithmetic: in a loop over
/// arrays of these, the compiler vectorises it without gathers).
#[inline(always)]
fn relative_contact(
    s: &RelativeState,
    force: impl FnOnce(&ContactKinematics, bool) -> ContactForce,
) -> PairContact {
    let (dx, dy) = (s.dx, s.dy);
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
    let (dvx, dvy) = (s.dvx, s.dvy);
    let normal_velocity = dvx * nx + dvy * ny;
    let tangential_velocity = -dvx * ny + dvy * nx - (li * s.wi + lj * s.wj);
    let force = force(
        &ContactKinematics {
            overlap,
            normal_velocity,
            tangential_velocity,
            reduced_mass: s.reduced_mass,
            species_i: s.si,
            species_j: s.sj,
            radius_i: s.ri,
            radius_j: s.rj,
        },
        touching,
    );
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
/// Every pair must have both particles in the input range (the observed path runs on one
/// range holding every particle). Geometry and sign conventions of [physics §1.2](crate::physics):
/// n̂ from j to i, t̂ = ẑ × n̂, lever arms ℓ = R − δ/2, slip v_t = (vᵢ − vⱼ)·t̂ − (ℓᵢωᵢ + ℓⱼωⱼ);
/// torques −ℓF_t on both bodies.
pub fn pair_forces<L: ContactLaw, O: ContactObserver>(
    law: &L,
    inp: &KernelInput<'_>,
    out: &mut KernelOutput<'_>,
    pairs: &PairInput<'_>,
    observer: &mut O,
    stats: &mut KernelStats,
) {
    pair_forces_by(inp, out, pairs, observer, stats, |_, kin, _| law.force(kin));
}

/// The loop of [`pair_forces`] and [`pair_forces_with_history`]: `force(k, kinematics,
/// touching)` gives the force of pair k (ignored when it does not touch).
#[inline(always)]
fn pair_forces_by<O: ContactObserver>(
    inp: &KernelInput<'_>,
    out: &mut KernelOutput<'_>,
    pairs: &PairInput<'_>,
    observer: &mut O,
    stats: &mut KernelStats,
    mut force: impl FnMut(usize, &ContactKinematics, bool) -> ContactForce,
) {
    let inp = inp.exact();
    let lo = inp.offset;
    for (k, &[a, b]) in pairs.pairs.iter().enumerate() {
        let (i, j) = (a as usize - lo, b as usize - lo);
        let s = PairState::gather(&inp, i, j, pairs.reduced_mass[k]);
        let c = pair_contact_with(&s, |kin, touching| force(k, kin, touching));
        if !c.touching {
            continue;
        }
        let f = c.force;
        let fx = f.normal * c.nx - f.tangential * c.ny;
        let fy = f.normal * c.ny + f.tangential * c.nx;
        out.fx[i] += fx;
        out.fy[i] += fy;
        out.torque[i] -= c.li * f.tangential;
        out.fx[j] -= fx;
        out.fy[j] -= fy;
        out.torque[j] -= c.lj * f.tangential;
        stats.pair_contacts += 1;
        stats.note_ratio(c.overlap * pairs.inv_min_radius[k]);
        if O::ENABLED {
            observer.contact(&c.record(&s, a, b));
        }
    }
}

/// One block's gathered pair states (structure of arrays).
struct Gathered {
    dx: [f64; BLOCK],
    dy: [f64; BLOCK],
    ri: [f64; BLOCK],
    rj: [f64; BLOCK],
    dvx: [f64; BLOCK],
    dvy: [f64; BLOCK],
    wi: [f64; BLOCK],
    wj: [f64; BLOCK],
    reduced_mass: [f64; BLOCK],
    si: [u16; BLOCK],
    sj: [u16; BLOCK],
    /// j lies in the input (false for a cross pair).
    inside: [bool; BLOCK],
}

impl Gathered {
    /// Stores pair `k`'s state.
    #[inline(always)]
    fn put(&mut self, k: usize, r: RelativeState) {
        self.dx[k] = r.dx;
        self.dy[k] = r.dy;
        self.ri[k] = r.ri;
        self.rj[k] = r.rj;
        self.dvx[k] = r.dvx;
        self.dvy[k] = r.dvy;
        self.wi[k] = r.wi;
        self.wj[k] = r.wj;
        self.reduced_mass[k] = r.reduced_mass;
        self.si[k] = r.si;
        self.sj[k] = r.sj;
    }

    /// Pair `k`'s state.
    #[inline(always)]
    fn get(&self, k: usize) -> RelativeState {
        RelativeState {
            dx: self.dx[k],
            dy: self.dy[k],
            ri: self.ri[k],
            rj: self.rj[k],
            dvx: self.dvx[k],
            dvy: self.dvy[k],
            wi: self.wi[k],
            wj: self.wj[k],
            reduced_mass: self.reduced_mass[k],
            si: self.si[k],
            sj: self.sj[k],
        }
    }
}

/// One block's computed forces (structure of arrays, zero for pairs that do not touch).
struct Block {
    gathered: Gathered,
    fx: [f64; BLOCK],
    fy: [f64; BLOCK],
    ti: [f64; BLOCK],
    tj: [f64; BLOCK],
    ratio: [f64; BLOCK],
}

impl Block {
    fn new() -> Self {
        let z = [0.0; BLOCK];
        Self {
            gathered: Gathered {
                dx: z,
                dy: z,
                ri: z,
                rj: z,
                dvx: z,
                dvy: z,
                wi: z,
                wj: z,
                reduced_mass: z,
                si: [0; BLOCK],
                sj: [0; BLOCK],
                inside: [false; BLOCK],
            },
            fx: z,
            fy: z,
            ti: z,
            tj: z,
            ratio: z,
        }
    }

    /// Forces of `pairs` (at most [`BLOCK`]) into the block's arrays; returns the number of
    /// touching pairs and the largest overlap ratio. A pair whose j lies beyond the input is
    /// skipped (zero, not counted). Two loops: a scalar gather of each pair's relative state
    /// into arrays (clamped indices, so no bounds check is left), then the contacts, branch-free
    /// over those arrays, which the compiler vectorises on every SIMD path (a single loop with
    /// the gathers inside stays scalar on AVX2, where the cost model rejects gathers).
    #[inline(always)]
    fn compute<L: ContactLaw>(
        &mut self,
        law: &L,
        inp: &KernelInput<'_>,
        pairs: &PairInput<'_>,
    ) -> (usize, f64) {
        let len = pairs.pairs.len();
        let (pp, mr, ir) = (pairs.pairs, pairs.reduced_mass, pairs.inv_min_radius);
        assert!(len <= BLOCK && mr.len() == len && ir.len() == len);
        let n = inp.x.len();
        if n == 0 {
            return (0, 0.0);
        }
        let (lo, last) = (inp.offset, n - 1);
        // 1. gather: each pair's relative state into arrays (scalar loads, no arithmetic but
        //    the differences)
        let g = &mut self.gathered;
        for k in 0..len {
            let [a, b] = pp[k];
            let (i, j) = ((a as usize).wrapping_sub(lo), (b as usize).wrapping_sub(lo));
            g.inside[k] = j < n;
            // in valid input i < n, and j < n except for cross pairs; clamping proves the
            // bounds to the compiler
            let (i, j) = (i.min(last), j.min(last));
            g.put(k, PairState::gather(inp, i, j, mr[k]).relative());
        }
        // 2. the contacts: straight-line arithmetic over the arrays, vectorised on every SIMD
        //    path. A pair that does not touch (or is a cross pair) is zeroed with a bit mask,
        //    not a select: a select would become a branch around the square root and the
        //    division, and the loop would stay scalar.
        let g = &self.gathered;
        let mut touching = 0usize;
        // one index over the gathered arrays, `ir` and the five outputs: clearer than a zip
        #[allow(clippy::needless_range_loop)]
        for k in 0..len {
            let c = relative_contact(&g.get(k), |kin, _| law.force(kin));
            let f = c.force;
            let on = c.touching & g.inside[k];
            // all ones when on, else zero: x & mask is x or +0.0
            let mask = (on as u64).wrapping_neg();
            let keep = |x: f64| f64::from_bits(x.to_bits() & mask);
            self.fx[k] = keep(f.normal * c.nx - f.tangential * c.ny);
            self.fy[k] = keep(f.normal * c.ny + f.tangential * c.nx);
            self.ti[k] = keep(c.li * f.tangential);
            self.tj[k] = keep(c.lj * f.tangential);
            self.ratio[k] = keep(c.overlap * ir[k]);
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

/// The hot path: the same forces as [`pair_forces`] (bit for bit), computed a block at a time
/// and added in pair order.
///
/// Every pair's i must lie in the input range. A pair whose j lies beyond it is a cross pair:
/// its force is taken, in list order, from `cross` (which advances), and only its i side is
/// added. Only `stats.max_overlap.ratio` is set; see [`locate_extreme`] for the bodies.
#[inline(always)]
pub fn pair_forces_blocked<L: ContactLaw>(
    law: &L,
    inp: &KernelInput<'_>,
    out: &mut KernelOutput<'_>,
    pairs: &PairInput<'_>,
    cross: &mut &[PairForce],
    stats: &mut KernelStats,
) {
    let inp = inp.exact();
    let n = inp.x.len();
    let (fx, fy, tq) = (&mut out.fx[..n], &mut out.fy[..n], &mut out.torque[..n]);
    let lo = inp.offset;
    let count = pairs.pairs.len();
    let mut block = Block::new();
    let mut start = 0;
    while start < count {
        let len = BLOCK.min(count - start);
        let chunk = pairs.slice(start..start + len);
        let (touching, ratio) = block.compute(law, &inp, &chunk);
        stats.pair_contacts += touching;
        stats.note_ratio(ratio);
        for (k, &[a, b]) in chunk.pairs.iter().enumerate() {
            let (i, j) = (a as usize - lo, (b as usize).wrapping_sub(lo));
            if j < n {
                fx[j] -= block.fx[k];
                fy[j] -= block.fy[k];
                tq[j] -= block.tj[k];
                fx[i] += block.fx[k];
                fy[i] += block.fy[k];
                tq[i] -= block.ti[k];
            } else if let Some((f, rest)) = cross.split_first() {
                fx[i] += f.fx;
                fy[i] += f.fy;
                tq[i] -= f.ti;
                *cross = rest;
            } else {
                stats.unmatched_cross_pairs += 1;
            }
        }
        start += len;
    }
}

/// Forces of the pairs `selection` (indices into `pairs`, increasing) computed from an input
/// that holds both particles of each, written to `forces` in selection order (for the cross
/// pairs of a threaded step). Counts and overlap ratios go to `stats`.
pub fn pair_forces_selected<L: ContactLaw>(
    law: &L,
    inp: &KernelInput<'_>,
    pairs: &PairInput<'_>,
    selection: &[u32],
    forces: &mut Vec<PairForce>,
    stats: &mut KernelStats,
) {
    let inp = inp.exact();
    forces.clear();
    let mut block = Block::new();
    let (mut sp, mut mr, mut ir) = ([[0u32; 2]; BLOCK], [0.0; BLOCK], [0.0; BLOCK]);
    for chunk in selection.chunks(BLOCK) {
        for (k, &p) in chunk.iter().enumerate() {
            let p = p as usize;
            sp[k] = pairs.pairs[p];
            mr[k] = pairs.reduced_mass[p];
            ir[k] = pairs.inv_min_radius[p];
        }
        let len = chunk.len();
        let gathered = PairInput {
            pairs: &sp[..len],
            reduced_mass: &mr[..len],
            inv_min_radius: &ir[..len],
        };
        let (touching, ratio) = block.compute(law, &inp, &gathered);
        stats.pair_contacts += touching;
        stats.note_ratio(ratio);
        forces.extend((0..len).map(|k| PairForce {
            fx: block.fx[k],
            fy: block.fy[k],
            ti: block.ti[k],
            tj: block.tj[k],
        }));
    }
}

/// Adds the j sides of cross pairs whose j lies in the output range (particles from
/// `offset`): `j_index[k]` is the j of `forces[k]`, in list order.
#[inline(always)]
pub fn add_j_sides(
    offset: usize,
    out: &mut KernelOutput<'_>,
    j_index: impl Iterator<Item = usize>,
    forces: impl Iterator<Item = PairForce>,
) {
    for (j, f) in j_index.zip(forces) {
        let j = j - offset;
        out.fx[j] -= f.fx;
        out.fy[j] -= f.fy;
        out.torque[j] -= f.tj;
    }
}

/// Reports to `observer` the touching contacts among the pairs `selection` (indices into
/// `pairs`), computed exactly as the kernels compute them, without adding any force. `inp`
/// must hold both particles of each pair.
pub fn observe_pairs<L: ContactLaw, O: ContactObserver>(
    law: &L,
    inp: &KernelInput<'_>,
    pairs: &PairInput<'_>,
    selection: &[u32],
    observer: &mut O,
) {
    let inp = inp.exact();
    for &q in selection {
        let q = q as usize;
        let [a, b] = pairs.pairs[q];
        let (i, j) = (a as usize - inp.offset, b as usize - inp.offset);
        let s = PairState::gather(&inp, i, j, pairs.reduced_mass[q]);
        let c = pair_contact(law, &s);
        if c.touching {
            observer.contact(&c.record(&s, a, b));
        }
    }
}

/// Reports to `observer` the touching wall contacts of `candidates`, computed exactly as
/// [`wall_forces`] computes them, without adding any force.
pub fn observe_walls<L: ContactLaw, O: ContactObserver>(
    law: &L,
    inp: &KernelInput<'_>,
    walls: &[Wall],
    candidates: &[WallCandidate],
    observer: &mut O,
) {
    for c in candidates {
        if let Some(record) = wall_contact(law, inp, walls, c) {
            observer.contact(&record.0);
        }
    }
}

/// The contact of a wall candidate, if touching: its record and the lever arm ℓᵢ.
#[inline(always)]
fn wall_contact<L: ContactLaw>(
    law: &L,
    inp: &KernelInput<'_>,
    walls: &[Wall],
    c: &WallCandidate,
) -> Option<(ContactRecord, f64)> {
    wall_contact_with(inp, walls, c, |kin| law.force(kin))
}

/// [`wall_contact`] with the force of a touching contact computed by `force`.
#[inline(always)]
fn wall_contact_with(
    inp: &KernelInput<'_>,
    walls: &[Wall],
    c: &WallCandidate,
    force: impl FnOnce(&ContactKinematics) -> ContactForce,
) -> Option<(ContactRecord, f64)> {
    let i = c.particle as usize - inp.offset;
    let wall = &walls[c.wall as usize];
    let ri = inp.radius[i];
    let overlap = ri - wall.signed_distance(inp.x[i], inp.y[i]);
    if overlap <= 0.0 {
        return None;
    }
    let (nx, ny) = (wall.normal.x, wall.normal.y);
    let li = ri - 0.5 * overlap;
    // relative to the wall (exactly the particle's velocity for a wall at rest)
    let vx = inp.vx[i] - wall.velocity.x;
    let vy = inp.vy[i] - wall.velocity.y;
    let normal_velocity = vx * nx + vy * ny;
    let tangential_velocity = -vx * ny + vy * nx - li * inp.omega[i];
    let kin = ContactKinematics {
        overlap,
        normal_velocity,
        tangential_velocity,
        reduced_mass: 1.0 / inp.inv_mass[i],
        species_i: inp.species[i],
        species_j: crate::law::WALL_SPECIES,
        radius_i: ri,
        radius_j: f64::INFINITY,
    };
    let force = force(&kin);
    Some((
        ContactRecord {
            i: c.particle,
            j: Body::Wall(c.wall),
            point: [inp.x[i] - li * nx, inp.y[i] - li * ny],
            normal: [nx, ny],
            overlap,
            normal_velocity,
            tangential_velocity,
            force,
        },
        li,
    ))
}

/// Finds the contact whose overlap ratio equals `ratio` (the maximum an evaluation reported),
/// with the same arithmetic: the first touching pair in list order, else the first wall
/// candidate. `inp` must hold every particle. For error messages.
pub fn locate_extreme<L: ContactLaw>(
    law: &L,
    inp: &KernelInput<'_>,
    pairs: &PairInput<'_>,
    walls: &[Wall],
    candidates: &[WallCandidate],
    ratio: f64,
) -> Option<OverlapExtreme> {
    let inp = inp.exact();
    let pair = pairs.pairs.iter().enumerate().find_map(|(k, &[a, b])| {
        let (i, j) = (a as usize - inp.offset, b as usize - inp.offset);
        let s = PairState::gather(&inp, i, j, pairs.reduced_mass[k]);
        let c = pair_contact(law, &s);
        (c.touching && c.overlap * pairs.inv_min_radius[k] == ratio).then_some(OverlapExtreme {
            ratio,
            overlap: c.overlap,
            i: a,
            j: Some(Body::Particle(b)),
        })
    });
    pair.or_else(|| {
        candidates.iter().find_map(|c| {
            let i = c.particle as usize - inp.offset;
            let ri = inp.radius[i];
            let overlap = ri - walls[c.wall as usize].signed_distance(inp.x[i], inp.y[i]);
            (overlap > 0.0 && overlap / ri == ratio).then_some(OverlapExtreme {
                ratio,
                overlap,
                i: c.particle,
                j: Some(Body::Wall(c.wall)),
            })
        })
    })
}

/// Adds the forces of touching particle–wall candidates to `out` (walls are immobile, of
/// infinite mass; the reduced mass is the particle's). Every candidate's particle must lie in
/// the input range.
#[inline(always)]
pub fn wall_forces<L: ContactLaw, O: ContactObserver>(
    law: &L,
    inp: &KernelInput<'_>,
    out: &mut KernelOutput<'_>,
    walls: &[Wall],
    candidates: &[WallCandidate],
    observer: &mut O,
    stats: &mut KernelStats,
) {
    wall_forces_by(inp, out, walls, candidates, observer, stats, |_, kin| {
        kin.map_or_else(ContactForce::default, |kin| law.force(kin))
    });
}

/// The loop of [`wall_forces`] and [`wall_forces_with_history`]: `force(k, Some(kinematics))`
/// gives the force of touching candidate k; `force(k, None)` tells that k does not touch.
#[inline(always)]
fn wall_forces_by<O: ContactObserver>(
    inp: &KernelInput<'_>,
    out: &mut KernelOutput<'_>,
    walls: &[Wall],
    candidates: &[WallCandidate],
    observer: &mut O,
    stats: &mut KernelStats,
    mut force: impl FnMut(usize, Option<&ContactKinematics>) -> ContactForce,
) {
    for (k, c) in candidates.iter().enumerate() {
        let Some((record, li)) = wall_contact_with(inp, walls, c, |kin| force(k, Some(kin))) else {
            force(k, None);
            continue;
        };
        let i = c.particle as usize - inp.offset;
        let [fx, fy] = record.force_on_i();
        out.fx[i] += fx;
        out.fy[i] += fy;
        out.torque[i] -= li * record.force.tangential;
        stats.wall_contacts += 1;
        stats.note_ratio(record.overlap / inp.radius[i]);
        if O::ENABLED {
            observer.contact(&record);
        }
    }
}

/// The pair forces of a law with per-contact history, pair by pair: `history[k]` belongs to
/// pair k; a touching pair advances it over `dt` (s), a pair that does not touch resets it.
/// Every pair must have both particles in the input range. Forces, torques, counters and
/// observer records as in [`pair_forces`].
#[allow(clippy::too_many_arguments)]
pub fn pair_forces_with_history<L: ContactLaw, O: ContactObserver>(
    law: &L,
    inp: &KernelInput<'_>,
    out: &mut KernelOutput<'_>,
    pairs: &PairInput<'_>,
    history: &mut [L::History],
    dt: f64,
    observer: &mut O,
    stats: &mut KernelStats,
) {
    assert_eq!(
        history.len(),
        pairs.pairs.len(),
        "one history value per pair"
    );
    pair_forces_by(inp, out, pairs, observer, stats, |k, kin, touching| {
        let h = &mut history[k];
        if touching {
            law.force_with_history(kin, h, dt)
        } else {
            *h = L::History::default();
            ContactForce::default()
        }
    });
}

/// The wall forces of a law with per-contact history: `history[k]` belongs to candidate k
/// (advanced over `dt` while touching, reset otherwise). As [`wall_forces`] otherwise.
#[allow(clippy::too_many_arguments)]
pub fn wall_forces_with_history<L: ContactLaw, O: ContactObserver>(
    law: &L,
    inp: &KernelInput<'_>,
    out: &mut KernelOutput<'_>,
    walls: &[Wall],
    candidates: &[WallCandidate],
    history: &mut [L::History],
    dt: f64,
    observer: &mut O,
    stats: &mut KernelStats,
) {
    assert_eq!(
        history.len(),
        candidates.len(),
        "one history value per candidate"
    );
    wall_forces_by(inp, out, walls, candidates, observer, stats, |k, kin| {
        let h = &mut history[k];
        match kin {
            Some(kin) => law.force_with_history(kin, h, dt),
            None => {
                *h = L::History::default();
                ContactForce::default()
            }
        }
    });
}

//! Time integration: velocity Verlet (kick–drift–kick) for translation and rotation.
//!
//! The step is done per particle range (see [`crate::parallel`]) in two halves:
//!
//! * **drift** (`drift_span`, `drift_one`): half kick v½ = v + ½Δt F/m (ω likewise, in
//!   place), drift x += Δt v½, the predicted velocity v½ + ½Δt F/m if that integrator is
//!   used, and the start of the new force: F = m g − drag·m·v_force, τ = −drag·I·ω_force;
//! * **kick** (`kick_span`), once the particle's forces are complete: v = v½ + ½Δt F/m.
//!   It also tells whether the *next* drift will move the particle beyond the neighbour
//!   list's limit (the same arithmetic), so the next step knows in advance whether it must
//!   rebuild the list.
//!
//! The arithmetic is exactly that of the textbook in-place form, so results do not depend on
//! how the particles are split or in which order the spans are done.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::parallel::SplitAt;

/// Integration scheme ([physics §3](crate::physics)).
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

/// The mutable state of one range of particles (slices relative to the range start).
pub(crate) struct RangeState<'a> {
    pub x: &'a mut [f64],
    pub y: &'a mut [f64],
    pub vx: &'a mut [f64],
    pub vy: &'a mut [f64],
    pub omega: &'a mut [f64],
    pub fx: &'a mut [f64],
    pub fy: &'a mut [f64],
    pub torque: &'a mut [f64],
    /// Predicted velocities (x, y, ω) for [`Integrator::PredictedVelocity`].
    pub predicted: Option<[&'a mut [f64]; 3]>,
}

impl SplitAt for RangeState<'_> {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (x0, x1) = self.x.split_at_mut(mid);
        let (y0, y1) = self.y.split_at_mut(mid);
        let (vx0, vx1) = self.vx.split_at_mut(mid);
        let (vy0, vy1) = self.vy.split_at_mut(mid);
        let (w0, w1) = self.omega.split_at_mut(mid);
        let (fx0, fx1) = self.fx.split_at_mut(mid);
        let (fy0, fy1) = self.fy.split_at_mut(mid);
        let (t0, t1) = self.torque.split_at_mut(mid);
        let (p0, p1) = self.predicted.split_at(mid);
        (
            RangeState {
                x: x0,
                y: y0,
                vx: vx0,
                vy: vy0,
                omega: w0,
                fx: fx0,
                fy: fy0,
                torque: t0,
                predicted: p0,
            },
            RangeState {
                x: x1,
                y: y1,
                vx: vx1,
                vy: vy1,
                omega: w1,
                fx: fx1,
                fy: fy1,
                torque: t1,
                predicted: p1,
            },
        )
    }
}

/// Constant per-particle data and step parameters (slices relative to the range start).
#[derive(Clone, Copy)]
pub(crate) struct RangeConst<'a> {
    pub mass: &'a [f64],
    pub inv_mass: &'a [f64],
    pub inertia: &'a [f64],
    pub inv_inertia: &'a [f64],
    /// Immobile particles: the store's `fixed`, or fixed-or-asleep when far-field sleeping
    /// is on.
    pub immobile: &'a [bool],
    /// Neighbour-list reference positions (empty when the list has none for this store).
    pub reference_x: &'a [f64],
    pub reference_y: &'a [f64],
    /// Squared displacement that forces a rebuild, m².
    pub limit_sq: f64,
    pub dt: f64,
    pub gravity: Vector2<f64>,
    /// Per-particle body acceleration added to gravity, m/s² (empty when off).
    pub body_acceleration_x: &'a [f64],
    pub body_acceleration_y: &'a [f64],
    pub drag: f64,
}

impl<'a> RangeConst<'a> {
    /// The same data for the particles `start..end` of this one.
    pub fn slice(&self, start: usize, end: usize) -> RangeConst<'a> {
        let refs = |r: &'a [f64]| if r.is_empty() { r } else { &r[start..end] };
        RangeConst {
            mass: &self.mass[start..end],
            inv_mass: &self.inv_mass[start..end],
            inertia: &self.inertia[start..end],
            inv_inertia: &self.inv_inertia[start..end],
            immobile: &self.immobile[start..end],
            reference_x: refs(self.reference_x),
            reference_y: refs(self.reference_y),
            body_acceleration_x: refs(self.body_acceleration_x),
            body_acceleration_y: refs(self.body_acceleration_y),
            ..*self
        }
    }
}

/// New state of one particle after its drift.
struct Drifted {
    x: f64,
    y: f64,
    vx: f64,
    vy: f64,
    w: f64,
    px: f64,
    py: f64,
    pw: f64,
    fx: f64,
    fy: f64,
    tq: f64,
}

/// Per-particle constants a drift reads.
#[derive(Clone, Copy)]
struct DriftBody {
    fixed: bool,
    mass: f64,
    inv_mass: f64,
    inertia: f64,
    inv_inertia: f64,
    /// Gravity plus the body acceleration, m/s².
    gravity: Vector2<f64>,
}

impl DriftBody {
    #[inline(always)]
    fn of(c: &RangeConst<'_>, k: usize) -> Self {
        DriftBody {
            fixed: c.immobile[k],
            mass: c.mass[k],
            inv_mass: c.inv_mass[k],
            inertia: c.inertia[k],
            inv_inertia: c.inv_inertia[k],
            gravity: gravity_of(c, k),
        }
    }
}

/// The acceleration of the field on particle k: gravity, plus its body acceleration if set.
#[inline(always)]
fn gravity_of(c: &RangeConst<'_>, k: usize) -> Vector2<f64> {
    if c.body_acceleration_x.is_empty() {
        c.gravity
    } else {
        Vector2::new(
            c.gravity.x + c.body_acceleration_x[k],
            c.gravity.y + c.body_acceleration_y[k],
        )
    }
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn drifted(
    c: &RangeConst<'_>,
    body: DriftBody,
    x: f64,
    y: f64,
    vx: f64,
    vy: f64,
    w: f64,
    fx: f64,
    fy: f64,
    tq: f64,
) -> Drifted {
    let half = 0.5 * c.dt;
    let moving = !body.fixed;
    let (im, ii, m) = (body.inv_mass, body.inv_inertia, body.mass);
    let hx = if moving { vx + half * fx * im } else { vx };
    let hy = if moving { vy + half * fy * im } else { vy };
    let hw = if moving { w + half * tq * ii } else { w };
    let px = if moving { hx + half * fx * im } else { hx };
    let py = if moving { hy + half * fy * im } else { hy };
    let pw = if moving { hw + half * tq * ii } else { hw };
    Drifted {
        x: if moving { x + c.dt * hx } else { x },
        y: if moving { y + c.dt * hy } else { y },
        vx: hx,
        vy: hy,
        w: hw,
        px,
        py,
        pw,
        fx: m * body.gravity.x,
        fy: m * body.gravity.y,
        tq: 0.0,
    }
}

/// Adds the global drag to a particle's new force: −drag·m·v, −drag·I·ω, with the velocity
/// the forces are computed with (predicted or half-step).
#[inline(always)]
fn with_drag(c: &RangeConst<'_>, body: DriftBody, d: &mut Drifted, predicted: bool) {
    let v = if predicted {
        [d.px, d.py, d.pw]
    } else {
        [d.vx, d.vy, d.w]
    };
    d.fx -= c.drag * body.mass * v[0];
    d.fy -= c.drag * body.mass * v[1];
    d.tq -= c.drag * body.inertia * v[2];
}

/// Drift of the particles `start..end` of the range, except those with `skip[k]` (when
/// given). Returns whether a drifted particle moved beyond the neighbour-list limit from its
/// reference position (always true when there are no references).
#[inline(always)]
pub(crate) fn drift_span(
    s: &mut RangeState<'_>,
    c: &RangeConst<'_>,
    start: usize,
    end: usize,
    skip: Option<&[bool]>,
) -> bool {
    let c = c.slice(start, end);
    if c.body_acceleration_x.is_empty() {
        drift_variant::<false>(s, &c, start, end, skip);
    } else {
        drift_variant::<true>(s, &c, start, end, skip);
    }
    let len = end - start;
    if c.reference_x.len() != len {
        return true;
    }
    let (x, y) = (&s.x[start..end], &s.y[start..end]);
    let (rx, ry) = (&c.reference_x[..len], &c.reference_y[..len]);
    let mut exceeded = false;
    for k in 0..len {
        let (dx, dy) = (x[k] - rx[k], y[k] - ry[k]);
        // NaN counts as exceeded (the guard reports it after the step)
        exceeded |= beyond(dx * dx + dy * dy, c.limit_sq);
    }
    exceeded
}

/// [`drift_loop`]'s variant for these flags (`FIELD`: a body acceleration is set).
#[inline(always)]
fn drift_variant<const FIELD: bool>(
    s: &mut RangeState<'_>,
    c: &RangeConst<'_>,
    start: usize,
    end: usize,
    skip: Option<&[bool]>,
) {
    let predicted = s.predicted.is_some();
    match (skip, predicted, c.drag > 0.0) {
        (None, false, false) => drift_loop::<false, false, false, FIELD>(s, c, start, end, &[]),
        (Some(m), false, false) => drift_loop::<true, false, false, FIELD>(s, c, start, end, m),
        (None, true, _) => drift_loop::<false, true, true, FIELD>(s, c, start, end, &[]),
        (Some(m), true, _) => drift_loop::<true, true, true, FIELD>(s, c, start, end, m),
        (None, false, true) => drift_loop::<false, false, true, FIELD>(s, c, start, end, &[]),
        (Some(m), false, true) => drift_loop::<true, false, true, FIELD>(s, c, start, end, m),
    }
}

/// The loop of [`drift_span`], monomorphised so that each variant is branch-free (and
/// vectorises): `MASKED` honours `skip`, `PREDICTED` writes predicted velocities, `DRAG`
/// adds the global drag, `FIELD` the body acceleration. `c` is already cut to the span.
#[inline(always)]
fn drift_loop<const MASKED: bool, const PREDICTED: bool, const DRAG: bool, const FIELD: bool>(
    s: &mut RangeState<'_>,
    c: &RangeConst<'_>,
    start: usize,
    end: usize,
    skip: &[bool],
) {
    let len = end - start;
    let (bax, bay) = if FIELD {
        (&c.body_acceleration_x[..len], &c.body_acceleration_y[..len])
    } else {
        (&[][..], &[][..])
    };
    let (x, y) = (&mut s.x[start..end], &mut s.y[start..end]);
    let (vx, vy, w) = (
        &mut s.vx[start..end],
        &mut s.vy[start..end],
        &mut s.omega[start..end],
    );
    let (fx, fy, tq) = (
        &mut s.fx[start..end],
        &mut s.fy[start..end],
        &mut s.torque[start..end],
    );
    let skip = if MASKED { &skip[start..end] } else { &[][..] };
    let x = &mut x[..len];
    let mut scratch = [[0.0; 0]; 3];
    let [px, py, pw] = match s.predicted.as_mut() {
        Some([a, b, d]) if PREDICTED => {
            [&mut a[start..end], &mut b[start..end], &mut d[start..end]]
        }
        _ => {
            let [a, b, d] = &mut scratch;
            [&mut a[..], &mut b[..], &mut d[..]]
        }
    };
    let (px, py, pw) = if PREDICTED {
        (&mut px[..len], &mut py[..len], &mut pw[..len])
    } else {
        (px, py, pw)
    };
    let (y, vx, vy, w, fx, fy, tq) = (
        &mut y[..len],
        &mut vx[..len],
        &mut vy[..len],
        &mut w[..len],
        &mut fx[..len],
        &mut fy[..len],
        &mut tq[..len],
    );
    let (fixed, mass, inv_mass, inertia, inv_inertia) = (
        &c.immobile[..len],
        &c.mass[..len],
        &c.inv_mass[..len],
        &c.inertia[..len],
        &c.inv_inertia[..len],
    );
    for k in 0..len {
        let keep = MASKED && skip[k];
        let body = DriftBody {
            fixed: fixed[k],
            mass: mass[k],
            inv_mass: inv_mass[k],
            inertia: inertia[k],
            inv_inertia: inv_inertia[k],
            gravity: if FIELD {
                Vector2::new(c.gravity.x + bax[k], c.gravity.y + bay[k])
            } else {
                c.gravity
            },
        };
        let mut d = drifted(c, body, x[k], y[k], vx[k], vy[k], w[k], fx[k], fy[k], tq[k]);
        if DRAG {
            with_drag(c, body, &mut d, PREDICTED);
        }
        if PREDICTED {
            px[k] = if keep { px[k] } else { d.px };
            py[k] = if keep { py[k] } else { d.py };
            pw[k] = if keep { pw[k] } else { d.pw };
        }
        x[k] = if keep { x[k] } else { d.x };
        y[k] = if keep { y[k] } else { d.y };
        vx[k] = if keep { vx[k] } else { d.vx };
        vy[k] = if keep { vy[k] } else { d.vy };
        w[k] = if keep { w[k] } else { d.w };
        fx[k] = if keep { fx[k] } else { d.fx };
        fy[k] = if keep { fy[k] } else { d.fy };
        tq[k] = if keep { tq[k] } else { d.tq };
    }
}

/// Drift of one particle `k` of the range (the same arithmetic as [`drift_span`]).
#[inline(always)]
pub(crate) fn drift_one(s: &mut RangeState<'_>, c: &RangeConst<'_>, k: usize) {
    let body = DriftBody::of(c, k);
    let mut d = drifted(
        c,
        body,
        s.x[k],
        s.y[k],
        s.vx[k],
        s.vy[k],
        s.omega[k],
        s.fx[k],
        s.fy[k],
        s.torque[k],
    );
    if let Some([px, py, pw]) = s.predicted.as_mut() {
        if c.drag > 0.0 {
            with_drag(c, body, &mut d, true);
        }
        (px[k], py[k], pw[k]) = (d.px, d.py, d.pw);
    } else if c.drag > 0.0 {
        with_drag(c, body, &mut d, false);
    }
    (s.x[k], s.y[k]) = (d.x, d.y);
    (s.vx[k], s.vy[k], s.omega[k]) = (d.vx, d.vy, d.w);
    (s.fx[k], s.fy[k], s.torque[k]) = (d.fx, d.fy, d.tq);
}

/// Starts the forces of the particles of a range from gravity and drag without moving them
/// (for an evaluation at the current state).
#[inline(always)]
pub(crate) fn start_forces(s: &mut RangeState<'_>, c: &RangeConst<'_>) {
    for k in 0..s.x.len() {
        let (m, i) = (c.mass[k], c.inertia[k]);
        let g = gravity_of(c, k);
        s.fx[k] = m * g.x;
        s.fy[k] = m * g.y;
        s.torque[k] = 0.0;
        if c.drag > 0.0 {
            s.fx[k] -= c.drag * m * s.vx[k];
            s.fy[k] -= c.drag * m * s.vy[k];
            s.torque[k] -= c.drag * i * s.omega[k];
        }
    }
}

/// A squared displacement beyond the rebuild limit; NaN counts as beyond.
#[inline(always)]
fn beyond(d2: f64, limit_sq: f64) -> bool {
    d2 > limit_sq || d2.is_nan()
}

/// What a kick found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct KickReport {
    /// Some particle's next drift will move it beyond the neighbour-list limit.
    pub next_exceeds: bool,
    /// Some velocity or force is NaN or infinite.
    pub non_finite: bool,
}

impl KickReport {
    pub fn merge(self, o: KickReport) -> KickReport {
        KickReport {
            next_exceeds: self.next_exceeds | o.next_exceeds,
            non_finite: self.non_finite | o.non_finite,
        }
    }
}

/// Second half kick of the particles `start..end` of the range: v = v½ + ½Δt F/m, ω likewise.
#[inline(always)]
pub(crate) fn kick_span(
    s: &mut RangeState<'_>,
    c: &RangeConst<'_>,
    start: usize,
    end: usize,
) -> KickReport {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    let non_finite = |v: f64| ((v.to_bits() & EXPONENT) == EXPONENT) as u64;
    let len = end - start;
    let c = c.slice(start, end);
    let half = 0.5 * c.dt;
    let (x, y) = (&s.x[start..end], &s.y[start..end]);
    let (vx, vy, w) = (
        &mut s.vx[start..end],
        &mut s.vy[start..end],
        &mut s.omega[start..end],
    );
    let (fx, fy, tq) = (&s.fx[start..end], &s.fy[start..end], &s.torque[start..end]);
    let have_reference = c.reference_x.len() == len;
    let (rx, ry) = if have_reference {
        (&c.reference_x[..len], &c.reference_y[..len])
    } else {
        (&x[..len], &y[..len])
    };
    let (rx, ry) = (&rx[..len], &ry[..len]);
    let (fixed, inv_mass, inv_inertia) = (
        &c.immobile[..len],
        &c.inv_mass[..len],
        &c.inv_inertia[..len],
    );
    let (vy, w, fx, fy, tq, x, y) = (
        &mut vy[..len],
        &mut w[..len],
        &fx[..len],
        &fy[..len],
        &tq[..len],
        &x[..len],
        &y[..len],
    );
    let (mut bad, mut exceeds) = (0u64, false);
    for k in 0..len {
        let moving = !fixed[k];
        let (im, ii) = (inv_mass[k], inv_inertia[k]);
        let ux = if moving {
            vx[k] + half * fx[k] * im
        } else {
            vx[k]
        };
        let uy = if moving {
            vy[k] + half * fy[k] * im
        } else {
            vy[k]
        };
        let uw = if moving {
            w[k] + half * tq[k] * ii
        } else {
            w[k]
        };
        (vx[k], vy[k], w[k]) = (ux, uy, uw);
        bad |= non_finite(ux)
            | non_finite(uy)
            | non_finite(uw)
            | non_finite(fx[k])
            | non_finite(fy[k])
            | non_finite(tq[k]);
        // where the next drift will put the particle (its arithmetic, see `drifted`)
        let nx = if moving {
            x[k] + c.dt * (ux + half * fx[k] * im)
        } else {
            x[k]
        };
        let ny = if moving {
            y[k] + c.dt * (uy + half * fy[k] * im)
        } else {
            y[k]
        };
        let (dx, dy) = (nx - rx[k], ny - ry[k]);
        exceeds |= beyond(dx * dx + dy * dy, c.limit_sq);
    }
    KickReport {
        next_exceeds: exceeds || !have_reference,
        non_finite: bad != 0,
    }
}

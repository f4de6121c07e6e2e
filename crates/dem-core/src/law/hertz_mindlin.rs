//! Hertz–Mindlin: a nonlinear elastic contact with a no-slip tangential spring, in the
//! parametrisation of EDEM and LIGGGHTS (`model hertz`, Tsuji-type damping):
//!
//! ```text
//! E* = E / (2(1 − ν²)),  G* = G / (2(2 − ν)),  G = E / (2(1 + ν))   (one material, walls too)
//! R* = RᵢRⱼ/(Rᵢ + Rⱼ) (Rᵢ at a wall),  m* = reduced mass
//! S_n = 2E*√(R*δ),  S_t = 8G*√(R*δ),  β = ln e / √(ln²e + π²)   (β ≤ 0)
//! F_n = (4/3) E* √R* δ^{3/2} − γ_n v_n,          γ_n = −2√(5/6) β √(S_n m*)
//! ξ ← ξ + v_t Δt                                 (tangential spring, reset when the contact opens)
//! F_t* = −S_t ξ − γ_t v_t,                       γ_t = −2√(5/6) β √(S_t m*)
//! F_t  = F_t* if |F_t*| ≤ μ|F_n|, else μ|F_n| sgn(F_t*) with ξ = −F_t/S_t (sliding)
//! ```
//!
//! The contact is that of spheres whose centres move in the plane (the usual reading of a
//! Hertz law in a 2D DEM): masses and radii are the particle store's. The dashpot acts on
//! approach and separation and the normal force is not clipped (LIGGGHTS's default), so it
//! turns slightly tensile at the end of a strongly damped contact.
//!
//! Because γ_n grows as δ^{1/4}, the head-on collision has a speed-independent restitution
//! (scale δ by δ₀ = (15 m* v² / (16 E* √R*))^{2/5} and t by δ₀/v: the dimensionless equation
//! x'' = −(5/4) x^{3/2} − D x^{1/4} x', D = −2√(5/6) β √(15/8), holds no speed, mass or
//! radius). [`ContactLaw::pair_scales`] reports the restitution of that equation, integrated
//! numerically: it is the nominal `e` of the parametrisation to within 1e-5 (checked at
//! e = 0.1, 0.3, 0.6 and 0.9). The contact duration is 2.9432 δ₀/v when undamped and scales
//! as v^{-1/5}.

use std::cell::Cell;

use serde::{Deserialize, Serialize};

use super::{ContactForce, ContactKinematics, ContactLaw, PairInertia, PairScales};
use crate::error::DemError;
use crate::law::{TangentialSpring, MAX_LAW_PARAMETER};

/// Hertz–Mindlin with no-slip tangential spring and Tsuji-type damping, one material.
/// Missing fields in a serialized form take the values of [`HertzMindlinLaw::glass`].
///
/// ```
/// use dem_core::prelude::*;
/// let law = HertzMindlinLaw::glass();
/// let m = 4.9e-5; // kg, a 4.56 mm disk
/// let pair = PairInertia {
///     mass_i: m, mass_j: m, radius_i: 2.28e-3, radius_j: 2.28e-3,
///     inertia_i: solid_disk_inertia(m, 2.28e-3), inertia_j: solid_disk_inertia(m, 2.28e-3),
/// };
/// // a glass contact is short and stiffens with speed: t_c ∝ v^(-1/5)
/// let slow = law.pair_scales(&pair, 0.1);
/// let fast = law.pair_scales(&pair, 3.2);
/// assert!((slow.contact_duration_s / fast.contact_duration_s - 2.0).abs() < 1e-9);
/// assert!(fast.contact_duration_s < 1e-5 && fast.critical_time_step_s < 5e-6);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HertzMindlinLaw {
    /// Young's modulus E, Pa (> 0).
    pub youngs_modulus: f64,
    /// Poisson's ratio ν, in [0, 0.5).
    pub poisson_ratio: f64,
    /// Coefficient of restitution e of a head-on collision, in (0, 1] (the damping's
    /// parametrisation; [`PairScales::restitution`] reports the integrated value).
    pub restitution: f64,
    /// Coulomb friction coefficient μ, ≥ 0.
    pub friction: f64,
}

impl Default for HertzMindlinLaw {
    fn default() -> Self {
        Self::glass()
    }
}

impl HertzMindlinLaw {
    /// Soda-lime glass beads: E = 63 GPa, ν = 0.23, nominal e = 0.9, μ = 0.28 (PC04's μ).
    pub fn glass() -> Self {
        Self {
            youngs_modulus: 63e9,
            poisson_ratio: 0.23,
            restitution: 0.9,
            friction: 0.28,
        }
    }

    /// Effective modulus E* = E / (2(1 − ν²)) of two bodies of this material, Pa.
    pub fn effective_modulus(&self) -> f64 {
        let nu = self.poisson_ratio;
        self.youngs_modulus / (2.0 * (1.0 - nu * nu))
    }

    /// Effective shear modulus G* = G / (2(2 − ν)), G = E / (2(1 + ν)), Pa.
    pub fn effective_shear_modulus(&self) -> f64 {
        let nu = self.poisson_ratio;
        self.youngs_modulus / (2.0 * (1.0 + nu)) / (2.0 * (2.0 - nu))
    }

    /// β = ln e / √(ln²e + π²), in [−1, 0] (0 for e = 1).
    pub fn damping_beta(&self) -> f64 {
        let l = self.restitution.ln();
        l / (l * l + std::f64::consts::PI * std::f64::consts::PI).sqrt()
    }

    /// Checks every parameter; errors name the field and the allowed range.
    pub fn validate(&self) -> Result<(), DemError> {
        let bad = |field, value, allowed| {
            Err(DemError::InvalidParameter {
                field,
                value,
                allowed,
            })
        };
        let e = self.youngs_modulus;
        if !(e.is_finite() && e > 0.0 && e <= MAX_LAW_PARAMETER) {
            return bad("law.youngs_modulus", e, "> 0 and <= 1e12 (Pa)");
        }
        let nu = self.poisson_ratio;
        if !(nu.is_finite() && (0.0..0.5).contains(&nu)) {
            return bad("law.poisson_ratio", nu, ">= 0 and < 0.5");
        }
        let r = self.restitution;
        if !(r.is_finite() && r > 0.0 && r <= 1.0) {
            return bad("law.restitution", r, "> 0 and <= 1");
        }
        let mu = self.friction;
        if !(mu.is_finite() && (0.0..=MAX_LAW_PARAMETER).contains(&mu)) {
            return bad("law.friction", mu, ">= 0 and <= 1e12");
        }
        Ok(())
    }
}

/// −2√(5/6): the factor of the damping coefficients γ = −2√(5/6) β √(S m*).
const DAMPING_FACTOR: f64 = -1.825_741_858_350_553_8;

impl ContactLaw for HertzMindlinLaw {
    type History = TangentialSpring;

    fn validate(&self) -> Result<(), DemError> {
        HertzMindlinLaw::validate(self)
    }

    #[inline(always)]
    fn force(&self, contact: &ContactKinematics) -> ContactForce {
        self.force_with_history(contact, &mut TangentialSpring::default(), 0.0)
    }

    #[inline(always)]
    fn force_with_history(
        &self,
        c: &ContactKinematics,
        spring: &mut TangentialSpring,
        dt: f64,
    ) -> ContactForce {
        let root = (c.effective_radius() * c.overlap).sqrt(); // √(R*δ), m
        let e_star = self.effective_modulus();
        let s_n = 2.0 * e_star * root;
        let s_t = 8.0 * self.effective_shear_modulus() * root;
        let damping = DAMPING_FACTOR * self.damping_beta();
        let elastic = (2.0 / 3.0) * s_n * c.overlap; // (4/3) E* √R* δ^{3/2}
        let normal = elastic - damping * (s_n * c.reduced_mass).sqrt() * c.normal_velocity;
        let cap = self.friction * normal.abs();
        spring.stretch_m += c.tangential_velocity * dt;
        let trial = -s_t * spring.stretch_m
            - damping * (s_t * c.reduced_mass).sqrt() * c.tangential_velocity;
        let tangential = spring.cap(trial, cap, s_t);
        ContactForce::new(normal, elastic, tangential)
    }

    fn pair_scales(&self, pair: &PairInertia, impact_speed: f64) -> PairScales {
        let m = pair.reduced_mass();
        let r = pair.effective_radius();
        let e_star = self.effective_modulus();
        let v = impact_speed;
        // undamped maximum overlap δ₀ = (15 m v² / (16 E* √R*))^{2/5}
        let delta0 = (15.0 * m * v * v / (16.0 * e_star * r.sqrt())).powf(0.4);
        let beta = self.damping_beta();
        let head_on = head_on_collision(DAMPING_FACTOR * beta * (15.0f64 / 8.0).sqrt());
        let time = delta0 / v;
        // stiffest state of the contact: δ₀ (the undamped bound on the overlap)
        let root = (r * delta0).sqrt();
        let limit = |stiffness: f64, mobility: f64| {
            // oscillator of stiffness S and damping −2√(5/6) β √(S m*) on a mobility-scaled
            // mass: 2/ω (√(1 + ζ²) − ζ)
            let omega = (stiffness * mobility / m).sqrt();
            let zeta = -(5.0f64 / 6.0).sqrt() * beta * mobility.sqrt();
            if omega > 0.0 {
                2.0 / omega * ((1.0 + zeta * zeta).sqrt() - zeta)
            } else {
                f64::INFINITY
            }
        };
        let normal_limit = limit(2.0 * e_star * root, 1.0);
        let tangential_limit = limit(
            8.0 * self.effective_shear_modulus() * root,
            pair.slip_mobility_factor(),
        );
        PairScales {
            contact_duration_s: head_on.duration * time,
            critical_time_step_s: normal_limit.min(tangential_limit),
            restitution: Some(head_on.restitution),
            max_overlap_per_speed_s: Some(head_on.max_overlap * delta0 / v),
        }
    }

    fn name(&self) -> String {
        format!(
            "Hertz-Mindlin (E = {:.3e} Pa, nu = {}, e = {}, mu = {})",
            self.youngs_modulus, self.poisson_ratio, self.restitution, self.friction
        )
    }
}

/// A head-on collision in the dimensionless variables of the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
struct HeadOn {
    /// Exit speed over entry speed.
    restitution: f64,
    /// Contact duration in units of δ₀/v.
    duration: f64,
    /// Largest overlap in units of δ₀.
    max_overlap: f64,
}

/// Steps of the dimensionless integration (its error on e is below 1e-6, see the tests).
const HEAD_ON_STEPS: usize = 20_000;

thread_local! {
    /// The last head-on collision computed on this thread, by the bits of its D: a guard
    /// report asks for the same D for every pair class.
    static LAST_HEAD_ON: Cell<Option<(u64, HeadOn)>> = const { Cell::new(None) };
}

/// x'' = −(5/4) x^{3/2} − D x^{1/4} x' from x = 0, x' = 1 until x returns to 0 (RK4 on a
/// step of 1/[`HEAD_ON_STEPS`] of the undamped duration 2.9432), memoised on this thread.
fn head_on_collision(d: f64) -> HeadOn {
    if let Some((bits, h)) = LAST_HEAD_ON.with(Cell::get) {
        if bits == d.to_bits() {
            return h;
        }
    }
    let h = integrate_head_on(d, HEAD_ON_STEPS);
    LAST_HEAD_ON.with(|c| c.set(Some((d.to_bits(), h))));
    h
}

fn integrate_head_on(d: f64, steps: usize) -> HeadOn {
    let accel = |x: f64, u: f64| {
        let x = x.max(0.0);
        -1.25 * x * x.sqrt() - d * x.sqrt().sqrt() * u
    };
    let h = 2.943_206 / steps as f64;
    let (mut x, mut u, mut t, mut x_max) = (0.0f64, 1.0f64, 0.0f64, 0.0f64);
    // a strongly damped contact lasts longer than the undamped one: allow 20 times as long
    for _ in 0..20 * steps {
        let (k1x, k1u) = (u, accel(x, u));
        let (k2x, k2u) = (
            u + 0.5 * h * k1u,
            accel(x + 0.5 * h * k1x, u + 0.5 * h * k1u),
        );
        let (k3x, k3u) = (
            u + 0.5 * h * k2u,
            accel(x + 0.5 * h * k2x, u + 0.5 * h * k2u),
        );
        let (k4x, k4u) = (u + h * k3u, accel(x + h * k3x, u + h * k3u));
        let nx = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let nu = u + h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        if nx <= 0.0 && t > 0.0 {
            // the contact opens within this step: interpolate the crossing linearly
            let f = x / (x - nx);
            return HeadOn {
                restitution: -(u + f * (nu - u)),
                duration: t + f * h,
                max_overlap: x_max,
            };
        }
        x = nx;
        u = nu;
        t += h;
        x_max = x_max.max(x);
    }
    // overdamped: the overlap creeps back without the bodies separating
    HeadOn {
        restitution: 0.0,
        duration: f64::INFINITY,
        max_overlap: x_max,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kin(overlap: f64, normal_velocity: f64, tangential_velocity: f64) -> ContactKinematics {
        ContactKinematics {
            overlap,
            normal_velocity,
            tangential_velocity,
            reduced_mass: 2.45e-5,
            species_i: 0,
            species_j: 0,
            radius_i: 2.28e-3,
            radius_j: 2.28e-3,
        }
    }

    /// The elastic force at a given overlap is (4/3) E* √R* δ^{3/2}, by hand.
    #[test]
    fn elastic_force_is_hertz() {
        let law = HertzMindlinLaw {
            restitution: 1.0,
            ..HertzMindlinLaw::glass()
        };
        let delta = 1e-6;
        let e_star = 63e9 / (2.0 * (1.0 - 0.23f64 * 0.23));
        let expected = 4.0 / 3.0 * e_star * (1.14e-3f64).sqrt() * delta * delta.sqrt();
        let f = law.force(&kin(delta, -0.5, 0.0));
        assert!(
            (f.normal / expected - 1.0).abs() < 1e-12,
            "{f:?} vs {expected}"
        );
        assert_eq!(f.normal, f.normal_elastic, "e = 1 has no dashpot");
        // a wall: R* = Rᵢ
        let wall = ContactKinematics {
            radius_j: f64::INFINITY,
            reduced_mass: 4.9e-5,
            ..kin(delta, 0.0, 0.0)
        };
        let fw = law.force(&wall);
        assert!((fw.normal / (expected * 2f64.sqrt()) - 1.0).abs() < 1e-12);
    }

    /// Sticking, the spring carries −S_t ξ; beyond μ|F_n| it slides at the cap and keeps the
    /// stretch that carries it.
    #[test]
    fn spring_sticks_then_slides() {
        let law = HertzMindlinLaw {
            restitution: 1.0,
            ..HertzMindlinLaw::glass()
        };
        let c = kin(1e-6, 0.0, 1e-3);
        let mut s = TangentialSpring::default();
        let f = law.force_with_history(&c, &mut s, 1e-6);
        // glass, E = 63 GPa, ν = 0.23, by hand: G = E/(2(1 + ν)) = 25.609 756 GPa,
        // G* = G/(2(2 − ν)) = 7.234 394 GPa, E* = E/(2(1 − ν²)) = 33.259 424 GPa; with
        // R* = 1.14 mm and δ = 1 µm, S_t = 8 G* √(R* δ) = 1.954 090 MN/m
        assert!((law.effective_shear_modulus() / 7_234_394_377.842_083 - 1.0).abs() < 1e-12);
        assert!((law.effective_modulus() / 33_259_423_503.325_94 - 1.0).abs() < 1e-12);
        let s_t = 1_954_090.138_287_539;
        assert!((s.stretch_m - 1e-9).abs() < 1e-24);
        assert!((f.tangential / (-s_t * 1e-9) - 1.0).abs() < 1e-12, "{f:?}");
        for _ in 0..10_000 {
            law.force_with_history(&c, &mut s, 1e-6);
        }
        let f = law.force_with_history(&c, &mut s, 1e-6);
        assert!(
            (f.tangential / (-0.28 * f.normal) - 1.0).abs() < 1e-12,
            "{f:?}"
        );
        assert!((s.stretch_m * s_t - 0.28 * f.normal).abs() < 1e-12 * f.normal);
    }

    /// Undamped, the dimensionless collision is elastic, lasts 2.9432 and reaches x = 1.
    #[test]
    fn undamped_head_on_is_the_hertz_closed_form() {
        let h = integrate_head_on(0.0, HEAD_ON_STEPS);
        assert!((h.restitution - 1.0).abs() < 1e-6, "{h:?}");
        assert!((h.duration - 2.943_206).abs() < 1e-4, "{h:?}");
        assert!((h.max_overlap - 1.0).abs() < 1e-6, "{h:?}");
    }

    /// The integration has converged: ten times the steps changes e by less than 1e-6.
    #[test]
    fn head_on_integration_converges() {
        for e in [0.3, 0.6, 0.9] {
            let law = HertzMindlinLaw {
                restitution: e,
                ..HertzMindlinLaw::glass()
            };
            let d = DAMPING_FACTOR * law.damping_beta() * (15.0f64 / 8.0).sqrt();
            let a = integrate_head_on(d, HEAD_ON_STEPS);
            let b = integrate_head_on(d, 10 * HEAD_ON_STEPS);
            assert!((a.restitution - b.restitution).abs() < 1e-6, "{a:?} {b:?}");
            assert!((a.duration / b.duration - 1.0).abs() < 1e-5, "{a:?} {b:?}");
            assert!(a.restitution > 0.0 && a.restitution < 1.0);
        }
    }

    /// The head-on restitution of the damping model is its nominal e, to within 1e-5.
    #[test]
    fn integrated_restitution_is_the_nominal_one() {
        for e in [0.1, 0.3, 0.6, 0.9] {
            let law = HertzMindlinLaw {
                restitution: e,
                ..HertzMindlinLaw::glass()
            };
            let d = DAMPING_FACTOR * law.damping_beta() * (15.0f64 / 8.0).sqrt();
            let h = integrate_head_on(d, HEAD_ON_STEPS);
            assert!((h.restitution - e).abs() < 1e-5, "e = {e}: {h:?}");
        }
    }

    /// δ₀ ∝ v^{4/5}, so the stiffness at δ₀ grows as v^{2/5} and the stable step falls as
    /// v^{-1/5}: 32 times the speed halves it, and shortens the contact by the same factor.
    #[test]
    fn scales_follow_the_impact_speed() {
        let law = HertzMindlinLaw::glass();
        let pair = PairInertia {
            mass_i: 4.9e-5,
            mass_j: 9.7e-5,
            radius_i: 2.28e-3,
            radius_j: 3.175e-3,
            inertia_i: 0.5 * 4.9e-5 * 2.28e-3 * 2.28e-3,
            inertia_j: 0.5 * 9.7e-5 * 3.175e-3 * 3.175e-3,
        };
        let slow = law.pair_scales(&pair, 0.125);
        let fast = law.pair_scales(&pair, 4.0);
        let ratio = slow.critical_time_step_s / fast.critical_time_step_s;
        assert!((ratio - 2.0).abs() < 1e-12, "{ratio}");
        let ratio = slow.contact_duration_s / fast.contact_duration_s;
        assert!((ratio - 2.0).abs() < 1e-12, "{ratio}");
        assert_eq!(slow.restitution, fast.restitution);
        // undamped, the normal mode alone gives 2/ω = 1.461 δ₀/v = 0.4964 t_c; damping and
        // the tangential mode only lower it
        assert!(fast.critical_time_step_s < 0.4964 * fast.contact_duration_s);
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        for (law, field) in [
            (
                HertzMindlinLaw {
                    youngs_modulus: -5.0,
                    ..HertzMindlinLaw::glass()
                },
                "law.youngs_modulus",
            ),
            (
                HertzMindlinLaw {
                    poisson_ratio: 0.5,
                    ..HertzMindlinLaw::glass()
                },
                "law.poisson_ratio",
            ),
            (
                HertzMindlinLaw {
                    restitution: 0.0,
                    ..HertzMindlinLaw::glass()
                },
                "law.restitution",
            ),
            (
                HertzMindlinLaw {
                    friction: f64::NAN,
                    ..HertzMindlinLaw::glass()
                },
                "law.friction",
            ),
        ] {
            match law.validate() {
                Err(DemError::InvalidParameter { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
        assert!(HertzMindlinLaw::glass().validate().is_ok());
    }
}

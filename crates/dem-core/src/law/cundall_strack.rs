//! PC04's law with a Cundall–Strack tangential spring: static friction, for preparing looser
//! (frictionally jammed) beds. The normal force is PC04's; the tangential force adds a spring
//! on the slip accumulated since the contact formed:
//!
//! ```text
//! ξ ← ξ + v_t Δt                        (stretch of the spring, m; reset when the contact opens)
//! F_t* = −k_t ξ − m_r γ_s v_t           (spring + PC04's viscous term)
//! F_t  = F_t*                           if |F_t*| ≤ μ|F_n|
//!      = μ|F_n| sgn(F_t*), ξ = −F_t/k_t  otherwise (the spring slides at the Coulomb limit)
//! ```
//!
//! With `k_t = 0` this is PC04's law exactly. PC04's viscous tangential force vanishes with
//! the slip, so a PC04 packing has no static friction and creeps towards the dense random
//! packing; the spring holds the arches a frictional fill forms. In 2D the spring is a scalar
//! along t̂ (no frame rotation to correct).

use serde::{Deserialize, Serialize};

use super::{ContactForce, ContactKinematics, ContactLaw, NormalDamping, PairInertia, PairScales};
use crate::error::DemError;
use crate::law::Pc04Law;

/// LAMMPS's default ratio k_t/k_n of `gran/hooke/history` (`kt = NULL`): 2/7.
pub const DEFAULT_TANGENTIAL_STIFFNESS_RATIO: f64 = 2.0 / 7.0;

/// The stretch of one contact's tangential spring, m (positive along t̂).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TangentialSpring {
    /// ξ, m.
    pub stretch_m: f64,
}

impl TangentialSpring {
    /// The tangential force of a trial force `trial` (N) under the Coulomb cap `cap` (N,
    /// ≥ 0) for a spring of stiffness `stiffness` (N/m): the trial force while it is within
    /// the cap; else the cap with the trial's sign, the spring sliding to the stretch that
    /// carries it (ξ = −F_t/k; 0 for a spring of no stiffness).
    #[inline(always)]
    pub fn cap(&mut self, trial: f64, cap: f64, stiffness: f64) -> f64 {
        if trial.abs() <= cap {
            trial
        } else {
            let capped = cap.copysign(trial);
            self.stretch_m = if stiffness > 0.0 {
                -capped / stiffness
            } else {
                0.0
            };
            capped
        }
    }
}

/// PC04's law plus a tangential spring k_t = `tangential_stiffness_ratio` × k (N/m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CundallStrackLaw {
    /// The normal force and the viscous and Coulomb parts of the tangential force.
    pub base: Pc04Law,
    /// k_t / k, dimensionless, ≥ 0. Default 2/7.
    pub tangential_stiffness_ratio: f64,
}

impl Default for CundallStrackLaw {
    fn default() -> Self {
        Self::paper_with_spring()
    }
}

impl CundallStrackLaw {
    /// PC04's parameters with k_t = 2k/7 (LAMMPS's default ratio).
    pub fn paper_with_spring() -> Self {
        Self {
            base: Pc04Law::paper(),
            tangential_stiffness_ratio: DEFAULT_TANGENTIAL_STIFFNESS_RATIO,
        }
    }

    /// Tangential stiffness k_t, N/m.
    pub fn tangential_stiffness(&self) -> f64 {
        self.tangential_stiffness_ratio * self.base.stiffness
    }

    /// Checks every parameter; errors name the field and the allowed range.
    pub fn validate(&self) -> Result<(), DemError> {
        self.base.validate()?;
        let r = self.tangential_stiffness_ratio;
        if !(r.is_finite() && (0.0..=1e3).contains(&r)) {
            return Err(DemError::InvalidParameter {
                field: "law.tangential_stiffness_ratio",
                value: r,
                allowed: ">= 0 and <= 1e3",
            });
        }
        Ok(())
    }
}

impl ContactLaw for CundallStrackLaw {
    type History = TangentialSpring;

    fn validate(&self) -> Result<(), DemError> {
        CundallStrackLaw::validate(self)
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
        let b = &self.base;
        let approach_speed = -c.normal_velocity;
        let damped_speed = match b.normal_damping {
            NormalDamping::Loading => approach_speed.max(0.0),
            NormalDamping::TwoSided => approach_speed,
        };
        let elastic = b.stiffness * c.overlap;
        let normal = elastic + c.reduced_mass * b.normal_damping_rate * damped_speed;
        let cap = b.friction * normal.abs();
        let k_t = self.tangential_stiffness();
        spring.stretch_m += c.tangential_velocity * dt;
        let trial = -k_t * spring.stretch_m
            - c.reduced_mass * b.tangential_damping_rate * c.tangential_velocity;
        let tangential = spring.cap(trial, cap, k_t);
        ContactForce {
            normal,
            normal_elastic: elastic,
            tangential,
        }
    }

    fn pair_scales(&self, pair: &PairInertia, impact_speed: f64) -> PairScales {
        let mut scales = self.base.pair_scales(pair, impact_speed);
        // the tangential mode: spring k_t and dashpot m_r γ_s on the slip, whose mobility is
        // raised by rotation (factor 3 for two disks); same stability bound as the normal
        // oscillator, 2/ω (√(1 + ζ²) − ζ)
        let m_r = pair.reduced_mass();
        let factor = pair.slip_mobility_factor();
        let omega = (self.tangential_stiffness() * factor / m_r).sqrt();
        if omega > 0.0 {
            let zeta = self.base.tangential_damping_rate * factor / (2.0 * omega);
            let limit = 2.0 / omega * ((1.0 + zeta * zeta).sqrt() - zeta);
            scales.critical_time_step_s = scales.critical_time_step_s.min(limit);
        }
        // the head-on collision is PC04's: no slip, the spring stays unloaded
        scales
    }

    fn name(&self) -> String {
        format!(
            "PC04 with a Cundall-Strack tangential spring (k_t = {:.3} k)",
            self.tangential_stiffness_ratio
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contact(tangential_velocity: f64) -> ContactKinematics {
        ContactKinematics {
            overlap: 1e-5,
            normal_velocity: 0.0,
            tangential_velocity,
            reduced_mass: 2.45e-5,
            species_i: 0,
            species_j: 0,
            radius_i: 2.28e-3,
            radius_j: 2.28e-3,
        }
    }

    /// k_t = 2/7 × 3.2e3 = 914.29 N/m; kδ = 0.032 N; μF_n = 0.00896 N.
    #[test]
    fn spring_loads_holds_and_slides() {
        let law = CundallStrackLaw::paper_with_spring();
        let k_t = 3.2e3 * 2.0 / 7.0;
        let mut s = TangentialSpring::default();
        // 1 µm of slip at 1 mm/s over 1 ms: −k_t ξ − m_r γ_s v_t
        let mut f = ContactForce::default();
        for _ in 0..1000 {
            f = law.force_with_history(&contact(1e-3), &mut s, 1e-6);
        }
        assert!((s.stretch_m - 1e-6).abs() < 1e-15, "{s:?}");
        let expected = -k_t * 1e-6 - 2.45e-5 * 8e3 * 1e-3;
        assert!(
            (f.tangential - expected).abs() < 1e-12,
            "{f:?} vs {expected}"
        );
        // at rest the spring alone holds: static friction
        let held = law.force_with_history(&contact(0.0), &mut s, 1e-6);
        assert!((held.tangential + k_t * 1e-6).abs() < 1e-12);
        // past μF_n / k_t = 9.8 µm the spring slides at the cap, stretch pinned to the cap
        for _ in 0..20_000 {
            f = law.force_with_history(&contact(1e-3), &mut s, 1e-6);
        }
        let cap = 0.28 * 0.032;
        assert!((f.tangential + cap).abs() < 1e-15, "{f:?}");
        assert!((s.stretch_m - cap / k_t).abs() < 1e-15, "{s:?}");
        // reversing the slip unloads the spring from the cap
        let back = law.force_with_history(&contact(-1e-3), &mut s, 1e-6);
        assert!(
            back.tangential.abs() < cap && back.tangential > -cap,
            "{back:?}"
        );
    }

    #[test]
    fn zero_spring_is_pc04() {
        let law = CundallStrackLaw {
            tangential_stiffness_ratio: 0.0,
            ..CundallStrackLaw::paper_with_spring()
        };
        for v in [-1.0, -1e-3, 0.0, 2e-3, 1.0] {
            let mut s = TangentialSpring::default();
            let c = ContactKinematics {
                normal_velocity: -0.05,
                ..contact(v)
            };
            assert_eq!(
                law.force_with_history(&c, &mut s, 1e-6),
                Pc04Law::paper().force(&c)
            );
        }
    }

    #[test]
    fn bad_ratio_is_refused() {
        let law = CundallStrackLaw {
            tangential_stiffness_ratio: -1.0,
            ..CundallStrackLaw::default()
        };
        let e = law.validate().unwrap_err().to_string();
        assert!(e.contains("law.tangential_stiffness_ratio"), "{e}");
    }
}

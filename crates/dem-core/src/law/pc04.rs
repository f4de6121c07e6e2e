//! The contact law of Pica Ciamarra et al., PRL 92, 194301 (2004), Eqs. (1)–(2), with the
//! sign conventions of [physics §1](crate::physics):
//!
//! ```text
//! F_n = k δ + m_r γ_n u θ(u),            u = −v_n (approach speed), θ(u) = [u > 0]
//! F_t = −sgn(v_t) min(m_r γ_s |v_t|, μ |F_n|)
//! ```
//!
//! The normal dashpot acts only while the disks approach (loading); that is the reading of
//! PC04's Heaviside function that dissipates energy ([physics §1.3](crate::physics)). [`NormalDamping::TwoSided`]
//! gives the ordinary linear dashpot of LAMMPS `gran/hooke` (no clipping of the tensile end of
//! the contact) for comparison.

use serde::{Deserialize, Serialize};

use super::{ContactForce, ContactKinematics, ContactLaw, PairInertia, PairScales};
use crate::error::DemError;

/// When the normal dashpot acts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum NormalDamping {
    /// PC04: damping only while approaching (u > 0). Default.
    #[default]
    Loading,
    /// Linear dashpot on approach and separation (LAMMPS `gran/hooke`).
    TwoSided,
}

/// Largest accepted stiffness (N/m), damping rate (1/s) or friction coefficient of the
/// built-in laws: far beyond any granular material (PC04: 3.2e3 N/m, 1e4 and 8e3 1/s, 0.28),
/// and small enough that the guard's squares and products stay finite.
pub const MAX_LAW_PARAMETER: f64 = 1e12;

/// PC04's linear spring with one-sided normal dashpot and capped viscous tangential force.
/// Missing fields in a serialized form take the paper's values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Pc04Law {
    /// Normal stiffness k, N/m (force per unit overlap in 2D). PC04: 3.2e3.
    pub stiffness: f64,
    /// Normal damping rate γ_n, 1/s (multiplied by m_r). PC04: 1.0e4.
    pub normal_damping_rate: f64,
    /// Tangential damping rate γ_s, 1/s (multiplied by m_r). PC04: 8.0e3.
    pub tangential_damping_rate: f64,
    /// Coulomb cap coefficient μ. PC04: 0.28.
    pub friction: f64,
    /// When the normal dashpot acts.
    pub normal_damping: NormalDamping,
}

impl Default for Pc04Law {
    fn default() -> Self {
        Self::paper()
    }
}

impl Pc04Law {
    /// The paper's parameters: k = 3.2e3 N/m, γ_n = 1e4 1/s, γ_s = 8e3 1/s, μ = 0.28, loading damping.
    pub fn paper() -> Self {
        Self {
            stiffness: 3.2e3,
            normal_damping_rate: 1.0e4,
            tangential_damping_rate: 8.0e3,
            friction: 0.28,
            normal_damping: NormalDamping::Loading,
        }
    }

    /// The same law with another normal-damping variant.
    pub fn with_normal_damping(mut self, normal_damping: NormalDamping) -> Self {
        self.normal_damping = normal_damping;
        self
    }

    /// Checks every parameter; errors name the field and the allowed range. Each is bounded
    /// by [`MAX_LAW_PARAMETER`], so that no derived scale of the time-step guard (a square of
    /// a rate, a product of two) can overflow.
    pub fn validate(&self) -> Result<(), DemError> {
        let fields = [
            ("law.stiffness", self.stiffness, true),
            ("law.normal_damping_rate", self.normal_damping_rate, false),
            (
                "law.tangential_damping_rate",
                self.tangential_damping_rate,
                false,
            ),
            ("law.friction", self.friction, false),
        ];
        for (field, value, strictly_positive) in fields {
            let bad = !value.is_finite()
                || value < 0.0
                || (strictly_positive && value == 0.0)
                || value > MAX_LAW_PARAMETER;
            if bad {
                return Err(DemError::InvalidParameter {
                    field,
                    value,
                    allowed: if strictly_positive {
                        "> 0 and <= 1e12 (SI)"
                    } else {
                        ">= 0 and <= 1e12 (SI)"
                    },
                });
            }
        }
        Ok(())
    }
}

impl ContactLaw for Pc04Law {
    type History = ();

    fn validate(&self) -> Result<(), DemError> {
        Pc04Law::validate(self)
    }

    #[inline(always)]
    fn force(&self, c: &ContactKinematics) -> ContactForce {
        let approach_speed = -c.normal_velocity;
        // θ(u)·u as max(u, 0): branch-free, since approach and separation alternate at random
        // in a dense bed and a branch here is mispredicted about half the time.
        let damped_speed = match self.normal_damping {
            NormalDamping::Loading => approach_speed.max(0.0),
            NormalDamping::TwoSided => approach_speed,
        };
        let elastic = self.stiffness * c.overlap;
        let damping = c.reduced_mass * self.normal_damping_rate * damped_speed;
        let normal = elastic + damping;
        let cap = self.friction * normal.abs();
        let viscous = c.reduced_mass * self.tangential_damping_rate * c.tangential_velocity;
        // −sgn(v_t) min(|viscous|, cap), written without a panic path for NaN.
        let tangential = (-viscous).max(-cap).min(cap);
        ContactForce {
            normal,
            normal_elastic: elastic,
            tangential,
        }
    }

    fn pair_scales(&self, pair: &PairInertia, _impact_speed: f64) -> PairScales {
        let m_r = pair.reduced_mass();
        let omega0 = (self.stiffness / m_r).sqrt();
        let zeta = self.normal_damping_rate / (2.0 * omega0);
        let normal_limit = 2.0 / omega0 * ((1.0 + zeta * zeta).sqrt() - zeta);
        let slip_rate = self.tangential_damping_rate * pair.slip_mobility_factor();
        let tangential_limit = if slip_rate > 0.0 {
            2.0 / slip_rate
        } else {
            f64::INFINITY
        };
        let (restitution, contact_duration_s, overlap_per_speed) = match self.normal_damping {
            NormalDamping::Loading => loading_damped_collision(omega0, zeta),
            NormalDamping::TwoSided => two_sided_collision(omega0, zeta),
        };
        PairScales {
            contact_duration_s,
            critical_time_step_s: normal_limit.min(tangential_limit),
            restitution: Some(restitution),
            max_overlap_per_speed_s: Some(overlap_per_speed),
        }
    }

    fn name(&self) -> String {
        match self.normal_damping {
            NormalDamping::Loading => "PC04 (normal damping on loading)".into(),
            NormalDamping::TwoSided => "PC04 with two-sided normal damping (gran/hooke)".into(),
        }
    }
}

/// (e, t_c, δ_max/v) of a head-on collision with the dashpot active only during loading
/// ([physics §2](crate::physics)): loading is a damped oscillator until δ̇ = 0, unloading is undamped.
fn loading_damped_collision(omega0: f64, zeta: f64) -> (f64, f64, f64) {
    let unloading = std::f64::consts::FRAC_PI_2 / omega0;
    let (loading, overlap_per_speed) = if zeta < 1.0 {
        let root = (1.0 - zeta * zeta).sqrt();
        let omega_d = omega0 * root;
        let t_l = zeta.acos() / omega_d;
        let e = (-zeta * zeta.acos() / root).exp();
        (t_l, e / omega0)
    } else if zeta == 1.0 {
        let t_l = 1.0 / omega0;
        (t_l, t_l * (-1.0f64).exp())
    } else {
        // Overdamped: δ = v (e^{s1 t} − e^{s2 t})/(s1 − s2), δ̇ = 0 at t = ln(s2/s1)/(s1 − s2).
        let root = (zeta * zeta - 1.0).sqrt();
        let s1 = omega0 * (-zeta + root);
        let s2 = omega0 * (-zeta - root);
        let t_l = (s2 / s1).ln() / (s1 - s2);
        let per_speed = ((s1 * t_l).exp() - (s2 * t_l).exp()) / (s1 - s2);
        (t_l, per_speed)
    };
    // Unloading conserves ½ m_r δ̇² + ½ k δ²: exit speed ω₀ δ_max.
    let e = omega0 * overlap_per_speed;
    (e, loading + unloading, overlap_per_speed)
}

/// (e, t_c, δ_max/v) of a head-on collision with an ordinary linear dashpot (contact ends at δ = 0).
fn two_sided_collision(omega0: f64, zeta: f64) -> (f64, f64, f64) {
    if zeta < 1.0 {
        let root = (1.0 - zeta * zeta).sqrt();
        let omega_d = omega0 * root;
        let e = (-std::f64::consts::PI * zeta / root).exp();
        let t_l = zeta.acos() / omega_d;
        let per_speed = (-zeta * omega0 * t_l).exp() * (omega_d * t_l).sin() / omega_d;
        (e, std::f64::consts::PI / omega_d, per_speed)
    } else {
        let (_, t_l, per_speed) = loading_damped_collision(omega0, zeta);
        let _ = t_l;
        (0.0, f64::INFINITY, per_speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair(m1: f64, r1: f64, m2: f64, r2: f64) -> PairInertia {
        PairInertia {
            mass_i: m1,
            mass_j: m2,
            radius_i: r1,
            radius_j: r2,
            inertia_i: 0.5 * m1 * r1 * r1,
            inertia_j: 0.5 * m2 * r2 * r2,
        }
    }

    #[test]
    fn spec_table_small_small() {
        let s = Pc04Law::paper().pair_scales(&pair(4.9e-5, 2.28e-3, 4.9e-5, 2.28e-3), 1.0);
        assert!((s.restitution.unwrap() - 0.58046).abs() < 2e-5);
        assert!((s.contact_duration_s - 246.2e-6).abs() < 0.1e-6);
        // tangential limit 2/(3 γ_s) = 83.3 µs is below the normal one (114 µs)
        assert!((s.critical_time_step_s - 2.0 / (3.0 * 8.0e3)).abs() < 1e-9);
        let two = Pc04Law::paper()
            .with_normal_damping(NormalDamping::TwoSided)
            .pair_scales(&pair(4.9e-5, 2.28e-3, 4.9e-5, 2.28e-3), 1.0);
        assert!((two.restitution.unwrap() - 0.2169).abs() < 1e-4);
    }

    #[test]
    fn spec_table_large_projectile_and_wall() {
        let law = Pc04Law::paper();
        let lp = law.pair_scales(&pair(9.7e-5, 3.175e-3, 3.22e-2, 22.3e-3), 1.0);
        assert!((lp.restitution.unwrap() - 0.4028).abs() < 1e-4);
        assert!((lp.contact_duration_s - 454.9e-6).abs() < 0.2e-6);
        let wall = PairInertia {
            mass_j: f64::INFINITY,
            radius_j: f64::INFINITY,
            inertia_j: f64::INFINITY,
            ..pair(4.9e-5, 2.28e-3, 1.0, 1.0)
        };
        let sw = law.pair_scales(&wall, 1.0);
        assert!((sw.restitution.unwrap() - 0.4908).abs() < 1e-4);
        // projectile–wall is overdamped (ζ = 15.9): e = 0.031
        let pw = PairInertia {
            mass_j: f64::INFINITY,
            radius_j: f64::INFINITY,
            inertia_j: f64::INFINITY,
            ..pair(3.22e-2, 22.3e-3, 1.0, 1.0)
        };
        assert!((law.pair_scales(&pw, 1.0).restitution.unwrap() - 0.031).abs() < 1e-3);
    }

    /// Eq. (1)–(2) with the paper's constants, against numbers worked by hand:
    /// kδ = 3.2e3 × 1e-5 = 0.032 N; m_r γ_n u = 2.45e-5 × 1e4 × 0.1 = 0.0245 N;
    /// m_r γ_s v_t = 2.45e-5 × 8e3 × 0.01 = 1.96e-3 N, below μF_n = 0.28 × 0.0565 = 0.01582 N.
    #[test]
    fn force_in_every_regime() {
        let law = Pc04Law::paper();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-300);
        let c = ContactKinematics {
            overlap: 1e-5,
            normal_velocity: -0.1,
            tangential_velocity: 0.01,
            reduced_mass: 2.45e-5,
            species_i: 0,
            species_j: 0,
            radius_i: 2.28e-3,
            radius_j: 2.28e-3,
        };
        // approaching, viscous slip: F_t opposes v_t
        let f = law.force(&c);
        assert!(close(f.normal_elastic, 0.032), "{f:?}");
        assert!(close(f.normal, 0.0565), "{f:?}");
        assert!(close(f.tangential, -1.96e-3), "{f:?}");
        // fast slip reaches the Coulomb cap, on either side
        let fast = law.force(&ContactKinematics {
            tangential_velocity: 1.0,
            ..c
        });
        assert!(close(fast.tangential, -0.28 * 0.0565), "{fast:?}");
        let back = law.force(&ContactKinematics {
            tangential_velocity: -1.0,
            ..c
        });
        assert!(close(back.tangential, 0.28 * 0.0565), "{back:?}");
        // separating: PC04's dashpot is off, so F_n = kδ and the cap is μkδ
        let sep = law.force(&ContactKinematics {
            normal_velocity: 0.1,
            tangential_velocity: 1.0,
            ..c
        });
        assert!(
            close(sep.normal, 0.032) && close(sep.normal_elastic, 0.032),
            "{sep:?}"
        );
        assert!(close(sep.tangential, -0.28 * 0.032), "{sep:?}");
        // the two-sided dashpot pulls while separating: F_n = kδ − m_r γ_n v_n = 0.0075 N
        let two = law
            .with_normal_damping(NormalDamping::TwoSided)
            .force(&ContactKinematics {
                normal_velocity: 0.1,
                ..c
            });
        assert!(
            close(two.normal, 0.0075) && close(two.normal_elastic, 0.032),
            "{two:?}"
        );
        // a tensile normal force still caps the slip force by μ|F_n| (gran/hooke)
        let tensile = law
            .with_normal_damping(NormalDamping::TwoSided)
            .force(&ContactKinematics {
                normal_velocity: 0.5,
                tangential_velocity: 1.0,
                ..c
            });
        assert!(close(tensile.normal, 0.032 - 0.1225), "{tensile:?}");
        assert!(close(tensile.tangential, -0.28 * 0.0905), "{tensile:?}");
        // no slip, no tangential force; no overlap rate, no damping
        let still = law.force(&ContactKinematics {
            normal_velocity: 0.0,
            tangential_velocity: 0.0,
            ..c
        });
        assert_eq!((still.normal, still.tangential), (0.032, 0.0));
    }
}

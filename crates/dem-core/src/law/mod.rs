//! Contact laws: the force between two touching bodies as a function of overlap and
//! relative surface velocity.
//!
//! The engine computes the geometry (overlap, normal, lever arms, surface velocity) and calls
//! [`ContactLaw::force`] for every touching particle–particle and particle–wall pair. The law
//! is a generic parameter of [`World`](crate::world::World), so every call is monomorphised and
//! inlined: there is no per-contact dynamic dispatch. A user defines a new law by implementing
//! this trait in their own crate (see `tests/physics/custom_law.rs`).
//!
//! A frictionless linear spring, as a user would write one, through a head-on collision:
//!
//! ```
//! use dem_core::prelude::*;
//!
//! #[derive(Clone, Copy)]
//! struct Spring { k: f64 } // N/m
//!
//! impl ContactLaw for Spring {
//!     type History = ();
//!     fn force(&self, c: &ContactKinematics) -> ContactForce {
//!         let f = self.k * c.overlap;
//!         ContactForce::new(f, f, 0.0)
//!     }
//!     fn pair_scales(&self, pair: &PairInertia, _impact_speed: f64) -> PairScales {
//!         let omega = (self.k / pair.reduced_mass()).sqrt();
//!         PairScales {
//!             contact_duration_s: std::f64::consts::PI / omega,
//!             critical_time_step_s: 2.0 / omega,
//!             restitution: Some(1.0),
//!             max_overlap_per_speed_s: Some(1.0 / omega),
//!         }
//!     }
//! }
//!
//! let disk = Disk { mass: 4.9e-5, radius: 2.28e-3 };
//! let out = HeadOnCollision {
//!     a: disk,
//!     b: Some(disk),
//!     speed: 1.0,
//!     dt: 1e-6,
//!     integrator: Integrator::HalfStepVelocity,
//!     onset_phase: 0.5,
//!     time_step_guard: TimeStepGuard::Enforce,
//! }
//! .run(&Spring { k: 3.2e3 })
//! .unwrap();
//! assert!((out.restitution - 1.0).abs() < 1e-3);
//! assert!((out.contact_duration_s / out.predicted_contact_duration_s - 1.0).abs() < 1e-2);
//! ```
//!
//! A law may keep state per contact ([`ContactLaw::History`], e.g. the stretch of a
//! tangential spring): the world then stores one value per candidate pair and wall contact,
//! carries it across neighbour-list rebuilds, and resets it when the contact opens. A
//! memoryless law (`History = ()`) pays nothing for this and runs on the threaded, blocked
//! kernel; a law with history runs on one thread, pair by pair.

mod cundall_strack;
mod hertz_mindlin;
mod pc04;
mod species_split;
mod wall_split;

pub use cundall_strack::{CundallStrackLaw, TangentialSpring, DEFAULT_TANGENTIAL_STIFFNESS_RATIO};
pub use hertz_mindlin::HertzMindlinLaw;
pub use pc04::{NormalDamping, Pc04Law, MAX_LAW_PARAMETER};
pub use species_split::SpeciesSplitLaw;
pub use wall_split::WallSplitLaw;

/// The species tag [`ContactKinematics::species_j`] carries for a wall.
pub const WALL_SPECIES: u16 = u16::MAX;

use serde::{Deserialize, Serialize};

use crate::error::DemError;

/// What a law sees of one contact. Sign conventions of [physics §1.2](crate::physics): the normal n̂
/// points from j to i, t̂ = ẑ × n̂, and the force is the one *on i*.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactKinematics {
    /// Overlap δ = Rᵢ + Rⱼ − d > 0, m.
    pub overlap: f64,
    /// Normal relative velocity v_n = (vᵢ − vⱼ)·n̂, m/s; negative while approaching.
    pub normal_velocity: f64,
    /// Tangential relative surface velocity (slip) v_t at the contact point along t̂, m/s.
    pub tangential_velocity: f64,
    /// Reduced mass mᵢmⱼ/(mᵢ+mⱼ), kg (mᵢ for a wall).
    pub reduced_mass: f64,
    /// Species tag of i.
    pub species_i: u16,
    /// Species tag of j ([`WALL_SPECIES`] for a wall).
    pub species_j: u16,
    /// Radius of i, m.
    pub radius_i: f64,
    /// Radius of j, m (`f64::INFINITY` for a wall).
    pub radius_j: f64,
}

impl ContactKinematics {
    /// Effective radius R* = RᵢRⱼ/(Rᵢ + Rⱼ), m (Rᵢ for a wall), the curvature a Hertz law uses.
    #[inline(always)]
    pub fn effective_radius(&self) -> f64 {
        effective_radius(self.radius_i, self.radius_j)
    }
}

/// R* = RᵢRⱼ/(Rᵢ + Rⱼ), m; Rᵢ when Rⱼ is infinite (a wall).
#[inline(always)]
fn effective_radius(ri: f64, rj: f64) -> f64 {
    if rj.is_infinite() {
        ri
    } else {
        ri * rj / (ri + rj)
    }
}

/// The force a law returns: components along n̂ and t̂ of the force on i (j gets the opposite).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForce {
    /// Normal component F_n (N); positive is repulsive.
    pub normal: f64,
    /// Elastic part of the normal component (N), reported to observers (e.g. kδ).
    pub normal_elastic: f64,
    /// Tangential component F_t along t̂ (N).
    pub tangential: f64,
}

impl ContactForce {
    /// A force from its normal component F_n (N, positive repulsive), the elastic part of it
    /// that observers report (N), and its tangential component F_t along t̂ (N).
    #[inline(always)]
    pub fn new(normal: f64, normal_elastic: f64, tangential: f64) -> Self {
        Self {
            normal,
            normal_elastic,
            tangential,
        }
    }
}

/// Mass properties of a pair, used to derive time scales. A wall has infinite mass, radius and
/// inertia.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairInertia {
    /// Mass of i, kg.
    pub mass_i: f64,
    /// Mass of j, kg (`f64::INFINITY` for a wall).
    pub mass_j: f64,
    /// Radius of i, m.
    pub radius_i: f64,
    /// Radius of j, m (`f64::INFINITY` for a wall).
    pub radius_j: f64,
    /// Moment of inertia of i, kg m².
    pub inertia_i: f64,
    /// Moment of inertia of j, kg m² (`f64::INFINITY` for a wall).
    pub inertia_j: f64,
}

impl PairInertia {
    /// Reduced mass, kg (mᵢ for a wall).
    pub fn reduced_mass(&self) -> f64 {
        if self.mass_j.is_infinite() {
            self.mass_i
        } else {
            self.mass_i * self.mass_j / (self.mass_i + self.mass_j)
        }
    }

    /// Effective radius R* = RᵢRⱼ/(Rᵢ + Rⱼ), m (Rᵢ for a wall).
    pub fn effective_radius(&self) -> f64 {
        effective_radius(self.radius_i, self.radius_j)
    }

    /// Factor m_r (1/mᵢ + 1/mⱼ + Rᵢ²/Iᵢ + Rⱼ²/Iⱼ) by which rotation speeds up slip relaxation
    /// (3 for two solid disks or a solid disk on a wall).
    pub fn slip_mobility_factor(&self) -> f64 {
        let term = |m: f64, r: f64, i: f64| {
            if m.is_infinite() {
                0.0
            } else {
                1.0 / m + r * r / i
            }
        };
        self.reduced_mass()
            * (term(self.mass_i, self.radius_i, self.inertia_i)
                + term(self.mass_j, self.radius_j, self.inertia_j))
    }
}

/// Time scales of a binary head-on collision under a law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairScales {
    /// Duration of a head-on binary contact, s.
    pub contact_duration_s: f64,
    /// Largest stable time step of the explicit integrator for this pair, s.
    pub critical_time_step_s: f64,
    /// Normal coefficient of restitution of a head-on collision, if the law defines one.
    pub restitution: Option<f64>,
    /// Maximum overlap per unit impact speed, s (δ_max / v).
    pub max_overlap_per_speed_s: Option<f64>,
}

/// A contact force law, shared by particle–particle and particle–wall contacts.
///
/// Implementations must be cheap to call (they sit in the innermost loop) and must return
/// finite forces for finite input.
pub trait ContactLaw: Clone + Send + Sync + 'static {
    /// State carried by each contact from step to step; `()` for a memoryless law. It starts
    /// at `Default::default()` when a contact forms and is reset when it opens.
    type History: Copy + Default + std::fmt::Debug + PartialEq + Send + Sync + 'static;

    /// Whether the law keeps per-contact state (a zero-sized `History` keeps none). Laws with
    /// history run on one thread (see the module docs).
    const HAS_HISTORY: bool = std::mem::size_of::<Self::History>() != 0;

    /// Force on i for one touching contact, from the instantaneous kinematics only (for a
    /// law with history: as if the contact had just formed).
    fn force(&self, contact: &ContactKinematics) -> ContactForce;

    /// Force on i for one touching contact whose state is `history`, which the law advances
    /// over the step `dt` (s; 0 for an evaluation that does not advance time). The default
    /// ignores the history.
    #[inline(always)]
    fn force_with_history(
        &self,
        contact: &ContactKinematics,
        history: &mut Self::History,
        dt: f64,
    ) -> ContactForce {
        let _ = (history, dt);
        self.force(contact)
    }

    /// Binary-collision time scales for a pair with the given mass properties, meeting
    /// head-on at `impact_speed` (m/s, > 0): the largest normal approach speed the scene
    /// states ([`SimParams::max_impact_speed`](crate::params::SimParams::max_impact_speed)).
    /// A linear law ignores it; a law that stiffens with overlap (Hertz) has shorter
    /// contacts and a smaller stable step the faster the impact. Used by the time-step guard.
    fn pair_scales(&self, pair: &PairInertia, impact_speed: f64) -> PairScales;

    /// Checks the law's parameters, naming the field and its allowed range. A world checks
    /// its law whenever it is built (from code, a scene file or a snapshot). The default
    /// accepts any parameters.
    fn validate(&self) -> Result<(), DemError> {
        Ok(())
    }

    /// Short human-readable name used in reports.
    fn name(&self) -> String {
        std::any::type_name::<Self>().to_string()
    }
}

//! # dem-core
//!
//! A 2D soft-core discrete-element engine for disks, built for the projectile-impact
//! experiment of Pica Ciamarra et al., PRL 92, 194301 (2004).
//!
//! A scene is built ([`Particles`](particles::Particles), [`Wall`](walls::Wall)s, a
//! [`ContactLaw`](law::ContactLaw) and [`SimParams`](params::SimParams)), stepped
//! ([`World::step`](world::World::step)) and observed
//! ([`ContactObserver`](observe::ContactObserver)). Units are SI throughout.
//!
//! Data flows one way through a step: neighbour list → contact forces → integration → guard.

#![warn(missing_docs)]

pub mod collision;
/// The contact kernel's building blocks: internal (the `internals` feature exposes them to
/// the workspace's benchmarks and tests); [`World`](world::World) is the interface.
#[cfg(feature = "internals")]
#[doc(hidden)]
pub mod contact_kernel;
#[cfg(not(feature = "internals"))]
mod contact_kernel;
pub mod error;
pub mod guard;
mod history;
pub mod integrate;
pub mod law;
pub mod neighbors;
pub mod observe;
pub mod parallel;
pub mod params;
pub mod particles;
#[doc = include_str!("physics.md")]
pub mod physics {}
pub mod simd;
pub mod sleep;
pub mod snapshot;
pub mod walls;
pub mod world;

pub use nalgebra;

/// The items most programs need.
pub mod prelude {
    pub use crate::collision::{CollisionOutcome, Disk, HeadOnCollision};
    pub use crate::error::DemError;
    pub use crate::guard::{TimeStepGuard, TimeStepReport};
    pub use crate::integrate::Integrator;
    pub use crate::law::{
        ContactForce, ContactKinematics, ContactLaw, CundallStrackLaw, HertzMindlinLaw,
        NormalDamping, PairInertia, PairScales, Pc04Law, TangentialSpring,
    };
    pub use crate::neighbors::{BroadPhase, BruteForce, CellList, ParryBvh, VerletList};
    pub use crate::observe::{Body, ContactObserver, ContactRecord, NoObserver};
    pub use crate::particles::{solid_disk_inertia, ParticleSpec, Particles};
    pub use crate::sleep::SleepParams;
    pub use crate::snapshot::Snapshot;
    pub use crate::walls::{open_box, Wall};
    pub use crate::world::{SimParams, StepStats, World};
    pub use nalgebra::Vector2;
}

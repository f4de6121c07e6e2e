//! TOML scene files: particles given explicitly or by lattice generators, walls, gravity,
//! law, dt, duration and outputs. See `examples/scenes/` for complete files.
//!
//! ```toml
//! dt_s = 1e-6
//! duration_s = 0.05
//! gravity_m_per_s2 = [0.0, -9.81]
//! [law]                       # any field omitted takes PC04's value
//! normal_damping = "Loading"  # or "TwoSided"
//! [[walls]]
//! point = [0.0, 0.0]
//! normal = [0.0, 1.0]
//! [[particles]]
//! position = [0.05, 0.01]
//! velocity = [0.0, -1.0]
//! radius = 2.28e-3
//! mass = 4.9e-5
//! [[lattices]]
//! origin = [0.01, 0.01]
//! columns = 10
//! rows = 5
//! pitch_m = 5e-3
//! radius_m = 2.28e-3
//! mass_kg = 4.9e-5
//! [output]
//! every_s = 1e-3
//! ```

use dem_core::guard::TimeStepGuard;
use dem_core::integrate::Integrator;
use dem_core::law::Pc04Law;
use dem_core::nalgebra::Vector2;
use dem_core::particles::{ParticleSpec, Particles};
use dem_core::walls::Wall;
use dem_core::world::{SimParams, World};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::error::ScenarioError;

/// A 2-vector of a scene: exactly two numbers (the TOML reader dropped any beyond the
/// array's length, so `[0.0, -9.81, 5.0]` lost its third component silently).
fn xy<'de, D: serde::Deserializer<'de>>(d: D, name: &str) -> Result<[f64; 2], D::Error> {
    let v = <Vec<f64> as Deserialize>::deserialize(d)?;
    <[f64; 2]>::try_from(v.as_slice()).map_err(|_| {
        serde::de::Error::custom(format!(
            "{name} needs exactly 2 numbers [x, y], found {}",
            v.len()
        ))
    })
}

/// One [`xy`] reader per field, each naming its field.
macro_rules! xy_fields {
    ($($f:ident => $name:literal),* $(,)?) => {$(
        fn $f<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
            xy(d, $name)
        }
    )*};
}

xy_fields!(
    xy_gravity => "gravity_m_per_s2",
    xy_wall_point => "walls.point",
    xy_wall_normal => "walls.normal",
    xy_particle_position => "particles.position",
    xy_particle_velocity => "particles.velocity",
    xy_lattice_origin => "lattices.origin",
);

fn default_gravity() -> [f64; 2] {
    [0.0, -9.81]
}
fn default_skin() -> f64 {
    5e-4
}
fn default_max_overlap() -> f64 {
    0.8
}
fn default_max_impact_speed() -> f64 {
    dem_core::world::DEFAULT_MAX_IMPACT_SPEED
}

/// A whole scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Time step, s.
    pub dt_s: f64,
    /// Simulated duration, s.
    pub duration_s: f64,
    /// Gravity vector, m/s².
    #[serde(default = "default_gravity", deserialize_with = "xy_gravity")]
    pub gravity_m_per_s2: [f64; 2],
    /// Integration scheme ("HalfStepVelocity" or "PredictedVelocity").
    #[serde(default)]
    pub integrator: Integrator,
    /// Verlet skin, m.
    #[serde(default = "default_skin")]
    pub skin_m: f64,
    /// Stop when an overlap exceeds this fraction of the smaller radius.
    #[serde(default = "default_max_overlap")]
    pub max_overlap_ratio: f64,
    /// Accept a dt above the stability limit.
    #[serde(default)]
    pub override_dt_guard: bool,
    /// Largest normal approach speed the time-step guard plans for, m/s (default 10).
    #[serde(default = "default_max_impact_speed")]
    pub max_impact_speed_m_per_s: f64,
    /// Contact law (PC04 by default).
    #[serde(default)]
    pub law: Pc04Law,
    /// Half-plane walls.
    #[serde(default)]
    pub walls: Vec<WallEntry>,
    /// Explicit particles.
    #[serde(default)]
    pub particles: Vec<ParticleEntry>,
    /// Lattice generators.
    #[serde(default)]
    pub lattices: Vec<LatticeEntry>,
    /// What to write.
    #[serde(default)]
    pub output: OutputEntry,
}

/// A wall: a point on it and the normal into the particle side.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallEntry {
    /// Point, m.
    #[serde(deserialize_with = "xy_wall_point")]
    pub point: [f64; 2],
    /// Inward normal (normalised on load).
    #[serde(deserialize_with = "xy_wall_normal")]
    pub normal: [f64; 2],
}

/// One explicit particle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleEntry {
    /// Centre, m.
    #[serde(deserialize_with = "xy_particle_position")]
    pub position: [f64; 2],
    /// Velocity, m/s.
    #[serde(default, deserialize_with = "xy_particle_velocity")]
    pub velocity: [f64; 2],
    /// Angular velocity, rad/s.
    #[serde(default)]
    pub angular_velocity: f64,
    /// Radius, m.
    pub radius: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Species tag.
    #[serde(default)]
    pub species: u16,
    /// Never moved by the integrator.
    #[serde(default)]
    pub fixed: bool,
}

/// A rectangular lattice of identical disks with optional seeded jitter and random velocities.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeEntry {
    /// Centre of the first disk, m.
    #[serde(deserialize_with = "xy_lattice_origin")]
    pub origin: [f64; 2],
    /// Disks per row.
    pub columns: usize,
    /// Rows.
    pub rows: usize,
    /// Centre spacing, m.
    pub pitch_m: f64,
    /// Radius, m.
    pub radius_m: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Species tag.
    #[serde(default)]
    pub species: u16,
    /// Uniform random displacement amplitude, m.
    #[serde(default)]
    pub jitter_m: f64,
    /// Uniform random velocity amplitude per component, m/s.
    #[serde(default)]
    pub speed_m_per_s: f64,
    /// Seed of jitter and velocities.
    #[serde(default)]
    pub seed: u64,
}

/// Output settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputEntry {
    /// Interval between recorded frames (energy line, VTK frame), s.
    pub every_s: f64,
    /// Write VTK frames.
    pub vtk: bool,
    /// Write the final state as a snapshot.
    pub snapshot: bool,
}

impl Default for OutputEntry {
    fn default() -> Self {
        Self {
            every_s: 1e-3,
            vtk: true,
            snapshot: true,
        }
    }
}

impl SceneFile {
    /// Parses TOML; `name` is used in error messages.
    pub fn from_toml(text: &str, name: &str) -> Result<Self, ScenarioError> {
        let scene: Self = toml::from_str(text).map_err(|e| {
            let line = e.span().map_or(0, |s| {
                text[..s.start.min(text.len())].lines().count().max(1)
            });
            ScenarioError::Parse {
                path: name.into(),
                line,
                reason: e.message().to_string(),
            }
        })?;
        scene.validate()?;
        Ok(scene)
    }

    /// Checks the values; errors name the field and the allowed range.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let pos = ScenarioError::require_positive;
        pos("dt_s", self.dt_s)?;
        pos("duration_s", self.duration_s)?;
        if (self.duration_s / self.dt_s).round() < 1.0 {
            return Err(ScenarioError::invalid(
                "duration_s",
                self.duration_s,
                format!(
                    ">= dt_s / 2 = {} s (a shorter scene runs no step)",
                    dem_core::error::readable(0.5 * self.dt_s)
                ),
            ));
        }
        pos("output.every_s", self.output.every_s)?;
        for (k, l) in self.lattices.iter().enumerate() {
            pos(&format!("lattices[{k}].pitch_m"), l.pitch_m)?;
            pos(&format!("lattices[{k}].radius_m"), l.radius_m)?;
            pos(&format!("lattices[{k}].mass_kg"), l.mass_kg)?;
            if !(l.jitter_m.is_finite() && l.jitter_m >= 0.0) {
                return Err(ScenarioError::invalid(
                    format!("lattices[{k}].jitter_m"),
                    l.jitter_m,
                    "finite and >= 0",
                ));
            }
        }
        let mut total = self.particles.len() as f64;
        for (k, l) in self.lattices.iter().enumerate() {
            total += l.rows as f64 * l.columns as f64;
            crate::limits::particle_count(
                &format!("lattices[{k}].rows x columns (particles in all)"),
                total,
            )?;
        }
        if self.particles.is_empty() && self.lattices.iter().all(|l| l.rows * l.columns == 0) {
            return Err(ScenarioError::invalid(
                "particles",
                0.0,
                "at least one particle (explicit or from a lattice)",
            ));
        }
        self.law.validate()?;
        Ok(())
    }

    /// Builds the world this scene describes.
    pub fn build(&self) -> Result<World<Pc04Law>, ScenarioError> {
        let mut p = Particles::new();
        for (k, e) in self.particles.iter().enumerate() {
            let spec = ParticleSpec {
                position: e.position.into(),
                velocity: e.velocity.into(),
                angular_velocity: e.angular_velocity,
                radius: e.radius,
                mass: e.mass,
                species: e.species,
                fixed: e.fixed,
            };
            p.push(spec).map_err(|err| {
                ScenarioError::invalid(format!("particles[{k}]"), k as f64, err.to_string())
            })?;
        }
        for l in &self.lattices {
            let mut rng = Pcg64::seed_from_u64(l.seed);
            for r in 0..l.rows {
                for c in 0..l.columns {
                    let jitter = Vector2::new(
                        2.0 * rng.random::<f64>() - 1.0,
                        2.0 * rng.random::<f64>() - 1.0,
                    ) * l.jitter_m;
                    let mut spec = ParticleSpec::at_rest(
                        Vector2::new(
                            l.origin[0] + c as f64 * l.pitch_m,
                            l.origin[1] + r as f64 * l.pitch_m,
                        ) + jitter,
                        l.radius_m,
                        l.mass_kg,
                        l.species,
                    );
                    spec.velocity = Vector2::new(
                        2.0 * rng.random::<f64>() - 1.0,
                        2.0 * rng.random::<f64>() - 1.0,
                    ) * l.speed_m_per_s;
                    p.push(spec)?;
                }
            }
        }
        let walls = self
            .walls
            .iter()
            .map(|w| Wall::new(w.point.into(), w.normal.into()))
            .collect::<Result<Vec<_>, _>>()?;
        let params = SimParams {
            dt: self.dt_s,
            gravity: self.gravity_m_per_s2.into(),
            integrator: self.integrator,
            skin: self.skin_m,
            max_overlap_ratio: self.max_overlap_ratio,
            time_step_guard: if self.override_dt_guard {
                TimeStepGuard::Override
            } else {
                TimeStepGuard::Enforce
            },
            drag_rate: 0.0,
            max_impact_speed: self.max_impact_speed_m_per_s,
        };
        Ok(World::new(p, walls, self.law, params)?)
    }
}

//! Bed preparation: a seeded loose lattice fill that settles under gravity ([physics §7 recipe](dem_core::physics)).
//!
//! Protocol (each phase configurable):
//! 1. **fill**: N₁ small + N₂ large grains in random (seeded) order on a square lattice of
//!    pitch `pitch_factor` × d₂ filling the box width row by row, with small random velocities;
//! 2. **collapse**: paper law at `settle_dt`, until KE/N < `collapse_ke_over_m1gd1` m₁gd₁
//!    (at least `collapse_min_s`, at most `collapse_max_s`);
//! 3. **drag**: the same plus a global drag of `drag_rate` for `drag_s` (preparation only);
//! 4. **relax**: paper law, no drag, at `relax_dt`, at least `relax_s` and until KE/N <
//!    `relax_ke_over_m1gd1` m₁gd₁ (at most `relax_max_s`): the state a drop starts from.
//!
//! With `settle_tangential_stiffness_ratio` > 0, collapse and drag add a Cundall–Strack
//! tangential spring to the law ([`CundallStrackLaw`]): static friction holds the arches of
//! the fill, which gives a looser bed; the relaxation is the paper's law as always.
//!
//! The law is a type parameter (`BedConfig<L>`, PC04's by default): any [`ContactLaw`] runs
//! the same four phases ([`BedConfig::with_law`]). The two settling knobs that modify PC04's
//! law (`settle_tangential_stiffness_ratio`, `settle_friction`) apply to it only.

use dem_core::law::{ContactLaw, CundallStrackLaw, Pc04Law};
use dem_core::nalgebra::Vector2;
use dem_core::particles::{ParticleSpec, Particles};
use dem_core::walls::open_box;
use dem_core::world::{SimParams, World};
use std::time::Instant;

use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::error::ScenarioError;
use crate::grains::{
    DiskKind, LARGE_GRAIN, M1_G_D1, PC04_WIDTH, SMALL_GRAIN, SPECIES_LARGE, SPECIES_SMALL,
};
use crate::progress::{Control, ProgressInfo, ProgressSink};
use crate::step_preset::StepPreset;
use dem_core::integrate::Integrator;

/// Everything that defines a prepared bed. Same config (seed included) ⇒ same bed, bit for bit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BedConfig<L = Pc04Law> {
    /// RNG seed of the fill (species order, jitter, initial velocities).
    pub seed: u64,
    /// Number of small grains (PC04: 12 600).
    pub n_small: usize,
    /// Number of large grains (PC04: 2 400).
    pub n_large: usize,
    /// Small grain kind.
    pub small: DiskKind,
    /// Large grain kind.
    pub large: DiskKind,
    /// Box width, m (PC04: 225 d₁ = 1.026 m).
    pub width_m: f64,
    /// Lattice pitch in units of the large diameter.
    pub pitch_factor: f64,
    /// Random initial speed scale, m/s.
    pub initial_speed_m_per_s: f64,
    /// Contact law used throughout.
    pub law: L,
    /// Time step of collapse and drag phases, s.
    pub settle_dt_s: f64,
    /// Collapse ends once KE/N falls below this multiple of m₁gd₁.
    pub collapse_ke_over_m1gd1: f64,
    /// Minimum collapse time, s.
    pub collapse_min_s: f64,
    /// Maximum collapse time, s.
    pub collapse_max_s: f64,
    /// Global drag rate of the drag phase, 1/s.
    pub drag_rate: f64,
    /// Duration of the drag phase, s.
    pub drag_s: f64,
    /// Time step of the final relaxation (the drop's dt), s.
    pub relax_dt_s: f64,
    /// Minimum duration of the final relaxation, s.
    pub relax_s: f64,
    /// The final relaxation ends once KE/N falls below this multiple of m₁gd₁.
    pub relax_ke_over_m1gd1: f64,
    /// Maximum duration of the final relaxation, s.
    pub relax_max_s: f64,
    /// k_t / k of a Cundall–Strack tangential spring during collapse and drag (0: the paper's
    /// law throughout, the default; LAMMPS's usual ratio is 2/7). PC04's law only.
    pub settle_tangential_stiffness_ratio: f64,
    /// Coulomb coefficient μ during collapse and drag (`None`, the default: the law's μ
    /// throughout). With the tangential spring, a higher μ holds looser arches (a looser
    /// bed); the relaxation and everything after it use the law's μ. PC04's law only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub settle_friction: Option<f64>,
    /// Whether the final relaxation also runs under the collapse's law (tangential spring,
    /// `settle_friction`), so that a loose bed comes to rest as prepared instead of creeping
    /// under the paper's viscous tangential force; the saved bed carries the paper's law
    /// either way. Default false: relaxation under the paper's law.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub relax_under_settle_law: bool,
    /// Integration scheme of every phase (default: the half-step integrator).
    pub integrator: Integrator,
}

impl<L: ContactLaw + Default> Default for BedConfig<L> {
    /// PC04's bed of seed 1 ([`BedConfig::pc04`]) under `L::default()`.
    fn default() -> Self {
        BedConfig::pc04(1).with_law(L::default())
    }
}

/// Bulk area fraction a bed of the spec's preparation settles at (0.840 measured), the
/// fraction [`BedConfig::scaled`] counts its grains for.
pub const DENSE_FILL_FRACTION: f64 = 0.84;

impl BedConfig<Pc04Law> {
    /// PC04's bed: 12 600 + 2 400 grains, W = 225 d₁, with `seed`.
    pub fn pc04(seed: u64) -> Self {
        Self {
            seed,
            n_small: 12_600,
            n_large: 2_400,
            small: SMALL_GRAIN,
            large: LARGE_GRAIN,
            width_m: PC04_WIDTH,
            pitch_factor: 1.1,
            initial_speed_m_per_s: 0.05,
            law: Pc04Law::paper(),
            settle_dt_s: 5e-6,
            collapse_ke_over_m1gd1: 1e-2,
            collapse_min_s: 0.3,
            collapse_max_s: 1.5,
            drag_rate: 20.0,
            drag_s: 0.2,
            relax_dt_s: 1e-6,
            relax_s: 0.02,
            relax_ke_over_m1gd1: 5e-5,
            relax_max_s: 0.1,
            settle_tangential_stiffness_ratio: 0.0,
            settle_friction: None,
            relax_under_settle_law: false,
            integrator: Integrator::HalfStepVelocity,
        }
    }

    /// A smaller bed with the same composition (84 % small by number) and grain sizes:
    /// `width_d1` small diameters wide, about `height_d1` small diameters high at φ ≈ 0.84.
    pub fn scaled(seed: u64, width_d1: f64, height_d1: f64) -> Self {
        Self::scaled_at(seed, width_d1, height_d1, DENSE_FILL_FRACTION)
    }

    /// [`Self::scaled`] for a bed expected to settle at the bulk area fraction `phi`: the
    /// number of grains that fills `width_d1` × `height_d1` at `phi` (a looser preparation
    /// needs fewer grains for the same height).
    pub fn scaled_at(seed: u64, width_d1: f64, height_d1: f64, phi: f64) -> Self {
        let base = Self::pc04(seed);
        let d1 = base.small.diameter;
        let mean_area = 0.84 * std::f64::consts::PI / 4.0 * d1 * d1
            + 0.16 * std::f64::consts::PI / 4.0 * base.large.diameter * base.large.diameter;
        // saturating: an absurd size becomes a huge count that `validate` refuses with the cap
        let n = (phi * width_d1 * height_d1 * d1 * d1 / mean_area)
            .round()
            .clamp(0.0, (usize::MAX / 4) as f64) as usize;
        let n_large = (0.16 * n as f64).round() as usize;
        Self {
            n_small: n - n_large,
            n_large,
            width_m: width_d1 * d1,
            ..base
        }
    }

    /// PC04's four phases, with its settling knobs (the code every committed PC04 bed was
    /// made by).
    fn prepare_pc04(
        &self,
        progress: &mut dyn ProgressSink,
    ) -> Result<(World<Pc04Law>, Vec<PhaseLog>), ScenarioError> {
        let particles = self.fill()?;
        let params = SimParams {
            dt: self.settle_dt_s,
            integrator: self.integrator,
            ..SimParams::default()
        };
        let mut log = Vec::new();
        let settle_law = Pc04Law {
            friction: self.settle_friction.unwrap_or(self.law.friction),
            ..self.law
        };
        let in_settle_law = self.relax_under_settle_law;
        let mut world = if self.settle_tangential_stiffness_ratio > 0.0 {
            let law = CundallStrackLaw {
                base: settle_law,
                tangential_stiffness_ratio: self.settle_tangential_stiffness_ratio,
            };
            let world = World::new(particles, open_box(self.width_m), law, params)?;
            let mut world = self.settle(world, &mut log, progress)?;
            if in_settle_law {
                self.relax(&mut world, &mut log, progress)?;
            }
            world.with_law(self.law)?
        } else {
            let world = World::new(particles, open_box(self.width_m), settle_law, params)?;
            let mut world = self.settle(world, &mut log, progress)?;
            if in_settle_law {
                self.relax(&mut world, &mut log, progress)?;
            }
            world.set_law(self.law)?;
            world
        };
        if !in_settle_law {
            self.relax(&mut world, &mut log, progress)?;
        }
        Ok((world, log))
    }
}

impl<L: ContactLaw> BedConfig<L> {
    /// The same bed under another contact law (every other field unchanged).
    pub fn with_law<M: ContactLaw>(self, law: M) -> BedConfig<M> {
        BedConfig {
            seed: self.seed,
            n_small: self.n_small,
            n_large: self.n_large,
            small: self.small,
            large: self.large,
            width_m: self.width_m,
            pitch_factor: self.pitch_factor,
            initial_speed_m_per_s: self.initial_speed_m_per_s,
            law,
            settle_dt_s: self.settle_dt_s,
            collapse_ke_over_m1gd1: self.collapse_ke_over_m1gd1,
            collapse_min_s: self.collapse_min_s,
            collapse_max_s: self.collapse_max_s,
            drag_rate: self.drag_rate,
            drag_s: self.drag_s,
            relax_dt_s: self.relax_dt_s,
            relax_s: self.relax_s,
            relax_ke_over_m1gd1: self.relax_ke_over_m1gd1,
            relax_max_s: self.relax_max_s,
            settle_tangential_stiffness_ratio: self.settle_tangential_stiffness_ratio,
            settle_friction: self.settle_friction,
            relax_under_settle_law: self.relax_under_settle_law,
            integrator: self.integrator,
        }
    }

    /// The same preparation with every phase (collapse, drag, relaxation) at time step
    /// `dt_s` (s) and with `integrator`; durations and rest criteria unchanged.
    pub fn with_step(self, dt_s: f64, integrator: Integrator) -> Self {
        Self {
            settle_dt_s: dt_s,
            relax_dt_s: dt_s,
            integrator,
            ..self
        }
    }

    /// The same preparation at a named preset's step and integrator (`--fast`), see
    /// [`Self::with_step`].
    pub fn with_preset(self, preset: &StepPreset) -> Self {
        self.with_step(preset.dt_s, preset.integrator)
    }

    /// Checks every field; errors name the field and the allowed range.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let pos = |name: &str, v: f64| ScenarioError::require_positive(&format!("bed.{name}"), v);
        let nonneg =
            |name: &str, v: f64| ScenarioError::require_non_negative(&format!("bed.{name}"), v);
        let total = self.n_small as f64 + self.n_large as f64;
        crate::limits::particle_count("bed.n_small + bed.n_large (from the bed size)", total)?;
        if self.n_small + self.n_large == 0 {
            return Err(ScenarioError::invalid(
                "bed.n_small + bed.n_large",
                0.0,
                ">= 1",
            ));
        }
        pos("small.diameter", self.small.diameter)?;
        pos("small.mass", self.small.mass)?;
        pos("large.diameter", self.large.diameter)?;
        pos("large.mass", self.large.mass)?;
        pos("settle_dt_s", self.settle_dt_s)?;
        pos("relax_dt_s", self.relax_dt_s)?;
        nonneg("collapse_min_s", self.collapse_min_s)?;
        pos("collapse_max_s", self.collapse_max_s)?;
        nonneg("drag_rate", self.drag_rate)?;
        nonneg("drag_s", self.drag_s)?;
        nonneg("relax_s", self.relax_s)?;
        nonneg("relax_max_s", self.relax_max_s)?;
        nonneg("relax_ke_over_m1gd1", self.relax_ke_over_m1gd1)?;
        nonneg("initial_speed_m_per_s", self.initial_speed_m_per_s)?;
        // the bounds of the law each becomes, named here (they were reported as law.*)
        let at_most = |name: &str, v: f64, max: f64| {
            nonneg(name, v)?;
            if v <= max {
                Ok(())
            } else {
                Err(ScenarioError::invalid(
                    format!("bed.{name}"),
                    v,
                    format!(">= 0 and <= {max:e}"),
                ))
            }
        };
        at_most(
            "settle_tangential_stiffness_ratio",
            self.settle_tangential_stiffness_ratio,
            1e3,
        )?;
        if let Some(mu) = self.settle_friction {
            at_most("settle_friction", mu, dem_core::law::MAX_LAW_PARAMETER)?;
        }
        if !(self.pitch_factor >= 1.0 && self.pitch_factor.is_finite()) {
            return Err(ScenarioError::invalid(
                "bed.pitch_factor",
                self.pitch_factor,
                ">= 1 (grains must not overlap)",
            ));
        }
        let pitch = self.pitch_factor * self.small.diameter.max(self.large.diameter);
        if self.width_m < 2.0 * pitch {
            return Err(ScenarioError::invalid(
                "bed.width_m",
                self.width_m,
                format!(">= two lattice pitches ({:.4} m)", 2.0 * pitch),
            ));
        }
        // the whole preparation, sized before it starts (it runs in 1 ms chunks)
        crate::limits::step_count(
            "bed.collapse_max_s + bed.drag_s (at bed.settle_dt_s)",
            self.collapse_max_s + self.drag_s,
            self.settle_dt_s,
        )?;
        crate::limits::step_count(
            "bed.relax_max_s (at bed.relax_dt_s)",
            self.relax_max_s.max(self.relax_s),
            self.relax_dt_s,
        )?;
        self.law.validate()?;
        Ok(())
    }

    /// The loose lattice fill (phase 1).
    pub fn fill(&self) -> Result<Particles, ScenarioError> {
        self.validate()?;
        let mut rng = Pcg64::seed_from_u64(self.seed);
        let mut kinds: Vec<u16> = std::iter::repeat_n(SPECIES_SMALL, self.n_small)
            .chain(std::iter::repeat_n(SPECIES_LARGE, self.n_large))
            .collect();
        kinds.shuffle(&mut rng);
        let pitch = self.pitch_factor * self.small.diameter.max(self.large.diameter);
        let columns = (self.width_m / pitch).floor() as usize;
        let margin = 0.5 * (self.width_m - columns as f64 * pitch);
        let jitter = 0.5 * (pitch - self.large.diameter).max(0.0);
        let mut particles = Particles::new();
        for (k, &species) in kinds.iter().enumerate() {
            let (col, row) = (k % columns, k / columns);
            let kind = if species == SPECIES_SMALL {
                self.small
            } else {
                self.large
            };
            let x =
                margin + (col as f64 + 0.5) * pitch + jitter * (2.0 * rng.random::<f64>() - 1.0);
            let y = (row as f64 + 0.5) * pitch + jitter * (2.0 * rng.random::<f64>() - 1.0);
            let mut spec =
                ParticleSpec::at_rest(Vector2::new(x, y), kind.radius(), kind.mass, species);
            spec.velocity = Vector2::new(
                2.0 * rng.random::<f64>() - 1.0,
                2.0 * rng.random::<f64>() - 1.0,
            ) * self.initial_speed_m_per_s;
            particles.push(spec)?;
        }
        Ok(particles)
    }

    /// Runs all four phases and returns the relaxed world (the config's law, dt =
    /// `relax_dt_s`).
    pub fn prepare(&self, progress: &mut dyn ProgressSink) -> Result<World<L>, ScenarioError> {
        self.prepare_logged(progress).map(|(world, _)| world)
    }

    /// As [`BedConfig::prepare`], also returning what each phase cost.
    pub fn prepare_logged(
        &self,
        progress: &mut dyn ProgressSink,
    ) -> Result<(World<L>, Vec<PhaseLog>), ScenarioError> {
        let any: &dyn std::any::Any = self;
        if let Some(pc04) = any.downcast_ref::<BedConfig<Pc04Law>>() {
            let (world, log) = pc04.prepare_pc04(progress)?;
            let world: Box<dyn std::any::Any> = Box::new(world);
            return match world.downcast::<World<L>>() {
                Ok(world) => Ok((*world, log)),
                Err(_) => Err(ScenarioError::Core(dem_core::error::DemError::Internal(
                    "a PC04 bed config did not give a PC04 world".into(),
                ))),
            };
        }
        if self.settle_tangential_stiffness_ratio > 0.0 {
            return Err(ScenarioError::invalid(
                "bed.settle_tangential_stiffness_ratio",
                self.settle_tangential_stiffness_ratio,
                "0 with a law other than PC04's (the knob adds a spring to PC04's law)",
            ));
        }
        if let Some(mu) = self.settle_friction {
            return Err(ScenarioError::invalid(
                "bed.settle_friction",
                mu,
                "unset with a law other than PC04's (the knob changes PC04's μ)",
            ));
        }
        let particles = self.fill()?;
        // the fastest impact of the preparation: a grain falling from the top of the fill
        let top = particles.y.iter().copied().fold(0.0, f64::max);
        let fall = (2.0 * SimParams::default().gravity.norm() * top).sqrt();
        let params = SimParams {
            dt: self.settle_dt_s,
            integrator: self.integrator,
            max_impact_speed: (fall + 2.0 * self.initial_speed_m_per_s)
                .clamp(0.1, dem_core::world::MAX_IMPACT_SPEED),
            ..SimParams::default()
        };
        let mut log = Vec::new();
        let world = World::new(particles, open_box(self.width_m), self.law.clone(), params)?;
        let mut world = self.settle(world, &mut log, progress)?;
        self.relax(&mut world, &mut log, progress)?;
        Ok((world, log))
    }

    /// The final relaxation (phase 4) at `relax_dt_s` under the law of `world`.
    fn relax<W: ContactLaw>(
        &self,
        world: &mut World<W>,
        log: &mut Vec<PhaseLog>,
        progress: &mut dyn ProgressSink,
    ) -> Result<(), ScenarioError> {
        world.set_params(SimParams {
            dt: self.relax_dt_s,
            drag_rate: 0.0,
            ..*world.params()
        })?;
        let relax = [
            self.relax_s,
            self.relax_max_s.max(self.relax_s),
            self.relax_ke_over_m1gd1,
        ];
        log.push(adaptive_phase(world, "relax", relax, progress)?);
        Ok(())
    }

    /// Collapse and drag (phases 2–3) under the law of `world`.
    fn settle<W: ContactLaw>(
        &self,
        mut world: World<W>,
        log: &mut Vec<PhaseLog>,
        progress: &mut dyn ProgressSink,
    ) -> Result<World<W>, ScenarioError> {
        let collapse = [
            self.collapse_min_s,
            self.collapse_max_s,
            self.collapse_ke_over_m1gd1,
        ];
        log.push(adaptive_phase(&mut world, "collapse", collapse, progress)?);
        world.edit_particles(|p| p.sort_spatially(self.large.diameter))??;
        if self.drag_s > 0.0 && self.drag_rate > 0.0 {
            world.set_params(SimParams {
                drag_rate: self.drag_rate,
                ..*world.params()
            })?;
            // fixed duration: a KE limit of 0 is never reached
            log.push(adaptive_phase(
                &mut world,
                "drag",
                [self.drag_s, self.drag_s, 0.0],
                progress,
            )?);
        }
        Ok(world)
    }
}

/// What one preparation phase cost.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhaseLog {
    /// Phase name.
    pub phase: String,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// Time step, s.
    pub dt_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock time, s.
    pub wall_s: f64,
    /// KE per particle at the end, in units of m₁ g d₁.
    pub final_ke_over_m1gd1: f64,
}

/// Runs `world` for `duration` (s) of simulated time.
pub fn run_for<L: dem_core::law::ContactLaw>(
    world: &mut World<L>,
    duration: f64,
) -> Result<(), ScenarioError> {
    let steps = crate::limits::step_count("phase duration", duration, world.params().dt)?;
    world.run(steps)?;
    Ok(())
}

/// Runs at least `min_s`, then until KE/N < `ke_limit` m₁gd₁, at most `max_s` (`[min, max, limit]`),
/// reporting progress every simulated millisecond.
fn adaptive_phase<L: ContactLaw>(
    world: &mut World<L>,
    name: &str,
    [min_s, max_s, ke_limit]: [f64; 3],
    progress: &mut dyn ProgressSink,
) -> Result<PhaseLog, ScenarioError> {
    let start = Instant::now();
    let first_step = world.step_count();
    let n = world.particles().len() as f64;
    let mut t = 0.0;
    let mut ke = world.particles().kinetic_energy() / n;
    while t < max_s - 1e-9 {
        run_for(world, 1e-3)?;
        t += 1e-3;
        ke = world.particles().kinetic_energy() / n;
        let info = ProgressInfo {
            phase: name,
            done_s: t,
            total_s: max_s,
            kinetic_energy_per_particle_j: ke,
        };
        if progress.report(&info) == Control::Stop {
            return Err(ScenarioError::Interrupted {
                phase: name.into(),
                time_s: t,
            });
        }
        if t >= min_s - 1e-9 && ke < ke_limit * M1_G_D1 {
            break;
        }
    }
    let steps = world.step_count() - first_step;
    Ok(PhaseLog {
        phase: name.into(),
        // the chunks are whole steps (63 of 16 µs make 1.008 ms): count what was stepped
        simulated_s: steps as f64 * world.params().dt,
        dt_s: world.params().dt,
        steps,
        wall_s: start.elapsed().as_secs_f64(),
        final_ke_over_m1gd1: ke / M1_G_D1,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_preparation_friction_is_validated_and_optional() {
        // 1e300 was taken here and refused later as law.friction
        for bad in [-0.1, f64::NAN, f64::INFINITY, 1e300] {
            let config = BedConfig {
                settle_friction: Some(bad),
                ..BedConfig::pc04(1)
            };
            let err = config.validate().unwrap_err().to_string();
            assert!(err.contains("bed.settle_friction"), "{err}");
        }
        // configs written before the field existed read as the paper's preparation
        let json = serde_json::to_string(&BedConfig::pc04(3)).unwrap();
        assert!(!json.contains("settle_friction") && !json.contains("relax_under_settle_law"));
        let back: BedConfig = serde_json::from_str(&json).unwrap();
        assert_eq!(back, BedConfig::pc04(3));
        assert!(back.settle_friction.is_none() && !back.relax_under_settle_law);
    }
}

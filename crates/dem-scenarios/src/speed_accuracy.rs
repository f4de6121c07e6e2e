//! The speed–accuracy chart ([physics §3](dem_core::physics)): for each time step and integrator (and
//! each model reduction), how wrong the model gets and what it costs.
//!
//! * **binary** — restitution of a head-on collision, mean and worst of evenly spaced onset
//!   phases, and contact duration, against the law's analytic values ([`binary_point`]);
//! * **gas** — largest relative energy error of an undamped, frictionless 200-disk gas in a
//!   box with gravity over 0.1 s ([`gas_point`]);
//! * **drop** — paper-level A/g (parabola fit) and final depth of a 238 cm/s drop at several
//!   impact abscissae, compared as means over the abscissae with a reference run at the
//!   smallest time step ([`drop_point`], [`assemble`]);
//! * **cost** — wall-clock seconds per simulated second of that drop.
//!
//! A point *fails* when its run stops with an error (blow-up, excessive overlap) or a
//! collision does not end; failures are kept in the chart, not dropped.

use dem_core::collision::{Disk, HeadOnCollision};
use dem_core::guard::TimeStepGuard;
use dem_core::integrate::Integrator;
use dem_core::law::Pc04Law;
use dem_core::nalgebra::Vector2;
use dem_core::observe::ContactRecord;
use dem_core::particles::{ParticleSpec, Particles};
use dem_core::sleep::SleepParams;
use dem_core::walls::Wall;
use dem_core::world::{SimParams, World};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::drop::{DropConfig, DropRun};
use crate::drop_summary::summarize;
use crate::grains::{LARGE_GRAIN, PROJECTILE, SMALL_GRAIN};
use crate::progress::Silent;

/// Reads a number that may have been written as `null` (serde_json writes NaN so) back as NaN,
/// so that cached failed points round-trip.
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// The time steps of the chart, µs ([physics §3](dem_core::physics)).
pub const CHART_DTS_US: [f64; 10] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 96.0];

fn disk(kind: crate::grains::DiskKind) -> Disk {
    Disk {
        mass: kind.mass,
        radius: kind.radius(),
    }
}

/// The binary pairs of the chart: small–small (stiffest grain pair) and small–projectile.
pub fn chart_pairs() -> Vec<(String, Disk, Option<Disk>)> {
    vec![
        (
            "small-small".into(),
            disk(SMALL_GRAIN),
            Some(disk(SMALL_GRAIN)),
        ),
        (
            "small-projectile".into(),
            disk(SMALL_GRAIN),
            Some(disk(PROJECTILE)),
        ),
    ]
}

/// Binary-collision accuracy at one time step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BinaryPoint {
    /// Which pair.
    pub pair: String,
    /// Time step, s.
    pub dt_s: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Mean over onset phases of (e − e_exact)/e_exact.
    #[serde(deserialize_with = "nan_if_null")]
    pub restitution_mean_error: f64,
    /// The phase with the largest |e − e_exact|/e_exact (signed).
    #[serde(deserialize_with = "nan_if_null")]
    pub restitution_worst_error: f64,
    /// Mean over phases of (t_c − t_c,exact)/t_c,exact.
    #[serde(deserialize_with = "nan_if_null")]
    pub duration_mean_error: f64,
    /// Some phase gave e > 1: the integration created energy.
    pub creates_energy: bool,
    /// Why the point failed, if it did.
    pub failed: Option<String>,
}

/// Head-on collisions at 1 m/s over `phases` onset phases.
pub fn binary_point(
    law: &Pc04Law,
    pair: &(String, Disk, Option<Disk>),
    dt: f64,
    integrator: Integrator,
    phases: usize,
) -> BinaryPoint {
    let mut point = BinaryPoint {
        pair: pair.0.clone(),
        dt_s: dt,
        integrator,
        restitution_mean_error: f64::NAN,
        restitution_worst_error: f64::NAN,
        duration_mean_error: f64::NAN,
        creates_energy: false,
        failed: None,
    };
    let (mut e_sum, mut t_sum, mut worst) = (0.0, 0.0, 0.0f64);
    for k in 0..phases {
        let run = HeadOnCollision {
            a: pair.1,
            b: pair.2,
            speed: 1.0,
            dt,
            integrator,
            onset_phase: k as f64 / phases as f64,
            time_step_guard: TimeStepGuard::Override,
        }
        .run(law);
        let out = match run {
            Ok(out) => out,
            Err(e) => {
                point.failed = Some(dem_core::error::report(&e));
                return point;
            }
        };
        let exact = out.predicted_restitution.unwrap_or(f64::NAN);
        let err = out.restitution / exact - 1.0;
        if !err.is_finite() {
            point.failed = Some(format!("restitution {} is not finite", out.restitution));
            return point;
        }
        point.creates_energy |= out.restitution > 1.0;
        e_sum += err;
        if err.abs() > worst.abs() {
            worst = err;
        }
        t_sum += out.contact_duration_s / out.predicted_contact_duration_s - 1.0;
    }
    point.restitution_mean_error = e_sum / phases as f64;
    point.restitution_worst_error = worst;
    point.duration_mean_error = t_sum / phases as f64;
    point
}

/// Energy conservation of an undamped gas at one time step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GasPoint {
    /// Time step, s.
    pub dt_s: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Largest |E(t) − E(0)|/E(0) over the run, sampled every max(10 µs, dt).
    #[serde(deserialize_with = "nan_if_null")]
    pub max_energy_error: f64,
    /// Why the point failed, if it did.
    pub failed: Option<String>,
}

/// A seeded 200-disk gas (20 % large disks) in a 0.12 m × 0.4 m closed box with gravity,
/// undamped and frictionless.
fn gas_world(dt: f64, integrator: Integrator) -> Result<World<Pc04Law>, crate::ScenarioError> {
    let law = Pc04Law {
        normal_damping_rate: 0.0,
        tangential_damping_rate: 0.0,
        ..Pc04Law::paper()
    };
    let mut rng = Pcg64::seed_from_u64(11);
    let pitch = 2.0 * LARGE_GRAIN.radius() * 0.98 * 1.05;
    let mut particles = Particles::new();
    for k in 0..200usize {
        let (ix, iy) = (k % 15, k / 15);
        let kind = if rng.random::<f64>() < 0.2 {
            LARGE_GRAIN
        } else {
            SMALL_GRAIN
        };
        let mut spec = ParticleSpec::at_rest(
            Vector2::new(0.01 + ix as f64 * pitch, 0.01 + iy as f64 * pitch),
            kind.radius(),
            kind.mass,
            0,
        );
        spec.velocity = Vector2::new(
            2.0 * rng.random::<f64>() - 1.0,
            2.0 * rng.random::<f64>() - 1.0,
        );
        particles.push(spec)?;
    }
    let walls = vec![
        Wall::floor(0.0),
        Wall::left(0.0),
        Wall::right(0.12),
        Wall::new([0.0, 0.4].into(), [0.0, -1.0].into())?,
    ];
    let params = SimParams {
        dt,
        integrator,
        time_step_guard: TimeStepGuard::Override,
        max_overlap_ratio: 1.0,
        ..SimParams::default()
    };
    Ok(World::new(particles, walls, law, params)?)
}

fn gas_energy(world: &mut World<Pc04Law>) -> f64 {
    let k = world.law().stiffness;
    let g = -world.params().gravity.y;
    let mut elastic = 0.0;
    world.observe_contacts(&mut |c: &ContactRecord| elastic += 0.5 * k * c.overlap * c.overlap);
    let p = world.particles();
    let potential: f64 = (0..p.len()).map(|i| p.mass[i] * g * p.y[i]).sum();
    p.kinetic_energy() + potential + elastic
}

/// The undamped gas for `duration` seconds at `dt`.
pub fn gas_point(dt: f64, integrator: Integrator, duration: f64) -> GasPoint {
    let mut point = GasPoint {
        dt_s: dt,
        integrator,
        max_energy_error: f64::NAN,
        failed: None,
    };
    let mut world = match gas_world(dt, integrator) {
        Ok(w) => w,
        Err(e) => {
            point.failed = Some(dem_core::error::report(&e));
            return point;
        }
    };
    let e0 = gas_energy(&mut world);
    let steps = (duration / dt).round().max(1.0) as u64;
    let every = (10e-6 / dt).round().max(1.0) as u64;
    let mut worst = 0.0f64;
    for s in 1..=steps {
        if let Err(e) = world.step() {
            point.failed = Some(dem_core::error::report(&e));
            return point;
        }
        if s % every == 0 || s == steps {
            worst = worst.max((gas_energy(&mut world) - e0).abs() / e0.abs());
        }
    }
    point.max_energy_error = worst;
    point
}

/// One paper-level drop of the chart.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DropPoint {
    /// "full" for the full model, else the model reduction's name.
    pub model: String,
    /// Time step, s.
    pub dt_s: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Impact abscissa, m.
    pub impact_x_m: f64,
    /// A/g from the parabola fit on the penetration window.
    #[serde(deserialize_with = "nan_if_null")]
    pub accel_over_g: f64,
    /// Depth at the end of the run, m.
    #[serde(deserialize_with = "nan_if_null")]
    pub depth_final_m: f64,
    /// Stopping time, s.
    pub t_stop_s: Option<f64>,
    /// PSD exponent (50 Hz–2 kHz), if the record covers the window.
    pub psd_exponent: Option<f64>,
    /// Simulated seconds (approach and drop).
    pub simulated_s: f64,
    /// Wall-clock seconds of the stepping.
    pub wall_s: f64,
    /// Worker threads.
    pub threads: usize,
    /// Why the run failed, if it did.
    pub failed: Option<String>,
}

impl DropPoint {
    /// Wall-clock seconds per simulated second.
    pub fn wall_per_simulated_s(&self) -> f64 {
        self.wall_s / self.simulated_s.max(1e-12)
    }
}

/// A 238 cm/s-style drop of `duration` seconds on `bed` at abscissa `impact_x`.
#[allow(clippy::too_many_arguments)]
pub fn drop_point(
    bed: World<Pc04Law>,
    model: &str,
    dt: f64,
    integrator: Integrator,
    impact_x: f64,
    v0: f64,
    duration: f64,
    sleep: Option<SleepParams>,
) -> DropPoint {
    let mut point = DropPoint {
        model: model.into(),
        dt_s: dt,
        integrator,
        impact_x_m: impact_x,
        accel_over_g: f64::NAN,
        depth_final_m: f64::NAN,
        t_stop_s: None,
        psd_exponent: None,
        simulated_s: 0.0,
        wall_s: 0.0,
        threads: dem_core::parallel::current_threads(),
        failed: None,
    };
    let config = DropConfig {
        v0_m_per_s: v0,
        duration_s: duration,
        dt_s: dt,
        integrator,
        impact_x_m: Some(impact_x),
        sample_interval_s: dt.max(1e-5),
        sleep,
        time_step_guard: TimeStepGuard::Override,
        ..DropConfig::default()
    };
    let t0 = bed.time();
    let mut run = match DropRun::new(bed, config) {
        Ok(r) => r,
        Err(e) => {
            point.failed = Some(dem_core::error::report(&e));
            return point;
        }
    };
    let result = run.run(&mut Silent);
    point.simulated_s = run.world().time() - t0;
    point.wall_s = run.wall_time_s();
    if let Err(e) = result {
        point.failed = Some(dem_core::error::report(&e));
        return point;
    }
    let s = summarize(&run, "completed");
    point.accel_over_g = s.accel_over_g_parabola;
    point.depth_final_m = s.depth_final_m;
    point.t_stop_s = s.t_stop_s;
    point.psd_exponent = s.psd_fits.first().map(|f| f.exponent);
    if !point.accel_over_g.is_finite() {
        point.failed = Some(
            s.kinematics_error
                .unwrap_or_else(|| "no A/g (record too short)".into()),
        );
    }
    point
}

/// The abscissae of a chart drop: the middle of the box and ± `spacing`.
pub fn abscissae(left: f64, right: f64, spacing: f64, count: usize) -> Vec<f64> {
    let mid = 0.5 * (left + right);
    let half = (count as f64 - 1.0) / 2.0;
    (0..count)
        .map(|k| mid + (k as f64 - half) * spacing)
        .collect()
}

/// Means over the abscissae of one (model, dt, integrator), relative to the reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DropSeries {
    /// "full" or the model reduction.
    pub model: String,
    /// Time step, s.
    pub dt_s: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Runs that completed.
    pub runs: usize,
    /// Mean A/g over the abscissae.
    #[serde(deserialize_with = "nan_if_null")]
    pub accel_over_g_mean: f64,
    /// Mean final depth, m.
    #[serde(deserialize_with = "nan_if_null")]
    pub depth_final_mean_m: f64,
    /// Sample standard deviation of A/g over the abscissae (the chaotic scatter).
    #[serde(deserialize_with = "nan_if_null")]
    pub accel_over_g_std: f64,
    /// Sample standard deviation of the final depth over the abscissae, m.
    #[serde(deserialize_with = "nan_if_null")]
    pub depth_final_std_m: f64,
    /// (mean A/g − reference)/reference.
    #[serde(deserialize_with = "nan_if_null")]
    pub accel_error: f64,
    /// (mean final depth − reference)/reference.
    #[serde(deserialize_with = "nan_if_null")]
    pub depth_error: f64,
    /// Mean wall-clock seconds per simulated second.
    #[serde(deserialize_with = "nan_if_null")]
    pub wall_per_simulated_s: f64,
    /// Why a run of the series failed, if one did (the series then has no errors).
    pub failed: Option<String>,
}

/// Everything the chart shows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpeedAccuracyChart {
    /// The reference drop series (smallest dt; a "full-bed" spot check is measured against its
    /// own smallest dt).
    pub reference: String,
    /// Binary-collision points.
    pub binary: Vec<BinaryPoint>,
    /// Undamped-gas points.
    pub gas: Vec<GasPoint>,
    /// Every drop run.
    pub drops: Vec<DropPoint>,
    /// Drop means per (model, dt, integrator) against the reference.
    pub drop_series: Vec<DropSeries>,
    /// The engine's default configuration (marked on the chart).
    pub default_configuration: String,
}

/// Groups the drop runs into series and measures them against the reference series
/// (`reference_dt`, `reference_integrator`, full model).
pub fn assemble(
    binary: Vec<BinaryPoint>,
    gas: Vec<GasPoint>,
    drops: Vec<DropPoint>,
    reference_dt: f64,
    reference_integrator: Integrator,
) -> SpeedAccuracyChart {
    let mut keys: Vec<(String, u64, Integrator)> = Vec::new();
    for d in &drops {
        let key = (d.model.clone(), d.dt_s.to_bits(), d.integrator);
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    let series_of = |(model, dt, integrator): &(String, u64, Integrator)| {
        let runs: Vec<&DropPoint> = drops
            .iter()
            .filter(|d| &d.model == model && d.dt_s.to_bits() == *dt && d.integrator == *integrator)
            .collect();
        let failed = runs.iter().find_map(|d| d.failed.clone());
        let ok: Vec<&&DropPoint> = runs.iter().filter(|d| d.failed.is_none()).collect();
        let mean = |f: &dyn Fn(&DropPoint) -> f64| {
            if ok.is_empty() || failed.is_some() {
                f64::NAN
            } else {
                ok.iter().map(|d| f(d)).sum::<f64>() / ok.len() as f64
            }
        };
        let std = |f: &dyn Fn(&DropPoint) -> f64| {
            let m = mean(f);
            if ok.len() < 2 || !m.is_finite() {
                f64::NAN
            } else {
                (ok.iter().map(|d| (f(d) - m).powi(2)).sum::<f64>() / (ok.len() - 1) as f64).sqrt()
            }
        };
        DropSeries {
            model: model.clone(),
            dt_s: f64::from_bits(*dt),
            integrator: *integrator,
            runs: ok.len(),
            accel_over_g_mean: mean(&|d| d.accel_over_g),
            depth_final_mean_m: mean(&|d| d.depth_final_m),
            accel_over_g_std: std(&|d| d.accel_over_g),
            depth_final_std_m: std(&|d| d.depth_final_m),
            accel_error: f64::NAN,
            depth_error: f64::NAN,
            wall_per_simulated_s: runs.iter().map(|d| d.wall_per_simulated_s()).sum::<f64>()
                / runs.len().max(1) as f64,
            failed,
        }
    };
    let mut drop_series: Vec<DropSeries> = keys.iter().map(series_of).collect();
    let reference = drop_series
        .iter()
        .find(|s| {
            s.model == "full"
                && s.dt_s.to_bits() == reference_dt.to_bits()
                && s.integrator == reference_integrator
        })
        .cloned();
    // a spot check on another bed ("full-bed") is measured against its own smallest dt
    let spot_reference = drop_series
        .iter()
        .filter(|s| s.model == "full-bed" && s.failed.is_none())
        .min_by(|a, b| a.dt_s.total_cmp(&b.dt_s))
        .cloned();
    for s in &mut drop_series {
        let r = if s.model == "full-bed" {
            spot_reference.as_ref()
        } else {
            reference.as_ref()
        };
        if let Some(r) = r {
            s.accel_error = s.accel_over_g_mean / r.accel_over_g_mean - 1.0;
            s.depth_error = s.depth_final_mean_m / r.depth_final_mean_m - 1.0;
        }
    }
    SpeedAccuracyChart {
        reference: format!(
            "full model, {reference_integrator:?}, dt = {:.2e} s",
            reference_dt
        ),
        binary,
        gas,
        drops,
        drop_series,
        default_configuration: "full model, HalfStepVelocity, dt = 1.00e-6 s".into(),
    }
}

//! The projectile drop of PC04 ([physics §5](dem_core::physics)): launch just above the surface with speed v₀
//! at first contact, t = 0 at the first step with a projectile–grain overlap, and recording.

use std::time::Instant;

use dem_core::guard::TimeStepGuard;
use dem_core::integrate::Integrator;
use dem_core::law::{ContactLaw, NormalDamping, Pc04Law};
use dem_core::nalgebra::Vector2;
use dem_core::observe::{Body, ContactRecord, ParticleObserver};
use dem_core::particles::ParticleSpec;
use dem_core::sleep::SleepParams;
use dem_core::world::{SimParams, World};

use serde::{Deserialize, Serialize};

use crate::bed::run_for;
use crate::bed_metrics::{surface_heights, SurfaceHeights};
use crate::csv_stream::CsvStream;
use crate::error::ScenarioError;
use crate::grains::{DiskKind, PROJECTILE, SPECIES_PROJECTILE};
use crate::progress::{Control, ProgressInfo, ProgressSink};

/// Most bins the drop's surface profile (bins of 0.1 d1 up to the bed's top) may have.
pub const MAX_PROFILE_BINS: f64 = 1e7;

/// How a drop is launched and what is recorded. Defaults follow [physics §5.](dem_core::physics)
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DropConfig {
    /// Speed at first contact v₀, m/s.
    pub v0_m_per_s: f64,
    /// Impact abscissa, m (`None`: the middle of the box).
    pub impact_x_m: Option<f64>,
    /// Gap between the projectile bottom and the highest grain under it at launch, m.
    pub gap_m: f64,
    /// Simulated time after first contact, s.
    pub duration_s: f64,
    /// Requested cadence of the time series (forces block-averaged over it), s. The record
    /// samples every whole number of steps nearest to it (at least one step): see
    /// [`DropConfig::actual_sample_interval_s`].
    pub sample_interval_s: f64,
    /// The projectile.
    pub projectile: DiskKind,
    /// Time step, s.
    pub dt_s: f64,
    /// Integration scheme.
    pub integrator: Integrator,
    /// The named preset `dt_s` and `integrator` come from, if any (e.g. `--fast`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preset: Option<crate::step_preset::PresetRecord>,
    /// Override of the bed law's normal damping (`None`: keep the bed's).
    pub normal_damping: Option<NormalDamping>,
    /// Relaxation of the bed at the drop's law and dt before launch, s.
    pub relax_s: f64,
    /// Centre times of the P(F) samples (Fig. 5), s.
    pub pdf_times_s: Vec<f64>,
    /// Half width of the pooling window around each P(F) time, s.
    pub pdf_half_window_s: f64,
    /// Interval between pooled P(F) snapshots, s.
    pub pdf_every_s: f64,
    /// Window in which every projectile contact force is recorded (Fig. 4), s.
    pub contact_window_s: [f64; 2],
    /// Times of the force-chain pictures (Fig. 1), s.
    pub picture_times_s: Vec<f64>,
    /// Far-field sleeping (a model reduction; `None`, the default, is the full model). The
    /// projectile never sleeps.
    pub sleep: Option<SleepParams>,
    /// Whether a dt above the stability limit is refused (override only for stability studies).
    pub time_step_guard: TimeStepGuard,
}

impl Default for DropConfig {
    fn default() -> Self {
        Self {
            v0_m_per_s: 2.38,
            impact_x_m: None,
            gap_m: 5e-4,
            duration_s: 0.25,
            sample_interval_s: 1e-5,
            projectile: PROJECTILE,
            dt_s: 1e-6,
            integrator: Integrator::HalfStepVelocity,
            preset: None,
            normal_damping: None,
            relax_s: 0.0,
            pdf_times_s: vec![0.02, 0.05, 0.12, 0.20],
            pdf_half_window_s: 1e-3,
            pdf_every_s: 2e-4,
            contact_window_s: [0.100, 0.108],
            picture_times_s: vec![0.01, 0.05, 0.2],
            sleep: None,
            time_step_guard: TimeStepGuard::Enforce,
        }
    }
}

/// The name of a [`DropConfig`] field in messages: its key in a scene file (`drop.NAME`) and,
/// where `dem drop` has one, the flag that sets it.
fn drop_key(name: &str) -> String {
    let flag = match name {
        "v0_m_per_s" => Some("--v0"),
        "duration_s" => Some("--duration"),
        "dt_s" => Some("--dt"),
        "relax_s" => Some("--relax"),
        "impact_x_m" => Some("--impact-x"),
        _ => None,
    };
    match flag {
        Some(f) => format!("drop.{name} ({f})"),
        None => format!("drop.{name}"),
    }
}

impl DropConfig {
    /// Steps per sample of the time series: the whole number nearest to
    /// `sample_interval_s / dt_s`, at least 1.
    pub fn steps_per_sample(&self) -> u64 {
        (self.sample_interval_s / self.dt_s).round().max(1.0) as u64
    }

    /// The cadence the record really has, s: `steps_per_sample() · dt_s`, or exactly
    /// `sample_interval_s` when that product equals it to round-off. A spectrum must use this,
    /// not the request (at dt = 4 µs a 10 µs request samples every 3 steps, 12 µs).
    pub fn actual_sample_interval_s(&self) -> f64 {
        let actual = self.steps_per_sample() as f64 * self.dt_s;
        if ((actual - self.sample_interval_s) / self.sample_interval_s).abs() < 1e-9 {
            self.sample_interval_s
        } else {
            actual
        }
    }

    /// Checks the fields; errors name the field and the allowed range.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let pos = |name: &str, v: f64| ScenarioError::require_positive(&drop_key(name), v);
        pos("v0_m_per_s", self.v0_m_per_s)?;
        pos("gap_m", self.gap_m)?;
        pos("duration_s", self.duration_s)?;
        pos("sample_interval_s", self.sample_interval_s)?;
        pos("projectile.diameter", self.projectile.diameter)?;
        pos("projectile.mass", self.projectile.mass)?;
        pos("dt_s", self.dt_s)?;
        crate::limits::step_count(&drop_key("duration_s"), self.duration_s, self.dt_s)?;
        pos("pdf_every_s", self.pdf_every_s)?;
        if let Some(sleep) = &self.sleep {
            sleep.validate()?;
        }
        if !(self.relax_s.is_finite() && self.relax_s >= 0.0) {
            return Err(ScenarioError::invalid(
                drop_key("relax_s"),
                self.relax_s,
                "finite and >= 0",
            ));
        }
        if self.duration_s < self.sample_interval_s {
            return Err(ScenarioError::invalid(
                drop_key("duration_s"),
                self.duration_s,
                format!(
                    ">= one sample interval ({} s): a shorter drop records nothing",
                    self.sample_interval_s
                ),
            ));
        }
        if let Some(x) = self.impact_x_m {
            if !x.is_finite() {
                return Err(ScenarioError::invalid(
                    drop_key("impact_x_m"),
                    x,
                    "finite (m)",
                ));
            }
        }
        Ok(())
    }
}

/// Header of the time-series CSV (`timeseries.csv`).
pub const SAMPLE_CSV_HEADER: &str = "t_s,depth_m,velocity_m_per_s,force_y_n,x_m";

impl DropSample {
    /// This sample as a row of the time-series CSV (no newline).
    pub fn csv_row(&self) -> String {
        format!(
            "{:.6e},{:.9e},{:.9e},{:.9e},{:.9e}",
            self.t_s, self.depth_m, self.velocity_m_per_s, self.force_y_n, self.x_m
        )
    }
}

/// One sample of the time series (t = 0 at first contact).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DropSample {
    /// Time since first contact, s.
    pub t_s: f64,
    /// Depth of the projectile bottom below the surface, m (positive down).
    pub depth_m: f64,
    /// Downward speed, m/s.
    pub velocity_m_per_s: f64,
    /// y force of the grains on the projectile, averaged over the sample interval, N.
    pub force_y_n: f64,
    /// Projectile x, m.
    pub x_m: f64,
}

/// One grain's contact force on the projectile (Fig. 4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProjectileContact {
    /// Time, s.
    pub t_s: f64,
    /// Stable id of the grain.
    pub grain_id: u32,
    /// y component of the force on the projectile, N.
    pub force_y_n: f64,
    /// Projectile depth at that time, m.
    pub depth_m: f64,
}

/// Header of the per-grain projectile force CSV (`projectile_contacts.csv`).
pub const PROJECTILE_CONTACT_CSV_HEADER: &str = "t_s,grain_id,force_y_n,depth_m";

impl ProjectileContact {
    /// This contact as a row of the projectile force CSV (no newline).
    pub fn csv_row(&self) -> String {
        format!(
            "{:.6e},{},{:.6e},{:.6e}",
            self.t_s, self.grain_id, self.force_y_n, self.depth_m
        )
    }
}

/// Header of the half-disk force CSV (`force_samples.csv`).
pub const FORCE_SAMPLE_CSV_HEADER: &str = "target_time_s,t_s,normal_force_n,elastic_force_n";

impl ForceSample {
    /// One CSV row (no newline) per contact of this snapshot.
    pub fn csv_rows(&self) -> impl Iterator<Item = String> + '_ {
        self.normal_n.iter().zip(&self.elastic_n).map(|(n, e)| {
            format!(
                "{},{:.6e},{:.6e},{:.6e}",
                self.target_time_s, self.t_s, n, e
            )
        })
    }
}

/// Normal forces of grain–grain contacts in the 1.5 D half-disk below the projectile (Fig. 5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForceSample {
    /// The P(F) time this snapshot is pooled into, s.
    pub target_time_s: f64,
    /// Snapshot time, s.
    pub t_s: f64,
    /// F_n including damping, N.
    pub normal_n: Vec<f64>,
    /// Elastic part kδ, N.
    pub elastic_n: Vec<f64>,
}

/// Per-grain summed normal-force magnitudes at one time (Fig. 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForcePicture {
    /// Time, s.
    pub t_s: f64,
    /// x of every particle, m.
    pub x_m: Vec<f64>,
    /// y of every particle, m.
    pub y_m: Vec<f64>,
    /// Radius of every particle, m.
    pub radius_m: Vec<f64>,
    /// Species of every particle.
    pub species: Vec<u16>,
    /// Σ |F_n| over the particle's contacts, N.
    pub force_sum_n: Vec<f64>,
}

/// Everything a drop records.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DropRecord {
    /// Time series.
    pub samples: Vec<DropSample>,
    /// Projectile contacts in the Fig. 4 window.
    pub projectile_contacts: Vec<ProjectileContact>,
    /// Fig. 5 snapshots.
    pub force_samples: Vec<ForceSample>,
    /// Fig. 1 pictures.
    pub pictures: Vec<ForcePicture>,
    /// Speed at first contact, m/s.
    pub impact_speed_m_per_s: Option<f64>,
    /// Peak |F_y| on the projectile (per step), N.
    pub peak_force_n: f64,
    /// Warnings of the engine during the run (time step, overlaps above 0.5 R).
    pub warnings: Vec<String>,
}

impl DropRecord {
    /// All normal forces (N, damping included) pooled into the P(F) time `target_time_s`.
    pub fn pooled_normal_forces(&self, target_time_s: f64) -> Vec<f64> {
        self.force_samples
            .iter()
            .filter(|f| f.target_time_s == target_time_s)
            .flat_map(|f| f.normal_n.iter().copied())
            .collect()
    }
}

/// A drop in progress: build it on a prepared bed, run it, read the record. The drop runs
/// under any contact law `L` (PC04's by default, [`DropRun::new`]; another with
/// [`DropRun::with_law`]), monomorphised: the PC04 drop pays nothing for the choice.
pub struct DropRun<L: ContactLaw = Pc04Law> {
    world: World<L>,
    config: DropConfig,
    projectile: usize,
    ids: Vec<u32>,
    surface: SurfaceHeights,
    impact_x: f64,
    record: DropRecord,
    contact_step: Option<u64>,
    wall_time_s: f64,
    steps_run: u64,
    /// The time series, written as it is taken (see [`DropRun::stream_samples`]).
    sample_stream: CsvStream,
    /// Per-grain projectile forces, written as they are taken.
    contact_stream: CsvStream,
    /// Half-disk force snapshots, written as they are taken.
    force_stream: CsvStream,
}

impl DropRun<Pc04Law> {
    /// Adds the projectile above `bed` (a relaxed bed world) at the launch point of [physics §5.1](dem_core::physics);
    /// the drop keeps the bed's law, with `config.normal_damping` if given.
    pub fn new(bed: World<Pc04Law>, config: DropConfig) -> Result<Self, ScenarioError> {
        let mut law = *bed.law();
        if let Some(d) = config.normal_damping {
            law.normal_damping = d;
        }
        Self::with_law(bed, law, config)
    }
}

impl<L: ContactLaw> DropRun<L> {
    /// As [`DropRun::new`], the drop (and `config.relax_s`'s relaxation) under `law`
    /// instead of the bed's (`config.normal_damping` does not apply: it is `law`'s). Per-
    /// contact history, if `law` has any, starts empty: the bed is read as unloaded
    /// tangentially.
    pub fn with_law<B: ContactLaw>(
        bed: World<B>,
        law: L,
        config: DropConfig,
    ) -> Result<Self, ScenarioError> {
        config.validate()?;
        if bed.particles().species.contains(&SPECIES_PROJECTILE) {
            return Err(ScenarioError::invalid(
                "bed",
                0.0,
                "a bed without a projectile (species 2 found)",
            ));
        }
        Self::launch(bed.with_law(law)?, config)
    }

    /// [`DropRun::with_law`] on a bed under any of the shipped laws.
    pub fn on_loaded_bed(
        bed: crate::bed_file::LoadedBed,
        law: L,
        config: DropConfig,
    ) -> Result<Self, ScenarioError> {
        use crate::bed_file::LoadedBed;
        crate::match_law!(LoadedBed, bed, |w| Self::with_law(w, law, config))
    }

    /// Also writes every sample, as it is taken, as a CSV row to `out` (header first),
    /// flushed every simulated millisecond: a run killed without warning (SIGKILL, power
    /// loss) keeps its time series up to the last flush. A write error stops the stream and
    /// becomes a warning of the run; the in-memory record is unaffected.
    pub fn stream_samples(&mut self, out: Box<dyn std::io::Write + Send>) {
        // the record's fields are borrowed apart: rows read, warnings written
        let rec = &mut self.record;
        let rows = rec.samples.iter().map(DropSample::csv_row);
        self.sample_stream
            .start(out, SAMPLE_CSV_HEADER, rows, &mut rec.warnings);
    }

    /// As [`DropRun::stream_samples`], for the per-grain forces on the projectile (Fig. 4
    /// window), in the format of [`ProjectileContact::csv_row`].
    pub fn stream_projectile_contacts(&mut self, out: Box<dyn std::io::Write + Send>) {
        let rec = &mut self.record;
        let rows = rec
            .projectile_contacts
            .iter()
            .map(ProjectileContact::csv_row);
        self.contact_stream
            .start(out, PROJECTILE_CONTACT_CSV_HEADER, rows, &mut rec.warnings);
    }

    /// As [`DropRun::stream_samples`], for the half-disk force snapshots (Fig. 5), in the
    /// format of [`ForceSample::csv_rows`].
    pub fn stream_force_samples(&mut self, out: Box<dyn std::io::Write + Send>) {
        let rec = &mut self.record;
        let rows = rec.force_samples.iter().flat_map(ForceSample::csv_rows);
        self.force_stream
            .start(out, FORCE_SAMPLE_CSV_HEADER, rows, &mut rec.warnings);
    }

    fn flush_stream(&mut self) {
        let w = &mut self.record.warnings;
        self.sample_stream.flush(w);
        self.contact_stream.flush(w);
        self.force_stream.flush(w);
    }

    /// Sets the drop's step and launches the projectile ([physics §5.1](dem_core::physics)) on a checked bed.
    fn launch(mut bed: World<L>, config: DropConfig) -> Result<Self, ScenarioError> {
        bed.set_params(SimParams {
            dt: config.dt_s,
            integrator: config.integrator,
            drag_rate: 0.0,
            time_step_guard: config.time_step_guard,
            // the guard plans for the projectile's impact (a linear law ignores it)
            max_impact_speed: bed
                .params()
                .max_impact_speed
                .max(config.v0_m_per_s.min(dem_core::world::MAX_IMPACT_SPEED)),
            ..*bed.params()
        })?;
        // the drop's own largest overlap: not the bed preparation's, which a snapshot carries
        bed.reset_max_overlap_ratio_seen();
        if config.relax_s > 0.0 {
            run_for(&mut bed, config.relax_s)?;
        }
        let g = bed.params().gravity;
        if g.x != 0.0 {
            return Err(ScenarioError::invalid(
                "gravity.x",
                g.x,
                "0 for a drop (gravity along -y)",
            ));
        }
        if g.y >= 0.0 {
            return Err(ScenarioError::invalid(
                "gravity.y",
                g.y,
                "< 0 for a drop (gravity pointing down)",
            ));
        }
        let p = bed.particles();
        let (left, right) = wall_extent(&bed);
        // the bed itself, before the projectile is placed in it: every grain's centre between
        // the walls (a settled grain overlaps a wall slightly; one beyond it is not in the box)
        if let Some(i) = (0..p.len()).find(|&i| !(p.x[i] > left && p.x[i] < right)) {
            return Err(ScenarioError::invalid(
                "bed grain x",
                p.x[i],
                format!(
                    "within the walls ({}, {}) m: grain {} (index {i}) is outside",
                    dem_core::error::readable(left),
                    dem_core::error::readable(right),
                    p.id[i]
                ),
            ));
        }
        let impact_x = config.impact_x_m.unwrap_or(0.5 * (left + right));
        let rp = config.projectile.radius();
        if impact_x - rp <= left || impact_x + rp >= right {
            return Err(ScenarioError::invalid(
                drop_key("impact_x_m"),
                impact_x,
                format!(
                    "({}, {}) m so that the projectile fits between the walls",
                    dem_core::error::readable(left + rp),
                    dem_core::error::readable(right - rp)
                ),
            ));
        }
        let d1 = (0..p.len())
            .map(|i| 2.0 * p.radius[i])
            .fold(f64::MAX, f64::min);
        let top = (0..p.len())
            .map(|i| p.y[i] + p.radius[i])
            .fold(0.0, f64::max);
        // the surface profile has bins of 0.1 d1 up to the top grain: bounded before it is made
        let bins = top / (0.1 * d1);
        if bins.is_nan() || bins > MAX_PROFILE_BINS {
            return Err(ScenarioError::invalid(
                "smallest grain diameter d1",
                d1,
                format!(
                    ">= {} m for a bed {} m high (the surface profile has bins of 0.1 d1, at most {MAX_PROFILE_BINS:e})",
                    dem_core::error::readable(top / (0.1 * MAX_PROFILE_BINS)),
                    dem_core::error::readable(top)
                ),
            ));
        }
        let strip = 2.0 * config.projectile.diameter;
        let surface = surface_heights(p, impact_x - strip, impact_x + strip, d1);
        // a settled bed: no grain far above its surface (a stray grain would set the launch
        // height, or meet the projectile in flight)
        let d_max = (0..p.len()).map(|i| 2.0 * p.radius[i]).fold(0.0, f64::max);
        let ceiling = surface.column_top_m.max(surface.half_bulk_m) + 10.0 * d_max;
        if let Some(i) = (0..p.len()).find(|&i| p.y[i] - p.radius[i] > ceiling) {
            return Err(ScenarioError::invalid(
                "bed grain y",
                p.y[i],
                format!(
                    "<= {} m (10 grain diameters above the bed's surface at {} m): grain {} \
                     (index {i}) is not part of a settled bed",
                    dem_core::error::readable(ceiling),
                    dem_core::error::readable(surface.half_bulk_m),
                    p.id[i]
                ),
            ));
        }
        let touch_center = (0..p.len())
            .filter_map(|i| {
                let reach = rp + p.radius[i];
                let dx = p.x[i] - impact_x;
                (dx.abs() < reach).then(|| p.y[i] + (reach * reach - dx * dx).sqrt())
            })
            .fold(f64::MIN, f64::max);
        if touch_center == f64::MIN {
            return Err(ScenarioError::invalid(
                "bed",
                0.0,
                "grains under the impact point",
            ));
        }
        let g_mag = -g.y;
        let launch_sq = config.v0_m_per_s.powi(2) - 2.0 * g_mag * config.gap_m;
        if launch_sq <= 0.0 {
            return Err(ScenarioError::invalid(
                drop_key("v0_m_per_s"),
                config.v0_m_per_s,
                format!(
                    "> sqrt(2 g gap) = {:.4} m/s",
                    (2.0 * g_mag * config.gap_m).sqrt()
                ),
            ));
        }
        let mut spec = ParticleSpec::at_rest(
            Vector2::new(impact_x, touch_center + config.gap_m),
            rp,
            config.projectile.mass,
            SPECIES_PROJECTILE,
        );
        spec.velocity.y = -launch_sq.sqrt();
        let projectile = bed.edit_particles(|p| p.push(spec))??;
        bed.edit_particles(|p| p.id[projectile] = p.id.iter().copied().max().unwrap_or(0) + 1)?;
        let ids = bed.particles().id.clone();
        let mut record = DropRecord::default();
        let cadence = config.actual_sample_interval_s();
        if cadence != config.sample_interval_s {
            record.warnings.push(format!(
                "the time series samples every {} step(s) of {} s, i.e. every {} s, not the requested {} ({} s); the spectrum uses the actual cadence",
                config.steps_per_sample(),
                dem_core::error::readable(config.dt_s),
                dem_core::error::readable(cadence),
                drop_key("sample_interval_s"),
                dem_core::error::readable(config.sample_interval_s),
            ));
        }
        if let Some(mut sleep) = config.sleep.clone() {
            sleep.keep_awake.push(ids[projectile]);
            bed.set_sleep(Some(sleep))?;
        }
        Ok(Self {
            world: bed,
            config,
            projectile,
            ids,
            surface,
            impact_x,
            record,
            contact_step: None,
            wall_time_s: 0.0,
            steps_run: 0,
            sample_stream: CsvStream::new("the time series"),
            contact_stream: CsvStream::new("the projectile contacts"),
            force_stream: CsvStream::new("the force samples"),
        })
    }

    /// The world (bed + projectile).
    pub fn world(&self) -> &World<L> {
        &self.world
    }

    /// Ends the run and gives back its world (bed + projectile) as it is now, e.g. to go on
    /// stepping it or to save a snapshot. Open output streams are flushed first.
    pub fn into_world(mut self) -> World<L> {
        self.flush_stream();
        self.world
    }

    /// What has been recorded so far (complete after [`DropRun::run`] returns Ok).
    pub fn record(&self) -> &DropRecord {
        &self.record
    }

    /// The engine step of the first contact with the bed (`None` before it).
    pub fn contact_step(&self) -> Option<u64> {
        self.contact_step
    }

    /// The drop's settings.
    pub fn config(&self) -> &DropConfig {
        &self.config
    }

    /// Surface height under the impact point (both definitions), m.
    pub fn surface(&self) -> SurfaceHeights {
        self.surface
    }

    /// Impact abscissa, m.
    pub fn impact_x(&self) -> f64 {
        self.impact_x
    }

    /// Index of the projectile in the particle store.
    pub fn projectile_index(&self) -> usize {
        self.projectile
    }

    /// Wall-clock time spent stepping, s.
    pub fn wall_time_s(&self) -> f64 {
        self.wall_time_s
    }

    /// Particle-steps per wall-clock second of the stepping so far.
    pub fn particle_steps_per_s(&self) -> f64 {
        self.steps_run as f64 * self.world.particles().len() as f64 / self.wall_time_s.max(1e-12)
    }

    fn depth(&self) -> f64 {
        let p = self.world.particles();
        self.surface.half_bulk_m - (p.y[self.projectile] - p.radius[self.projectile])
    }

    fn contact_force(&self) -> Vector2<f64> {
        let p = self.world.particles();
        let k = self.projectile;
        let g = self.world.params().gravity;
        Vector2::new(p.fx[k] - p.mass[k] * g.x, p.fy[k] - p.mass[k] * g.y)
    }

    /// Runs the approach and `duration_s` after first contact. Records as it goes, so after an
    /// error the record holds everything up to it.
    pub fn run(&mut self, progress: &mut dyn ProgressSink) -> Result<(), ScenarioError> {
        let start = Instant::now();
        let launch_step = self.world.step_count();
        // on a pool thread, so that each step's fork stays inside the pool
        let result = if dem_core::parallel::should_run_on_worker() {
            rayon::scope(|_| self.run_inner(progress))
        } else {
            self.run_inner(progress)
        };
        let result = result.map_err(|e| match e {
            // engine errors in the drop's own time, not the bed's clock
            ScenarioError::Core(source) => {
                let dt = self.config.dt_s;
                let now = self.world.step_count();
                let (phase, from, after_impact) = match self.contact_step {
                    Some(c) => ("drop", c, true),
                    None => ("approach", launch_step, false),
                };
                ScenarioError::Drop {
                    phase: phase.into(),
                    time_s: now.saturating_sub(from) as f64 * dt,
                    after_impact,
                    source: Box::new(source),
                }
            }
            other => other,
        });
        self.flush_stream();
        self.wall_time_s += start.elapsed().as_secs_f64();
        let mut warnings = self.world.take_warnings();
        self.record.warnings.append(&mut warnings);
        result
    }

    fn run_inner(&mut self, progress: &mut dyn ProgressSink) -> Result<(), ScenarioError> {
        let dt = self.config.dt_s;
        // approach: free flight over the gap
        if self.contact_step.is_none() {
            let speed0 = self.config.v0_m_per_s;
            let max_steps = (20.0 * self.config.gap_m / speed0 / dt) as u64 + 1000;
            let mut last_speed = self.world.particles().velocity(self.projectile).norm();
            let report_every = ((1e-3 / dt).round() as u64).max(1);
            for k in 0..max_steps {
                // the approach can be long at a tiny dt: it honours a stop request too
                if k % report_every == 0 {
                    let info = ProgressInfo {
                        phase: "approach",
                        done_s: k as f64 * dt,
                        total_s: max_steps as f64 * dt,
                        kinetic_energy_per_particle_j: 0.0,
                    };
                    if progress.report(&info) == Control::Stop {
                        return Err(ScenarioError::Interrupted {
                            phase: "approach".into(),
                            time_s: info.done_s,
                        });
                    }
                }
                self.world.step()?;
                self.steps_run += 1;
                if self.contact_force().norm() > 0.0 {
                    self.contact_step = Some(self.world.step_count());
                    self.record.impact_speed_m_per_s = Some(last_speed);
                    break;
                }
                last_speed = self.world.particles().velocity(self.projectile).norm();
            }
            let Some(_) = self.contact_step else {
                return Err(ScenarioError::Analysis(
                    "the projectile never touched the bed".into(),
                ));
            };
            self.push_sample(0.0, self.contact_force().y);
        }
        let contact_step = self.contact_step.expect("set above");
        let per_sample = self.config.steps_per_sample();
        let total = (self.config.duration_s / dt).round() as u64;
        let pdf_steps = self.pdf_steps();
        let picture_steps: Vec<(u64, f64)> = self
            .config
            .picture_times_s
            .iter()
            .map(|&t| ((t / dt).round() as u64, t))
            .collect();
        let window = [
            (self.config.contact_window_s[0] / dt).round() as u64,
            (self.config.contact_window_s[1] / dt).round() as u64,
        ];
        let report_every = ((1e-3 / dt).round() as u64).max(1);
        let mut force_sum = 0.0;
        let mut s = self.world.step_count() - contact_step;
        while s < total {
            s += 1;
            let pdf = pdf_steps.iter().find(|(k, _)| *k == s).map(|&(_, t)| t);
            let picture = picture_steps.iter().any(|(k, _)| *k == s);
            let in_window = s >= window[0] && s <= window[1];
            if pdf.is_some() || picture || in_window {
                self.observed_step(s as f64 * dt, pdf, picture, in_window)?;
            } else {
                self.world.step()?;
            }
            self.steps_run += 1;
            let fy = self.contact_force().y;
            self.record.peak_force_n = self.record.peak_force_n.max(fy.abs());
            force_sum += fy;
            if s % per_sample == 0 {
                self.push_sample(s as f64 * dt, force_sum / per_sample as f64);
                force_sum = 0.0;
            }
            if s % report_every == 0 {
                let n = self.world.particles().len() as f64;
                let info = ProgressInfo {
                    phase: "drop",
                    done_s: s as f64 * dt,
                    total_s: self.config.duration_s,
                    kinetic_energy_per_particle_j: self.world.particles().kinetic_energy() / n,
                };
                self.flush_stream();
                if progress.report(&info) == Control::Stop {
                    return Err(ScenarioError::Interrupted {
                        phase: "drop".into(),
                        time_s: info.done_s,
                    });
                }
            }
        }
        Ok(())
    }

    fn push_sample(&mut self, t: f64, force_y: f64) {
        let p = self.world.particles();
        let sample = DropSample {
            t_s: t,
            depth_m: self.depth(),
            velocity_m_per_s: -p.vy[self.projectile],
            force_y_n: force_y,
            x_m: p.x[self.projectile],
        };
        self.sample_stream
            .row(&sample.csv_row(), &mut self.record.warnings);
        self.record.samples.push(sample);
    }

    /// (step after contact, target time) of every pooled P(F) snapshot.
    fn pdf_steps(&self) -> Vec<(u64, f64)> {
        let dt = self.config.dt_s;
        let mut out = Vec::new();
        for &t in &self.config.pdf_times_s {
            let n = (self.config.pdf_half_window_s / self.config.pdf_every_s).floor() as i64;
            for k in -n..=n {
                let time = t + k as f64 * self.config.pdf_every_s;
                if time > 0.0 {
                    out.push(((time / dt).round() as u64, t));
                }
            }
        }
        out
    }

    fn observed_step(
        &mut self,
        t: f64,
        pdf: Option<f64>,
        picture: bool,
        in_window: bool,
    ) -> Result<(), ScenarioError> {
        let proj = self.projectile as u32;
        let n = self.world.particles().len();
        let mut grain_contacts: Vec<([f64; 2], f64, f64)> = Vec::new();
        let mut force_sum = if picture { vec![0.0; n] } else { Vec::new() };
        let mut on_projectile: Vec<(u32, f64)> = Vec::new();
        let mut observer = |c: &ContactRecord| {
            let other = match c.j {
                Body::Particle(j) => Some(j),
                Body::Wall(_) => None,
            };
            if picture {
                force_sum[c.i as usize] += c.force.normal.abs();
                if let Some(j) = other {
                    force_sum[j as usize] += c.force.normal.abs();
                }
            }
            if c.i == proj || other == Some(proj) {
                if in_window {
                    let fy = c.force_on_i()[1];
                    let (grain, f) = if c.i == proj {
                        (other, fy)
                    } else {
                        (Some(c.i), -fy)
                    };
                    if let Some(g) = grain {
                        on_projectile.push((g, f));
                    }
                }
            } else if pdf.is_some() && other.is_some() {
                grain_contacts.push((c.point, c.force.normal, c.force.normal_elastic));
            }
        };
        if pdf.is_none() && !picture {
            // only the projectile's contacts: the step stays on the fast, threaded path
            let mut only = ParticleObserver {
                particle: proj,
                on_contact: &mut observer,
            };
            self.world.step_observed(&mut only)?;
        } else {
            self.world.step_observed(&mut observer)?;
        }
        let depth = self.depth();
        for (g, f) in on_projectile {
            let contact = ProjectileContact {
                t_s: t,
                grain_id: self.ids[g as usize],
                force_y_n: f,
                depth_m: depth,
            };
            self.contact_stream
                .row(&contact.csv_row(), &mut self.record.warnings);
            self.record.projectile_contacts.push(contact);
        }
        let p = self.world.particles();
        if let Some(target) = pdf {
            let k = self.projectile;
            let (bx, by) = (p.x[k], p.y[k] - p.radius[k]);
            let r = 3.0 * p.radius[k];
            let mut sample = ForceSample {
                target_time_s: target,
                t_s: t,
                normal_n: Vec::new(),
                elastic_n: Vec::new(),
            };
            for ([x, y], f, e) in grain_contacts {
                if y <= by && (x - bx).powi(2) + (y - by).powi(2) <= r * r {
                    sample.normal_n.push(f);
                    sample.elastic_n.push(e);
                }
            }
            for row in sample.csv_rows() {
                self.force_stream.row(&row, &mut self.record.warnings);
            }
            self.record.force_samples.push(sample);
        }
        if picture {
            self.record.pictures.push(ForcePicture {
                t_s: t,
                x_m: p.x.clone(),
                y_m: p.y.clone(),
                radius_m: p.radius.clone(),
                species: p.species.clone(),
                force_sum_n: force_sum,
            });
        }
        Ok(())
    }
}

/// x of the left and right walls (or of the grain extent when there are none), m.
pub fn wall_extent<L: ContactLaw>(world: &World<L>) -> (f64, f64) {
    let p = world.particles();
    let mut left = (0..p.len())
        .map(|i| p.x[i] - p.radius[i])
        .fold(f64::MAX, f64::min);
    let mut right = (0..p.len())
        .map(|i| p.x[i] + p.radius[i])
        .fold(f64::MIN, f64::max);
    for w in world.walls() {
        if w.normal.x > 0.5 {
            left = w.point.x;
        } else if w.normal.x < -0.5 {
            right = w.point.x;
        }
    }
    (left, right)
}

#[cfg(test)]
mod tests {
    use super::DropConfig;

    #[test]
    fn the_record_cadence_is_a_whole_number_of_steps() {
        let at = |dt_s: f64| DropConfig {
            dt_s,
            ..DropConfig::default()
        };
        // the default 10 µs at 1 µs: exactly the request (the reference arithmetic)
        assert_eq!(at(1e-6).steps_per_sample(), 10);
        assert_eq!(at(1e-6).actual_sample_interval_s(), 1e-5);
        assert_eq!(at(2e-6).actual_sample_interval_s(), 1e-5);
        // 10 µs is 2.5 steps of 4 µs: 3 steps are sampled, and the spectrum must know it
        assert_eq!(at(4e-6).steps_per_sample(), 3);
        assert!((at(4e-6).actual_sample_interval_s() - 12e-6).abs() < 1e-18);
        assert!((at(8e-6).actual_sample_interval_s() - 8e-6).abs() < 1e-18);
        // a step longer than the request: one sample per step (no longer refused)
        assert_eq!(at(16e-6).steps_per_sample(), 1);
        assert!(at(16e-6).validate().is_ok());
        assert!((at(16e-6).actual_sample_interval_s() - 16e-6).abs() < 1e-18);
    }
}

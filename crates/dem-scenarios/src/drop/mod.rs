//! The projectile drop of PC04 ([physics §5](dem_core::physics)): launch just above the surface
//! with speed v₀ at first contact, t = 0 at the first step with a projectile–grain overlap,
//! and recording.
//!
//! [`DropRun`] is here: built under any law, its output streams, accessors and the stepping
//! loop; its settings are `config.rs`'s, its records `record.rs`'s, its launch `launch.rs`'s and
//! the observers of its recorded steps `recorders.rs`'s.

mod config;
mod launch;
mod record;
mod recorders;

use std::time::Instant;

use dem_core::law::{ContactLaw, Pc04Law};
use dem_core::nalgebra::Vector2;
use dem_core::world::World;

use crate::bed_metrics::SurfaceHeights;
use crate::csv_stream::CsvStream;
use crate::error::ScenarioError;
use crate::grains::SPECIES_PROJECTILE;
use crate::progress::{Control, ProgressInfo, ProgressSink};
use recorders::{HalfDiskForceRecorder, PictureRecorder, ProjectileContactRecorder, StepRecorders};

pub use config::{DropConfig, MAX_PROFILE_BINS};
pub use record::{
    DropRecord, DropSample, ForcePicture, ForceSample, ProjectileContact, FORCE_SAMPLE_CSV_HEADER,
    PROJECTILE_CONTACT_CSV_HEADER, SAMPLE_CSV_HEADER,
};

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
        // the drop measures against a resting box: a bed whose walls move is not one
        if let Some(w) = bed.walls().iter().find(|w| w.velocity.norm() != 0.0) {
            return Err(ScenarioError::invalid(
                "bed wall velocity (m/s)",
                w.velocity.norm(),
                "0 (a bed's walls at rest; this bed's walls move)",
            ));
        }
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
        let n = self.world.particles().len();
        let mut recorders = StepRecorders {
            projectile: self.projectile as u32,
            picture: picture.then(|| PictureRecorder::new(n)),
            on_projectile: in_window.then(ProjectileContactRecorder::new),
            half_disk: pdf.map(|_| HalfDiskForceRecorder::new()),
        };
        self.world.step_observed(&mut recorders)?;
        if let Some(on_projectile) = recorders.on_projectile {
            let depth = self.depth();
            for contact in on_projectile.contacts(t, depth, &self.ids) {
                self.contact_stream
                    .row(&contact.csv_row(), &mut self.record.warnings);
                self.record.projectile_contacts.push(contact);
            }
        }
        let p = self.world.particles();
        if let (Some(target), Some(half_disk)) = (pdf, recorders.half_disk) {
            let sample = half_disk.sample(target, t, p, self.projectile);
            for row in sample.csv_rows() {
                self.force_stream.row(&row, &mut self.record.warnings);
            }
            self.record.force_samples.push(sample);
        }
        if let Some(picture) = recorders.picture {
            self.record.pictures.push(picture.picture(t, p));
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

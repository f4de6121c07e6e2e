//! The JSON summary of a drop: kinematics, launch check, force spectrum, Fig. 4 and Fig. 5
//! numbers, cost.

use serde::{Deserialize, Serialize};

use crate::analysis::force_pdf::{crossover, force_histogram, ks_two_sample, CrossoverEstimate};
use crate::analysis::kinematics::{
    drop_kinematics, DropKinematics, PENETRATION_END_S, PENETRATION_START_S,
};
use crate::analysis::psd::{fit_power_law, welch, PowerLawFit, Spectrum};
use crate::bed_metrics::SurfaceHeights;
use crate::drop::DropRun;
use crate::error::ScenarioError;
use crate::reproduce::pc04::PC04_ALPHA_S_PER_CM;
use dem_core::law::ContactLaw;

/// Welch segment length for the force spectrum, s (4096 samples at the default 100 kHz); at
/// another cadence the segment keeps this duration, and so the frequency resolution.
pub const PSD_SEGMENT_S: f64 = 0.04096;

/// P(F) pooled around one time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PdfSummary {
    /// Target time, s.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub t_s: f64,
    /// Pooled contacts.
    pub contacts: usize,
    /// Mean normal force, N.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub mean_force_n: f64,
    /// F* estimates, mN.
    pub crossover: CrossoverEstimate,
}

/// Summary of one drop (SI; the field names say the unit).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DropSummary {
    /// Requested speed at first contact, m/s.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub v0_m_per_s: f64,
    /// Measured speed at first contact, m/s.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub v_impact_m_per_s: f64,
    /// v_impact / v0 − 1 (spec I3: within 1e-3).
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub launch_relative_error: f64,
    /// A/g, parabola fit to z(t) on the penetration window.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub accel_over_g_parabola: f64,
    /// A/g, linear fit to v(t) on the same window.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub accel_over_g_linear: f64,
    /// v₀ / (t_stop g).
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub mean_accel_over_g: f64,
    /// PC04's law a = α v₀ g with α = 0.0064 s/cm, as A/g.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub pc04_accel_over_g: f64,
    /// Stopping time (v ≤ 0.05 v₀ after 0.01 s), s.
    pub t_stop_s: Option<f64>,
    /// Depth at the end of the run, m.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub depth_final_m: f64,
    /// Largest depth, m.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub depth_max_m: f64,
    /// Depth at 0.1 s, m.
    pub depth_at_0p1s_m: Option<f64>,
    /// Full kinematic fit details.
    pub kinematics: Option<DropKinematics>,
    /// Why the kinematics could not be computed, if so.
    pub kinematics_error: Option<String>,
    /// Surface under the impact point (both definitions), m.
    pub surface: SurfaceHeights,
    /// Impact abscissa, m.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub impact_x_m: f64,
    /// Largest overlap / smaller radius during the drop (its relaxation, approach and
    /// penetration; not the bed's preparation, see `docs/campaign_format.md`).
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub max_overlap_ratio: f64,
    /// Peak |F_y| on the projectile, N.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub peak_force_n: f64,
    /// Mean F_y on the projectile over the Fig. 4 window (0.100–0.108 s), N.
    pub mean_force_fig4_window_n: Option<f64>,
    /// PSD exponent fits of F_y over 0.02–0.15 s: 50 Hz–2 kHz (primary), 30 Hz–1 kHz, 100 Hz–3 kHz.
    pub psd_fits: Vec<PowerLawFit>,
    /// P(F) in the 1.5 D half-disk at the requested times.
    pub force_pdfs: Vec<PdfSummary>,
    /// KS p-value of P(F) at the second vs the third requested time (stationarity), every
    /// pooled force counted as independent: it overstates significance (pooled snapshots
    /// share contacts, chains correlate forces); an ensemble tests with the runs as samples
    /// ([`crate::reproduce::ensemble::ks_runs_permuted`]).
    pub pdf_ks_p_value_t2_t3: Option<f64>,
    /// Wall-clock time of the stepping, s.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub wall_time_s: f64,
    /// Particle-steps per second of wall-clock time.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub particle_steps_per_s: f64,
    /// Particles including the projectile.
    pub particles: usize,
    /// Worker threads used.
    pub threads: usize,
    /// Neighbour-list rebuilds during the run (relaxation, approach and drop).
    pub neighbor_rebuilds: u64,
    /// Far-field sleeping parameters, if that model reduction was on (`null`: full model).
    pub sleep: Option<dem_core::sleep::SleepParams>,
    /// Grains asleep at the end of the run.
    pub sleeping_grains_final: usize,
    /// Time step, s.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub dt_s: f64,
    /// Integration scheme (default: the half-step integrator).
    #[serde(default)]
    pub integrator: dem_core::integrate::Integrator,
    /// The named step preset of the run (`null`: dt and integrator chosen by hand).
    #[serde(default)]
    pub preset: Option<crate::step_preset::PresetRecord>,
    /// Contact law.
    pub law: String,
    /// "completed", "interrupted: …" or "failed: …".
    pub status: String,
    /// Engine warnings of the run.
    pub warnings: Vec<String>,
}

/// The force spectrum of F_y over the penetration window, if the record covers it.
pub fn force_spectrum<L: ContactLaw>(run: &DropRun<L>) -> Option<Spectrum> {
    let s = &run.record().samples;
    let interval = run.config().actual_sample_interval_s();
    let fs = 1.0 / interval;
    let segment = (PSD_SEGMENT_S / interval).round() as usize;
    let f: Vec<f64> = s
        .iter()
        .filter(|x| x.t_s >= PENETRATION_START_S && x.t_s < PENETRATION_END_S)
        .map(|x| x.force_y_n)
        .collect();
    welch(&f, fs, segment.min(f.len() / 2).max(8)).ok()
}

/// Builds the summary of `run` with a status line.
pub fn summarize<L: ContactLaw>(run: &DropRun<L>, status: &str) -> DropSummary {
    summarize_with_spectrum(run, status, force_spectrum(run).as_ref())
}

/// As [`summarize`], with the force spectrum already computed by the caller (so that a
/// caller that keeps the spectrum computes it once).
pub fn summarize_with_spectrum<L: ContactLaw>(
    run: &DropRun<L>,
    status: &str,
    spectrum: Option<&Spectrum>,
) -> DropSummary {
    let rec = run.record();
    let cfg = run.config();
    let world = run.world();
    let g = -world.params().gravity.y;
    let t: Vec<f64> = rec.samples.iter().map(|s| s.t_s).collect();
    let z: Vec<f64> = rec.samples.iter().map(|s| s.depth_m).collect();
    let v: Vec<f64> = rec.samples.iter().map(|s| s.velocity_m_per_s).collect();
    let v_impact = rec.impact_speed_m_per_s.unwrap_or(f64::NAN);
    let kin: Result<DropKinematics, ScenarioError> = if t.is_empty() {
        Err(ScenarioError::Analysis("no samples".into()))
    } else {
        drop_kinematics(&t, &z, &v, v_impact, g)
    };
    let (kinematics, kinematics_error) = match kin {
        Ok(k) => (Some(k), None),
        Err(e) => (None, Some(dem_core::error::report(&e))),
    };
    let w = cfg.contact_window_s;
    let in_window: Vec<f64> = rec
        .samples
        .iter()
        .filter(|s| s.t_s > w[0] && s.t_s <= w[1])
        .map(|s| s.force_y_n)
        .collect();
    let psd_fits = spectrum
        .map(|s| {
            [(50.0, 2000.0), (30.0, 1000.0), (100.0, 3000.0)]
                .iter()
                .filter_map(|&(a, b)| fit_power_law(s, a, b, 15).ok())
                .collect()
        })
        .unwrap_or_default();
    let pooled = |target: f64| rec.pooled_normal_forces(target);
    let force_pdfs: Vec<PdfSummary> = cfg
        .pdf_times_s
        .iter()
        .map(|&t| {
            let f = pooled(t);
            PdfSummary {
                t_s: t,
                contacts: f.len(),
                mean_force_n: f.iter().sum::<f64>() / f.len().max(1) as f64,
                crossover: crossover(&force_histogram(&f)),
            }
        })
        .filter(|p| p.contacts > 0)
        .collect();
    let ks = (cfg.pdf_times_s.len() >= 3)
        .then(|| {
            ks_two_sample(&pooled(cfg.pdf_times_s[1]), &pooled(cfg.pdf_times_s[2]))
                .ok()
                .map(|r| r.1)
        })
        .flatten();
    let pick = |f: fn(&DropKinematics) -> f64| kinematics.as_ref().map_or(f64::NAN, f);
    DropSummary {
        v0_m_per_s: cfg.v0_m_per_s,
        v_impact_m_per_s: v_impact,
        launch_relative_error: v_impact / cfg.v0_m_per_s - 1.0,
        accel_over_g_parabola: pick(|k| k.accel_over_g_parabola),
        accel_over_g_linear: pick(|k| k.accel_over_g_linear),
        mean_accel_over_g: pick(|k| k.mean_accel_over_g),
        pc04_accel_over_g: PC04_ALPHA_S_PER_CM * cfg.v0_m_per_s * 100.0,
        t_stop_s: kinematics.as_ref().and_then(|k| k.t_stop_s),
        depth_final_m: z.last().copied().unwrap_or(f64::NAN),
        depth_max_m: z.iter().copied().fold(f64::NAN, f64::max),
        depth_at_0p1s_m: kinematics.as_ref().and_then(|k| k.depth_at_0p1s_m),
        kinematics,
        kinematics_error,
        surface: run.surface(),
        impact_x_m: run.impact_x(),
        max_overlap_ratio: world.max_overlap_ratio_seen(),
        peak_force_n: rec.peak_force_n,
        mean_force_fig4_window_n: (!in_window.is_empty())
            .then(|| in_window.iter().sum::<f64>() / in_window.len() as f64),
        psd_fits,
        force_pdfs,
        pdf_ks_p_value_t2_t3: ks,
        wall_time_s: run.wall_time_s(),
        particle_steps_per_s: run.particle_steps_per_s(),
        particles: world.particles().len(),
        threads: dem_core::parallel::current_threads(),
        neighbor_rebuilds: world.neighbors().rebuilds(),
        sleep: world.sleep_params().cloned(),
        sleeping_grains_final: world.sleeping(),
        dt_s: cfg.dt_s,
        integrator: cfg.integrator,
        preset: cfg.preset.clone(),
        law: dem_core::law::ContactLaw::name(world.law()),
        status: status.to_string(),
        warnings: rec.warnings.clone(),
    }
}

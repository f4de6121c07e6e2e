//! Ensemble statistics over finished members: the [`Group`] of one (variant, v₀) with its
//! means and errors, the mean trajectory and spectrum, the pooled P(F) readings
//! ([`PooledPdf`], [`TailChange`]) and the Katsuragi–Durian fit.

mod deceleration;
mod katsuragi_durian_fit;
mod pdf_readings;
mod pooled_pdf;
mod tail_change;

use serde::{Deserialize, Serialize};

use crate::reproduce::result::MemberResult;
use crate::reproduce::variant::Variant;
use pdf_readings::PdfReadings;

pub use crate::stats::counts::{ks_counts, ks_runs_permuted, pool_counts};
pub use crate::stats::line::{line_fit, origin_fit, origin_r_squared, weighted_line_fit, LineFit};
pub use crate::stats::resample::{bootstrap_over_runs, bootstrap_runs, Bootstrap};
pub use crate::stats::summary::{finite, Stat};
pub use deceleration::{
    half_decelerations, DecelerationChange, DecelerationModel, DecelerationProfile,
    DECELERATION_BINS, DECELERATION_MARGIN,
};
pub use katsuragi_durian_fit::KatsuragiDurian;
pub use pdf_readings::KS_PERMUTATIONS;
pub use pooled_pdf::{
    bins_from_counts, f_star_bootstrap_sd, FStarErrors, PooledPdf, F_STAR_RESAMPLES,
};
pub use tail_change::{TailChange, TAIL_CHANGE_MARGIN};

/// The ensemble of one (variant, v₀).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Group {
    /// Variant.
    pub variant: Variant,
    /// Impact speed, m/s.
    pub v0_m_per_s: f64,
    /// Members in the ensemble.
    pub runs: usize,
    /// A/g, parabola on the penetration window.
    pub accel_over_g: Stat,
    /// A/g, line to v(t) on the same window.
    pub accel_over_g_linear: Stat,
    /// v₀/(g t_stop).
    pub mean_accel_over_g: Stat,
    /// Stopping time, s.
    pub t_stop_s: Stat,
    /// Depth at the end of the run, m.
    pub depth_final_m: Stat,
    /// PSD exponent, 50 Hz–2 kHz.
    pub psd_exponent: Stat,
    /// ⟨F_y⟩ over 0.100–0.108 s, N.
    pub mean_force_fig4_window_n: Stat,
    /// Ensemble-mean trajectory: t (s), z (m), v (m/s), over the bins every member has.
    pub mean_series: [Vec<f64>; 3],
    /// Ensemble-mean PSD of F_y: frequency (Hz), power (N²/Hz).
    pub mean_spectrum: [Vec<f64>; 2],
    /// P(F) pooled over the members at each P(F) time.
    pub pdfs: Vec<PooledPdf>,
    /// P(F) pooled over the penetration times (the second and third), for F*(v₀).
    pub pdf_penetration: Option<PooledPdf>,
    /// Bootstrap error of `pdf_penetration`'s F* over the runs, mN ([`f_star_bootstrap_sd`]).
    #[serde(default)]
    pub f_star_err_mn: Option<f64>,
    /// Bootstrap errors over the runs of `pdf_penetration`'s other readings.
    #[serde(default)]
    pub f_star_errors: FStarErrors,
    /// KS p-value of the pooled P(F) at the second vs the third time, every pooled force
    /// counted as an independent sample.
    pub ks_p_value_t2_t3: Option<f64>,
    /// The exponential tail's change from the second to the third time (P6's effect size).
    #[serde(default)]
    pub tail_change_t2_t3: Option<TailChange>,
    /// p-value of the same KS distance with the runs as the samples (t2 and t3 swapped
    /// within random runs, [`ks_runs_permuted`]); None below two runs.
    #[serde(default)]
    pub ks_p_value_t2_t3_runs: Option<f64>,
    /// The deceleration's change between the halves of the window (P9).
    #[serde(default)]
    pub deceleration: Option<DecelerationChange>,
    /// The deceleration's course over the window, with three models (P9's alternatives).
    #[serde(default)]
    pub deceleration_profile: Option<DecelerationProfile>,
}

/// The ensemble-mean trajectory of `members`: t (s), z (m), v (m/s) over the bins every member
/// has.
fn mean_series(members: &[&MemberResult]) -> [Vec<f64>; 3] {
    let len = members
        .iter()
        .map(|m| m.series.t_s.len())
        .min()
        .unwrap_or(0);
    let n = members.len() as f64;
    let avg = |f: &dyn Fn(&MemberResult) -> &Vec<f64>| -> Vec<f64> {
        (0..len)
            .map(|k| members.iter().map(|m| f(m)[k]).sum::<f64>() / n)
            .collect()
    };
    [
        members[0].series.t_s[..len].to_vec(),
        avg(&|m| &m.series.depth_m),
        avg(&|m| &m.series.velocity_m_per_s),
    ]
}

/// The mean F_y spectrum of the members that have one: frequency (Hz), power (N²/Hz), over
/// the bins every spectrum has.
fn mean_spectrum(members: &[&MemberResult]) -> [Vec<f64>; 2] {
    let spectra: Vec<_> = members.iter().filter_map(|m| m.spectrum.as_ref()).collect();
    match spectra.first() {
        Some(s0) => {
            let k = spectra
                .iter()
                .map(|s| s.power.len())
                .min()
                .unwrap_or(0)
                .min(s0.frequency_hz.len());
            let ns = spectra.len() as f64;
            [
                s0.frequency_hz[..k].to_vec(),
                (0..k)
                    .map(|j| spectra.iter().map(|s| s.power[j]).sum::<f64>() / ns)
                    .collect(),
            ]
        }
        None => [Vec::new(), Vec::new()],
    }
}

impl Group {
    /// The statistics of `members` (all of one variant and v₀, in plan order).
    pub fn new(members: &[&MemberResult]) -> Self {
        let first = members[0];
        let stat = |f: &dyn Fn(&MemberResult) -> f64| Stat::of(members.iter().map(|m| f(m)));
        // F*'s errors and the tail's change are read for the baseline's speeds only (P6, P7)
        let resamples = if first.member.variant == Variant::Baseline {
            F_STAR_RESAMPLES
        } else {
            0
        };
        let pdf = PdfReadings::of(members, resamples);
        let t_stop_s = stat(&|m| m.summary.t_stop_s.unwrap_or(f64::NAN));
        Self {
            variant: first.member.variant,
            v0_m_per_s: first.member.v0_m_per_s,
            runs: members.len(),
            accel_over_g: stat(&|m| m.summary.accel_over_g_parabola),
            accel_over_g_linear: stat(&|m| m.summary.accel_over_g_linear),
            mean_accel_over_g: stat(&|m| m.summary.mean_accel_over_g),
            t_stop_s,
            depth_final_m: stat(&|m| m.summary.depth_final_m),
            psd_exponent: stat(&|m| m.summary.psd_fits.first().map_or(f64::NAN, |f| f.exponent)),
            mean_force_fig4_window_n: stat(&|m| {
                m.summary.mean_force_fig4_window_n.unwrap_or(f64::NAN)
            }),
            mean_series: mean_series(members),
            mean_spectrum: mean_spectrum(members),
            pdfs: pdf.pdfs,
            pdf_penetration: pdf.pdf_penetration,
            f_star_err_mn: pdf.f_star_err_mn,
            f_star_errors: pdf.f_star_errors,
            ks_p_value_t2_t3: pdf.ks_p_value_t2_t3,
            tail_change_t2_t3: pdf.tail_change_t2_t3,
            ks_p_value_t2_t3_runs: pdf.ks_p_value_t2_t3_runs,
            deceleration: Some(DecelerationChange::of(members)),
            deceleration_profile: DecelerationProfile::of(members, t_stop_s.mean),
        }
    }
}

#[cfg(test)]
impl Group {
    /// A baseline group of `runs` runs at `v0_m_per_s` with no statistics, for tests to fill.
    pub(crate) fn blank(v0_m_per_s: f64, runs: usize) -> Self {
        Self {
            variant: Variant::Baseline,
            v0_m_per_s,
            runs,
            accel_over_g: Stat::of([]),
            accel_over_g_linear: Stat::of([]),
            mean_accel_over_g: Stat::of([]),
            t_stop_s: Stat::of([]),
            depth_final_m: Stat::of([]),
            psd_exponent: Stat::of([]),
            mean_force_fig4_window_n: Stat::of([]),
            mean_series: [Vec::new(), Vec::new(), Vec::new()],
            mean_spectrum: [Vec::new(), Vec::new()],
            pdfs: Vec::new(),
            pdf_penetration: None,
            f_star_err_mn: None,
            f_star_errors: FStarErrors::default(),
            ks_p_value_t2_t3: None,
            tail_change_t2_t3: None,
            ks_p_value_t2_t3_runs: None,
            deceleration: None,
            deceleration_profile: None,
        }
    }
}

/// Groups `results` by (variant, v₀), in the order of first appearance (plan order). The
/// groups are computed in parallel (each is independent and seeded, so the result does not
/// depend on the threads).
pub fn groups(results: &[MemberResult]) -> Vec<Group> {
    use rayon::prelude::*;
    let mut keys: Vec<(Variant, f64)> = Vec::new();
    for r in results {
        let k = (r.member.variant, r.member.v0_m_per_s);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.par_iter()
        .map(|&(v, v0)| {
            let members: Vec<&MemberResult> = results
                .iter()
                .filter(|r| r.member.variant == v && r.member.v0_m_per_s == v0)
                .collect();
            Group::new(&members)
        })
        .collect()
}

/// Fits [`KatsuragiDurian`] to the ensemble-mean trajectory of `group` (central differences
/// of the 0.5 ms mean speed), over [0.02 s, min(0.15 s, t_stop − 5 ms)]; `g` is gravity, m/s².
pub fn katsuragi_durian(group: &Group, g: f64) -> Option<KatsuragiDurian> {
    KatsuragiDurian::fit(group.v0_m_per_s, group.t_stop_s.mean, &group.mean_series, g)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grains::PROJECTILE;

    #[test]
    fn katsuragi_durian_recovers_its_constants() {
        // integrate M dv/dt = M g − M v²/d − κ z exactly enough at 10 µs, then fit the
        // 0.5 ms means as a member would
        let (g, d, kappa) = (9.81, 0.05, 6.0);
        let m = PROJECTILE.mass;
        let (mut z, mut v, dt) = (0.0f64, 2.0f64, 1e-5);
        let mut series = [Vec::new(), Vec::new(), Vec::new()];
        for k in 0..16_000 {
            let t = k as f64 * dt;
            if k % 50 == 25 {
                series[0].push(t);
                series[1].push(z);
                series[2].push(v);
            }
            let a = |z: f64, v: f64| g - v * v / d - kappa * z / m;
            // RK2 midpoint
            let (a1, v1) = (a(z, v), v);
            let (zm, vm) = (z + 0.5 * dt * v1, v + 0.5 * dt * a1);
            z += dt * vm;
            v += dt * a(zm, vm);
        }
        let group = Group {
            mean_series: series,
            ..Group::blank(2.0, 1)
        };
        let fit = katsuragi_durian(&group, g).expect("fit");
        assert!((fit.drag_length_m / d - 1.0).abs() < 0.01, "{fit:?}");
        assert!((fit.kappa_n_per_m / kappa - 1.0).abs() < 0.01, "{fit:?}");
    }
}

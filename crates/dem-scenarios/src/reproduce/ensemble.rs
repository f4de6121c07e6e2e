//! Ensemble statistics over finished members: per-(variant, v₀) means with their errors,
//! pooled P(F) histograms, the mean spectrum and the Katsuragi–Durian fit.

use serde::{Deserialize, Serialize};

use crate::analysis::fits::{polyfit, weighted_least_squares};
use crate::analysis::force_pdf::{
    crossover_breakpoint, crossover_inflection, PdfBin, BIN_MN, MIN_COUNT,
};
use crate::analysis::force_tail::{crossover_likelihood, tail_scale, TailFit};
use crate::analysis::kinematics::{penetration_window_end, PENETRATION_START_S};
use crate::grains::PROJECTILE;
use crate::reproduce::plan::Variant;
use crate::reproduce::result::MemberResult;

pub use crate::stats::counts::{ks_counts, ks_runs_permuted, pool_counts};
pub use crate::stats::line::{line_fit, origin_fit, origin_r_squared, weighted_line_fit, LineFit};
pub use crate::stats::resample::{bootstrap_over_runs, bootstrap_runs, Bootstrap};
pub use crate::stats::summary::{finite, Stat};

/// Densities (∫P dF = 1, 1/mN) of a count histogram with bins of 0.5 mN from 0.
pub fn bins_from_counts(counts: &[u64]) -> Vec<PdfBin> {
    let total: u64 = counts.iter().sum();
    counts
        .iter()
        .enumerate()
        .map(|(k, &c)| PdfBin {
            force_mn: (k as f64 + 0.5) * BIN_MN,
            density_per_mn: c as f64 / (total.max(1) as f64 * BIN_MN),
            count: c,
        })
        .collect()
}

/// Draws of the run-level permutation test of P(F) stationarity ([`ks_runs_permuted`]).
pub const KS_PERMUTATIONS: usize = 9_999;

/// Bootstrap resamples behind [`f_star_bootstrap_sd`].
pub const F_STAR_RESAMPLES: usize = 100;

/// How well an ensemble fixes F*: the standard deviation (mN) of the breakpoint F* of the
/// pooled histogram over `resamples` bootstrap ensembles ([`bootstrap_over_runs`]). None
/// below two runs, or when F* is found in fewer than half of the resamples.
pub fn f_star_bootstrap_sd(runs: &[Vec<u64>], resamples: usize) -> Option<f64> {
    bootstrap_over_runs(runs, resamples, breakpoint_reading).sd[0]
}

/// The breakpoint F* of pooled counts, as a bootstrap estimator's one output.
fn breakpoint_reading(counts: &[u64]) -> Option<[f64; 1]> {
    crossover_breakpoint(&bins_from_counts(counts)).map(|f| [f])
}

/// The change of the exponential tail between the second and third P(F) times (P6's effect
/// size, docs/referee_margins.md).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TailChange {
    /// Threshold: the likelihood F* of the pool over both times, mN.
    pub threshold_mn: f64,
    /// Tail scale above it at the second time, mN.
    pub scale_t2_mn: f64,
    /// At the third, mN.
    pub scale_t3_mn: f64,
    /// s(t₃)/s(t₂) − 1.
    pub change: f64,
    /// Its SE: SD over bootstrap ensembles of the runs (each run's two times together).
    pub change_se: Option<f64>,
}

/// P6's margin on [`TailChange::change`]: the 90 % interval inside ±10 %.
pub const TAIL_CHANGE_MARGIN: f64 = 0.10;

impl TailChange {
    /// Whether the 90 % interval lies inside ±[`TAIL_CHANGE_MARGIN`] (TOST at 0.05).
    pub fn stationary(&self) -> bool {
        self.change_se.is_some_and(|se| {
            (self.change.abs() + 1.645 * se) < TAIL_CHANGE_MARGIN && self.change.is_finite()
        })
    }

    /// Whether the 90 % interval lies wholly beyond the margin (a change shown).
    pub fn changed(&self) -> bool {
        self.change_se.is_some_and(|se| {
            (self.change.abs() - 1.645 * se) > TAIL_CHANGE_MARGIN && self.change.is_finite()
        })
    }

    /// Of per-run (t₂, t₃) histograms, above the bin of `threshold_mn`.
    fn new(pairs: &[(&[u64], &[u64])], threshold_mn: f64) -> Option<Self> {
        let from = (threshold_mn / BIN_MN) as usize;
        let scales = |drawn: &[&(&[u64], &[u64])]| -> Option<[f64; 2]> {
            let a = tail_scale(&pool_counts(drawn.iter().map(|p| p.0)), from)?;
            let b = tail_scale(&pool_counts(drawn.iter().map(|p| p.1)), from)?;
            Some([a, b])
        };
        let all: Vec<&(&[u64], &[u64])> = pairs.iter().collect();
        let [s2, s3] = scales(&all)?;
        let boot = bootstrap_runs(pairs, F_STAR_RESAMPLES, |d| {
            scales(d).map(|[a, b]| [b / a - 1.0])
        });
        Some(Self {
            threshold_mn,
            scale_t2_mn: s2,
            scale_t3_mn: s3,
            change: s3 / s2 - 1.0,
            change_se: boot.sd[0],
        })
    }
}

/// A pooled P(F) and what is read off it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PooledPdf {
    /// Target time, s (NaN for a pool over several times).
    pub t_s: f64,
    /// Contacts pooled.
    pub contacts: u64,
    /// Counts per 0.5 mN bin from 0.
    pub counts: Vec<u64>,
    /// F*, breakpoint estimator, mN.
    pub f_star_mn: Option<f64>,
    /// F*, inflection estimator, mN.
    pub f_star_inflection_mn: Option<f64>,
    /// R² of a line to ln P over the bins above F* with ≥ 10 counts (an exponential tail
    /// gives ≈ 1).
    pub tail_r_squared: Option<f64>,
    /// The maximum-likelihood F* and tail scale ([`crossover_likelihood`]).
    #[serde(default)]
    pub likelihood: Option<TailFit>,
}

impl PooledPdf {
    /// Reads F* and the tail's straightness off `counts`.
    pub fn new(t_s: f64, counts: Vec<u64>) -> Self {
        let bins = bins_from_counts(&counts);
        let f_star = crossover_breakpoint(&bins);
        let tail_r_squared = f_star.and_then(|fs| {
            let tail: Vec<&PdfBin> = bins
                .iter()
                .filter(|b| b.force_mn >= fs)
                .take_while(|b| b.count >= MIN_COUNT)
                .collect();
            let x: Vec<f64> = tail.iter().map(|b| b.force_mn).collect();
            let y: Vec<f64> = tail.iter().map(|b| b.density_per_mn.ln()).collect();
            polyfit(&x, &y, 1).ok().map(|f| f.r_squared)
        });
        Self {
            t_s,
            contacts: counts.iter().sum(),
            f_star_mn: f_star,
            f_star_inflection_mn: crossover_inflection(&bins),
            tail_r_squared,
            likelihood: crossover_likelihood(&counts),
            counts,
        }
    }
}

/// Bootstrap errors over the runs (SD over [`F_STAR_RESAMPLES`] resampled ensembles) of
/// the F* estimators and the tail scale besides the breakpoint's, mN.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FStarErrors {
    /// Of the maximum-likelihood F*.
    pub likelihood_mn: Option<f64>,
    /// Of the tail scale above it.
    pub tail_scale_mn: Option<f64>,
    /// Resamples with no likelihood fit.
    pub likelihood_failed: usize,
    /// Of the inflection F*.
    pub inflection_mn: Option<f64>,
    /// Resamples with no inflection.
    pub inflection_failed: usize,
    /// Resamples with no breakpoint F*.
    pub breakpoint_failed: usize,
}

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
}

impl Group {
    /// The statistics of `members` (all of one variant and v₀, in plan order).
    pub fn new(members: &[&MemberResult]) -> Self {
        let first = members[0];
        let stat = |f: &dyn Fn(&MemberResult) -> f64| Stat::of(members.iter().map(|m| f(m)));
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
        let mean_series = [
            first.series.t_s[..len].to_vec(),
            avg(&|m| &m.series.depth_m),
            avg(&|m| &m.series.velocity_m_per_s),
        ];
        let spectra: Vec<_> = members.iter().filter_map(|m| m.spectrum.as_ref()).collect();
        let mean_spectrum = match spectra.first() {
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
        };
        let times: Vec<f64> = first.force_counts.iter().map(|c| c.t_s).collect();
        let pooled: Vec<Vec<u64>> = (0..times.len())
            .map(|k| {
                pool_counts(
                    members
                        .iter()
                        .filter_map(|m| m.force_counts.get(k).map(|c| c.counts.as_slice())),
                )
            })
            .collect();
        let ks = (pooled.len() >= 3)
            .then(|| ks_counts(&pooled[1], &pooled[2]))
            .flatten();
        let run_pairs: Vec<(&[u64], &[u64])> = members
            .iter()
            .filter_map(|m| match (m.force_counts.get(1), m.force_counts.get(2)) {
                (Some(a), Some(b)) => Some((a.counts.as_slice(), b.counts.as_slice())),
                _ => None,
            })
            .collect();
        let ks_runs = ks_runs_permuted(&run_pairs, KS_PERMUTATIONS);
        let run_penetration: Vec<Vec<u64>> = run_pairs
            .iter()
            .map(|&(a, b)| pool_counts([a, b]))
            .collect();
        // F*'s errors and the tail's change are read for the baseline's speeds only (P6, P7)
        let resamples = if first.member.variant == Variant::Baseline {
            F_STAR_RESAMPLES
        } else {
            0
        };
        let breakpoint = bootstrap_over_runs(&run_penetration, resamples, breakpoint_reading);
        let f_star_err_mn = breakpoint.sd[0];
        let likelihood = bootstrap_over_runs(&run_penetration, resamples, |c| {
            crossover_likelihood(c).map(|t| [t.f_star_mn, t.tail_scale_mn])
        });
        let inflection = bootstrap_over_runs(&run_penetration, resamples, |c| {
            crossover_inflection(&bins_from_counts(c)).map(|f| [f])
        });
        let f_star_errors = FStarErrors {
            likelihood_mn: likelihood.sd[0],
            tail_scale_mn: likelihood.sd[1],
            likelihood_failed: likelihood.failed,
            inflection_mn: inflection.sd[0],
            inflection_failed: inflection.failed,
            breakpoint_failed: breakpoint.failed,
        };
        let pdf_penetration = (pooled.len() >= 3)
            .then(|| PooledPdf::new(f64::NAN, pool_counts([&pooled[1][..], &pooled[2][..]])));
        let tail_change_t2_t3 = pdf_penetration
            .as_ref()
            .filter(|_| resamples > 0)
            .and_then(|p| p.likelihood)
            .and_then(|l| TailChange::new(&run_pairs, l.f_star_mn));
        Self {
            variant: first.member.variant,
            v0_m_per_s: first.member.v0_m_per_s,
            runs: members.len(),
            accel_over_g: stat(&|m| m.summary.accel_over_g_parabola),
            accel_over_g_linear: stat(&|m| m.summary.accel_over_g_linear),
            mean_accel_over_g: stat(&|m| m.summary.mean_accel_over_g),
            t_stop_s: stat(&|m| m.summary.t_stop_s.unwrap_or(f64::NAN)),
            depth_final_m: stat(&|m| m.summary.depth_final_m),
            psd_exponent: stat(&|m| m.summary.psd_fits.first().map_or(f64::NAN, |f| f.exponent)),
            mean_force_fig4_window_n: stat(&|m| {
                m.summary.mean_force_fig4_window_n.unwrap_or(f64::NAN)
            }),
            mean_series,
            mean_spectrum,
            pdfs: times
                .iter()
                .zip(pooled)
                .map(|(&t, c)| PooledPdf::new(t, c))
                .collect(),
            pdf_penetration,
            f_star_err_mn,
            f_star_errors,
            ks_p_value_t2_t3: ks,
            tail_change_t2_t3,
            ks_p_value_t2_t3_runs: ks_runs,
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

/// Katsuragi–Durian fit of one ensemble-mean trajectory: M dv/dt = M g − M v²/d − κ z
/// (z, v positive downward) over the penetration window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct KatsuragiDurian {
    /// Impact speed, m/s.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub v0_m_per_s: f64,
    /// Inertial drag length d, m.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub drag_length_m: f64,
    /// Depth-proportional stiffness κ, N/m.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub kappa_n_per_m: f64,
    /// R² of dv/dt explained by the two terms.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub r_squared: f64,
    /// Window used, s.
    pub window_s: [f64; 2],
}

/// Fits [`KatsuragiDurian`] to the ensemble-mean trajectory of `group` (central differences
/// of the 0.5 ms mean speed), over [0.02 s, min(0.15 s, t_stop − 5 ms)].
pub fn katsuragi_durian(group: &Group, g: f64) -> Option<KatsuragiDurian> {
    let [t, z, v] = &group.mean_series;
    let t_end = penetration_window_end(Some(group.t_stop_s.mean).filter(|t| t.is_finite()));
    let (mut rows, mut y) = (Vec::new(), Vec::new());
    for k in 1..t.len().saturating_sub(1) {
        if t[k] < PENETRATION_START_S || t[k] > t_end {
            continue;
        }
        let a = (v[k + 1] - v[k - 1]) / (t[k + 1] - t[k - 1]);
        rows.push(vec![v[k] * v[k], z[k]]);
        y.push(g - a);
    }
    if rows.len() < 5 {
        return None;
    }
    let (beta, sse) = weighted_least_squares(&rows, &y, &vec![1.0; y.len()]).ok()?;
    let my = y.iter().sum::<f64>() / y.len() as f64;
    let sst: f64 = y.iter().map(|q| (q - my) * (q - my)).sum();
    Some(KatsuragiDurian {
        v0_m_per_s: group.v0_m_per_s,
        drag_length_m: 1.0 / beta[0],
        kappa_n_per_m: beta[1] * PROJECTILE.mass,
        r_squared: if sst > 0.0 { 1.0 - sse / sst } else { f64::NAN },
        window_s: [PENETRATION_START_S, t_end],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tail_change_reads_a_steeper_tail_and_holds_a_stationary_one() {
        use rand::{RngExt, SeedableRng};
        // 40 runs of exponential forces above 20 mN, scale 30 mN at t2 and `s3` at t3
        let runs = |s3: f64, seed: u64| -> Vec<(Vec<u64>, Vec<u64>)> {
            let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
            let mut draw = |scale: f64| -> Vec<u64> {
                let f: Vec<f64> = (0..400)
                    .map(|_| 0.020 - scale * 1e-3 * (1.0 - rng.random::<f64>()).ln())
                    .collect();
                crate::analysis::force_pdf::force_counts(&f)
            };
            (0..40).map(|_| (draw(30.0), draw(s3))).collect()
        };
        for (s3, stationary, changed) in [(30.0, true, false), (22.0, false, true)] {
            let r = runs(s3, 5);
            let pairs: Vec<(&[u64], &[u64])> = r
                .iter()
                .map(|(a, b)| (a.as_slice(), b.as_slice()))
                .collect();
            let t = TailChange::new(&pairs, 20.0).expect("a tail change");
            assert!((t.change - (s3 / 30.0 - 1.0)).abs() < 0.05, "{t:?}");
            assert_eq!(
                (t.stationary(), t.changed()),
                (stationary, changed),
                "{t:?}"
            );
        }
    }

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

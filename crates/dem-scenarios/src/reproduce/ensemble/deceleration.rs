//! PC04's constant deceleration (row P9; `docs/constant_deceleration_margins.md`): per run,
//! the change of the deceleration between the halves of the penetration window; per
//! ensemble, the deceleration's course in bins and three models fitted to it (constant,
//! linear in time, Katsuragi–Durian).

use serde::{Deserialize, Serialize};

use crate::analysis::fits::weighted_least_squares;
use crate::analysis::kinematics::{penetration_window_end, PENETRATION_START_S};
use crate::grains::PROJECTILE;
use crate::reproduce::pc04::GRAVITY_M_PER_S2;
use crate::reproduce::result::{CoarseSeries, MemberResult};
use crate::stats::line::line_fit;
use crate::stats::summary::Stat;
use crate::stats::tost::{tost, Tost};

/// Margin δ of the change r = A₂/A₁ − 1 (a fraction): the margins file's 10 %.
pub const DECELERATION_MARGIN: f64 = 0.10;
/// Bins of the window for the models.
pub const DECELERATION_BINS: usize = 8;
/// Fewest samples of a half for its line.
const MIN_HALF_SAMPLES: usize = 10;
/// Fewest samples of a bin for its line.
const MIN_BIN_SAMPLES: usize = 3;

/// The indices of the samples of `s` with `lo ≤ t ≤ hi` (s), in time order.
fn samples_between(s: &CoarseSeries, lo: f64, hi: f64) -> Vec<usize> {
    (0..s.t_s.len())
        .filter(|&k| s.t_s[k] >= lo && s.t_s[k] <= hi)
        .collect()
}

/// Minus the slope (m/s²) of the line to v(t) over the samples with `lo ≤ t ≤ hi`, if at
/// least `min` samples lie there.
fn deceleration_between(s: &CoarseSeries, lo: f64, hi: f64, min: usize) -> Option<f64> {
    let k = samples_between(s, lo, hi);
    if k.len() < min {
        return None;
    }
    let t: Vec<f64> = k.iter().map(|&k| s.t_s[k]).collect();
    let v: Vec<f64> = k.iter().map(|&k| s.velocity_m_per_s[k]).collect();
    line_fit(&t, &v).map(|f| -f.slope)
}

/// The mean over the samples with `lo ≤ t ≤ hi` of `f(k)` (k a sample's index).
fn mean_between(s: &CoarseSeries, lo: f64, hi: f64, f: impl Fn(usize) -> f64) -> f64 {
    let k = samples_between(s, lo, hi);
    k.iter().map(|&k| f(k)).sum::<f64>() / k.len() as f64
}

/// The net deceleration (m/s², gravity included) of the first and the second half of the
/// window [0.02 s, min(0.15 s, t_stop − 5 ms)] of one run, each minus the slope of the line
/// to v(t); `None` when a half has fewer than 10 samples.
pub fn half_decelerations(s: &CoarseSeries, t_stop_s: Option<f64>) -> Option<[f64; 2]> {
    let end = penetration_window_end(t_stop_s);
    let mid = 0.5 * (PENETRATION_START_S + end);
    Some([
        deceleration_between(s, PENETRATION_START_S, mid, MIN_HALF_SAMPLES)?,
        deceleration_between(s, mid, end, MIN_HALF_SAMPLES)?,
    ])
}

/// The change of the deceleration across the window over one ensemble.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DecelerationChange {
    /// First half's A/g over the runs.
    pub first_half_over_g: Stat,
    /// Second half's A/g over the runs.
    pub second_half_over_g: Stat,
    /// r = A₂/A₁ − 1 over the runs (mean, SD, n).
    pub change: Stat,
    /// Runs without a change (a half under 10 samples).
    pub left_out: usize,
    /// TOST of r at ±[`DECELERATION_MARGIN`] (Student t, n − 1 dof).
    pub tost: Option<Tost>,
}

impl DecelerationChange {
    /// The change over `members`.
    pub fn of(members: &[&MemberResult]) -> Self {
        let halves: Vec<[f64; 2]> = members
            .iter()
            .filter_map(|m| half_decelerations(&m.series, m.summary.t_stop_s))
            .collect();
        let r: Vec<f64> = halves.iter().map(|[a, b]| b / a - 1.0).collect();
        Self {
            first_half_over_g: Stat::of(halves.iter().map(|h| h[0] / GRAVITY_M_PER_S2)),
            second_half_over_g: Stat::of(halves.iter().map(|h| h[1] / GRAVITY_M_PER_S2)),
            change: Stat::of(r.iter().copied()),
            left_out: members.len() - halves.len(),
            tost: tost(&r, DECELERATION_MARGIN),
        }
    }
}

/// One model of the deceleration's course fitted to the bin means.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DecelerationModel {
    /// Its parameters (units in [`DecelerationProfile`]'s field docs).
    pub parameters: Vec<f64>,
    /// χ² per degree of freedom about the bin means, weighted by their SE.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub chi2_per_dof: f64,
    /// The model's A/g at each bin.
    pub fitted_over_g: Vec<f64>,
}

/// The deceleration's course over one ensemble's window: bin means ± SE over the runs, and
/// three models fitted to them (weights 1/SE²).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DecelerationProfile {
    /// Bin centres, s.
    pub t_s: Vec<f64>,
    /// Mean over the runs of the bin's A/g (minus the slope of v(t) in the bin, over g).
    pub accel_over_g: Vec<f64>,
    /// Its SE over the runs.
    pub accel_over_g_se: Vec<f64>,
    /// Runs' mean v² at the bin, m²/s².
    pub v_squared: Vec<f64>,
    /// Runs' mean depth at the bin, m.
    pub depth_m: Vec<f64>,
    /// A/g = c: parameters [c].
    pub constant: DecelerationModel,
    /// A/g = a₀ + a₁ (t − t_c) (t_c the window's centre): parameters [a₀, a₁ in 1/s].
    pub linear_in_time: DecelerationModel,
    /// Katsuragi–Durian, A + g = v²/d + κ z / M: parameters [d in m, κ in N/m].
    pub katsuragi_durian: DecelerationModel,
}

/// Weighted least squares of the bin means `y` (A/g) on `rows` with errors `se`: the
/// coefficients, χ²/dof and the fitted values.
fn fit_model(rows: &[Vec<f64>], y: &[f64], se: &[f64]) -> Option<(Vec<f64>, f64, Vec<f64>)> {
    let w: Vec<f64> = se.iter().map(|e| 1.0 / e).collect();
    let (beta, chi2) = weighted_least_squares(rows, y, &w).ok()?;
    let dof = rows.len() - beta.len();
    let fitted = rows
        .iter()
        .map(|r| r.iter().zip(&beta).map(|(x, b)| x * b).sum())
        .collect();
    Some((beta, chi2 / dof as f64, fitted))
}

impl DecelerationProfile {
    /// The profile of `members` over [0.02 s, min(0.15 s, t_stop − 5 ms)] with `t_stop_s`
    /// their mean stopping time (NaN: none), in [`DECELERATION_BINS`] bins; `None` with fewer
    /// than 2 runs, or a bin that some run cannot fit or whose SE is zero.
    pub fn of(members: &[&MemberResult], t_stop_s: f64) -> Option<Self> {
        if members.len() < 2 {
            return None;
        }
        let (start, end) = (
            PENETRATION_START_S,
            penetration_window_end(Some(t_stop_s).filter(|t| t.is_finite())),
        );
        let width = (end - start) / DECELERATION_BINS as f64;
        let g = GRAVITY_M_PER_S2;
        let mut p = Self {
            t_s: Vec::new(),
            accel_over_g: Vec::new(),
            accel_over_g_se: Vec::new(),
            v_squared: Vec::new(),
            depth_m: Vec::new(),
            constant: empty_model(),
            linear_in_time: empty_model(),
            katsuragi_durian: empty_model(),
        };
        for b in 0..DECELERATION_BINS {
            let (lo, hi) = (start + b as f64 * width, start + (b + 1) as f64 * width);
            let a: Vec<f64> = members
                .iter()
                .map(|m| deceleration_between(&m.series, lo, hi, MIN_BIN_SAMPLES))
                .collect::<Option<_>>()?;
            let stat = Stat::of(a.iter().map(|x| x / g));
            let se = stat.sem();
            if se.is_nan() || se <= 0.0 {
                return None;
            }
            p.t_s.push(0.5 * (lo + hi));
            p.accel_over_g.push(stat.mean);
            p.accel_over_g_se.push(se);
            let bin_mean = |f: fn(&CoarseSeries, usize) -> f64| {
                Stat::of(
                    members
                        .iter()
                        .map(|m| mean_between(&m.series, lo, hi, |k| f(&m.series, k))),
                )
                .mean
            };
            p.v_squared
                .push(bin_mean(|s, k| s.velocity_m_per_s[k].powi(2)));
            p.depth_m.push(bin_mean(|s, k| s.depth_m[k]));
        }
        p.fit_models();
        Some(p)
    }

    /// Fits the three models to the bin means.
    fn fit_models(&mut self) {
        let g = GRAVITY_M_PER_S2;
        let (y, se) = (&self.accel_over_g, &self.accel_over_g_se);
        let centre = 0.5 * (self.t_s[0] + self.t_s[self.t_s.len() - 1]);
        let model = |rows: Vec<Vec<f64>>, to_params: &dyn Fn(&[f64]) -> Vec<f64>, y: &[f64]| {
            fit_model(&rows, y, se).map_or_else(empty_model, |(beta, chi2, fitted)| {
                DecelerationModel {
                    parameters: to_params(&beta),
                    chi2_per_dof: chi2,
                    fitted_over_g: fitted,
                }
            })
        };
        self.constant = model(vec![vec![1.0]; y.len()], &|b| b.to_vec(), y);
        self.linear_in_time = model(
            self.t_s.iter().map(|t| vec![1.0, t - centre]).collect(),
            &|b| b.to_vec(),
            y,
        );
        // A/g + 1 = (v²/g)/d + (z/(M g)) κ: linear in 1/d and κ; fitted as A/g + 1 and
        // reported as A/g
        let shifted: Vec<f64> = y.iter().map(|a| a + 1.0).collect();
        let mut kd = model(
            self.v_squared
                .iter()
                .zip(&self.depth_m)
                .map(|(v2, z)| vec![v2 / g, z / (PROJECTILE.mass * g)])
                .collect(),
            &|b| vec![1.0 / b[0], b[1]],
            &shifted,
        );
        kd.fitted_over_g.iter_mut().for_each(|a| *a -= 1.0);
        self.katsuragi_durian = kd;
    }
}

fn empty_model() -> DecelerationModel {
    DecelerationModel {
        parameters: Vec::new(),
        chi2_per_dof: f64::NAN,
        fitted_over_g: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::pc04::V238;
    use crate::reproduce::synthetic::{member, with_series};
    use crate::reproduce::variant::Variant;

    /// v(t) = v₀ − A t − B t²: the deceleration A + 2B t is linear in t, so the line to v over
    /// a half reads it exactly at the mean time of the half's samples (0.0525 s over
    /// [0.02, 0.085] and 0.1175 s over [0.085, 0.15], the window of a run that stopped at
    /// 0.2 s): A₁ = 10 + 40·0.0525 = 12.1 and A₂ = 10 + 40·0.1175 = 14.7 m/s².
    #[test]
    fn halves_read_a_linear_deceleration_at_their_centres() {
        let m = with_series(member(Variant::Baseline, V238, 1, 0.0, 1e-6), |t| {
            (
                2.38 * t - 5.0 * t * t - 20.0 / 3.0 * t.powi(3),
                2.38 - 10.0 * t - 20.0 * t * t,
            )
        });
        let [a1, a2] = half_decelerations(&m.series, m.summary.t_stop_s).unwrap();
        assert!(
            (a1 - 12.1).abs() < 1e-9 && (a2 - 14.7).abs() < 1e-9,
            "{a1} {a2}"
        );
        // a run that stopped at 0.035 s has a 10 ms window: halves of 10 samples, read; at
        // 0.034 s, 9 ms: halves of 9, none
        let mut short = m.clone();
        short.summary.t_stop_s = Some(0.035);
        assert!(half_decelerations(&short.series, short.summary.t_stop_s).is_some());
        short.summary.t_stop_s = Some(0.034);
        assert!(half_decelerations(&short.series, short.summary.t_stop_s).is_none());
    }

    /// An ensemble decelerating as Katsuragi–Durian says (M dv/dt = M g − M v²/d − κ z,
    /// integrated at 10 µs, v₀ spread by ±1 % across five runs so that the bins have an SE)
    /// gives back d and κ within 3 %, and a constant fits it worse; an ensemble at constant
    /// A (r = 0 in every run) gives back A/g with no change.
    #[test]
    fn the_profile_recovers_the_model_it_was_made_from() {
        let (g, d, kappa, mass) = (GRAVITY_M_PER_S2, 0.12, 4.0, PROJECTILE.mass);
        let kd_run = |v0: f64| {
            let (mut z, mut v, mut out) = (0.0f64, v0, Vec::new());
            let dt = 1e-5;
            for k in 0..25_000 {
                if k % 50 == 25 {
                    out.push((z, v));
                }
                let a = g - v * v / d - kappa * z / mass;
                v += a * dt;
                z += v * dt;
            }
            out
        };
        let members: Vec<MemberResult> = [-0.01, -0.005, 0.0, 0.005, 0.01]
            .iter()
            .enumerate()
            .map(|(i, w)| {
                let path = kd_run(V238 * (1.0 + w));
                with_series(
                    member(Variant::Baseline, V238, i as u64 + 1, 0.0, 1e-6),
                    |t| path[((t - 0.000_25) / 0.000_5).round() as usize],
                )
            })
            .collect();
        let refs: Vec<&MemberResult> = members.iter().collect();
        let p = DecelerationProfile::of(&refs, 0.2).expect("a profile");
        let kd = &p.katsuragi_durian.parameters;
        assert!((kd[0] / d - 1.0).abs() < 0.03, "d {kd:?}");
        assert!((kd[1] / kappa - 1.0).abs() < 0.03, "kappa {kd:?}");
        assert!(
            p.katsuragi_durian.chi2_per_dof < p.constant.chi2_per_dof,
            "{p:?}"
        );
        // constant A = 12 m/s², each run's speed offset by its own amount
        let constant: Vec<MemberResult> = (0..5)
            .map(|i| {
                let v0 = 2.38 + 0.01 * i as f64;
                with_series(member(Variant::Baseline, V238, i + 1, 0.0, 1e-6), |t| {
                    (v0 * t - 6.0 * t * t, v0 - 12.0 * t)
                })
            })
            .collect();
        let refs: Vec<&MemberResult> = constant.iter().collect();
        let c = DecelerationChange::of(&refs);
        assert_eq!((c.change.n, c.left_out), (5, 0));
        assert!(c.change.mean.abs() < 1e-12 && c.change.std < 1e-12, "{c:?}");
        assert!((c.first_half_over_g.mean - 12.0 / g).abs() < 1e-9);
        assert!(c.tost.unwrap().equivalent);
    }
}

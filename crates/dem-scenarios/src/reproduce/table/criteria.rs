//! The P1–P9 criteria of [physics §6](dem_core::physics): one function per row, each with
//! its band, its pass rule and the note that says how its number was made.

use crate::reproduce::ensemble::{
    DecelerationChange, Group, TailChange, DECELERATION_MARGIN, KS_PERMUTATIONS, TAIL_CHANGE_MARGIN,
};
use crate::reproduce::pc04::{
    PC04_ALPHA_ERR_S_PER_CM, PC04_ALPHA_S_PER_CM, PC04_F_STAR_SLOPE_MN_S_PER_CM,
    PC04_MEAN_FORCE_FIG4_N, PC04_PSD_EXPONENT, PC04_T_STOP_S,
};
use crate::reproduce::result::MemberResult;
use crate::reproduce::table::context::{
    accel_over_g, cm, depth_final, in_band, paired_vs_baseline,
};
use crate::reproduce::table::schema::{AlphaTable, Row, SpeedRow};
use crate::reproduce::variant::Variant;
use crate::stats::distributions::student_t_quantile;
use crate::stats::line::{line_fit, origin_r_squared, weighted_line_fit, LineFit};
use crate::stats::summary::{finite, Stat};
use crate::stats::tost::TEST_LEVEL;

/// Runs per ensemble the spec asks for (P1, P4).
const MIN_RUNS: usize = 5;

/// P6's tail reading: r = s(t3)/s(t2) - 1 with its SE and the verdict at the margin.
fn tail_change_text(t: Option<TailChange>) -> String {
    t.map_or("tail change n/a".into(), |t| {
        format!(
            "tail scale {:.1} -> {:.1} mN above {:.1} mN, change {:+.1} % (+- {} SE; {} at +-{:.0} %)",
            t.scale_t2_mn,
            t.scale_t3_mn,
            t.threshold_mn,
            100.0 * t.change,
            t.change_se
                .map_or("n/a".into(), |e| format!("{:.1} %", 100.0 * e)),
            if t.stationary() {
                "stationary"
            } else if t.changed() {
                "changed beyond"
            } else {
                "not resolved"
            },
            100.0 * TAIL_CHANGE_MARGIN
        )
    })
}

/// Fewest runs at every speed for P2's per-speed statement (a mean with an SE per speed).
const PER_SPEED_RUNS: usize = 10;

/// P2 per speed, where every baseline speed has at least [`PER_SPEED_RUNS`] runs: each
/// speed's mean t_stop ± SE and the line through them against v₀ (empty otherwise, as in the
/// paper's campaign of 5 runs a speed).
fn t_stop_per_speed(base: &[&Group]) -> String {
    if base.is_empty() || base.iter().any(|g| g.t_stop_s.n < PER_SPEED_RUNS) {
        return String::new();
    }
    let each: Vec<String> = base
        .iter()
        .map(|g| {
            format!(
                "{:.0}: {:.4} +- {:.4} s ({})",
                cm(g.v0_m_per_s),
                g.t_stop_s.mean,
                g.t_stop_s.sem(),
                g.t_stop_s.n
            )
        })
        .collect();
    let (x, y): (Vec<f64>, Vec<f64>) = base
        .iter()
        .map(|g| (cm(g.v0_m_per_s), g.t_stop_s.mean))
        .unzip();
    let line = line_fit(&x, &y).map_or("n/a".into(), |f| {
        format!(
            "t_stop = {:.4} s + {:.2e} (+- {:.2e} SE) s per cm/s x v0, the slope {:.1} SE from zero",
            f.intercept,
            f.slope,
            f.slope_err,
            (f.slope / f.slope_err).abs()
        )
    });
    format!(
        "; per speed (mean +- SE, runs): {}; {}",
        each.join(", "),
        line
    )
}

/// Runs at 238 cm/s from which P6 is also judged there.
const P6_SECOND_SPEED_RUNS: usize = 20;

/// "none", or how many runs of which speed never reached v ≤ 0.05 v₀ (t_stop undefined).
fn unstopped_runs(base: &[&Group]) -> String {
    let list: Vec<String> = base
        .iter()
        .filter(|g| g.t_stop_s.n < g.runs)
        .map(|g| {
            format!(
                "{} of {} at {:.0} cm/s",
                g.runs - g.t_stop_s.n,
                g.runs,
                cm(g.v0_m_per_s)
            )
        })
        .collect();
    if list.is_empty() {
        "none".into()
    } else {
        list.join(", ")
    }
}

/// P1: α from A/g of the penetration window against v₀ through the origin, over at least four
/// speeds of at least five runs.
pub(super) fn p1_alpha(alpha: &AlphaTable, speeds_fitted: usize, base: &[&Group]) -> Row {
    let min_runs = base.iter().map(|g| g.runs).min().unwrap_or(0);
    let band = [0.0054, 0.0074];
    let ours = finite(alpha.penetration_window_s_per_cm);
    Row {
        id: "P1".into(),
        observable: "alpha from A/g vs v0 through the origin (penetration-window parabola)".into(),
        pc04: Some(PC04_ALPHA_S_PER_CM),
        pc04_text: format!("{PC04_ALPHA_S_PER_CM} ± {PC04_ALPHA_ERR_S_PER_CM} s/cm"),
        ours,
        uncertainty: finite(alpha.penetration_window_s_per_cm_err),
        band,
        pass: in_band(ours, band) && speeds_fitted >= 4 && min_runs >= MIN_RUNS,
        unit: "s/cm".into(),
        note: format!(
            "uncertainty: SE, the larger of the per-speed SEs propagated and the speeds' scatter about the line; {} speeds, at least {min_runs} runs each (the criterion needs >= 4 and >= 5); free intercept: {}",
            speeds_fitted,
            alpha.penetration_window_free_intercept.map_or("n/a".into(), |f| format!(
                "A/g = {:.3} + {:.5} s/cm x v0 (slope +- {:.5} SE)",
                f.intercept, f.slope, f.slope_err
            ))
        ),
    }
}

/// P2: the stopping time, its mean over the speeds within the band and its spread within
/// 20 %, every speed with a t_stop.
pub(super) fn p2_stopping_time(base: &[&Group]) -> Row {
    let t_stops: Vec<f64> = base
        .iter()
        .map(|g| g.t_stop_s.mean)
        .filter(|t| t.is_finite())
        .collect();
    let ts = Stat::of(t_stops.iter().copied());
    let spread = if t_stops.is_empty() {
        f64::NAN
    } else {
        (t_stops.iter().copied().fold(f64::MIN, f64::max)
            - t_stops.iter().copied().fold(f64::MAX, f64::min))
            / ts.mean
    };
    let band = [0.11, 0.20];
    let ours = finite(ts.mean);
    let each_speed_has_t_stop = t_stops.len() == base.len() && !base.is_empty();
    Row {
        id: "P2".into(),
        observable: "stopping time t_stop (v <= 0.05 v0), mean over the speeds".into(),
        pc04: Some(PC04_T_STOP_S),
        pc04_text: format!("about {PC04_T_STOP_S} s (1/(alpha g) = 0.159 s), independent of v0"),
        ours,
        uncertainty: finite(ts.std),
        band,
        pass: in_band(ours, band) && spread <= 0.20 && each_speed_has_t_stop,
        unit: "s".into(),
        note: format!(
            "uncertainty: SD over the speeds; spread (max - min)/mean = {:.1} % (criterion <= 20 %); runs still moving at the record's end, left out of their speed's mean (which they bias low): {}{}",
            100.0 * spread,
            unstopped_runs(base),
            t_stop_per_speed(base)
        ),
    }
}

/// P3: the final depth proportional to v₀, not only affine (docs/referee_margins.md): R² of
/// the line through the origin, and the weighted free line's intercept within 2 SE of 0.
pub(super) fn p3_depth_proportional(base: &[&Group]) -> Row {
    let (xz, (yz, ez)): (Vec<f64>, (Vec<f64>, Vec<f64>)) = base
        .iter()
        .map(|g| {
            (
                cm(g.v0_m_per_s),
                (g.depth_final_m.mean * 100.0, g.depth_final_m.sem() * 100.0),
            )
        })
        .filter(|(_, (z, _))| z.is_finite())
        .unzip();
    let zf = line_fit(&xz, &yz);
    let zw = weighted_line_fit(&xz, &yz, &ez);
    let r2_origin = origin_r_squared(&xz, &yz);
    let band = [0.97, 1.0];
    let ours = r2_origin.and_then(finite);
    let through_origin = zw.is_some_and(|(f, _)| f.intercept.abs() < 2.0 * f.intercept_err);
    Row {
        id: "P3".into(),
        observable: "final depth z_f proportional to v0: R^2 of the line through the origin, and the weighted free line's intercept within 2 SE of 0".into(),
        pc04: None,
        pc04_text: "z_f proportional to v0".into(),
        ours,
        uncertainty: None,
        band,
        pass: in_band(ours, band) && through_origin && xz.len() >= 4,
        unit: "1".into(),
        note: match (zf, zw) {
            (Some(f), Some((w, chi2))) => format!(
                "weighted free line z_f = {:.2} (+- {:.2} SE) cm + {:.4} (+- {:.4} SE) s x v0 (chi2_red {:.1}; errors scaled by its root when > 1): intercept {} 0; unweighted: R^2 {:.4} (affine), intercept {:.2} (+- {:.2} SE) cm; {} speeds; criterion docs/referee_margins.md",
                w.intercept,
                w.intercept_err,
                w.slope,
                w.slope_err,
                chi2,
                if through_origin { "consistent with" } else { "not consistent with" },
                f.r_squared,
                f.intercept,
                f.intercept_err,
                xz.len()
            ),
            _ => "fewer than three speeds with errors".into(),
        },
    }
}

/// P4: the PSD exponent of F_y at 238 cm/s (`g238`), ensemble mean over at least five runs.
pub(super) fn p4_psd_exponent(g238: Option<&Group>) -> Row {
    let psd = g238.map(|g| g.psd_exponent);
    let band = [1.7, 2.5];
    let ours = psd.and_then(|s| finite(s.mean));
    Row {
        id: "P4".into(),
        observable: "PSD exponent of F_y, 50 Hz - 2 kHz, 238 cm/s, ensemble mean".into(),
        pc04: Some(PC04_PSD_EXPONENT),
        pc04_text: format!("{PC04_PSD_EXPONENT} ± 0.2"),
        ours,
        uncertainty: psd.and_then(|s| finite(s.std)),
        band,
        pass: in_band(ours, band) && psd.is_some_and(|s| s.n >= MIN_RUNS),
        unit: "1".into(),
        note: format!(
            "uncertainty: SD over {} runs (criterion >= 5)",
            psd.map_or(0, |s| s.n)
        ),
    }
}

/// P5: ⟨F_y⟩ over 0.100–0.108 s at 238 cm/s (`g238`), ensemble mean.
pub(super) fn p5_mean_force(g238: Option<&Group>) -> Row {
    let f4 = g238.map(|g| g.mean_force_fig4_window_n);
    let band = [0.4, 1.0];
    let ours = f4.and_then(|s| finite(s.mean));
    Row {
        id: "P5".into(),
        observable: "<F_y> over 0.100-0.108 s at 238 cm/s, ensemble mean".into(),
        pc04: Some(PC04_MEAN_FORCE_FIG4_N),
        pc04_text: format!(
            "{PC04_MEAN_FORCE_FIG4_N} N (one run); the law predicts M(g + A) = 0.80 N"
        ),
        ours,
        uncertainty: f4.and_then(|s| finite(s.std)),
        band,
        pass: in_band(ours, band),
        unit: "N".into(),
        note: format!(
            "uncertainty: SD over {} runs (one 8 ms sample per run)",
            f4.map_or(0, |s| s.n)
        ),
    }
}

/// P6: P(F) stationary during penetration at 112 cm/s (`g112`), the runs as the independent
/// samples (one run's forces are correlated), with ln P linear above F* and the exponential
/// tail unchanged; also at 238 cm/s (`g238`) where that ensemble is as large.
pub(super) fn p6_stationary_pdf(g112: Option<&Group>, g238: Option<&Group>) -> Row {
    let ks_runs = g112.and_then(|g| g.ks_p_value_t2_t3_runs);
    let ks_pooled = g112.and_then(|g| g.ks_p_value_t2_t3);
    let tail = g112
        .and_then(|g| g.pdf_penetration.as_ref())
        .and_then(|p| p.tail_r_squared);
    let band = [0.05, 1.0];
    // a second speed where its ensemble is as large (the strength campaign: 50 runs at 238)
    let p6_238 = g238.filter(|g| g.runs >= P6_SECOND_SPEED_RUNS);
    let ks_238 = p6_238.and_then(|g| g.ks_p_value_t2_t3_runs);
    let tail_238 = p6_238
        .and_then(|g| g.pdf_penetration.as_ref())
        .and_then(|p| p.tail_r_squared);
    let tail_112 = g112.and_then(|g| g.tail_change_t2_t3);
    let tail_change_238 = p6_238.and_then(|g| g.tail_change_t2_t3);
    let second_passes = p6_238.is_none()
        || (ks_238.is_some_and(|p| p > 0.05)
            && tail_238.is_some_and(|r| r >= 0.95)
            && tail_change_238.is_some_and(|t| t.stationary()));
    let second = p6_238.map_or(String::new(), |g| {
        format!(
            "; at 238 cm/s ({} runs): KS p = {}, tail R^2 = {}, {} (a pass needs both speeds)",
            g.runs,
            ks_238.map_or("n/a".into(), |p| format!("{p:.4}")),
            tail_238.map_or("n/a".into(), |r| format!("{r:.3}")),
            tail_change_text(tail_change_238)
        )
    });
    Row {
        id: "P6".into(),
        observable: "P(F) stationary in penetration: p-value of the KS distance between the pooled P(F) at t2 = 0.05 s and t3 = 0.12 s, 112 cm/s, runs as the samples (t2, t3 swapped within random runs)".into(),
        pc04: None,
        pc04_text: "time invariant during penetration, exponential tail".into(),
        ours: ks_runs,
        uncertainty: None,
        band,
        pass: ks_runs.is_some_and(|p| p > 0.05)
            && tail.is_some_and(|r| r >= 0.95)
            && tail_112.is_some_and(|t| t.stationary())
            && second_passes,
        unit: "1".into(),
        note: format!(
            "also needs ln P linear above F* (R^2 >= 0.95): R^2 = {}, and the exponential tail unchanged: {}; {} runs, {} permutations; the KS p counting every pooled force as independent is {} (it is not: force chains, and snapshots 0.2 ms apart share most contacts){second}",
            tail.map_or("n/a".into(), |r| format!("{r:.3}")),
            tail_change_text(tail_112),
            g112.map_or(0, |g| g.runs),
            KS_PERMUTATIONS,
            ks_pooled.map_or("n/a".into(), |p| if p < 1e-300 {
                "below 1e-300".into()
            } else {
                format!("{p:.1e}")
            }),
        ),
    }
}

/// A weighted line of a per-speed reading against v₀ over the `speeds` where it and its
/// error are defined: the fit, its χ²_red and the speeds used.
fn per_speed_line(
    speeds: &[SpeedRow],
    value: fn(&SpeedRow) -> Option<f64>,
    err: fn(&SpeedRow) -> Option<f64>,
) -> Option<(LineFit, f64, usize)> {
    let (x, (y, e)): (Vec<f64>, (Vec<f64>, Vec<f64>)) = speeds
        .iter()
        .filter_map(|s| Some((s.v0_cm_per_s, (value(s)?, err(s)?))))
        .unzip();
    weighted_line_fit(&x, &y, &e).map(|(f, chi2)| (f, chi2, x.len()))
}

/// "slope ± SE (n speeds, χ²_red)" of a [`per_speed_line`], or "n/a".
fn slope_text(f: Option<(LineFit, f64, usize)>) -> String {
    f.map_or("n/a".to_string(), |(l, chi2, n)| {
        format!(
            "{:.3} +- {:.3} SE ({n} speeds, chi2_red {chi2:.1})",
            l.slope, l.slope_err
        )
    })
}

/// P7: dF*/dv₀, the maximum-likelihood F* (its range does not move with the forces pooled)
/// weighted by its bootstrap error over the runs; the other estimators beside it.
pub(super) fn p7_f_star_slope(speeds: &[SpeedRow]) -> Row {
    let fs = per_speed_line(
        speeds,
        |s| s.f_star_likelihood_mn,
        |s| s.f_star_likelihood_err_mn,
    );
    let fs_breakpoint = per_speed_line(speeds, |s| s.f_star_mn, |s| s.f_star_err_mn);
    let fs_inflection = per_speed_line(
        speeds,
        |s| s.f_star_inflection_mn,
        |s| s.f_star_inflection_err_mn,
    );
    let fs_scale = per_speed_line(speeds, |s| s.tail_scale_mn, |s| s.tail_scale_err_mn);
    let band = [0.035, 0.059];
    let ours = fs.map(|f| f.0.slope).and_then(finite);
    Row {
        id: "P7".into(),
        observable: "dF*/dv0 of P(F) pooled over t2 and t3 (maximum-likelihood F*, fit weighted by its bootstrap error)".into(),
        pc04: Some(PC04_F_STAR_SLOPE_MN_S_PER_CM),
        pc04_text: format!("{PC04_F_STAR_SLOPE_MN_S_PER_CM} ± 0.004 mN s/cm"),
        ours,
        uncertainty: fs.map(|f| f.0.slope_err).and_then(finite),
        band,
        // a slope whose error spans the band says nothing: a pass needs it resolved
        pass: in_band(ours, band)
            && fs.is_some_and(|(f, _, n)| n >= 4 && f.slope_err < 0.5 * (band[1] - band[0])),
        unit: "mN s/cm".into(),
        note: fs.map_or("F* with an error at fewer than three speeds".into(), |(f, chi2, n)| {
            format!(
                "F* = {:.1} (+- {:.1} SE) mN + slope x v0 over {n} speeds (chi2_red {chi2:.1}; errors scaled by its root when > 1); uncertainty: SE of the slope, which must be below the band's half width ({:.3}) for a pass; F* per speed: bootstrap SD over the runs. Other readings, mN s/cm: breakpoint F* {}, inflection F* {}, tail scale above F* {}",
                f.intercept,
                f.intercept_err,
                0.5 * (band[1] - band[0]),
                slope_text(fs_breakpoint),
                slope_text(fs_inflection),
                slope_text(fs_scale)
            )
        }),
    }
}

/// P8: dt independence, the larger paired change of A/g and z_f at half the plan's step
/// `dt_s` (s), paired by bed (the half-dt runs drop on the baseline's beds).
pub(super) fn p8_dt_independence(results: &[MemberResult], dt_s: f64) -> Row {
    let da = paired_vs_baseline(results, Variant::HalfDt, accel_over_g);
    let dz = paired_vs_baseline(results, Variant::HalfDt, depth_final);
    let larger = if da.mean.abs() >= dz.mean.abs() || !dz.mean.is_finite() {
        da
    } else {
        dz
    };
    let (p8, p8_err, p8_runs) = (
        finite(larger.mean.abs()),
        finite(larger.sem()),
        da.n.min(dz.n),
    );
    let band = [0.0, 0.03];
    Row {
        id: "P8".into(),
        observable: "dt independence: largest mean relative change of A/g and z_f at half dt, paired by bed, 238 cm/s".into(),
        pc04: None,
        pc04_text: "dt below 1 us did not change results".into(),
        ours: p8,
        uncertainty: p8_err,
        band,
        pass: in_band(p8, band) && p8_runs >= 3,
        unit: "1".into(),
        note: format!(
            "dt {:.2} us vs {:.2} us on the same beds and abscissae, {p8_runs} pairs (criterion >= 3); uncertainty: standard error over the pairs",
            0.5 * dt_s * 1e6,
            dt_s * 1e6
        ),
    }
}

/// Speeds P9 needs judged (P1's count of speeds).
const P9_MIN_SPEEDS: usize = 4;

/// One speed's P9 verdict (docs/constant_deceleration_margins.md): "constant" (TOST at ±δ),
/// "changes" (|r̄| beyond δ, one-sided t at 1 − 0.05/k, Bonferroni over the k speeds judged)
/// or "not resolved".
fn deceleration_verdict(d: &DecelerationChange, speeds_judged: usize) -> &'static str {
    let (n, se) = (d.change.n, d.change.sem());
    let q = student_t_quantile(1.0 - TEST_LEVEL / speeds_judged as f64, (n - 1) as f64);
    if d.tost.is_some_and(|t| t.equivalent) {
        "constant"
    } else if se > 0.0 && (d.change.mean.abs() - DECELERATION_MARGIN) / se > q {
        "changes"
    } else {
        "not resolved"
    }
}

/// The three models' χ²/dof at one speed, and the Katsuragi–Durian constants.
fn deceleration_models_text(g: &Group) -> String {
    g.deceleration_profile.as_ref().map_or(String::new(), |p| {
        let kd = &p.katsuragi_durian;
        format!(
            " [chi2/dof: constant {:.1}, linear in t {:.1}, Katsuragi-Durian {:.1} (d = {:.1} cm, kappa = {:.2} N/m)]",
            p.constant.chi2_per_dof,
            p.linear_in_time.chi2_per_dof,
            kd.chi2_per_dof,
            kd.parameters.first().map_or(f64::NAN, |d| 100.0 * d),
            kd.parameters.get(1).copied().unwrap_or(f64::NAN),
        )
    })
}

/// P9: PC04's constant deceleration in the penetration window
/// (docs/constant_deceleration_margins.md): r = A₂/A₁ − 1 between the window's halves, per
/// speed, judged at ±10 %; passes when every judged speed (≥ 5 runs, ≥ 4 speeds) is constant.
pub(super) fn p9_constant_deceleration(base: &[&Group]) -> Row {
    let judged: Vec<(&Group, &DecelerationChange)> = base
        .iter()
        .filter_map(|g| {
            g.deceleration
                .as_ref()
                .filter(|d| d.change.n >= MIN_RUNS)
                .map(|d| (*g, d))
        })
        .collect();
    let k = judged.len();
    let verdicts: Vec<&str> = judged
        .iter()
        .map(|(_, d)| deceleration_verdict(d, k))
        .collect();
    let largest = judged
        .iter()
        .map(|(_, d)| d)
        .max_by(|a, b| a.change.mean.abs().total_cmp(&b.change.mean.abs()));
    let each: Vec<String> = judged
        .iter()
        .zip(&verdicts)
        .map(|((g, d), v)| {
            format!(
                "{:.0}: {:+.1} +- {:.1} % ({} runs; A/g {:.3} -> {:.3}) {v}{}",
                cm(g.v0_m_per_s),
                100.0 * d.change.mean,
                100.0 * d.change.sem(),
                d.change.n,
                d.first_half_over_g.mean,
                d.second_half_over_g.mean,
                deceleration_models_text(g),
            )
        })
        .collect();
    let band = [-DECELERATION_MARGIN, DECELERATION_MARGIN];
    Row {
        id: "P9".into(),
        observable: "constant deceleration in the penetration window: change r = A2/A1 - 1 of the deceleration from the window's first half to its second, per speed".into(),
        pc04: Some(0.0),
        pc04_text: "\"the projectile's average acceleration is constant: y(t) is described by a parabola\"".into(),
        ours: largest.and_then(|d| finite(d.change.mean)),
        uncertainty: largest.and_then(|d| finite(d.change.sem())),
        band,
        pass: k >= P9_MIN_SPEEDS && verdicts.iter().all(|v| *v == "constant"),
        unit: "fraction".into(),
        note: format!(
            "ours: the speed of largest |r|, +- SE over runs; margin 10 % fixed in docs/constant_deceleration_margins.md before the numbers; per speed (TOST at +-10 %, 'changes' = beyond the margin at Bonferroni 0.05/{k}): {}",
            each.join("; ")
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unstopped_runs_are_counted_per_speed() {
        // a group whose t_stop is known for `stopped` of `runs` members
        let group = |v0: f64, runs: usize, stopped: usize| Group {
            t_stop_s: Stat::of((0..runs).map(|k| if k < stopped { 0.2 } else { f64::NAN })),
            ..Group::blank(v0, runs)
        };
        let (a, b, c) = (group(1.12, 50, 48), group(2.38, 5, 5), group(4.0, 5, 4));
        assert_eq!(unstopped_runs(&[&b]), "none");
        assert_eq!(
            unstopped_runs(&[&a, &b, &c]),
            "2 of 50 at 112 cm/s, 1 of 5 at 400 cm/s"
        );
    }
}

//! Synthetic ensembles built to pass and to fail each P-row: the rows' bands, run counts and
//! joint conditions, on per-run values whose statistics are known by hand.

use super::alpha::alpha_table;
use super::criteria::*;
use super::schema::SpeedRow;
use crate::reproduce::ensemble::{Group, PooledPdf, Stat, TailChange};
use crate::reproduce::pc04::{V112, V238};
use crate::reproduce::result::MemberResult;
use crate::reproduce::synthetic::member;
use crate::reproduce::variant::Variant;

/// The scan's speeds, m/s.
const SPEEDS: [f64; 4] = [V112, 1.5, 2.0, V238];
/// Per-run relative scatter, summing to zero (each speed's mean is the designed value).
const WOBBLE: [f64; 5] = [-0.02, -0.01, 0.0, 0.01, 0.02];

/// Per-run values `value · (1 + w)` of `runs` runs (the first `runs` of [`WOBBLE`]).
fn runs_of(value: f64, runs: usize) -> Stat {
    Stat::of(WOBBLE[..runs].iter().map(|w| value * (1.0 + w)))
}

/// A baseline group at `v0` of `runs` runs filled by `fill`.
fn group(v0: f64, runs: usize, fill: impl Fn(&mut Group, f64)) -> Group {
    let mut g = Group::blank(v0, runs);
    fill(&mut g, v0);
    g
}

fn refs(groups: &[Group]) -> Vec<&Group> {
    groups.iter().collect()
}

#[test]
fn p1_alpha_passes_in_band_on_four_speeds_of_five_runs() {
    // A/g = α · v₀ (cm/s) at every speed: the line through the origin reads α exactly
    let scan = |alpha: f64, speeds: &[f64], runs: usize| {
        let groups: Vec<Group> = speeds
            .iter()
            .map(|&v| {
                group(v, runs, |g, v| {
                    g.accel_over_g = runs_of(alpha * v * 100.0, runs);
                })
            })
            .collect();
        let (table, fitted) = alpha_table(&refs(&groups));
        p1_alpha(&table, fitted, &refs(&groups))
    };
    let pass = scan(0.0064, &SPEEDS, 5);
    assert!((pass.ours.unwrap() - 0.0064).abs() < 1e-12, "{pass:?}");
    assert!(pass.uncertainty.unwrap() > 0.0 && pass.pass, "{pass:?}");
    // out of the band [0.0054, 0.0074]; three speeds; four runs at each speed
    assert!(!scan(0.0080, &SPEEDS, 5).pass);
    assert!(!scan(0.0050, &SPEEDS, 5).pass);
    assert!(!scan(0.0064, &SPEEDS[..3], 5).pass);
    assert!(!scan(0.0064, &SPEEDS, 4).pass);
}

#[test]
fn p2_stopping_time_needs_band_spread_and_every_speed() {
    let scan = |t: [f64; 4]| {
        let groups: Vec<Group> = SPEEDS
            .iter()
            .zip(t)
            .map(|(&v, t)| group(v, 5, |g, _| g.t_stop_s = runs_of(t, 5)))
            .collect();
        p2_stopping_time(&refs(&groups))
    };
    // mean 0.153 75 s, spread 0.01/0.153 75 = 6.5 %
    let pass = scan([0.15, 0.16, 0.155, 0.15]);
    assert!(
        (pass.ours.unwrap() - 0.153_75).abs() < 1e-12 && pass.pass,
        "{pass:?}"
    );
    // spread 0.04/0.15 = 27 % > 20 %; 22 % just above; mean 0.22 s above the band
    assert!(!scan([0.13, 0.17, 0.15, 0.15]).pass);
    let edge = scan([0.14, 0.17, 0.155, 0.155]);
    assert!(
        edge.note.contains("spread (max - min)/mean = 19.4 %") && edge.pass,
        "{edge:?}"
    );
    assert!(!scan([0.135, 0.17, 0.155, 0.155]).pass);
    assert!(!scan([0.22, 0.22, 0.21, 0.22]).pass);
    // a speed where no run stopped: not every speed has a t_stop
    assert!(!scan([0.15, 0.16, f64::NAN, 0.15]).pass);
}

#[test]
fn p3_depth_is_proportional_not_only_affine() {
    // z_f (m) = intercept + slope · v₀ at every speed, ±`scatter` per run
    let scan = |intercept: f64, slope: f64, scatter: f64, speeds: &[f64]| {
        let groups: Vec<Group> = speeds
            .iter()
            .map(|&v| {
                group(v, 5, |g, v| {
                    let z = intercept + slope * v;
                    g.depth_final_m =
                        Stat::of(WOBBLE.iter().map(|w| z * (1.0 + scatter * w / 0.02)));
                })
            })
            .collect();
        p3_depth_proportional(&refs(&groups))
    };
    let pass = scan(0.0, 0.042, 0.02, &SPEEDS);
    assert!(
        (pass.ours.unwrap() - 1.0).abs() < 1e-12 && pass.pass,
        "{pass:?}"
    );
    // a 3 mm intercept with 0.1 % scatter: R² through the origin still above 0.97, but the
    // weighted free line's intercept is many SEs from 0
    let affine = scan(0.003, 0.042, 0.001, &SPEEDS);
    assert!(affine.ours.unwrap() >= 0.97 && !affine.pass, "{affine:?}");
    assert!(
        affine.note.contains("not consistent with"),
        "{}",
        affine.note
    );
    // a large intercept fails R² too; three speeds are not enough
    let flat = scan(0.08, 0.005, 0.02, &SPEEDS);
    assert!(
        flat.ours.is_none_or(|r2| r2 < 0.97) && !flat.pass,
        "{flat:?}"
    );
    assert!(!scan(0.0, 0.042, 0.02, &SPEEDS[..3]).pass);
}

#[test]
fn p4_and_p5_read_the_238_ensemble() {
    let g = |runs: usize, exponent: f64, force: f64| {
        group(V238, runs, |g, _| {
            g.psd_exponent = runs_of(exponent, runs);
            g.mean_force_fig4_window_n = runs_of(force, runs);
        })
    };
    let p4 = p4_psd_exponent(Some(&g(5, 2.0, 0.7)));
    assert!((p4.ours.unwrap() - 2.0).abs() < 1e-12 && p4.pass, "{p4:?}");
    assert!((p4.uncertainty.unwrap() - 2.0 * 0.01 * 2.5f64.sqrt()).abs() < 1e-12);
    assert!(!p4_psd_exponent(Some(&g(4, 2.0, 0.7))).pass, "four runs");
    assert!(!p4_psd_exponent(Some(&g(5, 2.6, 0.7))).pass);
    assert!(!p4_psd_exponent(Some(&g(5, 1.6, 0.7))).pass);
    assert!(!p4_psd_exponent(None).pass);
    let p5 = p5_mean_force(Some(&g(5, 2.0, 0.7)));
    assert!((p5.ours.unwrap() - 0.7).abs() < 1e-12 && p5.pass, "{p5:?}");
    assert!(!p5_mean_force(Some(&g(5, 2.0, 1.1))).pass);
    assert!(!p5_mean_force(Some(&g(5, 2.0, 0.3))).pass);
    assert!(!p5_mean_force(Some(&g(5, 2.0, f64::NAN))).pass);
}

/// A group at `v0` of `runs` runs with P6's readings: the run-level KS p, the penetration
/// P(F)'s tail R² and the tail's change ± SE.
fn p6_group(v0: f64, runs: usize, ks: f64, r2: f64, change: f64, se: f64) -> Group {
    group(v0, runs, |g, _| {
        g.ks_p_value_t2_t3_runs = Some(ks);
        g.ks_p_value_t2_t3 = Some(1e-20);
        g.pdf_penetration = Some(PooledPdf {
            t_s: f64::NAN,
            contacts: 1,
            counts: vec![1],
            f_star_mn: Some(10.0),
            f_star_inflection_mn: None,
            tail_r_squared: Some(r2),
            likelihood: None,
        });
        g.tail_change_t2_t3 = Some(TailChange {
            threshold_mn: 10.0,
            scale_t2_mn: 20.0,
            scale_t3_mn: 20.0 * (1.0 + change),
            change,
            change_se: Some(se),
        });
    })
}

#[test]
fn p6_needs_the_runs_ks_the_straight_tail_and_the_unchanged_scale() {
    let ok = p6_group(V112, 20, 0.40, 0.99, 0.01, 0.02);
    let row = p6_stationary_pdf(Some(&ok), None);
    assert_eq!(row.ours, Some(0.40));
    assert!(row.pass, "{row:?}");
    // the pooled KS (every force counted) is reported, never decides
    assert!(row.note.contains("1.0e-20"), "{}", row.note);
    for (bad, what) in [
        (p6_group(V112, 20, 0.04, 0.99, 0.01, 0.02), "KS p 0.04"),
        (p6_group(V112, 20, 0.40, 0.94, 0.01, 0.02), "tail R² 0.94"),
        // 90 % interval 0.01 ± 0.099: not inside ±10 %
        (
            p6_group(V112, 20, 0.40, 0.99, 0.01, 0.055),
            "tail change not resolved",
        ),
        (p6_group(V112, 20, 0.40, 0.99, 0.2, 0.02), "tail changed"),
    ] {
        assert!(!p6_stationary_pdf(Some(&bad), None).pass, "{what}");
    }
    // at 238 cm/s with 20 runs both speeds must hold; a 5-run 238 ensemble is not judged
    let bad_238 = p6_group(V238, 20, 0.01, 0.99, 0.01, 0.02);
    let row = p6_stationary_pdf(Some(&ok), Some(&bad_238));
    assert!(
        !row.pass && row.note.contains("a pass needs both speeds"),
        "{row:?}"
    );
    let small_238 = p6_group(V238, 5, 0.01, 0.99, 0.01, 0.02);
    assert!(p6_stationary_pdf(Some(&ok), Some(&small_238)).pass);
    let good_238 = p6_group(V238, 20, 0.30, 0.98, -0.02, 0.03);
    assert!(p6_stationary_pdf(Some(&ok), Some(&good_238)).pass);
    assert!(!p6_stationary_pdf(None, None).pass);
}

/// A speed row at `v0` (m/s) with the likelihood F* and its error, mN.
fn speed_row(v0: f64, f_star: f64, err: f64) -> SpeedRow {
    SpeedRow {
        v0_cm_per_s: v0 * 100.0,
        runs: 5,
        accel_over_g: Stat::of([]),
        accel_over_g_linear: Stat::of([]),
        mean_accel_over_g: Stat::of([]),
        t_stop_s: Stat::of([]),
        depth_final_m: Stat::of([]),
        f_star_mn: None,
        f_star_err_mn: None,
        f_star_inflection_mn: None,
        f_star_inflection_err_mn: None,
        f_star_likelihood_mn: Some(f_star),
        f_star_likelihood_err_mn: Some(err),
        tail_scale_mn: None,
        tail_scale_err_mn: None,
        f_star_resamples_failed: [0; 3],
        katsuragi_durian: None,
        deceleration: None,
        deceleration_profile: None,
    }
}

#[test]
fn p7_needs_a_resolved_slope_in_band() {
    // F* = 10 mN + slope · v₀ (cm/s), alternately 0.2 mN above and below the line
    let scan = |slope: f64, err: f64, speeds: &[f64]| {
        let rows: Vec<SpeedRow> = speeds
            .iter()
            .enumerate()
            .map(|(k, &v)| {
                let off = if k % 2 == 0 { 0.2 } else { -0.2 };
                speed_row(v, 10.0 + slope * v * 100.0 + off, err)
            })
            .collect();
        p7_f_star_slope(&rows)
    };
    let pass = scan(0.047, 0.3, &SPEEDS);
    assert!(
        (pass.ours.unwrap() - 0.047).abs() < 0.004 && pass.pass,
        "{pass:?}"
    );
    assert!(pass.uncertainty.unwrap() < 0.012);
    assert!(!scan(0.07, 0.3, &SPEEDS).pass, "slope above the band");
    assert!(!scan(0.02, 0.3, &SPEEDS).pass, "slope below the band");
    // errors of 5 mN per speed: the slope's SE (≈ 0.04) spans the band
    let loose = scan(0.047, 5.0, &SPEEDS);
    assert!(in_band_of(&loose) && !loose.pass, "{loose:?}");
    assert!(!scan(0.047, 0.3, &SPEEDS[..3]).pass, "three speeds");
}

/// Whether a row's own value lies in its band (the pass may still fail on another condition).
fn in_band_of(row: &super::schema::Row) -> bool {
    row.ours
        .is_some_and(|x| x >= row.band[0] && x <= row.band[1])
}

/// Baseline and half-dt members at 238 cm/s on beds 1..=`beds`, the half-dt A/g and z_f
/// changed by `da` and `dz` (relative) ± 0.2 %, alternating.
fn p8_members(beds: u64, da: f64, dz: f64) -> Vec<MemberResult> {
    let mut out = Vec::new();
    for seed in 1..=beds {
        let wobble = if seed % 2 == 0 { 0.002 } else { -0.002 };
        let base = member(Variant::Baseline, V238, seed, 0.01, 1e-6);
        let mut half = member(Variant::HalfDt, V238, seed, 0.01, 0.5e-6);
        half.summary.accel_over_g_parabola =
            base.summary.accel_over_g_parabola * (1.0 + da + wobble);
        half.summary.depth_final_m = base.summary.depth_final_m * (1.0 + dz + wobble);
        out.extend([base, half]);
    }
    out
}

#[test]
fn p8_reads_the_larger_paired_change() {
    let pass = p8_dt_independence(&p8_members(4, 0.01, -0.005), 1e-6);
    assert!(
        (pass.ours.unwrap() - 0.01).abs() < 1e-12 && pass.pass,
        "{pass:?}"
    );
    // SE of ±0.2 % alternating over 4 pairs: 0.002·√(4/3)/2
    assert!((pass.uncertainty.unwrap() - 0.002 * (4.0f64 / 3.0).sqrt() / 2.0).abs() < 1e-12);
    // z_f changes more: it is the one read (|−4 %| > 3 %)
    let z = p8_dt_independence(&p8_members(4, 0.01, -0.04), 1e-6);
    assert!((z.ours.unwrap() - 0.04).abs() < 1e-12 && !z.pass, "{z:?}");
    assert!(!p8_dt_independence(&p8_members(4, 0.035, 0.0), 1e-6).pass);
    // two pairs are fewer than three
    assert!(!p8_dt_independence(&p8_members(2, 0.01, 0.0), 1e-6).pass);
    // a half-dt run on a bed the baseline never used is not paired
    let mut unpaired = p8_members(3, 0.01, 0.0);
    unpaired.retain(|r| !(r.member.variant == Variant::Baseline && r.member.bed.seed == 3));
    assert!(!p8_dt_independence(&unpaired, 1e-6).pass);
}

/// A group at `v0` whose runs change their deceleration by r₀ + w between the halves
/// (w from `wobble`): each run's v(t) = v₀ − A t − B t² with B = r A / (0.13 − 0.105 r),
/// which gives A₂/A₁ − 1 = r exactly (the halves read A + 2B·0.0525 and A + 2B·0.1175).
fn p9_group(v0: f64, r0: f64, wobble: &[f64]) -> Group {
    let a = 12.0;
    let members: Vec<MemberResult> = wobble
        .iter()
        .enumerate()
        .map(|(i, w)| {
            let r = r0 + w;
            let b = r * a / (0.13 - 0.105 * r);
            crate::reproduce::synthetic::with_series(
                member(Variant::Baseline, v0, i as u64 + 1, 0.0, 1e-6),
                |t| {
                    (
                        v0 * t - 0.5 * a * t * t - b * t.powi(3) / 3.0,
                        v0 - a * t - b * t * t,
                    )
                },
            )
        })
        .collect();
    let refs: Vec<&MemberResult> = members.iter().collect();
    let mut g = Group::blank(v0, wobble.len());
    g.deceleration = Some(crate::reproduce::ensemble::DecelerationChange::of(&refs));
    g
}

#[test]
fn p9_judges_the_change_of_the_deceleration_at_every_speed() {
    let scan = |r0: f64, wobble: &[f64], speeds: &[f64]| {
        let groups: Vec<Group> = speeds.iter().map(|&v| p9_group(v, r0, wobble)).collect();
        p9_constant_deceleration(&refs(&groups))
    };
    // r = 0 ± 1.6 % (SD) at four speeds of five runs: the 90 % interval ±1.5 % is inside ±10 %
    let pass = scan(0.0, &WOBBLE, &SPEEDS);
    assert!(pass.pass, "{pass:?}");
    assert!(pass.ours.unwrap().abs() < 1e-9, "{pass:?}");
    assert_eq!(pass.note.matches(" constant").count(), 4, "{}", pass.note);
    // a 30 % change with the same scatter is beyond the margin at every speed
    let changes = scan(0.30, &WOBBLE, &SPEEDS);
    assert!(!changes.pass);
    assert!((changes.ours.unwrap() - 0.30).abs() < 1e-9, "{changes:?}");
    let se = 0.01 * (2.5f64).sqrt() / 5f64.sqrt();
    assert!(
        (changes.uncertainty.unwrap() - se).abs() < 1e-9,
        "{changes:?}"
    );
    assert_eq!(
        changes.note.matches(") changes").count(),
        4,
        "{}",
        changes.note
    );
    // 8 % ± a 16 % SD: neither inside nor shown beyond the margin
    let wide: Vec<f64> = WOBBLE.iter().map(|w| 8.0 * w).collect();
    let unresolved = scan(0.08, &wide, &SPEEDS);
    assert!(!unresolved.pass);
    assert_eq!(
        unresolved.note.matches("not resolved").count(),
        4,
        "{}",
        unresolved.note
    );
    // a fall of 30 % is a change as much as a rise
    let falls = scan(-0.30, &WOBBLE, &SPEEDS);
    assert_eq!(falls.note.matches(") changes").count(), 4, "{}", falls.note);
    // 2.8 SE beyond the margin: past the plain one-sided t (2.132 at 4 dof) but not past
    // Bonferroni's over the four speeds (t at 1 − 0.05/4, 3.495): not resolved
    let edge = scan(0.10 + 2.8 * se, &WOBBLE, &SPEEDS);
    assert_eq!(
        edge.note.matches("not resolved").count(),
        4,
        "{}",
        edge.note
    );
    assert!(!edge.pass);
    // a constant deceleration at three speeds, or on four runs a speed, is not judged enough
    assert!(!scan(0.0, &WOBBLE, &SPEEDS[..3]).pass);
    assert!(!scan(0.0, &WOBBLE[..4], &SPEEDS).pass);
}

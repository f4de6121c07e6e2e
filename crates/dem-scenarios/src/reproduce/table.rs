//! The reproduction's table (`summary.json`): P1–P8 of [physics §6](dem_core::physics) with PC04's value, ours, its
//! uncertainty, the band and the verdict; α both ways; the variant study; the bed beside
//! PC04's. Everything that may differ between two runs of one campaign sits in `provenance`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::reproduce::ensemble::{
    finite, groups, katsuragi_durian, line_fit, origin_fit, origin_r_squared, weighted_line_fit,
    Group, KatsuragiDurian, LineFit, Stat, TailChange, KS_PERMUTATIONS, TAIL_CHANGE_MARGIN,
};
use crate::reproduce::pc04::{
    GRAVITY_M_PER_S2, PC04_ALPHA_ERR_S_PER_CM, PC04_ALPHA_S_PER_CM, PC04_AREA_FRACTION,
    PC04_F_STAR_SLOPE_MN_S_PER_CM, PC04_HEIGHT_D1, PC04_MEAN_FORCE_FIG4_N, PC04_PSD_EXPONENT,
    PC04_T_STOP_S,
};
use crate::reproduce::plan::{Plan, Variant, V112, V238};
pub use crate::reproduce::provenance::{CampaignRun, Provenance};
use crate::reproduce::result::MemberResult;

/// Runs per ensemble the spec asks for (P1, P4).
const MIN_RUNS: usize = 5;

/// One row of the P1–P8 table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// "P1" … "P8".
    pub id: String,
    /// What is compared.
    pub observable: String,
    /// PC04's value (`null` where PC04 gives a statement, see `pc04_text`).
    pub pc04: Option<f64>,
    /// PC04's value or statement as text.
    pub pc04_text: String,
    /// Our value.
    pub ours: Option<f64>,
    /// Its uncertainty (ensemble σ, standard error or fit error, see `note`).
    pub uncertainty: Option<f64>,
    /// Pass band [low, high] of [physics §6.](dem_core::physics)
    pub band: [f64; 2],
    /// In the band, with the ensemble the spec asks for.
    pub pass: bool,
    /// Unit of `pc04`, `ours`, `band`.
    pub unit: String,
    /// How the number was made, and what else the row's criterion needs.
    pub note: String,
}

/// α (s/cm) both ways, each through the origin over the v₀ scan, with its error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AlphaTable {
    /// From A/g of the penetration-window parabola ([physics §5.2](dem_core::physics)).
    pub penetration_window_s_per_cm: f64,
    /// Its error.
    pub penetration_window_s_per_cm_err: f64,
    /// Free-intercept line A/g = a₀ + α v₀ to the same points.
    pub penetration_window_free_intercept: Option<LineFit>,
    /// From the mean deceleration over the whole stop, v₀/(g t_stop).
    pub whole_stop_s_per_cm: f64,
    /// Its error.
    pub whole_stop_s_per_cm_err: f64,
    /// PC04: 0.0064 ± 0.0001 s/cm.
    pub pc04_s_per_cm: f64,
}

/// α at 238 cm/s for one variant: (A/g)/v₀.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VariantRow {
    /// Variant name, e.g. "two-sided".
    pub name: String,
    /// What it changes.
    pub description: String,
    /// Members.
    pub runs: usize,
    /// α = (A/g)/v₀ at 238 cm/s, s/cm.
    pub alpha_s_per_cm: f64,
    /// Its standard error.
    pub alpha_err: f64,
    /// Change of the ensemble mean against the baseline's at 238 cm/s (unpaired: bed-to-bed
    /// scatter included while the two ensembles sit on different beds).
    pub change_vs_baseline: f64,
    /// Runs with a baseline partner at 238 cm/s (same bed seed and impact abscissa).
    pub paired_runs: usize,
    /// Mean over those pairs of α_variant/α_baseline − 1: the variant's effect with the
    /// bed-to-bed scatter cancelled, the chaotic run-to-run scatter left in its error (0 for
    /// the baseline itself; NaN without pairs).
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub paired_change_vs_baseline: f64,
    /// Its standard error over the pairs (NaN below two pairs).
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub paired_change_err: f64,
    /// Ensemble means at 238 cm/s.
    pub accel_over_g: Stat,
    /// Final depth, m.
    pub depth_final_m: Stat,
    /// Stopping time, s.
    pub t_stop_s: Stat,
    /// Bulk area fraction φ of the variant's beds (one value per distinct bed).
    pub bed_area_fraction: Stat,
}

/// How α moves with one parameter, read off a variant's paired change (issue 16, item 2):
/// the elasticity d ln α / d ln p between the baseline and the variant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Elasticity {
    /// The variant it is read from.
    pub variant: String,
    /// The parameter the variant changes.
    pub parameter: String,
    /// Its relative change p_variant / p_baseline − 1 (measured on the beds where it is a
    /// bed property).
    pub relative_change: f64,
    /// The paired relative change of α, and its SE over the pairs.
    pub alpha_change: f64,
    /// Its SE.
    pub alpha_change_err: f64,
    /// ln(1 + Δα/α) / ln(1 + Δp/p).
    pub elasticity: f64,
    /// Its SE (delta method).
    pub elasticity_err: f64,
    /// Whether the elasticity is resolved: |e| > 2 SE.
    pub resolved: bool,
    /// The relative change of the parameter that would take the baseline's α at 238 cm/s to
    /// PC04's 0.0064 s/cm at this elasticity (constant in logs): a statement of scale, not a
    /// prediction; NaN where that would take more than a factor 2 either way.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub change_for_pc04: f64,
}

impl Elasticity {
    /// From the parameter's relative change `r` and α's paired change `a ± a_err`, with
    /// `alpha_base` the baseline's α (s/cm). None when either change is not finite or r = 0.
    pub fn new(
        variant: &str,
        parameter: &str,
        r: f64,
        a: f64,
        a_err: f64,
        alpha_base: f64,
    ) -> Option<Self> {
        let lr = (1.0 + r).ln();
        if !(lr.is_finite() && lr != 0.0 && a.is_finite() && a > -1.0) {
            return None;
        }
        let e = (1.0 + a).ln() / lr;
        let needed = (PC04_ALPHA_S_PER_CM / alpha_base).ln() / e;
        Some(Self {
            variant: variant.into(),
            parameter: parameter.into(),
            relative_change: r,
            alpha_change: a,
            alpha_change_err: a_err,
            elasticity: e,
            elasticity_err: a_err / (1.0 + a) / lr.abs(),
            resolved: e.abs() > 2.0 * a_err / (1.0 + a) / lr.abs(),
            change_for_pc04: if needed.abs() <= 2f64.ln() {
                needed.exp() - 1.0
            } else {
                f64::NAN
            },
        })
    }
}

/// Per-speed ensemble numbers of the baseline (Fig. 2 inset, Fig. 5 inset, P2, P3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpeedRow {
    /// Impact speed, cm/s.
    pub v0_cm_per_s: f64,
    /// Members.
    pub runs: usize,
    /// A/g (parabola).
    pub accel_over_g: Stat,
    /// A/g (line to v).
    pub accel_over_g_linear: Stat,
    /// v₀/(g t_stop).
    pub mean_accel_over_g: Stat,
    /// Stopping time, s.
    pub t_stop_s: Stat,
    /// Final depth, m.
    pub depth_final_m: Stat,
    /// F* of P(F) pooled over the penetration times, breakpoint estimator, mN.
    pub f_star_mn: Option<f64>,
    /// Its bootstrap error over the runs, mN.
    #[serde(default)]
    pub f_star_err_mn: Option<f64>,
    /// F*, inflection estimator, mN.
    pub f_star_inflection_mn: Option<f64>,
    /// Its bootstrap error over the runs, mN.
    #[serde(default)]
    pub f_star_inflection_err_mn: Option<f64>,
    /// F*, maximum-likelihood estimator over a fixed quantile range (P7's), mN.
    #[serde(default)]
    pub f_star_likelihood_mn: Option<f64>,
    /// Its bootstrap error over the runs, mN.
    #[serde(default)]
    pub f_star_likelihood_err_mn: Option<f64>,
    /// Scale of the exponential tail above that F*, mN.
    #[serde(default)]
    pub tail_scale_mn: Option<f64>,
    /// Its bootstrap error over the runs, mN.
    #[serde(default)]
    pub tail_scale_err_mn: Option<f64>,
    /// Katsuragi–Durian constants of the ensemble-mean trajectory.
    pub katsuragi_durian: Option<KatsuragiDurian>,
}

/// The bed beside PC04's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BedTable {
    /// Height (half-bulk), d₁, over the baseline beds.
    pub height_d1: Stat,
    /// Bulk area fraction over the baseline beds.
    pub area_fraction_bulk: Stat,
    /// Grains per baseline bed.
    pub grains: usize,
    /// PC04: 65 d₁.
    pub pc04_height_d1: f64,
    /// PC04: 0.81.
    pub pc04_area_fraction: f64,
}

/// `summary.json` of `dem reproduce`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReproduceSummary {
    /// "full" or "quick".
    pub mode: String,
    /// P1–P8.
    pub rows: Vec<Row>,
    /// α both ways.
    pub alpha: AlphaTable,
    /// The variant study at 238 cm/s (baseline first).
    pub variants: Vec<VariantRow>,
    /// α's elasticity to each variant's parameter, where it has one (not the damping
    /// reading); absent in summaries written before it.
    #[serde(default)]
    pub elasticities: Vec<Elasticity>,
    /// Baseline runs per v₀, keyed by v₀ in cm/s ("112": 50).
    pub ensemble_runs: BTreeMap<String, usize>,
    /// Per-speed numbers of the baseline.
    pub speeds: Vec<SpeedRow>,
    /// How well the Katsuragi–Durian constants hold across v₀: relative spread (σ/mean) of d
    /// and κ over the speeds.
    pub katsuragi_durian_spread: [f64; 2],
    /// The bed.
    pub bed: BedTable,
    /// Members planned.
    pub members_planned: usize,
    /// Members done.
    pub members_done: usize,
    /// Ids of the members not done yet.
    pub missing: Vec<String>,
    /// Provenance (excluded from comparisons).
    pub provenance: Provenance,
}

/// A bed property (`value`) over the distinct beds the members of `variant` at 238 cm/s
/// dropped on.
fn variant_beds(
    results: &[MemberResult],
    variant: Variant,
    value: fn(&MemberResult) -> f64,
) -> Stat {
    Stat::of(
        distinct_beds(runs_at_238(results, variant))
            .iter()
            .map(|r| value(r)),
    )
}

/// The bulk area fraction φ of a member's bed.
fn bed_phi(r: &MemberResult) -> f64 {
    r.bed.area_fraction_bulk
}

/// The members of `variant` at 238 cm/s, in plan order.
fn runs_at_238(
    results: &[MemberResult],
    variant: Variant,
) -> impl Iterator<Item = &MemberResult> + '_ {
    results
        .iter()
        .filter(move |r| r.member.variant == variant && r.member.v0_m_per_s == V238)
}

/// Relative change x_v/x_b − 1 of each variant run against the baseline run with the same
/// key, for the keys both have (`variant`, `baseline`: (key, x) per run). Unmatched runs are
/// left out; non-finite changes are not counted.
fn paired_change<K: PartialEq>(variant: &[(K, f64)], baseline: &[(K, f64)]) -> Stat {
    Stat::of(variant.iter().filter_map(|(k, x)| {
        baseline
            .iter()
            .find(|(kb, _)| kb == k)
            .map(|(_, xb)| x / xb - 1.0)
    }))
}

/// [`paired_change`] of `value` for the runs of `variant` at 238 cm/s against the baseline
/// runs there, paired by bed seed and impact abscissa: the pair shares the bed's seeded
/// preparation (the very same bed for the damping and dt variants), so the bed-to-bed scatter
/// cancels. The chaotic run-to-run scatter does not: another dt or law on the same bed is
/// another trajectory, and single runs on one bed differ by about as much as runs on
/// different beds (docs/results/README.md, "reproduction/").
fn paired_vs_baseline(
    results: &[MemberResult],
    variant: Variant,
    value: fn(&MemberResult) -> f64,
) -> Stat {
    let runs = |v: Variant| -> Vec<((u64, f64), f64)> {
        runs_at_238(results, v)
            .map(|r| ((r.member.bed.seed, r.member.impact_offset_m), value(r)))
            .collect()
    };
    paired_change(&runs(variant), &runs(Variant::Baseline))
}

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

/// A/g of the penetration-window parabola.
fn accel_over_g(r: &MemberResult) -> f64 {
    r.summary.accel_over_g_parabola
}

/// Depth at the end of the run, m.
fn depth_final(r: &MemberResult) -> f64 {
    r.summary.depth_final_m
}

/// The first member on each distinct bed (by its preparation key), in order.
fn distinct_beds<'a>(members: impl Iterator<Item = &'a MemberResult>) -> Vec<&'a MemberResult> {
    let mut seen: Vec<String> = Vec::new();
    members
        .filter(|r| {
            let key = r.member.bed.key();
            let new = !seen.contains(&key);
            if new {
                seen.push(key);
            }
            new
        })
        .collect()
}

fn in_band(x: Option<f64>, band: [f64; 2]) -> bool {
    x.is_some_and(|v| v >= band[0] && v <= band[1])
}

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

fn cm(v: f64) -> f64 {
    (v * 100.0 * 1e6).round() / 1e6
}

/// Builds the summary from the finished members of `plan` (`finished` in plan order); the
/// statistics use those [`Plan::in_statistics`] keeps.
pub fn summarize_campaign(
    plan: &Plan,
    finished: &[MemberResult],
    provenance: Provenance,
) -> ReproduceSummary {
    let used: Vec<MemberResult> = finished
        .iter()
        .filter(|r| plan.in_statistics(&r.member))
        .cloned()
        .collect();
    let results = used.as_slice();
    let all = groups(results);
    let base: Vec<&Group> = all
        .iter()
        .filter(|g| g.variant == Variant::Baseline)
        .collect();
    let at = |variant: Variant, v0: f64| {
        all.iter()
            .find(|g| g.variant == variant && g.v0_m_per_s == v0)
    };
    // α both ways over the v₀ scan
    let v_cm: Vec<f64> = base.iter().map(|g| cm(g.v0_m_per_s)).collect();
    let pick = |f: &dyn Fn(&Group) -> Stat| -> (Vec<f64>, Vec<f64>) {
        base.iter().map(|g| (f(g).mean, f(g).sem())).unzip()
    };
    let (a_pen, a_pen_sem) = pick(&|g| g.accel_over_g);
    let (a_stop, a_stop_sem) = pick(&|g| g.mean_accel_over_g);
    let usable = |a: &[f64]| -> (Vec<f64>, Vec<f64>, Vec<usize>) {
        let idx: Vec<usize> = (0..a.len()).filter(|&k| a[k].is_finite()).collect();
        (
            idx.iter().map(|&k| v_cm[k]).collect(),
            idx.iter().map(|&k| a[k]).collect(),
            idx,
        )
    };
    let (xp, yp, ip) = usable(&a_pen);
    let sem_p: Vec<f64> = ip.iter().map(|&k| a_pen_sem[k]).collect();
    let (alpha_p, alpha_p_err) = if xp.is_empty() {
        (f64::NAN, f64::NAN)
    } else {
        origin_fit(&xp, &yp, &sem_p)
    };
    let (xs, ys, is) = usable(&a_stop);
    let sem_s: Vec<f64> = is.iter().map(|&k| a_stop_sem[k]).collect();
    let (alpha_s, alpha_s_err) = if xs.is_empty() {
        (f64::NAN, f64::NAN)
    } else {
        origin_fit(&xs, &ys, &sem_s)
    };
    let alpha = AlphaTable {
        penetration_window_s_per_cm: alpha_p,
        penetration_window_s_per_cm_err: alpha_p_err,
        penetration_window_free_intercept: line_fit(&xp, &yp),
        whole_stop_s_per_cm: alpha_s,
        whole_stop_s_per_cm_err: alpha_s_err,
        pc04_s_per_cm: PC04_ALPHA_S_PER_CM,
    };
    let min_runs = base.iter().map(|g| g.runs).min().unwrap_or(0);
    let speeds: Vec<SpeedRow> = base
        .iter()
        .map(|g| {
            let pen = g.pdf_penetration.as_ref();
            SpeedRow {
                v0_cm_per_s: cm(g.v0_m_per_s),
                runs: g.runs,
                accel_over_g: g.accel_over_g,
                accel_over_g_linear: g.accel_over_g_linear,
                mean_accel_over_g: g.mean_accel_over_g,
                t_stop_s: g.t_stop_s,
                depth_final_m: g.depth_final_m,
                f_star_mn: pen.and_then(|p| p.f_star_mn),
                f_star_err_mn: g.f_star_err_mn,
                f_star_inflection_mn: pen.and_then(|p| p.f_star_inflection_mn),
                f_star_inflection_err_mn: g.f_star_errors.inflection_mn,
                f_star_likelihood_mn: pen.and_then(|p| p.likelihood).map(|l| l.f_star_mn),
                f_star_likelihood_err_mn: g.f_star_errors.likelihood_mn,
                tail_scale_mn: pen.and_then(|p| p.likelihood).map(|l| l.tail_scale_mn),
                tail_scale_err_mn: g.f_star_errors.tail_scale_mn,
                katsuragi_durian: katsuragi_durian(g, GRAVITY_M_PER_S2),
            }
        })
        .collect();
    let mut rows = Vec::new();
    // P1
    let band = [0.0054, 0.0074];
    let ours = finite(alpha_p);
    rows.push(Row {
        id: "P1".into(),
        observable: "alpha from A/g vs v0 through the origin (penetration-window parabola)".into(),
        pc04: Some(PC04_ALPHA_S_PER_CM),
        pc04_text: format!("{PC04_ALPHA_S_PER_CM} ± {PC04_ALPHA_ERR_S_PER_CM} s/cm"),
        ours,
        uncertainty: finite(alpha_p_err),
        band,
        pass: in_band(ours, band) && xp.len() >= 4 && min_runs >= MIN_RUNS,
        unit: "s/cm".into(),
        note: format!(
            "uncertainty: SE, the larger of the per-speed SEs propagated and the speeds' scatter about the line; {} speeds, at least {min_runs} runs each (the criterion needs >= 4 and >= 5); free intercept: {}",
            xp.len(),
            alpha.penetration_window_free_intercept.map_or("n/a".into(), |f| format!(
                "A/g = {:.3} + {:.5} s/cm x v0 (slope +- {:.5} SE)",
                f.intercept, f.slope, f.slope_err
            ))
        ),
    });
    // P2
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
    rows.push(Row {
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
            unstopped_runs(&base),
            t_stop_per_speed(&base)
        ),
    });
    // P3: proportional, not only affine (docs/referee_margins.md)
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
    rows.push(Row {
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
    });
    // P4, P5 at 238 cm/s
    let g238 = at(Variant::Baseline, V238);
    let psd = g238.map(|g| g.psd_exponent);
    let band = [1.7, 2.5];
    let ours = psd.and_then(|s| finite(s.mean));
    rows.push(Row {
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
    });
    let f4 = g238.map(|g| g.mean_force_fig4_window_n);
    let band = [0.4, 1.0];
    let ours = f4.and_then(|s| finite(s.mean));
    rows.push(Row {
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
    });
    // P6 at 112 cm/s: the runs are the independent samples (one run's forces are correlated)
    let g112 = at(Variant::Baseline, V112);
    let ks_runs = g112.and_then(|g| g.ks_p_value_t2_t3_runs);
    let ks_pooled = g112.and_then(|g| g.ks_p_value_t2_t3);
    let tail = g112
        .and_then(|g| g.pdf_penetration.as_ref())
        .and_then(|p| p.tail_r_squared);
    let band = [0.05, 1.0];
    // a second speed where its ensemble is as large (the strength campaign: 50 runs at 238)
    let p6_238 = at(Variant::Baseline, V238).filter(|g| g.runs >= P6_SECOND_SPEED_RUNS);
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
    rows.push(Row {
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
    });
    // P7: F*(v0), the maximum-likelihood F* (its range does not move with the forces pooled)
    // weighted by its bootstrap error over the runs; the other estimators beside it
    let f_fit = |value: fn(&SpeedRow) -> Option<f64>, err: fn(&SpeedRow) -> Option<f64>| {
        let (x, (y, e)): (Vec<f64>, (Vec<f64>, Vec<f64>)) = speeds
            .iter()
            .filter_map(|s| Some((s.v0_cm_per_s, (value(s)?, err(s)?))))
            .unzip();
        weighted_line_fit(&x, &y, &e).map(|(f, chi2)| (f, chi2, x.len()))
    };
    let fs = f_fit(|s| s.f_star_likelihood_mn, |s| s.f_star_likelihood_err_mn);
    let fs_breakpoint = f_fit(|s| s.f_star_mn, |s| s.f_star_err_mn);
    let fs_inflection = f_fit(|s| s.f_star_inflection_mn, |s| s.f_star_inflection_err_mn);
    let fs_scale = f_fit(|s| s.tail_scale_mn, |s| s.tail_scale_err_mn);
    let band = [0.035, 0.059];
    let ours = fs.map(|f| f.0.slope).and_then(finite);
    let slope_text = |f: Option<(LineFit, f64, usize)>| {
        f.map_or("n/a".to_string(), |(l, chi2, n)| {
            format!(
                "{:.3} +- {:.3} SE ({n} speeds, chi2_red {chi2:.1})",
                l.slope, l.slope_err
            )
        })
    };
    rows.push(Row {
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
    });
    // P8: dt independence, paired by bed (the half-dt runs drop on the baseline's beds)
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
    rows.push(Row {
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
            0.5 * plan.sizes.dt_s * 1e6,
            plan.sizes.dt_s * 1e6
        ),
    });
    // variants at 238 cm/s
    let base_alpha = g238.map_or(f64::NAN, |g| g.accel_over_g.mean / cm(V238));
    let variants: Vec<VariantRow> = Variant::ALL
        .iter()
        .filter_map(|&v| at(v, V238).map(|g| (v, g)))
        .map(|(v, g)| {
            let a = g.accel_over_g.mean / cm(V238);
            let paired = paired_vs_baseline(results, v, accel_over_g);
            VariantRow {
                name: v.name().into(),
                description: v.description().into(),
                runs: g.runs,
                alpha_s_per_cm: a,
                alpha_err: g.accel_over_g.sem() / cm(V238),
                change_vs_baseline: a / base_alpha - 1.0,
                paired_runs: paired.n,
                paired_change_vs_baseline: paired.mean,
                paired_change_err: paired.sem(),
                accel_over_g: g.accel_over_g,
                depth_final_m: g.depth_final_m,
                t_stop_s: g.t_stop_s,
                bed_area_fraction: variant_beds(results, v, bed_phi),
            }
        })
        .collect();
    // elasticities: the bed's measured height and packing, the step
    let bed_mean = |v: Variant, f: fn(&MemberResult) -> f64| variant_beds(results, v, f).mean;
    let height = |r: &MemberResult| r.bed.height_over_d1;
    let elasticities: Vec<Elasticity> = variants
        .iter()
        .filter_map(|row| {
            let v = Variant::ALL
                .iter()
                .copied()
                .find(|v| v.name() == row.name)?;
            let (parameter, r) = match v {
                Variant::Height65 => (
                    "bed height H (half-bulk)",
                    bed_mean(v, height) / bed_mean(Variant::Baseline, height) - 1.0,
                ),
                Variant::LooseCs => (
                    "bulk packing fraction phi",
                    bed_mean(v, bed_phi) / bed_mean(Variant::Baseline, bed_phi) - 1.0,
                ),
                Variant::HalfDt => ("time step dt", -0.5),
                Variant::Baseline | Variant::TwoSided => return None,
            };
            Elasticity::new(
                &row.name,
                parameter,
                r,
                row.paired_change_vs_baseline,
                row.paired_change_err,
                base_alpha,
            )
        })
        .collect();
    let kd: Vec<KatsuragiDurian> = speeds.iter().filter_map(|s| s.katsuragi_durian).collect();
    let cv = |f: &dyn Fn(&KatsuragiDurian) -> f64| {
        let s = Stat::of(kd.iter().map(f));
        s.std / s.mean.abs()
    };
    let kd_spread = [cv(&|k| k.drag_length_m), cv(&|k| k.kappa_n_per_m)];
    let beds = distinct_beds(
        results
            .iter()
            .filter(|r| r.member.variant == Variant::Baseline),
    );
    let done: Vec<&str> = finished.iter().map(|r| r.member.id.as_str()).collect();
    ReproduceSummary {
        mode: plan.sizes.mode.clone(),
        rows,
        alpha,
        variants,
        elasticities,
        ensemble_runs: base
            .iter()
            .map(|g| (format!("{:.0}", cm(g.v0_m_per_s)), g.runs))
            .collect(),
        speeds,
        katsuragi_durian_spread: kd_spread,
        bed: BedTable {
            height_d1: Stat::of(beds.iter().map(|r| r.bed.height_over_d1)),
            area_fraction_bulk: Stat::of(beds.iter().map(|r| r.bed.area_fraction_bulk)),
            grains: beds.first().map_or(0, |r| r.bed.grains),
            pc04_height_d1: PC04_HEIGHT_D1,
            pc04_area_fraction: PC04_AREA_FRACTION,
        },
        members_planned: plan.members.len(),
        members_done: finished.len(),
        missing: plan
            .members
            .iter()
            .filter(|m| !done.contains(&m.id.as_str()))
            .map(|m| m.id.clone())
            .collect(),
        provenance,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairing_cancels_the_bed_scatter() {
        // three beds whose α differs by a factor 4; the variant is 10 % above on each bed,
        // and runs on bed 2 only once, plus a bed the baseline never saw
        let baseline = [(1, 1.0), (2, 2.0), (3, 4.0)];
        let variant = [(3, 4.4), (1, 1.1), (9, 100.0)];
        let p = paired_change(&variant, &baseline);
        assert_eq!(p.n, 2);
        assert!((p.mean - 0.1).abs() < 1e-12, "{p:?}");
        assert!(p.std.abs() < 1e-12, "{p:?}");
        // unpaired, the same runs read +18 % (mean 2.75 vs 2.33, bed 9 left out)
        let unpaired = (4.4 + 1.1) / 2.0 / ((1.0 + 2.0 + 4.0) / 3.0) - 1.0;
        assert!(unpaired > 0.15);
        // a run against itself changes nothing; no partner gives no pair
        assert_eq!(paired_change(&baseline, &baseline).mean, 0.0);
        assert_eq!(paired_change(&[(7, 1.0)], &baseline).n, 0);
    }

    #[test]
    fn elasticity_of_a_power_law() {
        // α ∝ p^-2: halving p multiplies α by 4 (+300 %), an elasticity of -2 exactly
        let e = Elasticity::new("v", "p", -0.5, 3.0, 0.3, 0.0016).unwrap();
        assert!((e.elasticity + 2.0).abs() < 1e-12, "{e:?}");
        // SE: 0.3 / 4 / ln 2
        assert!((e.elasticity_err - 0.3 / 4.0 / 2f64.ln()).abs() < 1e-12);
        // 0.0016 -> 0.0064 is ×4 = the same halving
        assert!((e.change_for_pc04 + 0.5).abs() < 1e-12, "{e:?}");
        assert!(e.resolved);
        // a tiny elasticity would need more than a factor 2: no number, and not resolved
        let flat = Elasticity::new("v", "p", -0.5, 0.001, 0.01, 0.0045).unwrap();
        assert!(flat.change_for_pc04.is_nan() && !flat.resolved, "{flat:?}");
        // no parameter change or a change of α at or below -100 %: nothing to read
        assert!(Elasticity::new("v", "p", 0.0, 0.1, 0.1, 0.004).is_none());
        assert!(Elasticity::new("v", "p", 0.1, -1.0, 0.1, 0.004).is_none());
    }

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

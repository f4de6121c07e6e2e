//! Paired equivalence of two campaigns: a candidate (another time step or
//! integrator) against a reference, member by member, with two one-sided tests (TOST) at
//! margins fixed in `docs/coarse_dt_margins.md` before any candidate was run.
//!
//! For each observable, each pair (the same member id in both campaigns) gives a difference
//! d = (c − r) / mean_g(r) (relative observables; `mean_g(r)`: the reference mean over the
//! pairs of the member's group, i.e. its variant and v₀) or d = c − r (absolute ones). The mean
//! of d, its standard error and the TOST p-value decide. Ensemble observables (F* of a pooled
//! P(F)) compare the pooled candidate with the pooled reference over the same pairs, with a
//! bootstrap standard error over the pairs.

use serde::{Deserialize, Serialize};

use dem_core::integrate::Integrator;

use crate::analysis::force_pdf::crossover_breakpoint;
use crate::reproduce::ensemble::{bins_from_counts, pool_counts};
use crate::reproduce::plan::{Variant, V112};
use crate::reproduce::result::MemberResult;
use crate::stats::summary::finite;

pub use crate::stats::distributions::{
    incomplete_beta, normal_cdf, student_t_cdf, student_t_quantile,
};
use crate::stats::tost::POWER_FACTOR;
/// Level of each one-sided test: [`TEST_LEVEL`](crate::stats::tost::TEST_LEVEL) (0.05), the
/// name `equivalence.json` gives it (`alpha`); not PC04's α in s/cm.
pub use crate::stats::tost::TEST_LEVEL as ALPHA;
pub use crate::stats::tost::{tost, tost_from, Tost};

/// Bootstrap resamples of the pairs behind an ensemble observable's standard error.
pub const ENSEMBLE_RESAMPLES: u64 = 1_000;
/// Fewest pairs an ensemble observable is computed from.
pub const MIN_ENSEMBLE_PAIRS: usize = 10;

/// How an observable's paired difference is expressed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DifferenceKind {
    /// (c − r) / mean of the group's reference values: a fraction.
    Relative,
    /// c − r, in the observable's unit.
    Absolute,
    /// (pooled c − pooled r) / pooled r over the 112 cm/s baseline pairs: a fraction.
    EnsembleRelative,
}

/// One observable of the study and its margin.
#[derive(Clone, Copy, Debug)]
pub struct Observable {
    /// Key in `equivalence.json`.
    pub key: &'static str,
    /// Label for figures and tables.
    pub label: &'static str,
    /// How its difference is expressed.
    pub kind: DifferenceKind,
    /// Equivalence margin δ (a fraction for relative kinds, the unit of the value otherwise).
    pub margin: f64,
    /// Its value in one member (`None`: undefined, e.g. no t_stop).
    value: fn(&MemberResult) -> Option<f64>,
    /// For ensemble observables: the P(F) time whose pooled counts it reads, s.
    pdf_time_s: f64,
    /// Whether its test enters the decision (see the amendment in the margins file).
    pub decides: bool,
}

fn pdf_at(r: &MemberResult, t: f64) -> Option<&crate::drop_summary::PdfSummary> {
    r.summary
        .force_pdfs
        .iter()
        .find(|p| (p.t_s - t).abs() < 1e-9)
}

/// t₂ and t₃ of Fig. 5, s.
pub const T2_S: f64 = 0.05;
/// See [`T2_S`].
pub const T3_S: f64 = 0.12;

/// The observables and margins of `docs/coarse_dt_margins.md`, in its order.
pub const OBSERVABLES: [Observable; 14] = [
    Observable {
        key: "accel_over_g_window",
        label: "A/g, window fit",
        kind: DifferenceKind::Relative,
        margin: 0.02,
        value: |r| finite(r.summary.accel_over_g_parabola),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "accel_over_g_whole_stop",
        label: "v0/(g t_stop)",
        kind: DifferenceKind::Relative,
        margin: 0.02,
        value: |r| r.summary.t_stop_s.and(finite(r.summary.mean_accel_over_g)),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "t_stop",
        label: "t_stop",
        kind: DifferenceKind::Relative,
        margin: 0.02,
        value: |r| r.summary.t_stop_s.and_then(finite),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "depth_at_0p1s",
        label: "z(0.1 s)",
        kind: DifferenceKind::Relative,
        margin: 0.02,
        value: |r| r.summary.depth_at_0p1s_m.and_then(finite),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "depth_final",
        label: "z_f",
        kind: DifferenceKind::Relative,
        margin: 0.02,
        value: |r| finite(r.summary.depth_final_m),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "psd_exponent",
        label: "PSD exponent",
        kind: DifferenceKind::Absolute,
        margin: 0.1,
        value: |r| r.summary.psd_fits.first().and_then(|f| finite(f.exponent)),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "mean_force_fig4_window",
        label: "<F_y> 0.100-0.108 s",
        kind: DifferenceKind::Relative,
        margin: 0.05,
        value: |r| r.summary.mean_force_fig4_window_n.and_then(finite),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "mean_force_t2",
        label: "<F> at t2",
        kind: DifferenceKind::Relative,
        margin: 0.03,
        value: |r| pdf_at(r, T2_S).and_then(|p| finite(p.mean_force_n)),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "mean_force_t3",
        label: "<F> at t3",
        kind: DifferenceKind::Relative,
        margin: 0.03,
        value: |r| pdf_at(r, T3_S).and_then(|p| finite(p.mean_force_n)),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "contacts_t2",
        label: "contacts at t2",
        kind: DifferenceKind::Relative,
        margin: 0.03,
        value: |r| pdf_at(r, T2_S).map(|p| p.contacts as f64),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "contacts_t3",
        label: "contacts at t3",
        kind: DifferenceKind::Relative,
        margin: 0.03,
        value: |r| pdf_at(r, T3_S).map(|p| p.contacts as f64),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "f_star_t2",
        label: "F* at t2 (112 cm/s)",
        kind: DifferenceKind::EnsembleRelative,
        margin: 0.05,
        value: |_| None,
        pdf_time_s: T2_S,
        decides: true,
    },
    Observable {
        key: "f_star_t3",
        label: "F* at t3 (112 cm/s)",
        kind: DifferenceKind::EnsembleRelative,
        margin: 0.05,
        value: |_| None,
        pdf_time_s: T3_S,
        decides: true,
    },
    Observable {
        key: "max_overlap_ratio",
        label: "max overlap ratio",
        kind: DifferenceKind::Relative,
        margin: 0.05,
        value: |r| finite(r.summary.max_overlap_ratio),
        pdf_time_s: f64::NAN,
        // the committed reference's values include its beds' preparation (see the margins
        // file's amendment): reported, not decisive
        decides: false,
    },
];

/// Mean paired difference of one group (variant, v₀) with its SE.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupDifference {
    /// Variant.
    pub variant: Variant,
    /// Impact speed, m/s.
    pub v0_m_per_s: f64,
    /// Pairs.
    pub n: usize,
    /// Mean difference (same kind as the pooled one).
    pub mean: f64,
    /// Its standard error (NaN below two pairs).
    pub se: f64,
}

/// One observable of one candidate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObservableResult {
    /// Observable key.
    pub key: String,
    /// Label.
    pub label: String,
    /// How the difference is expressed.
    pub kind: DifferenceKind,
    /// Margin δ.
    pub margin: f64,
    /// Pairs left out because the value is undefined in either run.
    pub left_out: usize,
    /// Whether this test enters the decision.
    pub decides: bool,
    /// The pooled test (`null`: too few pairs).
    pub pooled: Option<Tost>,
    /// Per group (not tested).
    pub per_group: Vec<GroupDifference>,
    /// The reference's own run-to-run scatter within a group (pooled SD over the groups,
    /// in the difference's unit): what chaos alone puts between two runs of one group.
    pub reference_run_sd: Option<f64>,
    /// Pairs an 80 % power would need if the candidate run were uncorrelated with its
    /// reference run (pair SD = √2 × `reference_run_sd`): computed from the reference alone,
    /// so a bad candidate cannot make an observable look untestable.
    pub decorrelated_pairs_for_80_percent_power: Option<f64>,
    /// `decorrelated_pairs_for_80_percent_power` ≤ the pairs at hand: the test can resolve
    /// this observable at this ensemble size whatever the candidate.
    pub resolvable: bool,
}

impl ObservableResult {
    fn with_floor(mut self, reference_run_sd: Option<f64>, pairs: usize) -> Self {
        self.reference_run_sd = reference_run_sd;
        self.decorrelated_pairs_for_80_percent_power =
            reference_run_sd.map(|sd| POWER_FACTOR * 2.0 * sd * sd / (self.margin * self.margin));
        self.resolvable = self
            .decorrelated_pairs_for_80_percent_power
            .is_some_and(|n| n <= pairs as f64);
        self
    }
}

/// One candidate campaign against the reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CandidateResult {
    /// The candidate's label (its folder name).
    pub label: String,
    /// Its baseline time step, s.
    pub dt_s: f64,
    /// Its integrator.
    pub integrator: Integrator,
    /// Members paired with the reference.
    pub pairs: usize,
    /// A control (e.g. the reference step with another integrator, on a subset): reported
    /// with the same arithmetic, never selected.
    pub control: bool,
    /// Every observable.
    pub observables: Vec<ObservableResult>,
    /// Over every deciding observable (the pre-registered rule).
    pub every: Verdict,
    /// Over the deciding observables the test can resolve at this ensemble size
    /// ([`ObservableResult::resolvable`]; a rule added after the first candidate's numbers
    /// were seen: see the margins file's second amendment).
    pub resolvable: Verdict,
    /// Wall time of the candidate's drops, s, and of the same members in the reference.
    pub wall_time_s: [f64; 2],
}

/// Whether a candidate passes over a set of observables.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// Every observable of the set passes its pooled TOST.
    pub passes: bool,
    /// Keys of those that fail or could not be tested.
    pub failing: Vec<String>,
}

impl Verdict {
    fn of<'a>(observables: impl Iterator<Item = &'a ObservableResult>, pairs: usize) -> Self {
        let failing: Vec<String> = observables
            .filter(|o| !o.pooled.is_some_and(|t| t.equivalent))
            .map(|o| o.key.clone())
            .collect();
        Self {
            passes: failing.is_empty() && pairs > 0,
            failing,
        }
    }
}

/// The step a selection rule picks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Selection {
    /// The selected time step, s (`null`: none).
    pub fast_dt_s: Option<f64>,
    /// Why, in one sentence.
    pub verdict: String,
}

fn group_key(r: &MemberResult) -> (Variant, u64) {
    (r.member.variant, r.member.v0_m_per_s.to_bits())
}

/// The pairs: (reference, candidate) with the same [`Member::pair_key`](crate::reproduce::plan::Member::pair_key) (the same id in
/// plans of the same sizes), in the candidate's order.
pub fn pairs<'a>(
    reference: &'a [MemberResult],
    candidate: &'a [MemberResult],
) -> Vec<(&'a MemberResult, &'a MemberResult)> {
    candidate
        .iter()
        .filter_map(|c| {
            reference
                .iter()
                .find(|r| r.member.pair_key() == c.member.pair_key())
                .map(|r| (r, c))
        })
        .collect()
}

/// A pair's (reference, candidate) values and its group.
type PairValues = (f64, f64, (Variant, u64));

fn member_observable(
    obs: &Observable,
    pairs: &[(&MemberResult, &MemberResult)],
) -> ObservableResult {
    let values: Vec<Option<PairValues>> = pairs
        .iter()
        .map(|(r, c)| Some(((obs.value)(r)?, (obs.value)(c)?, group_key(r))))
        .collect();
    let defined: Vec<PairValues> = values.iter().flatten().copied().collect();
    let left_out = values.len() - defined.len();
    let mut groups: Vec<(Variant, u64)> = Vec::new();
    for &(_, _, g) in &defined {
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    let scale = |g: (Variant, u64)| -> f64 {
        match obs.kind {
            DifferenceKind::Absolute => 1.0,
            _ => {
                let rs: Vec<f64> = defined.iter().filter(|v| v.2 == g).map(|v| v.0).collect();
                rs.iter().sum::<f64>() / rs.len() as f64
            }
        }
    };
    let scales: Vec<((Variant, u64), f64)> = groups.iter().map(|&g| (g, scale(g))).collect();
    let diff = |v: &PairValues| {
        let s = scales.iter().find(|x| x.0 == v.2).map_or(f64::NAN, |x| x.1);
        (v.1 - v.0) / s
    };
    let d: Vec<f64> = defined.iter().map(diff).collect();
    let per_group = groups
        .iter()
        .map(|&g| {
            let dg: Vec<f64> = defined.iter().filter(|v| v.2 == g).map(diff).collect();
            let n = dg.len();
            let mean = dg.iter().sum::<f64>() / n as f64;
            let se = if n >= 2 {
                (dg.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64 / n as f64)
                    .sqrt()
            } else {
                f64::NAN
            };
            GroupDifference {
                variant: g.0,
                v0_m_per_s: f64::from_bits(g.1),
                n,
                mean,
                se,
            }
        })
        .collect();
    ObservableResult {
        key: obs.key.into(),
        label: obs.label.into(),
        kind: obs.kind,
        margin: obs.margin,
        left_out,
        decides: obs.decides,
        pooled: tost(&d, obs.margin),
        per_group,
        reference_run_sd: None,
        decorrelated_pairs_for_80_percent_power: None,
        resolvable: false,
    }
    .with_floor(reference_run_sd(&defined, &scales), defined.len())
}

/// Pooled within-group SD of the reference values, in the unit of the differences (divided
/// by the group's reference mean for relative kinds; `scales` holds that divisor).
fn reference_run_sd(defined: &[PairValues], scales: &[((Variant, u64), f64)]) -> Option<f64> {
    let mut ss = 0.0;
    let mut dof = 0usize;
    for &(g, scale) in scales {
        let rs: Vec<f64> = defined
            .iter()
            .filter(|v| v.2 == g)
            .map(|v| v.0 / scale)
            .collect();
        if rs.len() < 2 {
            continue;
        }
        let m = rs.iter().sum::<f64>() / rs.len() as f64;
        ss += rs.iter().map(|x| (x - m).powi(2)).sum::<f64>();
        dof += rs.len() - 1;
    }
    (dof > 0).then(|| (ss / dof as f64).sqrt())
}

fn counts_at(r: &MemberResult, t: f64) -> Option<&[u64]> {
    r.force_counts
        .iter()
        .find(|c| (c.t_s - t).abs() < 1e-9)
        .map(|c| c.counts.as_slice())
}

/// (pooled candidate F* − pooled reference F*) / pooled reference F* over `pairs`.
fn f_star_change(pairs: &[(&[u64], &[u64])]) -> Option<f64> {
    let r = crossover_breakpoint(&bins_from_counts(&pool_counts(pairs.iter().map(|p| p.0))))?;
    let c = crossover_breakpoint(&bins_from_counts(&pool_counts(pairs.iter().map(|p| p.1))))?;
    Some((c - r) / r)
}

/// The relative change of the pooled F* at `t` over the pairs of the 112 cm/s baseline,
/// with its bootstrap SE (pairs resampled with replacement; resample i seeded with i).
/// `None` below [`MIN_ENSEMBLE_PAIRS`] pairs or when F* is not found in half the resamples.
pub fn ensemble_f_star(
    pairs: &[(&MemberResult, &MemberResult)],
    t: f64,
    margin: f64,
) -> (usize, Option<Tost>, Option<f64>) {
    use rand::{RngExt, SeedableRng};
    let hist: Vec<(&[u64], &[u64])> = pairs
        .iter()
        .filter(|(r, _)| r.member.variant == Variant::Baseline && r.member.v0_m_per_s == V112)
        .filter_map(|(r, c)| Some((counts_at(r, t)?, counts_at(c, t)?)))
        .collect();
    let n = hist.len();
    if n < MIN_ENSEMBLE_PAIRS {
        return (n, None, None);
    }
    let Some(mean) = f_star_change(&hist) else {
        return (n, None, None);
    };
    let f_ref = |h: &[(&[u64], &[u64])]| {
        crossover_breakpoint(&bins_from_counts(&pool_counts(h.iter().map(|p| p.0))))
    };
    let reference_all = f_ref(&hist);
    let mut draws = Vec::new();
    let mut reference_draws = Vec::new();
    for i in 0..ENSEMBLE_RESAMPLES {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(i);
        let drawn: Vec<(&[u64], &[u64])> = (0..n).map(|_| hist[rng.random_range(0..n)]).collect();
        if let Some(d) = f_star_change(&drawn) {
            draws.push(d);
        }
        if let (Some(r), Some(all)) = (f_ref(&drawn), reference_all) {
            reference_draws.push(r / all - 1.0);
        }
    }
    // the sample SD (the same sums, in the same order, as the copy this replaced)
    let sd = |v: &[f64]| crate::stats::summary::Stat::of(v.iter().copied()).std;
    // the reference ensemble's own F* scatter, said per run (SE·√n) like a member observable's
    let reference_run_sd = (2 * reference_draws.len() >= ENSEMBLE_RESAMPLES as usize)
        .then(|| sd(&reference_draws) * (n as f64).sqrt());
    if 2 * draws.len() < ENSEMBLE_RESAMPLES as usize {
        return (n, None, reference_run_sd);
    }
    (
        n,
        tost_from(mean, sd(&draws), n, None, margin),
        reference_run_sd,
    )
}

/// Compares `candidate` with `reference` on every observable of [`OBSERVABLES`].
pub fn compare(
    label: &str,
    reference: &[MemberResult],
    candidate: &[MemberResult],
    control: bool,
) -> CandidateResult {
    let pairs = pairs(reference, candidate);
    let observables: Vec<ObservableResult> = OBSERVABLES
        .iter()
        .map(|obs| match obs.kind {
            DifferenceKind::EnsembleRelative => {
                let (n, pooled, floor) = ensemble_f_star(&pairs, obs.pdf_time_s, obs.margin);
                ObservableResult {
                    key: obs.key.into(),
                    label: obs.label.into(),
                    kind: obs.kind,
                    margin: obs.margin,
                    left_out: 0,
                    decides: obs.decides,
                    pooled,
                    per_group: vec![GroupDifference {
                        variant: Variant::Baseline,
                        v0_m_per_s: V112,
                        n,
                        mean: pooled.map_or(f64::NAN, |t| t.mean),
                        se: pooled.map_or(f64::NAN, |t| t.se),
                    }],
                    reference_run_sd: None,
                    decorrelated_pairs_for_80_percent_power: None,
                    resolvable: false,
                }
                .with_floor(floor, n)
            }
            _ => member_observable(obs, &pairs),
        })
        .collect();
    let deciding = || observables.iter().filter(|o| o.decides);
    let every = Verdict::of(deciding(), pairs.len());
    let resolvable = Verdict::of(deciding().filter(|o| o.resolvable), pairs.len());
    let baseline = |r: &MemberResult| r.member.variant != Variant::HalfDt;
    let dt_s = candidate
        .iter()
        .find(|c| baseline(c))
        .map_or(f64::NAN, |c| c.member.dt_s);
    let integrator = candidate
        .first()
        .map_or(Integrator::default(), |c| c.member.integrator);
    CandidateResult {
        label: label.into(),
        dt_s,
        integrator,
        pairs: pairs.len(),
        control,
        every,
        resolvable,
        observables,
        wall_time_s: [
            pairs.iter().map(|p| p.1.summary.wall_time_s).sum(),
            pairs.iter().map(|p| p.0.summary.wall_time_s).sum(),
        ],
    }
}

/// The study: the reference, every candidate, and the step it selects.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EquivalenceStudy {
    /// Where the margins were fixed.
    pub margins_file: String,
    /// Level of each one-sided test.
    pub alpha: f64,
    /// The reference campaign's folder and its time step, s.
    pub reference: String,
    /// Reference time step, s.
    pub reference_dt_s: f64,
    /// Reference integrator (absent in files written before it was recorded: half-step).
    #[serde(default)]
    pub reference_integrator: dem_core::integrate::Integrator,
    /// Candidates in the order given.
    pub candidates: Vec<CandidateResult>,
    /// Tests made (observables × candidates), deciding or not.
    pub tests: usize,
    /// Of those, the tests that enter the decision.
    pub deciding_tests: usize,
    /// The largest deciding candidate dt that passes on the whole plan, every smaller one
    /// passing too (the pre-registered rule).
    pub selection: Selection,
    /// The same over the observables the test can resolve at the reference's size (a rule
    /// added after the first candidate was seen; see the margins file).
    pub selection_resolvable: Selection,
}

impl EquivalenceStudy {
    /// The reference in words: its folder, time step and integrator.
    pub fn reference_label(&self) -> String {
        format!(
            "{} (dt {} us, {})",
            self.reference,
            self.reference_dt_s * 1e6,
            match self.reference_integrator {
                dem_core::integrate::Integrator::HalfStepVelocity => "half-step",
                dem_core::integrate::Integrator::PredictedVelocity => "predicted velocity",
            }
        )
    }
}

/// Picks the fast step from `candidates`: the largest dt that passes, every smaller
/// deciding (non-control) candidate passing as well; none while a deciding candidate has
/// fewer than `full_pairs` pairs.
pub fn select_fast_step(
    candidates: &[CandidateResult],
    full_pairs: usize,
) -> (Option<f64>, String) {
    select_by(candidates, full_pairs, |c| &c.every)
}

/// [`select_fast_step`] over the resolvable observables only.
pub fn select_fast_step_resolvable(
    candidates: &[CandidateResult],
    full_pairs: usize,
) -> (Option<f64>, String) {
    select_by(candidates, full_pairs, |c| &c.resolvable)
}

fn select_by(
    candidates: &[CandidateResult],
    full_pairs: usize,
    verdict_of: impl Fn(&CandidateResult) -> &Verdict,
) -> (Option<f64>, String) {
    let mut full: Vec<&CandidateResult> = candidates
        .iter()
        .filter(|c| !c.control && c.dt_s.is_finite())
        .collect();
    full.sort_by(|a, b| a.dt_s.total_cmp(&b.dt_s));
    if full.is_empty() {
        return (None, "no deciding candidate: nothing is selected".into());
    }
    if let Some(c) = full.iter().find(|c| c.pairs < full_pairs) {
        return (
            None,
            format!(
                "the selection waits for {} ({} of {full_pairs} members paired)",
                c.label, c.pairs
            ),
        );
    }
    let mut best = None;
    for c in &full {
        let Verdict { passes, failing } = verdict_of(c);
        if *passes {
            best = Some(c.dt_s);
        } else {
            let verdict = match best {
                Some(dt) => format!(
                    "fast step {:.0} us: the next candidate, {:.0} us, fails on {}",
                    dt * 1e6,
                    c.dt_s * 1e6,
                    failing.join(", ")
                ),
                None => format!(
                    "no candidate above the reference passes: the smallest, {:.0} us, is not shown equivalent on {}",
                    c.dt_s * 1e6,
                    failing.join(", ")
                ),
            };
            return (best, verdict);
        }
    }
    let dt = best.unwrap_or(f64::NAN);
    (
        best,
        format!(
            "fast step {:.0} us: every full candidate up to it passes every observable",
            dt * 1e6
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_step_is_the_largest_with_every_smaller_passing() {
        let c = |dt: f64, pairs: usize, passes: bool| CandidateResult {
            label: format!("dt{dt}"),
            dt_s: dt,
            integrator: Integrator::PredictedVelocity,
            pairs,
            control: pairs < 100,
            observables: Vec::new(),
            every: Verdict {
                passes,
                failing: if passes {
                    vec![]
                } else {
                    vec!["t_stop".into()]
                },
            },
            resolvable: Verdict {
                passes: true,
                failing: Vec::new(),
            },
            wall_time_s: [0.0; 2],
        };
        let (dt, _) = select_fast_step(
            &[c(4e-6, 100, true), c(8e-6, 100, true), c(16e-6, 100, false)],
            100,
        );
        assert_eq!(dt, Some(8e-6));
        // a pass above a failure is not taken
        let (dt, v) = select_fast_step(&[c(4e-6, 100, false), c(8e-6, 100, true)], 100);
        assert_eq!(dt, None);
        assert!(v.contains("t_stop"), "{v}");
        // the 20-member controls do not decide; an incomplete deciding candidate blocks
        let (dt, _) = select_fast_step(&[c(2e-6, 20, false), c(4e-6, 100, true)], 100);
        assert_eq!(dt, Some(4e-6));
        assert_eq!(select_fast_step(&[c(4e-6, 20, true)], 100).0, None);
        let mut partial = c(4e-6, 45, true);
        partial.control = false;
        let (dt, v) = select_fast_step(&[partial, c(8e-6, 100, true)], 100);
        assert_eq!(dt, None);
        assert!(v.contains("waits for") && v.contains("45 of 100"), "{v}");
        // over the resolvable observables: what fails there is named
        let mut bad = c(8e-6, 100, false);
        bad.resolvable = Verdict {
            passes: false,
            failing: vec!["z_f".into()],
        };
        let (dt, v) = select_fast_step_resolvable(&[c(4e-6, 100, false), bad], 100);
        assert_eq!(dt, Some(4e-6));
        assert!(v.contains("z_f") && v.contains("8 us"), "{v}");
    }

    #[test]
    fn an_observable_is_resolvable_when_chaos_alone_leaves_power() {
        let o = |margin: f64| ObservableResult {
            key: "x".into(),
            label: "x".into(),
            kind: DifferenceKind::Relative,
            margin,
            left_out: 0,
            decides: true,
            pooled: None,
            per_group: Vec::new(),
            reference_run_sd: None,
            decorrelated_pairs_for_80_percent_power: None,
            resolvable: false,
        };
        // run SD 5 %, uncorrelated pairs: SD 7.07 %; at δ = 2 %: 8.56 × 50 / 4 = 107 pairs
        let r = o(0.02).with_floor(Some(0.05), 100);
        assert!((r.decorrelated_pairs_for_80_percent_power.unwrap() - 107.05).abs() < 0.1);
        assert!(!r.resolvable);
        assert!(o(0.03).with_floor(Some(0.05), 100).resolvable);
        assert!(!o(0.03).with_floor(None, 100).resolvable);
    }

    use crate::reproduce::synthetic::{member, with_counts};

    /// Reference and candidate members on the same beds and abscissae (the candidate at
    /// 2 µs): `refs` and `cands` set one reading, per (v₀, value) pair.
    fn hand_pairs(
        values: &[(f64, f64, f64)],
        set: fn(&mut MemberResult, f64),
    ) -> (Vec<MemberResult>, Vec<MemberResult>) {
        let (mut reference, mut candidate) = (Vec::new(), Vec::new());
        for (k, &(v0, r, c)) in values.iter().enumerate() {
            let mut a = member(Variant::Baseline, v0, k as u64 + 1, 0.0, 1e-6);
            let mut b = member(Variant::Baseline, v0, k as u64 + 1, 0.0, 2e-6);
            set(&mut a, r);
            set(&mut b, c);
            reference.push(a);
            candidate.push(b);
        }
        (reference, candidate)
    }

    fn set_t_stop(m: &mut MemberResult, t: f64) {
        m.summary.t_stop_s = t.is_finite().then_some(t);
    }

    /// t_stop on five hand-built pairs in two groups, and a sixth pair the candidate never
    /// stops: the group means, the differences, the t test and the reference's scatter by hand.
    #[test]
    fn member_observable_on_hand_built_pairs() {
        // 112 cm/s: reference 0.20, 0.22, 0.18 (mean 0.20), candidate +0.004, +0.002,
        // +0.002: d = 0.02, 0.01, 0.01. 238 cm/s: reference 0.10, 0.12 (mean 0.11),
        // candidate +0.0011, +0.0022: d = 0.01, 0.02
        let (reference, candidate) = hand_pairs(
            &[
                (V112, 0.20, 0.204),
                (V112, 0.22, 0.222),
                (V112, 0.18, 0.182),
                (2.38, 0.10, 0.1011),
                (2.38, 0.12, 0.1222),
                (2.38, 0.50, f64::NAN),
            ],
            set_t_stop,
        );
        let pairs = pairs(&reference, &candidate);
        assert_eq!(pairs.len(), 6);
        let obs = OBSERVABLES.iter().find(|o| o.key == "t_stop").unwrap();
        let r = member_observable(obs, &pairs);
        assert_eq!(r.left_out, 1);
        // pooled d: mean 0.014, SD √(120e-6/4), SE 0.002 449 5; 4 dof; at δ = 0.02 the
        // upper test has t = −2.449 49: p = P(T₄ ≤ −2.449 49) = 0.035 24, equivalent. A zero
        // SE, or the normal law (p = 0.0072), would read otherwise
        let t = r.pooled.expect("a test");
        assert_eq!((t.n, t.dof), (5, Some(4.0)));
        assert!((t.mean - 0.014).abs() < 1e-12, "{t:?}");
        assert!((t.se - (30e-6f64 / 5.0).sqrt()).abs() < 1e-12, "{t:?}");
        assert!((t.p_upper - 0.035_24).abs() < 1e-4, "{t:?}");
        assert!(t.equivalent);
        // per group: 0.013 33 ± 0.003 33 and 0.015 ± 0.005
        let g = &r.per_group;
        assert_eq!(g.len(), 2);
        assert_eq!((g[0].n, g[1].n), (3, 2));
        assert!((g[0].mean - 0.04 / 3.0).abs() < 1e-12 && (g[0].se - 1.0 / 300.0).abs() < 1e-12);
        assert!((g[1].mean - 0.015).abs() < 1e-12 && (g[1].se - 0.005).abs() < 1e-12);
        // the reference's own scatter, relative to its group mean: 112: 1.0, 1.1, 0.9
        // (SS 0.02, 2 dof); 238: 0.909 09, 1.090 91 (SS 2/121, 1 dof): √((0.02 + 2/121)/3)
        let sd: f64 = (0.02 + 2.0 / 121.0) / 3.0;
        assert!(
            (r.reference_run_sd.unwrap() - sd.sqrt()).abs() < 1e-12,
            "{r:?}"
        );
        // uncorrelated pairs would need 8.5638 × 2 × 0.012 176 / 0.02² = 521 > 5: unresolvable
        let need = r.decorrelated_pairs_for_80_percent_power.unwrap();
        assert!((need - POWER_FACTOR * 2.0 * sd / 4e-4).abs() < 1e-9 && need > 500.0);
        assert!(!r.resolvable);
    }

    /// An absolute observable (the PSD exponent) differs by c − r, its scatter unscaled.
    #[test]
    fn absolute_observable_and_its_floor() {
        let set = |m: &mut MemberResult, e: f64| m.summary.psd_fits[0].exponent = e;
        // d = 0.05, 0.03, 0.07, 0.05: mean 0.05, SD √(0.0008/3); reference 1.9, 2.0, 2.1,
        // 2.0 (one group): SD √(0.02/3) = 0.081 65; 8.5638 × 2 × 0.006 667 / 0.01 = 11.4
        // pairs > 4
        let (reference, candidate) = hand_pairs(
            &[
                (V112, 1.9, 1.95),
                (V112, 2.0, 2.03),
                (V112, 2.1, 2.17),
                (V112, 2.0, 2.05),
            ],
            set,
        );
        let obs = OBSERVABLES
            .iter()
            .find(|o| o.key == "psd_exponent")
            .unwrap();
        let r = member_observable(obs, &pairs(&reference, &candidate));
        let t = r.pooled.unwrap();
        assert!((t.mean - 0.05).abs() < 1e-12, "{t:?}");
        assert!(
            (t.se - (0.0008f64 / 3.0 / 4.0).sqrt()).abs() < 1e-12,
            "{t:?}"
        );
        // upper t = (0.05 − 0.1)/0.008 165 = −6.12, 3 dof: p = 0.0044
        assert!(
            t.equivalent && t.p_upper < 0.005 && t.p_upper > 0.004,
            "{t:?}"
        );
        assert!((r.reference_run_sd.unwrap() - (0.02f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!(!r.resolvable);
        // the same with a reference scatter a tenth as large: 0.114 pairs, resolvable
        let (reference, candidate) = hand_pairs(
            &[
                (V112, 1.99, 2.04),
                (V112, 2.0, 2.03),
                (V112, 2.01, 2.08),
                (V112, 2.0, 2.05),
            ],
            set,
        );
        let r = member_observable(obs, &pairs(&reference, &candidate));
        assert!((r.reference_run_sd.unwrap() - (0.0002f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!(r.resolvable);
    }

    /// Synthetic P(F) counts: `n` forces of a gamma law (shape 2, scale 5 mN: a peak at
    /// 5 mN, an exponential tail), seeded.
    fn gamma_counts(seed: u64, n: usize) -> Vec<u64> {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let f: Vec<f64> = (0..n)
            .map(|_| {
                let u: f64 = 1.0 - rng.random::<f64>();
                let v: f64 = 1.0 - rng.random::<f64>();
                -5e-3 * (u.ln() + v.ln())
            })
            .collect();
        crate::analysis::force_pdf::force_counts(&f)
    }

    /// F*'s change on hand-built ensembles: the candidate's counts the reference's (no change
    /// in any resample: zero SE), then shifted up by 4 bins (F* + 2 mN exactly: the
    /// breakpoint scan and its fit move with the bins). Doubled counts would not do: the
    /// tail's end is where a bin falls below 10 counts, so F* depends on the counts too.
    #[test]
    fn ensemble_f_star_on_hand_built_counts() {
        let runs = 12;
        let build = |shift: usize, scale: u64, v0: f64| {
            let (mut reference, mut candidate) = (Vec::new(), Vec::new());
            for k in 0..runs {
                let c = gamma_counts(k as u64, 3_000);
                let mut shifted = vec![0u64; shift];
                shifted.extend(c.iter().map(|x| x * scale));
                let t = [T2_S, T3_S];
                let a = member(Variant::Baseline, v0, k as u64 + 1, 0.0, 1e-6);
                let b = member(Variant::Baseline, v0, k as u64 + 1, 0.0, 2e-6);
                reference.push(with_counts(a, &t, &[c.clone(), c.clone()]));
                candidate.push(with_counts(b, &t, &[shifted.clone(), shifted]));
            }
            (reference, candidate)
        };
        let (reference, candidate) = build(0, 1, V112);
        let (n, t, floor) = ensemble_f_star(&pairs(&reference, &candidate), T2_S, 0.05);
        assert_eq!(n, runs);
        let t = t.expect("a test");
        assert_eq!((t.mean, t.se, t.dof), (0.0, 0.0, None));
        assert!(t.equivalent);
        // the reference's own F* scatter over resampled runs is not zero
        assert!(floor.is_some_and(|sd| sd > 0.0), "{floor:?}");
        assert!(
            ensemble_f_star(&pairs(&reference, &candidate), T2_S, 0.05)
                .1
                .unwrap()
                .p
                == 0.0
        );
        let (reference, candidate) = build(4, 1, V112);
        let pooled: Vec<Vec<u64>> = reference
            .iter()
            .map(|r| r.force_counts[0].counts.clone())
            .collect();
        let f_ref = crossover_breakpoint(&bins_from_counts(&pool_counts(
            pooled.iter().map(|c| c.as_slice()),
        )))
        .expect("F*");
        let (_, t, floor2) = ensemble_f_star(&pairs(&reference, &candidate), T3_S, 0.05);
        let t = t.expect("a test");
        assert!((t.mean - 2.0 / f_ref).abs() < 1e-12, "{t:?} F* {f_ref}");
        // each resample reads 2 mN over its own reference F*: an SE above zero, normal law
        assert!(t.se > 0.0 && t.dof.is_none(), "{t:?}");
        assert_eq!(floor, floor2, "the floor reads the reference alone");
        // only the 112 cm/s baseline counts; below 10 pairs there is no test
        let (reference, candidate) = build(0, 1, 2.38);
        assert_eq!(
            ensemble_f_star(&pairs(&reference, &candidate), T2_S, 0.05),
            (0, None, None)
        );
        let (reference, candidate) = build(0, 1, V112);
        let nine = pairs(&reference, &candidate)[..9].to_vec();
        assert_eq!(ensemble_f_star(&nine, T2_S, 0.05), (9, None, None));
    }

    /// The bootstrap's two spreads against what they must be (a zero, and a factor-3 band):
    /// runs all alike, the candidate
    /// shifted up by 4 bins, give the same change in every resample, so a zero SE (an SD
    /// about a wrong centre would not be zero); runs that differ give a reference scatter
    /// per run (SE·√n) near the scatter of the runs' own F*, a fact of the runs, not of the
    /// resampling (SE/√n would be n times smaller).
    #[test]
    fn ensemble_f_star_spreads_against_their_closed_forms() {
        let runs = 16;
        let build = |seed: &dyn Fn(usize) -> u64| {
            let (mut reference, mut candidate) = (Vec::new(), Vec::new());
            for k in 0..runs {
                let c = gamma_counts(seed(k), 3_000);
                let mut shifted = vec![0u64; 4];
                shifted.extend(c.iter().copied());
                let t = [T2_S, T3_S];
                let a = member(Variant::Baseline, V112, k as u64 + 1, 0.0, 1e-6);
                let b = member(Variant::Baseline, V112, k as u64 + 1, 0.0, 2e-6);
                reference.push(with_counts(a, &t, &[c.clone(), c.clone()]));
                candidate.push(with_counts(b, &t, &[shifted.clone(), shifted]));
            }
            (reference, candidate)
        };
        let (reference, candidate) = build(&|_| 7);
        let (_, t, floor) = ensemble_f_star(&pairs(&reference, &candidate), T2_S, 0.05);
        let t = t.expect("a test");
        assert!(t.mean > 0.05, "{t:?}");
        assert!(t.se < 1e-12, "every resample is the same ensemble: {t:?}");
        assert!(floor.is_some_and(|sd| sd < 1e-12), "{floor:?}");
        // runs that differ: the per-run scatter of F*, relative to its mean
        let (reference, candidate) = build(&|k| k as u64);
        let own: Vec<f64> = reference
            .iter()
            .map(|r| crossover_breakpoint(&bins_from_counts(&r.force_counts[0].counts)).unwrap())
            .collect();
        let mean = own.iter().sum::<f64>() / runs as f64;
        let sd = (own.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / (runs - 1) as f64).sqrt();
        let (_, _, floor) = ensemble_f_star(&pairs(&reference, &candidate), T2_S, 0.05);
        let ratio = floor.unwrap() / (sd / mean);
        assert!(
            (1.0 / 3.0..3.0).contains(&ratio),
            "per-run scatter {ratio} x the runs' own"
        );
    }

    /// The whole comparison on hand-built campaigns: t_stop shifted with a large scatter
    /// (not shown equivalent, not resolvable), z_f shifted 0.5 % with a small one (equivalent,
    /// resolvable), every other member observable identical (zero SE, decided by the mean),
    /// F* with no counts (no test).
    #[test]
    fn compare_on_hand_built_campaigns() {
        let (mut reference, mut candidate) = (Vec::new(), Vec::new());
        for k in 0..12u64 {
            let wobble = if k % 2 == 0 { 1.0 } else { -1.0 };
            let mut a = member(Variant::Baseline, V112, k + 1, 0.0, 1e-6);
            let mut b = member(Variant::Baseline, V112, k + 1, 0.0, 2e-6);
            a.summary.t_stop_s = Some(0.2 + 0.04 * wobble);
            b.summary.t_stop_s = Some((0.2 + 0.04 * wobble) * 1.015 + 0.006 * wobble);
            a.summary.depth_final_m = 0.1 + 1e-5 * wobble;
            b.summary.depth_final_m = 0.1005 + 1e-5 * wobble + 2e-5 * (k % 3) as f64;
            reference.push(a);
            candidate.push(b);
        }
        // a candidate member with no partner is not paired
        candidate.push(member(Variant::Baseline, V112, 99, 0.0, 2e-6));
        let c = compare("dt2us", &reference, &candidate, false);
        assert_eq!((c.pairs, c.dt_s), (12, 2e-6));
        let get = |key: &str| c.observables.iter().find(|o| o.key == key).unwrap();
        let t_stop = get("t_stop");
        let t = t_stop.pooled.unwrap();
        assert!(t.se > 0.0 && !t.equivalent, "{t:?}");
        assert!(!t_stop.resolvable);
        let z = get("depth_final");
        let tz = z.pooled.unwrap();
        assert!(
            (tz.mean - 0.0052).abs() < 2e-4 && tz.se > 0.0 && tz.equivalent,
            "{tz:?}"
        );
        assert!(z.resolvable);
        let psd = get("psd_exponent");
        assert_eq!(psd.pooled.unwrap().se, 0.0);
        assert!(psd.pooled.unwrap().equivalent && psd.resolvable);
        let f2 = get("f_star_t2");
        assert!(f2.pooled.is_none() && !f2.resolvable);
        // the pre-registered verdict fails on t_stop and on what the members never measured
        // (no P(F): ⟨F⟩, contacts and F* untested); over the resolvable observables (those
        // left out) the candidate passes
        assert!(!c.every.passes);
        let untested = [
            "mean_force_t2",
            "mean_force_t3",
            "contacts_t2",
            "contacts_t3",
        ];
        for key in untested {
            assert!(get(key).pooled.is_none() && !get(key).resolvable, "{key}");
        }
        let mut failing = vec!["t_stop"];
        failing.extend(untested);
        failing.extend(["f_star_t2", "f_star_t3"]);
        assert_eq!(c.every.failing, failing);
        assert!(c.resolvable.passes, "{:?}", c.resolvable);
        // max_overlap_ratio never decides, whatever its value
        assert!(!get("max_overlap_ratio").decides);
    }

    /// The P(F) observables read the summary at their own time (t₂ or t₃) and nothing else.
    #[test]
    fn pdf_observables_read_the_pdf_at_their_time() {
        use crate::analysis::force_pdf::CrossoverEstimate;
        let pdf = |t_s: f64, contacts: usize, mean_force_n: f64| crate::drop_summary::PdfSummary {
            t_s,
            contacts,
            mean_force_n,
            crossover: CrossoverEstimate {
                breakpoint_mn: None,
                inflection_mn: None,
            },
        };
        let mut m = member(Variant::Baseline, V112, 1, 0.0, 1e-6);
        m.summary.force_pdfs = vec![pdf(T2_S, 120, 0.004), pdf(T3_S, 80, 0.002)];
        let read = |key: &str, m: &MemberResult| {
            (OBSERVABLES.iter().find(|o| o.key == key).unwrap().value)(m)
        };
        assert_eq!(read("mean_force_t2", &m), Some(0.004));
        assert_eq!(read("mean_force_t3", &m), Some(0.002));
        assert_eq!(read("contacts_t2", &m), Some(120.0));
        assert_eq!(read("contacts_t3", &m), Some(80.0));
        m.summary.force_pdfs = vec![pdf(0.06, 120, 0.004)];
        assert_eq!(read("mean_force_t2", &m), None);
        assert_eq!(read("contacts_t3", &m), None);
    }

    /// A verdict passes only with pairs behind it: no observable failing is not enough.
    #[test]
    fn a_verdict_without_pairs_fails() {
        assert!(!Verdict::of(std::iter::empty(), 0).passes);
        assert!(Verdict::of(std::iter::empty(), 3).passes);
    }

    /// F* found in fewer than half the resamples gives no test: the reference's counts are
    /// all in run 0 and the candidate's all in run 1, so the whole ensemble has both F* but a
    /// resample has them only when it draws both runs (1 − 2·0.9¹⁰ + 0.8¹⁰ = 41 % of
    /// resamples); the reference alone is found in 1 − 0.9¹⁰ = 65 %, so its scatter stays.
    #[test]
    fn f_star_missing_in_most_resamples_gives_no_test() {
        let c = gamma_counts(3, 3_000);
        let zero = vec![0u64; c.len()];
        let t = [T2_S, T3_S];
        let (mut reference, mut candidate) = (Vec::new(), Vec::new());
        for k in 0..10u64 {
            let r = if k == 0 { &c } else { &zero };
            let d = if k == 1 { &c } else { &zero };
            let a = member(Variant::Baseline, V112, k + 1, 0.0, 1e-6);
            let b = member(Variant::Baseline, V112, k + 1, 0.0, 2e-6);
            reference.push(with_counts(a, &t, &[r.clone(), r.clone()]));
            candidate.push(with_counts(b, &t, &[d.clone(), d.clone()]));
        }
        let pairs = pairs(&reference, &candidate);
        let hist: Vec<(&[u64], &[u64])> = pairs
            .iter()
            .map(|(r, c)| (counts_at(r, T2_S).unwrap(), counts_at(c, T2_S).unwrap()))
            .collect();
        assert!(f_star_change(&hist).is_some(), "the whole ensemble has F*");
        let (n, test, floor) = ensemble_f_star(&pairs, T2_S, 0.05);
        assert_eq!(n, 10);
        assert!(test.is_none(), "{test:?}");
        assert!(
            floor.is_some(),
            "the reference alone is found in most resamples"
        );
    }
}

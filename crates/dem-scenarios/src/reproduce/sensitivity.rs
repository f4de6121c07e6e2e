//! What could move α: the sensitivity campaign's analysis, from runs in which one knob of the
//! model or the bed changes at a time (the knobs and their levels are
//! [`knob`](crate::reproduce::knob)'s, the members' layout
//! [`layout::sensitivity`](crate::reproduce::layout::sensitivity)'s).
//!
//! Each knob runs at two levels on the same beds and impact abscissae, so each pair shares
//! its bed's seeded preparation and the bed-to-bed scatter cancels in the paired change.
//! Scale knobs (k, γ_n, γ_s, μ grain–grain, μ grain–wall, the projectile's mass, the bed's
//! width) run at p₀/f and p₀·f, log-symmetric about the spec's value, and give the
//! elasticity d ln α / d ln p = ln(α₊/α₋) / ln(f²) without any baseline run; switch knobs
//! (the drop under a Cundall–Strack law, a looser bed) run their reference level as their
//! own baseline. Every knob has its own runs: no two knobs share a run, so their estimates
//! are independent.

use serde::{Deserialize, Serialize};

use crate::reproduce::campaign_dir::missing_ids;
use crate::reproduce::pc04::PC04_WIDTH_D1;
use crate::reproduce::plan::Plan;
use crate::reproduce::provenance::Provenance;
use crate::reproduce::result::MemberResult;
use crate::stats::distributions::student_t_quantile;
use crate::stats::summary::Stat;

pub use crate::reproduce::drop_law::DropLaw;
pub use crate::reproduce::knob::{
    Knob, ModelChange, BED_HEIGHT_D1, LOOSE_PREPARATION_FRICTION, MODE, STIFFNESS_RELAX_S,
};
pub use crate::reproduce::layout::sensitivity::plan;
pub use crate::reproduce::pc04::PC04_ALPHA_S_PER_CM;

/// One level of one knob at one speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Level {
    /// The level ([`ModelChange::value`]).
    pub value: f64,
    /// The parameter relative to the spec's (p/p₀; for the loose bed φ/φ₀ as measured; for
    /// the Cundall–Strack drop the level itself, k_t/k).
    pub relative_parameter: f64,
    /// α = A/(v₀ g) of the penetration-window parabola over the runs, s/cm (mean and SD).
    pub alpha_s_per_cm: Stat,
    /// Its SE, s/cm.
    pub alpha_se: f64,
    /// Bulk area fraction of the level's distinct beds.
    pub bed_area_fraction: Stat,
}

/// What one knob does to α at one speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KnobEffect {
    /// The knob.
    pub knob: Knob,
    /// What it changes.
    pub parameter: String,
    /// Impact speed, cm/s.
    pub v0_cm_per_s: f64,
    /// Its two levels (low, high; a switch knob's reference first).
    pub levels: [Level; 2],
    /// Pairs (same bed seed and abscissa, both levels done).
    pub pairs: usize,
    /// Pairs the plan has for this knob and speed: fewer `pairs` means runs failed or are
    /// missing, and the surviving pairs need not be a fair sample (see `missing`).
    pub planned_pairs: usize,
    /// Mean over the pairs of ln(α_high/α_low), and its SE over the pairs.
    pub log_ratio: f64,
    /// Its SE.
    pub log_ratio_se: f64,
    /// The paired relative change of α from the low (reference) level to the high one,
    /// exp(log_ratio) − 1.
    pub alpha_change: f64,
    /// d ln α / d ln p = log_ratio / ln(p_high/p_low); NaN for the Cundall–Strack drop
    /// (a change of law, not of a parameter).
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub elasticity: f64,
    /// Its SE.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub elasticity_se: f64,
    /// |log_ratio| > 2 SE.
    pub resolved: bool,
    /// |log_ratio| above the two-sided Student t critical value for the family of
    /// comparisons at family-wise 5 % (Bonferroni, `comparisons` in the summary), at this
    /// effect's pair count.
    pub resolved_bonferroni: bool,
    /// The factor on the parameter that would take α at p₀ (the geometric mean of the two
    /// levels' α for a scale knob, the reference level's for a switch) to PC04's 0.0064 s/cm
    /// at this elasticity, constant in logs: a statement of scale, not a prediction (NaN
    /// without an elasticity or beyond a factor 100).
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub factor_for_pc04: f64,
}

/// The sensitivity campaign's result (`summary.json` of a `sensitivity` campaign).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensitivitySummary {
    /// Always `sensitivity`.
    pub mode: String,
    /// Every knob at every speed it ran at, in plan order.
    pub effects: Vec<KnobEffect>,
    /// Comparisons in the Bonferroni family (every effect reported).
    pub comparisons: usize,
    /// Two-sided critical |t| for family-wise 5 % at the largest pair count (each effect is
    /// judged at its own pair count's).
    pub critical_t: f64,
    /// PC04's α, s/cm.
    pub pc04_alpha_s_per_cm: f64,
    /// Members planned.
    pub members_planned: usize,
    /// Members done.
    pub members_done: usize,
    /// Ids of the members not done.
    pub missing: Vec<String>,
    /// Provenance (excluded from comparisons).
    pub provenance: Provenance,
}

impl SensitivitySummary {
    /// The knobs that also ran at speeds other than 238 cm/s, in plan order.
    pub fn speed_knobs(&self) -> Vec<Knob> {
        let mut knobs = Vec::new();
        for e in self
            .effects
            .iter()
            .filter(|e| (e.v0_cm_per_s - 238.0).abs() >= 0.5)
        {
            if !knobs.contains(&e.knob) {
                knobs.push(e.knob);
            }
        }
        knobs
    }
}

/// What the summary reads of one finished sensitivity member.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReading {
    /// Its change.
    pub change: ModelChange,
    /// Impact speed, m/s.
    pub v0_m_per_s: f64,
    /// Bed seed.
    pub seed: u64,
    /// Impact abscissa relative to the middle, m.
    pub offset_m: f64,
    /// The bed's key (one per preparation).
    pub bed_key: String,
    /// Bed width, d₁.
    pub width_d1: f64,
    /// The bed's bulk area fraction.
    pub phi: f64,
    /// α = A/(v₀ g) of the penetration-window parabola, s/cm.
    pub alpha_s_per_cm: f64,
}

impl RunReading {
    /// The reading of a sensitivity member's result (`None` for a member without a change).
    pub fn of(r: &MemberResult) -> Option<Self> {
        Some(Self {
            change: r.member.change?,
            v0_m_per_s: r.member.v0_m_per_s,
            seed: r.member.bed.seed,
            offset_m: r.member.impact_offset_m,
            bed_key: r.member.bed.key(),
            width_d1: r.member.bed.width_d1,
            phi: r.bed.area_fraction_bulk,
            alpha_s_per_cm: r.summary.accel_over_g_parabola / (r.member.v0_m_per_s * 100.0),
        })
    }
}

/// The summary of a sensitivity campaign from its finished members.
pub fn summarize_sensitivity(
    plan: &Plan,
    results: &[MemberResult],
    provenance: Provenance,
) -> SensitivitySummary {
    let readings: Vec<RunReading> = results.iter().filter_map(RunReading::of).collect();
    let mut keys: Vec<(Knob, f64)> = Vec::new();
    for m in &plan.members {
        if let Some(c) = m.change {
            if !keys.contains(&(c.knob, m.v0_m_per_s)) {
                keys.push((c.knob, m.v0_m_per_s));
            }
        }
    }
    let (mut effects, critical_t) = effects(&keys, &readings);
    for e in &mut effects {
        let [_, high] = e.knob.levels();
        e.planned_pairs = plan
            .members
            .iter()
            .filter(|m| {
                m.v0_m_per_s * 100.0 == e.v0_cm_per_s
                    && m.change
                        == Some(ModelChange {
                            knob: e.knob,
                            value: high,
                        })
            })
            .count();
    }
    let missing = missing_ids(plan, results);
    SensitivitySummary {
        mode: MODE.into(),
        comparisons: effects.len(),
        effects,
        critical_t,
        pc04_alpha_s_per_cm: PC04_ALPHA_S_PER_CM,
        members_planned: plan.members.len(),
        members_done: results.len(),
        missing,
        provenance,
    }
}

/// The effect of every (knob, v₀ in m/s) of `keys` that has runs at both levels, with the
/// Bonferroni verdicts over them, and the critical |t| used.
pub fn effects(keys: &[(Knob, f64)], readings: &[RunReading]) -> (Vec<KnobEffect>, f64) {
    let mut effects: Vec<KnobEffect> = keys
        .iter()
        .filter_map(|&(knob, v0)| effect(readings, knob, v0))
        .collect();
    let comparisons = effects.len();
    // Bonferroni over every effect reported, each at its own pair count's Student t (with
    // no effect there are no pairs either: the level's division by zero is never reached)
    let critical = |pairs: usize| {
        if pairs >= 2 {
            student_t_quantile(1.0 - 0.05 / (2.0 * comparisons as f64), (pairs - 1) as f64)
        } else {
            f64::NAN
        }
    };
    for e in &mut effects {
        e.resolved_bonferroni = e.log_ratio.abs() > critical(e.pairs) * e.log_ratio_se;
    }
    let critical_t = critical(effects.iter().map(|e| e.pairs).max().unwrap_or(0));
    (effects, critical_t)
}

/// The effect of `knob` at `v0` (m/s), if both its levels have runs.
fn effect(readings: &[RunReading], knob: Knob, v0: f64) -> Option<KnobEffect> {
    let runs = |value: f64| -> Vec<&RunReading> {
        readings
            .iter()
            .filter(|r| r.v0_m_per_s == v0 && r.change == ModelChange { knob, value })
            .collect()
    };
    let [low, high] = knob.levels();
    let (lo, hi) = (runs(low), runs(high));
    if lo.is_empty() || hi.is_empty() {
        return None;
    }
    let ratios = Stat::of(hi.iter().filter_map(|h| {
        lo.iter()
            .find(|l| l.seed == h.seed && l.offset_m == h.offset_m)
            .map(|l| (h.alpha_s_per_cm / l.alpha_s_per_cm).ln())
    }));
    let phi = |rs: &[&RunReading]| {
        let mut seen: Vec<&str> = Vec::new();
        let mut values = Vec::new();
        for r in rs {
            if !seen.contains(&r.bed_key.as_str()) {
                values.push(r.phi);
                seen.push(&r.bed_key);
            }
        }
        Stat::of(values)
    };
    let level = |value: f64, rs: &[&RunReading], relative: f64| {
        let a = Stat::of(rs.iter().map(|r| r.alpha_s_per_cm));
        Level {
            value,
            relative_parameter: relative,
            alpha_se: a.sem(),
            alpha_s_per_cm: a,
            bed_area_fraction: phi(rs),
        }
    };
    let (rel_lo, rel_hi) = match knob {
        Knob::LooseBed => (1.0, phi(&hi).mean / phi(&lo).mean),
        Knob::BedWidth => (
            lo[0].width_d1 / PC04_WIDTH_D1,
            hi[0].width_d1 / PC04_WIDTH_D1,
        ),
        _ => (low, high),
    };
    let levels = [level(low, &lo, rel_lo), level(high, &hi, rel_hi)];
    let span = (rel_hi / rel_lo).ln();
    let (elasticity, elasticity_se) = if knob == Knob::CundallStrackDrop {
        (f64::NAN, f64::NAN)
    } else {
        (ratios.mean / span, ratios.sem() / span.abs())
    };
    let alpha_ref = if knob.is_switch() {
        levels[0].alpha_s_per_cm.mean
    } else {
        (levels[0].alpha_s_per_cm.mean * levels[1].alpha_s_per_cm.mean).sqrt()
    };
    let factor = ((PC04_ALPHA_S_PER_CM / alpha_ref).ln() / elasticity).exp();
    Some(KnobEffect {
        knob,
        parameter: knob.parameter().into(),
        v0_cm_per_s: v0 * 100.0,
        levels,
        pairs: ratios.n,
        planned_pairs: ratios.n,
        log_ratio: ratios.mean,
        log_ratio_se: ratios.sem(),
        alpha_change: ratios.mean.exp() - 1.0,
        elasticity,
        elasticity_se,
        resolved: ratios.mean.abs() > 2.0 * ratios.sem(),
        resolved_bonferroni: false,
        factor_for_pc04: if factor.is_finite() && (0.01..=100.0).contains(&factor) {
            factor
        } else {
            f64::NAN
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::pc04::{V112, V238};

    /// α = a₀ p^e × a bed factor per seed × a ±1 % alternating scatter per pair.
    fn readings(knob: Knob, e: f64, phi: [f64; 2]) -> Vec<RunReading> {
        let mut out = Vec::new();
        let mut k = 0;
        for seed in 1..=4u64 {
            for x in 0..5 {
                let scatter = if k % 2 == 0 { 0.01f64 } else { -0.01 };
                k += 1;
                for (i, value) in knob.levels().into_iter().enumerate() {
                    let p = match knob {
                        Knob::LooseBed => phi[i] / phi[0],
                        // a switch from level 0: the effect as a factor (1 + level)^e
                        Knob::CundallStrackDrop => 1.0 + value,
                        _ => value,
                    };
                    out.push(RunReading {
                        change: ModelChange { knob, value },
                        v0_m_per_s: V238,
                        seed,
                        offset_m: x as f64 * 0.01,
                        bed_key: format!("seed{seed}_{i}"),
                        width_d1: 225.0,
                        phi: phi[i],
                        alpha_s_per_cm: 0.0045
                            * p.powf(e)
                            * (1.0 + 0.1 * seed as f64)
                            * (i as f64 * scatter).exp(),
                    });
                }
            }
        }
        out
    }

    #[test]
    fn the_paired_elasticity_of_a_power_law_cancels_the_beds() {
        let e = 0.3;
        let (effects, critical_t) = effects(
            &[(Knob::Stiffness, V238)],
            &readings(Knob::Stiffness, e, [0.84; 2]),
        );
        let s = &effects[0];
        assert_eq!(s.pairs, 20);
        // the ±1 % scatter averages out exactly over 20 pairs; its SD is 0.01·√(20/19)
        assert!((s.elasticity - e).abs() < 1e-12, "{}", s.elasticity);
        let se = 0.01 * (20.0f64 / 19.0).sqrt() / 20f64.sqrt();
        assert!((s.log_ratio_se - se).abs() < 1e-12);
        assert!((s.elasticity_se - se / 4f64.ln()).abs() < 1e-12);
        assert!(s.resolved && s.resolved_bonferroni);
        // one comparison: Bonferroni is the plain two-sided t quantile, 2.093 at 19 dof
        assert!((critical_t - 2.093).abs() < 1e-3, "{critical_t}");
        // factor to PC04, by hand: the levels' mean α are 0.0045·0.5^0.3·1.25 = 0.004 568 920
        // (the beds' mean factor 1.25) and 0.0045·2^0.3·1.250 025 = 0.006 924 980 (the ±1 %
        // scatter, 11 runs up and 9 down on the beds 1.1 and 1.3, 9 and 11 on 1.2 and 1.4);
        // their geometric mean 0.005 624 916, and 0.0064 = 0.005 624 916 · f^0.3 gives
        // f = 1.537 729 (the arithmetic mean of the levels would give 1.431 557)
        assert!((s.levels[0].alpha_s_per_cm.mean - 0.004_568_919_729_5).abs() < 1e-14);
        assert!((s.levels[1].alpha_s_per_cm.mean - 0.006_924_979_563_1).abs() < 1e-14);
        assert!(
            (s.factor_for_pc04 - 1.537_729_241_676_6).abs() < 1e-10,
            "{}",
            s.factor_for_pc04
        );
    }

    #[test]
    fn the_loose_bed_reads_its_elasticity_against_the_measured_phi() {
        let phi = [0.84, 0.81];
        let (effects, _) = effects(
            &[(Knob::LooseBed, V238)],
            &readings(Knob::LooseBed, -2.0, phi),
        );
        let s = &effects[0];
        assert!((s.levels[1].relative_parameter - 0.81 / 0.84).abs() < 1e-15);
        assert!((s.elasticity + 2.0).abs() < 1e-9, "{}", s.elasticity);
        assert_eq!(s.levels[1].bed_area_fraction.n, 4, "one φ per distinct bed");
    }

    /// The knobs that also ran away from 238 cm/s are the speed knobs, each once, in order.
    #[test]
    fn speed_knobs_are_the_knobs_run_at_other_speeds() {
        let mut readings = readings(Knob::Stiffness, 0.3, [0.84; 2]);
        readings.extend(readings_at(Knob::GrainFriction, V112));
        readings.extend(readings_at(Knob::GrainFriction, V238));
        readings.extend(readings_at(Knob::Stiffness, V112));
        let keys = [
            (Knob::Stiffness, V238),
            (Knob::GrainFriction, V112),
            (Knob::GrainFriction, V238),
            (Knob::Stiffness, V112),
        ];
        let (effects, critical_t) = effects(&keys, &readings);
        assert_eq!(effects.len(), 4);
        let summary = SensitivitySummary {
            mode: MODE.into(),
            comparisons: effects.len(),
            effects,
            critical_t,
            pc04_alpha_s_per_cm: PC04_ALPHA_S_PER_CM,
            members_planned: 0,
            members_done: 0,
            missing: vec![],
            provenance: Provenance::default(),
        };
        assert_eq!(
            summary.speed_knobs(),
            vec![Knob::GrainFriction, Knob::Stiffness]
        );
    }

    /// `readings` of `knob` moved to the speed `v0`, m/s.
    fn readings_at(knob: Knob, v0: f64) -> Vec<RunReading> {
        readings(knob, 0.3, [0.84; 2])
            .into_iter()
            .map(|r| RunReading {
                v0_m_per_s: v0,
                ..r
            })
            .collect()
    }

    /// The planned pairs of an effect are the plan's pairs at its own speed: 20 at 238 cm/s
    /// and 20 at each speed knob's other speed (the plan has 40 high-level stiffness members
    /// away from 238 cm/s), whatever ran.
    #[test]
    fn planned_pairs_count_the_plan_at_the_effects_speed() {
        use crate::reproduce::plan::{Plan, PlanSizes};
        let plan = Plan::new(
            PlanSizes {
                sensitivity_speed_knobs: vec![Knob::Stiffness],
                ..PlanSizes::sensitivity()
            }
            .with_preset(&crate::step_preset::FAST),
        );
        // half of the stiffness pairs ran at every speed: α up 10 % at the high level
        let results: Vec<MemberResult> = plan
            .members
            .iter()
            .filter(|m| m.change.is_some_and(|c| c.knob == Knob::Stiffness))
            .filter(|m| m.bed.seed % 2 == 1)
            .map(|m| {
                let mut r = crate::reproduce::synthetic::member(
                    m.variant,
                    m.v0_m_per_s,
                    m.bed.seed,
                    m.impact_offset_m,
                    m.dt_s,
                );
                r.member = m.clone();
                let high = m.change.unwrap().value == Knob::Stiffness.levels()[1];
                r.summary.accel_over_g_parabola = if high { 0.66 } else { 0.6 };
                r
            })
            .collect();
        let summary = summarize_sensitivity(&plan, &results, Provenance::default());
        let stiffness: Vec<&KnobEffect> = summary
            .effects
            .iter()
            .filter(|e| e.knob == Knob::Stiffness)
            .collect();
        assert_eq!(stiffness.len(), 3, "238 cm/s and the two other speeds");
        for e in stiffness {
            assert_eq!(e.planned_pairs, 20, "{} cm/s", e.v0_cm_per_s);
            assert!(
                e.pairs > 0 && e.pairs < 20,
                "{} cm/s: {} pairs ran",
                e.v0_cm_per_s,
                e.pairs
            );
        }
    }

    /// A knob with no effect at all (both levels read the same α in every pair: a zero
    /// change with a zero SE) is not resolved.
    #[test]
    fn no_effect_is_not_resolved() {
        let flat: Vec<RunReading> = readings(Knob::Stiffness, 0.3, [0.84; 2])
            .into_iter()
            .map(|r| RunReading {
                alpha_s_per_cm: 0.0045,
                ..r
            })
            .collect();
        let (effects, _) = effects(&[(Knob::Stiffness, V238)], &flat);
        let s = &effects[0];
        assert_eq!((s.log_ratio, s.log_ratio_se), (0.0, 0.0));
        assert!(!s.resolved && !s.resolved_bonferroni);
    }

    /// A member's reading: α = (A/g)/(100 v₀) in s/cm, and the member's own coordinates.
    #[test]
    fn a_reading_is_alpha_per_centimetre_per_second() {
        let mut r = crate::reproduce::synthetic::member(
            crate::reproduce::variant::Variant::Baseline,
            2.38,
            3,
            0.01,
            1e-6,
        );
        r.member.change = Some(ModelChange {
            knob: Knob::GrainFriction,
            value: 0.5,
        });
        r.summary.accel_over_g_parabola = 0.0119;
        let reading = RunReading::of(&r).unwrap();
        assert!((reading.alpha_s_per_cm - 0.0119 / 238.0).abs() < 1e-18);
        assert_eq!(
            (reading.seed, reading.offset_m, reading.v0_m_per_s),
            (3, 0.01, 2.38)
        );
        r.member.change = None;
        assert!(RunReading::of(&r).is_none());
    }

    #[test]
    fn a_change_of_law_has_a_change_but_no_elasticity() {
        let (effects, _) = effects(
            &[(Knob::CundallStrackDrop, V238), (Knob::Stiffness, V112)],
            &readings(Knob::CundallStrackDrop, 0.5, [0.84; 2]),
        );
        assert_eq!(effects.len(), 1, "a knob without runs is left out");
        let s = &effects[0];
        assert!(s.elasticity.is_nan() && s.factor_for_pc04.is_nan());
        assert_eq!(s.pairs, 20);
        let expected = (9.0f64 / 7.0).sqrt() - 1.0;
        assert!(
            (s.alpha_change - expected).abs() < 1e-12,
            "{}",
            s.alpha_change
        );
    }

    /// Bonferroni over three effects: each at t of 1 − 0.05/(2·3) with 19 dof, 2.625 106
    /// (mpmath's inverse of the regularised incomplete beta; one effect reads 2.093).
    #[test]
    fn bonferroni_divides_the_level_by_the_comparisons() {
        let mut all = readings(Knob::Stiffness, 0.3, [0.84; 2]);
        all.extend(readings_at(Knob::Stiffness, V112));
        all.extend(readings(Knob::GrainFriction, 0.1, [0.84; 2]));
        let keys = [
            (Knob::Stiffness, V238),
            (Knob::Stiffness, V112),
            (Knob::GrainFriction, V238),
        ];
        let (effects, critical_t) = effects(&keys, &all);
        assert_eq!(effects.len(), 3);
        assert!((critical_t - 2.625_105_913).abs() < 1e-6, "{critical_t}");
    }

    /// Runs pair by bed seed and impact abscissa: a factor that depends on the abscissa and
    /// multiplies both levels cancels in every pair (the first test's elasticity and SE, to
    /// round-off); pairing on the seed alone would not cancel it.
    #[test]
    fn pairs_match_on_seed_and_abscissa() {
        let e = 0.3;
        let tilted: Vec<RunReading> = readings(Knob::Stiffness, e, [0.84; 2])
            .into_iter()
            .map(|r| RunReading {
                alpha_s_per_cm: r.alpha_s_per_cm * (1.0 + 5.0 * r.offset_m),
                ..r
            })
            .collect();
        let (effects, _) = effects(&[(Knob::Stiffness, V238)], &tilted);
        let s = &effects[0];
        assert_eq!(s.pairs, 20);
        assert!((s.elasticity - e).abs() < 1e-12, "{}", s.elasticity);
        let se = 0.01 * (20.0f64 / 19.0).sqrt() / 20f64.sqrt();
        assert!((s.log_ratio_se - se).abs() < 1e-12, "{}", s.log_ratio_se);
    }

    /// The bed width's parameter is the measured width over PC04's 225 d₁ (1/√2 and √2 for
    /// beds of 159.1 and 318.2 d₁), and its elasticity is read against it.
    #[test]
    fn the_bed_width_reads_its_width_over_pc04s() {
        let e = 0.2;
        let widths: Vec<RunReading> = readings(Knob::BedWidth, e, [0.84; 2])
            .into_iter()
            .map(|r| RunReading {
                width_d1: PC04_WIDTH_D1 * r.change.value,
                ..r
            })
            .collect();
        let (effects, _) = effects(&[(Knob::BedWidth, V238)], &widths);
        let s = &effects[0];
        let rel = [
            s.levels[0].relative_parameter,
            s.levels[1].relative_parameter,
        ];
        assert!(
            (rel[0] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12,
            "{rel:?}"
        );
        assert!((rel[1] - std::f64::consts::SQRT_2).abs() < 1e-12, "{rel:?}");
        assert!((s.elasticity - e).abs() < 1e-12, "{}", s.elasticity);
    }
}

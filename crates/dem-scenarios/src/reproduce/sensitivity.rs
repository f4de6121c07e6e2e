//! What could move α (issue 16, item 2): a campaign of paired runs in which one knob of the
//! model or the bed changes at a time.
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

use dem_core::law::{CundallStrackLaw, NormalDamping, Pc04Law, WallSplitLaw};

use crate::reproduce::ensemble::Stat;
use crate::reproduce::member::MemberResult;
use crate::reproduce::plan::{BedSpec, Member, Plan, PlanSizes, Variant, V112, V238};

/// `PlanSizes::mode` of a sensitivity campaign.
pub const MODE: &str = "sensitivity";

/// Relaxation of the bed at the drop's stiffness before the launch, s, for the stiffness
/// knob's runs (both levels): a bed settled at k₀ carries the overlaps of k₀.
pub const STIFFNESS_RELAX_S: f64 = 0.05;

/// Coulomb coefficient during the preparation of the loose bed (with a Cundall–Strack spring
/// k_t = 2k/7, relaxed under the same law): φ ≈ 0.814 against 0.840 for the spec's bed.
pub const LOOSE_PREPARATION_FRICTION: f64 = 1.0;

/// One thing the sensitivity study changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Knob {
    /// Normal stiffness k (grain–grain, grain–wall, projectile).
    Stiffness,
    /// Normal damping rate γ_n.
    NormalDampingRate,
    /// Tangential damping rate γ_s.
    TangentialDampingRate,
    /// Coulomb coefficient μ between particles (grains and projectile).
    GrainFriction,
    /// Coulomb coefficient μ between particles and the walls.
    WallFriction,
    /// The projectile's mass (same diameter).
    ProjectileMass,
    /// The bed's width at the same height (a scaled bed).
    BedWidth,
    /// The drop under PC04's law with a Cundall–Strack tangential spring (static friction);
    /// level: k_t / k (0: PC04's law, the reference).
    CundallStrackDrop,
    /// A looser bed (level: the preparation's μ with a tangential spring, relaxed under it;
    /// 0: the spec's bed, the reference); the drop under PC04's law.
    LooseBed,
}

impl Knob {
    /// Every knob, in plan order.
    pub const ALL: [Knob; 9] = [
        Knob::Stiffness,
        Knob::NormalDampingRate,
        Knob::TangentialDampingRate,
        Knob::GrainFriction,
        Knob::WallFriction,
        Knob::ProjectileMass,
        Knob::BedWidth,
        Knob::CundallStrackDrop,
        Knob::LooseBed,
    ];

    /// Short name, used in member ids.
    pub fn name(self) -> &'static str {
        match self {
            Knob::Stiffness => "k",
            Knob::NormalDampingRate => "gamma-n",
            Knob::TangentialDampingRate => "gamma-s",
            Knob::GrainFriction => "mu-grains",
            Knob::WallFriction => "mu-walls",
            Knob::ProjectileMass => "mass",
            Knob::BedWidth => "width",
            Knob::CundallStrackDrop => "cs-drop",
            Knob::LooseBed => "loose-bed",
        }
    }

    /// What the knob's parameter is, with the spec's value.
    pub fn parameter(self) -> &'static str {
        match self {
            Knob::Stiffness => "normal stiffness k (3.2e3 N/m)",
            Knob::NormalDampingRate => "normal damping rate gamma_n (1e4 1/s)",
            Knob::TangentialDampingRate => "tangential damping rate gamma_s (8e3 1/s)",
            Knob::GrainFriction => "grain-grain (and grain-projectile) friction mu (0.28)",
            Knob::WallFriction => "grain-wall friction mu (0.28)",
            Knob::ProjectileMass => "projectile mass M (32.2 g)",
            Knob::BedWidth => "bed width W (225 d1, at the same 72 d1 height)",
            Knob::CundallStrackDrop => "tangential law of the drop: PC04 viscous -> Cundall-Strack spring k_t = 2k/7",
            Knob::LooseBed => "bulk packing fraction phi (0.840): bed prepared with a spring and mu = 1, relaxed under it",
        }
    }

    /// The two levels: a scale knob's factors on its parameter (log-symmetric), a switch
    /// knob's reference level then its changed level.
    pub fn levels(self) -> [f64; 2] {
        match self {
            Knob::BedWidth => [std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::SQRT_2],
            Knob::CundallStrackDrop => [0.0, dem_core::law::DEFAULT_TANGENTIAL_STIFFNESS_RATIO],
            Knob::LooseBed => [0.0, LOOSE_PREPARATION_FRICTION],
            _ => [0.5, 2.0],
        }
    }

    /// Whether the first level is the reference (the spec's model) rather than p₀/f.
    pub fn is_switch(self) -> bool {
        matches!(self, Knob::CundallStrackDrop | Knob::LooseBed)
    }

    /// Bed seeds of the knob's runs: the scale knobs on seeds 1–4 (the beds of the
    /// reproduction's two-sided block; the width knob on wider and narrower beds of the same
    /// seeds), each switch knob on four seeds of its own.
    pub fn seeds(self) -> std::ops::RangeInclusive<u64> {
        match self {
            Knob::CundallStrackDrop => 17..=20,
            Knob::LooseBed => 21..=24,
            _ => 1..=4,
        }
    }
}

/// What one sensitivity member changes: `knob` at `value` (see [`Knob::levels`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelChange {
    /// The knob.
    pub knob: Knob,
    /// Its level: a factor on the parameter for scale knobs, k_t/k for
    /// [`Knob::CundallStrackDrop`], the preparation's μ for [`Knob::LooseBed`] (0 for a
    /// switch knob's reference).
    pub value: f64,
}

impl ModelChange {
    /// The bed of a run of this change on the spec's bed `base` (same seed).
    pub fn bed(&self, base: BedSpec) -> BedSpec {
        match self.knob {
            Knob::BedWidth => BedSpec {
                // whole diameters: 159 and 318 d1, exactly a factor 2 apart
                width_d1: (base.width_d1 * self.value).round(),
                height_d1: Some(BED_HEIGHT_D1),
                ..base
            },
            Knob::LooseBed if self.value > 0.0 => BedSpec {
                settle_tangential_spring: dem_core::law::DEFAULT_TANGENTIAL_STIFFNESS_RATIO,
                settle_friction: Some(self.value),
                relax_under_settle_law: true,
                ..base
            },
            _ => base,
        }
    }

    /// The law of a drop with this change, from the spec's law `base`.
    pub fn law(&self, base: Pc04Law) -> DropLaw {
        let scaled = |f: fn(&mut Pc04Law) -> &mut f64| {
            let mut law = base;
            *f(&mut law) *= self.value;
            law
        };
        match self.knob {
            Knob::Stiffness => DropLaw::Pc04(scaled(|l| &mut l.stiffness)),
            Knob::NormalDampingRate => DropLaw::Pc04(scaled(|l| &mut l.normal_damping_rate)),
            Knob::TangentialDampingRate => {
                DropLaw::Pc04(scaled(|l| &mut l.tangential_damping_rate))
            }
            Knob::GrainFriction => DropLaw::WallSplit(WallSplitLaw {
                particles: scaled(|l| &mut l.friction),
                walls: base,
            }),
            Knob::WallFriction => DropLaw::WallSplit(WallSplitLaw {
                particles: base,
                walls: scaled(|l| &mut l.friction),
            }),
            Knob::CundallStrackDrop if self.value > 0.0 => {
                DropLaw::CundallStrack(CundallStrackLaw {
                    base,
                    tangential_stiffness_ratio: self.value,
                })
            }
            _ => DropLaw::Pc04(base),
        }
    }
}

/// The spec's bed width, d₁.
const PC04_WIDTH_D1: f64 = 225.0;

/// Height of the width knob's scaled beds, d₁ (the spec's bed is 71.9 d₁ high).
pub const BED_HEIGHT_D1: f64 = 72.0;

/// The law a sensitivity drop runs under (each a monomorphised drop).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DropLaw {
    /// PC04's law, possibly with other parameters.
    Pc04(Pc04Law),
    /// Another friction at the walls than between particles.
    WallSplit(WallSplitLaw<Pc04Law>),
    /// PC04's law with a tangential spring.
    CundallStrack(CundallStrackLaw),
}

/// The members of a sensitivity campaign: at 238 cm/s every knob's two levels on its
/// seeds × `abscissae_variant` abscissae, interleaved round by round (a campaign cut short
/// covers every knob); then each knob of `sensitivity_speed_knobs` at 112 and 400 cm/s.
pub fn plan(sizes: PlanSizes) -> Plan {
    let n_abscissae = sizes.abscissae_variant.unwrap_or(sizes.abscissae_other);
    let offsets = crate::reproduce::plan::offsets(n_abscissae, sizes.abscissa_spacing_m);
    let arms = |knob: Knob, v0: f64| -> Vec<(f64, BedSpec, f64, ModelChange)> {
        let mut runs = Vec::new();
        for seed in knob.seeds() {
            for &x in &offsets {
                for value in knob.levels() {
                    let change = ModelChange { knob, value };
                    let base = BedSpec {
                        seed,
                        width_d1: sizes.width_d1,
                        height_d1: sizes.height_d1,
                        settle_tangential_spring: 0.0,
                        settle_friction: None,
                        relax_under_settle_law: false,
                        preset: sizes.bed_preset.clone(),
                    };
                    runs.push((v0, change.bed(base), x, change));
                }
            }
        }
        runs
    };
    let at_238: Vec<_> = Knob::ALL.iter().map(|&k| arms(k, V238)).collect();
    let rounds = at_238.iter().map(Vec::len).max().unwrap_or(0);
    let mut order = Vec::new();
    for r in 0..rounds {
        order.extend(at_238.iter().filter_map(|a| a.get(r).cloned()));
    }
    for &knob in &sizes.sensitivity_speed_knobs {
        for v0 in [V112, 4.00] {
            order.extend(arms(knob, v0));
        }
    }
    let members = order
        .into_iter()
        .enumerate()
        .map(|(index, (v0, bed, x, change))| Member {
            index,
            id: format!(
                "{index:04}_{}{:.3}_v{:.0}_{}_x{:+.0}mm",
                change.knob.name(),
                change.value,
                v0 * 100.0,
                bed.key(),
                x * 1e3
            ),
            variant: Variant::Baseline,
            v0_m_per_s: v0,
            bed,
            impact_offset_m: x,
            dt_s: sizes.dt_s,
            integrator: sizes.integrator,
            preset: sizes.preset.clone(),
            duration_s: sizes.duration_s,
            normal_damping: NormalDamping::Loading,
            figure_run: false,
            change: Some(change),
            law: None,
        })
        .collect();
    Plan { sizes, members }
}

/// PC04's α, s/cm (Fig. 2b inset).
pub const PC04_ALPHA_S_PER_CM: f64 = 0.0064;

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
    pub provenance: crate::reproduce::table::Provenance,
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
    provenance: crate::reproduce::table::Provenance,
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
    let missing: Vec<String> = plan
        .members
        .iter()
        .filter(|m| !results.iter().any(|r| r.member.id == m.id))
        .map(|m| m.id.clone())
        .collect();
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
    // Bonferroni over every effect reported, each at its own pair count's Student t
    let critical = |pairs: usize| {
        if comparisons > 0 && pairs >= 2 {
            crate::reproduce::equivalence::student_t_quantile(
                1.0 - 0.05 / (2.0 * comparisons as f64),
                (pairs - 1) as f64,
            )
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
    use crate::step_preset::FAST;

    fn plan(speed_knobs: Vec<Knob>) -> Plan {
        Plan::new(
            PlanSizes {
                sensitivity_speed_knobs: speed_knobs,
                ..PlanSizes::sensitivity()
            }
            .with_preset(&FAST),
        )
    }

    #[test]
    fn every_knob_has_two_paired_levels_of_runs_of_its_own() {
        let p = plan(Vec::new());
        assert_eq!(p.members.len(), Knob::ALL.len() * 2 * 20);
        let mut ids: Vec<&str> = p.members.iter().map(|m| m.id.as_str()).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), p.members.len(), "ids are unique");
        for knob in Knob::ALL {
            let [low, high] = knob.levels();
            let level = |v: f64| -> Vec<&Member> {
                p.members
                    .iter()
                    .filter(|m| m.change == Some(ModelChange { knob, value: v }))
                    .collect()
            };
            let (lo, hi) = (level(low), level(high));
            assert_eq!((lo.len(), hi.len()), (20, 20), "{knob:?}");
            for h in &hi {
                assert_eq!(h.v0_m_per_s, V238);
                assert!(knob.seeds().contains(&h.bed.seed));
                assert_eq!(
                    lo.iter()
                        .filter(
                            |l| l.bed.seed == h.bed.seed && l.impact_offset_m == h.impact_offset_m
                        )
                        .count(),
                    1,
                    "{knob:?}: one partner per run"
                );
            }
        }
        // the switch knobs' seeds are theirs alone
        for m in &p.members {
            let knob = m.change.unwrap().knob;
            for other in Knob::ALL.iter().filter(|k| **k != knob && k.is_switch()) {
                assert!(!other.seeds().contains(&m.bed.seed) || !knob.is_switch());
            }
        }
        let widths: Vec<f64> = p
            .members
            .iter()
            .filter(|m| m.change.unwrap().knob == Knob::BedWidth)
            .map(|m| m.bed.width_d1)
            .collect();
        assert!(widths.iter().all(|&w| w == 159.0 || w == 318.0));
        let loose = p
            .members
            .iter()
            .find(|m| {
                m.change
                    == Some(ModelChange {
                        knob: Knob::LooseBed,
                        value: 1.0,
                    })
            })
            .unwrap();
        let config = loose.bed.config();
        assert_eq!(config.settle_friction, Some(LOOSE_PREPARATION_FRICTION));
        assert!(config.relax_under_settle_law && config.settle_tangential_stiffness_ratio > 0.0);
    }

    #[test]
    fn each_knob_changes_its_parameter_and_nothing_else() {
        let base = Pc04Law::paper();
        let change = |knob, value| ModelChange { knob, value }.law(base);
        let DropLaw::Pc04(k) = change(Knob::Stiffness, 2.0) else {
            panic!("stiffness stays a PC04 law")
        };
        assert_eq!(
            k,
            Pc04Law {
                stiffness: 6.4e3,
                ..base
            }
        );
        let DropLaw::Pc04(g) = change(Knob::TangentialDampingRate, 0.5) else {
            panic!()
        };
        assert_eq!(
            g,
            Pc04Law {
                tangential_damping_rate: 4.0e3,
                ..base
            }
        );
        let DropLaw::WallSplit(w) = change(Knob::GrainFriction, 2.0) else {
            panic!("grain friction splits the law")
        };
        assert_eq!((w.particles.friction, w.walls), (0.56, base));
        let DropLaw::WallSplit(w) = change(Knob::WallFriction, 0.5) else {
            panic!()
        };
        assert_eq!((w.particles, w.walls.friction), (base, 0.14));
        assert_eq!(change(Knob::CundallStrackDrop, 0.0), DropLaw::Pc04(base));
        let DropLaw::CundallStrack(cs) = change(Knob::CundallStrackDrop, 2.0 / 7.0) else {
            panic!()
        };
        assert_eq!((cs.base, cs.tangential_stiffness_ratio), (base, 2.0 / 7.0));
        for knob in [Knob::ProjectileMass, Knob::BedWidth, Knob::LooseBed] {
            assert_eq!(
                change(knob, 2.0),
                DropLaw::Pc04(base),
                "{knob:?}: the law is the spec's"
            );
        }
        // the drop: the mass knob scales the projectile's mass only, the stiffness knob relaxes
        let p = plan(Vec::new());
        let member = |knob, value| {
            p.members
                .iter()
                .find(|m| m.change == Some(ModelChange { knob, value }))
                .unwrap()
        };
        let heavy = crate::reproduce::member::drop_config(member(Knob::ProjectileMass, 2.0), 1.0);
        assert_eq!(heavy.projectile.mass, 2.0 * crate::grains::PROJECTILE.mass);
        assert_eq!(
            heavy.projectile.diameter,
            crate::grains::PROJECTILE.diameter
        );
        assert_eq!(heavy.relax_s, 0.0);
        let stiff = crate::reproduce::member::drop_config(member(Knob::Stiffness, 0.5), 1.0);
        assert_eq!(stiff.relax_s, STIFFNESS_RELAX_S);
        assert_eq!(stiff.projectile, crate::grains::PROJECTILE);
    }

    #[test]
    fn speed_knobs_append_to_the_plan_it_extends() {
        let old = plan(Vec::new());
        let new = plan(vec![Knob::Stiffness, Knob::ProjectileMass]);
        assert!(new.sizes.extends(&old.sizes));
        assert!(!old.sizes.extends(&new.sizes));
        assert_eq!(new.members.len(), old.members.len() + 2 * 2 * 2 * 20);
        assert_eq!(new.members[..old.members.len()], old.members[..]);
        let extra = &new.members[old.members.len()..];
        assert!(extra.iter().all(|m| m.v0_m_per_s != V238));
    }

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
        // factor to PC04: 0.0064 = α(p0) f^e with α(p0) the levels' geometric mean
        let a0 = (s.levels[0].alpha_s_per_cm.mean * s.levels[1].alpha_s_per_cm.mean).sqrt();
        assert!((a0 * s.factor_for_pc04.powf(e) - 0.0064).abs() < 1e-12);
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
}

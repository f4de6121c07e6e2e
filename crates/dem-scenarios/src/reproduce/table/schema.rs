//! The whole `summary.json` of a reproduction campaign: its types, in the declaration order
//! the file is written in.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::reproduce::ensemble::{DecelerationChange, DecelerationProfile, KatsuragiDurian};
use crate::reproduce::pc04::PC04_ALPHA_S_PER_CM;
use crate::reproduce::provenance::Provenance;
use crate::stats::line::LineFit;
use crate::stats::summary::Stat;

/// One row of the P1–P9 table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// "P1" … "P9".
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
    /// Mean over the same pairs of z_f,variant/z_f,baseline − 1 (0 for the baseline itself;
    /// NaN without pairs).
    #[serde(default = "f64_nan", deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub paired_depth_change_vs_baseline: f64,
    /// Its standard error over the pairs (NaN below two pairs).
    #[serde(default = "f64_nan", deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub paired_depth_change_err: f64,
    /// Ensemble means at 238 cm/s.
    pub accel_over_g: Stat,
    /// Final depth, m.
    pub depth_final_m: Stat,
    /// Stopping time, s.
    pub t_stop_s: Stat,
    /// Bulk area fraction φ of the variant's beds (one value per distinct bed).
    pub bed_area_fraction: Stat,
}

/// How α moves with one parameter, read off a variant's paired change: the elasticity d ln α / d ln p between the baseline and the variant.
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
    /// Bootstrap resamples in which the likelihood, breakpoint and inflection F* were not
    /// found, of [`F_STAR_RESAMPLES`](crate::reproduce::ensemble::F_STAR_RESAMPLES): the SDs
    /// are over the others (conditional on finding F*; none above half failed).
    #[serde(default)]
    pub f_star_resamples_failed: [usize; 3],
    /// Katsuragi–Durian constants of the ensemble-mean trajectory.
    pub katsuragi_durian: Option<KatsuragiDurian>,
    /// The deceleration's change between the halves of the window (P9).
    #[serde(default)]
    pub deceleration: Option<DecelerationChange>,
    /// The deceleration's course over the window, with the three models P9 reports.
    #[serde(default)]
    pub deceleration_profile: Option<DecelerationProfile>,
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
    /// The plan's mode ([`PlanSizes::mode`](crate::reproduce::plan::PlanSizes::mode)).
    pub mode: String,
    /// P1–P9.
    pub rows: Vec<Row>,
    /// α both ways.
    pub alpha: AlphaTable,
    /// The variant study at 238 cm/s (baseline first).
    pub variants: Vec<VariantRow>,
    /// α's elasticity to each variant's parameter, where it has one (not the damping
    /// reading); default: none.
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

/// NaN, the default of a number an older summary does not carry.
fn f64_nan() -> f64 {
    f64::NAN
}

#[cfg(test)]
mod tests {
    use super::*;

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
}

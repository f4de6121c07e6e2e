//! The variant study at 238 cm/s (α of each variant, unpaired and paired with the baseline),
//! the elasticities read off it, and the baseline's bed beside PC04's.

use crate::reproduce::pc04::{PC04_AREA_FRACTION, PC04_HEIGHT_D1, V238};
use crate::reproduce::result::MemberResult;
use crate::reproduce::table::context::{
    accel_over_g, bed_phi, cm, depth_final, distinct_beds, paired_vs_baseline, variant_beds,
    Context,
};
use crate::reproduce::table::schema::{BedTable, Elasticity, VariantRow};
use crate::reproduce::variant::Variant;
use crate::stats::summary::Stat;

/// The baseline's α at 238 cm/s, (A/g)/v₀ in s/cm (NaN without that ensemble).
pub(super) fn baseline_alpha(cx: &Context) -> f64 {
    cx.at(Variant::Baseline, V238)
        .map_or(f64::NAN, |g| g.accel_over_g.mean / cm(V238))
}

/// One row per variant that ran at 238 cm/s, baseline first; `base_alpha` is
/// [`baseline_alpha`].
pub(super) fn variant_rows(cx: &Context, base_alpha: f64) -> Vec<VariantRow> {
    let results = cx.results;
    Variant::ALL
        .iter()
        .filter_map(|&v| cx.at(v, V238).map(|g| (v, g)))
        .map(|(v, g)| {
            let a = g.accel_over_g.mean / cm(V238);
            let paired = paired_vs_baseline(results, v, accel_over_g);
            let depth = paired_vs_baseline(results, v, depth_final);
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
                paired_depth_change_vs_baseline: depth.mean,
                paired_depth_change_err: depth.sem(),
                accel_over_g: g.accel_over_g,
                depth_final_m: g.depth_final_m,
                t_stop_s: g.t_stop_s,
                bed_area_fraction: variant_beds(results, v, bed_phi),
            }
        })
        .collect()
}

/// α's elasticity to the parameter each variant row changes, where it has one: the bed's
/// measured height and packing, the step (not the damping reading).
pub(super) fn elasticities(
    cx: &Context,
    variants: &[VariantRow],
    base_alpha: f64,
) -> Vec<Elasticity> {
    let results = cx.results;
    let bed_mean = |v: Variant, f: fn(&MemberResult) -> f64| variant_beds(results, v, f).mean;
    let height = |r: &MemberResult| r.bed.height_over_d1;
    variants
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
        .collect()
}

/// The baseline's distinct beds (height, packing, grains) beside PC04's.
pub(super) fn bed_table(cx: &Context) -> BedTable {
    let beds = distinct_beds(
        cx.results
            .iter()
            .filter(|r| r.member.variant == Variant::Baseline),
    );
    BedTable {
        height_d1: Stat::of(beds.iter().map(|r| r.bed.height_over_d1)),
        area_fraction_bulk: Stat::of(beds.iter().map(|r| r.bed.area_fraction_bulk)),
        grains: beds.first().map_or(0, |r| r.bed.grains),
        pc04_height_d1: PC04_HEIGHT_D1,
        pc04_area_fraction: PC04_AREA_FRACTION,
    }
}

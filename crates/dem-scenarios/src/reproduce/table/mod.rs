//! The reproduction's table (`summary.json`): P1–P9 of [physics §6](dem_core::physics) with
//! PC04's value, ours, its uncertainty, the band and the verdict; α both ways; the variant
//! study; the bed beside PC04's. Everything that may differ between two runs of one campaign
//! sits in `provenance`.
//!
//! [`summarize_campaign`] only calls the parts in order: the [`schema`] of the file, the
//! context every row reads, α both ways, the per-speed rows, one function per P-row
//! (criteria) and the variant rows, elasticities and bed table (variants).

mod alpha;
mod context;
mod criteria;
#[cfg(test)]
mod rows_tests;
pub mod schema;
mod speeds;
mod variants;

use crate::reproduce::campaign_dir::missing_ids;
use crate::reproduce::ensemble::groups;
use crate::reproduce::pc04::{V112, V238};
use crate::reproduce::plan::Plan;
use crate::reproduce::result::MemberResult;
use crate::reproduce::variant::Variant;

pub use crate::reproduce::provenance::{CampaignRun, Provenance};
pub use schema::{AlphaTable, BedTable, Elasticity, ReproduceSummary, Row, SpeedRow, VariantRow};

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
    let all = groups(&used);
    let cx = context::Context::new(&used, &all);
    let (alpha, speeds_fitted) = alpha::alpha_table(&cx.base);
    let speeds = speeds::speed_rows(&cx.base);
    let (g112, g238) = (
        cx.at(Variant::Baseline, V112),
        cx.at(Variant::Baseline, V238),
    );
    let rows = vec![
        criteria::p1_alpha(&alpha, speeds_fitted, &cx.base),
        criteria::p2_stopping_time(&cx.base),
        criteria::p3_depth_proportional(&cx.base),
        criteria::p4_psd_exponent(g238),
        criteria::p5_mean_force(g238),
        criteria::p6_stationary_pdf(g112, g238),
        criteria::p7_f_star_slope(&speeds),
        criteria::p8_dt_independence(cx.results, plan.sizes.dt_s),
        criteria::p9_constant_deceleration(&cx.base),
    ];
    let base_alpha = variants::baseline_alpha(&cx);
    let variant_rows = variants::variant_rows(&cx, base_alpha);
    let elasticities = variants::elasticities(&cx, &variant_rows, base_alpha);
    ReproduceSummary {
        mode: plan.sizes.mode.clone(),
        rows,
        alpha,
        variants: variant_rows,
        elasticities,
        ensemble_runs: speeds::ensemble_runs(&cx.base),
        katsuragi_durian_spread: speeds::katsuragi_durian_spread(&speeds),
        speeds,
        bed: variants::bed_table(&cx),
        members_planned: plan.members.len(),
        members_done: finished.len(),
        missing: missing_ids(plan, finished),
        provenance,
    }
}

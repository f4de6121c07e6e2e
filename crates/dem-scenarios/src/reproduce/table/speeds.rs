//! The baseline's per-speed numbers (Fig. 2 inset, Fig. 5 inset, P2, P3, P7), the
//! Katsuragi–Durian spread over the speeds, and the runs per speed.

use std::collections::BTreeMap;

use crate::reproduce::ensemble::{katsuragi_durian, Group, KatsuragiDurian};
use crate::reproduce::pc04::GRAVITY_M_PER_S2;
use crate::reproduce::table::context::cm;
use crate::reproduce::table::schema::SpeedRow;
use crate::stats::summary::Stat;

/// One row per baseline ensemble of `base`, in scan order.
pub(super) fn speed_rows(base: &[&Group]) -> Vec<SpeedRow> {
    base.iter()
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
                f_star_resamples_failed: [
                    g.f_star_errors.likelihood_failed,
                    g.f_star_errors.breakpoint_failed,
                    g.f_star_errors.inflection_failed,
                ],
                katsuragi_durian: katsuragi_durian(g, GRAVITY_M_PER_S2),
                deceleration: g.deceleration.clone(),
                deceleration_profile: g.deceleration_profile.clone(),
            }
        })
        .collect()
}

/// The relative spread (σ/|mean|) of the Katsuragi–Durian d and κ over the speeds that have
/// a fit.
pub(super) fn katsuragi_durian_spread(speeds: &[SpeedRow]) -> [f64; 2] {
    let kd: Vec<KatsuragiDurian> = speeds.iter().filter_map(|s| s.katsuragi_durian).collect();
    let cv = |f: &dyn Fn(&KatsuragiDurian) -> f64| {
        let s = Stat::of(kd.iter().map(f));
        s.std / s.mean.abs()
    };
    [cv(&|k| k.drag_length_m), cv(&|k| k.kappa_n_per_m)]
}

/// The baseline's runs per speed, keyed by v₀ in cm/s ("112": 50).
pub(super) fn ensemble_runs(base: &[&Group]) -> BTreeMap<String, usize> {
    base.iter()
        .map(|g| (format!("{:.0}", cm(g.v0_m_per_s)), g.runs))
        .collect()
}

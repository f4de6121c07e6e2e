//! Hand-built members for the statistics' tests: a [`MemberResult`] whose every reading is set
//! by the test, with no drop behind it.

use crate::reproduce::result::{ForceCounts, MemberResult};
use crate::reproduce::variant::Variant;

/// A member of `variant` at `v0` (m/s) on the PC04 bed of `seed`, dropped at `offset_m`, at
/// step `dt_s`: A/g 0.6, t_stop 0.2 s, z_f 0.1 m, PSD exponent 2, ⟨F_y⟩ 0.7 N, no P(F) counts.
/// Tests overwrite what they read.
pub(crate) fn member(
    variant: Variant,
    v0: f64,
    seed: u64,
    offset_m: f64,
    dt_s: f64,
) -> MemberResult {
    let id = format!(
        "{}_v{:.0}_seed{seed}_x{offset_m}",
        variant.name(),
        v0 * 100.0
    );
    let json = serde_json::json!({
        "member": {
            "index": 0, "id": id, "variant": variant, "v0_m_per_s": v0,
            "bed": {"seed": seed, "width_d1": 225.0, "height_d1": null,
                    "settle_tangential_spring": 0.0},
            "impact_offset_m": offset_m, "dt_s": dt_s, "integrator": "HalfStepVelocity",
            "duration_s": 0.25, "normal_damping": "Loading", "figure_run": false
        },
        "summary": {
            "v0_m_per_s": v0, "v_impact_m_per_s": v0, "launch_relative_error": 0.0,
            "accel_over_g_parabola": 0.6, "accel_over_g_linear": 0.6,
            "mean_accel_over_g": 0.55, "pc04_accel_over_g": 0.64 * v0,
            "t_stop_s": 0.2, "depth_final_m": 0.1, "depth_max_m": 0.1,
            "depth_at_0p1s_m": 0.08, "kinematics": null, "kinematics_error": null,
            "surface": {"half_bulk_m": 0.33, "column_top_m": 0.33, "bulk_area_fraction": 0.84},
            "impact_x_m": 0.33 + offset_m, "max_overlap_ratio": 0.08, "peak_force_n": 2.0,
            "mean_force_fig4_window_n": 0.7,
            "psd_fits": [{"exponent": 2.0, "f_min_hz": 50.0, "f_max_hz": 2000.0, "bins_used": 14}],
            "force_pdfs": [], "pdf_ks_p_value_t2_t3": null, "wall_time_s": 1.0,
            "particle_steps_per_s": 1e7, "particles": 15001, "threads": 1,
            "neighbor_rebuilds": 0, "sleep": null, "sleeping_grains_final": 0,
            "dt_s": dt_s, "integrator": "HalfStepVelocity", "law": "PC04", "status": "completed",
            "warnings": []
        },
        "bed": {"height_over_d1": 72.0, "area_fraction_bulk": 0.84, "grains": 15000},
        "series": {"t_s": [], "depth_m": [], "velocity_m_per_s": [], "force_y_n": []},
        "spectrum": null, "force_counts": [], "figure": null
    });
    serde_json::from_value(json).expect("a synthetic member")
}

/// `r` with P(F) counts `counts` at each of the times `t_s`.
pub(crate) fn with_counts(mut r: MemberResult, t_s: &[f64], counts: &[Vec<u64>]) -> MemberResult {
    r.force_counts = t_s
        .iter()
        .zip(counts)
        .map(|(&t, c)| ForceCounts {
            t_s: t,
            counts: c.clone(),
        })
        .collect();
    r
}

/// `r` with its 0.5 ms series (bin centres 0.25 ms, 0.75 ms, … up to 0.25 s) read from
/// `depth_and_speed(t)` = (z in m, downward v in m/s).
pub(crate) fn with_series(
    mut r: MemberResult,
    depth_and_speed: impl Fn(f64) -> (f64, f64),
) -> MemberResult {
    let t: Vec<f64> = (0..500).map(|k| 0.000_25 + 0.000_5 * k as f64).collect();
    let (z, v): (Vec<f64>, Vec<f64>) = t.iter().map(|&t| depth_and_speed(t)).unzip();
    r.series.force_y_n = vec![0.0; t.len()];
    r.series.t_s = t;
    r.series.depth_m = z;
    r.series.velocity_m_per_s = v;
    r
}

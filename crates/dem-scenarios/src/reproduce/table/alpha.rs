//! α both ways over the baseline's v₀ scan: A/g of the penetration-window parabola and the
//! mean deceleration over the whole stop, each a line through the origin against v₀ (cm/s).

use crate::reproduce::ensemble::Group;
use crate::reproduce::pc04::PC04_ALPHA_S_PER_CM;
use crate::reproduce::table::context::cm;
use crate::reproduce::table::schema::AlphaTable;
use crate::stats::line::{line_fit, origin_fit};
use crate::stats::summary::Stat;

/// The speeds (cm/s), values and their SEs of the speeds where `values` is finite.
fn usable(v_cm: &[f64], values: &[f64], sem: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let idx: Vec<usize> = (0..values.len())
        .filter(|&k| values[k].is_finite())
        .collect();
    (
        idx.iter().map(|&k| v_cm[k]).collect(),
        idx.iter().map(|&k| values[k]).collect(),
        idx.iter().map(|&k| sem[k]).collect(),
    )
}

/// The line through the origin of (x, y ± sem) and its error; NaN without a point.
fn through_origin(x: &[f64], y: &[f64], sem: &[f64]) -> (f64, f64) {
    if x.is_empty() {
        (f64::NAN, f64::NAN)
    } else {
        origin_fit(x, y, sem)
    }
}

/// α both ways over the baseline ensembles `base` (one per speed), and how many speeds the
/// penetration-window α is fitted over.
pub(super) fn alpha_table(base: &[&Group]) -> (AlphaTable, usize) {
    let v_cm: Vec<f64> = base.iter().map(|g| cm(g.v0_m_per_s)).collect();
    let pick = |f: &dyn Fn(&Group) -> Stat| -> (Vec<f64>, Vec<f64>) {
        base.iter().map(|g| (f(g).mean, f(g).sem())).unzip()
    };
    let (a_pen, a_pen_sem) = pick(&|g| g.accel_over_g);
    let (a_stop, a_stop_sem) = pick(&|g| g.mean_accel_over_g);
    let (xp, yp, sem_p) = usable(&v_cm, &a_pen, &a_pen_sem);
    let (alpha_p, alpha_p_err) = through_origin(&xp, &yp, &sem_p);
    let (xs, ys, sem_s) = usable(&v_cm, &a_stop, &a_stop_sem);
    let (alpha_s, alpha_s_err) = through_origin(&xs, &ys, &sem_s);
    let alpha = AlphaTable {
        penetration_window_s_per_cm: alpha_p,
        penetration_window_s_per_cm_err: alpha_p_err,
        penetration_window_free_intercept: line_fit(&xp, &yp),
        whole_stop_s_per_cm: alpha_s,
        whole_stop_s_per_cm_err: alpha_s_err,
        pc04_s_per_cm: PC04_ALPHA_S_PER_CM,
    };
    (alpha, xp.len())
}

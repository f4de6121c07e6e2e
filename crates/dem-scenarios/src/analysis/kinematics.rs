//! Deceleration, stopping time and depth of the projectile ([physics §5.1–5.2](dem_core::physics)).

use serde::{Deserialize, Serialize};

use super::fits::polyfit;
use crate::error::ScenarioError;

/// Start of the penetration window, s (PC04: impact regime is t < 0.02 s).
pub const PENETRATION_START_S: f64 = 0.02;
/// End of the penetration window, s.
pub const PENETRATION_END_S: f64 = 0.15;
/// The window ends at least this long before t_stop, s.
pub const STOP_MARGIN_S: f64 = 5e-3;
/// t_stop is the first time after this with v ≤ 0.05 v₀, s.
pub const STOP_SEARCH_FROM_S: f64 = 0.01;
/// v ≤ this fraction of v₀ counts as stopped.
pub const STOP_FRACTION: f64 = 0.05;

/// Kinematic summary of one drop.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DropKinematics {
    /// v₀, m/s (speed at first contact).
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub v0_m_per_s: f64,
    /// A/g from a parabola fitted to z(t) over the penetration window.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub accel_over_g_parabola: f64,
    /// A/g from a line fitted to v(t) over the same window.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub accel_over_g_linear: f64,
    /// Mean deceleration over the whole stop, v₀/(t_stop g).
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub mean_accel_over_g: f64,
    /// Stopping time (first t > 0.01 s with v ≤ 0.05 v₀), s; `None` if it never stopped.
    pub t_stop_s: Option<f64>,
    /// Fit window used, s.
    pub window_s: [f64; 2],
    /// R² of the parabola fit.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub parabola_r_squared: f64,
    /// Depth at the last sample, m.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub depth_final_m: f64,
    /// Largest depth, m.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub depth_max_m: f64,
    /// Depth at t = 0.1 s, m (`None` if the record is shorter).
    pub depth_at_0p1s_m: Option<f64>,
}

/// End of the penetration-window fit ([physics §5.2](dem_core::physics)): min(0.15 s, t_stop − 5 ms), or 0.15 s when
/// the projectile did not stop (`None`).
pub fn penetration_window_end(t_stop_s: Option<f64>) -> f64 {
    t_stop_s.map_or(PENETRATION_END_S, |s| {
        PENETRATION_END_S.min(s - STOP_MARGIN_S)
    })
}

/// Computes [`DropKinematics`] from samples of time t (s, 0 at first contact), depth z (m,
/// positive down) and downward speed v (m/s). `g` is the gravity magnitude (m/s²).
pub fn drop_kinematics(
    t: &[f64],
    z: &[f64],
    v: &[f64],
    v0: f64,
    g: f64,
) -> Result<DropKinematics, ScenarioError> {
    if t.len() != z.len() || t.len() != v.len() || t.is_empty() {
        return Err(ScenarioError::Analysis(
            "t, z, v must be non-empty and of equal length".into(),
        ));
    }
    let t_stop = t
        .iter()
        .zip(v)
        .find(|(&ti, &vi)| ti > STOP_SEARCH_FROM_S && vi <= STOP_FRACTION * v0)
        .map(|(&ti, _)| ti);
    let end = penetration_window_end(t_stop);
    let window = [PENETRATION_START_S, end];
    let idx: Vec<usize> = (0..t.len())
        .filter(|&k| t[k] >= window[0] && t[k] <= window[1])
        .collect();
    if idx.len() < 10 {
        return Err(ScenarioError::Analysis(format!(
            "penetration window [{:.4}, {:.4}] s holds only {} samples (stopped too early or record too short)",
            window[0],
            window[1],
            idx.len()
        )));
    }
    let tw: Vec<f64> = idx.iter().map(|&k| t[k]).collect();
    let zw: Vec<f64> = idx.iter().map(|&k| z[k]).collect();
    let vw: Vec<f64> = idx.iter().map(|&k| v[k]).collect();
    let parabola = polyfit(&tw, &zw, 2)?;
    let line = polyfit(&tw, &vw, 1)?;
    let at = |time: f64| t.iter().position(|&ti| ti >= time - 1e-12).map(|k| z[k]);
    Ok(DropKinematics {
        v0_m_per_s: v0,
        accel_over_g_parabola: -2.0 * parabola.coefficients[2] / g,
        accel_over_g_linear: -line.coefficients[1] / g,
        mean_accel_over_g: t_stop.map_or(f64::NAN, |s| v0 / (s * g)),
        t_stop_s: t_stop,
        window_s: window,
        parabola_r_squared: parabola.r_squared,
        depth_final_m: *z.last().expect("non-empty"),
        depth_max_m: z.iter().copied().fold(f64::MIN, f64::max),
        depth_at_0p1s_m: at(0.1),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_deceleration_is_recovered() {
        // impact phase removes 30 % of v0 in 20 ms, then constant deceleration A = 1.5 g
        let (v0, g, a) = (2.38, 9.81, 1.5 * 9.81);
        let v1 = 0.7 * v0;
        let mut t = vec![];
        let mut z = vec![];
        let mut v = vec![];
        for k in 0..25_000 {
            let tk = k as f64 * 1e-5;
            let (zk, vk) = if tk < 0.02 {
                let dec = (v0 - v1) / 0.02;
                (v0 * tk - 0.5 * dec * tk * tk, v0 - dec * tk)
            } else {
                let z1 = v0 * 0.02 - 0.5 * (v0 - v1) / 0.02 * 0.02 * 0.02;
                let s = tk - 0.02;
                let vk = (v1 - a * s).max(0.0);
                let s_stop = v1 / a;
                let zk = z1
                    + if s < s_stop {
                        v1 * s - 0.5 * a * s * s
                    } else {
                        0.5 * v1 * s_stop
                    };
                (zk, vk)
            };
            t.push(tk);
            z.push(zk);
            v.push(vk);
        }
        let k = drop_kinematics(&t, &z, &v, v0, g).unwrap();
        assert!(
            (k.accel_over_g_parabola - 1.5).abs() < 1e-6,
            "{}",
            k.accel_over_g_parabola
        );
        assert!((k.accel_over_g_linear - 1.5).abs() < 1e-6);
        let t_stop = 0.02 + (v1 - 0.05 * v0) / a;
        assert!((k.t_stop_s.unwrap() - t_stop).abs() < 2e-5);
        assert!((k.mean_accel_over_g - v0 / (t_stop * g)).abs() < 1e-3);
        assert!(drop_kinematics(&t[..500], &z[..500], &v[..500], v0, g).is_err());
    }
}

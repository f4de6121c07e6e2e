//! The Katsuragi–Durian fit of an ensemble-mean trajectory: M dv/dt = M g − M v²/d − κ z.

use serde::{Deserialize, Serialize};

use crate::analysis::fits::weighted_least_squares;
use crate::analysis::kinematics::{penetration_window_end, PENETRATION_START_S};
use crate::grains::PROJECTILE;

/// Katsuragi–Durian fit of one ensemble-mean trajectory: M dv/dt = M g − M v²/d − κ z
/// (z, v positive downward) over the penetration window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct KatsuragiDurian {
    /// Impact speed, m/s.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub v0_m_per_s: f64,
    /// Inertial drag length d, m.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub drag_length_m: f64,
    /// Depth-proportional stiffness κ, N/m.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub kappa_n_per_m: f64,
    /// R² of dv/dt explained by the two terms.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub r_squared: f64,
    /// Window used, s.
    pub window_s: [f64; 2],
}

impl KatsuragiDurian {
    /// Fits the constants to the ensemble-mean trajectory `mean_series` (t in s, z in m,
    /// v in m/s, at 0.5 ms; central differences of v) of impact speed `v0_m_per_s`, over
    /// [0.02 s, min(0.15 s, t_stop − 5 ms)] with `t_stop_s` the ensemble's mean stopping time
    /// (NaN: none); `g` is gravity, m/s².
    pub fn fit(
        v0_m_per_s: f64,
        t_stop_s: f64,
        mean_series: &[Vec<f64>; 3],
        g: f64,
    ) -> Option<Self> {
        let [t, z, v] = mean_series;
        let t_end = penetration_window_end(Some(t_stop_s).filter(|t| t.is_finite()));
        let (mut rows, mut y) = (Vec::new(), Vec::new());
        for k in 1..t.len().saturating_sub(1) {
            if t[k] < PENETRATION_START_S || t[k] > t_end {
                continue;
            }
            let a = (v[k + 1] - v[k - 1]) / (t[k + 1] - t[k - 1]);
            rows.push(vec![v[k] * v[k], z[k]]);
            y.push(g - a);
        }
        if rows.len() < 5 {
            return None;
        }
        let (beta, sse) = weighted_least_squares(&rows, &y, &vec![1.0; y.len()]).ok()?;
        let my = y.iter().sum::<f64>() / y.len() as f64;
        let sst: f64 = y.iter().map(|q| (q - my) * (q - my)).sum();
        Some(KatsuragiDurian {
            v0_m_per_s,
            drag_length_m: 1.0 / beta[0],
            kappa_n_per_m: beta[1] * PROJECTILE.mass,
            r_squared: if sst > 0.0 { 1.0 - sse / sst } else { f64::NAN },
            window_s: [PENETRATION_START_S, t_end],
        })
    }
}

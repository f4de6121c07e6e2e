//! The per-particle body-acceleration field (m/s², added to gravity), kept aligned with the
//! particle store when particles are added or removed.

use nalgebra::Vector2;

use crate::error::DemError;
use crate::params::MAX_GRAVITY;

/// Body acceleration (x, y) per particle, m/s²; both empty when off.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct BodyAcceleration {
    pub xy: [Vec<f64>; 2],
}

impl BodyAcceleration {
    /// The field `ax`, `ay` for `n` particles, validated: one entry per particle, each
    /// component finite with |a| ≤ [`MAX_GRAVITY`].
    pub fn set(&mut self, ax: &[f64], ay: &[f64], n: usize) -> Result<(), DemError> {
        Self::validate(ax, ay, n)?;
        for (dst, src) in self.xy.iter_mut().zip([ax, ay]) {
            dst.clear();
            dst.extend_from_slice(src);
        }
        Ok(())
    }

    /// Checks a field for `n` particles (an empty field, off, is always valid).
    pub fn validate(ax: &[f64], ay: &[f64], n: usize) -> Result<(), DemError> {
        for (field, a) in [("body_acceleration.x", ax), ("body_acceleration.y", ay)] {
            if a.len() != n {
                return Err(DemError::InvalidParameter {
                    field,
                    value: a.len() as f64,
                    allowed: "one entry per particle",
                });
            }
            if let Some(&bad) = a
                .iter()
                .find(|v| !(v.is_finite() && v.abs() <= MAX_GRAVITY))
            {
                return Err(DemError::InvalidParameter {
                    field,
                    value: bad,
                    allowed: "finite, |a| <= 1e6 (m/s^2)",
                });
            }
        }
        Ok(())
    }

    /// The field `f(i)` evaluated for `n` particles.
    pub fn evaluate(n: usize, mut f: impl FnMut(usize) -> Vector2<f64>) -> [Vec<f64>; 2] {
        let (mut ax, mut ay) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for i in 0..n {
            let a = f(i);
            ax.push(a.x);
            ay.push(a.y);
        }
        [ax, ay]
    }

    /// Turns the field off.
    pub fn clear(&mut self) {
        *self = Self::default();
    }

    /// A particle appended to the store gets zero.
    pub fn push_zero(&mut self) {
        for a in &mut self.xy {
            if !a.is_empty() {
                a.push(0.0);
            }
        }
    }

    /// Drops the entries from index `len` on (undoes [`Self::push_zero`]).
    pub fn truncate(&mut self, len: usize) {
        for a in &mut self.xy {
            a.truncate(len);
        }
    }

    /// Keeps the entries of the particles that stay (`removed[i]` false), in order.
    pub fn remove(&mut self, removed: &[bool]) {
        for a in &mut self.xy {
            if !a.is_empty() {
                let mut k = 0;
                a.retain(|_| {
                    k += 1;
                    !removed[k - 1]
                });
            }
        }
    }
}

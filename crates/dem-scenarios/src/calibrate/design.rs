//! The calibration's coordinates and point sets: each varied parameter mapped onto [0, 1]
//! (logarithmically for k and the rates, linearly for the μ's), values snapped to a
//! parameter's grid step, the space-filling start (a maximin Latin hypercube from a fixed
//! seed) and the candidate points (a Halton sequence): both deterministic, so a calibration
//! file gives the same design every time.

use crate::calibrate::config::{CalibrationConfig, Range};
use crate::reproduce::parameter::{Parameter, ParameterValues};

/// The first primes: the Halton bases of up to six coordinates.
const PRIMES: [u64; 6] = [2, 3, 5, 7, 11, 13];
/// The Halton index the candidate points start at (the start's points use 1, 2, …).
const CANDIDATE_OFFSET: u64 = 4099;
/// Seed of the start's Latin hypercubes.
const START_SEED: u64 = 194_301;
/// Latin hypercubes drawn for the start; the one whose closest two points are farthest
/// apart is kept (maximin).
const START_TRIES: usize = 500;

/// A maximin Latin hypercube of `n` points in `d` coordinates: each coordinate's `n` strata
/// filled once (at their centres), the best of [`START_TRIES`] seeded draws.
fn maximin_latin_hypercube(n: usize, d: usize) -> Vec<Vec<f64>> {
    use rand::seq::SliceRandom;
    use rand::SeedableRng;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(START_SEED);
    let mut best: Vec<Vec<f64>> = Vec::new();
    let mut best_gap = f64::NEG_INFINITY;
    for _ in 0..START_TRIES {
        let columns: Vec<Vec<usize>> = (0..d)
            .map(|_| {
                let mut c: Vec<usize> = (0..n).collect();
                c.shuffle(&mut rng);
                c
            })
            .collect();
        let points: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..d)
                    .map(|j| (columns[j][i] as f64 + 0.5) / n as f64)
                    .collect()
            })
            .collect();
        let mut gap = f64::INFINITY;
        for a in 0..n {
            for b in a + 1..n {
                let d2: f64 = points[a]
                    .iter()
                    .zip(&points[b])
                    .map(|(x, y)| (x - y).powi(2))
                    .sum();
                gap = gap.min(d2);
            }
        }
        if gap > best_gap {
            best_gap = gap;
            best = points;
        }
    }
    best
}

/// The radical inverse of `index` in `base`: the `index`-th Halton coordinate.
fn radical_inverse(mut index: u64, base: u64) -> f64 {
    let mut f = 1.0;
    let mut r = 0.0;
    while index > 0 {
        f /= base as f64;
        r += f * (index % base) as f64;
        index /= base;
    }
    r
}

/// The varied parameters and their ranges, in coordinate order: the map between values and
/// unit-cube coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Space {
    /// Each coordinate's parameter and range.
    pub axes: Vec<(Parameter, Range)>,
}

impl Space {
    /// The space of a calibration file.
    pub fn of(config: &CalibrationConfig) -> Self {
        Self {
            axes: config.parameters.iter().map(|(&p, &r)| (p, r)).collect(),
        }
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.axes.len()
    }

    /// The value of coordinate `j` at `u` ∈ [0, 1], snapped to its step.
    pub fn value(&self, j: usize, u: f64) -> f64 {
        let (p, r) = self.axes[j];
        let u = u.clamp(0.0, 1.0);
        let x = if p.log_scale() {
            r.min * (r.max / r.min).powf(u)
        } else {
            r.min + u * (r.max - r.min)
        };
        match r.step {
            Some(s) => (r.min + ((x - r.min) / s).round() * s).min(r.max),
            None => x,
        }
    }

    /// The coordinate of value `x` of axis `j` (outside [0, 1] for a value outside the range).
    pub fn coordinate(&self, j: usize, x: f64) -> f64 {
        let (p, r) = self.axes[j];
        if p.log_scale() {
            (x / r.min).ln() / (r.max / r.min).ln()
        } else {
            (x - r.min) / (r.max - r.min)
        }
    }

    /// The values at `u` (PC04's for the parameters not varied), snapped.
    pub fn values(&self, u: &[f64]) -> ParameterValues {
        let mut v = ParameterValues::paper();
        for (j, &uj) in u.iter().enumerate() {
            *v.get_mut(self.axes[j].0) = self.value(j, uj);
        }
        v
    }

    /// The coordinates of `v`'s varied parameters.
    pub fn coordinates(&self, v: &ParameterValues) -> Vec<f64> {
        (0..self.dim())
            .map(|j| self.coordinate(j, v.get(self.axes[j].0)))
            .collect()
    }

    /// Whether PC04's values of the varied parameters all lie in their ranges.
    pub fn contains_paper(&self) -> bool {
        self.axes
            .iter()
            .all(|(p, r)| r.min <= p.paper_value() && p.paper_value() <= r.max)
    }

    /// The `n` points of the space-filling start, snapped: PC04's values first when they lie
    /// in the ranges, then a maximin Latin hypercube of the rest (then Halton points if
    /// snapping made two of them one).
    pub fn start(&self, n: usize) -> Vec<ParameterValues> {
        let mut out = Vec::new();
        if self.contains_paper() {
            out.push(ParameterValues::paper());
        }
        let rest = n.saturating_sub(out.len());
        for u in maximin_latin_hypercube(rest, self.dim()) {
            let v = self.values(&u);
            if !out.contains(&v) {
                out.push(v);
            }
        }
        let mut index = 1;
        while out.len() < n && index < 1_000_000 {
            let v = self.values(&self.halton(index));
            if !out.contains(&v) {
                out.push(v);
            }
            index += 1;
        }
        out
    }

    /// `n` candidate points (coordinates after snapping), where the design and the posterior
    /// are evaluated.
    pub fn candidates(&self, n: usize) -> Vec<Vec<f64>> {
        (0..n as u64)
            .map(|k| self.coordinates(&self.values(&self.halton(CANDIDATE_OFFSET + k))))
            .collect()
    }

    fn halton(&self, index: u64) -> Vec<f64> {
        (0..self.dim())
            .map(|j| radical_inverse(index, PRIMES[j]))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn space() -> Space {
        Space {
            axes: vec![
                (
                    Parameter::Stiffness,
                    Range {
                        min: 1.6e3,
                        max: 6.4e3,
                        step: None,
                    },
                ),
                (
                    Parameter::PreparationFriction,
                    Range {
                        min: 0.0,
                        max: 1.0,
                        step: Some(0.25),
                    },
                ),
            ],
        }
    }

    #[test]
    fn coordinates_map_log_and_linear_scales_and_snap() {
        let s = space();
        assert!((s.value(0, 0.5) - 3.2e3).abs() < 1e-9, "the log midpoint");
        assert_eq!(s.value(1, 0.3), 0.25);
        assert_eq!(s.value(1, 0.99), 1.0);
        let v = s.values(&[0.5, 0.6]);
        assert_eq!((v.preparation_friction, v.grain_friction), (0.5, 0.28));
        let u = s.coordinates(&v);
        assert!((u[0] - 0.5).abs() < 1e-12 && u[1] == 0.5);
    }

    #[test]
    fn the_start_begins_at_the_paper_and_fills_the_box_without_repeats() {
        let s = space();
        let start = s.start(8);
        assert_eq!(start.len(), 8);
        assert_eq!(start[0], ParameterValues::paper());
        for (i, a) in start.iter().enumerate() {
            assert!(!start[..i].contains(a), "point {i} repeats");
        }
        // a Latin hypercube: every stratum of the unsnapped coordinate once
        let lhs = maximin_latin_hypercube(7, 2);
        let mut strata: Vec<usize> = lhs.iter().map(|u| (u[0] * 7.0) as usize).collect();
        strata.sort_unstable();
        assert_eq!(strata, (0..7).collect::<Vec<_>>());
        // Halton in base 2: 1/2, 1/4, 3/4, 1/8, …
        assert_eq!(radical_inverse(3, 2), 0.75);
        assert_eq!(radical_inverse(5, 3), 2.0 / 3.0 + 1.0 / 9.0);
        let c = s.candidates(512);
        let mean = c.iter().map(|u| u[0]).sum::<f64>() / 512.0;
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
        assert!(c
            .iter()
            .all(|u| [0.0, 0.25, 0.5, 0.75, 1.0].contains(&u[1])));
    }
}

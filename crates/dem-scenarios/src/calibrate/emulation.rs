//! The surrogates of every target over the candidate points, and what is read from them: the
//! implausibility of a point (history matching, Vernon, Goldstein & Bower 2010), the
//! posterior on the candidates, the identifiability of each parameter and the next points of
//! the sequential design. The rules are the ones `docs/calibration.md` fixed before any run.

use serde::{Deserialize, Serialize};

use crate::calibrate::design::Space;
use crate::calibrate::observations::{Observations, PointData, ResolvedTarget};
use crate::calibrate::surrogate::{Prediction, Surrogate};
use crate::reproduce::parameter::{Parameter, ParameterValues};

/// A point is plausible when every target's implausibility is below this (Pukelsheim's
/// three-sigma rule, as history matching uses it).
pub const IMPLAUSIBILITY_CUT: f64 = 3.0;
/// The design is resolved when the surrogates' SD is at most this fraction of each target's
/// SD everywhere in the plausible region.
pub const RESOLVED_SD_FRACTION: f64 = 0.5;
/// A posterior SD of a coordinate below this fraction of its prior SD: "constrained".
pub const CONSTRAINED_RATIO: f64 = 0.5;
/// Below this (and above [`CONSTRAINED_RATIO`]): "weakly constrained"; above: "not constrained".
pub const WEAK_RATIO: f64 = 0.8;

/// One target's implausibility at a prediction: |m − y| / √(σ_y² + s² + σ_b²), where σ_b²
/// (`beds`) is the variance of the design beds' common offset: every point runs on the same
/// bed seeds, so the surrogate emulates the mean over *those* beds, which differs from the
/// mean over all beds by one ensemble SE (σ_b² = the pooled bed-to-bed variance over the
/// beds per point).
pub fn implausibility(p: &Prediction, t: &ResolvedTarget, beds: f64) -> f64 {
    (p.mean - t.value).abs() / (t.sd * t.sd + p.variance + beds).sqrt()
}

/// The surrogates over the candidates.
#[derive(Clone, Debug)]
pub struct Emulation {
    /// One surrogate per target.
    pub surrogates: Vec<Surrogate>,
    /// The candidates' coordinates.
    pub candidates: Vec<Vec<f64>>,
    /// Each candidate's predictions, one per target.
    pub predictions: Vec<Vec<Prediction>>,
    /// Each candidate's implausibility (the largest over the targets).
    pub implausibility: Vec<f64>,
    /// The targets.
    pub targets: Vec<ResolvedTarget>,
    /// Per target, the variance of the design beds' common offset ([`implausibility`]): the
    /// pooled bed-to-bed variance over the beds per point; also a believed point's noise.
    pub typical_noise: Vec<f64>,
}

/// What the posterior says of one parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Marginal {
    /// The parameter.
    pub parameter: Parameter,
    /// Posterior mean, the parameter's unit.
    pub mean: f64,
    /// Posterior SD, the parameter's unit.
    pub sd: f64,
    /// 5 %, 50 % and 95 % quantiles.
    pub quantiles: [f64; 3],
    /// Posterior SD over prior SD, in the search coordinate (log for k and the rates).
    pub sd_ratio: f64,
    /// "constrained", "weakly constrained" or "not constrained" ([`CONSTRAINED_RATIO`],
    /// [`WEAK_RATIO`]).
    pub verdict: String,
    /// Posterior and prior mass in [`HISTOGRAM_BINS`] equal bins of the search coordinate:
    /// (the bin's centre in the parameter's unit, posterior mass, prior mass).
    pub histogram: Vec<[f64; 3]>,
}

/// Bins of a marginal's histogram.
pub const HISTOGRAM_BINS: usize = 20;

fn histogram(space: &Space, j: usize, coords: &[(f64, f64)]) -> Vec<[f64; 3]> {
    let n = HISTOGRAM_BINS;
    let mut post = vec![0.0; n];
    let mut prior = vec![0.0; n];
    for &(u, w) in coords {
        let b = ((u * n as f64) as usize).min(n - 1);
        post[b] += w;
        prior[b] += 1.0 / coords.len() as f64;
    }
    (0..n)
        .map(|b| {
            let centre = (b as f64 + 0.5) / n as f64;
            let (p, r) = space.axes[j];
            let x = if p.log_scale() {
                r.min * (r.max / r.min).powf(centre)
            } else {
                r.min + centre * (r.max - r.min)
            };
            [x, post[b], prior[b]]
        })
        .collect()
}

fn weighted_quantile(pairs: &mut [(f64, f64)], q: f64) -> f64 {
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = pairs.iter().map(|p| p.1).sum();
    let mut acc = 0.0;
    for &(x, w) in pairs.iter() {
        acc += w;
        if acc >= q * total {
            return x;
        }
    }
    pairs.last().map_or(f64::NAN, |p| p.0)
}

fn mean_sd(pairs: &[(f64, f64)]) -> (f64, f64) {
    let total: f64 = pairs.iter().map(|p| p.1).sum();
    let mean = pairs.iter().map(|p| p.0 * p.1).sum::<f64>() / total;
    let var = pairs
        .iter()
        .map(|p| (p.0 - mean).powi(2) * p.1)
        .sum::<f64>()
        / total;
    (mean, var.sqrt())
}

impl Emulation {
    /// Fits a surrogate per target to the usable points and evaluates them on the
    /// candidates. `None` with fewer than two usable points or a failed fit.
    pub fn new(obs: &Observations, space: &Space, candidates: usize) -> Option<Self> {
        let usable: Vec<&PointData> = obs.points.iter().filter(|p| p.usable()).collect();
        let x: Vec<Vec<f64>> = usable.iter().map(|p| p.coordinates.clone()).collect();
        let mut surrogates = Vec::new();
        let typical_noise: Vec<f64> = obs
            .bed_variance
            .iter()
            .map(|v| v / obs.design_beds as f64)
            .collect();
        for k in 0..obs.targets.len() {
            let y: Vec<f64> = usable.iter().map(|p| p.observed[k].mean).collect();
            let noise: Vec<f64> = usable.iter().map(|p| p.observed[k].sem().powi(2)).collect();
            surrogates.push(Surrogate::fit(&x, &y, &noise)?);
        }
        let candidates = space.candidates(candidates);
        let mut e = Self {
            surrogates,
            predictions: Vec::new(),
            implausibility: Vec::new(),
            candidates,
            targets: obs.targets.clone(),
            typical_noise,
        };
        e.evaluate();
        Some(e)
    }

    fn evaluate(&mut self) {
        self.predictions = self
            .candidates
            .iter()
            .map(|u| self.surrogates.iter().map(|s| s.predict(u)).collect())
            .collect();
        self.implausibility = self
            .predictions
            .iter()
            .map(|ps| self.implausibility_of(ps))
            .collect();
    }

    /// The largest implausibility over the targets of one point's predictions.
    pub fn implausibility_of(&self, ps: &[Prediction]) -> f64 {
        ps.iter()
            .zip(&self.targets)
            .zip(&self.typical_noise)
            .map(|((p, t), &b)| implausibility(p, t, b))
            .fold(0.0, f64::max)
    }

    /// The predictions at coordinates `u`.
    pub fn predict(&self, u: &[f64]) -> Vec<Prediction> {
        self.surrogates.iter().map(|s| s.predict(u)).collect()
    }

    /// The plausible candidates' indices.
    pub fn plausible(&self) -> Vec<usize> {
        (0..self.candidates.len())
            .filter(|&c| self.implausibility[c] < IMPLAUSIBILITY_CUT)
            .collect()
    }

    /// The largest surrogate SD over a target's SD among the plausible candidates (`None`
    /// when none is plausible).
    pub fn plausible_uncertainty(&self) -> Option<f64> {
        self.plausible()
            .into_iter()
            .map(|c| self.relative_sd(&self.predictions[c]))
            .reduce(f64::max)
    }

    fn relative_sd(&self, ps: &[Prediction]) -> f64 {
        ps.iter()
            .zip(&self.targets)
            .map(|(p, t)| p.sd() / t.sd)
            .fold(0.0, f64::max)
    }

    /// The candidate with the smallest implausibility: the most plausible point, or the
    /// closest to the targets when none is plausible.
    pub fn best(&self) -> usize {
        (0..self.candidates.len())
            .min_by(|&a, &b| self.implausibility[a].total_cmp(&self.implausibility[b]))
            .unwrap_or(0)
    }

    /// The posterior weights of the candidates (uniform prior in the coordinates, Gaussian
    /// likelihood with variance σ_y² + s² + σ_b² per target, [`implausibility`]), summing
    /// to 1.
    pub fn weights(&self) -> Vec<f64> {
        let log_w: Vec<f64> = self
            .predictions
            .iter()
            .map(|ps| {
                ps.iter()
                    .zip(&self.targets)
                    .zip(&self.typical_noise)
                    .map(|((p, t), &b)| {
                        let v = t.sd * t.sd + p.variance + b;
                        -0.5 * (p.mean - t.value).powi(2) / v - 0.5 * v.ln()
                    })
                    .sum::<f64>()
            })
            .collect();
        let top = log_w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let w: Vec<f64> = log_w.iter().map(|l| (l - top).exp()).collect();
        let total: f64 = w.iter().sum();
        w.into_iter().map(|x| x / total).collect()
    }

    /// The effective number of candidates the posterior rests on, (Σw)²/Σw².
    pub fn effective_candidates(&self) -> f64 {
        1.0 / self.weights().iter().map(|w| w * w).sum::<f64>()
    }

    /// Each varied parameter's posterior marginal and identifiability.
    pub fn marginals(&self, space: &Space) -> Vec<Marginal> {
        let w = self.weights();
        (0..space.dim())
            .map(|j| {
                let coords: Vec<(f64, f64)> = self
                    .candidates
                    .iter()
                    .zip(&w)
                    .map(|(u, &w)| (u[j], w))
                    .collect();
                let prior: Vec<(f64, f64)> = self.candidates.iter().map(|u| (u[j], 1.0)).collect();
                let sd_ratio = mean_sd(&coords).1 / mean_sd(&prior).1;
                let mut values: Vec<(f64, f64)> = coords
                    .iter()
                    .map(|&(u, w)| (space.value(j, u), w))
                    .collect();
                let (mean, sd) = mean_sd(&values);
                let quantiles = [0.05, 0.5, 0.95].map(|q| weighted_quantile(&mut values, q));
                Marginal {
                    parameter: space.axes[j].0,
                    mean,
                    sd,
                    quantiles,
                    sd_ratio,
                    verdict: if sd_ratio < CONSTRAINED_RATIO {
                        "constrained"
                    } else if sd_ratio < WEAK_RATIO {
                        "weakly constrained"
                    } else {
                        "not constrained"
                    }
                    .into(),
                    histogram: histogram(space, j, &coords),
                }
            })
            .collect()
    }

    /// The next `batch` points: where the target is plausible, the candidate whose
    /// prediction is least certain (largest surrogate SD over the target's SD); where no
    /// candidate is plausible, the least implausible one. After each choice the surrogates
    /// believe their own mean there (kriging believer), so a batch spreads out. Points that
    /// are already design points (after snapping) are not chosen again.
    pub fn next_points(
        &self,
        batch: usize,
        space: &Space,
        taken: &[ParameterValues],
    ) -> Vec<ParameterValues> {
        let mut e = self.clone();
        let mut chosen: Vec<ParameterValues> = Vec::new();
        for _ in 0..batch {
            let plausible = e.plausible();
            let free = |c: &usize| {
                let v = space.values(&e.candidates[*c]);
                !taken.contains(&v) && !chosen.contains(&v)
            };
            let pick = if plausible.iter().any(free) {
                plausible.into_iter().filter(free).max_by(|&a, &b| {
                    e.relative_sd(&e.predictions[a])
                        .total_cmp(&e.relative_sd(&e.predictions[b]))
                })
            } else {
                (0..e.candidates.len())
                    .filter(free)
                    .min_by(|&a, &b| e.implausibility[a].total_cmp(&e.implausibility[b]))
            };
            let Some(c) = pick else { break };
            let u = e.candidates[c].clone();
            chosen.push(space.values(&u));
            let believed: Option<Vec<Surrogate>> = e
                .surrogates
                .iter()
                .zip(&e.predictions[c])
                .zip(&e.typical_noise)
                .map(|((s, p), &n)| s.with_observation(&u, p.mean, n))
                .collect();
            match believed {
                Some(s) => {
                    e.surrogates = s;
                    e.evaluate();
                }
                None => break,
            }
        }
        chosen
    }
}

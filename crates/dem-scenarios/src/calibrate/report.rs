//! A calibration's state and result (`calibration.json`): the targets, every design point's
//! ensemble, the surrogates, the plausible region, the posterior and identifiability, the
//! best point, the synthetic check's verdict, and what the sequential design does next or why
//! it stopped (the stopping rule of `docs/calibration.md`).

use serde::{Deserialize, Serialize};

use crate::calibrate::config::CalibrationConfig;
use crate::calibrate::design::Space;
use crate::calibrate::emulation::{Emulation, Marginal, IMPLAUSIBILITY_CUT, RESOLVED_SD_FRACTION};
use crate::calibrate::observations::{observe, Observations, PointData, ResolvedTarget};
use crate::reproduce::parameter::{Parameter, ParameterValues};
use crate::reproduce::plan::Plan;
use crate::reproduce::result::MemberResult;

/// Why the sequential design stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopRule {
    /// Plausible points exist and the surrogates know the observables there to within
    /// [`RESOLVED_SD_FRACTION`] of each target's SD.
    Resolved,
    /// No candidate is plausible, and even the surrogates' 2-SD optimism leaves every
    /// candidate beyond the cut: the targets are out of reach within the ranges.
    Unreachable,
    /// The budget of design points is spent.
    Budget,
}

/// What the design does next.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Decision {
    /// Members are still missing: run them first.
    Waiting {
        /// Members planned but not finished.
        missing: usize,
    },
    /// Add these points (the next round).
    Continue {
        /// The points.
        points: Vec<ParameterValues>,
        /// Why more points are needed.
        why: String,
    },
    /// The design is done.
    Stopped {
        /// The rule that stopped it.
        rule: StopRule,
        /// In words, with the numbers.
        why: String,
    },
}

/// One target's prediction at a point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PredictedTarget {
    /// Surrogate mean.
    pub mean: f64,
    /// Surrogate SD.
    pub sd: f64,
    /// (mean − target) / target.
    pub relative_miss: f64,
    /// Implausibility.
    pub implausibility: f64,
}

/// The best candidate: the most plausible point, or the closest when none is plausible.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BestPoint {
    /// Its values.
    pub values: ParameterValues,
    /// Its implausibility (largest over the targets).
    pub implausibility: f64,
    /// Each target's prediction there.
    pub targets: Vec<PredictedTarget>,
}

/// One surrogate's fitted shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SurrogateShape {
    /// Kernel length per varied parameter (unit-cube coordinates; long = flat).
    pub lengths: Vec<f64>,
    /// Linear mean's slope per coordinate, the observable's unit.
    pub slopes: Vec<f64>,
    /// Signal SD, the observable's unit.
    pub signal_sd: f64,
}

/// The synthetic check: are the known parameters recovered?
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TruthCheck {
    /// The known values.
    pub values: ParameterValues,
    /// Their implausibility under the final surrogates.
    pub implausibility: f64,
    /// Per varied parameter: whether its known value lies in the posterior's 5–95 % interval.
    pub inside_90: Vec<(Parameter, bool)>,
    /// Plausible, and inside the interval of every constrained parameter.
    pub recovered: bool,
}

/// Points of each surrogate slice ([`CalibrationReport::slices`]).
pub const SLICE_POINTS: usize = 41;

/// `calibration.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibrationReport {
    /// The calibration file, as read.
    pub config: CalibrationConfig,
    /// The targets with their values.
    pub targets: Vec<ResolvedTarget>,
    /// Every design point.
    pub points: Vec<PointData>,
    /// Members planned, finished.
    pub members_planned: usize,
    /// Members finished.
    pub members_done: usize,
    /// The surrogates, one per target (absent before two usable points).
    pub surrogates: Vec<SurrogateShape>,
    /// Share of the candidates that are plausible.
    pub plausible_fraction: Option<f64>,
    /// The posterior per varied parameter.
    pub posterior: Vec<Marginal>,
    /// How to read the posterior when no candidate is plausible (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub posterior_note: Option<String>,
    /// Effective number of candidates the posterior rests on.
    pub effective_candidates: Option<f64>,
    /// The best candidate.
    pub best: Option<BestPoint>,
    /// The surrogates through the best point, one parameter varied at a time: per target,
    /// per varied parameter, [`SLICE_POINTS`] of (value, mean, SD).
    pub slices: Vec<Vec<Vec<[f64; 3]>>>,
    /// The synthetic check (a synthetic calibration).
    pub truth_check: Option<TruthCheck>,
    /// What the design does next.
    pub decision: Decision,
}

fn predicted(e: &Emulation, u: &[f64]) -> (f64, Vec<PredictedTarget>) {
    let ps = e.predict(u);
    let targets = ps
        .iter()
        .zip(&e.targets)
        .zip(&e.typical_noise)
        .map(|((p, t), &b)| PredictedTarget {
            mean: p.mean,
            sd: p.sd(),
            relative_miss: (p.mean - t.value) / t.value,
            implausibility: crate::calibrate::emulation::implausibility(p, t, b),
        })
        .collect();
    (e.implausibility_of(&ps), targets)
}

/// Each surrogate through `at`, one coordinate varied at a time over its range:
/// [`CalibrationReport::slices`].
fn slices(e: &Emulation, space: &Space, at: &[f64]) -> Vec<Vec<Vec<[f64; 3]>>> {
    e.surrogates
        .iter()
        .map(|sur| {
            (0..space.dim())
                .map(|j| {
                    (0..SLICE_POINTS)
                        .map(|k| {
                            let mut u = at.to_vec();
                            u[j] = k as f64 / (SLICE_POINTS - 1) as f64;
                            let p = sur.predict(&u);
                            [space.value(j, u[j]), p.mean, p.sd()]
                        })
                        .collect()
                })
                .collect()
        })
        .collect()
}

/// The calibration's state from `plan` and its finished `results`.
pub fn report(
    config: &CalibrationConfig,
    plan: &Plan,
    results: &[MemberResult],
) -> CalibrationReport {
    let obs = observe(config, plan, results);
    report_from(config, &obs, plan.members.len(), results.len())
}

/// The calibration's state from its observations (`planned` and `done` members).
pub fn report_from(
    config: &CalibrationConfig,
    obs: &Observations,
    planned: usize,
    done: usize,
) -> CalibrationReport {
    let space = Space::of(config);
    let emulation = if obs
        .targets
        .iter()
        .all(|t| t.value.is_finite() && t.sd > 0.0)
    {
        Emulation::new(obs, &space, config.candidates)
    } else {
        None
    };
    let decision = decide(config, obs, emulation.as_ref(), &space);
    let mut out = CalibrationReport {
        config: config.clone(),
        targets: obs.targets.clone(),
        points: obs.points.clone(),
        members_planned: planned,
        members_done: done,
        surrogates: Vec::new(),
        plausible_fraction: None,
        posterior: Vec::new(),
        posterior_note: None,
        effective_candidates: None,
        best: None,
        slices: Vec::new(),
        truth_check: None,
        decision,
    };
    let Some(e) = emulation else { return out };
    out.surrogates = e
        .surrogates
        .iter()
        .map(|s| SurrogateShape {
            lengths: s.lengths().to_vec(),
            slopes: s.mean_slopes(),
            signal_sd: s.signal_sd(),
        })
        .collect();
    out.plausible_fraction = Some(e.plausible().len() as f64 / e.candidates.len() as f64);
    out.posterior = e.marginals(&space);
    if e.plausible().is_empty() {
        out.posterior_note = Some(
            "no candidate is plausible: the posterior is the likelihood of a model that misses every target, piled up where the miss is least (often at the ranges' edges); a 'constrained' parameter is one the miss depends on, not one the targets identify".into(),
        );
    }
    out.effective_candidates = Some(e.effective_candidates());
    let best = e.best();
    let (implausibility, targets) = predicted(&e, &e.candidates[best]);
    out.slices = slices(&e, &space, &e.candidates[best]);
    out.best = Some(BestPoint {
        values: space.values(&e.candidates[best]),
        implausibility,
        targets,
    });
    out.truth_check = obs.truth.as_ref().map(|&values| {
        let (implausibility, _) = predicted(&e, &space.coordinates(&values));
        let inside_90: Vec<(Parameter, bool)> = out
            .posterior
            .iter()
            .map(|m| {
                let x = values.get(m.parameter);
                (m.parameter, m.quantiles[0] <= x && x <= m.quantiles[2])
            })
            .collect();
        let recovered = implausibility < IMPLAUSIBILITY_CUT
            && out
                .posterior
                .iter()
                .zip(&inside_90)
                .all(|(m, (_, inside))| m.verdict != "constrained" || *inside);
        TruthCheck {
            values,
            implausibility,
            inside_90,
            recovered,
        }
    });
    out
}

/// The stopping rule, then the acquisition.
fn decide(
    config: &CalibrationConfig,
    obs: &Observations,
    emulation: Option<&Emulation>,
    space: &Space,
) -> Decision {
    if obs.missing > 0 {
        return Decision::Waiting {
            missing: obs.missing,
        };
    }
    let n = obs.points.len();
    let usable = obs.points.iter().filter(|p| p.usable()).count();
    let Some(e) = emulation else {
        return Decision::Stopped {
            rule: StopRule::Budget,
            why: format!(
                "no surrogate: {usable} of {n} points have two or more finished runs at every target (or the synthetic truth has none)"
            ),
        };
    };
    let sequential = n >= config.initial() + config.batch;
    let best = e.implausibility[e.best()];
    if let Some(u) = e.plausible_uncertainty() {
        if sequential && u <= RESOLVED_SD_FRACTION {
            return Decision::Stopped {
                rule: StopRule::Resolved,
                why: format!(
                    "plausible points exist (best implausibility {best:.2}) and the surrogates' SD there is at most {u:.2} of each target's SD (rule: ≤ {RESOLVED_SD_FRACTION})"
                ),
            };
        }
    } else if sequential {
        let optimistic = e
            .predictions
            .iter()
            .map(|ps| {
                ps.iter()
                    .zip(&e.targets)
                    .zip(&e.typical_noise)
                    .map(|((p, t), &b)| {
                        ((p.mean - t.value).abs() - 2.0 * p.sd()).max(0.0)
                            / (t.sd * t.sd + b).sqrt()
                    })
                    .fold(0.0, f64::max)
            })
            .fold(f64::INFINITY, f64::min);
        if optimistic > IMPLAUSIBILITY_CUT {
            return Decision::Stopped {
                rule: StopRule::Unreachable,
                why: format!(
                    "no candidate is plausible (best implausibility {best:.2}); with the surrogates 2 SD in the targets' favour the closest is still {optimistic:.2} SDs (target and beds) away (rule: > {IMPLAUSIBILITY_CUT})"
                ),
            };
        }
    }
    if n >= config.max_points {
        return Decision::Stopped {
            rule: StopRule::Budget,
            why: format!(
                "{n} design points, the budget (best implausibility {best:.2}, plausible share {:.3})",
                e.plausible().len() as f64 / e.candidates.len() as f64
            ),
        };
    }
    let batch = config.batch.min(config.max_points - n);
    let taken: Vec<ParameterValues> = obs.points.iter().map(|p| p.values).collect();
    let points = e.next_points(batch, space, &taken);
    if points.is_empty() {
        return Decision::Stopped {
            rule: StopRule::Budget,
            why: "every candidate is a design point already".into(),
        };
    }
    Decision::Continue {
        points,
        why: match e.plausible_uncertainty() {
            Some(u) => format!(
                "plausible points exist; the surrogates' SD there reaches {u:.2} of a target's SD (rule: ≤ {RESOLVED_SD_FRACTION}{})",
                if sequential { "" } else { ", after one sequential round" }
            ),
            None => format!(
                "no candidate plausible yet (best implausibility {best:.2}): spending points where the targets are closest"
            ),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::observations::pooled_variance;
    use crate::stats::summary::Stat;

    /// A stand-in for the drops: an observable linear in μ (y = 0.09 − 0.05 μ, m) with a
    /// bed-to-bed scatter of 1 mm, the same bed offsets at every design point (as the design's
    /// common seeds) and others for the truth.
    fn ensemble(mu: f64, beds: &[f64]) -> Stat {
        Stat::of(beds.iter().map(|b| 0.09 - 0.05 * mu + b))
    }
    const DESIGN_BEDS: [f64; 4] = [0.0008, -0.0011, 0.0004, -0.0002];
    // the truth's beds sit 0.6 mm above the design's on average (the beds' common offset)
    const TRUTH_BEDS: [f64; 4] = [0.0004, 0.0019, -0.0003, 0.0004];

    fn config(target: Option<f64>) -> CalibrationConfig {
        let values = target.map_or(String::new(), |v| format!("value = {v}\nsd = 0.0005\n"));
        let synthetic = if target.is_none() {
            "[synthetic]\npoint = { grain_friction = 0.42 }\nseeds = [101, 102, 103, 104]\n"
        } else {
            ""
        };
        CalibrationConfig::from_toml(
            &format!(
                "scene = \"quick\"\nseeds = 4\ninitial_points = 4\nmax_points = 12\nbatch = 1\n[[targets]]\nobservable = \"depth_final_m\"\nspeed_cm_s = 150\n{values}[parameters]\ngrain_friction = {{ min = 0.1, max = 1.0 }}\n{synthetic}"
            ),
            "fake.toml",
        )
        .unwrap()
    }

    /// Runs the design against the stand-in until it stops; returns the last report.
    fn calibrate(config: &CalibrationConfig) -> CalibrationReport {
        let space = Space::of(config);
        let mut points: Vec<ParameterValues> = space.start(config.initial());
        loop {
            let data: Vec<PointData> = points
                .iter()
                .enumerate()
                .map(|(i, v)| PointData {
                    point: i,
                    round: 0,
                    values: *v,
                    coordinates: space.coordinates(v),
                    observed: vec![ensemble(v.grain_friction, &DESIGN_BEDS)],
                    area_fraction: Stat::of([0.84]),
                    runs_planned: 4,
                    runs_done: 4,
                })
                .collect();
            let truth = config
                .truth()
                .map(|t| ensemble(t.grain_friction, &TRUTH_BEDS));
            let bed_variance = vec![pooled_variance(
                data.iter().map(|p| p.observed[0]).chain(truth),
            )];
            let t = &config.targets[0];
            let target = ResolvedTarget {
                observable: t.observable,
                speed_cm_s: t.speed_cm_s,
                value: t.value.unwrap_or_else(|| truth.unwrap().mean),
                sd: t.sd.unwrap_or_else(|| (bed_variance[0] / 4.0).sqrt()),
                source: "stand-in".into(),
            };
            let obs = Observations {
                targets: vec![target],
                bed_variance,
                design_beds: 4,
                points: data,
                missing: 0,
                truth: config.truth(),
            };
            let r = report_from(config, &obs, 0, 0);
            match &r.decision {
                Decision::Continue { points: more, .. } => points.extend(more.iter().copied()),
                _ => return r,
            }
        }
    }

    #[test]
    fn a_synthetic_truth_is_recovered_within_its_interval_and_the_design_stops_by_its_rule() {
        let r = calibrate(&config(None));
        let check = r.truth_check.as_ref().unwrap();
        assert!(check.recovered, "{check:?}");
        let m = &r.posterior[0];
        assert!(m.quantiles[0] < 0.42 && 0.42 < m.quantiles[2], "{m:?}");
        assert_eq!(m.verdict, "constrained", "{m:?}");
        assert!(
            matches!(
                r.decision,
                Decision::Stopped {
                    rule: StopRule::Resolved,
                    ..
                }
            ),
            "{:?}",
            r.decision
        );
        // the start's points plus at least one sequential round
        assert!(r.points.len() > 4);
    }

    #[test]
    fn a_target_beyond_the_range_is_unreachable_and_its_closest_point_is_at_the_edge() {
        // y(μ) ≥ 0.09 − 0.05 = 0.04 m in the range: 0.02 m cannot be reached
        let r = calibrate(&config(Some(0.02)));
        let Decision::Stopped { rule, .. } = r.decision else {
            panic!("{:?}", r.decision)
        };
        assert_eq!(rule, StopRule::Unreachable);
        assert_eq!(r.plausible_fraction, Some(0.0));
        let best = r.best.unwrap();
        assert!(best.values.grain_friction > 0.95, "{best:?}");
        assert!(best.targets[0].relative_miss > 0.9, "{best:?}");
        assert_eq!(r.points.len(), 4 + 1, "stops after one sequential round");
        assert!(
            r.posterior_note.is_some(),
            "the posterior is said to be a miss's"
        );
    }

    #[test]
    fn a_reachable_target_is_found_where_the_line_crosses_it() {
        // 0.09 − 0.05 μ = 0.065 at μ = 0.5 (the design beds' mean offset is −0.000025 m)
        let r = calibrate(&config(Some(0.065)));
        let m = &r.posterior[0];
        assert!((m.mean - 0.5).abs() < 3.0 * m.sd && m.sd < 0.05, "{m:?}");
        assert!(r.best.unwrap().implausibility < 1.0);
    }
}

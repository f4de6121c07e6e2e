//! What the finished members say: each design point's ensemble mean and SE of every target's
//! observable, and the targets themselves (given in the file, or the synthetic truth's
//! ensemble).

use serde::{Deserialize, Serialize};

use crate::calibrate::config::{CalibrationConfig, Observable};
use crate::calibrate::design::Space;
use crate::reproduce::parameter::ParameterValues;
use crate::reproduce::plan::Plan;
use crate::reproduce::result::MemberResult;
use crate::stats::summary::Stat;

/// A target with its value and SD settled.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResolvedTarget {
    /// What is observed.
    pub observable: Observable,
    /// Impact speed, cm/s.
    pub speed_cm_s: f64,
    /// The value calibrated to.
    pub value: f64,
    /// Its SD.
    pub sd: f64,
    /// Where value and SD come from.
    pub source: String,
}

impl ResolvedTarget {
    /// Whether `r` is a run at this target's speed.
    pub fn speed_of(&self, r: &MemberResult) -> bool {
        (r.member.v0_m_per_s * 100.0 - self.speed_cm_s).abs() < 1e-6
    }
}

/// One design point's ensemble.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointData {
    /// Design point index.
    pub point: usize,
    /// Round it was added in.
    pub round: usize,
    /// Its parameter values.
    pub values: ParameterValues,
    /// Its unit-cube coordinates (varied parameters, in order).
    pub coordinates: Vec<f64>,
    /// Each target's observable at the target's speed, over the point's beds ([`over_beds`]:
    /// mean, SD and number of the per-bed means).
    pub observed: Vec<Stat>,
    /// The beds' bulk area fraction φ over its runs.
    pub area_fraction: Stat,
    /// Runs planned and finished.
    pub runs_planned: usize,
    /// Runs finished.
    pub runs_done: usize,
}

impl PointData {
    /// Whether every target has at least two finite runs (an SE) here.
    pub fn usable(&self) -> bool {
        self.observed.iter().all(|s| s.n >= 2 && s.std.is_finite())
    }
}

/// The targets and every design point's data.
#[derive(Clone, Debug, PartialEq)]
pub struct Observations {
    /// The targets.
    pub targets: Vec<ResolvedTarget>,
    /// The design points, in index order.
    pub points: Vec<PointData>,
    /// Each target's bed-to-bed variance of its observable, pooled over every ensemble
    /// (the design points' and the truth's): Σ (n − 1) SD² / Σ (n − 1).
    pub bed_variance: Vec<f64>,
    /// Beds per design point.
    pub design_beds: usize,
    /// Members planned but not finished.
    pub missing: usize,
    /// The synthetic truth's values (a synthetic check).
    pub truth: Option<ParameterValues>,
}

/// The observable over `runs` with the bed as the unit: the mean, SD and count of the
/// per-bed means (the runs on one bed, at its abscissae, are not independent samples: their
/// SD over runs would understate the bed-to-bed scatter).
pub fn over_beds(runs: &[&MemberResult], obs: Observable) -> Stat {
    let mut seeds: Vec<u64> = runs.iter().map(|r| r.member.bed.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    Stat::of(seeds.iter().map(|&seed| {
        Stat::of(
            runs.iter()
                .filter(|r| r.member.bed.seed == seed)
                .map(|r| obs.of(r).unwrap_or(f64::NAN)),
        )
        .mean
    }))
}

/// Σ (n − 1) SD² / Σ (n − 1) over the stats with two or more values (NaN with none).
pub fn pooled_variance(stats: impl Iterator<Item = Stat>) -> f64 {
    let (mut sum, mut dof) = (0.0, 0.0);
    for s in stats.filter(|s| s.n >= 2 && s.std.is_finite()) {
        sum += (s.n - 1) as f64 * s.std * s.std;
        dof += (s.n - 1) as f64;
    }
    sum / dof
}

/// Reads `results` (the finished members of `plan`) into the targets and the points' data.
/// A synthetic target whose truth runs are not finished has a NaN value.
pub fn observe(config: &CalibrationConfig, plan: &Plan, results: &[MemberResult]) -> Observations {
    let space = Space::of(config);
    let stat_at = |target_speed: f64, obs: Observable, point: Option<usize>| {
        let runs: Vec<&MemberResult> = results
            .iter()
            .filter(|r| r.member.calibration.is_some_and(|t| t.point == point))
            .filter(|r| (r.member.v0_m_per_s * 100.0 - target_speed).abs() < 1e-6)
            .collect();
        over_beds(&runs, obs)
    };
    let points = crate::calibrate::plan::design_points(plan)
        .into_iter()
        .map(|tag| {
            let p = tag.point;
            let done: Vec<&MemberResult> = results
                .iter()
                .filter(|r| r.member.calibration.is_some_and(|t| t.point == p))
                .collect();
            PointData {
                point: p.unwrap_or(0),
                round: tag.round,
                values: tag.values,
                coordinates: space.coordinates(&tag.values),
                observed: config
                    .targets
                    .iter()
                    .map(|t| stat_at(t.speed_cm_s, t.observable, p))
                    .collect(),
                area_fraction: Stat::of(done.iter().map(|r| r.bed.area_fraction_bulk)),
                runs_planned: plan
                    .members
                    .iter()
                    .filter(|m| m.calibration.is_some_and(|t| t.point == p))
                    .count(),
                runs_done: done.len(),
            }
        })
        .collect::<Vec<PointData>>();
    let truth: Vec<Stat> = config
        .targets
        .iter()
        .map(|t| stat_at(t.speed_cm_s, t.observable, None))
        .collect();
    // the bed-to-bed variance of each target's observable, pooled over every ensemble
    let bed_variance: Vec<f64> = (0..config.targets.len())
        .map(|k| {
            let stats = points
                .iter()
                .map(|p| p.observed[k])
                .chain(config.synthetic.is_some().then_some(truth[k]));
            pooled_variance(stats)
        })
        .collect();
    let targets = config
        .targets
        .iter()
        .enumerate()
        .map(|(k, t)| match (t.value, t.sd) {
            (Some(value), Some(sd)) => ResolvedTarget {
                observable: t.observable,
                speed_cm_s: t.speed_cm_s,
                value,
                sd,
                source: "the calibration file".into(),
            },
            _ => ResolvedTarget {
                observable: t.observable,
                speed_cm_s: t.speed_cm_s,
                value: truth[k].mean,
                sd: (bed_variance[k] / truth[k].n as f64).sqrt(),
                source: format!(
                    "the synthetic truth's ensemble: its mean over {} beds, SE from the bed-to-bed SD pooled over every ensemble",
                    truth[k].n
                ),
            },
        })
        .collect::<Vec<_>>();
    Observations {
        targets,
        bed_variance,
        design_beds: config.seeds as usize,
        points,
        missing: plan.members.len().saturating_sub(results.len()),
        truth: config.truth(),
    }
}

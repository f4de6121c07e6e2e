//! A calibration's members: every design point's ensemble (the same bed seeds and impact
//! abscissae at every point, at every target's speed), and the synthetic truth's, as
//! members of a campaign plan (`plan.json`), so that `dem reproduce member`, the local pool and
//! Slurm arrays run them as they run any campaign's.

use crate::calibrate::config::{CalibrationConfig, SceneKind};
use crate::reproduce::bed_spec::BedSpec;
use crate::reproduce::parameter::{CalibrationTag, ParameterValues};
use crate::reproduce::plan::{offsets, Member, Plan, PlanSizes};
use crate::step_preset::FAST;

pub use crate::reproduce::parameter::MODE;

/// The plan's sizes: the scene's (PC04's bed or the small one), the targets' speeds, the
/// fast preset if asked, no figure run.
pub fn sizes(config: &CalibrationConfig) -> PlanSizes {
    let base = match config.scene {
        SceneKind::Pc04 => PlanSizes::full(),
        SceneKind::Quick => PlanSizes::quick(),
    };
    let mut speeds: Vec<f64> = Vec::new();
    for t in &config.targets {
        let v = t.speed_cm_s / 100.0;
        if !speeds.contains(&v) {
            speeds.push(v);
        }
    }
    let sizes = PlanSizes {
        mode: MODE.into(),
        speeds_m_per_s: speeds,
        seeds_other: config.seeds,
        abscissae_other: config.abscissae,
        figures: false,
        ..base
    };
    if config.fast {
        sizes.with_preset(&FAST)
    } else {
        sizes
    }
}

/// The members of one ensemble at `values`, numbered from `first_index`: every speed of
/// `sizes` × `seeds` × the abscissae.
fn ensemble(
    sizes: &PlanSizes,
    seeds: &[u64],
    tag: CalibrationTag,
    first_index: usize,
) -> Vec<Member> {
    let offsets = offsets(sizes.abscissae_other, sizes.abscissa_spacing_m);
    let mut out = Vec::new();
    for &v0 in &sizes.speeds_m_per_s {
        for &seed in seeds {
            for &x in &offsets {
                let index = first_index + out.len();
                let bed = tag.values.bed(BedSpec::spec(
                    seed,
                    sizes.width_d1,
                    sizes.height_d1,
                    sizes.bed_preset.clone(),
                ));
                let who = tag.point.map_or("truth".into(), |p| format!("p{p:03}"));
                out.push(Member {
                    calibration: Some(tag),
                    ..Member::planned(sizes, index, &who, v0, bed, x)
                });
            }
        }
    }
    out
}

/// The first plan of a calibration: the synthetic truth's ensemble (if any), then the
/// start's points (round 0).
pub fn start(config: &CalibrationConfig, points: &[ParameterValues]) -> Plan {
    let sizes = sizes(config);
    let mut members = Vec::new();
    if let (Some(truth), Some(s)) = (config.truth(), &config.synthetic) {
        let tag = CalibrationTag {
            point: None,
            round: 0,
            values: truth,
        };
        members = ensemble(&sizes, &s.seeds, tag, 0);
    }
    let mut plan = Plan { sizes, members };
    add_round(&mut plan, config, 0, points);
    plan
}

/// Appends the ensembles of `points` as round `round` (point indices continue the plan's).
pub fn add_round(
    plan: &mut Plan,
    config: &CalibrationConfig,
    round: usize,
    points: &[ParameterValues],
) {
    let seeds: Vec<u64> = (1..=config.seeds).collect();
    let first = design_points(plan).len();
    for (point, &values) in (first..).zip(points) {
        let tag = CalibrationTag {
            point: Some(point),
            round,
            values,
        };
        let more = ensemble(&plan.sizes, &seeds, tag, plan.members.len());
        plan.members.extend(more);
    }
}

/// The plan's design points in index order: (point, its tag).
pub fn design_points(plan: &Plan) -> Vec<CalibrationTag> {
    let mut out: Vec<CalibrationTag> = Vec::new();
    for m in &plan.members {
        if let Some(tag) = m.calibration {
            if tag.point.is_some() && !out.iter().any(|t| t.point == tag.point) {
                out.push(tag);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::config::CalibrationConfig;

    const FILE: &str = r#"
scene = "quick"
seeds = 2
abscissae = 2
max_points = 6
[[targets]]
observable = "accel_over_g"
speed_cm_s = 150
[[targets]]
observable = "depth_final_m"
speed_cm_s = 150
[parameters]
grain_friction = { min = 0.1, max = 1.0 }
[synthetic]
point = { grain_friction = 0.6 }
seeds = [7, 8]
"#;

    #[test]
    fn every_point_runs_the_same_beds_and_abscissae_and_the_truth_its_own() {
        let c = CalibrationConfig::from_toml(FILE, "c.toml").unwrap();
        let s = crate::calibrate::design::Space::of(&c);
        let mut plan = start(&c, &s.start(3));
        // one speed (two targets at 150 cm/s), 2 seeds × 2 abscissae
        assert_eq!(plan.sizes.speeds_m_per_s, vec![1.5]);
        assert_eq!(plan.members.len(), 4 + 3 * 4);
        add_round(&mut plan, &c, 1, &s.start(5)[3..]);
        assert_eq!(plan.members.len(), 4 + 5 * 4);
        for (i, m) in plan.members.iter().enumerate() {
            assert_eq!(m.index, i);
            assert!(m.id.starts_with(&format!("{i:04}_")));
        }
        let truth: Vec<&Member> = plan
            .members
            .iter()
            .filter(|m| m.calibration.unwrap().point.is_none())
            .collect();
        assert!(truth.iter().all(|m| [7, 8].contains(&m.bed.seed)));
        assert_eq!(truth[0].calibration.unwrap().values.grain_friction, 0.6);
        let points = design_points(&plan);
        assert_eq!(points.len(), 5);
        assert_eq!(points[4].round, 1);
        let beds = |p: usize| -> Vec<(u64, f64)> {
            plan.members
                .iter()
                .filter(|m| m.calibration.unwrap().point == Some(p))
                .map(|m| (m.bed.seed, m.impact_offset_m))
                .collect()
        };
        for p in 1..5 {
            assert_eq!(beds(p), beds(0), "point {p}: common beds and abscissae");
        }
        let mut ids: Vec<&String> = plan.members.iter().map(|m| &m.id).collect();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len(), plan.members.len());
    }
}

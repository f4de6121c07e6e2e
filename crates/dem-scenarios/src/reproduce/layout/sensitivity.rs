//! The sensitivity campaign's member layout: every knob's two levels on the same beds and
//! abscissae, so that each pair shares its bed's seeded preparation.

use crate::reproduce::bed_spec::BedSpec;
use crate::reproduce::knob::{Knob, ModelChange};
use crate::reproduce::pc04::{V112, V238};
use crate::reproduce::plan::{offsets, Member, Plan, PlanSizes};

/// The members of a sensitivity campaign: at 238 cm/s every knob's two levels on its
/// seeds × `abscissae_variant` abscissae, interleaved round by round (a campaign cut short
/// covers every knob); then each knob of `sensitivity_speed_knobs` at 112 and 400 cm/s.
pub fn plan(sizes: PlanSizes) -> Plan {
    let n_abscissae = sizes.abscissae_variant.unwrap_or(sizes.abscissae_other);
    let offsets = offsets(n_abscissae, sizes.abscissa_spacing_m);
    let arms = |knob: Knob, v0: f64| -> Vec<(f64, BedSpec, f64, ModelChange)> {
        let mut runs = Vec::new();
        for seed in knob.seeds() {
            for &x in &offsets {
                for value in knob.levels() {
                    let change = ModelChange { knob, value };
                    let base = BedSpec::spec(
                        seed,
                        sizes.width_d1,
                        sizes.height_d1,
                        sizes.bed_preset.clone(),
                    );
                    runs.push((v0, change.bed(base), x, change));
                }
            }
        }
        runs
    };
    let at_238: Vec<_> = Knob::ALL.iter().map(|&k| arms(k, V238)).collect();
    let rounds = at_238.iter().map(Vec::len).max().unwrap_or(0);
    let mut order = Vec::new();
    for r in 0..rounds {
        order.extend(at_238.iter().filter_map(|a| a.get(r).cloned()));
    }
    for &knob in &sizes.sensitivity_speed_knobs {
        for v0 in [V112, 4.00] {
            order.extend(arms(knob, v0));
        }
    }
    let members = order
        .into_iter()
        .enumerate()
        .map(|(index, (v0, bed, x, change))| Member {
            change: Some(change),
            ..Member::planned(
                &sizes,
                index,
                &format!("{}{:.3}", change.knob.name(), change.value),
                v0,
                bed,
                x,
            )
        })
        .collect();
    Plan { sizes, members }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::knob::LOOSE_PREPARATION_FRICTION;
    use crate::step_preset::FAST;

    fn sensitivity_plan(speed_knobs: Vec<Knob>) -> Plan {
        Plan::new(
            PlanSizes {
                sensitivity_speed_knobs: speed_knobs,
                ..PlanSizes::sensitivity()
            }
            .with_preset(&FAST),
        )
    }

    #[test]
    fn every_knob_has_two_paired_levels_of_runs_of_its_own() {
        let p = sensitivity_plan(Vec::new());
        assert_eq!(p.members.len(), Knob::ALL.len() * 2 * 20);
        let mut ids: Vec<&str> = p.members.iter().map(|m| m.id.as_str()).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), p.members.len(), "ids are unique");
        for knob in Knob::ALL {
            let [low, high] = knob.levels();
            let level = |v: f64| -> Vec<&Member> {
                p.members
                    .iter()
                    .filter(|m| m.change == Some(ModelChange { knob, value: v }))
                    .collect()
            };
            let (lo, hi) = (level(low), level(high));
            assert_eq!((lo.len(), hi.len()), (20, 20), "{knob:?}");
            for h in &hi {
                assert_eq!(h.v0_m_per_s, V238);
                assert!(knob.seeds().contains(&h.bed.seed));
                assert_eq!(
                    lo.iter()
                        .filter(
                            |l| l.bed.seed == h.bed.seed && l.impact_offset_m == h.impact_offset_m
                        )
                        .count(),
                    1,
                    "{knob:?}: one partner per run"
                );
            }
        }
        // the switch knobs' seeds are theirs alone
        for m in &p.members {
            let knob = m.change.unwrap().knob;
            for other in Knob::ALL.iter().filter(|k| **k != knob && k.is_switch()) {
                assert!(!other.seeds().contains(&m.bed.seed) || !knob.is_switch());
            }
        }
        let widths: Vec<f64> = p
            .members
            .iter()
            .filter(|m| m.change.unwrap().knob == Knob::BedWidth)
            .map(|m| m.bed.width_d1)
            .collect();
        assert!(widths.iter().all(|&w| w == 159.0 || w == 318.0));
        let loose = p
            .members
            .iter()
            .find(|m| {
                m.change
                    == Some(ModelChange {
                        knob: Knob::LooseBed,
                        value: 1.0,
                    })
            })
            .unwrap();
        let config = loose.bed.config();
        assert_eq!(config.settle_friction, Some(LOOSE_PREPARATION_FRICTION));
        assert!(config.relax_under_settle_law && config.settle_tangential_stiffness_ratio > 0.0);
    }

    #[test]
    fn speed_knobs_append_to_the_plan_it_extends() {
        let old = sensitivity_plan(Vec::new());
        let new = sensitivity_plan(vec![Knob::Stiffness, Knob::ProjectileMass]);
        assert!(new.sizes.extends(&old.sizes));
        assert!(!old.sizes.extends(&new.sizes));
        assert_eq!(new.members.len(), old.members.len() + 2 * 2 * 2 * 20);
        assert_eq!(new.members[..old.members.len()], old.members[..]);
        let extra = &new.members[old.members.len()..];
        assert!(extra.iter().all(|m| m.v0_m_per_s != V238));
    }
}

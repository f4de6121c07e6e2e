//! The factorial map's member layout ([`crate::reproduce::factorial`]): every cell at 112,
//! 238 and 400 cm/s on beds of seeds 1 ..= n (one preparation per packing and height: cells
//! that share A and D drop on the same beds) × the abscissae, and the projectile's μ
//! arms at 238 cm/s on the spec cell's beds (paired with its runs there), interleaved round
//! by round so that a campaign cut short covers every cell and speed.

use crate::reproduce::bed_spec::BedSpec;
use crate::reproduce::factorial::{FactorialCell, GRAIN_INERTIA_FACTORS, PROJECTILE_FRICTIONS};
use crate::reproduce::pc04::{V112, V238};
use crate::reproduce::plan::{offsets, Member, Plan, PlanSizes};

/// The speeds of every cell, m/s.
pub const CELL_SPEEDS_M_PER_S: [f64; 3] = [V112, V238, 4.00];

/// The members of a factorial campaign (see the module's text).
pub fn plan(sizes: PlanSizes) -> Plan {
    let n_seeds = sizes.seeds_variant.unwrap_or(sizes.seeds_other);
    let n_abscissae = sizes.abscissae_variant.unwrap_or(sizes.abscissae_other);
    let mut arms: Vec<(FactorialCell, f64)> = Vec::new();
    for cell in FactorialCell::design() {
        for v0 in CELL_SPEEDS_M_PER_S {
            arms.push((cell, v0));
        }
    }
    for mu in PROJECTILE_FRICTIONS {
        arms.push((FactorialCell::projectile_arm(mu), V238));
    }
    // the inertia arms came after the first runs: appended after every other member, so that
    // those keep their indices and names
    let late: Vec<(FactorialCell, f64)> = GRAIN_INERTIA_FACTORS
        .iter()
        .map(|&f| (FactorialCell::inertia_arm(f), V238))
        .collect();
    let mut order = Vec::new();
    for group in [&arms, &late] {
        order.extend(rounds(&sizes, n_seeds, n_abscissae, group));
    }
    let members = order
        .into_iter()
        .enumerate()
        .map(|(index, (cell, v0, bed, x))| member(&sizes, index, cell, v0, bed, x))
        .collect();
    Plan { sizes, members }
}

/// `arms` round by round (one abscissa, one seed at a time), each with its bed.
fn rounds(
    sizes: &PlanSizes,
    n_seeds: u64,
    n_abscissae: usize,
    arms: &[(FactorialCell, f64)],
) -> Vec<(FactorialCell, f64, BedSpec, f64)> {
    let mut order = Vec::new();
    for x in offsets(n_abscissae, sizes.abscissa_spacing_m) {
        for seed in 1..=n_seeds {
            for &(cell, v0) in arms {
                let base = BedSpec::spec(seed, sizes.width_d1, None, sizes.bed_preset.clone());
                order.push((cell, v0, cell.bed(base), x));
            }
        }
    }
    order
}

/// Member `index` of a factorial plan.
fn member(
    sizes: &PlanSizes,
    index: usize,
    cell: FactorialCell,
    v0: f64,
    bed: BedSpec,
    x: f64,
) -> Member {
    Member {
        cell: Some(cell),
        ..Member::planned(sizes, index, &cell.name(), v0, bed, x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::step_preset::FAST;

    #[test]
    fn every_cell_runs_at_every_speed_on_beds_of_its_own_and_the_arms_pair_with_the_spec_cell() {
        let p = Plan::new(PlanSizes::factorial().with_preset(&FAST));
        let runs = 4 * 2;
        assert_eq!(p.members.len(), (10 * 3 + 2 + 2) * runs);
        let mut ids: Vec<&str> = p.members.iter().map(|m| m.id.as_str()).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), p.members.len(), "ids are unique");
        assert!(p.members.iter().enumerate().all(|(i, m)| m.index == i));
        for cell in FactorialCell::design() {
            for v0 in CELL_SPEEDS_M_PER_S {
                let n = p
                    .members
                    .iter()
                    .filter(|m| m.cell == Some(cell) && m.v0_m_per_s == v0)
                    .count();
                assert_eq!(n, runs, "{} at {v0}", cell.name());
            }
        }
        // the first round (one bed, one abscissa) already covers every cell and speed
        let first = &p.members[..32];
        assert!(first.iter().all(|m| m.bed.seed == 1));
        let spec = FactorialCell::at([-1, -1, -1, 1]);
        for arm in p.members.iter().filter(|m| m.cell.unwrap().coded.is_none()) {
            assert_eq!(arm.v0_m_per_s, V238);
            let partners = p
                .members
                .iter()
                .filter(|m| {
                    m.cell == Some(spec)
                        && m.v0_m_per_s == V238
                        && m.bed == arm.bed
                        && m.impact_offset_m == arm.impact_offset_m
                })
                .count();
            assert_eq!(partners, 1, "{}: one spec-cell partner", arm.id);
        }
        // the inertia arms come last, after every other member
        let first_inertia = p
            .members
            .iter()
            .position(|m| m.cell.unwrap().grain_inertia_factor != 1.0)
            .unwrap();
        assert_eq!(first_inertia, 32 * runs);
        // beds: 5 preparations (A x D corners and the centre) x 4 seeds
        assert_eq!(p.beds().len(), 5 * 4);
    }
}

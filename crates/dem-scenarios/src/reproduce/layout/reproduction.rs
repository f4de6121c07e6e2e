//! The reproduction's member layout: the baseline's v₀ scan and each variant at 238 cm/s,
//! interleaved round by round (first one run of every ensemble, then a second, …, so that a
//! campaign cut short still covers every speed and variant); then, with
//! [`PlanSizes::own_variant_baselines`], each variant's block of beds of its own.

use std::ops::RangeInclusive;

use dem_core::law::{NormalDamping, DEFAULT_TANGENTIAL_STIFFNESS_RATIO};

use crate::reproduce::bed_spec::BedSpec;
use crate::reproduce::parameter::CalibrationTag;
use crate::reproduce::pc04::{V112, V238};
use crate::reproduce::plan::{offsets, Member, Plan, PlanSizes};
use crate::reproduce::variant::{Variant, VARIANT_BLOCK_ORDER};

/// One member before it has its place in the plan.
struct Draft {
    variant: Variant,
    /// Impact speed, m/s.
    v0: f64,
    bed: BedSpec,
    /// Impact abscissa relative to the box's middle, m.
    offset: f64,
    figure_run: bool,
}

/// What every ensemble of one plan shares: its sizes and the variants' seeds and abscissae.
struct Layout<'a> {
    sizes: &'a PlanSizes,
    /// The variants' shared seeds are 1 ..= this.
    variant_seeds: u64,
    /// Impact abscissae of each variant's runs, relative to the middle, m.
    variant_offsets: Vec<f64>,
}

impl<'a> Layout<'a> {
    fn new(sizes: &'a PlanSizes) -> Self {
        Self {
            sizes,
            variant_seeds: sizes.seeds_variant.unwrap_or(sizes.seeds_other),
            variant_offsets: offsets(
                sizes.abscissae_variant.unwrap_or(sizes.abscissae_other),
                sizes.abscissa_spacing_m,
            ),
        }
    }

    /// The spec's bed of `seed` at `height` (d₁; `None`: PC04's N), at the plan's bed preset.
    fn bed(&self, seed: u64, height: Option<f64>) -> BedSpec {
        BedSpec::spec(
            seed,
            self.sizes.width_d1,
            height,
            self.sizes.bed_preset.clone(),
        )
    }

    /// The baseline's ensemble at each speed of the scan: `seeds_112` × `abscissae_112` runs
    /// at 112 cm/s and at the strong speeds, `seeds_other` × `abscissae_other` elsewhere; the
    /// figure run is the middle abscissa of seed 1 at 238 cm/s.
    fn baseline_scan(&self) -> Vec<Vec<Draft>> {
        let sizes = self.sizes;
        let mut ensembles: Vec<Vec<Draft>> = Vec::new();
        for &v0 in &sizes.speeds_m_per_s {
            let (seeds, n) = if v0 == V112 || sizes.strong_speeds_m_per_s.contains(&v0) {
                (sizes.seeds_112, sizes.abscissae_112)
            } else {
                (sizes.seeds_other, sizes.abscissae_other)
            };
            let mut e = Vec::new();
            for seed in 1..=seeds {
                for (k, &x) in offsets(n, sizes.abscissa_spacing_m).iter().enumerate() {
                    e.push(Draft {
                        variant: Variant::Baseline,
                        v0,
                        bed: self.bed(seed, sizes.height_d1),
                        offset: x,
                        figure_run: sizes.figures && v0 == V238 && seed == 1 && k == n / 2,
                    });
                }
            }
            ensembles.push(e);
        }
        ensembles
    }

    /// The bed a run of `variant` drops on: the low bed for `height-65d1`, the
    /// spring-settled one for `loose-cs`, the baseline's otherwise.
    fn variant_bed(&self, variant: Variant, seed: u64) -> BedSpec {
        let b = self.bed(
            seed,
            if variant == Variant::Height65 {
                Some(self.sizes.low_height_d1)
            } else {
                self.sizes.height_d1
            },
        );
        if variant == Variant::LooseCs {
            BedSpec {
                settle_tangential_spring: DEFAULT_TANGENTIAL_STIFFNESS_RATIO,
                ..b
            }
        } else {
            b
        }
    }

    /// The runs of `variant` at 238 cm/s on `seeds`, every variant abscissa on each.
    fn variant_runs(&self, variant: Variant, seeds: RangeInclusive<u64>) -> Vec<Draft> {
        let mut e = Vec::new();
        for seed in seeds {
            for &x in &self.variant_offsets {
                e.push(Draft {
                    variant,
                    v0: V238,
                    bed: self.variant_bed(variant, seed),
                    offset: x,
                    figure_run: false,
                });
            }
        }
        e
    }

    /// Each variant on beds of its own ([`PlanSizes::variant_seeds`]): first the baseline runs
    /// at 238 cm/s that `ensembles` lacks on those seeds, then each variant's runs beyond the
    /// shared seeds, in [`VARIANT_BLOCK_ORDER`].
    fn own_variant_blocks(&self, ensembles: &[Vec<Draft>]) -> Vec<Vec<Draft>> {
        let covered = |seed: u64| {
            ensembles
                .iter()
                .flatten()
                .any(|d| d.variant == Variant::Baseline && d.v0 == V238 && d.bed.seed == seed)
        };
        let last = VARIANT_BLOCK_ORDER.len() as u64 * self.variant_seeds;
        let missing: Vec<u64> = (1..=last).filter(|&s| !covered(s)).collect();
        let mut base = Vec::new();
        for &seed in &missing {
            for &x in &self.variant_offsets {
                base.push(Draft {
                    variant: Variant::Baseline,
                    v0: V238,
                    bed: self.bed(seed, self.sizes.height_d1),
                    offset: x,
                    figure_run: false,
                });
            }
        }
        let mut own = vec![base];
        for v in VARIANT_BLOCK_ORDER {
            // VARIANT_BLOCK_ORDER holds no baseline, so every variant has a block
            if let Some(block) = self.sizes.variant_seeds(v) {
                let start = (*block.start()).max(self.variant_seeds + 1);
                own.push(self.variant_runs(v, start..=*block.end()));
            }
        }
        own
    }
}

/// The drafts of `ensembles` round by round: the first of each, then the second of each, …
fn interleave(ensembles: &[Vec<Draft>]) -> Vec<&Draft> {
    let rounds = ensembles.iter().map(Vec::len).max().unwrap_or(0);
    let mut order: Vec<&Draft> = Vec::new();
    for r in 0..rounds {
        order.extend(ensembles.iter().filter_map(|e| e.get(r)));
    }
    order
}

/// The members of `order`, numbered in that order (`index`, and the id that starts with it).
fn number_members(sizes: &PlanSizes, order: Vec<&Draft>) -> Vec<Member> {
    let mut members = Vec::new();
    for d in order {
        let index = members.len();
        let tag = sizes.parameters.map(|values| CalibrationTag {
            point: None,
            round: 0,
            values,
        });
        let bed = match tag {
            Some(t) => t.values.bed(d.bed.clone()),
            None => d.bed.clone(),
        };
        members.push(Member {
            variant: d.variant,
            dt_s: if d.variant == Variant::HalfDt {
                0.5 * sizes.dt_s
            } else {
                sizes.dt_s
            },
            normal_damping: if d.variant == Variant::TwoSided {
                NormalDamping::TwoSided
            } else {
                NormalDamping::Loading
            },
            figure_run: d.figure_run,
            law: sizes.law,
            calibration: tag,
            ..Member::planned(sizes, index, d.variant.name(), d.v0, bed, d.offset)
        });
    }
    members
}

/// The reproduction's plan of `sizes` (see the module docs).
pub(super) fn plan(sizes: PlanSizes) -> Plan {
    let layout = Layout::new(&sizes);
    let mut ensembles = layout.baseline_scan();
    for variant in [Variant::TwoSided, Variant::Height65, Variant::HalfDt] {
        ensembles.push(layout.variant_runs(variant, 1..=layout.variant_seeds));
    }
    // the loose variant's runs follow the interleaved rounds, so that the members of a plan
    // without them keep their indices and names (its campaign folder resumes into this one)
    let loose = layout.variant_runs(Variant::LooseCs, 1..=layout.variant_seeds);
    let own = if sizes.own_variant_baselines {
        layout.own_variant_blocks(&ensembles)
    } else {
        Vec::new()
    };
    let mut order = interleave(&ensembles);
    order.extend(&loose);
    order.extend(interleave(&own));
    if sizes.law.is_some() {
        // PC04's damping switch and its spring-settled bed have no meaning for another law
        order.retain(|d| !matches!(d.variant, Variant::TwoSided | Variant::LooseCs));
    }
    if sizes.parameters.is_some() {
        // a calibrated set's campaign is the v₀ scan
        order.retain(|d| d.variant == Variant::Baseline);
    }
    let members = number_members(&sizes, order);
    Plan { sizes, members }
}

#[cfg(test)]
mod tests {
    use crate::grains::PROJECTILE;
    use crate::reproduce::pc04::{PC04_SPEEDS_M_PER_S, V112, V238};
    use crate::reproduce::plan::{Member, Plan, PlanSizes, VARIANT_BLOCK_ORDER};
    use crate::reproduce::variant::Variant;
    use dem_core::law::DEFAULT_TANGENTIAL_STIFFNESS_RATIO;

    #[test]
    fn full_plan_has_the_papers_ensembles() {
        let plan = Plan::new(PlanSizes::full());
        let count = |v: Variant, v0: f64| {
            plan.members
                .iter()
                .filter(|m| m.variant == v && m.v0_m_per_s == v0)
                .count()
        };
        assert_eq!(count(Variant::Baseline, V112), 50);
        for v0 in PC04_SPEEDS_M_PER_S.iter().filter(|&&v| v != V112) {
            assert_eq!(count(Variant::Baseline, *v0), 5);
        }
        for v in [
            Variant::TwoSided,
            Variant::Height65,
            Variant::HalfDt,
            Variant::LooseCs,
        ] {
            assert_eq!(count(v, V238), 5);
        }
        // indices are positions, ids unique, half-dt halves dt
        let mut ids: Vec<&str> = plan.members.iter().map(|m| m.id.as_str()).collect();
        assert!(plan.members.iter().enumerate().all(|(i, m)| m.index == i));
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), plan.members.len());
        assert!(plan
            .members
            .iter()
            .filter(|m| m.variant == Variant::HalfDt)
            .all(|m| m.dt_s == 0.5e-6));
        // the first round holds one run of every ensemble; the loose beds come last, so the
        // first 95 members are those of the plan before that variant was added
        assert_eq!(plan.members.len(), 100);
        assert!(plan.members[..95]
            .iter()
            .all(|m| m.variant != Variant::LooseCs && m.bed.settle_tangential_spring == 0.0));
        assert!(plan.members[95..]
            .iter()
            .all(|m| m.variant == Variant::LooseCs
                && m.bed.settle_tangential_spring == DEFAULT_TANGENTIAL_STIFFNESS_RATIO));
        assert_eq!(plan.members[3].id, "0003_baseline_v238_pc04_seed1_x+0mm");
        assert_eq!(
            plan.members[95].id,
            "0095_loose-cs_v238_pc04_cs0.286_seed1_x+0mm"
        );
        // a member written before the field existed reads back as the paper's bed
        let mut old = serde_json::to_value(&plan.members[3]).unwrap();
        old["bed"]
            .as_object_mut()
            .unwrap()
            .remove("settle_tangential_spring");
        let back: Member = serde_json::from_value(old).unwrap();
        assert_eq!(back, plan.members[3]);
        let first: Vec<(Variant, f64)> = plan.members[..10]
            .iter()
            .map(|m| (m.variant, m.v0_m_per_s))
            .collect();
        for v0 in PC04_SPEEDS_M_PER_S {
            assert!(first.contains(&(Variant::Baseline, v0)));
        }
        assert_eq!(plan.members.iter().filter(|m| m.figure_run).count(), 1);
        // abscissae at 112 cm/s are 2D apart and centred (one per round)
        let xs: Vec<f64> = plan
            .members
            .iter()
            .filter(|m| m.v0_m_per_s == V112 && m.bed.seed == 1)
            .map(|m| m.impact_offset_m)
            .collect();
        let d = PROJECTILE.diameter;
        for (x, k) in xs.iter().zip([-2.0, -1.0, 0.0, 1.0, 2.0]) {
            assert!((x - 2.0 * d * k).abs() < 1e-15);
        }
        // ten baseline beds, five low ones, five loose ones
        assert_eq!(plan.beds().len(), 20);
    }

    #[test]
    fn strength_plan_has_its_ensembles_and_pairs() {
        let plan = Plan::new(PlanSizes::strength().with_preset(&crate::step_preset::FAST));
        let count = |v: Variant, v0: f64| {
            plan.members
                .iter()
                .filter(|m| m.variant == v && m.v0_m_per_s == v0)
                .count()
        };
        for v0 in [1.12, 3.00, 4.00] {
            assert_eq!(count(Variant::Baseline, v0), 50, "{v0}");
        }
        // 50 runs on seeds 1-10 and 30 more on 11-16 for the variants' own pairs
        assert_eq!(count(Variant::Baseline, V238), 80);
        for v0 in [1.50, 2.00, 3.63] {
            assert_eq!(count(Variant::Baseline, v0), 10, "{v0}");
        }
        assert_eq!(count(Variant::TwoSided, V238), 20);
        for v in [Variant::HalfDt, Variant::Height65, Variant::LooseCs] {
            assert_eq!(count(v, V238), 40, "{v:?}");
        }
        assert_eq!(plan.members.len(), 400);
        // the shared design's 310 members come first, unchanged: its folder resumes into this
        let mut shared = PlanSizes::strength().with_preset(&crate::step_preset::FAST);
        shared.own_variant_baselines = false;
        let shared_plan = Plan::new(shared.clone());
        assert_eq!(shared_plan.members.len(), 310);
        assert!(plan.members.starts_with(&shared_plan.members));
        assert!(plan.sizes.extends(&shared) && plan.sizes.extends(&plan.sizes));
        assert!(!shared.extends(&plan.sizes));
        // 16 PC04 beds, 8 low ones, 8 loose ones, all prepared at the fast step
        let beds = plan.beds();
        assert_eq!(beds.len(), 32);
        assert!(beds.iter().all(|b| b.key().ends_with("_fast")
            && b.config().relax_dt_s == crate::step_preset::FAST.dt_s
            && b.config().settle_dt_s == crate::step_preset::FAST.dt_s));
        // in the statistics, each variant has 20 runs, each paired by seed and abscissa with
        // a baseline run at 238 cm/s that no other variant pairs with
        let mut partners: Vec<usize> = Vec::new();
        for v in VARIANT_BLOCK_ORDER {
            let used: Vec<&Member> = plan
                .members
                .iter()
                .filter(|m| m.variant == v && plan.in_statistics(m))
                .collect();
            assert_eq!(used.len(), 20, "{v:?}");
            for m in used {
                let partner = plan.members.iter().find(|b| {
                    b.variant == Variant::Baseline
                        && b.v0_m_per_s == V238
                        && b.bed.seed == m.bed.seed
                        && b.impact_offset_m == m.impact_offset_m
                });
                partners.push(partner.expect("a paired baseline run").index);
            }
        }
        let n = partners.len();
        partners.sort_unstable();
        partners.dedup();
        assert_eq!((n, partners.len()), (80, 80), "baseline runs shared");
        assert_eq!(
            plan.members
                .iter()
                .filter(|m| !plan.in_statistics(m))
                .count(),
            60
        );
        assert!(plan
            .members
            .iter()
            .filter(|m| m.variant == Variant::Baseline)
            .all(|m| plan.in_statistics(m)));
        // the paper's campaign is contained in it, but for the fifth seed of the variants other
        // than half-dt (whose own seeds are 5-8)
        let full = Plan::new(PlanSizes::full());
        let keys: Vec<String> = plan.members.iter().map(Member::pair_key).collect();
        let contained = full
            .members
            .iter()
            .filter(|m| keys.contains(&m.pair_key()))
            .count();
        assert_eq!(contained, 97);
        // the same plan at another step pairs one to one, by id and by key
        let other = Plan::new(PlanSizes::full().with_step(8e-6, Default::default()));
        for (a, b) in full.members.iter().zip(&other.members) {
            assert_eq!(a.id, b.id);
            assert_eq!(a.pair_key(), b.pair_key());
        }
    }
}

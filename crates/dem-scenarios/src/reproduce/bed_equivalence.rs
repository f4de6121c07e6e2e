//! Paired equivalence of beds prepared another way (the fast step) against the reference beds
//! of the same fill seeds, on the margins fixed in
//! `docs/coarse_dt_margins.md` ("Beds prepared at the fast step") before any such bed existed.
//!
//! Each pair gives d = (candidate − reference) / mean of the reference over the pairs of the
//! same bed kind; the pooled mean of d, its SE and a TOST at ±margin decide.

use serde::{Deserialize, Serialize};

use crate::bed_contacts::BedContacts;
use crate::stats::summary::Stat;
use crate::stats::tost::{tost, Tost};

/// What a bed is compared on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BedState {
    /// The bed's reference key (kind and seed, without a preset suffix), e.g. `pc04_seed3`.
    pub key: String,
    /// Bed kind: the key without its seed, e.g. `pc04`, `w225_h65`, `pc04_cs0.286`.
    pub kind: String,
    /// Bulk area fraction φ.
    pub area_fraction_bulk: f64,
    /// Height from the half-bulk profile, d₁.
    pub height_over_d1: f64,
    /// Its contact network.
    pub contacts: BedContacts,
}

impl BedState {
    /// The kind of a bed key: everything before `_seed`.
    pub fn kind_of(key: &str) -> String {
        key.rsplit_once("_seed")
            .map_or(key, |(kind, _)| kind)
            .to_string()
    }
}

/// One compared quantity and its margin (a relative difference).
pub struct BedObservable {
    /// Key in the JSON.
    pub key: &'static str,
    /// Label in tables.
    pub label: &'static str,
    /// Margin δ of the relative difference.
    pub margin: f64,
    /// Its value for a bed.
    pub value: fn(&BedState) -> f64,
}

/// The observables of the margins file, in its order.
pub const BED_OBSERVABLES: [BedObservable; 6] = [
    BedObservable {
        key: "area_fraction_bulk",
        label: "phi (bulk)",
        margin: 0.005,
        value: |b| b.area_fraction_bulk,
    },
    BedObservable {
        key: "height_over_d1",
        label: "H / d1",
        margin: 0.005,
        value: |b| b.height_over_d1,
    },
    BedObservable {
        key: "mean_coordination",
        label: "Z",
        margin: 0.02,
        value: |b| b.contacts.mean_coordination,
    },
    BedObservable {
        key: "mean_normal_force",
        label: "<F>",
        margin: 0.03,
        value: |b| b.contacts.mean_normal_force_n,
    },
    BedObservable {
        key: "fraction_above_twice_mean",
        label: "P(F > 2<F>)",
        margin: 0.05,
        value: |b| b.contacts.fraction_above_twice_mean,
    },
    BedObservable {
        key: "fraction_below_half_mean",
        label: "P(F < <F>/2)",
        margin: 0.05,
        value: |b| b.contacts.fraction_below_half_mean,
    },
];

/// Mean relative difference of one bed kind, with its SE (not tested).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KindDifference {
    /// Bed kind.
    pub kind: String,
    /// Pairs of this kind.
    pub n: usize,
    /// Reference mean of the observable over them.
    pub reference_mean: f64,
    /// Mean relative difference.
    pub mean: f64,
    /// Its SE (NaN below two pairs).
    pub se: f64,
}

/// One observable's result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BedObservableResult {
    /// Key (see [`BED_OBSERVABLES`]).
    pub key: String,
    /// Label.
    pub label: String,
    /// Margin of the relative difference.
    pub margin: f64,
    /// TOST over all pairs (`None` below two pairs).
    pub pooled: Option<Tost>,
    /// Per bed kind.
    pub per_kind: Vec<KindDifference>,
}

/// The bed study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BedStudy {
    /// Where the margins were fixed.
    pub margins_file: String,
    /// The pairs' keys.
    pub pairs: Vec<String>,
    /// Each observable.
    pub observables: Vec<BedObservableResult>,
    /// Every observable shown equivalent.
    pub passes: bool,
    /// One sentence.
    pub verdict: String,
    /// The paired beds, reference then candidate, in pair order.
    pub beds: Vec<[BedState; 2]>,
}

/// Compares `candidate` beds with the `reference` beds of the same key.
pub fn compare_beds(reference: &[BedState], candidate: &[BedState]) -> BedStudy {
    let pairs: Vec<(&BedState, &BedState)> = candidate
        .iter()
        .filter_map(|c| reference.iter().find(|r| r.key == c.key).map(|r| (r, c)))
        .collect();
    let mut kinds: Vec<String> = Vec::new();
    for (r, _) in &pairs {
        if !kinds.contains(&r.kind) {
            kinds.push(r.kind.clone());
        }
    }
    let observables: Vec<BedObservableResult> = BED_OBSERVABLES
        .iter()
        .map(|obs| {
            let reference_mean = |kind: &str| {
                Stat::of(
                    pairs
                        .iter()
                        .filter(|(r, _)| r.kind == kind)
                        .map(|(r, _)| (obs.value)(r)),
                )
                .mean
            };
            let means: Vec<(String, f64)> = kinds
                .iter()
                .map(|k| (k.clone(), reference_mean(k)))
                .collect();
            let relative = |r: &BedState, c: &BedState| {
                let m = means
                    .iter()
                    .find(|(k, _)| *k == r.kind)
                    .map_or(f64::NAN, |x| x.1);
                ((obs.value)(c) - (obs.value)(r)) / m
            };
            let d: Vec<f64> = pairs.iter().map(|(r, c)| relative(r, c)).collect();
            let per_kind = means
                .iter()
                .map(|(kind, m)| {
                    let s = Stat::of(
                        pairs
                            .iter()
                            .filter(|(r, _)| r.kind == *kind)
                            .map(|(r, c)| relative(r, c)),
                    );
                    KindDifference {
                        kind: kind.clone(),
                        n: s.n,
                        reference_mean: *m,
                        mean: s.mean,
                        se: s.std / (s.n as f64).sqrt(),
                    }
                })
                .collect();
            BedObservableResult {
                key: obs.key.into(),
                label: obs.label.into(),
                margin: obs.margin,
                pooled: tost(&d, obs.margin),
                per_kind,
            }
        })
        .collect();
    let failing: Vec<&str> = observables
        .iter()
        .filter(|o| !o.pooled.is_some_and(|t| t.equivalent))
        .map(|o| o.label.as_str())
        .collect();
    let passes = !pairs.is_empty() && failing.is_empty();
    let verdict = if pairs.is_empty() {
        "no bed pairs: nothing compared".to_string()
    } else if passes {
        format!(
            "the beds are equivalent on every observable at its margin ({} pairs)",
            pairs.len()
        )
    } else {
        format!(
            "not shown equivalent on {} ({} pairs)",
            failing.join(", "),
            pairs.len()
        )
    };
    BedStudy {
        margins_file: "docs/coarse_dt_margins.md".into(),
        pairs: pairs.iter().map(|(r, _)| r.key.clone()).collect(),
        observables,
        passes,
        verdict,
        beds: pairs
            .iter()
            .map(|(r, c)| [(*r).clone(), (*c).clone()])
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bed(key: &str, phi: f64, z: f64) -> BedState {
        BedState {
            key: key.into(),
            kind: BedState::kind_of(key),
            area_fraction_bulk: phi,
            height_over_d1: 72.0,
            contacts: BedContacts {
                grains: 100,
                particle_contacts: (z * 50.0) as usize,
                wall_contacts: 0,
                mean_coordination: z,
                mean_normal_force_n: 0.01,
                fraction_above_twice_mean: 0.1,
                fraction_below_half_mean: 0.3,
            },
        }
    }

    #[test]
    fn kinds_strip_the_seed() {
        assert_eq!(BedState::kind_of("pc04_seed3"), "pc04");
        assert_eq!(BedState::kind_of("pc04_cs0.286_seed3"), "pc04_cs0.286");
        assert_eq!(BedState::kind_of("w225_h65_seed12"), "w225_h65");
    }

    /// Candidate φ 0.1 % above the reference on every pair, with a small known scatter:
    /// equivalent at ±0.5 %; Z 5 % below: not equivalent at ±2 %.
    #[test]
    fn known_shifts_pass_and_fail() {
        let reference: Vec<BedState> = (1..=8)
            .map(|s| bed(&format!("pc04_seed{s}"), 0.84, 4.0))
            .collect();
        let candidate: Vec<BedState> = (1..=8)
            .map(|s| {
                let wobble = if s % 2 == 0 { 1e-4 } else { -1e-4 };
                bed(
                    &format!("pc04_seed{s}"),
                    0.84 * (1.001 + wobble),
                    4.0 * 0.95,
                )
            })
            .collect();
        let study = compare_beds(&reference, &candidate);
        assert_eq!(study.pairs.len(), 8);
        let phi = study.observables[0].pooled.unwrap();
        approx::assert_relative_eq!(phi.mean, 0.001, max_relative = 1e-9);
        assert!(phi.equivalent);
        let z = study.observables[2].pooled.unwrap();
        approx::assert_relative_eq!(z.mean, -0.05, max_relative = 1e-9);
        assert!(!z.equivalent);
        assert!(!study.passes);
        assert!(study.verdict.contains("Z"), "{}", study.verdict);
    }

    /// Z with a scatter across the pairs (±0.4 % alternating, SE 0.001 512), so the t test
    /// decides, not the zero-SE branch: shifts of −1.7 % and −1.8 % at ±2 % give t = 1.984
    /// and 1.323 with 7 dof, p = 0.0438 (equivalent) and 0.1137 (not), and −5 % fails.
    #[test]
    fn the_t_test_decides_near_the_margin() {
        let reference: Vec<BedState> = (1..=8)
            .map(|s| bed(&format!("pc04_seed{s}"), 0.84, 4.0))
            .collect();
        let with_shift = |shift: f64| {
            let candidate: Vec<BedState> = (1..=8)
                .map(|s| {
                    let wobble = if s % 2 == 0 { 0.004 } else { -0.004 };
                    bed(&format!("pc04_seed{s}"), 0.84, 4.0 * (1.0 + shift + wobble))
                })
                .collect();
            compare_beds(&reference, &candidate).observables[2]
                .pooled
                .unwrap()
        };
        let se = 0.004 * (8.0f64 / 7.0).sqrt() / 8.0f64.sqrt();
        for (shift, p, equivalent) in [
            (-0.017, 0.043_81, true),
            (-0.018, 0.113_73, false),
            (-0.05, 1.0, false),
        ] {
            let z = with_shift(shift);
            approx::assert_relative_eq!(z.mean, shift, max_relative = 1e-9);
            approx::assert_relative_eq!(z.se, se, max_relative = 1e-9);
            assert_eq!(z.dof, Some(7.0));
            assert!((z.p - p).abs() < 1e-4, "shift {shift}: {z:?}");
            assert_eq!(z.equivalent, equivalent, "shift {shift}: {z:?}");
        }
    }

    /// Beds that agree within a small scatter pass on every observable, and the verdict says
    /// so with the pair count.
    #[test]
    fn agreeing_beds_pass() {
        let reference: Vec<BedState> = (1..=8)
            .map(|s| bed(&format!("pc04_seed{s}"), 0.84, 4.0))
            .collect();
        let candidate: Vec<BedState> = (1..=8)
            .map(|s| {
                let wobble = if s % 2 == 0 { 1e-4 } else { -1e-4 };
                bed(
                    &format!("pc04_seed{s}"),
                    0.84 * (1.0 + wobble),
                    4.0 * (1.0 - wobble),
                )
            })
            .collect();
        let study = compare_beds(&reference, &candidate);
        assert_eq!(study.pairs.len(), 8);
        assert!(study
            .observables
            .iter()
            .all(|o| o.pooled.is_some_and(|t| t.equivalent)));
        assert!(study.passes);
        assert!(
            study.verdict.contains("equivalent on every observable")
                && study.verdict.contains("8 pairs"),
            "{}",
            study.verdict
        );
    }

    #[test]
    fn unpaired_beds_are_left_out() {
        let reference = vec![bed("pc04_seed1", 0.84, 4.0)];
        let candidate = vec![bed("pc04_seed2", 0.84, 4.0)];
        let study = compare_beds(&reference, &candidate);
        assert!(study.pairs.is_empty());
        assert!(!study.passes);
    }
}

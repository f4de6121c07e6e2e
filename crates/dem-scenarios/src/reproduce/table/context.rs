//! What every part of the table reads: the members in the statistics, their ensembles, and
//! the small readers and pairings the rows share.

use crate::reproduce::ensemble::Group;
use crate::reproduce::pc04::V238;
use crate::reproduce::result::MemberResult;
use crate::reproduce::variant::Variant;
use crate::stats::summary::Stat;

/// The members in the statistics and their ensembles, as every row reads them.
pub(super) struct Context<'a> {
    /// The members [`Plan::in_statistics`](crate::reproduce::plan::Plan::in_statistics)
    /// keeps, in plan order.
    pub results: &'a [MemberResult],
    /// Every ensemble (variant, v₀) of `results`, in plan order.
    pub groups: &'a [Group],
    /// The baseline's ensembles, one per speed of the scan.
    pub base: Vec<&'a Group>,
}

impl<'a> Context<'a> {
    /// The context of `results` and their `groups`.
    pub fn new(results: &'a [MemberResult], groups: &'a [Group]) -> Self {
        let base: Vec<&Group> = groups
            .iter()
            .filter(|g| g.variant == Variant::Baseline)
            .collect();
        Self {
            results,
            groups,
            base,
        }
    }

    /// The ensemble of `variant` at `v0` (m/s), if it has runs.
    pub fn at(&self, variant: Variant, v0: f64) -> Option<&'a Group> {
        self.groups
            .iter()
            .find(|g| g.variant == variant && g.v0_m_per_s == v0)
    }
}

/// A bed property (`value`) over the distinct beds the members of `variant` at 238 cm/s
/// dropped on.
pub(super) fn variant_beds(
    results: &[MemberResult],
    variant: Variant,
    value: fn(&MemberResult) -> f64,
) -> Stat {
    Stat::of(
        distinct_beds(runs_at_238(results, variant))
            .iter()
            .map(|r| value(r)),
    )
}

/// The bulk area fraction φ of a member's bed.
pub(super) fn bed_phi(r: &MemberResult) -> f64 {
    r.bed.area_fraction_bulk
}

/// The members of `variant` at 238 cm/s, in plan order.
pub(super) fn runs_at_238(
    results: &[MemberResult],
    variant: Variant,
) -> impl Iterator<Item = &MemberResult> + '_ {
    results
        .iter()
        .filter(move |r| r.member.variant == variant && r.member.v0_m_per_s == V238)
}

/// Relative change x_v/x_b − 1 of each variant run against the baseline run with the same
/// key, for the keys both have (`variant`, `baseline`: (key, x) per run). Unmatched runs are
/// left out; non-finite changes are not counted.
pub(super) fn paired_change<K: PartialEq>(variant: &[(K, f64)], baseline: &[(K, f64)]) -> Stat {
    Stat::of(variant.iter().filter_map(|(k, x)| {
        baseline
            .iter()
            .find(|(kb, _)| kb == k)
            .map(|(_, xb)| x / xb - 1.0)
    }))
}

/// [`paired_change`] of `value` for the runs of `variant` at 238 cm/s against the baseline
/// runs there, paired by bed seed and impact abscissa: the pair shares the bed's seeded
/// preparation (the very same bed for the damping and dt variants), so the bed-to-bed scatter
/// cancels. The chaotic run-to-run scatter does not: another dt or law on the same bed is
/// another trajectory, and single runs on one bed differ by about as much as runs on
/// different beds (docs/results/README.md, "reproduction/").
pub(super) fn paired_vs_baseline(
    results: &[MemberResult],
    variant: Variant,
    value: fn(&MemberResult) -> f64,
) -> Stat {
    let runs = |v: Variant| -> Vec<((u64, f64), f64)> {
        runs_at_238(results, v)
            .map(|r| ((r.member.bed.seed, r.member.impact_offset_m), value(r)))
            .collect()
    };
    paired_change(&runs(variant), &runs(Variant::Baseline))
}

/// A/g of the penetration-window parabola.
pub(super) fn accel_over_g(r: &MemberResult) -> f64 {
    r.summary.accel_over_g_parabola
}

/// Depth at the end of the run, m.
pub(super) fn depth_final(r: &MemberResult) -> f64 {
    r.summary.depth_final_m
}

/// The first member on each distinct bed (by its preparation key), in order.
pub(super) fn distinct_beds<'a>(
    members: impl Iterator<Item = &'a MemberResult>,
) -> Vec<&'a MemberResult> {
    let mut seen: Vec<String> = Vec::new();
    members
        .filter(|r| {
            let key = r.member.bed.key();
            let new = !seen.contains(&key);
            if new {
                seen.push(key);
            }
            new
        })
        .collect()
}

/// Whether `x` is defined and within `band` (both ends included).
pub(super) fn in_band(x: Option<f64>, band: [f64; 2]) -> bool {
    x.is_some_and(|v| v >= band[0] && v <= band[1])
}

/// v (m/s) in cm/s, rounded at 1e-6 cm/s (so that 2.38 m/s reads 238 exactly).
pub(super) fn cm(v: f64) -> f64 {
    (v * 100.0 * 1e6).round() / 1e6
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairing_cancels_the_bed_scatter() {
        // three beds whose α differs by a factor 4; the variant is 10 % above on each bed,
        // and runs on bed 2 only once, plus a bed the baseline never saw
        let baseline = [(1, 1.0), (2, 2.0), (3, 4.0)];
        let variant = [(3, 4.4), (1, 1.1), (9, 100.0)];
        let p = paired_change(&variant, &baseline);
        assert_eq!(p.n, 2);
        assert!((p.mean - 0.1).abs() < 1e-12, "{p:?}");
        assert!(p.std.abs() < 1e-12, "{p:?}");
        // unpaired, the same runs read +18 % (mean 2.75 vs 2.33, bed 9 left out)
        let unpaired = (4.4 + 1.1) / 2.0 / ((1.0 + 2.0 + 4.0) / 3.0) - 1.0;
        assert!(unpaired > 0.15);
        // a run against itself changes nothing; no partner gives no pair
        assert_eq!(paired_change(&baseline, &baseline).mean, 0.0);
        assert_eq!(paired_change(&[(7, 1.0)], &baseline).n, 0);
    }
}

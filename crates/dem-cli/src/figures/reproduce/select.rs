//! Which ensemble and which run a figure shows.

use dem_scenarios::reproduce::ensemble::Group;
use dem_scenarios::reproduce::member::MemberResult;
use dem_scenarios::reproduce::plan::Variant;

/// The baseline ensemble at `v0` (m/s), if any.
pub fn baseline(all: &[Group], v0: f64) -> Option<&Group> {
    all.iter()
        .find(|g| g.variant == Variant::Baseline && g.v0_m_per_s == v0)
}

/// The baseline member at `v0` (m/s) that kept the figure data, if any.
pub fn figure_run(results: &[MemberResult], v0: f64) -> Option<&MemberResult> {
    results.iter().find(|r| {
        r.member.variant == Variant::Baseline && r.member.v0_m_per_s == v0 && r.figure.is_some()
    })
}

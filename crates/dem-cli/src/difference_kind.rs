//! How the equivalence study shows a paired difference: relative kinds in %, absolute ones
//! as they are.

use dem_scenarios::reproduce::equivalence::DifferenceKind;

/// `x` in the unit the table and the figure use: % for relative kinds.
pub fn shown(kind: DifferenceKind, x: f64) -> f64 {
    match kind {
        DifferenceKind::Absolute => x,
        _ => 100.0 * x,
    }
}

/// The unit suffix of [`shown`] values: " %" for relative kinds, none for absolute ones.
pub fn unit(kind: DifferenceKind) -> &'static str {
    match kind {
        DifferenceKind::Absolute => "",
        _ => " %",
    }
}

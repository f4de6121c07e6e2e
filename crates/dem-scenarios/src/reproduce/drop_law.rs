//! The law a sensitivity or calibration drop runs under: PC04's with other parameters, split
//! at the walls or at the projectile, or with a tangential spring.

use dem_core::law::{CundallStrackLaw, Pc04Law, SpeciesSplitLaw, WallSplitLaw};

/// The law a sensitivity or calibration drop runs under (each a monomorphised drop).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DropLaw {
    /// PC04's law, possibly with other parameters.
    Pc04(Pc04Law),
    /// Another friction at the walls than between particles.
    WallSplit(WallSplitLaw<Pc04Law>),
    /// PC04's law with a tangential spring.
    CundallStrack(CundallStrackLaw),
    /// Another law (friction) for the projectile's contacts than for the grains' (a
    /// calibration point, [`crate::calibrate`]).
    SpeciesSplit(SpeciesSplitLaw<Pc04Law>),
}

//! The law a sensitivity drop runs under: PC04's with other parameters, split at the walls,
//! or with a tangential spring.

use dem_core::law::{CundallStrackLaw, Pc04Law, WallSplitLaw};

/// The law a sensitivity drop runs under (each a monomorphised drop).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DropLaw {
    /// PC04's law, possibly with other parameters.
    Pc04(Pc04Law),
    /// Another friction at the walls than between particles.
    WallSplit(WallSplitLaw<Pc04Law>),
    /// PC04's law with a tangential spring.
    CundallStrack(CundallStrackLaw),
}

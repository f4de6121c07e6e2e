//! The one dispatch over the contact laws this crate runs: [`match_law!`](crate::match_law).
//!
//! Two sets of laws are spelled by enums whose every variant holds one law type:
//! - the shipped laws, PC04's, Cundall–Strack and Hertz–Mindlin: a law file's
//!   [`LawSpec`](crate::law_file::LawSpec) (the law) and a bed file's
//!   [`LoadedBed`](crate::bed_file::LoadedBed) (a world under it), by the same variant names;
//! - the laws of a sensitivity or calibration drop,
//!   [`DropLaw`](crate::reproduce::drop_law::DropLaw): PC04's, PC04's split at the walls or at
//!   the projectile, Cundall–Strack.
//!
//! Code that works under any law (a drop, a bed preparation, a snapshot) is generic and
//! monomorphised once per law; `match_law!` is the one place each set's variants are listed,
//! so that adding a law is one line here and a variant in its enums, and a call site says what
//! it does with the law once instead of once per law.
//!
//! It is a macro, not a visitor trait, because the arms differ in their bounds (a
//! [`WallSplitLaw`](dem_core::law::WallSplitLaw) has no serde form, a snapshot needs one), and
//! because the bodies use `?`, locals and `&mut` borrows that a visitor would have to carry in
//! a struct of its own at every call site.

/// Runs `body` with `x` bound to the law (or the world) inside `value`, whichever variant it
/// is: one `match` arm per law, each compiled for its own law type.
///
/// `match_law!(LawSpec, value, |x| body)` and `match_law!(LoadedBed, value, |x| body)` go over
/// the shipped laws (`Pc04`, `CundallStrack`, `HertzMindlin`); `match_law!(DropLaw, value,
/// |x| body)` over a sensitivity or calibration drop's (`Pc04`, `WallSplit`, `CundallStrack`,
/// `SpeciesSplit`). The enum's
/// name must be in scope where it is used. `value` may be a reference (the arms then bind
/// references).
///
/// ```
/// use dem_core::law::ContactLaw;
/// use dem_scenarios::law_file::LawSpec;
/// let spec = LawSpec::from_toml("kind = \"hertz_mindlin\"\n", "x.toml").unwrap();
/// let name = dem_scenarios::match_law!(LawSpec, &spec, |law| law.name());
/// assert_eq!(name, spec.name());
/// ```
#[macro_export]
macro_rules! match_law {
    (DropLaw, $value:expr, |$x:ident| $body:expr) => {
        match $value {
            DropLaw::Pc04($x) => $body,
            DropLaw::WallSplit($x) => $body,
            DropLaw::CundallStrack($x) => $body,
            DropLaw::SpeciesSplit($x) => $body,
        }
    };
    ($shipped:ident, $value:expr, |$x:ident| $body:expr) => {
        match $value {
            $shipped::Pc04($x) => $body,
            $shipped::CundallStrack($x) => $body,
            $shipped::HertzMindlin($x) => $body,
        }
    };
}

//! Contact laws named in a TOML file (`dem bed|drop|bench --law FILE.toml`): a `kind` and the
//! law's parameters, SI units; a missing parameter takes the law's default.
//!
//! ```toml
//! kind = "hertz_mindlin"     # or "pc04", "cundall_strack"
//! youngs_modulus = 63e9      # Pa
//! poisson_ratio = 0.23
//! restitution = 0.9
//! friction = 0.28
//! ```
//!
//! `kind = "pc04"` takes [`Pc04Law`]'s fields (`stiffness`, `normal_damping_rate`,
//! `tangential_damping_rate`, `friction`, `normal_damping = "Loading" | "TwoSided"`);
//! `kind = "cundall_strack"` takes `tangential_stiffness_ratio` and a `[base]` table of PC04's
//! fields; `kind = "hertz_mindlin"` takes [`HertzMindlinLaw`]'s.

use std::path::Path;

use dem_core::law::{ContactLaw, CundallStrackLaw, HertzMindlinLaw, Pc04Law};
use serde::{Deserialize, Serialize};

use crate::error::ScenarioError;

/// Largest law file read, bytes.
pub const MAX_LAW_FILE_BYTES: u64 = 1 << 16;

/// A contact law and its parameters, as a law file names it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LawSpec {
    /// PC04's law ([`Pc04Law`]).
    Pc04(Pc04Law),
    /// PC04's law with a Cundall–Strack tangential spring ([`CundallStrackLaw`]).
    CundallStrack(CundallStrackLaw),
    /// Hertz–Mindlin ([`HertzMindlinLaw`]).
    HertzMindlin(HertzMindlinLaw),
}

impl LawSpec {
    /// Parses a law file's text (`name` in messages) and validates the law.
    ///
    /// ```
    /// use dem_scenarios::law_file::LawSpec;
    /// let spec = LawSpec::from_toml("kind = \"hertz_mindlin\"\nyoungs_modulus = 2e8\n", "soft.toml").unwrap();
    /// let LawSpec::HertzMindlin(law) = spec else { unreachable!() };
    /// assert_eq!((law.youngs_modulus, law.poisson_ratio), (2e8, 0.23));
    /// let bad = LawSpec::from_toml("kind = \"pc04\"\nstiffness = -5.0\n", "bad.toml").unwrap_err();
    /// assert!(bad.to_string().contains("law.stiffness"));
    /// ```
    pub fn from_toml(text: &str, name: &str) -> Result<Self, ScenarioError> {
        // the tagged enum buffers the table and loses the spans (a type error was reported at
        // line 0 with no field): `kind` is read first, then the law from the spanned table
        let fail = |span: Option<std::ops::Range<usize>>, reason: String| {
            let line = span.map_or(0, |s| line_of(text, s.start));
            ScenarioError::Parse {
                path: name.into(),
                line,
                reason: format!(
                    "{reason} (a law file needs kind = \"pc04\", \"cundall_strack\" or \"hertz_mindlin\" and that law's parameters)"
                ),
            }
        };
        let mut root =
            toml::de::DeTable::parse(text).map_err(|e| fail(e.span(), e.message().to_string()))?;
        let whole = root.span();
        let kind = root.get_mut().remove("kind");
        let fields = spanned_fields(root.get_ref());
        let field_of = |e: &toml::de::Error| {
            e.span()
                .and_then(|s| fields.iter().find(|(_, f)| f.contains(&s.start)))
                .map_or_else(String::new, |(k, _)| format!("{k}: "))
        };
        let de = toml::de::Deserializer::from(root);
        let law = |e: toml::de::Error| fail(e.span(), format!("{}{}", field_of(&e), e.message()));
        let spec = match kind.as_ref().map(|k| (k.get_ref(), k.span())) {
            Some((toml::de::DeValue::String(k), _)) if k == "pc04" => {
                Self::Pc04(Pc04Law::deserialize(de).map_err(law)?)
            }
            Some((toml::de::DeValue::String(k), _)) if k == "cundall_strack" => {
                Self::CundallStrack(CundallStrackLaw::deserialize(de).map_err(law)?)
            }
            Some((toml::de::DeValue::String(k), _)) if k == "hertz_mindlin" => {
                Self::HertzMindlin(HertzMindlinLaw::deserialize(de).map_err(law)?)
            }
            Some((_, span)) => return Err(fail(Some(span), "kind: unknown law".into())),
            None => return Err(fail(Some(whole), "missing field `kind`".into())),
        };
        spec.validate()?;
        Ok(spec)
    }

    /// Reads and parses a law file (at most [`MAX_LAW_FILE_BYTES`]).
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = crate::text_file::read_bounded(path, MAX_LAW_FILE_BYTES, "law file")?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Checks the law's parameters (the field is named).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        crate::match_law!(LawSpec, self, |l| l.validate()?);
        Ok(())
    }

    /// The law's report name.
    pub fn name(&self) -> String {
        crate::match_law!(LawSpec, self, |l| l.name())
    }
}

/// 1-based line of byte `at` of `text`.
pub(crate) fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())].lines().count().max(1)
}

/// Every key of `table` and of its sub-tables (dotted), with the span of its value.
fn spanned_fields(table: &toml::de::DeTable<'_>) -> Vec<(String, std::ops::Range<usize>)> {
    let mut out = Vec::new();
    for (key, value) in table {
        if let toml::de::DeValue::Table(sub) = value.get_ref() {
            for (k, span) in spanned_fields(sub) {
                out.push((format!("{}.{k}", key.get_ref()), span));
            }
        }
        out.push((key.get_ref().to_string(), value.span()));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_kind_parses_and_missing_fields_take_defaults() {
        let hm =
            LawSpec::from_toml("kind = \"hertz_mindlin\"\nyoungs_modulus = 5e9\n", "x").unwrap();
        assert_eq!(
            hm,
            LawSpec::HertzMindlin(HertzMindlinLaw {
                youngs_modulus: 5e9,
                ..HertzMindlinLaw::glass()
            })
        );
        let pc =
            LawSpec::from_toml("kind = \"pc04\"\nnormal_damping = \"TwoSided\"\n", "x").unwrap();
        assert_eq!(
            pc,
            LawSpec::Pc04(
                Pc04Law::paper().with_normal_damping(dem_core::law::NormalDamping::TwoSided)
            )
        );
        let cs = LawSpec::from_toml(
            "kind = \"cundall_strack\"\ntangential_stiffness_ratio = 0.5\n[base]\nfriction = 0.5\n",
            "x",
        )
        .unwrap();
        let LawSpec::CundallStrack(cs) = cs else {
            panic!("{cs:?}")
        };
        assert_eq!(cs.tangential_stiffness_ratio, 0.5);
        assert_eq!(cs.base.friction, 0.5);
        assert_eq!(cs.base.stiffness, 3.2e3);
    }

    #[test]
    fn bad_files_name_what_is_wrong() {
        for (text, needle) in [
            ("youngs_modulus = 5e9\n", "kind"),
            ("kind = \"hooke\"\n", "kind"),
            ("kind = \"hertz_mindlin\"\nyoung = 5e9\n", "young"),
            (
                "kind = \"hertz_mindlin\"\npoisson_ratio = 0.7\n",
                "law.poisson_ratio",
            ),
            ("kind = \"pc04\"\nstiffness = -5.0\n", "law.stiffness"),
            // a type error names its line and field (it said line 0, no field)
            (
                "kind = \"pc04\"\n\nstiffness = \"soft\"\n",
                "law.toml:3: stiffness: invalid type",
            ),
            (
                "kind = \"cundall_strack\"\n[base]\nfriction = true\n",
                "law.toml:3: base.friction: invalid type",
            ),
        ] {
            let e = LawSpec::from_toml(text, "law.toml")
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle), "{text:?}: {e}");
        }
    }
}

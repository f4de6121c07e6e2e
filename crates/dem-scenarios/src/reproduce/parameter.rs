//! The parameters a calibration ([`crate::calibrate`]) can vary, their physical ranges, and what a set of values
//! changes in a member: the drop's law (k, γ_n, γ_s, μ between grains and at the walls, μ at
//! the projectile) and the bed's preparation (its packing through the preparation's friction).

use serde::{Deserialize, Serialize};

use dem_core::law::{Pc04Law, SpeciesSplitLaw, DEFAULT_TANGENTIAL_STIFFNESS_RATIO};

use crate::error::ScenarioError;
use crate::grains::SPECIES_PROJECTILE;
use crate::reproduce::bed_spec::BedSpec;
use crate::reproduce::drop_law::DropLaw;

/// `PlanSizes::mode` of a calibration's plan.
pub const MODE: &str = "calibration";
/// `PlanSizes::mode` of a campaign at a calibrated parameter set
/// ([`PlanSizes::calibrated`](crate::reproduce::plan::PlanSizes::calibrated)).
pub const CALIBRATED_MODE: &str = "calibrated";

/// One parameter a calibration can vary.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Parameter {
    /// Normal stiffness k, N/m (grain–grain, grain–wall, projectile).
    Stiffness,
    /// Normal damping rate γ_n, 1/s.
    NormalDampingRate,
    /// Tangential damping rate γ_s, 1/s.
    TangentialDampingRate,
    /// Coulomb coefficient μ between grains and between grains and the walls.
    GrainFriction,
    /// Coulomb coefficient μ of the projectile's contacts.
    ProjectileFriction,
    /// The bed's packing through its preparation: the Coulomb coefficient μ of collapse,
    /// drag and relaxation with a Cundall–Strack spring k_t = 2k/7 (the sensitivity study's
    /// loose bed at μ = 1); 0 is the spec's preparation (PC04's law, no spring).
    PreparationFriction,
}

impl Parameter {
    /// Every parameter, in the order of a point's coordinates.
    pub const ALL: [Parameter; 6] = [
        Parameter::Stiffness,
        Parameter::NormalDampingRate,
        Parameter::TangentialDampingRate,
        Parameter::GrainFriction,
        Parameter::ProjectileFriction,
        Parameter::PreparationFriction,
    ];

    /// The key in a calibration file's `[parameters]` table.
    pub fn key(self) -> &'static str {
        match self {
            Parameter::Stiffness => "stiffness",
            Parameter::NormalDampingRate => "normal_damping_rate",
            Parameter::TangentialDampingRate => "tangential_damping_rate",
            Parameter::GrainFriction => "grain_friction",
            Parameter::ProjectileFriction => "projectile_friction",
            Parameter::PreparationFriction => "preparation_friction",
        }
    }

    /// Short symbol with its unit, for tables and axes.
    pub fn label(self) -> &'static str {
        match self {
            Parameter::Stiffness => "k (N/m)",
            Parameter::NormalDampingRate => "gamma_n (1/s)",
            Parameter::TangentialDampingRate => "gamma_s (1/s)",
            Parameter::GrainFriction => "mu grains",
            Parameter::ProjectileFriction => "mu projectile",
            Parameter::PreparationFriction => "mu preparation",
        }
    }

    /// PC04's value (for the preparation: 0, the spec's bed).
    pub fn paper_value(self) -> f64 {
        let law = Pc04Law::paper();
        match self {
            Parameter::Stiffness => law.stiffness,
            Parameter::NormalDampingRate => law.normal_damping_rate,
            Parameter::TangentialDampingRate => law.tangential_damping_rate,
            Parameter::GrainFriction | Parameter::ProjectileFriction => law.friction,
            Parameter::PreparationFriction => 0.0,
        }
    }

    /// The physical range a calibration file may ask for, inclusive: rates and stiffness
    /// within a factor 100 of PC04's (the time-step guard bounds k and γ_n further at the
    /// run's step), μ in [0, 2].
    pub fn allowed(self) -> (f64, f64) {
        match self {
            Parameter::Stiffness
            | Parameter::NormalDampingRate
            | Parameter::TangentialDampingRate => {
                (self.paper_value() / 100.0, self.paper_value() * 100.0)
            }
            _ => (0.0, 2.0),
        }
    }

    /// Whether the parameter is searched on a logarithmic scale (the rates and the
    /// stiffness, which a reader scales by factors) rather than a linear one (the μ's).
    pub fn log_scale(self) -> bool {
        matches!(
            self,
            Parameter::Stiffness | Parameter::NormalDampingRate | Parameter::TangentialDampingRate
        )
    }
}

/// The values of every parameter at one point (SI units), PC04's where a calibration does not
/// vary them. As a file (`dem reproduce --parameters FILE.toml`, and a calibration's
/// `best_parameters.toml`): the keys of [`Parameter::key`], each optional.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ParameterValues {
    /// Normal stiffness k, N/m.
    pub stiffness: f64,
    /// Normal damping rate γ_n, 1/s.
    pub normal_damping_rate: f64,
    /// Tangential damping rate γ_s, 1/s.
    pub tangential_damping_rate: f64,
    /// μ between grains and at the walls.
    pub grain_friction: f64,
    /// μ of the projectile's contacts.
    pub projectile_friction: f64,
    /// μ of the bed's preparation (0: the spec's preparation).
    pub preparation_friction: f64,
}

impl Default for ParameterValues {
    fn default() -> Self {
        Self::paper()
    }
}

impl ParameterValues {
    /// PC04's parameters and the spec's bed.
    pub fn paper() -> Self {
        let mut v = Self {
            stiffness: 0.0,
            normal_damping_rate: 0.0,
            tangential_damping_rate: 0.0,
            grain_friction: 0.0,
            projectile_friction: 0.0,
            preparation_friction: 0.0,
        };
        for p in Parameter::ALL {
            *v.get_mut(p) = p.paper_value();
        }
        v
    }

    /// Parses a parameter file's text (`name` in messages) and checks every value against
    /// [`Parameter::allowed`].
    pub fn from_toml(text: &str, name: &str) -> Result<Self, ScenarioError> {
        let v: Self = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            path: name.into(),
            line: e
                .span()
                .map_or(0, |s| crate::law_file::line_of(text, s.start)),
            reason: format!(
                "{} (a parameter file holds some of {})",
                e.message(),
                Parameter::ALL.map(|p| p.key()).join(", ")
            ),
        })?;
        for p in Parameter::ALL {
            let (lo, hi) = p.allowed();
            let x = v.get(p);
            if !(x.is_finite() && lo <= x && x <= hi) {
                return Err(ScenarioError::invalid(p.key(), x, format!("{lo} to {hi}")));
            }
        }
        Ok(v)
    }

    /// Reads a parameter file (at most 64 kB: a longer one is refused by its size).
    pub fn load(path: &std::path::Path) -> Result<Self, ScenarioError> {
        let text = crate::text_file::read_bounded(path, 1 << 16, "parameter file")?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// The values as a parameter file's text (every key).
    pub fn to_toml(&self) -> String {
        Parameter::ALL
            .iter()
            .map(|&p| format!("{} = {:e}\n", p.key(), self.get(p)))
            .collect()
    }

    /// The value of `p`.
    pub fn get(&self, p: Parameter) -> f64 {
        match p {
            Parameter::Stiffness => self.stiffness,
            Parameter::NormalDampingRate => self.normal_damping_rate,
            Parameter::TangentialDampingRate => self.tangential_damping_rate,
            Parameter::GrainFriction => self.grain_friction,
            Parameter::ProjectileFriction => self.projectile_friction,
            Parameter::PreparationFriction => self.preparation_friction,
        }
    }

    /// The value of `p`, to set.
    pub fn get_mut(&mut self, p: Parameter) -> &mut f64 {
        match p {
            Parameter::Stiffness => &mut self.stiffness,
            Parameter::NormalDampingRate => &mut self.normal_damping_rate,
            Parameter::TangentialDampingRate => &mut self.tangential_damping_rate,
            Parameter::GrainFriction => &mut self.grain_friction,
            Parameter::ProjectileFriction => &mut self.projectile_friction,
            Parameter::PreparationFriction => &mut self.preparation_friction,
        }
    }

    /// The grains' law (grain–grain and grain–wall contacts) with `base`'s damping variant.
    pub fn grain_law(&self, base: Pc04Law) -> Pc04Law {
        Pc04Law {
            stiffness: self.stiffness,
            normal_damping_rate: self.normal_damping_rate,
            tangential_damping_rate: self.tangential_damping_rate,
            friction: self.grain_friction,
            ..base
        }
    }

    /// The drop's law: the grains' law, and the same with the projectile's μ for every
    /// contact of the projectile (always split, so that the response is smooth in μ).
    pub fn drop_law(&self, base: Pc04Law) -> DropLaw {
        let grains = self.grain_law(base);
        DropLaw::SpeciesSplit(SpeciesSplitLaw {
            others: grains,
            species: SPECIES_PROJECTILE,
            with_species: Pc04Law {
                friction: self.projectile_friction,
                ..grains
            },
        })
    }

    /// The bed of a run at these values on the spec's bed `base` (same seed): the spec's
    /// preparation at μ_prep = 0, else one with a Cundall–Strack spring and μ_prep in
    /// collapse, drag and relaxation (as the sensitivity study's loose bed).
    pub fn bed(&self, base: BedSpec) -> BedSpec {
        if self.preparation_friction > 0.0 {
            BedSpec {
                settle_tangential_spring: DEFAULT_TANGENTIAL_STIFFNESS_RATIO,
                settle_friction: Some(self.preparation_friction),
                relax_under_settle_law: true,
                ..base
            }
        } else {
            base
        }
    }
}

/// What a member runs at when not at PC04's parameters: a calibration's ([`crate::calibrate`])
/// design point's values and which point of which round it belongs to, or (`point: None`)
/// the synthetic check's truth or a campaign at a calibrated set.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibrationTag {
    /// Design point index (`None`: the synthetic truth ensemble).
    pub point: Option<usize>,
    /// Round of the sequential design it was added in (0: the start).
    pub round: usize,
    /// The parameter values.
    pub values: ParameterValues,
}

#[cfg(test)]
mod tests {
    use super::*;
    use dem_core::law::ContactLaw;

    #[test]
    fn the_paper_point_is_pc04s_law_and_the_specs_bed() {
        let v = ParameterValues::paper();
        assert_eq!(v.grain_law(Pc04Law::paper()), Pc04Law::paper());
        let DropLaw::SpeciesSplit(split) = v.drop_law(Pc04Law::paper()) else {
            panic!("a calibration drop splits at the projectile")
        };
        assert_eq!(
            (split.others, split.with_species),
            (Pc04Law::paper(), Pc04Law::paper())
        );
        assert_eq!(split.species, SPECIES_PROJECTILE);
        let base = BedSpec::spec(3, 30.0, Some(34.0), None);
        assert_eq!(v.bed(base.clone()), base);
        for p in Parameter::ALL {
            let (lo, hi) = p.allowed();
            assert!(lo <= p.paper_value() && p.paper_value() <= hi, "{p:?}");
        }
    }

    #[test]
    fn a_parameter_file_reads_back_what_it_wrote_and_names_a_bad_value() {
        let mut v = ParameterValues::paper();
        v.grain_friction = 0.61;
        v.stiffness = 5.5e3;
        let back = ParameterValues::from_toml(&v.to_toml(), "p.toml").unwrap();
        assert_eq!(back, v);
        assert_eq!(
            ParameterValues::from_toml("grain_friction = 0.5\n", "p.toml").unwrap(),
            ParameterValues {
                grain_friction: 0.5,
                ..ParameterValues::paper()
            }
        );
        let e = ParameterValues::from_toml("grain_friction = 5.0\n", "p.toml").unwrap_err();
        assert!(
            e.to_string().contains("grain_friction") && e.to_string().contains("0 to 2"),
            "{e}"
        );
        let e = ParameterValues::from_toml("friction = 0.5\n", "p.toml").unwrap_err();
        assert!(
            e.to_string().starts_with("p.toml:1") && e.to_string().contains("grain_friction"),
            "{e}"
        );
    }

    #[test]
    fn each_value_reaches_its_own_place() {
        let mut v = ParameterValues::paper();
        for (p, x) in Parameter::ALL.iter().zip([6.4e3, 2e4, 4e3, 0.5, 0.9, 0.75]) {
            *v.get_mut(*p) = x;
            assert_eq!(v.get(*p), x);
        }
        let DropLaw::SpeciesSplit(split) = v.drop_law(Pc04Law::paper()) else {
            panic!()
        };
        assert_eq!(
            split.others,
            Pc04Law {
                stiffness: 6.4e3,
                normal_damping_rate: 2e4,
                tangential_damping_rate: 4e3,
                friction: 0.5,
                ..Pc04Law::paper()
            }
        );
        assert_eq!(split.with_species.friction, 0.9);
        assert!(split.validate().is_ok());
        let bed = v.bed(BedSpec::spec(1, 225.0, None, None));
        assert_eq!(bed.settle_friction, Some(0.75));
        assert!(bed.relax_under_settle_law && bed.settle_tangential_spring > 0.0);
    }
}

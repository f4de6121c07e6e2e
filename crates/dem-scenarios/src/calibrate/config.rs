//! A calibration file (`dem calibrate FILE.toml`): the targets, the parameters and their
//! ranges, the ensemble at each design point and the design's sizes. SI units except the
//! impact speed, which is in cm/s as PC04 gives it.
//!
//! ```toml
//! scene = "pc04"            # or "quick" (the small test scene)
//! fast = true               # the fast step (docs/results/coarse_dt)
//! seeds = 4                 # bed seeds per design point (1..=seeds, the same at every point)
//! abscissae = 2             # impact abscissae per bed
//! initial_points = 14       # space-filling start (the paper's point first)
//! max_points = 24           # budget of design points
//! batch = 2                 # points added per round
//!
//! [[targets]]
//! observable = "accel_over_g"   # A/g of the window's parabola; or t_stop_s, depth_final_m,
//! speed_cm_s = 238              #   mean_accel_over_g
//! value = 1.5232                # PC04: alpha = 0.0064 s/cm
//! sd = 0.0238
//!
//! [parameters]
//! stiffness = { min = 1.6e3, max = 1.28e4 }
//! grain_friction = { min = 0.1, max = 1.0 }
//! preparation_friction = { min = 0.0, max = 1.0, step = 0.25 }
//! ```
//!
//! A synthetic check replaces the targets' values by an ensemble the tool runs first at known
//! parameters, on bed seeds of its own (`[synthetic] point = { grain_friction = 0.6 }`,
//! `seeds = [101, 102, 103]`): the targets then give no `value` and `sd` (the truth's mean and
//! SE are used).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::ScenarioError;
use crate::reproduce::parameter::{Parameter, ParameterValues};
use crate::reproduce::result::MemberResult;

/// Largest calibration file read, bytes.
pub const MAX_CALIBRATION_FILE_BYTES: u64 = 1 << 16;
/// Most design points a calibration may ask for.
pub const MAX_POINTS: usize = 200;

/// What a target observes of one run (the ensemble's mean over its runs is calibrated).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Observable {
    /// A/g of the penetration window's parabola (P1's reading; α = (A/g)/v₀).
    AccelOverG,
    /// Stopping time, s.
    TStopS,
    /// Final depth, m.
    DepthFinalM,
    /// v₀/(g t_stop).
    MeanAccelOverG,
}

impl Observable {
    /// The observable of one run (`None` where the run has none, e.g. no stop).
    pub fn of(self, r: &MemberResult) -> Option<f64> {
        let v = match self {
            Observable::AccelOverG => r.summary.accel_over_g_parabola,
            Observable::TStopS => r.summary.t_stop_s?,
            Observable::DepthFinalM => r.summary.depth_final_m,
            Observable::MeanAccelOverG => r.summary.mean_accel_over_g,
        };
        v.is_finite().then_some(v)
    }

    /// Its name in files.
    pub fn key(self) -> &'static str {
        match self {
            Observable::AccelOverG => "accel_over_g",
            Observable::TStopS => "t_stop_s",
            Observable::DepthFinalM => "depth_final_m",
            Observable::MeanAccelOverG => "mean_accel_over_g",
        }
    }
}

/// The scene a calibration drops into.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SceneKind {
    /// PC04's bed (225 d₁, 15 000 grains), 0.25 s after impact.
    Pc04,
    /// The small pipeline scene of `dem reproduce --quick` (30 × 34 d₁, ≈ 1 200 grains).
    Quick,
}

/// One target: an observable's ensemble mean at one impact speed, and its uncertainty.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// What is observed.
    pub observable: Observable,
    /// Impact speed, cm/s.
    pub speed_cm_s: f64,
    /// Target value (absent in a synthetic check: the truth ensemble's mean).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// Its SD (absent in a synthetic check: the truth ensemble's SE).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sd: Option<f64>,
}

/// A parameter's searched range.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Grid step the design's values snap to (absent: none). The preparation's friction
    /// needs one: every value is a bed of its own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
}

/// The synthetic check's truth: known parameters and the bed seeds of their ensemble.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Synthetic {
    /// The known values (the others: PC04's).
    pub point: BTreeMap<Parameter, f64>,
    /// Bed seeds of the truth ensemble (none of the design's 1..=seeds).
    pub seeds: Vec<u64>,
}

/// A calibration file, as read.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationConfig {
    /// The scene.
    pub scene: SceneKind,
    /// Whether drops and beds run at the fast preset.
    #[serde(default)]
    pub fast: bool,
    /// Bed seeds per design point (the unit of its SE).
    pub seeds: u64,
    /// Impact abscissae per bed.
    #[serde(default = "one")]
    pub abscissae: usize,
    /// Points of the space-filling start (default 2d + 2).
    #[serde(default)]
    pub initial_points: Option<usize>,
    /// Budget of design points, the start included.
    pub max_points: usize,
    /// Points added per round (default 2).
    #[serde(default = "two")]
    pub batch: usize,
    /// Candidate points the design and the posterior are evaluated on (default 4096).
    #[serde(default = "candidates_default")]
    pub candidates: usize,
    /// The targets.
    pub targets: Vec<Target>,
    /// The parameters varied and their ranges (the others stay at PC04's values).
    pub parameters: BTreeMap<Parameter, Range>,
    /// The synthetic check's truth (absent: the targets' values are given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub synthetic: Option<Synthetic>,
}

fn one() -> usize {
    1
}
fn two() -> usize {
    2
}
fn candidates_default() -> usize {
    4096
}

impl CalibrationConfig {
    /// Parses a calibration file's text (`name` in messages) and validates it.
    pub fn from_toml(text: &str, name: &str) -> Result<Self, ScenarioError> {
        let config: Self = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            path: name.into(),
            line: e
                .span()
                .map_or(0, |s| crate::law_file::line_of(text, s.start)),
            reason: e.message().to_string(),
        })?;
        config.validate()?;
        Ok(config)
    }

    /// Reads a calibration file (at most [`MAX_CALIBRATION_FILE_BYTES`]).
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text =
            crate::text_file::read_bounded(path, MAX_CALIBRATION_FILE_BYTES, "calibration file")?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// The varied parameters, in coordinate order.
    pub fn varied(&self) -> Vec<Parameter> {
        self.parameters.keys().copied().collect()
    }

    /// Points of the space-filling start.
    pub fn initial(&self) -> usize {
        self.initial_points.unwrap_or(2 * self.parameters.len() + 2)
    }

    /// The synthetic truth's values (PC04's for the parameters it does not name).
    pub fn truth(&self) -> Option<ParameterValues> {
        self.synthetic.as_ref().map(|s| {
            let mut v = ParameterValues::paper();
            for (&p, &x) in &s.point {
                *v.get_mut(p) = x;
            }
            v
        })
    }

    /// Checks every field against its allowed range, naming it.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let bad = |field: String, value: f64, allowed: String| {
            Err(ScenarioError::InvalidParameter {
                field,
                value,
                allowed,
            })
        };
        if !(2..=1000).contains(&self.seeds) {
            return bad(
                "seeds".into(),
                self.seeds as f64,
                "2 to 1000 (an SE over the beds needs two)".into(),
            );
        }
        if !(1..=20).contains(&self.abscissae) {
            return bad("abscissae".into(), self.abscissae as f64, "1 to 20".into());
        }
        if self.parameters.is_empty() {
            return bad(
                "parameters".into(),
                0.0,
                format!(
                    "at least one of {}",
                    Parameter::ALL.map(|p| p.key()).join(", ")
                ),
            );
        }
        for (&p, r) in &self.parameters {
            validate_range(p, r)?;
        }
        let d = self.parameters.len();
        let n0 = self.initial();
        if !(d + 1..=MAX_POINTS).contains(&n0) {
            return bad(
                "initial_points".into(),
                n0 as f64,
                format!("{} to {MAX_POINTS} (more than the {d} parameters)", d + 1),
            );
        }
        if !(n0..=MAX_POINTS).contains(&self.max_points) {
            return bad(
                "max_points".into(),
                self.max_points as f64,
                format!("initial_points ({n0}) to {MAX_POINTS}"),
            );
        }
        if !(1..=50).contains(&self.batch) {
            return bad("batch".into(), self.batch as f64, "1 to 50".into());
        }
        if !(64..=65_536).contains(&self.candidates) {
            return bad(
                "candidates".into(),
                self.candidates as f64,
                "64 to 65536".into(),
            );
        }
        if self.targets.is_empty() {
            return bad("targets".into(), 0.0, "at least one [[targets]]".into());
        }
        for (i, t) in self.targets.iter().enumerate() {
            self.validate_target(i, t)?;
        }
        if let Some(s) = &self.synthetic {
            if s.seeds.len() < 2 {
                return bad(
                    "synthetic.seeds".into(),
                    s.seeds.len() as f64,
                    "at least 2 bed seeds (an SE needs two)".into(),
                );
            }
            if let Some(&seed) = s.seeds.iter().find(|&&k| (1..=self.seeds).contains(&k)) {
                return bad(
                    "synthetic.seeds".into(),
                    seed as f64,
                    format!("seeds outside the design's 1..={}", self.seeds),
                );
            }
            for (&p, &x) in &s.point {
                let (lo, hi) = p.allowed();
                if !(x.is_finite() && lo <= x && x <= hi) {
                    return bad(
                        format!("synthetic.point.{}", p.key()),
                        x,
                        format!("{lo} to {hi}"),
                    );
                }
            }
        }
        Ok(())
    }

    fn validate_target(&self, i: usize, t: &Target) -> Result<(), ScenarioError> {
        let field = |f: &str| format!("targets[{i}].{f}");
        if !(t.speed_cm_s.is_finite() && (10.0..=2000.0).contains(&t.speed_cm_s)) {
            return Err(ScenarioError::invalid(
                field("speed_cm_s"),
                t.speed_cm_s,
                "10 to 2000 cm/s",
            ));
        }
        match (self.synthetic.is_some(), t.value, t.sd) {
            (true, None, None) => Ok(()),
            (true, _, _) => Err(ScenarioError::invalid(
                field("value"),
                t.value.or(t.sd).unwrap_or(f64::NAN),
                "none in a synthetic check (the truth ensemble gives value and sd)",
            )),
            (false, Some(v), Some(sd)) if v.is_finite() && sd.is_finite() && sd > 0.0 => Ok(()),
            (false, Some(v), Some(sd)) if !v.is_finite() => Err(ScenarioError::invalid(
                field("value"),
                v,
                format!("a finite number (sd {sd})"),
            )),
            (false, _, Some(sd)) => Err(ScenarioError::invalid(
                field("sd"),
                sd,
                "a finite number > 0",
            )),
            (false, _, None) => Err(ScenarioError::invalid(
                field("sd"),
                f64::NAN,
                "a finite number > 0 (required with value)",
            )),
        }
    }
}

fn validate_range(p: Parameter, r: &Range) -> Result<(), ScenarioError> {
    let (lo, hi) = p.allowed();
    let field = |f: &str| format!("parameters.{}.{f}", p.key());
    let within = |x: f64| x.is_finite() && lo <= x && x <= hi;
    if !within(r.min) {
        return Err(ScenarioError::invalid(
            field("min"),
            r.min,
            format!("{lo} to {hi}"),
        ));
    }
    if !(within(r.max) && r.max > r.min) {
        return Err(ScenarioError::invalid(
            field("max"),
            r.max,
            format!("above min ({}) and at most {hi}", r.min),
        ));
    }
    if p.log_scale() && r.min <= 0.0 {
        return Err(ScenarioError::invalid(
            field("min"),
            r.min,
            "> 0 (searched on a log scale)",
        ));
    }
    if let Some(step) = r.step {
        if !(step.is_finite() && step > 0.0 && step <= r.max - r.min) {
            return Err(ScenarioError::invalid(
                field("step"),
                step,
                format!("> 0 and at most max − min ({})", r.max - r.min),
            ));
        }
    }
    if p == Parameter::PreparationFriction && r.step.is_none() {
        return Err(ScenarioError::invalid(
            field("step"),
            f64::NAN,
            "a grid step (e.g. 0.25): every value of the preparation's friction is a bed of its own",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
scene = "quick"
seeds = 2
abscissae = 2
max_points = 10
[[targets]]
observable = "accel_over_g"
speed_cm_s = 238
value = 1.5
sd = 0.02
[parameters]
grain_friction = { min = 0.1, max = 1.0 }
stiffness = { min = 1.6e3, max = 6.4e3 }
"#;

    #[test]
    fn a_good_file_reads_with_its_defaults() {
        let c = CalibrationConfig::from_toml(GOOD, "good.toml").unwrap();
        assert_eq!(
            c.varied(),
            vec![Parameter::Stiffness, Parameter::GrainFriction]
        );
        assert_eq!(
            (c.initial(), c.batch, c.candidates, c.fast),
            (6, 2, 4096, false)
        );
        assert!(c.truth().is_none());
    }

    #[test]
    fn bad_fields_are_named_with_their_allowed_range() {
        let cases = [
            (
                GOOD.replace("max = 1.0 }", "max = 3.0 }"),
                "parameters.grain_friction.max",
            ),
            (
                GOOD.replace("min = 1.6e3", "min = 1.0"),
                "parameters.stiffness.min",
            ),
            (GOOD.replace("sd = 0.02", "sd = -1"), "targets[0].sd"),
            (
                GOOD.replace("speed_cm_s = 238", "speed_cm_s = 0"),
                "targets[0].speed_cm_s",
            ),
            (GOOD.replace("seeds = 2", "seeds = 0"), "seeds"),
            (
                GOOD.replace("max_points = 10", "max_points = 3"),
                "max_points",
            ),
            (
                GOOD.replace(
                    "[parameters]",
                    "[parameters]\npreparation_friction = { min = 0.0, max = 1.0 }",
                ),
                "parameters.preparation_friction.step",
            ),
            (
                format!(
                    "{GOOD}[synthetic]\npoint = {{ grain_friction = 0.5 }}\nseeds = [101, 102]\n"
                ),
                "targets[0].value",
            ),
            (
                format!(
                    "{}[synthetic]\npoint = {{ grain_friction = 0.5 }}\nseeds = [1, 102]\n",
                    GOOD.replace("value = 1.5\nsd = 0.02\n", "")
                ),
                "synthetic.seeds",
            ),
        ];
        for (text, field) in cases {
            let e = CalibrationConfig::from_toml(&text, "bad.toml")
                .unwrap_err()
                .to_string();
            assert!(e.contains(field) && e.contains("allowed"), "{field}: {e}");
        }
        let typo = CalibrationConfig::from_toml(
            &GOOD.replace("grain_friction", "grain_fiction"),
            "t.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(
            typo.starts_with("t.toml:") && typo.contains("grain_fiction"),
            "{typo}"
        );
    }
}

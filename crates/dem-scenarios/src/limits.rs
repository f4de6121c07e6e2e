//! Caps on what a user number may ask for, checked before anything is allocated or stepped:
//! particle counts and step counts. Each cap can be raised with an environment variable,
//! which the refusal names.

use crate::error::ScenarioError;

/// Default cap on the particles of one scene (`DEM_MAX_PARTICLES` raises it).
pub const MAX_PARTICLES: usize = 2_000_000;
/// Default cap on the steps of one run or phase (`DEM_MAX_STEPS` raises it): 2e9 steps, a
/// day of a small scene.
pub const MAX_STEPS: u64 = 2_000_000_000;

/// The cap set by the environment variable `var`, or `default` when it is unset; a value
/// that is not a whole number ≥ 1 is an error naming the variable and the value (it was
/// ignored, while the refusal told the user to set it).
fn cap(var: &str, default: u64) -> Result<u64, ScenarioError> {
    let Some(raw) = std::env::var_os(var) else {
        return Ok(default);
    };
    let text = raw.to_string_lossy();
    match text.trim().parse::<u64>() {
        Ok(v) if v > 0 => Ok(v),
        _ => Err(ScenarioError::Environment {
            var: var.into(),
            value: text.into_owned(),
            allowed: format!("a whole number ≥ 1 (unset, the cap is {default})"),
        }),
    }
}

/// Checks a particle count given as a real number (as computed from sizes) against the cap;
/// returns it as an integer.
pub fn particle_count(field: &str, n: f64) -> Result<usize, ScenarioError> {
    let limit = cap("DEM_MAX_PARTICLES", MAX_PARTICLES as u64)?;
    if !(n.is_finite() && n >= 0.0 && n <= limit as f64) {
        return Err(ScenarioError::invalid(
            field,
            n,
            format!(
                "at most {limit} particles (a cap against runaway memory; set DEM_MAX_PARTICLES to raise it)"
            ),
        ));
    }
    Ok(n.round() as usize)
}

/// Checks the steps of simulating `duration_s` at `dt_s` against the cap; returns them.
pub fn step_count(what: &str, duration_s: f64, dt_s: f64) -> Result<u64, ScenarioError> {
    let limit = cap("DEM_MAX_STEPS", MAX_STEPS)?;
    let steps = (duration_s / dt_s).round();
    if !(steps.is_finite() && steps >= 0.0 && steps <= limit as f64) {
        return Err(ScenarioError::invalid(
            what,
            duration_s,
            format!(
                "a duration of at most {limit} steps of dt = {dt_s:.3e} s ({:.3e} s; set DEM_MAX_STEPS to raise the cap)",
                limit as f64 * dt_s
            ),
        ));
    }
    Ok(steps as u64)
}

/// Checks a planned number of steps (e.g. a collision's budget times its phases) against the
/// cap; returns it.
pub fn planned_steps(what: &str, steps: f64) -> Result<u64, ScenarioError> {
    let limit = cap("DEM_MAX_STEPS", MAX_STEPS)?;
    if !(steps.is_finite() && steps >= 0.0 && steps <= limit as f64) {
        return Err(ScenarioError::invalid(
            what,
            steps,
            format!("at most {limit} steps (set DEM_MAX_STEPS to raise the cap)"),
        ));
    }
    Ok(steps as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn caps_refuse_with_the_numbers() {
        assert_eq!(particle_count("n", 15_000.0).unwrap(), 15_000);
        let e = particle_count("bed size", 1e300).unwrap_err().to_string();
        assert!(
            e.contains("DEM_MAX_PARTICLES") && e.contains("2000000"),
            "{e}"
        );
        assert!(particle_count("n", f64::NAN).is_err());
        assert_eq!(step_count("d", 0.25, 1e-6).unwrap(), 250_000);
        let e = step_count("duration", 1.0, 1e-22).unwrap_err().to_string();
        assert!(e.contains("DEM_MAX_STEPS"), "{e}");
    }
}

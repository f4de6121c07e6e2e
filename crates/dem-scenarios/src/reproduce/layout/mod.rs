//! How a plan's members are laid out: [`Plan::new`] hands a `sensitivity` plan to
//! [`sensitivity`], a `factorial` plan to [`factorial`] and every other to `reproduction.rs`.

pub mod factorial;
mod reproduction;
pub mod sensitivity;

use crate::reproduce::factorial::MODE as FACTORIAL_MODE;
use crate::reproduce::knob::MODE as SENSITIVITY_MODE;
use crate::reproduce::plan::{Plan, PlanSizes};

impl Plan {
    /// Builds the member list of `sizes`: for the reproduction, the baseline's v₀ scan and each
    /// variant at 238 cm/s (on the seeds and abscissae of the baseline there), interleaved
    /// round by round — first one run of every ensemble, then a second, … — so that a campaign
    /// cut short still covers every speed and variant; for mode `sensitivity`, every knob's
    /// two levels ([`sensitivity::plan`]); for mode `factorial`, every cell of the map
    /// ([`factorial::plan`]).
    pub fn new(sizes: PlanSizes) -> Self {
        if sizes.mode == SENSITIVITY_MODE {
            return sensitivity::plan(sizes);
        }
        if sizes.mode == FACTORIAL_MODE {
            return factorial::plan(sizes);
        }
        reproduction::plan(sizes)
    }
}

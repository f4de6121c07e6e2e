//! Progress reporting and cooperative interruption of long runs.

/// What a long run reports, about every millisecond of simulated time.
#[derive(Clone, Copy, Debug)]
pub struct ProgressInfo<'a> {
    /// Phase name ("fill/settle", "drag", "relax", "drop"…).
    pub phase: &'a str,
    /// Simulated time done in this phase, s.
    pub done_s: f64,
    /// Simulated time planned for this phase (an upper bound for adaptive phases), s.
    pub total_s: f64,
    /// Kinetic energy per particle, J.
    pub kinetic_energy_per_particle_j: f64,
}

/// Whether to go on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Keep running.
    Continue,
    /// Stop now (the run returns [`ScenarioError::Interrupted`](crate::ScenarioError::Interrupted)).
    Stop,
}

/// Receives progress reports. `Send`, because a run reports from the thread of the rayon
/// pool it steps on (see [`dem_core::parallel::should_run_on_worker`]).
pub trait ProgressSink: Send {
    /// Called periodically; return [`Control::Stop`] to interrupt.
    fn report(&mut self, info: &ProgressInfo<'_>) -> Control;
}

impl<F: FnMut(&ProgressInfo<'_>) -> Control + Send> ProgressSink for F {
    fn report(&mut self, info: &ProgressInfo<'_>) -> Control {
        self(info)
    }
}

/// Reports nowhere and never stops.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl ProgressSink for Silent {
    fn report(&mut self, _info: &ProgressInfo<'_>) -> Control {
        Control::Continue
    }
}

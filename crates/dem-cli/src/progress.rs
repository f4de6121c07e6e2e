//! Progress bar with ETA (indicatif) that also turns Ctrl-C into a clean stop.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use dem_scenarios::progress::{Control, ProgressInfo, ProgressSink};
use indicatif::{ProgressBar, ProgressStyle};

/// A progress sink that draws one bar per phase (simulated milliseconds) and stops the run
/// on Ctrl-C so that its outputs are still written.
pub struct Bar {
    bar: Option<ProgressBar>,
    phase: String,
    stop: Arc<AtomicBool>,
    quiet: bool,
}

impl Bar {
    /// A bar on stderr; `quiet` hides it (the Ctrl-C handling stays).
    pub fn new(quiet: bool) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        // A second handler cannot be installed (e.g. in tests); then Ctrl-C just kills.
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
        Self {
            bar: None,
            phase: String::new(),
            stop,
            quiet,
        }
    }

    /// Finishes the current bar.
    pub fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish();
        }
    }
}

impl ProgressSink for Bar {
    fn report(&mut self, info: &ProgressInfo<'_>) -> Control {
        if !self.quiet {
            if self.phase != info.phase {
                self.finish();
                let b = ProgressBar::new((info.total_s * 1e3).round() as u64);
                b.set_style(
                    ProgressStyle::with_template("{msg:>9} [{bar:40}] {pos}/{len} ms simulated, {elapsed} elapsed, ETA {eta}")
                        .expect("valid template")
                        .progress_chars("=> "),
                );
                b.set_message(info.phase.to_string());
                self.bar = Some(b);
                self.phase = info.phase.to_string();
            }
            if let Some(b) = &self.bar {
                b.set_position((info.done_s * 1e3).round() as u64);
            }
        }
        if self.stop.load(Ordering::SeqCst) {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.finish();
    }
}

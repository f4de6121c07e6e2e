//! Progress bar with ETA (indicatif) that also turns Ctrl-C into a clean stop.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;

use dem_scenarios::progress::{Control, ProgressInfo, ProgressSink};
use indicatif::{ProgressBar, ProgressStyle};

/// Set by Ctrl-C, SIGTERM or SIGHUP once [`install_stop_handler`] has run.
static STOP: AtomicBool = AtomicBool::new(false);
static INSTALL: Once = Once::new();

/// Installs the process's one Ctrl-C / SIGTERM / SIGHUP handler, which only records the
/// request (see [`stop_requested`]). `main` calls it before any work, so that a signal during
/// loading or a bed's relaxation is honoured at the run's first check instead of killing the
/// process without a summary. Idempotent.
pub fn install_stop_handler() {
    INSTALL.call_once(|| {
        // a handler installed already (a test harness) leaves the signals to their default
        let _ = ctrlc::set_handler(|| STOP.store(true, Ordering::SeqCst));
    });
}

/// Whether a stop was requested by a signal.
pub fn stop_requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// An error if a stop was requested: for loops that do not report through a [`Bar`] (a
/// bench, the collisions of `dem contact`, a chart's runs, a campaign's collection) to call
/// between their pieces. `during` says what was stopped.
pub fn check_stop(during: &str) -> anyhow::Result<()> {
    if stop_requested() {
        anyhow::bail!("stopped by a signal (Ctrl-C, SIGTERM or SIGHUP) during {during}");
    }
    Ok(())
}

/// A progress sink that draws one bar per phase (simulated milliseconds) and stops the run
/// on Ctrl-C so that its outputs are still written.
pub struct Bar {
    bar: Option<ProgressBar>,
    phase: String,
    quiet: bool,
}

impl Bar {
    /// A bar on stderr; `quiet` hides it (the Ctrl-C handling stays).
    pub fn new(quiet: bool) -> Self {
        install_stop_handler();
        Self {
            bar: None,
            phase: String::new(),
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
        if stop_requested() {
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

/// The bar over a campaign's members: `len` members, `done` of them finished already (the
/// ETA counts from the ones still to run).
pub fn campaign_bar(len: usize, done: usize) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "reproduce [{elapsed_precise}] {bar:40} {pos}/{len} members, ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(done as u64);
    bar.reset_eta();
    bar
}

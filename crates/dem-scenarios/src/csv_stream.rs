//! A CSV file written row by row while a run goes, so that a run killed without warning
//! (SIGKILL, power loss) keeps what it had recorded up to the last flush. A write error ends
//! the stream and becomes a warning; the run and its in-memory record go on.

use std::io::Write;

/// One streamed CSV output (inactive until [`CsvStream::start`]).
pub(crate) struct CsvStream {
    out: Option<Box<dyn Write + Send>>,
    /// What the file holds, for warnings ("the time series").
    what: &'static str,
}

impl CsvStream {
    /// An inactive stream of `what`.
    pub fn new(what: &'static str) -> Self {
        Self { out: None, what }
    }

    /// Starts streaming to `out`: the header, then the rows recorded so far.
    pub fn start(
        &mut self,
        mut out: Box<dyn Write + Send>,
        header: &str,
        rows: impl Iterator<Item = String>,
        warnings: &mut Vec<String>,
    ) {
        let mut ok = writeln!(out, "{header}").is_ok();
        for row in rows {
            ok = ok && writeln!(out, "{row}").is_ok();
        }
        if ok && out.flush().is_ok() {
            self.out = Some(out);
        } else {
            self.out = None;
            warnings.push(format!("streaming {} failed at its start", self.what));
        }
    }

    /// Appends one row (no newline in `row`).
    pub fn row(&mut self, row: &str, warnings: &mut Vec<String>) {
        if let Some(out) = self.out.as_mut() {
            if writeln!(out, "{row}").is_err() {
                self.out = None;
                warnings.push(format!("streaming {} failed: write error", self.what));
            }
        }
    }

    /// Pushes what was written to the file.
    pub fn flush(&mut self, warnings: &mut Vec<String>) {
        if let Some(out) = self.out.as_mut() {
            if out.flush().is_err() {
                self.out = None;
                warnings.push(format!("streaming {} failed: flush error", self.what));
            }
        }
    }
}

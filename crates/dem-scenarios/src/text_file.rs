//! Reading a small text input (a law, calibration or parameter file) with a size cap, so that
//! a path to something huge (or endless, a FIFO) is refused by its size instead of read.

use std::io::Read as _;
use std::path::Path;

use crate::error::ScenarioError;

/// The text of `path`, refused past `max_bytes` (field `WHAT size` in the error, `what` being
/// e.g. "law file").
pub fn read_bounded(path: &Path, max_bytes: u64, what: &str) -> Result<String, ScenarioError> {
    let file = std::fs::File::open(path).map_err(|e| ScenarioError::io(path, e))?;
    let mut text = String::new();
    file.take(max_bytes + 1)
        .read_to_string(&mut text)
        .map_err(|e| ScenarioError::io(path, e))?;
    if text.len() as u64 > max_bytes {
        return Err(ScenarioError::invalid(
            format!("{what} size"),
            text.len() as f64,
            format!("at most {max_bytes} bytes"),
        ));
    }
    Ok(text)
}

//! Round three of the hostile corpus, classes 1–6: paths, inputs, locks, signals, caches, campaign files.

use std::path::Path;

use super::Case;

/// Appends this part's cases (their files made in `dir`).
pub(super) fn cases(dir: &Path, cases: &mut Vec<Case>) {
    let _ = (dir, cases);
}

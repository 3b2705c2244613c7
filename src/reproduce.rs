//! `veer reproduce`: the article's figures.
use std::path::Path;

/// Writes the figures and summary into `out`.
pub fn run(_out: &Path, _scenarios: &Path) -> Result<(), String> {
    Err("not yet".into())
}

//! The only place that knows file formats: CSV tables and PNG plots (later TOML scenarios,
//! VTK and checkpoints).

pub mod csv;
pub mod plot;

/// A file that could not be written, with its path.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {reason}")]
pub struct IoError {
    pub path: String,
    pub reason: String,
}

impl IoError {
    pub(crate) fn new(path: &std::path::Path, reason: impl std::fmt::Display) -> IoError {
        IoError {
            path: path.display().to_string(),
            reason: reason.to_string(),
        }
    }
}

//! The only place that knows file formats: deposit files and settling checkpoints (JSON), the
//! settings files of `quicksand deposit` (TOML), CSV tables and PNG plots. The physics modules
//! hold plain (serde-serialisable) state and never touch a file or a path.

pub mod checkpoint;
pub mod csv;
pub mod deposit;
pub mod plot;
pub mod scenario;
pub mod settings;

/// A file that could not be written, with its path.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {reason}")]
pub struct IoError {
    pub path: String,
    pub reason: String,
}

/// A deposit file that cannot be read or written, or whose content is not a valid deposit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DepositFileError {
    /// The file cannot be read or written.
    #[error("deposit file {path}: {message}")]
    Access { path: String, message: String },
    /// The content is not a valid deposit.
    #[error(transparent)]
    Content(#[from] crate::dem::DemError),
}

impl IoError {
    pub(crate) fn new(path: &std::path::Path, reason: impl std::fmt::Display) -> IoError {
        IoError {
            path: path.display().to_string(),
            reason: reason.to_string(),
        }
    }
}

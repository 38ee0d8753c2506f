//! The only place that knows file formats: deposit files and settling checkpoints (JSON), the
//! settings files of `quicksand deposit` (TOML), CSV tables, PNG plots and ParaView files (VTU). The physics modules
//! hold plain (serde-serialisable) state and never touch a file or a path.

pub mod checkpoint;
pub mod csv;
pub mod deposit;
pub mod framed;
pub mod plot;
pub mod scenario;
pub mod settings;
pub mod vtk;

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

/// Checks before a long run that `path` can be written: its folder is created if missing, and
/// the file is opened for writing (and removed again if it was not there), so that a run does
/// not compute for hours and then fail to save.
pub fn writable(path: &std::path::Path) -> Result<(), IoError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| IoError::new(dir, e))?;
    }
    let existed = path.exists();
    std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(path)
        .map_err(|e| IoError::new(path, e))?;
    if !existed {
        let _ = std::fs::remove_file(path);
    }
    Ok(())
}

impl IoError {
    pub(crate) fn new(path: &std::path::Path, reason: impl std::fmt::Display) -> IoError {
        IoError {
            path: path.display().to_string(),
            reason: reason.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn an_output_path_that_cannot_be_written_is_refused_before_any_work() {
        let dir = std::env::temp_dir().join("quicksand-writable");
        let _ = std::fs::remove_dir_all(&dir);
        // A file in folders not there yet: they are made, and no file is left behind.
        let file = dir.join("a/b/deposit.json");
        super::writable(&file).unwrap();
        assert!(file.parent().unwrap().is_dir() && !file.exists());
        // A folder where the file should be: refused, naming it.
        let e = super::writable(&dir).unwrap_err();
        assert!(e.to_string().contains(&dir.display().to_string()), "{e}");
    }
}

//! The checkpoint of a long settling run (the `deposit` validation case): every
//! [`CHECKPOINT_EVERY_S`] seconds of wall time the state so far goes to `checkpoint.json`, a
//! deposit file ([`crate::io::deposit`]) not yet settled, and the settling log so far to
//! `progress.csv`, so that a run stopped early leaves something to inspect and to resume from
//! (`quicksand validate deposit --resume`, which reads it back with [`read`]).
//!
//! Writing is best effort: a checkpoint that cannot be written does not end the run. The clock
//! is the caller's (seconds of wall time since the run began), so that the run decides what
//! counts as its start.

use super::deposit;
use crate::scenario::deposit::Deposit;
use std::path::{Path, PathBuf};

/// Wall time between two checkpoints of a settling run (s).
pub const CHECKPOINT_EVERY_S: f64 = 300.0;

/// The checkpoint file in the run's output folder.
pub const FILE: &str = "checkpoint.json";

/// The settling log written with each checkpoint, in the run's output folder.
pub const LOG: &str = "progress.csv";

/// The checkpoints of one run into one folder.
#[derive(Debug, Clone)]
pub struct Checkpoints {
    dir: PathBuf,
    /// Wall time of the last checkpoint (s since the run began; 0 before the first).
    last: f64,
}

impl Checkpoints {
    /// Checkpoints into `dir` (which must exist), the first one [`CHECKPOINT_EVERY_S`] after
    /// the run's start.
    pub fn new(dir: &Path) -> Checkpoints {
        Checkpoints {
            dir: dir.to_path_buf(),
            last: 0.0,
        }
    }

    /// At `wall` seconds since the run began: if [`CHECKPOINT_EVERY_S`] have passed since the
    /// last checkpoint, writes `snapshot()` to [`FILE`] and `log` to [`LOG`] (best effort:
    /// errors are dropped). `snapshot` is called only then.
    pub fn offer(&mut self, wall: f64, snapshot: impl FnOnce() -> Deposit, log: &str) {
        if wall - self.last >= CHECKPOINT_EVERY_S {
            self.last = wall;
            let _ = deposit::save(&snapshot(), &self.dir.join(FILE));
            let _ = std::fs::write(self.dir.join(LOG), log);
        }
    }
}

/// Reads a checkpoint (a deposit file) to resume settling from.
pub fn read(path: &Path) -> Result<Deposit, super::DepositFileError> {
    deposit::load(path)
}

//! The user's side of a run: its lines and the progress of the phase in hand ([`Watch`]).

use super::record::Recorder;
use crate::step::Simulation;

/// What a run tells its user: lines of what it does now (also written to `run.log`), and the
/// progress of the coupled phase in hand. Any `FnMut(&str)` takes the lines and ignores the
/// progress.
pub trait Watch {
    fn line(&mut self, text: &str);
    fn progress(&mut self, _p: &Progress<'_>) {}
}

impl<F: FnMut(&str)> Watch for F {
    fn line(&mut self, text: &str) {
        self(text)
    }
}

/// Where a phase stands, told about twice a second of wall time: a coupled phase, or the
/// settling and re-settling of the deposit (DEM steps; `until` NaN, and `time` NaN for the
/// re-settling, whose clock is not the run's).
#[derive(Debug, Clone, Copy)]
pub struct Progress<'a> {
    pub phase: &'static str,
    /// Model times (s): the phase's start and end, and now.
    pub start: f64,
    pub until: f64,
    pub time: f64,
    /// SPH steps of the phase, done and in all.
    pub steps: u64,
    pub total: u64,
    /// The centrifuge scale `N` (prototype time is `N` times model time).
    pub scale: f64,
    /// `r_u` per slab at the last record.
    pub ru: &'a [f64],
}

/// A coupled phase's extent, from which its [`Progress`] is told.
pub(super) struct Span {
    pub phase: &'static str,
    pub start: f64,
    pub until: f64,
    pub steps0: u64,
    pub total: u64,
    pub scale: f64,
}

impl Span {
    pub fn at<'a>(&self, sim: &Simulation, rec: &'a Recorder) -> Progress<'a> {
        Progress {
            phase: self.phase,
            start: self.start,
            until: self.until,
            time: sim.time(),
            steps: sim.steps() - self.steps0,
            total: self.total,
            scale: self.scale,
            ru: rec.records.last().map_or(&[], |r| r.ru.as_slice()),
        }
    }
}

/// The user's side of a run ([`Watch`]).
pub type Log<'a> = dyn Watch + 'a;

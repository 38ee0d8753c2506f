//! Restarting a saved run: a system rebuilt from a saved grain state
//! ([`DemSystem::from_state`]) starts its clock at zero; [`DemSystem::resume_clock`] carries on
//! the step count and model time (s) of the run it was saved from, so that a resumed settling
//! run counts its steps against the same limit and reports the same time.

use super::DemSystem;

impl DemSystem {
    /// Sets the steps taken and the model time (s) to those of the run a saved state comes
    /// from. Nothing else changes now; the next step places moving walls at the resumed time
    /// plus one step.
    pub fn resume_clock(&mut self, steps: u64, time: f64) {
        self.steps = steps;
        self.time = time;
    }
}

//! The settling loop of a deposit (paper Section 4.1): the system is stepped under its
//! g-level in runs of [`CHECK_EVERY`] steps, and after each run the kinetic energy is compared
//! with the potential energy released since the loose start (`sum m g (z0 - z)`, J); the
//! deposit is settled when their ratio falls below [`DepositSpec::ke_ratio`]. A run can stop
//! at a snapshot and go on from it ([`DepositSpec::resume_with`]); the criterion then counts
//! the released energy from the same loose start.

use super::{Deposit, DepositSpec, measure};
use crate::dem::{DemError, DemSystem};

/// Steps between two checks of the settling criterion.
pub const CHECK_EVERY: u64 = 500;

/// Where a settling run stands, at each check of its criterion.
#[derive(Debug, Clone, Copy)]
pub struct SettleProgress<'a> {
    /// The system being settled (to snapshot it: [`DepositSpec::snapshot`]).
    pub system: &'a DemSystem,
    /// Steps taken and the limit.
    pub steps: u64,
    pub max_steps: u64,
    /// Model time (s).
    pub time: f64,
    /// Kinetic over released potential energy (`f64::MAX` before any is released).
    pub ke_ratio: f64,
    /// Vertical force on the base over the total weight.
    pub base_load_ratio: f64,
    /// Touching grain-grain contacts.
    pub contacts: usize,
}

impl DepositSpec {
    /// Prepares a settled deposit. Checks the energy ratio every [`CHECK_EVERY`] steps.
    pub fn prepare(&self) -> Result<Deposit, DemError> {
        self.prepare_with(|_| {})
    }

    /// [`DepositSpec::prepare`], calling `progress` at every check of the energy ratio. A
    /// tiled spec settles its [`DepositSpec::column`] and repeats it
    /// ([`Deposit::tiled_at_rest`]), unless the column did not settle: then the column is
    /// returned as it is, for [`DepositSpec::resume_with`] of the column's spec.
    pub fn prepare_with(
        &self,
        mut progress: impl FnMut(&SettleProgress),
    ) -> Result<Deposit, DemError> {
        self.validate()?;
        let column = self.column();
        let d = column.settle(column.initial_system()?, None, &mut progress)?;
        if self.tiles == [1, 1] || d.report.ke_ratio >= self.ke_ratio {
            return Ok(d);
        }
        d.tiled_at_rest(self.tiles[0], self.tiles[1])
    }

    /// Goes on settling from `from`, a deposit of this spec not yet settled (a checkpoint of
    /// [`DepositSpec::prepare_with`]): the same criterion, the released energy counted from
    /// the same loose start, the step count and model time carried on, and the checkpoint's
    /// contact history restored. The restart differs from a run that was never stopped only in
    /// the normal dashpots of its first force evaluation (full-step instead of half-step
    /// velocities), so it is a preparation, not a bit-reproducible trajectory.
    pub fn resume_with(
        &self,
        from: &Deposit,
        mut progress: impl FnMut(&SettleProgress),
    ) -> Result<Deposit, DemError> {
        if from.spec != *self {
            return Err(DemError::State(
                "the deposit to resume was prepared from another spec".into(),
            ));
        }
        let start = self.initial_system()?;
        let z0 = start.state().position.iter().map(|x| x.z).collect();
        let mut sys = from.system(*start.config(), start.walls().to_vec())?;
        sys.set_clock(from.report.time, from.report.steps)?;
        self.settle(sys, Some(z0), &mut progress)
    }

    fn settle(
        &self,
        mut sys: DemSystem,
        z0: Option<Vec<f64>>,
        progress: &mut impl FnMut(&SettleProgress),
    ) -> Result<Deposit, DemError> {
        let z0: Vec<f64> = z0.unwrap_or_else(|| sys.state().position.iter().map(|x| x.z).collect());
        let g = 9.81 * self.g_level;
        let weight = g * sys.state().mass.iter().sum::<f64>();
        // JSON has no infinity: the largest finite number stands for "not yet measured".
        let mut ratio = f64::MAX;
        while sys.step_count() < self.max_steps {
            sys.steps(CHECK_EVERY.min(self.max_steps - sys.step_count()));
            let st = sys.state();
            // Unwrapped z: z is not periodic, so the stored z is the true height.
            let released: f64 = (0..st.len())
                .map(|k| st.mass[k] * g * (z0[k] - st.position[k].z))
                .sum();
            ratio = if released > 0.0 {
                sys.kinetic_energy() / released
            } else {
                f64::MAX
            };
            progress(&SettleProgress {
                system: &sys,
                steps: sys.step_count(),
                max_steps: self.max_steps,
                time: sys.time(),
                ke_ratio: ratio,
                base_load_ratio: sys.wall_forces().first().map_or(0.0, |f| -f.z) / weight,
                contacts: sys.contacts().count(),
            });
            if ratio < self.ke_ratio {
                break;
            }
        }
        Ok(self.snapshot(&sys, ratio))
    }

    /// The deposit that `sys` (a system of this spec being settled) holds now, with the
    /// energy ratio measured last.
    pub fn snapshot(&self, sys: &DemSystem, ke_ratio: f64) -> Deposit {
        Deposit {
            spec: self.clone(),
            domain: sys.config().domain,
            library: sys.library().clone(),
            state: sys.state().clone(),
            report: measure(sys, sys.step_count(), ke_ratio),
            contacts: sys.saved_contacts(),
            resettled: None,
        }
    }
}

//! A coupled run's exact state ([`SimCheckpoint`]) and its restoration, after which the run
//! continues bit for bit (`dem::DemCheckpoint` for the grains' share; the fluid's lists are
//! rebuilt from the anchors its state keeps).

use super::{CouplingError, ExchangeStats, GrainMotion, Simulation};
use crate::dem::DemError;
use crate::sph::{FluidState, Solver};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The exact state of a [`Simulation`] ([`Simulation::checkpoint`]): the grains' (with the
/// DEM pipeline's memory, `dem::DemCheckpoint`), the fluid's (with its neighbour lists'
/// anchors, so that a new solver rebuilds the lists it was using), the porosity field the
/// fluid carries and the step count. The parameters are not in it: a checkpoint is restored
/// into a simulation built as the first one was.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimCheckpoint {
    dem: crate::dem::DemCheckpoint,
    fluid: FluidState,
    steps: u64,
    floored: usize,
    porosity_stale: bool,
    last: Option<ExchangeStats>,
    split: (u64, u32),
    /// What a run may change after it is built: the grains' motion, gravity; and what it
    /// must not have changed, checked on restore: the DEM step and local damping.
    grains: GrainMotion,
    gravity: DVec3,
    dt_dem: f64,
    local_damping: f64,
}

impl SimCheckpoint {
    /// Model time (s) at the checkpoint.
    pub fn time(&self) -> f64 {
        self.fluid.time
    }

    /// SPH steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Number of grains.
    pub fn grains(&self) -> usize {
        self.dem.len()
    }
}

impl Simulation {
    /// The exact state, from which [`Simulation::restore`] continues bit for bit.
    pub fn checkpoint(&self) -> SimCheckpoint {
        SimCheckpoint {
            dem: self.dem.checkpoint(),
            fluid: self.fluid.clone(),
            steps: self.steps,
            floored: self.floored,
            porosity_stale: self.porosity_stale,
            last: self.last,
            split: self.split,
            grains: self.config.grains,
            gravity: self.gravity(),
            dt_dem: self.dem.config().dt,
            local_damping: self.dem.config().local_damping,
        }
    }

    /// Puts the state of `c` into this simulation, which must be built as the checkpointed
    /// one was (the same parameters, grains and fluid particles) and not yet stepped: the
    /// next step is the one the checkpointed simulation would have taken. A refusal leaves
    /// the simulation as it was.
    pub fn restore(&mut self, c: SimCheckpoint) -> Result<(), CouplingError> {
        if self.steps != 0 {
            return Err(DemError::State(
                "a checkpoint is restored into a simulation that has not stepped yet".into(),
            )
            .into());
        }
        if c.fluid.id != self.fluid.id {
            return Err(DemError::State(format!(
                "checkpoint: its {} fluid particles are not this simulation's {}",
                c.fluid.len(),
                self.fluid.len()
            ))
            .into());
        }
        let cfg = self.dem.config();
        if c.dt_dem.to_bits() != cfg.dt.to_bits() || c.local_damping != cfg.local_damping {
            return Err(DemError::State(format!(
                "checkpoint: taken at a DEM step of {:e} s and local damping {}, this \
                 simulation has {:e} s and {}",
                c.dt_dem, c.local_damping, cfg.dt, cfg.local_damping
            ))
            .into());
        }
        // Everything that can refuse runs on copies first; a refusal changes nothing.
        let domain = cfg.domain;
        let mut dem = self.dem.clone();
        dem.restore(c.dem)?;
        if c.gravity != self.gravity() {
            // Checked before it changes anything (`set_gravity`).
            self.set_gravity(c.gravity)?;
            dem.set_gravity(c.gravity)?;
        }
        // A new solver rebuilds, from the state's anchors, the lists it was using.
        let solver = Solver::new(&domain, *self.sph.params(), &c.fluid, &mut self.walls)?;
        self.dem = dem;
        self.sph = solver;
        self.fluid = c.fluid;
        self.config.grains = c.grains;
        self.steps = c.steps;
        self.floored = c.floored;
        self.porosity_stale = c.porosity_stale;
        self.last = c.last;
        self.split = c.split;
        Ok(())
    }
}

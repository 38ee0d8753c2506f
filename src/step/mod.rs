//! The coupled loop of paper Section 2.4: [`Simulation`] owns the fluid, its walls, the grains
//! and the exchange between them, and [`Simulation::step`] is the one loop.
//!
//! One step, of `dt_sph = N dt_dem`, from the positions and velocities of time `t`:
//! 1. fluid velocity and porosity at the grains (Eqs. 20-21), interaction forces (Eqs. 19,
//!    22-25) and their reaction on the fluid (Eq. 26 corrected): [`Exchange::interaction`],
//!    and the drag relaxation limits checked against the step (explicit coupling must resolve
//!    them);
//! 2. N DEM sub-steps with the interaction forces held ([`DemSystem::set_external_forces`]):
//!    the grains receive `F_a N dt_dem` and reach time `t + dt_sph`;
//! 3. porosity at the fluid particles (Eq. 10) from the grains' new positions
//!    ([`Exchange::porosity_field`]);
//! 4. one SPH step with the reaction held over it ([`Solver::step`]): the fluid receives the
//!    impulse `f_i dt_sph`, the opposite of the grains'.
//!
//! Why the porosity follows the DEM sub-steps (the paper's Section 2.4 computes it first): the
//! fluid's pressure depends on the grains' positions through Eq. 10 (`rho = rs / n`), and the
//! SPH step evaluates its end-of-step pressure, which the next step's first kick uses, at time
//! `t + dt_sph`. With the porosity of time `t` that pressure lags the grains by one step, and
//! a restoring force that lags by `tau` anti-damps an oscillation of angular frequency `w` at
//! about `w^2 tau / 2` times the grains' share of its stiffness. In the saturated validation
//! deposit (19 mm of grains) an acoustic mode of 7 kHz grew at 340 /s and faked a pore
//! pressure build-up; `w^2 dt_sph / 2` is 1,160 /s there, so the lag accounts for it if the
//! grains carry about 0.3 of the mode's stiffness; with the porosity after the sub-steps the
//! mode no longer grows (`tests/coupled_loop.rs`, `a_grain_laden_acoustic_wave_loses_energy`,
//! fails with the porosity taken first).
//! With the porosity at `t + dt_sph` the pressure and the grains are at the same time level.
//! Held grains do not move: their porosity is computed afresh at the start of each step.
//!
//! So the exchange conserves momentum exactly (to round-off) over each step. Grains may be
//! held (the porous block, the reference run of the sedimentation pressure): then the DEM is
//! not advanced and the grains keep their positions and velocities.
//!
//! One clock: the fluid's time after a step is `t + dt_sph`, and the last DEM sub-step lands on
//! those same bits ([`DemSystem::advance_to`]); with held grains the DEM's clock and walls still
//! move to it ([`DemSystem::hold_to`]). So the DEM base wall and the SPH base dummies, which
//! both follow `shaking::BaseMotion`, are at the same place at every step. Gravity has one
//! owner at run time: [`Simulation::set_gravity`] sets the grains', the fluid's and Eq. 25's
//! together.
//!
//! The coupling owns only the exchange: [`crate::sph`] and [`crate::dem`] do not know of each
//! other. Units: SI.

use crate::coupling::exchange::{
    Exchange, ExchangeError, ExchangeParams, ExchangeStats, FluidMaterial, GrainsView, MirrorPlane,
};
use crate::dem::{DemError, DemSystem};
use crate::sph::{FluidForces, FluidState, Solver, SphError, SphParams, WallSet};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

mod checkpoint;

pub use checkpoint::SimCheckpoint;

/// Whether the grains move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GrainMotion {
    /// N DEM sub-steps per SPH step.
    Free,
    /// Grains stay where they are (the DEM is not advanced).
    Held,
}

/// Options of the coupled loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CoupledConfig {
    /// DEM sub-steps per SPH step, `N` (paper Section 2.4); `dt_sph = N dt_dem`.
    pub substeps: u32,
    /// Free or held grains.
    pub grains: GrainMotion,
    /// The exchange's options (drag law, one- or two-way, porosity floor).
    pub exchange: ExchangeParams,
    /// Safety on the drag relaxation times: the step must not exceed `relaxation_safety` times
    /// the shortest of them (NOTES: "step at most half of it").
    pub relaxation_safety: f64,
    /// An SPH step that the drag relaxation times do not allow is split into up to this many
    /// equal coupled steps, each of `N` DEM sub-steps of `dt_dem / k`, instead of being
    /// refused (a layer that densifies mid-run, whose drag grows, then slows the run there
    /// rather than stopping it); 1 refuses it.
    #[serde(default = "one")]
    pub max_split: u32,
}

fn one() -> u32 {
    1
}

impl Default for CoupledConfig {
    /// N = 1, free grains, the default exchange, relaxation safety 0.5, no splitting.
    fn default() -> Self {
        CoupledConfig {
            substeps: 1,
            grains: GrainMotion::Free,
            exchange: ExchangeParams::default(),
            relaxation_safety: 0.5,
            max_split: 1,
        }
    }
}

/// What stops a coupled run. Each names the limit or value and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CouplingError {
    #[error("fluid: {0}")]
    Sph(#[from] SphError),
    #[error("grains: {0}")]
    Dem(#[from] DemError),
    #[error("exchange: {0}")]
    Exchange(#[from] ExchangeError),
    /// A bad option.
    #[error("coupling option `{key}` = {value}: {allowed}")]
    BadOption {
        key: &'static str,
        value: f64,
        allowed: &'static str,
    },
    /// A step the explicit exchange cannot resolve.
    #[error(
        "SPH step {dt:e} s exceeds {safety} x the {which} drag relaxation time {tau:e} s \
         (at grain id {grain}): the explicitly held drag would overshoot. Use dt_sph <= {max:e} \
         s (fewer DEM sub-steps or a smaller DEM step), a lower viscosity, or let the step be \
         split (max_split; the scenario key steps.max_split)"
    )]
    Relaxation {
        which: &'static str,
        dt: f64,
        tau: f64,
        safety: f64,
        max: f64,
        grain: u64,
    },
}

/// Wall-clock time spent in each stage since the simulation was built.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    /// Eqs. 10, 19-26: porosity, interpolation, interaction forces, reaction.
    pub exchange: Duration,
    /// The SPH step.
    pub sph: Duration,
    /// The DEM sub-steps.
    pub dem: Duration,
}

/// A stage of the coupled step, for its timer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    Exchange,
    Dem,
    Sph,
}

impl StageTimes {
    fn of(&mut self, stage: Stage) -> &mut Duration {
        match stage {
            Stage::Exchange => &mut self.exchange,
            Stage::Dem => &mut self.dem,
            Stage::Sph => &mut self.sph,
        }
    }
}

/// The coupled system.
#[derive(Debug)]
pub struct Simulation {
    fluid: FluidState,
    walls: WallSet,
    sph: Solver,
    dem: DemSystem,
    exchange: Exchange,
    config: CoupledConfig,
    volume: Vec<f64>,
    diameter: Vec<f64>,
    last: Option<ExchangeStats>,
    /// Particles floored by the last porosity pass.
    floored: usize,
    /// Whether the porosity field the fluid carries may not be that of the present grain
    /// and fluid positions (before the first step, after a mutable borrow of either).
    porosity_stale: bool,
    times: StageTimes,
    steps: u64,
    /// SPH steps split for the drag relaxation time, and the most ways one was split.
    split: (u64, u32),
}

impl Simulation {
    /// Couples `fluid` (with `walls`, parameters `sph`) to the grains of `dem`, with grains
    /// mirrored across `mirrors` for Eq. 10. The boxes must be equal; the SPH step
    /// `N dt_dem` is checked against the fluid's limits here and against the drag relaxation
    /// times at every step.
    pub fn new(
        sph: SphParams,
        fluid: FluidState,
        mut walls: WallSet,
        dem: DemSystem,
        config: CoupledConfig,
        mirrors: Vec<MirrorPlane>,
    ) -> Result<Simulation, CouplingError> {
        let domain = dem.config().domain;
        if config.substeps == 0 {
            return Err(CouplingError::BadOption {
                key: "substeps",
                value: 0.0,
                allowed: "must be at least 1",
            });
        }
        if config.max_split == 0 {
            return Err(CouplingError::BadOption {
                key: "max_split",
                value: 0.0,
                allowed: "must be at least 1 (1: a step the drag relaxation time does not allow \
                          is refused)",
            });
        }
        if !(config.relaxation_safety > 0.0 && config.relaxation_safety <= 1.0) {
            return Err(CouplingError::BadOption {
                key: "relaxation_safety",
                value: config.relaxation_safety,
                allowed: "must lie in (0, 1]",
            });
        }
        let solver = Solver::new(&domain, sph, &fluid, &mut walls)?;
        let material = FluidMaterial {
            h: sph.h,
            density: sph.rho0,
            viscosity: sph.mu,
            // Buoyancy (Eq. 25) comes from the gravity the grains feel; a body force that
            // drives the fluid alone (the porous block) gives none.
            gravity: dem.config().gravity,
        };
        let mut exchange = Exchange::new(&domain, material, config.exchange, mirrors)?;
        exchange.set_background(sph.background);
        let lib = dem.library();
        let st = dem.state();
        let shape_of = |k: usize| &lib.shapes()[st.shape[k] as usize];
        let volume = (0..st.len()).map(|k| shape_of(k).volume()).collect();
        let diameter = (0..st.len())
            .map(|k| shape_of(k).equivalent_diameter())
            .collect();
        let mut sim = Simulation {
            fluid,
            walls,
            sph: solver,
            dem,
            exchange,
            config,
            volume,
            diameter,
            last: None,
            floored: 0,
            porosity_stale: true,
            times: StageTimes::default(),
            steps: 0,
            split: (0, 1),
        };
        sim.dem.check_time_step()?;
        sim.sph.limits(&sim.fluid).check(sim.dt())?;
        Ok(sim)
    }

    /// The SPH step `N dt_dem` (s).
    pub fn dt(&self) -> f64 {
        self.config.substeps as f64 * self.dem.config().dt
    }

    /// Model time (s).
    pub fn time(&self) -> f64 {
        self.fluid.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The fluid.
    pub fn fluid(&self) -> &FluidState {
        &self.fluid
    }

    /// The fluid, mutable (e.g. to damp a start-up transient); keep its lengths.
    pub fn fluid_mut(&mut self) -> &mut FluidState {
        self.porosity_stale = true;
        &mut self.fluid
    }

    /// The fluid's walls.
    pub fn walls(&self) -> &WallSet {
        &self.walls
    }

    /// The fluid solver.
    pub fn solver(&self) -> &Solver {
        &self.sph
    }

    /// The grains.
    pub fn dem(&self) -> &DemSystem {
        &self.dem
    }

    /// The grains, mutable.
    pub fn dem_mut(&mut self) -> &mut DemSystem {
        self.porosity_stale = true;
        &mut self.dem
    }

    /// The exchange (per-grain results of the last step).
    pub fn exchange(&self) -> &Exchange {
        &self.exchange
    }

    /// Statistics of the last exchange.
    pub fn last_exchange(&self) -> Option<&ExchangeStats> {
        self.last.as_ref()
    }

    /// Options.
    pub fn config(&self) -> &CoupledConfig {
        &self.config
    }

    /// Changes free / held grains (e.g. release grains after a fluid-only start).
    pub fn set_grain_motion(&mut self, motion: GrainMotion) {
        self.config.grains = motion;
    }

    /// Lets a step the drag relaxation times do not allow be split into up to `k` steps
    /// ([`CoupledConfig::max_split`]; 1 refuses it).
    pub fn set_max_split(&mut self, k: u32) -> Result<(), CouplingError> {
        if k == 0 {
            return Err(CouplingError::BadOption {
                key: "max_split",
                value: 0.0,
                allowed: "must be at least 1",
            });
        }
        self.config.max_split = k;
        Ok(())
    }

    /// Gravity (m/s^2), the one vector the grains, the fluid and Eq. 25's buoyancy feel.
    pub fn gravity(&self) -> DVec3 {
        self.dem.config().gravity
    }

    /// Sets gravity (m/s^2) for the grains, the fluid and Eq. 25's buoyancy together (a
    /// g-level or a slope's tilt, `gravity::Gravity::vector`). Checked before anything
    /// changes: a value the fluid refuses (its hydrostatic criterion) changes nothing.
    pub fn set_gravity(&mut self, g: DVec3) -> Result<(), CouplingError> {
        crate::dem::finite_vec("gravity (m/s^2)", g)?;
        self.sph.set_gravity(g, &self.fluid)?;
        self.exchange.set_gravity(g)?;
        self.dem.set_gravity(g)?;
        Ok(())
    }

    /// The buoyant weight (N) of the grains whose centroids lie above height `z` (m),
    /// `sum (m_a - rho_f V_a) g` for gravity magnitude `g` (m/s^2) and fluid density `rho_f`:
    /// over the cross-section, the vertical effective stress a deposit at rest carries there.
    pub fn buoyant_weight_above(&self, z: f64, g: f64, rho_f: f64) -> f64 {
        let st = self.dem.state();
        (0..st.len())
            .filter(|&a| st.position[a].z > z)
            .map(|a| st.mass[a] * g - rho_f * self.volume[a] * g)
            .sum::<f64>()
    }

    /// Checks the DEM step against the critical step of the present contacts (which shortens
    /// as grains gain contacts).
    pub fn check_time_step(&mut self) -> Result<(), CouplingError> {
        self.dem.check_time_step()?;
        Ok(())
    }

    /// Time per stage so far.
    pub fn stage_times(&self) -> StageTimes {
        self.times
    }

    /// The fluid's force budget at the end of the last step (`sph::FluidForces`): what its
    /// container carries, what its pair forces sum to.
    pub fn fluid_forces(&self) -> FluidForces {
        self.sph.fluid_forces(&self.fluid)
    }

    /// Volumes of the grains (m^3), by grain index.
    pub fn grain_volumes(&self) -> &[f64] {
        &self.volume
    }

    /// Advances one SPH step and its N DEM sub-steps (module doc: the loop, stage by stage).
    /// A refused drag relaxation limit or fluid limit (CFL, viscous, body force) leaves the
    /// state as it was but for the derived porosity and reaction fields: both are checked
    /// before the DEM sub-steps. The SPH step checks its limits again with the porosity of
    /// the grains' new positions; a refusal there (a limit crossed within this very step)
    /// leaves the grains one step ahead of the fluid, and an error from inside the fluid step
    /// means the run diverged: a run's last checkpoint is then its last good state.
    pub fn step(&mut self) -> Result<(), CouplingError> {
        let free = self.config.grains == GrainMotion::Free;
        // 0. Eq. 10 afresh when the field the fluid carries is not that of the present
        //    positions: held grains (the fluid moved through a fixed field), the first step,
        //    or a change made through `fluid_mut` / `dem_mut`.
        if !free || self.porosity_stale {
            self.timed(Stage::Exchange, Self::porosity_pass)?;
        }
        // 1. Eqs. 20-21 at the grains, Eqs. 19, 22-25 per grain, Eq. 26 onto the fluid.
        let stats = self.timed(Stage::Exchange, Self::interaction)?;
        let dt = self.dt();
        let k = self.split_for(&stats, dt)?;
        if k == 1 {
            // One clock: the grains' last sub-step lands on the time bits the SPH step will
            // give the fluid (`t + dt`, the same expression), so both bases see one time.
            let t_end = self.fluid.time + dt;
            self.advance(free, dt, t_end)?;
        } else {
            self.advance_split(free, dt, k)?;
        }
        self.steps += 1;
        Ok(())
    }

    /// Stages 2-4 of a step of `dt` ending at `t_end`, the interaction forces computed: the
    /// fluid's limits checked before anything moves, the DEM sub-steps (or the held grains'
    /// clock), Eq. 10 at the new positions, the SPH step.
    fn advance(&mut self, free: bool, dt: f64, t_end: f64) -> Result<(), CouplingError> {
        // The fluid's limits before the grains move, so that a refusal leaves both as they
        // were (the SPH step checks them again with the porosity of the new positions).
        self.sph.limits(&self.fluid).check(dt)?;
        if free {
            // 2. N DEM sub-steps with the interaction forces held.
            self.timed(Stage::Dem, |s| s.dem_substeps(t_end))?;
            // 3. Eq. 10 at the grains' new positions, which the fluid's end-of-step pressure
            //    must see (module doc).
            self.timed(Stage::Exchange, Self::porosity_pass)?;
        } else {
            self.dem.hold_to(t_end);
        }
        // 4. One SPH step with the reaction held.
        self.timed(Stage::Sph, |s| s.sph_step(dt))
    }

    /// The step of `dt` as `k` coupled steps of `dt / k`, each with its own interaction
    /// forces and `N` DEM sub-steps of `dt_dem / k`; the last lands on `t + dt` for both
    /// phases. The first reuses the interaction just computed (the same positions).
    fn advance_split(&mut self, free: bool, dt: f64, k: u32) -> Result<(), CouplingError> {
        let t0 = self.fluid.time;
        let dt_dem = self.dem.config().dt;
        let sub = dt / k as f64;
        self.dem.set_time_step_unchecked(dt_dem / k as f64);
        let mut result = Ok(());
        for j in 0..k {
            if j > 0 {
                if !free {
                    result = self.timed(Stage::Exchange, Self::porosity_pass);
                }
                if result.is_ok() {
                    result = self
                        .timed(Stage::Exchange, Self::interaction)
                        .and_then(|st| self.split_for(&st, sub).map(|_| ()));
                }
            }
            let t_end = if j + 1 == k {
                t0 + dt
            } else {
                self.fluid.time + sub
            };
            result = result.and_then(|_| self.advance(free, sub, t_end));
            if result.is_err() {
                break;
            }
            self.fluid.time = t_end;
        }
        self.dem.set_time_step_unchecked(dt_dem);
        result?;
        self.split = (self.split.0 + 1, self.split.1.max(k));
        Ok(())
    }

    /// SPH steps split for the drag relaxation time so far, and the most ways one was split
    /// (1: none was).
    pub fn split_steps(&self) -> (u64, u32) {
        self.split
    }

    /// Runs one stage, adding its wall-clock time to `stage`'s.
    fn timed<T>(&mut self, stage: Stage, f: impl FnOnce(&mut Self) -> T) -> T {
        let t0 = Instant::now();
        let out = f(self);
        *self.times.of(stage) += t0.elapsed();
        out
    }

    /// Eq. 10 at the fluid particles from the grains' present positions.
    fn porosity_pass(&mut self) -> Result<(), CouplingError> {
        let view = grains_view(&self.dem, &self.volume, &self.diameter);
        self.floored = self.exchange.porosity_field(&mut self.fluid, &view)?;
        self.porosity_stale = false;
        Ok(())
    }

    /// The interaction forces on the grains and their reaction on the fluid. The reaction is
    /// a derived field, recomputed at every step: a refusal after it leaves the state
    /// (positions, velocities, densities) as it was.
    fn interaction(&mut self) -> Result<ExchangeStats, CouplingError> {
        let view = grains_view(&self.dem, &self.volume, &self.diameter);
        let stats = self
            .exchange
            .interaction(&mut self.fluid, &view, self.floored)?;
        self.last = Some(stats);
        Ok(stats)
    }

    /// N DEM sub-steps with the exchange's forces in the grains' external slots.
    fn dem_substeps(&mut self, t_end: f64) -> Result<(), CouplingError> {
        let forces = self.exchange.grains().iter().map(|g| g.force);
        self.dem.set_external_forces(forces)?;
        self.dem.advance_to(self.config.substeps as u64, t_end);
        Ok(())
    }

    /// One SPH step of `N dt_dem`.
    fn sph_step(&mut self, dt: f64) -> Result<(), CouplingError> {
        self.sph.step(&mut self.fluid, &mut self.walls, dt)?;
        Ok(())
    }

    /// Into how many equal steps a step of `dt` must be split for the drag relaxation times of
    /// `stats` (1: none), or the refusal naming the binding one when that is more than
    /// `max_split`.
    fn split_for(&self, stats: &ExchangeStats, dt: f64) -> Result<u32, CouplingError> {
        let safety = self.config.relaxation_safety;
        let free = self.config.grains == GrainMotion::Free;
        let grain = if free {
            stats.grain_relaxation
        } else {
            (f64::INFINITY, 0)
        };
        let mut k = 1u32;
        for (which, (tau, a)) in [("fluid", stats.fluid_relaxation), ("grain", grain)] {
            if dt > safety * tau {
                let need = (dt / (safety * tau)).ceil();
                if need > self.config.max_split as f64 {
                    return Err(CouplingError::Relaxation {
                        which,
                        dt,
                        tau,
                        safety,
                        max: safety * tau,
                        grain: self.dem.state().id[a],
                    });
                }
                k = k.max(need as u32);
            }
        }
        Ok(k)
    }
}

/// What the exchange reads of the grains of `dem`, with their volumes and diameters.
fn grains_view<'a>(dem: &'a DemSystem, volume: &'a [f64], diameter: &'a [f64]) -> GrainsView<'a> {
    let st = dem.state();
    GrainsView {
        position: &st.position,
        velocity: &st.velocity,
        volume,
        diameter,
        mass: &st.mass,
    }
}

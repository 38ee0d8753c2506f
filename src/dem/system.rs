//! [`DemSystem`]: a DEM run as its parameters, its shapes, its state ([`DemState`]: what a
//! checkpoint holds) and its pipeline ([`Pipeline`]: scratch and caches, all derivable from
//! the state). The step itself is in [`super::pipeline`], the loop in the [module doc](super).

use super::config::{DemConfig, GrainInit, MAX_WALLS};
use super::contacts::ContactList;
use super::dem_state::DemState;
use super::pipeline::Pipeline;
use super::wall::WallContact;
use super::{DemError, GrainState, ShapeLibrary, Wall, finite_vec, non_negative, positive};
use crate::geometry::narrow::{NarrowStats, Odometer};
use glam::DVec3;

/// Grains, walls and contacts in motion.
#[derive(Debug, Clone)]
pub struct DemSystem {
    pub(super) config: DemConfig,
    pub(super) library: ShapeLibrary,
    pub(super) state: DemState,
    pub(super) pipe: Pipeline,
}

impl DemSystem {
    /// Builds a system; checks every input and refuses a time step above the critical step
    /// bound for the expected coordination.
    pub fn new(
        config: DemConfig,
        library: ShapeLibrary,
        grains: &[GrainInit],
        walls: Vec<Wall>,
    ) -> Result<DemSystem, DemError> {
        // Parameters first, then the grains (from_state checks the parameters again, for its
        // own callers).
        check_config(&config)?;
        let mut state = GrainState::default();
        let mut ids: Vec<u64> = grains.iter().map(|g| g.id).collect();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(DemError::DuplicateId(w[0]));
        }
        for g in grains {
            let shape = library.get(g.shape).ok_or(DemError::UnknownShape {
                id: g.id,
                shape: g.shape,
                len: library.len(),
            })?;
            positive("grain density (kg/m^3)", g.density)?;
            finite_vec("grain position (m)", g.position)?;
            finite_vec("grain velocity (m/s)", g.velocity)?;
            finite_vec("grain angular velocity (rad/s)", g.angular_velocity)?;
            let ql = g.orientation.length();
            if !(ql.is_finite() && ql > 0.0) {
                return Err(DemError::Vector {
                    name: "grain orientation (quaternion x, y, z)",
                    value: [g.orientation.x, g.orientation.y, g.orientation.z],
                    allowed: "must be a finite, non-zero quaternion",
                });
            }
            state.id.push(g.id);
            state.shape.push(g.shape as u32);
            state.position.push(g.position);
            state.periods.push([0; 3]);
            state.orientation.push(g.orientation / ql);
            state.velocity.push(g.velocity);
            state.angular_velocity.push(g.angular_velocity);
            state.mass.push(g.density * shape.volume());
            state.inertia.push(g.density * shape.body_moments());
            state.force.push(DVec3::ZERO);
            state.torque.push(DVec3::ZERO);
            state.external_force.push(DVec3::ZERO);
            state.external_torque.push(DVec3::ZERO);
            state.odometer.push(Odometer::default());
        }
        DemSystem::from_state(config, library, state, walls)
    }

    /// A system from a saved grain state (contact history starts afresh); the parameters are
    /// checked as [`DemSystem::new`] checks them.
    pub fn from_state(
        config: DemConfig,
        library: ShapeLibrary,
        grains: GrainState,
        walls: Vec<Wall>,
    ) -> Result<DemSystem, DemError> {
        check_config(&config)?;
        grains.check_lengths().map_err(DemError::State)?;
        if walls.len() > MAX_WALLS {
            return Err(DemError::State(format!(
                "{} walls: at most {MAX_WALLS} are supported (the gather keeps one bit per \
                 wall and grain for the walls in reach)",
                walls.len()
            )));
        }
        for (k, &s) in grains.shape.iter().enumerate() {
            if s as usize >= library.len() {
                return Err(DemError::UnknownShape {
                    id: grains.id[k],
                    shape: s as usize,
                    len: library.len(),
                });
            }
        }
        let pipe = Pipeline::new(&config, &library, &grains, walls.len())?;
        let n = grains.len();
        let stride = walls.len().max(1);
        let state = DemState {
            grains,
            walls,
            contacts: ContactList::default(),
            wall_contacts: vec![WallContact::default(); n * stride],
            wall_live: vec![false; n * stride],
            time: 0.0,
            steps: 0,
        };
        let mut sys = DemSystem {
            config,
            library,
            state,
            pipe,
        };
        sys.set_time_step(config.dt)?;
        Ok(sys)
    }

    /// Sets the time step, refusing one above `safety x` the critical step (the larger of the
    /// expected-coordination bound and the current contacts' estimate).
    pub fn set_time_step(&mut self, dt: f64) -> Result<(), DemError> {
        positive("time step dt (s)", dt)?;
        let mut c = self.critical_step_bound();
        let now = self.critical_step();
        if now.critical < c.critical {
            c = now;
        }
        let allowed = self.config.safety * c.critical;
        if dt > allowed {
            return Err(DemError::TimeStep {
                requested: dt,
                critical: c.critical,
                allowed,
                safety: self.config.safety,
                grain: c.grain,
                kind: c.kind(),
            });
        }
        self.config.dt = dt;
        Ok(())
    }

    /// Sets the time step (s) without the critical-step check: for a coupled step split into
    /// shorter ones and back (`step::Simulation`), where the shorter step is safer and the
    /// longer one was checked before.
    pub(crate) fn set_time_step_unchecked(&mut self, dt: f64) {
        self.config.dt = dt;
    }

    /// Checks the current step against the current contacts' critical step.
    pub fn check_time_step(&mut self) -> Result<(), DemError> {
        self.set_time_step(self.config.dt)
    }

    /// Advances one step of `dt` (velocity Verlet; [`Pipeline::step`]).
    pub fn step(&mut self) {
        self.pipe.step(&self.config, &self.library, &mut self.state);
    }

    /// Advances `n` steps.
    pub fn steps(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// Advances `n >= 1` steps of `dt`, the last landing on model time `t_end` (s) exactly,
    /// which must be `n dt` after the present time to round-off: the coupled loop's one
    /// clock, so that the grains' walls and the fluid's see the same time bits.
    pub fn advance_to(&mut self, n: u64, t_end: f64) {
        debug_assert!(n >= 1);
        debug_assert!(
            (t_end - (self.state.time + n as f64 * self.config.dt)).abs() <= 1e-9 * self.config.dt,
            "t_end {t_end} is not {n} steps of {} after {}",
            self.config.dt,
            self.state.time
        );
        for _ in 1..n {
            self.step();
        }
        self.pipe
            .step_to(&self.config, &self.library, &mut self.state, t_end);
    }

    /// Moves the clock to `t_end` (s) with the grains held where they are: the walls follow
    /// their prescribed motion to that time, nothing else moves (the coupled loop with held
    /// grains, whose clock must still run with the fluid's).
    pub fn hold_to(&mut self, t_end: f64) {
        let dt = t_end - self.state.time;
        self.state.time = t_end;
        self.state
            .walls
            .iter_mut()
            .for_each(|w| w.advance(t_end, dt));
    }

    /// The grains.
    pub fn state(&self) -> &GrainState {
        &self.state.grains
    }

    /// The grains, mutable: change values (velocities, external slots), never the lengths.
    /// Forces are re-evaluated at the next step only through its own loop, so a change of
    /// position takes effect one half-kick late; set positions before the first step.
    pub fn state_mut(&mut self) -> &mut GrainState {
        self.pipe.forget_kicks();
        &mut self.state.grains
    }

    /// The whole state: grains, walls, contact history and clock.
    pub fn dem_state(&self) -> &DemState {
        &self.state
    }

    /// External force slots (N), kept until changed (the fluid coupling fills them).
    pub fn external_force_mut(&mut self) -> &mut [DVec3] {
        &mut self.state.grains.external_force
    }

    /// Replaces the external force slots with `forces` (N, one per grain, in grain order) so
    /// that they act over the whole of the next step: the force of the last evaluation, which
    /// the first half kick uses, is corrected by the change. A coupling that holds its forces
    /// over N steps then passes exactly `F N dt` of impulse (exact without local damping,
    /// whose nonlinear term is re-evaluated only at the next evaluation). The forces are
    /// checked before any slot changes, so a refusal leaves the grains as they were.
    pub fn set_external_forces<I>(&mut self, forces: I) -> Result<(), DemError>
    where
        I: IntoIterator<Item = DVec3>,
        I::IntoIter: ExactSizeIterator + Clone,
    {
        let forces = forces.into_iter();
        let grains = &mut self.state.grains;
        if forces.len() != grains.len() {
            return Err(DemError::State(format!(
                "{} external forces for {} grains",
                forces.len(),
                grains.len()
            )));
        }
        if let Some(f) = forces.clone().find(|f| !f.is_finite()) {
            return Err(DemError::Vector {
                name: "external force",
                value: f.to_array(),
                allowed: "every component must be finite",
            });
        }
        let primed = self.pipe.primed();
        for ((slot, total), f) in grains
            .external_force
            .iter_mut()
            .zip(grains.force.iter_mut())
            .zip(forces)
        {
            if primed {
                *total += f - *slot;
            }
            *slot = f;
        }
        Ok(())
    }

    /// External torque slots (N m).
    pub fn external_torque_mut(&mut self) -> &mut [DVec3] {
        &mut self.state.grains.external_torque
    }

    /// Sets gravity (m/s^2), e.g. to ramp a g-level or a tilt.
    pub fn set_gravity(&mut self, g: DVec3) -> Result<(), DemError> {
        self.config.gravity = finite_vec("gravity (m/s^2)", g)?;
        Ok(())
    }

    /// Sets the PFC local damping coefficient in [0, 1) (on for a quasi-static preparation,
    /// off for dynamics).
    pub fn set_local_damping(&mut self, alpha: f64) -> Result<(), DemError> {
        self.config.local_damping = local_damping("local damping", alpha)?;
        Ok(())
    }

    /// Sets the clock (model time in s, steps taken), for a run that goes on from a saved
    /// state.
    pub fn set_clock(&mut self, time: f64, steps: u64) -> Result<(), DemError> {
        self.state.time = non_negative("model time (s)", time)?;
        self.state.steps = steps;
        Ok(())
    }

    /// Position of grain `k` with the periodic crossings undone (m).
    pub fn unwrapped_position(&self, k: usize) -> DVec3 {
        let g = &self.state.grains;
        let p = g.periods[k];
        let len = self.config.domain.lengths();
        g.position[k] + DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) * len
    }

    /// The shape library.
    pub fn library(&self) -> &ShapeLibrary {
        &self.library
    }

    /// The run parameters.
    pub fn config(&self) -> &DemConfig {
        &self.config
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.state.walls
    }

    /// The walls, mutable (to drive a wall's motion step by step).
    pub fn walls_mut(&mut self) -> &mut [Wall] {
        &mut self.state.walls
    }

    /// The force each wall received from the grains at the last force evaluation (N).
    pub fn wall_forces(&self) -> &[DVec3] {
        self.pipe.wall_forces()
    }

    /// Model time (s).
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.state.steps
    }

    /// Broad-phase rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.pipe.rebuilds()
    }

    /// Narrow-phase counters summed over tasks.
    pub fn narrow_stats(&self) -> NarrowStats {
        self.pipe.narrow_stats()
    }
}

/// Checks the parameters a system is built with.
fn check_config(config: &DemConfig) -> Result<(), DemError> {
    config.law.validate()?;
    if let Some(l) = &config.wall_law {
        l.validate()?;
    }
    positive("time step dt (s)", config.dt)?;
    finite_vec("gravity (m/s^2)", config.gravity)?;
    local_damping("local damping alpha", config.local_damping)?;
    if !(config.safety.is_finite() && config.safety > 0.0 && config.safety <= 1.0) {
        return Err(DemError::Parameter {
            name: "time-step safety factor",
            value: config.safety,
            allowed: "must lie in (0, 1]",
        });
    }
    non_negative("expected coordination", config.expected_coordination)?;
    Ok(())
}

/// A PFC local damping coefficient: it must lie in [0, 1).
fn local_damping(name: &'static str, alpha: f64) -> Result<f64, DemError> {
    if alpha.is_finite() && (0.0..1.0).contains(&alpha) {
        Ok(alpha)
    } else {
        Err(DemError::Parameter {
            name,
            value: alpha,
            allowed: "must lie in [0, 1)",
        })
    }
}

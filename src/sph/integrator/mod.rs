//! Time integration of the fluid and the time-step limits.
//!
//! # Integrator: kick-drift-kick Verlet, the density as a position (second order)
//!
//! Per step of length `dt`, with `a^n` from the evaluation that ended the previous step and
//! the external force `f` held over the step:
//!
//! 1. kick: `v^{n+1/2} = v^n + dt/2 (a^n + f/m)`; drift to the half step,
//!    `x^{n+1/2} = x^n + dt/2 v^{n+1/2}`;
//! 2. continuity there: `D^{n+1/2} = d rs/dt` at `(x^{n+1/2}, v^{n+1/2})` at `t + dt/2`
//!    (walls moved there), with the volumes `m / rs` of `rs^n + dt/2 D^{n-1/2}`;
//! 3. the rest of the drift, `x^{n+1} = x^{n+1/2} + dt/2 v^{n+1/2}`, and the density's whole
//!    step `rs^{n+1} = rs^n + dt D^{n+1/2}`; predict `v* = v^{n+1/2} + dt/2 (a^n + f/m)`;
//! 4. evaluate `a^{n+1}` at `(x^{n+1}, v*, rs^{n+1})` at `t + dt`;
//! 5. kick: `v^{n+1} = v^{n+1/2} + dt/2 (a^{n+1} + f/m)`.
//!
//! Why: the pressure waves are an oscillation between the velocity (kicked by the pressure
//! gradient) and the density (moved by the velocity's divergence). Moving the density like a
//! position, with the half-step velocity, makes the scheme Stormer-Verlet for that pair:
//! symplectic, so without viscosity a pressure wave neither grows nor decays for any step
//! inside the CFL limit. Viscosity is the one velocity-dependent force left at the end of the
//! step, evaluated at the predicted `v*` (an `O(dt^2)` error per rate, second order).
//!
//! The scheme before this one kicked the density like the velocity, by the trapezoidal rule
//! with its end rate evaluated at Euler-predicted velocities and densities, which is Heun's
//! method for that pair. Heun's method amplifies an oscillation of frequency `w` by
//! `sqrt(1 + (w dt)^4 / 4)` per step. Near the CFL limit this beats the viscosity. It was
//! measured on the rippled porous column of `tests/sph_porosity_field.rs`, with no drag, at
//! 30 g and `dt` = 1.2e-6 s (the coupled deposit's step):
//! - the largest speed grew about 200 /s (about 300 /s without viscosity);
//! - at 0.6e-6 s it decayed;
//! - at 1.6e-6 s (inside the porous CFL limit of 1.64e-6) the fluid blew up;
//! - pure fluid without viscosity grew about 360 /s at 2.0e-6 s, and at 2.4e-6 s (CFL
//!   2.5e-6) the solver stopped it with an error.
//!
//! With this scheme the same column decays at 1.2e-6 and at 1.6e-6 s, and stays at the level it
//! started from without viscosity (the test there).
//! The price is a second pass over the neighbour lists per step, for continuity alone: the
//! 50,000-particle tank's step takes 37 % longer on one thread (`BENCHMARKS.md`). Pair forces
//! stay antisymmetric, so momentum is conserved as in any SPH scheme.
//!
//! # Porosity fields: continuity along a particle's path
//!
//! With a porosity field ([`FluidState::porosity_gradient`] set: Eq. 10 around the grains),
//! a particle that moves through a fixed porous medium must keep its intrinsic density
//! `rho = rs / n`: only the convergence of the superficial flux `n u` compresses the fluid,
//! `D rho / Dt = -(rho / n) (div(n u) + dn/dt|_x)`. The volume form of Eq. 6,
//! `D rs_i/Dt = rs_i sum_j V_j u_ij . grad W`, does not see the particle's own passage through
//! the field (`sum_j V_j grad W = 0` for equal volumes), so `rs_i` stays while `n(x_i)`
//! changes and the pressure follows `-c_s^2 rho dn/n`: a force along the porosity gradient
//! that grows with the displacement (measured: a deposit's fluid blew up within 2.5 ms at
//! c_s = 500 m/s with the grains held; `tests/porosity_field_continuity.rs` keeps it as its
//! control). The mass
//! form of Eq. 6 cancels the particle's own term only as far as the SPH gradient of `n`
//! matches the field's, and still grows, at about a tenth of the rate.
//!
//! So in field mode continuity is `D rs_i/Dt = rho_i (sum_j V_j c_ij (n_i u_i - n_j u_j) .
//! grad W + u_i . grad n_i)`: the SPH divergence of the superficial flux plus the particle's
//! own passage along the field's exact gradient. Between two evaluations of the field the
//! porosity moves with the particle along that gradient, `n_i += grad n_i . dx_i`, so that
//! `rs / n` is unchanged by the passage. For `q = n xi` (`xi` the displacement) this
//! continuity is the adjoint of the volume-form pressure gradient: with `s_i = -(1/n_i) D_i(q)`
//! the density perturbation, the acoustic energy `sum_i V_i |dq_i/dt|^2 / 2 + c_s^2 sum_i V_i
//! n_i s_i^2 / 2` is conserved by the linearised equations away from walls. At a wall the
//! dummies' pressure (Eq. 16) mirrors the fluid's, so their flux must mirror it as well: a
//! dummy enters continuity with `n_w u_w`, its Eq. (14) velocity, not the wall's own (with the
//! wall's velocity that energy grew by a factor of 10 per 1.2 ms in a porous column against a
//! base wall; with Eq. 14 it decays under viscosity). Where `n` is uniform this is the volume
//! form. With carried porosity (no gradient) continuity is the volume form, with the wall's
//! velocity for a dummy, as validated by the pure-fluid tests.
//!
//! The time-step limits are [`StepLimits`]' (module `limits`); the neighbour lists, their
//! rebuilds and their restart from a restored state are in module `lists`; one evaluation of
//! the rates (the points, the kernel correction's factors, the pair loops) in `evaluate`; what
//! a step refuses in `checks`.

mod budget;
mod checks;
mod evaluate;
mod limits;
mod lists;

pub use budget::FluidForces;
pub use limits::StepLimits;

use super::eos::Tait;
use super::forces::{PairConstants, Point};
use super::kernel::Wendland;
use super::state::FluidState;
use super::wall::WallSet;
use super::{SphError, SphParams};
use crate::domain::{Domain, ImageShifts};
use crate::neighbor::{CellGrid, NeighborList};
use checks::{check_finite, check_inputs, check_walls};
use glam::DVec3;
use rayon::prelude::*;

/// Lowest porosity the integrator moves a field porosity to along its gradient (the field
/// itself is floored by whoever evaluates it; this only keeps `rs / n` finite).
const POROSITY_MIN: f64 = 1e-3;

/// The hydrostatic criterion `c_s^2 >= 100 |g| H`, `H` the fluid's extent along gravity plus
/// one spacing.
fn check_sound_speed(params: &SphParams, state: &FluidState) -> Result<(), SphError> {
    let g = params.gravity.length();
    if g > 0.0 && !state.is_empty() {
        let dir = params.gravity / g;
        let (lo, hi) = state
            .position
            .iter()
            .map(|x| x.dot(dir))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), s| {
                (l.min(s), h.max(s))
            });
        let height = hi - lo + params.dp;
        let min = (100.0 * g * height).sqrt();
        if params.c_s < min {
            return Err(SphError::SoundSpeedTooLow {
                c_s: params.c_s,
                min,
                height,
            });
        }
    }
    Ok(())
}

/// Which rates an evaluation computes (module doc): the density rate at the half step, or the
/// accelerations at the end of the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Pass {
    Continuity,
    Forces,
}

/// Advances a [`FluidState`] with its [`WallSet`]. Holds only parameters and scratch
/// buffers (reused, so the hot loops do not allocate): the state belongs to the caller.
#[derive(Debug)]
pub struct Solver {
    params: SphParams,
    kernel: Wendland,
    eos: Tait,
    domain: Domain,
    grid: CellGrid,
    list: NeighborList,
    shifts: ImageShifts,
    constants: PairConstants,
    /// Positions of fluid then dummies, as binned.
    points_x: Vec<DVec3>,
    x_at_build: Vec<DVec3>,
    built: bool,
    points: Vec<Point>,
    /// Moment traces of the present configuration when computed before the pair loop.
    traces: Vec<[f64; 2]>,
    v_half: Vec<DVec3>,
    v_pred: Vec<DVec3>,
    rs_pred: Vec<f64>,
    p_pred: Vec<f64>,
    body_acc: Vec<DVec3>,
    rebuilds: u64,
}

impl Solver {
    /// A solver for `state` and `walls` in `domain`. Checks the parameters, the state, the
    /// periodic lengths against the neighbour cutoff `2h + skin`, that no fluid particle is
    /// inside a wall, and the hydrostatic criterion `c_s^2 >= 100 |g| H` with `H` the fluid's
    /// extent along gravity plus one spacing.
    pub fn new(
        domain: &Domain,
        params: SphParams,
        state: &FluidState,
        walls: &mut WallSet,
    ) -> Result<Solver, SphError> {
        params.validate()?;
        state.validate()?;
        let kernel = Wendland::new(params.h);
        let grid = CellGrid::new(domain, kernel.support() + params.skin)?;
        check_sound_speed(&params, state)?;
        walls.move_to(state.time);
        check_walls(state, walls)?;
        let shifts = ImageShifts::new(domain);
        let constants = PairConstants {
            mu_sum: 2.0 * params.mu,
            eta2: 0.01 * params.h * params.h,
            inv_w_dp: 1.0 / kernel.w(params.dp),
            gravity: params.gravity,
            form: params.form,
            background: params.background,
            rho0: params.rho0,
        };
        Ok(Solver {
            eos: Tait::new(params.rho0, params.c_s),
            params,
            kernel,
            domain: *domain,
            grid,
            list: NeighborList::new(),
            shifts,
            constants,
            points_x: Vec::new(),
            x_at_build: Vec::new(),
            built: false,
            points: Vec::new(),
            traces: Vec::new(),
            v_half: Vec::new(),
            v_pred: Vec::new(),
            rs_pred: Vec::new(),
            p_pred: Vec::new(),
            body_acc: Vec::new(),
            rebuilds: 0,
        })
    }

    /// Sets gravity (m/s^2) for the steps to come (a g-level or a tilt changed during a run),
    /// checking the hydrostatic criterion of [`Solver::new`] against `state` for it.
    pub fn set_gravity(&mut self, gravity: DVec3, state: &FluidState) -> Result<(), SphError> {
        let params = SphParams {
            gravity,
            ..self.params
        };
        params.validate()?;
        check_sound_speed(&params, state)?;
        self.params = params;
        self.constants.gravity = gravity;
        Ok(())
    }

    /// The parameters.
    pub fn params(&self) -> &SphParams {
        &self.params
    }

    /// The equation of state.
    pub fn eos(&self) -> &Tait {
        &self.eos
    }

    /// The kernel.
    pub fn kernel(&self) -> &Wendland {
        &self.kernel
    }

    /// How many times the neighbour lists were built.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// Advances by `dt` (s); see the module doc for the scheme. On error the state may be
    /// partly advanced and should be discarded.
    pub fn step(
        &mut self,
        state: &mut FluidState,
        walls: &mut WallSet,
        dt: f64,
    ) -> Result<(), SphError> {
        self.limits(state).check(dt)?;
        check_inputs(state)?;
        let nf = state.len();
        let field = !state.porosity_gradient.is_empty();
        for buf in [&mut self.v_half, &mut self.v_pred, &mut self.body_acc] {
            buf.resize(nf, DVec3::ZERO);
        }
        for buf in [&mut self.rs_pred, &mut self.p_pred] {
            buf.resize(nf, 0.0);
        }
        if !state.rates_valid {
            // Changed by hand: the moments of earlier evaluations no longer apply.
            state.kernel_moment_count = 0;
            self.v_pred.copy_from_slice(&state.velocity);
            self.rs_pred.copy_from_slice(&state.superficial_density);
            self.evaluate(state, walls, state.time, Pass::Forces);
            // No half-step rate yet: the first half step starts from the density as it is.
            state.density_rate.iter_mut().for_each(|d| *d = 0.0);
        }
        let half = 0.5 * dt;
        let move_porosity = |state: &mut FluidState, v: &[DVec3]| {
            if field {
                // The porosity moves with the particle along the field's gradient (module doc).
                state
                    .porosity
                    .par_iter_mut()
                    .zip(&state.porosity_gradient)
                    .zip(v)
                    .for_each(|((n, g), vh)| {
                        *n = (*n + half * g.dot(*vh)).clamp(POROSITY_MIN, 1.0);
                    });
            }
        };
        // Step 1: kick, and drift to the half step; continuity there sees the half-step
        // velocity, and the density the last half-step rate predicts.
        (
            &mut state.position,
            &state.velocity,
            &state.superficial_density,
        )
            .into_par_iter()
            .zip((&mut self.v_half, &mut self.v_pred, &mut self.rs_pred))
            .enumerate()
            .for_each(|(i, ((x, v, rs), (vh, vp, rp)))| {
                let a = state.acceleration[i] + state.external_force[i] / state.mass[i];
                *vh = *v + half * a;
                *x += half * *vh;
                *vp = *vh;
                *rp = *rs + half * state.density_rate[i];
            });
        move_porosity(state, &self.v_half);
        // Step 2: continuity at the half step.
        self.evaluate(state, walls, state.time + half, Pass::Continuity);
        // Step 3: the rest of the drift, the density's whole step, the predicted velocity.
        (
            &mut state.position,
            &mut state.superficial_density,
            &state.density_rate,
        )
            .into_par_iter()
            .zip((&self.v_half, &mut self.v_pred, &mut self.rs_pred))
            .enumerate()
            .for_each(|(i, ((x, rs, d), (vh, vp, rp)))| {
                let a = state.acceleration[i] + state.external_force[i] / state.mass[i];
                *x += half * *vh;
                *rs += dt * *d;
                *vp = *vh + half * a;
                *rp = *rs;
            });
        move_porosity(state, &self.v_half);
        let t_new = state.time + dt;
        // Step 4.
        self.evaluate(state, walls, t_new, Pass::Forces);
        state.time = t_new;
        // Step 5, and the outputs consistent with the new superficial density.
        let eos = self.eos;
        (
            &mut state.velocity,
            &state.superficial_density,
            &mut state.density,
            &mut state.pressure,
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (v, rs, rho, p))| {
                let a = state.acceleration[i] + state.external_force[i] / state.mass[i];
                *v = self.v_half[i] + half * a;
                *rho = *rs / state.porosity[i];
                *p = eos.pressure(*rho);
            });
        state.rates_valid = true;
        check_finite(state)?;
        check_walls(state, walls)
    }
}

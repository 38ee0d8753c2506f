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
//! 50,000-particle tank's step takes 37 % longer on one thread (`BENCHMARKS.md`). Pair forces stay antisymmetric, so momentum is
//! conserved as in any SPH scheme.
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
//! c_s = 500 m/s with the grains held; `examples/porosity_field_instability.rs`). The mass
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
//! # Time-step limits
//! - CFL: `0.25 h sqrt(n_min) / c_s`: the paper's `0.25 h / c_s` with the porous wave speed,
//!   since `dP/d(rs) = c_s^2 / n` at fixed porosity (equal to it in pure fluid);
//! - viscous: `0.125 h^2 rs_min / mu`, with the superficial density because Eq. (8) divides
//!   by `rs` (the effective kinematic viscosity is `mu / (n rho)`);
//! - body force: `0.25 sqrt(h / |g + f/m|_max)`.
//!
//! A requested step above any of them is refused with the limit named.
//!
//! Neighbour lists reach `2h + skin` and are rebuilt (positions wrapped into the periodic box
//! at that moment) when some point has moved more than `skin / 2` since the last build; every
//! reduction is order-fixed, so the bits do not depend on the thread count. The positions of
//! the last build and its time are kept in the state ([`FluidState::list_anchor`]); a new
//! solver for a restored state rebuilds the same lists from them, so a restart continues bit
//! for bit. Dummies of a sliding wall are brought into the periodic box by whole periods chosen
//! at each build from the wall's displacement alone, for the same reason.

use super::eos::Tait;
use super::forces::{
    KernelCorrection, PairConstants, Point, PressureForm, correction_factor, fluid_continuity,
    fluid_rates, moment_traces,
};
use super::kernel::Wendland;
use super::state::FluidState;
use super::wall::{FluidFields, WallSet};
use super::{SphError, SphParams};
use crate::domain::{Domain, ImageShifts};
use crate::neighbor::{CellGrid, NeighborList};
use glam::DVec3;
use rayon::prelude::*;

/// Lowest porosity the integrator moves a field porosity to along its gradient (the field
/// itself is floored by whoever evaluates it; this only keeps `rs / n` finite).
const POROSITY_MIN: f64 = 1e-3;

/// The stability limits of the time step (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepLimits {
    /// `0.25 h sqrt(n_min) / c_s`.
    pub cfl: f64,
    /// `0.125 h^2 rs_min / mu` (infinite without viscosity).
    pub viscous: f64,
    /// `0.25 sqrt(h / |f|_max)` (infinite without body force).
    pub body_force: f64,
}

impl StepLimits {
    /// The largest admissible step (s).
    pub fn max_dt(&self) -> f64 {
        self.cfl.min(self.viscous).min(self.body_force)
    }

    /// Refuses `dt` above any limit, naming it and both numbers.
    pub fn check(&self, dt: f64) -> Result<(), SphError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SphError::BadParameter {
                key: "dt",
                value: dt,
                allowed: "must be a positive finite number of seconds",
            });
        }
        for (limit, max) in [
            ("CFL (0.25 h sqrt(n_min) / c_s)", self.cfl),
            ("viscous (0.125 h^2 rho / mu)", self.viscous),
            ("body-force (0.25 sqrt(h / |f|))", self.body_force),
        ] {
            if dt > max {
                return Err(SphError::StepTooLarge { limit, dt, max });
            }
        }
        Ok(())
    }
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
        walls.move_to(state.time);
        check_walls(state, walls)?;
        let shifts = ImageShifts::new(domain);
        let constants = PairConstants {
            mu_sum: 2.0 * params.mu,
            eta2: 0.01 * params.h * params.h,
            inv_w_dp: 1.0 / kernel.w(params.dp),
            gravity: params.gravity,
            form: params.form,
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

    /// The time-step limits for the present state.
    pub fn limits(&self, state: &FluidState) -> StepLimits {
        let p = &self.params;
        // In porous fluid the pressure waves are faster: dP/d(rs) = c_s^2 / n.
        // Parallel min / max reductions: exact whatever the order, so thread-count independent.
        let n_min = state
            .porosity
            .par_iter()
            .copied()
            .reduce(|| 1.0f64, f64::min);
        let cfl = 0.25 * p.h * n_min.sqrt() / p.c_s;
        let viscous = if p.mu > 0.0 {
            let rs_min = state
                .superficial_density
                .par_iter()
                .copied()
                .reduce(|| f64::INFINITY, f64::min);
            0.125 * p.h * p.h * rs_min / p.mu
        } else {
            f64::INFINITY
        };
        let f_max = state
            .external_force
            .par_iter()
            .zip(&state.mass)
            .map(|(f, m)| (p.gravity + *f / *m).length())
            .reduce(|| 0.0, f64::max);
        let body_force = if f_max > 0.0 {
            0.25 * (p.h / f_max).sqrt()
        } else {
            f64::INFINITY
        };
        StepLimits {
            cfl,
            viscous,
            body_force,
        }
    }

    /// Eq. (13): the density error is about `M^2` for Mach number `M = |u|/c_s`, so the paper
    /// keeps `c_s >= 10 u_max`. Refuses a state faster than `c_s / 10`, naming the particle and
    /// both speeds (the step does not call it: a transient may pass; the caller decides).
    pub fn check_mach(&self, state: &FluidState) -> Result<(), SphError> {
        let limit = 0.1 * self.params.c_s;
        match (0..state.len()).find(|&i| state.velocity[i].length() > limit) {
            Some(i) => Err(SphError::BadValue {
                field: "velocity",
                id: state.id[i],
                value: state.velocity[i].length(),
                allowed: "must stay below c_s / 10 (Eq. 13: Mach <= 0.1 keeps the density error \
                          under 1 %); raise c_s",
            }),
            None => Ok(()),
        }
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
        let nf = state.len();
        for (field, got) in [
            ("position", state.position.len()),
            ("velocity", state.velocity.len()),
            ("mass", state.mass.len()),
            ("superficial_density", state.superficial_density.len()),
            ("porosity", state.porosity.len()),
            ("external_force", state.external_force.len()),
            ("acceleration", state.acceleration.len()),
            ("density_rate", state.density_rate.len()),
        ] {
            if got != nf {
                return Err(SphError::LengthMismatch {
                    field,
                    expected: nf,
                    got,
                });
            }
        }
        let field = !state.porosity_gradient.is_empty();
        if field && state.porosity_gradient.len() != nf {
            return Err(SphError::LengthMismatch {
                field: "porosity_gradient (empty for carried porosity)",
                expected: nf,
                got: state.porosity_gradient.len(),
            });
        }
        // The inputs the coupling rewrites between steps.
        let bad = (0..nf).into_par_iter().position_first(|i| {
            let n = state.porosity[i];
            !(n.is_finite()
                && n > 0.0
                && n <= 1.0
                && state.external_force[i].is_finite()
                && (!field || state.porosity_gradient[i].is_finite()))
        });
        if let Some(i) = bad {
            let n = state.porosity[i];
            if field && !state.porosity_gradient[i].is_finite() {
                return Err(SphError::BadValue {
                    field: "porosity_gradient",
                    id: state.id[i],
                    value: state.porosity_gradient[i].max_element(),
                    allowed: "must be finite",
                });
            }
            return Err(if n.is_finite() && n > 0.0 && n <= 1.0 {
                SphError::BadValue {
                    field: "external_force",
                    id: state.id[i],
                    value: state.external_force[i].max_element(),
                    allowed: "must be finite",
                }
            } else {
                SphError::BadValue {
                    field: "porosity",
                    id: state.id[i],
                    value: n,
                    allowed: "must lie in (0, 1]",
                }
            });
        }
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

    /// Rates at the present positions, the velocities and superficial densities in `v_pred`,
    /// `rs_pred`, and time `t` (walls moved there): `state.density_rate` for
    /// [`Pass::Continuity`], `state.acceleration` (and the kernel moments' history) for
    /// [`Pass::Forces`]. May wrap `state.position` when it rebuilds the lists.
    fn evaluate(&mut self, state: &mut FluidState, walls: &mut WallSet, t: f64, pass: Pass) {
        walls.move_to(t);
        let nf = state.len();
        let n = nf + walls.len();
        self.points_x.resize(n, DVec3::ZERO);
        self.points_x[..nf].copy_from_slice(&state.position);
        for k in 0..walls.len() {
            self.points_x[nf + k] = walls.position(k);
        }
        if !self.built && self.params.skin > 0.0 && state.list_anchor.len() == nf {
            // A restored state: rebuild the lists it was using, from its anchors.
            self.rebuild_from_anchor(state, walls, t);
        }
        let need = !self.built
            || self.params.skin == 0.0
            || self.x_at_build.len() != n
            || self
                .points_x
                .par_iter()
                .zip(&self.x_at_build)
                .map(|(a, b)| (*a - *b).length_squared())
                .reduce(|| 0.0, f64::max)
                > 0.25 * self.params.skin * self.params.skin;
        if need {
            self.rebuild(state, walls, t);
        }
        // Fluid points and the fields the walls read.
        let eos = self.eos;
        let g = self.params.gravity;
        let form = self.params.form;
        let field = !state.porosity_gradient.is_empty();
        let (background, rho0) = (self.params.background, self.params.rho0);
        (&mut self.points[..nf], &mut self.p_pred, &mut self.body_acc)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (pt, p, b))| {
                let rs = self.rs_pred[i];
                let n = state.porosity[i];
                *p = eos.pressure(rs / n);
                *b = g + state.external_force[i] / state.mass[i];
                let v = self.v_pred[i];
                *pt = Point {
                    x: self.points_x[i],
                    v_visc: v,
                    // The superficial flux n u in field mode (module doc).
                    v_cont: if field { n * v } else { v },
                    mw: form.mw(state.mass[i], rs),
                    inv_rs: 1.0 / rs,
                    pv: form.pv(*p, rs),
                    hc: 0.5,
                    hcv: 0.5,
                    // `validate` refuses a background with the paper form.
                    pb2: 2.0 * background.at(rho0, g, self.points_x[i].z),
                };
            });
        let volume = walls.volume();
        let form = self.params.form;
        if pass == Pass::Continuity && !field && form == PressureForm::Volume {
            // Continuity with carried porosity reads of a dummy only its position, the wall's
            // velocity and its volume `dp^3`: no extrapolation (Eqs. 14-17) is needed. Its
            // pressure and density are not read; NaN would make a mistake loud.
            let walls_ref = &*walls;
            self.points[nf..]
                .par_iter_mut()
                .enumerate()
                .for_each(|(k, pt)| {
                    *pt = Point {
                        x: self.points_x[nf + k],
                        v_visc: DVec3::ZERO,
                        v_cont: walls_ref.wall_velocity(k),
                        mw: volume,
                        inv_rs: f64::NAN,
                        pv: f64::NAN,
                        hc: 0.5,
                        hcv: 0.5,
                        pb2: 0.0,
                    };
                });
        } else {
            let fields = FluidFields {
                velocity: &self.v_pred,
                pressure: &self.p_pred,
                porosity: &state.porosity,
                superficial_density: &self.rs_pred,
                body_accel: &self.body_acc,
            };
            walls.extrapolate(
                &self.list,
                &self.points_x,
                &self.shifts,
                &fields,
                &self.kernel,
                &eos,
            );
            let walls_ref = &*walls;
            self.points[nf..]
                .par_iter_mut()
                .enumerate()
                .for_each(|(k, pt)| {
                    let d = walls_ref.dummies()[k];
                    let rs = d.porosity * d.density;
                    *pt = Point {
                        x: self.points_x[nf + k],
                        v_visc: d.velocity,
                        // Field mode: the dummy's superficial flux with its Eq. (14) velocity,
                        // the mirror of the fluid's as its pressure is (module doc).
                        v_cont: if field {
                            d.porosity * d.velocity
                        } else {
                            walls_ref.wall_velocity(k)
                        },
                        mw: form.mw(rs * volume, rs),
                        inv_rs: 1.0 / rs,
                        pv: form.pv(d.pressure, rs),
                        hc: 0.5,
                        hcv: 0.5,
                        pb2: 0.0,
                    };
                });
        }
        self.correction_factors(state, t);
        if pass == Pass::Continuity {
            fluid_continuity(
                &self.list,
                &self.points,
                &self.shifts,
                &self.kernel,
                &self.constants,
                &mut state.density_rate,
            );
            if field {
                // The loop returned rs_i sum_j V_j c_ij (n_i u_i - n_j u_j) . grad W; add the
                // particle's passage along the field (module doc).
                let (rs_pred, v_pred) = (&self.rs_pred, &self.v_pred);
                state
                    .density_rate
                    .par_iter_mut()
                    .zip(&state.porosity)
                    .zip(&state.porosity_gradient)
                    .enumerate()
                    .for_each(|(i, ((d, &n), g))| {
                        *d = (*d + rs_pred[i] * v_pred[i].dot(*g)) / n;
                    });
            }
            return;
        }
        if state.kernel_moments.len() != nf {
            state.kernel_moments.clear();
            state.kernel_moments.resize(nf, [0.0; 4]);
            state.kernel_moment_count = 0;
        }
        fluid_rates(
            &self.list,
            &self.points,
            &self.shifts,
            &self.kernel,
            &self.constants,
            &mut state.acceleration,
            &mut state.kernel_moments,
        );
        state.kernel_moment_times = [t, state.kernel_moment_times[0]];
        state.kernel_moment_count = (state.kernel_moment_count + 1).min(2);
    }

    /// Sets the kernel-correction factors of the fluid points for an evaluation at time `t`
    /// (`forces` module doc). [`KernelCorrection::Renormalised`] extrapolates the moment traces
    /// of the last two evaluations linearly to `t`, an error of order `dt^2` like the predicted
    /// velocities and densities the rates are evaluated at (a second pass over the neighbour
    /// lists, which computing them at the present configuration needs, costs a third more per
    /// step); without two earlier evaluations (the first steps, or after the rates were
    /// invalidated) and for [`KernelCorrection::RenormalisedExact`] they are computed at the
    /// present configuration.
    fn correction_factors(&mut self, state: &FluidState, t: f64) {
        let nf = state.len();
        let mode = self.params.correction;
        if mode == KernelCorrection::Off {
            return;
        }
        let [t0, t1] = state.kernel_moment_times;
        let history = mode == KernelCorrection::Renormalised
            && state.kernel_moment_count >= 2
            && state.kernel_moments.len() == nf
            && t > t0
            && t0 > t1;
        if history {
            let s = (t - t0) / (t0 - t1);
            self.points[..nf]
                .par_iter_mut()
                .zip(&state.kernel_moments)
                .for_each(|(pt, m)| {
                    pt.hc = 0.5 * correction_factor(m[0] + s * (m[0] - m[2]));
                    pt.hcv = 0.5 * correction_factor(m[1] + s * (m[1] - m[3]));
                });
        } else {
            self.traces.resize(nf, [0.0; 2]);
            moment_traces(
                &self.list,
                &self.points,
                &self.shifts,
                &self.kernel,
                &self.constants,
                &mut self.traces,
            );
            self.points[..nf]
                .par_iter_mut()
                .zip(&self.traces)
                .for_each(|(pt, m)| {
                    pt.hc = 0.5 * correction_factor(m[0]);
                    pt.hcv = 0.5 * correction_factor(m[1]);
                });
        }
    }

    /// Wraps every point into the periodic box, bins, and builds the lists: fluid particles
    /// see fluid and dummies, dummies see fluid only.
    fn rebuild(&mut self, state: &mut FluidState, walls: &mut WallSet, t: f64) {
        let nf = state.len();
        let domain = self.domain;
        for (i, x) in state.position.iter_mut().enumerate() {
            *x = domain.wrap(*x).0;
            self.points_x[i] = *x;
        }
        walls.wrap_periods(&domain);
        for k in 0..walls.len() {
            self.points_x[nf + k] = walls.position(k);
        }
        state.list_anchor.clear();
        state.list_anchor.extend_from_slice(&state.position);
        state.list_time = t;
        self.build_lists(nf);
    }

    /// The lists of the last build recorded in `state`: fluid at its anchors, walls as they
    /// stood at the anchor time. Leaves `points_x` at the present time `t`.
    fn rebuild_from_anchor(&mut self, state: &FluidState, walls: &mut WallSet, t: f64) {
        let nf = state.len();
        walls.move_to(state.list_time);
        walls.wrap_periods(&self.domain);
        self.points_x[..nf].copy_from_slice(&state.list_anchor);
        for k in 0..walls.len() {
            self.points_x[nf + k] = walls.position(k);
        }
        self.build_lists(nf);
        walls.move_to(t);
        self.points_x[..nf].copy_from_slice(&state.position);
        for k in 0..walls.len() {
            self.points_x[nf + k] = walls.position(k);
        }
    }

    /// Bins `points_x` and builds the lists from it.
    fn build_lists(&mut self, nf: usize) {
        self.grid.bin(&self.points_x);
        let nf32 = nf as u32;
        self.list
            .build(&self.grid, &self.points_x, false, |i, j, _| {
                i < nf32 || j < nf32
            });
        self.x_at_build.clear();
        self.x_at_build.extend_from_slice(&self.points_x);
        self.points.resize(self.points_x.len(), Point::default());
        self.built = true;
        self.rebuilds += 1;
    }
}

/// The first particle with a non-finite velocity, density or position, as an error.
fn check_finite(state: &FluidState) -> Result<(), SphError> {
    let bad = (0..state.len()).into_par_iter().position_first(|i| {
        !(state.velocity[i].is_finite()
            && state.position[i].is_finite()
            && state.superficial_density[i].is_finite()
            && state.superficial_density[i] > 0.0)
    });
    if let Some(i) = bad {
        let (field, value) = if !state.position[i].is_finite() {
            ("position", state.position[i].max_element())
        } else if !state.velocity[i].is_finite() {
            ("velocity", state.velocity[i].max_element())
        } else {
            ("superficial_density", state.superficial_density[i])
        };
        return Err(SphError::BadValue {
            field,
            id: state.id[i],
            value,
            allowed: "must stay finite (and the density positive): the run diverged; reduce dt",
        });
    }
    Ok(())
}

/// The first fluid particle on or behind a wall plane, as an error.
fn check_walls(state: &FluidState, walls: &WallSet) -> Result<(), SphError> {
    for w in 0..walls.walls().len() {
        let bad = state
            .position
            .par_iter()
            .position_first(|x| walls.signed_distance(w, *x) <= 0.0);
        if let Some(i) = bad {
            return Err(SphError::InsideWall {
                id: state.id[i],
                wall: w,
                distance: walls.signed_distance(w, state.position[i]),
            });
        }
    }
    Ok(())
}

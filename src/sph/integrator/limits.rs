//! The time-step limits of the fluid ([`StepLimits`], from [`Solver::limits`]) and the Mach
//! criterion of Eq. (13) ([`Solver::check_mach`]): CFL with the porous wave speed, viscous
//! and body-force limits, in seconds.

use super::Solver;
use crate::sph::SphError;
use crate::sph::state::FluidState;
use rayon::prelude::*;

/// The stability limits of the time step (s):
/// - CFL: `0.25 h sqrt(n_min) / c_s`: the paper's `0.25 h / c_s` with the porous wave speed,
///   since `dP/d(rs) = c_s^2 / n` at fixed porosity (equal to it in pure fluid);
/// - viscous: `0.125 h^2 rs_min / mu`, with the superficial density because Eq. (8) divides
///   by `rs` (the effective kinematic viscosity is `mu / (n rho)`);
/// - body force: `0.25 sqrt(h / |g + f/m|_max)`.
///
/// A requested step above any of them is refused with the limit named.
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

impl Solver {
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
}

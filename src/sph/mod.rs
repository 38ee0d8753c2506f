//! The SPH pore fluid: weakly compressible, porosity-averaged SPH (paper Section 2.1,
//! Eqs. 1-17), with Adami et al. (2012) walls and periodic sides.
//!
//! What lives where:
//! - [`kernel`]: the Wendland kernel, Eq. (5), and its gradient.
//! - [`eos`]: the Tait equation of state, Eqs. (11)-(12), and its inverse, Eq. (17).
//! - [`state`]: the fluid particles (struct of arrays, serialisable).
//! - [`wall`]: planar walls of dummy particles with a prescribed motion, Eqs. (14)-(17).
//! - [`forces`]: the pair loops: momentum, Eqs. (7)-(9), continuity, Eq. (6)
//!   (`forces::continuity`), and the kernel correction ([`forces::correction`]).
//! - [`background`]: the background pressure split off the pair sums, the free surface of a
//!   fluid's mass and the excess pore pressure against it.
//! - [`integrator`]: the time integrator (its step, the rate evaluations, the neighbour
//!   lists, the porosity field's continuity) and the time-step limits.
//!
//! | Paper | What | Where |
//! |---|---|---|
//! | Eq. (5) | Wendland kernel and gradient | [`Wendland::w`], [`Wendland::w_and_f`] |
//! | Eq. (6) | continuity | `forces::fluid_continuity` |
//! | Eqs. (7)-(9) | momentum, Morris viscosity, tensile term | `forces::fluid_rates` |
//! | Eq. (10) | porosity | supplied in [`FluidState::porosity`] (coupling) |
//! | Eqs. (11)-(12) | Tait equation of state | [`Tait::pressure`] |
//! | Eq. (13) | `c_s` criteria | [`Solver::check_mach`], [`Solver::new`] (hydrostatic) |
//! | Eqs. (14)-(15) | no-slip dummy velocity | `WallSet::extrapolate` |
//! | Eq. (16) | dummy pressure with `a_w` | `WallSet::extrapolate` |
//! | Eq. (17) | dummy density | [`Tait::density`] |
//!
//! Densities (NOTES errata): each particle carries the superficial density `rs = n rho`
//! (what Eq. 6 evolves); the intrinsic density `rho = rs / n` enters the equation of state;
//! Eqs. (7)-(8) use `rs` throughout; the volume a particle stands for is `m / rs`.
//! Units are SI: m, kg, s, N, Pa.
//!
//! Deviations and known discretisation facts (tests in `tests/sph_*.rs` measure each):
//! - the default [`PressureForm::Volume`] discretises Eqs. (6)-(7) with volumes `m/rs`; the
//!   printed form ([`PressureForm::Paper`]) is kept as an option but leaves accelerations of
//!   order `g` across a porosity step (0.43 -> 1), so the porous column needs the volume form;
//! - a kernel correction the paper does not have ([`KernelCorrection`], on by default): at the
//!   paper's `h/dp = 1.25` the kernel's lattice moments are 0.979 (pressure gradient; 0.982
//!   with the tensile term) and 0.970 (Morris viscous operator) instead of 1, which uncorrected
//!   puts hydrostatic pressure 2.1 % above `rho g z` and steady Poiseuille flow 3.3 % above the
//!   series. Each particle's pressure-gradient (and continuity) and viscous operators are
//!   scaled by `3 / tr M_i` and `3 / tr Mv_i` of its own neighbourhood (fluid and dummies),
//!   pair-averaged so that momentum stays conserved to round-off, and blended off where the
//!   support is truncated (`tr M / 3` from 0.9 down to 0.8: the free-surface row). Measured
//!   at `h/dp = 1.25`: hydrostatic and porous columns within 0.35 % of `rho g z` (the
//!   remainder is the tensile term's share, 0.3 %, not divided out), Poiseuille within 0.43 %
//!   and Couette within 0.53 % of the series. The moments come from the pair loop of the last
//!   two evaluations, extrapolated linearly in time (an `O(dt^2)` error like the integrator's
//!   predicted state; [`KernelCorrection::RenormalisedExact`] computes them at the present
//!   configuration, a third dearer per step, and the two runs agree far inside the time
//!   error). `h/dp` stays an option (1.5 meets the same figures);
//! - the CFL limit uses the porous wave speed `c_s / sqrt(n)`;
//! - Eq. (16) uses `rs (g + f/m - a_w)`, equal to the paper's `rho (g - a_w)` for pure fluid.

pub mod background;
pub mod eos;
pub mod forces;
pub mod integrator;
pub mod kernel;
pub mod state;
pub mod testing;
pub mod wall;

pub use background::{BackgroundPressure, excess_pressure, free_surface};
pub use eos::{GAMMA, Tait};
pub use forces::{KernelCorrection, PressureForm};
pub use integrator::{FluidForces, Solver, StepLimits};
pub use kernel::Wendland;
pub use state::FluidState;
pub use wall::{ConstantAcceleration, ConstantVelocity, Fixed, PlanarWall, WallMotion, WallSet};

use crate::neighbor::GridError;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Everything that can go wrong setting up or advancing the fluid. Messages name the key or
/// particle, the value, and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SphError {
    /// A parameter out of its allowed range.
    #[error("sph parameter `{key}` = {value}: {allowed}")]
    BadParameter {
        key: &'static str,
        value: f64,
        allowed: &'static str,
    },
    /// A per-particle field whose length differs from the particle count.
    #[error("fluid field `{field}` has {got} entries, expected {expected} (one per particle)")]
    LengthMismatch {
        field: &'static str,
        expected: usize,
        got: usize,
    },
    /// A per-particle value out of range or not finite.
    #[error("fluid particle id {id}: `{field}` = {value}: {allowed}")]
    BadValue {
        field: &'static str,
        id: u64,
        value: f64,
        allowed: &'static str,
    },
    /// A fluid particle on the solid side of a wall.
    #[error(
        "fluid particle id {id} is inside wall {wall}: signed distance {distance} m, must be > 0"
    )]
    InsideWall { id: u64, wall: usize, distance: f64 },
    /// A wall that cannot be built.
    #[error("wall {wall}: {reason}")]
    BadWall { wall: usize, reason: String },
    /// A requested time step above a stability limit.
    #[error("time step {dt} s exceeds the {limit} limit of {max} s")]
    StepTooLarge {
        limit: &'static str,
        dt: f64,
        max: f64,
    },
    /// A speed of sound too low for the hydrostatic criterion `c_s^2 >= 100 |g| H`.
    #[error(
        "sph parameter `c_s` = {c_s} m/s is below the hydrostatic minimum sqrt(100 |g| H) = \
         {min} m/s for a fluid height H = {height} m"
    )]
    SoundSpeedTooLow { c_s: f64, min: f64, height: f64 },
    /// The neighbour grid refused the domain.
    #[error("neighbour grid: {0}")]
    Grid(#[from] GridError),
}

/// Physical and numerical parameters of the fluid (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SphParams {
    /// Smoothing length `h` (m); the kernel support is `2h` (paper: 5 mm).
    pub h: f64,
    /// Initial particle spacing `dp` (m) (paper: 4 mm); enters the tensile term of Eq. (7)
    /// through `W(dp, h)` and sets the dummy particles' lattice and volume `dp^3`.
    pub dp: f64,
    /// Reference intrinsic density `rho0` (kg/m^3).
    pub rho0: f64,
    /// Speed of sound `c_s` (m/s): physical, `K_f = rho0 c_s^2` (NOTES: about 500 m/s for the
    /// deposit, at least `sqrt(100 |g| H)` for hydrostatics).
    pub c_s: f64,
    /// Dynamic viscosity `mu` (Pa s), the same for every particle (Eq. 8 sums `mu_i + mu_j`).
    pub mu: f64,
    /// Gravity, or any uniform body acceleration (m/s^2).
    pub gravity: DVec3,
    /// Verlet skin (m): neighbour lists are built out to `2h + skin` and rebuilt when some
    /// point has moved more than `skin / 2`. Zero rebuilds them every step.
    pub skin: f64,
    /// Discretisation of Eqs. (6)-(7) ([`PressureForm`]; the volume form by default).
    pub form: PressureForm,
    /// Kernel correction of the pressure gradient, continuity and viscous operators
    /// ([`KernelCorrection`]; renormalised by default). Why: at the paper's `h/dp = 1.25` the
    /// kernel's lattice moments are 0.979 (gradient) and 0.970 (Morris viscous operator), which
    /// puts hydrostatic pressure 2 % and Poiseuille velocity 3 % off the closed forms; the
    /// configuration-computed correction brings both well inside the 1 % and 2 % figures
    /// ([`forces::correction`] module doc, `tests/sph_*.rs`). `Off` is the uncorrected scheme.
    #[serde(default)]
    pub correction: KernelCorrection,
    /// The background pressure split off the pair sums ([`BackgroundPressure`]; none by
    /// default). The saturated deposit needs the hydrostatic one: without it its pore fluid
    /// is unstable ([`background`] module doc).
    #[serde(default)]
    pub background: BackgroundPressure,
}

impl SphParams {
    /// The paper's fluid at 30 g: h = 5 mm, dp = 4 mm, water density, mu = 0.6 Pa s
    /// (model-scale viscosity, NOTES), c_s = 500 m/s, skin 0.2 h.
    pub fn paper() -> SphParams {
        SphParams {
            h: 0.005,
            dp: 0.004,
            rho0: 1000.0,
            c_s: 500.0,
            mu: 0.6,
            gravity: DVec3::new(0.0, 0.0, -30.0 * 9.81),
            skin: 0.001,
            form: PressureForm::Volume,
            correction: KernelCorrection::Renormalised,
            background: BackgroundPressure::None,
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), SphError> {
        let positive = |key, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(SphError::BadParameter {
                    key,
                    value,
                    allowed: "must be a positive finite number",
                })
            }
        };
        positive("h", self.h)?;
        positive("dp", self.dp)?;
        positive("rho0", self.rho0)?;
        positive("c_s", self.c_s)?;
        if !(self.mu.is_finite() && self.mu >= 0.0) {
            return Err(SphError::BadParameter {
                key: "mu",
                value: self.mu,
                allowed: "must be a finite number >= 0",
            });
        }
        for (k, key) in ["gravity.x", "gravity.y", "gravity.z"]
            .into_iter()
            .enumerate()
        {
            if !self.gravity[k].is_finite() {
                return Err(SphError::BadParameter {
                    key,
                    value: self.gravity[k],
                    allowed: "must be finite",
                });
            }
        }
        if !(self.skin.is_finite() && self.skin >= 0.0) {
            return Err(SphError::BadParameter {
                key: "skin",
                value: self.skin,
                allowed: "must be a finite number >= 0",
            });
        }
        if let BackgroundPressure::Hydrostatic { surface } = self.background {
            if !surface.is_finite() {
                return Err(SphError::BadParameter {
                    key: "background.surface",
                    value: surface,
                    allowed: "must be a finite height (m)",
                });
            }
            if self.form != PressureForm::Volume {
                return Err(SphError::BadParameter {
                    key: "background.surface",
                    value: surface,
                    allowed: "a background pressure needs the volume form (form = Volume): \
                              the paper form's pair sums are not taken against one pressure",
                });
            }
        }
        if self.dp > 2.0 * self.h {
            return Err(SphError::BadParameter {
                key: "dp",
                value: self.dp,
                allowed: "must not exceed the kernel support 2h (no neighbours otherwise)",
            });
        }
        Ok(())
    }

    /// Layers of dummy wall particles the kernel support needs: the first fluid row sits
    /// `dp/2` above the wall and sees `2h` deep, the `k`-th layer sits `(k - 1/2) dp` below,
    /// so `ceil(2h / dp)` layers (3 for the paper's h = 5 mm, dp = 4 mm).
    pub fn wall_layers(&self) -> usize {
        // A tolerance so that an exact ratio (2h = 2 dp) does not gain a layer by round-off.
        ((2.0 * self.h / self.dp) - 1e-9).ceil().max(1.0) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_parameters_are_valid_and_need_three_layers() {
        let p = SphParams::paper();
        p.validate().unwrap();
        assert_eq!(p.wall_layers(), 3);
        let q = SphParams {
            h: 0.004,
            dp: 0.004,
            ..p
        };
        assert_eq!(q.wall_layers(), 2);
    }

    #[test]
    fn bad_parameters_are_named() {
        let p = SphParams::paper();
        for (bad, key) in [
            (SphParams { h: -1.0, ..p }, "`h`"),
            (SphParams { dp: 0.0, ..p }, "`dp`"),
            (SphParams { mu: -0.1, ..p }, "`mu`"),
            (SphParams { c_s: f64::NAN, ..p }, "`c_s`"),
            (
                SphParams {
                    gravity: DVec3::new(0.0, f64::INFINITY, 0.0),
                    ..p
                },
                "`gravity.y`",
            ),
            (SphParams { skin: -1e-3, ..p }, "`skin`"),
            (SphParams { dp: 0.02, ..p }, "`dp`"),
        ] {
            let msg = bad.validate().unwrap_err().to_string();
            assert!(msg.contains(key), "{msg}");
        }
    }
}

//! The background pressure `P_b` split off the fluid's pressure ([`BackgroundPressure`], off
//! by default; on for the saturated deposit), the free surface of a fluid's mass
//! ([`free_surface`]) and the excess pore pressure measured against it ([`excess_pressure`]).
//!
//! # What goes wrong without it
//!
//! With a porosity field the fluid's continuity (`integrator` module doc) is the adjoint of
//! `n_i F_i`, not of the volume form's whole pressure force `F_i = -V_i sum_j V_j (P_i + P_j)
//! c_ij grad W`: the share `(1 - n_i) F_i`, the pressure's push on the solids' part of the
//! particle's volume, does work on the fluid that its internal energy does not store. In the
//! continuum the buoyancy reaction cancels it in a hydrostatic state (`(1 - n) grad P_h =
//! (1 - n) rho_f g`), and what is left, `-(1 - n) u . grad p'`, is the model's own (Eq. 2 with
//! Eq. 25's hydrostatic buoyancy). The discrete `F_i` also holds the sum form's term
//! `-2 P_i V_i sum_j V_j c_ij grad W`, whose change as particles move is a stiffness
//! proportional to the whole pressure `P_i`. Weighted by `1 - n_i`, which changes from one
//! particle to the next at the grain scale (Eq. 10 around grains of `d = h / 2.5`), that
//! stiffness is not symmetric: a circulatory force, which can feed particle-scale motions that
//! the drag, seeing only the kernel-averaged fluid velocity at each grain, does not damp. What
//! was measured (`tests/static_deposit.rs`, the 1,200-block deposit at 30 g, grains held, 1.2e-6
//! s steps, pressures 0.6-9 kPa): without the split the fluid's kinetic energy grows at about
//! 130 /s (its largest speed at about 65 /s), from 12 ms on with Eq. 26's buoyancy weights and
//! from 20 ms on, at the same rate and from a level 1e5 times lower, with the weights
//! consistent with Eq. 10 (`coupling::exchange::Buoyancy`). So the buoyancy's weights set how
//! much the fluid is disturbed at rest, not the growth; the pressure level does. The rippled
//! porous column of `tests/sph_porosity_field.rs`, its porosity varying over many kernel
//! lengths, does not grow.
//!
//! # The split
//!
//! The pair sums take `(P_i - P_b,i) + (P_j - P_b,j)` in place of `P_i + P_j`, for fluid
//! particles and dummies alike, and each particle gets the exact `-grad P_b / rs_i` besides.
//! In the continuum this is the same force; discretely the sum form's error term becomes
//! `-2 (P_i - P_b,i) V_i sum_j V_j c_ij grad W`, whose stiffness is proportional to the
//! departure from hydrostatics, and the hydrostatic part has no stiffness at all. With
//! `P_b` the hydrostatic pressure below the free surface of the fluid's mass:
//! - the held deposit's fluid decays (the test above, against its control without the
//!   split); the excess pore pressure at rest stays within 30 Pa of zero
//!   (`validate::static_deposit`);
//! - the pair terms stay antisymmetric, so the fluid's internal forces sum to zero to
//!   round-off ([`crate::sph::FluidForces::internal`]), and the split's own force
//!   `sum_i -V_i grad P_b` is reported apart ([`crate::sph::FluidForces::background`]): it is
//!   the push of the hydrostatic pressure that in the continuum the base exerts, so the base
//!   carries it with the dummies' ([`crate::sph::FluidForces::container`]);
//! - continuity is unchanged, and the tensile term `R_ij` keeps the full pressures, for two
//!   reasons: its sign tests would see the small `P - P_b`, and with `P` near zero Eq. 9
//!   jumps between its branches (with gravity off, a fluid at `P = 0` grew from round-off at
//!   several hundred per second in the porous column; it does not grow with the tensile term
//!   removed).
//!
//! An earlier form took the pair sums against `2 P_b(x_i)` alone, the particle's own
//! background. Its pair terms were not antisymmetric (the fluid's internal forces summed to
//! 0.87 of its weight, upward, which nothing accounted for: the base then carried 0.42 of the
//! weight of fluid and grains), and near the free surface its difference form for `P_b` was
//! truncated, which left the whole column about `rho_f |g| dp / 2` (614 Pa on average) above
//! hydrostatic. The exact gradient removes both.
//!
//! Volume form only: the paper form's pair sums `P_i / rs_i^2 + P_j / rs_j^2` are not taken
//! against one pressure. The split is a discretisation, not a model: where the pressure is
//! far from hydrostatic (a liquefied layer), the sum form's error term is back at the size of
//! the excess pressure.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A smooth pressure field `P_b` split off the fluid's pressure: the pair sums of the volume
/// form take `(P_i - P_b,i) + (P_j - P_b,j)`, and the particle gets `-grad P_b / rs_i` exactly
/// (the module doc says why and what it changes).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum BackgroundPressure {
    /// None: the pair sums of Eq. (7) as they are.
    #[default]
    None,
    /// The hydrostatic pressure of the reference density below a free surface at height
    /// `surface` (m): `P_b(z) = rho0 max(-g_z, 0) max(surface - z, 0)` (Pa), zero above it.
    /// [`free_surface`] gives the surface of a fluid from its mass.
    Hydrostatic { surface: f64 },
}

impl BackgroundPressure {
    /// `P_b` (Pa) at height `z` (m) for reference density `rho0` and gravity `g`.
    #[inline]
    pub fn at(self, rho0: f64, gravity: DVec3, z: f64) -> f64 {
        match self {
            BackgroundPressure::None => 0.0,
            BackgroundPressure::Hydrostatic { surface } => {
                rho0 * (-gravity.z).max(0.0) * (surface - z).max(0.0)
            }
        }
    }

    /// `grad P_b` (Pa/m) at height `z` (m): `-rho0 max(-g_z, 0)` along z below the surface,
    /// zero above it.
    #[inline]
    pub fn gradient(self, rho0: f64, gravity: DVec3, z: f64) -> DVec3 {
        match self {
            BackgroundPressure::Hydrostatic { surface } if z < surface => {
                DVec3::new(0.0, 0.0, -rho0 * (-gravity.z).max(0.0))
            }
            _ => DVec3::ZERO,
        }
    }
}

/// The height (m) of the free surface of a fluid of mass `fluid_mass` (kg) at reference
/// density `rho0` (kg/m^3) over a periodic cross-section of `area` (m^2) holding grains of total
/// volume `solid_volume` (m^3) below the surface: `z_s = (M / rho0 + V_s) / A`, with the base
/// at `z = 0`. The fluid's mass counts fluid particles only (a wall's dummies are not fluid);
/// the fluid's compression under its own weight, which this neglects, lowers the surface by
/// `rho0 |g| H^2 / (2 K_f)` (under a micrometre for the paper's column at c_s = 500 m/s).
pub fn free_surface(fluid_mass: f64, rho0: f64, solid_volume: f64, area: f64) -> f64 {
    (fluid_mass / rho0 + solid_volume) / area
}

/// Excess pore pressure (Pa) at height `z` (m) of a pressure `p` (Pa): `p` less the
/// hydrostatic pressure `rho0 |g_z| (z_s - z)` of a free surface at `surface` (m), as NOTES
/// defines it ("Conventions"), with `z_s` from the fluid's mass ([`free_surface`]).
/// Above the surface the hydrostatic pressure is zero.
pub fn excess_pressure(p: f64, z: f64, rho0: f64, gravity: DVec3, surface: f64) -> f64 {
    p - BackgroundPressure::Hydrostatic { surface }.at(rho0, gravity, z)
}

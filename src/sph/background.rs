//! The background pressure `P_b` that the volume form's pair sums take a particle's own
//! pressure against ([`BackgroundPressure`], off by default; the pair loop is
//! [`super::forces`]).
//!
//! The volume form's pressure term splits as `-V_i [2 P_i G_i + sum_j V_j (P_j - P_i) grad W]`
//! with `G_i = sum_j V_j grad W`. The first part is the particle's own pressure times `G_i`, a
//! discretisation error: it vanishes for a complete, regular support of equal volumes and in
//! the continuum. How `G_i` changes as the particles move is a stiffness proportional to `P_i`.
//! In pure fluid it is the Hessian of an energy (equal volumes). In a porosity field a
//! particle's volume `m / rs` goes as `1 / n` along its path (`integrator` module doc), so the
//! volumes differ and that argument fails.
//!
//! What was measured. The saturated deposit at 30 g, 1,200 blocks held, pressures 0.6-9 kPa
//! against `rho g dp` = 1.2 kPa:
//! - without a background, the pore fluid's largest speed grew at about 60-90 /s;
//! - the rate was the same at steps of 1.2e-6 and 0.6e-6 s, and with either integrator;
//! - with the hydrostatic background it did not grow over 50 ms
//!   (`tests/static_deposit.rs`).
//!
//! The rippled porous column of `tests/sph_porosity_field.rs` (the same porosities, no grains,
//! its buoyancy reaction a local body force) does not show that growth with or without the
//! background. So the growth needs the grains' exchange (Eqs. 20-26) as well as the pressure's
//! size. Its mechanism is not pinned down beyond that.
//!
//! The remedy: the pair sums can take a particle's own pressure against a smooth background
//! `P_b`, `P_i + P_j - 2 P_b(x_i)` in place of `P_i + P_j`. That is the sum form for `P - P_b`
//! plus the difference form `P_b(x_j) - P_b(x_i)` for the background. The error term becomes
//! `2 (P_i - P_b,i) G_i`, whose size is the departure from hydrostatics, and the continuum limit
//! is unchanged (`G -> 0`). What it costs:
//! - the background's pair terms are symmetric, not antisymmetric, so the fluid's internal
//!   forces sum to `2 sum_i P_b,i V_i G_i` rather than zero. That is a force the hydrostatic
//!   field exerts, like a wall's, and it vanishes with `G_i`;
//! - the continuity equation is unchanged, so the background's share of the pressure term has
//!   no conjugate in it.
//!
//! The exchange (Eq. 26) is untouched and conserves momentum as before. The tensile term
//! `R_ij` keeps the full pressures, for two reasons:
//! - taken against the background, its sign tests would see the small `P - P_b`;
//! - with `P` near zero, Eq. 9 jumps between its branches. With gravity off, a fluid at
//!   `P` = 0 grew from round-off at several hundred per second in the porous column. It does not
//!   grow with the tensile term removed.
//!
//! Volume form only: the paper form's pair sums `P_i / rs_i^2 + P_j / rs_j^2` are not taken
//! against one pressure.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A smooth pressure field `P_b` that the volume form's pair sums take each particle's own
/// pressure against: `P_i + P_j - 2 P_b(x_i)` in place of `P_i + P_j` (the module doc says
/// why and what it changes). Any smooth field keeps the scheme
/// consistent; the closer it is to the actual pressure, the smaller the part of the pressure
/// that multiplies the discretisation's error `sum_j V_j grad W`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum BackgroundPressure {
    /// None: the pair sums of Eq. (7) as they are.
    #[default]
    None,
    /// The hydrostatic pressure of the reference density below a free surface at height
    /// `surface` (m): `P_b(z) = rho0 max(-g_z, 0) max(surface - z, 0)` (Pa), zero above it.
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
}

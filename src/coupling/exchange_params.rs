//! The exchange's options and the fluid constants it reads ([`super::exchange`] uses them):
//! the drag law, the porosity floor, one- or two-way coupling, the buoyancy's weights, and the
//! planes across which grains are mirrored for Eq. 10.

use super::drag::DragModel;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Options of the exchange.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExchangeParams {
    /// The drag law.
    pub drag: DragModel,
    /// Lowest porosity Eq. 10 may return (dimensionless, in (0, 1)).
    pub porosity_floor: f64,
    /// Two-way coupling. Off gives one-way coupling in the usual CFD-DEM sense: the grains
    /// feel the fluid (Eqs. 20-25), the fluid does not see the grains at all (porosity 1 and
    /// no reaction). A fluid that saw the grains' porosity but not their reaction would be out
    /// of balance by `(1 - n) rho_f g` per unit volume (the volume-form pressure gradient
    /// accelerates it by `g (1 - n) / n`, which only the buoyancy reaction cancels).
    pub two_way: bool,
    /// How the buoyancy part of Eq. 25 and its reaction are weighted ([`Buoyancy`]).
    #[serde(default)]
    pub buoyancy: Buoyancy,
    /// How the pore pressure's departure from hydrostatics reaches the grains
    /// ([`GrainPressure`]).
    #[serde(default)]
    pub pressure: GrainPressure,
}

/// How the excess pore pressure `p' = p - P_b` acts on the grains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GrainPressure {
    /// As printed (Eq. 25): through the drag alone, `F_D / n`, which equals the drag plus the
    /// solids' share of the excess pressure gradient, `F_D - V_a grad p'`, only where the
    /// fluid does not accelerate (`-n grad p' = F_D` per unit volume).
    #[default]
    Drag,
    /// The drag `F_D` plus the excess pressure's push on the grain,
    /// `V_a sum_i V_i (p'_i - p'_a) grad W(x_i - x_a)` (about `-V_a grad p'`), with `p'` taken
    /// against the fluid's background pressure ([`crate::sph::BackgroundPressure`], which
    /// [`super::Exchange::set_background`] gives), `p'_a` its Shepard mean at the grain, and
    /// the sums over the grain's ghosts mirrored back onto it; the reaction spread over the
    /// fluid with Eq. 26's weights like the drag. The push is the derivative through Eq. 10
    /// of the fluid's compression energy against that mean, so the pressure differences a
    /// moving grain builds and the force it feels from them exchange energy (the `exchange`
    /// module doc says what it changes).
    Gradient,
}

/// The weights of Eq. 25's buoyancy `-V_a rho_f g` and of its reaction on the fluid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Buoyancy {
    /// As printed: each grain feels `-V_a rho_f g`, spread over the fluid with Eq. 26's
    /// weights `V_i W(r_ai) / S_a` like the drag. The fluid particle then receives
    /// `rho_f g V_i sum_a V_a W(r_ai) / S_a`, which differs from the `(1 - n_i) rho_f g V_i`
    /// (Eq. 10) that balances its share of the hydrostatic pressure gradient wherever
    /// `S_a != 1` and near the base (no ghost grains in Eq. 26), and which moves with every
    /// fluid particle in the grain's support (`docs/decisions/0004`: what that does at rest).
    #[default]
    Spread,
    /// Consistent with Eq. 10: fluid particle `i` receives exactly `(1 - n_i) rho_f g V_i`,
    /// `rho_f g V_i sum_a V_a W(r_ai)` over grains and ghost grains, and grain `a` feels the
    /// sum of the reactions it gives, `-V_a rho_f g (S_a + S_a')` with `S_a'` its ghosts'
    /// Shepard sums (`S_a + S_a'` is 1 up to the SPH quadrature of the kernel, inside the
    /// fluid and against the base alike), so that the exchange still conserves momentum
    /// exactly. The drag is spread as in Eq. 26.
    Porosity,
}

impl Default for ExchangeParams {
    /// Ergun / Wen-Yu, two-way, porosity floored at 0.1.
    fn default() -> Self {
        ExchangeParams {
            drag: DragModel::ErgunWenYu,
            porosity_floor: 0.1,
            two_way: true,
            buoyancy: Buoyancy::Spread,
            pressure: GrainPressure::Drag,
        }
    }
}

/// The fluid's material constants the exchange needs, and the gravity of Eq. 25's buoyancy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FluidMaterial {
    /// Smoothing length `h` (m): the support is `2h`.
    pub h: f64,
    /// Intrinsic fluid density `rho_f` (kg/m^3) of Eq. 25.
    pub density: f64,
    /// Dynamic viscosity (Pa s).
    pub viscosity: f64,
    /// Gravity (m/s^2) in the buoyancy term of Eq. 25.
    pub gravity: DVec3,
}

/// A plane across which grains are mirrored for Eq. 10 (the base wall): `point` on it, unit
/// `normal` pointing into the fluid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MirrorPlane {
    pub point: DVec3,
    pub normal: DVec3,
}

/// Errors of the exchange's set-up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExchangeError {
    /// A parameter out of range.
    #[error("coupling parameter `{key}` = {value}: {allowed}")]
    BadParameter {
        key: &'static str,
        value: f64,
        allowed: &'static str,
    },
    /// Slices of the grain view of different lengths.
    #[error("grain field `{field}` has {got} entries, expected {expected}")]
    LengthMismatch {
        field: &'static str,
        expected: usize,
        got: usize,
    },
}

//! The weakly compressible Tait equation of state, Eqs. (11)-(12), and its inverse, Eq. (17).
//!
//! `P = B ((rho / rho0)^gamma - 1)` with `gamma = 7` and `B = rho0 c_s^2 / gamma` (Pa).
//!
//! Density choice (NOTES errata): `rho` here is the **intrinsic** fluid density
//! `rho = rs / n`, where `rs = n rho` is the superficial density that the continuity equation
//! (Eq. 6) evolves and `n` the porosity. Contraction of the grain skeleton lowers `n` at fixed
//! `rs`, raises `rho` and so raises the pore pressure. The momentum equation (Eqs. 7-8) uses the
//! superficial density instead; see `forces.rs`.
//!
//! The speed of sound `c_s` (m/s) is a physical parameter: `K_f = rho0 c_s^2` is the fluid's
//! bulk modulus (NOTES), not only a numerical device.

use serde::{Deserialize, Serialize};

/// Exponent of the Tait equation (Eq. 11).
pub const GAMMA: f64 = 7.0;

/// The Tait equation of state for one reference density and speed of sound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tait {
    /// Reference (intrinsic) density `rho0` (kg/m^3).
    pub rho0: f64,
    /// Pressure constant `B = rho0 c_s^2 / gamma` (Pa), Eq. (12).
    pub b: f64,
}

impl Tait {
    /// The equation of state for `rho0` (kg/m^3) and `c_s` (m/s); both positive and finite
    /// (checked by [`super::SphParams::validate`]).
    pub fn new(rho0: f64, c_s: f64) -> Tait {
        Tait {
            rho0,
            b: rho0 * c_s * c_s / GAMMA,
        }
    }

    /// Pressure (Pa) at intrinsic density `rho` (kg/m^3), Eq. (11).
    #[inline]
    pub fn pressure(&self, rho: f64) -> f64 {
        let x = rho / self.rho0;
        let x2 = x * x;
        let x3 = x2 * x;
        // x^7 by multiplication: faster than powf and exact enough.
        self.b * (x3 * x3 * x - 1.0)
    }

    /// Intrinsic density (kg/m^3) at pressure `p` (Pa), Eq. (17). Pressures at or below `-B`
    /// have no density; they are floored at `-B/2` (density `0.906 rho0`), so that a wall
    /// particle beside a strongly expanded fluid keeps a finite positive density.
    #[inline]
    pub fn density(&self, p: f64) -> f64 {
        let x = (p / self.b + 1.0).max(0.5);
        self.rho0 * x.powf(1.0 / GAMMA)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pressure_and_inverse_agree() {
        let eos = Tait::new(1000.0, 500.0);
        assert_eq!(eos.b, 1000.0 * 500.0 * 500.0 / 7.0);
        assert_eq!(eos.pressure(1000.0), 0.0);
        for &rho in &[990.0, 999.9, 1000.0, 1001.0, 1010.0, 1050.0] {
            let p = eos.pressure(rho);
            let reference = eos.b * ((rho / 1000.0f64).powf(7.0) - 1.0);
            assert!((p - reference).abs() <= 1e-9 * eos.b, "rho {rho}");
            assert!((eos.density(p) - rho).abs() < 1e-9 * rho, "rho {rho}");
        }
        // Small compressions: P ~ c_s^2 (rho - rho0) (the bulk modulus K_f = rho0 c_s^2).
        let p = eos.pressure(1000.001);
        assert!((p / (500.0 * 500.0 * 0.001) - 1.0).abs() < 1e-5);
    }

    #[test]
    fn strong_tension_is_floored() {
        let eos = Tait::new(1000.0, 10.0);
        let rho = eos.density(-10.0 * eos.b);
        assert!(rho.is_finite() && rho > 0.9 * 1000.0);
    }
}

//! Gravity, owned once: a g-level times standard gravity, tilted by a slope angle toward the
//! shaking direction (NOTES "Conventions" and "Setup facts": a 2 degree slope is gravity
//! tilted 2 degrees from the vertical toward +x, for grains and fluid alike). The coupled loop
//! feeds the one vector to the DEM, the SPH and Eq. 25's buoyancy together
//! (`step::Simulation::set_gravity`).

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Standard gravity (m/s^2): NOTES, "g-level 30 means |g| = 30 x 9.81".
pub const STANDARD_GRAVITY: f64 = 9.81;

/// A centrifuge g-level and a slope: `|g| = level x 9.81` m/s^2, tilted by `slope` (rad) from
/// `-z` toward `+x` (downslope is `+x`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gravity {
    pub level: f64,
    pub slope: f64,
}

impl Gravity {
    /// Level ground at `level` g.
    pub fn level(level: f64) -> Gravity {
        Gravity { level, slope: 0.0 }
    }

    /// The gravity vector (m/s^2): `level 9.81 (sin slope, 0, -cos slope)`.
    pub fn vector(&self) -> DVec3 {
        let g = self.level * STANDARD_GRAVITY;
        DVec3::new(g * self.slope.sin(), 0.0, -g * self.slope.cos())
    }

    /// `|g|` (m/s^2).
    pub fn magnitude(&self) -> f64 {
        self.level * STANDARD_GRAVITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slope_tilts_gravity_toward_plus_x_and_keeps_its_magnitude() {
        let g = Gravity {
            level: 30.0,
            slope: 2f64.to_radians(),
        };
        let v = g.vector();
        assert!((v.length() - 294.3).abs() < 1e-12 * 294.3);
        // Downslope component |g| sin 2 deg: about 10 m/s^2 (NOTES).
        assert!((v.x - 294.3 * 2f64.to_radians().sin()).abs() < 1e-12);
        assert!(v.x > 10.0 && v.x < 10.4 && v.z < 0.0);
        assert_eq!(Gravity::level(30.0).vector(), DVec3::new(0.0, 0.0, -294.3));
    }
}

//! Spheres as a second grain shape, for users who want them (they get rolling resistance in the
//! DEM, since a sphere cannot lock against its neighbours the way blocks do).
//!
//! Same conventions as [`Polyhedron`](super::Polyhedron): lengths in metres, body frame with the
//! centre at the origin, mass properties per unit density (volume m^3, moments m^5; multiply by
//! the density in kg/m^3 for kg and kg m^2). Invariant: the radius is finite and positive.

use serde::{Deserialize, Serialize};

use super::shape::ShapeError;

/// A solid sphere centred at its body origin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sphere {
    radius: f64,
}

impl Sphere {
    /// A sphere of `radius` (m); a non-positive or non-finite radius is an error.
    pub fn new(radius: f64) -> Result<Sphere, ShapeError> {
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(ShapeError::Diameter {
                value: 2.0 * radius,
            });
        }
        Ok(Sphere { radius })
    }

    /// A sphere of diameter `d` (m).
    pub fn with_diameter(d: f64) -> Result<Sphere, ShapeError> {
        if !(d > 0.0 && d.is_finite()) {
            return Err(ShapeError::Diameter { value: d });
        }
        Ok(Sphere { radius: d / 2.0 })
    }

    /// Radius (m).
    #[inline]
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Volume `4/3 pi r^3` (m^3).
    #[inline]
    pub fn volume(&self) -> f64 {
        4.0 / 3.0 * std::f64::consts::PI * self.radius.powi(3)
    }

    /// Surface area `4 pi r^2` (m^2).
    #[inline]
    pub fn surface_area(&self) -> f64 {
        4.0 * std::f64::consts::PI * self.radius * self.radius
    }

    /// The moment of inertia about any centroidal axis per unit density, `2/5 V r^2` (m^5): the
    /// solid sphere's `2/5 m r^2` with the mass replaced by the volume.
    #[inline]
    pub fn moment(&self) -> f64 {
        0.4 * self.volume() * self.radius * self.radius
    }

    /// Volume-equivalent diameter: the diameter itself (m).
    #[inline]
    pub fn equivalent_diameter(&self) -> f64 {
        2.0 * self.radius
    }

    /// Bounding radius about the body origin: the radius (m).
    #[inline]
    pub fn bounding_radius(&self) -> f64 {
        self.radius
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moment_matches_the_shell_integral() {
        // Independent reference: integrate thin shells, dI = 2/3 r'^2 dm with dm = 4 pi r'^2 dr'
        // (a shell of radius r' has moment 2/3 m r'^2), by the midpoint rule.
        let s = Sphere::new(1.3e-3).unwrap();
        let n = 20_000;
        let h = s.radius() / n as f64;
        let mut moment = 0.0;
        let mut volume = 0.0;
        for k in 0..n {
            let r = (k as f64 + 0.5) * h;
            let dm = 4.0 * std::f64::consts::PI * r * r * h;
            volume += dm;
            moment += 2.0 / 3.0 * r * r * dm;
        }
        assert!((s.volume() - volume).abs() / volume < 1e-8);
        assert!((s.moment() - moment).abs() / moment < 1e-8);
        assert_eq!(s.equivalent_diameter(), 2.6e-3);
    }

    #[test]
    fn bad_radius_is_an_error() {
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(Sphere::new(r), Err(ShapeError::Diameter { .. })));
        }
        assert!(Sphere::with_diameter(-2.0).is_err());
    }
}

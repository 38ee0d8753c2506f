//! The shape library: grain shapes shared by index, so that 56,000 grains need not each carry
//! a vertex array (PERFORMANCE.md, "shapes shared by id in a library").
//!
//! Blocks must be stored in their principal frame (centroid at the origin, inertia diagonal
//! along the body axes), so that the body-frame inertia is the diagonal of
//! [`Polyhedron::inertia`] and Euler's equations need no frame change. Units: m, m^3, m^5
//! (moments per unit density; the grain's density turns them into kg m^2).

use super::DemError;
use crate::geometry::Polyhedron;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// One grain shape.
// A library holds a few shapes shared by thousands of grains; boxing the block would add an
// indirection to every narrow-phase call for no memory gain.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// A convex polyhedral rigid block in its principal frame (PFC3D "rigid block").
    Block(Polyhedron),
    /// A sphere of the given radius (m); the only shape that gets rolling resistance.
    Sphere(f64),
}

impl Shape {
    /// Bounding radius about the body origin (m).
    #[inline]
    pub fn bounding_radius(&self) -> f64 {
        match self {
            Shape::Block(p) => p.bounding_radius(),
            Shape::Sphere(r) => *r,
        }
    }

    /// How far the grain reaches from its centroid along the world direction `dir` (unit) when
    /// turned by `orientation` (m): its support function, the highest vertex for `dir = z`.
    pub fn reach(&self, orientation: glam::DQuat, dir: DVec3) -> f64 {
        match self {
            Shape::Block(p) => {
                let body = orientation.inverse() * dir;
                p.vertices()
                    .iter()
                    .map(|v| v.dot(body))
                    .fold(f64::NEG_INFINITY, f64::max)
            }
            Shape::Sphere(r) => *r,
        }
    }

    /// Volume (m^3).
    pub fn volume(&self) -> f64 {
        match self {
            Shape::Block(p) => p.volume(),
            Shape::Sphere(r) => 4.0 / 3.0 * std::f64::consts::PI * r * r * r,
        }
    }

    /// Principal moments about the body axes per unit density (m^5).
    pub fn body_moments(&self) -> DVec3 {
        match self {
            Shape::Block(p) => {
                let i = p.inertia();
                DVec3::new(i.x_axis.x, i.y_axis.y, i.z_axis.z)
            }
            Shape::Sphere(r) => DVec3::splat(0.4 * self.volume() * r * r),
        }
    }

    /// Volume-equivalent diameter (m).
    pub fn equivalent_diameter(&self) -> f64 {
        match self {
            Shape::Block(p) => p.equivalent_diameter(),
            Shape::Sphere(r) => 2.0 * r,
        }
    }

    /// Whether this is a sphere.
    #[inline]
    pub fn is_sphere(&self) -> bool {
        matches!(self, Shape::Sphere(_))
    }
}

/// Shapes shared by index.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ShapeLibrary {
    shapes: Vec<Shape>,
}

impl ShapeLibrary {
    /// An empty library.
    pub fn new() -> ShapeLibrary {
        ShapeLibrary::default()
    }

    /// Adds a block (checked to be in its principal frame); returns its index.
    pub fn add_block(&mut self, block: Polyhedron) -> Result<usize, DemError> {
        let index = self.shapes.len();
        let r = block.bounding_radius();
        let centroid = block.centroid().length();
        let i = block.inertia();
        let diag = i.x_axis.x.abs() + i.y_axis.y.abs() + i.z_axis.z.abs();
        let off = i.x_axis.y.abs() + i.x_axis.z.abs() + i.y_axis.z.abs();
        let off_diagonal = off / diag;
        // Round-off of the principal-frame transform is ~1e-15; 1e-9 leaves room for user
        // meshes written with a few digits fewer.
        if centroid > 1e-9 * r || off_diagonal > 1e-9 {
            return Err(DemError::NotPrincipal {
                index,
                centroid,
                off_diagonal,
            });
        }
        self.shapes.push(Shape::Block(block));
        Ok(index)
    }

    /// Adds a sphere of `radius` (m); returns its index.
    pub fn add_sphere(&mut self, radius: f64) -> Result<usize, DemError> {
        super::positive("sphere radius (m)", radius)?;
        self.shapes.push(Shape::Sphere(radius));
        Ok(self.shapes.len() - 1)
    }

    /// The shape at `index`.
    #[inline]
    pub fn get(&self, index: usize) -> Option<&Shape> {
        self.shapes.get(index)
    }

    /// All shapes.
    #[inline]
    pub fn shapes(&self) -> &[Shape] {
        &self.shapes
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Whether the library is empty.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// Largest bounding radius (m), 0 for an empty library.
    pub fn max_bounding_radius(&self) -> f64 {
        self.shapes
            .iter()
            .map(Shape::bounding_radius)
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::Shape;
    use crate::geometry::Polyhedron;
    use glam::{DQuat, DVec3};

    /// A 2 x 4 x 6 mm box reaches half its side along each axis, and turned a quarter about x
    /// its y side becomes its height; a sphere reaches its radius every way.
    #[test]
    fn a_grain_reaches_half_its_side_along_each_turned_axis() {
        let corners: Vec<DVec3> = (0..8)
            .map(|k| {
                let s = |bit: i32| if k & bit == 0 { -1.0 } else { 1.0 };
                DVec3::new(s(1) * 1e-3, s(2) * 2e-3, s(4) * 3e-3)
            })
            .collect();
        let b = Shape::Block(Polyhedron::convex_hull(&corners).unwrap());
        let id = DQuat::IDENTITY;
        for (dir, half) in [(DVec3::X, 1e-3), (DVec3::Y, 2e-3), (DVec3::Z, 3e-3)] {
            assert!((b.reach(id, dir) - half).abs() < 1e-15);
            assert!((b.reach(id, -dir) - half).abs() < 1e-15);
        }
        let turned = DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2);
        assert!((b.reach(turned, DVec3::Z) - 2e-3).abs() < 1e-15);
        let diagonal = DVec3::new(1.0, 1.0, 1.0).normalize();
        assert!((b.reach(id, diagonal) - 6e-3 / 3f64.sqrt()).abs() < 1e-15);
        assert_eq!(Shape::Sphere(1e-3).reach(turned, diagonal), 1e-3);
    }
}

//! Contacts involving spheres: sphere-sphere, sphere-wall and sphere-block.
//!
//! Depth is the overlap of the two surfaces along the normal; the contact point is the middle
//! of that overlap (the centroid of the overlap lens for two spheres, to first order in depth).
//! For sphere-block the normal runs from the block's closest surface point to the centre
//! (continuous while the centre is outside the block); should the centre sink inside the block
//! (an overlap deeper than the radius: a failed step, not a contact), the least-penetrated face
//! is used.

use super::Polyhedron;
use super::Pose;
use super::gjk::gjk_distance;
use super::overlap_block_wall::WallPlane;
use super::support::PointShape;
use glam::DVec3;

/// A point contact: in the frame of body 1, normal from body 1 toward body 2, depth (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointContact {
    pub point: DVec3,
    pub normal: DVec3,
    pub depth: f64,
}

/// Two spheres, the second centred at `d` from the first (m).
#[inline]
pub fn contact_sphere_sphere(r1: f64, r2: f64, d: DVec3) -> Option<PointContact> {
    let dist2 = d.length_squared();
    let reach = r1 + r2;
    if dist2 >= reach * reach || dist2 == 0.0 {
        return None;
    }
    let dist = dist2.sqrt();
    // One division, not three.
    let normal = d * (1.0 / dist);
    let depth = reach - dist;
    Some(PointContact {
        point: normal * (r1 - 0.5 * depth),
        normal,
        depth,
    })
}

/// A sphere of radius `r` centred at the origin against a wall (in the sphere's frame). The
/// normal returned points from the sphere toward the wall (body 1 = the sphere).
#[inline]
pub fn contact_sphere_wall(r: f64, wall: WallPlane) -> Option<PointContact> {
    let height = -wall.offset; // n . 0 - offset
    let depth = r - height;
    if depth <= 0.0 {
        return None;
    }
    Some(PointContact {
        point: -wall.normal * (r - 0.5 * depth),
        normal: -wall.normal,
        depth,
    })
}

/// A block (body 1, its frame) and a sphere of radius `r` centred at `c` in that frame.
pub fn contact_block_sphere(
    block: &Polyhedron,
    r: f64,
    c: DVec3,
    hint: &mut u32,
) -> Option<PointContact> {
    if c.length() > block.bounding_radius() + r {
        return None;
    }
    let rel = Pose {
        rot: glam::DMat3::IDENTITY,
        pos: c,
    };
    let mut hints = [*hint, 0];
    let g = gjk_distance(block, &PointShape, &rel, c, &mut hints, 1e-12);
    *hint = hints[0];
    if !g.intersecting {
        if g.distance >= r {
            return None;
        }
        let depth = r - g.distance;
        return Some(PointContact {
            point: g.point_a - g.axis * (0.5 * depth),
            normal: g.axis,
            depth,
        });
    }
    // Centre inside (or on) the block: least-penetrated face.
    let (mut best, mut best_f) = (f64::INFINITY, 0);
    for (f, (n, d)) in block.normals().iter().zip(block.offsets()).enumerate() {
        let inside = d - n.dot(c);
        if inside < best {
            best = inside;
            best_f = f;
        }
    }
    let n = block.normals()[best_f];
    let depth = r + best;
    Some(PointContact {
        point: c - n * (best + 0.5 * depth),
        normal: n,
        depth,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::testing::cuboid;

    #[test]
    fn sphere_pair_and_wall_depths() {
        let c = contact_sphere_sphere(1.0, 0.5, DVec3::new(0.0, 1.4, 0.0)).unwrap();
        assert!((c.depth - 0.1).abs() < 1e-15);
        assert!((c.point - DVec3::new(0.0, 0.95, 0.0)).length() < 1e-15);
        assert!(contact_sphere_sphere(1.0, 0.5, DVec3::new(1.6, 0.0, 0.0)).is_none());
        // Floor 0.8 below the centre, normal up.
        let w = WallPlane {
            normal: DVec3::Z,
            offset: -0.8,
        };
        let c = contact_sphere_wall(1.0, w).unwrap();
        assert!((c.depth - 0.2).abs() < 1e-15);
        assert!((c.point - DVec3::new(0.0, 0.0, -0.9)).length() < 1e-15);
        assert_eq!(c.normal, -DVec3::Z);
    }

    #[test]
    fn sphere_against_box_face_edge_and_corner() {
        let b = cuboid(DVec3::splat(1.0));
        let mut h = 0;
        // Face: centre 1.3 above the top face, radius 0.5: depth 0.2.
        let c = contact_block_sphere(&b, 0.5, DVec3::new(0.2, -0.3, 1.3), &mut h).unwrap();
        assert!((c.depth - 0.2).abs() < 1e-12);
        assert!((c.normal - DVec3::Z).length() < 1e-12);
        assert!((c.point - DVec3::new(0.2, -0.3, 0.9)).length() < 1e-12);
        // Corner: the closest point is the corner itself.
        let dir = DVec3::ONE.normalize();
        let centre = DVec3::ONE + dir * 0.4;
        let c = contact_block_sphere(&b, 0.5, centre, &mut h).unwrap();
        assert!((c.depth - 0.1).abs() < 1e-12);
        assert!((c.normal - dir).length() < 1e-9);
        // Edge along z at x = y = 1.
        let centre = DVec3::new(1.3, 1.4, 0.2);
        let c = contact_block_sphere(&b, 0.6, centre, &mut h).unwrap();
        assert!((c.depth - 0.1).abs() < 1e-12);
        // Clear of the block.
        assert!(contact_block_sphere(&b, 0.2, DVec3::new(0.0, 0.0, 1.3), &mut h).is_none());
        // Centre inside: least-penetrated face (top, 0.1 below it).
        let c = contact_block_sphere(&b, 0.5, DVec3::new(0.0, 0.0, 0.9), &mut h).unwrap();
        assert!((c.depth - 0.6).abs() < 1e-12);
        assert_eq!(c.normal, DVec3::Z);
    }
}

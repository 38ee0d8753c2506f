//! Support functions: the point of a convex body farthest along a direction.
//!
//! For a polyhedron the support vertex is found by hill climbing over the vertex adjacency,
//! started from a hint (the previous answer): on a convex polytope a vertex no neighbour of
//! which is higher is a global maximum, and between consecutive DEM steps the answer rarely
//! moves by more than one edge (PERFORMANCE.md), so a query costs a handful of dot products
//! instead of a scan of every vertex.

use super::Polyhedron;
use glam::DVec3;

/// A convex body known by its support mapping (for GJK).
pub trait SupportMap {
    /// A point of the body maximising `dir . x`; `hint` carries a warm start in and out.
    fn support_point(&self, dir: DVec3, hint: &mut u32) -> DVec3;
    /// A radius about the body origin enclosing the body (m).
    fn enclosing_radius(&self) -> f64;
}

impl SupportMap for Polyhedron {
    #[inline]
    fn support_point(&self, dir: DVec3, hint: &mut u32) -> DVec3 {
        *hint = self.support_from(dir, *hint);
        self.vertices()[*hint as usize]
    }
    #[inline]
    fn enclosing_radius(&self) -> f64 {
        self.bounding_radius()
    }
}

/// A single point at the body origin: GJK against it gives point-to-body distances.
#[derive(Debug, Clone, Copy, Default)]
pub struct PointShape;

impl SupportMap for PointShape {
    #[inline]
    fn support_point(&self, _dir: DVec3, _hint: &mut u32) -> DVec3 {
        DVec3::ZERO
    }
    #[inline]
    fn enclosing_radius(&self) -> f64 {
        0.0
    }
}

impl Polyhedron {
    /// The index of a vertex maximising `dir . v`, climbing from vertex `hint`.
    #[inline]
    pub fn support_from(&self, dir: DVec3, hint: u32) -> u32 {
        let verts = self.vertices();
        let mut best = if (hint as usize) < verts.len() {
            hint
        } else {
            0
        };
        let mut best_h = dir.dot(verts[best as usize]);
        loop {
            let mut moved = false;
            for &n in self.neighbors(best) {
                let h = dir.dot(verts[n as usize]);
                if h > best_h {
                    best_h = h;
                    best = n;
                    moved = true;
                }
            }
            if !moved {
                return best;
            }
        }
    }

    /// The index of a vertex maximising `dir . v` by scanning all vertices (the reference).
    pub fn support_scan(&self, dir: DVec3) -> u32 {
        let mut best = 0;
        let mut best_h = f64::NEG_INFINITY;
        for (i, v) in self.vertices().iter().enumerate() {
            let h = dir.dot(*v);
            if h > best_h {
                best_h = h;
                best = i as u32;
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::testing::random_block;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn hill_climbing_reaches_the_scan_maximum_from_any_start() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for s in 0..50 {
            let p = random_block(s, 40, 1.0e-3);
            for _ in 0..40 {
                let d = DVec3::new(
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                );
                let hint = rng.random_range(0..p.vertices().len() as u32);
                let a = p.support_from(d, hint);
                let b = p.support_scan(d);
                let (ha, hb) = (
                    d.dot(p.vertices()[a as usize]),
                    d.dot(p.vertices()[b as usize]),
                );
                assert_eq!(ha, hb, "block {s}: climbed to {ha}, scan found {hb}");
            }
        }
    }
}

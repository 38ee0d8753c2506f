//! The overlap of a convex block with a planar wall: the part of the block beyond the plane.
//!
//! Contact point: the centroid of that part; normal: the wall's; depth: the deepest vertex's
//! distance beyond the plane. The block's faces reaching beyond the plane are found
//! by the same vertex walk as for block pairs and clipped by the plane; with the divergence
//! origin on the plane, the cap on the plane contributes nothing to either the volume or the
//! first moment (its tetrahedra are flat), so it never needs building.
//!
//! Frame: the wall is given in the block's frame; answers are in the block's frame.

use super::Polyhedron;
use super::clip::{Plane, clip_by_planes};
use super::overlap_block_block::Overlap;
use glam::DVec3;

/// A planar wall in a body's frame: the solid side is `normal . x < offset`; `normal` points
/// from the wall into the free space (toward the grains).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallPlane {
    pub normal: DVec3,
    pub offset: f64,
}

/// Scratch buffers for block-wall queries.
#[derive(Debug, Default, Clone)]
pub struct WallScratch {
    stamp: Vec<u32>,
    fstamp: Vec<u32>,
    epoch: u32,
    queue: Vec<u32>,
    poly: Vec<DVec3>,
    tmp: Vec<DVec3>,
}

/// The overlap of `block` with `wall` (both in the block's frame); `hint` is the support
/// vertex hint toward the wall, updated in place. `None` when the block is clear of the wall;
/// then `gap` (if given) receives the clearance (m).
pub fn overlap_block_wall(
    block: &Polyhedron,
    wall: WallPlane,
    hint: &mut u32,
    s: &mut WallScratch,
    gap: Option<&mut f64>,
) -> Option<Overlap> {
    let n = wall.normal;
    let lowest = block.support_from(-n, *hint);
    *hint = lowest;
    let verts = block.vertices();
    let depth = wall.offset - n.dot(verts[lowest as usize]);
    if depth <= 0.0 {
        if let Some(g) = gap {
            *g = -depth;
        }
        return None;
    }
    if s.stamp.len() < verts.len() {
        s.stamp.resize(verts.len(), 0);
    }
    if s.fstamp.len() < block.faces().len() {
        s.fstamp.resize(block.faces().len(), 0);
    }
    s.epoch = s.epoch.wrapping_add(1);
    if s.epoch == 0 {
        s.stamp.iter_mut().for_each(|x| *x = 0);
        s.fstamp.iter_mut().for_each(|x| *x = 0);
        s.epoch = 1;
    }
    let epoch = s.epoch;
    // Inside of the clip: the wall's solid side.
    let plane = [Plane {
        normal: n,
        offset: wall.offset,
    }];
    let origin = verts[lowest as usize] + depth * n; // on the plane
    let (mut vol6, mut moment, mut area) = (0.0, DVec3::ZERO, DVec3::ZERO);
    s.queue.clear();
    s.queue.push(lowest);
    s.stamp[lowest as usize] = epoch;
    let mut head = 0;
    while head < s.queue.len() {
        let v = s.queue[head];
        head += 1;
        for &f in block.vertex_faces(v) {
            if s.fstamp[f as usize] == epoch {
                continue;
            }
            s.fstamp[f as usize] = epoch;
            let [i, j, k] = block.faces()[f as usize];
            s.poly.clear();
            s.poly
                .extend_from_slice(&[verts[i as usize], verts[j as usize], verts[k as usize]]);
            clip_by_planes(&mut s.poly, &plane, &mut s.tmp);
            if s.poly.len() < 3 {
                continue;
            }
            let p0 = s.poly[0] - origin;
            for t in 1..s.poly.len() - 1 {
                let p1 = s.poly[t] - origin;
                let p2 = s.poly[t + 1] - origin;
                let v6 = p0.dot(p1.cross(p2));
                vol6 += v6;
                moment += v6 * (p0 + p1 + p2);
                area += 0.5 * (p1 - p0).cross(p2 - p0);
            }
        }
        for &u in block.neighbors(v) {
            if s.stamp[u as usize] != epoch && n.dot(verts[u as usize]) < wall.offset {
                s.stamp[u as usize] = epoch;
                s.queue.push(u);
            }
        }
    }
    if vol6.is_nan() || vol6 <= 0.0 {
        return None;
    }
    Some(Overlap {
        volume: vol6 / 6.0,
        centroid: origin + moment / (4.0 * vol6),
        normal: n,
        depth,
        area: area.length(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::testing::{cuboid, random_block, random_rotation};
    use glam::DMat3;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn tilted_cube_corner_cut_is_a_tetrahedron() {
        // A unit cube with one corner at the origin region pushed through the plane z = 0
        // along its body diagonal: the cut-off piece is a right-corner tetrahedron with legs
        // a = sqrt(3) * depth, volume a^3 / 6 and centroid a / 4 from the corner along each edge.
        let c = cuboid(DVec3::splat(0.5));
        let diag = DVec3::ONE.normalize();
        // Wall normal along the diagonal, so the lowest vertex is (-.5, -.5, -.5).
        let depth = 0.1;
        let offset = diag.dot(DVec3::splat(-0.5)) + depth;
        let mut s = WallScratch::default();
        let mut hint = 0;
        let o = overlap_block_wall(
            &c,
            WallPlane {
                normal: diag,
                offset,
            },
            &mut hint,
            &mut s,
            None,
        )
        .unwrap();
        let a = 3f64.sqrt() * depth;
        assert!((o.volume - a * a * a / 6.0).abs() < 1e-15);
        let corner = DVec3::splat(-0.5);
        assert!((o.centroid - (corner + DVec3::splat(a / 4.0))).length() < 1e-14);
        assert!((o.depth - depth).abs() < 1e-15);
        // The cap is an equilateral triangle of side a sqrt(2).
        let side = a * 2f64.sqrt();
        assert!((o.area - 3f64.sqrt() / 4.0 * side * side).abs() < 1e-14);
    }

    #[test]
    fn wall_cut_matches_block_block_overlap_with_a_huge_box() {
        // Independent route: the wall as a very large box, through the block-pair code.
        use crate::geometry::Pose;
        use crate::geometry::overlap_block_block::{
            OverlapScratch, SlabOutcome, overlap_block_block,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let slab = cuboid(DVec3::new(10.0, 10.0, 1.0));
        for k in 0..50 {
            let b = random_block(k, 40, 1.0);
            let q = random_rotation(&mut rng);
            let lowest = b.support_scan(-(q.inverse() * DVec3::Z));
            let zmin = (q * b.vertices()[lowest as usize]).z;
            let depth = 0.3 * rng.random::<f64>() + 1e-4;
            // In the block's frame: wall normal R^T z, plane through world z = zmin + depth.
            let rt = DMat3::from_quat(q).transpose();
            let n = rt * DVec3::Z;
            let wall = WallPlane {
                normal: n,
                offset: zmin + depth,
            };
            // Block at the world origin: offset in block frame equals the world offset.
            let mut s = WallScratch::default();
            let mut hint = 0;
            let o = overlap_block_wall(&b, wall, &mut hint, &mut s, None).unwrap();
            // The slab body occupies z in [zmin + depth - 2, zmin + depth].
            let rel = Pose {
                rot: rt,
                pos: rt * DVec3::new(0.0, 0.0, zmin + depth - 1.0),
            };
            let mut hints = [0, 0];
            let mut os = OverlapScratch::new();
            let SlabOutcome::Overlapping(r) =
                overlap_block_block(&b, &slab, &rel, -n, &mut hints, &mut os)
            else {
                panic!("pair code found no overlap")
            };
            assert!((o.volume - r.volume).abs() < 1e-11 * r.volume, "{k}");
            assert!((o.centroid - r.centroid).length() < 1e-10, "{k}");
            assert!((o.depth - depth).abs() < 1e-12);
        }
    }
}

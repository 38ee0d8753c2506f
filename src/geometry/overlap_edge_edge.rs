//! The exact overlap of two convex blocks when it is an edge of one crossing an edge of the
//! other: a closed form for the second common contact of a settled deposit (with the vertex in
//! a face of [`overlap_vertex_face`](super::overlap_vertex_face), the two generic contacts of
//! convex polyhedra).
//!
//! # When the closed form is exact
//! Let `ea = (a0, a1)` be an edge of A between its faces `f1`, `f2`, and `eb = (b0, b1)` one of
//! B between `g1`, `g2`. A lies in the wedge `W_A` of the half-spaces of `f1` and `f2`, B in
//! `W_B`, so `A ∩ B ⊂ T = W_A ∩ W_B`. Where the line of `ea` crosses the plane of `g_j`, call the
//! point `P_j`; where that of `eb` crosses `f_i`, `Q_i`. If
//! * each `P_j` lies on the segment `ea` (so in A) and in the triangle `g_j` (so in B: a point
//!   of a face plane is in a convex body exactly when it is in that face),
//! * each `Q_i` lies on `eb` and in the triangle `f_i`, and
//! * the four normals positively span space (`T` is bounded),
//!
//! then `T` is the tetrahedron `P1 P2 Q1 Q2` (its vertices are the four triple crossings of
//! its planes, all feasible), which lies in `A ∩ B`: so `A ∩ B = T`. Every condition is checked
//! at every use; when one fails the caller runs the general method.
//!
//! # The overlap of the tetrahedron (the conventions of `overlap_block_block`)
//! Its faces on A's surface are `P1 P2 Q1` on `f1` and `P1 P2 Q2` on `f2`; their area vector
//! `S` gives the normal `S / |S|` and the area `|S|`; the depth is the extent of the four
//! points along the normal; volume and centroid are the tetrahedron's.
//!
//! Frames: everything in A's frame; B is posed by `rel` in it. Lengths in m.

use super::overlap_block_block::Overlap;
use super::overlap_vertex_face::in_triangle;
use super::{Polyhedron, Pose};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// An edge-edge contact to try: the end vertices and the two faces of an edge of A and of B.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EdgePair {
    pub a: [u32; 2],
    pub fa: [u32; 2],
    pub b: [u32; 2],
    pub fb: [u32; 2],
}

/// Where the line `p0 + t (p1 - p0)` crosses the plane `n.x = h`, if at `t` in [0, 1].
#[inline]
fn crossing(p0: DVec3, p1: DVec3, n: DVec3, h: f64) -> Option<DVec3> {
    let den = n.dot(p1 - p0);
    let t = (h - n.dot(p0)) / den;
    (0.0..=1.0).contains(&t).then(|| p0 + t * (p1 - p0))
}

/// Whether the four unit vectors positively span space: their one linear dependency
/// `sum l_k n_k = 0` has coefficients all of one strict sign.
fn positively_spanning(n: [DVec3; 4]) -> bool {
    // The four 3x3 determinants from two cross products.
    let (c01, c23) = (n[0].cross(n[1]), n[2].cross(n[3]));
    let l = [n[1].dot(c23), -n[0].dot(c23), c01.dot(n[3]), -c01.dot(n[2])];
    l.iter().all(|&x| x > 0.0) || l.iter().all(|&x| x < 0.0)
}

/// The overlap of A and B when it is the tetrahedron of the edges `e`, in A's frame with B posed
/// by `rel`; `None` when a condition of the module doc fails.
pub fn edge_through_edge(
    a: &Polyhedron,
    b: &Polyhedron,
    rel: &Pose,
    e: &EdgePair,
) -> Option<Overlap> {
    let (av, bv) = (a.vertices(), b.vertices());
    let (a0, a1) = (av[e.a[0] as usize], av[e.a[1] as usize]);
    let (b0, b1) = (
        rel.apply(bv[e.b[0] as usize]),
        rel.apply(bv[e.b[1] as usize]),
    );
    // Written out, not `map`ped: the array maps were not inlined here.
    let (fa, fb) = (e.fa.map(|f| f as usize), e.fb.map(|g| g as usize));
    let nf = [a.normals()[fa[0]], a.normals()[fa[1]]];
    let hf = [a.offsets()[fa[0]], a.offsets()[fa[1]]];
    let ng = [rel.rot * b.normals()[fb[0]], rel.rot * b.normals()[fb[1]]];
    let hg = [
        b.offsets()[fb[0]] + ng[0].dot(rel.pos),
        b.offsets()[fb[1]] + ng[1].dot(rel.pos),
    ];
    if !positively_spanning([nf[0], nf[1], ng[0], ng[1]]) {
        return None;
    }
    let p = [
        crossing(a0, a1, ng[0], hg[0])?,
        crossing(a0, a1, ng[1], hg[1])?,
    ];
    let q = [
        crossing(b0, b1, nf[0], hf[0])?,
        crossing(b0, b1, nf[1], hf[1])?,
    ];
    for i in 0..2 {
        let tf = a.face_corners(e.fa[i]);
        if !in_triangle(tf, nf[i], q[i]) {
            return None;
        }
        // In B's own frame: one point moved instead of three corners.
        let g = e.fb[i];
        let tg = b.face_corners(g);
        if !in_triangle(tg, b.normals()[g as usize], rel.apply_inverse(p[i])) {
            return None;
        }
    }
    let (e1, e2, e3) = (p[1] - p[0], q[0] - p[0], q[1] - p[0]);
    let volume = e1.dot(e2.cross(e3)).abs() / 6.0;
    let s = nf[0] * (0.5 * e1.cross(e2).length()) + nf[1] * (0.5 * e1.cross(e3).length());
    let area = s.length();
    if volume.is_nan() || area.is_nan() || volume <= 0.0 || area <= 0.0 {
        return None;
    }
    let normal = s / area;
    let h = [
        normal.dot(p[0]),
        normal.dot(p[1]),
        normal.dot(q[0]),
        normal.dot(q[1]),
    ];
    let depth = h.iter().fold(f64::NEG_INFINITY, |m, &x| m.max(x))
        - h.iter().fold(f64::INFINITY, |m, &x| m.min(x));
    Some(Overlap {
        volume,
        centroid: 0.25 * (p[0] + p[1] + q[0] + q[1]),
        normal,
        depth,
        area,
    })
}

/// The edge of `body` at its vertex `near` whose two faces' normals `normal` is a positive
/// combination of (to 1e-7 out of their plane), as (end vertices, faces).
fn edge_for_normal(body: &Polyhedron, near: u32, normal: DVec3) -> Option<([u32; 2], [u32; 2])> {
    let around = body.vertex_faces(near);
    let mut best: Option<(f64, [u32; 2], [u32; 2])> = None;
    for &u in body.neighbors(near) {
        let mut faces = around
            .iter()
            .copied()
            .filter(|&f| body.faces()[f as usize].contains(&u));
        let (Some(f1), Some(f2)) = (faces.next(), faces.next()) else {
            continue;
        };
        let (n1, n2) = (body.normals()[f1 as usize], body.normals()[f2 as usize]);
        let c = n1.cross(n2);
        let off = normal.dot(c).abs() / c.length();
        // Between the two: normal = x n1 + y n2 with x, y > 0.
        let between = normal.cross(n2).dot(c) > 0.0 && n1.cross(normal).dot(c) > 0.0;
        if between && off < 1e-7 && best.is_none_or(|b| off < b.0) {
            best = Some((off, [near, u], [f1, f2]));
        }
    }
    best.map(|(_, e, f)| (e, f))
}

/// The edge-edge contact behind an overlap with normal `normal` (A's frame, from A toward B), if
/// it is one: an edge of A at `near_a` (A's support vertex along the normal) and one of B at
/// `near_b` (B's along its opposite) whose face normals bracket it.
pub fn find_edge_edge(
    a: &Polyhedron,
    b: &Polyhedron,
    rel: &Pose,
    normal: DVec3,
    near_a: u32,
    near_b: u32,
) -> Option<EdgePair> {
    let (ea, fa) = edge_for_normal(a, near_a, normal)?;
    let (eb, fb) = edge_for_normal(b, near_b, rel.rot.transpose() * -normal)?;
    Some(EdgePair {
        a: ea,
        fa,
        b: eb,
        fb,
    })
}

/// The edge-edge contact behind a general overlap whose boundary pieces lie on the faces
/// `on_a` of A and `on_b` of B, if it is one: two faces of each that share an edge.
pub fn edge_pair_of_pieces(
    a: &Polyhedron,
    b: &Polyhedron,
    on_a: &[u32],
    on_b: &[u32],
) -> Option<EdgePair> {
    let edge = |p: &Polyhedron, faces: &[u32]| -> Option<([u32; 2], [u32; 2])> {
        let &[f1, f2] = faces else {
            return None;
        };
        let (t1, t2) = (p.faces()[f1 as usize], p.faces()[f2 as usize]);
        let mut shared = t1.into_iter().filter(|x| t2.contains(x));
        Some(([shared.next()?, shared.next()?], [f1, f2]))
    };
    let (ea, fa) = edge(a, on_a)?;
    let (eb, fb) = edge(b, on_b)?;
    Some(EdgePair {
        a: ea,
        fa,
        b: eb,
        fb,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::overlap_block_block::{OverlapScratch, SlabOutcome, overlap_block_block};
    use crate::geometry::testing::{
        assert_same_overlap, cuboid, pushed_into_contact, random_block, random_rotation,
        random_unit,
    };
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// B brought against A along a random direction to a depth from 1e-6 to 1e-3 of the radius:
    /// wherever the general overlap's normal points to an edge pair and the closed form accepts
    /// it, the two must agree; and about half of random contacts are edge-edge ones.
    #[test]
    fn closed_form_equals_the_general_overlap_where_it_applies() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let r = 1e-3;
        let mut scratch = OverlapScratch::new();
        let (mut touching, mut accepted) = (0, 0);
        for k in 0..400u64 {
            let a = random_block(k, 47, r);
            let b = random_block(k + 500, 47, r);
            let rot = glam::DMat3::from_quat(random_rotation(&mut rng));
            let u = random_unit(&mut rng);
            let depth = r * 10f64.powf(rng.random_range(-6.0..-3.0));
            let rel = pushed_into_contact(&a, &b, rot, u, depth, &mut scratch);
            let SlabOutcome::Overlapping(o) =
                overlap_block_block(&a, &b, &rel, u, &mut [0, 0], &mut scratch)
            else {
                continue;
            };
            touching += 1;
            let near_a = a.support_scan(o.normal);
            let near_b = b.support_scan(rot.transpose() * -o.normal);
            let Some(e) = find_edge_edge(&a, &b, &rel, o.normal, near_a, near_b) else {
                continue;
            };
            let Some(fast) = edge_through_edge(&a, &b, &rel, &e) else {
                continue;
            };
            accepted += 1;
            assert_same_overlap(&fast, &o, 1e-8, &format!("pair {k}"));
        }
        assert!(
            touching > 300 && accepted * 10 > touching * 3 && accepted < touching,
            "{accepted} of {touching} touching pairs in closed form"
        );
    }

    /// The tetrahedron of two crossing edges of boxes, by hand: two cubes of side 2, A turned
    /// 45 degrees about y (a top edge along y), B 45 degrees about x (a bottom edge along x)
    /// and lowered onto A by `d`.
    #[test]
    fn crossed_box_edges_give_the_tetrahedron() {
        let (a, b) = (cuboid(DVec3::ONE), cuboid(DVec3::ONE));
        let qa = glam::DQuat::from_rotation_y(std::f64::consts::FRAC_PI_4);
        let qb = glam::DQuat::from_rotation_x(std::f64::consts::FRAC_PI_4);
        let d = 1e-3;
        let top = 2f64.sqrt();
        let pa = Pose::new(qa, DVec3::ZERO);
        let pb = Pose::new(qb, DVec3::new(0.0, 0.0, 2.0 * top - d));
        let rel = pa.relative(&pb);
        let mut scratch = OverlapScratch::new();
        let SlabOutcome::Overlapping(o) =
            overlap_block_block(&a, &b, &rel, DVec3::Z, &mut [0, 0], &mut scratch)
        else {
            panic!("the boxes overlap");
        };
        // A's top edge runs along y, B's bottom edge along x; each cuts the other's two faces
        // at 45 degrees: the tetrahedron has edge cross-sections of half-width d, volume
        // (2 d) (2 d) d / 6 = 2 d^3 / 3.
        let expected = 2.0 * d * d * d / 3.0;
        assert!((o.volume - expected).abs() < 1e-9 * expected, "{o:?}");
        let near_a = a.support_scan(o.normal);
        let near_b = b.support_scan(rel.rot.transpose() * -o.normal);
        let e = find_edge_edge(&a, &b, &rel, o.normal, near_a, near_b).expect("an edge pair");
        let fast = edge_through_edge(&a, &b, &rel, &e).expect("the closed form applies");
        assert!(
            (fast.volume - expected).abs() < 1e-12 * expected,
            "{fast:?}"
        );
        assert!((fast.depth - d).abs() < 1e-12, "{fast:?}");
        assert!(
            (pa.rot * fast.normal - DVec3::Z).length() < 1e-12,
            "{fast:?}"
        );
    }
}

//! The exact overlap of two convex blocks when an edge of one cuts across a corner of the
//! other, through three of its faces around a vertex that stays outside: with the vertex in a
//! face, the edge across an edge and the vertex in an edge, the last common contact of a
//! settled deposit of near-spherical blocks (`docs/benchmarks-history.md`, the closed forms' counts).
//!
//! # When the closed form is exact
//! Let `e = (e0, e1)` be an edge of body F between its faces `f1`, `f2` (outward unit normals
//! `n_j`, planes `n_j.x = h_j`), `W` the wedge of their half-spaces and `l` the line of `e`.
//! Let `w` be a vertex of body V and `g1, g2, g3` three of its faces around `w`, `g2` sharing
//! the edge `E12 = (w, u12)` with `g1` and `E23 = (w, u23)` with `g3`. V lies in the half-spaces
//! of the `g_i`, so `F ∩ V ⊂ C = W ∩ H_g1 ∩ H_g2 ∩ H_g3`. A vertex of `C` is where three of its
//! five planes meet; of the ten triples,
//! * `f1 f2 g1` and `f1 f2 g3` are the points `c1`, `c3` where `l` crosses `g1` and `g3`;
//! * `f_j g1 g2` and `f_j g2 g3` are the points `P12_j`, `P23_j` where `E12` and `E23` cross
//!   `f_j`;
//! * `f1 f2 g2` lies on `l`, whose part in `C` is `[c1, c3]` once those are in `C`, and on the
//!   plane of `g2`, which both hold inside: it is no further vertex;
//! * `g1 g2 g3` is `w`, and `f_j g1 g3` the points `Q_j` where the line of `g1 ∩ g3` crosses
//!   `f_j`.
//!
//! If `l` enters the half-space of one of `g1`, `g3` and leaves that of the other, `c1`, `c3`
//! lie on the segment `e` (so in F) and in their triangles (so in V), each `P` lies on its edge
//! of V (in V) and in the triangle `f_j` (in F), and `w`, `Q1`, `Q2` lie outside `C`, then every
//! vertex of `C` is one of the six points, all in `F ∩ V`. `C` is bounded: from each of the six,
//! its three edges run along lines through two others of them, and each line leaves `C` at the
//! point where it crosses a plane (`l` at `c1` and `c3`; the line of `f1` and `g1` at `c1` and
//! `P12_1`, and so on), so `C` has no unbounded edge. Hence `C ⊂ F ∩ V` by convexity, and
//! `F ∩ V = C`. Every condition is checked at every use; when one fails the caller runs the
//! general method.
//!
//! # The overlap of `C` (the conventions of `overlap_block_block`)
//! Its faces: the quadrilaterals `c1 P12_j P23_j c3` on `f_j`, the triangles `c1 P12_1 P12_2`
//! on `g1` and `c3 P23_1 P23_2` on `g3`, and the quadrilateral `P12_1 P23_1 P23_2 P12_2` on `g2`.
//! * volume and centroid: of the three tetrahedra from `c1` over the faces not through it
//!   (`g2`'s, split along a diagonal, and `g3`'s);
//! * normal and area: the area vector `A_1 n_1 + A_2 n_2` of the faces on F (from F toward V);
//! * depth: the extent of the six vertices along the normal.
//!
//! Frames: everything in F's frame; V is posed by `rel` in it. Lengths in m.

use super::overlap_block_block::Overlap;
use super::overlap_vertex_face::{TriangleTest, in_triangle};
use super::{Polyhedron, Pose};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// An edge-across-corner contact to try: the edge of F (end vertices, faces) and the corner of
/// V (the vertex `w`, its faces `g1 g2 g3` in chain order, and the far ends `u12`, `u23` of the
/// edges `g1 g2` and `g2 g3`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EdgeCorner {
    pub edge: [u32; 2],
    pub faces: [u32; 2],
    pub corner: u32,
    pub chain: [u32; 3],
    pub ends: [u32; 2],
}

/// Where the segment `p0 + t (p1 - p0)`, `t` in [0, 1], crosses the plane `n.x = h`.
#[inline]
fn on_segment(p0: DVec3, p1: DVec3, n: DVec3, h: f64) -> Option<(f64, DVec3)> {
    let t = (h - n.dot(p0)) / n.dot(p1 - p0);
    (0.0..=1.0).contains(&t).then(|| (t, p0 + t * (p1 - p0)))
}

/// The overlap of F and V when it is the polytope `C` of the module doc, in F's frame with V
/// posed by `rel`; `None` when a condition fails.
///
/// Kept whole: its body checks the module doc's exactness conditions in the doc's order, each
/// beside the quantity it guards, so that the proof can be followed line by line.
pub fn edge_across_corner(
    f: &Polyhedron,
    v: &Polyhedron,
    rel: &Pose,
    ec: &EdgeCorner,
) -> Option<Overlap> {
    let (fv, vv) = (f.vertices(), v.vertices());
    let [f1, f2] = ec.faces;
    let n = [f.normals()[f1 as usize], f.normals()[f2 as usize]];
    let h = [f.offsets()[f1 as usize], f.offsets()[f2 as usize]];
    let w = rel.apply(vv[ec.corner as usize]);
    // The corner outside the wedge.
    if !(n[0].dot(w) > h[0] || n[1].dot(w) > h[1]) {
        return None;
    }
    let [g1, g2, g3] = ec.chain;
    let vn = v.normals();
    let ng = [vn[g1 as usize], vn[g2 as usize], vn[g3 as usize]];
    // c1 and c3, in V's frame for the triangle tests; l runs into one half-space and out of
    // the other, so that its part in C is the segment between them.
    let (e0, e1) = (fv[ec.edge[0] as usize], fv[ec.edge[1] as usize]);
    let (e0v, e1v) = (rel.apply_inverse(e0), rel.apply_inverse(e1));
    let turns = ng[0].dot(e1v - e0v) * ng[2].dot(e1v - e0v);
    if turns.is_nan() || turns >= 0.0 {
        return None;
    }
    let mut c = [DVec3::ZERO; 2];
    for (ci, i) in c.iter_mut().zip([0, 2]) {
        let g = ec.chain[i] as usize;
        let (s, x) = on_segment(e0v, e1v, ng[i], v.offsets()[g])?;
        if !in_triangle(v.face_corners(g as u32), ng[i], x) {
            return None;
        }
        *ci = e0 + s * (e1 - e0);
    }
    // The edges of V from the corner, across both faces of F.
    let tri = [
        TriangleTest::new(f.face_corners(f1), n[0]),
        TriangleTest::new(f.face_corners(f2), n[1]),
    ];
    let ends = [
        rel.apply(vv[ec.ends[0] as usize]),
        rel.apply(vv[ec.ends[1] as usize]),
    ];
    let mut p = [[DVec3::ZERO; 2]; 2];
    for (pe, end) in p.iter_mut().zip(ends) {
        for j in 0..2 {
            let (_, x) = on_segment(w, end, n[j], h[j])?;
            if !tri[j].contains(x) {
                return None;
            }
            pe[j] = x;
        }
    }
    // The line of g1 and g3 through the corner crosses f_j outside C: beyond g2's plane or
    // the other face of F.
    let dir_v = ng[0].cross(ng[2]);
    let dir = rel.rot * dir_v;
    let (w_v, g2) = (vv[ec.corner as usize], ec.chain[1] as usize);
    for j in 0..2 {
        let tau = (h[j] - n[j].dot(w)) / n[j].dot(dir);
        let beyond_g2 = ng[1].dot(w_v + tau * dir_v) > v.offsets()[g2];
        let beyond_other = n[1 - j].dot(w + tau * dir) > h[1 - j];
        if !(beyond_g2 || beyond_other) {
            return None;
        }
    }
    let [[p11, p12], [p21, p22]] = p;
    let (c1, c3) = (c[0], c[1]);
    // Tetrahedra from c1: over g2's quadrilateral (two) and g3's triangle, both in the
    // order of one orientation of the boundary (the shared edge P23_1 P23_2 runs both ways).
    let tets = [[p11, p21, p22], [p11, p22, p12], [c3, p22, p21]];
    let (mut vol6, mut moment) = (0.0, DVec3::ZERO);
    for [x, y, z] in tets {
        let v6 = (x - c1).dot((y - c1).cross(z - c1));
        vol6 += v6;
        moment += v6 * (c1 + x + y + z);
    }
    let volume = vol6.abs() / 6.0;
    // The quadrilaterals on f_j: half the cross product of their diagonals.
    let area_f = [
        0.5 * (p21 - c1).cross(c3 - p11),
        0.5 * (p22 - c1).cross(c3 - p12),
    ];
    let svec = n[0] * area_f[0].dot(n[0]).abs() + n[1] * area_f[1].dot(n[1]).abs();
    let slen = svec.length();
    if volume.is_nan() || slen.is_nan() || volume <= 0.0 || slen <= 0.0 {
        return None;
    }
    let normal = svec / slen;
    let (mut dlo, mut dhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in [c1, c3, p11, p12, p21, p22] {
        let d = normal.dot(x);
        dlo = dlo.min(d);
        dhi = dhi.max(d);
    }
    Some(Overlap {
        volume,
        centroid: moment / (4.0 * vol6),
        normal,
        depth: dhi - dlo,
        area: slen,
    })
}

/// The edge-across-corner contact behind a general overlap whose boundary pieces lie on
/// `f_faces` of F and `v_faces` of V, if it is one: two faces of F sharing an edge, and three
/// faces of V around one vertex, one of them sharing an edge with each of the others.
pub fn find_edge_corner(
    f: &Polyhedron,
    v: &Polyhedron,
    f_faces: &[u32],
    v_faces: &[u32],
) -> Option<EdgeCorner> {
    let (&[f1, f2], &[ga, gb, gc]) = (f_faces, v_faces) else {
        return None;
    };
    let shared = |x: [u32; 3], y: [u32; 3]| {
        let mut it = x.into_iter().filter(move |k| y.contains(k));
        Some([it.next()?, it.next()?])
    };
    let (t1, t2) = (f.faces()[f1 as usize], f.faces()[f2 as usize]);
    let mut edge = shared(t1, t2)?;
    edge.sort_unstable();
    let tv = [ga, gb, gc].map(|g| v.faces()[g as usize]);
    let corner = tv[0]
        .into_iter()
        .find(|k| tv[1].contains(k) && tv[2].contains(k))?;
    // The middle face shares an edge with both others.
    let middle = (0..3).find(|&m| {
        (0..3)
            .filter(|&o| o != m)
            .all(|o| shared(tv[m], tv[o]).is_some())
    })?;
    let (o1, o3) = ((middle + 1) % 3, (middle + 2) % 3);
    let (mut first, mut last) = ([ga, gb, gc][o1], [ga, gb, gc][o3]);
    let (mut s1, mut s3) = (shared(tv[middle], tv[o1])?, shared(tv[middle], tv[o3])?);
    if first > last {
        (first, last) = (last, first);
        (s1, s3) = (s3, s1);
    }
    let far = |s: [u32; 2]| if s[0] == corner { s[1] } else { s[0] };
    let mut faces = [f1, f2];
    faces.sort_unstable();
    Some(EdgeCorner {
        edge,
        faces,
        corner,
        chain: [first, [ga, gb, gc][middle], last],
        ends: [far(s1), far(s3)],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::overlap_block_block::{OverlapScratch, SlabOutcome, overlap_block_block};
    use crate::geometry::testing::{
        agrees_with_general, assert_same_overlap, general_overlap, pushed_into_contact,
        random_block, random_rotation, random_unit,
    };
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Random contacts at depths from 1e-5 to 1e-2 of the radius: wherever the general
    /// method's boundary lies on two faces of one block and three around a vertex of the
    /// other, the closed form must accept most of them and give the general overlap.
    #[test]
    fn closed_form_equals_the_general_overlap_where_it_applies() {
        let mut rng = ChaCha8Rng::seed_from_u64(41);
        let r = 1e-3;
        let mut scratch = OverlapScratch::new();
        let (mut touching, mut corners, mut accepted) = (0, 0, 0);
        let (mut scanned, mut refused) = (0, 0);
        for k in 0..1500u64 {
            let a = random_block(k, 47, r);
            let b = random_block(k + 3000, 47, r);
            let rot = glam::DMat3::from_quat(random_rotation(&mut rng));
            let u = random_unit(&mut rng);
            let depth = r * 10f64.powf(rng.random_range(-5.0..-2.0));
            let rel = pushed_into_contact(&a, &b, rot, u, depth, &mut scratch);
            let touch = rel.pos + u * depth;
            let SlabOutcome::Overlapping(o) =
                overlap_block_block(&a, &b, &rel, u, &mut [0, 0], &mut scratch)
            else {
                continue;
            };
            touching += 1;
            let (on_a, on_b) = scratch.piece_faces();
            let found = match (on_a.len(), on_b.len()) {
                (2, 3) => find_edge_corner(&a, &b, on_a, on_b).map(|ec| (ec, false)),
                (3, 2) => find_edge_corner(&b, &a, on_b, on_a).map(|ec| (ec, true)),
                _ => None,
            };
            let Some((ec, flipped)) = found else {
                continue;
            };
            corners += 1;
            let closed = |rel: &Pose| {
                if flipped {
                    let inv = Pose {
                        rot: rel.rot.transpose(),
                        pos: -(rel.rot.transpose() * rel.pos),
                    };
                    edge_across_corner(&b, &a, &inv, &ec).map(|x| Overlap {
                        centroid: rel.apply(x.centroid),
                        normal: -(rel.rot * x.normal),
                        ..x
                    })
                } else {
                    edge_across_corner(&a, &b, rel, &ec)
                }
            };
            let Some(fast) = closed(&rel) else {
                continue;
            };
            accepted += 1;
            assert_same_overlap(&fast, &o, 1e-8, &format!("pair {k}"));
            // Along the same line, from apart to deep: wherever the closed form still
            // accepts these features, it must be exact; it must refuse once they change.
            for scale in [-1.0, 0.3, 3.0, 10.0, 30.0, 100.0, 300.0] {
                let rel = Pose {
                    rot,
                    pos: touch - u * (scale * depth),
                };
                let reference = general_overlap(&a, &b, &rel, u, &mut scratch);
                if agrees_with_general(
                    closed(&rel),
                    reference,
                    true,
                    &format!("pair {k} at {scale}"),
                ) {
                    scanned += 1;
                } else {
                    refused += 1;
                }
            }
        }
        eprintln!(
            "{touching} touching, {corners} across a corner, {accepted} accepted; \
             along the lines {scanned} accepted, {refused} refused"
        );
        assert!(
            corners >= 20 && accepted * 10 >= corners * 8,
            "{accepted} of {corners} edge-across-corner contacts accepted ({touching} touching)"
        );
        assert!(
            refused > 0 && scanned > 0,
            "{scanned} accepted, {refused} refused"
        );
    }
}

//! The exact overlap of two convex blocks when it is a vertex of one poking through an edge of
//! the other: the closed form for the near-edge contacts that neither the vertex in a face
//! ([`overlap_vertex_face`](super::overlap_vertex_face)) nor the edge across an edge
//! ([`overlap_edge_edge`](super::overlap_edge_edge)) covers. In a settled deposit of blocks of
//! sphericity 0.98 these are about two fifths of the overlaps left to the general clipping
//! (`docs/benchmarks-history.md`, the closed forms' counts).
//!
//! # When the closed form is exact
//! Let `e = (e0, e1)` be an edge of body F between its faces `f1`, `f2` (outward unit normals
//! `n_j`, planes `n_j.x = h_j`), `W` the wedge of their two half-spaces (F lies in it), and `v`
//! a vertex of body V strictly inside `W`. V lies in its cone `K` at `v` (the half-spaces of its
//! faces around `v`), so `F ∩ V ⊂ C = K ∩ W`. If
//! * `C` is bounded: some combination `m = l n_1 + (1 - l) n_2`, `l` in [0, 1], has
//!   `m.d > 0` for every edge direction `d` of `K` (a 1-D linear programme; this is exactly the
//!   condition for `K` to meet the recession cone `{m.d <= 0}` of `W` only at 0),
//! * every edge `(v, u)` of V leaves `W` before `u`, at a point `p_u` that lies in the triangle
//!   `f_j` of the plane it leaves through (so `p_u` is in V, on its edge, and in F),
//! * the line of `e` crosses the boundary of `K` on exactly two faces of V around `v`, each time
//!   inside that face's triangle (so in V) and on the segment `e` (so in F), and
//! * `v` is in F: its projection onto `f_j` lies in the triangle and its depth below `f_j` is
//!   at most the room under that face (as in the vertex-face closed form), for `j` = 1 or 2,
//!
//! then every vertex of `C` (the apex `v`, the points `p_u` and the two crossings `c`: the only
//! points where three of its planes meet on it) lies in `F ∩ V`, so `C ⊂ F ∩ V` by convexity
//! and `F ∩ V = C`. Every condition is checked at every use; when one fails the caller runs the
//! general method.
//!
//! # The overlap of `C` (the conventions of `overlap_block_block`)
//! The part of `C`'s boundary on F is a polygon on each of `f1`, `f2`, sharing the segment
//! between the two crossings. Each face of V around `v` bounds it by the segment `p_a p_b`
//! (both on one plane) or `p_a c`, `c p_b` (on either side of the edge); their areas are fanned
//! from a crossing, which lies on both planes. `C` is the union of the two pyramids from `v`
//! over these polygons:
//! * volume `sum A_j delta_j / 3`, `delta_j` the depth of `v` below `f_j`; centroid the
//!   volume-weighted mean of `v + 3/4 (b_j - v)`, `b_j` the polygon's centroid;
//! * normal and area: the area vector `A_1 n_1 + A_2 n_2` of the F side (from F toward V);
//! * depth: the extent of `C`'s vertices along the normal.
//!
//! Frames: everything in F's frame; V is posed by `rel` in it. Lengths in m.

use super::overlap_block_block::Overlap;
use super::overlap_vertex_face::{MAX_DEGREE, TriangleTest, in_triangle, room_below};
use super::{Polyhedron, Pose};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A vertex-edge contact to try: the edge of F (its end vertices and its two faces), the
/// vertex of V, and the room below each face (a property of F's shape, see
/// [`room_below`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VertexEdge {
    pub edge: [u32; 2],
    pub faces: [u32; 2],
    pub vertex: u32,
    pub room: [f64; 2],
}

impl VertexEdge {
    /// The contact of `vertex` of V in the edge of F between `faces` (which must share an
    /// edge), with the rooms below both faces. Faces and edge ends are stored in ascending
    /// order, so that one contact has one description.
    pub fn new(f: &Polyhedron, mut faces: [u32; 2], vertex: u32) -> Option<VertexEdge> {
        faces.sort_unstable();
        let [t1, t2] = faces.map(|g| f.faces()[g as usize]);
        let mut shared = t1.iter().copied().filter(|x| t2.contains(x));
        let mut edge = [shared.next()?, shared.next()?];
        edge.sort_unstable();
        Some(VertexEdge {
            edge,
            faces,
            vertex,
            room: faces.map(|g| room_below(f, g)),
        })
    }
}

/// The overlap of F and V when it is the cone of `ve.vertex` of V cut by the edge wedge of F,
/// in F's frame with V posed by `rel`; `None` when a condition of the module doc fails.
///
/// Kept whole: its body checks the module doc's exactness conditions in the doc's order, each
/// beside the quantity it guards, so that the proof can be followed line by line.
pub fn vertex_in_edge(
    f: &Polyhedron,
    v: &Polyhedron,
    rel: &Pose,
    ve: &VertexEdge,
) -> Option<Overlap> {
    let [g1, g2] = ve.faces;
    let n = [f.normals()[g1 as usize], f.normals()[g2 as usize]];
    let h = [f.offsets()[g1 as usize], f.offsets()[g2 as usize]];
    let apex = rel.apply(v.vertices()[ve.vertex as usize]);
    let delta = [h[0] - n[0].dot(apex), h[1] - n[1].dot(apex)];
    if !(delta[0] > 0.0 && delta[1] > 0.0) {
        return None;
    }
    let fv = f.vertices();
    let tri = [
        TriangleTest::new(f.face_corners(g1), n[0]),
        TriangleTest::new(f.face_corners(g2), n[1]),
    ];
    if !(0..2).any(|j| delta[j] <= ve.room[j] && tri[j].contains(apex + delta[j] * n[j])) {
        return None;
    }
    let (vv, around) = (v.vertices(), v.neighbors(ve.vertex));
    let faces = v.vertex_faces(ve.vertex);
    if around.len() > MAX_DEGREE || faces.len() > MAX_DEGREE {
        return None;
    }
    // Where each edge of V at the apex leaves the wedge, and through which face of F.
    let mut exits = [DVec3::ZERO; MAX_DEGREE];
    let mut side = [0usize; MAX_DEGREE];
    // The bounded-cone programme: l in (lo, hi) with (l n_1 + (1 - l) n_2).d > 0 for all d.
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for (k, &u) in around.iter().enumerate() {
        let dir = rel.apply(vv[u as usize]) - apex;
        let a = [n[0].dot(dir), n[1].dot(dir)];
        let reach = |j: usize| {
            if a[j] > 0.0 {
                delta[j] / a[j]
            } else {
                f64::INFINITY
            }
        };
        let t = [reach(0), reach(1)];
        let j = usize::from(t[1] < t[0]);
        if t[j].is_nan() || t[j] >= 1.0 {
            return None;
        }
        exits[k] = apex + t[j] * dir;
        side[k] = j;
        if !tri[j].contains(exits[k]) {
            return None;
        }
        // m.d = a_2 + l (a_1 - a_2): only a non-positive end constrains l.
        if a[1] <= 0.0 {
            lo = lo.max(-a[1] / (a[0] - a[1]));
        } else if a[0] <= 0.0 {
            hi = hi.min(a[1] / (a[1] - a[0]));
        }
    }
    if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
        return None;
    }
    // The edge's line crosses the faces of V around the apex whose two rays leave through
    // different faces of F: exactly two of them, inside the face and on the segment.
    let (e0, e1) = (fv[ve.edge[0] as usize], fv[ve.edge[1] as usize]);
    let (e0v, e1v) = (rel.apply_inverse(e0), rel.apply_inverse(e1));
    // Face k around the apex is (apex, u_k, u_k+1) (the cyclic order of `Polyhedron`).
    let deg = around.len();
    let rays = |k: usize| (k, (k + 1) % deg);
    let mut crossing_of = [usize::MAX; MAX_DEGREE];
    let mut crossings = [DVec3::ZERO; 2];
    let mut found = 0;
    for (k, &face) in faces.iter().enumerate() {
        let (ia, ib) = rays(k);
        if side[ia] == side[ib] {
            continue;
        }
        if found == 2 {
            return None;
        }
        let nv = v.normals()[face as usize];
        let s = (v.offsets()[face as usize] - nv.dot(e0v)) / nv.dot(e1v - e0v);
        if !(0.0..=1.0).contains(&s) {
            return None;
        }
        if !in_triangle(v.face_corners(face), nv, e0v + s * (e1v - e0v)) {
            return None;
        }
        crossings[found] = e0 + s * (e1 - e0);
        crossing_of[k] = found;
        found += 1;
    }
    if found != 2 {
        return None;
    }
    // The two polygons on F's faces, fanned from a crossing (on both planes); V's faces are
    // counter-clockwise seen from outside V, so both signed areas come out of one sign.
    let r = crossings[0];
    let (mut area, mut moment) = ([0.0; 2], [DVec3::ZERO; 2]);
    let mut add = |j: usize, x: DVec3, y: DVec3| {
        let s = 0.5 * (x - r).cross(y - r).dot(n[j]);
        area[j] += s;
        moment[j] += s * (r + x + y);
    };
    for (k, &crossing) in crossing_of[..deg].iter().enumerate() {
        let (ia, ib) = rays(k);
        let (pa, pb) = (exits[ia], exits[ib]);
        match crossing {
            usize::MAX => add(side[ia], pa, pb),
            c => {
                add(side[ia], pa, crossings[c]);
                add(side[ib], crossings[c], pb);
            }
        }
    }
    let sign = if area[0] + area[1] < 0.0 { -1.0 } else { 1.0 };
    let (mut volume, mut weighted, mut svec) = (0.0, DVec3::ZERO, DVec3::ZERO);
    for j in 0..2 {
        if area[j] == 0.0 {
            continue;
        }
        let base = moment[j] / (3.0 * area[j]);
        let aj = sign * area[j];
        let vol = aj * delta[j] / 3.0;
        volume += vol;
        weighted += vol * (apex + 0.75 * (base - apex));
        svec += aj * n[j];
    }
    let slen = svec.length();
    if volume.is_nan() || slen.is_nan() || volume <= 0.0 || slen <= 0.0 {
        return None;
    }
    let normal = svec / slen;
    let (mut dlo, mut dhi) = (normal.dot(apex), normal.dot(apex));
    for x in exits[..around.len()].iter().chain(&crossings) {
        let d = normal.dot(*x);
        dlo = dlo.min(d);
        dhi = dhi.max(d);
    }
    Some(Overlap {
        volume,
        centroid: weighted / volume,
        normal,
        depth: dhi - dlo,
        area: slen,
    })
}

/// The vertex-edge contact behind a general overlap whose boundary pieces lie on `f_faces` of
/// F and `v_faces` of V, if it is one: two faces of F that share an edge, and every face of V
/// around one of its vertices.
pub fn find_vertex_edge(
    f: &Polyhedron,
    v: &Polyhedron,
    f_faces: &[u32],
    v_faces: &[u32],
) -> Option<VertexEdge> {
    let &[f1, f2] = f_faces else {
        return None;
    };
    let (&first, rest) = v_faces.split_first()?;
    let vertex = v.faces()[first as usize]
        .into_iter()
        .find(|x| rest.iter().all(|&g| v.faces()[g as usize].contains(x)))?;
    if v.vertex_faces(vertex).len() != v_faces.len() {
        return None;
    }
    VertexEdge::new(f, [f1, f2], vertex)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::overlap_block_block::{OverlapScratch, SlabOutcome, overlap_block_block};
    use crate::geometry::testing::{
        agrees_with_general, assert_same_overlap, general_overlap, random_block, random_rotation,
    };
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A random edge of A, a point on it, and B's deepest vertex along the edge's mean inward
    /// normal pushed in from there by 1e-6 to 1e-2 of the radius, with a sideways offset:
    /// wherever the closed form accepts the pair it must give the general method's overlap,
    /// and the general method must see the pieces the closed form assumes (two faces of A, all
    /// the faces of B around the vertex).
    #[test]
    fn closed_form_equals_the_general_overlap_where_it_applies() {
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        let r = 1e-3;
        let mut scratch = OverlapScratch::new();
        let (mut tried, mut accepted, mut shallow, mut shallow_accepted) = (0, 0, 0, 0);
        let (mut scanned, mut refused) = (0, 0);
        for k in 0..600u64 {
            let a = random_block(k, 47, r);
            let b = random_block(k + 2000, 47, r);
            let f1 = rng.random_range(0..a.faces().len()) as u32;
            let t1 = a.faces()[f1 as usize];
            let i = rng.random_range(0..3);
            let (p, q) = (t1[i], t1[(i + 1) % 3]);
            let f2 = (0..a.faces().len() as u32)
                .find(|&g| {
                    g != f1
                        && a.faces()[g as usize].contains(&p)
                        && a.faces()[g as usize].contains(&q)
                })
                .unwrap();
            let (n1, n2) = (a.normals()[f1 as usize], a.normals()[f2 as usize]);
            let m = (n1 + n2).normalize();
            let (xp, xq) = (a.vertices()[p as usize], a.vertices()[q as usize]);
            let on_edge = xp + rng.random_range(0.2..0.8) * (xq - xp);
            let rot = glam::DMat3::from_quat(random_rotation(&mut rng));
            let vertex = b.support_scan(rot.transpose() * -m);
            let depth = r * 10f64.powf(rng.random_range(-6.0..-2.0));
            // Off the bisecting plane by up to a third of the depth, toward either face.
            let side = (n1 - n2).normalize() * depth * rng.random_range(-0.3..0.3);
            let pos = on_edge - depth * m + side - rot * b.vertices()[vertex as usize];
            let rel = Pose { rot, pos };
            let ve = VertexEdge::new(&a, [f1, f2], vertex).unwrap();
            tried += 1;
            if depth < 1e-4 * r {
                shallow += 1;
            }
            let Some(fast) = vertex_in_edge(&a, &b, &rel, &ve) else {
                continue;
            };
            accepted += 1;
            if depth < 1e-4 * r {
                shallow_accepted += 1;
            }
            let SlabOutcome::Overlapping(o) =
                overlap_block_block(&a, &b, &rel, m, &mut [0, 0], &mut scratch)
            else {
                panic!("pair {k}: the closed form found an overlap the general method does not");
            };
            assert_same_overlap(&fast, &o, 1e-8, &format!("pair {k}"));
            let (on_a, on_b) = scratch.piece_faces();
            assert_eq!(
                find_vertex_edge(&a, &b, on_a, on_b),
                Some(ve),
                "pair {k}: the general method's pieces name this contact"
            );
            // Along the same line, from apart to deep: wherever the closed form still
            // accepts, it must be exact; it must refuse once the features change.
            for scale in [-1.0, 0.3, 3.0, 10.0, 30.0, 100.0] {
                let rel = Pose {
                    rot,
                    pos: pos - (scale - 1.0) * depth * m,
                };
                let (fast, reference) = (
                    vertex_in_edge(&a, &b, &rel, &ve),
                    general_overlap(&a, &b, &rel, m, &mut scratch),
                );
                if agrees_with_general(fast, reference, true, &format!("pair {k} at {scale}")) {
                    scanned += 1;
                } else {
                    refused += 1;
                }
            }
        }
        eprintln!(
            "{accepted} of {tried} accepted, {shallow_accepted} of {shallow} shallow; \
             along the lines {scanned} accepted, {refused} refused"
        );
        assert!(
            refused > 0 && scanned > 0,
            "{scanned} accepted, {refused} refused"
        );
        assert!(
            shallow_accepted * 10 >= shallow * 7,
            "{shallow_accepted} of {shallow} shallow pairs accepted"
        );
        assert!(accepted > 0 && accepted < tried, "{accepted} of {tried}");
    }

    /// Apart, too deep, another vertex of B, or an edge of A far from the vertex: refused.
    #[test]
    fn pairs_that_are_not_a_vertex_in_that_edge_are_refused() {
        let r = 1e-3;
        let a = random_block(5, 47, r);
        let b = random_block(6, 47, r);
        let [p, q, _] = a.faces()[0];
        let f2 = (1..a.faces().len() as u32)
            .find(|&g| a.faces()[g as usize].contains(&p) && a.faces()[g as usize].contains(&q))
            .unwrap();
        let m = (a.normals()[0] + a.normals()[f2 as usize]).normalize();
        let on_edge = 0.5 * (a.vertices()[p as usize] + a.vertices()[q as usize]);
        let vertex = b.support_scan(-m);
        let rel = |depth: f64| Pose {
            rot: glam::DMat3::IDENTITY,
            pos: on_edge - depth * m - b.vertices()[vertex as usize],
        };
        let ve = VertexEdge::new(&a, [0, f2], vertex).unwrap();
        assert!(vertex_in_edge(&a, &b, &rel(1e-7), &ve).is_some());
        assert!(vertex_in_edge(&a, &b, &rel(-1e-7), &ve).is_none());
        assert!(vertex_in_edge(&a, &b, &rel(0.5 * r), &ve).is_none());
        let other = VertexEdge {
            vertex: b.neighbors(vertex)[0],
            ..ve
        };
        assert!(vertex_in_edge(&a, &b, &rel(1e-7), &other).is_none());
        let far = (0..a.faces().len() as u32)
            .find(|&g| a.normals()[g as usize].dot(m) < -0.5)
            .unwrap();
        let g2 = (0..a.faces().len() as u32)
            .find(|&g| {
                let [x, y, _] = a.faces()[far as usize];
                g != far && a.faces()[g as usize].contains(&x) && a.faces()[g as usize].contains(&y)
            })
            .unwrap();
        let wrong = VertexEdge::new(&a, [far, g2], vertex).unwrap();
        assert!(vertex_in_edge(&a, &b, &rel(1e-7), &wrong).is_none());
        // Two faces that share no edge name no contact.
        assert!(VertexEdge::new(&a, [0, far], vertex).is_none());
    }
}

//! The exact overlap of two convex blocks when it is a vertex of one poking through a face of
//! the other: a closed form that replaces the general clipping of
//! [`overlap_block_block`](super::overlap_block_block) for the commonest contact of a settled
//! deposit, at a small fraction of its cost.
//!
//! # When the closed form is exact
//! Let `f` be a triangular face of body F with outward unit normal `n` and plane `n.x = h`,
//! and `v` a vertex of body V at depth `delta = h - n.v > 0` below that plane. If every
//! neighbour of `v` lies above the plane, `v` is the only vertex of V below it (the vertices of
//! a convex polytope below a plane form a connected subgraph), so the part of V below the plane
//! is the pyramid `P = conv(v, p_1 .. p_k)` whose base points `p_i` are where the edges from `v`
//! cross the plane. F lies below its own face plane, so `F ∩ V = F ∩ P`, and that is `P` itself
//! when `P` lies inside F, which holds when
//! * every base point `p_i` and the projection `v + delta n` of the apex lie in the triangle
//!   `f`, and
//! * `delta` is at most the depth `room` below `f` to which the prism under `f` stays inside
//!   F: `room = min (h_g - n_g.x) / (-n_g.n)` over the faces `g` of F facing away from `f`
//!   (`n_g.n < 0`) and the vertices `x` of `f` (faces with `n_g.n >= 0` cannot cut the prism).
//!   Then P's vertices lie in that prism, and so does P (both are convex).
//!
//! Every condition is checked at every use; when one fails the caller runs the general method
//! (as it does for a vertex of more than 16 edges, beyond the closed form's fixed buffers).
//!
//! # The overlap of a pyramid (the conventions of `overlap_block_block`)
//! * normal: the area vector of the boundary part on F's surface (the base, on `f`) points
//!   along `n`, so the normal from F toward V is `n`;
//! * depth: the thickness along the normal, `delta`;
//! * area: the base area; volume `area delta / 3`; centroid `v + 3/4 (c - v)`, `c` the base
//!   centroid.
//!
//! Frames: everything in F's frame; V is posed by `rel` in it. Lengths in m.

use super::overlap_block_block::Overlap;
use super::{Polyhedron, Pose};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A vertex-face contact to try: `face` of F, `vertex` of V, and the depth `room` below the
/// face to which the closed form is exact (module doc; a property of F's shape and the face).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VertexFace {
    pub face: u32,
    pub vertex: u32,
    pub room: f64,
}

/// The depth below face `face` of `f` to which the prism under the face stays inside `f`.
pub fn room_below(f: &Polyhedron, face: u32) -> f64 {
    let n = f.normals()[face as usize];
    let tri = f.faces()[face as usize];
    let mut room = f64::INFINITY;
    for (ng, &hg) in f.normals().iter().zip(f.offsets()) {
        let c = ng.dot(n);
        if c < 0.0 {
            for &x in &tri {
                let gap = hg - ng.dot(f.vertices()[x as usize]);
                room = room.min(gap.max(0.0) / -c);
            }
        }
    }
    room
}

/// Whether `p` (on the plane of the triangle `t` with outward normal `n`) lies in it.
#[inline]
pub(crate) fn in_triangle(t: [DVec3; 3], n: DVec3, p: DVec3) -> bool {
    (0..3).all(|i| {
        let (a, b) = (t[i], t[(i + 1) % 3]);
        (b - a).cross(p - a).dot(n) >= 0.0
    })
}

/// Most edges at one vertex the pyramid takes; a vertex with more goes to the general method.
pub(crate) const MAX_DEGREE: usize = 16;

/// A triangle's in-plane edge normals `n x (b - a)`, for repeated point-in-triangle tests of
/// points on its plane (the same test as [`in_triangle`], three dot products each).
pub(crate) struct TriangleTest {
    corners: [DVec3; 3],
    edge_normals: [DVec3; 3],
}

impl TriangleTest {
    #[inline]
    pub(crate) fn new(t: [DVec3; 3], n: DVec3) -> TriangleTest {
        TriangleTest {
            corners: t,
            edge_normals: [
                n.cross(t[1] - t[0]),
                n.cross(t[2] - t[1]),
                n.cross(t[0] - t[2]),
            ],
        }
    }

    /// `(b - a) x (p - a) . n = (n x (b - a)) . (p - a) >= 0` on every edge.
    #[inline]
    pub(crate) fn contains(&self, p: DVec3) -> bool {
        (0..3).all(|i| self.edge_normals[i].dot(p - self.corners[i]) >= 0.0)
    }
}

/// The overlap of F and V when it is the pyramid of `vf.vertex` of V under `vf.face` of F,
/// in F's frame with V posed by `rel`; `None` when a condition of the module doc fails.
pub fn vertex_in_face(
    f: &Polyhedron,
    v: &Polyhedron,
    rel: &Pose,
    vf: &VertexFace,
) -> Option<Overlap> {
    let n = f.normals()[vf.face as usize];
    let h = f.offsets()[vf.face as usize];
    let apex = rel.apply(v.vertices()[vf.vertex as usize]);
    let delta = h - n.dot(apex);
    if !(delta > 0.0 && delta <= vf.room) {
        return None;
    }
    let tri = TriangleTest::new(f.face_corners(vf.face), n);
    let q = apex + delta * n;
    if !tri.contains(q) {
        return None;
    }
    // Every neighbour above the plane, and where its edge crosses it inside the face; the
    // crossings are kept for the base.
    let (vv, around) = (v.vertices(), v.neighbors(vf.vertex));
    if around.len() > MAX_DEGREE {
        return None;
    }
    let mut crossings = [DVec3::ZERO; MAX_DEGREE];
    for (x, &u) in crossings.iter_mut().zip(around) {
        let pu = rel.apply(vv[u as usize]);
        let above = n.dot(pu) - h;
        if above.is_nan() || above <= 0.0 {
            return None;
        }
        *x = apex + (pu - apex) * (delta / (delta + above));
        if !tri.contains(*x) {
            return None;
        }
    }
    // The base, fanned from q over V's faces around the vertex: face k is (vertex, u_k,
    // u_k+1) (the neighbours' cyclic order, `Polyhedron`) and contributes the triangle
    // (q, p_k, p_k+1); signed areas along n.
    let (mut area, mut moment) = (0.0, DVec3::ZERO);
    let base = &crossings[..around.len()];
    let mut pa = base[base.len() - 1];
    for &pb in base {
        let a = 0.5 * (pa - q).cross(pb - q).dot(n);
        area += a;
        moment += a * (q + pa + pb);
        pa = pb;
    }
    // V's faces are counter-clockwise seen from outside V, here from below the plane, so
    // the signed area comes out negative; the centroid does not depend on the sign.
    if area.is_nan() || area == 0.0 {
        return None;
    }
    let base = moment / (3.0 * area);
    let area = area.abs();
    Some(Overlap {
        volume: area * delta / 3.0,
        centroid: apex + 0.75 * (base - apex),
        normal: n,
        depth: delta,
        area,
    })
}

/// The vertex-face contact behind an overlap with normal `normal` (F's frame, from F toward V),
/// if the normal is that of a face of F around `near` (a vertex of F, the support along the
/// normal) to within 1e-9: the face, and V's deepest vertex along the face normal found from
/// `hint`.
pub fn find_vertex_face(
    f: &Polyhedron,
    v: &Polyhedron,
    rel: &Pose,
    normal: DVec3,
    near: u32,
    hint: u32,
) -> Option<VertexFace> {
    let (mut best, mut face) = (-1.0, u32::MAX);
    for &g in f.vertex_faces(near) {
        let c = f.normals()[g as usize].dot(normal);
        if c > best {
            (best, face) = (c, g);
        }
    }
    if best < 1.0 - 1e-9 {
        return None;
    }
    let n = f.normals()[face as usize];
    let vertex = v.support_from(rel.rot.transpose() * -n, hint);
    Some(VertexFace {
        face,
        vertex,
        room: room_below(f, face),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::overlap_block_block::{OverlapScratch, SlabOutcome, overlap_block_block};
    use crate::geometry::testing::{assert_same_overlap, random_block, random_rotation};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// B's deepest vertex along -n_f of a random face of A, put at a random point of the face
    /// and pushed in by a depth from 1e-6 to 1e-2 of the radius: wherever the closed form
    /// accepts the pair, it must give the general method's overlap; and it must accept most
    /// shallow ones.
    #[test]
    fn closed_form_equals_the_general_overlap_where_it_applies() {
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let r = 1e-3;
        let mut scratch = OverlapScratch::new();
        let (mut tried, mut accepted, mut shallow, mut shallow_accepted) = (0, 0, 0, 0);
        for k in 0..400u64 {
            let a = random_block(k, 47, r);
            let b = random_block(k + 1000, 47, r);
            let face = rng.random_range(0..a.faces().len()) as u32;
            let n = a.normals()[face as usize];
            let t = a.faces()[face as usize].map(|i| a.vertices()[i as usize]);
            let (mut u, mut w): (f64, f64) = (rng.random(), rng.random());
            if u + w > 1.0 {
                (u, w) = (1.0 - u, 1.0 - w);
            }
            let q = t[0] + u * (t[1] - t[0]) + w * (t[2] - t[0]);
            let rot = glam::DMat3::from_quat(random_rotation(&mut rng));
            let vertex = b.support_scan(rot.transpose() * -n);
            let depth = r * 10f64.powf(rng.random_range(-6.0..-2.0));
            let pos = q - depth * n - rot * b.vertices()[vertex as usize];
            let rel = Pose { rot, pos };
            let vf = VertexFace {
                face,
                vertex,
                room: room_below(&a, face),
            };
            tried += 1;
            if depth < 1e-4 * r {
                shallow += 1;
            }
            let Some(fast) = vertex_in_face(&a, &b, &rel, &vf) else {
                continue;
            };
            accepted += 1;
            if depth < 1e-4 * r {
                shallow_accepted += 1;
            }
            let SlabOutcome::Overlapping(o) =
                overlap_block_block(&a, &b, &rel, n, &mut [0, 0], &mut scratch)
            else {
                panic!("pair {k}: the closed form found an overlap the general method does not");
            };
            // The general method's own round-off on these lenses is about 1e-9.
            assert_same_overlap(&fast, &o, 1e-8, &format!("pair {k}"));
            assert!((fast.depth - depth).abs() < 1e-9 * r, "{k}");
        }
        assert!(
            shallow_accepted * 10 >= shallow * 7,
            "{shallow_accepted} of {shallow} shallow pairs accepted"
        );
        assert!(accepted > 0 && accepted < tried, "{accepted} of {tried}");
    }

    /// A wrong vertex, a wrong face or a pair pushed in too deep is refused.
    #[test]
    fn pairs_that_are_not_a_vertex_in_that_face_are_refused() {
        let r = 1e-3;
        let a = random_block(3, 47, r);
        let b = random_block(4, 47, r);
        let face = 0;
        let n = a.normals()[0];
        let t = a.faces()[0].map(|i| a.vertices()[i as usize]);
        let q = (t[0] + t[1] + t[2]) / 3.0;
        let rot = glam::DMat3::IDENTITY;
        let vertex = b.support_scan(-n);
        let rel = |depth: f64| Pose {
            rot,
            pos: q - depth * n - b.vertices()[vertex as usize],
        };
        let vf = VertexFace {
            face,
            vertex,
            room: room_below(&a, face),
        };
        assert!(vertex_in_face(&a, &b, &rel(1e-7), &vf).is_some());
        // Apart, and so deep that the neighbours cross the plane.
        assert!(vertex_in_face(&a, &b, &rel(-1e-7), &vf).is_none());
        assert!(vertex_in_face(&a, &b, &rel(0.5 * r), &vf).is_none());
        // Another vertex of B, which is above the plane.
        let other = VertexFace {
            vertex: b.neighbors(vertex)[0],
            ..vf
        };
        assert!(vertex_in_face(&a, &b, &rel(1e-7), &other).is_none());
        // A face of A the vertex does not sit in.
        let far = (0..a.faces().len() as u32)
            .find(|&g| a.normals()[g as usize].dot(n) < 0.0)
            .unwrap();
        let wrong = VertexFace {
            face: far,
            room: room_below(&a, far),
            ..vf
        };
        assert!(vertex_in_face(&a, &b, &rel(1e-7), &wrong).is_none());
    }
}

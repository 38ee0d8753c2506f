//! Gilbert-Johnson-Keerthi distance between two convex polyhedra (paper Section 2.2).
//!
//! Works on the Minkowski difference `D = A - B` (B posed in A's frame): the bodies overlap iff
//! the origin lies in `D`, and otherwise the point of `D` nearest the origin is the difference
//! of the closest points. Warm-started from a direction (the pair's last separating axis) and
//! from support-vertex hints, which is what makes a query between slowly moving grains cost
//! one or two iterations (Ong & Gilbert 1997, the incremental form the paper cites).

use super::Pose;
use super::support::SupportMap;
use glam::DVec3;

/// Outcome of a GJK query, in A's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GjkResult {
    /// True when the bodies overlap (or touch within round-off).
    pub intersecting: bool,
    /// Distance between the bodies (m); 0 when intersecting.
    pub distance: f64,
    /// Unit direction from A toward B along the closest-point segment (the best separating
    /// axis) when separated; the last search direction when intersecting.
    pub axis: DVec3,
    /// Closest point on A (separated case), A's frame.
    pub point_a: DVec3,
    /// Closest point on B (separated case), A's frame.
    pub point_b: DVec3,
}

#[derive(Clone, Copy, Default)]
struct Vertex {
    w: DVec3,
    a: DVec3,
    b: DVec3,
}

/// Support point of `D = A - B` along `d` (A's frame), updating the hill-climbing hints.
#[inline]
fn support<A: SupportMap, B: SupportMap>(
    a: &A,
    b: &B,
    rel: &Pose,
    d: DVec3,
    hints: &mut [u32; 2],
) -> Vertex {
    let pa = a.support_point(d, &mut hints[0]);
    let db = rel.rot.transpose() * (-d);
    let pb = rel.apply(b.support_point(db, &mut hints[1]));
    Vertex {
        w: pa - pb,
        a: pa,
        b: pb,
    }
}

/// GJK distance query. `dir0` is a guess of the direction from A toward B (any non-zero
/// vector; the previous axis of the pair is best); `hints` are support-vertex hints for A and
/// B, updated in place. `rel_tol` is the relative accuracy of the distance (1e-9 gives the
/// distance essentially to round-off; 1e-3 is enough for a separating axis with margin).
pub fn gjk_distance<A: SupportMap, B: SupportMap>(
    a: &A,
    b: &B,
    rel: &Pose,
    dir0: DVec3,
    hints: &mut [u32; 2],
    rel_tol: f64,
) -> GjkResult {
    let scale =
        (a.enclosing_radius() + b.enclosing_radius() + rel.pos.length()).max(f64::MIN_POSITIVE);
    let tiny2 = (1e-13 * scale) * (1e-13 * scale);
    let d0 = if dir0.length_squared() > 0.0 {
        dir0
    } else {
        DVec3::X
    };
    let mut simplex = [Vertex::default(); 4];
    let mut lambda = [0.0f64; 4];
    simplex[0] = support(a, b, rel, -d0, hints);
    lambda[0] = 1.0;
    let mut n = 1usize;
    let mut v = simplex[0].w;
    for _ in 0..64 {
        let vv = v.length_squared();
        if vv <= tiny2 {
            return intersecting(v, d0);
        }
        let w = support(a, b, rel, -v, hints);
        // Converged: the supporting plane orthogonal to v is as close as v itself.
        if vv - v.dot(w.w) <= rel_tol * rel_tol * vv.max(tiny2) + tiny2
            || simplex[..n].iter().any(|s| s.w == w.w)
        {
            break;
        }
        simplex[n] = w;
        n += 1;
        let inside;
        (n, v, inside) = closest_on_simplex(&mut simplex, &mut lambda, n);
        if inside {
            return intersecting(v, d0);
        }
    }
    let mut pa = DVec3::ZERO;
    let mut pb = DVec3::ZERO;
    for k in 0..n {
        pa += lambda[k] * simplex[k].a;
        pb += lambda[k] * simplex[k].b;
    }
    let dist = v.length();
    GjkResult {
        intersecting: false,
        distance: dist,
        axis: -v / dist,
        point_a: pa,
        point_b: pb,
    }
}

fn intersecting(v: DVec3, d0: DVec3) -> GjkResult {
    let axis = if v.length_squared() > 0.0 { -v } else { d0 };
    GjkResult {
        intersecting: true,
        distance: 0.0,
        axis: axis.normalize(),
        point_a: DVec3::ZERO,
        point_b: DVec3::ZERO,
    }
}

/// Reduces the simplex to the smallest sub-simplex containing its point closest to the origin.
/// Returns the new size, the closest point and whether the origin is enclosed (tetrahedron).
fn closest_on_simplex(
    s: &mut [Vertex; 4],
    lambda: &mut [f64; 4],
    n: usize,
) -> (usize, DVec3, bool) {
    match n {
        2 => {
            let (v, k) = closest_segment(s, lambda, 0, 1);
            (k, v, false)
        }
        3 => {
            let (v, k) = closest_triangle(s, lambda, [0, 1, 2]);
            (k, v, false)
        }
        4 => closest_tetra(s, lambda),
        _ => (1, s[0].w, false),
    }
}

fn closest_segment(
    s: &mut [Vertex; 4],
    lambda: &mut [f64; 4],
    i: usize,
    j: usize,
) -> (DVec3, usize) {
    let (a, b) = (s[i].w, s[j].w);
    let ab = b - a;
    let t = -a.dot(ab);
    let l2 = ab.length_squared();
    let (si, sj) = (s[i], s[j]);
    if t <= 0.0 || l2 <= 0.0 {
        s[0] = si;
        lambda[0] = 1.0;
        (a, 1)
    } else if t >= l2 {
        s[0] = sj;
        lambda[0] = 1.0;
        (b, 1)
    } else {
        let t = t / l2;
        s[0] = si;
        s[1] = sj;
        lambda[0] = 1.0 - t;
        lambda[1] = t;
        (a + t * ab, 2)
    }
}

/// Closest point of triangle `idx` to the origin (Ericson, Real-Time Collision Detection 5.1.5).
fn closest_triangle(s: &mut [Vertex; 4], lambda: &mut [f64; 4], idx: [usize; 3]) -> (DVec3, usize) {
    let (va, vb, vc) = (s[idx[0]], s[idx[1]], s[idx[2]]);
    let (a, b, c) = (va.w, vb.w, vc.w);
    let ab = b - a;
    let ac = c - a;
    let ap = -a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    let set1 = |s: &mut [Vertex; 4], lambda: &mut [f64; 4], v: Vertex| {
        s[0] = v;
        lambda[0] = 1.0;
    };
    if d1 <= 0.0 && d2 <= 0.0 {
        set1(s, lambda, va);
        return (a, 1);
    }
    let bp = -b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        set1(s, lambda, vb);
        return (b, 1);
    }
    let vc_ = d1 * d4 - d3 * d2;
    if vc_ <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let t = d1 / (d1 - d3);
        s[0] = va;
        s[1] = vb;
        lambda[0] = 1.0 - t;
        lambda[1] = t;
        return (a + t * ab, 2);
    }
    let cp = -c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        set1(s, lambda, vc);
        return (c, 1);
    }
    let vb_ = d5 * d2 - d1 * d6;
    if vb_ <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let t = d2 / (d2 - d6);
        s[0] = va;
        s[1] = vc;
        lambda[0] = 1.0 - t;
        lambda[1] = t;
        return (a + t * ac, 2);
    }
    let va_ = d3 * d6 - d5 * d4;
    if va_ <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        s[0] = vb;
        s[1] = vc;
        lambda[0] = 1.0 - t;
        lambda[1] = t;
        return (b + t * (c - b), 2);
    }
    let denom = 1.0 / (va_ + vb_ + vc_);
    let v = vb_ * denom;
    let w = vc_ * denom;
    s[0] = va;
    s[1] = vb;
    s[2] = vc;
    lambda[0] = 1.0 - v - w;
    lambda[1] = v;
    lambda[2] = w;
    (a + ab * v + ac * w, 3)
}

/// A face's answer in the tetrahedron case: squared distance, reduced simplex, weights, size,
/// closest point.
type Candidate = (f64, [Vertex; 4], [f64; 4], usize, DVec3);

fn closest_tetra(s: &mut [Vertex; 4], lambda: &mut [f64; 4]) -> (usize, DVec3, bool) {
    let orig = *s;
    let (a, b, c, d) = (orig[0].w, orig[1].w, orig[2].w, orig[3].w);
    let vol = (b - a).dot((c - a).cross(d - a));
    let size = (b - a).length().max((c - a).length()).max((d - a).length());
    // A flat tetrahedron encloses nothing: its closest point is on one of its faces.
    let degenerate = vol.abs() <= 1e-12 * size * size * size;
    let faces = [[0, 1, 2, 3], [0, 1, 3, 2], [0, 2, 3, 1], [1, 2, 3, 0]];
    let mut best: Option<Candidate> = None;
    for f in faces {
        let (a, b, c, d) = (orig[f[0]].w, orig[f[1]].w, orig[f[2]].w, orig[f[3]].w);
        let nrm = (b - a).cross(c - a);
        // Does the face plane separate the origin from the opposite vertex?
        let so = -a.dot(nrm);
        let sd = (d - a).dot(nrm);
        if degenerate || so * sd < 0.0 {
            let mut ss = orig;
            let mut ll = [0.0; 4];
            let (v, k) = closest_triangle(&mut ss, &mut ll, [f[0], f[1], f[2]]);
            let dist = v.length_squared();
            if best.as_ref().is_none_or(|b| dist < b.0) {
                best = Some((dist, ss, ll, k, v));
            }
        }
    }
    match best {
        None => (4, DVec3::ZERO, true),
        Some((_, ss, ll, k, v)) => {
            *s = ss;
            *lambda = ll;
            (k, v, false)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::testing::{cuboid, random_block, random_rotation, random_unit};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn distance_between_boxes_is_exact() {
        let a = cuboid(DVec3::splat(0.5));
        let b = cuboid(DVec3::splat(0.5));
        let rel = Pose {
            rot: glam::DMat3::IDENTITY,
            pos: DVec3::new(1.7, 0.2, -0.1),
        };
        let mut h = [0, 0];
        let r = gjk_distance(&a, &b, &rel, DVec3::X, &mut h, 1e-12);
        assert!(!r.intersecting);
        assert!((r.distance - 0.7).abs() < 1e-12, "{}", r.distance);
        assert!((r.axis - DVec3::X).length() < 1e-9);
        let rel = Pose {
            pos: DVec3::new(0.9, 0.2, -0.1),
            ..rel
        };
        assert!(gjk_distance(&a, &b, &rel, DVec3::X, &mut h, 1e-12).intersecting);
    }

    #[test]
    fn distance_matches_brute_force_closest_points_for_random_blocks() {
        // The reference: minimum over all vertex of B / face of A pairs and the reverse, plus
        // edge-edge pairs, of exact point-triangle and segment-segment distances.
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        for s in 0..200 {
            let a = random_block(s, 20, 1.0);
            let b = random_block(s + 1000, 20, 1.0);
            let dir = random_unit(&mut rng);
            let rel = Pose::new(
                random_rotation(&mut rng),
                dir * (2.05 + rng.random::<f64>()),
            );
            let mut h = [0, 0];
            let r = gjk_distance(&a, &b, &rel, DVec3::X, &mut h, 1e-12);
            assert!(!r.intersecting);
            // The closest points lie on the bodies and realise the distance.
            assert!(((r.point_b - r.point_a).length() - r.distance).abs() < 1e-9);
            let exact = crate::geometry::testing::brute_distance(&a, &b, &rel);
            assert!(
                (r.distance - exact).abs() < 1e-9 * exact.max(1.0),
                "pair {s}: gjk {} brute {exact}",
                r.distance
            );
        }
    }
}

//! Shapes for tests and benchmarks: simple seeded blocks that do not depend on the grain
//! generator, so geometry tests stand on their own.

use super::Polyhedron;
use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The hull of `n` lightly jittered Fibonacci-lattice points on a sphere of radius `radius`
/// (m), stretched by up to 10 % along random axes: a near-spherical block, seeded.
pub fn random_block(seed: u64, n: usize, radius: f64) -> Polyhedron {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let stretch = DVec3::new(
        1.0 + 0.1 * rng.random::<f64>(),
        1.0 + 0.1 * rng.random::<f64>(),
        1.0 - 0.1 * rng.random::<f64>(),
    );
    let pts: Vec<DVec3> = (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as f64 + 0.3 * (rng.random::<f64>() - 0.5);
            let z = z + 0.05 * (rng.random::<f64>() - 0.5);
            DVec3::new(r * phi.cos(), r * phi.sin(), z).normalize() * stretch * radius
        })
        .collect();
    Polyhedron::convex_hull(&pts).expect("a jittered lattice spans a volume")
}

/// An axis-aligned box with half extents `h` (m), centred on the origin.
pub fn cuboid(h: DVec3) -> Polyhedron {
    let mut pts = Vec::with_capacity(8);
    for i in 0..8 {
        pts.push(DVec3::new(
            if i & 1 == 0 { -h.x } else { h.x },
            if i & 2 == 0 { -h.y } else { h.y },
            if i & 4 == 0 { -h.z } else { h.z },
        ));
    }
    Polyhedron::convex_hull(&pts).expect("a box spans a volume")
}

/// A random unit quaternion, uniform on SO(3).
pub fn random_rotation(rng: &mut ChaCha8Rng) -> glam::DQuat {
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    glam::DQuat::from_xyzw(
        (1.0 - u1).sqrt() * (tau * u2).sin(),
        (1.0 - u1).sqrt() * (tau * u2).cos(),
        u1.sqrt() * (tau * u3).sin(),
        u1.sqrt() * (tau * u3).cos(),
    )
}

/// A random unit vector, uniform on the sphere.
pub fn random_unit(rng: &mut ChaCha8Rng) -> DVec3 {
    let z: f64 = 2.0 * rng.random::<f64>() - 1.0;
    let phi = std::f64::consts::TAU * rng.random::<f64>();
    let r = (1.0 - z * z).sqrt();
    DVec3::new(r * phi.cos(), r * phi.sin(), z)
}

fn point_triangle_distance(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    // Clamp the projection into the triangle via its barycentric regions.
    let n = (b - a).cross(c - a);
    let inside = |x: DVec3, y: DVec3| (y - x).cross(p - x).dot(n) >= 0.0;
    if inside(a, b) && inside(b, c) && inside(c, a) {
        return (p - a).dot(n).abs() / n.length();
    }
    segment_point(p, a, b)
        .min(segment_point(p, b, c))
        .min(segment_point(p, c, a))
}

fn segment_point(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
    (a + t * ab - p).length()
}

fn segment_segment(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> f64 {
    // Dense sampling would not be exact; minimise the convex quadratic on the unit square:
    // the minimum is interior (solve 2x2) or on an edge (point-segment).
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let (a, e, b) = (d1.dot(d1), d2.dot(d2), d1.dot(d2));
    let (c, f) = (d1.dot(r), d2.dot(r));
    let den = a * e - b * b;
    let mut best = segment_point(p1, p2, q2)
        .min(segment_point(q1, p2, q2))
        .min(segment_point(p2, p1, q1))
        .min(segment_point(q2, p1, q1));
    if den > 1e-14 * a * e {
        let s = (b * f - c * e) / den;
        let t = (a * f - b * c) / den;
        if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) {
            best = best.min((p1 + s * d1 - p2 - t * d2).length());
        }
    }
    best
}

/// Exact distance between two disjoint polyhedra (B posed by `rel` in A's frame) by checking
/// every vertex-face and edge-edge feature pair: the brute-force reference for GJK.
pub fn brute_distance(a: &Polyhedron, b: &Polyhedron, rel: &super::Pose) -> f64 {
    let bv: Vec<DVec3> = b.vertices().iter().map(|v| rel.apply(*v)).collect();
    let av = a.vertices();
    let mut best = f64::INFINITY;
    for f in a.faces() {
        for p in &bv {
            best = best.min(point_triangle_distance(
                *p,
                av[f[0] as usize],
                av[f[1] as usize],
                av[f[2] as usize],
            ));
        }
    }
    for f in b.faces() {
        for p in av {
            best = best.min(point_triangle_distance(
                *p,
                bv[f[0] as usize],
                bv[f[1] as usize],
                bv[f[2] as usize],
            ));
        }
    }
    let edges = |p: &Polyhedron| {
        let mut e = Vec::new();
        for f in p.faces() {
            for k in 0..3 {
                let (x, y) = (f[k], f[(k + 1) % 3]);
                if x < y {
                    e.push((x as usize, y as usize));
                }
            }
        }
        e
    };
    for (i, j) in edges(a) {
        for (k, l) in edges(b) {
            best = best.min(segment_segment(av[i], av[j], bv[k], bv[l]));
        }
    }
    best
}

/// Exact intersection of two polyhedra (B posed by `rel` in A's frame) by vertex enumeration:
/// every triple of face planes is intersected, the points inside all half-spaces kept, and
/// each plane's points ordered into a polygon. Independent of the clipping code; `O(F^4)`.
/// Returns `(volume, centroid, area vector of the boundary part on A)`, or `None` if empty.
pub fn brute_overlap(
    a: &Polyhedron,
    b: &Polyhedron,
    rel: &super::Pose,
) -> Option<(f64, DVec3, DVec3)> {
    let mut planes: Vec<(DVec3, f64, bool)> = Vec::new();
    let mut push = |n: DVec3, d: f64, on_a: bool| {
        if !planes
            .iter()
            .any(|(m, e, _)| (*m - n).length() < 1e-12 && (e - d).abs() < 1e-15)
        {
            planes.push((n, d, on_a));
        }
    };
    for (n, d) in a.normals().iter().zip(a.offsets()) {
        push(*n, *d, true);
    }
    for (n, d) in b.normals().iter().zip(b.offsets()) {
        let m = rel.rot * *n;
        push(m, d + m.dot(rel.pos), false);
    }
    let scale = a.bounding_radius();
    let eps = 1e-13 * scale;
    let mut pts: Vec<DVec3> = Vec::new();
    let np = planes.len();
    for i in 0..np {
        for j in i + 1..np {
            let cij = planes[i].0.cross(planes[j].0);
            if cij.length_squared() < 1e-20 {
                continue;
            }
            for k in j + 1..np {
                let (n1, d1, _) = planes[i];
                let (n2, d2, _) = planes[j];
                let (n3, d3, _) = planes[k];
                let det = n1.dot(n2.cross(n3));
                if det.abs() < 1e-10 {
                    continue;
                }
                let x = (d1 * n2.cross(n3) + d2 * n3.cross(n1) + d3 * n1.cross(n2)) / det;
                if planes.iter().all(|(n, d, _)| n.dot(x) <= d + eps)
                    && !pts.iter().any(|p| (*p - x).length() < 10.0 * eps)
                {
                    pts.push(x);
                }
            }
        }
    }
    if pts.len() < 4 {
        return None;
    }
    let o = pts.iter().copied().sum::<DVec3>() / pts.len() as f64;
    let (mut vol6, mut mom, mut area_a) = (0.0, DVec3::ZERO, DVec3::ZERO);
    for (n, d, on_a) in &planes {
        let mut on: Vec<DVec3> = pts
            .iter()
            .copied()
            .filter(|p| (n.dot(*p) - d).abs() < 10.0 * eps)
            .collect();
        if on.len() < 3 {
            continue;
        }
        let c = on.iter().copied().sum::<DVec3>() / on.len() as f64;
        let u = (on[0] - c).normalize();
        let w = n.cross(u);
        on.sort_by(|p, q| {
            let ap = (*p - c).dot(w).atan2((*p - c).dot(u));
            let aq = (*q - c).dot(w).atan2((*q - c).dot(u));
            ap.total_cmp(&aq)
        });
        let mut av = DVec3::ZERO;
        for k in 1..on.len() - 1 {
            let (p0, p1, p2) = (on[0] - o, on[k] - o, on[k + 1] - o);
            let v6 = p0.dot(p1.cross(p2));
            vol6 += v6;
            mom += v6 * (p0 + p1 + p2);
            av += 0.5 * (p1 - p0).cross(p2 - p0);
        }
        if *on_a {
            area_a += av;
        }
    }
    if vol6 <= 0.0 {
        return None;
    }
    Some((vol6 / 6.0, o + mom / (4.0 * vol6), area_a))
}

/// Separating-axis reference for overlap with positive volume: tests every face normal of
/// both bodies and every cross product of an edge of A with an edge of B. Returns the largest
/// separation found (positive: disjoint; negative: overlapping by at least that much along
/// every tested axis).
pub fn sat_separation(a: &Polyhedron, b: &Polyhedron, rel: &super::Pose) -> f64 {
    let bv: Vec<DVec3> = b.vertices().iter().map(|v| rel.apply(*v)).collect();
    let av = a.vertices();
    let sep = |axis: DVec3| -> f64 {
        let l = axis.length();
        if l < 1e-12 {
            return f64::NEG_INFINITY;
        }
        let ax = axis / l;
        let (mut amin, mut amax) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in av {
            let h = ax.dot(*v);
            amin = amin.min(h);
            amax = amax.max(h);
        }
        let (mut bmin, mut bmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in &bv {
            let h = ax.dot(*v);
            bmin = bmin.min(h);
            bmax = bmax.max(h);
        }
        (bmin - amax).max(amin - bmax)
    };
    let mut best = f64::NEG_INFINITY;
    for n in a.normals() {
        best = best.max(sep(*n));
    }
    for n in b.normals() {
        best = best.max(sep(rel.rot * *n));
    }
    let edges = |p: &Polyhedron, verts: &[DVec3]| {
        let mut e = Vec::new();
        for f in p.faces() {
            for k in 0..3 {
                let (x, y) = (f[k], f[(k + 1) % 3]);
                if x < y {
                    e.push(verts[y as usize] - verts[x as usize]);
                }
            }
        }
        e
    };
    let ea = edges(a, av);
    let eb = edges(b, &bv);
    for x in &ea {
        for y in &eb {
            best = best.max(sep(x.cross(*y)));
        }
    }
    best
}

/// B, turned by `rot`, brought against A along the unit `u` until they just touch (60
/// bisections on the general method), then pushed `depth` (m) further: B's pose in A's frame.
pub fn pushed_into_contact(
    a: &Polyhedron,
    b: &Polyhedron,
    rot: glam::DMat3,
    u: DVec3,
    depth: f64,
    scratch: &mut super::overlap_block_block::OverlapScratch,
) -> super::Pose {
    use super::overlap_block_block::{SlabOutcome, overlap_block_block};
    let mut overlaps = |dist: f64| {
        let rel = super::Pose { rot, pos: u * dist };
        matches!(
            overlap_block_block(a, b, &rel, u, &mut [0, 0], scratch),
            SlabOutcome::Overlapping(_)
        )
    };
    let (mut lo, mut hi) = (0.0, 2.0 * (a.bounding_radius() + b.bounding_radius()));
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if overlaps(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    super::Pose {
        rot,
        pos: u * (hi - depth),
    }
}

/// The general method's overlap of A and B (posed by `rel`), from a slab along `axis`.
pub fn general_overlap(
    a: &Polyhedron,
    b: &Polyhedron,
    rel: &super::Pose,
    axis: DVec3,
    scratch: &mut super::overlap_block_block::OverlapScratch,
) -> Option<super::overlap_block_block::Overlap> {
    use super::overlap_block_block::{SlabOutcome, overlap_block_block};
    match overlap_block_block(a, b, rel, axis, &mut [0, 0], scratch) {
        SlabOutcome::Overlapping(o) => Some(o),
        _ => None,
    }
}

/// Checks a fast answer `got` against the general method's `want` at one pose: equal to 1e-8
/// when both overlap, and never an overlap where there is none. A closed form may refuse
/// (`may_refuse`) where the general method finds one; the cached narrow phase may not.
/// Returns whether `got` found an overlap.
pub fn agrees_with_general(
    got: Option<super::overlap_block_block::Overlap>,
    want: Option<super::overlap_block_block::Overlap>,
    may_refuse: bool,
    what: &str,
) -> bool {
    match (got, want) {
        (Some(x), Some(y)) => {
            assert_same_overlap(&x, &y, 1e-8, what);
            true
        }
        (Some(x), None) => panic!("{what}: {x:?} where the general method finds no overlap"),
        (None, Some(y)) => {
            assert!(
                may_refuse,
                "{what}: no overlap where the general method finds {y:?}"
            );
            false
        }
        (None, None) => false,
    }
}

/// Asserts that overlap `got` is `want` to the relative tolerance `tol`: volume, area, depth,
/// the normal, and the centroid relative to the lens size; `what` names the case.
pub fn assert_same_overlap(
    got: &super::overlap_block_block::Overlap,
    want: &super::overlap_block_block::Overlap,
    tol: f64,
    what: &str,
) {
    let rel_err = |x: f64, y: f64| (x - y).abs() / y.abs();
    let lens = want.area.sqrt().max(want.depth);
    let ok = rel_err(got.volume, want.volume) < tol
        && rel_err(got.area, want.area) < tol
        && rel_err(got.depth, want.depth) < tol
        && (got.normal - want.normal).length() < tol
        && (got.centroid - want.centroid).length() < tol * lens;
    assert!(ok, "{what}: {got:?} against {want:?}");
}

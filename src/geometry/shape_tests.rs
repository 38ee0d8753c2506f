//! Tests of the block generator: 1,000 blocks per target against independent measurements.

use super::*;

const MM: f64 = 1e-3;

/// Volume and area measured without the tetrahedral decomposition of `MassProperties`: the body
/// is star-shaped about its centroid, so V = sum over faces of A_f h_f / 3 with h_f the face
/// plane's distance from the centroid, and A_f from Heron's formula on the edge lengths.
fn independent_volume_area(p: &Polyhedron) -> (f64, f64) {
    let c = p.centroid();
    let (mut vol, mut area) = (0.0, 0.0);
    for (f, n) in p.faces().iter().zip(p.normals()) {
        let [a, b, cc] = f.map(|i| p.vertices()[i as usize]);
        let (x, y, z) = ((b - a).length(), (cc - b).length(), (a - cc).length());
        let s = 0.5 * (x + y + z);
        let af = (s * (s - x) * (s - y) * (s - z)).max(0.0).sqrt();
        area += af;
        vol += af * n.dot(a - c) / 3.0;
    }
    (vol, area)
}

/// Generates 1,000 grains of `target` from the paper's gradation and checks each one.
fn thousand(target: f64) -> (f64, f64, f64) {
    let g = BlockGenerator::new(target).unwrap();
    let grad = Gradation::uniform(1.5 * MM, 2.5 * MM).unwrap();
    let seed = 2026;
    let (mut verts, mut worst, mut mean_s) = (0usize, 0.0f64, 0.0);
    let count = 1000;
    for k in 0..count {
        let b = g.grain(&grad, seed, k).unwrap();
        // The requested diameter: the first draw of the grain's own stream.
        let d = grad.sample(&mut grain_rng(seed, k));
        let (vol, area) = independent_volume_area(&b);
        let d_eq = (6.0 * vol / std::f64::consts::PI).cbrt();
        let psi = std::f64::consts::PI.cbrt() * (6.0 * vol).powf(2.0 / 3.0) / area;
        assert!(
            (d_eq - d).abs() <= 1e-12 * d,
            "grain {k}: d_eq {d_eq:e} vs {d:e}"
        );
        assert!((b.equivalent_diameter() - d).abs() <= 1e-12 * d);
        assert!((1.5 * MM..=2.5 * MM).contains(&b.equivalent_diameter()));
        assert!((psi - b.sphericity()).abs() < 1e-12);
        assert!(
            (psi - target).abs() <= SPHERICITY_TOLERANCE,
            "grain {k}: sphericity {psi} for target {target}"
        );
        worst = worst.max((psi - target).abs());
        mean_s += psi / count as f64;
        verts += b.vertices().len();
        // Stored in its principal frame: centroid at the origin, diagonal inertia, ascending.
        assert!(b.centroid().length() < 1e-12 * d);
        let i = b.inertia();
        let scale = b.principal_moments().z;
        assert!(i.x_axis.y.abs() < 1e-12 * scale);
        assert!(i.x_axis.z.abs() < 1e-12 * scale);
        assert!(i.y_axis.z.abs() < 1e-12 * scale);
        assert!(i.x_axis.x <= i.y_axis.y * (1.0 + 1e-12));
        assert!(i.y_axis.y <= i.z_axis.z * (1.0 + 1e-12));
        // Convex: every vertex on or below every face plane.
        for (n, off) in b.normals().iter().zip(b.offsets()) {
            for v in b.vertices() {
                assert!(n.dot(*v) - off <= 1e-12 * d);
            }
        }
        assert!(b.bounding_radius() >= 0.5 * d && b.bounding_radius() < d);
    }
    (verts as f64 / count as f64, worst, mean_s)
}

#[test]
fn thousand_blocks_at_the_papers_sphericity() {
    let (verts, worst, mean) = thousand(0.98);
    println!(
        "target 0.98: mean vertex count {verts}, worst |sphericity - target| {worst:e}, mean sphericity {mean}"
    );
    assert!(
        worst <= AIM * (1.0 + 1e-9),
        "the bisection stops within AIM"
    );
    // PERFORMANCE.md: evenly spread points reach 0.98 with about 40-50 vertices.
    assert!((40.0..=50.0).contains(&verts), "mean vertex count {verts}");
}

#[test]
fn thousand_blocks_at_a_lower_sphericity() {
    let (verts, worst, mean) = thousand(0.90);
    println!(
        "target 0.90: mean vertex count {verts}, worst |sphericity - target| {worst:e}, mean sphericity {mean}"
    );
    assert!(worst <= AIM * (1.0 + 1e-9));
}

#[test]
fn grains_are_reproducible_and_independent_of_order() {
    let g = BlockGenerator::new(0.98).unwrap();
    let grad = Gradation::uniform(1.5 * MM, 2.5 * MM).unwrap();
    let late: Vec<Polyhedron> = (0..8).map(|k| g.grain(&grad, 9, k).unwrap()).collect();
    // Grain 5 alone, made first, is the same block.
    assert_eq!(g.grain(&grad, 9, 5).unwrap(), late[5]);
    assert_ne!(late[4], late[5]);
    assert_ne!(g.grain(&grad, 10, 5).unwrap(), late[5]);
    // A fresh generator for the same target makes the same grains.
    let g2 = BlockGenerator::new(0.98).unwrap();
    assert_eq!(g2.grain(&grad, 9, 3).unwrap(), late[3]);
    // In parallel, the same grains in the same order.
    assert_eq!(g.grains(&grad, 9, 8).unwrap(), late);
}

#[test]
fn generated_shapes_vary() {
    // The random stretch must make blocks differ in elongation, not only in orientation.
    let g = BlockGenerator::new(0.98).unwrap();
    let mut rng = grain_rng(1, 0);
    let ratios: Vec<f64> = (0..50)
        .map(|_| {
            let m = g.generate(2.0 * MM, &mut rng).unwrap().principal_moments();
            m.z / m.x
        })
        .collect();
    let (lo, hi) = ratios
        .iter()
        .fold((f64::MAX, 0.0f64), |(l, h), &r| (l.min(r), h.max(r)));
    println!("moment ratio I3/I1 at 0.98: {lo} to {hi}");
    assert!(hi - lo > 0.02, "ratios {lo}..{hi}");
}

#[test]
fn bad_requests_get_the_right_error() {
    for s in [0.0, -0.5, 1.0001, f64::NAN, f64::INFINITY] {
        let e = BlockGenerator::new(s).unwrap_err();
        assert!(matches!(e, ShapeError::Sphericity { .. }), "{s}: {e}");
        assert!(e.to_string().contains("(0, 1]"));
    }
    for s in [0.3, MIN_SPHERICITY - 1e-9, 0.99999, 1.0] {
        let e = BlockGenerator::new(s).unwrap_err();
        assert!(matches!(e, ShapeError::Unreachable { .. }), "{s}: {e}");
    }
    let g = BlockGenerator::new(MIN_SPHERICITY).unwrap();
    let b = g.generate(1e-3, &mut grain_rng(0, 0)).unwrap();
    assert!((b.sphericity() - MIN_SPHERICITY).abs() <= AIM);
    for d in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let e = g.generate(d, &mut grain_rng(0, 0)).unwrap_err();
        assert!(matches!(e, ShapeError::Diameter { .. }), "{d}: {e}");
    }
}

#[test]
fn targets_across_the_range_are_met() {
    let grad = Gradation::uniform(1.5 * MM, 2.5 * MM).unwrap();
    for target in [MIN_SPHERICITY, 0.7, 0.8, 0.85, 0.95, 0.99, 0.995] {
        let g = BlockGenerator::new(target).unwrap();
        for k in 0..100 {
            let b = g.grain(&grad, 77, k).unwrap();
            assert!(
                (b.sphericity() - target).abs() <= AIM * (1.0 + 1e-9),
                "target {target}, grain {k}: {}",
                b.sphericity()
            );
        }
        println!("target {target}: {} points", g.points());
    }
}

#[test]
fn near_spherical_targets_still_give_distinct_random_blocks() {
    let target = 0.999;
    let g = BlockGenerator::new(target).unwrap();
    let grad = Gradation::uniform(1.5 * MM, 2.5 * MM).unwrap();
    let blocks = g.grains(&grad, 3, 10).unwrap();
    for b in &blocks {
        assert!((b.sphericity() - target).abs() <= AIM);
    }
    // Same size, different shape: not copies of the bare lattice.
    let mut rng = grain_rng(3, 0);
    let x = g.generate(2.0 * MM, &mut rng).unwrap();
    let y = g.generate(2.0 * MM, &mut rng).unwrap();
    assert_ne!(x.principal_moments(), y.principal_moments());
    println!("target {target}: {} points", g.points());
}

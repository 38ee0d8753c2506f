//! Contact geometry of convex blocks against brute-force references.
//!
//! * Detection (GJK) against the separating-axis theorem on 10,000 random pairs, a tenth of
//!   them placed within 1e-6 of touching.
//! * Overlap volume and centroid against vertex enumeration of the half-space intersection,
//!   for random pairs and for face-face, edge-face and vertex-face contacts at depths from
//!   1e-5 to 1e-2 of the grain diameter; the depth against the constructed penetration.

use glam::{DQuat, DVec3};
use quicksand::geometry::Polyhedron;
use quicksand::geometry::Pose;
use quicksand::geometry::gjk::gjk_distance;
use quicksand::geometry::overlap_block_block::{OverlapScratch, SlabOutcome, overlap_block_block};
use quicksand::geometry::testing::{
    brute_overlap, random_block, random_rotation, random_unit, sat_separation,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const R: f64 = 1.0e-3;

/// Centre distance along `u` at which the supports of A and B (rotated by `q`) just meet.
fn support_contact_distance(a: &Polyhedron, b: &Polyhedron, q: DQuat, u: DVec3) -> f64 {
    let ha = u.dot(a.vertices()[a.support_scan(u) as usize]);
    let ub = q.inverse() * (-u);
    let hb = ub.dot(b.vertices()[b.support_scan(ub) as usize]);
    ha + hb
}

/// The centre distance along `u` at which A and B just touch, by bisection on the
/// separating-axis reference.
fn touching_distance(a: &Polyhedron, b: &Polyhedron, q: DQuat, u: DVec3) -> f64 {
    let mut hi = support_contact_distance(a, b, q, u) + 1e-9;
    let mut lo = 0.0;
    for _ in 0..45 {
        let mid = 0.5 * (lo + hi);
        if sat_separation(a, b, &Pose::new(q, u * mid)) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn gjk_detection_agrees_with_separating_axis_test_on_10000_pairs() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let shapes: Vec<Polyhedron> = (0..40)
        .map(|s| random_block(s, 14 + (s as usize % 3) * 6, R))
        .collect();
    let mut disagreements = 0;
    let (mut n_touch, mut n_near) = (0, 0);
    for k in 0..10_000 {
        let a = &shapes[rng.random_range(0..shapes.len())];
        let b = &shapes[rng.random_range(0..shapes.len())];
        let q = random_rotation(&mut rng);
        let u = random_unit(&mut rng);
        let (dist, expect_overlap) = if k % 10 == 0 {
            // Near-touching: 1e-6 relative on either side of first contact.
            let t = touching_distance(a, b, q, u);
            n_near += 1;
            let inside = rng.random::<bool>();
            (
                t * if inside { 1.0 - 1e-6 } else { 1.0 + 1e-6 },
                Some(inside),
            )
        } else {
            (rng.random::<f64>() * 2.5 * R, None)
        };
        let rel = Pose::new(q, u * dist);
        let sat = sat_separation(a, b, &rel);
        let reference = sat < 0.0;
        if let Some(e) = expect_overlap {
            assert_eq!(e, reference, "pair {k}: bisection and SAT disagree");
        }
        let mut hints = [0, 0];
        let g = gjk_distance(a, b, &rel, u, &mut hints, 1e-9);
        if g.intersecting != reference {
            disagreements += 1;
            eprintln!("pair {k}: gjk {} sat separation {sat:e}", g.intersecting);
        }
        if !g.intersecting {
            // A reported distance is a true lower bound on the SAT separation's
            // complement: never more than the SAT says, never negative.
            assert!(g.distance >= sat - 1e-12 * R, "pair {k}");
        }
        n_touch += reference as usize;
    }
    eprintln!("10000 pairs: {n_touch} overlapping, {n_near} within 1e-6 of contact");
    assert!(n_touch > 2000 && n_touch < 8000);
    assert_eq!(disagreements, 0);
}

fn check_against_brute(
    a: &Polyhedron,
    b: &Polyhedron,
    rel: &Pose,
    axis: DVec3,
    tol: f64,
) -> Option<f64> {
    let mut s = OverlapScratch::new();
    let mut hints = [0, 0];
    let got = overlap_block_block(a, b, rel, axis, &mut hints, &mut s);
    let reference = brute_overlap(a, b, rel);
    match (got, reference) {
        (SlabOutcome::Overlapping(o), Some((v, c, area_a))) => {
            let ev = (o.volume - v).abs() / v;
            let ec = (o.centroid - c).length() / v.cbrt();
            let n_ref = area_a.normalize();
            assert!(ev < tol, "volume {} vs {v}: rel {ev:e}", o.volume);
            assert!(ec < tol, "centroid {} vs {c}: rel {ec:e}", o.centroid);
            assert!(
                (o.normal - n_ref).length() < tol.sqrt(),
                "normal {} vs {n_ref}",
                o.normal
            );
            Some(ev.max(ec))
        }
        (SlabOutcome::Overlapping(o), None) => {
            panic!(
                "clipping found volume {:e} where vertex enumeration found none",
                o.volume
            )
        }
        (_, Some((v, _, _))) => {
            // Vertex enumeration may see a sliver below its own tolerance.
            assert!(v < 1e-12 * R * R * R, "missed an overlap of volume {v:e}");
            None
        }
        (_, None) => None,
    }
}

#[test]
fn overlap_volume_and_centroid_match_vertex_enumeration_for_random_pairs() {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for k in 0..300 {
        let a = random_block(k, 12 + (k as usize % 2) * 8, R);
        let b = random_block(k + 500, 12 + (k as usize % 3) * 4, R);
        let q = random_rotation(&mut rng);
        let u = random_unit(&mut rng);
        let t = support_contact_distance(&a, &b, q, u) * (1.0 - 0.3 * rng.random::<f64>());
        let rel = Pose::new(q, u * t);
        // The result must not depend on the slab axis: try the centre line and a tilted one.
        for axis in [u, (u + 0.4 * random_unit(&mut rng)).normalize()] {
            if let Some(e) = check_against_brute(&a, &b, &rel, axis, 1e-9) {
                worst = worst.max(e);
                compared += 1;
            }
        }
    }
    eprintln!("{compared} overlaps compared, worst relative error {worst:e}");
    assert!(compared > 300);
}

/// Places B (rotated so that its face `g` faces A along `-u`) with that face's plane at
/// depth `delta` into A's feature at `p` along `u`.
fn place_face_against(b: &Polyhedron, g: usize, u: DVec3, p: DVec3, delta: f64, spin: f64) -> Pose {
    let nb = b.normals()[g];
    let q = DQuat::from_axis_angle(u, spin) * DQuat::from_rotation_arc(nb, -u);
    let fc = {
        let [i, j, k] = b.faces()[g];
        (b.vertices()[i as usize] + b.vertices()[j as usize] + b.vertices()[k as usize]) / 3.0
    };
    // Face centroid of B, rotated, must land at p - u * delta along u, and under p laterally.
    let pos = p - u * delta - q * fc;
    Pose::new(q, pos)
}

/// Face-face, edge-face and vertex-face contact features of `a`: (name, outward direction,
/// feature point).
fn contact_features(a: &Polyhedron) -> [(&'static str, DVec3, DVec3); 3] {
    let centroid = |f: usize| {
        let [i, j, k] = a.faces()[f];
        (a.vertices()[i as usize] + a.vertices()[j as usize] + a.vertices()[k as usize]) / 3.0
    };
    let [i, j, _] = a.faces()[7];
    let adj: Vec<usize> = (0..a.faces().len())
        .filter(|&f| a.faces()[f].contains(&i) && a.faces()[f].contains(&j))
        .collect();
    let edge_dir = (a.normals()[adj[0]] + a.normals()[adj[1]]).normalize();
    let edge_mid = 0.5 * (a.vertices()[i as usize] + a.vertices()[j as usize]);
    let vertex_dir = {
        let n: DVec3 = a
            .vertex_faces(5)
            .iter()
            .map(|&f| a.normals()[f as usize])
            .sum();
        n.normalize()
    };
    [
        ("face-face", a.normals()[3], centroid(3)),
        ("edge-face", edge_dir, edge_mid),
        ("vertex-face", vertex_dir, a.vertices()[5]),
    ]
}

#[test]
fn thin_lenses_face_edge_and_vertex_contacts_at_depths_1e5_to_1e2() {
    let d = 2.0 * R;
    let a = random_block(1, 40, R);
    // B is a large flat-faced block so that its contacting face covers the whole lens.
    let b = quicksand::geometry::testing::cuboid(DVec3::new(1.5 * R, 1.5 * R, 0.8 * R));
    let top_face_b = (0..b.faces().len())
        .find(|&f| b.normals()[f].z > 0.999)
        .unwrap();
    let mut report = String::new();
    for (kind, u, p) in contact_features(&a) {
        for rel_depth in [1e-5, 1e-4, 1e-3, 1e-2] {
            let delta = rel_depth * d;
            let rel = place_face_against(&b, top_face_b, u, p, delta, 0.3);
            let mut s = OverlapScratch::new();
            let mut hints = [0, 0];
            let got = overlap_block_block(&a, &b, &rel, u, &mut hints, &mut s);
            let SlabOutcome::Overlapping(o) = got else {
                panic!("{kind} at {rel_depth:e}: no overlap found: {got:?}");
            };
            let (v, c, _) = brute_overlap(&a, &b, &rel).expect("reference overlap");
            let ev = (o.volume - v).abs() / v;
            // Centroid error against the lens's lateral size: a long thin wedge fixes its ends
            // only as well as nearly parallel planes meet.
            let ec = (o.centroid - c).length() / o.area.sqrt();
            let ed = (o.depth - delta).abs() / delta;
            let en = (o.normal - u).length();
            report += &format!(
                "{kind:12} depth/d {rel_depth:7.0e}: volume rel err {ev:8.1e}, centroid err/size \
                 {ec:8.1e}, depth rel err {ed:8.1e}, normal err {en:8.1e}\n"
            );
            assert!(
                ev < 1e-9,
                "{kind} {rel_depth:e}: volume {} vs {v}",
                o.volume
            );
            assert!(ec < 1e-8, "{kind} {rel_depth:e}: centroid");
            assert!(
                ed < 1e-9,
                "{kind} {rel_depth:e}: depth {} vs {delta}",
                o.depth
            );
            assert!(
                en < 1e-9,
                "{kind} {rel_depth:e}: normal {} vs {u}",
                o.normal
            );
        }
    }
    eprintln!("{report}");
}

/// NOTES (contact geometry choices): face-face, edge-face and vertex-face contacts must give
/// a normal and depth (hence a force) that change smoothly as one block turns through a few
/// degrees. B turns about an axis through the contact, perpendicular to the normal, over
/// +-3 degrees in 0.02 degree steps; a face-switching normal would jump by a dihedral angle
/// (tenths of a radian) within one step.
#[test]
fn normal_and_depth_turn_smoothly_as_a_block_rotates() {
    let d = 2.0 * R;
    let a = random_block(1, 40, R);
    let b = quicksand::geometry::testing::cuboid(DVec3::new(1.5 * R, 1.5 * R, 0.8 * R));
    let top = (0..b.faces().len())
        .find(|&f| b.normals()[f].z > 0.999)
        .unwrap();
    let mut report = String::new();
    for (kind, u, p) in contact_features(&a) {
        let delta = 1e-3 * d;
        let base = place_face_against(&b, top, u, p, delta, 0.3);
        let turn_axis = u.any_orthonormal_vector();
        let step = 0.02f64.to_radians();
        let mut prev: Option<(DVec3, f64)> = None;
        let (mut max_dn, mut max_dd) = (0.0f64, 0.0f64);
        let mut scratch = OverlapScratch::new();
        let mut hints = [0, 0];
        for k in -150..=150 {
            let q = DQuat::from_axis_angle(turn_axis, step * k as f64);
            // Turn B about the contact point p.
            let rel = Pose {
                rot: glam::DMat3::from_quat(q) * base.rot,
                pos: p + q * (base.pos - p),
            };
            let SlabOutcome::Overlapping(o) =
                overlap_block_block(&a, &b, &rel, u, &mut hints, &mut scratch)
            else {
                continue;
            };
            if let Some((n0, d0)) = prev {
                max_dn = max_dn.max((o.normal - n0).length() / step);
                max_dd = max_dd.max((o.depth - d0).abs() / (step * R));
            }
            prev = Some((o.normal, o.depth));
        }
        report +=
            &format!("{kind}: max |dn/dtheta| {max_dn:.3}, max |d depth/dtheta| / R {max_dd:.3}\n");
        // Rigidly turning with B would give |dn/dtheta| = 1; a jump would be hundreds.
        assert!(max_dn < 5.0, "{kind}: normal jumps: {max_dn}");
        assert!(max_dd < 5.0, "{kind}: depth jumps: {max_dd}");
    }
    eprintln!("{report}");
}

/// Vanishing overlaps (depths 1e-13 to 1e-9 m against 2 mm grains, down to round-off) must
/// still give a contact point inside the overlap: the DEM found centroids far outside both
/// blocks there, whose lever arms spun grains up. Face-face pairs (nearly parallel faces, the
/// worst conditioned) and random poses, each with the centre line and with a poor slab axis
/// (as a stale cache gives).
#[test]
fn vanishing_overlaps_keep_their_contact_point_inside_the_lens() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let generator = quicksand::geometry::BlockGenerator::new(0.98).unwrap();
    let mut s = OverlapScratch::new();
    let (mut checked, mut worst) = (0, 0.0f64);
    for k in 0..1000 {
        let a = generator.generate(2e-3, &mut rng).unwrap();
        let b = generator.generate(2e-3, &mut rng).unwrap();
        let depth = 10f64.powf(-13.0 + 4.0 * rng.random::<f64>());
        let rel = if k % 2 == 0 {
            // Face-face, with a slight tilt of B's face.
            let f = rng.random_range(0..a.faces().len());
            let g = rng.random_range(0..b.faces().len());
            let [i, j, l] = a.faces()[f];
            let p =
                (a.vertices()[i as usize] + a.vertices()[j as usize] + a.vertices()[l as usize])
                    / 3.0;
            let mut pose =
                place_face_against(&b, g, a.normals()[f], p, depth, rng.random::<f64>() * 6.0);
            let tilt = DQuat::from_axis_angle(random_unit(&mut rng), 1e-7 * rng.random::<f64>());
            pose.rot = glam::DMat3::from_quat(tilt) * pose.rot;
            pose
        } else {
            // Apart along a random line, then pushed `depth` past first contact along GJK's
            // closest-point direction.
            let q = random_rotation(&mut rng);
            let u = random_unit(&mut rng);
            let mut pose = Pose::new(q, u * 2.5e-3);
            let mut h = [0, 0];
            let g = gjk_distance(&a, &b, &pose, u, &mut h, 1e-14);
            pose.pos -= g.axis * (g.distance + depth);
            pose
        };
        for axis in [
            rel.pos.normalize(),
            (rel.pos.normalize() + 0.7 * random_unit(&mut rng)).normalize(),
        ] {
            let mut hints = [0, 0];
            if let SlabOutcome::Overlapping(o) =
                overlap_block_block(&a, &b, &rel, axis, &mut hints, &mut s)
            {
                checked += 1;
                let off_a = o.centroid.length() / a.bounding_radius();
                let off_b = (o.centroid - rel.pos).length() / b.bounding_radius();
                worst = worst.max(off_a.max(off_b));
                assert!(
                    off_a <= 1.0 + 1e-9 && off_b <= 1.0 + 1e-9,
                    "pair {k} depth {depth:e}: centroid {} outside ({off_a}, {off_b})",
                    o.centroid
                );
                assert!(o.volume >= 0.0 && o.depth >= 0.0 && o.depth < 1e-6);
            }
        }
    }
    eprintln!("{checked} vanishing overlaps, worst centroid distance / bounding radius {worst:.6}");
    assert!(checked > 500, "{checked}");
}

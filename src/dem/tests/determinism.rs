//! Thread-count determinism, and the critical-step refusal.

use super::*;
use crate::geometry::testing::{random_block, random_rotation, random_unit};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Blocks and spheres in a box periodic in x and y over a base wall, falling and colliding
/// with friction, damping and local damping.
pub(super) fn mixed_bed() -> DemSystem {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let side = 0.012;
    let domain = Domain::new(
        DVec3::ZERO,
        DVec3::new(side, side, 0.03),
        [true, true, false],
    )
    .unwrap();
    let mut lib = ShapeLibrary::new();
    let mut grains = Vec::new();
    let pitch = 1.75e-3;
    let mut id = 0u64;
    for iz in 0..4 {
        for iy in 0..5 {
            for ix in 0..5 {
                let x = DVec3::new(ix as f64 + 0.5, iy as f64 + 0.5, iz as f64 + 0.6) * pitch
                    + random_unit(&mut rng) * 2e-5;
                let s = if (ix + iy + iz) % 3 == 0 {
                    lib.add_sphere(0.8e-3).unwrap()
                } else {
                    lib.add_block(principal(random_block(id, 40, 0.78e-3)))
                        .unwrap()
                };
                grains.push(GrainInit {
                    orientation: random_rotation(&mut rng),
                    velocity: random_unit(&mut rng) * rng.random::<f64>(),
                    angular_velocity: random_unit(&mut rng) * 50.0,
                    // Ids not in index order, to exercise the key orientation.
                    ..GrainInit::at_rest(1000 - 7 * id, s, x, 2650.0)
                });
                id += 1;
            }
        }
    }
    let mut cfg = DemConfig::new(domain, 2e-7);
    cfg.gravity = DVec3::new(0.3, 0.0, -9.81) * 30.0;
    cfg.local_damping = 0.1;
    let base = Wall::new(
        DVec3::Z,
        DVec3::ZERO,
        WallMotion::Prescribed(super::shaking_base(DVec3::new(2e-5, 0.0, 0.0), 90.0)),
    )
    .unwrap();
    DemSystem::new(cfg, lib, &grains, vec![base]).unwrap()
}

fn run_in_pool(threads: usize, steps: u64) -> (GrainState, Vec<DVec3>, usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sys = mixed_bed();
        let mut touching = 0;
        for _ in 0..steps {
            sys.step();
            touching += sys.contacts().count();
        }
        (sys.state().clone(), sys.wall_forces().to_vec(), touching)
    })
}

#[test]
fn one_and_two_threads_give_identical_bits() {
    let steps = 4000;
    let (s1, w1, c1) = run_in_pool(1, steps);
    let (s2, w2, c2) = run_in_pool(2, steps);
    eprintln!("determinism: {c1} touching pair-steps in {steps} steps");
    assert!(c1 > 1000, "the run must have contacts: {c1}");
    assert_eq!(c1, c2);
    let bits = |v: &[DVec3]| {
        v.iter()
            .flat_map(|x| x.to_array())
            .map(f64::to_bits)
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&s1.position), bits(&s2.position));
    assert_eq!(bits(&s1.velocity), bits(&s2.velocity));
    assert_eq!(bits(&s1.angular_velocity), bits(&s2.angular_velocity));
    assert_eq!(bits(&s1.force), bits(&s2.force));
    assert_eq!(bits(&w1), bits(&w2));
    let q = |s: &GrainState| {
        s.orientation
            .iter()
            .flat_map(|q| q.to_array())
            .map(f64::to_bits)
            .collect::<Vec<_>>()
    };
    assert_eq!(q(&s1), q(&s2));
    assert_eq!(s1.periods, s2.periods);
}

#[test]
fn a_step_above_the_critical_one_is_refused_with_both_numbers() {
    let mut lib = ShapeLibrary::new();
    let s = lib.add_sphere(0.75e-3).unwrap();
    let m = 2650.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.75e-3f64.powi(3);
    // Rotation binds for a sphere: sqrt(I / (Z k r^2)) = sqrt(0.4) sqrt(m / (Z k)).
    let critical = (0.4 * m / (6.0 * 5e5)).sqrt();
    let cfg = DemConfig::new(open_box(0.01), 2.0 * critical);
    let e = DemSystem::new(
        cfg,
        lib.clone(),
        &[GrainInit::at_rest(0, s, DVec3::ZERO, 2650.0)],
        vec![],
    )
    .unwrap_err();
    let msg = e.to_string();
    eprintln!("{msg}");
    let DemError::TimeStep {
        critical: c,
        requested,
        ..
    } = e
    else {
        panic!("{e}")
    };
    assert!((c - critical).abs() < 1e-12 * critical);
    assert_eq!(requested, 2.0 * critical);
    assert!(
        msg.contains(&format!("{requested:e}")) && msg.contains(&format!("{c:e}")),
        "{msg}"
    );
    // Just under the limit is accepted.
    let cfg = DemConfig::new(open_box(0.01), 0.99 * critical);
    assert!(
        DemSystem::new(
            cfg,
            lib,
            &[GrainInit::at_rest(0, s, DVec3::ZERO, 2650.0)],
            vec![]
        )
        .is_ok()
    );
}

#[test]
fn bad_inputs_are_errors_naming_the_value() {
    let mut lib = ShapeLibrary::new();
    let s = lib.add_sphere(1e-3).unwrap();
    assert!(
        lib.add_sphere(-1.0)
            .unwrap_err()
            .to_string()
            .contains("radius")
    );
    let g = GrainInit::at_rest(0, s, DVec3::ZERO, 2650.0);
    let cfg = DemConfig::new(open_box(0.01), 1e-8);
    let bad = |f: &dyn Fn(&mut DemConfig, &mut GrainInit), want: &str| {
        let (mut c, mut gg) = (cfg, g);
        f(&mut c, &mut gg);
        let e = DemSystem::new(c, lib.clone(), &[gg], vec![])
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{e} should name {want}");
    };
    bad(&|_, g| g.density = 0.0, "density");
    bad(&|_, g| g.shape = 5, "shape 5");
    bad(&|c, _| c.local_damping = 1.0, "local damping");
    bad(&|c, _| c.law.mu = -0.1, "friction");
    bad(&|c, _| c.gravity = DVec3::NAN, "gravity");
    bad(
        &|_, g| g.orientation = glam::DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0),
        "orientation",
    );
    let e = DemSystem::new(cfg, lib.clone(), &[g, g], vec![])
        .unwrap_err()
        .to_string();
    assert!(e.contains("id 0"), "{e}");
    assert!(
        Wall::new(DVec3::ZERO, DVec3::ZERO, WallMotion::Fixed)
            .unwrap_err()
            .to_string()
            .contains("normal")
    );
    let tilted = crate::geometry::testing::cuboid(DVec3::new(1.0, 2.0, 3.0));
    let (_, _) = (tilted.clone(), 0);
    let off = Polyhedron::convex_hull(
        &tilted
            .vertices()
            .iter()
            .map(|v| *v + DVec3::X)
            .collect::<Vec<_>>(),
    )
    .unwrap();
    assert!(
        lib.add_block(off)
            .unwrap_err()
            .to_string()
            .contains("principal")
    );
}

#[test]
fn critical_step_over_actual_contacts_follows_pfc() {
    // Two spheres resting on a wall and touching each other: two contacts each, k = 5e5 N/m at
    // lever arm ~r. PFC: translation sqrt(m / 2k), rotation sqrt(I / (2 k r^2)) with
    // I = 0.4 m r^2, so rotation binds at sqrt(0.2 m / k).
    let r = 1e-3;
    let mut lib = ShapeLibrary::new();
    let s = lib.add_sphere(r).unwrap();
    let m = 2650.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let mut cfg = DemConfig::new(open_box(0.05), 1e-7);
    cfg.law = elastic(5e5);
    // A bound for one contact per grain, so that the two actual contacts bind below.
    cfg.expected_coordination = 1.0;
    let wall = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed).unwrap();
    let d = 1e-7;
    let grains = [
        GrainInit::at_rest(0, s, DVec3::new(0.0, 0.0, r - d), 2650.0),
        GrainInit::at_rest(1, s, DVec3::new(2.0 * r - d, 0.0, r - d), 2650.0),
    ];
    let mut sys = DemSystem::new(cfg, lib, &grains, vec![wall]).unwrap();
    sys.step();
    let c = sys.critical_step();
    let want = (0.2 * m / 5e5).sqrt();
    eprintln!(
        "critical step over contacts: {:.4e} s ({}), PFC by hand {want:.4e} s",
        c.critical,
        c.kind()
    );
    assert_eq!((c.grain, c.kind()), (0, "rotation"));
    assert!((c.critical - want).abs() < 1e-3 * want, "{c:?}");
    // The contact estimate binds once it is below the expected-coordination bound.
    let mut tight = sys.clone();
    assert!(tight.set_time_step(0.9 * want).is_ok());
    let e = tight.set_time_step(1.1 * want).unwrap_err().to_string();
    assert!(e.contains("rotation"), "{e}");
}

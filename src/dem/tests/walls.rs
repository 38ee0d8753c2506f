//! A moving wall against the marking of walls in reach (the gather tests only the walls a
//! grain may touch): a piston that travels many skins before it meets resting spheres must
//! touch each at the time kinematics give, and throw it off elastically at twice its speed.

use super::*;
use crate::geometry::testing::random_block;

#[test]
fn a_piston_from_many_skins_away_hits_each_sphere_on_time_and_throws_it_at_twice_its_speed() {
    let r = 1e-3;
    let speed = 1.0; // m/s, the piston's
    let mut lib = ShapeLibrary::new();
    let s = lib.add_sphere(r).unwrap();
    let dt = 1e-7;
    let cfg = DemConfig::new(open_box(0.2), dt);
    let skin = 0.2 * r; // the default, a fifth of the largest bounding radius
    // Gaps of 10, 25 and 60 skins between each sphere and the piston's start, spheres far
    // apart sideways; a fixed side wall none of them reaches.
    let gaps = [10.0 * skin, 25.0 * skin, 60.0 * skin];
    let grains: Vec<GrainInit> = gaps
        .iter()
        .enumerate()
        .map(|(k, g)| {
            let x = DVec3::new(-0.05 + 0.04 * k as f64, 0.0, r + g);
            GrainInit::at_rest(k as u64, s, x, 2650.0)
        })
        .collect();
    let walls = vec![
        Wall::new(
            DVec3::Z,
            DVec3::ZERO,
            WallMotion::Velocity(speed * DVec3::Z),
        )
        .unwrap(),
        Wall::new(DVec3::X, DVec3::new(-0.09, 0.0, 0.0), WallMotion::Fixed).unwrap(),
    ];
    let law = elastic(5e5);
    let mut sys = DemSystem::new(DemConfig { law, ..cfg }, lib, &grains, walls).unwrap();
    let mut first = [None; 3];
    let end = 1.5 * gaps[2] / speed;
    while sys.time() < end {
        sys.step();
        for (k, f) in first.iter_mut().enumerate() {
            if f.is_none() && sys.state().velocity[k] != DVec3::ZERO {
                *f = Some(sys.time());
            }
        }
    }
    for (k, g) in gaps.iter().enumerate() {
        let t = first[k].expect("the piston never touched a sphere");
        // Contact starts when the piston has closed the gap; the sphere's velocity changes at
        // the end of that step.
        let expected = g / speed;
        eprintln!("sphere {k}: first touched at {t:.7e} s, kinematics {expected:.7e} s");
        assert!(
            t >= expected - 1e-12 && t <= expected + 2.0 * dt,
            "sphere {k}: touched at {t}, expected {expected}"
        );
    }
    // An elastic contact with an infinitely heavy wall moving at `speed` sends the sphere off
    // at `2 speed`; the side wall was never touched.
    for k in 0..2 {
        let v = sys.state().velocity[k];
        assert!((v.z - 2.0 * speed).abs() < 0.01 * speed, "sphere {k}: {v}");
        assert!(v.x.abs() < 1e-12 && v.y.abs() < 1e-12, "sphere {k}: {v}");
    }
    assert_eq!(sys.wall_forces()[1], DVec3::ZERO);
}

#[test]
fn more_walls_than_the_gather_keeps_bits_for_are_refused_by_name() {
    let mut lib = ShapeLibrary::new();
    let s = lib.add_sphere(1e-3).unwrap();
    let grains = [GrainInit::at_rest(0, s, DVec3::ZERO, 2650.0)];
    let walls: Vec<Wall> = (0..=MAX_WALLS)
        .map(|k| {
            let p = DVec3::new(0.0, 0.0, -0.01 - 1e-4 * k as f64);
            Wall::new(DVec3::Z, p, WallMotion::Fixed).unwrap()
        })
        .collect();
    let cfg = DemConfig::new(open_box(0.2), 1e-7);
    let err = DemSystem::new(cfg, lib, &grains, walls)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("65 walls") && err.contains("at most 64"),
        "{err}"
    );
}

/// `grains` between the fixed base z = 0 and a servo plate (wall 0, normal -z) starting at
/// height `z0` that is to push with `stress` over `area`; linear law with a dashpot of damping
/// ratio 0.5. Returns the system, the plate's servo and the law.
fn under_plate(
    cfg: DemConfig,
    lib: ShapeLibrary,
    grains: &[GrainInit],
    z0: f64,
    stress: f64,
    area: f64,
) -> (DemSystem, Servo, ContactLaw) {
    let servo = Servo {
        stress,
        area,
        relaxation: 0.5,
        max_speed: 0.5,
    };
    let plate = Wall::new(
        -DVec3::Z,
        DVec3::new(0.0, 0.0, z0),
        WallMotion::Servo(servo),
    )
    .unwrap();
    let base = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed).unwrap();
    let mut law = elastic(5e5);
    law.beta_n = 0.5;
    let sys = DemSystem::new(DemConfig { law, ..cfg }, lib, grains, vec![plate, base]).unwrap();
    (sys, servo, law)
}

/// A load-controlled plate (`wall::Servo`) lowered from a gap onto three spheres resting on
/// the base, gravity off: it must come to push with the target force within 1e-6 of it, the
/// base must carry the same force (the spheres are at rest between the two), and each
/// sphere's overlap at each wall must be its share of the force over `k_n`.
#[test]
fn a_servo_plate_holds_its_stress_on_resting_spheres() {
    let r = 1e-3;
    let mut lib = ShapeLibrary::new();
    let s = lib.add_sphere(r).unwrap();
    let dt = 1e-7;
    let cfg = DemConfig::new(open_box(0.2), dt);
    let grains: Vec<GrainInit> = (0..3)
        .map(|k| GrainInit::at_rest(k, s, DVec3::new(-0.05 + 0.04 * k as f64, 0.0, r), 2650.0))
        .collect();
    let (area, stress) = (1e-4, 3e4); // 3 N in all, 1 N per sphere
    let (mut sys, servo, law) = under_plate(cfg, lib, &grains, 2.0 * r + 1e-4, stress, area);
    sys.steps(40_000);
    let target = stress * area;
    let push = -sys.wall_forces()[0].dot(-DVec3::Z);
    let base_load = -sys.wall_forces()[1].z;
    eprintln!("plate push {push} N, base {base_load} N, target {target} N");
    assert!((push - target).abs() < 1e-6 * target, "plate {push} N");
    assert!(
        (base_load - target).abs() < 1e-6 * target,
        "base {base_load} N"
    );
    // Two springs in series per sphere, each compressed by its force over k_n.
    let gap = sys.walls()[0].point.z;
    let expected = 2.0 * r - 2.0 * (target / 3.0) / law.kn;
    assert!(
        (gap - expected).abs() < 1e-9,
        "plate at {gap} m, springs say {expected} m"
    );
    // The servo refuses a relaxation that would make the force error grow.
    let bad = Servo {
        relaxation: 1.5,
        ..servo
    };
    let e = Wall::new(-DVec3::Z, DVec3::ZERO, WallMotion::Servo(bad)).unwrap_err();
    assert!(e.to_string().contains("servo relaxation"), "{e}");
}

/// The servo plate on blocks: three random blocks between the base and the plate, gravity
/// off, the plate lowered from a gap. A block's face contact rocks (the face-contact issue),
/// so the forces are compared as means over the last millisecond: the plate's push and the
/// base's load must both be the target within 0.5 %.
#[test]
fn a_servo_plate_holds_its_stress_on_resting_blocks() {
    let mut lib = ShapeLibrary::new();
    let shapes: Vec<usize> = (0..3)
        .map(|k| lib.add_block(principal(random_block(k, 40, 1e-3))).unwrap())
        .collect();
    let dt = 1e-7;
    let cfg = DemConfig::new(open_box(0.2), dt);
    let grains: Vec<GrainInit> = (0..3)
        .map(|k| {
            GrainInit::at_rest(
                k as u64,
                shapes[k],
                DVec3::new(-0.05 + 0.04 * k as f64, 0.0, 1.2e-3),
                2650.0,
            )
        })
        .collect();
    let (area, stress) = (1e-4, 3e4);
    let (mut sys, _, _) = under_plate(cfg, lib, &grains, 3e-3, stress, area);
    sys.steps(90_000);
    let (mut push, mut base_load) = (0.0, 0.0);
    let n = 10_000;
    for _ in 0..n {
        sys.step();
        push += sys.wall_forces()[0].z / n as f64;
        base_load -= sys.wall_forces()[1].z / n as f64;
    }
    let target = stress * area;
    eprintln!("blocks: mean plate push {push} N, base {base_load} N, target {target} N");
    assert!((push - target).abs() < 5e-3 * target, "plate {push} N");
    assert!(
        (base_load - target).abs() < 5e-3 * target,
        "base {base_load} N"
    );
}

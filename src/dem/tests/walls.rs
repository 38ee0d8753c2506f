//! A moving wall against the marking of walls in reach (the gather tests only the walls a
//! grain may touch): a piston that travels many skins before it meets resting spheres must
//! touch each at the time kinematics give, and throw it off elastically at twice its speed.

use super::*;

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

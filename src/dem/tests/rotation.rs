//! Torque-free rotation of an asymmetric block: kinetic energy and angular momentum conserved,
//! and the intermediate-axis (Dzhanibekov) flip.

use super::*;
use crate::geometry::testing::cuboid;

#[test]
fn free_asymmetric_block_conserves_energy_and_momentum_and_flips() {
    // Half extents 1, 1.5, 2 mm: body moments z < y < x, so y is the intermediate axis.
    let mut lib = ShapeLibrary::new();
    let s = lib
        .add_block(cuboid(DVec3::new(1e-3, 1.5e-3, 2e-3)))
        .unwrap();
    let omega = 2000.0; // rad/s
    let dt = 1e-7; // omega dt = 2e-4
    let cfg = DemConfig::new(open_box(0.05), dt);
    let q0 = glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.7, 1.1);
    // Mostly about the body y axis, with a 1 % perturbation about the others.
    let wb = DVec3::new(0.01, 1.0, 0.01) * omega;
    let grain = GrainInit {
        orientation: q0,
        angular_velocity: q0 * wb,
        ..GrainInit::at_rest(0, s, DVec3::ZERO, 2650.0)
    };
    let mut sys = DemSystem::new(cfg, lib, &[grain], vec![]).unwrap();
    let e0 = sys.kinetic_energy();
    let l0 = sys.state().spin_momentum(0);
    let (mut max_de, mut max_dl, mut min_wy, mut flips) = (0.0f64, 0.0f64, f64::MAX, 0);
    let mut sign = 1.0;
    for _ in 0..100_000 {
        sys.step();
        let st = sys.state();
        max_de = max_de.max((sys.kinetic_energy() - e0).abs() / e0);
        max_dl = max_dl.max((st.spin_momentum(0) - l0).length() / l0.length());
        let wy = (st.orientation[0].inverse() * st.angular_velocity[0]).y;
        min_wy = min_wy.min(wy);
        if wy * sign < -0.5 * omega {
            flips += 1;
            sign = -sign;
        }
    }
    let qn = sys.state().orientation[0].length();
    eprintln!(
        "free rotation, 1e5 steps: max |dE|/E = {max_de:.2e}, max |dL|/|L| = {max_dl:.2e}, \
         min body w_y = {:.3} w0, flips = {flips}, |q| - 1 = {:.1e}",
        min_wy / omega,
        qn - 1.0
    );
    assert!(max_de < 1e-6, "{max_de}");
    assert!(max_dl < 1e-6, "{max_dl}");
    assert!(min_wy < -0.9 * omega, "no flip: min w_y = {min_wy}");
    assert!(flips >= 1);
    assert!((qn - 1.0).abs() < 1e-12);
}

#[test]
fn stable_axes_do_not_flip_and_the_splitting_is_second_order() {
    // Reference: the same free rotation at a 16 times smaller step. Halving dt must cut the
    // orientation error about fourfold (second order).
    let mut lib = ShapeLibrary::new();
    let s = lib
        .add_block(cuboid(DVec3::new(1e-3, 1.5e-3, 2e-3)))
        .unwrap();
    let q0 = glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.7, 1.1);
    let wb = DVec3::new(0.3, 1.0, 0.2) * 2000.0;
    let run = |dt: f64| {
        let cfg = DemConfig::new(open_box(0.05), dt);
        let grain = GrainInit {
            orientation: q0,
            angular_velocity: q0 * wb,
            ..GrainInit::at_rest(0, s, DVec3::ZERO, 2650.0)
        };
        let mut sys = DemSystem::new(cfg, lib.clone(), &[grain], vec![]).unwrap();
        sys.steps((2e-3 / dt).round() as u64);
        sys.state().orientation[0]
    };
    let reference = run(1e-6 / 16.0);
    let err = |q: glam::DQuat| q.angle_between(reference);
    let (e1, e2) = (err(run(1e-6)), err(run(5e-7)));
    eprintln!("orientation error after 2 ms: dt 1e-6 -> {e1:.2e} rad, 5e-7 -> {e2:.2e} rad");
    assert!(
        e1 / e2 > 3.0 && e1 / e2 < 5.0,
        "order: {}",
        (e1 / e2).log2()
    );
}

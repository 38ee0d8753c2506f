//! A box on a plane tilted at theta (gravity tilted instead): stuck below atan(mu), sliding
//! above with acceleration g (sin theta - mu cos theta).

use super::*;
use crate::geometry::testing::cuboid;
use crate::shaking::{BaseMotion, Envelope};

/// Returns (displacement along x over the run, late acceleration along x, relative error of
/// the wall force against the weight).
///
/// The paper's normal force (`NormalModel::Depth`) with damping ratios 0.5 in both directions,
/// not Table 1's 0.1 and 0: with Table 1's, the box never comes to rest on its face (the
/// depth law pumps energy into rocking, `NormalModel` doc; `resting.rs` shows the volumetric
/// model at rest under Table 1's damping). This test checks Coulomb's law, which does not
/// depend on the damping.
fn slide(theta_deg: f64, mu: f64) -> (f64, f64, f64) {
    let g = 9.81;
    let th = theta_deg.to_radians();
    let h = DVec3::new(1e-3, 1e-3, 0.5e-3);
    let mut lib = ShapeLibrary::new();
    let c = lib.add_block(cuboid(h)).unwrap();
    let rho = 2650.0;
    let m = rho * 8.0 * h.x * h.y * h.z;
    let k = 5e5;
    let mut cfg = DemConfig::new(open_box(0.5), 2e-7);
    cfg.law = ContactLaw {
        mu,
        beta_n: 0.5,
        beta_s: 0.5,
        ..elastic(k)
    };
    cfg.gravity = g * DVec3::new(th.sin(), 0.0, -th.cos());
    let wall = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed).unwrap();
    // Resting at its static overlap.
    let z = h.z - m * g * th.cos() / k;
    let grain = GrainInit::at_rest(0, c, DVec3::new(0.0, 0.0, z), rho);
    let mut sys = DemSystem::new(cfg, lib, &[grain], vec![wall]).unwrap();
    let dt = sys.config().dt;
    // Tilt ramped over the first 10 ms, so that the shear spring loads without overshoot.
    let (t1, t2) = (0.01, 0.03);
    let ramp = (t1 / dt).round() as u64;
    for s in 0..ramp {
        let a = th * (s as f64 + 1.0) / ramp as f64;
        sys.set_gravity(g * DVec3::new(a.sin(), 0.0, -a.cos()))
            .unwrap();
        sys.step();
    }
    let v1 = sys.state().velocity[0].x;
    let x1 = sys.state().position[0].x;
    sys.steps(((t2 - t1) / dt).round() as u64);
    let v2 = sys.state().velocity[0].x;
    let weight = m * sys.config().gravity;
    let wall_err = (sys.wall_forces()[0] - weight).length() / weight.length();
    (
        sys.state().position[0].x - x1,
        (v2 - v1) / (t2 - t1),
        wall_err,
    )
}

#[test]
fn box_sticks_below_the_friction_angle_and_slides_above() {
    let mu = 0.5;
    let g = 9.81;
    for theta in [10.0, 20.0, 25.0] {
        let (dx, a, wall) = slide(theta, mu);
        eprintln!(
            "theta {theta} deg (< atan mu = 26.57): displacement {dx:.2e} m, a = {a:.2e}, \
             wall force vs weight {wall:.1e}"
        );
        // The elastic shear displacement is m g sin(theta) / k_s ~ 1e-10 m.
        assert!(dx.abs() < 1e-9, "theta {theta}: crept {dx} m");
        // At rest the wall carries the weight, tilted components included.
        assert!(wall < 1e-6, "theta {theta}: wall force off by {wall}");
    }
    for theta in [30.0, 40.0] {
        let th = f64::to_radians(theta);
        let want = g * (th.sin() - mu * th.cos());
        let (_, a, _) = slide(theta, mu);
        eprintln!("theta {theta} deg: a = {a:.5} m/s^2, g (sin - mu cos) = {want:.5}");
        assert!(
            (a - want).abs() < 0.02 * want,
            "theta {theta}: a = {a}, want {want}"
        );
    }
}

#[test]
fn a_block_on_a_shaking_base_follows_it_when_friction_holds() {
    // Base displacement 10 um at 90 Hz (peak acceleration 3.2 m/s^2, far under mu g at 30 g):
    // a block resting on it must move with it (stick), and the base must report the block's
    // weight plus the inertial force m a_wall.
    let h = DVec3::new(1e-3, 1e-3, 0.5e-3);
    let mut lib = ShapeLibrary::new();
    let c = lib.add_block(cuboid(h)).unwrap();
    let rho = 2650.0;
    let m = rho * 8.0 * h.x * h.y * h.z;
    let g = 9.81 * 30.0;
    let k = 5e5;
    let mut cfg = DemConfig::new(open_box(0.5), 2e-7);
    cfg.law = ContactLaw {
        mu: 0.5,
        beta_n: 0.5,
        beta_s: 0.5,
        ..elastic(k)
    };
    cfg.gravity = DVec3::new(0.0, 0.0, -g);
    let (amp, f) = (1e-5, 90.0);
    let om = std::f64::consts::TAU * f;
    // One period of ramp from rest, then the steady sine of displacement amplitude `amp`.
    let shake = BaseMotion {
        amplitude: amp * om * om,
        frequency: f,
        direction: DVec3::X,
        envelope: Envelope {
            ramp_up_end: 1.0 / f,
            hold_end: 1.0,
            ramp_down_end: 1.0,
        },
        start: 0.0,
    };
    let wall = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Prescribed(shake)).unwrap();
    let z = h.z - m * g / k;
    let grain = GrainInit::at_rest(0, c, DVec3::new(0.0, 0.0, z), rho);
    let mut sys = DemSystem::new(cfg, lib, &[grain], vec![wall]).unwrap();
    let (mut worst_v, mut worst_f) = (0.0f64, 0.0f64);
    for _ in 0..(2.0 / f / 2e-7) as u64 {
        sys.step();
        let w = sys.walls()[0];
        worst_v = worst_v.max((sys.state().velocity[0].x - w.velocity.x).abs());
        let a_wall = shake.at(sys.time()).acceleration;
        // Force the wall receives: the block's weight and minus its inertial force.
        let want = DVec3::new(-m * a_wall, 0.0, -m * g);
        worst_f = worst_f.max((sys.wall_forces()[0] - want).length() / (m * g));
    }
    let x_rel = sys.state().position[0].x - sys.walls()[0].point.x;
    eprintln!(
        "shaking base: max |v - v_wall| = {worst_v:.2e} m/s (peak {:.2e}), max wall force \
         error {worst_f:.1e} of the weight, relative displacement {x_rel:.1e} m",
        amp * om
    );
    assert!(worst_v < 0.02 * amp * om, "{worst_v}");
    assert!(worst_f < 0.01, "{worst_f}");
    assert!(x_rel.abs() < 1e-8, "{x_rel}");
}

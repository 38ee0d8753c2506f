//! With Table 1's damping (beta_n 0.1, beta_s 0, mu 0.5): a box dropped on its face comes to
//! rest, and a box sliding down a plane keeps its normal force at `m g cos(theta)`, under
//! [`NormalModel::Volume`]. The paper's [`NormalModel::Depth`] does neither (printed beside).

use super::*;
use crate::geometry::testing::cuboid;

const HALF: DVec3 = BOX_HALF;

fn mass() -> f64 {
    box_mass()
}

/// A system of the box and the wall z = 0 under Table 1's law with `model`, gravity `g`
/// (m/s^2), the box posed at `z` (m) turned by `tilt` (rad) about y.
fn box_on_plane(model: NormalModel, g: DVec3, z: f64, tilt: f64, dt: f64) -> DemSystem {
    let mut lib = ShapeLibrary::new();
    let c = lib.add_block(cuboid(HALF)).unwrap();
    let mut cfg = DemConfig::new(open_box(0.5), dt);
    cfg.law = ContactLaw {
        normal_model: model,
        ..ContactLaw::table1()
    };
    cfg.gravity = g;
    let wall = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed).unwrap();
    let grain = GrainInit {
        orientation: glam::DQuat::from_rotation_y(tilt),
        ..GrainInit::at_rest(0, c, DVec3::new(0.0, 0.0, z), BOX_RHO)
    };
    DemSystem::new(cfg, lib, &[grain], vec![wall]).unwrap()
}

fn face_stiffness(model: NormalModel) -> f64 {
    box_face_stiffness(model, ContactLaw::table1().kn)
}

/// Drops the box at 30 g from 10 um above the plane, tilted 0.5 degrees so that an edge lands
/// first, for 3 ms. Returns (contact periods from the first touch after which the wall force
/// stays within 0.1 % of the weight, or NaN if it never does; final kinetic energy over
/// `m g` times the box's height).
fn drop(model: NormalModel) -> (f64, f64) {
    let g = 30.0 * 9.81;
    let tilt = 0.5f64.to_radians();
    let z = HALF.z + HALF.x * tilt.sin() + 1e-5;
    let mut sys = box_on_plane(model, DVec3::new(0.0, 0.0, -g), z, tilt, 1e-7);
    let w = mass() * g;
    let (mut first, mut last_off) = (None, 0.0);
    while sys.time() < 3e-3 {
        sys.step();
        let f = -sys.wall_forces()[0].z;
        if f != 0.0 && first.is_none() {
            first = Some(sys.time());
        }
        if (f - w).abs() > 1e-3 * w {
            last_off = sys.time();
        }
    }
    let period = std::f64::consts::TAU * (mass() / face_stiffness(model)).sqrt();
    let settled = if 3e-3 - last_off < 1e-4 {
        f64::NAN
    } else {
        (last_off - first.expect("the box lands")) / period
    };
    (settled, sys.kinetic_energy() / (w * 2.0 * HALF.z))
}

#[test]
fn a_box_dropped_on_its_face_comes_to_rest_under_the_volumetric_normal_force() {
    let (periods, ke) = drop(NormalModel::Volume);
    let (depth_periods, depth_ke) = drop(NormalModel::Depth);
    eprintln!(
        "dropped at 30 g: volumetric at rest (wall force within 0.1 % of the weight) {periods:.1} \
         contact periods after landing, kinetic energy left {ke:.1e} of m g H; depth law: \
         {depth_periods:.1} (NaN: never within 3 ms), kinetic energy left {depth_ke:.1e}"
    );
    assert!(periods < 50.0, "{periods} contact periods");
    assert!(ke < 1e-12, "kinetic energy left {ke}");
}

/// Slides the box from rest at its static overlap down a plane at `theta_deg` (gravity
/// tilted, 1 g) for 20 ms. Returns (largest relative deviation of the wall's normal force from
/// `m g cos(theta)` after the first millisecond, the acceleration along the slope from the
/// velocities at 5 and 20 ms over `g (sin theta - mu cos theta)`, minus 1).
fn slide(model: NormalModel, theta_deg: f64) -> (f64, f64) {
    let g = 9.81;
    let th = theta_deg.to_radians();
    let mu = ContactLaw::table1().mu;
    let w = mass() * g * th.cos();
    let z = HALF.z - w / face_stiffness(model);
    let gravity = g * DVec3::new(th.sin(), 0.0, -th.cos());
    let mut sys = box_on_plane(model, gravity, z, 0.0, 2e-7);
    let (mut worst, mut v) = (0.0f64, Vec::new());
    let dt = sys.config().dt;
    for s in 1..=(0.02 / dt).round() as u64 {
        sys.step();
        let t = s as f64 * dt;
        if t > 1e-3 {
            worst = worst.max((-sys.wall_forces()[0].z - w).abs() / w);
        }
        if s == (0.005 / dt).round() as u64 || s == (0.02 / dt).round() as u64 {
            v.push((t, sys.state().velocity[0].x));
        }
    }
    let a = (v[1].1 - v[0].1) / (v[1].0 - v[0].0);
    (worst, a / (g * (th.sin() - mu * th.cos())) - 1.0)
}

#[test]
fn sliding_down_a_plane_the_volumetric_normal_force_stays_at_m_g_cos_theta() {
    for theta in [30.0, 40.0] {
        let (worst, a_err) = slide(NormalModel::Volume, theta);
        let (depth_worst, depth_a) = slide(NormalModel::Depth, theta);
        eprintln!(
            "sliding at {theta} deg: volumetric normal force within {worst:.1e} of m g cos, \
             acceleration off by {a_err:.1e}; depth law {depth_worst:.1e} and {depth_a:.1e}"
        );
        // The issue asked for 2 % and 0.5 %. A rigid box sliding from its static overlap has
        // both exactly but for the start's rocking, which the dashpot's bending couple damps
        // (without it the normal force is off by 8e-3 and 1.7e-2 at 30 and 40 degrees).
        assert!(worst < 1e-4, "theta {theta}: normal force off by {worst}");
        assert!(
            a_err.abs() < 1e-9,
            "theta {theta}: acceleration off by {a_err}"
        );
    }
}

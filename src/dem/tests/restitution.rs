//! Normal restitution of head-on collisions against the closed form of the linear
//! spring-dashpot, `e = exp(-pi b / sqrt(1 - b^2))`, and (no tension) against a finely
//! integrated single-contact equation of motion.

use super::*;
use crate::geometry::testing::cuboid;

const K: f64 = 5e5;
const RHO: f64 = 2650.0;
const V0: f64 = 0.1;

/// The single-contact ODE `m x'' = -max(0, k x + c x')` (no tension) from `x = 0`,
/// `x' = v0`, by RK4 with a step far below the contact time; returns `-x'/v0` at exit.
fn no_tension_reference(m: f64, b: f64) -> f64 {
    let c = 2.0 * b * (m * K).sqrt();
    let acc = |x: f64, v: f64| -(K * x + c * v).max(0.0) / m;
    let h = std::f64::consts::PI * (m / K).sqrt() / 2e5;
    let (mut x, mut v) = (0.0, V0);
    loop {
        let (k1x, k1v) = (v, acc(x, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if x < 0.0 {
            return -v / V0;
        }
    }
}

fn closed_form(b: f64) -> f64 {
    (-std::f64::consts::PI * b / (1.0 - b * b).sqrt()).exp()
}

fn law(b: f64, damping: NormalDamping) -> ContactLaw {
    ContactLaw {
        beta_n: b,
        normal_damping: damping,
        ..elastic(K)
    }
}

/// dt: a 400th of the undamped contact time for effective mass `m`.
fn dt_for(m: f64) -> f64 {
    std::f64::consts::PI * (m / K).sqrt() / 400.0
}

/// Runs until the grains are well apart and returns the measured coefficient.
fn run(mut sys: DemSystem, measure: impl Fn(&DemSystem) -> f64, contact_time: f64) -> f64 {
    let before = measure(&sys);
    let steps = (3.0 * contact_time / sys.config().dt) as u64 + 10;
    sys.steps(steps);
    assert_eq!(sys.contacts().count(), 0);
    -measure(&sys) / before
}

fn sphere_sphere(b: f64, damping: NormalDamping) -> f64 {
    let r = 1e-3;
    let mut lib = ShapeLibrary::new();
    let s = lib.add_sphere(r).unwrap();
    let m = RHO * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let mut cfg = DemConfig::new(open_box(0.02), dt_for(0.5 * m));
    cfg.law = law(b, damping);
    let g = |id, x: f64, v: f64| GrainInit {
        velocity: DVec3::new(v, 0.0, 0.0),
        ..GrainInit::at_rest(id, s, DVec3::new(x, 0.0, 0.0), RHO)
    };
    let gap = 1e-7;
    let grains = [g(0, -r - gap, V0 / 2.0), g(1, r + gap, -V0 / 2.0)];
    let sys = DemSystem::new(cfg, lib, &grains, vec![]).unwrap();
    let t = std::f64::consts::PI * (0.5 * m / K).sqrt();
    run(
        sys,
        |s| s.state().velocity[1].x - s.state().velocity[0].x,
        t,
    )
}

fn sphere_wall(b: f64, damping: NormalDamping) -> f64 {
    let r = 1e-3;
    let mut lib = ShapeLibrary::new();
    let s = lib.add_sphere(r).unwrap();
    let m = RHO * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let mut cfg = DemConfig::new(open_box(0.02), dt_for(m));
    cfg.law = law(b, damping);
    let wall = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed).unwrap();
    let grain = GrainInit {
        velocity: DVec3::new(0.0, 0.0, -V0),
        ..GrainInit::at_rest(0, s, DVec3::new(0.0, 0.0, r + 1e-7), RHO)
    };
    let sys = DemSystem::new(cfg, lib, &[grain], vec![wall]).unwrap();
    let t = std::f64::consts::PI * (m / K).sqrt();
    run(sys, |s| s.state().velocity[0].z, t)
}

fn cube_wall(b: f64, damping: NormalDamping) -> f64 {
    let h = 1e-3;
    let mut lib = ShapeLibrary::new();
    let c = lib.add_block(cuboid(DVec3::splat(h))).unwrap();
    let m = RHO * 8.0 * h * h * h;
    let mut cfg = DemConfig::new(open_box(0.02), dt_for(m));
    cfg.law = law(b, damping);
    let wall = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed).unwrap();
    let grain = GrainInit {
        velocity: DVec3::new(0.0, 0.0, -V0),
        ..GrainInit::at_rest(0, c, DVec3::new(0.0, 0.0, h + 1e-7), RHO)
    };
    let sys = DemSystem::new(cfg, lib, &[grain], vec![wall]).unwrap();
    let t = std::f64::consts::PI * (m / K).sqrt();
    run(sys, |s| s.state().velocity[0].z, t)
}

#[test]
fn restitution_matches_the_linear_dashpot_closed_form() {
    for b in [0.1, 0.5] {
        let want = closed_form(b);
        let ss = sphere_sphere(b, NormalDamping::MayPull);
        let sw = sphere_wall(b, NormalDamping::MayPull);
        let cw = cube_wall(b, NormalDamping::MayPull);
        eprintln!(
            "b = {b}: closed form {want:.5}, sphere-sphere {ss:.5}, sphere-wall {sw:.5}, cube-wall {cw:.5}"
        );
        for (name, got) in [
            ("sphere-sphere", ss),
            ("sphere-wall", sw),
            ("cube-wall", cw),
        ] {
            assert!(
                (got - want).abs() < 0.02 * want,
                "{name}, b = {b}: e = {got}, closed form {want}"
            );
        }
    }
}

#[test]
fn restitution_without_tension_matches_the_integrated_ode() {
    for b in [0.1, 0.5] {
        let want = no_tension_reference(1.0e-5, b);
        let ss = sphere_sphere(b, NormalDamping::NoTension);
        let sw = sphere_wall(b, NormalDamping::NoTension);
        let cw = cube_wall(b, NormalDamping::NoTension);
        eprintln!(
            "no tension b = {b}: ODE {want:.5} (closed form with pull {:.5}), sphere-sphere {ss:.5}, sphere-wall {sw:.5}, cube-wall {cw:.5}",
            closed_form(b)
        );
        for (name, got) in [
            ("sphere-sphere", ss),
            ("sphere-wall", sw),
            ("cube-wall", cw),
        ] {
            assert!(
                (got - want).abs() < 0.02 * want,
                "{name}, b = {b}: e = {got}, ODE {want}"
            );
        }
    }
}

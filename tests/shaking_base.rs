//! The shaking table's one signal and one clock, and gravity's one owner, in the coupled loop:
//! the 1,200-block saturated fixture on a base shaken through a whole (compressed) envelope.
//!
//! - The DEM base wall and the SPH base dummies sit at the same displacement and move with the
//!   same velocity at every step, bit for bit, through a sequence of free and held steps (held
//!   steps once advanced the fluid's clock and not the grains'); both equal the closed-form
//!   integrals of the prescribed acceleration (`shaking::BaseMotion`, itself checked against
//!   quadrature in its unit tests) to 1e-12 of the peak, and after the envelope's end the base
//!   is at rest (no drift).
//! - Setting gravity on the simulation changes the grains', the fluid's and Eq. 25's buoyancy
//!   together: the fluid's weight and the held grains' interaction force follow a doubled
//!   g-level and a tilt at once.

use glam::DVec3;
use quicksand::gravity::Gravity;
use quicksand::io;
use quicksand::scenario::saturated::Saturation;
use quicksand::shaking::{BaseMotion, Envelope};
use quicksand::step::{GrainMotion, Simulation};
use std::path::Path;

fn saturated(base: BaseMotion) -> Simulation {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/fixtures/deposit_1200_resettled.json"
    );
    let d = io::deposit::load(Path::new(path)).unwrap();
    let sat = Saturation {
        resettle_steps: 60_000,
        base,
        ..Saturation::paper()
    };
    sat.build(&d, GrainMotion::Free).unwrap().0
}

#[test]
fn both_bases_follow_one_signal_on_one_clock_and_stop_without_drift() {
    // 2 kHz (so the envelope fits in 1,700 steps): a ramp of one period, two at full amplitude,
    // a ramp-down of one; 20 m/s^2 (a displacement amplitude of 0.13 um).
    let f = 2000.0;
    let base = BaseMotion {
        amplitude: 20.0,
        frequency: f,
        direction: DVec3::X,
        envelope: Envelope {
            ramp_up_end: 1.0 / f,
            hold_end: 3.0 / f,
            ramp_down_end: 4.0 / f,
        },
        start: 1e-4,
    };
    let (v_peak, u_peak) = base.peaks();
    let mut sim = saturated(base);
    let end = base.start + base.envelope.ramp_down_end + 1e-4;
    let mut k = 0u64;
    let (mut moved, mut worst_u, mut worst_v) = (0.0f64, 0.0f64, 0.0f64);
    while sim.time() < end {
        // Free and held steps in an irregular pattern.
        let held = (k % 7 == 3) || (k % 11 == 5);
        sim.set_grain_motion(if held {
            GrainMotion::Held
        } else {
            GrainMotion::Free
        });
        sim.step().unwrap();
        k += 1;
        let t = sim.time();
        assert_eq!(sim.dem().time(), t, "one clock, step {k} (held {held})");
        let wall = sim.dem().walls()[0];
        let [u, v, _] = sim.walls().kinematics(0);
        assert_eq!(wall.point - wall.origin, u, "displacement, step {k}");
        assert_eq!(wall.velocity, v, "velocity, step {k}");
        let exact = base.at(t);
        worst_u = worst_u.max((u.x - exact.displacement).abs() / u_peak);
        worst_v = worst_v.max((v.x - exact.velocity).abs() / v_peak);
        moved = moved.max(u.x.abs() / u_peak);
        assert_eq!((u.y, u.z, v.y, v.z), (0.0, 0.0, 0.0, 0.0));
    }
    assert!(
        worst_u < 1e-12 && worst_v < 1e-12,
        "{worst_u:e} {worst_v:e}"
    );
    assert!(moved > 0.9, "the base shook: peak {moved} of the amplitude");
    // After the envelope: at rest, within the offset bound of the `shaking` module doc.
    let [u, v, a] = sim.walls().kinematics(0);
    let w = std::f64::consts::TAU * f;
    assert!(v.length() < 1e-12 * v_peak, "residual velocity {v}");
    assert!(u.length() <= 4.0 * base.amplitude / (w.powi(3) * base.envelope.ramp_up_end));
    assert_eq!(a, DVec3::ZERO);
}

#[test]
fn gravity_set_on_the_simulation_reaches_grains_fluid_and_buoyancy_together() {
    let mut sim = saturated(BaseMotion::none());
    sim.set_grain_motion(GrainMotion::Held);
    sim.step().unwrap();
    let g0 = sim.gravity();
    let weight0 = sim.fluid_forces().gravity;
    let push0: DVec3 = sim.exchange().grains().iter().map(|g| g.force).sum();
    let g1 = Gravity {
        level: 60.0,
        slope: 2f64.to_radians(),
    }
    .vector();
    sim.set_gravity(g1).unwrap();
    assert_eq!(sim.dem().config().gravity, g1);
    assert_eq!(sim.solver().params().gravity, g1);
    assert_eq!(sim.exchange().material().gravity, g1);
    sim.step().unwrap();
    // The fluid's weight is its mass times the new gravity.
    let mass: f64 = sim.fluid().mass.iter().sum();
    let weight1 = sim.fluid_forces().gravity;
    assert!((weight1 - mass * g1).length() < 1e-12 * weight1.length());
    assert!((weight0 - mass * g0).length() < 1e-12 * weight0.length());
    // The held grains' interaction force: at rest it is Eq. 25's buoyancy (the drag of the
    // still fluid is small), which follows the new gravity within a step, direction included.
    let push1: DVec3 = sim.exchange().grains().iter().map(|g| g.force).sum();
    let volume: f64 = sim.grain_volumes().iter().sum();
    let buoyancy = |g: DVec3| -g * volume * sim.solver().params().rho0;
    assert!(
        (push0 - buoyancy(g0)).length() < 0.05 * buoyancy(g0).length(),
        "{push0} {}",
        buoyancy(g0)
    );
    assert!(
        (push1 - buoyancy(g1)).length() < 0.05 * buoyancy(g1).length(),
        "{push1} {}",
        buoyancy(g1)
    );
    // A fluid the new gravity would make too compressible is refused, and nothing changes.
    let bad = DVec3::new(0.0, 0.0, -1e6);
    assert!(sim.set_gravity(bad).is_err());
    assert_eq!(sim.gravity(), g1);
    assert_eq!(sim.solver().params().gravity, g1);
}

//! Contract tests of the SPH fluid: exact mass conservation, momentum conservation to
//! round-off in a periodic box, identical bits for 1 and 2 threads, second-order convergence
//! in time, and refusals of bad input with the key and value named.

use glam::DVec3;
use quicksand::domain::Domain;
use quicksand::sph::state::lattice;
use quicksand::sph::{
    ConstantVelocity, Fixed, FluidState, KernelCorrection, PlanarWall, PressureForm, Solver,
    SphError, SphParams, Tait, WallSet,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const DP: f64 = 0.004;

fn params(gravity: DVec3, form: PressureForm) -> SphParams {
    SphParams {
        h: 0.005,
        dp: DP,
        rho0: 1000.0,
        c_s: 20.0,
        mu: 0.01,
        gravity,
        skin: 0.001,
        form,
        correction: Default::default(),
        background: Default::default(),
    }
}

/// A 48 mm periodic cube of fluid with random velocities (0.2 m/s, Mach 0.01), slightly
/// jittered positions and, optionally, a random porosity field.
fn periodic_box(seed: u64, porous: bool) -> (Domain, FluidState) {
    periodic_box_at(seed, porous, 1000.0)
}

/// As [`periodic_box`], at intrinsic density `rho` (kg/m^3).
fn periodic_box_at(seed: u64, porous: bool, rho: f64) -> (Domain, FluidState) {
    let domain = Domain::new(DVec3::ZERO, DVec3::splat(0.048), [true; 3]).unwrap();
    let eos = Tait::new(1000.0, 20.0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut pos = lattice(DVec3::ZERO, [12, 12, 12], DP);
    for x in pos.iter_mut() {
        *x += 0.1
            * DP
            * DVec3::new(
                rng.random::<f64>() - 0.5,
                rng.random::<f64>() - 0.5,
                rng.random::<f64>() - 0.5,
            );
    }
    let n = pos.len();
    let por: Vec<f64> = (0..n)
        .map(|_| {
            if porous {
                0.5 + 0.5 * rng.random::<f64>()
            } else {
                1.0
            }
        })
        .collect();
    let mut s = FluidState::on_lattice(pos, DP, por, vec![rho; n], &eos).unwrap();
    for v in s.velocity.iter_mut() {
        *v = 0.2
            * DVec3::new(
                rng.random::<f64>() - 0.5,
                rng.random::<f64>() - 0.5,
                rng.random::<f64>() - 0.5,
            );
    }
    (domain, s)
}

#[test]
fn mass_exact_and_momentum_to_round_off_in_periodic_box() {
    for (form, porous, correction) in [
        (PressureForm::Volume, false, KernelCorrection::Renormalised),
        (PressureForm::Volume, true, KernelCorrection::Renormalised),
        (PressureForm::Paper, true, KernelCorrection::Renormalised),
        (
            PressureForm::Volume,
            true,
            KernelCorrection::RenormalisedExact,
        ),
        (PressureForm::Volume, true, KernelCorrection::Off),
    ] {
        let (domain, mut s) = periodic_box(1, porous);
        let p = SphParams {
            correction,
            ..params(DVec3::ZERO, form)
        };
        let mut walls = WallSet::none();
        let mut solver = Solver::new(&domain, p, &s, &mut walls).unwrap();
        let mass0 = s.total_mass();
        let p0 = s.momentum();
        let scale: f64 = s
            .mass
            .iter()
            .zip(&s.velocity)
            .map(|(m, v)| m * v.length())
            .sum();
        let dt = solver.limits(&s).max_dt();
        let mut worst: f64 = 0.0;
        for _ in 0..200 {
            solver.step(&mut s, &mut walls, dt).unwrap();
            worst = worst.max((s.momentum() - p0).length() / scale);
            assert_eq!(s.total_mass().to_bits(), mass0.to_bits());
        }
        eprintln!(
            "{form:?} porous {porous} {correction:?}: momentum drift over sum m|v| {worst:.2e} \
             after 200 steps, \
             {} rebuilds, KE {:.3e} J",
            solver.rebuilds(),
            s.kinetic_energy()
        );
        assert!(
            solver.rebuilds() > 1,
            "the test should exercise list rebuilds"
        );
        assert!(
            worst < 1e-12,
            "{form:?} {correction:?}: momentum drift {worst}"
        );
    }
}

/// A small walled column with a sliding top-less base: walls, images and rebuilds all used.
fn walled_case() -> (Domain, SphParams, FluidState, WallSet) {
    walled_case_with(false)
}

/// As [`walled_case`]; with `lid`, closed by a fixed wall one spacing above the top row and
/// started 1 % above the reference density, so that no pressure crosses zero (see
/// `second_order_in_time` for why that matters).
fn walled_case_with(lid: bool) -> (Domain, SphParams, FluidState, WallSet) {
    let domain = Domain::new(
        DVec3::ZERO,
        DVec3::new(0.048, 0.048, 0.05),
        [true, true, false],
    )
    .unwrap();
    let p = SphParams {
        c_s: 40.0,
        ..params(DVec3::new(0.0, 0.0, -30.0 * 9.81), PressureForm::Volume)
    };
    let eos = Tait::new(1000.0, p.c_s);
    let pos = lattice(DVec3::ZERO, [12, 12, 6], DP);
    let n = pos.len();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let por: Vec<f64> = (0..n).map(|_| 0.6 + 0.4 * rng.random::<f64>()).collect();
    let mut s = FluidState::on_lattice(
        pos,
        DP,
        por,
        vec![if lid { 1010.0 } else { 1000.0 }; n],
        &eos,
    )
    .unwrap();
    for v in s.velocity.iter_mut() {
        *v = 0.3
            * DVec3::new(
                rng.random::<f64>() - 0.5,
                rng.random::<f64>() - 0.5,
                rng.random::<f64>() - 0.5,
            );
    }
    let mut planes = vec![PlanarWall {
        point: DVec3::ZERO,
        normal: DVec3::Z,
        motion: Box::new(ConstantVelocity(DVec3::new(0.5, 0.2, 0.0))),
    }];
    if lid {
        planes.push(PlanarWall {
            point: DVec3::new(0.0, 0.0, 6.0 * DP),
            normal: -DVec3::Z,
            motion: Box::new(Fixed),
        });
    }
    let walls = WallSet::new(planes, &domain, &p).unwrap();
    (domain, p, s, walls)
}

fn run_walled(steps: usize) -> FluidState {
    let (domain, p, mut s, mut walls) = walled_case();
    let mut solver = Solver::new(&domain, p, &s, &mut walls).unwrap();
    let dt = 0.9 * solver.limits(&s).max_dt();
    for _ in 0..steps {
        solver.step(&mut s, &mut walls, dt).unwrap();
    }
    assert!(solver.rebuilds() > 2);
    s
}

#[test]
fn extrapolated_correction_follows_the_exact_one() {
    // The default correction extrapolates the moment traces of the last two evaluations to the
    // present one (error of order dt^2 in the rates, like the integrator's predicted state);
    // `RenormalisedExact` computes them at the present configuration. Over 150 steps of the
    // walled porous flow (random velocities at Mach 0.004, list rebuilds, a base sliding at
    // 0.54 m/s, which moves the moments of the rows above it fastest; closed by a lid, at
    // positive pressure, so that Eq. 9 stays on one branch) the difference between
    // the two must be of the order of the time-discretisation error or below (estimated as the
    // difference of the exact runs at dt and dt/2), and fall as dt^2.
    let run = |correction: KernelCorrection, div: usize| {
        let (domain, p, mut s, mut walls) = walled_case_with(true);
        let p = SphParams { correction, ..p };
        let mut solver = Solver::new(&domain, p, &s, &mut walls).unwrap();
        let dt = 0.9 * solver.limits(&s).max_dt() / div as f64;
        for _ in 0..150 * div {
            solver.step(&mut s, &mut walls, dt).unwrap();
        }
        s
    };
    let diff = |x: &FluidState, y: &FluidState| {
        x.velocity
            .iter()
            .zip(&y.velocity)
            .map(|(u, v)| (*u - *v).length())
            .fold(0.0, f64::max)
    };
    let exact = run(KernelCorrection::RenormalisedExact, 1);
    let exact2 = run(KernelCorrection::RenormalisedExact, 2);
    let dv = diff(&run(KernelCorrection::Renormalised, 1), &exact);
    let dv2 = diff(&run(KernelCorrection::Renormalised, 2), &exact2);
    let dt_err = diff(&exact, &exact2);
    let dv_off = diff(&run(KernelCorrection::Off, 1), &exact);
    eprintln!(
        "extrapolated vs exact correction: max velocity difference {dv:.2e} m/s at dt, \
         {dv2:.2e} at dt/2 (ratio {:.2}); exact at dt vs dt/2 {dt_err:.2e}; uncorrected vs \
         exact {dv_off:.2e}; max speed {:.2e} m/s",
        dv / dv2,
        exact.max_speed()
    );
    assert!(
        dv < dt_err,
        "extrapolated vs exact {dv}, time error {dt_err}"
    );
    assert!(dv / dv2 > 3.3, "not second order: {dv} then {dv2}");
    assert!(dv_off > 10.0 * dv, "the correction should matter: {dv_off}");
}

#[test]
fn identical_bits_for_one_and_two_threads() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run_walled(120))
    };
    let (a, b) = (run(1), run(2));
    let bits = |s: &FluidState| {
        let mut v: Vec<u64> = Vec::new();
        for i in 0..s.len() {
            for k in 0..3 {
                v.push(s.position[i][k].to_bits());
                v.push(s.velocity[i][k].to_bits());
                v.push(s.acceleration[i][k].to_bits());
            }
            v.push(s.superficial_density[i].to_bits());
            v.push(s.pressure[i].to_bits());
        }
        v
    };
    assert_eq!(bits(&a), bits(&b));
    assert!(a.max_speed() > 0.0);
}

#[test]
fn second_order_in_time() {
    // The same 2 ms of a viscous, compressible, porous periodic flow at dt, dt/2, dt/4 against
    // dt/16: errors must fall by about 4 per halving. The fluid is held at 1 % above its
    // reference density (about 4 kPa against pressure waves of tens of Pa), so that no
    // pressure crosses zero: there Eq. 9's tensile term jumps from `0.01 (A_i + A_j)` to
    // `0.2 (|A_i| + |A_j|)`, a force discontinuous in time that no integrator follows to second
    // order. At the reference density, where pressures cross zero all the time, the errors at
    // dt, dt/2, dt/4 were 1.3e-3, 4.4e-4, 2.4e-4 m/s (ratios 3.0 and 1.8), against 9.6e-3,
    // 2.4e-3, 5.9e-4 for the scheme before this one (`sph::integrator` module doc); with the
    // tensile term switched off (a temporary edit) they fell by 4.05 and 4.20.
    let run = |div: usize| {
        let (domain, mut s) = periodic_box_at(3, true, 1010.0);
        let p = SphParams {
            mu: 0.5,
            correction: match std::env::var("CORR").as_deref() {
                Ok("off") => KernelCorrection::Off,
                Ok("exact") => KernelCorrection::RenormalisedExact,
                _ => Default::default(),
            },
            ..params(DVec3::new(3.0, 0.0, -2.0), PressureForm::Volume)
        };
        let mut walls = WallSet::none();
        let mut solver = Solver::new(&domain, p, &s, &mut walls).unwrap();
        let dt = 4e-5 / div as f64;
        for _ in 0..(50 * div) {
            solver.step(&mut s, &mut walls, dt).unwrap();
        }
        s
    };
    let reference = run(16);
    let err = |s: &FluidState| {
        s.velocity
            .iter()
            .zip(&reference.velocity)
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0, f64::max)
    };
    let rms = |s: &FluidState| {
        let sum: f64 = s
            .velocity
            .iter()
            .zip(&reference.velocity)
            .map(|(a, b)| (*a - *b).length_squared())
            .sum();
        (sum / s.len() as f64).sqrt()
    };
    let runs: Vec<FluidState> = [1, 2, 4].iter().map(|&d| run(d)).collect();
    let e: Vec<f64> = runs.iter().map(err).collect();
    let q: Vec<f64> = runs.iter().map(rms).collect();
    let (r1, r2) = (e[0] / e[1], e[1] / e[2]);
    eprintln!(
        "velocity errors {e:?}; ratios {r1:.2} {r2:.2}; rms errors {q:?}, ratios {:.2} {:.2}",
        q[0] / q[1],
        q[1] / q[2]
    );
    assert!(r1 > 3.3 && r2 > 3.3, "ratios {r1} {r2}: not second order");
    assert!(
        q[0] / q[1] > 3.5 && q[1] / q[2] > 3.5,
        "rms ratios {q:?}: not second order"
    );
}

#[test]
fn a_step_above_a_limit_is_refused_with_the_limit_named() {
    let (domain, p, s, mut walls) = walled_case();
    let solver = Solver::new(&domain, p, &s, &mut walls).unwrap();
    let lim = solver.limits(&s);
    assert!((lim.cfl - 0.25 * 0.005 * 0.6f64.sqrt() / 40.0).abs() < 1e-3 * lim.cfl);
    let e = lim.check(1.5 * lim.cfl).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("CFL") && msg.contains(&format!("{}", lim.cfl)),
        "{msg}"
    );
    // A viscous fluid: the viscous limit binds.
    let pv = SphParams { mu: 500.0, ..p };
    let sv = Solver::new(&domain, pv, &s, &mut walls).unwrap();
    let lv = sv.limits(&s);
    assert!(lv.viscous < lv.cfl);
    let msg = lv.check(lv.viscous * 1.01).unwrap_err().to_string();
    assert!(msg.contains("viscous"), "{msg}");
    // A strong external force: the body-force limit binds.
    let mut sf = s.clone();
    sf.external_force[7] = DVec3::new(0.0, 1e9 * sf.mass[7], 0.0);
    let lf = solver.limits(&sf);
    let msg = lf.check(lf.body_force * 1.01).unwrap_err().to_string();
    assert!(msg.contains("body-force"), "{msg}");
    let msg = lim.check(-1.0).unwrap_err().to_string();
    assert!(msg.contains("`dt`"), "{msg}");
}

#[test]
fn bad_setups_are_refused_with_reasons() {
    let (domain, p, mut s, mut walls) = walled_case();
    // A particle inside the base.
    s.position[3].z = -0.001;
    match Solver::new(&domain, p, &s, &mut walls) {
        Err(SphError::InsideWall { id: 3, wall: 0, .. }) => {}
        other => panic!("expected InsideWall, got {other:?}"),
    }
    let (domain, p, s, mut walls) = walled_case();
    // Too slow a sound speed for the column (c_s^2 >= 100 g H).
    let e = Solver::new(&domain, SphParams { c_s: 5.0, ..p }, &s, &mut walls).unwrap_err();
    assert!(
        e.to_string().contains("c_s") && e.to_string().contains("hydrostatic"),
        "{e}"
    );
    // A periodic side shorter than twice the neighbour cutoff 2h + skin = 11 mm.
    let small = Domain::new(
        DVec3::ZERO,
        DVec3::new(0.02, 0.048, 0.05),
        [true, true, false],
    )
    .unwrap();
    let e = Solver::new(&small, p, &s, &mut walls).unwrap_err();
    assert!(e.to_string().contains("axis x"), "{e}");
    // Negative viscosity, non-finite velocity.
    let e = Solver::new(&domain, SphParams { mu: -1.0, ..p }, &s, &mut walls).unwrap_err();
    assert!(e.to_string().contains("`mu` = -1"), "{e}");
    let mut sn = s.clone();
    sn.velocity[2].x = f64::INFINITY;
    let e = Solver::new(&domain, p, &sn, &mut walls).unwrap_err();
    assert!(
        e.to_string().contains("id 2") && e.to_string().contains("velocity"),
        "{e}"
    );
    // A mismatched field length is refused at the step.
    let mut solver = Solver::new(&domain, p, &s, &mut walls).unwrap();
    let mut sl = s.clone();
    sl.external_force.pop();
    let e = solver.step(&mut sl, &mut walls, 1e-6).unwrap_err();
    assert!(e.to_string().contains("external_force"), "{e}");
    // Porosity and external force are checked at every step (the coupling rewrites them).
    let mut sp = s.clone();
    sp.porosity[4] = 1.5;
    let e = solver
        .step(&mut sp, &mut walls, 1e-6)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("id 4") && e.contains("porosity") && e.contains("1.5"),
        "{e}"
    );
    let mut sf = s.clone();
    sf.external_force[6].z = f64::NAN;
    let e = solver
        .step(&mut sf, &mut walls, 1e-6)
        .unwrap_err()
        .to_string();
    assert!(e.contains("id 6") && e.contains("external_force"), "{e}");
    // Eq. (13): c_s = 40 m/s allows 4 m/s.
    let mut sm = s.clone();
    assert!(solver.check_mach(&sm).is_ok());
    sm.velocity[9] = DVec3::new(4.5, 0.0, 0.0);
    let e = solver.check_mach(&sm).unwrap_err().to_string();
    assert!(
        e.contains("id 9") && e.contains("4.5") && e.contains("Eq. 13"),
        "{e}"
    );
    // A fixed wall at rest accepts the fluid.
    let fixed = WallSet::new(
        vec![PlanarWall {
            point: DVec3::ZERO,
            normal: DVec3::Z,
            motion: Box::new(Fixed),
        }],
        &domain,
        &p,
    );
    assert!(fixed.is_ok());
}

#[test]
fn verlet_skin_gives_the_same_flow_as_rebuilding_every_step() {
    // The sliding base's dummies cross the periodic sides and are wrapped at rebuilds; the
    // result must not depend on when the lists are rebuilt (beyond summation-order round-off).
    let run = |skin: f64| {
        let (domain, p, mut s, mut walls) = walled_case();
        let p = SphParams { skin, ..p };
        let mut solver = Solver::new(&domain, p, &s, &mut walls).unwrap();
        let dt = 0.9 * solver.limits(&s).max_dt();
        for _ in 0..150 {
            solver.step(&mut s, &mut walls, dt).unwrap();
        }
        (s, solver.rebuilds())
    };
    let (a, ra) = run(0.0);
    let (b, rb) = run(0.001);
    // Two evaluations per step (continuity at the half step, forces at the end) and the
    // first one.
    assert_eq!(ra, 301, "skin 0 rebuilds at every evaluation");
    assert!(rb > 2 && rb < 50, "skin 1 mm rebuilt {rb} times");
    let scale = a.max_speed();
    let dv = a
        .velocity
        .iter()
        .zip(&b.velocity)
        .map(|(x, y)| (*x - *y).length())
        .fold(0.0, f64::max);
    let domain = Domain::new(
        DVec3::ZERO,
        DVec3::new(0.048, 0.048, 0.05),
        [true, true, false],
    )
    .unwrap();
    let dx = a
        .position
        .iter()
        .zip(&b.position)
        .map(|(x, y)| domain.min_image(*x - *y).length())
        .fold(0.0, f64::max);
    eprintln!(
        "skin 0 vs 1 mm: max velocity difference {dv:.2e} m/s of {scale:.2e}; position {dx:.2e} m; rebuilds {ra} vs {rb}"
    );
    assert!(dv < 1e-9 * scale && dx < 1e-12, "dv {dv}, dx {dx}");
}

#[test]
fn restart_from_a_copied_state_continues_bit_for_bit() {
    // Checkpoint contract: the state (with its list anchors) is all a run needs. A fresh
    // solver and wall set for a copy of the state at step 150 give the same bits at step 300 as
    // the uninterrupted run, across list rebuilds and a sliding wall.
    let steps = |s: &mut FluidState, walls: &mut WallSet, solver: &mut Solver, n: usize| {
        let dt = 2e-5;
        for _ in 0..n {
            solver.step(s, walls, dt).unwrap();
        }
    };
    let (domain, p, mut a, mut walls_a) = walled_case();
    let mut solver_a = Solver::new(&domain, p, &a, &mut walls_a).unwrap();
    steps(&mut a, &mut walls_a, &mut solver_a, 150);
    let checkpoint = a.clone();
    steps(&mut a, &mut walls_a, &mut solver_a, 150);

    let (_, _, _, mut walls_b) = walled_case();
    let mut b = checkpoint;
    let mut solver_b = Solver::new(&domain, p, &b, &mut walls_b).unwrap();
    steps(&mut b, &mut walls_b, &mut solver_b, 150);
    eprintln!(
        "rebuilds: uninterrupted {}, restarted {}",
        solver_a.rebuilds(),
        solver_b.rebuilds()
    );
    assert!(solver_a.rebuilds() >= 3 && solver_b.rebuilds() >= 2);
    let bits = |s: &FluidState| -> Vec<u64> {
        s.position
            .iter()
            .chain(&s.velocity)
            .flat_map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
            .chain(s.superficial_density.iter().map(|x| x.to_bits()))
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
}

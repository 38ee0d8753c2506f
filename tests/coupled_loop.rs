//! The coupled loop's contracts: bit-identical results for any thread count, steps the
//! explicit exchange cannot resolve refused with the limit named, and a grain-laden acoustic
//! wave that loses energy as the model's continuum equations say it must.

use quicksand::scenario::sedimentation::Sedimentation;
use quicksand::step::{CouplingError, GrainMotion};

fn run(threads: usize, steps: usize) -> (Vec<u64>, Vec<u64>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = Sedimentation::paper().build(GrainMotion::Free).unwrap();
        for _ in 0..steps {
            sim.step().unwrap();
        }
        let fluid: Vec<u64> = sim
            .fluid()
            .position
            .iter()
            .chain(&sim.fluid().velocity)
            .flat_map(|v| v.to_array())
            .chain(sim.fluid().pressure.iter().copied())
            .map(f64::to_bits)
            .collect();
        let grains: Vec<u64> = sim
            .dem()
            .state()
            .position
            .iter()
            .chain(&sim.dem().state().velocity)
            .flat_map(|v| v.to_array())
            .map(f64::to_bits)
            .collect();
        (fluid, grains)
    })
}

#[test]
fn one_and_two_threads_give_identical_bits() {
    let a = run(1, 40);
    let b = run(2, 40);
    assert_eq!(a.0, b.0, "fluid differs");
    assert_eq!(a.1, b.1, "grains differ");
}

#[test]
fn a_step_beyond_the_drag_relaxation_time_is_refused_by_name() {
    // 40 sub-steps of 5e-7 s: an SPH step of 2e-5 s, within the fluid's CFL limit (2.5e-5 s)
    // but above half the smallest grain's relaxation time rho_p d^2 / (18 mu) = 2.2e-5 s.
    let case = Sedimentation {
        substeps: 40,
        ..Sedimentation::paper()
    };
    let mut sim = case.build(GrainMotion::Free).unwrap();
    let before = sim.dem().state().position.clone();
    let e = sim.step().unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, CouplingError::Relaxation { which: "grain", .. }),
        "{msg}"
    );
    assert!(
        msg.contains("grain drag relaxation time") && msg.contains("id 0"),
        "{msg}"
    );
    // Refused before anything moved.
    assert_eq!(sim.dem().state().position, before);
    assert_eq!(sim.steps(), 0);
    // Held grains do not need it.
    let mut held = case.build(GrainMotion::Held).unwrap();
    held.step().unwrap();
}

#[test]
fn a_step_beyond_the_drag_relaxation_time_is_split_into_the_steps_it_needs() {
    // The step refused above (2e-5 s, above half the smallest grain's relaxation time
    // 2.2e-5 s), split instead: two coupled steps of 1e-5 s, each with its own interaction
    // forces and 40 DEM sub-steps of 2.5e-7 s. That is exactly the run whose SPH step is
    // 1e-5 s with 40 DEM sub-steps of 2.5e-7 s, which needs no split: the two must agree
    // step for step.
    let split_case = Sedimentation {
        substeps: 40,
        ..Sedimentation::paper()
    };
    let fine_case = Sedimentation {
        dt_dem: 2.5e-7,
        ..split_case.clone()
    };
    let mut split = split_case.build(GrainMotion::Free).unwrap();
    split.set_max_split(16).unwrap();
    let mut fine = fine_case.build(GrainMotion::Free).unwrap();
    let state = |sim: &quicksand::step::Simulation| {
        let g = sim.dem().state();
        let f = sim.fluid();
        (
            g.position.clone(),
            g.velocity.clone(),
            f.velocity.clone(),
            f.density.clone(),
        )
    };
    for step in 0..60 {
        split.step().unwrap();
        fine.step().unwrap();
        fine.step().unwrap();
        let (a, b) = (state(&split), state(&fine));
        let close = |x: &[glam::DVec3], y: &[glam::DVec3], scale: f64| {
            x.iter()
                .zip(y)
                .all(|(p, q)| (*p - *q).length() <= 1e-12 * scale)
        };
        assert!(close(&a.0, &b.0, 0.05), "step {step}: grain positions");
        assert!(close(&a.1, &b.1, 1e-3), "step {step}: grain velocities");
        assert!(close(&a.2, &b.2, 1e-3), "step {step}: fluid velocities");
        assert!(
            a.3.iter()
                .zip(&b.3)
                .all(|(p, q)| (p - q).abs() <= 1e-12 * p),
            "step {step}: fluid densities"
        );
        assert!(
            (split.time() - fine.time()).abs() <= 1e-15,
            "step {step}: clocks"
        );
    }
    assert_eq!(split.split_steps(), (60, 2), "every step split in two");
    assert_eq!(fine.split_steps(), (0, 1));
    // One clock: grains and fluid end each split step on the same time bits.
    assert_eq!(split.dem().time().to_bits(), split.time().to_bits());
    // Split past what is allowed: refused by name, as without splitting.
    let mut tight = split_case.build(GrainMotion::Free).unwrap();
    tight.set_max_split(1).unwrap();
    assert!(matches!(
        tight.step().unwrap_err(),
        CouplingError::Relaxation { .. }
    ));
}

#[test]
fn a_step_beyond_the_fluid_cfl_limit_is_refused_at_build() {
    // 400 sub-steps: 2e-4 s against the CFL limit 0.25 h / c_s = 2.5e-5 s.
    let case = Sedimentation {
        substeps: 400,
        ..Sedimentation::paper()
    };
    let e = case.build(GrainMotion::Held).unwrap_err().to_string();
    assert!(e.contains("cfl") || e.contains("CFL"), "{e}");
}

/// Mechanical energy (J) of the coupled system: the fluid's kinetic energy and its elastic
/// energy `V p^2 / (2 rho0 c_s^2)` per particle (second order in the density change; `V` the
/// particle's fluid volume `m / rho`), and the grains' kinetic energy.
fn mechanical_energy(sim: &quicksand::step::Simulation, rho0: f64, c_s: f64) -> f64 {
    let f = sim.fluid();
    let fluid: f64 = (0..f.len())
        .map(|i| {
            0.5 * f.mass[i] * f.velocity[i].length_squared()
                + f.mass[i] / f.density[i] * f.pressure[i].powi(2) / (2.0 * rho0 * c_s * c_s)
        })
        .sum();
    let g = sim.dem().state();
    let grains: f64 = (0..g.len())
        .map(|k| 0.5 * g.mass[k] * g.velocity[k].length_squared())
        .sum();
    fluid + grains
}

/// The largest mechanical energy in each block of 300 steps (about 10 periods of the wave),
/// relative to the start, for a standing acoustic wave in a periodic 24 mm box of fluid
/// (c_s 500 m/s, mu 6 Pa s) laden with free grains (a cubic lattice of 1.9 mm spheres 2 mm
/// apart, porosity 0.55, no contacts, no gravity), grains and fluid started together at
/// `1 mm/s sin(2 pi z / L)`. SPH step 1.2e-6 s (2 DEM sub-steps), within the CFL limit
/// (1.85e-6 s) and half the fluid's drag relaxation time (1.6e-6 s).
fn laden_acoustic_wave_energy() -> Vec<f64> {
    use glam::DVec3;
    use quicksand::coupling::exchange::ExchangeParams;
    use quicksand::dem::{DemConfig, DemSystem, GrainInit, ShapeLibrary};
    use quicksand::domain::Domain;
    use quicksand::scenario::fill::{fluid_at_pressure, lattice_points, porosity_of};
    use quicksand::sph::{SphParams, Tait, WallSet};
    use quicksand::step::{CoupledConfig, Simulation};
    let l = 0.024;
    let (rho0, c_s) = (1000.0, 500.0);
    let domain = Domain::new(DVec3::ZERO, DVec3::splat(l), [true; 3]).unwrap();
    let params = SphParams {
        c_s,
        mu: 6.0,
        gravity: DVec3::ZERO,
        ..SphParams::paper()
    };
    let mut library = ShapeLibrary::new();
    let shape = library.add_sphere(0.00095).unwrap();
    let mut inits = Vec::new();
    for k in 0..12 {
        for j in 0..12 {
            for i in 0..12 {
                let x = (DVec3::new(i as f64, j as f64, k as f64) + 0.5) * 0.002;
                inits.push(GrainInit::at_rest(inits.len() as u64, shape, x, 2650.0));
            }
        }
    }
    let mut config = DemConfig::new(domain, 6e-7);
    config.gravity = DVec3::ZERO;
    let dem = DemSystem::new(config, library, &inits, Vec::new()).unwrap();
    let exchange = ExchangeParams::default();
    let points = lattice_points(&domain, params.dp, 0.0, l);
    let porosity = porosity_of(&domain, &params, &dem, &points, exchange, &[]).unwrap();
    let eos = Tait::new(rho0, c_s);
    let fluid = fluid_at_pressure(points, porosity, params.dp, &eos, |_| 0.0).unwrap();
    let config = CoupledConfig {
        substeps: 2,
        exchange,
        ..CoupledConfig::default()
    };
    let mut sim = Simulation::new(params, fluid, WallSet::none(), dem, config, Vec::new()).unwrap();
    let wave = |x: DVec3| DVec3::Z * (1e-3 * (2.0 * std::f64::consts::PI * x.z / l).sin());
    let f = sim.fluid_mut();
    for i in 0..f.len() {
        f.velocity[i] = wave(f.position[i]);
    }
    let st = sim.dem_mut().state_mut();
    for k in 0..st.len() {
        st.velocity[k] = wave(st.position[k]);
    }
    let e0 = mechanical_energy(&sim, rho0, c_s);
    let mut blocks = vec![0.0f64; 5];
    for k in 0..1500 {
        sim.step().unwrap();
        let b = &mut blocks[k / 300];
        *b = b.max(mechanical_energy(&sim, rho0, c_s) / e0);
    }
    blocks
}

/// Nothing works on the laden wave from outside, and the linearised continuum equations of the
/// model (Eqs. 1-2 with the drag of Eqs. 19, 22 and 25) have only decaying modes here (the
/// box's fundamental decays at 1.5e4 /s, the shorter waves faster), so the energy must fall
/// from block to block. A coupling whose pressure lags the grains by one step (the porosity of
/// Eq. 10 taken before the DEM sub-steps, `step` module doc) fails this: its block maxima
/// were 0.988, 0.026, 0.010, 0.019, 0.037 of the start (this one: 0.984, 6.1e-3, 1.1e-3,
/// 4.4e-4, 2.3e-4).
#[test]
fn a_grain_laden_acoustic_wave_loses_energy() {
    let blocks = laden_acoustic_wave_energy();
    println!("largest mechanical energy per 300 steps, relative to the start: {blocks:?}");
    for w in blocks.windows(2) {
        assert!(
            w[1] < w[0],
            "the energy grew from block to block: {blocks:?}"
        );
    }
}

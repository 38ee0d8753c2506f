//! The coupled loop's contracts: bit-identical results for any thread count, and steps the
//! explicit exchange cannot resolve refused with the limit named.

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
fn a_step_beyond_the_fluid_cfl_limit_is_refused_at_build() {
    // 400 sub-steps: 2e-4 s against the CFL limit 0.25 h / c_s = 2.5e-5 s.
    let case = Sedimentation {
        substeps: 400,
        ..Sedimentation::paper()
    };
    let e = case.build(GrainMotion::Held).unwrap_err().to_string();
    assert!(e.contains("cfl") || e.contains("CFL"), "{e}");
}

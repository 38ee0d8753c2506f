//! A saturated deposit driven from code: the committed 1,200-block deposit under its pore fluid
//! at 30 g (the paper's fluid, Table 1 grains). The fluid first relaxes for 1 ms with the
//! grains held (its velocities damped, as the static-deposit validation does: the fluid starts
//! hydrostatic on a lattice, not in equilibrium with the grains), then 1 ms of coupled steps
//! with the grains free, printing the time, the grains' largest speed and the base's load
//! every 0.1 ms.
//!
//! ```sh
//! cargo run --release --example saturated_deposit
//! ```
use quicksand::scenario::saturated::Saturation;
use quicksand::step::GrainMotion;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = format!(
        "{}/fixtures/deposit_1200_resettled.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let deposit = quicksand::io::deposit::load(Path::new(&path))?;
    let mut saturation = Saturation::paper();
    // The fixture records its 60,000 re-settling steps: nothing is repeated.
    saturation.resettle_steps = 60_000;
    let (mut sim, surface) = saturation.build(&deposit, GrainMotion::Held)?;
    println!(
        "{} grains, {} fluid particles, free surface at {:.1} mm, SPH step {:.2e} s",
        sim.dem().state().len(),
        sim.fluid().position.len(),
        surface * 1e3,
        sim.dt()
    );
    // The fluid relaxes around the held grains, its velocities damped at 2e-4 s.
    let damp = (-sim.dt() / 2e-4).exp();
    while sim.time() < 1e-3 {
        sim.step()?;
        sim.fluid_mut().velocity.iter_mut().for_each(|v| *v *= damp);
    }
    sim.set_grain_motion(GrainMotion::Free);
    println!(
        "{:>9} {:>16} {:>12}",
        "t (ms)", "max |v| (m/s)", "base load (N)"
    );
    let report_every = (1e-4 / sim.dt()).round() as u64;
    while sim.time() < 2e-3 {
        // One loop of paper Section 2.4: exchange, N DEM sub-steps, porosity, one SPH step.
        sim.step()?;
        if sim.steps() % report_every == 0 {
            let grains = sim.dem().state();
            let vmax = grains
                .velocity
                .iter()
                .map(|v| v.length())
                .fold(0.0, f64::max);
            let base = sim.dem().wall_forces().first().map_or(0.0, |f| -f.z);
            println!("{:>9.3} {vmax:>16.3e} {base:>12.4}", sim.time() * 1e3);
        }
    }
    Ok(())
}

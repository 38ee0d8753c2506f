//! Probe of Fig. 3's slow swing (issue 5): the cloud case of `LAYERS` layers, free and held
//! runs for `T` seconds from the same damped start, printing every `EVERY` steps (as CSV) the
//! normalised base and top excess pressures (as `validate::sedimentation::fig3`), and, free run
//! minus held run, the fluid's vertical momentum and the vertical force on the fluid from the
//! grains (both per unit section, normalised by the grains' buoyant weight over the section),
//! the mean porosity, density and height of the base row, and the grains' mean speed:
//!
//! ```sh
//! cargo run --release --example fig3_probe -- LAYERS T EVERY > probe.csv   # e.g. 4 0.3 50
//! ```
use quicksand::scenario::sedimentation::Sedimentation;
use quicksand::step::{GrainMotion, Simulation};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let layers: usize = a.get(1).map(|s| s.parse().unwrap()).unwrap_or(4);
    let duration: f64 = a.get(2).map(|s| s.parse().unwrap()).unwrap_or(0.3);
    let every: u64 = a.get(3).map(|s| s.parse().unwrap()).unwrap_or(50);
    let case = if layers == 0 {
        Sedimentation::paper()
    } else {
        Sedimentation::cloud(layers)
    };
    let mut start = case.build(GrainMotion::Held).unwrap();
    let damp = (-start.dt() / 1e-3).exp();
    while start.time() < 0.01 - 0.5 * start.dt() {
        start.step().unwrap();
        start
            .fluid_mut()
            .velocity
            .iter_mut()
            .for_each(|v| *v *= damp);
    }
    let fluid = start.fluid().clone();
    let mut free = case
        .build_with_fluid(GrainMotion::Free, Some(fluid.clone()))
        .unwrap();
    let mut held = case
        .build_with_fluid(GrainMotion::Held, Some(fluid))
        .unwrap();
    let f = free.fluid();
    let rows = |z: f64| {
        (0..f.len())
            .filter(|&i| (f.position[i].z - z).abs() < 0.25 * case.dp)
            .collect::<Vec<_>>()
    };
    let (base, top) = (rows(0.5 * case.dp), rows(case.depth - 1.5 * case.dp));
    let signal = case.buoyant_weight_pressure();
    let area = case.side * case.side;
    let rho_g = case.rho_f * case.g;
    let mean = |s: &Simulation, r: &[usize], q: &dyn Fn(&Simulation, usize) -> f64| {
        r.iter().map(|&i| q(s, i)).sum::<f64>() / r.len() as f64
    };
    let excess = |s: &Simulation, i: usize| {
        s.fluid().pressure[i] - rho_g * (case.depth - s.fluid().position[i].z)
    };
    let momentum = |s: &Simulation| {
        let f = s.fluid();
        (0..f.len())
            .map(|i| f.mass[i] * f.velocity[i].z)
            .sum::<f64>()
    };
    let force = |s: &Simulation| s.fluid().external_force.iter().map(|v| v.z).sum::<f64>();
    println!("t,base,top,momentum_z,force_z,base_porosity,base_density,base_height,grain_speed");
    let t0 = free.time();
    let mut k = 0u64;
    while free.time() - t0 < duration - 0.5 * free.dt() {
        free.step().unwrap();
        held.step().unwrap();
        k += 1;
        if !k.is_multiple_of(every) {
            continue;
        }
        let d = |q: &dyn Fn(&Simulation, usize) -> f64, r: &[usize]| {
            mean(&free, r, q) - mean(&held, r, q)
        };
        let speed = free
            .dem()
            .state()
            .velocity
            .iter()
            .map(|v| -v.z)
            .sum::<f64>()
            / case.grains.len() as f64;
        println!(
            "{:.5},{:.4},{:.4},{:.5e},{:.4},{:.4e},{:.4e},{:.4e},{:.4e}",
            free.time() - t0,
            d(&excess, &base) / signal,
            d(&excess, &top) / signal,
            (momentum(&free) - momentum(&held)) / (area * signal),
            (force(&free) - force(&held)) / (area * signal),
            d(&|s, i| s.fluid().porosity[i], &base),
            d(&|s, i| s.fluid().density[i], &base),
            d(&|s, i| s.fluid().position[i].z, &base),
            speed
        );
    }
}

//! Probe of the static saturated deposit (issue 5): the committed fixture tiled `NX x NX`,
//! saturated ([`Saturation::build`] with `RESETTLE` buoyant re-settling steps), `HELD` SPH steps
//! with the grains held (fluid velocities damped over the first 1,666), then `FREE` steps with
//! the grains free. Prints, every 400 steps, the fluid's and the grains' largest speeds and each
//! fluid row's mean pressure change (Pa) since the start of its phase:
//!
//! ```sh
//! cargo run --release --example static_deposit_probe -- NX HELD FREE RESETTLE [DEPOSIT]   # e.g. 2 833 5000 20000
//! ```
//!
//! With `DEPOSIT` (a deposit file, e.g. `fixtures/deposit_1200_resettled.json`) that deposit
//! is used as it is instead of the tiled fixture (`NX` is then ignored); a seventh argument sets
//! the DEM sub-steps per SPH step (default 2: the SPH step is that many DEM steps of 6e-7 s).
//!
//! Environment: `PROBE_DETAIL=1` adds, per report, the rms excess and its lateral part, the
//! fluid's and grains' mean vertical velocity per row, and the fastest grain and fluid
//! particle; `PROBE_FINE=FROM:EVERY` reports every EVERY steps from step FROM (how the 7 kHz
//! mode of issue 5 was found: `step` module doc). Diagnostic switches: `PROBE_CORRECTION=off|
//! exact` (kernel correction), `PROBE_GRAVITY=s` (scales gravity; pass RESETTLE 0 with it),
//! `PROBE_MU=mu` (viscosity, Pa s), `PROBE_BACKGROUND=off` (no hydrostatic background).
use quicksand::io;
use quicksand::scenario::saturated::{Saturation, tiled};
use quicksand::step::GrainMotion;
use std::path::Path;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let nx: usize = a.get(1).map(|s| s.parse().unwrap()).unwrap_or(2);
    let held_steps: u64 = a.get(2).map(|s| s.parse().unwrap()).unwrap_or(4000);
    let free_steps: u64 = a.get(3).map(|s| s.parse().unwrap()).unwrap_or(0);
    let resettle: u64 = a.get(4).map(|s| s.parse().unwrap()).unwrap_or(20000);
    let d = match a.get(5) {
        Some(path) => io::deposit::load(Path::new(path)).unwrap(),
        None => tiled(
            &io::deposit::load(Path::new("fixtures/deposit_300_12mm.json")).unwrap(),
            nx,
            nx,
        )
        .unwrap(),
    };
    let mut sat = Saturation::paper();
    sat.resettle_steps = resettle;
    // `PROBE_CORRECTION=off|exact` picks the SPH kernel correction (default: renormalised).
    match std::env::var("PROBE_CORRECTION").as_deref() {
        Ok("off") => sat.sph.correction = quicksand::sph::KernelCorrection::Off,
        Ok("exact") => sat.sph.correction = quicksand::sph::KernelCorrection::RenormalisedExact,
        _ => {}
    }
    // `PROBE_GRAVITY=s` scales the fluid's gravity (a diagnostic: pass RESETTLE 0 with it).
    if let Some(scale) = std::env::var("PROBE_GRAVITY")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
    {
        sat.sph.gravity *= scale;
    }
    // `PROBE_MU=mu` sets the fluid's viscosity (Pa s; a diagnostic).
    if let Some(mu) = std::env::var("PROBE_MU")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
    {
        sat.sph.mu = mu;
    }
    // `PROBE_BACKGROUND=off` drops the hydrostatic background of the pair sums (the scheme of
    // before it, whose pore fluid grows: `sph::forces` module doc).
    if std::env::var("PROBE_BACKGROUND").as_deref() == Ok("off") {
        sat.hydrostatic_background = false;
    }
    if let Some(n) = a.get(6) {
        sat.substeps = n.parse().unwrap();
    }
    let t = std::time::Instant::now();
    let (mut sim, surface) = sat.build(&d, GrainMotion::Held).unwrap();
    println!(
        "built in {:.1} s: {} grains, {} fluid, surface {surface}",
        t.elapsed().as_secs_f64(),
        d.state.len(),
        sim.fluid().len()
    );
    let dp = 0.004;
    let nrow = (surface / dp).round() as usize;
    let rowp = |sim: &quicksand::step::Simulation| {
        let mut s = vec![0.0; nrow];
        let mut c = vec![0usize; nrow];
        for i in 0..sim.fluid().len() {
            let k = ((sim.fluid().position[i].z / dp).floor() as usize).min(nrow - 1);
            s[k] += sim.fluid().pressure[i];
            c[k] += 1;
        }
        s.iter()
            .zip(&c)
            .map(|(a, &b)| a / b.max(1) as f64)
            .collect::<Vec<f64>>()
    };
    let damp = (-sim.dt() / 2e-4).exp();
    let mut p0 = rowp(&sim);
    let mut pp0 = sim.fluid().pressure.clone();
    let rows: Vec<String> = p0.iter().map(|v| format!("{v:.0}")).collect();
    println!(
        "row mean pressure (Pa, 4 mm rows from the base): {}",
        rows.join(" ")
    );
    let detail = std::env::var("PROBE_DETAIL").is_ok();
    // `PROBE_FINE=FROM:EVERY` reports every EVERY steps from step FROM on.
    let (fine_from, fine_every) = std::env::var("PROBE_FINE")
        .ok()
        .and_then(|v| {
            let (a, b) = v.split_once(':')?;
            Some((a.parse::<u64>().ok()?, b.parse::<u64>().ok()?.max(1)))
        })
        .unwrap_or((u64::MAX, 400));
    for k in 0..held_steps + free_steps {
        if k == held_steps {
            sim.set_grain_motion(GrainMotion::Free);
            p0 = rowp(&sim);
            pp0 = sim.fluid().pressure.clone();
        }
        if let Err(e) = sim.step() {
            println!("step {k}: {e}");
            return;
        }
        if k < held_steps.min(1666) {
            sim.fluid_mut().velocity.iter_mut().for_each(|v| *v *= damp);
        }
        let every = if k >= fine_from { fine_every } else { 400 };
        if k % every == 0 || k + 1 == held_steps + free_steps {
            let p = rowp(&sim);
            let ex: Vec<String> = p
                .iter()
                .zip(&p0)
                .map(|(a, b)| format!("{:.1}", a - b))
                .collect();
            let vg = sim
                .dem()
                .state()
                .velocity
                .iter()
                .map(|v| v.length())
                .fold(0.0, f64::max);
            println!(
                "step {k} t {:.4} vmax {:.2e} grain vmax {:.2e} excess {}",
                sim.time(),
                sim.fluid().max_speed(),
                vg,
                ex.join(" ")
            );
            if detail {
                print_detail(&sim, &pp0, nrow, dp);
            }
        }
    }
    println!("wall {:.1} s", t.elapsed().as_secs_f64());
}

/// With `PROBE_DETAIL` set: the rms of the per-particle excess and of its part off the row
/// means (a lateral mode), and the fluid's and the grains' mean vertical velocity per 4 mm
/// layer (um/s).
fn print_detail(sim: &quicksand::step::Simulation, pp0: &[f64], nrow: usize, dp: f64) {
    let f = sim.fluid();
    let mut rs = vec![0.0; nrow];
    let mut rc = vec![0usize; nrow];
    let mut fv = vec![0.0; nrow];
    let row = |z: f64| ((z / dp).floor().max(0.0) as usize).min(nrow - 1);
    let excess = |i: usize| f.pressure[i] - pp0[i];
    for (i, x) in f.position.iter().enumerate() {
        let k = row(x.z);
        rs[k] += excess(i);
        fv[k] += f.velocity[i].z;
        rc[k] += 1;
    }
    let mut resid = 0.0f64;
    let mut total = 0.0f64;
    for (i, x) in f.position.iter().enumerate() {
        let k = row(x.z);
        let e = excess(i);
        total += e * e;
        let r = e - rs[k] / rc[k].max(1) as f64;
        resid += r * r;
    }
    let st = sim.dem().state();
    let mut gv = vec![0.0; nrow];
    let mut gc = vec![0usize; nrow];
    for k in 0..st.len() {
        let l = row(st.position[k].z);
        gv[l] += st.velocity[k].z;
        gc[l] += 1;
    }
    let fast = (0..st.len())
        .max_by(|&a, &b| st.velocity[a].length().total_cmp(&st.velocity[b].length()))
        .unwrap_or(0);
    if let Some(c) = sim.exchange().grains().get(fast) {
        println!(
            "    fastest grain {} at {:?} m, v {:?} m/s, fluid force {:?} N (drag {:?}), weight {:.3e} N",
            st.id[fast],
            st.position[fast]
                .to_array()
                .map(|v| (v * 1e4).round() / 1e4),
            st.velocity[fast].to_array().map(|v| format!("{v:.2e}")),
            c.force.to_array().map(|v| format!("{v:.2e}")),
            c.drag.to_array().map(|v| format!("{v:.2e}")),
            st.mass[fast] * sim.dem().config().gravity.length()
        );
    }
    let ffast = (0..f.len())
        .max_by(|&a, &b| f.velocity[a].length().total_cmp(&f.velocity[b].length()))
        .unwrap_or(0);
    println!(
        "    fastest fluid {} at {:?} m, v {:?} m/s, porosity {:.4}, excess {:.2} Pa",
        ffast,
        f.position[ffast]
            .to_array()
            .map(|v| (v * 1e4).round() / 1e4),
        f.velocity[ffast].to_array().map(|v| format!("{v:.2e}")),
        f.porosity[ffast],
        excess(ffast)
    );
    let n = f.len() as f64;
    let fmt = |v: &[f64], c: &[usize]| {
        v.iter()
            .zip(c)
            .map(|(a, &b)| format!("{:.2}", 1e6 * a / b.max(1) as f64))
            .collect::<Vec<_>>()
            .join(" ")
    };
    println!(
        "    excess rms {:.3} Pa, lateral rms {:.3} Pa; fluid vz {}; grain vz {}",
        (total / n).sqrt(),
        (resid / n).sqrt(),
        fmt(&fv, &rc),
        fmt(&gv, &gc)
    );
}

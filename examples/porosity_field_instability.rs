//! The instability of a fluid in a fixed porosity field, and its cure (issue 5).
//!
//! A 24 x 24 mm porous column at 30 g, c_s = 500 m/s, with the porosity profile of a deposit
//! near its base (0.53 in the first row, about 0.44 through the soil, a smooth rise to 1 at the
//! soil surface near 17 mm) and the buoyancy reaction `m g (1 - n) / n`. Three ways to give the
//! fluid its porosity (`cargo run --release --example porosity_field_instability -- MODE`):
//!
//! - `carried`: each particle keeps the porosity it started with (as the pure-SPH tests do):
//!   stays at rest;
//! - `no-gradient`: the porosity re-evaluated at each particle's present position before every
//!   step, as Eq. 10 does with held grains, but no gradient given: continuity then does not see
//!   the particle's passage through the field, its pressure follows `-c_s^2 rho dn/n`, and the
//!   column blows up within about 2.5 ms;
//! - `field` (the default): the same with the field's gradient (`FluidState::porosity_gradient`,
//!   `sph::integrator` module doc): stays at rest, speeds about 1e-5 m/s.
//!
//! It prints the largest speed every 0.5 ms over 12 ms (1 ms of damped start, then free).
use glam::DVec3;
use quicksand::domain::Domain;
use quicksand::scenario::fill::{fixed_base, fluid_at_pressure, hydrostatic, lattice_points};
use quicksand::sph::{Solver, SphParams, Tait};

fn field(x: DVec3) -> f64 {
    let soil = 0.5 * (1.0 - ((x.z - 0.017) / 0.002).tanh());
    1.0 - 0.56 * soil + 0.09 * (-(x.z / 0.003).powi(2)).exp()
}

fn gradient(x: DVec3) -> DVec3 {
    let e = 1e-7;
    let mut g = DVec3::ZERO;
    for k in 0..3 {
        let mut s = DVec3::ZERO;
        s[k] = e;
        g[k] = (field(x + s) - field(x - s)) / (2.0 * e);
    }
    g
}

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_else(|| "field".into());
    let (eulerian, with_gradient) = match mode.as_str() {
        "carried" => (false, false),
        "no-gradient" => (true, false),
        "field" => (true, true),
        other => {
            eprintln!("unknown mode {other:?}: carried, no-gradient or field");
            std::process::exit(2);
        }
    };
    let p = SphParams::paper();
    let domain = Domain::new(
        DVec3::ZERO,
        DVec3::new(0.024, 0.024, 0.05),
        [true, true, false],
    )
    .expect("valid box");
    let surface = 0.032;
    let pts = lattice_points(&domain, p.dp, 0.0, surface);
    let n: Vec<f64> = pts.iter().map(|x| field(*x)).collect();
    let eos = Tait::new(p.rho0, p.c_s);
    let mut s = fluid_at_pressure(pts, n, p.dp, &eos, hydrostatic(p.rho0, p.gravity, surface))
        .expect("valid fluid");
    for i in 0..s.len() {
        let n = s.porosity[i];
        s.external_force[i] = s.mass[i] * p.gravity * (1.0 - n) / n;
    }
    let mut walls = fixed_base(&domain, &p).expect("valid wall");
    let mut solver = Solver::new(&domain, p, &s, &mut walls).expect("valid solver");
    let dt = 1.2e-6;
    let damp = (-dt / 2e-4f64).exp();
    for k in 0..10_000 {
        if eulerian {
            if with_gradient {
                s.porosity_gradient.resize(s.len(), DVec3::ZERO);
            }
            for i in 0..s.len() {
                let x = s.position[i];
                let n = field(x);
                s.porosity[i] = n;
                s.external_force[i] = s.mass[i] * p.gravity * (1.0 - n) / n;
                if with_gradient {
                    s.porosity_gradient[i] = gradient(x);
                }
            }
        }
        if let Err(e) = solver.step(&mut s, &mut walls, dt) {
            println!("step {k} (t = {:.4} s): {e}", s.time);
            return;
        }
        if k < 833 {
            s.velocity.iter_mut().for_each(|v| *v *= damp);
        }
        if k % 416 == 0 {
            println!("t {:.4} s: largest speed {:.3e} m/s", s.time, s.max_speed());
        }
    }
}

//! Reproduces, in the fluid alone, the instability of a deposit under its fluid (issue 5, open).
//!
//! A 24 x 24 mm porous column at 30 g, c_s = 500 m/s, with the porosity profile of a deposit
//! near its base (0.53 in the first row, 0.47, 0.44, then up to 1 above the soil) and the
//! buoyancy reaction `m g (1 - n) / n`:
//!
//! - `cargo run --release --example porosity_field_instability -- 0.0`: porosity carried by the
//!   particles (as the SPH tests do): stays at rest (speeds about 4e-5 m/s over 4.3 ms);
//! - `... -- 0.0 E`: porosity re-evaluated at each particle's present position from the fixed
//!   field, as Eq. 10 does with held grains: blows up after about 2.5 ms.
//!
//! A particle that moves through a fixed porosity field keeps its superficial density `rs`, so
//! its intrinsic density `rs / n(x)` and pressure change by `c_s^2 rho (dn/n)`; where
//! `(ln n)''` is positive this acts as a negative stiffness of growth rate about
//! `c_s sqrt((ln n)'' / n)` (4e4 /s here; 1.2e4 /s measured, and the time to blow up halves
//! when c_s doubles). The second argument switches to that Eulerian porosity; the first adds
//! a lateral porosity wobble of that amplitude.
use glam::DVec3;
use quicksand::domain::Domain;
use quicksand::scenario::fill::{fixed_base, fluid_at_pressure, hydrostatic, lattice_points};
use quicksand::sph::{Solver, SphParams, Tait};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let lateral: f64 = a.get(1).map(|s| s.parse().unwrap()).unwrap_or(0.0);
    let p = SphParams::paper();
    let domain = Domain::new(
        DVec3::ZERO,
        DVec3::new(0.024, 0.024, 0.05),
        [true, true, false],
    )
    .unwrap();
    let surface = 0.032;
    let pts = lattice_points(&domain, p.dp, 0.0, surface);
    let field = move |x: DVec3| {
        // Smooth in z (piecewise linear through the row values).
        let zs = [0.002, 0.006, 0.010, 0.014, 0.018, 0.022];
        let ns = [0.53, 0.47, 0.44, 0.48, 0.75, 1.0];
        let mut base = 1.0;
        if x.z <= zs[0] {
            base = ns[0];
        }
        for k in 0..5 {
            if x.z > zs[k] && x.z <= zs[k + 1] {
                let t = (x.z - zs[k]) / (zs[k + 1] - zs[k]);
                base = ns[k] + t * (ns[k + 1] - ns[k]);
            }
        }
        let wobble = lateral * ((x.x * 700.0).sin() * (x.y * 900.0).cos());
        if base < 1.0 { base + wobble } else { base }
    };
    let eulerian = a.get(2).is_some();
    let n: Vec<f64> = pts.iter().map(|x| field(*x)).collect();
    let eos = Tait::new(p.rho0, p.c_s);
    let mut s =
        fluid_at_pressure(pts, n, p.dp, &eos, hydrostatic(p.rho0, p.gravity, surface)).unwrap();
    for i in 0..s.len() {
        let n = s.porosity[i];
        s.external_force[i] = s.mass[i] * p.gravity * (1.0 - n) / n;
    }
    let mut walls = fixed_base(&domain, &p).unwrap();
    let mut solver = Solver::new(&domain, p, &s, &mut walls).unwrap();
    let dt = 1.2e-6;
    let damp = (-dt / 2e-4f64).exp();
    for k in 0..4000 {
        if eulerian {
            for i in 0..s.len() {
                let n = field(s.position[i]);
                s.porosity[i] = n;
                s.external_force[i] = s.mass[i] * p.gravity * (1.0 - n) / n;
            }
        }
        solver.step(&mut s, &mut walls, dt).unwrap_or_else(|e| {
            println!("step {k}: {e}");
            std::process::exit(0)
        });
        if k < 833 {
            s.velocity.iter_mut().for_each(|v| *v *= damp);
        }
        if k % 400 == 0 {
            println!("step {k} t {:.4} vmax {:.3e}", s.time, s.max_speed());
        }
    }
}

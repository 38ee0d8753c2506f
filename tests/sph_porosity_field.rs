//! A porous column at rest under a fixed porosity *field* (the fluid of a saturated
//! deposit with its grains held), 30 g, c_s = 500 m/s, the paper's resolution.
//!
//! The porosity is a field of space re-evaluated at every particle's present position before
//! every step, with its gradient, as the coupling does with Eq. 10: denser than the mean at the
//! base row (0.53, as Eq. 10 gives it there), about 0.44 through the soil with a lateral
//! ripple, and a smooth rise to 1 over a few millimetres at the soil surface. The grains'
//! buoyancy reaction `m g (1 - n) / n` is the external force. The exact solution is the fluid
//! at rest with `P = rho_0 |g| (surface - z)`.
//!
//! Without the field treatment of continuity (`sph::integrator` module doc: the porosity moved
//! along its gradient and the particle's passage through the field) this column blew up within
//! 2.5 ms (speeds of metres per second); with the wall dummies' own velocity in place of their
//! Eq. 14 velocity in continuity its acoustic energy grew tenfold per 1.2 ms. The assertions
//! are that the free column stays at rest (speeds far below the 1e-3 m/s those runs passed
//! within 5 ms) and hydrostatic.

use glam::DVec3;
use quicksand::domain::Domain;
use quicksand::scenario::fill::{fixed_base, fluid_at_pressure, hydrostatic, lattice_points};
use quicksand::sph::{FluidState, Solver, SphParams, Tait, WallSet};

const SIDE: f64 = 0.024;
const SURFACE: f64 = 0.032;

/// The porosity field (dimensionless).
fn field(x: DVec3) -> f64 {
    let soil = 0.5 * (1.0 - ((x.z - 0.017) / 0.002).tanh());
    let k = std::f64::consts::TAU / SIDE;
    let ripple = 0.03 * (k * x.x).sin() * (k * x.y).cos();
    1.0 - soil * (0.56 - ripple) + 0.09 * (-(x.z / 0.003).powi(2)).exp()
}

/// Its gradient (1/m), by central differences of the closed form.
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

/// Re-evaluates the field at the particles, as the coupling does before each step.
fn evaluate(s: &mut FluidState, p: &SphParams) {
    s.porosity_gradient.resize(s.len(), DVec3::ZERO);
    for i in 0..s.len() {
        let x = s.position[i];
        let n = field(x);
        s.porosity[i] = n;
        s.porosity_gradient[i] = gradient(x);
        s.external_force[i] = s.mass[i] * p.gravity * (1.0 - n) / n;
    }
}

/// The column at hydrostatic pressure with its base wall and solver (the field not yet
/// evaluated at the particles), and its lowest porosity.
fn column(p: SphParams) -> (FluidState, WallSet, Solver, f64) {
    let domain = Domain::new(
        DVec3::ZERO,
        DVec3::new(SIDE, SIDE, 0.05),
        [true, true, false],
    )
    .unwrap();
    let pts = lattice_points(&domain, p.dp, 0.0, SURFACE);
    let n: Vec<f64> = pts.iter().map(|x| field(*x)).collect();
    let n_min = n.iter().cloned().fold(1.0, f64::min);
    let eos = Tait::new(p.rho0, p.c_s);
    let s = fluid_at_pressure(pts, n, p.dp, &eos, hydrostatic(p.rho0, p.gravity, SURFACE)).unwrap();
    let mut walls = fixed_base(&domain, &p).unwrap();
    let solver = Solver::new(&domain, p, &s, &mut walls).unwrap();
    (s, walls, solver, n_min)
}

#[test]
fn a_column_in_a_fixed_porosity_field_stays_at_rest_and_hydrostatic() {
    let p = SphParams::paper();
    let (mut s, mut walls, mut solver, n_min) = column(p);
    assert!(n_min < 0.45);
    let g = p.gravity.length();
    evaluate(&mut s, &p);
    let dt = 1.2e-6;
    // 1 ms of relaxed start (velocities damped with a 0.2 ms time constant: the lattice start
    // is not the discrete equilibrium), then 8 ms free.
    let relax = 833;
    let free = 6667;
    let damp = (-dt / 2e-4f64).exp();
    let (mut v_free, mut p_err): (f64, f64) = (0.0, 0.0);
    for k in 0..relax + free {
        evaluate(&mut s, &p);
        solver.step(&mut s, &mut walls, dt).unwrap();
        if k < relax {
            s.velocity.iter_mut().for_each(|v| *v *= damp);
            continue;
        }
        v_free = v_free.max(s.max_speed());
        if k % 500 == 0 || k + 1 == relax + free {
            // Row means of the pressure against rho_0 |g| (surface - z), below the top two
            // rows (the free surface's truncated support).
            for row in 0..6 {
                let z = (row as f64 + 0.5) * p.dp;
                let (sum, count) = (0..s.len())
                    .filter(|&i| (s.position[i].z - z).abs() < 0.5 * p.dp)
                    .fold((0.0, 0), |(a, c), i| (a + s.pressure[i], c + 1));
                let reference = p.rho0 * g * (SURFACE - z);
                p_err = p_err.max((sum / count as f64 / reference - 1.0).abs());
            }
        }
    }
    println!(
        "porosity field column: largest speed over 8 ms free {v_free:.2e} m/s, largest row \
         pressure error {:.3} %",
        100.0 * p_err
    );
    assert!(v_free < 1e-4, "the column moves: {v_free} m/s");
    assert!(p_err < 0.01, "row pressure off hydrostatic by {p_err}");
}

#[test]
fn a_bad_porosity_gradient_is_refused_by_name() {
    let (mut s, mut walls, mut solver, _) = column(SphParams::paper());
    // One gradient short.
    s.porosity_gradient = vec![DVec3::ZERO; s.len() - 1];
    let e = solver
        .step(&mut s, &mut walls, 1e-6)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("porosity_gradient") && e.contains(&format!("{}", s.len())),
        "{e}"
    );
    assert!(s.validate().is_err());
    // Not finite.
    s.porosity_gradient = vec![DVec3::ZERO; s.len()];
    s.porosity_gradient[7].z = f64::NAN;
    let e = solver
        .step(&mut s, &mut walls, 1e-6)
        .unwrap_err()
        .to_string();
    assert!(e.contains("porosity_gradient") && e.contains("id 7"), "{e}");
}

/// The largest speed (m/s) in each block of 5 ms after 1 ms of relaxed start, for the column
/// above with viscosity `mu` (Pa s) and step `dt` (s).
fn block_maxima(mu: f64, dt: f64, blocks: usize) -> Vec<f64> {
    let p = SphParams {
        mu,
        ..SphParams::paper()
    };
    let (mut s, mut walls, mut solver, _) = column(p);
    evaluate(&mut s, &p);
    let (relax, block) = ((1e-3 / dt).round() as usize, (5e-3 / dt).round() as usize);
    let damp = (-dt / 2e-4f64).exp();
    let mut maxima = vec![0.0f64; blocks];
    for k in 0..relax + block * blocks {
        evaluate(&mut s, &p);
        solver.step(&mut s, &mut walls, dt).unwrap();
        if k < relax {
            s.velocity.iter_mut().for_each(|v| *v *= damp);
        } else {
            let b = (k - relax) / block;
            maxima[b] = maxima[b].max(s.max_speed());
        }
    }
    maxima
}

#[test]
fn pressure_waves_of_the_column_do_not_grow_up_to_the_cfl_limit() {
    // The integrator moves the density like a position (Stormer-Verlet for the pair of
    // velocity and density, `sph::integrator` module doc), so without viscosity the column's
    // pressure waves keep their amplitude, and with it they decay, at any step inside the CFL
    // limit (here 1.64e-6 s, at the lowest porosity 0.43). The exact solution is rest; the
    // start leaves waves of about 2e-5 m/s. The scheme before this one (Heun's method for
    // that pair) failed both checks on this column: without viscosity at 1.2e-6 s its block
    // maxima grew from 3.1e-5 to 7.6e-3 m/s in 30 ms, and with the paper's viscosity at
    // 1.6e-6 s a particle crossed the base wall before the 25 ms were out.
    let show = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.2e}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let inviscid = block_maxima(0.0, 1.2e-6, 6);
    let viscous = block_maxima(SphParams::paper().mu, 1.6e-6, 4);
    println!(
        "largest speed per 5 ms block (m/s): mu = 0 at 1.2e-6 s {}; mu = 0.6 Pa s at 1.6e-6 s {}",
        show(&inviscid),
        show(&viscous)
    );
    assert!(
        inviscid.iter().all(|&v| v < 1.25 * inviscid[0]),
        "inviscid waves grow: {}",
        show(&inviscid)
    );
    assert!(
        viscous.windows(2).all(|w| w[1] < w[0]),
        "viscous waves do not decay: {}",
        show(&viscous)
    );
}

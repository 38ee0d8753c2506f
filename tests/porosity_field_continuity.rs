//! Continuity through a fixed porosity field: the fluid of a saturated deposit with its grains
//! held, reduced to the fluid alone (24 x 24 mm porous column at 30 g, c_s = 500 m/s, the
//! paper's resolution), with a porosity field of space re-evaluated at every particle's present
//! position before every step, as the coupling does with Eq. 10 for held grains.
//!
//! The field is a deposit's near its base: 0.53 in the first row, about 0.44 through the soil
//! and a smooth rise to 1 at the soil surface near 17 mm; the external force is the grains'
//! buoyancy reaction `m g (1 - n) / n`. The exact solution is the fluid at rest.
//!
//! A particle that moves through the field must keep its intrinsic density `rs / n`. The
//! volume form of Eq. 6 alone does not see a particle's own passage through the field, so
//! its pressure follows `-c_s^2 rho dn / n`, a force along the porosity gradient that grows
//! with the displacement; field-mode continuity (`sph::integrator` module doc, switched on by
//! [`FluidState::porosity_gradient`]) adds that passage. The test runs the column both ways:
//! given the field's gradient it stays at rest; without it (the control) it blows up within a
//! few milliseconds. The rippled column of `tests/sph_porosity_field.rs` checks the cured
//! column over longer runs and against hydrostatic pressure.

use glam::DVec3;
use quicksand::domain::Domain;
use quicksand::scenario::fill::{fixed_base, fluid_at_pressure, hydrostatic, lattice_points};
use quicksand::sph::{FluidState, Solver, SphParams, Tait};

/// Height of the fluid's free surface (m).
const SURFACE: f64 = 0.032;

/// The porosity field (dimensionless) at `x` (m).
fn field(x: DVec3) -> f64 {
    let soil = 0.5 * (1.0 - ((x.z - 0.017) / 0.002).tanh());
    1.0 - 0.56 * soil + 0.09 * (-(x.z / 0.003).powi(2)).exp()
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

/// Re-evaluates the field (and, `with_gradient`, its gradient) at the particles, with the
/// buoyancy reaction (N), as the coupling does before each step.
fn evaluate(s: &mut FluidState, p: &SphParams, with_gradient: bool) {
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

/// How a run of the column ended.
#[derive(Debug)]
struct Outcome {
    /// Largest fluid speed after the damped start (m/s).
    v_free: f64,
    /// Time (s) at which the run ended: its length, or the step the solver refused.
    end: f64,
    /// The solver's refusal, if any.
    refused: Option<String>,
}

/// The column at hydrostatic pressure, `relax` steps of damped start (velocities damped with
/// a 0.2 ms time constant: the lattice start is not the discrete equilibrium), then `free`
/// steps, all of 1.2e-6 s, the field re-evaluated before every step.
fn run_column(with_gradient: bool, relax: usize, free: usize) -> Outcome {
    let p = SphParams::paper();
    let domain = Domain::new(
        DVec3::ZERO,
        DVec3::new(0.024, 0.024, 0.05),
        [true, true, false],
    )
    .unwrap();
    let pts = lattice_points(&domain, p.dp, 0.0, SURFACE);
    let n: Vec<f64> = pts.iter().map(|x| field(*x)).collect();
    let eos = Tait::new(p.rho0, p.c_s);
    let mut s =
        fluid_at_pressure(pts, n, p.dp, &eos, hydrostatic(p.rho0, p.gravity, SURFACE)).unwrap();
    let mut walls = fixed_base(&domain, &p).unwrap();
    let mut solver = Solver::new(&domain, p, &s, &mut walls).unwrap();
    let dt = 1.2e-6;
    let damp = (-dt / 2e-4f64).exp();
    let mut v_free: f64 = 0.0;
    for k in 0..relax + free {
        evaluate(&mut s, &p, with_gradient);
        if let Err(e) = solver.step(&mut s, &mut walls, dt) {
            return Outcome {
                v_free: v_free.max(s.max_speed()),
                end: s.time,
                refused: Some(e.to_string()),
            };
        }
        if k < relax {
            s.velocity.iter_mut().for_each(|v| *v *= damp);
        } else {
            v_free = v_free.max(s.max_speed());
        }
    }
    Outcome {
        v_free,
        end: s.time,
        refused: None,
    }
}

#[test]
fn continuity_follows_a_particle_through_a_fixed_porosity_field() {
    // 1 ms of damped start, then 4 ms free.
    let (relax, free) = (833, 3333);
    let p = SphParams::paper();
    // The speed of a pressure wave whose amplitude is one row's hydrostatic head,
    // `rho g dp / (rho c_s)`: a fluid at rest stays far below it.
    let v_row = p.gravity.length() * p.dp / p.c_s;
    let field_mode = run_column(true, relax, free);
    let control = run_column(false, relax, free);
    println!(
        "porous column, 4 ms free after 1 ms damped (one row's head as a wave: {v_row:.2e} \
         m/s): with the gradient largest speed {:.2e} m/s; without it {:.2e} m/s by \
         t = {:.4} s{}",
        field_mode.v_free,
        control.v_free,
        control.end,
        control
            .refused
            .as_deref()
            .map(|e| format!(" (refused: {e})"))
            .unwrap_or_default()
    );
    assert!(
        field_mode.refused.is_none(),
        "the column with the gradient was refused: {field_mode:?}"
    );
    assert!(
        field_mode.v_free < 1e-4,
        "the column with the gradient moves: {} m/s",
        field_mode.v_free
    );
    assert!(
        control.refused.is_some() || control.v_free > 10.0 * v_row,
        "the control without the gradient stayed at rest: {control:?}"
    );
}

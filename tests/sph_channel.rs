//! Poiseuille and Couette flow between plates (Morris, Fox & Zhu 1997), against the closed-form
//! series solutions, at the paper's resolution (dp = 4 mm, h = 5 mm), 20 particles across.
//!
//! The Morris viscous operator's lattice factor at h/dp = 1.25 is C = 0.970 (computed here
//! independently of the solver): uncorrected, a body-force-driven flow behaves as with
//! viscosity `C nu`, 3 % too fast at steady state. The default kernel correction
//! (`KernelCorrection::Renormalised`) divides the configuration's own viscous moment out; the
//! tests compare against the series with the true viscosity, and one shows the uncorrected
//! scheme missing the figure by the lattice factor.
//!
//! Geometry: plates at z = 0 and z = L = 80 mm, each with `ceil(2h/dp) = 3` dummy layers, the
//! box periodic in x and y (40 mm, the smallest whole number of dp holding three neighbour
//! cells at h = 6 mm). Profiles are layer averages of the x velocity, compared at
//! each layer's mean height; the error is the largest deviation over the steady peak velocity.

use glam::DVec3;
use quicksand::domain::Domain;
use quicksand::sph::state::lattice;
use quicksand::sph::{
    ConstantVelocity, Fixed, FluidState, KernelCorrection, PlanarWall, Solver, SphParams, Tait,
    WallMotion, WallSet,
};
use std::f64::consts::PI;

const DP: f64 = 0.004;
const LAYERS: usize = 20;
const L: f64 = LAYERS as f64 * DP;
const RHO: f64 = 1000.0;

struct Channel {
    state: FluidState,
    walls: WallSet,
    solver: Solver,
}

fn channel(
    h: f64,
    mu: f64,
    c_s: f64,
    body: DVec3,
    top: Box<dyn WallMotion>,
    correction: KernelCorrection,
) -> Channel {
    let params = SphParams {
        h,
        dp: DP,
        rho0: RHO,
        c_s,
        mu,
        gravity: body,
        skin: 0.001,
        form: Default::default(),
        correction,
        background: Default::default(),
    };
    let domain = Domain::new(DVec3::ZERO, DVec3::new(0.04, 0.04, L), [true, true, false]).unwrap();
    let eos = Tait::new(RHO, c_s);
    let pos = lattice(DVec3::ZERO, [10, 10, LAYERS], DP);
    let n = pos.len();
    let state = FluidState::on_lattice(pos, DP, vec![1.0; n], vec![RHO; n], &eos).unwrap();
    let mut walls = WallSet::new(
        vec![
            PlanarWall {
                point: DVec3::ZERO,
                normal: DVec3::Z,
                motion: Box::new(Fixed),
            },
            PlanarWall {
                point: DVec3::new(0.0, 0.0, L),
                normal: -DVec3::Z,
                motion: top,
            },
        ],
        &domain,
        &params,
    )
    .unwrap();
    let solver = Solver::new(&domain, params, &state, &mut walls).unwrap();
    Channel {
        state,
        walls,
        solver,
    }
}

/// Layer-averaged x velocity and mean height per layer.
fn profile(s: &FluidState) -> Vec<(f64, f64)> {
    let mut acc = vec![(0.0, 0.0, 0usize); LAYERS];
    for i in 0..s.len() {
        let z = s.position[i].z;
        let k = ((z / DP).floor().max(0.0) as usize).min(LAYERS - 1);
        acc[k].0 += z;
        acc[k].1 += s.velocity[i].x;
        acc[k].2 += 1;
    }
    acc.iter()
        .map(|&(z, v, c)| (z / c as f64, v / c as f64))
        .collect()
}

/// Morris et al. (1997), Eq. (21): body force `f` along x, plates at 0 and `l`.
fn poiseuille(z: f64, t: f64, f: f64, nu: f64, l: f64) -> f64 {
    let mut v = f / (2.0 * nu) * z * (l - z);
    for n in 0..200 {
        let k = (2 * n + 1) as f64;
        v -= 4.0 * f * l * l / (nu * PI.powi(3) * k.powi(3))
            * (k * PI * z / l).sin()
            * (-k * k * PI * PI * nu * t / (l * l)).exp();
    }
    v
}

/// Morris et al. (1997), Eq. (22): plate at `l` starting impulsively at `v0`, plate at 0 fixed.
fn couette(z: f64, t: f64, v0: f64, nu: f64, l: f64) -> f64 {
    let mut v = v0 * z / l;
    for n in 1..2000 {
        let k = n as f64;
        v += 2.0 * v0 / (k * PI)
            * (-1f64).powi(n)
            * (k * PI * z / l).sin()
            * (-nu * k * k * PI * PI * t / (l * l)).exp();
    }
    v
}

/// Runs the channel and returns, for each requested dimensionless time `nu t / L^2`, the largest
/// profile error over `v_scale`.
fn run(
    c: &mut Channel,
    nu: f64,
    times: &[f64],
    v_scale: f64,
    reference: impl Fn(f64, f64) -> f64,
) -> Vec<f64> {
    // A margin below the limit: the viscous limit follows the smallest density.
    let dt = 0.95 * c.solver.limits(&c.state).max_dt();
    let mut out = Vec::new();
    for &ts in times {
        let t_target = ts * L * L / nu;
        while c.state.time < t_target - 1e-12 {
            let step = dt.min(t_target - c.state.time);
            c.solver.step(&mut c.state, &mut c.walls, step).unwrap();
        }
        let prof = profile(&c.state);
        let err = prof
            .iter()
            .map(|&(z, v)| (v - reference(z, c.state.time)).abs() / v_scale)
            .fold(0.0, f64::max);
        if std::env::var("SPH_VERBOSE").is_ok() {
            for &(z, v) in &prof {
                eprintln!(
                    "  z {z:.4} v {v:.5e} ref {:.5e}",
                    reference(z, c.state.time)
                );
            }
        }
        out.push(err);
    }
    out
}

/// The lattice factor `C = -sum_j dp^3 F_ij z_ij^2 r_ij^2 / (r_ij^2 + 0.01 h^2)` of the Morris
/// viscous operator on a simple cubic lattice (`grad_i W = F r_ij`): the discrete operator is
/// `C nu` times the Laplacian (C = 1 in the continuum), so a body-force-driven flow behaves as
/// with viscosity `C nu`. Computed from the kernel formula, independently of the solver.
fn viscous_lattice_factor(h_over_dp: f64) -> f64 {
    let h = h_over_dp;
    let alpha = 21.0 / (16.0 * PI * h.powi(3));
    let eta2 = 0.01 * h * h;
    let mut c = 0.0;
    for i in -4i32..=4 {
        for j in -4i32..=4 {
            for k in -4i32..=4 {
                let r2 = (i * i + j * j + k * k) as f64;
                let q = r2.sqrt() / h;
                if r2 == 0.0 || q >= 2.0 {
                    continue;
                }
                let f = -5.0 * alpha / (h * h) * (1.0 - q / 2.0).powi(3);
                c -= f * (k * k) as f64 * r2 / (r2 + eta2);
            }
        }
    }
    c
}

const TIMES: [f64; 5] = [0.02, 0.05, 0.1, 0.2, 0.5];

/// Re = v_max L / nu = `re`; mu = 1 Pa s; c_s = 0.4 m/s (Mach 0.003 at Re 0.1) makes the CFL
/// limit equal the viscous one. Returns the errors over `v_max` against the series at `TIMES`.
fn poiseuille_errors(h: f64, re: f64, correction: KernelCorrection) -> Vec<f64> {
    let mu = 1.0;
    let nu = mu / RHO;
    let v_max = re * nu / L;
    let f = 8.0 * nu * v_max / (L * L);
    let c_s = 0.4f64.max(20.0 * v_max);
    let mut c = channel(
        h,
        mu,
        c_s,
        DVec3::new(f, 0.0, 0.0),
        Box::new(Fixed),
        correction,
    );
    let errs = run(&mut c, nu, &TIMES, v_max, |z, t| poiseuille(z, t, f, nu, L));
    eprintln!(
        "poiseuille h/dp {} Re {re} {correction:?}: errors over v_max at nu t/L^2 = {TIMES:?}: \
         {errs:.4?}",
        h / DP
    );
    errs
}

fn couette_errors(re: f64) -> Vec<f64> {
    let mu = 1.0;
    let nu = mu / RHO;
    let v0 = re * nu / L;
    let mut c = channel(
        0.005,
        mu,
        0.4f64.max(20.0 * v0),
        DVec3::ZERO,
        Box::new(ConstantVelocity(DVec3::new(v0, 0.0, 0.0))),
        KernelCorrection::default(),
    );
    let errs = run(&mut c, nu, &TIMES, v0, |z, t| couette(z, t, v0, nu, L));
    eprintln!("couette h/dp 1.25 Re {re}: errors over v0 at nu t / L^2 = {TIMES:?}: {errs:.4?}");
    errs
}

#[test]
fn poiseuille_flow_paper_resolution() {
    // h/dp = 1.25, the kernel correction on (default): within 2 % of the series at every time,
    // at Re 0.1 and 1.
    for re in [0.1, 1.0] {
        let errs = poiseuille_errors(0.005, re, KernelCorrection::default());
        for (t, e) in TIMES.iter().zip(&errs) {
            assert!(*e < 0.02, "Re {re}, nu t/L^2 = {t}: error {e}");
        }
    }
}

#[test]
fn poiseuille_flow_h_over_dp_1_5() {
    // The h/dp option: h = 6 mm, same figure.
    let errs = poiseuille_errors(0.006, 0.1, KernelCorrection::default());
    for (t, e) in TIMES.iter().zip(&errs) {
        assert!(*e < 0.02, "nu t/L^2 = {t}: error {e}");
    }
}

#[test]
fn uncorrected_poiseuille_flow_is_off_by_the_lattice_factor() {
    // Why the correction: without it the steady profile is 1/C - 1 = 3.1 % fast at h/dp 1.25
    // (C from the kernel formula), beyond the 2 % figure.
    let errs = poiseuille_errors(0.005, 0.1, KernelCorrection::Off);
    let c = viscous_lattice_factor(1.25);
    let steady = *errs.last().unwrap();
    eprintln!("lattice factor C = {c:.4}: 1/C - 1 = {:.4}", 1.0 / c - 1.0);
    assert!(steady > 0.02, "uncorrected error {steady}");
    assert!(
        (steady - (1.0 / c - 1.0)).abs() < 0.005,
        "uncorrected error {steady} against 1/C - 1 = {}",
        1.0 / c - 1.0
    );
}

#[test]
fn couette_flow_matches_series() {
    for re in [0.1, 1.0] {
        for (t, e) in TIMES.iter().zip(&couette_errors(re)) {
            assert!(*e < 0.02, "Re {re}, nu t/L^2 = {t}: error {e}");
        }
    }
}

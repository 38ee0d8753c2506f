//! `quicksand validate sedimentation`: paper Section 3.1, Figs. 2 and 3, measured as NOTES
//! says.
//!
//! Runs, all from a fluid column first relaxed with the grains held (velocities damped with a
//! 1 ms time constant, a start-up procedure, not part of the model):
//! 1. one-way, at a step of a tenth of the smallest time constant: the velocity histories
//!    against Eq. 28 with the corrected time constant `2 rho_p r^2 / (9 mu)`;
//! 2. one-way at the case's step: terminal velocities against Stokes;
//! 3. two-way, free grains, and 4. two-way, grains held (the reference): the excess base and
//!    top pressure of run 3 over run 4, averaged over a fluid row and a time window and
//!    normalised by the grains' buoyant weight over the cross-section (Fig. 3: 1 at the base,
//!    0 at the top); and the two-way terminal velocities, whose excess over Stokes is the
//!    fluid the grains drag along (NOTES: 10-25 % for r/h of 0.1-0.2);
//! 5. and 6. Fig. 3 again for the larger-signal case [`Sedimentation::cloud`] (64 grains of
//!    0.75 mm: 0.48 Pa over the section against the paper's 0.028 Pa). In both cases the
//!    top row's excess wanders by about 0.05-0.09 Pa over 0.1 s (pressure changes of 2e-8 of
//!    `rho c_s^2` as the fluid the grains drag along rearranges the particles): three times
//!    the paper's whole signal, a sixth of the cloud's. The checks of Fig. 3 are therefore the
//!    cloud's; the paper case's values are reported. The per-step values ring: the release
//!    is a step load on the column, which oscillates in its slowest acoustic mode (period
//!    `4 depth / c_s` = 4.8 ms) between about 0.1 and 1.9 of the signal at the base, so the
//!    means are taken over whole periods and the series also carry one-period means ([`fig3`];
//!    `tests/sedimentation_fig3.rs` checks the ringing against the quarter-wave period).

//!
//! This module runs the cases and checks them; the Fig. 3 pressure measurement is
//! `pressure`, the table, CSV files and plots are `report`.

use crate::scenario::sedimentation::Sedimentation;
use crate::sph::FluidState;
use crate::step::{CouplingError, GrainMotion, Simulation};

mod pressure;
mod report;

pub use pressure::{Fig3, fig3};
pub use report::{table, write};

/// Durations of the runs (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SedimentationRun {
    /// Damped start of the fluid.
    pub start: f64,
    /// One-way history run (at the fine step).
    pub history: f64,
    /// One-way terminal run.
    pub terminal: f64,
    /// Two-way runs (free and held).
    pub two_way: f64,
    /// Start of the averaging window of the two-way runs, as a fraction of their length.
    pub window_from: f64,
    /// Layers of 16 grains of the larger-signal Fig. 3 case (0: not run).
    pub cloud_layers: usize,
}

impl SedimentationRun {
    /// The validation: 0.1 s of two-way settling (the column's slowest acoustic mode decays in
    /// about 0.3 s at mu = 5 Pa s; the window averages over 15 of its periods).
    pub fn full() -> SedimentationRun {
        SedimentationRun {
            start: 0.01,
            history: 5e-4,
            terminal: 0.005,
            two_way: 0.1,
            window_from: 0.3,
            cloud_layers: 4,
        }
    }

    /// The suite's reduced run: the one-way checks in full, the two-way runs short. The
    /// damped start is not shortened: after 10 ms the column's slowest acoustic mode is down to
    /// about 1e-6 m/s (1 % of the smallest terminal velocity), after 5 ms to 8e-6.
    pub fn reduced() -> SedimentationRun {
        SedimentationRun {
            start: 0.01,
            history: 5e-4,
            terminal: 0.003,
            two_way: 0.004,
            window_from: 0.5,
            cloud_layers: 0,
        }
    }
}

/// Per grain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrainResult {
    pub radius: f64,
    /// `h / d`.
    pub h_over_d: f64,
    /// Stokes (m/s).
    pub stokes: f64,
    /// One-way and two-way terminal settling speeds (m/s).
    pub one_way: f64,
    pub two_way: f64,
    /// Largest `|v - v_Eq28| / v_t` over the history run.
    pub history_error: f64,
    /// Largest vertical fluid velocity at the grain (Eq. 20) over the history run, over `v_t`:
    /// Eq. 28 is for a quiescent fluid, and a grain relaxes towards the fluid's velocity.
    pub history_fluid: f64,
}

/// Everything the case measured.
#[derive(Debug, Clone, PartialEq)]
pub struct SedimentationResult {
    pub grains: Vec<GrainResult>,
    /// Fig. 3: window means of the normalised excess pressure at the base row and the top row.
    pub base: f64,
    pub top: f64,
    /// Standard deviation of the normalised base value over the window (its noise).
    pub base_noise: f64,
    /// The buoyant weight over the section (Pa) used to normalise.
    pub signal: f64,
    /// Largest relative momentum imbalance of the exchange over the two-way run.
    pub max_imbalance: f64,
    /// Time series: (t, one-way v per grain, Eq. 28 per grain) of the history run.
    pub history: Vec<Vec<f64>>,
    /// Time series: (t, two-way v per grain, normalised base, normalised top).
    pub two_way_series: Vec<Vec<f64>>,
    /// Fig. 3 of the larger-signal case, when run.
    pub cloud: Option<Fig3>,
}

/// Relaxes the fluid of `sim` (grains held) for `t` seconds, damping velocities with a 1 ms
/// time constant.
fn damped_start(sim: &mut Simulation, t: f64) -> Result<FluidState, CouplingError> {
    let damp = (-sim.dt() / 1e-3).exp();
    while sim.time() < t - 0.5 * sim.dt() {
        sim.step()?;
        sim.fluid_mut().velocity.iter_mut().for_each(|v| *v *= damp);
    }
    Ok(sim.fluid().clone())
}

fn speeds(sim: &Simulation) -> Vec<f64> {
    sim.dem().state().velocity.iter().map(|v| -v.z).collect()
}

/// The bound on the one-way history's distance from Eq. 28 (a fraction of `v_t`):
/// - the drag is held over each SPH step of `x = dt / tau`, so the grain follows explicit Euler,
///   `v_k = v_t (1 - (1 - x)^k)` against `v_t (1 - exp(-k x))`; their largest distance,
///   computed here exactly (`x / (2e)` to first order, at `t = tau`);
/// - the drag law's distance from Stokes at terminal speed, `|dev|` (the terminal run's
///   deviation, which also holds that run's fluid motion);
/// - the fluid's own motion at the grain over the history run, `fluid` (largest `|u_z| / v_t`):
///   Eq. 28 is for a quiescent fluid, and a grain relaxes towards the fluid's velocity.
pub fn history_bound(x: f64, dev: f64, fluid: f64) -> f64 {
    let steps = (60.0 / x).ceil() as i32;
    let euler = (1..=steps)
        .map(|k| ((-(k as f64) * x).exp() - (1.0 - x).powi(k)).abs())
        .fold(0.0, f64::max);
    euler + dev.abs() + fluid
}

/// Runs the case.
pub fn run(
    case: &Sedimentation,
    plan: &SedimentationRun,
) -> Result<SedimentationResult, CouplingError> {
    let ng = case.grains.len();
    // Run 1: one-way history at a fine step.
    let one_way = Sedimentation {
        two_way: false,
        ..case.clone()
    };
    let tau_min = (0..ng)
        .map(|k| case.time_constant(k))
        .fold(f64::INFINITY, f64::min);
    let fine_sub = ((0.1 * tau_min / case.dt_dem).floor() as u32).max(1);
    let fine = Sedimentation {
        substeps: fine_sub,
        ..one_way.clone()
    };
    let mut start = one_way.build(GrainMotion::Held)?;
    let fluid_one = damped_start(&mut start, plan.start)?;
    let mut sim = fine.build_with_fluid(GrainMotion::Free, Some(fluid_one.clone()))?;
    let t0 = sim.time();
    let mut history = Vec::new();
    let mut history_error: Vec<f64> = vec![0.0; ng];
    let mut history_fluid: Vec<f64> = vec![0.0; ng];
    while sim.time() - t0 < plan.history {
        sim.step()?;
        for (k, u) in history_fluid.iter_mut().enumerate() {
            let uz = sim.exchange().grains()[k].fluid_velocity.z;
            *u = u.max(uz.abs() / case.stokes_velocity(k));
        }
        let t = sim.time() - t0;
        let v = speeds(&sim);
        let mut row = vec![t];
        row.extend(&v);
        for (k, err) in history_error.iter_mut().enumerate() {
            let cf = case.closed_form(k, t);
            row.push(cf);
            *err = err.max((v[k] - cf).abs() / case.stokes_velocity(k));
        }
        history.push(row);
    }
    // Run 2: one-way terminal velocity at the case's step.
    let mut sim = one_way.build_with_fluid(GrainMotion::Free, Some(fluid_one))?;
    let one_way_v = terminal(&mut sim, plan.terminal, 0.5)?;
    // Runs 3 and 4: two-way, free and held; 5 and 6: the larger-signal case.
    let f = fig3(case, plan)?;
    let cloud = if plan.cloud_layers > 0 {
        Some(fig3(&Sedimentation::cloud(plan.cloud_layers), plan)?)
    } else {
        None
    };
    let grains = (0..ng)
        .map(|k| GrainResult {
            radius: case.grains[k].radius,
            h_over_d: case.h / (2.0 * case.grains[k].radius),
            stokes: case.stokes_velocity(k),
            one_way: one_way_v[k],
            two_way: f.speeds[k],
            history_error: history_error[k],
            history_fluid: history_fluid[k],
        })
        .collect();
    Ok(SedimentationResult {
        grains,
        base: f.base,
        top: f.top,
        base_noise: f.base_noise,
        signal: f.signal,
        max_imbalance: f.max_imbalance,
        history,
        two_way_series: f.series,
        cloud,
    })
}

/// Runs `sim` for `t` seconds and returns each grain's mean settling speed over the last
/// `last` fraction of it.
fn terminal(sim: &mut Simulation, t: f64, last: f64) -> Result<Vec<f64>, CouplingError> {
    let t0 = sim.time();
    let n = sim.dem().state().len();
    let (mut sum, mut count) = (vec![0.0; n], 0usize);
    while sim.time() - t0 < t - 0.5 * sim.dt() {
        sim.step()?;
        if sim.time() - t0 >= (1.0 - last) * t {
            for (s, v) in sum.iter_mut().zip(speeds(sim)) {
                *s += v;
            }
            count += 1;
        }
    }
    Ok(sum.iter().map(|s| s / count.max(1) as f64).collect())
}

/// Relative momentum imbalance of the last exchange: `|sum f_i + sum F_a| / sum |F_a|`.
pub fn imbalance(sim: &Simulation) -> f64 {
    let on_grains: glam::DVec3 = sim.exchange().grains().iter().map(|g| g.force).sum();
    let scale: f64 = sim
        .exchange()
        .grains()
        .iter()
        .map(|g| g.force.length())
        .sum();
    let on_fluid: glam::DVec3 = sim.fluid().external_force.iter().copied().sum();
    if scale == 0.0 {
        return 0.0;
    }
    (on_grains + on_fluid).length() / scale
}

/// The case's checks and reported figures.
pub fn summary(case: &Sedimentation, r: &SedimentationResult) -> super::Summary {
    let mut s = super::Summary {
        case: "sedimentation".into(),
        ..Default::default()
    };
    let tau_min = case.time_constant(0);
    let dt = (0.1 * tau_min / case.dt_dem).floor() * case.dt_dem;
    for (k, g) in r.grains.iter().enumerate() {
        let r_mm = g.radius * 1e3;
        let dev = g.one_way / g.stokes - 1.0;
        s.checks.push(super::Check {
            name: format!("one-way terminal / Stokes - 1, r = {r_mm} mm"),
            value: dev,
            lo: -0.02,
            hi: 0.02,
        });
        let bound = history_bound(dt / case.time_constant(k), dev, g.history_fluid);
        s.checks.push(super::Check {
            name: format!(
                "one-way history error / v_t, r = {r_mm} mm (bound: explicit hold + drag law + fluid motion)"
            ),
            value: g.history_error,
            lo: 0.0,
            hi: bound,
        });
        s.figures.push((
            format!(
                "two-way terminal / Stokes - 1, r = {r_mm} mm, h/d = {:.2}",
                g.h_over_d
            ),
            g.two_way / g.stokes - 1.0,
        ));
    }
    s.checks.push(super::Check {
        name: "largest relative momentum imbalance of the exchange".into(),
        value: r.max_imbalance,
        lo: 0.0,
        hi: 1e-12,
    });
    // The paper's three grains: reported (their signal is below the top row's wander).
    s.figures
        .push(("Fig. 3, paper case, base row (window mean)".into(), r.base));
    s.figures
        .push(("Fig. 3, paper case, top row (window mean)".into(), r.top));
    s.figures.push((
        "Fig. 3, paper case, base row spread (standard deviation)".into(),
        r.base_noise,
    ));
    if let Some(c) = &r.cloud {
        s.checks.push(super::Check {
            name: format!(
                "Fig. 3, {} grains, base row, normalised excess pressure (window mean)",
                c.speeds.len()
            ),
            value: c.base,
            lo: 0.9,
            hi: 1.1,
        });
        s.checks.push(super::Check {
            name: format!(
                "Fig. 3, {} grains, top row, normalised excess pressure (window mean)",
                c.speeds.len()
            ),
            value: c.top,
            lo: -0.1,
            hi: 0.1,
        });
        s.figures.push((
            "Fig. 3 larger-signal case, base row spread (standard deviation)".into(),
            c.base_noise,
        ));
        s.figures
            .push(("Fig. 3 larger-signal case, signal (Pa)".into(), c.signal));
    }
    s.figures
        .push(("buoyant weight over the section (Pa)".into(), r.signal));
    s
}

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
//!    `examples/fig3_probe.rs` prints the ringing with the fluid's momentum).

use crate::io::IoError;
use crate::io::csv::write_csv;
use crate::io::plot::{Mark, Plot, Series, write_png};
use crate::scenario::sedimentation::Sedimentation;
use crate::sph::FluidState;
use crate::step::{CouplingError, GrainMotion, Simulation};
use std::fmt::Write as _;
use std::path::Path;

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

/// Mean excess pressure (Pa) of the particles `rows`: pressure minus the hydrostatic pressure
/// at each particle's present height below the initial free surface (NOTES' definition). The
/// hydrostatic part matters: fluid dragged along by a grain moves particles by micrometres, and
/// `rho g` times that exceeds the grains' whole signal.
fn mean_excess(fluid: &FluidState, rows: &[usize], rho_g: f64, surface: f64) -> f64 {
    rows.iter()
        .map(|&i| fluid.pressure[i] - rho_g * (surface - fluid.position[i].z))
        .sum::<f64>()
        / rows.len() as f64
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

/// The Fig. 3 measurement of a two-way case.
#[derive(Debug, Clone, PartialEq)]
pub struct Fig3 {
    /// Window means of the normalised excess pressure at the base row and the top row.
    pub base: f64,
    pub top: f64,
    /// Standard deviations of the normalised base and top values over the window (mostly the
    /// column's acoustic ringing, see [`fig3`]).
    pub base_noise: f64,
    pub top_noise: f64,
    /// Standard deviations over the window of their means over one acoustic period: what is
    /// left when the ringing is averaged out.
    pub base_period_spread: f64,
    pub top_period_spread: f64,
    /// The averaging window (s after the release): a whole number of acoustic periods.
    pub window: (f64, f64),
    /// The column's slowest acoustic period `4 depth / c_s` (s).
    pub period: f64,
    /// The buoyant weight over the section (Pa).
    pub signal: f64,
    /// Largest relative momentum imbalance of the exchange.
    pub max_imbalance: f64,
    /// Each grain's mean settling speed over the window (m/s).
    pub speeds: Vec<f64>,
    /// (t, v per grain, normalised base, normalised top, and both averaged over the last
    /// acoustic period).
    pub series: Vec<Vec<f64>>,
}

/// Fig. 3 as NOTES defines it: a two-way run of `case` with free grains and a reference run
/// with the grains held, both from the same fluid relaxed with the grains held; at each step
/// the row means of the excess pressure (pressure minus the hydrostatic pressure at each
/// particle's present height) of the free run minus those of the held run, normalised by the
/// grains' buoyant weight over the section, at the base row and at the row one and a half
/// spacings below the surface.
///
/// Releasing the grains loads the column with their drag at once, a step load, so the column
/// rings in its slowest acoustic mode ([`Sedimentation::acoustic_period`], 4.8 ms) about the
/// new equilibrium: measured, the base value swings between about 0.1 and 1.9 for 0.1 s
/// (its amplitude falls only from 1.1 to 0.6 of the signal in 0.3 s). Sampled at a few
/// milliseconds this ringing aliases
/// into a slow swing (every 5 ms: a rise to 1.9 at 0.06 s, a beat of 0.13 s). So the window
/// is a whole number of periods ending at the end of the run, as long as fits in the last
/// `1 - window_from` of it, and the series carry the means over the last period too.
pub fn fig3(case: &Sedimentation, plan: &SedimentationRun) -> Result<Fig3, CouplingError> {
    let ng = case.grains.len();
    let mut start = case.build(GrainMotion::Held)?;
    let fluid_two = damped_start(&mut start, plan.start)?;
    let mut free = case.build_with_fluid(GrainMotion::Free, Some(fluid_two.clone()))?;
    let mut held = case.build_with_fluid(GrainMotion::Held, Some(fluid_two))?;
    let (base_row, top_row) = rows(case, free.fluid());
    let signal = case.buoyant_weight_pressure();
    let rho_g = case.rho_f * case.g;
    let t0 = free.time();
    let period_steps = ((case.acoustic_period() / free.dt()).round() as usize).max(1);
    let mut series: Vec<Vec<f64>> = Vec::new();
    let mut max_imbalance: f64 = 0.0;
    let (mut base_sum, mut top_sum) = (0.0, 0.0);
    while free.time() - t0 < plan.two_way - 0.5 * free.dt() {
        free.step()?;
        held.step()?;
        max_imbalance = max_imbalance.max(imbalance(&free));
        let t = free.time() - t0;
        let excess =
            |sim: &Simulation, rows: &[usize]| mean_excess(sim.fluid(), rows, rho_g, case.depth);
        let base = (excess(&free, &base_row) - excess(&held, &base_row)) / signal;
        let top = (excess(&free, &top_row) - excess(&held, &top_row)) / signal;
        // Running sums over the last period (the first period: over the steps so far).
        base_sum += base;
        top_sum += top;
        if let Some(old) = series.len().checked_sub(period_steps).map(|k| &series[k]) {
            base_sum -= old[ng + 1];
            top_sum -= old[ng + 2];
        }
        let count = (series.len() + 1).min(period_steps) as f64;
        let mut row = vec![t];
        row.extend(speeds(&free));
        row.extend([base, top, base_sum / count, top_sum / count]);
        series.push(row);
    }
    let available = ((1.0 - plan.window_from) * series.len() as f64).floor() as usize;
    let periods = available / period_steps;
    let len = if periods > 0 {
        periods * period_steps
    } else {
        available.max(1)
    };
    let window = &series[series.len().saturating_sub(len)..];
    let count = window.len().max(1) as f64;
    let mean = |col: usize| window.iter().map(|r| r[col]).sum::<f64>() / count;
    let spread = |col: usize, m: f64| {
        (window.iter().map(|r| (r[col] - m).powi(2)).sum::<f64>() / count).sqrt()
    };
    let base = mean(ng + 1);
    let top = mean(ng + 2);
    Ok(Fig3 {
        base,
        top,
        base_noise: spread(ng + 1, base),
        top_noise: spread(ng + 2, top),
        base_period_spread: spread(ng + 3, base),
        top_period_spread: spread(ng + 4, top),
        window: (window[0][0], window[window.len() - 1][0]),
        period: case.acoustic_period(),
        signal,
        max_imbalance,
        speeds: (0..ng).map(|k| mean(1 + k)).collect(),
        series,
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

/// Indices of the bottom fluid row and of the row one and a half spacings below the surface.
fn rows(case: &Sedimentation, fluid: &FluidState) -> (Vec<usize>, Vec<usize>) {
    let near = |z: f64| {
        (0..fluid.len())
            .filter(|&i| (fluid.position[i].z - z).abs() < 0.25 * case.dp)
            .collect::<Vec<_>>()
    };
    (near(0.5 * case.dp), near(case.depth - 1.5 * case.dp))
}

/// The comparison table as text.
pub fn table(r: &SedimentationResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Sedimentation (paper Section 3.1): terminal settling speeds\n\
         {:>8} {:>6} {:>11} {:>11} {:>8} {:>11} {:>8} {:>10} {:>10}",
        "r (mm)", "h/d", "Stokes", "one-way", "dev %", "two-way", "dev %", "Eq.28 err%", "fluid %"
    );
    for g in &r.grains {
        let _ = writeln!(
            s,
            "{:>8.2} {:>6.2} {:>11.4e} {:>11.4e} {:>8.2} {:>11.4e} {:>8.2} {:>10.2} {:>10.3}",
            g.radius * 1e3,
            g.h_over_d,
            g.stokes,
            g.one_way,
            100.0 * (g.one_way / g.stokes - 1.0),
            g.two_way,
            100.0 * (g.two_way / g.stokes - 1.0),
            100.0 * g.history_error,
            100.0 * g.history_fluid
        );
    }
    let _ = writeln!(
        s,
        "Fig. 3 (excess pressure of the free run over the held-grain run / buoyant weight over \
         the section, {:.4} Pa):\n  base row {:.3} (noise {:.3}), top row {:.3}; expected 1 \
         and 0\nMomentum exchange: largest relative imbalance {:.2e}",
        r.signal, r.base, r.base_noise, r.top, r.max_imbalance
    );
    if let Some(c) = &r.cloud {
        let _ = writeln!(
            s,
            "Fig. 3, larger-signal case ({} grains, {:.4} Pa), means over {:.3}-{:.3} s (whole \
             acoustic periods of {:.2} ms): base row {:.3}, top row {:.3}; expected 1 and 0\n  \
             spread of the per-step values (the column's acoustic ringing) {:.3} and {:.3}; \
             of their period means {:.3} and {:.3}",
            c.speeds.len(),
            c.signal,
            c.window.0,
            c.window.1,
            c.period * 1e3,
            c.base,
            c.top,
            c.base_noise,
            c.top_noise,
            c.base_period_spread,
            c.top_period_spread
        );
    }
    s
}

/// Writes CSV tables, the Fig. 2 and Fig. 3 analogues as PNG, and the table into `out`.
pub fn write(r: &SedimentationResult, out: &Path) -> Result<(), IoError> {
    let ng = r.grains.len();
    let names: Vec<String> = r
        .grains
        .iter()
        .map(|g| format!("r = {:.2} mm", g.radius * 1e3))
        .collect();
    let mut header = vec!["t_s".to_string()];
    header.extend((0..ng).map(|k| format!("v_{k}_m_s")));
    header.extend((0..ng).map(|k| format!("eq28_{k}_m_s")));
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    write_csv(&out.join("fig2_history.csv"), &h, &r.history)?;
    let mut header = vec!["t_s".to_string()];
    header.extend((0..ng).map(|k| format!("v_{k}_m_s")));
    header.extend(
        [
            "base_normalised",
            "top_normalised",
            "base_period_mean",
            "top_period_mean",
        ]
        .map(String::from),
    );
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    write_csv(&out.join("fig3_two_way.csv"), &h, &r.two_way_series)?;
    let mut series = Vec::new();
    for k in 0..ng {
        series.push(Series {
            name: format!("{} one-way", names[k]),
            points: r
                .history
                .iter()
                .map(|row| (row[0] * 1e3, row[1 + k] * 1e3))
                .collect(),
            mark: Mark::Points,
            colour: k,
        });
        series.push(Series {
            name: format!("{} Eq. 28", names[k]),
            points: r
                .history
                .iter()
                .map(|row| (row[0] * 1e3, row[1 + ng + k] * 1e3))
                .collect(),
            mark: Mark::Line,
            colour: k,
        });
    }
    write_png(
        &out.join("fig2_velocity.png"),
        &Plot {
            title: "Settling velocity (Fig. 2 analogue)".into(),
            x_label: "t (ms)".into(),
            y_label: "settling speed (mm/s)".into(),
            series,
            log_x: false,
            log_y: false,
        },
    )?;
    let col = |c: usize| -> Vec<(f64, f64)> {
        r.two_way_series
            .iter()
            .map(|row| (row[0], row[c]))
            .collect()
    };
    write_png(
        &out.join("fig3_pressure.png"),
        &fig3_plot(
            "Normalised excess pressure (Fig. 3 analogue)".into(),
            [col(ng + 1), col(ng + 2), col(ng + 3), col(ng + 4)],
        ),
    )?;
    if let Some(c) = &r.cloud {
        let n = c.speeds.len();
        let rows: Vec<Vec<f64>> = c
            .series
            .iter()
            .map(|row| vec![row[0], row[n + 1], row[n + 2], row[n + 3], row[n + 4]])
            .collect();
        write_csv(
            &out.join("fig3_cloud.csv"),
            &[
                "t_s",
                "base_normalised",
                "top_normalised",
                "base_period_mean",
                "top_period_mean",
            ],
            &rows,
        )?;
        let col = |k: usize| -> Vec<(f64, f64)> { rows.iter().map(|r| (r[0], r[k])).collect() };
        write_png(
            &out.join("fig3_cloud_pressure.png"),
            &fig3_plot(
                format!("Fig. 3 analogue, {n} grains"),
                [col(1), col(2), col(3), col(4)],
            ),
        )?;
    }
    std::fs::write(out.join("summary.txt"), table(r)).map_err(|e| IoError::new(out, e))
}

/// The Fig. 3 plot: the base and top rows at every step (they swing with the column's
/// acoustic ringing) and their means over the last acoustic period (the settled values).
fn fig3_plot(title: String, [base, top, base_mean, top_mean]: [Vec<(f64, f64)>; 4]) -> Plot {
    let line = |name: &str, points, colour| Series {
        name: name.into(),
        points,
        mark: Mark::Line,
        colour,
    };
    Plot {
        title,
        x_label: "t (s)".into(),
        y_label: "dP / (buoyant weight / area)".into(),
        series: vec![
            line("base row", base, 0),
            line("top row", top, 1),
            line("base row, period mean", base_mean, 2),
            line("top row, period mean", top_mean, 3),
        ],
        log_x: false,
        log_y: false,
    }
}

/// The case's checks (issue 5) and reported figures.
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

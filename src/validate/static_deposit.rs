//! `quicksand validate static-deposit`: a settled deposit under its fluid at 30 g, no shaking,
//! must stay at rest. Spurious pore pressure here would fake liquefaction later.
//!
//! Procedure: saturate ([`Saturation::build`], which re-settles the skeleton under its buoyant
//! weight), relax the fluid with the grains held (velocities damped with a 0.2 ms time
//! constant: a start-up procedure, not part of the model), then release the grains and run.
//! Checks over the free run:
//! - at every fluid row inside the soil the excess pore pressure, the row's mean of the SPH
//!   pressure less `rho_f |g| (z_s - z)` with `z_s` the free surface of the fluid's mass
//!   ([`crate::sph::free_surface`]; not the pressure at release, which would hide an offset
//!   built before it), stays within 2 % of the initial vertical effective stress there,
//!   `sigma'_v(z)` = buoyant weight of the grains above `z` per unit area, plus a stated floor
//!   (20 Pa);
//! - the base carries the weight of fluid and grains together within 0.5 %: the fluid's
//!   container (its dummies and the background's exact gradient, [`crate::sph::FluidForces`])
//!   plus the grains' base-wall contacts, averaged over the second half of the run;
//! - the fluid's internal pair forces sum to zero (below 1e-12 of the weight);
//! - grains do not drift (under 1 % of the mean diameter).
//!
//! The command runs the case at the paper's speed of sound and at twice it, and checks that
//! the rows' mean excess pressure does not move by more than their allowance
//! ([`summary_of_speeds`]). At twice it the coupled step is not yet stable, and no check
//! knows its limit: at 6e-7 s, inside the fluid's porous CFL limit, the free 1,200-block
//! deposit was disturbed within 10 ms (grains at 1.7e-2 m/s, excess pressure 2.3 kPa); at
//! 3e-7 s (the step the command takes) its rows matched the 500 m/s run within 0.1 Pa over
//! 5 ms, but a 20 ms run stopped with a fluid particle 10 um inside the base wall.
//!
//! Nor is every deposit at rest at 500 m/s. The committed dense 2,200-block deposit
//! (`--from fixtures/deposit_dense_2200.json`, 20 mm periodic side, so no neighbour-list
//! skin) is disturbed: its grains' largest speed grows tenfold every 3.6 ms, from 5e-7 m/s
//! at 3.6 ms to 2e-3 m/s at 18 ms, and the largest excess pore pressure passes its
//! allowance from about 15 ms (2.2 times it at 18 ms). The growth is the same at a DEM step
//! of 3e-7 s as at the paper's 6e-7 s, so it is not the DEM step; nor the zero skin alone:
//! the 2,700-block fixture (a 36 mm side) given skin 0 stayed at rest over 16 ms (largest
//! grain speed falling from 5.5e-5 to 4.2e-5 m/s, excess pore pressure within 0.35 of its
//! allowance), as it does with its skin over the 0.05 s. The cause is the coupling's Eq. 25:
//! the grains feel the excess pore pressure only through `F_D / n`, so the pressure a moving
//! grain builds pushes nothing back on it (`coupling::exchange` module doc). With the push
//! of [`crate::coupling::exchange::GrainPressure::Gradient`] (`Saturation::grain_pressure`)
//! the same deposit passes over 20 ms: its largest grain speed falls from 2.0e-5 to 1.6e-6
//! m/s, every row's excess pore pressure within 0.70 of its allowance, base load 1.00000
//! (`tests/static_deposit.rs`).

use crate::io::IoError;
use crate::io::csv::write_csv;
use crate::io::plot::{Mark, Plot, Series, write_png};
use crate::scenario::deposit::Deposit;
use crate::scenario::saturated::Saturation;
use crate::step::{CouplingError, GrainMotion, Simulation};
use glam::DVec3;
use std::fmt::Write as _;
use std::path::Path;

/// The floor on the excess pore pressure (Pa) that the issue of record sets beside 2 % of
/// `sigma'_v`: about 7 % of `rho_f |g| dp`, the hydrostatic pressure over one particle spacing.
pub const FLOOR: f64 = 20.0;
/// Allowed deviation of the base load from the weight of fluid and grains.
pub const BASE_LOAD_TOLERANCE: f64 = 0.005;

/// Durations (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticRun {
    /// Damped start of the fluid, grains held.
    pub relax: f64,
    /// Free run.
    pub duration: f64,
    /// Record every this many steps.
    pub every: u64,
    /// The floor on the excess pore pressure (Pa).
    pub floor: f64,
}

impl StaticRun {
    /// The validation's 0.05 s.
    pub fn full() -> StaticRun {
        StaticRun {
            relax: 0.002,
            duration: 0.05,
            every: 50,
            floor: FLOOR,
        }
    }
}

/// One measurement depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthRow {
    /// Height of the fluid row above the base (m).
    pub z: f64,
    /// Initial vertical effective stress (Pa).
    pub sigma_v: f64,
    /// Largest `|excess pore pressure|` over the run (Pa).
    pub max_excess: f64,
    /// Its mean over the run (Pa).
    pub mean_excess: f64,
    /// The allowance `0.02 sigma_v + floor` (Pa).
    pub allowed: f64,
}

/// The outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticResult {
    pub grains: usize,
    pub fluid_particles: usize,
    pub rows: Vec<DepthRow>,
    pub floor: f64,
    /// Largest grain displacement from release (m) and the mean diameter (m).
    pub max_drift: f64,
    pub mean_diameter: f64,
    /// Largest grain speed at the end (m/s).
    pub max_speed: f64,
    /// Largest relative momentum imbalance of the exchange.
    pub max_imbalance: f64,
    /// The free surface of the fluid's mass (m) and the speed of sound (m/s).
    pub surface: f64,
    pub sound_speed: f64,
    /// Base load (fluid container plus grain-wall contacts) over the weight of fluid and
    /// grains: mean over the run's second half, and the extremes of the records.
    pub base_load: f64,
    pub base_load_range: (f64, f64),
    /// Largest `|sum of the fluid's internal pair forces|` over the weight.
    pub max_internal: f64,
    /// Model time and steps of the free run; wall-clock share of SPH, exchange and DEM.
    pub time: f64,
    pub steps: u64,
    pub shares: [f64; 3],
    /// (t, excess per row) series.
    pub series: Vec<Vec<f64>>,
}

impl StaticResult {
    /// Whether every row and the drift meet the criteria (drift under 1 % of a diameter).
    pub fn passes(&self) -> bool {
        self.rows.iter().all(|r| r.max_excess <= r.allowed)
            && self.max_drift < 0.01 * self.mean_diameter
            && (self.base_load - 1.0).abs() <= BASE_LOAD_TOLERANCE
            && self.max_internal < 1e-12
    }
}

/// What [`run`] reports while it goes: model time of the free run (s), and the largest ratio
/// of excess pore pressure to its allowance over the rows so far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticProgress {
    pub time: f64,
    pub duration: f64,
    pub worst_ratio: f64,
    pub grain_speed: f64,
}

/// Runs the case on `deposit`, calling `progress` every [`StaticRun::every`] recorded steps.
/// One function: the relaxation, the free run and the result share the rows, the stresses
/// and the records of the run, which only this case uses.
pub fn run(
    deposit: &Deposit,
    saturation: &Saturation,
    plan: &StaticRun,
    progress: &mut dyn FnMut(&StaticProgress),
) -> Result<StaticResult, CouplingError> {
    let (mut sim, surface) = saturation.build(deposit, GrainMotion::Held)?;
    let damp = (-sim.dt() / 2e-4).exp();
    while sim.time() < plan.relax {
        sim.step()?;
        sim.fluid_mut().velocity.iter_mut().for_each(|v| *v *= damp);
    }
    sim.set_grain_motion(GrainMotion::Free);
    let g = saturation.sph.gravity.length();
    let rho_f = saturation.sph.rho0;
    let dp = saturation.sph.dp;
    let st = sim.dem().state();
    let area = {
        let l = sim.dem().config().domain.lengths();
        l.x * l.y
    };
    let (heights, rows) = soil_rows(&sim, dp);
    let sigma: Vec<f64> = heights
        .iter()
        .map(|&z| sim.buoyant_weight_above(z, g, rho_f) / area)
        .collect();
    let x0: Vec<DVec3> = (0..st.len())
        .map(|k| sim.dem().unwrapped_position(k))
        .collect();
    let mean_diameter = {
        let lib = sim.dem().library();
        st.shape
            .iter()
            .map(|&s| lib.shapes()[s as usize].equivalent_diameter())
            .sum::<f64>()
            / st.len() as f64
    };
    let mut max_excess = vec![0.0f64; rows.len()];
    let mut sum_excess = vec![0.0f64; rows.len()];
    let mut series = Vec::new();
    let mut max_imbalance: f64 = 0.0;
    let (mut load_sum, mut load_n, mut load_range) = (0.0, 0u64, (f64::MAX, f64::MIN));
    let mut max_internal: f64 = 0.0;
    let t0 = sim.time();
    let times0 = sim.stage_times();
    let steps0 = sim.steps();
    while sim.time() - t0 < plan.duration - 0.5 * sim.dt() {
        sim.step()?;
        max_imbalance = max_imbalance.max(super::sedimentation::imbalance(&sim));
        let p = crate::measure::set_excess(&sim, &rows, surface);
        for k in 0..rows.len() {
            max_excess[k] = max_excess[k].max(p[k].abs());
            sum_excess[k] += p[k];
        }
        if (sim.steps() - steps0).is_multiple_of(plan.every) {
            let (load, internal) = crate::measure::base_load(&sim);
            max_internal = max_internal.max(internal);
            load_range = (load_range.0.min(load), load_range.1.max(load));
            if sim.time() - t0 >= 0.5 * plan.duration {
                load_sum += load;
                load_n += 1;
            }
            let mut r = vec![sim.time() - t0, load];
            r.extend(&p);
            series.push(r);
            if (sim.steps() - steps0).is_multiple_of(20 * plan.every) {
                let worst_ratio = (0..rows.len())
                    .filter(|&k| !rows[k].is_empty())
                    .map(|k| max_excess[k] / (0.02 * sigma[k] + plan.floor))
                    .fold(0.0, f64::max);
                let grain_speed = sim
                    .dem()
                    .state()
                    .velocity
                    .iter()
                    .map(|v| v.length())
                    .fold(0.0, f64::max);
                progress(&StaticProgress {
                    time: sim.time() - t0,
                    duration: plan.duration,
                    worst_ratio,
                    grain_speed,
                });
            }
        }
    }
    let floor = plan.floor;
    let steps_run = (sim.steps() - steps0).max(1) as f64;
    let st = sim.dem().state();
    let max_drift = (0..st.len())
        .map(|k| (sim.dem().unwrapped_position(k) - x0[k]).length())
        .fold(0.0, f64::max);
    let max_speed = st.velocity.iter().map(|v| v.length()).fold(0.0, f64::max);
    let t = sim.stage_times();
    let (s, e, d) = (
        (t.sph - times0.sph).as_secs_f64(),
        (t.exchange - times0.exchange).as_secs_f64(),
        (t.dem - times0.dem).as_secs_f64(),
    );
    let total = (s + e + d).max(1e-300);
    Ok(StaticResult {
        grains: st.len(),
        fluid_particles: sim.fluid().len(),
        rows: (0..rows.len())
            .filter(|&k| !rows[k].is_empty())
            .map(|k| DepthRow {
                z: heights[k],
                sigma_v: sigma[k],
                max_excess: max_excess[k],
                mean_excess: sum_excess[k] / steps_run,
                allowed: 0.02 * sigma[k] + floor,
            })
            .collect(),
        floor,
        max_drift,
        mean_diameter,
        max_speed,
        max_imbalance,
        surface,
        sound_speed: sim.solver().params().c_s,
        base_load: load_sum / load_n.max(1) as f64,
        base_load_range: load_range,
        max_internal,
        time: sim.time() - t0,
        steps: sim.steps() - steps0,
        shares: [s / total, e / total, d / total],
        series,
    })
}

/// The rows of fluid particles (by their height now, `dp` thick) wholly inside the soil, one
/// spacing below the highest grain centroid: each row's mid-height (m) and its particles.
pub(super) fn soil_rows(sim: &Simulation, dp: f64) -> (Vec<f64>, Vec<Vec<usize>>) {
    let top = sim
        .dem()
        .state()
        .position
        .iter()
        .map(|x| x.z)
        .fold(f64::NEG_INFINITY, f64::max);
    let fluid = sim.fluid();
    let mut heights: Vec<f64> = Vec::new();
    let mut rows: Vec<Vec<usize>> = Vec::new();
    for i in 0..fluid.len() {
        let z = fluid.position[i].z;
        let k = (z / dp).floor() as usize;
        if (k as f64 + 1.0) * dp > top - dp {
            continue;
        }
        if rows.len() <= k {
            rows.resize(k + 1, Vec::new());
            heights.resize(k + 1, 0.0);
        }
        rows[k].push(i);
        heights[k] = (k as f64 + 0.5) * dp;
    }
    (heights, rows)
}

/// The comparison table as text.
pub fn table(r: &StaticResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Static saturated deposit: {} grains, {} fluid particles, c_s {} m/s, {:.3} s ({} \
         steps); free surface of the fluid's mass z_s = {:.3} mm; excess pore pressure against \
         rho_f |g| (z_s - z), floor {:.1} Pa\n{:>8} {:>12} {:>14} {:>14} {:>12} {:>6}",
        r.grains,
        r.fluid_particles,
        r.sound_speed,
        r.time,
        r.steps,
        r.surface * 1e3,
        r.floor,
        "z (mm)",
        "sigma'_v Pa",
        "mean du Pa",
        "max |du| Pa",
        "allowed Pa",
        "ok"
    );
    for row in &r.rows {
        let _ = writeln!(
            s,
            "{:>8.1} {:>12.1} {:>14.2} {:>14.2} {:>12.1} {:>6}",
            row.z * 1e3,
            row.sigma_v,
            row.mean_excess,
            row.max_excess,
            row.allowed,
            if row.max_excess <= row.allowed {
                "yes"
            } else {
                "NO"
            }
        );
    }
    let _ = writeln!(
        s,
        "base load / weight of fluid and grains: {:.5} (mean over the second half; records \
         {:.5} to {:.5}); fluid's internal forces / weight at most {:.1e}",
        r.base_load, r.base_load_range.0, r.base_load_range.1, r.max_internal
    );
    let _ = writeln!(
        s,
        "largest grain drift {:.3e} m ({:.3} % of the mean diameter), largest grain speed \
         {:.3e} m/s, momentum imbalance {:.1e}\nwall-clock shares: SPH {:.0} %, exchange {:.0} \
         %, DEM {:.0} %",
        r.max_drift,
        100.0 * r.max_drift / r.mean_diameter,
        r.max_speed,
        r.max_imbalance,
        100.0 * r.shares[0],
        100.0 * r.shares[1],
        100.0 * r.shares[2]
    );
    s
}

/// Writes the CSV of excess pressure histories, a plot and the table into `out`.
pub fn write(r: &StaticResult, out: &Path) -> Result<(), IoError> {
    let mut header = vec!["t_s".to_string(), "base_load_over_weight".to_string()];
    header.extend(
        r.rows
            .iter()
            .map(|row| format!("du_z{:.0}mm_pa", row.z * 1e3)),
    );
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    write_csv(&out.join("excess_pressure.csv"), &h, &r.series)?;
    let series = r
        .rows
        .iter()
        .enumerate()
        .map(|(k, row)| Series {
            name: format!("z = {:.0} mm", row.z * 1e3),
            points: r
                .series
                .iter()
                .map(|s| (s[0], s[2 + k] / row.sigma_v.max(1e-300)))
                .collect(),
            mark: Mark::Line,
            colour: k,
        })
        .collect();
    write_png(
        &out.join("excess_pressure.png"),
        &Plot {
            title: "Static deposit: excess pore pressure / sigma'_v".into(),
            x_label: "t (s)".into(),
            y_label: "du / sigma'_v".into(),
            series,
            log_x: false,
            log_y: false,
        },
    )?;
    std::fs::write(out.join("summary.txt"), table(r)).map_err(|e| IoError::new(out, e))
}

/// The case's checks on one run.
pub fn summary(r: &StaticResult) -> super::Summary {
    let mut s = super::Summary {
        case: format!("static-deposit (c_s = {} m/s)", r.sound_speed),
        ..Default::default()
    };
    s.checks.push(super::Check {
        name: "grains (at least 2,000 for the full-size case)".into(),
        value: r.grains as f64,
        lo: 2000.0,
        hi: f64::MAX,
    });
    for row in &r.rows {
        s.checks.push(super::Check {
            name: format!(
                "max |excess pore pressure| (Pa) at z = {:.1} mm (allowed 2 % of sigma'_v = {:.1} Pa plus floor {:.1} Pa)",
                row.z * 1e3,
                row.sigma_v,
                r.floor
            ),
            value: row.max_excess,
            lo: 0.0,
            hi: row.allowed,
        });
    }
    s.checks.push(super::Check {
        name: "base load / weight of fluid and grains (mean over the second half)".into(),
        value: r.base_load,
        lo: 1.0 - BASE_LOAD_TOLERANCE,
        hi: 1.0 + BASE_LOAD_TOLERANCE,
    });
    s.checks.push(super::Check {
        name: "largest |sum of the fluid's internal pair forces| / weight".into(),
        value: r.max_internal,
        lo: 0.0,
        hi: 1e-12,
    });
    s.checks.push(super::Check {
        name: "largest grain drift / mean diameter".into(),
        value: r.max_drift / r.mean_diameter,
        lo: 0.0,
        hi: 0.01,
    });
    s.checks.push(super::Check {
        name: "largest relative momentum imbalance of the exchange".into(),
        value: r.max_imbalance,
        lo: 0.0,
        hi: 1e-12,
    });
    s.figures.push(("model time (s)".into(), r.time));
    s.figures
        .push(("largest grain speed at the end (m/s)".into(), r.max_speed));
    s.figures.push(("wall-clock share SPH".into(), r.shares[0]));
    s.figures
        .push(("wall-clock share exchange".into(), r.shares[1]));
    s.figures.push(("wall-clock share DEM".into(), r.shares[2]));
    s
}

/// The checks of runs at several speeds of sound (NOTES asks for one at twice the paper's):
/// each run's own, and that the static result does not move: at every row the mean excess
/// pore pressure of each run lies within the row's allowance of the first run's.
pub fn summary_of_speeds(runs: &[StaticResult]) -> super::Summary {
    let mut s = super::Summary {
        case: "static-deposit".into(),
        ..Default::default()
    };
    for r in runs {
        let one = summary(r);
        s.checks.extend(one.checks.into_iter().map(|mut c| {
            c.name = format!("c_s {} m/s: {}", r.sound_speed, c.name);
            c
        }));
        s.figures.extend(
            one.figures
                .into_iter()
                .map(|(n, v)| (format!("c_s {} m/s: {n}", r.sound_speed), v)),
        );
    }
    if let Some((first, rest)) = runs.split_first() {
        for r in rest {
            for (a, b) in first.rows.iter().zip(&r.rows) {
                s.checks.push(super::Check {
                    name: format!(
                        "mean excess pore pressure at z = {:.1} mm, c_s {} against {} m/s: \
                         difference (Pa)",
                        a.z * 1e3,
                        r.sound_speed,
                        first.sound_speed
                    ),
                    value: b.mean_excess - a.mean_excess,
                    lo: -a.allowed,
                    hi: a.allowed,
                });
            }
        }
    }
    s
}

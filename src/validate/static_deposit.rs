//! `quicksand validate static-deposit`: a settled deposit under its fluid at 30 g, no shaking,
//! must stay at rest. Spurious pore pressure here would fake liquefaction later.
//!
//! Procedure: saturate ([`Saturation::build`], which re-settles the skeleton under its buoyant
//! weight), relax the fluid with the grains held (velocities damped with a 0.2 ms time
//! constant: a start-up procedure, not part of the model), then release the grains and run.
//! At every fluid row inside the soil the excess pore pressure is the row's mean pressure
//! minus its value at release; it must stay within 2 % of the initial vertical effective
//! stress there, `sigma'_v(z)` = buoyant weight of the grains above `z` per unit area, plus a
//! stated floor. Grains must not drift.

use crate::io::IoError;
use crate::io::csv::write_csv;
use crate::io::plot::{Mark, Plot, Series, write_png};
use crate::scenario::deposit::Deposit;
use crate::scenario::saturated::Saturation;
use crate::step::{CouplingError, GrainMotion, Simulation};
use glam::DVec3;
use std::fmt::Write as _;
use std::path::Path;

/// Durations (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticRun {
    /// Damped start of the fluid, grains held.
    pub relax: f64,
    /// Free run.
    pub duration: f64,
    /// Record every this many steps.
    pub every: u64,
    /// The floor on the excess pore pressure, as a fraction of `rho_f |g| dp` (the hydrostatic
    /// pressure over one particle spacing, the SPH's own pressure resolution).
    pub floor_fraction: f64,
}

impl StaticRun {
    /// The validation's 0.05 s.
    pub fn full() -> StaticRun {
        StaticRun {
            relax: 0.002,
            duration: 0.05,
            every: 50,
            floor_fraction: 0.01,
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
    }
}

fn row_pressure(sim: &Simulation, rows: &[Vec<usize>]) -> Vec<f64> {
    rows.iter()
        .map(|r| r.iter().map(|&i| sim.fluid().pressure[i]).sum::<f64>() / r.len() as f64)
        .collect()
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
    let (mut sim, _surface) = saturation.build(deposit, GrainMotion::Held)?;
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
        .map(|&z| buoyant_weight_above(&sim, z, g, rho_f) / area)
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
    let p0 = row_pressure(&sim, &rows);
    let mut max_excess = vec![0.0f64; rows.len()];
    let mut series = Vec::new();
    let mut max_imbalance: f64 = 0.0;
    let t0 = sim.time();
    let times0 = sim.stage_times();
    let steps0 = sim.steps();
    while sim.time() - t0 < plan.duration - 0.5 * sim.dt() {
        sim.step()?;
        max_imbalance = max_imbalance.max(super::sedimentation::imbalance(&sim));
        let p = row_pressure(&sim, &rows);
        for k in 0..rows.len() {
            max_excess[k] = max_excess[k].max((p[k] - p0[k]).abs());
        }
        if (sim.steps() - steps0).is_multiple_of(plan.every) {
            let mut r = vec![sim.time() - t0];
            r.extend(p.iter().zip(&p0).map(|(a, b)| a - b));
            series.push(r);
            if (sim.steps() - steps0).is_multiple_of(20 * plan.every) {
                let floor = plan.floor_fraction * rho_f * g * dp;
                let worst_ratio = (0..rows.len())
                    .filter(|&k| !rows[k].is_empty())
                    .map(|k| max_excess[k] / (0.02 * sigma[k] + floor))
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
    let floor = plan.floor_fraction * rho_f * g * dp;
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
                allowed: 0.02 * sigma[k] + floor,
            })
            .collect(),
        floor,
        max_drift,
        mean_diameter,
        max_speed,
        max_imbalance,
        time: sim.time() - t0,
        steps: sim.steps() - steps0,
        shares: [s / total, e / total, d / total],
        series,
    })
}

/// The rows of fluid particles (by their height now, `dp` thick) wholly inside the soil, one
/// spacing below the highest grain centroid: each row's mid-height (m) and its particles.
fn soil_rows(sim: &Simulation, dp: f64) -> (Vec<f64>, Vec<Vec<usize>>) {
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

/// The buoyant weight (N) of the grains whose centroids lie above `z`: `(m - rho_f V) g`.
fn buoyant_weight_above(sim: &Simulation, z: f64, g: f64, rho_f: f64) -> f64 {
    let st = sim.dem().state();
    let vol = sim.grain_volumes();
    (0..st.len())
        .filter(|&a| st.position[a].z > z)
        .map(|a| st.mass[a] * g - rho_f * vol[a] * g)
        .sum::<f64>()
}

/// The comparison table as text.
pub fn table(r: &StaticResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Static saturated deposit: {} grains, {} fluid particles, {:.3} s ({} steps); floor \
         {:.1} Pa\n{:>8} {:>12} {:>14} {:>12} {:>6}",
        r.grains,
        r.fluid_particles,
        r.time,
        r.steps,
        r.floor,
        "z (mm)",
        "sigma'_v Pa",
        "max |du| Pa",
        "allowed Pa",
        "ok"
    );
    for row in &r.rows {
        let _ = writeln!(
            s,
            "{:>8.1} {:>12.1} {:>14.2} {:>12.1} {:>6}",
            row.z * 1e3,
            row.sigma_v,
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
    let mut header = vec!["t_s".to_string()];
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
                .map(|s| (s[0], s[1 + k] / row.sigma_v.max(1e-300)))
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

/// The case's checks.
pub fn summary(r: &StaticResult) -> super::Summary {
    let mut s = super::Summary {
        case: "static-deposit".into(),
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

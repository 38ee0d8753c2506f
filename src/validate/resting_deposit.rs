//! Validation case `resting-deposit`: a settled deposit left to itself under each normal model
//! of the contact law ([`NormalModel`]), to show whether the paper's law, which can pump energy
//! into a rocking face contact, leaves a deposit less at rest than the volumetric law that
//! cannot.
//!
//! The deposit (settled under [`NormalModel::Depth`]) is stepped as it was settled but without
//! local damping for [`FREE_TIME`] of model time, at half its settling step. For
//! [`NormalModel::Volume`] it is first re-settled under that model with the settling's local
//! damping and step for [`RESETTLE_STEPS`] steps (its vertex contacts are softer and sink
//! deeper, `NormalModel` doc), then stepped the same way. The depth law is also stepped at the
//! settling step itself: for blocks PFC's critical-step estimate is no bound, and a deposit
//! stepped at 0.8 of it may be disturbed after some milliseconds where one at half is not.
//!
//! Measured over each free run: the kinetic energy (at the end, and its largest value) over
//! `W d`, the deposit's weight times its mean grain diameter (the energy of lifting the
//! deposit by one grain), and the base load over the weight (mean, standard deviation and
//! largest deviation over the records); the share of block overlaps that took a closed form
//! and the wall time per step. Checked: the mean base load of the runs at half the
//! step equals the weight within 0.5 % under both models (a deposit at rest carries its
//! weight, `validate::deposit`).

use super::deposit::{BASE_LOAD_TOLERANCE, base_wall, settled_config};
use super::{Check, Summary, ValidateError, io_err};
use crate::dem::{DemSystem, NormalModel};
use crate::scenario::deposit::Deposit;
use std::fmt::Write as _;
use std::path::Path;

/// Model time of each free run (s).
pub const FREE_TIME: f64 = 0.012;
/// Steps of re-settling under the volumetric model before its free run.
pub const RESETTLE_STEPS: u64 = 80_000;
/// Records per free run.
pub const RECORDS: u64 = 200;

/// What one free run measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rest {
    /// Kinetic energy over `W d` at the end and at its largest.
    pub ke_end: f64,
    pub ke_max: f64,
    /// Base load over the weight: mean, standard deviation, largest deviation from 1.
    pub load_mean: f64,
    pub load_std: f64,
    pub load_worst: f64,
    /// Highest grain centroid above the base at the end (m).
    pub top: f64,
    /// Share of the block overlaps taken in closed form (`geometry::narrow`).
    pub closed_form: f64,
    /// Wall-clock time per step (s).
    pub wall_per_step: f64,
}

/// Steps `sys` for `steps` steps, recording [`RECORDS`] times into `csv` (rows
/// `run,step,time_s,ke_over_wd,base_load_ratio`), and returns what it measured.
fn free_run(
    sys: &mut DemSystem,
    steps: u64,
    weight: f64,
    diameter: f64,
    model: &str,
    csv: &mut String,
) -> Rest {
    let (mut n, mut sum, mut sum2, mut worst, mut ke_max) = (0.0, 0.0, 0.0, 0.0f64, 0.0f64);
    let mut ke = 0.0;
    let every = (steps / RECORDS).max(1);
    let closed = |s: crate::geometry::narrow::NarrowStats| {
        (
            s.overlaps,
            s.vertex_face + s.edge_edge + s.vertex_edge + s.edge_corner,
        )
    };
    let before = closed(sys.narrow_stats());
    let start = std::time::Instant::now();
    for k in 1..=steps {
        sys.step();
        if k % every == 0 {
            let load = -sys.wall_forces()[0].z / weight;
            ke = sys.kinetic_energy() / (weight * diameter);
            ke_max = ke_max.max(ke);
            n += 1.0;
            sum += load;
            sum2 += load * load;
            worst = worst.max((load - 1.0).abs());
            let _ = writeln!(csv, "{model},{k},{:e},{ke:e},{load:e}", sys.time());
        }
    }
    let wall_per_step = start.elapsed().as_secs_f64() / steps.max(1) as f64;
    let after = closed(sys.narrow_stats());
    let closed_form = (after.1 - before.1) as f64 / (after.0 - before.0).max(1) as f64;
    let mean = sum / n;
    let top = sys
        .state()
        .position
        .iter()
        .map(|x| x.z)
        .fold(f64::MIN, f64::max);
    Rest {
        ke_end: ke,
        ke_max,
        load_mean: mean,
        load_std: (sum2 / n - mean * mean).max(0.0).sqrt(),
        load_worst: worst,
        top,
        closed_form,
        wall_per_step,
    }
}

/// Runs the case on `d` with free runs of `free_time` (s) and `resettle` re-settling steps,
/// writes `rest.csv` and the summary into `out`, and returns the summary.
pub fn run(
    d: &Deposit,
    free_time: f64,
    resettle: u64,
    out: &Path,
) -> Result<Summary, ValidateError> {
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let weight: f64 = d.state.mass.iter().sum::<f64>() * 9.81 * d.spec.g_level;
    let diameter = d
        .library
        .shapes()
        .iter()
        .map(|s| s.equivalent_diameter())
        .sum::<f64>()
        / d.library.len().max(1) as f64;
    let mut csv = String::from("run,step,time_s,ke_over_wd,base_load_ratio\n");
    let dt = d.spec.dt;
    let steps = |dt: f64| (free_time / dt).round() as u64;
    let free = |mut sys: DemSystem, dt: f64, name: &str, csv: &mut String| {
        sys.set_time_step(dt)?;
        Ok::<_, ValidateError>(free_run(&mut sys, steps(dt), weight, diameter, name, csv))
    };
    let fresh = |law| -> Result<DemSystem, ValidateError> {
        let mut cfg = settled_config(d);
        cfg.law.normal_model = law;
        Ok(d.system(cfg, vec![base_wall()?])?)
    };
    let depth = free(fresh(NormalModel::Depth)?, 0.5 * dt, "depth", &mut csv)?;
    let depth_full = free(fresh(NormalModel::Depth)?, dt, "depth_full_step", &mut csv)?;
    let mut sys = fresh(NormalModel::Volume)?;
    sys.set_local_damping(d.spec.local_damping)?;
    sys.steps(resettle);
    sys.set_local_damping(0.0)?;
    let volume = free(sys, 0.5 * dt, "volume", &mut csv)?;
    let path = out.join("rest.csv");
    std::fs::write(&path, csv).map_err(io_err(&path))?;

    let mut s = Summary {
        case: "resting-deposit".into(),
        ..Summary::default()
    };
    let runs = [
        ("depth law", depth),
        ("volume law", volume),
        ("depth law at the settling step", depth_full),
    ];
    for (name, r) in &runs[..2] {
        s.checks.push(Check {
            name: format!("{name}: mean base load / weight over {free_time} s"),
            value: r.load_mean,
            lo: 1.0 - BASE_LOAD_TOLERANCE,
            hi: 1.0 + BASE_LOAD_TOLERANCE,
        });
    }
    for (name, r) in runs {
        s.figures.extend([
            (
                format!("{name}: kinetic energy / (W d) at the end"),
                r.ke_end,
            ),
            (format!("{name}: largest kinetic energy / (W d)"), r.ke_max),
            (format!("{name}: base load / weight, std"), r.load_std),
            (
                format!("{name}: base load / weight, largest deviation"),
                r.load_worst,
            ),
            (format!("{name}: highest centroid (m)"), r.top),
            (
                format!("{name}: share of block overlaps in closed form"),
                r.closed_form,
            ),
            (
                format!("{name}: wall time per step (ms, a timing, not a check)"),
                r.wall_per_step * 1e3,
            ),
        ]);
    }
    s.figures.extend([
        ("grains".into(), d.state.len() as f64),
        (
            "re-settling steps under the volumetric law".into(),
            resettle as f64,
        ),
        ("settling time step (s)".into(), dt),
    ]);
    s.write(out).map_err(io_err(out))?;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use crate::io::deposit;
    use std::path::Path;

    #[test]
    #[ignore = "re-settles 300 blocks under the volumetric law: 40,000 steps, a minute or two"]
    fn both_normal_models_carry_a_settled_deposits_weight() {
        // The committed 300-block fixture, 2 ms of each free run.
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/deposit_300_12mm.json");
        let d = deposit::load(&path).unwrap();
        let out = std::env::temp_dir().join("quicksand_resting_deposit_test");
        let s = super::run(&d, 2e-3, 40_000, &out).unwrap();
        eprintln!("{}", s.text());
        assert!(s.passed(), "{}", s.text());
    }
}

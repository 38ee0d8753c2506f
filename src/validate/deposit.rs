//! Validation case `deposit` (paper Section 4.1, [`DepositSpec::paper`]): 2,000 blocks of d_eq uniform in
//! 1.5-2.5 mm and sphericity 0.98 settled at 30 g in a 24 x 24 mm periodic box over a base wall
//! at z = 0. The side is a multiple of the SPH spacing (4 mm) and at least 2 x 2h = 20 mm, so
//! that the fluid can later fill the same box.
//!
//! Checks: the base wall carries the weight of all grains within 0.5 % (at the end of settling,
//! and again after the saved deposit is loaded and stepped on its own); the porosity of the
//! slab clear of the base and the surface lies in 0.38-0.46 (paper: about 0.43); the grains are
//! at rest (kinetic over released potential energy below the criterion). Reported: mean
//! coordination number, height, bulk porosity, steps, model and wall time.

use super::{Check, Summary, ValidateError, io_err};
use crate::dem::{DemConfig, Wall, WallMotion};
use crate::io::checkpoint::{self, Checkpoints};
use crate::io::deposit;
use crate::scenario::deposit::{Deposit, DepositSpec, SettleProgress};
use glam::DVec3;
use std::fmt::Write as _;
use std::path::Path;

/// Allowed deviation of the base load from the weight.
pub const BASE_LOAD_TOLERANCE: f64 = 0.005;
/// Allowed porosity range.
pub const POROSITY: (f64, f64) = (0.38, 0.46);
/// Steps run on a reloaded deposit before its base load is measured again.
pub const RELOAD_STEPS: u64 = 2000;

/// The checks on a settled deposit: its report, then a reload run of [`RELOAD_STEPS`] steps
/// (fresh contact history, the settling law without local damping) and the base load there.
pub fn check(d: &Deposit) -> Result<Summary, ValidateError> {
    let r = d.report;
    let mut s = Summary {
        case: "deposit".into(),
        ..Summary::default()
    };
    s.checks.push(Check {
        name: "base load / weight at the end of settling".into(),
        value: r.base_load_ratio,
        lo: 1.0 - BASE_LOAD_TOLERANCE,
        hi: 1.0 + BASE_LOAD_TOLERANCE,
    });
    s.checks.push(Check {
        name: "porosity (slab one d_max clear of base and surface)".into(),
        value: r.porosity_slab.unwrap_or(f64::NAN),
        lo: POROSITY.0,
        hi: POROSITY.1,
    });
    s.checks.push(Check {
        name: "kinetic / released potential energy".into(),
        value: r.ke_ratio,
        lo: 0.0,
        hi: d.spec.ke_ratio,
    });
    let reload = reload_base_load(d, RELOAD_STEPS)?;
    s.checks.push(Check {
        name: format!("mean base load / weight over {RELOAD_STEPS} steps after reload"),
        value: reload,
        lo: 1.0 - BASE_LOAD_TOLERANCE,
        hi: 1.0 + BASE_LOAD_TOLERANCE,
    });
    s.figures = vec![
        ("grains".into(), d.state.len() as f64),
        ("coordination number".into(), r.coordination),
        ("height of the highest grain top (m)".into(), r.height),
        (
            "bulk porosity (to the highest grain top)".into(),
            r.porosity_bulk,
        ),
        ("steps".into(), r.steps as f64),
        ("model time (s)".into(), r.time),
        ("time step (s)".into(), d.spec.dt),
    ];
    Ok(s)
}

/// The mean base load over the weight while `d`, loaded into a system with the settling law,
/// gravity and time step and no local damping (the saved contact history restored), is
/// stepped `steps` times. The mean over the run is the weight plus the change of the grains'
/// vertical momentum over its duration, so it tests that the base carries a deposit at rest
/// even if the deposit rings (a file without contact history makes it sag and ring while the
/// shear springs take up load again).
pub fn reload_base_load(d: &Deposit, steps: u64) -> Result<f64, ValidateError> {
    let mut sys = d.system(settled_config(d), vec![base_wall()?])?;
    let mut sum = 0.0;
    for _ in 0..steps {
        sys.step();
        sum += -sys.wall_forces()[0].z;
    }
    let w: f64 = sys.state().mass.iter().sum::<f64>() * 9.81 * d.spec.g_level;
    Ok(sum / steps.max(1) as f64 / w)
}

/// The settling configuration of `d` without local damping: its domain, time step, contact law
/// and gravity.
pub fn settled_config(d: &Deposit) -> DemConfig {
    let mut cfg = DemConfig::new(d.domain, d.spec.dt);
    cfg.gravity = DVec3::new(0.0, 0.0, -9.81 * d.spec.g_level);
    cfg.law = d.spec.law;
    cfg
}

/// The base wall of a deposit: the plane z = 0, normal +z, fixed.
pub fn base_wall() -> Result<Wall, ValidateError> {
    Ok(Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed)?)
}

/// Settles `spec`, writes `progress.csv`, `deposit.json` and the summary into `out`, and
/// returns the summary and the deposit. `progress` sees every check of the settling criterion.
/// Every [`CHECKPOINT_EVERY_S`](checkpoint::CHECKPOINT_EVERY_S) of wall time the state so far
/// goes to `checkpoint.json` (a deposit file, not yet settled; `progress.csv` is rewritten with
/// it: [`checkpoint`]), so that a run stopped early leaves something to inspect.
///
/// With `resume`, settling goes on from that checkpoint ([`DepositSpec::resume_with`]).
pub fn run(
    spec: &DepositSpec,
    out: &Path,
    resume: Option<&Deposit>,
    mut progress: impl FnMut(&SettleProgress),
) -> Result<(Summary, Deposit), ValidateError> {
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let t0 = std::time::Instant::now();
    let mut csv = String::from("steps,time_s,ke_ratio,base_load_ratio,contacts,wall_s\n");
    let mut checkpoints = Checkpoints::new(out);
    let each = |p: &SettleProgress| {
        let wall = t0.elapsed().as_secs_f64();
        checkpoints.offer(wall, || spec.snapshot(p.system, p.ke_ratio), &csv);
        let _ = writeln!(
            csv,
            "{},{:e},{:e},{:e},{},{:.3}",
            p.steps,
            p.time,
            p.ke_ratio,
            p.base_load_ratio,
            p.contacts,
            t0.elapsed().as_secs_f64()
        );
        progress(p);
    };
    let d = match resume {
        Some(from) => spec.resume_with(from, each)?,
        None => spec.prepare_with(each)?,
    };
    let wall = t0.elapsed().as_secs_f64();
    let path = out.join(checkpoint::LOG);
    std::fs::write(&path, csv).map_err(io_err(&path))?;
    let path = out.join("deposit.json");
    deposit::save(&d, &path)?;
    let mut s = check(&d)?;
    s.figures.push(("settling wall time (s)".into(), wall));
    s.write(out).map_err(io_err(out))?;
    Ok((s, d))
}

#[cfg(test)]
mod tests {
    use crate::scenario::deposit::DepositSpec;

    #[test]
    #[ignore = "the full-size deposit check: 2,000 blocks settled at 30 g, hours on 2 cores"]
    fn full_size_deposit_carries_its_weight_at_the_papers_porosity() {
        let spec = DepositSpec::paper();
        let out = std::env::temp_dir().join("quicksand_validate_deposit");
        let (s, d) = super::run(&spec, &out, None, |_| {}).unwrap();
        eprintln!("{}", s.text());
        assert!(s.passed(), "{}", s.text());
        assert_eq!(d.state.len(), 2000);
    }
}

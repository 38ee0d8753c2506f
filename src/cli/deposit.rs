//! `quicksand deposit`: settle a deposit of blocks and write it to a file.
//!
//! Settings come from defaults (the full-size validation deposit), then an optional TOML file
//! (`--config`, keys as the long options with `_` for `-`), then the options on the command
//! line. Lengths are in millimetres. Every value is checked before anything runs, and a bad
//! one is named with the key, the value and what is allowed: the settings, their file and
//! their checks are [`quicksand::io::settings`].

use super::CmdResult;
use super::progress::Settling;
use clap::Args;
use quicksand::io::deposit;
use quicksand::io::settings::{DepositSettings, read_config, spec_from};
use std::path::PathBuf;
use std::process::ExitCode;

/// Options of `quicksand deposit`. Each setting overrides the TOML file's key of the same name.
#[derive(Debug, Default, Clone, Args)]
pub struct DepositArgs {
    /// TOML file with any of the keys below (e.g. `grains = 300`, `side_x = 12.0`).
    #[arg(long)]
    pub config: Option<PathBuf>,
    #[command(flatten)]
    pub settings: DepositSettings,
    /// Make the deposit of this scenario file (its `[deposit]` keys: settle dry, then
    /// re-settle under buoyancy for `resettle_steps`), for the scenario's `deposit.file` to
    /// start from; only `--out` may be given beside it.
    #[arg(long, conflicts_with_all = ["config", "grains", "side_x", "side_y", "d_min", "d_max",
        "sphericity", "seed", "g_level", "friction", "damping", "ke_ratio", "dt", "max_steps",
        "resume"])]
    pub scenario: Option<PathBuf>,
    /// Go on settling a saved deposit (a checkpoint, or a deposit saved without contact
    /// history) with its own settings; the other settings must not be given.
    #[arg(long, conflicts_with_all = ["config", "grains", "side_x", "side_y", "d_min", "d_max",
        "sphericity", "seed", "g_level", "friction", "damping", "ke_ratio", "dt", "max_steps"])]
    pub resume: Option<PathBuf>,
}

pub fn run(a: DepositArgs) -> CmdResult {
    if let Some(path) = &a.scenario {
        return from_scenario(path, a.settings.out.clone());
    }
    let settings = match &a.config {
        Some(p) => {
            let file = read_config(p)?;
            a.settings.over(file)
        }
        None => a.settings,
    };
    let (spec, out, from) = match &a.resume {
        Some(p) => {
            let d = deposit::load(p)?;
            let out = settings
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from("deposit.json"));
            println!(
                "resuming {} at step {} (t = {} s) with its own settings",
                p.display(),
                d.report.steps,
                d.report.time
            );
            (d.spec.clone(), out, Some(d))
        }
        None => {
            let (spec, out) = spec_from(&settings)?;
            (spec, out, None)
        }
    };
    // Fail on an unwritable output before the long run, not after it.
    quicksand::io::writable(&out)?;
    println!(
        "settling {} blocks (d_eq {}-{} mm, sphericity {}, seed {}) in a {} x {} mm periodic box \
         at {} g: dt {:e} s, friction {}, local damping {}, until kinetic / released potential \
         energy < {:e} (at most {} steps)",
        spec.grains,
        spec.gradation.d_min() * 1e3,
        spec.gradation.d_max() * 1e3,
        spec.sphericity,
        spec.seed,
        spec.side[0] * 1e3,
        spec.side[1] * 1e3,
        spec.g_level,
        spec.dt,
        spec.law.mu,
        spec.local_damping,
        spec.ke_ratio,
        spec.max_steps
    );
    let t0 = std::time::Instant::now();
    let mut bar = Settling::new(spec.max_steps, spec.ke_ratio);
    let d = match &from {
        Some(f) => spec.resume_with(f, |p| bar.update(p))?,
        None => spec.prepare_with(|p| bar.update(p))?,
    };
    bar.finish();
    let wall = t0.elapsed().as_secs_f64();
    deposit::save(&d, &out)?;
    let r = d.report;
    let settled = r.ke_ratio < spec.ke_ratio;
    println!("wrote {}", out.display());
    println!(
        "  porosity {} (slab clear of base and surface), {:.4} (bulk, to the highest grain top)",
        r.porosity_slab
            .map_or("n/a (deposit too thin)".to_string(), |p| format!("{p:.4}")),
        r.porosity_bulk
    );
    println!("  coordination number {:.3}", r.coordination);
    println!("  height {:.3} mm", r.height * 1e3);
    println!("  base load / weight {:.5}", r.base_load_ratio);
    println!(
        "  steps {} (model time {:.4} s), wall time {:.1} s, kinetic / released potential energy {:.2e}{}",
        r.steps,
        r.time,
        wall,
        r.ke_ratio,
        if settled {
            ""
        } else {
            " (NOT settled: max_steps reached)"
        }
    );
    Ok(if settled {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// Undamped DEM steps of the rest check of a scenario's deposit (1.2 ms at the paper's step:
/// many periods of its slowest contact modes).
const REST_CHECK_STEPS: u64 = 2_000;

/// `quicksand deposit --scenario FILE`: the scenario's deposit, settled and re-settled (a tiled
/// one as its column, then repeated), and checked at rest.
fn from_scenario(path: &std::path::Path, out: Option<PathBuf>) -> CmdResult {
    let file = quicksand::io::scenario::read(path)?;
    let plan = &file.plan;
    let out = out.unwrap_or_else(|| PathBuf::from(format!("{}-deposit.json", plan.name)));
    quicksand::io::writable(&out)?;
    let spec = &plan.deposit;
    let column = spec.column();
    let [tx, ty] = spec.tiles;
    println!(
        "scenario {}: settling {} blocks in a {} x {} mm periodic box at {} g, then re-settling \
         {} DEM steps under buoyancy{}",
        path.display(),
        column.grains,
        column.side[0] * 1e3,
        column.side[1] * 1e3,
        spec.g_level,
        plan.saturation.resettle_steps,
        if [tx, ty] == [1, 1] {
            String::new()
        } else {
            format!(", then tiling it {tx} x {ty} to {} grains", spec.grains)
        }
    );
    let t0 = std::time::Instant::now();
    let mut bar = Settling::new(spec.max_steps, spec.ke_ratio);
    let dry = column.prepare_with(|p| bar.update(p))?;
    bar.finish();
    let settled = t0.elapsed().as_secs_f64();
    if dry.report.ke_ratio >= spec.ke_ratio {
        deposit::save(&dry, &out)?;
        println!(
            "NOT settled after {} steps: wrote the state to {}",
            dry.report.steps,
            out.display()
        );
        return Ok(ExitCode::FAILURE);
    }
    let d = plan.saturation.resettle(&dry)?;
    let resettled = t0.elapsed().as_secs_f64();
    let d = if [tx, ty] == [1, 1] {
        d
    } else {
        // The re-settled column too: other tilings of it (`quicksand resettle COLUMN OUT
        // --tile NXxNY`) need no settling.
        let column_out = out.with_file_name(format!(
            "{}-column.json",
            out.file_stem()
                .map_or("deposit".into(), |s| s.to_string_lossy())
        ));
        deposit::save(&d, &column_out)?;
        println!("wrote the re-settled column {}", column_out.display());
        d.tiled_at_rest(tx, ty)?
    };
    deposit::save(&d, &out)?;
    let r = d.report;
    println!(
        "wrote {}: {} grains, height {:.3} mm, porosity {:.4} (slab), coordination {:.3}, {} + \
         {} steps; wall time {settled:.0} s settling, {:.0} s re-settling, {:.0} s in all",
        out.display(),
        d.state.len(),
        r.height * 1e3,
        r.porosity(),
        r.coordination,
        r.steps,
        plan.saturation.resettle_steps,
        resettled - settled,
        t0.elapsed().as_secs_f64()
    );
    let t1 = std::time::Instant::now();
    let c = plan.saturation.rest_check(&d, REST_CHECK_STEPS)?;
    println!(
        "at rest under its buoyant weight ({} DEM steps without local damping, {:.0} s): base \
         load / weight {:.5}; grain speeds: median {:.2e}, 99th percentile {:.2e}, largest \
         {:.2e} m/s; mean displacement {:.2e} m",
        c.steps,
        t1.elapsed().as_secs_f64(),
        c.base_load_ratio,
        c.median_speed,
        c.speed_p99,
        c.max_speed,
        c.mean_displacement
    );
    Ok(ExitCode::SUCCESS)
}

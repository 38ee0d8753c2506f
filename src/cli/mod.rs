//! Command line (clap derive). `run SCENARIO` runs a shaking-table experiment, and no
//! subcommand runs the default scenario (`scenarios/quick.toml`); `check SCENARIO` tells what
//! a run will be without running it; `resume RUN_DIR` continues a stopped run from its last
//! checkpoint; `plot RUN_DIR` redraws a run folder's plots from its tables;
//! `dynamic-properties SCENARIO` fits `G_max`, `Vs` and `f0` to a small-strain run;
//! `amplification SCENARIO` runs it at several frequencies (Table 2); `deposit` settles a deposit
//! and writes it; `resettle` re-settles one under its fluid's buoyancy; `validate <case>` runs
//! a full-size validation case (see `quicksand::validate`).

mod amplification;
mod check;
mod deposit;
mod progress;
mod properties;
mod resettle;
mod run;
mod validate;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(
    name = "quicksand",
    version,
    about = "SPH-DEM simulation of saturated granular soil (Sizkow & El Shamy)"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a shaking-table experiment from a scenario file into a run folder.
    Run(run::RunArgs),
    /// Resume a stopped run from its last checkpoint, to the same end as an unstopped run.
    Resume(run::ResumeArgs),
    /// Redraw every plot of a run folder from its CSV tables (a finished or interrupted run).
    Plot(run::PlotArgs),
    /// Check a scenario without running it: sizes, time steps against their limits, steps per
    /// phase, memory and predicted wall time.
    Check(check::CheckArgs),
    /// Settle a deposit of blocks under a g-level and write it to a file.
    Deposit(Box<deposit::DepositArgs>),
    /// Run a small-strain scenario (or fit a finished run) and print G_max by depth, Vs and f0.
    DynamicProperties(properties::PropertiesArgs),
    /// Run a small-strain scenario at several frequencies: surface amplification against the
    /// closed form of a damped layer (the paper's Table 2).
    Amplification(amplification::AmplificationArgs),
    /// Re-settle a saved deposit under its pore fluid's buoyancy (optionally tiled) and write it.
    Resettle(resettle::ResettleArgs),
    /// Run a full-size validation case and write its CSV and summary.
    Validate {
        /// Case name: deposit, sedimentation, porous-block or static-deposit.
        case: String,
        /// Output folder (default out/validate/<case>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Deposit case: check this saved deposit instead of settling a new one; static-deposit:
        /// the deposit to saturate.
        #[arg(long, conflicts_with = "resume")]
        from: Option<PathBuf>,
        /// Deposit case: go on settling from this checkpoint (out/.../checkpoint.json).
        #[arg(long)]
        resume: Option<PathBuf>,
    },
}

/// Runs the command line and turns errors into a message and a failure status.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => run::run(run::RunArgs {
            scenario: run::DEFAULT_SCENARIO.into(),
            out: None,
        }),
        Some(Command::Run(a)) => run::run(a),
        Some(Command::Check(a)) => check::run(a),
        Some(Command::Resume(a)) => run::resume(a),
        Some(Command::Plot(a)) => run::plot(a),
        Some(Command::Deposit(a)) => deposit::run(*a),
        Some(Command::Resettle(a)) => resettle::run(a),
        Some(Command::DynamicProperties(a)) => properties::run(a),
        Some(Command::Amplification(a)) => amplification::run(a),
        Some(Command::Validate {
            case,
            out,
            from,
            resume,
        }) => validate::run(&case, out, from, resume),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// What a command returns: its exit status, or an error to print.
pub type CmdResult = Result<ExitCode, Box<dyn std::error::Error>>;

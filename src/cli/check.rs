//! `quicksand check SCENARIO`: what the run will be, without running it
//! (`quicksand::experiment::check`); fails when a time step breaks a limit.

use super::CmdResult;
use clap::Args;
use quicksand::experiment::check;
use quicksand::io::scenario;
use std::path::PathBuf;
use std::process::ExitCode;

/// Options of `quicksand check`.
#[derive(Debug, Clone, Args)]
pub struct CheckArgs {
    /// The scenario file (TOML, `format = "quicksand-scenario-1"`).
    #[arg(default_value = super::run::DEFAULT_SCENARIO)]
    pub scenario: PathBuf,
}

pub fn run(a: CheckArgs) -> CmdResult {
    let file = scenario::read(&a.scenario)?;
    let report = check::check(&file)?;
    print!("{}", report.text(&file));
    if report.problems.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        Ok(ExitCode::FAILURE)
    }
}

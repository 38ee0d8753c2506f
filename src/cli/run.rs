//! `quicksand run SCENARIO` (and the bare `quicksand`, which runs `scenarios/quick.toml`): the
//! shaking-table experiment from one scenario file into a run folder
//! (`quicksand::experiment`).

use super::CmdResult;
use clap::Args;
use quicksand::experiment;
use quicksand::io::scenario;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The scenario `cargo run --release` runs.
pub const DEFAULT_SCENARIO: &str = "scenarios/quick.toml";

/// Options of `quicksand run`.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// The scenario file (TOML, `format = "quicksand-scenario-1"`).
    #[arg(default_value = DEFAULT_SCENARIO)]
    pub scenario: PathBuf,
    /// The run folder [default: out/<scenario name>/].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(a: RunArgs) -> CmdResult {
    if !a.scenario.exists() && a.scenario == Path::new(DEFAULT_SCENARIO) {
        return Err(format!(
            "the default scenario {DEFAULT_SCENARIO} is not here: run `quicksand` from the \
             repository's root (where `cargo run --release` runs it), or give a scenario file"
        )
        .into());
    }
    let file = scenario::read(&a.scenario)?;
    let folder = a
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(&file.plan.name));
    let mut watch = super::progress::Run::new();
    let summary = experiment::run(&file, &folder, &mut watch)?;
    drop(watch);
    plots(&summary)
}

/// Options of `quicksand resume`.
#[derive(Debug, Clone, Args)]
pub struct ResumeArgs {
    /// The run folder of a stopped `quicksand run`.
    pub folder: PathBuf,
}

pub fn resume(a: ResumeArgs) -> CmdResult {
    let mut watch = super::progress::Run::new();
    let summary = experiment::resume(&a.folder, &mut watch)?;
    drop(watch);
    plots(&summary)
}

#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// A run folder (finished or interrupted) holding the run's CSV tables.
    pub folder: PathBuf,
}

pub fn plot(a: PlotArgs) -> CmdResult {
    experiment::plots::draw(&a.folder)?;
    list_plots(&a.folder)
}

fn plots(summary: &experiment::Summary) -> CmdResult {
    list_plots(&summary.folder)
}

/// Prints the run folder's plots.
fn list_plots(folder: &std::path::Path) -> CmdResult {
    let mut png: Vec<String> = std::fs::read_dir(folder)?
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| n.ends_with(".png"))
        .collect();
    png.sort();
    println!("plots in {}: {}", folder.display(), png.join(", "));
    Ok(ExitCode::SUCCESS)
}

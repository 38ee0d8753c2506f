//! The run folder's record of the run: the scenario as run (`scenario.toml`, every default
//! filled in), the manifest (`manifest.json`: version, git revision, start and end time, wall
//! time, threads, and per phase its steps, grain-steps and fluid-steps) and the log (`run.log`,
//! each line timestamped).

use crate::io::IoError;
use crate::io::scenario::ScenarioFile;
use crate::scenario::deposit::Deposit;
use crate::step::Simulation;
use serde::Serialize;
use std::io::Write as _;
use std::path::Path;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// One phase's work.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct PhaseLog {
    pub name: String,
    pub wall_seconds: f64,
    /// SPH steps (coupled phases) and DEM steps.
    pub sph_steps: u64,
    pub dem_steps: u64,
    /// DEM steps times grains, SPH steps times fluid particles.
    pub grain_steps: f64,
    pub fluid_steps: f64,
    /// Model time at the phase's end (s).
    pub model_time: f64,
}

impl PhaseLog {
    /// The dry deposit: its settling's steps if this run `generated` it, zero when loaded (the
    /// file's steps are not this run's); `started` is when the phase began.
    pub fn dem(name: &str, d: &Deposit, generated: bool, started: Instant) -> PhaseLog {
        let wall = started.elapsed().as_secs_f64();
        let steps = if generated { d.report.steps } else { 0 };
        PhaseLog {
            name: name.to_string(),
            wall_seconds: wall,
            sph_steps: 0,
            dem_steps: steps,
            grain_steps: steps as f64 * d.state.len() as f64,
            fluid_steps: 0.0,
            model_time: d.report.time,
        }
    }

    /// The buoyant re-settling of `steps` DEM steps.
    pub fn resettle(d: &Deposit, steps: u64, started: Instant) -> PhaseLog {
        PhaseLog {
            name: "resettle".to_string(),
            wall_seconds: started.elapsed().as_secs_f64(),
            sph_steps: 0,
            dem_steps: steps,
            grain_steps: steps as f64 * d.state.len() as f64,
            fluid_steps: 0.0,
            model_time: 0.0,
        }
    }

    /// A coupled phase of `steps` SPH steps of `sim`.
    pub fn coupled(name: &str, sim: &Simulation, steps: u64, started: Instant) -> PhaseLog {
        let sub = sim.config().substeps as u64;
        PhaseLog {
            name: name.to_string(),
            wall_seconds: started.elapsed().as_secs_f64(),
            sph_steps: steps,
            dem_steps: steps * sub,
            grain_steps: (steps * sub) as f64 * sim.dem().state().len() as f64,
            fluid_steps: steps as f64 * sim.fluid().len() as f64,
            model_time: sim.time(),
        }
    }
}

/// The manifest.
#[derive(Debug, Clone, Serialize)]
pub struct Manifest {
    pub program: String,
    pub version: String,
    /// `git rev-parse HEAD` where the run was started (with `-dirty` for uncommitted changes),
    /// or why it is unknown.
    pub git_revision: String,
    pub scenario: String,
    pub started_utc: String,
    pub finished_utc: String,
    pub wall_seconds: f64,
    pub threads: usize,
    /// `completed`, or the error that stopped the run.
    pub outcome: String,
    pub phases: Vec<PhaseLog>,
    /// When the run was resumed from a checkpoint (`quicksand resume`), if it was.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub resumed_utc: Vec<String>,
    #[serde(skip)]
    started: Option<Instant>,
}

impl Manifest {
    /// Starts the run folder: creates it and writes the scenario as run.
    pub fn start(file: &ScenarioFile, folder: &Path) -> Result<Manifest, IoError> {
        std::fs::create_dir_all(folder).map_err(|e| IoError::new(folder, e))?;
        // The deposit file as an absolute path, so that the copy runs from the run folder.
        let mut scenario = file.scenario.clone();
        if let Some(p) = file.deposit_path() {
            let abs = std::fs::canonicalize(&p).unwrap_or(p);
            scenario.deposit.file = abs.display().to_string();
        }
        let text = toml::to_string(&scenario).map_err(|e| IoError::new(folder, e))?;
        let path = folder.join("scenario.toml");
        let head = format!(
            "# The scenario {} as run, every default filled in (the deposit file's path made \
             absolute).\n",
            file.path.display()
        );
        // A run started again from its own folder's scenario (a resume with no checkpoint)
        // keeps the file as its first start wrote it.
        let same = |a: &Path, b: &Path| match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        };
        if !same(&file.path, &path) {
            std::fs::write(&path, head + &text).map_err(|e| IoError::new(&path, e))?;
        }
        Ok(Manifest {
            program: env!("CARGO_PKG_NAME").to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            git_revision: git_revision(),
            scenario: file.path.display().to_string(),
            started_utc: utc_now(),
            finished_utc: String::new(),
            wall_seconds: 0.0,
            threads: rayon::current_num_threads(),
            outcome: String::new(),
            phases: Vec::new(),
            resumed_utc: Vec::new(),
            started: Some(Instant::now()),
        })
    }

    /// The manifest of a run resumed in `folder` (its scenario as run already there), with
    /// the phases it finished before its checkpoint and the time it first started; its wall
    /// time counts from now.
    pub fn resume(folder: &Path, phases: Vec<PhaseLog>, started_utc: String) -> Manifest {
        Manifest {
            program: env!("CARGO_PKG_NAME").to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            git_revision: git_revision(),
            scenario: folder.join("scenario.toml").display().to_string(),
            started_utc,
            finished_utc: String::new(),
            wall_seconds: 0.0,
            threads: rayon::current_num_threads(),
            outcome: String::new(),
            phases,
            resumed_utc: vec![utc_now()],
            started: Some(Instant::now()),
        }
    }

    pub fn phase(&mut self, p: PhaseLog) {
        self.phases.push(p);
    }

    /// Closes the run with its `outcome`: end time, wall time, and the manifest written.
    pub fn finish(&mut self, folder: &Path, outcome: &str) -> Result<(), IoError> {
        self.outcome = outcome.to_string();
        self.finished_utc = utc_now();
        self.wall_seconds = self.started.map_or(0.0, |s| s.elapsed().as_secs_f64());
        let path = folder.join("manifest.json");
        let text = serde_json::to_string_pretty(self).map_err(|e| IoError::new(&path, e))?;
        std::fs::write(&path, text + "\n").map_err(|e| IoError::new(&path, e))
    }
}

/// Writes each line to the user's log and, timestamped, to `run.log`.
pub struct Logger<'a, 'b> {
    file: std::fs::File,
    path: std::path::PathBuf,
    user: &'a mut super::Log<'b>,
}

impl<'a, 'b> Logger<'a, 'b> {
    pub fn new(folder: &Path, user: &'a mut super::Log<'b>) -> Result<Self, IoError> {
        let path = folder.join("run.log");
        let file = std::fs::File::create(&path).map_err(|e| IoError::new(&path, e))?;
        Ok(Logger { file, path, user })
    }

    /// The logger of a resumed run: `run.log` is appended to.
    pub fn append(folder: &Path, user: &'a mut super::Log<'b>) -> Result<Self, IoError> {
        let path = folder.join("run.log");
        let file = std::fs::OpenOptions::new()
            .append(true)
            .create(true)
            .open(&path)
            .map_err(|e| IoError::new(&path, e))?;
        Ok(Logger { file, path, user })
    }

    /// Tells the user how the phase in hand stands (not logged).
    pub fn progress(&mut self, p: &super::Progress<'_>) {
        self.user.progress(p);
    }

    pub fn line(&mut self, text: &str) -> Result<(), IoError> {
        self.user.line(text);
        writeln!(self.file, "{} {text}", utc_now())
            .and_then(|_| self.file.flush())
            .map_err(|e| IoError::new(&self.path, e))
    }
}

fn git_revision() -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match git(&["rev-parse", "HEAD"]) {
        Some(rev) => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty { format!("{rev}-dirty") } else { rev }
        }
        None => "unknown (not started in a git checkout)".to_string(),
    }
}

/// The present time as `YYYY-MM-DDTHH:MM:SSZ`.
pub fn utc_now() -> String {
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

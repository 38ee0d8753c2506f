//! The shaking-table experiment of paper Section 4, from a checked scenario to the end of
//! shaking: [`run`] takes the phases in order, each ending with its state saved in the run
//! folder (`phases/`, deposit files that can start another scenario, as the paper reuses one
//! deposit for the level and sloping cases and both amplitudes):
//!
//! 1. `deposit`: generate and settle dry ([`DepositSpec::prepare_with`]; a tiled deposit,
//!    `deposit.tiles`, as its column), or load the scenario's saved deposit (its spec must be
//!    the scenario's);
//! 2. `resettle`: bring it to rest under the load it carries once coupled: the buoyant
//!    weight `g (1 - rho_f / rho_s)`, and on a slope the pore fluid's downslope weight too
//!    ([`Saturation::buoyant_gravity`](crate::scenario::saturated::Saturation::buoyant_gravity),
//!    [`Saturation::resettle`](crate::scenario::saturated::Saturation::resettle); skipped when
//!    the file records it); a generated tiled deposit's column is then repeated with its
//!    contacts, at rest ([`Deposit::tiled_at_rest`](crate::scenario::deposit::Deposit::tiled_at_rest));
//! 3. `saturate`: fill the pores and the free water with fluid at hydrostatic pressure
//!    ([`Saturation::build`](crate::scenario::saturated::Saturation::build));
//! 4. `relax`: the coupled system free, the base at rest, for the scenario's relaxation;
//! 5. `shake`: the base follows its motion to the end of the envelope;
//! 6. `dissipate`: the base at rest again, for the post-shaking time.
//!
//! At every record the stability guard checks the state (`guard`): a run that goes wrong stops
//! with a diagnosis, its histories and a ParaView frame of the state written. The coupled
//! phases (`coupled`) write checkpoints as the scenario says; [`resume`] continues a stopped
//! run from the last one to the same bits as a run that was not stopped. [`check::check`]
//! tells what a run will be without running it; [`properties`] fits the small-strain run's
//! stress-strain loops (`quicksand dynamic-properties`), and [`amplification`] runs it at
//! several frequencies against the closed form of a damped layer (`quicksand amplification`).
//!
//! The run folder holds the scenario as run (defaults filled in), a manifest (version, git
//! revision, times, threads, steps per phase), the log, the phases' states, the time
//! histories (`record`, `output`), the ParaView frames (`frames`, `vtk/`) and the checkpoint.
//! The user sees the run through a [`Watch`]: its lines, and the progress of each coupled
//! phase.

pub mod amplification;
pub mod check;
mod coupled;
pub mod frames;
pub mod guard;
pub mod manifest;
pub mod output;
pub mod plots;
pub mod properties;
pub mod record;
mod resume;
mod watch;

pub use coupled::{CHECKPOINT, RunCheckpoint};
pub use resume::resume;

pub use watch::{Log, Progress, Watch};

use crate::io::DepositFileError;
use crate::io::deposit as deposit_file;
use crate::io::scenario::ScenarioFile;
use crate::scenario::deposit::{Deposit, DepositSpec, measure};
use crate::step::{CouplingError, GrainMotion, Simulation};
use manifest::{Manifest, PhaseLog};
use record::Recorder;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What stops an experiment.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    #[error("{0}")]
    Deposit(#[from] DepositFileError),
    #[error("{phase}: {source}")]
    Coupling {
        phase: &'static str,
        source: CouplingError,
    },
    #[error("{0}")]
    Grains(#[from] crate::dem::DemError),
    #[error("{0}")]
    Io(#[from] crate::io::IoError),
    /// The saved deposit was not made by the scenario's `[deposit]` keys.
    #[error(
        "deposit file {path} was made with {what}, the scenario's [deposit] says {want}: make \
         it with `quicksand deposit` from this scenario, or set the keys to the file's"
    )]
    DepositMismatch {
        path: String,
        what: String,
        want: String,
    },
    /// The stability guard stopped the run (`guard`); the histories up to it are written.
    #[error(
        "{phase}: the run became unstable at t = {time:.6} s model: {what}. The histories up to \
         here are in the run folder"
    )]
    Unstable {
        phase: &'static str,
        time: f64,
        what: String,
    },
    #[error("{0}")]
    Checkpoint(#[from] crate::io::framed::FramedError),
    /// A run folder that cannot be resumed.
    #[error("cannot resume {folder}: {why}")]
    NotResumable { folder: String, why: String },
    /// A depth below the deposit's base.
    #[error(
        "`output.depths_m` = {depth} m (prototype) lies below the deposit's base: its surface is \
         {height} m (prototype) above the base"
    )]
    DepthBelowBase { depth: f64, height: f64 },
    /// A measurement volume that does not fit the column.
    #[error(
        "the measurement volume at `output.depths_m` = {depth} m (prototype) does not fit: {why}"
    )]
    VolumeOutside { depth: f64, why: String },
    /// A run folder whose loops cannot give the small-strain properties.
    #[error("cannot fit the stress-strain loops of {folder}: {why}")]
    Properties { folder: String, why: String },
}

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct Summary {
    pub folder: PathBuf,
    pub manifest: Manifest,
    /// Per slab: prototype depth (m) and the largest `r_u` during the shaking and at the end.
    pub peaks: Vec<(f64, f64, f64)>,
}

/// Runs the scenario `file` into the run folder `folder` (module doc), writing each line of
/// the log to `log` and to `folder/run.log`.
pub fn run(
    file: &ScenarioFile,
    folder: &Path,
    log: &mut Log<'_>,
) -> Result<Summary, ExperimentError> {
    let mut man = Manifest::start(file, folder)?;
    // A new run in an old folder: the old run's checkpoints must not be resumed into it.
    for suffix in ["", ".prev", ".tmp", ".prev.tmp", ".refused"] {
        let _ = std::fs::remove_file(folder.join(format!("{CHECKPOINT}{suffix}")));
    }
    let mut out = manifest::Logger::new(folder, log)?;
    let result = phases(file, folder, &mut man, &mut out);
    conclude(folder, man, &mut out, result)
}

/// Closes a run (or a resumed leg of one) with its outcome: the manifest written, the last
/// line logged, the summary or the error that stopped it.
fn conclude(
    folder: &Path,
    mut man: Manifest,
    out: &mut manifest::Logger<'_, '_>,
    result: Result<Vec<(f64, f64, f64)>, ExperimentError>,
) -> Result<Summary, ExperimentError> {
    match result {
        Ok(peaks) => {
            man.finish(folder, "completed")?;
            out.line(&format!(
                "wrote {} (wall time {:.0} s)",
                folder.display(),
                man.wall_seconds
            ))?;
            Ok(Summary {
                folder: folder.to_path_buf(),
                manifest: man,
                peaks,
            })
        }
        Err(e) => {
            // The manifest and the log of a stopped run are what diagnoses it.
            let _ = out.line(&format!("stopped: {e}"));
            let _ = man.finish(folder, &e.to_string());
            Err(e)
        }
    }
}

/// The phases of [`run`], logging to `out` and recording each in `man`; the peaks of `r_u`.
fn phases(
    file: &ScenarioFile,
    folder: &Path,
    man: &mut Manifest,
    out: &mut manifest::Logger<'_, '_>,
) -> Result<Vec<(f64, f64, f64)>, ExperimentError> {
    let plan = &file.plan;
    let n = plan.scale();
    out.line(&format!(
        "scenario {} ({}): {} g, slope {:.1} deg, base {} g at {} Hz (prototype), shaking {:.3} to \
         {:.3} s model, end {:.3} s model ({:.2} s prototype)",
        file.path.display(),
        plan.name,
        n,
        plan.gravity.slope.to_degrees(),
        plan.saturation.base.amplitude / (crate::gravity::STANDARD_GRAVITY * n),
        plan.saturation.base.frequency / n,
        plan.relax_end,
        plan.shaking_end,
        plan.end,
        plan.end * n
    ))?;
    // 1. The deposit.
    let t0 = Instant::now();
    let deposit = match file.deposit_path() {
        Some(path) => {
            let d = deposit_file::load(&path)?;
            same_spec(&path, &d.spec, &plan.deposit)?;
            let left = plan.saturation.resettle_steps
                - plan
                    .saturation
                    .steps_done(&d)
                    .min(plan.saturation.resettle_steps);
            out.line(&predict(file, left).text())?;
            out.line(&format!(
                "deposit: {} grains from {} (height {:.2} mm, porosity {:.3})",
                d.state.len(),
                path.display(),
                d.report.height * 1e3,
                d.report.porosity()
            ))?;
            d
        }
        None => {
            out.line(&predict(file, plan.saturation.resettle_steps).text())?;
            let [tx, ty] = plan.deposit.tiles;
            out.line(&if [tx, ty] == [1, 1] {
                format!(
                    "deposit: generating and settling {} grains (up to {} DEM steps)",
                    plan.deposit.grains, plan.deposit.max_steps
                )
            } else {
                format!(
                    "deposit: generating and settling a column of {} grains (up to {} DEM \
                     steps), re-settled and then tiled {tx} x {ty} to {} grains",
                    plan.deposit.column().grains,
                    plan.deposit.max_steps,
                    plan.deposit.grains
                )
            })?;
            // A line every 20 s of wall time while it settles.
            let mut last = Instant::now();
            let mut shown = Instant::now();
            plan.deposit.column().prepare_with(|p| {
                if shown.elapsed().as_secs_f64() > 0.5 {
                    shown = Instant::now();
                    out.progress(&Progress {
                        phase: "deposit",
                        start: 0.0,
                        until: f64::NAN,
                        time: p.time,
                        steps: p.steps,
                        total: p.max_steps,
                        scale: n,
                        ru: &[],
                    });
                }
                if last.elapsed().as_secs_f64() > 20.0 {
                    last = Instant::now();
                    let _ = out.line(&format!(
                        "  deposit: step {} of at most {}, kinetic / released potential energy \
                         {:.2e} (rest below {:.0e}), base load {:.4} of the weight",
                        p.steps, p.max_steps, p.ke_ratio, plan.deposit.ke_ratio, p.base_load_ratio
                    ));
                }
            })?
        }
    };
    save(folder, "1-deposit", &deposit)?;
    man.phase(PhaseLog::dem(
        "deposit",
        &deposit,
        file.deposit_path().is_none(),
        t0,
    ));
    // 2. Buoyant re-settling.
    let t0 = Instant::now();
    let sat = plan.saturation;
    let done = sat.steps_done(&deposit);
    out.line(&format!(
        "resettle: {} DEM steps under buoyant gravity ({} recorded by the deposit)",
        sat.resettle_steps.saturating_sub(done),
        done
    ))?;
    let mut last = Instant::now();
    let deposit = sat
        .resettle_with(&deposit, |taken, left| {
            out.progress(&Progress {
                phase: "resettle",
                start: 0.0,
                until: f64::NAN,
                time: f64::NAN,
                steps: taken,
                total: left,
                scale: n,
                ru: &[],
            });
            if last.elapsed().as_secs_f64() > 20.0 {
                last = Instant::now();
                let _ = out.line(&format!("  resettle: {taken} of {left} DEM steps"));
            }
        })
        .map_err(|e| coupling("resettle", e))?;
    // A generated tiled deposit is its column so far: re-settled, it is repeated at rest.
    let [tx, ty] = plan.deposit.tiles;
    let [cx, cy] = deposit.spec.tiles;
    let deposit = if [cx, cy] == [tx, ty] {
        deposit
    } else {
        let d = deposit
            .tiled_at_rest(tx / cx, ty / cy)
            .map_err(|e| coupling("tile", e.into()))?;
        out.line(&format!(
            "tiled the re-settled column {} x {} to {} grains",
            tx / cx,
            ty / cy,
            d.state.len()
        ))?;
        d
    };
    save(folder, "2-resettled", &deposit)?;
    man.phase(PhaseLog::resettle(
        &deposit,
        sat.resettle_steps.saturating_sub(done),
        t0,
    ));
    // 3. Saturation.
    let t0 = Instant::now();
    let (sim, z_s) = sat
        .build(&deposit, GrainMotion::Free)
        .map_err(|e| coupling("saturate", e))?;
    let height = deposit.report.height;
    for &d in &plan.depths {
        if d >= height {
            return Err(ExperimentError::DepthBelowBase {
                depth: d * n,
                height: height * n,
            });
        }
    }
    let layout = record::Layout {
        sphere_radius: plan.sphere_radius,
        slab: plan.slab,
        profile_every: plan.profile_every,
        profile_slice: plan.profile_slice,
    };
    for &d in &plan.depths {
        let v = layout.volume(&sim, height, d);
        // The paper's shallowest sphere just reaches the surface: round-off must not refuse it.
        v.fits(&sim.dem().config().domain, 0.0, height * (1.0 + 1e-9))
            .map_err(|why| ExperimentError::VolumeOutside { depth: d * n, why })?;
    }
    let rec = Recorder::new(&sim, height, &plan.depths, &layout, z_s);
    let porosity = deposit.report.porosity();
    let dr = plan.drainage(height, porosity);
    out.line(&format!(
        "saturate: {} fluid particles, {} grains, free surface {:.2} mm; SPH step {:e} s ({} DEM \
         sub-steps of {:e} s)",
        sim.fluid().len(),
        sim.dem().state().len(),
        z_s * 1e3,
        sim.dt(),
        sat.substeps,
        sat.dt_dem
    ))?;
    out.line(&format!(
        "drainage: k {:.2e} m/s (Kozeny-Carman {:.2e}), c_v {:.3} m^2/s with M {:.0} MPa: \
         0.85 H^2 / c_v = {:.1} ms model against a loading period of {:.1} ms ({:.1} periods)",
        dr.conductivity,
        dr.kozeny_carman,
        dr.c_v,
        plan.modulus / 1e6,
        dr.time * 1e3,
        dr.period * 1e3,
        dr.time / dr.period
    ))?;
    for (i, (v, d)) in rec.probes.volumes.iter().zip(&rec.depths).enumerate() {
        let place = match *v {
            crate::measure::Volume::Slab { z_lo, z_hi } => format!(
                "slab {:.1} to {:.1} mm above the base",
                z_lo * 1e3,
                z_hi * 1e3
            ),
            crate::measure::Volume::Sphere { centre, radius } => format!(
                "sphere of radius {:.1} mm centred {:.1} mm above the base",
                radius * 1e3,
                centre.z * 1e3
            ),
        };
        out.line(&format!(
            "  volume at {:.2} m prototype ({place}): buoyant weight above {:.0} Pa",
            d * n,
            rec.probes.buoyant[i]
        ))?;
    }
    man.phase(PhaseLog::coupled("saturate", &sim, 0, t0));
    let mut frames = frames::Frames::new(folder, plan.vtk_every, z_s, sat.sph.rho0)?;
    frames.write(&sim)?;
    // 4-6. Relax, shake, dissipate.
    let c = coupled::Coupled {
        sim,
        rec,
        frames,
        at: coupled::Place {
            phase: 0,
            started: false,
            steps0: 0,
            next_record: 0.0,
        },
    };
    coupled::run(file, folder, man, out, &deposit, c)
}

/// Grain-steps per second of the dry settling and of the coupled phases (DEM sub-steps times
/// grains), measured on this machine by the quick scenario's run and its deposit (2,200
/// blocks, 2 threads; `BENCHMARKS.md`): the basis of the predicted wall time.
pub const SETTLING_RATE: f64 = 4.5e5;
pub const COUPLED_RATE: f64 = 3.4e5;

/// What a run will cost, predicted before it starts from its sizes and the measured rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    pub grains: usize,
    /// Fluid particles, from the box and the deposit's height at porosity 0.45.
    pub fluid: usize,
    /// DEM steps of the settling (at most; 0 when the deposit is loaded) and re-settling, and
    /// SPH steps of the coupled phases.
    pub settle_steps: u64,
    pub resettle_steps: u64,
    pub coupled_steps: u64,
    /// Predicted wall time (s).
    pub wall: f64,
}

impl Prediction {
    fn text(&self) -> String {
        format!(
            "sizes: {} grains, about {} fluid particles; at most {} DEM steps of settling and {} \
             of re-settling, {} coupled steps; predicted wall time {:.1} h here (at {:.1e} \
             grain-steps/s settling, {:.1e} coupled)",
            self.grains,
            self.fluid,
            self.settle_steps,
            self.resettle_steps,
            self.coupled_steps,
            self.wall / 3600.0,
            SETTLING_RATE,
            COUPLED_RATE
        )
    }
}

/// The prediction for `file` with `resettle_steps` of re-settling still to do.
pub fn predict(file: &ScenarioFile, resettle_steps: u64) -> Prediction {
    let plan = &file.plan;
    let spec = &plan.deposit;
    let sat = &plan.saturation;
    let area = spec.side[0] * spec.side[1];
    let height = spec.grains as f64 * spec.gradation.mean_grain_volume() / (area * 0.55);
    let dp = sat.sph.dp;
    let fluid = (area * (height + sat.free_water) / dp.powi(3)).round() as usize;
    // A generated deposit is settled and re-settled as its column (the whole deposit when
    // untiled); a loaded one is re-settled whole.
    let (settle_steps, prepared) = if plan.deposit_file.is_some() {
        (0, spec.grains)
    } else {
        (spec.max_steps, spec.column().grains)
    };
    let dt_sph = sat.dt_dem * sat.substeps as f64;
    let coupled_steps = (plan.end / dt_sph).ceil() as u64;
    let g = spec.grains as f64;
    let wall = (settle_steps + resettle_steps) as f64 * prepared as f64 / SETTLING_RATE
        + (coupled_steps * sat.substeps as u64) as f64 * g / COUPLED_RATE;
    Prediction {
        grains: spec.grains,
        fluid,
        settle_steps,
        resettle_steps,
        coupled_steps,
        wall,
    }
}

fn coupling(phase: &'static str, source: CouplingError) -> ExperimentError {
    ExperimentError::Coupling { phase, source }
}

/// The grains of `sim` as a deposit file (the spec, shapes and re-settling record of `from`),
/// measured afresh but for the energy ratio, which stays the settling's (the ratio of a
/// coupled phase's kinetic energy to a settling's released energy means nothing).
fn grains_of(sim: &Simulation, from: &Deposit) -> Deposit {
    let dem = sim.dem();
    Deposit {
        domain: dem.config().domain,
        state: dem.state().clone(),
        report: measure(dem, dem.step_count(), from.report.ke_ratio),
        contacts: dem.saved_contacts(),
        ..from.clone()
    }
}

fn save(folder: &Path, name: &str, d: &Deposit) -> Result<(), ExperimentError> {
    let dir = folder.join("phases");
    std::fs::create_dir_all(&dir).map_err(|e| crate::io::IoError::new(&dir, e))?;
    deposit_file::save(d, &dir.join(format!("{name}.json")))?;
    Ok(())
}

/// Refuses a saved deposit whose spec is not the scenario's, naming the first difference.
fn same_spec(path: &Path, file: &DepositSpec, want: &DepositSpec) -> Result<(), ExperimentError> {
    let f = |v: &dyn std::fmt::Debug| format!("{v:?}");
    let fields = [
        ("grains", f(&file.grains), f(&want.grains)),
        ("sides (m)", f(&file.side), f(&want.side)),
        ("gradation", f(&file.gradation), f(&want.gradation)),
        ("sphericity", f(&file.sphericity), f(&want.sphericity)),
        ("density (kg/m^3)", f(&file.density), f(&want.density)),
        ("seed", f(&file.seed), f(&want.seed)),
        ("g-level", f(&file.g_level), f(&want.g_level)),
        ("contact law", f(&file.law), f(&want.law)),
        (
            "local damping",
            f(&file.local_damping),
            f(&want.local_damping),
        ),
        ("rest criterion", f(&file.ke_ratio), f(&want.ke_ratio)),
        ("DEM step (s)", f(&file.dt), f(&want.dt)),
        ("max steps", f(&file.max_steps), f(&want.max_steps)),
        ("tiles", f(&file.tiles), f(&want.tiles)),
    ];
    for (name, a, b) in fields {
        if a != b {
            return Err(ExperimentError::DepositMismatch {
                path: path.display().to_string(),
                what: format!("{name} {a}"),
                want: format!("{name} {b}"),
            });
        }
    }
    Ok(())
}

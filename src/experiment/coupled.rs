//! The coupled phases of a run (relax, shake, dissipate) and their checkpoints.
//!
//! A checkpoint ([`RunCheckpoint`], `checkpoint.bin` in the run folder, `io::framed`) holds
//! everything the rest of the run depends on: the simulation's exact state
//! (`step::SimCheckpoint`), where the phases stand, the histories recorded so far, the
//! ParaView frames written, the phases finished and the scenario's text as run. It is written
//! every `output.checkpoint_every_s` of model time and every `output.checkpoint_wall_s` of
//! wall time, with the histories flushed beside it, and once more at the end. Writing one
//! reads the state and changes nothing, so the run's results do not depend on when (or
//! whether) checkpoints are written, and a run resumed from one (`resume`) ends with the
//! same bits as the run that was not stopped.

use super::frames::{Frames, FramesState};
use super::guard::Guard;
use super::manifest::{self, Manifest, PhaseLog};
use super::record::Recorder;
use super::watch::Span;
use super::{ExperimentError, coupling, grains_of, output, save};
use crate::io::framed;
use crate::io::scenario::ScenarioFile;
use crate::scenario::deposit::Deposit;
use crate::step::{SimCheckpoint, Simulation};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// The coupled phases: name, and the name of the state saved at its end.
pub(super) const PHASES: [(&str, &str); 3] = [
    ("relax", "3-relaxed"),
    ("shake", "4-shaken"),
    ("dissipate", "5-dissipated"),
];

/// The checkpoint file of a run folder.
pub const CHECKPOINT: &str = "checkpoint.bin";

/// The format name a run checkpoint carries.
const FORMAT: &str = "quicksand-run-checkpoint-2";

/// Where the coupled phases stand.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(super) struct Place {
    /// The phase in progress (an index of [`PHASES`]; their count once all are done).
    pub phase: usize,
    /// Whether it has begun (its first line logged, the displacements' origin taken).
    pub started: bool,
    /// The simulation's steps when it began.
    pub steps0: u64,
    /// Model time of the next record (s).
    pub next_record: f64,
}

/// A run's coupled phases as they stand: what runs them and what a checkpoint of them holds.
pub(super) struct Coupled {
    pub sim: Simulation,
    pub rec: Recorder,
    pub frames: Frames,
    pub at: Place,
}

/// The checkpoint of a run (module doc).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunCheckpoint {
    format: String,
    /// The program's version that wrote it: postcard's encoding does not describe itself,
    /// so another version's layout is refused rather than decoded into shifted fields.
    version: String,
    /// The text of the run folder's `scenario.toml` when the run began.
    pub(super) scenario: String,
    pub(super) started_utc: String,
    pub(super) at: Place,
    pub(super) sim: SimCheckpoint,
    pub(super) rec: Recorder,
    pub(super) frames: FramesState,
    pub(super) phases_done: Vec<PhaseLog>,
}

impl RunCheckpoint {
    /// Model time (s) of the checkpoint.
    pub fn time(&self) -> f64 {
        self.sim.time()
    }

    /// The simulation's state in it.
    pub fn simulation(&self) -> &SimCheckpoint {
        &self.sim
    }

    /// Whether the run it was taken from had finished.
    pub fn finished(&self) -> bool {
        self.at.phase >= PHASES.len()
    }

    /// Refuses a checkpoint of another format or another scenario than `scenario`'s text.
    pub(super) fn check(&self, scenario: &str, path: &Path) -> Result<(), ExperimentError> {
        let why = if self.format != FORMAT {
            format!("its format is {}, this program reads {FORMAT}", self.format)
        } else if self.version != env!("CARGO_PKG_VERSION") {
            format!(
                "it was written by quicksand {}, this is {}",
                self.version,
                env!("CARGO_PKG_VERSION")
            )
        } else if self.scenario != scenario {
            "the run folder's scenario.toml is not the one the checkpoint was taken with".into()
        } else {
            return Ok(());
        };
        Err(ExperimentError::NotResumable {
            folder: path.display().to_string(),
            why,
        })
    }
}

impl RunCheckpoint {
    /// Refuses a checkpoint whose histories or frames do not fit the plan's slabs and the
    /// grains (a damaged or foreign file that passed its checksum).
    pub(super) fn fits(
        &self,
        plan: &crate::scenario::shaking_table::Plan,
        folder: &Path,
    ) -> Result<(), ExperimentError> {
        let ok = self.rec.fits(plan.depths.len(), self.sim.grains())
            && self.frames.fits(self.sim.grains())
            && self.at.phase <= PHASES.len();
        if ok {
            return Ok(());
        }
        Err(ExperimentError::NotResumable {
            folder: folder.display().to_string(),
            why: "its checkpoint's histories or frames do not fit the scenario's slabs or its \
                  grains (a damaged or foreign file)"
                .into(),
        })
    }
}

/// SPH steps of `dt` (s) the phase loop takes from model time `from` to `until` (s): it steps
/// while `t < until - dt / 2`.
pub(super) fn steps_to(from: f64, until: f64, dt: f64) -> u64 {
    ((until - from) / dt - 0.5).ceil().max(0.0) as u64
}

/// When the next checkpoint is due.
struct Cadence {
    every: Option<f64>,
    wall: Option<f64>,
    next: f64,
    last: Instant,
}

impl Cadence {
    fn due(&mut self, sim: &Simulation) -> bool {
        let by_model = self.every.is_some() && sim.time() >= self.next - 0.5 * sim.dt();
        let by_wall = self
            .wall
            .is_some_and(|w| self.last.elapsed().as_secs_f64() >= w);
        if by_model || by_wall {
            if let Some(e) = self.every {
                while self.next <= sim.time() + 0.5 * sim.dt() {
                    self.next += e;
                }
            }
            self.last = Instant::now();
        }
        by_model || by_wall
    }
}

/// Writes a checkpoint of `c` (and the histories beside it) into `folder`.
fn write_checkpoint(
    folder: &Path,
    c: &Coupled,
    scenario: &str,
    man: &Manifest,
    n: f64,
) -> Result<(), ExperimentError> {
    output::write(folder, &c.rec, n)?;
    let ck = RunCheckpoint {
        format: FORMAT.to_string(),
        version: env!("CARGO_PKG_VERSION").to_string(),
        scenario: scenario.to_string(),
        started_utc: man.started_utc.clone(),
        at: c.at,
        sim: c.sim.checkpoint(),
        rec: c.rec.clone(),
        frames: c.frames.state(),
        phases_done: man.phases.clone(),
    };
    framed::write(&folder.join(CHECKPOINT), &ck)?;
    Ok(())
}

/// Runs the coupled phases from where `c` stands to the end, checkpointing as the scenario
/// says; `deposit` is the re-settled deposit (its spec and shapes name the saved states).
/// Returns the peaks of `r_u` per slab: prototype depth (m), peak during the shaking, last.
pub(super) fn run(
    file: &ScenarioFile,
    folder: &Path,
    man: &mut Manifest,
    out: &mut manifest::Logger<'_, '_>,
    deposit: &Deposit,
    mut c: Coupled,
) -> Result<Vec<(f64, f64, f64)>, ExperimentError> {
    let plan = &file.plan;
    let sat = &plan.saturation;
    let n = plan.scale();
    let scenario_path = folder.join("scenario.toml");
    let scenario = std::fs::read_to_string(&scenario_path)
        .map_err(|e| crate::io::IoError::new(&scenario_path, e))?;
    let guard = Guard::for_run(&c.sim, sat.base.peaks().0);
    let ends = [plan.relax_end, plan.shaking_end, plan.end];
    let mut cadence = Cadence {
        every: plan.checkpoint_every,
        wall: plan.checkpoint_wall,
        next: c.sim.time() + plan.checkpoint_every.unwrap_or(0.0),
        last: Instant::now(),
    };
    while c.at.phase < PHASES.len() {
        let (phase, save_as) = PHASES[c.at.phase];
        let until = ends[c.at.phase];
        let t0 = Instant::now();
        if !c.at.started {
            c.at.started = true;
            c.at.steps0 = c.sim.steps();
            out.line(&format!(
                "{phase}: to {:.4} s model ({:.3} s prototype), {} SPH steps",
                until,
                until * n,
                steps_to(c.sim.time(), until, c.sim.dt())
            ))?;
            if phase == "shake" {
                output::write_network(folder, &c.sim, "1_before_shaking", n)?;
                c.frames.set_reference(&c.sim);
                c.rec.start_shaking(&c.sim, 0.5 * plan.relax_end);
                let p = &c.rec.probes;
                if let Some(r) = &p.contact {
                    for (v, d) in c.rec.depths.iter().enumerate() {
                        out.line(&format!(
                            "  at {:.2} m prototype: initial vertical effective stress {:.0} Pa \
                             from the contact stress, {:.0} Pa from the buoyant weight above \
                             (ratio {:.3}), {} grains",
                            d * n,
                            r.contact[v],
                            r.buoyant[v],
                            r.contact[v] / r.buoyant[v],
                            p.samples.last().map_or(0, |s| s[v].grains)
                        ))?;
                    }
                }
            }
        }
        let steps0 = c.at.steps0;
        let split0 = c.sim.split_steps().0;
        let mut last_report = Instant::now();
        let mut last_progress = Instant::now();
        let leg0 = c.sim.steps();
        let span = Span {
            phase,
            start: c.sim.time(),
            until,
            steps0,
            total: (c.sim.steps() - steps0) + steps_to(c.sim.time(), until, c.sim.dt()),
            scale: n,
        };
        let mid = 0.5 * (plan.relax_end + plan.shaking_end);
        while c.sim.time() < until - 0.5 * c.sim.dt() {
            let before = c.sim.time();
            if let Err(e) = c.sim.step() {
                // Keep what was computed.
                let _ = output::write(folder, &c.rec, n);
                return Err(coupling(phase, e));
            }
            if c.sim.time() >= c.at.next_record - 0.5 * c.sim.dt() {
                c.rec.record(&c.sim, &sat.base);
                c.at.next_record = c.sim.time() + plan.record_every;
                if let Some(what) = guard.check(&mut c.sim) {
                    // Keep what was computed; a failure to write it must not hide why.
                    let _ = output::write(folder, &c.rec, n);
                    c.frames.write(&c.sim)?;
                    return Err(ExperimentError::Unstable {
                        phase,
                        time: c.sim.time(),
                        what,
                    });
                }
            }
            if phase == "shake" && before < mid && c.sim.time() >= mid {
                output::write_network(folder, &c.sim, "2_mid_shaking", n)?;
            }
            c.frames.due(&c.sim)?;
            if cadence.due(&c.sim) {
                write_checkpoint(folder, &c, &scenario, man, n)?;
            }
            if last_progress.elapsed().as_secs_f64() > 0.5 {
                last_progress = Instant::now();
                out.progress(&span.at(&c.sim, &c.rec));
            }
            if last_report.elapsed().as_secs_f64() > 20.0 {
                last_report = Instant::now();
                let rate = (c.sim.steps() - leg0) as f64 / t0.elapsed().as_secs_f64();
                let left = ((until - c.sim.time()) / c.sim.dt()).max(0.0) / rate;
                let ru = c
                    .rec
                    .records
                    .last()
                    .map(|r| r.ru.clone())
                    .unwrap_or_default();
                out.line(&format!(
                    "  {phase}: t {:.4} s model ({:.3} s prototype), {:.0} steps/s, {:.0} s left \
                     in the phase; r_u {}",
                    c.sim.time(),
                    c.sim.time() * n,
                    rate,
                    left,
                    ru.iter()
                        .map(|v| format!("{v:.2}"))
                        .collect::<Vec<_>>()
                        .join(" ")
                ))?;
            }
        }
        out.progress(&span.at(&c.sim, &c.rec));
        match phase {
            "shake" => output::write_network(folder, &c.sim, "3_end_of_shaking", n)?,
            "dissipate" => output::write_network(folder, &c.sim, "4_end", n)?,
            _ => {}
        }
        output::write(folder, &c.rec, n)?;
        if let Some(r) = c.rec.records.last() {
            out.line(&format!(
                "  {phase} end: free water's mean velocity along x {:.3e} m/s (downslope on a \
                 slope), grains' largest speed {:.3e} m/s, surface grains {:.3e} m/s",
                r.free_water_velocity, r.grain_speed_max, r.surface_velocity
            ))?;
        }
        let (split, ways) = c.sim.split_steps();
        if split > split0 {
            out.line(&format!(
                "  {phase}: {} SPH steps split for the drag relaxation time (the most ways so \
                 far: {ways})",
                split - split0
            ))?;
        }
        save(folder, save_as, &grains_of(&c.sim, deposit))?;
        man.phase(PhaseLog::coupled(phase, &c.sim, c.sim.steps() - steps0, t0));
        out.line(&format!(
            "{phase}: done in {:.1} s wall",
            t0.elapsed().as_secs_f64()
        ))?;
        c.at.phase += 1;
        c.at.started = false;
    }
    c.frames.write(&c.sim)?;
    write_checkpoint(folder, &c, &scenario, man, n)?;
    if !c.frames.is_empty() {
        out.line(&format!(
            "ParaView: {} frames, open {}",
            c.frames.len(),
            folder.join("vtk/series.pvd").display()
        ))?;
    }
    let rec = &c.rec;
    let peaks = (0..rec.depths.len())
        .map(|s| {
            let last = rec
                .records
                .len()
                .checked_sub(1)
                .map_or(f64::NAN, |i| rec.ru(i, s));
            (
                rec.depths[s] * n,
                rec.peak_ru(s, plan.relax_end, plan.shaking_end),
                last,
            )
        })
        .collect::<Vec<_>>();
    for (d, peak, last) in &peaks {
        out.line(&format!(
            "r_u at {d:.2} m prototype: peak {peak:.2} during the shaking, {last:.2} at the end"
        ))?;
    }
    Ok(peaks)
}

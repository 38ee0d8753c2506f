//! `quicksand resume RUN_DIR`: a run stopped at any instant (killed, out of time, the machine
//! gone) goes on from its last checkpoint and ends as the run that was not stopped would
//! have, bit for bit in its histories, saved states and ParaView frames (`coupled`).
//!
//! The run folder is all it needs: `scenario.toml` (the scenario as run), the re-settled
//! deposit in `phases/2-resettled.json`, from which the simulation is built again as it was,
//! and `checkpoint.bin` (or, if that one is damaged or cut short, the one before it), whose
//! state is then put into it. The histories on disk are written back to the checkpoint's, so
//! that nothing recorded after it is doubled, and the ParaView index lists the frames written
//! by then. A folder whose run stopped before its first checkpoint is run again from its
//! scenario; one whose run finished is left as it is.

use super::coupled::{self, CHECKPOINT, Coupled, RunCheckpoint};
use super::frames::Frames;
use super::manifest::{self, Manifest};
use super::{ExperimentError, Log, Summary, coupling, output};
use crate::io::deposit as deposit_file;
use crate::io::{framed, scenario};
use crate::step::GrainMotion;
use std::path::Path;

/// Resumes the run in `folder` (module doc), logging to `log` and to `folder/run.log`.
pub fn resume(folder: &Path, log: &mut Log<'_>) -> Result<Summary, ExperimentError> {
    let not = |why: String| ExperimentError::NotResumable {
        folder: folder.display().to_string(),
        why,
    };
    let scenario_path = folder.join("scenario.toml");
    if !scenario_path.is_file() {
        return Err(not(
            "it has no scenario.toml: it is not a run folder (`quicksand run` makes one)".into(),
        ));
    }
    let file = scenario::read(&scenario_path).map_err(|e| not(e.to_string()))?;
    let ck_path = folder.join(CHECKPOINT);
    if !ck_path.exists() && !framed::previous(&ck_path).exists() {
        log.line(&format!(
            "no checkpoint in {}: the run is started again from its scenario",
            folder.display()
        ));
        return super::run(&file, folder, log);
    }
    let (ck, refused): (RunCheckpoint, _) = framed::read_latest(&ck_path)?;
    let text = std::fs::read_to_string(&scenario_path)
        .map_err(|e| crate::io::IoError::new(&scenario_path, e))?;
    ck.check(&text, folder)?;
    if ck.finished() {
        return Err(not(format!(
            "its run finished (at {:.4} s model); nothing is left to run",
            ck.time()
        )));
    }
    let mut man = Manifest::resume(folder, ck.phases_done.clone(), ck.started_utc.clone());
    let mut out = manifest::Logger::append(folder, log)?;
    if let Some(why) = refused {
        // Aside, so that the next checkpoint does not make it the previous one.
        let aside = ck_path.with_extension("bin.refused");
        let _ = std::fs::rename(&ck_path, &aside);
        out.line(&format!(
            "the last checkpoint was refused ({why}); using the one before it (the refused one \
             is kept as {})",
            aside.display()
        ))?;
    }
    out.line(&format!(
        "resume: from the checkpoint at {:.5} s model ({:.4} s prototype)",
        ck.time(),
        ck.time() * file.plan.scale()
    ))?;
    let result = continue_from(&file, folder, &mut man, &mut out, ck);
    super::conclude(folder, man, &mut out, result)
}

/// Builds the simulation again from the run folder, puts the checkpoint's state into it and
/// runs the coupled phases to the end.
fn continue_from(
    file: &scenario::ScenarioFile,
    folder: &Path,
    man: &mut Manifest,
    out: &mut manifest::Logger<'_, '_>,
    ck: RunCheckpoint,
) -> Result<Vec<(f64, f64, f64)>, ExperimentError> {
    let plan = &file.plan;
    let sat = plan.saturation;
    ck.fits(plan, folder)?;
    let deposit = deposit_file::load(&folder.join("phases/2-resettled.json"))?;
    let (mut sim, _) = sat
        .build(&deposit, GrainMotion::Free)
        .map_err(|e| coupling("resume", e))?;
    sim.restore(ck.sim).map_err(|e| coupling("resume", e))?;
    let frames = Frames::restore(
        folder,
        plan.vtk_every,
        ck.rec.free_surface,
        sat.sph.rho0,
        ck.frames,
    )?;
    // The histories back to the checkpoint's: what was recorded after it is recorded again.
    output::write(folder, &ck.rec, plan.scale())?;
    let c = Coupled {
        sim,
        rec: ck.rec,
        frames,
        at: ck.at,
    };
    coupled::run(file, folder, man, out, &deposit, c)
}

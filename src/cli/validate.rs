//! `quicksand validate <case>`: one match arm per case of `quicksand::validate`.

use super::CmdResult;
use super::progress::Settling;
use quicksand::io::{self, checkpoint};
use quicksand::scenario::deposit::DepositSpec;
use quicksand::validate::{self, CASES, Summary};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

pub fn run(
    case: &str,
    out: Option<PathBuf>,
    from: Option<PathBuf>,
    resume: Option<PathBuf>,
) -> CmdResult {
    let out = out.unwrap_or_else(|| Path::new("out/validate").join(case));
    let summary = match case {
        "deposit" => deposit(&out, from, resume)?,
        "sedimentation" => sedimentation(&out)?,
        "porous-block" => porous_block(&out)?,
        "static-deposit" => static_deposit(&out, from)?,
        "resting-deposit" => resting_deposit(&out, from)?,
        "consolidation" => consolidation(&out, from)?,
        _ => {
            let known: Vec<String> = CASES.iter().map(|(n, d)| format!("  {n}: {d}")).collect();
            return Err(format!(
                "validation case {case:?} is not known; the cases are:\n{}",
                known.join("\n")
            )
            .into());
        }
    };
    print!("{}", summary.text());
    println!("written to {}", out.display());
    Ok(if summary.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn deposit(
    out: &Path,
    from: Option<PathBuf>,
    resume: Option<PathBuf>,
) -> Result<Summary, Box<dyn std::error::Error>> {
    use validate::deposit as case;
    if let Some(path) = from {
        let d = io::deposit::load(&path)?;
        println!(
            "checking the saved deposit {} ({} grains)",
            path.display(),
            d.state.len()
        );
        let s = case::check(&d)?;
        s.write(out)?;
        return Ok(s);
    }
    let spec = DepositSpec::paper();
    println!(
        "settling {} blocks in a {} x {} mm periodic box at {} g (dt {:e} s, local damping {}, \
         friction {}), until kinetic / released potential energy < {:e}",
        spec.grains,
        spec.side[0] * 1e3,
        spec.side[1] * 1e3,
        spec.g_level,
        spec.dt,
        spec.local_damping,
        spec.law.mu,
        spec.ke_ratio
    );
    let from = match resume {
        Some(p) => {
            let d = checkpoint::read(&p)?;
            println!(
                "resuming from {} at step {} (t = {} s)",
                p.display(),
                d.report.steps,
                d.report.time
            );
            Some(d)
        }
        None => None,
    };
    let mut bar = Settling::new(spec.max_steps, spec.ke_ratio);
    let (s, _) = case::run(&spec, out, from.as_ref(), |p| bar.update(p))?;
    bar.finish();
    Ok(s)
}

fn sedimentation(out: &Path) -> Result<Summary, Box<dyn std::error::Error>> {
    use quicksand::scenario::sedimentation::Sedimentation;
    use validate::sedimentation as case;
    let c = Sedimentation::paper();
    println!(
        "sedimentation: {} grains in a {} x {} x {} mm column, mu {} Pa s, c_s {} m/s, dt_sph \
         {:e} s ({} DEM sub-steps); several minutes",
        c.grains.len(),
        c.side * 1e3,
        c.side * 1e3,
        c.depth * 1e3,
        c.mu,
        c.c_s,
        c.dt_dem * c.substeps as f64,
        c.substeps
    );
    let r = case::run(&c, &case::SedimentationRun::full())?;
    print!("{}", case::table(&r));
    case::write(&r, out)?;
    let s = case::summary(&c, &r);
    s.write(out)?;
    Ok(s)
}

fn porous_block(out: &Path) -> Result<Summary, Box<dyn std::error::Error>> {
    use quicksand::scenario::porous_block::PorousBlock;
    use validate::porous_block as case;
    let mut rows = Vec::new();
    for mu in case::paper_viscosities() {
        let c = PorousBlock::paper(mu);
        println!("porous block: mu = {mu} Pa s, dt {:.3e} s ...", c.dt);
        rows.push(case::run_one(&c, 1.5)?);
    }
    print!("{}", case::table(&rows));
    case::write(&rows, out)?;
    let s = case::summary(&rows);
    s.write(out)?;
    Ok(s)
}

fn resting_deposit(
    out: &Path,
    from: Option<PathBuf>,
) -> Result<Summary, Box<dyn std::error::Error>> {
    use validate::resting_deposit as case;
    let path = from.unwrap_or_else(|| "fixtures/deposit_2000_24mm.json".into());
    let d = io::deposit::load(&path)?;
    println!(
        "resting deposit {} ({} grains): {} s free under each normal model at half the settling \
         step (the volumetric one after {} steps of re-settling under it), and under the depth \
         law at the settling step",
        path.display(),
        d.state.len(),
        case::FREE_TIME,
        case::RESETTLE_STEPS
    );
    let s = case::run(&d, case::FREE_TIME, case::RESETTLE_STEPS, out)?;
    Ok(s)
}

fn static_deposit(
    out: &Path,
    from: Option<PathBuf>,
) -> Result<Summary, Box<dyn std::error::Error>> {
    use quicksand::scenario::saturated::Saturation;
    use validate::static_deposit as case;
    // The committed 300-block fixture tiled 3 x 3 and re-settled under its fluid's buoyancy
    // (`quicksand resettle fixtures/deposit_300_12mm.json fixtures/deposit_2700_resettled.json
    // --tile 3x3 --steps 60000`, 30 minutes on one thread), so that the run starts coupled.
    let d =
        io::deposit::load(&from.unwrap_or_else(|| "fixtures/deposit_2700_resettled.json".into()))?;
    println!(
        "static saturated deposit: {} grains, {:.1} x {:.1} mm, height {:.1} mm; 0.05 s at 30 g, \
         at c_s 500 and 1,000 m/s (long: tens of minutes)",
        d.state.len(),
        d.domain.lengths().x * 1e3,
        d.domain.lengths().y * 1e3,
        d.report.height * 1e3
    );
    let start = std::time::Instant::now();
    // The tiled fixture needs 60,000 steps of buoyant re-settling to be at rest under its
    // fluid (20,000 left the released grains speeding up).
    let mut paper = Saturation {
        resettle_steps: 60_000,
        ..Saturation::paper()
    };
    // A narrow periodic box leaves no room for the neighbour lists' skin (each axis must be
    // at least twice the cutoff `2h + skin`): take the largest skin it allows, and say so.
    let side = d.domain.lengths().x.min(d.domain.lengths().y);
    let room = (0.5 * side - 2.0 * paper.sph.h).max(0.0);
    if paper.sph.skin > room {
        println!(
            "the {:.1} mm periodic side leaves room for a neighbour-list skin of {:.2} mm, not \
             {:.2} mm: taking {:.2} mm",
            side * 1e3,
            room * 1e3,
            paper.sph.skin * 1e3,
            room * 1e3
        );
        paper.sph.skin = room;
    }
    // The paper's speed of sound, then twice it (NOTES). At 1,000 m/s one step of 6e-7 s
    // (DEM and SPH alike) keeps the porous CFL limit `0.25 h sqrt(n) / c_s` (0.8e-6 s), yet
    // the free deposit was disturbed within 10 ms (grains at 1.7e-2 m/s, excess pressure
    // 2.3 kPa); at 3e-7 s its rows matched the 500 m/s run within 0.1 Pa over 5 ms, but a
    // 20 ms run stopped with a fluid particle inside the base wall. Not yet stable: a limit
    // of the coupled step that no check knows (`validate::static_deposit` module doc).
    let mut twice = paper;
    twice.sph.c_s *= 2.0;
    twice.substeps = 1;
    twice.dt_dem = 3e-7;
    let mut runs = Vec::new();
    for saturation in [paper, twice] {
        println!("c_s = {} m/s:", saturation.sph.c_s);
        let r = case::run(&d, &saturation, &case::StaticRun::full(), &mut |p| {
            println!(
                "[{:7.0} s] t = {:.4} / {} s: largest excess / allowance {:.3}, grain speed \
                 {:.2e} m/s",
                start.elapsed().as_secs_f64(),
                p.time,
                p.duration,
                p.worst_ratio,
                p.grain_speed
            )
        })?;
        print!("{}", case::table(&r));
        let dir = out.join(format!("cs{:.0}", saturation.sph.c_s));
        std::fs::create_dir_all(&dir)?;
        case::write(&r, &dir)?;
        runs.push(r);
    }
    let s = case::summary_of_speeds(&runs);
    s.write(out)?;
    Ok(s)
}

fn consolidation(out: &Path, from: Option<PathBuf>) -> Result<Summary, Box<dyn std::error::Error>> {
    use validate::consolidation::{self as case, ConsolidationPlan, boundary, drainage};
    let path = from.unwrap_or_else(|| case::FIXTURE.into());
    let d = io::deposit::load(&path)?;
    println!(
        "consolidation: {} ({} grains, {:.1} x {:.1} mm, height {:.1} mm) at 30 g; first the \
         held skeleton draining (three column heights at c_s 500 m/s, the whole at 1,000 m/s), \
         then the load plate (about 45 minutes)",
        path.display(),
        d.state.len(),
        d.domain.lengths().x * 1e3,
        d.domain.lengths().y * 1e3,
        d.report.height * 1e3,
    );
    let mut all = Summary {
        case: "consolidation".into(),
        ..Summary::default()
    };
    // The held skeleton at c_s 500 m/s, whole and cut to shorter columns: their heights
    // separate the model's conductivity from the depth of its drained boundary.
    let plan = drainage::DrainPlan::full();
    let mut saturation = case::saturation(500.0);
    saturation.sph.mu = drainage::VISCOSITY;
    let mut columns = vec![d.clone()];
    columns.extend(boundary::CUTS.iter().map(|&z| boundary::column(&d, z)));
    let mut runs = Vec::new();
    for column in &columns {
        println!(
            "held skeleton, {} grains (top {:.1} mm), c_s = 500 m/s, mu = {} Pa s, u0 = {} Pa",
            column.state.len(),
            column.report.height * 1e3,
            saturation.sph.mu,
            plan.u0
        );
        runs.push(drainage::run(column, &saturation, &plan)?);
    }
    let fitted = boundary::fit_boundary(&runs);
    let depth = fitted.map_or(0.0, |b| b.depth);
    for r in &runs {
        drainage::write(
            r,
            depth,
            &out.join(format!("drainage_cs500_h{:.0}mm", r.height * 1e3)),
        )?;
    }
    let s = boundary::summary(&runs, fitted);
    print!("{}", s.text());
    s.write(&out.join("drainage_cs500"))?;
    all.absorb("held, c_s 500: ", s);
    // Twice the speed of sound, the whole column: `c_v` four times, the boundary the same.
    saturation = case::saturation(1000.0);
    saturation.sph.mu = drainage::VISCOSITY;
    println!(
        "held skeleton, whole, c_s = 1000 m/s, mu = {} Pa s",
        saturation.sph.mu
    );
    let r = drainage::run(&d, &saturation, &plan)?;
    let dir = out.join("drainage_cs1000");
    drainage::write(&r, depth, &dir)?;
    // Its times are checked; its profiles reported: at 31 wave transit times the early ones
    // (T_v 0.05-0.2, 1.5-6 transit times) still ring with the waves of the sudden raise.
    let s = drainage::summary(&r, depth, false);
    print!("{}", s.text());
    s.write(&dir)?;
    all.absorb("held, c_s 1000: ", s);
    let plan = ConsolidationPlan::full();
    let mut saturation = case::saturation(500.0);
    saturation.sph.mu = case::PLATE_VISCOSITY;
    println!(
        "load plate, c_s = 500 m/s, mu = {} Pa s: seated under {:.0} kPa, loaded from {:.0} to \
         {:.0} kPa over {} ms",
        saturation.sph.mu,
        plan.seat_stress * 1e-3,
        plan.preload * 1e-3,
        plan.surcharge * 1e-3,
        plan.ramp * 1e3
    );
    let start = std::time::Instant::now();
    let mut last = 0.0;
    let mut r = case::run(&d, &saturation, &plan, &mut |t, u| {
        let now = start.elapsed().as_secs_f64();
        if now - last >= 20.0 {
            last = now;
            println!("[{now:7.0} s] t = {:.2} ms: base excess {u:.0} Pa", t * 1e3);
        }
    })?;
    r.drained_depth = depth;
    let dir = out.join("plate_cs500");
    case::report::write(&r, &plan, &dir)?;
    let s = case::report::summary(&r, &plan);
    print!("{}", s.text());
    s.write(&dir)?;
    all.absorb("plate: ", s);
    all.write(out)?;
    Ok(all)
}

#[cfg(test)]
mod tests {
    #[test]
    fn an_unknown_case_is_refused_with_the_list_of_cases() {
        let e = super::run("sedimentaton", None, None, None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("\"sedimentaton\" is not known") && e.contains("deposit:"),
            "{e}"
        );
    }
}

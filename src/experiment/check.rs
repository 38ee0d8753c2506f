//! What a scenario's run will be, told before it runs (`quicksand check`): its sizes, every
//! time step against each of its limits, the steps of each phase, its memory and its predicted
//! wall time on this machine, with the doubtful choices warned.
//!
//! A scenario whose deposit is a saved file is saturated as loaded (without its re-settling)
//! and stepped a few times, so that the limits are those of its real contacts, porosity field
//! and drag: exact counts, PFC's critical-step estimate over the contacts, the fluid's CFL,
//! viscous and body-force limits, and the drag relaxation times. A scenario that generates its
//! deposit is estimated from its keys: the critical step of the smallest grain with six
//! contacts, and the fluid's limits and the relaxation times of the smallest grain (Ergun's
//! linear term) at the porosity [`ESTIMATE_POROSITY`].
//!
//! Broken limits (the run would stop at its first step) are `problems`; doubtful choices
//! (NOTES: `h / d` outside 1.5-4, `K_f / n` below `10 M`, drainage faster than the loading
//! period, the DEM step near PFC's estimate, a Mach number above 0.1) are `warnings`.

use super::{ExperimentError, Prediction, predict, same_spec};
use crate::coupling::{DragInput, DragLaw, ErgunWenYu};
use crate::io::deposit as deposit_file;
use crate::io::scenario::ScenarioFile;
use crate::scenario::saturated::Saturation;
use crate::step::{CoupledConfig, GrainMotion};
use glam::DVec3;
use std::time::Instant;

/// Coupled steps taken to measure the limits and the rate of a loaded deposit.
const PROBE_STEPS: u64 = 6;

/// Resident bytes per grain of a saturated deposit stepped (its share of the fluid, about 0.16
/// fluid particles a grain at the paper's spacing, and of the program, included): this
/// command's peak on the quick scenario, 65 MiB for 2,200 grains and 350 fluid particles
/// (the run itself peaked at 142 MB with its histories and ParaView frames): the memory
/// estimate of scenarios that generate their deposit.
pub const BYTES_PER_GRAIN: f64 = 3.1e4;

/// The kernel-averaged porosity at which the limits of a deposit not yet made are estimated:
/// the lowest a settled deposit's fluid particles see is about 0.42 (the quick scenario's).
pub const ESTIMATE_POROSITY: f64 = 0.4;

/// Bytes of a ParaView frame (`io::vtk`) per grain (its polyhedron and its contacts' lines)
/// and per fluid particle, measured on the 1,200-block deposit's frame.
pub const FRAME_BYTES_PER_GRAIN: f64 = 4.1e3;
pub const FRAME_BYTES_PER_FLUID: f64 = 133.0;

/// The share of PFC's critical-step estimate above which the DEM step is warned: the settled
/// 2,000-block deposit stepped at 0.79 of it was disturbed within 8 ms of free stepping, and
/// was not at 0.4 (`validate resting-deposit`).
pub const CRITICAL_SHARE: f64 = 0.5;

/// One time step against one limit (s).
#[derive(Debug, Clone, PartialEq)]
pub struct Limit {
    /// What is limited and by what, with its formula.
    pub what: String,
    pub step: f64,
    pub limit: f64,
    /// Into how many steps the run may split a step above the limit (`steps.max_split` for
    /// the drag relaxation times, 1 for the others: refused).
    pub splits: u32,
}

impl Limit {
    /// The step over its limit.
    pub fn ratio(&self) -> f64 {
        self.step / self.limit
    }
}

/// Steps of each phase: DEM steps of the settling (at most) and re-settling, SPH steps of the
/// coupled phases, each of `substeps` DEM steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseSteps {
    pub settle: u64,
    pub resettle: u64,
    pub relax: u64,
    pub shake: u64,
    pub dissipate: u64,
    pub substeps: u32,
}

/// What `quicksand check` reports of a scenario (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    pub grains: usize,
    /// Fluid particles, and whether counted in a saturated build (else estimated).
    pub fluid: usize,
    pub counted: bool,
    pub steps: PhaseSteps,
    pub limits: Vec<Limit>,
    /// Resident memory (bytes): the check's own peak with the saturated state stepped (the
    /// program and the state a run's coupled phases hold), or the estimate from
    /// [`BYTES_PER_GRAIN`].
    pub memory: f64,
    pub memory_measured: bool,
    pub prediction: Prediction,
    /// Eq. 13's Mach number of the base's peak velocity, `v / c_s` (the paper keeps it at
    /// most 0.1).
    pub mach: f64,
    /// ParaView frames the run writes and the bytes of each (estimated).
    pub frames: u64,
    pub frame_bytes: f64,
    /// Grain-steps per second of the probe steps here and now (loaded deposits only).
    pub probe_rate: Option<f64>,
    pub problems: Vec<String>,
    pub warnings: Vec<String>,
}

/// Checks `file` without running it (module doc).
pub fn check(file: &ScenarioFile) -> Result<Check, ExperimentError> {
    let plan = &file.plan;
    let sat = &plan.saturation;
    let mut warnings = Vec::new();
    let mut problems = Vec::new();
    let (sizes, limits, resettle_left, porosity, height) = match file.deposit_path() {
        Some(path) => {
            let d = deposit_file::load(&path)?;
            same_spec(&path, &d.spec, &plan.deposit)?;
            let left = sat.resettle_steps - sat.steps_done(&d).min(sat.resettle_steps);
            let n = d.report.porosity();
            let mut limits = Vec::new();
            let sizes = match probe(file, &d, &mut limits, &mut warnings) {
                Ok(s) => s,
                Err(e) => {
                    // Refused before it could step: the limits from the keys say why.
                    problems.push(format!("the deposit cannot be saturated: {e}"));
                    limits = estimated_limits(file);
                    Sizes {
                        grains: d.state.len(),
                        ..estimated_sizes(file)
                    }
                }
            };
            (sizes, limits, left, n, d.report.height)
        }
        None => {
            let spec = &plan.deposit;
            let n = 0.45;
            let height = spec.grains as f64 * spec.gradation.mean_grain_volume()
                / (spec.side[0] * spec.side[1] * (1.0 - n));
            let sizes = estimated_sizes(file);
            (sizes, estimated_limits(file), sat.resettle_steps, n, height)
        }
    };
    for l in limits
        .iter()
        .filter(|l| l.ratio() > 1.0 && l.ratio() <= l.splits as f64)
    {
        warnings.push(format!(
            "{}: the step {:.3e} s is {:.2} times the limit {:.3e} s; the run splits such steps \
             {} ways (steps.max_split allows {}), which costs that many coupled steps each",
            l.what,
            l.step,
            l.ratio(),
            l.limit,
            l.ratio().ceil(),
            l.splits
        ));
    }
    let broken: Vec<String> = limits
        .iter()
        .filter(|l| l.ratio() > l.splits as f64)
        .map(|l| {
            format!(
                "{}: the step {:.3e} s is {:.2} times the limit {:.3e} s; the run would stop",
                l.what,
                l.step,
                l.ratio(),
                l.limit
            )
        })
        .collect();
    // A refused probe step that a broken limit explains is told once, by the limit.
    if broken.is_empty() {
        problems.extend(sizes.refused.clone());
    }
    problems.extend(broken);
    doubts(file, porosity, height, &mut warnings);
    let mut prediction = predict(file, resettle_left);
    prediction.fluid = sizes.fluid;
    // The phases chained as the run's loop steps them.
    let dt_sph = sat.dt_dem * sat.substeps as f64;
    let mut t = 0.0;
    let mut sph_steps = |_: f64, to: f64| {
        let k = super::coupled::steps_to(t, to, dt_sph);
        t += k as f64 * dt_sph;
        k
    };
    Ok(Check {
        grains: sizes.grains,
        fluid: sizes.fluid,
        counted: sizes.counted,
        steps: PhaseSteps {
            settle: prediction.settle_steps,
            resettle: resettle_left,
            relax: sph_steps(0.0, plan.relax_end),
            shake: sph_steps(plan.relax_end, plan.shaking_end),
            dissipate: sph_steps(plan.shaking_end, plan.end),
            substeps: sat.substeps,
        },
        limits,
        memory: sizes.memory,
        memory_measured: sizes.memory_measured,
        prediction,
        mach: sat.base.peaks().0 / sat.sph.c_s,
        // One at the saturated state, one each `every` after it, one at the end.
        frames: plan
            .vtk_every
            .map_or(0, |e| (plan.end / e - 1e-9).floor() as u64 + 2),
        frame_bytes: FRAME_BYTES_PER_GRAIN * sizes.grains as f64
            + FRAME_BYTES_PER_FLUID * sizes.fluid as f64,
        probe_rate: sizes.probe_rate,
        problems,
        warnings,
    })
}

/// What the check counted or estimated of a run's size.
struct Sizes {
    grains: usize,
    fluid: usize,
    counted: bool,
    memory: f64,
    memory_measured: bool,
    probe_rate: Option<f64>,
    /// Why a probe step was refused.
    refused: Option<String>,
}

fn estimated_sizes(file: &ScenarioFile) -> Sizes {
    let grains = file.plan.deposit.grains;
    Sizes {
        grains,
        fluid: predict(file, 0).fluid,
        counted: false,
        memory: BYTES_PER_GRAIN * grains as f64,
        memory_measured: false,
        probe_rate: None,
        refused: None,
    }
}

/// Saturates the deposit `d` as loaded (the re-settling changes its height by a fraction of
/// a grain) and takes up to [`PROBE_STEPS`] coupled steps: the limits of its real contacts,
/// porosity and drag into `limits`, its sizes, memory and rate. A refused step is the error
/// the run would stop on; an error is a deposit that cannot be saturated with these keys.
fn probe(
    file: &ScenarioFile,
    d: &crate::scenario::deposit::Deposit,
    limits: &mut Vec<Limit>,
    warnings: &mut Vec<String>,
) -> Result<Sizes, crate::step::CouplingError> {
    let sat = &file.plan.saturation;
    let (dt, dt_sph) = (sat.dt_dem, sat.dt_dem * sat.substeps as f64);
    let as_loaded = Saturation {
        resettle_steps: 0,
        ..*sat
    };
    let (mut sim, _) = as_loaded.build(d, GrainMotion::Free)?;
    let mut t0 = Instant::now();
    let mut refused = None;
    for k in 0..PROBE_STEPS {
        if let Err(e) = sim.step() {
            refused = Some(e);
            break;
        }
        if k == 0 {
            t0 = Instant::now();
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let grains = sim.dem().state().len();
    let fluid = sim.fluid().len();
    // The check's own peak: the program and the saturated state after its steps, which a
    // run's coupled phases hold too.
    let (memory, memory_measured) = match peak_resident_bytes() {
        Some(b) => (b as f64, true),
        None => (BYTES_PER_GRAIN * grains as f64, false),
    };
    let c = sim.dem().critical_step();
    limits.push(Limit {
        what: format!(
            "DEM step against PFC's critical step over the deposit's contacts (grain {}, {})",
            c.grain,
            c.kind()
        ),
        step: dt,
        limit: c.critical,
        splits: 1,
    });
    if dt > CRITICAL_SHARE * c.critical && dt <= c.critical {
        warnings.push(format!(
            "steps.dt_dem_s = {dt:e} s is {:.2} of PFC's critical-step estimate {:.3e} s over the \
             deposit's contacts: the estimate is not a bound for blocks (a settled deposit \
             stepped at 0.79 of it was disturbed within 8 ms); at most {CRITICAL_SHARE} of it, \
             {:.2e} s, is safe",
            dt / c.critical,
            c.critical,
            CRITICAL_SHARE * c.critical
        ));
    }
    let l = sim.solver().limits(sim.fluid());
    fluid_limits(limits, dt_sph, l.cfl, l.viscous, l.body_force, "present");
    if let Some(x) = sim.last_exchange() {
        let safety = (sim.config().relaxation_safety, sat.max_split);
        let (tg, tf) = (x.grain_relaxation.0, x.fluid_relaxation.0);
        relaxation_limits(limits, dt_sph, safety, tg, tf, "the deposit's grains");
    }
    let probe_rate = refused
        .is_none()
        .then(|| ((PROBE_STEPS - 1) * sat.substeps as u64) as f64 * grains as f64 / wall.max(1e-9));
    Ok(Sizes {
        grains,
        fluid,
        counted: true,
        memory,
        memory_measured,
        probe_rate,
        refused: refused.map(|e| format!("the first coupled steps stop: {e}")),
    })
}

/// The limits of a deposit not yet made, from the scenario's keys (module doc).
fn estimated_limits(file: &ScenarioFile) -> Vec<Limit> {
    let plan = &file.plan;
    let sat = &plan.saturation;
    let sph = &sat.sph;
    let spec = &plan.deposit;
    let (dt, dt_sph) = (sat.dt_dem, sat.dt_dem * sat.substeps as f64);
    let mut limits = Vec::new();
    let d_min = spec.gradation.d_min();
    let v_min = std::f64::consts::PI * d_min.powi(3) / 6.0;
    let m_min = spec.density * v_min;
    limits.push(Limit {
        what: format!(
            "DEM step against the critical step of the smallest grain ({:.2} mm) with six \
             contacts, sqrt(m / 6 k_n)",
            d_min * 1e3
        ),
        step: dt,
        limit: (m_min / (6.0 * sat.law.kn)).sqrt(),
        splits: 1,
    });
    limits.push(Limit {
        what: "settling step against the same".into(),
        step: spec.dt,
        limit: (m_min / (6.0 * spec.law.kn)).sqrt(),
        splits: 1,
    });
    let n = ESTIMATE_POROSITY;
    let viscous = if sph.mu > 0.0 {
        0.125 * sph.h * sph.h * n * sph.rho0 / sph.mu
    } else {
        f64::INFINITY
    };
    let body = 0.25 * (sph.h / plan.gravity.magnitude()).sqrt();
    let cfl = 0.25 * sph.h * n.sqrt() / sph.c_s;
    fluid_limits(&mut limits, dt_sph, cfl, viscous, body, "estimated");
    let input = DragInput {
        porosity: n,
        slip: DVec3::ZERO,
        diameter: d_min,
        fluid_density: sph.rho0,
        viscosity: sph.mu,
    };
    let k = ErgunWenYu.coefficient(&input, v_min);
    relaxation_limits(
        &mut limits,
        dt_sph,
        (CoupledConfig::default().relaxation_safety, sat.max_split),
        m_min / k,
        n * sph.rho0 * v_min / ((1.0 - n) * k),
        "the smallest grain at porosity 0.4",
    );
    limits
}

fn fluid_limits(limits: &mut Vec<Limit>, dt: f64, cfl: f64, visc: f64, body: f64, at: &str) {
    for (what, limit) in [
        (
            format!("SPH step against CFL, 0.25 h sqrt(n_min) / c_s ({at} n_min)"),
            cfl,
        ),
        (
            format!("SPH step against viscous, 0.125 h^2 n_min rho / mu ({at} n_min)"),
            visc,
        ),
        (
            "SPH step against body force, 0.25 sqrt(h / |f|)".to_string(),
            body,
        ),
    ] {
        limits.push(Limit {
            what,
            step: dt,
            limit,
            splits: 1,
        });
    }
}

/// The drag relaxation limits, `safety` times the grain's and the fluid's relaxation times
/// (s), a step above them split into up to `splits`.
fn relaxation_limits(
    limits: &mut Vec<Limit>,
    dt: f64,
    (safety, splits): (f64, u32),
    grain: f64,
    fluid: f64,
    of: &str,
) {
    for (what, tau) in [("a grain's", grain), ("the fluid's around a grain", fluid)] {
        limits.push(Limit {
            what: format!("SPH step against {safety} x {what} drag relaxation time ({of})"),
            step: dt,
            limit: safety * tau,
            splits,
        });
    }
}

/// The doubtful choices of NOTES (module doc), for a deposit of porosity `n` and `height` (m).
fn doubts(file: &ScenarioFile, n: f64, height: f64, warnings: &mut Vec<String>) {
    let plan = &file.plan;
    let sph = &plan.saturation.sph;
    let d = plan.deposit.gradation.mean_diameter();
    let ratio = sph.h / d;
    if !(1.5..=4.0).contains(&ratio) {
        warnings.push(format!(
            "fluid.h_mm = {} mm is {ratio:.2} mean grain diameters ({:.2} mm): outside 1.5-4 the \
             kernel either resolves single pores (below) or smears the porosity over many grains \
             (above)",
            sph.h * 1e3,
            d * 1e3
        ));
    }
    let k_f = sph.rho0 * sph.c_s * sph.c_s;
    if k_f / n < 10.0 * plan.modulus {
        warnings.push(format!(
            "fluid.sound_speed_m_s = {} m/s gives K_f / n = {:.0} MPa, below 10 times the \
             skeleton's constrained modulus ({:.0} MPa, estimate.constrained_modulus_mpa): the \
             pore fluid is softer than water is against the skeleton, and the contraction that \
             builds pore pressure goes partly into compressing it; raise the speed of sound",
            sph.c_s,
            k_f / n / 1e6,
            plan.modulus / 1e6
        ));
    }
    let dr = plan.drainage(height, n);
    if dr.time < dr.period {
        warnings.push(format!(
            "the column drains (0.85 H^2 / c_v = {:.2} ms model) within a loading period \
             ({:.2} ms): excess pore pressure leaks away about as fast as the shaking builds it, \
             so it stays below an undrained test's; raise fluid.viscosity_pa_s or the column",
            dr.time * 1e3,
            dr.period * 1e3
        ));
    }
    let v = plan.saturation.base.peaks().0;
    if sph.c_s < 10.0 * v {
        warnings.push(format!(
            "fluid.sound_speed_m_s = {} m/s is below 10 times the base's peak velocity {v:.3} \
             m/s: Eq. 13 (Mach at most 0.1) fails where the fluid moves with the base",
            sph.c_s
        ));
    }
}

/// This process's peak resident memory (bytes), from `/proc/self/status` where there is one.
fn peak_resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

impl Check {
    /// The report as lines for the user.
    pub fn text(&self, file: &ScenarioFile) -> String {
        let plan = &file.plan;
        let n = plan.scale();
        let s = &self.steps;
        let mut t = format!(
            "scenario {} ({}): checked\n\nsizes: {} grains, {} fluid particles ({})\n",
            file.path.display(),
            plan.name,
            self.grains,
            self.fluid,
            if self.counted {
                "counted in the saturated deposit"
            } else {
                "estimated at porosity 0.45"
            }
        );
        t += &format!(
            "steps: settling at most {} DEM, re-settling {} DEM; relax {}, shake {}, dissipate {} \
             SPH steps of {} DEM sub-steps ({:.3} / {:.3} / {:.3} s model, {:.2} / {:.2} / {:.2} \
             s prototype)\n",
            s.settle,
            s.resettle,
            s.relax,
            s.shake,
            s.dissipate,
            s.substeps,
            plan.relax_end,
            plan.shaking_end - plan.relax_end,
            plan.end - plan.shaking_end,
            plan.relax_end * n,
            (plan.shaking_end - plan.relax_end) * n,
            (plan.end - plan.shaking_end) * n
        );
        t += "\ntime steps (step / limit):\n";
        for l in &self.limits {
            let mark = if l.ratio() > l.splits as f64 {
                "  BROKEN".to_string()
            } else if l.ratio() > 1.0 {
                format!("  split {} ways", l.ratio().ceil())
            } else {
                String::new()
            };
            t += &format!(
                "  {:5.3}  {:.3e} s / {:.3e} s  {}{mark}\n",
                l.ratio(),
                l.step,
                l.limit,
                l.what
            );
        }
        t += &format!(
            "  Eq. 13: the base's peak velocity is Mach {:.1e} (at most 0.1)\n",
            self.mach
        );
        t += &format!(
            "\nmemory: {:.0} MiB ({})\n",
            self.memory / 1048576.0,
            if self.memory_measured {
                "the check's peak, with the saturated state stepped"
            } else {
                "estimated from the quick scenario's check, per grain"
            }
        );
        if self.frames > 0 {
            t += &format!(
                "ParaView output: {} frames of about {:.0} MB ({:.1} GB)\n",
                self.frames,
                self.frame_bytes / 1e6,
                self.frames as f64 * self.frame_bytes / 1e9
            );
        }
        let p = &self.prediction;
        t += &format!(
            "predicted wall time: {:.2} h on this machine ({:.0} s), at the measured {:.1e} \
             grain-steps/s settling and {:.1e} coupled",
            p.wall / 3600.0,
            p.wall,
            super::SETTLING_RATE,
            super::COUPLED_RATE
        );
        if let Some(r) = self.probe_rate {
            t += &format!(" (the probe steps ran at {r:.1e} just now)");
        }
        t += "\n";
        for (head, list) in [("warnings", &self.warnings), ("problems", &self.problems)] {
            if !list.is_empty() {
                t += &format!("\n{head}:\n");
                for w in list {
                    t += &format!("  - {w}\n");
                }
            }
        }
        t
    }
}

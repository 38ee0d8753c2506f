//! The shaking-table experiment from a scenario file, reduced: the committed 1,200-block
//! deposit (24 x 24 mm, 19 mm of soil) at 30 g, shaken at 50 Hz prototype (1.5 kHz in the
//! model) through a whole short envelope. What it checks against references outside the run:
//!
//! - the run folder holds the scenario as run, the manifest with each phase's steps, the log,
//!   the phases' states (each a deposit that can start another scenario) and the histories;
//! - the base motion as recorded: the DEM wall and the SPH dummies at the same displacement
//!   bit for bit, and the prototype columns equal to the signal written in prototype units
//!   (0.25 g at 50 Hz under the prototype envelope), an independent formula of the scaling laws;
//! - on a 2 degree slope with the base at rest, the free water flows downslope at about
//!   `|g| sin 2 deg t` (NOTES "Setup facts").

use quicksand::experiment;
use quicksand::io;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

fn scenario(dir: &Path, name: &str, body: &str) -> PathBuf {
    let fixture =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/deposit_1200_resettled.json");
    let text = format!(
        "format = \"quicksand-scenario-1\"\nname = \"{name}\"\n[deposit]\nfile = {:?}\n\
         grains = 1200\nside_x_mm = 24.0\nside_y_mm = 24.0\n{body}",
        fixture.display().to_string()
    );
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

fn out_dir(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("out/tests")
        .join(name)
}

#[test]
fn a_short_shaking_run_writes_its_folder_and_its_prototype_columns_follow_the_scaling_laws() {
    let dir = out_dir("experiment-shake");
    let _ = std::fs::remove_dir_all(&dir);
    let path = scenario(
        &dir,
        "short",
        "[steps]\nrelax_ms = 0.3\n[shaking]\namplitude_g = 0.25\nfrequency_hz = 50.0\n\
         ramp_up_end_s = 0.02\nhold_end_s = 0.04\nramp_down_end_s = 0.05\npost_shaking_s = 0.01\n\
         [output]\nrecord_every_s = 1.2e-5\ndepths_m = [0.15, 0.3]\nsphere_radius_mm = 4.0\n\
         profile_every_s = 2.4e-4\n",
    );
    let file = io::scenario::read(&path).unwrap();
    let told = experiment::check::check(&file).unwrap();
    let folder = dir.join("run");
    let mut lines = Vec::new();
    let summary =
        experiment::run(&file, &folder, &mut |l: &str| lines.push(l.to_string())).unwrap();
    for f in [
        "scenario.toml",
        "manifest.json",
        "run.log",
        "base_motion.csv",
        "pore_pressure.csv",
        "acceleration.csv",
        "drag.csv",
        "stress.csv",
        "strain.csv",
        "coordination.csv",
        "reference.csv",
        "profiles.csv",
        "network_1_before_shaking.csv",
        "network_2_mid_shaking.csv",
        "network_3_end_of_shaking.csv",
        "network_4_end.csv",
        "ru.png",
        "excess_pressure.png",
        "acceleration.png",
        "acceleration_depths.png",
        "drag.png",
        "stress_strain.png",
        "stress_path.png",
        "shear_strain.png",
        "coordination.png",
        "pore_pressure_profiles.png",
        "ru_profiles.png",
        "displacement_profiles.png",
        "network_1_before_shaking.png",
        "network_4_end.png",
    ] {
        assert!(folder.join(f).is_file(), "{f} missing");
    }
    // `quicksand plot`: every plot redrawn from the tables alone, to the same bytes.
    let pngs = |dir: &Path| -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "png"))
            .map(|p| {
                (
                    p.file_name().unwrap().to_string_lossy().into_owned(),
                    std::fs::read(&p).unwrap(),
                )
            })
            .collect();
        v.sort();
        v
    };
    let drawn = pngs(&folder);
    assert!(drawn.len() >= 10, "{} plots", drawn.len());
    for (name, _) in &drawn {
        std::fs::remove_file(folder.join(name)).unwrap();
    }
    experiment::plots::draw(&folder).unwrap();
    assert_eq!(pngs(&folder), drawn);
    // The scenario as run reads back to the same plan.
    let again = io::scenario::read(&folder.join("scenario.toml"));
    assert!(again.is_ok(), "{:?}", again.err());
    // Manifest: the phases in order, their steps.
    let m = &summary.manifest;
    let names: Vec<&str> = m.phases.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "deposit",
            "resettle",
            "saturate",
            "relax",
            "shake",
            "dissipate"
        ]
    );
    let dt = file.plan.saturation.dt_dem * file.plan.saturation.substeps as f64;
    let shake = &m.phases[4];
    let want = (file.plan.shaking_end - file.plan.relax_end) / dt;
    assert!(
        (shake.sph_steps as f64 - want).abs() <= 1.0,
        "{} {want}",
        shake.sph_steps
    );
    assert_eq!(shake.grain_steps, (shake.sph_steps * 2 * 1200) as f64);
    // `quicksand check` told the steps the run counted, and the sizes it built.
    let s = told.steps;
    assert_eq!(
        [s.relax, s.shake, s.dissipate],
        [3, 4, 5].map(|p| m.phases[p].sph_steps),
        "{s:?}"
    );
    assert_eq!((told.grains, told.counted), (1200, true));
    assert!(
        lines
            .iter()
            .any(|l| l.contains(&format!("saturate: {} fluid particles", told.fluid))),
        "{lines:?}"
    );
    assert!(told.problems.is_empty(), "{:?}", told.problems);
    // Every phase's state is a deposit of the scenario's spec: it can start another run.
    for p in [
        "1-deposit",
        "2-resettled",
        "3-relaxed",
        "4-shaken",
        "5-dissipated",
    ] {
        let d = io::deposit::load(&folder.join(format!("phases/{p}.json"))).unwrap();
        assert_eq!(d.spec, file.plan.deposit, "{p}");
        assert_eq!(d.state.len(), 1200);
    }
    // The shaken state starts another scenario (as the paper reuses one deposit): a short
    // run from it, the base at rest.
    let next = dir.join("next.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        &format!("file = {:?}", file.plan.deposit_file.clone().unwrap()),
        &format!("file = {:?}", "run/phases/4-shaken.json"),
    );
    let text = text
        .replace("amplitude_g = 0.25", "amplitude_g = 0.0")
        .replace(
            "ramp_up_end_s = 0.02\nhold_end_s = 0.04\nramp_down_end_s = 0.05",
            "ramp_up_end_s = 0.0\nhold_end_s = 0.0\nramp_down_end_s = 0.01",
        )
        .replace("post_shaking_s = 0.01", "post_shaking_s = 0.0");
    std::fs::write(&next, text).unwrap();
    let again = io::scenario::read(&next).unwrap();
    let from = experiment::run(&again, &dir.join("next"), &mut |_: &str| {}).unwrap();
    assert_eq!(
        from.manifest.phases[1].dem_steps, 0,
        "no re-settling of a re-settled state"
    );
    assert!(
        from.manifest.phases[4].sph_steps < 300,
        "the short run is short"
    );
    // Base motion: one displacement for both phases, and the prototype columns.
    let (h, rows) = table(&folder.join("base_motion.csv"));
    let (tm, tp) = (column(&h, "time_model_s"), column(&h, "time_proto_s"));
    let (um, dem, sph) = (
        column(&h, "displacement_model_m"),
        column(&h, "dem_base_displacement_model_m"),
        column(&h, "sph_base_displacement_model_m"),
    );
    let (ag, up) = (
        column(&h, "acceleration_proto_g"),
        column(&h, "displacement_proto_m"),
    );
    // The prototype signal, written in prototype units: 0.25 g at 50 Hz, ramps at 0.02, 0.04
    // and 0.05 s after the relaxation's 0.3 ms x 30.
    let start = 0.3e-3 * 30.0;
    let env = |t: f64| {
        let s = t - start;
        if s <= 0.0 || s >= 0.05 {
            0.0
        } else if s < 0.02 {
            s / 0.02
        } else if s <= 0.04 {
            1.0
        } else {
            (0.05 - s) / 0.01
        }
    };
    let (mut peak_u, mut shaken) = (0.0f64, 0);
    for r in &rows {
        assert_eq!(r[dem], r[um]);
        assert_eq!(r[sph], r[um]);
        assert!((r[tp] - 30.0 * r[tm]).abs() <= 1e-15 * r[tp]);
        assert!((r[up] - 30.0 * r[um]).abs() <= 1e-15 * r[up].abs());
        let a = 0.25 * env(r[tp]) * (TAU * 50.0 * (r[tp] - start)).sin();
        assert!(
            (r[ag] - a).abs() < 1e-9,
            "t {}: {} g against {a} g",
            r[tp],
            r[ag]
        );
        let s = r[tp] - start;
        if (0.02..0.04).contains(&s) {
            peak_u = peak_u.max(r[up].abs());
            shaken += 1;
        }
    }
    assert!(shaken > 50);
    // Displacement amplitude of the prototype's sine, A / w^2, sampled 55 times a period.
    let amp = 0.25 * 9.81 / (TAU * 50.0).powi(2);
    assert!((peak_u - amp).abs() < 0.01 * amp, "{peak_u} against {amp}");
    // Pore pressure: one column pair per depth, finite.
    let (h, rows) = table(&folder.join("pore_pressure.csv"));
    assert_eq!(h.len(), 2 + 2 * 2, "{h:?}");
    assert!(h.contains(&"ru_at_0.15m_proto".to_string()), "{h:?}");
    assert!(rows.iter().all(|r| r.iter().all(|v| v.is_finite())));
    assert_eq!(summary.peaks.len(), 2);
}

#[test]
fn on_a_slope_the_free_water_flows_downslope_and_the_grains_stay_at_rest() {
    let dir = out_dir("experiment-slope");
    let _ = std::fs::remove_dir_all(&dir);
    // `fixtures/deposit_1200_slope.json`: 1,200 blocks settled dry under the volume normal
    // force (`quicksand deposit --scenario` on the keys below with `file = ""`; its 60,000
    // re-settling steps were then taken under the level rule `g (1 - rho_f / rho_s)` tilted),
    // then re-settled 60,000 steps under the slope's load (`Saturation::buoyant_gravity`) by
    // the run of this scenario: its `phases/2-resettled.json`.
    // The paper's depth law cannot hold this slope without local damping: re-settled the same
    // way it creeps downslope faster and faster once coupled (5.2e-3 m/s at 4 ms, r_u 0.4).
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/deposit_1200_slope.json");
    let text = format!(
        "format = \"quicksand-scenario-1\"\nname = \"slope\"\n[deposit]\nfile = {:?}\n\
         grains = 1200\nside_x_mm = 24.0\nside_y_mm = 24.0\nresettle_steps = 60000\n\
         [contact]\nnormal_force = \"volume\"\n[gravity]\nslope_deg = 2.0\n[steps]\n\
         relax_ms = 4.0\n[shaking]\namplitude_g = 0.0\nfrequency_hz = 50.0\n\
         ramp_up_end_s = 0.0\nhold_end_s = 0.0\nramp_down_end_s = 0.01\npost_shaking_s = 0.0\n\
         [output]\nrecord_every_s = 1.2e-4\ndepths_m = [0.15, 0.35]\nsphere_radius_mm = 0.0\n",
        fixture.display().to_string()
    );
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("slope.toml");
    std::fs::write(&path, text).unwrap();
    let file = io::scenario::read(&path).unwrap();
    let folder = dir.join("run");
    experiment::run(&file, &folder, &mut |_: &str| {}).unwrap();
    let (h, rows) = table(&folder.join("acceleration.csv"));
    let (t, v) = (
        column(&h, "time_model_s"),
        column(&h, "free_water_velocity_x_m_s"),
    );
    let last = rows.last().unwrap();
    // The free water accelerates downslope at |g| sin 2 deg (10.3 m/s^2), slowed only near
    // the soil below it.
    let free = 294.3 * 2f64.to_radians().sin() * last[t];
    assert!(
        last[v] > 0.5 * free && last[v] < 1.05 * free,
        "free water {} m/s against {free} m/s at t = {} s",
        last[v],
        last[t]
    );
    // The skeleton takes up its load and stops: each slab's mean downslope velocity stays a
    // small fraction of the water's and is falling at the end (measured: peaks 1.1e-3 and
    // 4.7e-4 m/s at 2 ms, 7.2e-4 and 1.4e-4 at 4 ms; re-settled under the level deposit's
    // load instead, 6.5e-3 m/s).
    for depth in ["0.15", "0.35"] {
        let c = column(&h, &format!("grain_velocity_x_m_s_at_{depth}m_proto"));
        let peak = rows.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
        assert!(peak < 2e-3, "slab at {depth} m: {peak} m/s");
        assert!(
            last[c].abs() < 0.75 * peak,
            "slab at {depth} m: {} of {peak} m/s",
            last[c]
        );
    }
    // No pore pressure builds: the skeleton does not contract.
    let (h, rows) = table(&folder.join("pore_pressure.csv"));
    for depth in ["0.15", "0.35"] {
        let c = column(&h, &format!("ru_at_{depth}m_proto"));
        let most = rows.iter().map(|r| r[c]).fold(f64::MIN, f64::max);
        assert!(most < 0.05, "r_u at {depth} m reached {most}");
    }
}

#[test]
fn the_stability_guard_names_a_runaway_grain_and_a_compressed_fluid_particle() {
    use quicksand::experiment::guard::Guard;
    use quicksand::scenario::saturated::Saturation;
    use quicksand::step::GrainMotion;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/deposit_1200_resettled.json");
    let d = io::deposit::load(&path).unwrap();
    let sat = Saturation {
        resettle_steps: 60_000,
        ..Saturation::paper()
    };
    let (mut sim, _) = sat.build(&d, GrainMotion::Free).unwrap();
    sim.step().unwrap();
    let guard = Guard::for_run(&sim, 0.13);
    assert_eq!(guard.check(&mut sim), None, "a deposit at rest passes");
    // Twice the free fall over the box (about 12 m/s at 30 g over 60 mm) bounds a grain.
    let v = sim.dem().state().velocity[7];
    sim.dem_mut().state_mut().velocity[7] = glam::DVec3::new(0.0, 0.0, 2.0 * guard.speed_limit);
    let e = guard.check(&mut sim).expect("a runaway grain");
    let id = sim.dem().state().id[7];
    assert!(
        e.contains(&format!("grain id {id} ")) && e.contains("above the bound"),
        "{e}"
    );
    sim.dem_mut().state_mut().velocity[7] = v;
    // A fluid particle 3 % denser than rho_0 (7.7 MPa of Tait pressure at 500 m/s).
    let rho = sim.fluid().density[11];
    sim.fluid_mut().density[11] = 1.03 * rho;
    let e = guard.check(&mut sim).expect("a compressed particle");
    let id = sim.fluid().id[11];
    assert!(
        e.contains(&format!("fluid particle id {id} ")) && e.contains("bound 2 %"),
        "{e}"
    );
    sim.fluid_mut().density[11] = rho;
    // An injected NaN: a grain's velocity.
    let v3 = sim.dem().state().velocity[3];
    sim.dem_mut().state_mut().velocity[3].y = f64::NAN;
    let e = guard.check(&mut sim).expect("a NaN");
    let id = sim.dem().state().id[3];
    assert!(
        e.contains(&format!("grain id {id} ")) && e.contains("NaN"),
        "{e}"
    );
    sim.dem_mut().state_mut().velocity[3] = v3;
    assert_eq!(
        guard.check(&mut sim),
        None,
        "restored, the deposit passes again"
    );
    // Two grains through each other: one put onto its neighbour, the forces evaluated.
    let c = sim.dem().contacts().next().expect("a contact");
    let (a, b) = (c.a, c.b);
    let saved = sim.dem().state().position[a];
    let xb = sim.dem().state().position[b];
    sim.dem_mut().state_mut().position[a] = xb + glam::DVec3::new(2e-4, 0.0, 0.0);
    sim.dem_mut().steps(1);
    let e = guard.check(&mut sim).expect("an overlap");
    assert!(e.contains("went through each other"), "{e}");
    sim.dem_mut().state_mut().position[a] = saved;
    // A step made unstable: a grain in contact a million times lighter has a critical step
    // a thousand times shorter than the run's.
    let m = sim.dem().state().mass[5];
    sim.dem_mut().state_mut().mass[5] = 1e-6 * m;
    let e = guard.check(&mut sim).expect("an unstable step");
    assert!(e.contains("DEM step no longer stable"), "{e}");
}

#[test]
fn check_warns_of_each_doubtful_choice_and_names_the_limit_a_run_would_break() {
    let dir = out_dir("experiment-check");
    let _ = std::fs::remove_dir_all(&dir);
    // `steps` holds the `[steps]` keys but for the relaxation; `hz` is the prototype frequency.
    let path_of = |name: &str, fluid: &str, steps: &str, hz: f64| {
        let body = format!(
            "[fluid]\n{fluid}\n[steps]\nrelax_ms = 0.3\n{steps}\n[shaking]\namplitude_g = 0.25\n\
             frequency_hz = {hz}\nramp_up_end_s = 0.01\nhold_end_s = 0.01\n\
             ramp_down_end_s = 0.02\npost_shaking_s = 0.0\n[output]\ndepths_m = [0.1]\nsphere_radius_mm = 0.0\n\
             [estimate]\nconstrained_modulus_mpa = 20.0\n"
        );
        scenario(&dir, name, &body)
    };
    let told = |name: &str, fluid: &str, steps: &str, hz: f64| {
        let file = io::scenario::read(&path_of(name, fluid, steps, hz)).unwrap();
        experiment::check::check(&file).unwrap()
    };
    let (fine, near) = ("dt_dem_s = 3e-7", "dt_dem_s = 6e-7");
    // Clean: h 5 mm (2.5 mean diameters), K_f / n 560 MPa against 10 x 20 MPa, the 19 mm
    // column draining in about 1.5 ms against a loading period of 0.33 ms (100 Hz prototype),
    // the DEM step 0.4 of PFC's estimate.
    let clean = told("clean", "", fine, 100.0);
    assert!(clean.warnings.is_empty(), "{:?}", clean.warnings);
    assert!(clean.problems.is_empty(), "{:?}", clean.problems);
    let only = |c: &experiment::check::Check, what: &str| {
        assert!(c.problems.is_empty(), "{:?}", c.problems);
        assert_eq!(c.warnings.len(), 1, "{:?}", c.warnings);
        assert!(c.warnings[0].contains(what), "{:?}", c.warnings);
    };
    // Each doubtful choice alone gets its warning.
    only(
        &told("soft", "sound_speed_m_s = 250.0", fine, 100.0),
        "K_f / n = 1",
    );
    only(
        &told("drains", "viscosity_pa_s = 0.1", fine, 100.0),
        "drains",
    );
    only(&told("near", "", near, 100.0), "critical-step estimate");
    // A pore fluid ten times as viscous: the fluid's drag relaxation time is below twice
    // the SPH step, so the run will split steps (16 ways allowed by default) ...
    only(
        &told("viscous", "viscosity_pa_s = 6.0", fine, 100.0),
        "splits such steps 2 ways",
    );
    // ... and with splitting off, the check names the limit the run would stop on.
    let stop = told(
        "viscous-unsplit",
        "viscosity_pa_s = 6.0",
        "dt_dem_s = 3e-7\nmax_split = 1",
        100.0,
    );
    assert!(
        stop.problems.len() == 1 && stop.problems[0].contains("drag relaxation time"),
        "{:?}",
        stop.problems
    );
    // h 2.4 mm is 1.2 mean diameters, and its CFL limit 0.25 h sqrt(n_min) / c_s (about
    // 7.8e-7 s) is below an SPH step of 3 x 3e-7 s: the check names it, and the run stops on
    // it at its first coupled step.
    let path = path_of(
        "narrow",
        "h_mm = 2.4\ndp_mm = 2.0",
        "dt_dem_s = 3e-7\nsubsteps = 3",
        100.0,
    );
    let file = io::scenario::read(&path).unwrap();
    let c = experiment::check::check(&file).unwrap();
    assert!(
        c.warnings.iter().any(|w| w.contains("fluid.h_mm = 2.4 mm")),
        "{:?}",
        c.warnings
    );
    assert!(
        !c.problems.is_empty() && c.problems.iter().all(|p| p.contains("CFL")),
        "{:?}",
        c.problems
    );
    let e = experiment::run(&file, &dir.join("narrow-run"), &mut |_: &str| {}).unwrap_err();
    assert!(e.to_string().contains("CFL"), "{e}");
}

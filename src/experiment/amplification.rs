//! `quicksand amplification`: the surface amplification of a small-strain scenario at several
//! frequencies (paper Table 2; NOTES "Amplification").
//!
//! One run per frequency, each from the scenario's saved deposit (re-settled once, then shared)
//! with the envelope's breakpoints scaled so that each keeps the scenario's number of loading
//! periods (so whole half periods: the base does not drift). A run folder that already holds
//! the finished run of the same scenario is reused, so a second call only fits and draws. In each run, over the whole
//! periods of constant amplitude:
//! - the amplification is the peak acceleration of the top measurement volume over the base's
//!   peak (NOTES), beside the ratio of their amplitudes at the loading frequency (a sine fitted
//!   with its trend, [`harmonic_amplitude`]), which contact noise moves less;
//! - `G_max` comes from the loops of each depth ([`super::properties`]).
//!
//! The closed form of a uniform damped layer on a rigid base is
//! `A = 1 / sqrt(cos^2 k + (xi k)^2)`, `k = omega H / Vs`, with `H` the deposit's height and
//! `Vs` the mean of the runs' `sqrt(G_max / rho_sat)`. The damping ratio `xi` is the value in
//! [0, 1] that minimises the squared misfit of the peak ratios.

use super::properties::dynamic_properties;
use super::{ExperimentError, Watch};
use crate::io::IoError;
use crate::io::csv::{read_csv, write_csv};
use crate::io::plot::{Mark, Plot, Series, write_png};
use crate::io::scenario::{self, ScenarioFile};
use crate::measure::modulus::harmonic_amplitude;
use std::path::{Path, PathBuf};

/// The closed-form amplification of a uniform layer with damping ratio `xi` at `k = omega H /
/// Vs`.
pub fn layer_amplification(k: f64, xi: f64) -> f64 {
    1.0 / (k.cos().powi(2) + (xi * k).powi(2)).sqrt()
}

/// The damping ratio in [0, 1] whose closed form best fits `measured` at `ks` (least squares,
/// a grid of 1e-3 refined to 1e-6).
pub fn fit_damping(ks: &[f64], measured: &[f64]) -> f64 {
    let misfit = |xi: f64| -> f64 {
        ks.iter()
            .zip(measured)
            .map(|(&k, &a)| (layer_amplification(k, xi) - a).powi(2))
            .sum()
    };
    let best = |lo: f64, hi: f64, n: usize| -> f64 {
        (0..=n)
            .map(|i| lo + (hi - lo) * i as f64 / n as f64)
            .min_by(|a, b| misfit(*a).total_cmp(&misfit(*b)))
            .unwrap_or(lo)
    };
    let coarse = best(0.0, 1.0, 1000);
    best((coarse - 1e-3).max(0.0), (coarse + 1e-3).min(1.0), 2000)
}

/// The scenario of `file` shaken at `frequency` (Hz, prototype): its envelope's breakpoints
/// scaled by the ratio of frequencies, its deposit file made absolute, named
/// `{name}-{frequency}hz`.
pub fn at_frequency(
    file: &ScenarioFile,
    frequency: f64,
) -> Result<crate::scenario::shaking_table::Scenario, ExperimentError> {
    let mut s = file.scenario.clone();
    let r = s.shaking.frequency_hz / frequency;
    s.shaking.frequency_hz = frequency;
    s.shaking.ramp_up_end_s *= r;
    s.shaking.hold_end_s *= r;
    s.shaking.ramp_down_end_s *= r;
    if let Some(p) = file.deposit_path() {
        let p = std::fs::canonicalize(&p).map_err(|e| IoError::new(&p, e))?;
        s.deposit.file = p.display().to_string();
    }
    s.name = format!("{}-{}hz", file.plan.name, frequency);
    Ok(s)
}

/// One frequency's run.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Frequency (Hz, prototype).
    pub frequency: f64,
    /// Peak top-volume over peak base acceleration, and the ratio of their sine amplitudes.
    pub peak_ratio: f64,
    pub harmonic_ratio: f64,
    /// The run's mean `G_max` (Pa) and `Vs` (m/s).
    pub modulus: f64,
    pub vs: f64,
    pub folder: PathBuf,
}

/// The table and its closed form.
#[derive(Debug, Clone, PartialEq)]
pub struct Amplification {
    pub points: Vec<Point>,
    /// Mean `Vs` of the runs (m/s), the deposit's height (m, model), the fitted damping ratio.
    pub vs: f64,
    pub height: f64,
    pub damping: f64,
    /// The closed form at each point's frequency, with `vs` and `damping`.
    pub closed_form: Vec<f64>,
}

/// Runs `file` at each of `frequencies` (Hz, prototype) under `folder`, one subfolder each,
/// and writes `amplification.csv` and `amplification.png` there.
pub fn amplification(
    file: &ScenarioFile,
    frequencies: &[f64],
    folder: &Path,
    watch: &mut dyn Watch,
) -> Result<Amplification, ExperimentError> {
    std::fs::create_dir_all(folder).map_err(|e| IoError::new(folder, e))?;
    let mut points = Vec::new();
    let mut height = f64::NAN;
    for &f in frequencies {
        let s = at_frequency(file, f)?;
        let text = toml::to_string(&s).map_err(|e| IoError::new(folder, e.to_string()))?;
        let path = folder.join(format!("{}.toml", s.name));
        std::fs::write(&path, &text).map_err(|e| IoError::new(&path, e))?;
        let run_file = scenario::read(&path).map_err(|e| IoError::new(&path, e.to_string()))?;
        let run = folder.join(&s.name);
        if finished(&run, &s) {
            watch.line(&format!(
                "amplification: {f} Hz prototype: reusing the finished run in {}",
                run.display()
            ));
        } else {
            watch.line(&format!(
                "amplification: {f} Hz prototype into {}",
                run.display()
            ));
            super::run(&run_file, &run, watch)?;
        }
        let p = dynamic_properties(&run_file, &run)?;
        height = p.height;
        let (peak, harmonic) = ratios(&run_file, &run, p.window)?;
        points.push(Point {
            frequency: f,
            peak_ratio: peak,
            harmonic_ratio: harmonic,
            modulus: p.modulus,
            vs: p.vs,
            folder: run,
        });
    }
    let fitted: Vec<f64> = points
        .iter()
        .map(|p| p.vs)
        .filter(|v| v.is_finite())
        .collect();
    let vs = fitted.iter().sum::<f64>() / fitted.len() as f64;
    let n = file.plan.scale();
    let k = |f: f64| std::f64::consts::TAU * f * n * height / vs;
    let ks: Vec<f64> = points.iter().map(|p| k(p.frequency)).collect();
    let measured: Vec<f64> = points.iter().map(|p| p.peak_ratio).collect();
    let damping = fit_damping(&ks, &measured);
    let closed_form: Vec<f64> = ks
        .iter()
        .map(|&k| layer_amplification(k, damping))
        .collect();
    let rows: Vec<Vec<f64>> = points
        .iter()
        .zip(&closed_form)
        .map(|(p, &a)| {
            vec![
                p.frequency,
                p.peak_ratio,
                p.harmonic_ratio,
                a,
                p.modulus,
                p.vs,
            ]
        })
        .collect();
    write_csv(
        &folder.join("amplification.csv"),
        &[
            "frequency_proto_hz",
            "peak_ratio",
            "harmonic_ratio",
            "closed_form",
            "g_max_pa",
            "vs_m_s",
        ],
        &rows,
    )?;
    // Past the layer's resonance, f0 = Vs / 4H, so that the curve shows it.
    let f0 = vs / (4.0 * height * n);
    let top = frequencies.iter().copied().fold(f0, f64::max) * 1.5;
    let curve: Vec<(f64, f64)> = (1..=300)
        .map(|i| {
            let f = top * i as f64 / 300.0;
            (f, layer_amplification(k(f), damping))
        })
        .collect();
    let pts = |y: fn(&Point) -> f64| points.iter().map(|p| (p.frequency, y(p))).collect();
    write_png(
        &folder.join("amplification.png"),
        &Plot {
            title: "Surface amplification".into(),
            x_label: "frequency (Hz, prototype)".into(),
            y_label: "top over base acceleration".into(),
            series: vec![
                Series {
                    name: "peak ratio (run)".into(),
                    points: pts(|p| p.peak_ratio),
                    mark: Mark::Points,
                    colour: 0,
                },
                Series {
                    name: "ratio of sine amplitudes (run)".into(),
                    points: pts(|p| p.harmonic_ratio),
                    mark: Mark::Points,
                    colour: 1,
                },
                Series {
                    name: format!("closed form, Vs {vs:.0} m/s, xi {damping:.3}"),
                    points: curve,
                    mark: Mark::Dashed,
                    colour: 6,
                },
            ],
            log_x: false,
            log_y: false,
        },
    )?;
    Ok(Amplification {
        points,
        vs,
        height,
        damping,
        closed_form,
    })
}

/// Whether `run` holds a completed run of scenario `s` (its manifest's outcome, and its
/// scenario as run read back equal), so that a second call only fits and draws again.
fn finished(run: &Path, s: &crate::scenario::shaking_table::Scenario) -> bool {
    let done = std::fs::read_to_string(run.join("manifest.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|m| m["outcome"] == "completed");
    done && std::fs::read_to_string(run.join("scenario.toml"))
        .ok()
        .and_then(|t| scenario::parse(&t).ok())
        .is_some_and(|(back, _)| back == *s)
}

/// The top volume's peak and sine-amplitude acceleration over the base's, in `window`.
fn ratios(
    file: &ScenarioFile,
    run: &Path,
    window: (f64, f64),
) -> Result<(f64, f64), ExperimentError> {
    let path = run.join("acceleration.csv");
    let t = read_csv(&path)?;
    let plan = &file.plan;
    let shallowest = plan.depths.iter().copied().fold(f64::INFINITY, f64::min);
    let label = super::output::depth_label(shallowest, plan.scale());
    let time = t.require("time_model_s", &path)?;
    let base = t.require("base_acceleration_proto_g", &path)?;
    let top = t.require(&format!("acceleration_x_proto_g_at_{label}_proto"), &path)?;
    let inside: Vec<usize> = (0..time.len())
        .filter(|&i| (window.0..=window.1).contains(&time[i]) && top[i].is_finite())
        .collect();
    let peak = |y: &[f64]| inside.iter().map(|&i| y[i].abs()).fold(0.0, f64::max);
    let pick = |y: &[f64]| inside.iter().map(|&i| y[i]).collect::<Vec<f64>>();
    let ts = pick(&time);
    let f = plan.saturation.base.frequency;
    Ok((
        peak(&top) / peak(&base),
        harmonic_amplitude(&ts, &pick(&top), f) / harmonic_amplitude(&ts, &pick(&base), f),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn the_layer_resonates_at_a_quarter_wavelength_and_the_fit_finds_its_damping() {
        // Rigid base, k -> 0: the layer moves with it. At k = pi / 2 only damping bounds it.
        assert_eq!(layer_amplification(0.0, 0.1), 1.0);
        let xi = 0.07;
        let at = layer_amplification(FRAC_PI_2, xi);
        assert!((at - 1.0 / (xi * FRAC_PI_2)).abs() < 1e-12 * at);
        // Four frequencies on both sides of resonance, as Table 2's.
        let ks = [0.9, 1.3, 1.8, 2.4];
        let a: Vec<f64> = ks.iter().map(|&k| layer_amplification(k, xi)).collect();
        assert!((fit_damping(&ks, &a) - xi).abs() < 2e-6);
    }

    #[test]
    fn each_frequency_keeps_the_scenarios_periods_and_reads_back() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let file = scenario::read(&root.join("scenarios/quick-small-strain.toml")).unwrap();
        let sh = &file.scenario.shaking;
        let periods = |s: &crate::scenario::shaking_table::Scenario| {
            let k = &s.shaking;
            [k.ramp_up_end_s, k.hold_end_s, k.ramp_down_end_s].map(|t| t * k.frequency_hz)
        };
        let want = periods(&file.scenario);
        for f in [3.0, 4.0, 5.0, 6.0] {
            let s = at_frequency(&file, f).unwrap();
            assert_eq!(s.shaking.frequency_hz, f);
            for (a, b) in periods(&s).iter().zip(&want) {
                assert!((a - b).abs() < 1e-12, "{a} periods against {b} at {f} Hz");
            }
            assert_eq!(s.shaking.amplitude_g, sh.amplitude_g);
            // The text written for the run reads and passes the scenario's checks.
            let (back, _) = scenario::parse(&toml::to_string(&s).unwrap()).unwrap();
            assert_eq!(back, s);
            assert!(Path::new(&back.deposit.file).is_file());
        }
    }
}

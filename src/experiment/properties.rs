//! `quicksand dynamic-properties`: the small-strain properties of a run's deposit (paper
//! Section 4.2; NOTES "Small-strain modulus", "Conventions").
//!
//! At each measurement depth, `G_max` is fitted to the shear stress-strain loops
//! (`tau_xz` of `stress.csv` against `gamma_xz` of `strain.csv`) over the whole loading
//! periods of the envelope's constant amplitude ([`crate::measure::modulus`]), with the strain
//! amplitude it was measured at and the loops' damping ratio. Then
//! `Vs = sqrt(G_max / rho_sat)`, with `rho_sat = (1 - n) rho_s + n rho_f` from the deposit's
//! measured porosity, and the fundamental frequency of the layer on a rigid base,
//! `f0 = Vs / (4 H)` with `H` the deposit's height: in the model, and divided by the g-level in
//! the prototype (stress, strain and velocity scale by 1). The mean `G_max` is over the depths
//! whose fit explains at least half the stress's variance.

use super::ExperimentError;
use crate::io::csv::{read_csv, write_csv};
use crate::io::deposit as deposit_file;
use crate::io::scenario::ScenarioFile;
use crate::measure::modulus::{LoopFit, fit_loops};
use std::path::Path;

/// The fraction of the stress's variance below which a depth's fit is reported but not
/// averaged.
pub const MIN_R2: f64 = 0.5;

/// One depth's loops.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthFit {
    /// Depth below the deposit's surface (m, prototype).
    pub depth_proto: f64,
    pub fit: Option<LoopFit>,
}

/// The deposit's small-strain properties.
#[derive(Debug, Clone, PartialEq)]
pub struct Properties {
    pub depths: Vec<DepthFit>,
    /// Mean `G_max` over the depths with `r2 >= MIN_R2` (Pa); NaN where none.
    pub modulus: f64,
    /// The deposit's porosity and saturated density (kg/m^3).
    pub porosity: f64,
    pub rho_sat: f64,
    /// Shear-wave speed (m/s, model and prototype alike).
    pub vs: f64,
    /// Deposit height (m, model).
    pub height: f64,
    /// `Vs / (4 H)` (Hz), model and prototype.
    pub f0_model: f64,
    pub f0_proto: f64,
    /// The model-time window fitted (s) and its loading frequency (Hz, model).
    pub window: (f64, f64),
    pub frequency: f64,
}

/// Fits the run in `folder`, made from `file`, and writes `dynamic_properties.csv` there.
pub fn dynamic_properties(
    file: &ScenarioFile,
    folder: &Path,
) -> Result<Properties, ExperimentError> {
    let plan = &file.plan;
    let base = plan.saturation.base;
    let bad = |why: String| ExperimentError::Properties {
        folder: folder.display().to_string(),
        why,
    };
    let f = base.frequency;
    let env = base.envelope;
    let periods = ((env.hold_end - env.ramp_up_end) * f + 1e-9).floor();
    if !(f > 0.0 && base.amplitude > 0.0 && periods >= 1.0) {
        return Err(bad(format!(
            "its scenario holds the shaking's amplitude for {:.3} loading periods; G_max needs \
             at least one whole loop at constant amplitude (shaking.hold_end_s - \
             shaking.ramp_up_end_s at least 1 / shaking.frequency_hz)",
            (env.hold_end - env.ramp_up_end) * f
        )));
    }
    let start = base.start + env.ramp_up_end;
    let window = (start, start + periods / f);
    let deposit = deposit_file::load(&folder.join("phases/2-resettled.json"))?;
    let n = deposit.report.porosity();
    let rho_sat = (1.0 - n) * deposit.spec.density + n * plan.saturation.sph.rho0;
    let stress_path = folder.join("stress.csv");
    let strain_path = folder.join("strain.csv");
    let stress = read_csv(&stress_path)?;
    let strain = read_csv(&strain_path)?;
    let t_stress = stress.require("time_model_s", &stress_path)?;
    let t_strain = strain.require("time_model_s", &strain_path)?;
    if t_stress != t_strain {
        return Err(bad(
            "its stress.csv and strain.csv are not recorded at the same times".into(),
        ));
    }
    let scale = plan.scale();
    let mut depths = Vec::new();
    for &d in &plan.depths {
        let label = super::output::depth_label(d, scale);
        let tau = stress.require(&format!("tau_xz_pa_at_{label}_proto"), &stress_path)?;
        let gamma = strain.require(&format!("shear_strain_xz_at_{label}_proto"), &strain_path)?;
        depths.push(DepthFit {
            depth_proto: d * scale,
            fit: fit_loops(&t_stress, &tau, &gamma, window, f),
        });
    }
    let good: Vec<f64> = depths
        .iter()
        .filter_map(|d| d.fit)
        .filter(|f| f.r2 >= MIN_R2)
        .map(|f| f.modulus)
        .collect();
    let modulus = if good.is_empty() {
        f64::NAN
    } else {
        good.iter().sum::<f64>() / good.len() as f64
    };
    let vs = (modulus / rho_sat).sqrt();
    let height = deposit.report.height;
    let f0_model = vs / (4.0 * height);
    let rows: Vec<Vec<f64>> = depths
        .iter()
        .map(|d| {
            let fit = d.fit.unwrap_or(LoopFit {
                modulus: f64::NAN,
                damping: f64::NAN,
                strain_amplitude: f64::NAN,
                r2: f64::NAN,
                samples: 0,
            });
            vec![
                d.depth_proto,
                fit.modulus,
                fit.damping,
                fit.strain_amplitude,
                fit.r2,
                fit.samples as f64,
            ]
        })
        .collect();
    write_csv(
        &folder.join("dynamic_properties.csv"),
        &[
            "depth_proto_m",
            "g_max_pa",
            "damping_ratio",
            "strain_amplitude",
            "r2",
            "samples",
        ],
        &rows,
    )?;
    Ok(Properties {
        depths,
        modulus,
        porosity: n,
        rho_sat,
        vs,
        height,
        f0_model,
        f0_proto: f0_model / scale,
        window,
        frequency: f,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// A run folder of the small-strain scenario whose tables hold elastic loops of modulus
    /// `g` at every depth, with the quick deposit as its re-settled phase.
    #[test]
    fn elastic_loops_give_their_modulus_and_the_shear_wave_speed_of_the_deposit() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let file =
            crate::io::scenario::read(&root.join("scenarios/quick-small-strain.toml")).unwrap();
        let folder = root.join("target/test-output/properties");
        let _ = std::fs::remove_dir_all(&folder);
        std::fs::create_dir_all(folder.join("phases")).unwrap();
        std::fs::copy(
            root.join("fixtures/deposit_quick.json"),
            folder.join("phases/2-resettled.json"),
        )
        .unwrap();
        let plan = &file.plan;
        let (n, f) = (plan.scale(), plan.saturation.base.frequency);
        let times: Vec<f64> = (0..400).map(|k| k as f64 * 1e-4).collect();
        let g = 30e6;
        let mut stress_head = vec!["time_model_s".to_string(), "time_proto_s".to_string()];
        let mut strain_head = stress_head.clone();
        for &d in &plan.depths {
            let l = super::super::output::depth_label(d, n);
            stress_head.push(format!("tau_xz_pa_at_{l}_proto"));
            strain_head.push(format!("shear_strain_xz_at_{l}_proto"));
        }
        let gamma = |t: f64, k: usize| 1e-5 * (k + 1) as f64 * (TAU * f * t).sin();
        let rows = |stress: bool| -> Vec<Vec<f64>> {
            times
                .iter()
                .map(|&t| {
                    let mut r = vec![t, t * n];
                    for k in 0..plan.depths.len() {
                        let e = gamma(t, k);
                        r.push(if stress { 400.0 + g * e } else { e });
                    }
                    r
                })
                .collect()
        };
        let sh: Vec<&str> = stress_head.iter().map(String::as_str).collect();
        let eh: Vec<&str> = strain_head.iter().map(String::as_str).collect();
        write_csv(&folder.join("stress.csv"), &sh, &rows(true)).unwrap();
        write_csv(&folder.join("strain.csv"), &eh, &rows(false)).unwrap();
        let p = dynamic_properties(&file, &folder).unwrap();
        assert_eq!(p.depths.len(), plan.depths.len());
        for (k, d) in p.depths.iter().enumerate() {
            let fit = d.fit.unwrap();
            assert!((fit.modulus - g).abs() < 1e-9 * g, "{fit:?}");
            let amp = 1e-5 * (k + 1) as f64;
            assert!((fit.strain_amplitude - amp).abs() < 1e-9 * amp, "{fit:?}");
        }
        // The window: two whole periods from the ramp's end.
        let start = plan.relax_end + plan.saturation.base.envelope.ramp_up_end;
        assert!((p.window.0 - start).abs() < 1e-15);
        assert!((p.window.1 - start - 2.0 / f).abs() < 1e-12);
        // rho_sat and Vs of the deposit, from its own report.
        let d = deposit_file::load(&root.join("fixtures/deposit_quick.json")).unwrap();
        let por = d.report.porosity_slab.unwrap();
        let rho = (1.0 - por) * 2650.0 + por * 1000.0;
        assert!((p.rho_sat - rho).abs() < 1e-9 * rho);
        let vs = (g / rho).sqrt();
        assert!((p.vs - vs).abs() < 1e-9 * vs);
        assert!((p.f0_proto - vs / (4.0 * d.report.height * n)).abs() < 1e-9 * p.f0_proto);
        assert!(folder.join("dynamic_properties.csv").is_file());
    }
}

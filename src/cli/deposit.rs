//! `quicksand deposit`: settle a deposit of blocks and write it to a file.
//!
//! Settings come from defaults (the full-size validation deposit), then an optional TOML file
//! (`--config`, keys as the long options with `_` for `-`), then the options on the command
//! line. Lengths are in millimetres. Every value is checked before anything runs, and a bad
//! one is named with the key, the value and what is allowed.

use super::CmdResult;
use super::progress::Settling;
use clap::Args;
use quicksand::dem::deposit::{Deposit, DepositSpec};
use quicksand::geometry::Gradation;
use serde::Deserialize;
use std::path::PathBuf;
use std::process::ExitCode;

/// Options of `quicksand deposit`. Each overrides the TOML file's key of the same name.
#[derive(Debug, Default, Clone, Args, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepositArgs {
    /// TOML file with any of the keys below (e.g. `grains = 300`, `side_x = 12.0`).
    #[arg(long)]
    #[serde(skip)]
    pub config: Option<PathBuf>,
    /// Number of grains [default: 2000].
    #[arg(long)]
    pub grains: Option<usize>,
    /// Periodic box side along x (mm) [default: 24].
    #[arg(long)]
    pub side_x: Option<f64>,
    /// Periodic box side along y (mm) [default: 24].
    #[arg(long)]
    pub side_y: Option<f64>,
    /// Smallest volume-equivalent diameter (mm), uniform by number [default: 1.5].
    #[arg(long)]
    pub d_min: Option<f64>,
    /// Largest volume-equivalent diameter (mm) [default: 2.5].
    #[arg(long)]
    pub d_max: Option<f64>,
    /// Wadell sphericity of the blocks [default: 0.98].
    #[arg(long)]
    pub sphericity: Option<f64>,
    /// Seed of shapes and orientations [default: 2026].
    #[arg(long)]
    pub seed: Option<u64>,
    /// g-level: gravity is g_level x 9.81 m/s^2 downward [default: 30].
    #[arg(long)]
    pub g_level: Option<f64>,
    /// Friction coefficient while settling (steers the porosity) [default: 0.5, Table 1].
    #[arg(long)]
    pub friction: Option<f64>,
    /// PFC local damping while settling, in [0, 1) [default: 0.3].
    #[arg(long)]
    pub damping: Option<f64>,
    /// Settled when kinetic / released potential energy falls below this [default: 1e-8].
    #[arg(long)]
    pub ke_ratio: Option<f64>,
    /// Time step (s) [default: 6e-7, the paper's].
    #[arg(long)]
    pub dt: Option<f64>,
    /// Give up after this many steps [default: 400000].
    #[arg(long)]
    pub max_steps: Option<u64>,
    /// Deposit file to write [default: deposit.json].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Go on settling a saved deposit (a checkpoint, or a deposit saved without contact
    /// history) with its own settings; the other settings must not be given.
    #[arg(long, conflicts_with_all = ["config", "grains", "side_x", "side_y", "d_min", "d_max",
        "sphericity", "seed", "g_level", "friction", "damping", "ke_ratio", "dt", "max_steps"])]
    #[serde(skip)]
    pub resume: Option<PathBuf>,
}

impl DepositArgs {
    /// `self` where set, else `file`.
    fn over(self, file: DepositArgs) -> DepositArgs {
        DepositArgs {
            config: self.config,
            grains: self.grains.or(file.grains),
            side_x: self.side_x.or(file.side_x),
            side_y: self.side_y.or(file.side_y),
            d_min: self.d_min.or(file.d_min),
            d_max: self.d_max.or(file.d_max),
            sphericity: self.sphericity.or(file.sphericity),
            seed: self.seed.or(file.seed),
            g_level: self.g_level.or(file.g_level),
            friction: self.friction.or(file.friction),
            damping: self.damping.or(file.damping),
            ke_ratio: self.ke_ratio.or(file.ke_ratio),
            dt: self.dt.or(file.dt),
            max_steps: self.max_steps.or(file.max_steps),
            out: self.out.or(file.out),
            resume: self.resume,
        }
    }
}

/// A setting outside its allowed range: names the key, the value and what is allowed.
#[derive(Debug, thiserror::Error)]
#[error("{key} = {value} is not allowed: {allowed}")]
pub struct SettingError {
    pub key: &'static str,
    pub value: String,
    pub allowed: &'static str,
}

fn check_f64(
    key: &'static str,
    value: f64,
    ok: impl Fn(f64) -> bool,
    allowed: &'static str,
) -> Result<f64, SettingError> {
    if value.is_finite() && ok(value) {
        Ok(value)
    } else {
        Err(SettingError {
            key,
            value: value.to_string(),
            allowed,
        })
    }
}

/// The deposit spec and output path from the merged settings, every value checked.
pub fn spec_from(a: &DepositArgs) -> Result<(DepositSpec, PathBuf), SettingError> {
    let mut s = quicksand::validate::deposit::spec();
    if let Some(n) = a.grains {
        if n == 0 || n > 10_000_000 {
            return Err(SettingError {
                key: "grains",
                value: n.to_string(),
                allowed: "must lie in 1..=10000000",
            });
        }
        s.grains = n;
    }
    let mm = 1e-3;
    let side = |key, v: Option<f64>, d: f64| -> Result<f64, SettingError> {
        match v {
            Some(v) => {
                Ok(check_f64(key, v, |x| x > 0.0, "must be a side in mm, finite and > 0")? * mm)
            }
            None => Ok(d),
        }
    };
    s.side = [
        side("side_x", a.side_x, s.side[0])?,
        side("side_y", a.side_y, s.side[1])?,
    ];
    let d_min = match a.d_min {
        Some(v) => check_f64(
            "d_min",
            v,
            |x| x > 0.0,
            "must be a diameter in mm, finite and > 0",
        )?,
        None => 1.5,
    };
    let d_max = match a.d_max {
        Some(v) => check_f64(
            "d_max",
            v,
            |x| x > 0.0,
            "must be a diameter in mm, finite and > 0",
        )?,
        None => 2.5,
    };
    if d_max < d_min {
        return Err(SettingError {
            key: "d_max",
            value: format!("{d_max} (with d_min = {d_min})"),
            allowed: "must be at least d_min",
        });
    }
    s.gradation = Gradation::uniform(d_min * mm, d_max * mm).map_err(|_| SettingError {
        key: "d_min/d_max",
        value: format!("{d_min}/{d_max}"),
        allowed: "must be positive diameters in mm with d_min <= d_max",
    })?;
    for (key, d) in [("side_x", s.side[0]), ("side_y", s.side[1])] {
        if d < 2.0 * d_max * mm {
            return Err(SettingError {
                key,
                value: format!("{} mm", d / mm),
                allowed: "must be at least two largest diameters (2 d_max)",
            });
        }
    }
    if let Some(v) = a.sphericity {
        // The generator's own range is checked when the shapes are made; this catches the
        // obviously wrong values with the key's name.
        s.sphericity = check_f64(
            "sphericity",
            v,
            |x| x > 0.0 && x <= 1.0,
            "must lie in (0, 1] (Wadell sphericity; the generator reaches about 0.7-0.99)",
        )?;
    }
    if let Some(v) = a.seed {
        s.seed = v;
    }
    if let Some(v) = a.g_level {
        s.g_level = check_f64("g_level", v, |x| x > 0.0, "must be finite and > 0")?;
    }
    if let Some(v) = a.friction {
        s.law.mu = check_f64("friction", v, |x| x >= 0.0, "must be finite and >= 0")?;
    }
    if let Some(v) = a.damping {
        s.local_damping = check_f64(
            "damping",
            v,
            |x| (0.0..1.0).contains(&x),
            "must lie in [0, 1)",
        )?;
    }
    if let Some(v) = a.ke_ratio {
        s.ke_ratio = check_f64("ke_ratio", v, |x| x > 0.0 && x < 1.0, "must lie in (0, 1)")?;
    }
    if let Some(v) = a.dt {
        s.dt = check_f64(
            "dt",
            v,
            |x| x > 0.0,
            "must be a time step in s, finite and > 0 (and below the critical step, checked when the grains exist)",
        )?;
    }
    if let Some(v) = a.max_steps {
        if v == 0 {
            return Err(SettingError {
                key: "max_steps",
                value: "0".into(),
                allowed: "must be at least 1",
            });
        }
        s.max_steps = v;
    }
    Ok((
        s,
        a.out
            .clone()
            .unwrap_or_else(|| PathBuf::from("deposit.json")),
    ))
}

/// Reads a TOML settings file.
pub fn read_config(path: &std::path::Path) -> Result<DepositArgs, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

pub fn run(a: DepositArgs) -> CmdResult {
    let a = match &a.config {
        Some(p) => {
            let file = read_config(p)?;
            a.over(file)
        }
        None => a,
    };
    let (spec, out, from) = match &a.resume {
        Some(p) => {
            let d = Deposit::load(p)?;
            let out = a
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from("deposit.json"));
            println!(
                "resuming {} at step {} (t = {} s) with its own settings",
                p.display(),
                d.report.steps,
                d.report.time
            );
            (d.spec.clone(), out, Some(d))
        }
        None => {
            let (spec, out) = spec_from(&a)?;
            (spec, out, None)
        }
    };
    // Fail on an unwritable output before the long run, not after it.
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("output folder {}: {e}", dir.display()))?;
    }
    println!(
        "settling {} blocks (d_eq {}-{} mm, sphericity {}, seed {}) in a {} x {} mm periodic box \
         at {} g: dt {:e} s, friction {}, local damping {}, until kinetic / released potential \
         energy < {:e} (at most {} steps)",
        spec.grains,
        spec.gradation.d_min() * 1e3,
        spec.gradation.d_max() * 1e3,
        spec.sphericity,
        spec.seed,
        spec.side[0] * 1e3,
        spec.side[1] * 1e3,
        spec.g_level,
        spec.dt,
        spec.law.mu,
        spec.local_damping,
        spec.ke_ratio,
        spec.max_steps
    );
    let t0 = std::time::Instant::now();
    let mut bar = Settling::new(spec.max_steps, spec.ke_ratio);
    let d = match &from {
        Some(f) => spec.resume_with(f, |p| bar.update(p))?,
        None => spec.prepare_with(|p| bar.update(p))?,
    };
    bar.finish();
    let wall = t0.elapsed().as_secs_f64();
    d.save(&out)?;
    let r = d.report;
    let settled = r.ke_ratio < spec.ke_ratio;
    println!("wrote {}", out.display());
    println!(
        "  porosity {} (slab clear of base and surface), {:.4} (bulk, to the highest grain top)",
        r.porosity_slab
            .map_or("n/a (deposit too thin)".to_string(), |p| format!("{p:.4}")),
        r.porosity_bulk
    );
    println!("  coordination number {:.3}", r.coordination);
    println!("  height {:.3} mm", r.height * 1e3);
    println!("  base load / weight {:.5}", r.base_load_ratio);
    println!(
        "  steps {} (model time {:.4} s), wall time {:.1} s, kinetic / released potential energy {:.2e}{}",
        r.steps,
        r.time,
        wall,
        r.ke_ratio,
        if settled {
            ""
        } else {
            " (NOT settled: max_steps reached)"
        }
    );
    Ok(if settled {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_settings_are_named_with_value_and_range() {
        let bad = |a: DepositArgs| spec_from(&a).unwrap_err().to_string();
        let e = bad(DepositArgs {
            damping: Some(1.0),
            ..Default::default()
        });
        assert!(e.contains("damping = 1") && e.contains("[0, 1)"), "{e}");
        let e = bad(DepositArgs {
            side_x: Some(3.0),
            ..Default::default()
        });
        assert!(e.contains("side_x = 3 mm") && e.contains("2 d_max"), "{e}");
        let e = bad(DepositArgs {
            d_min: Some(3.0),
            ..Default::default()
        });
        assert!(e.contains("d_max") && e.contains("d_min"), "{e}");
        let e = bad(DepositArgs {
            friction: Some(f64::NAN),
            ..Default::default()
        });
        assert!(e.contains("friction = NaN"), "{e}");
        let e = bad(DepositArgs {
            grains: Some(0),
            ..Default::default()
        });
        assert!(e.contains("grains = 0"), "{e}");
    }

    #[test]
    fn toml_keys_override_defaults_and_options_override_toml() {
        let file: DepositArgs =
            toml::from_str("grains = 300\nside_x = 12.0\nfriction = 0.3").unwrap();
        let cli = DepositArgs {
            friction: Some(0.4),
            ..Default::default()
        };
        let (s, out) = spec_from(&cli.over(file)).unwrap();
        assert_eq!(s.grains, 300);
        assert_eq!(s.side, [0.012, 0.024]);
        assert_eq!(s.law.mu, 0.4);
        assert_eq!(out, PathBuf::from("deposit.json"));
        let e = toml::from_str::<DepositArgs>("grain = 3")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field") && e.contains("grain"), "{e}");
    }
}

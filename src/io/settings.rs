//! Settings files of `quicksand deposit --config` (TOML): the keys are the long options with
//! `_` for `-` ([`DepositSettings`]), lengths in millimetres. A key set on the command line
//! overrides the file's ([`DepositSettings::over`]), and unset keys keep the full-size
//! deposit's values ([`DepositSpec::paper`]). Every value is checked before anything runs
//! ([`spec_from`]), and a bad one is named with the key, the value and what is allowed
//! ([`SettingError`]); an unknown key is refused by the TOML reader, naming the keys allowed.
//!
//! One struct serves both the file and the command line (it derives serde's `Deserialize` and
//! clap's `Args`, which `quicksand deposit` flattens into its options), so that the keys of the
//! two cannot drift apart.

use crate::geometry::Gradation;
use crate::scenario::deposit::DepositSpec;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The settings of a deposit, each optional: the keys of a TOML settings file and the options
/// of `quicksand deposit` of the same names.
#[derive(Debug, Default, Clone, clap::Args, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepositSettings {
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
}

impl DepositSettings {
    /// `self` where set, else `file`.
    pub fn over(self, file: DepositSettings) -> DepositSettings {
        DepositSettings {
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

/// `value` if it is finite and `ok`, else a [`SettingError`] naming `key` and `allowed`.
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

/// The deposit spec and output path from the merged settings, every value checked: lengths
/// in the settings are in mm, the spec's in m; unset keys keep [`DepositSpec::paper`]'s values
/// (the output path: `deposit.json`). One flat check per key, in the order of the keys: longer
/// than a function should be, but each check reads on its own.
pub fn spec_from(a: &DepositSettings) -> Result<(DepositSpec, PathBuf), SettingError> {
    let mut s = DepositSpec::paper();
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
pub fn read_config(path: &Path) -> Result<DepositSettings, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_settings_are_named_with_value_and_range() {
        let bad = |a: DepositSettings| spec_from(&a).unwrap_err().to_string();
        let e = bad(DepositSettings {
            damping: Some(1.0),
            ..Default::default()
        });
        assert!(e.contains("damping = 1") && e.contains("[0, 1)"), "{e}");
        let e = bad(DepositSettings {
            side_x: Some(3.0),
            ..Default::default()
        });
        assert!(e.contains("side_x = 3 mm") && e.contains("2 d_max"), "{e}");
        let e = bad(DepositSettings {
            d_min: Some(3.0),
            ..Default::default()
        });
        assert!(e.contains("d_max") && e.contains("d_min"), "{e}");
        let e = bad(DepositSettings {
            friction: Some(f64::NAN),
            ..Default::default()
        });
        assert!(e.contains("friction = NaN"), "{e}");
        let e = bad(DepositSettings {
            grains: Some(0),
            ..Default::default()
        });
        assert!(e.contains("grains = 0"), "{e}");
    }

    #[test]
    fn toml_keys_override_defaults_and_options_override_toml() {
        let file: DepositSettings =
            toml::from_str("grains = 300\nside_x = 12.0\nfriction = 0.3").unwrap();
        let cli = DepositSettings {
            friction: Some(0.4),
            ..Default::default()
        };
        let (s, out) = spec_from(&cli.over(file)).unwrap();
        assert_eq!(s.grains, 300);
        assert_eq!(s.side, [0.012, 0.024]);
        assert_eq!(s.law.mu, 0.4);
        assert_eq!(out, PathBuf::from("deposit.json"));
        let e = toml::from_str::<DepositSettings>("grain = 3")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field") && e.contains("grain"), "{e}");
    }
}

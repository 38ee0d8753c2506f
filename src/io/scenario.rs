//! Scenario files (`quicksand-scenario-1`, TOML; the keys are
//! [`crate::scenario::shaking_table::Scenario`]'s). Reading one checks it whole: an unknown key
//! or a wrong type is refused by the TOML reader with its line and the keys allowed; a value
//! out of range is refused by [`Scenario::check`] and placed here at its line
//! ([`ScenarioFileError`]: the file, the line, the key, the value and what is allowed).

use crate::scenario::shaking_table::{Plan, Scenario};
use std::path::{Path, PathBuf};

/// A scenario file that cannot be read or run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioFileError {
    #[error("scenario {path}: {message}")]
    Read { path: String, message: String },
    /// The TOML reader's refusal (unknown key, wrong type, syntax): its message names the line
    /// and the key.
    #[error("scenario {path}: {message}")]
    Parse { path: String, message: String },
    /// A value out of its range; `line` is `None` for a default the file did not set.
    #[error("scenario {path}{}: {message}", line.map_or(" (a default)".to_string(), |l| format!(", line {l}")))]
    Value {
        path: String,
        line: Option<usize>,
        key: String,
        message: String,
    },
}

/// A scenario read and checked: the file as given, its text, and its plan.
#[derive(Debug, Clone)]
pub struct ScenarioFile {
    pub path: PathBuf,
    pub text: String,
    pub scenario: Scenario,
    pub plan: Plan,
}

impl ScenarioFile {
    /// The saved deposit the scenario starts from, resolved against the scenario's folder.
    pub fn deposit_path(&self) -> Option<PathBuf> {
        let file = self.plan.deposit_file.as_ref()?;
        let dir = self.path.parent().unwrap_or(Path::new("."));
        Some(dir.join(file))
    }
}

/// Reads and checks the scenario at `path`.
pub fn read(path: &Path) -> Result<ScenarioFile, ScenarioFileError> {
    let text = std::fs::read_to_string(path).map_err(|e| ScenarioFileError::Read {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let (scenario, plan) = parse(&text).map_err(|e| e.at(path))?;
    Ok(ScenarioFile {
        path: path.to_path_buf(),
        text,
        scenario,
        plan,
    })
}

/// A scenario from its text (the errors carry no path yet).
pub fn parse(text: &str) -> Result<(Scenario, Plan), ScenarioFileError> {
    let scenario: Scenario = toml::from_str(text).map_err(|e| ScenarioFileError::Parse {
        path: String::new(),
        message: e.to_string().trim_end().to_string(),
    })?;
    let plan = scenario.check().map_err(|e| ScenarioFileError::Value {
        path: String::new(),
        line: line_of(text, &e.key),
        key: e.key.clone(),
        message: e.to_string(),
    })?;
    Ok((scenario, plan))
}

impl ScenarioFileError {
    fn at(self, path: &Path) -> ScenarioFileError {
        let p = path.display().to_string();
        match self {
            ScenarioFileError::Read { message, .. } => ScenarioFileError::Read { path: p, message },
            ScenarioFileError::Parse { message, .. } => {
                ScenarioFileError::Parse { path: p, message }
            }
            ScenarioFileError::Value {
                line, key, message, ..
            } => ScenarioFileError::Value {
                path: p,
                line,
                key,
                message,
            },
        }
    }
}

/// The 1-based line of the dotted `key` (`section.key`) in `text`, if the file sets it.
fn line_of(text: &str, key: &str) -> Option<usize> {
    let doc = toml::de::DeTable::parse(text).ok()?;
    let mut table = doc.get_ref();
    let mut parts = key.split('.').peekable();
    while let Some(part) = parts.next() {
        let (k, v) = table.iter().find(|(k, _)| k.get_ref().as_ref() == part)?;
        if parts.peek().is_none() {
            let start = k.span().start;
            return Some(text[..start].matches('\n').count() + 1);
        }
        match v.get_ref() {
            toml::de::DeValue::Table(t) => table = t,
            _ => return None,
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = "format = \"quicksand-scenario-1\"\nname = \"t\"\n";

    /// Each bad file is refused, by name: `(text after the header, words the message must
    /// hold, the line of the offending key or None for the TOML reader's own report)`.
    #[test]
    fn bad_scenarios_are_refused_with_file_line_key_value_and_what_is_allowed() {
        let cases: &[(&str, &[&str], Option<usize>)] = &[
            // Unknown keys, at the top and in a section: the keys allowed are listed.
            (
                "colour = 1\n",
                &["unknown field `colour`", "line 3", "deposit"],
                None,
            ),
            (
                "[fluid]\nviscosity = 1.0\n",
                &["unknown field `viscosity`", "viscosity_pa_s", "line 4"],
                None,
            ),
            ("[weather]\nrain = 1\n", &["unknown field `weather`"], None),
            // An unknown choice: the choices are listed.
            (
                "[contact]\nnormal_force = \"sideways\"\n",
                &["unknown variant `sideways`", "depth", "volume", "line 4"],
                None,
            ),
            // Wrong types.
            (
                "[deposit]\ngrains = \"many\"\n",
                &["invalid type", "grains", "line 4"],
                None,
            ),
            (
                "[output]\ndepths_m = 0.6\n",
                &["invalid type", "sequence", "line 4"],
                None,
            ),
            // Syntax, and the format tag missing or wrong.
            ("[steps\n", &["line 3"], None),
            ("", &["missing field `format`"], Some(0)),
            // Values out of range, each at its line.
            (
                "[contact]\nkn_n_per_m = -5e5\n",
                &["contact.kn_n_per_m", "-500000", "above 0 N/m"],
                Some(4),
            ),
            (
                "[contact]\ndamping_normal = 1.5\n",
                &["contact.damping_normal", "[0, 1)"],
                Some(4),
            ),
            (
                "[coupling]\nporosity_floor = 1.5\n",
                &["coupling.porosity_floor", "1.5", "(0, 1)"],
                Some(4),
            ),
            (
                "[coupling]\nporosity_floor = 0.0\n",
                &["coupling.porosity_floor", "(0, 1)"],
                Some(4),
            ),
            (
                "[coupling]\ngrain_pressure = \"pressure\"\n",
                &[
                    "grain_pressure",
                    "\"pressure\"",
                    "`drag` or `gradient`",
                    "line 4",
                ],
                None,
            ),
            (
                "[steps]\ndt_dem_s = 2e-6\nsubsteps = 1\n",
                &["steps.dt_dem_s", "DEM critical step", "six contacts"],
                Some(4),
            ),
            (
                "[steps]\ndt_dem_s = 1e-6\nsubsteps = 4\n",
                &["steps.dt_dem_s", "CFL", "0.25 h / c_s"],
                Some(4),
            ),
            (
                "[steps]\nsubsteps = 0\n",
                &["steps.substeps", "at least 1"],
                Some(4),
            ),
            (
                "[deposit]\nside_x_mm = 16.0\n",
                &["deposit.side_x_mm", "16", "2 x 2h = 20 mm", "two images"],
                Some(4),
            ),
            (
                "[deposit]\nsphericity = 1.2\n",
                &["deposit.sphericity", "1.2"],
                Some(4),
            ),
            (
                "[deposit]\ndensity_kg_m3 = 900.0\n",
                &["deposit.density_kg_m3", "must sink"],
                Some(4),
            ),
            (
                "[deposit]\nd_min_mm = 3.0\n",
                &["deposit.d_min_mm"],
                Some(4),
            ),
            (
                "[fluid]\nviscosity_pa_s = -1.0\n",
                &["fluid.viscosity_pa_s", "above 0"],
                Some(4),
            ),
            (
                "[fluid]\nh_mm = 3.0\n",
                &["fluid.h_mm", "from dp to 3 dp"],
                Some(4),
            ),
            (
                "[gravity]\ng_level = 0.0\n",
                &["gravity.g_level", "from 1 to 1000"],
                Some(4),
            ),
            (
                "[gravity]\nslope_deg = 45.0\n",
                &["gravity.slope_deg", "30 degrees"],
                Some(4),
            ),
            (
                "[shaking]\nramp_up_end_s = 4.4\n",
                &[
                    "shaking.ramp_up_end_s",
                    "4.4",
                    "half periods",
                    "4.333",
                    "4.5",
                    "drifts",
                ],
                Some(4),
            ),
            (
                "[shaking]\nhold_end_s = 3.0\n",
                &[
                    "shaking.hold_end_s",
                    "at least the breakpoint before it (4.5 s)",
                ],
                Some(4),
            ),
            (
                "[output]\ndepths_m = []\n",
                &["output.depths_m", "at least one depth"],
                Some(4),
            ),
            (
                "[output]\nrecord_every_s = 1e-7\n",
                &["output.record_every_s", "one SPH step"],
                Some(4),
            ),
            (
                "[output]\nsphere_radius_mm = 24.0\n",
                &["output.sphere_radius_mm", "24", "its own image", "slabs"],
                Some(4),
            ),
            (
                "[output]\nprofile_every_s = 1e-5\n",
                &["output.profile_every_s", "one record interval"],
                Some(4),
            ),
            // Physically impossible values the fuzz run found accepted (a fluid of 1e-320
            // kg/m^3, grains of 1e308 mm), which made the printed drainage time NaN.
            (
                "[fluid]\ndensity_kg_m3 = 1e-320\n",
                &["fluid.density_kg_m3", "a liquid"],
                Some(4),
            ),
            (
                "[deposit]\nd_max_mm = 1e308\n",
                &[
                    "deposit.d_max_mm",
                    "half the periodic side",
                    "its own image",
                ],
                Some(4),
            ),
            (
                "[deposit]\ntiles = [0, 4]\n",
                &["deposit.tiles", "from 1 to 16"],
                Some(4),
            ),
            (
                "[deposit]\ntiles = [3, 3]\n",
                &["deposit.tiles", "9 copies", "divide deposit.grains = 56000"],
                Some(4),
            ),
            (
                "[deposit]\ntiles = [10, 10]\n",
                &["deposit.tiles", "column of side 4.8 mm", "its own image"],
                Some(4),
            ),
            (
                "[output]\nvtk_every_s = 1e-7\n",
                &[
                    "output.vtk_every_s",
                    "0 (no ParaView output)",
                    "one SPH step",
                ],
                Some(4),
            ),
            (
                "[output]\ncheckpoint_every_s = -1.0\n",
                &["output.checkpoint_every_s", "-1", "one SPH step"],
                Some(4),
            ),
            (
                "[output]\ncheckpoint_wall_s = nan\n",
                &[
                    "output.checkpoint_wall_s",
                    "NaN",
                    "positive number of seconds",
                ],
                Some(4),
            ),
            // Breakpoints on half periods that still drift: no ramp up, no ramp down.
            (
                "[shaking]\nramp_up_end_s = 0.0\n",
                &["shaking.ramp_up_end_s", "ramp up from 0", "drifts"],
                Some(4),
            ),
            (
                "[shaking]\nramp_down_end_s = 12.0\n",
                &["shaking.ramp_down_end_s", "ramp down", "drifts"],
                Some(4),
            ),
            // A default made invalid by another key: no line, said to be a default.
            (
                "[fluid]\ndp_mm = 5.0\nh_mm = 13.0\n",
                &["deposit.side_x_mm", "(a default)", "52 mm"],
                Some(0),
            ),
        ];
        assert!(cases.len() >= 15);
        for (body, words, line) in cases {
            let text = format!("{BASE}{body}");
            let text = if body.is_empty() { String::new() } else { text };
            let e = match parse(&text) {
                Ok(_) => panic!("{body:?} was accepted"),
                Err(e) => e.at(Path::new("s.toml")),
            };
            let msg = e.to_string();
            assert!(msg.starts_with("scenario s.toml"), "{msg}");
            for w in *words {
                assert!(msg.contains(w), "{body:?}: {msg:?} lacks {w:?}");
            }
            match (line, &e) {
                (Some(0), ScenarioFileError::Value { line, .. }) => {
                    assert_eq!(*line, None, "{msg}")
                }
                (Some(l), ScenarioFileError::Value { line, .. }) if *l > 0 => {
                    assert_eq!(*line, Some(*l), "{msg}");
                    assert!(msg.contains(&format!("line {l}")), "{msg}");
                }
                (None, ScenarioFileError::Parse { .. })
                | (Some(0), ScenarioFileError::Parse { .. }) => {}
                _ => panic!("{body:?}: unexpected {e:?}"),
            }
        }
    }

    #[test]
    fn the_normal_force_model_reaches_the_deposit_and_the_dynamic_law() {
        use crate::dem::NormalModel;
        let (_, plan) = parse(&format!("{BASE}[contact]\nnormal_force = \"volume\"\n")).unwrap();
        assert_eq!(plan.deposit.law.normal_model, NormalModel::Volume);
        assert_eq!(plan.saturation.law.normal_model, NormalModel::Volume);
        let (_, plan) = parse(BASE).unwrap();
        assert_eq!(plan.saturation.law.normal_model, NormalModel::Depth);
    }

    #[test]
    fn the_shipped_scenarios_read_and_check() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let mut names = Vec::new();
        for e in std::fs::read_dir(&dir).unwrap() {
            let path = e.unwrap().path();
            let f = read(&path).unwrap_or_else(|e| panic!("{e}"));
            // Written back with its defaults, it reads to the same scenario.
            let again: Scenario = toml::from_str(&toml::to_string(&f.scenario).unwrap()).unwrap();
            assert_eq!(again, f.scenario);
            names.push(f.plan.name);
        }
        names.sort();
        // The medium run's deposit is the paper deposit's column tiled 2 x 2: the same column.
        let column = |name: &str| {
            read(&dir.join(format!("{name}.toml")))
                .unwrap()
                .plan
                .deposit
                .column()
        };
        assert_eq!(column("medium-small-strain"), column("paper-level"));
        assert_eq!(column("paper-small-strain"), column("paper-level"));
        assert_eq!(
            names,
            [
                "medium-small-strain",
                "paper-level",
                "paper-sloping",
                "paper-small-strain",
                "quick",
                "quick-small-strain"
            ]
        );
    }
}

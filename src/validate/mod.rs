//! Validation cases: long runs that check the physics at full size and write what they saw
//! (a CSV of the run and a summary) into an output folder. The command line runs them by name
//! (`quicksand validate <case>`); adding a case is one file here and one match arm in
//! [`CASES`] / the command line's dispatch.
//!
//! Each case returns a [`Summary`]: named checks with the measured value, the allowed range and
//! whether it passed, so that the caller can print it and fail when a check fails.

pub mod consolidation;
pub mod deposit;
pub mod porous_block;
pub mod resting_deposit;
pub mod sedimentation;
pub mod static_deposit;

use std::fmt::Write as _;
use std::path::Path;

/// The cases the command line knows, with a one-line description each.
pub const CASES: &[(&str, &str)] = &[
    (
        "deposit",
        "settle 2,000 blocks (1.5-2.5 mm, sphericity 0.98) at 30 g in a 24 x 24 mm periodic \
         box; base load = weight within 0.5 %, porosity in 0.38-0.46, coordination reported",
    ),
    (
        "sedimentation",
        "paper Section 3.1: three grains settling in a 4.8 x 4.8 x 6 cm column (mu 5 Pa s); \
         one-way terminal velocities within 2 % of Stokes, histories on Eq. 28, two-way \
         deviation reported, Fig. 3 base and top pressure (1 and 0 within 10 %)",
    ),
    (
        "porous-block",
        "paper Section 3.2: fully periodic 4.8 x 4.8 x 7.2 cm simple cubic packing, body \
         force 1 m/s^2, eight viscosities 1e-4..0.04 Pa s; friction factor within 10 % of \
         Ergun",
    ),
    (
        "resting-deposit",
        "a settled deposit left to itself under the paper's normal force and under the \
         volumetric one (re-settled under it first): kinetic energy and base-load fluctuation \
         of each, mean base load = weight within 0.5 % (--from DEPOSIT.json, default: the \
         committed 2,000-block fixture)",
    ),
    (
        "consolidation",
        "Terzaghi's one-dimensional consolidation at 30 g on the committed dense 2,200-block \
         deposit: the held skeleton given 5 kPa of excess pore pressure drains through its top, \
         whole and cut to 30 and 20 mm at c_s 500 m/s (the depth of the drained boundary and \
         the conductivity fitted to the three heights: k = Ergun's within 5 %; at H' = H - \
         depth each column's base t50 and t10 within 5 % of the series with Ergun's k, the \
         whole column's profiles within 0.1 u0), and whole at 1,000 m/s (the same at H'); then \
         a load plate on the free grains at 3 Pa s: u0 within 5 % of (q - preload) / (1 + n \
         M / K_f), base t50 and t10 within 5 %, profiles within 0.1 q, the interior gauge's t90 \
         within 15 % of the series at H' with the measured k and M_oed (--from DEPOSIT.json)",
    ),
    (
        "static-deposit",
        "a settled deposit of at least 2,000 blocks under its fluid at 30 g for 0.05 s, at c_s \
         500 and 1,000 m/s: excess pore pressure (against the free surface of the fluid's mass) \
         within 2 % of sigma'_v plus 20 Pa at every depth, the same at both speeds, base load = \
         weight of fluid and grains within 0.5 %, internal forces zero, no grain drifting \
         (--from DEPOSIT.json, default: the committed 300-block fixture tiled 3 x 3)",
    ),
];

/// One check of a case.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// What is measured.
    pub name: String,
    /// The measured value.
    pub value: f64,
    /// Allowed closed range.
    pub lo: f64,
    pub hi: f64,
}

impl Check {
    /// Whether the value lies in the range.
    pub fn passed(&self) -> bool {
        self.value >= self.lo && self.value <= self.hi
    }
}

/// What a case found: checks (pass/fail) and reported figures (no pass/fail).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Summary {
    pub case: String,
    pub checks: Vec<Check>,
    pub figures: Vec<(String, f64)>,
}

impl Summary {
    /// Whether every check passed.
    pub fn passed(&self) -> bool {
        self.checks.iter().all(Check::passed)
    }

    /// Takes `other`'s checks and figures in, each name prefixed by `tag`.
    pub fn absorb(&mut self, tag: &str, other: Summary) {
        self.checks.extend(other.checks.into_iter().map(|c| Check {
            name: format!("{tag}{}", c.name),
            ..c
        }));
        self.figures.extend(
            other
                .figures
                .into_iter()
                .map(|(n, v)| (format!("{tag}{n}"), v)),
        );
    }

    /// Human-readable text, one line per check and figure.
    pub fn text(&self) -> String {
        let mut s = format!("validation case {}\n", self.case);
        for c in &self.checks {
            let _ = writeln!(
                s,
                "  [{}] {} = {} (allowed {} .. {})",
                if c.passed() { "pass" } else { "FAIL" },
                c.name,
                num(c.value),
                num(c.lo),
                num(c.hi)
            );
        }
        for (name, v) in &self.figures {
            let _ = writeln!(s, "  {name} = {}", num(*v));
        }
        let _ = writeln!(
            s,
            "  overall: {}",
            if self.passed() { "pass" } else { "FAIL" }
        );
        s
    }

    /// Writes `summary.txt` and `summary.csv` (name, value, lo, hi, passed) into `dir`.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join("summary.txt"), self.text())?;
        let mut csv = String::from("name,value,lo,hi,passed\n");
        for c in &self.checks {
            let _ = writeln!(
                csv,
                "{},{:e},{:e},{:e},{}",
                c.name,
                c.value,
                c.lo,
                c.hi,
                c.passed()
            );
        }
        for (name, v) in &self.figures {
            let _ = writeln!(csv, "{name},{v:e},,,");
        }
        std::fs::write(dir.join("summary.csv"), csv)
    }
}

/// Six significant digits, in exponent form away from 1e-3..1e6.
fn num(v: f64) -> String {
    if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
        format!("{}", (v * 1e6).round() / 1e6)
    } else {
        format!("{v:.5e}")
    }
}

/// An error of a validation run: bad input, the engine's refusal, or a file that cannot be
/// written.
#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    #[error(transparent)]
    Dem(#[from] crate::dem::DemError),
    #[error(transparent)]
    Coupling(#[from] crate::step::CouplingError),
    #[error(transparent)]
    Output(#[from] crate::io::IoError),
    #[error(transparent)]
    DepositFile(#[from] crate::io::DepositFileError),
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
}

pub(crate) fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ValidateError + '_ {
    move |source| ValidateError::Io {
        path: path.display().to_string(),
        source,
    }
}

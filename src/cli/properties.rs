//! `quicksand dynamic-properties SCENARIO`: runs a small-strain scenario (or reads a finished
//! run with `--from`) and prints `G_max` at each depth with its strain amplitude, the mean,
//! `Vs` and `f0` (`quicksand::experiment::properties`), writing `dynamic_properties.csv` in the
//! run folder.

use super::CmdResult;
use clap::Args;
use quicksand::experiment::{self, properties};
use quicksand::io::scenario;
use std::path::PathBuf;
use std::process::ExitCode;

/// Options of `quicksand dynamic-properties`.
#[derive(Debug, Clone, Args)]
pub struct PropertiesArgs {
    /// The small-strain scenario to run (its shaking must hold a constant amplitude for at
    /// least one loading period).
    #[arg(required_unless_present = "from")]
    pub scenario: Option<PathBuf>,
    /// The run folder [default: out/<scenario name>/].
    #[arg(long, conflicts_with = "from")]
    pub out: Option<PathBuf>,
    /// Fit a finished run folder instead of running (its scenario.toml says the envelope).
    #[arg(long)]
    pub from: Option<PathBuf>,
}

pub fn run(a: PropertiesArgs) -> CmdResult {
    let (file, folder) = match (a.from, a.scenario) {
        (Some(folder), _) => (scenario::read(&folder.join("scenario.toml"))?, folder),
        (None, Some(path)) => {
            let file = scenario::read(&path)?;
            let folder = a
                .out
                .unwrap_or_else(|| PathBuf::from("out").join(&file.plan.name));
            let mut watch = super::progress::Run::new();
            experiment::run(&file, &folder, &mut watch)?;
            drop(watch);
            (file, folder)
        }
        (None, None) => unreachable!("clap requires a scenario or --from"),
    };
    let p = properties::dynamic_properties(&file, &folder)?;
    println!(
        "loops fitted over {:.4} to {:.4} s model ({:.0} loading periods at {:.1} Hz model)",
        p.window.0,
        p.window.1,
        (p.window.1 - p.window.0) * p.frequency,
        p.frequency
    );
    println!(
        "{:>10} {:>10} {:>10} {:>12} {:>6}",
        "depth (m)", "G_max MPa", "damping", "strain amp", "r2"
    );
    for d in &p.depths {
        match d.fit {
            Some(f) => println!(
                "{:>10.2} {:>10.2} {:>10.3} {:>12.2e} {:>6.2}{}",
                d.depth_proto,
                f.modulus * 1e-6,
                f.damping,
                f.strain_amplitude,
                f.r2,
                if f.r2 < properties::MIN_R2 {
                    "  (noise: not averaged)"
                } else {
                    ""
                }
            ),
            None => println!("{:>10.2}  no loops in the window", d.depth_proto),
        }
    }
    println!(
        "G_max {:.2} MPa (mean), porosity {:.3}, rho_sat {:.0} kg/m^3, Vs {:.1} m/s, \
         H {:.1} mm model: f0 = Vs / 4H = {:.1} Hz model, {:.2} Hz prototype \
         (paper: 19.8 MPa, about 100 m/s, 4.38 Hz for its 5.7 m)",
        p.modulus * 1e-6,
        p.porosity,
        p.rho_sat,
        p.vs,
        p.height * 1e3,
        p.f0_model,
        p.f0_proto
    );
    println!("wrote {}", folder.join("dynamic_properties.csv").display());
    Ok(ExitCode::SUCCESS)
}

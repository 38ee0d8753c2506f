//! `quicksand amplification SCENARIO --frequencies 3,4,5,6`: the small-strain scenario run at
//! each frequency, its surface amplification beside the closed form of a damped layer
//! (`quicksand::experiment::amplification`), printed as the paper's Table 2.

use super::CmdResult;
use clap::Args;
use quicksand::experiment::amplification;
use quicksand::io::scenario;
use std::path::PathBuf;
use std::process::ExitCode;

/// Options of `quicksand amplification`.
#[derive(Debug, Clone, Args)]
pub struct AmplificationArgs {
    /// The small-strain scenario (its deposit is shared by every run).
    pub scenario: PathBuf,
    /// Frequencies (Hz, prototype), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "3,4,5,6")]
    pub frequencies: Vec<f64>,
    /// The folder of the runs and the table [default: out/<scenario name>-amplification/].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(a: AmplificationArgs) -> CmdResult {
    if let Some(f) = a.frequencies.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        return Err(format!("--frequencies: {f} Hz is not a positive frequency").into());
    }
    let file = scenario::read(&a.scenario)?;
    let folder = a
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{}-amplification", file.plan.name)));
    let mut watch = super::progress::Run::new();
    let t = amplification::amplification(&file, &a.frequencies, &folder, &mut watch)?;
    drop(watch);
    println!(
        "{:>8} {:>11} {:>14} {:>12} {:>10}",
        "f (Hz)", "peak ratio", "sine ratio", "closed form", "Vs (m/s)"
    );
    for (p, c) in t.points.iter().zip(&t.closed_form) {
        println!(
            "{:>8.2} {:>11.2} {:>14.2} {:>12.2} {:>10.1}",
            p.frequency, p.peak_ratio, p.harmonic_ratio, c, p.vs
        );
    }
    println!(
        "closed form 1 / sqrt(cos^2 k + (xi k)^2), k = omega H / Vs: Vs {:.1} m/s (mean of the \
         runs' loops), H {:.1} mm model, xi {:.3} fitted to the peak ratios; f0 = Vs / 4H = \
         {:.2} Hz prototype. Paper (Table 2, 3/4/5/6 Hz): DEM 2.03/5.68/4.10/2.37, closed form \
         2.08/6.43/4.24/1.79",
        t.vs,
        t.height * 1e3,
        t.damping,
        t.vs / (4.0 * t.height * file.plan.scale())
    );
    println!(
        "wrote {} and amplification.png",
        folder.join("amplification.csv").display()
    );
    Ok(ExitCode::SUCCESS)
}

//! `quicksand resettle`: bring a saved (dry) deposit to rest under the buoyant weight of its
//! pore fluid, optionally tiled across its periodic sides first, and write it, so that
//! saturating it later ([`Saturation::build`]) skips the re-settling. A deposit re-settled
//! already (the column that `quicksand deposit --scenario` writes beside a tiled deposit) is
//! tiled with its contacts and stays at rest: it is written without further steps.

use super::CmdResult;
use clap::Args;
use quicksand::io::deposit;
use quicksand::scenario::saturated::{Saturation, tiled};
use std::path::PathBuf;
use std::process::ExitCode;

/// Options of `quicksand resettle`.
#[derive(Debug, Clone, Args)]
pub struct ResettleArgs {
    /// The deposit file to re-settle (written by `quicksand deposit`).
    pub input: PathBuf,
    /// Where to write the re-settled deposit.
    pub output: PathBuf,
    /// Tile the deposit NX x NY times across its periodic sides first, e.g. `2x2`.
    #[arg(long, default_value = "1x1")]
    pub tile: String,
    /// DEM steps of re-settling (at the paper's fluid, 30 g, DEM step 6e-7 s, local damping
    /// 0.3) [default: 60000; 20,000 left the committed fixture creeping under its fluid].
    #[arg(long, default_value_t = 60_000)]
    pub steps: u64,
}

/// Parses `NXxNY` (each a whole number from 1 to 16).
fn parse_tile(s: &str) -> Result<(usize, usize), String> {
    let bad = || {
        format!(
            "--tile {s:?} is not allowed: give NXxNY with whole numbers from 1 to 16, e.g. 2x2 \
             (copies of the deposit along x and y)"
        )
    };
    let (a, b) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let n = |t: &str| {
        t.trim()
            .parse::<usize>()
            .ok()
            .filter(|n| (1..=16).contains(n))
            .ok_or_else(bad)
    };
    Ok((n(a)?, n(b)?))
}

pub fn run(a: ResettleArgs) -> CmdResult {
    let (nx, ny) = parse_tile(&a.tile)?;
    if a.steps == 0 {
        return Err("--steps 0 is not allowed: re-settling needs at least one DEM step".into());
    }
    let d = deposit::load(&a.input)?;
    let sat = Saturation {
        resettle_steps: a.steps,
        ..Saturation::paper()
    };
    // A deposit already re-settled this far is tiled with its contacts, at rest: nothing is
    // left to re-settle. A dry one is tiled afresh and re-settled whole.
    let d = if (nx, ny) == (1, 1) {
        d
    } else if sat.steps_done(&d) >= a.steps {
        d.tiled_at_rest(nx, ny)?
    } else {
        tiled(&d, nx, ny)?
    };
    // Fail on an unwritable output before the long run, not after it.
    if let Some(dir) = a.output.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let done = sat.steps_done(&d);
    println!(
        "re-settling {} grains for {} DEM steps under gravity {:?} m/s^2 (buoyant){}",
        d.state.len(),
        a.steps.saturating_sub(done),
        sat.buoyant_gravity(&d).to_array(),
        if done > 0 {
            format!(" ({done} already done by the file)")
        } else {
            String::new()
        }
    );
    let start = std::time::Instant::now();
    let r = sat.resettle(&d)?;
    deposit::save(&r, &a.output)?;
    println!(
        "wrote {} after {:.0} s",
        a.output.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::parse_tile;

    #[test]
    fn tile_is_parsed_or_refused_by_name() {
        assert_eq!(parse_tile("2x3"), Ok((2, 3)));
        assert_eq!(parse_tile("1X1"), Ok((1, 1)));
        for bad in ["2", "0x2", "2x17", "axb", "2x-1", ""] {
            let e = parse_tile(bad).unwrap_err();
            assert!(e.contains("--tile") && e.contains("1 to 16"), "{bad}: {e}");
        }
    }
}

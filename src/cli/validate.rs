//! `quicksand validate <case>`: one match arm per case of `quicksand::validate`.

use super::CmdResult;
use super::progress::Settling;
use quicksand::dem::deposit::Deposit;
use quicksand::validate::{self, CASES, Summary};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

pub fn run(
    case: &str,
    out: Option<PathBuf>,
    from: Option<PathBuf>,
    resume: Option<PathBuf>,
) -> CmdResult {
    let out = out.unwrap_or_else(|| Path::new("out/validate").join(case));
    let summary = match case {
        "deposit" => deposit(&out, from, resume)?,
        _ => {
            let known: Vec<String> = CASES.iter().map(|(n, d)| format!("  {n}: {d}")).collect();
            return Err(format!(
                "validation case {case:?} is not known; the cases are:\n{}",
                known.join("\n")
            )
            .into());
        }
    };
    print!("{}", summary.text());
    println!("written to {}", out.display());
    Ok(if summary.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn deposit(
    out: &Path,
    from: Option<PathBuf>,
    resume: Option<PathBuf>,
) -> Result<Summary, Box<dyn std::error::Error>> {
    use validate::deposit as case;
    if let Some(path) = from {
        let d = Deposit::load(&path)?;
        println!(
            "checking the saved deposit {} ({} grains)",
            path.display(),
            d.state.len()
        );
        let s = case::check(&d)?;
        s.write(out)?;
        return Ok(s);
    }
    let spec = case::spec();
    println!(
        "settling {} blocks in a {} x {} mm periodic box at {} g (dt {:e} s, local damping {}, \
         friction {}), until kinetic / released potential energy < {:e}",
        spec.grains,
        spec.side[0] * 1e3,
        spec.side[1] * 1e3,
        spec.g_level,
        spec.dt,
        spec.local_damping,
        spec.law.mu,
        spec.ke_ratio
    );
    let from = match resume {
        Some(p) => {
            let d = Deposit::load(&p)?;
            println!(
                "resuming from {} at step {} (t = {} s)",
                p.display(),
                d.report.steps,
                d.report.time
            );
            Some(d)
        }
        None => None,
    };
    let mut bar = Settling::new(spec.max_steps, spec.ke_ratio);
    let (s, _) = case::run(&spec, out, from.as_ref(), |p| bar.update(p))?;
    bar.finish();
    Ok(s)
}

#[cfg(test)]
mod tests {
    #[test]
    fn an_unknown_case_is_refused_with_the_list_of_cases() {
        let e = super::run("sedimentaton", None, None, None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("\"sedimentaton\" is not known") && e.contains("deposit:"),
            "{e}"
        );
    }
}

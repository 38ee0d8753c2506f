//! The pore fluid's consolidation against Terzaghi's series (`validate::consolidation`).
//! The suite runs the held skeleton's drainage on two short columns cut from the dense
//! deposit; `quicksand validate consolidation` runs three heights in full beside the load
//! plate.

use quicksand::io;
use quicksand::validate::consolidation::{self as case, boundary, drainage};

/// Two held columns of the 2,200-block deposit (cut at 20 and 25 mm), given 5 kPa of excess
/// pore pressure, drain through their tops as Terzaghi's layers with `c_v = k K_f /
/// (rho_f |g| n)`, drained at one depth below their layer heights: the conductivity fitted
/// with that depth is the Ergun linear term's within 5 %, and each column's base t50 and
/// t10 are Terzaghi's within 5 % at `H'` with the Ergun `k`. At 6 Pa s the drainage time is
/// over 20 wave transit times; each run stops once its base is below 9 % of `u0`.
#[test]
fn held_columns_drain_as_terzaghi_with_the_ergun_conductivity() {
    let d = io::deposit::load(std::path::Path::new(case::FIXTURE)).unwrap();
    let mut saturation = case::saturation(500.0);
    saturation.sph.mu = drainage::VISCOSITY;
    let plan = drainage::DrainPlan {
        stop_fraction: 0.09,
        ..drainage::DrainPlan::full()
    };
    let runs: Vec<drainage::Drainage> = [0.025, 0.020]
        .iter()
        .map(|&z| drainage::run(&boundary::column(&d, z), &saturation, &plan).unwrap())
        .collect();
    let fitted = boundary::fit_boundary(&runs).expect("two heights fix the boundary");
    let s = boundary::summary(&runs, Some(fitted));
    print!("{}", s.text());
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("drainage");
    drainage::write(&runs[0], fitted.depth, &out).unwrap();
    let mut checks = vec![s.checks[0].clone()];
    for r in &runs {
        checks.extend(drainage::time_checks(r, fitted.depth));
    }
    assert_eq!(checks.len(), 7);
    for c in &checks {
        assert!(
            c.passed(),
            "{}: {} outside {} .. {}",
            c.name,
            c.value,
            c.lo,
            c.hi
        );
    }
    // The boundary lies inside the kernel's support below the layer's top, where the
    // porosity rises to 1; a fit that put it at the top or a support below would be wrong.
    let h = runs[0].smoothing;
    assert!(
        fitted.depth > 0.2 * h && fitted.depth < 2.0 * h,
        "{}",
        fitted.depth
    );
}

/// The cut keeps whole grains below the cut and re-measures the top.
#[test]
fn a_column_keeps_the_grains_below_its_cut() {
    let d = io::deposit::load(std::path::Path::new(case::FIXTURE)).unwrap();
    let c = boundary::column(&d, 0.02);
    assert!(c.state.len() > 500 && c.state.len() < d.state.len());
    assert!(c.state.position.iter().all(|p| p.z < 0.02));
    let below = d.state.position.iter().filter(|p| p.z < 0.02).count();
    assert_eq!(below, c.state.len());
    assert!(c.report.height > 0.02 && c.report.height < 0.02 + 0.003);
    c.state.check_lengths().unwrap();
}

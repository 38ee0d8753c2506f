//! The pore fluid's consolidation against Terzaghi's series (`validate::consolidation`).
//! The suite runs the held skeleton's drainage, reduced; `quicksand validate consolidation`
//! runs it in full beside the load plate.

use quicksand::io;
use quicksand::validate::consolidation::{self as case, drainage};

/// A held 2,200-block deposit given 5 kPa of excess pore pressure drains through its top as
/// Terzaghi's layer with `c_v = k K_f / (rho_f |g| n)`: the conductivity its slowest mode
/// implies is the Ergun linear term's within 10 %, the mode's cosine shape fits within 5 % of
/// the base row, and the base's t50 is Terzaghi's within 5 % for a layer drained at that
/// mode's top. At 3 Pa s the drainage time is 31 wave transit times; the run stops at
/// T_v = 0.8.
#[test]
fn a_held_skeleton_drains_as_terzaghi_with_the_ergun_conductivity() {
    let d = io::deposit::load(std::path::Path::new(case::FIXTURE)).unwrap();
    let mut saturation = case::saturation(500.0);
    saturation.sph.mu = 3.0;
    let plan = drainage::DrainPlan {
        until_tv: 0.8,
        ..drainage::DrainPlan::full()
    };
    let r = drainage::run(&d, &saturation, &plan).unwrap();
    let s = drainage::summary(&r);
    print!("{}", s.text());
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("drainage");
    drainage::write(&r, &out).unwrap();
    assert!(s.checks.len() >= 4, "{}", s.text());
    for c in &s.checks {
        assert!(
            c.passed(),
            "{}: {} outside {} .. {}",
            c.name,
            c.value,
            c.lo,
            c.hi
        );
    }
}

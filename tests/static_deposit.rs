//! Reduced static saturated deposit (issue 5; the full case is `quicksand validate
//! static-deposit`, 2,700 blocks for 0.05 s): the committed 300-block fixture tiled 2 x 2
//! (1,200 blocks, 24 x 24 mm, the smallest periodic side the fluid's neighbour cutoff allows),
//! saturated at 30 g, fluid relaxed with the grains held for 1 ms, then grains released for
//! 4 ms. The references are the case's own: at every fluid row inside the soil the excess pore
//! pressure (against its value at release) stays within 2 % of the initial vertical effective
//! stress (buoyant weight of the grains above per unit area) plus a floor of 1 % of
//! `rho_f |g| dp`; no grain drifts by 1 % of the mean diameter; the exchange balances momentum.
//!
//! Before the fluid's continuity followed particles through the porosity field
//! (`sph::integrator` module doc) this fluid blew up about 2 ms after the start. The test is
//! ignored for its cost: the tiled fixture needs 60,000 steps of buoyant re-settling before it
//! is at rest under its fluid (a committed re-settled fixture would make it fast).

use quicksand::dem::deposit::Deposit;
use quicksand::scenario::saturated::{Saturation, tiled};
use quicksand::validate::static_deposit::{StaticRun, run, table};
use std::path::Path;

#[test]
#[ignore = "about 6 minutes (60,000 re-settling steps of 1,200 blocks): cargo test --release --test static_deposit -- --ignored"]
fn a_reduced_saturated_deposit_stays_at_rest() {
    let fixture = Deposit::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/fixtures/deposit_300_12mm.json"
    )))
    .unwrap();
    let d = tiled(&fixture, 2, 2).unwrap();
    let mut sat = Saturation::paper();
    // The buoyant re-settling of the tiled fixture: after 20,000 steps the released grains
    // still sped up (2e-4 to 5e-4 m/s over the first millisecond, and the full case's excess
    // pressure grew past its allowance within 10 ms); after 60,000 they stayed at 5e-5 m/s.
    sat.resettle_steps = 60_000;
    let plan = StaticRun {
        relax: 0.001,
        duration: 0.004,
        every: 50,
        floor_fraction: 0.01,
    };
    let r = run(&d, &sat, &plan, &mut |_| {}).unwrap();
    print!("{}", table(&r));
    assert_eq!(r.grains, 1200);
    assert!(r.rows.len() >= 3, "rows inside the soil: {}", r.rows.len());
    for row in &r.rows {
        assert!(
            row.max_excess <= row.allowed,
            "z {} mm: excess {} Pa above {} Pa",
            row.z * 1e3,
            row.max_excess,
            row.allowed
        );
    }
    assert!(
        r.max_drift < 0.01 * r.mean_diameter,
        "drift {} m",
        r.max_drift
    );
    assert!(r.max_imbalance < 1e-12, "{}", r.max_imbalance);
}

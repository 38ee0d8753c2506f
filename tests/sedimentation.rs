//! Paper Section 3.1 (Figs. 2-3), reduced for the suite: the one-way checks at full fidelity
//! (histories against Eq. 28 with the corrected time constant, terminal velocities against
//! Stokes), the two-way runs short (momentum exchange balanced at every step). The full case,
//! with the Fig. 3 pressure measurement, is `quicksand validate sedimentation` and the ignored
//! test below.

use quicksand::scenario::sedimentation::Sedimentation;
use quicksand::validate::sedimentation::{SedimentationRun, history_bound, run, table, write};
use std::path::PathBuf;

fn out(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

#[test]
fn one_way_grains_settle_at_stokes_velocity_along_eq28() {
    let case = Sedimentation::paper();
    let r = run(&case, &SedimentationRun::reduced()).unwrap();
    println!("{}", table(&r));
    write(&r, &out("sedimentation-reduced")).unwrap();
    // The history run's SPH step: the validation picks the largest whole number of DEM steps
    // within a tenth of the smallest time constant.
    let tau_min = case.time_constant(0);
    let dt = (0.1 * tau_min / case.dt_dem).floor() * case.dt_dem;
    for (k, g) in r.grains.iter().enumerate() {
        // Stokes within 2 %; at n = 1 and Re < 2e-4 the drag law differs
        // from Stokes by the Schiller-Naumann term, under 0.05 %.
        let dev = g.one_way / g.stokes - 1.0;
        assert!(
            dev.abs() < 0.02,
            "r {}: one-way {:.3} %",
            g.radius,
            100.0 * dev
        );
        // The drag is held over each SPH step, so the history is explicit Euler with
        // x = dt / tau (largest distance from Eq. 28 about x / (2e) of v_t); add the drag law's
        // and the fluid's shares (`history_bound`).
        let bound = history_bound(dt / case.time_constant(k), dev, g.history_fluid);
        assert!(
            g.history_error < bound,
            "r {}: history {:.3} % above the bound {:.3} %",
            g.radius,
            100.0 * g.history_error,
            100.0 * bound
        );
    }
    assert!(r.max_imbalance < 1e-12, "{:e}", r.max_imbalance);
}

#[test]
#[ignore = "full Section 3.1 case, several minutes: cargo test --release -- --ignored"]
fn full_sedimentation_reproduces_fig2_and_fig3() {
    let case = Sedimentation::paper();
    let r = run(&case, &SedimentationRun::full()).unwrap();
    println!("{}", table(&r));
    write(&r, &out("sedimentation-full")).unwrap();
    for g in &r.grains {
        assert!((g.one_way / g.stokes - 1.0).abs() < 0.02);
    }
    assert!(r.max_imbalance < 1e-12);
    // Fig. 3 of the paper's three grains is reported, not asserted: their signal (0.028 Pa)
    // is a third of the top row's wander (about 0.07 Pa over 0.1 s). The larger-signal case
    // (64 grains, 0.48 Pa) is asserted: 1 at the base and 0 at the top within 10 % (window
    // means; the base row swings through 1.9 at 0.06 s, module doc of the validation).
    let c = r.cloud.as_ref().expect("the full run includes the cloud");
    assert!((c.base - 1.0).abs() < 0.1, "cloud base {}", c.base);
    assert!(c.top.abs() < 0.1, "cloud top {}", c.top);
    assert!(c.max_imbalance < 1e-12);
}

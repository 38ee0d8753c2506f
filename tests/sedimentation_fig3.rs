//! Paper Fig. 3 on the larger-signal cloud ([`Sedimentation::cloud`], 64 grains of 0.75 mm,
//! 0.48 Pa of buoyant weight over the section), reduced for the suite: 5 ms of damped start and
//! three acoustic periods of two-way settling instead of the validation's 10 ms and 0.1 s (`quicksand validate sedimentation`,
//! and the ignored full test of `tests/sedimentation.rs`).
//!
//! Releasing the grains is a step load on the column: their drag reaches the fluid at once,
//! and the column rings in its slowest acoustic mode, a quarter wave between the closed base
//! and the free surface of period `4 depth / c_s` (4.8 ms), about the new equilibrium. The
//! references are closed forms: the equilibrium excess pressure at the base is the grains'
//! buoyant weight over the section (1 in the normalisation of [`fig3`]), at the top row, above
//! the grains, none; the ringing's period is the quarter wave's. So the means over whole
//! periods ([`fig3`] averages over them) must be 1 and 0, the one-period means must hold still
//! where the per-step values swing, and the per-step values, read at single instants as a
//! measurement blind to the ringing would, must lie far from 1 (the control: what such a
//! measurement saw as a slow swing of the base between 0.1 and 1.9).

use quicksand::scenario::sedimentation::Sedimentation;
use quicksand::validate::sedimentation::{SedimentationRun, fig3};

#[test]
fn fig3_base_pressure_rings_at_the_column_period_about_the_buoyant_weight() {
    let case = Sedimentation::cloud(4);
    let period = case.acoustic_period();
    // Three periods; the window is the last two (the first holds the release's transient).
    // The damped start is half the validation's: its residual motion (about 8e-6 m/s after
    // 5 ms) is the same in the free and the held run, whose difference Fig. 3 is.
    let plan = SedimentationRun {
        start: 0.005,
        two_way: 3.0 * period,
        window_from: 0.3,
        ..SedimentationRun::reduced()
    };
    let c = fig3(&case, &plan).unwrap();
    let ng = case.grains.len();
    let window: Vec<&Vec<f64>> = c
        .series
        .iter()
        .filter(|r| r[0] >= c.window.0 - 1e-12)
        .collect();
    // The per-step base value's largest distance from the equilibrium over the window, and
    // the one-period means' (each over the period that ends at its step).
    let far = |col: usize| {
        window
            .iter()
            .map(|r| (r[col] - 1.0).abs())
            .fold(0.0, f64::max)
    };
    let (step_far, mean_far) = (far(ng + 1), far(ng + 3));
    println!(
        "Fig. 3 cloud ({ng} grains, {:.3} Pa), window {:.4}-{:.4} s ({:.0} periods of {:.1} ms): \
         base {:.3}, top {:.3}; per-step spread {:.3} (farthest from 1: {step_far:.3}), \
         one-period means' spread {:.3} (farthest from 1: {mean_far:.3}); imbalance {:.1e}",
        c.signal,
        c.window.0,
        c.window.1,
        window.len() as f64 * (c.series[1][0] - c.series[0][0]) / period,
        period * 1e3,
        c.base,
        c.top,
        c.base_noise,
        c.base_period_spread,
        c.max_imbalance
    );
    assert!((c.base - 1.0).abs() < 0.1, "base {}", c.base);
    assert!(c.top.abs() < 0.1, "top {}", c.top);
    assert!(
        c.base_period_spread < 0.25 * c.base_noise,
        "the one-period means swing ({}) with the per-step values ({}): the ringing is not at \
         4 depth / c_s",
        c.base_period_spread,
        c.base_noise
    );
    assert!(
        step_far > 0.5,
        "the control: the per-step base values stay within {step_far} of 1, no ringing to \
         average out"
    );
    assert!(c.max_imbalance < 1e-12, "{:e}", c.max_imbalance);
}

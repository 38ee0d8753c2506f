//! Reduced static saturated deposit (the full case is `quicksand validate
//! static-deposit`, 2,700 blocks for 0.05 s): the committed 300-block fixture tiled 2 x 2
//! (1,200 blocks, 24 x 24 mm, the smallest periodic side the fluid's neighbour cutoff allows)
//! and re-settled under its fluid's buoyancy, saturated at 30 g, fluid relaxed with the grains
//! held for 1 ms, then grains released for 4 ms. The references are the case's own: at every
//! fluid row inside the soil the excess pore pressure (against the hydrostatic pressure below
//! the free surface of the fluid's mass, not the pressure at release) stays within 2 % of the
//! initial vertical effective stress (buoyant weight of the grains above per unit area) plus
//! 20 Pa; the base carries the weight of fluid and grains within 0.5 %; the fluid's internal
//! forces sum to zero; no grain drifts by 1 % of the mean diameter; the exchange balances
//! momentum.
//!
//! The re-settling (60,000 DEM steps under `g (1 - rho_f / rho_s)`, about 6 minutes) is
//! committed as `fixtures/deposit_1200_resettled.json`, written by
//! `quicksand resettle fixtures/deposit_300_12mm.json fixtures/deposit_1200_resettled.json
//! --tile 2x2 --steps 60000`; the test checks that the file records exactly that re-settling,
//! so `Saturation::build` does not repeat it. After 20,000 steps the released grains still
//! sped up (2e-4 to 5e-4 m/s over the first millisecond, and the full case's excess pressure
//! grew past its allowance within 10 ms); after 60,000 they stay at about 5e-5 m/s. Before the
//! fluid's continuity followed particles through the porosity field (`sph::integrator` module
//! doc) this fluid blew up about 2 ms after the start.

use quicksand::coupling::exchange::Buoyancy;
use quicksand::io;
use quicksand::scenario::deposit::{Deposit, Resettled};
use quicksand::scenario::saturated::{Saturation, tiled};
use quicksand::step::GrainMotion;
use quicksand::validate::static_deposit::{StaticRun, run, table};
use std::path::Path;

/// The committed deposit `name`, checked to be the 300-block fixture tiled `n x n` (the same
/// spec, box, grain ids and shapes; the re-settling moved the grains).
fn tiled_fixture(name: &str, n: usize) -> Deposit {
    let path = |name: &str| format!("{}/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    let d = io::deposit::load(Path::new(&path(name))).unwrap();
    let source = tiled(
        &io::deposit::load(Path::new(&path("deposit_300_12mm.json"))).unwrap(),
        n,
        n,
    )
    .unwrap();
    assert_eq!(d.spec, source.spec);
    assert_eq!(d.domain, source.domain);
    assert_eq!(d.state.id, source.state.id);
    assert_eq!(d.state.shape, source.state.shape);
    d
}

#[test]
fn a_reduced_saturated_deposit_stays_at_rest() {
    let d = tiled_fixture("deposit_1200_resettled.json", 2);
    let mut sat = Saturation::paper();
    sat.resettle_steps = 60_000;
    assert_eq!(
        d.resettled,
        Some(Resettled {
            steps: 60_000,
            gravity: sat.buoyant_gravity(&d).to_array(),
            damping: sat.resettle_damping,
        })
    );
    assert_eq!(sat.resettle(&d).unwrap(), d, "nothing left to re-settle");
    let plan = StaticRun {
        relax: 0.001,
        duration: 0.004,
        every: 50,
        floor: quicksand::validate::static_deposit::FLOOR,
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
    // The base carries fluid and grains: the fluid's container (its dummies and the
    // background's exact gradient) plus the grains' base contacts.
    assert!(
        (r.base_load - 1.0).abs() < 0.005,
        "base load / weight {}",
        r.base_load
    );
    assert!(r.max_internal < 1e-12, "internal forces {}", r.max_internal);
}

/// The full validation's input (`quicksand validate static-deposit`): the 300-block fixture
/// tiled 3 x 3 and re-settled as the validation's saturation would do it, so that it does not
/// repeat the 30 minutes of re-settling.
#[test]
fn the_validation_deposit_is_the_fixture_tiled_and_resettled() {
    let d = tiled_fixture("deposit_2700_resettled.json", 3);
    let mut sat = Saturation::paper();
    sat.resettle_steps = 60_000;
    assert_eq!(sat.steps_done(&d), 60_000);
    assert!(d.state.velocity.iter().all(|v| v.length() == 0.0));
}

/// The largest fluid speed (m/s) in each 5 ms block of a held-grain run of the reduced
/// deposit after 10 ms (the start's transient), with or without the hydrostatic split, with
/// the buoyancy weights `buoyancy`.
fn held_block_maxima(background: bool, buoyancy: Buoyancy, blocks: usize) -> Vec<f64> {
    let d = tiled_fixture("deposit_1200_resettled.json", 2);
    let mut sat = Saturation::paper();
    sat.resettle_steps = 60_000;
    sat.hydrostatic_background = background;
    sat.buoyancy = buoyancy;
    let (mut sim, _) = sat.build(&d, GrainMotion::Held).unwrap();
    let steps = |t: f64| (t / sim.dt()).round() as usize;
    let (skip, block) = (steps(0.010), steps(0.005));
    let mut maxima = vec![0.0f64; blocks];
    for k in 0..skip + block * blocks {
        sim.step().unwrap();
        if k >= skip {
            let b = (k - skip) / block;
            maxima[b] = maxima[b].max(sim.fluid().max_speed());
        }
    }
    maxima
}

#[test]
fn the_held_deposit_pore_fluid_does_not_speed_up() {
    // With the grains held the exact solution is a fluid at rest, and nothing feeds it: so
    // the fluid's largest speed must not grow from block to block over 40 ms. Without the
    // hydrostatic split of the pair sums (`sph::background` module doc) it grows at about
    // 65 /s (1.2e-6 s steps; about 70 /s at 0.6e-6, so not a time-step effect), and the full
    // validation's grains then drifted: that run is the control that shows this check can
    // fail. It also shows the mechanism: with the buoyancy weighted as Eq. 10, which removes
    // the grain-scale imbalance of Eq. 26's weights, the growth starts from a level 1e5 lower
    // but at the same rate (with Eq. 26's weights, measured once: 8.0e-5 to 2.0e-3 m/s over
    // these blocks; `docs/decisions/0004`).
    let show = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.2e}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let with = held_block_maxima(true, Buoyancy::Porosity, 6);
    let without = held_block_maxima(false, Buoyancy::Porosity, 6);
    println!(
        "largest fluid speed per 5 ms block from 10 ms (m/s): with the split {}; without {}",
        show(&with),
        show(&without)
    );
    let early = with[0].max(with[1]);
    assert!(
        with[4..].iter().all(|&v| v < early),
        "with the split the fluid speeds up: {}",
        show(&with)
    );
    let lowest = without.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        without[5] > 2.0 * lowest,
        "the control without the split did not grow: {}",
        show(&without)
    );
}

/// The dense 2,200-block deposit (`fixtures/deposit_dense_2200.json`, porosity 0.40, 20 mm
/// periodic side), freed under its fluid for 6 ms after 2 ms held: with Eq. 25 as printed
/// (`GrainPressure::Drag`, the grains feel the excess pore pressure only through `F_D / n`)
/// a box-scale flow of the pore fluid grows and drags the grains along (largest grain speed
/// about tenfold from 2.4 to 6 ms, 10 times in 3.6 ms on to 18 ms, when its excess pressure
/// passes the allowance); with the pressure's push on the grains
/// (`GrainPressure::Gradient`, the adjoint of Eq. 10, `coupling::exchange` module doc) the
/// release's start-up motion decays and the deposit passes the static checks.
#[test]
fn a_dense_deposit_rests_under_its_fluid_when_the_grains_feel_the_pressure() {
    use quicksand::coupling::exchange::GrainPressure;
    let path = format!(
        "{}/fixtures/deposit_dense_2200.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let d = io::deposit::load(Path::new(&path)).unwrap();
    let plan = StaticRun {
        relax: 0.002,
        duration: 0.006,
        every: 50,
        floor: quicksand::validate::static_deposit::FLOOR,
    };
    let growth = |grain_pressure| {
        let mut sat = Saturation {
            resettle_steps: 60_000,
            grain_pressure,
            ..Saturation::paper()
        };
        // The 20 mm side leaves no room for the neighbour lists' skin.
        sat.sph.skin = 0.0;
        let mut speeds = Vec::new();
        let r = run(&d, &sat, &plan, &mut |p| speeds.push(p.grain_speed)).unwrap();
        println!("{grain_pressure:?}: largest grain speeds every 1.2 ms {speeds:?}");
        print!("{}", table(&r));
        assert_eq!(speeds.len(), 5, "records at 1.2 ms intervals");
        (speeds[3].max(speeds[4]) / speeds[0].max(speeds[1]), r)
    };
    let (paper, _) = growth(GrainPressure::Drag);
    assert!(
        paper > 5.0,
        "the control's largest grain speed grew {paper} times"
    );
    let (pushed, r) = growth(GrainPressure::Gradient);
    assert!(pushed < 1.0, "with the push it grew {pushed} times");
    assert!(r.passes(), "{}", table(&r));
}

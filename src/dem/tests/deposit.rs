//! Deposit preparation on a small box: the base carries the weight, and a saved deposit loads
//! back to the same system.

use super::*;
use crate::dem::deposit::{Deposit, DepositSpec};
use crate::geometry::Gradation;

pub(super) fn small_spec(grains: usize, side: f64) -> DepositSpec {
    DepositSpec {
        side: [side, side],
        grains,
        gradation: Gradation::uniform(1.5e-3, 2.5e-3).unwrap(),
        sphericity: 0.98,
        density: 2650.0,
        seed: 2026,
        g_level: 30.0,
        law: ContactLaw::table1(),
        // PFC's customary 0.7 leaves a small box still rearranging at 0.08 s; 0.3 with a strict
        // energy criterion settles it at about 0.065 s.
        local_damping: 0.3,
        ke_ratio: 1e-8,
        dt: 4e-7,
        max_steps: 600_000,
    }
}

#[test]
fn loose_lattice_has_no_overlaps_and_a_deposit_round_trips_through_json() {
    let spec = small_spec(40, 0.0095);
    let mut sys = spec.initial_system().unwrap();
    sys.steps(1);
    assert_eq!(
        sys.contacts().count(),
        0,
        "the loose placement must not overlap"
    );
    assert_eq!(sys.wall_forces()[0], DVec3::ZERO);
    let report = crate::dem::deposit::measure(&sys, 1, f64::MAX);
    let d = Deposit {
        spec: spec.clone(),
        domain: sys.config().domain,
        library: sys.library().clone(),
        state: sys.state().clone(),
        report,
    };
    let back = Deposit::from_json(&d.to_json().unwrap()).unwrap();
    assert_eq!(back, d);
    let e = Deposit::from_json("{}").unwrap_err().to_string();
    assert!(e.contains("missing field"), "{e}");
}

#[test]
#[ignore = "a deposit settling run: 163,000 steps of 40 blocks, about 25 s in release"]
fn small_deposit_settles_onto_its_base_and_round_trips() {
    let spec = small_spec(40, 0.0095);
    let t = std::time::Instant::now();
    let d = spec.prepare().unwrap();
    let r = d.report;
    eprintln!(
        "small deposit ({} grains, {:.1} s): {r:?}",
        spec.grains,
        t.elapsed().as_secs_f64()
    );
    assert!(r.ke_ratio < spec.ke_ratio, "not settled: {r:?}");
    assert!(
        (r.base_load_ratio - 1.0).abs() < 0.005,
        "base carries {}",
        r.base_load_ratio
    );
    assert!(r.coordination > 2.0, "{r:?}");
    let text = d.to_json().unwrap();
    let back = Deposit::from_json(&text).unwrap();
    assert_eq!(back, d);
    let mut cfg = DemConfig::new(d.domain, spec.dt);
    cfg.gravity = DVec3::new(0.0, 0.0, -9.81 * spec.g_level);
    let base = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed).unwrap();
    let mut sys = back.system(cfg, vec![base]).unwrap();
    sys.steps(200);
    let w: f64 = sys.state().mass.iter().sum::<f64>() * 9.81 * spec.g_level;
    let load = -sys.wall_forces()[0].z / w;
    eprintln!("reloaded: base load / weight after 200 steps {load:.4}");
    assert!((load - 1.0).abs() < 0.05, "{load}");
    assert!(Deposit::from_json("{}").is_err());
}

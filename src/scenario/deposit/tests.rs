//! Deposit preparation on a small box (the loose lattice, settling, resuming, tiling): the
//! base carries the weight, and a saved deposit loads back to the same system.

use super::{Deposit, DepositSpec, measure};
use crate::dem::{DemConfig, DemSystem, Wall, WallMotion};
use crate::io::deposit::{from_json, load, to_json};
use glam::DVec3;

/// A deposit of `grains` blocks in a periodic square box of side `side` (m), settled at 30 g.
pub(crate) fn small_spec(grains: usize, side: f64) -> DepositSpec {
    DepositSpec {
        side: [side, side],
        grains,
        // PFC's customary 0.7 leaves a small box still rearranging at 0.08 s; the paper
        // spec's 0.3 with a strict energy criterion settles it at about 0.065 s.
        dt: 4e-7,
        max_steps: 600_000,
        ..DepositSpec::paper()
    }
}

/// The committed settled 300-block fixture, with a system config at its g-level and its base
/// wall.
fn fixture_300() -> (Deposit, DemConfig, Vec<Wall>) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/fixtures/deposit_300_12mm.json"
    );
    let d = load(std::path::Path::new(path)).unwrap();
    let mut cfg = DemConfig::new(d.domain, d.spec.dt);
    cfg.gravity = DVec3::new(0.0, 0.0, -9.81 * d.spec.g_level);
    let base = vec![Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed).unwrap()];
    (d, cfg, base)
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
    let report = measure(&sys, 1, f64::MAX);
    let d = Deposit {
        spec: spec.clone(),
        domain: sys.config().domain,
        library: sys.library().clone(),
        state: sys.state().clone(),
        report,
        contacts: Default::default(),
        resettled: None,
    };
    let back = from_json(&to_json(&d).unwrap()).unwrap();
    assert_eq!(back, d);
    let e = from_json("{}").unwrap_err().to_string();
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
    let text = to_json(&d).unwrap();
    let back = from_json(&text).unwrap();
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
    assert!(from_json("{}").is_err());
}

#[test]
fn a_tiled_deposit_repeats_every_contact_of_the_periodic_one() {
    // The committed settled fixture: contacts cross its periodic faces.
    let (d, cfg, walls) = fixture_300();
    let base = || walls.clone();
    // Both without contact history (tiles do not carry it).
    let mut one = DemSystem::from_state(cfg, d.library.clone(), d.state.clone(), base()).unwrap();
    let (domain, state) = d.tiled(2, 3).unwrap();
    assert_eq!(domain.lengths().x, 2.0 * d.domain.lengths().x);
    assert_eq!(domain.lengths().y, 3.0 * d.domain.lengths().y);
    let mut cfg6 = cfg;
    cfg6.domain = domain;
    let mut six = DemSystem::from_state(cfg6, d.library.clone(), state, base()).unwrap();
    one.steps(1);
    six.steps(1);
    let n1 = one.contacts().count();
    let crossing = one
        .contacts()
        .filter(|c| {
            let dx = one.state().position[c.b] - one.state().position[c.a];
            dx.x.abs() > 0.5 * d.domain.lengths().x || dx.y.abs() > 0.5 * d.domain.lengths().y
        })
        .count();
    assert!(crossing > 0, "some contacts cross the periodic faces");
    assert_eq!(six.contacts().count(), 6 * n1);
    // Each tile's grains feel the forces of the original's: a pair across a face of the small
    // box is the same pair between neighbouring tiles, up to the rounding of the shifted
    // positions (1 ulp of the box side) and the order of the sums.
    let n = d.state.len();
    for t in 0..6 {
        for k in 0..n {
            let (a, b) = (one.state().force[k], six.state().force[t * n + k]);
            let scale = one.state().mass[k] * 9.81 * d.spec.g_level;
            assert!(
                (a - b).length() <= 1e-7 * scale,
                "tile {t}, grain {k}: {a} vs {b}"
            );
        }
    }
    let load1 = one.wall_forces()[0].z;
    let load6 = six.wall_forces()[0].z;
    assert!((load6 / load1 - 6.0).abs() < 1e-9, "{load6} vs 6 x {load1}");
    assert!(d.tiled(0, 1).is_err());
    assert!(d.tiled_contacts(1, 0).is_err());

    // With the saved contact history: the shear springs are loaded in every tile as in the
    // original, so the forces agree again (the history makes them differ from the runs above).
    assert!(
        !d.contacts.pairs.is_empty(),
        "the fixture keeps its history"
    );
    let saved = d.tiled_contacts(2, 3).unwrap();
    assert_eq!(saved.pairs.len(), 6 * d.contacts.pairs.len());
    assert_eq!(saved.walls.len(), 6 * d.contacts.walls.len());
    let mut one_h = d.system(cfg, base()).unwrap();
    let (_, state) = d.tiled(2, 3).unwrap();
    let mut six_h = DemSystem::from_state(cfg6, d.library.clone(), state, base()).unwrap();
    six_h.restore_contacts(&saved).unwrap();
    one_h.steps(1);
    six_h.steps(1);
    let mut differs = 0.0f64;
    for t in 0..6 {
        for k in 0..n {
            let (a, b) = (one_h.state().force[k], six_h.state().force[t * n + k]);
            let scale = one_h.state().mass[k] * 9.81 * d.spec.g_level;
            assert!(
                (a - b).length() <= 1e-7 * scale,
                "with history, tile {t}, grain {k}: {a} vs {b}"
            );
            if t == 0 {
                differs = differs.max((a - one.state().force[k]).length() / scale);
            }
        }
    }
    assert!(differs > 1e-3, "the history must matter: {differs}");
    // The saved history itself round-trips: stepping the tiled system keeps every contact's
    // spring (the original's keys map one to one).
    let one_saved = one_h.saved_contacts();
    let six_saved = six_h.saved_contacts();
    assert_eq!(six_saved.pairs.len(), 6 * one_saved.pairs.len());
}

#[test]
fn a_settling_run_resumes_from_its_checkpoint() {
    let spec = DepositSpec {
        max_steps: 2000,
        ..small_spec(12, 0.0095)
    };
    let mut checkpoint = None;
    let straight = spec
        .prepare_with(|p| {
            if p.steps == 1000 {
                checkpoint = Some(spec.snapshot(p.system, p.ke_ratio));
            }
        })
        .unwrap();
    let checkpoint = checkpoint.unwrap();
    assert_eq!(checkpoint.report.steps, 1000);
    let resumed = spec.resume_with(&checkpoint, |_| {}).unwrap();
    assert_eq!(resumed.report.steps, 2000);
    assert!((resumed.report.time - 2000.0 * spec.dt).abs() < 1e-15);
    // Grains in free fall (no contacts yet): the resumed run follows the straight one.
    for k in 0..12 {
        let (a, b) = (straight.state.position[k], resumed.state.position[k]);
        assert!((a - b).length() < 1e-12, "grain {k}: {a} vs {b}");
    }
    let other = DepositSpec {
        seed: 1,
        ..spec.clone()
    };
    assert!(other.resume_with(&checkpoint, |_| {}).is_err());
}

#[test]
fn a_deposit_saved_with_its_contact_history_reloads_in_equilibrium() {
    let (d, cfg, walls) = fixture_300();
    let base = || walls.clone();
    let mut sys = d.system(cfg, base()).unwrap();
    sys.steps(200);
    let saved = Deposit {
        state: sys.state().clone(),
        contacts: sys.saved_contacts(),
        ..d.clone()
    };
    assert!(!saved.contacts.pairs.is_empty() && !saved.contacts.walls.is_empty());
    let back = from_json(&to_json(&saved).unwrap()).unwrap();
    assert_eq!(back, saved);
    let mut with = back.system(cfg, base()).unwrap();
    let without = Deposit {
        contacts: Default::default(),
        ..back.clone()
    };
    let mut without = without.system(cfg, base()).unwrap();
    let mut go_on = sys.clone();
    go_on.step();
    with.step();
    without.step();
    // Restored history: the forces of the run that never stopped, but for the normal
    // dashpots, which the restarted run's first evaluation sees with the full-step velocities
    // where the running one used the half-step ones (velocity Verlet); fresh history: the
    // shear springs are gone.
    let (mut dev_with, mut dev_without) = (0.0f64, 0.0f64);
    for k in 0..d.state.len() {
        let f = go_on.state().force[k];
        dev_with = dev_with.max((with.state().force[k] - f).length());
        dev_without = dev_without.max((without.state().force[k] - f).length());
    }
    let w_min = d.state.mass.iter().cloned().fold(f64::MAX, f64::min) * 9.81 * d.spec.g_level;
    eprintln!(
        "largest force deviation after a reload: {dev_with:e} N with history, {dev_without:e} N \
         without (smallest weight {w_min:e} N)"
    );
    assert!(dev_with < 0.02 * w_min, "restored: {dev_with:e} N");
    assert!(
        dev_with < 0.01 * dev_without,
        "{dev_with:e} vs {dev_without:e} N"
    );
    let lw = with.wall_forces()[0].z / go_on.wall_forces()[0].z;
    let lwo = without.wall_forces()[0].z / go_on.wall_forces()[0].z;
    eprintln!("base force over the running one's: {lw} with history, {lwo} without");
    assert!((lw - 1.0).abs() < 1e-3, "{lw}");
    // Restoring after the first step is refused; so is a wall the system lacks.
    assert!(with.restore_contacts(&saved.contacts).is_err());
    assert!(back.system(cfg, vec![]).is_err());
}

#[test]
fn a_tiled_spec_settles_its_column_and_repeats_it() {
    // Two columns of 12 blocks side by side. A loose rest criterion ends the settling at the
    // second check, so that the test runs in a moment; the tiling does not depend on it.
    let spec = DepositSpec {
        side: [0.019, 0.0095],
        tiles: [2, 1],
        ke_ratio: 10.0,
        max_steps: 2 * super::CHECK_EVERY,
        ..small_spec(24, 0.0095)
    };
    spec.validate().unwrap();
    let column = spec.column();
    assert_eq!(
        (column.side, column.grains, column.tiles),
        ([0.0095, 0.0095], 12, [1, 1])
    );
    let c = column.prepare().unwrap();
    assert!(c.report.ke_ratio < spec.ke_ratio);
    let d = spec.prepare().unwrap();
    assert_eq!(d.spec, spec);
    assert_eq!(d.state.len(), 24);
    // Tile 0 is the column settled alone; tile 1 the same grains one column side along x.
    let shift = DVec3::new(0.0095, 0.0, 0.0);
    for k in 0..12 {
        assert_eq!(d.state.position[k], c.state.position[k]);
        assert_eq!(d.state.position[12 + k], c.state.position[k] + shift);
        assert_eq!(d.state.velocity[12 + k], c.state.velocity[k]);
    }
    assert_eq!(d.contacts.pairs.len(), 2 * c.contacts.pairs.len());
    assert_eq!(d.report, c.report);
    // A column that does not settle is returned as it is, to be resumed under its own spec.
    let strict = DepositSpec {
        ke_ratio: 1e-300,
        ..spec.clone()
    };
    let u = strict.prepare().unwrap();
    assert_eq!(u.spec, strict.column());
    assert_eq!(u.state.len(), 12);
    // Tiles that do not divide the grains are refused.
    let e = DepositSpec { grains: 25, ..spec }.validate().unwrap_err();
    assert!(e.to_string().contains("tiles"), "{e}");
}

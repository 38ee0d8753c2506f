//! Contact history survives broad-phase rebuilds and periodic wraps; rolling resistance of a
//! sphere.

use super::*;
use crate::geometry::testing::cuboid;

/// A loaded pair (pressed together along x, sheared along y and z by opposite external forces)
/// drifting at 1 m/s along `drift`, for 4000 steps. Returns the system.
fn loaded_pair(domain: Domain, start: DVec3, drift: DVec3, skin: f64, blocks: bool) -> DemSystem {
    let mut lib = ShapeLibrary::new();
    let (s, half) = if blocks {
        (lib.add_block(cuboid(DVec3::splat(0.8e-3))).unwrap(), 0.8e-3)
    } else {
        (lib.add_sphere(0.8e-3).unwrap(), 0.8e-3)
    };
    let mut cfg = DemConfig::new(domain, 1e-7);
    cfg.skin = Some(skin);
    cfg.law = ContactLaw {
        beta_n: 0.3,
        beta_s: 0.1,
        ..ContactLaw::table1()
    };
    let g = |id, dx: f64| GrainInit {
        velocity: drift,
        ..GrainInit::at_rest(id, s, start + DVec3::new(dx, 0.0, 0.0), 2650.0)
    };
    let grains = [g(0, -half + 5e-8), g(1, half - 5e-8)];
    let mut sys = DemSystem::new(cfg, lib, &grains, vec![]).unwrap();
    let (n, t) = (0.05, DVec3::new(0.0, 0.012, -0.007));
    sys.external_force_mut()[0] = DVec3::new(n, 0.0, 0.0) - t;
    sys.external_force_mut()[1] = DVec3::new(-n, 0.0, 0.0) + t;
    sys.steps(4000);
    sys
}

fn contact_force(sys: &DemSystem) -> DVec3 {
    let c: Vec<_> = sys.contacts().collect();
    assert_eq!(c.len(), 1, "the pair must stay in contact");
    c[0].force
}

#[test]
fn history_is_identical_with_and_without_rebuilds() {
    let open = open_box(0.05);
    for blocks in [false, true] {
        let drift = DVec3::new(0.0, 1.0, 0.0);
        // Skin 2 um: a rebuild every 10 steps or so; skin 4 mm: none after the first.
        let many = loaded_pair(open, DVec3::ZERO, drift, 2e-6, blocks);
        let none = loaded_pair(open, DVec3::ZERO, drift, 4e-3, blocks);
        let (rm, rn) = (many.rebuilds(), none.rebuilds());
        assert!(rm > 300 && rn == 1, "rebuilds {rm} and {rn}");
        let (f1, f2) = (contact_force(&many), contact_force(&none));
        eprintln!(
            "blocks {blocks}: force {f1:?} after {} rebuilds",
            many.rebuilds()
        );
        assert!(f1.y.abs() > 1e-3, "shear must be loaded: {f1:?}");
        assert_eq!(
            f1.to_array().map(f64::to_bits),
            f2.to_array().map(f64::to_bits)
        );
        assert_eq!(many.state().velocity, none.state().velocity);
    }
}

#[test]
fn history_survives_crossing_a_periodic_face() {
    let side = 0.012;
    let periodic = Domain::new(DVec3::ZERO, DVec3::splat(side), [true, true, false]).unwrap();
    let open = open_box(0.05);
    for blocks in [false, true] {
        // Moving at 1 m/s along x and y for 0.4 ms from near the corner: both grains cross
        // both periodic faces (the pair straddles them for a while).
        let drift = DVec3::new(1.0, 1.0, 0.0);
        // Grain 1 starts outside the box in x (wrapped at the first build); grain 0 crosses later.
        let start = DVec3::new(side + 0.6e-3, side - 0.2e-3, 0.006);
        let wrapped = loaded_pair(periodic, start, drift, 2e-5, blocks);
        let free = loaded_pair(
            open,
            start - DVec3::new(side, side, 0.006),
            drift,
            2e-5,
            blocks,
        );
        let p = wrapped.state().periods.clone();
        assert!(
            p.iter().all(|q| q[0] == 1 && q[1] == 1),
            "periods crossed: {p:?}"
        );
        let (f1, f2) = (contact_force(&wrapped), contact_force(&free));
        eprintln!("periodic, blocks {blocks}: force {f1:?} vs open box {f2:?}");
        assert!((f1 - f2).length() < 1e-9 * f2.length(), "{f1:?} vs {f2:?}");
        let shift = DVec3::new(side, side, 0.006);
        let d = (wrapped.unwrapped_position(1) - shift - free.unwrapped_position(1)).length();
        assert!(d < 1e-12, "trajectories differ by {d} m");
    }
}

#[test]
fn rolling_resistance_decelerates_a_rolling_sphere() {
    // A sphere rolling without slip on a wall, resisted by a moment mu_r R N: then
    // (m + I / R^2) dv/dt = -mu_r N, so a = -mu_r g / 1.4 for a solid sphere.
    let r = 1e-3;
    let g = 9.81;
    let mu_r = 0.2;
    let mut lib = ShapeLibrary::new();
    let s = lib.add_sphere(r).unwrap();
    let m = 2650.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let mut cfg = DemConfig::new(open_box(0.5), 2e-7);
    cfg.gravity = DVec3::new(0.0, 0.0, -g);
    cfg.law = ContactLaw {
        beta_n: 0.5,
        beta_s: 0.5,
        rolling: RollingModel::Linear { mu_r },
        ..ContactLaw::table1()
    };
    let wall = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed).unwrap();
    let v0 = 0.1;
    let grain = GrainInit {
        velocity: DVec3::new(v0, 0.0, 0.0),
        angular_velocity: DVec3::new(0.0, v0 / r, 0.0),
        ..GrainInit::at_rest(0, s, DVec3::new(0.0, 0.0, r - m * g / 5e5), 2650.0)
    };
    let mut sys = DemSystem::new(cfg, lib, &[grain], vec![wall]).unwrap();
    sys.steps(5000);
    let (t1, v1) = (sys.time(), sys.state().velocity[0].x);
    sys.steps(20000);
    let (t2, v2) = (sys.time(), sys.state().velocity[0].x);
    let a = (v2 - v1) / (t2 - t1);
    let want = -mu_r * g / 1.4;
    eprintln!("rolling resistance: a = {a:.5} m/s^2, -mu_r g / 1.4 = {want:.5}");
    assert!((a - want).abs() < 0.02 * want.abs(), "a = {a}, want {want}");
    // Still rolling without slip.
    let slip = sys.state().velocity[0].x - sys.state().angular_velocity[0].y * r;
    assert!(slip.abs() < 1e-3 * v2, "slip {slip}");
}

/// Saved pairs cannot be restored into a system without grains: a clear error, not a pair
/// pass over pairs that name no grain.
#[test]
fn pair_history_is_refused_by_a_system_without_grains() {
    let sys = loaded_pair(open_box(0.01), DVec3::ZERO, DVec3::ZERO, 1e-4, false);
    let saved = sys.saved_contacts();
    assert!(!saved.pairs.is_empty());
    let empty = DemSystem::new(*sys.config(), sys.library().clone(), &[], vec![]);
    let e = empty
        .unwrap()
        .restore_contacts(&saved)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no grains"), "{e}");
}

/// A system with restored history has evaluated no pair before its first step: its observers
/// see no contact and no stored energy (they read the restored pairs, which have no results
/// yet), and the first step finds the pair touching again.
#[test]
fn observers_of_a_restored_system_see_no_contact_before_its_first_step() {
    let sys = loaded_pair(open_box(0.01), DVec3::ZERO, DVec3::ZERO, 1e-4, false);
    let saved = sys.saved_contacts();
    assert!(!saved.pairs.is_empty());
    let mut fresh = DemSystem::from_state(
        *sys.config(),
        sys.library().clone(),
        sys.state().clone(),
        vec![],
    )
    .unwrap();
    fresh.restore_contacts(&saved).unwrap();
    assert_eq!(fresh.contacts().count(), 0);
    assert_eq!(fresh.elastic_energy(), 0.0);
    assert_eq!(fresh.coordination_number(), 0.0);
    fresh.step();
    assert_eq!(fresh.contacts().count(), 1);
}

/// A refused restore writes nothing: saved history with a valid wall contact but a pair named
/// twice is refused, and the wall's history is left as it was (empty), not half restored.
#[test]
fn a_refused_restore_leaves_the_history_as_it_was() {
    let sys = loaded_pair(open_box(0.01), DVec3::ZERO, DVec3::ZERO, 1e-4, false);
    let mut saved = sys.saved_contacts();
    assert!(!saved.pairs.is_empty());
    saved.pairs.push(saved.pairs[0]);
    let shear = DVec3::new(1e-7, 0.0, 0.0);
    saved.walls = vec![(
        0,
        0,
        law::ContactHistory {
            shear,
            roll: DVec3::ZERO,
        },
    )];
    let floor = Wall::new(DVec3::Z, DVec3::new(0.0, 0.0, -4e-3), WallMotion::Fixed).unwrap();
    let mut fresh = DemSystem::from_state(
        *sys.config(),
        sys.library().clone(),
        sys.state().clone(),
        vec![floor],
    )
    .unwrap();
    let e = fresh.restore_contacts(&saved).unwrap_err().to_string();
    assert!(e.contains("twice"), "{e}");
    assert!(fresh.saved_contacts().is_empty(), "nothing restored");
    // The same history without the duplicate is taken whole.
    saved.pairs.pop();
    fresh.restore_contacts(&saved).unwrap();
    assert_eq!(fresh.saved_contacts().walls, saved.walls);
}

//! The SIMD pair pass of systems of spheres against the general pass, and its thread-count
//! determinism.

use super::*;
use crate::geometry::testing::random_unit;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `4 per_side^2` spheres of radii 0.6-0.8 mm, nearly touching, in a box periodic in x and y over a
/// shaking base wall, thrown about with spins under strong tilted gravity onto soft springs:
/// collisions, then a packed bed with sliding and rolling contacts and contacts across the
/// periodic faces.
fn sphere_bed(per_side: u64) -> DemSystem {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let side = per_side as f64 * 1.62e-3;
    let domain = Domain::new(
        DVec3::ZERO,
        DVec3::new(side, side, 0.03),
        [true, true, false],
    )
    .unwrap();
    let mut lib = ShapeLibrary::new();
    let mut grains = Vec::new();
    let pitch = 1.62e-3;
    for k in 0..4 * per_side * per_side {
        let (ix, iy, iz) = (
            k % per_side,
            (k / per_side) % per_side,
            k / (per_side * per_side),
        );
        let r = 0.6e-3 + 0.2e-3 * rng.random::<f64>();
        let s = lib.add_sphere(r).unwrap();
        let x = DVec3::new(ix as f64 + 0.5, iy as f64 + 0.5, iz as f64 + 0.6) * pitch
            + random_unit(&mut rng) * 1e-5;
        // Every 37th sphere spins so fast (half a rotation angle of 1.5e-2 rad per step) that
        // the SIMD kick-drift hands its group to the scalar code (20,000 groups of the
        // 100-sphere run, counted once).
        let spin = if k % 37 == 5 { 1e5 } else { 300.0 };
        grains.push(GrainInit {
            velocity: random_unit(&mut rng) * rng.random::<f64>(),
            angular_velocity: random_unit(&mut rng) * spin,
            // Ids not in index order, to exercise the key orientation.
            ..GrainInit::at_rest(5000 - 3 * k, s, x, 2650.0)
        });
    }
    let mut cfg = DemConfig::new(domain, 3e-7);
    // Strong gravity and soft springs pack the spheres within the run.
    cfg.gravity = DVec3::new(0.3, -0.1, -9.81) * 300.0;
    cfg.law.kn = 5e4;
    cfg.law.ks = 5e4;
    cfg.local_damping = 0.02;
    let base = Wall::new(
        DVec3::Z,
        DVec3::ZERO,
        WallMotion::Prescribed(super::shaking_base(DVec3::new(2e-5, 1e-5, 0.0), 120.0)),
    )
    .unwrap();
    DemSystem::new(cfg, lib, &grains, vec![base]).unwrap()
}

/// What a run leaves, as bits: grain state, wall forces, and every touching contact's key,
/// force and depth at every step; and the contact-steps at the Coulomb cap.
#[derive(PartialEq, Debug)]
struct Run {
    state: Vec<u64>,
    contacts: Vec<u64>,
    touching: usize,
    sliding: usize,
}

/// `lanes`: the passes' lanes (`DemSystem::sphere_lanes`), taken in turn for 250 steps each.
fn run(per_side: u64, lanes: &[usize], threads: usize, steps: u64) -> Run {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sys = sphere_bed(per_side);
        let mut contacts = Vec::new();
        let (mut touching, mut sliding) = (0, 0);
        let mu = sys.config().law.mu;
        for k in 0..steps {
            sys.pipe.sphere_lanes = lanes[(k / 250) as usize % lanes.len()];
            sys.step();
            for c in sys.contacts() {
                touching += 1;
                contacts.extend([c.key.a, c.key.b, c.depth.to_bits()]);
                contacts.extend(c.force.to_array().map(f64::to_bits));
                // |F_t|^2 = |F|^2 - F_n^2: at the cap when |F_t| = mu F_n.
                let ft = (c.force.length_squared() - c.normal_force.powi(2))
                    .max(0.0)
                    .sqrt();
                if c.normal_force > 0.0 && ft > (1.0 - 1e-9) * mu * c.normal_force {
                    sliding += 1;
                }
            }
            contacts.extend(
                sys.wall_forces()
                    .iter()
                    .flat_map(|f| f.to_array().map(f64::to_bits)),
            );
        }
        let s = sys.state();
        let mut state = Vec::new();
        for v in [
            &s.position,
            &s.velocity,
            &s.angular_velocity,
            &s.force,
            &s.torque,
        ] {
            state.extend(v.iter().flat_map(|x| x.to_array().map(f64::to_bits)));
        }
        state.extend(
            s.orientation
                .iter()
                .flat_map(|q| q.to_array().map(f64::to_bits)),
        );
        state.extend(s.periods.iter().flat_map(|p| p.map(|c| c as u64)));
        let saved = sys.saved_contacts();
        state.extend(
            serde_json::to_string(&saved)
                .unwrap()
                .bytes()
                .map(u64::from),
        );
        Run {
            state,
            contacts,
            touching,
            sliding,
        }
    })
}

/// Every lane width of the SIMD pass gives the general pass's bits: states, contact forces at
/// every step, saved histories. The run has sliding contacts, so the Coulomb branch is taken.
#[test]
fn the_simd_pair_pass_gives_the_general_passes_bits() {
    let steps = 10_000;
    let general = run(5, &[1], 1, steps);
    let touching = general.touching;
    eprintln!(
        "sphere kernel: {touching} contact-steps, {} at the Coulomb cap",
        general.sliding
    );
    assert!(touching > 20_000, "the run must have contacts: {touching}");
    assert!(
        general.sliding > 100,
        "the run must slide: {}",
        general.sliding
    );
    for lanes in [0, 2, 4, 8] {
        let simd = run(5, &[lanes], 1, steps);
        assert!(
            simd == general,
            "{lanes} lanes differ from the general pass"
        );
    }
    // Handing the pairs from the general pass to the rows and back, between rebuilds.
    assert!(
        run(5, &[0, 1, 8, 1], 1, steps) == general,
        "switching passes changes the bits"
    );
}

/// 1,024 spheres, enough for the passes to split into tasks: the SIMD passes on one and on
/// two threads give the general passes' bits.
#[test]
fn the_simd_pair_pass_gives_the_same_bits_on_one_and_two_threads() {
    let general = run(16, &[1], 1, 3000);
    assert!(general.touching > 100_000, "{}", general.touching);
    assert!(run(16, &[0], 1, 3000) == general, "one thread differs");
    assert!(run(16, &[0], 2, 3000) == general, "two threads differ");
}

/// Two spheres that collide head-on, with a skin so wide that the pairs are never rebuilt:
/// the final state, and the contact at every step.
fn collision(lanes_at: impl Fn(u64) -> usize, steps: u64) -> (Vec<u64>, Vec<u64>) {
    let mut lib = ShapeLibrary::new();
    let s = lib.add_sphere(1e-3).unwrap();
    let mut cfg = DemConfig::new(open_box(0.05), 1e-7);
    cfg.skin = Some(2e-2);
    let grain = |id, x: f64, v: f64| GrainInit {
        velocity: DVec3::new(v, 0.1 * v, 0.0),
        angular_velocity: DVec3::new(0.0, 0.0, 50.0 * v),
        ..GrainInit::at_rest(id, s, DVec3::new(x, 0.0, 0.0), 2650.0)
    };
    let grains = [grain(0, -1.05e-3, 1.0), grain(1, 1.05e-3, -1.0)];
    let mut sys = DemSystem::new(cfg, lib, &grains, vec![]).unwrap();
    let mut touching = Vec::new();
    for k in 0..steps {
        sys.pipe.sphere_lanes = lanes_at(k);
        sys.step();
        for c in sys.contacts() {
            touching.push(k);
            touching.extend(c.force.to_array().map(f64::to_bits));
        }
    }
    assert_eq!(sys.rebuilds(), 1, "the pair list must not be rebuilt");
    let st = sys.state();
    let bits = [&st.position, &st.velocity, &st.angular_velocity, &st.force]
        .iter()
        .flat_map(|v| v.iter().flat_map(|x| x.to_array().map(f64::to_bits)))
        .collect();
    (bits, touching)
}

/// A contact made and broken while the SIMD pass runs, followed by the general pass with no
/// rebuild between: the general pass finds nothing of it left (no force, no history), and the
/// run gives the bits of the general pass throughout.
#[test]
fn a_contact_made_and_broken_in_the_simd_pass_leaves_nothing_for_the_general_pass() {
    let steps = 2000;
    let (general, touching) = collision(|_| 1, steps);
    let first = touching[0];
    let last = touching.iter().step_by(4).copied().max().unwrap();
    assert!(
        first > 20 && last + 20 < steps,
        "the collision must lie inside the run"
    );
    // The general pass before the contact (the pair apart, so not live there), the SIMD pass
    // from before it starts to the last touching step, the general pass after.
    let simd_during = |k: u64| {
        if (first - 10..=last).contains(&k) {
            0
        } else {
            1
        }
    };
    assert!(collision(simd_during, steps) == (general, touching));
}

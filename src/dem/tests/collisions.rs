//! Energy of elastic collisions: a periodic granular gas of spheres (energy conserved), and
//! binary block collisions at random orientations (kinetic energy returned on average).

use super::*;
use crate::geometry::testing::{random_block, random_rotation, random_unit};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// 500 spheres (radii 0.8-1.2 mm) at random non-overlapping places in a periodic box with
/// random velocities up to 1 m/s; elastic, frictionless. Returns the largest relative
/// deviation of total (kinetic + spring) energy and the number of touching-pair steps.
fn gas(steps: u64) -> (f64, u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(500);
    let side = 0.024;
    let domain = Domain::new(DVec3::ZERO, DVec3::splat(side), [true; 3]).unwrap();
    let mut lib = ShapeLibrary::new();
    let mut grains: Vec<GrainInit> = Vec::new();
    let mut placed: Vec<(DVec3, f64)> = Vec::new();
    while grains.len() < 500 {
        let r = 0.8e-3 + 0.4e-3 * rng.random::<f64>();
        let x = DVec3::new(rng.random(), rng.random(), rng.random()) * side;
        let clear = placed
            .iter()
            .all(|(y, ry)| domain.min_image(x - *y).length() > r + ry + 1e-5);
        if !clear {
            continue;
        }
        placed.push((x, r));
        let s = lib.add_sphere(r).unwrap();
        grains.push(GrainInit {
            velocity: random_unit(&mut rng) * rng.random::<f64>(),
            angular_velocity: random_unit(&mut rng) * 100.0 * rng.random::<f64>(),
            ..GrainInit::at_rest(grains.len() as u64, s, x, 2650.0)
        });
    }
    let k = 5e5;
    // Contact time of the smallest pair ~ pi sqrt(m_eff / k) = 6e-6 s: dt a 30th of it.
    let mut cfg = DemConfig::new(domain, 2e-7);
    cfg.law = elastic(k);
    let mut sys = DemSystem::new(cfg, lib, &grains, vec![]).unwrap();
    let e0 = sys.kinetic_energy() + sys.elastic_energy();
    let (mut worst, mut touching) = (0.0f64, 0u64);
    for _ in 0..steps {
        sys.step();
        let e = sys.kinetic_energy() + sys.elastic_energy();
        worst = worst.max((e - e0).abs() / e0);
        touching += sys.contacts().count() as u64;
    }
    eprintln!(
        "gas of 500 spheres, {steps} steps: max |dE|/E = {worst:.2e}, touching pair-steps \
         {touching}, rebuilds {}",
        sys.rebuilds()
    );
    (worst, touching)
}

#[test]
fn periodic_sphere_gas_conserves_energy_over_1e5_steps() {
    // The full length: about 5 s in release on this machine.
    let (worst, touching) = gas(100_000);
    assert!(touching > 50_000, "too few collisions: {touching}");
    assert!(worst < 0.01, "{worst}");
}

#[test]
fn binary_elastic_block_collisions_return_their_energy() {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let rho = 2650.0;
    let mut ratios = Vec::new();
    for pair in 0..30 {
        let mut lib = ShapeLibrary::new();
        let a = lib
            .add_block(principal(random_block(pair, 40, 1e-3)))
            .unwrap();
        let b = lib
            .add_block(principal(random_block(pair + 1000, 40, 1e-3)))
            .unwrap();
        let reach = lib.max_bounding_radius();
        // dt: about a 200th of the contact time pi sqrt(m_eff / k) ~ 1e-5 s.
        let mut cfg = DemConfig::new(open_box(0.05), 5e-8);
        cfg.law = elastic(5e5);
        let v = 0.5;
        let grains = [
            GrainInit {
                orientation: random_rotation(&mut rng),
                velocity: DVec3::new(v / 2.0, 0.0, 0.0),
                ..GrainInit::at_rest(0, a, DVec3::new(-reach, 0.0, 0.0), rho)
            },
            GrainInit {
                orientation: random_rotation(&mut rng),
                velocity: DVec3::new(-v / 2.0, 0.0, 0.0),
                ..GrainInit::at_rest(1, b, DVec3::new(reach, 0.0, 0.0), rho)
            },
        ];
        let mut sys = DemSystem::new(cfg, lib, &grains, vec![]).unwrap();
        let e0 = sys.kinetic_energy();
        let mut touched = false;
        // Until apart after touching (at most 2 ms).
        for _ in 0..40_000 {
            sys.step();
            let n = sys.contacts().count();
            touched |= n > 0;
            if touched && n == 0 {
                break;
            }
        }
        assert!(touched, "pair {pair} never touched");
        assert_eq!(sys.contacts().count(), 0, "pair {pair} still touching");
        ratios.push(sys.kinetic_energy() / e0);
    }
    let n = ratios.len() as f64;
    let mean = ratios.iter().sum::<f64>() / n;
    let sd = (ratios.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let (lo, hi) = ratios
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), &r| (l.min(r), h.max(r)));
    eprintln!(
        "binary block collisions (30): KE after / before mean {mean:.4}, sd {sd:.4}, \
         range {lo:.4} - {hi:.4}"
    );
    assert!((mean - 1.0).abs() < 0.02, "mean {mean}");
}

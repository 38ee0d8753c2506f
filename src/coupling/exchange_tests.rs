//! Tests of the exchange against independent references: brute-force sums over every image,
//! the closed-form porosity of a simple cubic packing, exact momentum balance.

use super::*;
use crate::coupling::{DragInput, DragLaw, DragModel};
use crate::domain::Image;
use crate::sph::Tait;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

const H: f64 = 0.005;

fn material() -> FluidMaterial {
    FluidMaterial {
        h: H,
        density: 1000.0,
        viscosity: 0.6,
        gravity: DVec3::new(0.0, 0.0, -294.3),
    }
}

fn deposit_box() -> Domain {
    Domain::new(
        DVec3::ZERO,
        DVec3::new(0.024, 0.028, 0.04),
        [true, true, false],
    )
    .unwrap()
}

fn base() -> Vec<MirrorPlane> {
    vec![MirrorPlane {
        point: DVec3::ZERO,
        normal: DVec3::Z,
    }]
}

struct Grains {
    x: Vec<DVec3>,
    v: Vec<DVec3>,
    vol: Vec<f64>,
    d: Vec<f64>,
    m: Vec<f64>,
}

impl Grains {
    fn view(&self) -> GrainsView<'_> {
        GrainsView {
            position: &self.x,
            velocity: &self.v,
            volume: &self.vol,
            diameter: &self.d,
            mass: &self.m,
        }
    }

    fn spheres(x: Vec<DVec3>, v: Vec<DVec3>, d: Vec<f64>) -> Grains {
        let vol: Vec<f64> = d.iter().map(|d| PI / 6.0 * d * d * d).collect();
        let m = vol.iter().map(|v| 2650.0 * v).collect();
        Grains { x, v, vol, d, m }
    }
}

fn random_grains(domain: &Domain, n: usize, rng: &mut ChaCha8Rng) -> Grains {
    let len = domain.lengths();
    let x = (0..n)
        .map(|_| {
            // Some outside the box along x and y (not yet wrapped by the DEM).
            DVec3::new(
                (rng.random::<f64>() * 1.1 - 0.05) * len.x,
                (rng.random::<f64>() * 1.1 - 0.05) * len.y,
                (0.02 + rng.random::<f64>() * 0.96) * len.z,
            )
        })
        .collect();
    let v = (0..n)
        .map(|_| DVec3::new(rng.random(), rng.random(), rng.random()) - 0.5)
        .collect();
    let d = (0..n)
        .map(|_| 1.5e-3 + 1e-3 * rng.random::<f64>())
        .collect();
    Grains::spheres(x, v, d)
}

fn random_fluid(domain: &Domain, n: usize, rng: &mut ChaCha8Rng) -> FluidState {
    let len = domain.lengths();
    let x: Vec<DVec3> = (0..n)
        .map(|_| {
            DVec3::new(
                rng.random::<f64>() * len.x,
                rng.random::<f64>() * len.y,
                (0.01 + rng.random::<f64>() * 0.98) * len.z,
            )
        })
        .collect();
    let eos = Tait::new(1000.0, 50.0);
    let mut f = FluidState::on_lattice(x, 0.004, vec![0.6; n], vec![1000.0; n], &eos).unwrap();
    for i in 0..n {
        f.velocity[i] = DVec3::new(rng.random(), rng.random(), rng.random()) - 0.5;
        f.mass[i] *= 0.5 + rng.random::<f64>();
        f.superficial_density[i] *= 0.9 + 0.2 * rng.random::<f64>();
    }
    f
}

/// Eq. 10 by brute force: every grain, every periodic image, and the mirrored copies.
fn brute_porosity(domain: &Domain, x: DVec3, g: &Grains, mirror: bool) -> f64 {
    let k = Wendland::new(H);
    let mut solid = 0.0;
    for (a, &xa) in g.x.iter().enumerate() {
        let xa = domain.wrap(xa).0;
        let mut copies = vec![xa];
        if mirror && xa.z < 2.0 * H {
            copies.push(DVec3::new(xa.x, xa.y, -xa.z));
        }
        for c in copies {
            for sx in -1..=1 {
                for sy in -1..=1 {
                    let s = domain.image_shift(Image::from_periods([sx, sy, 0]));
                    solid += k.w((x - c - s).length()) * g.vol[a];
                }
            }
        }
    }
    1.0 - solid
}

#[test]
fn porosity_matches_brute_force_over_images_and_ghosts() {
    let d = deposit_box();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let g = random_grains(&d, 600, &mut rng);
    let fluid = random_fluid(&d, 300, &mut rng);
    for mirror in [false, true] {
        let mirrors = if mirror { base() } else { Vec::new() };
        let mut ex = Exchange::new(&d, material(), ExchangeParams::default(), mirrors).unwrap();
        let mut n = vec![0.0; fluid.len()];
        let floored = ex.porosity_at(&fluid.position, &g.view(), &mut n).unwrap();
        assert_eq!(floored, 0);
        let mut worst: f64 = 0.0;
        for (i, x) in fluid.position.iter().enumerate() {
            let b = brute_porosity(&d, *x, &g, mirror);
            worst = worst.max((n[i] - b).abs());
        }
        assert!(worst < 1e-12, "mirror {mirror}: worst {worst:e}");
    }
}

#[test]
fn momentum_given_to_the_fluid_is_the_opposite_of_the_grains() {
    let d = deposit_box();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let g = random_grains(&d, 500, &mut rng);
    let mut fluid = random_fluid(&d, 700, &mut rng);
    let mut ex = Exchange::new(&d, material(), ExchangeParams::default(), base()).unwrap();
    let stats = ex.exchange(&mut fluid, &g.view()).unwrap();
    assert_eq!(stats.dry_grains, 0);
    let on_grains: DVec3 = ex.grains().iter().map(|c| c.force).sum();
    let on_fluid: DVec3 = fluid.external_force.iter().copied().sum();
    let scale: f64 = ex.grains().iter().map(|c| c.force.length()).sum();
    let rel = (on_grains + on_fluid).length() / scale;
    println!("momentum exchange: relative imbalance {rel:e}");
    assert!(rel < 1e-12, "relative imbalance {rel:e}");
    // The drag is not negligible: slip is of order 1 m/s here.
    let drag: f64 = ex.grains().iter().map(|c| c.drag.length()).sum();
    assert!(drag > 0.5 * scale, "{drag} vs {scale}");
    // One-way: the fluid does not see the grains (porosity 1, no reaction); the grains feel a
    // fluid of porosity 1.
    let mut one_way = Exchange::new(
        &d,
        material(),
        ExchangeParams {
            two_way: false,
            ..ExchangeParams::default()
        },
        base(),
    )
    .unwrap();
    one_way.exchange(&mut fluid, &g.view()).unwrap();
    assert!(fluid.external_force.iter().all(|f| *f == DVec3::ZERO));
    assert!(fluid.porosity.iter().all(|&n| n == 1.0));
    assert!(one_way.grains().iter().all(|g| g.porosity == 1.0));
}

#[test]
fn porosity_weighted_buoyancy_matches_eq_10_and_conserves_momentum() {
    // Buoyancy::Porosity: with fluid and grains at rest (no drag) each fluid particle receives
    // exactly (1 - n_i) rho_f g V_i with n_i the brute-force Eq. 10 (ghosts included), and the
    // grains feel the opposite in all, ghosts' share included; with slip, momentum still
    // balances to round-off.
    let d = deposit_box();
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let mut g = random_grains(&d, 500, &mut rng);
    let mut fluid = random_fluid(&d, 700, &mut rng);
    let params = ExchangeParams {
        buoyancy: Buoyancy::Porosity,
        ..ExchangeParams::default()
    };
    let mat = material();
    let mut ex = Exchange::new(&d, mat, params, base()).unwrap();
    let slip: Vec<DVec3> = fluid.velocity.clone();
    fluid.velocity.iter_mut().for_each(|v| *v = DVec3::ZERO);
    g.v.iter_mut().for_each(|v| *v = DVec3::ZERO);
    let stats = ex.exchange(&mut fluid, &g.view()).unwrap();
    assert_eq!(stats.floored, 0);
    let mut worst = 0.0f64;
    for i in 0..fluid.len() {
        let v = fluid.mass[i] / fluid.superficial_density[i];
        let n = brute_porosity(&d, fluid.position[i], &g, true);
        let expect = (1.0 - n) * mat.density * v * mat.gravity;
        worst =
            worst.max((fluid.external_force[i] - expect).length() / expect.length().max(1e-300));
    }
    assert!(worst < 1e-12, "reaction against (1 - n) rho g V: {worst:e}");
    let balance = |ex: &Exchange, fluid: &FluidState| {
        let on_grains: DVec3 = ex.grains().iter().map(|c| c.force).sum();
        let on_fluid: DVec3 = fluid.external_force.iter().copied().sum();
        let scale: f64 = ex.grains().iter().map(|c| c.force.length()).sum();
        (on_grains + on_fluid).length() / scale
    };
    assert!(balance(&ex, &fluid) < 1e-12, "{:e}", balance(&ex, &fluid));
    // Ghosts carry part of it: a grain against the base feels more than its own Shepard sum.
    let near_base = (0..g.x.len())
        .filter(|&a| g.x[a].z < 0.004)
        .map(|a| {
            ex.grains()[a].force.z / (g.vol[a] * mat.density * -mat.gravity.z)
                - ex.grains()[a].shepard
        })
        .fold(0.0f64, f64::max);
    assert!(near_base > 0.05, "ghosts' share {near_base}");
    fluid.velocity = slip;
    ex.exchange(&mut fluid, &g.view()).unwrap();
    assert!(
        balance(&ex, &fluid) < 1e-12,
        "with slip: {:e}",
        balance(&ex, &fluid)
    );
}

#[test]
fn interpolation_reproduces_uniform_fields_and_the_drag_law() {
    // A lattice fluid moving uniformly: Eq. 20 gives the velocity exactly, Eq. 21 the
    // porosity, whatever the weights; the force is then Eq. 25 of the drag law itself.
    let d = Domain::new(DVec3::ZERO, DVec3::splat(0.024), [true; 3]).unwrap();
    let pts = crate::sph::state::lattice(DVec3::ZERO, [6, 6, 6], 0.004);
    let n = pts.len();
    let eos = Tait::new(1000.0, 50.0);
    let mut fluid =
        FluidState::on_lattice(pts, 0.004, vec![1.0; n], vec![1000.0; n], &eos).unwrap();
    let u = DVec3::new(0.01, -0.02, 0.005);
    fluid.velocity.iter_mut().for_each(|v| *v = u);
    let g = Grains::spheres(
        vec![
            DVec3::new(0.0011, 0.013, 0.0237),
            DVec3::new(0.012, 0.012, 0.012),
        ],
        vec![DVec3::ZERO, DVec3::new(0.0, 0.0, -0.01)],
        vec![2e-3, 1.5e-3],
    );
    let mat = FluidMaterial {
        gravity: DVec3::ZERO,
        ..material()
    };
    let mut ex = Exchange::new(&d, mat, ExchangeParams::default(), Vec::new()).unwrap();
    ex.exchange(&mut fluid, &g.view()).unwrap();
    for (a, c) in ex.grains().iter().enumerate() {
        assert!(
            (c.fluid_velocity - u).length() < 1e-15,
            "{:?}",
            c.fluid_velocity
        );
        // Two grains only: the fluid porosity is nearly 1 and the Shepard sum nearly 1.
        assert!((c.shepard - 1.0).abs() < 0.02, "{}", c.shepard);
        let input = DragInput {
            porosity: c.porosity,
            slip: u - g.v[a],
            diameter: g.d[a],
            fluid_density: 1000.0,
            viscosity: 0.6,
        };
        let expect = DragModel::ErgunWenYu.interaction(&input, g.vol[a], DVec3::ZERO);
        assert!((c.force - expect).length() <= 1e-14 * expect.length());
    }
}

/// Grain centres of a simple cubic packing of spacing `s` filling `[lo, hi)` per axis.
fn cubic(lo: DVec3, hi: DVec3, s: f64) -> Vec<DVec3> {
    let c = ((hi - lo) / s).round();
    let mut out = Vec::new();
    for k in 0..c.z as usize {
        for j in 0..c.y as usize {
            for i in 0..c.x as usize {
                out.push(lo + (DVec3::new(i as f64, j as f64, k as f64) + 0.5) * s);
            }
        }
    }
    out
}

#[test]
fn simple_cubic_packing_gives_its_porosity_and_clear_fluid_gives_one() {
    // Paper Section 3.2: 2 mm grains touching in a simple cubic packing, n = 1 - pi/6.
    let d = Domain::new(
        DVec3::ZERO,
        DVec3::new(0.024, 0.024, 0.06),
        [true, true, false],
    )
    .unwrap();
    let x = cubic(DVec3::ZERO, DVec3::new(0.024, 0.024, 0.03), 0.002);
    let m = x.len();
    let g = Grains::spheres(x, vec![DVec3::ZERO; m], vec![0.002; m]);
    // Fluid particles on the 4 mm lattice, offset from the grain lattice.
    let pts = crate::sph::state::lattice(DVec3::ZERO, [6, 6, 15], 0.004);
    let mut ex = Exchange::new(&d, material(), ExchangeParams::default(), base()).unwrap();
    let mut n = vec![0.0; pts.len()];
    ex.porosity_at(&pts, &g.view(), &mut n).unwrap();
    let exact = 1.0 - PI / 6.0;
    let (mut sum, mut count, mut worst) = (0.0, 0, 0.0f64);
    for (x, &ni) in pts.iter().zip(&n) {
        if x.z < 0.03 - 2.0 * H {
            sum += ni;
            count += 1;
            worst = worst.max((ni - exact).abs() / exact);
        }
        if x.z > 0.03 + 2.0 * H {
            assert_eq!(ni, 1.0);
        }
    }
    let mean = sum / count as f64;
    assert!(count >= 100);
    // The ghosts mirror the packing across the base, so the bottom row is inside it too.
    assert!(
        (mean - exact).abs() < 0.02 * exact,
        "mean {mean} vs {exact}"
    );
    assert!(worst < 0.02, "worst relative {worst}");
    // Without the ghosts the bottom row (z = 2 mm) sees half a kernel of grains.
    let mut bare = Exchange::new(&d, material(), ExchangeParams::default(), Vec::new()).unwrap();
    bare.porosity_at(&pts, &g.view(), &mut n).unwrap();
    let bottom: Vec<f64> = pts
        .iter()
        .zip(&n)
        .filter(|(x, _)| x.z < 0.003)
        .map(|(_, &v)| v)
        .collect();
    let mean_bottom = bottom.iter().sum::<f64>() / bottom.len() as f64;
    println!(
        "simple cubic: exact {exact:.5}, mean {mean:.5}, worst {:.3} %; bottom row without \
         ghosts {mean_bottom:.4}",
        100.0 * worst
    );
    assert!(mean_bottom > exact + 0.05, "{mean_bottom}");
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let d = deposit_box();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut rng = ChaCha8Rng::seed_from_u64(21);
            let g = random_grains(&d, 800, &mut rng);
            let mut fluid = random_fluid(&d, 900, &mut rng);
            let mut ex = Exchange::new(&d, material(), ExchangeParams::default(), base()).unwrap();
            ex.exchange(&mut fluid, &g.view()).unwrap();
            (fluid.porosity, fluid.external_force, ex.grains().to_vec())
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(
        a.0.iter()
            .zip(&b.0)
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
    assert!(a.1 == b.1 && a.2 == b.2);
}

#[test]
fn bad_options_are_named() {
    let d = deposit_box();
    let e = Exchange::new(
        &d,
        material(),
        ExchangeParams {
            porosity_floor: 0.0,
            ..ExchangeParams::default()
        },
        Vec::new(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("porosity_floor"), "{e}");
    let e = Exchange::new(
        &d,
        FluidMaterial {
            viscosity: -1.0,
            ..material()
        },
        ExchangeParams::default(),
        Vec::new(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("viscosity"), "{e}");
    let mut ex = Exchange::new(&d, material(), ExchangeParams::default(), Vec::new()).unwrap();
    let g = Grains::spheres(vec![DVec3::splat(0.01)], vec![], vec![0.002]);
    let mut n = vec![0.0; 1];
    let e = ex
        .porosity_at(&[DVec3::splat(0.01)], &g.view(), &mut n)
        .unwrap_err();
    assert!(e.to_string().contains("velocity"), "{e}");
}

#[test]
fn porosity_gradient_is_the_derivative_of_the_brute_force_porosity() {
    // The continuity of the fluid follows a particle through the porosity field with this
    // gradient; the reference is a central difference of the brute-force Eq. 10.
    let d = deposit_box();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let g = random_grains(&d, 600, &mut rng);
    let mut fluid = random_fluid(&d, 200, &mut rng);
    let mut ex = Exchange::new(&d, material(), ExchangeParams::default(), base()).unwrap();
    let stats = ex.exchange(&mut fluid, &g.view()).unwrap();
    assert_eq!(stats.floored, 0);
    assert_eq!(fluid.porosity_gradient.len(), fluid.len());
    let e = 1e-7;
    let (mut worst, mut largest) = (0.0f64, 0.0f64);
    for (i, &x) in fluid.position.iter().enumerate() {
        let mut fd = DVec3::ZERO;
        for k in 0..3 {
            let mut s = DVec3::ZERO;
            s[k] = e;
            fd[k] = (brute_porosity(&d, x + s, &g, true) - brute_porosity(&d, x - s, &g, true))
                / (2.0 * e);
        }
        worst = worst.max((fluid.porosity_gradient[i] - fd).length());
        largest = largest.max(fd.length());
    }
    println!("porosity gradient: largest {largest:.2} 1/m, worst deviation {worst:.2e} 1/m");
    assert!(
        largest > 10.0,
        "the configuration must have gradients: {largest}"
    );
    assert!(worst < 1e-6 * largest, "{worst} against {largest}");
    // One-way coupling: pure fluid, carried porosity (no gradient).
    let params = ExchangeParams {
        two_way: false,
        ..ExchangeParams::default()
    };
    let mut one = Exchange::new(&d, material(), params, base()).unwrap();
    one.exchange(&mut fluid, &g.view()).unwrap();
    assert!(fluid.porosity_gradient.is_empty());
    assert!(fluid.porosity.iter().all(|&n| n == 1.0));
}

#[test]
fn a_kept_pair_list_gives_the_bits_of_a_fresh_one() {
    // The state moved by up to 0.2 mm (under half the 0.5 mm skin) after the list was built, so
    // that pairs cross the support both ways: the kept list must give the same bits as one
    // built at the new state, since the sums run in a canonical order.
    let d = deposit_box();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut g = random_grains(&d, 800, &mut rng);
    let mut fluid = random_fluid(&d, 900, &mut rng);
    let mut kept = Exchange::new(&d, material(), ExchangeParams::default(), base()).unwrap();
    kept.exchange(&mut fluid, &g.view()).unwrap();
    let mut nudge = |x: &mut DVec3| {
        let u = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        *x += 0.2e-3 / 3f64.sqrt() * u;
        x.z = x.z.max(1e-4);
    };
    g.x.iter_mut().for_each(&mut nudge);
    fluid.position.iter_mut().for_each(&mut nudge);
    let mut fresh_fluid = fluid.clone();
    kept.exchange(&mut fluid, &g.view()).unwrap();
    assert_eq!(kept.pairs.builds, 1, "the list was rebuilt");
    let mut fresh = Exchange::new(&d, material(), ExchangeParams::default(), base()).unwrap();
    fresh.exchange(&mut fresh_fluid, &g.view()).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&fluid.porosity), bits(&fresh_fluid.porosity));
    assert!(fluid.porosity_gradient == fresh_fluid.porosity_gradient);
    assert!(fluid.external_force == fresh_fluid.external_force);
    assert!(kept.grains() == fresh.grains());
    // Beyond half the skin the list is built again.
    g.x[7].x += 0.6e-3;
    kept.exchange(&mut fluid, &g.view()).unwrap();
    assert_eq!(kept.pairs.builds, 2);
}

#[test]
fn a_periodic_side_under_twice_the_support_is_refused() {
    let d = Domain::new(
        DVec3::ZERO,
        DVec3::new(0.019, 0.028, 0.04),
        [true, true, false],
    )
    .unwrap();
    let e = Exchange::new(&d, material(), ExchangeParams::default(), base()).unwrap_err();
    assert!(
        e.to_string().contains("periodic side") && e.to_string().contains("0.019"),
        "{e}"
    );
}

#[path = "exchange_pressure_tests.rs"]
mod pressure;

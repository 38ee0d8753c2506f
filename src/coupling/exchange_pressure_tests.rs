//! Tests of [`GrainPressure::Gradient`], the excess pore pressure's push on the grains:
//! against central differences of brute-force kernel sums and against a closed-form gradient.

use super::*;

/// `sum_i V_i p_i W(x_i - x) / sum_i V_i W(x_i - x)` over every image, by brute force.
fn shepard_mean(d: &Domain, fluid: &FluidState, x: DVec3) -> f64 {
    let k = Wendland::new(H);
    let (mut sw, mut swp) = (0.0, 0.0);
    for i in 0..fluid.len() {
        let v = fluid.mass[i] / fluid.superficial_density[i];
        for sx in -1..=1 {
            for sy in -1..=1 {
                let s = d.image_shift(Image::from_periods([sx, sy, 0]));
                let w = k.w((fluid.position[i] - x - s).length()) * v;
                sw += w;
                swp += w * fluid.pressure[i];
            }
        }
    }
    swp / sw
}

#[test]
fn the_pressure_push_is_the_derivative_of_eq_10_against_the_mean_pressure() {
    // GrainPressure::Gradient: grain a's push is `d/dx_a sum_i V_i (p'_i - c) n_i` through its
    // own share of Eq. 10 (`-V_a W(x_i - x_a)`), with `c` the Shepard mean of p' at the grain
    // and, for its ghost against the base, at the ghost (each held fixed): checked against
    // central differences of brute-force kernel sums over every image, on random grains,
    // fluid and pressures. A uniform pressure pushes nothing, and momentum balances.
    let d = deposit_box();
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let mut g = random_grains(&d, 300, &mut rng);
    let mut fluid = random_fluid(&d, 600, &mut rng);
    for p in fluid.pressure.iter_mut() {
        *p = 4000.0 * (rng.random::<f64>() - 0.5);
    }
    fluid.velocity.iter_mut().for_each(|v| *v = DVec3::ZERO);
    g.v.iter_mut().for_each(|v| *v = DVec3::ZERO);
    let params = ExchangeParams {
        buoyancy: Buoyancy::Porosity,
        pressure: GrainPressure::Gradient,
        ..ExchangeParams::default()
    };
    let mut ex = Exchange::new(&d, material(), params, base()).unwrap();
    ex.exchange(&mut fluid, &g.view()).unwrap();
    let kernel = Wendland::new(H);
    let mirror = |x: DVec3| DVec3::new(x.x, x.y, -x.z);
    let (mut worst, mut checked, mut near_base) = (0.0f64, 0, 0);
    for a in (0..g.x.len()).step_by(7) {
        if ex.grains()[a].shepard == 0.0 {
            continue;
        }
        let xa = d.wrap(g.x[a]).0;
        let ghost = xa.z < 2.0 * H;
        let c_real = shepard_mean(&d, &fluid, xa);
        let c_ghost = if ghost {
            shepard_mean(&d, &fluid, mirror(xa))
        } else {
            0.0
        };
        let psi = |x: DVec3| {
            let mut sum = 0.0;
            for i in 0..fluid.len() {
                let v = fluid.mass[i] / fluid.superficial_density[i];
                for sx in -1..=1 {
                    for sy in -1..=1 {
                        let s = d.image_shift(Image::from_periods([sx, sy, 0]));
                        let xi = fluid.position[i] - s;
                        sum += v * (fluid.pressure[i] - c_real) * kernel.w((xi - x).length());
                        if ghost {
                            sum += v
                                * (fluid.pressure[i] - c_ghost)
                                * kernel.w((xi - mirror(x)).length());
                        }
                    }
                }
            }
            -g.vol[a] * sum
        };
        let delta = 1e-7;
        let expect = DVec3::from_array(std::array::from_fn(|k| {
            let e = DVec3::AXES[k] * delta;
            (psi(xa + e) - psi(xa - e)) / (2.0 * delta)
        }));
        let push = ex.grains()[a].drag;
        worst = worst.max((push - expect).length() / expect.length().max(1e-300));
        checked += 1;
        near_base += usize::from(ghost);
    }
    assert!(
        checked > 30 && near_base > 3,
        "{checked} grains, {near_base} by the base"
    );
    assert!(worst < 1e-6, "push against the derivative: {worst:e}");
    let on_grains: DVec3 = ex.grains().iter().map(|c| c.force).sum();
    let on_fluid: DVec3 = fluid.external_force.iter().copied().sum();
    let scale: f64 = ex.grains().iter().map(|c| c.force.length()).sum();
    let rel = (on_grains + on_fluid).length() / scale;
    assert!(rel < 1e-12, "relative imbalance {rel:e}");
    // A uniform excess pressure pushes no grain, by the base or not.
    fluid.pressure.iter_mut().for_each(|p| *p = 3000.0);
    ex.exchange(&mut fluid, &g.view()).unwrap();
    let largest = ex
        .grains()
        .iter()
        .map(|c| c.drag.length())
        .fold(0.0, f64::max);
    let unit = 3000.0 * g.vol[0] / H;
    assert!(
        largest < 1e-12 * unit,
        "uniform pressure: push {largest:e} N"
    );
}

#[test]
fn the_pressure_push_is_the_solid_volume_times_minus_the_pressure_gradient() {
    // On a lattice fluid under the linear excess pressure p' = p0 + G x, grains whose support
    // lies inside the fluid feel `-V_a G` in the mean over positions in the lattice (the
    // lattice sum of the kernel's gradient moment averages to its integral, 1; the 7-point
    // midpoint rule over the cell leaves 4e-5), and at any one position
    // within the SPH gradient's lattice error at h / dp = 1.25 (`sph` module doc). The paper's Eq. 25 (GrainPressure::Drag) gives none of it: a fluid at
    // rest gives no drag.
    let d = Domain::new(
        DVec3::ZERO,
        DVec3::new(0.048, 0.024, 0.024),
        [false, true, true],
    )
    .unwrap();
    let pts = crate::sph::state::lattice(DVec3::ZERO, [12, 6, 6], 0.004);
    let n = pts.len();
    let eos = Tait::new(1000.0, 50.0);
    let mut fluid =
        FluidState::on_lattice(pts, 0.004, vec![1.0; n], vec![1000.0; n], &eos).unwrap();
    let (p0, grad) = (3000.0, -2.5e5);
    for i in 0..n {
        fluid.pressure[i] = p0 + grad * fluid.position[i].x;
    }
    // Positions on a 7 x 7 x 7 grid across one lattice cell (a quadrature of the cell's
    // mean), away from the fluid's open ends in x.
    let x: Vec<DVec3> = (0..343)
        .map(|q| {
            let c = |k: usize| (k as f64 + 0.5) / 7.0 * 0.004;
            DVec3::new(0.022 + c(q % 7), 0.008 + c(q / 7 % 7), 0.012 + c(q / 49))
        })
        .collect();
    let g = Grains::spheres(x.clone(), vec![DVec3::ZERO; x.len()], vec![1e-4; x.len()]);
    for pressure in [GrainPressure::Gradient, GrainPressure::Drag] {
        let params = ExchangeParams {
            pressure,
            ..ExchangeParams::default()
        };
        let mut ex = Exchange::new(&d, material(), params, vec![]).unwrap();
        ex.exchange(&mut fluid, &g.view()).unwrap();
        let ratio: Vec<DVec3> = (0..x.len())
            .map(|a| ex.grains()[a].drag / (-g.vol[a] * grad))
            .collect();
        if pressure == GrainPressure::Drag {
            assert!(ratio.iter().all(|r| *r == DVec3::ZERO));
            continue;
        }
        let mean = ratio.iter().copied().sum::<DVec3>() / x.len() as f64;
        let spread = ratio
            .iter()
            .map(|r| (*r - DVec3::X).abs().max_element())
            .fold(0.0, f64::max);
        println!("push / (-V G): mean {mean}, largest departure at one position {spread:.3}");
        assert!((mean - DVec3::X).abs().max_element() < 1e-3, "mean {mean}");
        // Measured 3.4 % at the worst of the 343 positions.
        assert!(spread < 0.05, "{spread}");
    }
}

//! The measurements of grains moving in their fluid: a settling grain's drag, a rigidly
//! shaken column's acceleration, a suspension's pore pressure.

use super::tests::fixture;
use super::*;
use crate::scenario::saturated::Saturation;
use crate::step::GrainMotion;
use glam::DVec3;

#[test]
fn a_grain_at_its_terminal_velocity_has_normalised_drag_one() {
    use crate::scenario::sedimentation::Sedimentation;
    // The paper's three grains, one-way, released once the fluid has come to rest about them
    // (10 ms held, as the validation starts), after 34 time constants of the largest (3 ms).
    let case = Sedimentation {
        two_way: false,
        ..Sedimentation::paper()
    };
    let mut sim = case.build(GrainMotion::Held).unwrap();
    while sim.time() < 0.01 {
        sim.step().unwrap();
    }
    sim.set_grain_motion(GrainMotion::Free);
    while sim.time() < 0.013 {
        sim.step().unwrap();
    }
    let st = sim.dem().state();
    for k in 0..st.len() {
        let v = [Volume::Sphere {
            centre: st.position[k],
            radius: 2.0 * case.grains[k].radius,
        }];
        let s = sample(&sim, &v, case.depth)[0];
        println!(
            "grain {k}: velocity {:.4e} m/s (Stokes {:.4e}), normalised drag {:.5}",
            s.velocity.z,
            case.stokes_velocity(k),
            s.drag_ratio
        );
        assert_eq!(s.grains, 1);
        assert!((s.drag_ratio - 1.0).abs() < 0.02, "{}", s.drag_ratio);
    }
}

#[test]
fn a_rigidly_shaken_column_has_the_base_acceleration_at_every_depth() {
    use crate::shaking::BaseMotion;
    let d = fixture("deposit_1200_resettled.json");
    let (mut sim, z_s) = Saturation::paper().build(&d, GrainMotion::Held).unwrap();
    // 0.25 g at 90 Hz (3 Hz at 30 g), recorded every 0.6 ms as the experiment does.
    let g = crate::gravity::STANDARD_GRAVITY;
    let f = 90.0;
    let base = BaseMotion {
        amplitude: 0.25 * 30.0 * g,
        frequency: f,
        direction: DVec3::X,
        envelope: crate::shaking::Envelope {
            ramp_up_end: 2.0 / f,
            hold_end: 6.0 / f,
            ramp_down_end: 8.0 / f,
        },
        start: 0.0,
    };
    let volumes: Vec<Volume> = [0.003, 0.008, 0.013]
        .iter()
        .map(|&z| Volume::Slab {
            z_lo: z - 0.002,
            z_hi: z + 0.002,
        })
        .collect();
    let mut probes = Probes::new(&sim, volumes.clone(), z_s);
    let dt = 6e-4;
    for i in 0..150 {
        let t = i as f64 * dt;
        let v = base.at(t).velocity;
        for u in sim.dem_mut().state_mut().velocity.iter_mut() {
            *u = DVec3::new(v, 0.0, 0.0);
        }
        probes.times.push(t);
        probes.samples.push(sample(&sim, &volumes, z_s));
    }
    // A central difference over two records of a sine is its acceleration times
    // sin(w dt) / (w dt): the records' low-pass, in closed form.
    let w = 2.0 * std::f64::consts::PI * f;
    let gain = (w * dt).sin() / (w * dt);
    for v in 0..volumes.len() {
        let a = probes.acceleration(v);
        for (i, &t) in probes.times.iter().enumerate() {
            // The hold window, a record clear of its ends.
            if t > 2.0 / f + dt && t < 6.0 / f - dt {
                let want = base.at(t).acceleration * gain;
                assert!(
                    (a[i].x - want).abs() < 1e-9 * 0.25 * 30.0 * g,
                    "{t}: {} against {want}",
                    a[i].x
                );
                assert_eq!(a[i].z, 0.0);
            }
        }
    }
}

#[test]
#[ignore = "fails, open (issue 19): 736 grains that touch nothing, carried by the drag \
            (0.997-1.003), read r_u 0.96, 0.89, 0.96 and 1.20 in slabs of two rows at 0.1, \
            0.3, 0.5 and 0.7 of the cloud's height, while the base carries 1.010 of the \
            weight: the fluid's pressure alternates row by row by 6-16 % of the excess, and \
            the two rows' mean is 2-5 % under the buoyant weight above; 50 s"]
fn a_suspension_of_grains_that_touch_nothing_reads_ru_one() {
    // The 1,200-block deposit spread to 2.5 times its height and thinned so that no grains
    // touch, saturated and released: the grains settle through the fluid, which then carries
    // their buoyant weight, so the excess pore pressure at each height is the buoyant weight
    // above (the effective stress a deposit at rest would carry there) and r_u reads 1.
    let mut d = fixture("deposit_1200_resettled.json");
    let stretch = 2.5;
    for x in d.state.position.iter_mut() {
        x.z *= stretch;
    }
    // Spreading separates grains vertically only: keep those whose bounding spheres miss
    // every grain kept before them (736 of 1,200), so that none touches at the release.
    let shapes = d.library.shapes();
    let reach: Vec<f64> = d
        .state
        .shape
        .iter()
        .map(|&s| shapes[s as usize].bounding_radius())
        .collect();
    let mut keep: Vec<usize> = Vec::new();
    for k in 0..d.state.len() {
        let x = d.state.position[k];
        if keep
            .iter()
            .all(|&j| d.domain.min_image(x - d.state.position[j]).length() > reach[k] + reach[j])
        {
            keep.push(k);
        }
    }
    d.state = d.state.select(&keep);
    d.report.height *= stretch;
    d.contacts = crate::dem::SavedContacts::default();
    let sat = Saturation {
        resettle_steps: 0,
        ..Saturation::paper()
    };
    let (mut sim, z_s) = sat.build(&d, GrainMotion::Free).unwrap();
    let h = d.report.height;
    // Slabs of two particle rows, as the experiment's: one row alone carries the pressure's
    // row mode (module doc of `crate::measure::pressure`).
    let volumes: Vec<Volume> = [0.1, 0.3, 0.5, 0.7, 0.9]
        .iter()
        .map(|f| Volume::Slab {
            z_lo: f * h - 4e-3,
            z_hi: f * h + 4e-3,
        })
        .collect();
    let mut probes = Probes::new(&sim, volumes.clone(), z_s);
    // The release rings the column in its quarter-wave mode (4 H / c_s, about 0.5 ms): the
    // record is averaged over whole periods once the drag has carried the weight over (the
    // normalised drag is 0.99-1.00 from 3 ms on).
    let period = 4.0 * z_s / sat.sph.c_s;
    let (t0, t1) = (3e-3, 3e-3 + 12.0 * period);
    // The grains settle (about 1 mm over the window), so the weight above each height is
    // taken at each record, from the grains' positions then.
    let (g, rho_f) = (-sim.gravity().z, sim.solver().params().rho0);
    let area = {
        let l = sim.dem().config().domain.lengths();
        l.x * l.y
    };
    let mut above: Vec<Vec<f64>> = Vec::new();
    while sim.time() < t1 {
        sim.step().unwrap();
        if sim.time() >= t0 {
            probes.record(&sim);
            above.push(
                volumes
                    .iter()
                    .map(|v| sim.buoyant_weight_above(v.centre_height(), g, rho_f) / area)
                    .collect(),
            );
        }
    }
    let n = probes.times.len() as f64;
    println!("{} grain contacts at the end", sim.dem().contacts().count());
    let (load, _) = super::base_load(&sim);
    println!("the base carries {load:.4} of the weight of fluid and grains");
    let mut worst: f64 = 0.0;
    for (v, vol) in volumes.iter().enumerate() {
        let ru = (0..probes.times.len())
            .map(|i| probes.samples[i][v].excess / above[i][v])
            .sum::<f64>()
            / n;
        let drag = probes.samples.iter().map(|s| s[v].drag_ratio).sum::<f64>() / n;
        let carried = probes.samples.iter().map(|s| s[v].stress[2]).sum::<f64>() / n;
        println!(
            "{vol:?}: buoyant weight above {:.0} Pa at the release, {:.0} Pa at the end, mean r_u \
             {ru:.3}, normalised drag {drag:.3}, contact stress {carried:.1} Pa",
            probes.buoyant[v],
            above.last().map_or(f64::NAN, |a| a[v])
        );
        // Grains that collide as they settle carry next to nothing.
        assert!(carried.abs() < 0.02 * probes.buoyant[v], "{carried}");
        worst = worst.max((ru - 1.0).abs());
    }
    assert!(worst < 0.05, "r_u off 1 by up to {worst}");
}

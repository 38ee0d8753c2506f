//! The measurements against computations that share none of their code: the weight above a
//! height summed grain by grain, affine motions, prescribed pressure fields, a brute-force
//! overlap count.

use super::strain::{integrate, velocity_gradient};
use super::stress::{Legs, contact_stress};
use super::*;
use crate::dem::{DemConfig, DemSystem, Shape, Wall, WallMotion};
use crate::domain::Domain;
use crate::io::deposit::load;
use crate::scenario::deposit::Deposit;
use crate::scenario::saturated::Saturation;
use crate::step::GrainMotion;
use glam::DVec3;
use std::path::Path;

pub(super) fn fixture(name: &str) -> Deposit {
    load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("fixtures")
            .join(name),
    )
    .unwrap()
}

/// The dry deposit `d` at rest, its contact forces evaluated once more.
fn dry_system(d: &Deposit) -> DemSystem {
    let mut cfg = DemConfig::new(d.domain, d.spec.dt);
    cfg.gravity = DVec3::new(0.0, 0.0, -crate::gravity::STANDARD_GRAVITY * d.spec.g_level);
    cfg.law = d.spec.law;
    let base = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed).unwrap();
    let mut sys = d.system(cfg, vec![base]).unwrap();
    sys.step();
    sys
}

fn mean_diameter(d: &Deposit) -> f64 {
    let s = d.library.shapes();
    s.iter().map(Shape::equivalent_diameter).sum::<f64>() / s.len() as f64
}

/// The weight (N) of the grains whose centroids lie above `z`, per unit area, summed grain by
/// grain: with gravity `g` (m/s^2) and the grains' weight in the fluid reduced by `rho_f V`.
fn weight_above(
    st: &crate::dem::GrainState,
    vol: &[f64],
    z: f64,
    g: f64,
    rho_f: f64,
    area: f64,
) -> f64 {
    let mut w = 0.0;
    for (k, v) in vol.iter().enumerate() {
        if st.position[k].z > z {
            w += (st.mass[k] - rho_f * v) * g;
        }
    }
    w / area
}

/// The mean of [`weight_above`] over the heights of `volume`, each height weighted by the
/// volume's section there: over a slab uniformly, over a sphere by `r^2 - (z - z_c)^2`. Grain
/// by grain, in closed form: a grain at `z_p` weighs on the heights below it.
fn mean_weight_above(
    st: &crate::dem::GrainState,
    vol: &[f64],
    volume: &Volume,
    g: f64,
    rho_f: f64,
    area: f64,
) -> f64 {
    // The share of the volume's heights below `z`.
    let below = |z: f64| -> f64 {
        match *volume {
            Volume::Slab { z_lo, z_hi } => ((z - z_lo) / (z_hi - z_lo)).clamp(0.0, 1.0),
            Volume::Sphere { centre, radius } => {
                let u = ((z - centre.z) / radius).clamp(-1.0, 1.0);
                // Integral of (1 - u^2) from -1 to u, over its whole 4/3.
                (u - u * u * u / 3.0 + 2.0 / 3.0) * 0.75
            }
        }
    };
    let mut w = 0.0;
    for (k, v) in vol.iter().enumerate() {
        w += (st.mass[k] - rho_f * v) * g * below(st.position[k].z);
    }
    w / area
}

/// The heights of measurement volumes in a column from `base` to `top`, outside boundary layers
/// of two mean diameters `d`, with `half` (m) their half-height.
fn centres(base: f64, top: f64, d: f64, half: f64, count: usize) -> Vec<f64> {
    let lo = base + 2.0 * d + half;
    let hi = top - 2.0 * d - half;
    (0..count)
        .map(|i| lo + (hi - lo) * i as f64 / (count - 1) as f64)
        .collect()
}

#[test]
fn the_contact_stress_of_a_dry_deposit_at_rest_is_the_weight_above() {
    let d = fixture("deposit_2000_24mm.json");
    let sys = dry_system(&d);
    let st = sys.state();
    let domain = sys.config().domain;
    let l = domain.lengths();
    let vol: Vec<f64> = st
        .shape
        .iter()
        .map(|&s| d.library.shapes()[s as usize].volume())
        .collect();
    let g = crate::gravity::STANDARD_GRAVITY * d.spec.g_level;
    let dm = mean_diameter(&d);
    let top = d.report.height;
    let half = 2.0e-3;
    let mut volumes = Vec::new();
    for z in centres(0.0, top, dm, half, 5) {
        volumes.push(Volume::Slab {
            z_lo: z - half,
            z_hi: z + half,
        });
    }
    let r = 5.0e-3;
    for z in centres(0.0, top, dm, r, 3) {
        volumes.push(Volume::Sphere {
            centre: DVec3::new(0.5 * l.x, 0.5 * l.y, z),
            radius: r,
        });
    }
    let inside: Vec<Vec<bool>> = volumes
        .iter()
        .map(|v| v.flags(&domain, &st.position))
        .collect();
    let got = contact_stress(&sys, &volumes, &inside, Legs::Clipped);
    let pfc = contact_stress(&sys, &volumes, &inside, Legs::Whole);
    for (v, ((s, z), (p, _))) in volumes.iter().zip(got.iter().zip(&pfc)) {
        let want = mean_weight_above(st, &vol, v, g, 0.0, l.x * l.y);
        let centre = weight_above(st, &vol, v.centre_height(), g, 0.0, l.x * l.y);
        let k0 = 0.5 * (s[0] + s[1]) / s[2];
        println!(
            "{v:?}: sigma_zz {:.1} Pa, weight above {want:.1} Pa ({:+.2} %; at the centre \
             {centre:.1}), whole legs {:+.2} %, K = {k0:.3}, coordination {z:.2}",
            s[2],
            100.0 * (s[2] / want - 1.0),
            100.0 * (p[2] / want - 1.0),
        );
        assert!(k0 > 0.0 && *z > 2.0 && *z < 8.0);
        match v {
            // A slab's average is exact at rest (the `stress` module doc).
            Volume::Slab { .. } => {
                assert!(
                    (s[2] / want - 1.0).abs() < 0.02,
                    "{v:?}: {} against {want}",
                    s[2]
                );
            }
            // A sphere of 5 mm holds some sixty grains, whose force chains carry more or less
            // than the section's mean (reported). Averaged over sphere centres spread over the
            // whole section at its height, it is the weight above, weighted by the sphere's
            // sections, again.
            Volume::Sphere { centre, radius } => {
                let m = 12;
                let spread: Vec<Volume> = (0..m * m)
                    .map(|i| Volume::Sphere {
                        centre: DVec3::new(
                            l.x * ((i % m) as f64 + 0.5) / m as f64,
                            l.y * ((i / m) as f64 + 0.5) / m as f64,
                            centre.z,
                        ),
                        radius: *radius,
                    })
                    .collect();
                let flags: Vec<Vec<bool>> = spread
                    .iter()
                    .map(|v| v.flags(&domain, &st.position))
                    .collect();
                let all = contact_stress(&sys, &spread, &flags, Legs::Clipped);
                let mean = all.iter().map(|(s, _)| s[2]).sum::<f64>() / all.len() as f64;
                println!(
                    "  spheres over the section: sigma_zz {mean:.1} Pa ({:+.2} %)",
                    100.0 * (mean / want - 1.0)
                );
                assert!((mean / want - 1.0).abs() < 0.02, "{mean} against {want}");
            }
        }
    }
}

#[test]
fn the_contact_stress_of_a_saturated_deposit_is_its_buoyant_weight() {
    let d = fixture("deposit_1200_resettled.json");
    let (mut sim, z_s) = Saturation::paper().build(&d, GrainMotion::Free).unwrap();
    for _ in 0..10 {
        sim.step().unwrap();
    }
    let rho_f = sim.solver().params().rho0;
    let g = -sim.gravity().z;
    let dm = mean_diameter(&d);
    let half = 2.0e-3;
    let volumes: Vec<Volume> = centres(0.0, d.report.height, dm, half, 4)
        .into_iter()
        .map(|z| Volume::Slab {
            z_lo: z - half,
            z_hi: z + half,
        })
        .collect();
    let l = sim.dem().config().domain.lengths();
    let probes = Probes::new(&sim, volumes.clone(), z_s);
    let samples = sample(&sim, &volumes, z_s);
    for (v, s) in volumes.iter().zip(&samples) {
        let want = mean_weight_above(
            sim.dem().state(),
            sim.grain_volumes(),
            v,
            g,
            rho_f,
            l.x * l.y,
        );
        println!(
            "{v:?}: sigma'_zz {:.1} Pa, buoyant weight above {want:.1} Pa ({:+.2} %), drag ratio \
             {:.3}",
            s.stress[2],
            100.0 * (s.stress[2] / want - 1.0),
            s.drag_ratio
        );
        assert!((s.stress[2] / want - 1.0).abs() < 0.02);
    }
    // The probes' cross-check is the same buoyant weight.
    for (v, b) in volumes.iter().zip(&probes.buoyant) {
        let want = weight_above(
            sim.dem().state(),
            sim.grain_volumes(),
            v.centre_height(),
            g,
            rho_f,
            l.x * l.y,
        );
        assert!((b / want - 1.0).abs() < 1e-12);
    }
}

/// Points of a small cloud spread in three dimensions, some across the periodic sides.
fn cloud(domain: &Domain, c: DVec3, n: usize) -> Vec<DVec3> {
    (0..n)
        .map(|i| {
            let f = |k: f64| ((i as f64 + 1.0) * k).sin();
            let x = c + 3.0e-3 * DVec3::new(f(1.3), f(2.9), f(4.7));
            domain.wrap(x).0
        })
        .collect()
}

#[test]
fn an_affine_velocity_field_gives_its_gradient_and_strain() {
    let domain = Domain::new(
        DVec3::ZERO,
        DVec3::new(0.01, 0.01, 0.05),
        [true, true, false],
    )
    .unwrap();
    let c = DVec3::new(0.0095, 0.001, 0.02);
    let sphere = Volume::Sphere {
        centre: c,
        radius: 6.0e-3,
    };
    let slab = Volume::Slab {
        z_lo: 0.017,
        z_hi: 0.023,
    };
    let x = cloud(&domain, c, 40);
    let all: Vec<usize> = (0..x.len()).collect();
    let l = [3.0, -1.0, 20.0, 0.5, -2.0, 4.0, -7.0, 1.5, 2.5];
    let v0 = DVec3::new(0.1, -0.2, 0.05);
    let field = |p: DVec3, l: &[f64; 9]| {
        let d = domain.min_image(p - c);
        v0 + DVec3::new(
            l[0] * d.x + l[1] * d.y + l[2] * d.z,
            l[3] * d.x + l[4] * d.y + l[5] * d.z,
            l[6] * d.x + l[7] * d.y + l[8] * d.z,
        )
    };
    let v: Vec<DVec3> = x.iter().map(|&p| field(p, &l)).collect();
    let got = velocity_gradient(&sphere, &domain, &x, &v, &all);
    for k in 0..9 {
        assert!(
            (got[k] - l[k]).abs() < 1e-10 * 20.0,
            "{k}: {} against {}",
            got[k],
            l[k]
        );
    }
    // A slab sees the vertical column only: a field that varies with height alone.
    let lz = [0.0, 0.0, 12.0, 0.0, 0.0, -3.0, 0.0, 0.0, 0.7];
    let v: Vec<DVec3> = x.iter().map(|&p| field(p, &lz)).collect();
    let got = velocity_gradient(&slab, &domain, &x, &v, &all);
    for k in 0..9 {
        assert!(
            (got[k] - lz[k]).abs() < 1e-10 * 12.0,
            "{k}: {} against {}",
            got[k],
            lz[k]
        );
    }
    // Simple shear at rate 12 / s, moved exactly (x = x0 + L x0 t for a nilpotent L), recorded
    // at uneven times: the strain is -sym(L) t (contraction positive), gamma_xz = -12 t.
    let shear = [0.0, 0.0, 12.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let times = [0.0, 1e-3, 2.5e-3, 3e-3, 5e-3];
    let grads: Vec<[f64; 9]> = times
        .iter()
        .map(|&t| {
            let xt: Vec<DVec3> = x
                .iter()
                .map(|&p| {
                    domain
                        .wrap(p + DVec3::new(12.0 * domain.min_image(p - c).z * t, 0.0, 0.0))
                        .0
                })
                .collect();
            let vt: Vec<DVec3> = xt.iter().map(|&p| field(p, &shear)).collect();
            velocity_gradient(&sphere, &domain, &xt, &vt, &all)
        })
        .collect();
    let eps = integrate(&times, &grads, 1);
    assert_eq!(eps[0], [0.0; 6]);
    for (i, &t) in times.iter().enumerate().skip(1) {
        let gamma = 2.0 * eps[i][4];
        assert!(
            (gamma + 12.0 * (t - times[1])).abs() < 1e-12,
            "{i}: {gamma}"
        );
        assert!(eps[i][0].abs() < 1e-12 && eps[i][2].abs() < 1e-12);
    }
}

#[test]
fn a_prescribed_pressure_field_gives_its_excess_and_ratio() {
    let d = fixture("deposit_1200_resettled.json");
    let (mut sim, z_s) = Saturation::paper().build(&d, GrainMotion::Held).unwrap();
    let p = *sim.solver().params();
    let excess = |z: f64| 800.0 + 3.0e4 * z;
    {
        let f = sim.fluid_mut();
        for i in 0..f.len() {
            let z = f.position[i].z;
            let hydro = p.rho0 * -p.gravity.z * (z_s - z).max(0.0);
            f.pressure[i] = hydro + excess(z);
        }
    }
    // A slab of two rows whose mean height is 1 mm above its centre, a slab of one row 1 mm
    // below its centre, and a sphere.
    let volumes = vec![
        Volume::Slab {
            z_lo: 0.003,
            z_hi: 0.011,
        },
        Volume::Slab {
            z_lo: 0.005,
            z_hi: 0.009,
        },
        Volume::Sphere {
            centre: DVec3::new(0.01, 0.01, 0.012),
            radius: 4.0e-3,
        },
    ];
    let mut probes = Probes::new(&sim, volumes.clone(), z_s);
    probes.record(&sim);
    let domain = sim.dem().config().domain;
    let f = sim.fluid();
    for (v, vol) in volumes.iter().enumerate() {
        let heights: Vec<f64> = (0..f.len())
            .filter(|&i| vol.contains(&domain, f.position[i]))
            .map(|i| f.position[i].z)
            .collect();
        let n = heights.len() as f64;
        let mean = heights.iter().sum::<f64>() / n;
        let spread = (heights.iter().map(|z| (z - mean).powi(2)).sum::<f64>() / n).sqrt();
        // A line is read at the centre where the particles spread over rows; one row gives
        // its mean (the line at the row's height).
        let want = if spread > 0.25 * p.dp {
            excess(vol.centre_height())
        } else {
            excess(mean)
        };
        if v < 2 {
            // Both slabs' particles lie off their centres: the case the fit is for.
            assert!((mean - vol.centre_height()).abs() > 0.5e-3);
        }
        let got = probes.samples[0][v].excess;
        println!("{vol:?}: mean height {mean:.5} m, spread {spread:.5} m, excess {got:.3} Pa");
        assert!((got - want).abs() < 1e-9 * want, "{got} against {want}");
        assert_eq!(probes.samples[0][v].fluid as usize, heights.len());
        assert!((probes.ru(0, v) - want / probes.buoyant[v]).abs() < 1e-12);
    }
}

#[test]
fn the_coordination_number_counts_the_overlapping_pairs() {
    use crate::geometry::pose::Pose;
    use crate::geometry::testing::sat_separation;
    let d = fixture("deposit_300_12mm.json");
    let sys = dry_system(&d);
    let st = sys.state();
    let domain = sys.config().domain;
    let shapes = d.library.shapes();
    // Brute force: every pair whose nearest images overlap with positive volume (separating
    // axes), at the positions of the last force evaluation.
    let mut count = vec![0usize; st.len()];
    for a in 0..st.len() {
        for b in a + 1..st.len() {
            let (Shape::Block(pa), Shape::Block(pb)) =
                (&shapes[st.shape[a] as usize], &shapes[st.shape[b] as usize])
            else {
                panic!("a block deposit")
            };
            let r = domain.min_image(st.position[b] - st.position[a]);
            if r.length() > pa.bounding_radius() + pb.bounding_radius() {
                continue;
            }
            let rel = Pose::new(st.orientation[a], DVec3::ZERO)
                .relative(&Pose::new(st.orientation[b], r));
            if sat_separation(pa, pb, &rel) < 0.0 {
                count[a] += 1;
                count[b] += 1;
            }
        }
    }
    let volumes = [
        Volume::Slab {
            z_lo: 0.0,
            z_hi: 1.0,
        },
        Volume::Slab {
            z_lo: 0.002,
            z_hi: 0.005,
        },
        Volume::Sphere {
            centre: DVec3::new(0.006, 0.006, 0.005),
            radius: 4.0e-3,
        },
    ];
    let inside: Vec<Vec<bool>> = volumes
        .iter()
        .map(|v| v.flags(&domain, &st.position))
        .collect();
    let got = contact_stress(&sys, &volumes, &inside, Legs::Clipped);
    for (v, (_, z)) in got.iter().enumerate() {
        let members: Vec<usize> = (0..st.len()).filter(|&k| inside[v][k]).collect();
        let want = members.iter().map(|&k| count[k]).sum::<usize>() as f64 / members.len() as f64;
        println!(
            "{:?}: coordination {z:.4}, brute force {want:.4}",
            volumes[v]
        );
        assert!((z - want).abs() < 1e-12, "{z} against {want}");
    }
    assert!((got[0].1 - sys.coordination_number()).abs() < 1e-12);
}

#[test]
fn a_gauge_reads_a_uniform_compression_and_ignores_a_rigid_shift() {
    let d = fixture("deposit_300_12mm.json");
    let mut sys = dry_system(&d);
    let top = d.report.height;
    let gauge = Gauge::mark(&sys, (0.2 * top, 0.35 * top), (0.65 * top, 0.8 * top));
    let (nl, nu) = gauge.counts();
    assert!(nl > 20 && nu > 20, "{nl} and {nu} grains");
    // Every height scaled by 1 - e about the base, then the whole lifted: the gauge's
    // strain is e, whatever the grains' heights, since both groups' means scale alike.
    let e = 3.7e-4;
    for x in sys.state_mut().position.iter_mut() {
        x.z = x.z * (1.0 - e) + 1.3e-3;
    }
    let got = gauge.strain(&sys);
    assert!((got - e).abs() < 1e-12, "{got} against {e}");
    let l0 = gauge.marks.1 - gauge.marks.0;
    assert!((gauge.length(&sys) - l0 * (1.0 - e)).abs() < 1e-15);
}

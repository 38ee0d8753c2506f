//! DEM stepping cost (issue 3 baseline): `cargo bench --bench dem_step`.
//!
//! A bed of 1,024 spheres of 1.5-2.5 mm rained into a 28.8 mm periodic box over a base wall
//! (`geometry::testing::packing::sphere_bed`), Table 1's contact law at 30 g, stepped at
//! dt = 2e-7 s after 25,000 steps (5 ms) of settling; 1 and 2 rayon threads. Until the DEM settles
//! deposits of blocks (issue 3) this is the only dense bed it can step: the figure is the
//! sphere baseline, not the block target.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::DVec3;
use quicksand::dem::{ContactLaw, DemConfig, DemSystem, GrainInit, ShapeLibrary, Wall, WallMotion};
use quicksand::geometry::testing::packing::sphere_bed;

fn sphere_system() -> DemSystem {
    let (domain, pos, radii) = sphere_bed(1024, 0.0288, 1.5e-3, 2.5e-3, 11);
    let mut cfg = DemConfig::new(domain, 2e-7);
    cfg.gravity = DVec3::new(0.0, 0.0, -30.0 * 9.81);
    cfg.law = ContactLaw::table1();
    let mut lib = ShapeLibrary::new();
    let grains: Vec<GrainInit> = pos
        .iter()
        .zip(&radii)
        .enumerate()
        .map(|(k, (p, r))| {
            let s = lib.add_sphere(*r).expect("positive radius");
            GrainInit::at_rest(k as u64, s, *p, 2650.0)
        })
        .collect();
    let base = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed).expect("valid wall");
    let mut sys = DemSystem::new(cfg, lib, &grains, vec![base]).expect("valid system");
    sys.steps(25_000);
    sys
}

fn bench_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("dem_step_spheres_1024");
    g.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        let mut sys = pool.install(sphere_system);
        eprintln!(
            "{threads} thread(s): {} grains, coordination {:.2}",
            sys.state().len(),
            sys.coordination_number()
        );
        g.throughput(Throughput::Elements(100 * sys.state().len() as u64));
        g.bench_function(format!("threads_{threads}_100_steps"), |b| {
            b.iter(|| pool.install(|| sys.steps(100)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_step);
criterion_main!(benches);

//! DEM stepping cost (issue 3): `cargo bench --bench dem_step`.
//!
//! * Blocks: the settled 2,000-block deposit `fixtures/deposit_2000_24mm.json` (24 x 24 mm
//!   periodic, base wall; written by `quicksand validate deposit`), and the same deposit tiled
//!   3 x 3 in x and y (18,000 blocks, 72 x 72 mm: a periodic deposit tiles into a valid dense
//!   one). Without that file: the committed 300-block fixture tiled 2 x 3 (1,800 blocks) and
//!   8 x 8 (19,200). Stepped with the settling law and time step, without local damping (as
//!   the dynamic runs), after 300 steps that rebuild the contact history.
//! * Spheres: 1,024 spheres of 1.5-2.5 mm dropped from a loose lattice into a 28.8 x 28.8 mm box
//!   with five walls (base and four sides), settled for 0.05 s at 30 g with local damping 0.3,
//!   then stepped with Table 1's law (linear springs, tangential history, rolling resistance)
//!   and no local damping.
//!
//! 1 and 2 rayon threads each. Throughput is particle-steps per second; the contacts per grain
//! and the machine's load average are printed with each system.

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use glam::DVec3;
use quicksand::dem::deposit::Deposit;
use quicksand::dem::{ContactLaw, DemConfig, DemSystem, GrainInit, ShapeLibrary, Wall, WallMotion};
use quicksand::domain::Domain;
use quicksand::validate::deposit::{base_wall, settled_config};
use rand::{RngExt, SeedableRng};
use std::time::Duration;

const DEPOSIT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/fixtures/deposit_2000_24mm.json"
);

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}

fn describe(label: &str, sys: &DemSystem) {
    let n = sys.state().len();
    let touching = sys.contacts().count();
    let walls: usize = (0..sys.walls().len()).count();
    eprintln!(
        "{label}: {n} grains, coordination {:.2} ({:.2} touching grain-grain contacts per grain), \
         {walls} walls, base load / weight {:.4}, load average {}",
        sys.coordination_number(),
        touching as f64 / n as f64,
        -sys.wall_forces()[0].z / (sys.state().mass.iter().sum::<f64>() * -sys.config().gravity.z),
        load_average()
    );
}

/// The small committed fixture (300 blocks, 12 x 12 mm), used tiled when the full-size
/// deposit file is not there.
const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/fixtures/deposit_300_12mm.json"
);

fn tiled_system(d: &Deposit, nx: usize, ny: usize) -> Option<DemSystem> {
    let mut cfg = settled_config(d);
    let (domain, state) = d.tiled(nx, ny).ok()?;
    cfg.domain = domain;
    let mut sys =
        DemSystem::from_state(cfg, d.library.clone(), state, vec![base_wall().ok()?]).ok()?;
    sys.steps(300);
    Some(sys)
}

/// The settled deposit (2,000 blocks) and its 3 x 3 tiling (18,000), or, without that file,
/// the 300-block fixture tiled 2 x 3 (1,800) and 8 x 8 (19,200); each warmed up by 300 steps.
fn block_systems() -> Option<Vec<(String, DemSystem)>> {
    let (d, small, large) = match Deposit::load(std::path::Path::new(DEPOSIT)) {
        Ok(d) => (d, (1, 1), (3, 3)),
        Err(e) => {
            eprintln!(
                "{e}: using the 300-block fixture tiled instead (write the full-size deposit \
                 with `quicksand validate deposit` and copy out/validate/deposit/deposit.json \
                 to fixtures/deposit_2000_24mm.json)"
            );
            (
                Deposit::load(std::path::Path::new(FIXTURE)).ok()?,
                (2, 3),
                (8, 8),
            )
        }
    };
    let mut out = Vec::new();
    for (nx, ny) in [small, large] {
        let sys = tiled_system(&d, nx, ny)?;
        out.push((format!("blocks_{}_tiled_{nx}x{ny}", sys.state().len()), sys));
    }
    Some(out)
}

/// 1,024 spheres settled in a 28.8 mm box with five walls.
fn sphere_system() -> DemSystem {
    let (n, side, d_min, d_max): (usize, f64, f64, f64) = (1024, 0.0288, 1.5e-3, 2.5e-3);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let cell = 1.05 * d_max;
    let per = (side / cell).floor() as usize;
    let layers = n.div_ceil(per * per);
    let height = (layers as f64 + 1.0) * cell;
    let domain = Domain::new(DVec3::ZERO, DVec3::new(side, side, height), [false; 3]).unwrap();
    let mut lib = ShapeLibrary::new();
    let grains: Vec<GrainInit> = (0..n)
        .map(|k| {
            let r = 0.5 * (d_min + (d_max - d_min) * rng.random::<f64>());
            let s = lib.add_sphere(r).unwrap();
            let (ix, iy, iz) = (k % per, (k / per) % per, k / (per * per));
            let jitter = (cell - 2.0 * r) * (rng.random::<f64>() - 0.5);
            let c = side / per as f64;
            let p = DVec3::new(
                (ix as f64 + 0.5) * c + jitter,
                (iy as f64 + 0.5) * c - jitter,
                (iz as f64 + 0.5) * cell,
            );
            GrainInit::at_rest(k as u64, s, p, 2650.0)
        })
        .collect();
    let walls = |_: ()| -> Vec<Wall> {
        [
            (DVec3::Z, DVec3::ZERO),
            (DVec3::X, DVec3::ZERO),
            (-DVec3::X, DVec3::new(side, 0.0, 0.0)),
            (DVec3::Y, DVec3::ZERO),
            (-DVec3::Y, DVec3::new(0.0, side, 0.0)),
        ]
        .into_iter()
        .map(|(nrm, p)| Wall::new(nrm, p, WallMotion::Fixed).unwrap())
        .collect()
    };
    let mut cfg = DemConfig::new(domain, 6e-7);
    cfg.gravity = DVec3::new(0.0, 0.0, -30.0 * 9.81);
    cfg.law = ContactLaw::table1();
    cfg.local_damping = 0.3;
    let mut sys = DemSystem::new(cfg, lib.clone(), &grains, walls(())).unwrap();
    sys.steps((0.05 / cfg.dt) as u64);
    cfg.local_damping = 0.0;
    let mut sys = DemSystem::from_state(cfg, lib, sys.state().clone(), walls(())).unwrap();
    sys.steps(500);
    sys
}

fn bench_group(c: &mut Criterion, name: &str, make: &(dyn Fn() -> DemSystem + Sync), steps: u64) {
    let mut g = c.benchmark_group(name);
    g.sample_size(10);
    g.sampling_mode(SamplingMode::Flat);
    g.warm_up_time(Duration::from_secs(1));
    g.measurement_time(Duration::from_secs(10));
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        let mut sys = pool.install(make);
        describe(&format!("{name}, {threads} thread(s)"), &sys);
        g.throughput(Throughput::Elements(steps * sys.state().len() as u64));
        g.bench_function(format!("threads_{threads}_{steps}_steps"), |b| {
            b.iter(|| pool.install(|| sys.steps(steps)))
        });
    }
    g.finish();
}

fn bench_blocks(c: &mut Criterion) {
    let Some(systems) = block_systems() else {
        return;
    };
    for (name, sys) in systems {
        let steps = if sys.state().len() > 5000 { 2 } else { 10 };
        bench_group(c, &name, &|| sys.clone(), steps);
    }
}

fn bench_spheres(c: &mut Criterion) {
    let sys = sphere_system();
    bench_group(c, "spheres_1024_five_walls", &|| sys.clone(), 100);
}

criterion_group!(benches, bench_spheres, bench_blocks);
criterion_main!(benches);

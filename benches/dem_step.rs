//! DEM stepping cost: `cargo bench --bench dem_step`.
//!
//! * Blocks: the settled 2,000-block deposit `fixtures/deposit_2000_24mm.json` (24 x 24 mm
//!   periodic, base wall; written by `quicksand validate deposit`), and the same deposit tiled
//!   3 x 3 in x and y (18,000 blocks, 72 x 72 mm: a periodic deposit tiles into a valid dense
//!   one). Without that file: the committed 300-block fixture tiled 2 x 3 (1,800 blocks) and
//!   8 x 8 (19,200). Stepped with the settling law and time step, without local damping (as
//!   the dynamic runs), with the saved contact history restored in every tile (settled, not
//!   ringing), after 300 steps.
//! * Spheres: 1,024 spheres of 1.5-2.5 mm dropped from a loose lattice into a 28.8 x 28.8 mm box
//!   with five walls (base and four sides), settled for 0.05 s at 30 g with local damping 0.3,
//!   then stepped with Table 1's law (linear springs, tangential history, rolling resistance)
//!   and no local damping.
//!
//! 1 and 2 rayon threads each. Throughput is particle-steps per second; the contacts per grain
//! and the machine's load average are printed with each system.

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use quicksand::dem::DemSystem;
use quicksand::io;
use quicksand::scenario::deposit::Deposit;
use quicksand::validate::deposit::{base_wall, settled_config};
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
    // With the shear springs loaded as saved, so that the tiling starts settled and is
    // stepped in the state the small deposit is, not sagging and ringing.
    sys.restore_contacts(&d.tiled_contacts(nx, ny).ok()?).ok()?;
    sys.steps(300);
    Some(sys)
}

/// The settled deposit (2,000 blocks) and its 3 x 3 tiling (18,000), or, without that file,
/// the 300-block fixture tiled 2 x 3 (1,800) and 8 x 8 (19,200); each warmed up by 300 steps.
fn block_systems() -> Option<Vec<(String, DemSystem)>> {
    let (d, small, large) = match io::deposit::load(std::path::Path::new(DEPOSIT)) {
        Ok(d) => (d, (1, 1), (3, 3)),
        Err(e) => {
            eprintln!(
                "{e}: using the 300-block fixture tiled instead (write the full-size deposit \
                 with `quicksand validate deposit` and copy out/validate/deposit/deposit.json \
                 to fixtures/deposit_2000_24mm.json)"
            );
            (
                io::deposit::load(std::path::Path::new(FIXTURE)).ok()?,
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

/// Whether the command line names benchmarks and none of them blocks (`cargo bench --bench
/// dem_step -- spheres`): then the block systems, a minute to build, are not built.
fn blocks_filtered_out() -> bool {
    let filters: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    !filters.is_empty() && !filters.iter().any(|f| f.contains("blocks"))
}

fn bench_blocks(c: &mut Criterion) {
    if blocks_filtered_out() {
        return;
    }
    let Some(systems) = block_systems() else {
        return;
    };
    for (name, sys) in systems {
        let steps = if sys.state().len() > 5000 { 2 } else { 10 };
        bench_group(c, &name, &|| sys.clone(), steps);
    }
}

fn bench_spheres(c: &mut Criterion) {
    let sys = quicksand::dem::testing::sphere_box(0.05).expect("the benchmark's bed");
    bench_group(c, "spheres_1024_five_walls", &|| sys.clone(), 100);
}

criterion_group!(benches, bench_spheres, bench_blocks);
criterion_main!(benches);

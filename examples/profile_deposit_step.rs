//! Steps a settled block deposit for a profile (load-independent instruction counts):
//!
//! ```sh
//! cargo build --release --example profile_deposit_step
//! valgrind --tool=callgrind target/release/examples/profile_deposit_step FILE TILES STEPS WARMUP [THREADS]
//! ```
//!
//! Loads the deposit `FILE` (default the committed 300-block fixture), tiles it `TILES x
//! TILES` (default 1) with the saved contact history carried to every tile, steps it `WARMUP`
//! steps (default 300), then `STEPS` more (default 20) on `THREADS` threads (default 1). Run
//! with STEPS = 0 and STEPS = n: the difference over n x grains is the cost of one
//! particle-step.

use quicksand::dem::DemSystem;
use quicksand::io;
use quicksand::validate::deposit::{base_wall, settled_config};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let file = args.get(1).cloned().unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/fixtures/deposit_300_12mm.json"
        )
        .to_string()
    });
    let tiles: usize = args.get(2).map_or(Ok(1), |s| s.parse())?;
    let steps: u64 = args.get(3).map_or(Ok(20), |s| s.parse())?;
    let warmup: u64 = args.get(4).map_or(Ok(300), |s| s.parse())?;
    let d = io::deposit::load(std::path::Path::new(&file))?;
    let mut cfg = settled_config(&d);
    let (domain, state) = d.tiled(tiles, tiles)?;
    cfg.domain = domain;
    let history = d.tiled_contacts(tiles, tiles)?;
    let threads: usize = args.get(5).map_or(Ok(1), |s| s.parse())?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let mut sys = DemSystem::from_state(cfg, d.library.clone(), state, vec![base_wall()?])?;
        sys.restore_contacts(&history)?;
        sys.steps(warmup);
        let t = std::time::Instant::now();
        sys.steps(steps);
        let s = sys.narrow_stats();
        println!(
            "{} grains, coordination {:.2}, {} steps in {:.3} s ({:.3e} particle-steps/s); \
             narrow phase so far: {} overlaps ({} in the vertex-face closed form, {} edge-edge, {} vertex-edge, \
             {} edge-corner), \
             {} GJK calls, {} skipped",
            sys.state().len(),
            sys.coordination_number(),
            steps,
            t.elapsed().as_secs_f64(),
            (steps as f64 * sys.state().len() as f64) / t.elapsed().as_secs_f64(),
            s.overlaps,
            s.vertex_face,
            s.edge_edge,
            s.vertex_edge,
            s.edge_corner,
            s.gjk_calls,
            s.skipped
        );
        Ok(())
    })
    .map_err(|e| e as Box<dyn std::error::Error>)
}

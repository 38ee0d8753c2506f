//! One coupled step (an SPH step, the exchange, and its N = 2 DEM sub-steps) of a settled
//! block deposit under its fluid at 30 g (the static saturated deposit), on 1 and 2
//! threads, with the share of wall-clock time in SPH, exchange and DEM.
//!
//! The deposit is read from `QUICKSAND_DEPOSIT` (a deposit file written by `quicksand
//! deposit`); without it, the committed 300-block fixture tiled 3 x 3 (2,700 blocks, 36 x 36 mm,
//! 19 mm deep under 10 mm of free water), or `QUICKSAND_TILE` times per side (9: 24,300
//! blocks), for the cost per block-step against the deposit's size.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use quicksand::io;
use quicksand::scenario::deposit::Deposit;
use quicksand::scenario::saturated::{Saturation, tiled};
use quicksand::step::{GrainMotion, Simulation};
use std::path::Path;
use std::time::Duration;

fn deposit() -> Option<Deposit> {
    match std::env::var("QUICKSAND_DEPOSIT") {
        Ok(path) => Some(io::deposit::load(Path::new(&path)).expect("a valid deposit file")),
        Err(_) => {
            let d =
                io::deposit::load(Path::new("fixtures/deposit_300_12mm.json")).expect("fixture");
            let n: usize = std::env::var("QUICKSAND_TILE")
                .ok()
                .map(|t| t.parse().expect("QUICKSAND_TILE: tiles per side, e.g. 9"))
                .unwrap_or(3);
            Some(tiled(&d, n, n).expect("tiling"))
        }
    }
}

fn build(d: &Deposit) -> Simulation {
    let sat = Saturation {
        resettle_steps: 2_000,
        ..Saturation::paper()
    };
    let (mut sim, _) = sat.build(d, GrainMotion::Free).expect("saturated deposit");
    // Past the first steps, whose list builds are not typical.
    for _ in 0..20 {
        sim.step().expect("step");
    }
    sim
}

fn bench(c: &mut Criterion) {
    let Some(d) = deposit() else { return };
    let mut group = c.benchmark_group("coupled_step");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut sim = pool.install(|| build(&d));
        let (nf, ng) = (sim.fluid().len(), sim.dem().state().len());
        group.throughput(Throughput::Elements(1));
        let before = sim.stage_times();
        group.bench_function(format!("{ng}_blocks_{nf}_fluid_{threads}_threads"), |b| {
            b.iter(|| pool.install(|| sim.step().expect("step")))
        });
        let t = sim.stage_times();
        let (s, e, m) = (
            (t.sph - before.sph).as_secs_f64(),
            (t.exchange - before.exchange).as_secs_f64(),
            (t.dem - before.dem).as_secs_f64(),
        );
        let total = s + e + m;
        eprintln!(
            "{threads} threads: shares SPH {:.1} %, exchange {:.1} %, DEM {:.1} % \
             (N = {} DEM sub-steps per SPH step)",
            100.0 * s / total,
            100.0 * e / total,
            100.0 * m / total,
            sim.config().substeps
        );
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! One full integrator step of a 50,000-particle SPH tank (50 x 50 x 20 particles at
//! dp = 4 mm, h = 5 mm, periodic in x and y, a base wall of 3 dummy layers, 30 g,
//! c_s = 500 m/s, mu = 0.6 Pa s), on 1 and 2 threads, with the Verlet skin of 1 mm (lists
//! rebuilt when needed) and with skin 0 (lists rebuilt every step, the worst case).
//! Throughput is in fluid particle-steps per second. The default kernel correction is on; one
//! case runs without it (`KernelCorrection::Off`) to measure what it costs under the same load.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use quicksand::sph::{FluidState, KernelCorrection, Solver, WallSet};
use std::time::Duration;

fn tank(skin: f64, correction: KernelCorrection) -> (Solver, FluidState, WallSet, f64) {
    quicksand::sph::testing::tank(skin, correction).expect("the benchmark tank")
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("sph_step_50k");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(8));
    group.throughput(Throughput::Elements(50_000));
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for (name, skin, correction) in [
            ("skin_1mm", 0.001, KernelCorrection::default()),
            ("rebuild_every_step", 0.0, KernelCorrection::default()),
            ("skin_1mm_uncorrected", 0.001, KernelCorrection::Off),
        ] {
            let (mut solver, mut s, mut walls, dt) = tank(skin, correction);
            pool.install(|| solver.step(&mut s, &mut walls, dt).unwrap());
            group.bench_function(format!("{name}/threads_{threads}"), |b| {
                b.iter(|| pool.install(|| solver.step(&mut s, &mut walls, dt).unwrap()))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

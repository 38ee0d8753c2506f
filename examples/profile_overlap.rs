use quicksand::geometry::BlockGenerator;

// Profiles the touching-pair narrow phase: `cargo run --release --example profile_overlap [reps]`
// (wall time per pair), or under `valgrind --tool=callgrind` with reps 0 and N to count the
// instructions per pair exactly.
use quicksand::geometry::narrow::{NarrowStats, Odometer, PairCache, narrow_block_block};
use quicksand::geometry::overlap_block_block::OverlapScratch;
use quicksand::geometry::testing::packing::dense_pair_set;
fn main() {
    let generator = BlockGenerator::new(0.98).unwrap();
    let t = std::time::Instant::now();
    let set = dense_pair_set(500, 0.0096, 1.5e-3, 2.5e-3, (1e-5, 1e-3), 42, |i, d| {
        let mut rng = quicksand::geometry::shape::grain_rng(42, i);
        generator.generate(d, &mut rng).unwrap()
    });
    eprintln!("built in {:?}", t.elapsed());
    let mut s = OverlapScratch::new();
    let mut st = NarrowStats::default();
    let o = Odometer::default();
    let (mut fa, mut fb, mut n) = (0, 0, 0);
    let mut caches: Vec<PairCache> = set
        .touching
        .iter()
        .map(|p| PairCache::new(p.rel.pos))
        .collect();
    for round in 0..2 {
        for (p, c) in set.touching.iter().zip(caches.iter_mut()) {
            narrow_block_block(
                &set.shapes[p.i as usize],
                &set.shapes[p.j as usize],
                &p.rel,
                &o,
                &o,
                c,
                &mut s,
                &mut st,
            );
            if round == 1 {
                let (a, b) = s.last_face_counts();
                fa += a;
                fb += b;
                n += 1;
            }
        }
    }
    println!(
        "mean faces in slab: A {:.2}, B {:.2} over {n} pairs",
        fa as f64 / n as f64,
        fb as f64 / n as f64
    );
    let t = std::time::Instant::now();
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000);
    for _ in 0..reps {
        for (p, c) in set.touching.iter().zip(caches.iter_mut()) {
            narrow_block_block(
                &set.shapes[p.i as usize],
                &set.shapes[p.j as usize],
                &p.rel,
                &o,
                &o,
                c,
                &mut s,
                &mut st,
            );
        }
    }
    println!(
        "{:.3} us per touching pair",
        t.elapsed().as_secs_f64() * 1e6 / (reps * set.touching.len()) as f64
    );
}

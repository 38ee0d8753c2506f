//! Profiles the touching-pair narrow phase on 500 blocks of sphericity 0.98:
//! `cargo run --release --example profile_overlap [reps]` prints the wall time per touching
//! pair-step; under `valgrind --tool=callgrind`, runs with reps 0 and N give the instructions
//! per pair-step exactly (their difference over N x pairs).

use packing::{PairSet, dense_pair_set};
use quicksand::geometry::BlockGenerator;
use quicksand::geometry::narrow::{NarrowStats, Odometer, PairCache, narrow_block_block};
use quicksand::geometry::overlap_block_block::OverlapScratch;

// Shared with benches/narrow_phase.rs: not every item is used by both.
#[allow(dead_code)]
#[path = "../benches/support/packing.rs"]
mod packing;

/// One pass over the touching pairs with their caches; returns the faces clipped per body.
fn pass(
    set: &PairSet,
    caches: &mut [PairCache],
    s: &mut OverlapScratch,
    st: &mut NarrowStats,
) -> (usize, usize) {
    let o = Odometer::default();
    let (mut fa, mut fb) = (0, 0);
    for (p, c) in set.touching.iter().zip(caches.iter_mut()) {
        let (a, b) = (&set.shapes[p.i as usize], &set.shapes[p.j as usize]);
        narrow_block_block(a, b, &p.rel, &o, &o, c, s, st);
        let (x, y) = s.last_face_counts();
        fa += x;
        fb += y;
    }
    (fa, fb)
}

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000);
    let generator = BlockGenerator::new(0.98).expect("reachable sphericity");
    let t = std::time::Instant::now();
    let set = dense_pair_set(500, 0.0096, 1.5e-3, 2.5e-3, (1e-5, 1e-3), 42, |i, d| {
        let mut rng = quicksand::geometry::shape::grain_rng(42, i);
        generator.generate(d, &mut rng).expect("generated block")
    });
    eprintln!("pair set built in {:.2} s", t.elapsed().as_secs_f64());
    let mut s = OverlapScratch::new();
    let mut st = NarrowStats::default();
    let mut caches: Vec<PairCache> = set
        .touching
        .iter()
        .map(|p| PairCache::new(p.rel.pos))
        .collect();
    pass(&set, &mut caches, &mut s, &mut st);
    let (fa, fb) = pass(&set, &mut caches, &mut s, &mut st);
    let n = set.touching.len() as f64;
    println!(
        "{} touching pairs; faces clipped per pair-step: A {:.2}, B {:.2}",
        set.touching.len(),
        fa as f64 / n,
        fb as f64 / n
    );
    let t = std::time::Instant::now();
    for _ in 0..reps {
        pass(&set, &mut caches, &mut s, &mut st);
    }
    if reps > 0 {
        println!(
            "{:.3} us per touching pair-step",
            t.elapsed().as_secs_f64() * 1e6 / (reps as f64 * n)
        );
    }
}

//! Prints the contact statistics of the benchmark bed (a check of the fixture itself).
use quicksand::geometry::Pose;
use quicksand::geometry::narrow::{NarrowStats, Odometer, PairCache, narrow_block_block};
use quicksand::geometry::overlap_block_block::OverlapScratch;
use quicksand::geometry::testing::packing::block_bed;
use quicksand::neighbor::VerletPairs;
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let side = 0.0192 * (n as f64 / 2000.0).sqrt();
    let t = std::time::Instant::now();
    let pk = block_bed(n, side, 1.5e-3, 2.5e-3, 45, 1e-4, 42);
    let bound: Vec<f64> = pk.shapes.iter().map(|s| s.bounding_radius()).collect();
    let mut broad = VerletPairs::new(
        &pk.domain,
        bound.iter().copied().fold(0.0, f64::max),
        1.5e-4,
    )
    .unwrap();
    let pos: Vec<_> = pk.poses.iter().map(|p| p.pos).collect();
    broad.update(&pos, &bound, &vec![0.0; n]);
    let mut s = OverlapScratch::new();
    let mut st = NarrowStats::default();
    let o0 = Odometer::default();
    let mut depths = Vec::new();
    for p in broad.pairs() {
        let pb = Pose {
            rot: pk.poses[p.j as usize].rot,
            pos: pk.poses[p.j as usize].pos + pk.domain.image_shift(p.image),
        };
        let rel = pk.poses[p.i as usize].relative(&pb);
        let mut c = PairCache::new(rel.pos);
        if let Some(o) = narrow_block_block(
            &pk.shapes[p.i as usize],
            &pk.shapes[p.j as usize],
            &rel,
            &o0,
            &o0,
            &mut c,
            &mut s,
            &mut st,
        ) {
            depths.push(o.depth / 2e-3);
        }
    }
    depths.sort_by(f64::total_cmp);
    let top = pos.iter().map(|p| p.z).fold(0.0, f64::max);
    println!(
        "{n} grains in {:.1} s: {} candidates, {} touching ({:.2} per grain), depth/d median {:.1e} p90 {:.1e} max {:.1e}, top {:.1} mm",
        t.elapsed().as_secs_f64(),
        broad.pairs().len(),
        depths.len(),
        2.0 * depths.len() as f64 / n as f64,
        depths[depths.len() / 2],
        depths[depths.len() * 9 / 10],
        depths[depths.len() - 1],
        top * 1e3
    );
}

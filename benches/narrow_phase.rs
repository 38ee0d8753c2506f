//! Narrow and broad phase costs for blocks of sphericity 0.98, 1.5-2.5 mm.
//!
//! `cargo bench --bench narrow_phase`. Pairs come from the contact network of a rained bed
//! of 2,000 grains (`benches/support/packing.rs`: `dense_pair_set`): touching pairs at overlap
//! depths log-uniform in 1e-5..1e-3 d (median 1e-4 d, the order of a deposit at 30 g) and the
//! bed's non-touching candidates within a 0.15 mm skin. Warm steps move B relative to A by an
//! oscillation of 2e-8 m and 3e-4 rad amplitude over 200 steps (about 1e-5 of a grain size
//! per step, PERFORMANCE.md) and keep each pair's cache; one core.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{DMat3, DQuat, DVec3};
use packing::{PairSet, PlacedPair, dense_pair_set, sphere_bed};
use quicksand::geometry::narrow::{NarrowStats, Odometer, PairCache, narrow_block_block};
use quicksand::geometry::overlap_block_block::OverlapScratch;
use quicksand::geometry::testing::random_unit;
use quicksand::geometry::{BlockGenerator, Pose};
use quicksand::neighbor::VerletPairs;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

// Shared with examples/profile_overlap.rs: not every item is used by both.
#[allow(dead_code)]
#[path = "support/packing.rs"]
mod packing;

const D_MIN: f64 = 1.5e-3;
const D_MAX: f64 = 2.5e-3;

fn pair_set() -> PairSet {
    let generator = BlockGenerator::new(0.98).expect("0.98 is reachable");
    dense_pair_set(2000, 0.0192, D_MIN, D_MAX, (1e-5, 1e-3), 42, |i, d| {
        let mut rng = quicksand::geometry::shape::grain_rng(42, i);
        generator.generate(d, &mut rng).expect("generated block")
    })
}

/// Per-pair oscillation of B relative to A.
struct Wobble {
    amp: DVec3,
    axis: DVec3,
    phase: f64,
}

fn wobbles(n: usize, seed: u64) -> Vec<Wobble> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| Wobble {
            amp: random_unit(&mut rng) * 2e-8,
            axis: random_unit(&mut rng),
            phase: rng.random::<f64>() * std::f64::consts::TAU,
        })
        .collect()
}

const OMEGA: f64 = std::f64::consts::TAU / 200.0;
const TURN: f64 = 3e-4;

/// One warm step over `pairs`. B of pair `idx` follows grain `idx % GRAINS`'s oscillation, whose
/// odometer is advanced once per step for all grains (as an integrator does); each pair first
/// asks its cache whether it is provably apart, and forms its relative pose only if not.
/// Returns the number of overlaps.
#[allow(clippy::too_many_arguments)]
fn warm_step(
    set: &PairSet,
    pairs: &[PlacedPair],
    wob: &[Wobble],
    k: u64,
    odo: &mut [Odometer],
    caches: &mut [PairCache],
    scratch: &mut OverlapScratch,
    stats: &mut NarrowStats,
) -> usize {
    let still = Odometer::default();
    for (w, o) in wob.iter().zip(odo.iter_mut()) {
        // Exact increments: the oscillation moves along one line and turns about one axis.
        let ds =
            ((OMEGA * k as f64 + w.phase).sin() - (OMEGA * (k as f64 - 1.0) + w.phase).sin()).abs();
        o.travel += w.amp.length() * ds;
        o.turn += TURN * ds;
    }
    let mut n = 0;
    for (idx, p) in pairs.iter().enumerate() {
        let g = idx % wob.len();
        let (a, b) = (&set.shapes[p.i as usize], &set.shapes[p.j as usize]);
        if caches[idx].provably_apart(a.bounding_radius(), b.bounding_radius(), &still, &odo[g]) {
            stats.skipped += 1;
            continue;
        }
        let w = &wob[g];
        let s = (OMEGA * k as f64 + w.phase).sin();
        let rel = Pose {
            rot: DMat3::from_quat(DQuat::from_axis_angle(w.axis, TURN * s)) * p.rel.rot,
            pos: p.rel.pos + w.amp * s,
        };
        n += narrow_block_block(
            a,
            b,
            &rel,
            &still,
            &odo[g],
            &mut caches[idx],
            scratch,
            stats,
        )
        .is_some() as usize;
    }
    n
}

fn bench_narrow(c: &mut Criterion) {
    let set = pair_set();
    let n = set.shapes.len() as f64;
    let verts: f64 = set
        .shapes
        .iter()
        .map(|s| s.vertices().len() as f64)
        .sum::<f64>()
        / n;
    let sph: f64 = set.shapes.iter().map(|s| s.sphericity()).sum::<f64>() / n;
    eprintln!(
        "pair set: {} grains (mean {verts:.1} vertices, sphericity {sph:.4}), {:.2} candidates \
         per grain, {} touching pairs ({:.2} contacts per grain), {} non-touching candidates",
        set.shapes.len(),
        set.candidates_per_grain,
        set.touching.len(),
        2.0 * set.touching.len() as f64 / n,
        set.apart.len()
    );
    let mut scratch = OverlapScratch::new();
    let still = Odometer::default();
    let mut g = c.benchmark_group("narrow_phase");
    g.sample_size(20);
    for (name, pairs) in [("touching", &set.touching), ("apart", &set.apart)] {
        g.throughput(Throughput::Elements(pairs.len() as u64));
        g.bench_function(format!("cold_{name}"), |b| {
            let mut stats = NarrowStats::default();
            b.iter(|| {
                let mut hits = 0;
                for p in pairs.iter() {
                    let mut cache = PairCache::new(p.rel.pos);
                    hits += narrow_block_block(
                        &set.shapes[p.i as usize],
                        &set.shapes[p.j as usize],
                        &p.rel,
                        &still,
                        &still,
                        &mut cache,
                        &mut scratch,
                        &mut stats,
                    )
                    .is_some() as usize;
                }
                black_box(hits)
            })
        });
        // One motion per grain; the pairs share them as grains share pairs.
        let wob = wobbles(set.shapes.len().min(pairs.len()), 7);
        let mut odo = vec![Odometer::default(); wob.len()];
        let mut caches: Vec<PairCache> = pairs.iter().map(|p| PairCache::new(p.rel.pos)).collect();
        let mut stats = NarrowStats::default();
        let mut k = 0u64;
        for _ in 0..3 {
            warm_step(
                &set,
                pairs,
                &wob,
                k,
                &mut odo,
                &mut caches,
                &mut scratch,
                &mut stats,
            );
            k += 1;
        }
        let mut stats = NarrowStats::default();
        let mut steps = 0u64;
        let mut hits = 0usize;
        g.bench_function(format!("warm_{name}_pair_step"), |b| {
            b.iter(|| {
                k += 1;
                steps += 1;
                hits += warm_step(
                    &set,
                    pairs,
                    &wob,
                    k,
                    &mut odo,
                    &mut caches,
                    &mut scratch,
                    &mut stats,
                );
            })
        });
        eprintln!(
            "warm {name}: {:.3} overlaps per pair-step, {stats:?}",
            hits as f64 / (steps as f64 * pairs.len() as f64)
        );
    }
    g.finish();
}

fn bench_broad(c: &mut Criterion) {
    let mut g = c.benchmark_group("broad_phase_rebuild");
    g.sample_size(10);
    for (n, side) in [(2000usize, 0.0192), (20000, 0.0576)] {
        let (domain, pos, radii) = sphere_bed(n, side, D_MIN, D_MAX, 3);
        // Bounding radii of 0.98-sphericity blocks exceed the equivalent radius by ~10 %.
        let bound: Vec<f64> = radii.iter().map(|r| 1.1 * r).collect();
        let mut broad = VerletPairs::new(&domain, 1.1 * 0.5 * D_MAX, 0.1 * D_MIN).unwrap();
        let mut travel = vec![0.0; n];
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(format!("{n}_grains"), |b| {
            b.iter(|| {
                // A travel beyond half the skin forces a rebuild every call.
                travel.iter_mut().for_each(|t| *t += 1.0);
                broad.update(&pos, &bound, &travel);
                black_box(broad.pairs().len())
            })
        });
        eprintln!(
            "broad phase {n} grains: {:.2} candidate pairs per grain",
            2.0 * broad.pairs().len() as f64 / n as f64
        );
    }
    g.finish();
}

criterion_group!(benches, bench_narrow, bench_broad);
criterion_main!(benches);

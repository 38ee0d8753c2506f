//! Narrow and broad phase costs on a dense bed of blocks (issue 2).
//!
//! `cargo bench --bench narrow_phase`. The bed: 2,000 near-spherical blocks (45 vertices,
//! 1.5-2.5 mm) brought to contact depths of about 1e-4 d (see `geometry::testing::packing`).
//! Warm steps move every grain by an oscillation of 2e-8 m and 1e-5 rad amplitude per step
//! scale (about 1e-5 of a grain size per step, PERFORMANCE.md) and reuse each pair's cache.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{DQuat, DVec3};
use quicksand::domain::Domain;
use quicksand::geometry::Pose;
use quicksand::geometry::narrow::{NarrowStats, Odometer, PairCache, narrow_block_block};
use quicksand::geometry::overlap_block_block::OverlapScratch;
use quicksand::geometry::testing::packing::{Packing, block_bed, sphere_bed};
use quicksand::geometry::testing::random_unit;
use quicksand::neighbor::{CandidatePair, VerletPairs};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

const D_MIN: f64 = 1.5e-3;
const D_MAX: f64 = 2.5e-3;

fn rel_pose(pk: &Packing, poses: &[Pose], p: &CandidatePair) -> Pose {
    let (i, j) = (p.i as usize, p.j as usize);
    let pb = Pose {
        rot: poses[j].rot,
        pos: poses[j].pos + pk.domain.image_shift(p.image),
    };
    poses[i].relative(&pb)
}

struct Motion {
    base: Vec<Pose>,
    amp: Vec<DVec3>,
    axis: Vec<DVec3>,
    phase: Vec<f64>,
}

impl Motion {
    fn new(pk: &Packing, seed: u64) -> Motion {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = pk.poses.len();
        Motion {
            base: pk.poses.clone(),
            amp: (0..n).map(|_| random_unit(&mut rng) * 2e-8).collect(),
            axis: (0..n).map(|_| random_unit(&mut rng)).collect(),
            phase: (0..n)
                .map(|_| rng.random::<f64>() * std::f64::consts::TAU)
                .collect(),
        }
    }

    /// Poses at step k (period 200 steps): each grain oscillates about its packed pose.
    fn poses_at(&self, k: u64, out: &mut [Pose], odo: &mut [Odometer]) {
        let w = std::f64::consts::TAU / 200.0;
        for i in 0..out.len() {
            let s = (w * k as f64 + self.phase[i]).sin();
            let pos = self.base[i].pos + self.amp[i] * s;
            let rot = self.base[i].rot
                * glam::DMat3::from_quat(DQuat::from_axis_angle(self.axis[i], 3e-4 * s));
            odo[i].travel += (pos - out[i].pos).length();
            odo[i].turn += 3e-4 * w * (w * k as f64 + self.phase[i]).cos().abs();
            out[i] = Pose { rot, pos };
        }
    }
}

fn bench_narrow(c: &mut Criterion) {
    let pk = block_bed(2000, 0.0192, D_MIN, D_MAX, 45, 1e-4, 42);
    let bound: Vec<f64> = pk.shapes.iter().map(|s| s.bounding_radius()).collect();
    let max_bound = bound.iter().copied().fold(0.0, f64::max);
    let skin = 0.1 * D_MIN;
    let mut broad = VerletPairs::new(&pk.domain, max_bound, skin).unwrap();
    let positions: Vec<DVec3> = pk.poses.iter().map(|p| p.pos).collect();
    broad.update(&positions, &bound, &vec![0.0; 2000]);
    let pairs = broad.pairs().to_vec();
    let mut scratch = OverlapScratch::new();
    let mut stats = NarrowStats::default();
    let odo0 = Odometer::default();
    // Classify pairs and report the bed's statistics.
    let (mut touching, mut apart) = (Vec::new(), Vec::new());
    let mut depths = Vec::new();
    for p in &pairs {
        let rel = rel_pose(&pk, &pk.poses, p);
        let mut cache = PairCache::new(rel.pos);
        match narrow_block_block(
            &pk.shapes[p.i as usize],
            &pk.shapes[p.j as usize],
            &rel,
            &odo0,
            &odo0,
            &mut cache,
            &mut scratch,
            &mut stats,
        ) {
            Some(o) => {
                depths.push(o.depth / 2e-3);
                touching.push(*p)
            }
            None => apart.push(*p),
        }
    }
    depths.sort_by(f64::total_cmp);
    eprintln!(
        "bed: {} grains, {} candidate pairs (skin {:.0e} m), {} touching ({:.2} contacts per grain), median depth/d {:.1e}, 90th percentile {:.1e}",
        pk.shapes.len(),
        pairs.len(),
        skin,
        touching.len(),
        2.0 * touching.len() as f64 / pk.shapes.len() as f64,
        depths[depths.len() / 2],
        depths[depths.len() * 9 / 10],
    );

    let mut g = c.benchmark_group("narrow_phase");
    g.sample_size(20);
    g.throughput(Throughput::Elements(pairs.len() as u64));
    g.bench_function("cold_all_candidates", |bch| {
        bch.iter(|| {
            let mut n = 0;
            for p in &pairs {
                let rel = rel_pose(&pk, &pk.poses, p);
                let mut cache = PairCache::new(rel.pos);
                n += narrow_block_block(
                    &pk.shapes[p.i as usize],
                    &pk.shapes[p.j as usize],
                    &rel,
                    &odo0,
                    &odo0,
                    &mut cache,
                    &mut scratch,
                    &mut stats,
                )
                .is_some() as usize;
            }
            black_box(n)
        })
    });
    for (name, set) in [
        ("warm_touching_pair_step", &touching),
        ("warm_separated_pair_step", &apart),
    ] {
        let motion = Motion::new(&pk, 7);
        let mut poses = pk.poses.clone();
        let mut odo = vec![Odometer::default(); poses.len()];
        let mut caches: Vec<PairCache> = set
            .iter()
            .map(|p| PairCache::new(rel_pose(&pk, &poses, p).pos))
            .collect();
        let mut k = 0u64;
        // Warm up the caches over a few steps first.
        let mut run_step = |k: u64,
                            poses: &mut Vec<Pose>,
                            odo: &mut Vec<Odometer>,
                            caches: &mut Vec<PairCache>,
                            stats: &mut NarrowStats| {
            motion.poses_at(k, poses, odo);
            let mut n = 0;
            for (p, cache) in set.iter().zip(caches.iter_mut()) {
                let rel = rel_pose(&pk, poses, p);
                let (i, j) = (p.i as usize, p.j as usize);
                n += narrow_block_block(
                    &pk.shapes[i],
                    &pk.shapes[j],
                    &rel,
                    &odo[i],
                    &odo[j],
                    cache,
                    &mut scratch,
                    stats,
                )
                .is_some() as usize;
            }
            n
        };
        for _ in 0..5 {
            run_step(k, &mut poses, &mut odo, &mut caches, &mut stats);
            k += 1;
        }
        let mut st = NarrowStats::default();
        g.throughput(Throughput::Elements(set.len() as u64));
        g.bench_function(name, |bch| {
            bch.iter(|| {
                k += 1;
                black_box(run_step(k, &mut poses, &mut odo, &mut caches, &mut st))
            })
        });
        eprintln!("{name}: {st:?}");
    }
    g.finish();
}

fn bench_broad(c: &mut Criterion) {
    let mut g = c.benchmark_group("broad_phase_rebuild");
    g.sample_size(10);
    for (n, side) in [(2000usize, 0.0192), (20000, 0.0576)] {
        let (domain, pos, radii): (Domain, Vec<DVec3>, Vec<f64>) =
            sphere_bed(n, side, D_MIN, D_MAX, 3);
        let bound: Vec<f64> = radii.iter().map(|r| 1.05 * r).collect();
        let mut broad = VerletPairs::new(&domain, 1.05 * 0.5 * D_MAX, 0.1 * D_MIN).unwrap();
        let mut travel = vec![0.0; n];
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(format!("{n}_grains"), |bch| {
            bch.iter(|| {
                // A travel beyond half the skin forces a rebuild every call.
                travel.iter_mut().for_each(|t| *t += 1.0);
                broad.update(&pos, &bound, &travel);
                black_box(broad.pairs().len())
            })
        });
        eprintln!(
            "broad phase {n} grains: {} candidate pairs",
            broad.pairs().len()
        );
    }
    g.finish();
}

criterion_group!(benches, bench_narrow, bench_broad);
criterion_main!(benches);

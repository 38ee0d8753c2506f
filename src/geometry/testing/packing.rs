//! A dense bed of blocks for benchmarks and tests, built geometrically (no dynamics): spheres
//! of the grains' equivalent diameters rain into a periodic box by position-based projection,
//! then each sphere becomes a randomly oriented block and a second projection pass, on the
//! blocks' true overlaps, brings every contact to a small target depth under a slow downward
//! drift. The result has the pair statistics of a settled deposit (a few touching pairs per
//! grain at depths of order 1e-4 d, and near misses) without needing the DEM engine.

use crate::domain::Domain;
use crate::geometry::narrow::{NarrowStats, Odometer, PairCache, narrow_block_block};
use crate::geometry::overlap_block_block::OverlapScratch;
use crate::geometry::{Polyhedron, Pose};
use crate::neighbor::VerletPairs;
use glam::{DMat3, DVec3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A bed of blocks: domain (periodic in x and y, base wall at z = 0), one shape per grain
/// (centroid at its origin), and poses.
pub struct Packing {
    pub domain: Domain,
    pub shapes: Vec<Polyhedron>,
    pub poses: Vec<Pose>,
}

/// Rains `n` spheres of diameters uniform in `[d_min, d_max]` into a periodic square box of
/// side `side` and returns their centres and radii.
pub fn sphere_bed(
    n: usize,
    side: f64,
    d_min: f64,
    d_max: f64,
    seed: u64,
) -> (Domain, Vec<DVec3>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let radii: Vec<f64> = (0..n)
        .map(|_| 0.5 * (d_min + (d_max - d_min) * rng.random::<f64>()))
        .collect();
    let spacing = 1.05 * d_max;
    let per_side = (side / spacing).floor().max(1.0) as usize;
    let layers = n.div_ceil(per_side * per_side);
    let height = (layers as f64 + 2.0) * spacing;
    let domain = Domain::new(
        DVec3::ZERO,
        DVec3::new(side, side, height),
        [true, true, false],
    )
    .expect("positive box");
    let mut pos: Vec<DVec3> = (0..n)
        .map(|i| {
            let (ix, iy, iz) = (
                i % per_side,
                (i / per_side) % per_side,
                i / (per_side * per_side),
            );
            DVec3::new(
                (ix as f64 + 0.5 + 0.1 * (rng.random::<f64>() - 0.5)) * side / per_side as f64,
                (iy as f64 + 0.5 + 0.1 * (rng.random::<f64>() - 0.5)) * side / per_side as f64,
                (iz as f64 + 0.5) * spacing,
            )
        })
        .collect();
    let mut broad = VerletPairs::new(&domain, 0.5 * d_max, 0.2 * d_min).expect("box fits");
    let mut travel = vec![0.0; n];
    let mut push = vec![DVec3::ZERO; n];
    let iterations = 3000;
    for it in 0..iterations {
        // Drift down fast, then ever more slowly so that the final overlaps are tiny.
        let frac = it as f64 / iterations as f64;
        let drift = 0.04 * d_max * (1.0 - frac).powi(3) + 1e-7 * d_max;
        broad.update(&pos, &radii, &travel);
        push.iter_mut().for_each(|p| *p = -DVec3::Z * drift);
        for p in broad.pairs() {
            let (i, j) = (p.i as usize, p.j as usize);
            let d = pos[j] + domain.image_shift(p.image) - pos[i];
            let reach = radii[i] + radii[j];
            let l2 = d.length_squared();
            if l2 < reach * reach && l2 > 0.0 {
                let l = l2.sqrt();
                let corr = 0.5 * (reach - l) * d / l;
                push[i] -= 0.5 * corr;
                push[j] += 0.5 * corr;
            }
        }
        for i in 0..n {
            let mut x = pos[i] + push[i];
            x.z = x.z.max(radii[i]);
            travel[i] += (x - pos[i]).length();
            pos[i] = domain.wrap(x).0;
        }
    }
    (domain, pos, radii)
}

/// A bed of `n` blocks (`vertices` lattice points each, see [`super::random_block`]) of
/// equivalent diameters uniform in `[d_min, d_max]`, contacts brought to depths of about
/// `target` x diameter.
pub fn block_bed(
    n: usize,
    side: f64,
    d_min: f64,
    d_max: f64,
    vertices: usize,
    target: f64,
    seed: u64,
) -> Packing {
    let (domain, mut pos, radii) = sphere_bed(n, side, d_min, d_max, seed);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5bd1e995);
    let shapes: Vec<Polyhedron> = (0..n)
        .map(|i| super::random_block(seed.wrapping_mul(1_000_003) + i as u64, vertices, radii[i]))
        .collect();
    let rots: Vec<DMat3> = (0..n)
        .map(|_| DMat3::from_quat(super::random_rotation(&mut rng)))
        .collect();
    let bound: Vec<f64> = shapes.iter().map(|s| s.bounding_radius()).collect();
    let max_bound = bound.iter().copied().fold(0.0, f64::max);
    let mut broad = VerletPairs::new(&domain, max_bound, 0.05 * d_min).expect("box fits");
    let mut travel = vec![0.0; n];
    let mut push = vec![DVec3::ZERO; n];
    let mut scratch = OverlapScratch::new();
    let mut stats = NarrowStats::default();
    let odo = Odometer::default();
    let d_mean = 0.5 * (d_min + d_max);
    let mut caches: Vec<PairCache> = Vec::new();
    let iterations = 400;
    for it in 0..iterations {
        let frac = it as f64 / iterations as f64;
        let drift = 2e-3 * d_mean * (1.0 - frac).powi(4) + 0.2 * target * d_mean;
        if broad.update(&pos, &bound, &travel) {
            caches.clear();
            caches.extend(
                broad
                    .pairs()
                    .iter()
                    .map(|p| PairCache::new(pos[p.j as usize] - pos[p.i as usize])),
            );
        }
        push.iter_mut().for_each(|p| *p = -DVec3::Z * drift);
        for (p, cache) in broad.pairs().iter().zip(caches.iter_mut()) {
            let (i, j) = (p.i as usize, p.j as usize);
            let pa = Pose {
                rot: rots[i],
                pos: pos[i],
            };
            let pb = Pose {
                rot: rots[j],
                pos: pos[j] + domain.image_shift(p.image),
            };
            let rel = pa.relative(&pb);
            // Positions move every iteration: never skip on a stale gap.
            cache.gap = 0.0;
            if let Some(o) = narrow_block_block(
                &shapes[i],
                &shapes[j],
                &rel,
                &odo,
                &odo,
                cache,
                &mut scratch,
                &mut stats,
            ) {
                let excess = o.depth - target * d_mean;
                if excess > 0.0 {
                    // Over-relaxed Jacobi projection: each grain takes 0.4 of the excess.
                    let corr = 0.8 * excess * (rots[i] * o.normal);
                    push[i] -= 0.5 * corr;
                    push[j] += 0.5 * corr;
                }
            }
        }
        for i in 0..n {
            // Base wall: lift the block so that its lowest vertex sits at the target depth.
            let low = shapes[i].support_scan(-(rots[i].transpose() * DVec3::Z));
            let zlow = (rots[i] * shapes[i].vertices()[low as usize]).z + pos[i].z + push[i].z;
            if zlow < -target * d_mean {
                push[i].z += -target * d_mean - zlow;
            }
            let x = pos[i] + push[i];
            travel[i] += (x - pos[i]).length();
            pos[i] = domain.wrap(x).0;
        }
    }
    let poses = (0..n)
        .map(|i| Pose {
            rot: rots[i],
            pos: pos[i],
        })
        .collect();
    Packing {
        domain,
        shapes,
        poses,
    }
}

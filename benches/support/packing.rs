//! Beds for the narrow-phase benchmark and profile, built geometrically (no dynamics): spheres
//! of the grains' equivalent diameters rain into a periodic box by position-based projection;
//! block pairs are then placed on that bed's contact network ([`dense_pair_set`]). This gives
//! the narrow phase the pair statistics of a settled bed without settling one: the bed's
//! contacts and near misses, at stated overlap depths (m). It stands on the box ([`Domain`])
//! and the Verlet pair list of the library, so it lives beside its users
//! (`benches/narrow_phase.rs`, `examples/profile_overlap.rs`, each through
//! `#[path = ...] mod packing;`), not in `geometry`.

use glam::{DMat3, DVec3};
use quicksand::domain::Domain;
use quicksand::geometry::overlap_block_block::OverlapScratch;
use quicksand::geometry::{Polyhedron, Pose};
use quicksand::neighbor::VerletPairs;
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

/// One block pair placed for a benchmark: B posed by `rel` in A's frame.
#[derive(Debug, Clone, Copy)]
pub struct PlacedPair {
    pub i: u32,
    pub j: u32,
    pub rel: Pose,
}

/// Block pairs with the contact network of a dense bed: the candidate pairs of a rained
/// sphere bed, each sphere replaced by a randomly oriented block of the same equivalent
/// diameter. Pairs whose blocks overlap are moved along their centre line until the overlap
/// depth is `depth_lo..depth_hi` x diameter (log-uniform); the others keep the bed's spacing.
/// Each pair is placed on its own, so the set is not one consistent packing, but every pair
/// has the geometry of a contact (or near miss) of a settled bed at the stated depth.
pub struct PairSet {
    pub shapes: Vec<Polyhedron>,
    pub touching: Vec<PlacedPair>,
    pub apart: Vec<PlacedPair>,
    /// Candidate pairs per grain in the bed (Verlet skin 0.1 d_min).
    pub candidates_per_grain: f64,
}

/// See [`PairSet`]. `make_block(index, diameter)` supplies the grain shapes.
pub fn dense_pair_set(
    n: usize,
    side: f64,
    d_min: f64,
    d_max: f64,
    depth_range: (f64, f64),
    seed: u64,
    make_block: impl Fn(u64, f64) -> Polyhedron + Sync,
) -> PairSet {
    use rayon::prelude::*;
    let (domain, pos, radii) = sphere_bed(n, side, d_min, d_max, seed);
    let shapes: Vec<Polyhedron> = (0..n)
        .into_par_iter()
        .map(|i| make_block(i as u64, 2.0 * radii[i]))
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5bd1e995);
    let poses: Vec<Pose> = (0..n)
        .map(|i| Pose {
            rot: DMat3::from_quat(quicksand::geometry::testing::random_rotation(&mut rng)),
            pos: pos[i],
        })
        .collect();
    let bound: Vec<f64> = shapes.iter().map(|s| s.bounding_radius()).collect();
    let max_bound = bound.iter().copied().fold(0.0, f64::max);
    let mut broad = VerletPairs::new(&domain, max_bound, 0.1 * d_min).expect("box fits");
    broad.update(&pos, &bound, &vec![0.0; n]);
    let depths: Vec<f64> = (0..broad.pairs().len())
        .map(|_| {
            let t: f64 = rng.random();
            depth_range.0 * (depth_range.1 / depth_range.0).powf(t)
        })
        .collect();
    let placed: Vec<(bool, PlacedPair)> = broad
        .pairs()
        .par_iter()
        .zip(depths.par_iter())
        .map_init(OverlapScratch::new, |scratch, (p, &want)| {
            let (i, j) = (p.i as usize, p.j as usize);
            let pb = Pose {
                rot: poses[j].rot,
                pos: poses[j].pos + domain.image_shift(p.image),
            };
            let rel = poses[i].relative(&pb);
            let depth_at = |t: f64, scratch: &mut OverlapScratch| -> f64 {
                let r = Pose {
                    rot: rel.rot,
                    pos: rel.pos.normalize() * t,
                };
                let mut h = [0, 0];
                let g = quicksand::geometry::gjk::gjk_distance(
                    &shapes[i], &shapes[j], &r, r.pos, &mut h, 1e-9,
                );
                if !g.intersecting {
                    return -g.distance;
                }
                match quicksand::geometry::overlap_block_block::overlap_block_block(
                    &shapes[i], &shapes[j], &r, g.axis, &mut h, scratch,
                ) {
                    quicksand::geometry::overlap_block_block::SlabOutcome::Overlapping(o) => {
                        o.depth
                    }
                    _ => 0.0,
                }
            };
            let dist = rel.pos.length();
            if depth_at(dist, scratch) <= 0.0 {
                return (
                    false,
                    PlacedPair {
                        i: p.i,
                        j: p.j,
                        rel,
                    },
                );
            }
            let target =
                want * 0.5 * (shapes[i].equivalent_diameter() + shapes[j].equivalent_diameter());
            let (mut lo, mut hi) = (0.5 * dist, bound[i] + bound[j]);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if depth_at(mid, scratch) > target {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let t = 0.5 * (lo + hi);
            let rel = Pose {
                rot: rel.rot,
                pos: rel.pos.normalize() * t,
            };
            (
                true,
                PlacedPair {
                    i: p.i,
                    j: p.j,
                    rel,
                },
            )
        })
        .collect();
    let candidates_per_grain = 2.0 * placed.len() as f64 / n as f64;
    let (mut touching, mut apart) = (Vec::new(), Vec::new());
    for (t, p) in placed {
        if t {
            touching.push(p);
        } else {
            apart.push(p);
        }
    }
    PairSet {
        shapes,
        touching,
        apart,
        candidates_per_grain,
    }
}

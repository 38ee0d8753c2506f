//! Fixed-stride neighbour lists built from a [`CellGrid`], and their brute-force twin.

use super::CellGrid;
use crate::domain::{Domain, Image};
use glam::DVec3;
use rayon::prelude::*;

/// One neighbour `j` of a point `i`, seen through `image`: its position is
/// `x_j + domain.image_shift(image)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Neighbor {
    pub j: u32,
    pub image: Image,
}

/// Neighbours of every point, `stride` slots per point, filled in the grid's fixed order.
///
/// A *full* list holds every neighbour of each point (for gather loops: fluid sums); a *half*
/// list holds only `j > i` (each unordered pair once: grain pairs).
#[derive(Debug, Clone, Default)]
pub struct NeighborList {
    stride: usize,
    counts: Vec<u32>,
    slots: Vec<Neighbor>,
}

impl NeighborList {
    /// An empty list; slots are sized on the first build.
    pub fn new() -> NeighborList {
        NeighborList {
            stride: 16,
            counts: Vec::new(),
            slots: Vec::new(),
        }
    }

    /// Rebuilds the list for `positions` (wrapped along periodic axes). A pair enters when
    /// `accept(i, j, r2)` holds, `r2` being the squared distance of that image, and always
    /// only if `r2 < cutoff^2` of the grid. With `half`, only `j > i` is kept.
    ///
    /// The grid must have been binned with the same positions.
    pub fn build(
        &mut self,
        grid: &CellGrid,
        positions: &[DVec3],
        half: bool,
        accept: impl Fn(u32, u32, f64) -> bool + Sync,
    ) {
        let n = positions.len();
        let cut2 = grid.cutoff() * grid.cutoff();
        let domain = *grid.domain();
        self.counts.resize(n, 0);
        loop {
            let stride = self.stride;
            if self.slots.len() < n * stride {
                self.slots.resize(
                    n * stride,
                    Neighbor {
                        j: 0,
                        image: Image::IDENTITY,
                    },
                );
            }
            let overflow = self
                .slots
                .par_chunks_mut(stride)
                .zip(self.counts.par_iter_mut())
                .enumerate()
                .map(|(i, (slots, count))| {
                    let xi = positions[i];
                    let mut k = 0usize;
                    let mut needed = 0usize;
                    grid.for_each_candidate(xi, |j, image| {
                        if (half && j as usize <= i)
                            || (!half && j as usize == i && image == Image::IDENTITY)
                        {
                            return;
                        }
                        let xj = positions[j as usize] + domain.image_shift(image);
                        let r2 = (xi - xj).length_squared();
                        if r2 < cut2 && accept(i as u32, j, r2) {
                            if k < stride {
                                slots[k] = Neighbor { j, image };
                                k += 1;
                            }
                            needed += 1;
                        }
                    });
                    *count = k as u32;
                    needed
                })
                .max()
                .unwrap_or(0);
            if overflow <= self.stride {
                break;
            }
            // Rare: a denser region than the slots allow. Grow and redo the whole build so
            // that the order stays the grid's.
            self.stride = overflow.next_power_of_two();
        }
    }

    /// Number of points the list was built for.
    pub fn len(&self) -> usize {
        self.counts.len()
    }

    /// True when built for no point.
    pub fn is_empty(&self) -> bool {
        self.counts.is_empty()
    }

    /// The neighbours of point `i`.
    #[inline]
    pub fn of(&self, i: usize) -> &[Neighbor] {
        let s = i * self.stride;
        &self.slots[s..s + self.counts[i] as usize]
    }

    /// Total number of entries.
    pub fn total(&self) -> usize {
        self.counts.iter().map(|&c| c as usize).sum()
    }
}

/// The reference: every image of every point checked against every other point, `O(N^2)`.
/// Returns, per point, its neighbours sorted by `(j, image)`.
pub fn brute_force_neighbors(
    domain: &Domain,
    positions: &[DVec3],
    cutoff: f64,
    half: bool,
) -> Vec<Vec<Neighbor>> {
    let cut2 = cutoff * cutoff;
    let periodic = domain.periodic();
    let range = |k: usize| if periodic[k] { -1..=1 } else { 0..=0 };
    (0..positions.len())
        .map(|i| {
            let mut out = Vec::new();
            for (j, &xj) in positions.iter().enumerate() {
                if half && j <= i {
                    continue;
                }
                for sz in range(2) {
                    for sy in range(1) {
                        for sx in range(0) {
                            let image = Image::from_periods([sx, sy, sz]);
                            if j == i && image == Image::IDENTITY {
                                continue;
                            }
                            let d = positions[i] - (xj + domain.image_shift(image));
                            if d.length_squared() < cut2 {
                                out.push(Neighbor { j: j as u32, image });
                            }
                        }
                    }
                }
            }
            out.sort();
            out
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_points(domain: &Domain, n: usize, seed: u64) -> Vec<DVec3> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (lo, len) = (domain.lo(), domain.lengths());
        (0..n)
            .map(|_| {
                lo + DVec3::new(
                    rng.random::<f64>() * len.x,
                    rng.random::<f64>() * len.y,
                    rng.random::<f64>() * len.z,
                )
            })
            .collect()
    }

    fn check_against_brute(domain: Domain, cutoff: f64, half: bool, n: usize) {
        check_subdivided(domain, cutoff, half, n, 1);
    }

    fn check_subdivided(domain: Domain, cutoff: f64, half: bool, n: usize, reach: usize) {
        let pos = random_points(&domain, n, 7);
        let mut grid = CellGrid::subdivided(&domain, cutoff, reach).unwrap();
        grid.bin(&pos);
        let mut list = NeighborList::new();
        list.build(&grid, &pos, half, |_, _, _| true);
        let brute = brute_force_neighbors(&domain, &pos, cutoff, half);
        let mut total = 0;
        for (i, b) in brute.iter().enumerate() {
            let mut got = list.of(i).to_vec();
            got.sort();
            assert_eq!(&got, b, "point {i}");
            total += b.len();
        }
        assert!(total > n, "test must exercise real neighbours, got {total}");
    }

    #[test]
    fn matches_brute_force_periodic_xy() {
        let d = Domain::new(
            DVec3::ZERO,
            DVec3::new(0.048, 0.048, 0.06),
            [true, true, false],
        )
        .unwrap();
        check_against_brute(d, 0.01, false, 1500);
        check_against_brute(d, 0.01, true, 1500);
    }

    #[test]
    fn matches_brute_force_fully_periodic_minimal_box() {
        // Exactly three cells per axis.
        let d = Domain::new(DVec3::splat(-0.5), DVec3::splat(0.5), [true; 3]).unwrap();
        check_against_brute(d, 1.0 / 3.0, false, 300);
        check_against_brute(d, 1.0 / 3.0, true, 300);
    }

    #[test]
    fn matches_brute_force_with_two_cells_per_periodic_axis() {
        // A 24 mm deposit side with the fluid's 11 mm cutoff: two cells across x and y, the
        // other cell seen through two images.
        let d = Domain::new(
            DVec3::ZERO,
            DVec3::new(0.024, 0.024, 0.05),
            [true, true, false],
        )
        .unwrap();
        assert_eq!(CellGrid::new(&d, 0.011).unwrap().dims()[..2], [2, 2]);
        check_against_brute(d, 0.011, false, 400);
        check_against_brute(d, 0.011, true, 400);
        let full = Domain::new(DVec3::ZERO, DVec3::splat(0.024), [true; 3]).unwrap();
        check_against_brute(full, 0.011, false, 300);
    }

    #[test]
    fn subdivided_grids_match_brute_force() {
        let d = Domain::new(
            DVec3::ZERO,
            DVec3::new(0.024, 0.03, 0.05),
            [true, true, false],
        )
        .unwrap();
        for reach in [2, 3] {
            check_subdivided(d, 0.011, false, 500, reach);
            check_subdivided(d, 0.011, true, 500, reach);
        }
        let full = Domain::new(DVec3::ZERO, DVec3::splat(0.0221), [true; 3]).unwrap();
        check_subdivided(full, 0.011, false, 300, 2);
    }

    #[test]
    fn points_outside_a_walled_axis_are_still_found() {
        let d = Domain::new(DVec3::ZERO, DVec3::ONE, [false; 3]).unwrap();
        let mut pos = random_points(&d, 400, 3);
        // Dummy wall particles sit below the box.
        for p in pos.iter_mut().take(50) {
            p.z = -0.05 - p.z * 0.1;
        }
        let cutoff = 0.12;
        let mut grid = CellGrid::new(&d, cutoff).unwrap();
        grid.bin(&pos);
        let mut list = NeighborList::new();
        list.build(&grid, &pos, false, |_, _, _| true);
        let brute = brute_force_neighbors(&d, &pos, cutoff, false);
        for (i, b) in brute.iter().enumerate() {
            let mut got = list.of(i).to_vec();
            got.sort();
            assert_eq!(&got, b);
        }
    }

    #[test]
    fn short_period_is_refused_with_numbers() {
        let d = Domain::new(
            DVec3::ZERO,
            DVec3::new(0.019, 0.048, 0.1),
            [true, true, false],
        )
        .unwrap();
        let e = CellGrid::new(&d, 0.01).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("axis x") && msg.contains("0.02 m"), "{msg}");
    }

    #[test]
    fn overflowing_stride_grows_and_stays_complete() {
        let d = Domain::new(DVec3::ZERO, DVec3::ONE, [true; 3]).unwrap();
        let pos = random_points(&d, 3000, 11);
        let cutoff = 0.2; // about 100 neighbours each, far over the initial stride
        let mut grid = CellGrid::new(&d, cutoff).unwrap();
        grid.bin(&pos);
        let mut list = NeighborList::new();
        list.build(&grid, &pos, false, |_, _, _| true);
        let brute = brute_force_neighbors(&d, &pos, cutoff, false);
        let total: usize = brute.iter().map(Vec::len).sum();
        assert_eq!(list.total(), total);
    }
}

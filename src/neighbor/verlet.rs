//! Broad phase for grains: candidate pairs within a Verlet skin, rebuilt only when needed.
//!
//! A pair of grains is a candidate when their bounding spheres come within `skin` of each
//! other. The list stays valid (no touching pair missing) until some grain has travelled more
//! than `skin / 2` since the build, so it is rebuilt only then; travel is read from each
//! grain's odometer, which needs no unwrapping across periodic faces. Building is a cell-grid
//! pass, linear in the number of grains.

use super::{CellGrid, GridError, NeighborList};
use crate::domain::{Domain, Image};
use glam::DVec3;

/// One candidate pair `i < j`, `j` seen through `image`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct CandidatePair {
    pub i: u32,
    pub j: u32,
    pub image: Image,
}

/// Candidate pairs of grains with bounding radii, kept with a Verlet skin.
#[derive(Debug, Clone)]
pub struct VerletPairs {
    grid: CellGrid,
    list: NeighborList,
    skin: f64,
    travel_at_build: Vec<f64>,
    pairs: Vec<CandidatePair>,
    builds: u64,
}

impl VerletPairs {
    /// A broad phase for grains of bounding radius at most `max_radius` (m) with `skin` (m).
    pub fn new(domain: &Domain, max_radius: f64, skin: f64) -> Result<VerletPairs, GridError> {
        if !(skin.is_finite() && skin > 0.0) {
            return Err(GridError::BadCutoff(skin));
        }
        Ok(VerletPairs {
            grid: CellGrid::new(domain, 2.0 * max_radius + skin)?,
            list: NeighborList::new(),
            skin,
            travel_at_build: Vec::new(),
            pairs: Vec::new(),
            builds: 0,
        })
    }

    /// Rebuilds the pairs if any grain travelled more than half the skin since the last build
    /// (or if the grain count changed). `positions` are wrapped into the domain, `radii` are
    /// bounding radii about the positions, `travel` the grains' path-length odometers (m).
    /// Returns whether a rebuild happened.
    pub fn update(&mut self, positions: &[DVec3], radii: &[f64], travel: &[f64]) -> bool {
        let n = positions.len();
        let stale = self.travel_at_build.len() != n
            || travel
                .iter()
                .zip(&self.travel_at_build)
                .any(|(t, t0)| t - t0 > 0.5 * self.skin);
        if !stale {
            return false;
        }
        self.grid.bin(positions);
        let skin = self.skin;
        self.list.build(&self.grid, positions, true, |i, j, r2| {
            let reach = radii[i as usize] + radii[j as usize] + skin;
            r2 < reach * reach
        });
        self.pairs.clear();
        for i in 0..n {
            for nb in self.list.of(i) {
                self.pairs.push(CandidatePair {
                    i: i as u32,
                    j: nb.j,
                    image: nb.image,
                });
            }
        }
        self.travel_at_build.clear();
        self.travel_at_build.extend_from_slice(travel);
        self.builds += 1;
        true
    }

    /// The candidate pairs, sorted by `i` then in the grid's order.
    pub fn pairs(&self) -> &[CandidatePair] {
        &self.pairs
    }

    /// Number of rebuilds so far.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// The skin (m).
    pub fn skin(&self) -> f64 {
        self.skin
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deposit_box() -> Domain {
        Domain::new(
            DVec3::ZERO,
            DVec3::new(0.048, 0.048, 0.05),
            [true, true, false],
        )
        .unwrap()
    }

    #[test]
    fn pairs_across_each_periodic_face_and_the_corner_are_found_once() {
        let d = deposit_box();
        let (l, z) = (0.048, 0.01);
        let e = 0.0004; // each grain 0.4 mm from the face: 0.8 mm apart through it
        let cases = [
            (
                "x face",
                DVec3::new(e, 0.02, z),
                DVec3::new(l - e, 0.02, z),
                [-1, 0, 0],
            ),
            (
                "y face",
                DVec3::new(0.02, l - e, z),
                DVec3::new(0.02, e, z),
                [0, 1, 0],
            ),
            (
                "xy corner",
                DVec3::new(e, e, z),
                DVec3::new(l - e, l - e, z),
                [-1, -1, 0],
            ),
        ];
        for (name, p0, p1, periods) in cases {
            let mut vp = VerletPairs::new(&d, 0.001, 0.0002).unwrap();
            vp.update(&[p0, p1], &[0.001, 0.001], &[0.0, 0.0]);
            assert_eq!(vp.pairs().len(), 1, "{name}: {:?}", vp.pairs());
            let p = vp.pairs()[0];
            assert_eq!((p.i, p.j), (0, 1));
            assert_eq!(p.image.periods(), periods, "{name}");
            let shifted = p1 + d.image_shift(p.image);
            assert!(((shifted - p0).length() - (d.min_image(p1 - p0)).length()).abs() < 1e-15);
        }
    }

    #[test]
    fn rebuilds_only_after_half_a_skin_of_travel() {
        let d = deposit_box();
        let mut vp = VerletPairs::new(&d, 0.001, 0.0002).unwrap();
        let pos = [DVec3::new(0.01, 0.01, 0.01), DVec3::new(0.0121, 0.01, 0.01)];
        let r = [0.001, 0.001];
        assert!(vp.update(&pos, &r, &[0.0, 0.0]));
        assert_eq!(vp.pairs().len(), 1);
        assert!(!vp.update(&pos, &r, &[0.00009, 0.0]));
        assert!(vp.update(&pos, &r, &[0.00011, 0.0]));
        assert_eq!(vp.builds(), 2);
    }
}

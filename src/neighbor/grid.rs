//! Binning of points into cells (counting sort), with periodic wrap of cell indices.

use crate::domain::{Domain, Image};
use glam::DVec3;

/// Error sizing a [`CellGrid`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// The cutoff is not a positive finite length.
    #[error("neighbour cutoff must be a positive finite length, got {0} m")]
    BadCutoff(f64),
    /// A periodic side too short for the cutoff.
    #[error(
        "periodic axis {axis} is {length} m long, shorter than 2 x cutoff = {min} m: a neighbour \
         would be seen through more than one image; enlarge the box or reduce the cutoff"
    )]
    PeriodTooShort { axis: char, length: f64, min: f64 },
}

/// A uniform grid of cells at least `cutoff` wide over the domain.
///
/// Along non-periodic axes points outside the box are clamped into the edge cells (correct,
/// because clamping never separates two points by more than one cell when they are closer than
/// a cell width).
#[derive(Debug, Clone)]
pub struct CellGrid {
    domain: Domain,
    cutoff: f64,
    /// Cells per cutoff: cells are at least `cutoff / reach` wide and the stencil spans
    /// `reach` cells each way.
    reach: usize,
    dims: [usize; 3],
    inv_cell: DVec3,
    /// `cell_start[c]..cell_start[c + 1]` indexes `sorted` for cell `c`.
    cell_start: Vec<u32>,
    /// Point indices sorted by cell, ascending index within a cell.
    sorted: Vec<u32>,
    cell_of: Vec<u32>,
}

impl CellGrid {
    /// A grid for pairs closer than `cutoff` (m) in `domain`.
    pub fn new(domain: &Domain, cutoff: f64) -> Result<CellGrid, GridError> {
        CellGrid::subdivided(domain, cutoff, 1)
    }

    /// A grid of cells `cutoff / reach` wide, searched `reach` cells each way (a stencil of
    /// `(2 reach + 1)^3` cells): for dense points, fewer candidates per query (a stencil of
    /// 125 cells of half the cutoff covers 2.4 times less volume than 27 cells of the cutoff).
    pub fn subdivided(domain: &Domain, cutoff: f64, reach: usize) -> Result<CellGrid, GridError> {
        if !(cutoff.is_finite() && cutoff > 0.0) {
            return Err(GridError::BadCutoff(cutoff));
        }
        let reach = reach.max(1);
        let len = domain.lengths();
        let mut dims = [1usize; 3];
        for (k, axis) in ['x', 'y', 'z'].into_iter().enumerate() {
            if domain.periodic()[k] && len[k] < 2.0 * cutoff * (1.0 - 1e-12) {
                return Err(GridError::PeriodTooShort {
                    axis,
                    length: len[k],
                    min: 2.0 * cutoff,
                });
            }
            let n = (len[k] * reach as f64 / cutoff).floor().max(1.0);
            // A period of twice the cutoff suffices (checked above): the stencil's 2 reach + 1
            // consecutive cell offsets then map to distinct (cell, image) pairs, wrapping at
            // most once, and of two images one period apart at most one lies within the
            // cutoff.
            // Cap the count so that huge sparse boxes do not allocate absurd grids.
            dims[k] = (n as usize).min(1 << 10);
        }
        let inv_cell = DVec3::new(
            dims[0] as f64 / len.x,
            dims[1] as f64 / len.y,
            dims[2] as f64 / len.z,
        );
        Ok(CellGrid {
            domain: *domain,
            cutoff,
            reach,
            dims,
            inv_cell,
            cell_start: vec![0; dims[0] * dims[1] * dims[2] + 1],
            sorted: Vec::new(),
            cell_of: Vec::new(),
        })
    }

    /// The cutoff (m) the grid was sized for.
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }

    /// The domain the grid covers.
    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    /// Cells per axis.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    fn cell_coords(&self, x: DVec3) -> [usize; 3] {
        let rel = (x - self.domain.lo()) * self.inv_cell;
        let mut c = [0usize; 3];
        for k in 0..3 {
            let v = rel[k].floor();
            c[k] = if v <= 0.0 {
                0
            } else {
                (v as usize).min(self.dims[k] - 1)
            };
        }
        c
    }

    fn linear(&self, c: [usize; 3]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Bins the points (counting sort; reuses its buffers).
    ///
    /// Positions along periodic axes must already be wrapped into the box
    /// ([`Domain::wrap`]); others may lie anywhere.
    pub fn bin(&mut self, positions: &[DVec3]) {
        let ncell = self.cell_start.len() - 1;
        self.cell_of.clear();
        self.cell_of.reserve(positions.len());
        self.cell_start.iter_mut().for_each(|s| *s = 0);
        for &x in positions {
            let c = self.linear(self.cell_coords(x));
            self.cell_of.push(c as u32);
            self.cell_start[c + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.sorted.clear();
        self.sorted.resize(positions.len(), 0);
        // A running cursor per cell; reusing `cell_start` shifted by one keeps this alloc-free.
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.cell_start[c as usize];
            self.sorted[*slot as usize] = i as u32;
            *slot += 1;
        }
        // The cursors now hold each cell's end; shift back to starts.
        for c in (1..=ncell).rev() {
            self.cell_start[c] = self.cell_start[c - 1];
        }
        self.cell_start[0] = 0;
    }

    /// Calls `f(j, image)` for every point `j` in the 27 cells around `x` (each periodic image
    /// at most once), in a fixed order. `image` is the image of `j` whose position is
    /// `x_j + domain.image_shift(image)`. Distances are not checked here.
    #[inline]
    pub fn for_each_candidate(&self, x: DVec3, mut f: impl FnMut(u32, Image)) {
        let c = self.cell_coords(x);
        let periodic = self.domain.periodic();
        let r = self.reach as i64;
        let mut lo = [0i64; 3];
        let mut hi = [0i64; 3];
        for k in 0..3 {
            let ck = c[k] as i64;
            let n = self.dims[k] as i64;
            if periodic[k] {
                lo[k] = ck - r;
                hi[k] = ck + r;
            } else {
                lo[k] = (ck - r).max(0);
                hi[k] = (ck + r).min(n - 1);
            }
        }
        for cz in lo[2]..=hi[2] {
            let (wz, sz) = wrap_index(cz, self.dims[2] as i64);
            for cy in lo[1]..=hi[1] {
                let (wy, sy) = wrap_index(cy, self.dims[1] as i64);
                for cx in lo[0]..=hi[0] {
                    let (wx, sx) = wrap_index(cx, self.dims[0] as i64);
                    let cell = self.linear([wx, wy, wz]);
                    let image = Image::from_periods([sx, sy, sz]);
                    let (s, e) = (self.cell_start[cell], self.cell_start[cell + 1]);
                    for &j in &self.sorted[s as usize..e as usize] {
                        f(j, image);
                    }
                }
            }
        }
    }
}

/// A cell index wrapped into `0..n`, with the period shift that the wrap implies for the point
/// found there (`-1` below the box, `+1` above).
#[inline]
fn wrap_index(c: i64, n: i64) -> (usize, i32) {
    if c < 0 {
        ((c + n) as usize, -1)
    } else if c >= n {
        ((c - n) as usize, 1)
    } else {
        (c as usize, 0)
    }
}

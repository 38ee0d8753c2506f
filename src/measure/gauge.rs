//! A strain gauge inside the skeleton: two groups of grains, each chosen by its centroids'
//! heights when marked, whose mean heights give the gauge's length. It reads the vertical
//! strain of the layer between them, free of what happens at a loading plate or a wall (its
//! few contacts, a rough top), as an extensometer between two buried markers would.

use crate::dem::DemSystem;

/// Two groups of grains and their mean heights when marked.
#[derive(Debug, Clone, PartialEq)]
pub struct Gauge {
    lower: Vec<usize>,
    upper: Vec<usize>,
    /// The groups' mean heights when marked (m).
    pub marks: (f64, f64),
}

/// The mean height (m) of `grains` (0 for none).
fn mean_height(dem: &DemSystem, grains: &[usize]) -> f64 {
    let p = &dem.state().position;
    grains.iter().map(|&k| p[k].z).sum::<f64>() / grains.len().max(1) as f64
}

impl Gauge {
    /// The gauge of the grains of `dem` whose centroids lie in the heights `lower` and
    /// `upper` (m, each `[lo, hi)`) now.
    pub fn mark(dem: &DemSystem, lower: (f64, f64), upper: (f64, f64)) -> Gauge {
        let p = &dem.state().position;
        let group = |(lo, hi): (f64, f64)| -> Vec<usize> {
            (0..p.len())
                .filter(|&k| p[k].z >= lo && p[k].z < hi)
                .collect()
        };
        let (lower, upper) = (group(lower), group(upper));
        let marks = (mean_height(dem, &lower), mean_height(dem, &upper));
        Gauge {
            lower,
            upper,
            marks,
        }
    }

    /// Grains in the lower and upper groups.
    pub fn counts(&self) -> (usize, usize) {
        (self.lower.len(), self.upper.len())
    }

    /// The gauge's length now (m): the difference of the groups' mean heights.
    pub fn length(&self, dem: &DemSystem) -> f64 {
        mean_height(dem, &self.upper) - mean_height(dem, &self.lower)
    }

    /// Its shortening since marked over its length then: the vertical strain, compression
    /// positive.
    pub fn strain(&self, dem: &DemSystem) -> f64 {
        let l0 = self.marks.1 - self.marks.0;
        (l0 - self.length(dem)) / l0
    }
}

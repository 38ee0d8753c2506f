//! Grain size distributions (paper Section 4.1: diameters uniform in 1.5-2.5 mm).
//!
//! A diameter here is the volume-equivalent diameter `d_eq = (6 V / pi)^(1/3)` of a grain (m);
//! a sieve size is taken as that diameter (no shape factor between the two is applied).
//!
//! Two kinds:
//! - [`Gradation::uniform`]: uniform **by number** between `d_min` and `d_max`, as the paper's
//!   grains are drawn.
//! - [`Gradation::sieve`]: a grading curve of (diameter, percent passing) points, percent passing
//!   **by mass** (dry weight, the geotechnical convention). Between two points the percent passing
//!   is linear in `ln d` (the straight segments of the usual semi-log grading plot), so the mass
//!   density per unit diameter in a segment is `dP / (d ln(b / a))`. Grains are drawn by number,
//!   so the number density is the mass density over the grain mass: `f_n(d) ∝ dP / ln(b/a) d^-4`.
//!   A segment's share of the grain count is its mass fraction over its mean grain mass.
//!
//! Sampling takes any [`rand::Rng`], so a caller seeds it (ChaCha8 by grain, see
//! [`crate::geometry::shape::grain_rng`]) and gets the same diameters on every run.

use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

/// A badly formed gradation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GradationError {
    /// A diameter that is not finite and positive.
    #[error("diameter {value:e} m is not allowed: diameters must be finite and positive")]
    Diameter { value: f64 },
    /// A uniform range with `d_max < d_min`.
    #[error("d_max {d_max:e} m is below d_min {d_min:e} m: need 0 < d_min <= d_max")]
    Range { d_min: f64, d_max: f64 },
    /// A sieve curve needs a start and an end.
    #[error("a sieve curve needs at least 2 (diameter, percent passing) points, got {count}")]
    TooFewPoints { count: usize },
    /// A percent passing outside 0-100.
    #[error("point {index}: percent passing {value} is outside 0-100")]
    Percent { index: usize, value: f64 },
    /// Two points with the same diameter.
    #[error(
        "points {index} and {next} (in order of diameter) share the diameter {diameter:e} m: \
         diameters must differ"
    )]
    RepeatedDiameter {
        index: usize,
        next: usize,
        diameter: f64,
    },
    /// Percent passing falls as the diameter grows.
    #[error(
        "percent passing decreases from {before} to {after} at diameter {diameter:e} m: it must \
         not decrease with diameter"
    )]
    NotMonotonic {
        diameter: f64,
        before: f64,
        after: f64,
    },
    /// The finest point passes some mass: the curve does not say how fine that mass is.
    #[error(
        "the finest point passes {value} %: the curve must start at 0 % passing (add a point \
         (d_min, 0))"
    )]
    DoesNotStartAtZero { value: f64 },
    /// The coarsest point passes less than everything.
    #[error(
        "the coarsest point passes {value} %: the curve must reach 100 % passing (add a point \
         (d_max, 100))"
    )]
    DoesNotReachHundred { value: f64 },
}

/// One segment of a sieve curve: diameters `a < b` (m) and its share of the grain count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Segment {
    a: f64,
    b: f64,
    /// Mass fraction of the segment, in [0, 1].
    mass: f64,
    /// Cumulative number fraction up to and including this segment.
    cum_number: f64,
}

/// A distribution of grain diameters, sampled by number. Built only through the validating
/// constructors, so every instance is well formed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gradation {
    kind: Kind,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum Kind {
    /// Uniform by number in `[d_min, d_max]` (m).
    Uniform { d_min: f64, d_max: f64 },
    /// A grading curve, percent passing by mass, log-linear between points; at least one
    /// segment has positive mass.
    Sieve { segments: Vec<Segment> },
}

fn check_diameter(value: f64) -> Result<(), GradationError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(GradationError::Diameter { value })
    }
}

/// The number of grains per unit of total `d^3` in a log-linear segment of mass fraction 1:
/// `integral d^-4 dd / ln(b/a) = (a^-3 - b^-3) / (3 ln(b/a))`.
fn number_per_mass(a: f64, b: f64) -> f64 {
    (a.powi(-3) - b.powi(-3)) / (3.0 * (b / a).ln())
}

impl Gradation {
    /// Diameters uniform by number in `[d_min, d_max]` (m); `d_min == d_max` is one size.
    pub fn uniform(d_min: f64, d_max: f64) -> Result<Gradation, GradationError> {
        check_diameter(d_min)?;
        check_diameter(d_max)?;
        if d_max < d_min {
            return Err(GradationError::Range { d_min, d_max });
        }
        Ok(Gradation {
            kind: Kind::Uniform { d_min, d_max },
        })
    }

    /// A grading curve from `(diameter (m), percent passing by mass)` points, in any order of
    /// diameter (they are sorted). It must start at 0 % and end at 100 %, and not decrease.
    pub fn sieve(points: &[(f64, f64)]) -> Result<Gradation, GradationError> {
        if points.len() < 2 {
            return Err(GradationError::TooFewPoints {
                count: points.len(),
            });
        }
        for (index, &(d, p)) in points.iter().enumerate() {
            check_diameter(d)?;
            if !(0.0..=100.0).contains(&p) {
                return Err(GradationError::Percent { index, value: p });
            }
        }
        let mut pts = points.to_vec();
        pts.sort_by(|x, y| x.0.total_cmp(&y.0));
        for (index, w) in pts.windows(2).enumerate() {
            if w[0].0 == w[1].0 {
                return Err(GradationError::RepeatedDiameter {
                    index,
                    next: index + 1,
                    diameter: w[0].0,
                });
            }
            if w[1].1 < w[0].1 {
                return Err(GradationError::NotMonotonic {
                    diameter: w[1].0,
                    before: w[0].1,
                    after: w[1].1,
                });
            }
        }
        if pts[0].1 != 0.0 {
            return Err(GradationError::DoesNotStartAtZero { value: pts[0].1 });
        }
        let last = pts[pts.len() - 1].1;
        if last != 100.0 {
            return Err(GradationError::DoesNotReachHundred { value: last });
        }
        let mut segments: Vec<Segment> = pts
            .windows(2)
            .map(|w| Segment {
                a: w[0].0,
                b: w[1].0,
                mass: (w[1].1 - w[0].1) / 100.0,
                cum_number: 0.0,
            })
            .collect();
        let counts: Vec<f64> = segments
            .iter()
            .map(|s| s.mass * number_per_mass(s.a, s.b))
            .collect();
        let total: f64 = counts.iter().sum();
        let mut cum = 0.0;
        for (s, c) in segments.iter_mut().zip(&counts) {
            cum += c / total;
            s.cum_number = cum;
        }
        // The last positive segment must catch u -> 1 despite round-off in the sum.
        if let Some(s) = segments.iter_mut().rev().find(|s| s.mass > 0.0) {
            s.cum_number = f64::INFINITY;
        }
        Ok(Gradation {
            kind: Kind::Sieve { segments },
        })
    }

    /// The smallest diameter drawn (m).
    pub fn d_min(&self) -> f64 {
        match &self.kind {
            Kind::Uniform { d_min, .. } => *d_min,
            Kind::Sieve { segments } => segments
                .iter()
                .find(|s| s.mass > 0.0)
                .map_or(f64::NAN, |s| s.a),
        }
    }

    /// The largest diameter drawn (m).
    pub fn d_max(&self) -> f64 {
        match &self.kind {
            Kind::Uniform { d_max, .. } => *d_max,
            Kind::Sieve { segments } => segments
                .iter()
                .rev()
                .find(|s| s.mass > 0.0)
                .map_or(f64::NAN, |s| s.b),
        }
    }

    /// One diameter (m), drawn by number.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        let u: f64 = rng.random();
        match &self.kind {
            Kind::Uniform { d_min, d_max } => (d_min + u * (d_max - d_min)).min(*d_max),
            Kind::Sieve { segments } => {
                // Always found: the last segment with mass has an infinite cumulative share.
                let Some(s) = segments.iter().find(|s| s.cum_number > u) else {
                    return f64::NAN;
                };
                // Inverse of the in-segment number CDF for a density ∝ d^-4.
                let v: f64 = rng.random();
                let (ia, ib) = (s.a.powi(-3), s.b.powi(-3));
                (ia - v * (ia - ib)).powf(-1.0 / 3.0).clamp(s.a, s.b)
            }
        }
    }

    /// The number-mean of `d^k` for k = 1 or 3 (m^k), in closed form.
    fn moment(&self, k: i32) -> f64 {
        match &self.kind {
            Kind::Uniform { d_min, d_max } => {
                if d_max == d_min {
                    return d_min.powi(k);
                }
                (d_max.powi(k + 1) - d_min.powi(k + 1)) / ((k + 1) as f64 * (d_max - d_min))
            }
            Kind::Sieve { segments } => {
                // Per segment of unit mass: number = integral d^-4 / ln(b/a), and
                // integral d^(k-4) / ln(b/a) is the sum of d^k over those grains.
                let (mut num, mut sum) = (0.0, 0.0);
                for s in segments {
                    let l = (s.b / s.a).ln();
                    num += s.mass * number_per_mass(s.a, s.b);
                    sum += s.mass
                        * if k == 3 {
                            1.0
                        } else {
                            (s.a.powi(k - 3) - s.b.powi(k - 3)) / ((3 - k) as f64 * l)
                        };
                }
                sum / num
            }
        }
    }

    /// Mean diameter by number (m).
    pub fn mean_diameter(&self) -> f64 {
        self.moment(1)
    }

    /// Mean volume of a grain by number, `pi/6 E[d^3]` (m^3): the grain count of a deposit is its
    /// solid volume over this.
    pub fn mean_grain_volume(&self) -> f64 {
        std::f64::consts::PI / 6.0 * self.moment(3)
    }

    /// Fraction of the mass in grains finer than `d` (m), in [0, 1]: the grading curve itself.
    pub fn mass_passing(&self, d: f64) -> f64 {
        match &self.kind {
            Kind::Uniform { d_min, d_max } => {
                if d >= *d_max {
                    1.0
                } else if d <= *d_min {
                    0.0
                } else {
                    (d.powi(4) - d_min.powi(4)) / (d_max.powi(4) - d_min.powi(4))
                }
            }
            Kind::Sieve { segments } => segments
                .iter()
                .map(|s| {
                    let x = ((d.clamp(s.a, s.b)) / s.a).ln() / (s.b / s.a).ln();
                    s.mass * x
                })
                .sum(),
        }
    }
}

#[cfg(test)]
#[path = "gradation_tests.rs"]
mod tests;

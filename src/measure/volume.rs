//! Measurement volumes: spheres (the paper's, radius 20 mm model in Section 4.3) and horizontal
//! slabs across the whole periodic section (lateral-displacement profiles, and columns too
//! narrow for a sphere). A grain or fluid particle belongs to a volume when its centroid does.

use crate::domain::Domain;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A measurement volume (m, model).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Volume {
    /// The ball of `radius` about `centre`; periodic axes by the nearest image.
    Sphere { centre: DVec3, radius: f64 },
    /// The heights `[z_lo, z_hi)` over the whole periodic section.
    Slab { z_lo: f64, z_hi: f64 },
}

impl Volume {
    /// The height of the volume's centre (m).
    pub fn centre_height(&self) -> f64 {
        match *self {
            Volume::Sphere { centre, .. } => centre.z,
            Volume::Slab { z_lo, z_hi } => 0.5 * (z_lo + z_hi),
        }
    }

    /// `x` relative to the volume's centre (m): the nearest periodic image for a sphere; for a
    /// slab, which has no lateral centre, the height above its mid-plane only.
    pub fn offset(&self, domain: &Domain, x: DVec3) -> DVec3 {
        match *self {
            Volume::Sphere { centre, .. } => domain.min_image(x - centre),
            Volume::Slab { z_lo, z_hi } => DVec3::new(0.0, 0.0, x.z - 0.5 * (z_lo + z_hi)),
        }
    }

    /// Whether the point `x` lies inside.
    pub fn contains(&self, domain: &Domain, x: DVec3) -> bool {
        match *self {
            Volume::Sphere { radius, .. } => {
                self.offset(domain, x).length_squared() < radius * radius
            }
            Volume::Slab { z_lo, z_hi } => (z_lo..z_hi).contains(&x.z),
        }
    }

    /// The volume's size (m^3); a slab's is the box's section times its thickness.
    pub fn size(&self, domain: &Domain) -> f64 {
        match *self {
            Volume::Sphere { radius, .. } => 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3),
            Volume::Slab { z_lo, z_hi } => {
                let l = domain.lengths();
                l.x * l.y * (z_hi - z_lo)
            }
        }
    }

    /// The fraction of the segment from `p0` to `p1`, both relative to the volume's centre
    /// ([`Volume::offset`]), that lies inside.
    pub fn segment_fraction(&self, p0: DVec3, p1: DVec3) -> f64 {
        let (t0, t1) = match *self {
            Volume::Slab { z_lo, z_hi } => {
                let half = 0.5 * (z_hi - z_lo);
                let dz = p1.z - p0.z;
                if dz == 0.0 {
                    return if p0.z.abs() < half { 1.0 } else { 0.0 };
                }
                let (a, b) = ((-half - p0.z) / dz, (half - p0.z) / dz);
                (a.min(b), a.max(b))
            }
            Volume::Sphere { radius, .. } => {
                let d = p1 - p0;
                let a = d.length_squared();
                let b = p0.dot(d);
                let c = p0.length_squared() - radius * radius;
                if a == 0.0 {
                    return if c < 0.0 { 1.0 } else { 0.0 };
                }
                let disc = b * b - a * c;
                if disc <= 0.0 {
                    return 0.0;
                }
                let r = disc.sqrt();
                ((-b - r) / a, (-b + r) / a)
            }
        };
        (t1.min(1.0) - t0.max(0.0)).max(0.0)
    }

    /// A flag per point of `points`: inside or not.
    pub fn flags(&self, domain: &Domain, points: &[DVec3]) -> Vec<bool> {
        points.iter().map(|&x| self.contains(domain, x)).collect()
    }

    /// Whether the volume fits in the box: a sphere must not meet its own periodic image
    /// (its diameter under each periodic side) and must lie between `floor` and `ceiling` (m);
    /// a slab must lie between them. The message says what does not fit.
    pub fn fits(&self, domain: &Domain, floor: f64, ceiling: f64) -> Result<(), String> {
        let (lo, hi) = match *self {
            Volume::Sphere { centre, radius } => {
                let l = domain.lengths();
                let side = l.x.min(l.y);
                if 2.0 * radius >= side {
                    return Err(format!(
                        "a sphere of radius {:.1} mm does not fit a periodic side of {:.1} mm \
                         (its diameter must be smaller); use slabs",
                        radius * 1e3,
                        side * 1e3
                    ));
                }
                (centre.z - radius, centre.z + radius)
            }
            Volume::Slab { z_lo, z_hi } => (z_lo, z_hi),
        };
        if lo < floor || hi > ceiling {
            return Err(format!(
                "it spans {:.1} to {:.1} mm, outside the soil's {:.1} to {:.1} mm",
                lo * 1e3,
                hi * 1e3,
                floor * 1e3,
                ceiling * 1e3
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sphere_finds_points_across_the_periodic_sides() {
        let d = Domain::new(
            DVec3::ZERO,
            DVec3::new(0.02, 0.02, 0.1),
            [true, true, false],
        )
        .unwrap();
        let s = Volume::Sphere {
            centre: DVec3::new(0.019, 0.01, 0.05),
            radius: 0.004,
        };
        // 3 mm to the right of the centre, through the periodic side.
        assert!(s.contains(&d, DVec3::new(0.002, 0.01, 0.05)));
        assert!(!s.contains(&d, DVec3::new(0.006, 0.01, 0.05)));
        let o = s.offset(&d, DVec3::new(0.002, 0.01, 0.05));
        assert!((o.x - 0.003).abs() < 1e-15);
        let slab = Volume::Slab {
            z_lo: 0.01,
            z_hi: 0.02,
        };
        assert!((slab.size(&d) - 0.02 * 0.02 * 0.01).abs() < 1e-18);
        assert!(slab.contains(&d, DVec3::new(5.0, -3.0, 0.01)));
        assert!(!slab.contains(&d, DVec3::new(0.0, 0.0, 0.02)));
        // Segments: half of one crossing the slab's top, a chord through the sphere.
        assert!(
            (slab.segment_fraction(DVec3::ZERO, DVec3::new(1.0, 0.0, 0.01)) - 0.5).abs() < 1e-12
        );
        let f = s.segment_fraction(DVec3::new(-0.008, 0.0, 0.0), DVec3::new(0.008, 0.0, 0.0));
        assert!((f - 0.5).abs() < 1e-12);
        assert!(
            Volume::Sphere {
                centre: DVec3::new(0.01, 0.01, 0.05),
                radius: 0.01
            }
            .fits(&d, 0.0, 0.1)
            .is_err()
        );
    }
}

//! The simulation box and its periodic axes: the **only** owner of periodicity.
//!
//! Deposits are periodic in x and y (paper Section 4); the porous block of Section 3.2 is
//! periodic in all three axes. Every rule about images lives here, so that a periodic image and
//! (later) an MPI halo ghost go through the same mechanism.
//!
//! Units: metres. Invariant: along a periodic axis every stored position lies in `[lo, hi)`.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Error building a [`Domain`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DomainError {
    /// An axis whose upper bound does not exceed its lower bound.
    #[error("domain axis {axis}: hi = {hi} m must exceed lo = {lo} m")]
    EmptyAxis { axis: char, lo: f64, hi: f64 },
    /// A bound that is not a finite number.
    #[error("domain axis {axis}: bounds must be finite, got lo = {lo}, hi = {hi}")]
    NonFinite { axis: char, lo: f64, hi: f64 },
}

/// Which of the 27 images of a point a neighbour pair refers to.
///
/// Encodes a shift `(sx, sy, sz)` with each component in `{-1, 0, 1}` periods as
/// `(sx + 1) + 3 (sy + 1) + 9 (sz + 1)`; [`Image::IDENTITY`] is no shift.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Image(pub u8);

impl Image {
    /// The unshifted image.
    pub const IDENTITY: Image = Image(13);

    /// The image shifted by `s` periods along each axis (components in `{-1, 0, 1}`).
    pub fn from_periods(s: [i32; 3]) -> Image {
        debug_assert!(s.iter().all(|v| (-1..=1).contains(v)));
        Image(((s[0] + 1) + 3 * (s[1] + 1) + 9 * (s[2] + 1)) as u8)
    }

    /// The shift in periods along each axis.
    pub fn periods(self) -> [i32; 3] {
        let c = self.0 as i32;
        [c % 3 - 1, (c / 3) % 3 - 1, c / 9 - 1]
    }

    /// The opposite shift: the image of `i` seen from `j` when `self` is that of `j` seen from `i`.
    pub fn inverse(self) -> Image {
        Image(26 - self.0)
    }
}

/// An axis-aligned box with per-axis periodicity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Domain {
    lo: DVec3,
    hi: DVec3,
    periodic: [bool; 3],
}

impl Domain {
    /// A box from `lo` to `hi` (m), periodic along the axes flagged in `periodic`.
    pub fn new(lo: DVec3, hi: DVec3, periodic: [bool; 3]) -> Result<Domain, DomainError> {
        for (k, axis) in ['x', 'y', 'z'].into_iter().enumerate() {
            let (l, h) = (lo[k], hi[k]);
            if !l.is_finite() || !h.is_finite() {
                return Err(DomainError::NonFinite { axis, lo: l, hi: h });
            }
            if h <= l {
                return Err(DomainError::EmptyAxis { axis, lo: l, hi: h });
            }
        }
        Ok(Domain { lo, hi, periodic })
    }

    /// Lower corner (m).
    pub fn lo(&self) -> DVec3 {
        self.lo
    }

    /// Upper corner (m).
    pub fn hi(&self) -> DVec3 {
        self.hi
    }

    /// Edge lengths (m).
    pub fn lengths(&self) -> DVec3 {
        self.hi - self.lo
    }

    /// Periodicity flags per axis.
    pub fn periodic(&self) -> [bool; 3] {
        self.periodic
    }

    /// The position brought back into `[lo, hi)` along every periodic axis, with the number of
    /// periods added on each axis (so that callers can keep unwrapped displacements).
    pub fn wrap(&self, x: DVec3) -> (DVec3, [i32; 3]) {
        let mut out = x;
        let mut crossed = [0i32; 3];
        for k in 0..3 {
            if self.periodic[k] {
                let len = self.hi[k] - self.lo[k];
                let p = ((x[k] - self.lo[k]) / len).floor();
                out[k] = x[k] - p * len;
                // Round-off can land exactly on `hi`; keep the half-open invariant.
                if out[k] >= self.hi[k] {
                    out[k] -= len;
                }
                if out[k] < self.lo[k] {
                    out[k] = self.lo[k];
                }
                crossed[k] = -(p as i32);
            }
        }
        (out, crossed)
    }

    /// The displacement `d` replaced by its shortest periodic equivalent.
    pub fn min_image(&self, d: DVec3) -> DVec3 {
        let mut out = d;
        for k in 0..3 {
            if self.periodic[k] {
                let len = self.hi[k] - self.lo[k];
                out[k] -= len * (d[k] / len).round();
            }
        }
        out
    }

    /// The vector (m) to add to a position to obtain the given image of it.
    pub fn image_shift(&self, image: Image) -> DVec3 {
        let s = image.periods();
        let len = self.lengths();
        DVec3::new(
            s[0] as f64 * len.x,
            s[1] as f64 * len.y,
            s[2] as f64 * len.z,
        )
    }
}

/// The shift of every image of a domain, looked up by [`Image`] in the hot pair loops. The
/// table has a slot for every value of the image's byte (only the 27 valid ones are filled),
/// so that the lookup needs no bounds check.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageShifts(Box<[DVec3; 256]>);

impl ImageShifts {
    /// The table of `domain`.
    pub fn new(domain: &Domain) -> ImageShifts {
        let mut t = Box::new([DVec3::ZERO; 256]);
        for (c, s) in t.iter_mut().take(27).enumerate() {
            *s = domain.image_shift(Image(c as u8));
        }
        ImageShifts(t)
    }

    /// The shift (m) of `image`.
    #[inline(always)]
    pub fn get(&self, image: Image) -> DVec3 {
        self.0[image.0 as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn box_xy() -> Domain {
        Domain::new(DVec3::ZERO, DVec3::new(1.0, 2.0, 3.0), [true, true, false]).unwrap()
    }

    #[test]
    fn image_codes_round_trip() {
        for c in 0..27u8 {
            let im = Image(c);
            assert_eq!(Image::from_periods(im.periods()), im);
            let p = im.periods();
            let q = im.inverse().periods();
            assert_eq!([p[0] + q[0], p[1] + q[1], p[2] + q[2]], [0, 0, 0]);
        }
        assert_eq!(Image::IDENTITY.periods(), [0, 0, 0]);
    }

    #[test]
    fn wrap_keeps_half_open_box_and_counts_periods() {
        let d = box_xy();
        let (x, c) = d.wrap(DVec3::new(-0.25, 4.5, 7.0));
        assert!((x - DVec3::new(0.75, 0.5, 7.0)).length() < 1e-15);
        assert_eq!(c, [1, -2, 0]);
        let (x, _) = d.wrap(DVec3::new(1.0, 2.0, 0.0));
        assert_eq!(x, DVec3::new(0.0, 0.0, 0.0));
        // The original position is recovered from the wrapped one and the count.
        let p = DVec3::new(-3.3, 9.1, 0.5);
        let (w, c) = d.wrap(p);
        let back = w - DVec3::new(c[0] as f64 * 1.0, c[1] as f64 * 2.0, 0.0);
        assert!((back - p).length() < 1e-12);
    }

    #[test]
    fn min_image_is_shortest() {
        let d = box_xy();
        let v = d.min_image(DVec3::new(0.9, -1.7, 2.9));
        assert!((v - DVec3::new(-0.1, 0.3, 2.9)).length() < 1e-12);
    }

    #[test]
    fn bad_bounds_are_named() {
        let e = Domain::new(DVec3::ZERO, DVec3::new(1.0, 0.0, 1.0), [false; 3]).unwrap_err();
        assert!(e.to_string().contains("axis y"), "{e}");
        let e = Domain::new(DVec3::ZERO, DVec3::new(f64::NAN, 1.0, 1.0), [false; 3]).unwrap_err();
        assert!(e.to_string().contains("finite"), "{e}");
    }
}

//! The Wendland C2 kernel of the paper, Eq. (5) (Dehnen & Aly 2012), in three dimensions.
//!
//! `W(r, h) = alpha_D (1 - q/2)^4 (1 + 2q)` for `q = r/h <= 2`, zero beyond, with
//! `alpha_D = 21 / (16 pi h^3)` (units 1/m^3). The support radius is `2h`.
//!
//! Its gradient with respect to the first point is `grad_i W = (dW/dr) r_ij / r` with
//! `dW/dr = -5 alpha_D q (1 - q/2)^3 / h`, so `grad_i W = -5 alpha_D / h^2 (1 - q/2)^3 r_ij`
//! (units 1/m^4): no division by `r`, hence no special case at `r = 0`.

use crate::lanes::F;
use glam::DVec3;

/// The Wendland kernel for one smoothing length, with its constants precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wendland {
    h: f64,
    inv_h: f64,
    alpha: f64,
    /// `-5 alpha_D / h^2`: the factor of `(1 - q/2)^3 r_ij` in the gradient.
    grad_factor: f64,
    support2: f64,
}

impl Wendland {
    /// The kernel for smoothing length `h` (m). `h` must be positive and finite (checked by
    /// [`super::SphParams::validate`]).
    pub fn new(h: f64) -> Wendland {
        let alpha = 21.0 / (16.0 * std::f64::consts::PI * h * h * h);
        Wendland {
            h,
            inv_h: 1.0 / h,
            alpha,
            grad_factor: -5.0 * alpha / (h * h),
            support2: 4.0 * h * h,
        }
    }

    /// Smoothing length `h` (m).
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Support radius `2h` (m).
    pub fn support(&self) -> f64 {
        2.0 * self.h
    }

    /// Squared support radius `4h^2` (m^2).
    #[inline]
    pub fn support2(&self) -> f64 {
        self.support2
    }

    /// `W(r, h)` (1/m^3), Eq. (5).
    #[inline]
    pub fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        let t2 = t * t;
        self.alpha * t2 * t2 * (1.0 + 2.0 * q)
    }

    /// `dW/dr` (1/m^4).
    #[inline]
    pub fn dw_dr(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        -5.0 * self.alpha * q * t * t * t * self.inv_h
    }

    /// `W` and the scalar `F` with `grad_i W = F r_ij`, for the squared distance `r2`
    /// (one square root for both). Zero outside the support.
    #[inline]
    pub fn w_and_f(&self, r2: f64) -> (f64, f64) {
        if r2 >= self.support2 {
            return (0.0, 0.0);
        }
        let q = r2.sqrt() * self.inv_h;
        let t = 1.0 - 0.5 * q;
        let t3 = t * t * t;
        (self.alpha * t3 * t * (1.0 + 2.0 * q), self.grad_factor * t3)
    }

    /// As [`Wendland::w_and_f`] for a caller that has already checked `r2 < 4 h^2`.
    #[inline]
    pub fn w_and_f_inside(&self, r2: f64) -> (f64, f64) {
        debug_assert!(r2 < self.support2);
        let q = r2.sqrt() * self.inv_h;
        let t = 1.0 - 0.5 * q;
        let t3 = t * t * t;
        (self.alpha * t3 * t * (1.0 + 2.0 * q), self.grad_factor * t3)
    }

    /// [`Wendland::w_and_f_inside`] for `W` squared distances at once (`crate::lanes`), the
    /// same operations in the same order (so the same bits) lane by lane.
    #[inline(always)]
    pub(crate) fn w_and_f_lanes<const W: usize>(&self, r2: F<W>) -> (F<W>, F<W>) {
        let q = r2.sqrt() * F::splat(self.inv_h);
        let t = F::splat(1.0) - F::splat(0.5) * q;
        let t3 = t * t * t;
        (
            F::splat(self.alpha) * t3 * t * (F::splat(1.0) + F::splat(2.0) * q),
            F::splat(self.grad_factor) * t3,
        )
    }

    /// `grad_i W(|r_ij|, h)` (1/m^4) for `r_ij = x_i - x_j`.
    #[inline]
    pub fn grad(&self, r_ij: DVec3) -> DVec3 {
        let (_, f) = self.w_and_f(r_ij.length_squared());
        f * r_ij
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalised_to_one() {
        // Radial integral 4 pi int_0^{2h} W r^2 dr by composite Simpson (exact to round-off
        // for this polynomial well before n = 2000).
        let k = Wendland::new(0.005);
        let n = 2000;
        let b = k.support();
        let dr = b / n as f64;
        let mut s = 0.0;
        for i in 0..=n {
            let r = i as f64 * dr;
            let wgt = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            s += wgt * k.w(r) * r * r;
        }
        let integral = 4.0 * std::f64::consts::PI * s * dr / 3.0;
        assert!((integral - 1.0).abs() < 1e-12, "integral {integral}");
    }

    #[test]
    fn value_at_origin_and_edge() {
        let h = 0.005;
        let k = Wendland::new(h);
        let alpha = 21.0 / (16.0 * std::f64::consts::PI * h.powi(3));
        assert!((k.w(0.0) - alpha).abs() < 1e-9 * alpha);
        assert_eq!(k.w(2.0 * h), 0.0);
        assert_eq!(k.w(3.0 * h), 0.0);
        assert_eq!(k.grad(DVec3::new(2.5 * h, 0.0, 0.0)), DVec3::ZERO);
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let h = 0.005;
        let k = Wendland::new(h);
        let eps = 1e-8;
        for &(x, y, z) in &[
            (0.001, 0.002, -0.0005),
            (0.004, -0.003, 0.002),
            (-0.0071, 0.0005, 0.0066),
            (0.0001, 0.0, 0.0),
        ] {
            let r = DVec3::new(x, y, z);
            let g = k.grad(r);
            let mut fd = DVec3::ZERO;
            for a in 0..3 {
                let mut e = DVec3::ZERO;
                e[a] = eps;
                fd[a] = (k.w((r + e).length()) - k.w((r - e).length())) / (2.0 * eps);
            }
            let scale = g.length().max(1e-3 * k.w(0.0) / h);
            assert!((g - fd).length() < 1e-6 * scale, "r {r}: grad {g} fd {fd}");
            // dW/dr agrees with the vector form.
            let rl = r.length();
            assert!((k.dw_dr(rl) * r / rl - g).length() < 1e-9 * scale);
            let r2 = r.length_squared();
            assert_eq!(k.w_and_f(r2), k.w_and_f_inside(r2));
        }
    }

    /// The lanes of the pair loops give the scalar kernel's bits, at two lanes and at four.
    #[test]
    fn lanes_give_the_bits_of_w_and_f_inside() {
        let k = Wendland::new(0.005);
        let r2 = [
            0.0,
            1e-12,
            3.3e-6,
            2.5e-5,
            9.9e-5,
            0.5e-4,
            7.1e-5,
            4.0 * 0.005 * 0.005 - 1e-9,
        ];
        let bits = |(w, f): (f64, f64)| (w.to_bits(), f.to_bits());
        for pair in r2.chunks(2) {
            let (w, f) = k.w_and_f_lanes(F([pair[0], pair[1]]));
            for (l, &x) in pair.iter().enumerate() {
                assert_eq!(bits((w.0[l], f.0[l])), bits(k.w_and_f_inside(x)));
            }
        }
        for quad in r2.chunks(4) {
            let (w, f) = k.w_and_f_lanes(F([quad[0], quad[1], quad[2], quad[3]]));
            for (l, &x) in quad.iter().enumerate() {
                assert_eq!(bits((w.0[l], f.0[l])), bits(k.w_and_f_inside(x)));
            }
        }
    }
}

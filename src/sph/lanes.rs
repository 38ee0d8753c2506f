//! Two `f64` lanes, so that the pair loop of [`super::forces`] evaluates two neighbours at once.
//!
//! On x86-64 each operation is one SSE2 instruction (SSE2 is part of the x86-64 baseline, so
//! nothing is detected at run time); elsewhere the same IEEE operations run lane by lane. Add,
//! subtract, multiply, divide and square root are correctly rounded in both, and no fused
//! multiply-add is formed, so both give the same bits: the loop's results do not depend on the
//! target or on whether the compiler vectorises.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// Two `f64` lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct F2(
    #[cfg(target_arch = "x86_64")] __m128d,
    #[cfg(not(target_arch = "x86_64"))] [f64; 2],
);

/// A lane mask: all bits set where true.
#[derive(Clone, Copy, Debug)]
pub(crate) struct M2(
    #[cfg(target_arch = "x86_64")] __m128d,
    #[cfg(not(target_arch = "x86_64"))] [bool; 2],
);

#[cfg(target_arch = "x86_64")]
mod imp {
    // SAFETY (every `unsafe` block below): SSE2 is enabled on every x86-64 target, and these
    // intrinsics only compute on registers.
    use super::*;

    impl F2 {
        #[inline(always)]
        pub fn new(a: f64, b: f64) -> F2 {
            F2(unsafe { _mm_set_pd(b, a) })
        }
        #[inline(always)]
        pub fn splat(a: f64) -> F2 {
            F2(unsafe { _mm_set1_pd(a) })
        }
        #[inline(always)]
        pub fn sqrt(self) -> F2 {
            F2(unsafe { _mm_sqrt_pd(self.0) })
        }
        #[inline(always)]
        pub fn abs(self) -> F2 {
            F2(unsafe { _mm_andnot_pd(_mm_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        pub fn lt(self, o: F2) -> M2 {
            M2(unsafe { _mm_cmplt_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub fn gt(self, o: F2) -> M2 {
            M2(unsafe { _mm_cmpgt_pd(self.0, o.0) })
        }
        /// Lane 0 plus lane 1.
        #[inline(always)]
        pub fn sum(self) -> f64 {
            unsafe { _mm_cvtsd_f64(_mm_add_sd(self.0, _mm_unpackhi_pd(self.0, self.0))) }
        }
        #[cfg(test)]
        pub fn to_array(self) -> [f64; 2] {
            let mut out = [0.0; 2];
            unsafe { _mm_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }
        #[inline(always)]
        pub fn add(self, o: F2) -> F2 {
            F2(unsafe { _mm_add_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub fn sub(self, o: F2) -> F2 {
            F2(unsafe { _mm_sub_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub fn mul(self, o: F2) -> F2 {
            F2(unsafe { _mm_mul_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub fn div(self, o: F2) -> F2 {
            F2(unsafe { _mm_div_pd(self.0, o.0) })
        }
    }

    impl M2 {
        #[inline(always)]
        pub fn new(a: bool, b: bool) -> M2 {
            M2(unsafe { _mm_castsi128_pd(_mm_set_epi64x(-(b as i64), -(a as i64))) })
        }
        #[inline(always)]
        pub fn and(self, o: M2) -> M2 {
            M2(unsafe { _mm_and_pd(self.0, o.0) })
        }
        /// `a` where true, `b` where false.
        #[inline(always)]
        pub fn select(self, a: F2, b: F2) -> F2 {
            F2(unsafe { _mm_or_pd(_mm_and_pd(self.0, a.0), _mm_andnot_pd(self.0, b.0)) })
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod imp {
    use super::*;

    impl F2 {
        #[inline(always)]
        fn map(self, o: F2, f: impl Fn(f64, f64) -> f64) -> F2 {
            F2([f(self.0[0], o.0[0]), f(self.0[1], o.0[1])])
        }
        #[inline(always)]
        pub fn new(a: f64, b: f64) -> F2 {
            F2([a, b])
        }
        #[inline(always)]
        pub fn splat(a: f64) -> F2 {
            F2([a, a])
        }
        #[inline(always)]
        pub fn sqrt(self) -> F2 {
            F2([self.0[0].sqrt(), self.0[1].sqrt()])
        }
        #[inline(always)]
        pub fn abs(self) -> F2 {
            F2([self.0[0].abs(), self.0[1].abs()])
        }
        #[inline(always)]
        pub fn lt(self, o: F2) -> M2 {
            M2([self.0[0] < o.0[0], self.0[1] < o.0[1]])
        }
        #[inline(always)]
        pub fn gt(self, o: F2) -> M2 {
            M2([self.0[0] > o.0[0], self.0[1] > o.0[1]])
        }
        #[inline(always)]
        pub fn sum(self) -> f64 {
            self.0[0] + self.0[1]
        }
        #[cfg(test)]
        pub fn to_array(self) -> [f64; 2] {
            self.0
        }
        #[inline(always)]
        pub fn add(self, o: F2) -> F2 {
            self.map(o, |a, b| a + b)
        }
        #[inline(always)]
        pub fn sub(self, o: F2) -> F2 {
            self.map(o, |a, b| a - b)
        }
        #[inline(always)]
        pub fn mul(self, o: F2) -> F2 {
            self.map(o, |a, b| a * b)
        }
        #[inline(always)]
        pub fn div(self, o: F2) -> F2 {
            self.map(o, |a, b| a / b)
        }
    }

    impl M2 {
        #[inline(always)]
        pub fn new(a: bool, b: bool) -> M2 {
            M2([a, b])
        }
        #[inline(always)]
        pub fn and(self, o: M2) -> M2 {
            M2([self.0[0] && o.0[0], self.0[1] && o.0[1]])
        }
        #[inline(always)]
        pub fn select(self, a: F2, b: F2) -> F2 {
            F2([
                if self.0[0] { a.0[0] } else { b.0[0] },
                if self.0[1] { a.0[1] } else { b.0[1] },
            ])
        }
    }
}

/// The operator for a lane-wise method of the same name (the inherent method is the one called).
macro_rules! lane_operator {
    ($op:ident, $f:ident) => {
        impl std::ops::$op for F2 {
            type Output = F2;
            #[inline(always)]
            fn $f(self, o: F2) -> F2 {
                F2::$f(self, o)
            }
        }
    };
}

lane_operator!(Add, add);
lane_operator!(Sub, sub);
lane_operator!(Mul, mul);
lane_operator!(Div, div);

#[cfg(test)]
mod tests {
    use super::*;

    fn lanes(x: F2) -> [f64; 2] {
        x.to_array()
    }

    #[test]
    fn lanes_are_the_scalar_operations() {
        let (a, b) = (F2::new(1.5, -2.25), F2::new(0.1, 3.0));
        assert_eq!(lanes(a + b), [1.5 + 0.1, -2.25 + 3.0]);
        assert_eq!(lanes(a - b), [1.5 - 0.1, -2.25 - 3.0]);
        assert_eq!(lanes(a * b), [1.5 * 0.1, -2.25 * 3.0]);
        assert_eq!(lanes(a / b), [1.5 / 0.1, -2.25 / 3.0]);
        assert_eq!(
            lanes(F2::new(2.0, 0.3).sqrt()),
            [2f64.sqrt(), 0.3f64.sqrt()]
        );
        assert_eq!(lanes(a.abs()), [1.5, 2.25]);
        assert_eq!((a + b).sum(), (1.5 + 0.1) + (-2.25 + 3.0));
        let m = a.lt(b);
        assert_eq!(lanes(m.select(a, b)), [0.1, -2.25]);
        assert_eq!(lanes(a.gt(b).select(a, b)), [1.5, 3.0]);
        assert_eq!(lanes(M2::new(true, false).select(a, b)), [1.5, 3.0]);
        assert_eq!(
            lanes(M2::new(true, true).and(M2::new(false, true)).select(a, b)),
            [0.1, -2.25]
        );
    }
}

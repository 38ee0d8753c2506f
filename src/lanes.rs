//! `W` lanes of `f64` at once: the crate's one SIMD abstraction, for the contact law and the
//! sphere passes of [`crate::dem`] (`W` contacts or grains at a time) and the pair loops of
//! [`crate::sph`] (two neighbours at a time).
//!
//! Each operation is a loop over `W` lanes of plain IEEE operations (add, subtract, multiply,
//! divide, square root, absolute value, compare, select), which the compiler turns into vector
//! instructions of whatever width the enclosing function is compiled for. The DEM passes go
//! through [`run_lanes`], which chooses AVX-512, AVX2 or the x86-64 baseline at run time; the
//! SPH loops use `W = 2` in baseline code (SSE2, two `f64` lanes, part of every x86-64 target,
//! so nothing is detected at run time). These operations are correctly rounded, and Rust never
//! fuses a multiply and an add, so every lane gives the bits of the scalar computation written
//! in the same order: `W = 1` *is* the scalar code, and results depend neither on the width nor
//! on the instruction set (the tests below, `ContactLaw::evaluate_lanes`' and the sphere
//! kernel's against the scalar passes, the SPH kernel's against `Wendland::w_and_f_inside`).
//! Only [`F::sum`], which adds the lanes of one vector, has an order of its own: lane 0 first.
//!
//! [`V3`] follows glam's operation order (`dot` is `(x x' + y y') + z z'`, `cross` as
//! `DVec3::cross`), so that lane code and glam code agree bit for bit.
//!
//! # Two lanes on x86-64
//!
//! `F<2>` does its arithmetic (add, subtract, multiply, divide, square root) in one SSE2
//! register per value on x86-64: the same type, the same methods and the same bits (each SSE2
//! instruction is the correctly rounded IEEE operation of both lanes). Each of those methods
//! tests `W == 2`, which is settled at compile time, so the other widths compile to the lane
//! loop alone. Why: at two lanes in baseline code, where the SPH pair loops run, the compiler
//! re-vectorised the lane loops with lanes swapped between operations and values spilled. One
//! step of the 50,000-particle bench tank (`examples/profile_sph_step.rs`, one thread,
//! callgrind) costs 645 M instructions with the SSE2 arithmetic and 672 M with the lane loops
//! alone; the wider lanes of the DEM passes (4 and 8, in AVX2 and AVX-512 code) compile well
//! and are left to the compiler.
//!
//! Truth values are lanes of `bool` ([`M`]). A mask that goes straight from a comparison into
//! a select compiles to a vector compare and a blend (and, and-not, or in SSE2); a mask built
//! from scalars, or combined with another, is taken apart into general registers and put back
//! together, which in SSE2 code (no blend instruction) costs more than the arithmetic it
//! guards. So the SPH loops fold such conditions into the compared values instead
//! (`sph::forces::pairs`): with the lane loops alone, the step above costs 774 M instructions
//! with its masks built from scalars and combined, 672 M with them folded.
//!
//! The lane types are plain arrays. The contracts the compiler cannot check are the SSE2
//! loads, stores and instructions of `F<2>` (SSE2 is part of every x86-64 target) and the
//! calls of the instruction-set wrappers of [`run_lanes`], made after the processor has been
//! asked for the features they enable; each has its `SAFETY` comment.

use glam::DVec3;
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::{
    __m128d, _mm_add_pd, _mm_div_pd, _mm_loadu_pd, _mm_mul_pd, _mm_sqrt_pd, _mm_storeu_pd,
    _mm_sub_pd,
};

/// `W` lanes of `f64`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct F<const W: usize>(pub [f64; W]);

/// `W` lanes of truth values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct M<const W: usize>(pub [bool; W]);

impl<const W: usize> F<W> {
    #[inline(always)]
    pub fn splat(a: f64) -> F<W> {
        F([a; W])
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> F<W> {
        F(std::array::from_fn(|i| f(self.0[i])))
    }

    #[inline(always)]
    fn zip(self, o: F<W>, f: impl Fn(f64, f64) -> f64) -> F<W> {
        F(std::array::from_fn(|i| f(self.0[i], o.0[i])))
    }

    #[inline(always)]
    fn test(self, o: F<W>, f: impl Fn(f64, f64) -> bool) -> M<W> {
        M(std::array::from_fn(|i| f(self.0[i], o.0[i])))
    }

    #[inline(always)]
    pub fn sqrt(self) -> F<W> {
        #[cfg(target_arch = "x86_64")]
        if let Some(a) = self.sse2() {
            // SAFETY: SSE2 is part of every x86-64 target; the intrinsic computes on registers.
            return F::from_sse2(unsafe { _mm_sqrt_pd(a) });
        }
        self.map(f64::sqrt)
    }

    /// `|x|`: the sign bit cleared.
    #[inline(always)]
    pub fn abs(self) -> F<W> {
        self.map(f64::abs)
    }

    /// The lanes added in lane order, `((x_0 + x_1) + x_2) + ...`.
    #[inline(always)]
    pub fn sum(self) -> f64 {
        self.0[1..].iter().fold(self.0[0], |s, &x| s + x)
    }

    /// `x` where `x > 0`, else `+0` (also for NaN): `max(x, 0)` with one answer for `-0`.
    #[inline(always)]
    pub fn positive_part(self) -> F<W> {
        self.map(|x| if x > 0.0 { x } else { 0.0 })
    }

    #[inline(always)]
    pub fn lt(self, o: F<W>) -> M<W> {
        self.test(o, |a, b| a < b)
    }

    #[inline(always)]
    pub fn gt(self, o: F<W>) -> M<W> {
        self.test(o, |a, b| a > b)
    }

    #[inline(always)]
    pub fn eq(self, o: F<W>) -> M<W> {
        self.test(o, |a, b| a == b)
    }
}

impl<const W: usize> M<W> {
    /// Whether any lane is true: work that only some lanes need is skipped when none does
    /// (and for `W = 1` that is the scalar code's branch).
    #[inline(always)]
    pub fn any(self) -> bool {
        self.0.iter().any(|&b| b)
    }

    /// `a` in the lanes where true, `b` elsewhere.
    #[inline(always)]
    pub fn select(self, a: F<W>, b: F<W>) -> F<W> {
        F(std::array::from_fn(
            |i| if self.0[i] { a.0[i] } else { b.0[i] },
        ))
    }

    /// [`M::select`] on each component.
    #[inline(always)]
    pub fn select3(self, a: V3<W>, b: V3<W>) -> V3<W> {
        V3 {
            x: self.select(a.x, b.x),
            y: self.select(a.y, b.y),
            z: self.select(a.z, b.z),
        }
    }
}

macro_rules! lane_operator {
    ($op:ident, $f:ident, $sym:tt, $sse2:ident) => {
        impl<const W: usize> std::ops::$op for F<W> {
            type Output = F<W>;
            #[inline(always)]
            fn $f(self, o: F<W>) -> F<W> {
                #[cfg(target_arch = "x86_64")]
                if let (Some(a), Some(b)) = (self.sse2(), o.sse2()) {
                    // SAFETY: SSE2 is part of every x86-64 target; the intrinsic computes on
                    // registers only.
                    return F::from_sse2(unsafe { $sse2(a, b) });
                }
                self.zip(o, |a, b| a $sym b)
            }
        }
    };
}

lane_operator!(Add, add, +, _mm_add_pd);
lane_operator!(Sub, sub, -, _mm_sub_pd);
lane_operator!(Mul, mul, *, _mm_mul_pd);
lane_operator!(Div, div, /, _mm_div_pd);

/// Two lanes as one SSE2 register (module doc): the arithmetic of `F<2>` on x86-64.
#[cfg(target_arch = "x86_64")]
impl<const W: usize> F<W> {
    /// The lanes as a register where `W = 2`, else `None` (the lane loop runs).
    #[inline(always)]
    fn sse2(self) -> Option<__m128d> {
        // SAFETY: SSE2 is part of every x86-64 target, and with `W = 2` the load reads the
        // 16 bytes of `self.0`.
        (W == 2).then(|| unsafe { _mm_loadu_pd(self.0.as_ptr()) })
    }

    /// The lanes of a register from [`F::sse2`] (so `W = 2`).
    #[inline(always)]
    fn from_sse2(v: __m128d) -> F<W> {
        assert!(W == 2);
        let mut out = [0.0; W];
        // SAFETY: SSE2 is part of every x86-64 target, and with `W = 2` (asserted) the store
        // writes the 16 bytes of `out`.
        unsafe { _mm_storeu_pd(out.as_mut_ptr(), v) };
        F(out)
    }
}

impl<const W: usize> std::ops::Neg for F<W> {
    type Output = F<W>;
    #[inline(always)]
    fn neg(self) -> F<W> {
        self.map(|a| -a)
    }
}

/// `W` lanes of 3-vectors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct V3<const W: usize> {
    pub x: F<W>,
    pub y: F<W>,
    pub z: F<W>,
}

impl<const W: usize> V3<W> {
    #[inline(always)]
    pub fn splat(v: DVec3) -> V3<W> {
        V3 {
            x: F::splat(v.x),
            y: F::splat(v.y),
            z: F::splat(v.z),
        }
    }

    /// Lane `i` as a glam vector.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> DVec3 {
        DVec3::new(self.x.0[i], self.y.0[i], self.z.0[i])
    }

    /// Sets lane `i`.
    #[cfg(test)]
    pub fn set(&mut self, i: usize, v: DVec3) {
        self.x.0[i] = v.x;
        self.y.0[i] = v.y;
        self.z.0[i] = v.z;
    }

    #[inline(always)]
    pub fn dot(self, o: V3<W>) -> F<W> {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    #[inline(always)]
    pub fn length_squared(self) -> F<W> {
        self.dot(self)
    }

    #[inline(always)]
    pub fn cross(self, o: V3<W>) -> V3<W> {
        V3 {
            x: self.y * o.z - o.y * self.z,
            y: self.z * o.x - o.z * self.x,
            z: self.x * o.y - o.x * self.y,
        }
    }

    /// Each component times `s`.
    #[inline(always)]
    pub fn scale(self, s: F<W>) -> V3<W> {
        V3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
}

impl<const W: usize> Default for V3<W> {
    fn default() -> V3<W> {
        V3::splat(DVec3::ZERO)
    }
}

impl<const W: usize> std::ops::Add for V3<W> {
    type Output = V3<W>;
    #[inline(always)]
    fn add(self, o: V3<W>) -> V3<W> {
        V3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl<const W: usize> std::ops::Sub for V3<W> {
    type Output = V3<W>;
    #[inline(always)]
    fn sub(self, o: V3<W>) -> V3<W> {
        V3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl<const W: usize> std::ops::Neg for V3<W> {
    type Output = V3<W>;
    #[inline(always)]
    fn neg(self) -> V3<W> {
        V3 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

impl From<DVec3> for V3<1> {
    #[inline(always)]
    fn from(v: DVec3) -> V3<1> {
        V3::splat(v)
    }
}

/// A computation written for any number of lanes ([`run_lanes`]). `run` must be
/// `#[inline(always)]`, so that it is compiled inside the instruction-set wrappers below.
pub(crate) trait LaneJob {
    fn run<const W: usize>(self);
}

/// Runs `job` at `lanes` lanes: 0 for the widest this processor runs fast (8 with AVX-512, 4
/// with AVX2, else 2: SSE2, the x86-64 baseline), chosen at run time; 2, 4 or 8 for that
/// width in baseline code (for tests: every width gives the same bits).
pub(crate) fn run_lanes(lanes: usize, job: impl LaneJob) {
    match lanes {
        2 => job.run::<2>(),
        4 => job.run::<4>(),
        8 => job.run::<8>(),
        _ => widest(job),
    }
}

fn widest(job: impl LaneJob) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the processor has AVX-512F, which the function enables (with the
            // features it implies, AVX2 and FMA among them, which every AVX-512F processor has).
            return unsafe { on_avx512(job) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2, which the function enables (with the features it
            // implies, which every AVX2 processor has).
            return unsafe { on_avx2(job) };
        }
    }
    job.run::<2>();
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn on_avx512(job: impl LaneJob) {
    job.run::<8>();
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn on_avx2(job: impl LaneJob) {
    job.run::<4>();
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every lane gives glam's (scalar) bits, including the cross product's order.
    #[test]
    fn lanes_give_the_bits_of_glam() {
        let a = [
            DVec3::new(0.1, -0.7, 3.3),
            DVec3::new(1e-9, 2.5, -4.0),
            DVec3::new(-0.3, 0.3, 1.0 / 3.0),
        ];
        let b = [
            DVec3::new(2.0 / 7.0, 5.5, -0.01),
            DVec3::new(7.0, -1e5, 0.125),
            DVec3::new(0.9, 1.1, -1.3),
        ];
        let (mut la, mut lb) = (V3::<3>::default(), V3::<3>::default());
        for i in 0..3 {
            la.set(i, a[i]);
            lb.set(i, b[i]);
        }
        for i in 0..3 {
            assert_eq!(la.cross(lb).lane(i), a[i].cross(b[i]));
            assert_eq!(la.dot(lb).0[i], a[i].dot(b[i]));
            assert_eq!((la - lb).lane(i), a[i] - b[i]);
            assert_eq!(la.scale(lb.x).lane(i), b[i].x * a[i]);
            assert_eq!(la.length_squared().sqrt().0[i], a[i].length());
        }
        let x = F([-0.0, 2.0, f64::NAN]);
        assert_eq!(
            x.positive_part().0.map(f64::to_bits),
            [0, 2f64.to_bits(), 0]
        );
        let m = x.gt(F::splat(1.0));
        assert_eq!(m.select(F::splat(1.0), F::splat(-1.0)).0, [-1.0, 1.0, -1.0]);
    }

    /// The operations of the SPH pair loops, two lanes, against the scalar operations.
    #[test]
    fn lanes_are_the_scalar_operations() {
        let (a, b) = (F([1.5, -2.25]), F([0.1, 3.0]));
        assert_eq!((a + b).0, [1.5 + 0.1, -2.25 + 3.0]);
        assert_eq!((a - b).0, [1.5 - 0.1, -2.25 - 3.0]);
        assert_eq!((a * b).0, [1.5 * 0.1, -2.25 * 3.0]);
        assert_eq!((a / b).0, [1.5 / 0.1, -2.25 / 3.0]);
        assert_eq!(F([2.0, 0.3]).sqrt().0, [2f64.sqrt(), 0.3f64.sqrt()]);
        assert_eq!(a.abs().0, [1.5, 2.25]);
        assert_eq!((a + b).sum(), (1.5 + 0.1) + (-2.25 + 3.0));
        let m = a.lt(b);
        assert_eq!(m.select(a, b).0, [0.1, -2.25]);
        assert_eq!(a.gt(b).select(a, b).0, [1.5, 3.0]);
        assert_eq!(M([true, false]).select(a, b).0, [1.5, 3.0]);
    }
}

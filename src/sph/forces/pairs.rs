//! Two neighbours at a time: the loads and masks that the pair loops ([`super::fluid_rates`],
//! [`super::fluid_continuity`], [`super::moment_traces`]) share, so that they sum the same
//! terms lane for lane (`crate::lanes` at `W = 2`).
//!
//! A list of odd length ends with a lane that repeats the last neighbour, masked out; a
//! neighbour inside the Verlet skin but outside the kernel is masked out alike. Distances are
//! in m, the kernel's gradient factor `f` (`grad W = f r`) in 1/m^5.

use super::Point;
use crate::domain::ImageShifts;
use crate::lanes::F;
use crate::sph::kernel::Wendland;
use glam::DVec3;

/// `|r|^2` lane by lane, as `DVec3::length_squared` orders it.
#[inline(always)]
pub(super) fn length2(r: (F<2>, F<2>, F<2>)) -> F<2> {
    r.0 * r.0 + r.1 * r.1 + r.2 * r.2
}

/// Neighbours `k` and `k + 1` of `nbs` (the list of the point at `xi`, given as lanes `xl`):
/// their indices and points, the lanes of `r_ij = x_i - x_j` (with the image shift) along x,
/// y and z, and whether the second lane is live (it is not when an odd list ends at `k`: it
/// repeats the first, to be masked out).
#[inline(always)]
pub(super) fn lane_pair<'a>(
    nbs: &[crate::neighbor::Neighbor],
    k: usize,
    points: &'a [Point],
    shifts: &ImageShifts,
    xl: (F<2>, F<2>, F<2>),
) -> ([u32; 2], [&'a Point; 2], (F<2>, F<2>, F<2>), bool) {
    let n0 = &nbs[k];
    let (n1, live) = match nbs.get(k + 1) {
        Some(n1) => (n1, true),
        None => (n0, false),
    };
    let (p0, p1) = (&points[n0.j as usize], &points[n1.j as usize]);
    let (s0, s1) = (shifts.get(n0.image), shifts.get(n1.image));
    let r = (
        xl.0 - (F([p0.x.x, p1.x.x]) + F([s0.x, s1.x])),
        xl.1 - (F([p0.x.y, p1.x.y]) + F([s0.y, s1.y])),
        xl.2 - (F([p0.x.z, p1.x.z]) + F([s0.z, s1.z])),
    );
    ([n0.j, n1.j], [p0, p1], r, live)
}

/// `x` as three lanes pairs, each holding its component twice.
#[inline(always)]
pub(super) fn splat3(x: DVec3) -> (F<2>, F<2>, F<2>) {
    (F::splat(x.x), F::splat(x.y), F::splat(x.z))
}

/// `W` and the gradient factor `f` (`grad W = f r`) of both lanes at `|r|^2 = r2`, with `f`
/// zeroed where a lane lies inside the Verlet skin but outside the kernel, or is the repeated
/// last neighbour of an odd list (`live` false): that zeroes every term built on it.
///
/// The dead lane is tested against a cut of `0` in place of `support2`: `r2`, a sum of
/// squares, is never below zero, so it fails the test as an outside neighbour does. One
/// comparison feeds the select, with no mask of truth values in between (that costs SSE2 a
/// round trip through general registers per pair).
#[inline(always)]
pub(super) fn kernel_lanes(
    kernel: &Wendland,
    r2: F<2>,
    support2: F<2>,
    live: bool,
) -> (F<2>, F<2>) {
    let (w, f) = kernel.w_and_f_lanes(r2);
    let cut = if live {
        support2
    } else {
        F([support2.0[0], 0.0])
    };
    (w, r2.lt(cut).select(f, F::splat(0.0)))
}

/// A pair's kernel-correction factor `(c_i + c_j) / 2` from the halves `own = c_i / 2` and
/// `c_j / 2` of neighbours `j` (fluid below `nf`); a dummy takes the fluid particle's own.
/// The choice is made on the scalars, before they become lanes (as in [`kernel_lanes`]).
#[inline(always)]
pub(super) fn pair_factor(own: F<2>, j: [u32; 2], nf: u32, half0: f64, half1: f64) -> F<2> {
    let half = |l: usize, h: f64| if j[l] < nf { h } else { own.0[l] };
    own + F([half(0, half0), half(1, half1)])
}

//! The kernel correction of the pressure-gradient, continuity and viscous operators
//! ([`KernelCorrection`], on by default): per-particle factors from the configuration's own
//! kernel moments, applied pair-symmetrically by the pair loops of [`super`].
//!
//! On a regular lattice the discrete moments of the kernel gradient are not those of the
//! continuum. With `grad_i W_ij = F_ij r_ij` and volumes `V_j`, the pressure gradient's moment
//! `M_i = -sum_j V_j F_ij r_ij (x) r_ij` and the Morris operator's moment
//! `Mv_i = -sum_j V_j F_ij r_ij (x) r_ij |r_ij|^2 / (|r_ij|^2 + 0.01 h^2)` are `I` in the
//! continuum; on a simple cubic lattice at the paper's `h/dp = 1.25` they are `0.979 I` and
//! `0.970 I` (1.0006 and 0.991 at `h/dp = 1.5`). The discrete pressure force is then `M` times
//! `grad P / rs` and the viscous term `Mv` times `nu lap u`, so a hydrostatic column settles
//! 2 % above `rho g z` and a Poiseuille profile 3 % above the series.
//!
//! The correction measures both moments of the configuration (sums over the same lists, fluid
//! and dummy neighbours alike) and scales the operators by `c_i = 3 / tr M_i` and
//! `cv_i = 3 / tr Mv_i`: the scalar version of the
//! Bonet-Lok renormalisation `L_i = M_i^-1`, exact where the moment is isotropic (any cubic
//! lattice; statistically for a disordered one) and without the 3 x 3 matrix per pair that the
//! full one costs. Each pair uses the mean `c_ij = (c_i + c_j) / 2` (and `cv_ij` alike), which
//! is symmetric, so the pair terms stay antisymmetric and linear momentum is conserved to
//! round-off; a dummy neighbour takes the fluid particle's own factor (the dummies continue the
//! fluid lattice). The pressure term, its tensile correction and the continuity equation share
//! `c_ij`, so that they remain the conjugate (energy-consistent) pair; the viscous term uses
//! `cv_ij`.
//!
//! Where the support is truncated (a free surface: dummies complete it at walls) the moment is
//! no lattice error and must not be divided out: its trace drops to about 2 in the surface
//! row (`tr M / 3` = 0.68 at `h/dp = 1.25`, 0.67 at 1.5), the standard free-surface indicator
//! `div r`, against 3 inside. So each factor is blended off as its moment falls:
//! `c_i = 1 + theta_i (3 / tr M_i - 1)` with `theta_i` = 1 for `tr M_i / 3 >= 0.9`, 0 for
//! `<= 0.8`, linear between (and `cv_i` alike with `Mv_i`). The factor is continuous in the
//! configuration and bounded by `1 / 0.8`: it cannot blow up. At `h/dp = 1.25` the surface row
//! is uncorrected and the second row (`tr M / 3` = 0.967, a sliver of support missing) fully
//! corrected; at `h/dp = 2` the second row (0.857) is half corrected.
//!
//! Where the traces come from: [`KernelCorrection::RenormalisedExact`] sums them in a pass of
//! their own before the pair loop (`moment_traces`), at the present configuration; that pass
//! costs a third of a step. [`KernelCorrection::Renormalised`] (default) lets the pair loop sum
//! them as it goes (a few operations per pair) and uses those of the last two evaluations,
//! extrapolated linearly to the present time, an `O(dt^2)` error like that of the predicted
//! velocities and densities the rates are evaluated at (`integrator` module doc). Both are
//! computed from the configuration; the extrapolated run follows the exact one far inside the
//! time-discretisation error, and with a second-order difference (`tests/sph_conservation.rs`).
//!
//! What it does not correct: the tensile term's own share of the lattice moment
//! (`0.01 sum_j ... (W/W(dp))^4`, 0.3 % at `h/dp = 1.25`), an artificial pressure that is
//! scaled by `c_ij` like the rest of the bracket but not divided out, so that the settled
//! pressure sits about 0.3 % below `rho g z`.

use super::pairs::{kernel_lanes, lane_pair, length2, splat3};
use super::{PairConstants, Point, PressureForm};
use crate::domain::ImageShifts;
use crate::lanes::F;
use crate::neighbor::NeighborList;
use crate::sph::kernel::Wendland;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The kernel correction of the pressure gradient, continuity and viscous operators; see the
/// [`correction`](self) module doc.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum KernelCorrection {
    /// The kernel gradient as it is (the paper): lattice errors of 2-3 % at `h/dp = 1.25`.
    Off,
    /// Per-particle scalar renormalisation from the configuration's own moments, pair-symmetric,
    /// blended off where the support is truncated; the moments are those of the pair loop of
    /// the last two evaluations, extrapolated linearly in time to the present one (error of
    /// order `dt^2`, `integrator` module doc).
    #[default]
    Renormalised,
    /// As `Renormalised`, with the moments computed at the present configuration by a pass of
    /// their own before the pair loop: the reference for the extrapolation, a third dearer.
    RenormalisedExact,
}

/// Where the blend of the correction starts (`tr M / 3` at or below it: uncorrected, the
/// support is truncated).
pub(crate) const TRUNCATED_MOMENT: f64 = 0.8;
/// Where the full correction starts (`tr M / 3` at or above it: a complete support).
pub(crate) const FULL_MOMENT: f64 = 0.9;

/// The correction factor for a moment of trace `tr` (`3` in the continuum).
#[inline]
pub(crate) fn correction_factor(tr: f64) -> f64 {
    let m = tr / 3.0;
    let theta = ((m - TRUNCATED_MOMENT) / (FULL_MOMENT - TRUNCATED_MOMENT)).clamp(0.0, 1.0);
    if theta > 0.0 {
        1.0 + theta * (1.0 / m - 1.0)
    } else {
        1.0
    }
}

/// The moment traces `[tr M_i, tr Mv_i]` of the first `out.len()` points (the fluid) at the
/// present configuration, a gather over their neighbours in `list` (fluid and dummies). The
/// same sums, term for term, lane for lane and in the same order, as those [`super::fluid_rates`]
/// returns, so that both give the same bits for one configuration.
pub(crate) fn moment_traces(
    list: &NeighborList,
    points: &[Point],
    shifts: &ImageShifts,
    kernel: &Wendland,
    c: &PairConstants,
    out: &mut [[f64; 2]],
) {
    let support2 = F::splat(kernel.support2());
    let eta2 = F::splat(c.eta2);
    let volume_form = c.form == PressureForm::Volume;
    out.par_iter_mut().enumerate().for_each(|(i, m_out)| {
        let xl = splat3(points[i].x);
        let nbs = list.of(i);
        let mut tr = F::splat(0.0);
        let mut trv = F::splat(0.0);
        let mut k = 0;
        while k < nbs.len() {
            let (_, p, r, live) = lane_pair(nbs, k, points, shifts, xl);
            k += 2;
            let r2 = length2(r);
            let (_, f) = kernel_lanes(kernel, r2, support2, live);
            let mw = F([p[0].mw, p[1].mw]);
            let vj = if volume_form {
                mw
            } else {
                mw * F([p[0].inv_rs, p[1].inv_rs])
            };
            let vf = vj * f;
            let vfg = vf * (r2 / (r2 + eta2));
            tr = tr - vf * r2;
            trv = trv - vfg * r2;
        }
        *m_out = [tr.sum(), trv.sum()];
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn correction_factor_is_bounded_continuous_and_off_where_truncated() {
        // Complete supports: the reciprocal of the moment.
        assert_eq!(correction_factor(3.0 * 0.98), 1.0 / 0.98);
        assert_eq!(correction_factor(3.0 * 1.1), 1.0 / 1.1);
        assert_eq!(correction_factor(3.0 * FULL_MOMENT), 1.0 / FULL_MOMENT);
        // Truncated: off, including no neighbours at all.
        for tr in [0.0, 1.0, 2.05, 3.0 * (TRUNCATED_MOMENT - 1e-9)] {
            assert_eq!(correction_factor(tr), 1.0);
        }
        // Continuous and bounded by 1 / 0.8 across the blend.
        let mut last = correction_factor(2.0);
        for k in 1..=1300 {
            let tr = 2.0 + k as f64 * 1e-3;
            let c = correction_factor(tr);
            assert!((c - last).abs() < 2e-3, "jump at tr {tr}: {last} -> {c}");
            assert!(
                (1.0 / 1.2..=1.0 / TRUNCATED_MOMENT).contains(&c),
                "{c} at {tr}"
            );
            last = c;
        }
    }
}

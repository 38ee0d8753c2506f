//! Rates of the fluid particles: continuity, Eq. (6), and momentum, Eqs. (7)-(9).
//!
//! For fluid particle `i` and every neighbour `j` (fluid or wall dummy, any periodic image),
//! with `r_ij = x_i - x_j`, `grad W = grad_i W(|r_ij|, h)`, superficial densities `rs = n rho`
//! (NOTES errata: Eqs. 7-8 use `n rho` throughout) and volumes `V = m / rs`, two
//! discretisations of the same continuum equations are offered ([`PressureForm`]):
//!
//! - [`PressureForm::Paper`], Eqs. (6)-(7) as printed:
//!   `d rs_i/dt = sum_j m_j u_ij . grad W` and the pressure term
//!   `- sum_j m_j [P_i/rs_i^2 + P_j/rs_j^2 + R_ij (W/W(dp))^4] grad W`;
//! - [`PressureForm::Volume`] (default): `d rs_i/dt = rs_i sum_j V_j u_ij . grad W` and
//!   `- sum_j m_j [(P_i + P_j) / (rs_i rs_j) + R_ij (W/W(dp))^4] grad W`, with `R_ij` built
//!   from `P/(rs_i rs_j)` in place of `P/rs^2`.
//!
//! Both are the energy-consistent pair of one continuity and one momentum form, so both
//! conserve momentum and are stable; they coincide where `rs_i = rs_j`. They differ where the
//! porosity varies: the paper's pressure term is the small difference of two large terms
//! (`P grad rs / rs^2` and `grad (P/rs)`), each discretised with its own error, so a porosity
//! step from 0.43 to 1 over two kernel radii leaves spurious accelerations of order `g`
//! (measured: -400 to +130 m/s^2 at 30 g in a hydrostatic column). The volume form is exact
//! for a uniform pressure whatever the porosity (it only needs `sum_j V_j grad W = 0`, true
//! inside a regular arrangement of equal volumes), and keeps those columns at rest.
//!
//! The tensile-instability term `R_ij` of Eq. (9) is `0.01 (A_i + A_j)` if both pressures are
//! positive and `0.2 (|A_i| + |A_j|)` otherwise, with `A = P/rs^2` (paper) or
//! `A_i = P_i/(rs_i rs_j)` (volume). The viscous term, Eq. (8) after Morris et al. (1997), is
//! `sum_j m_j (mu_i + mu_j) (r_ij . grad W) u_ij / (rs_i rs_j (|r_ij|^2 + 0.01 h^2))` in both,
//! with the no-slip velocity of Eq. (14) for a dummy `j`; continuity uses what [`Point::v_cont`]
//! holds: the velocity (carried porosity: a dummy's is the wall's own) or the superficial flux
//! `n u` (a porosity field: a dummy's is `n_w` times its Eq. 14 velocity; `integrator` module
//! doc).
//!
//! # Kernel correction ([`KernelCorrection`], on by default)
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
//!
//! The external force `f_i/m_i` is added by the integrator (it is held over a step), so this
//! module returns the rest. The loop is a gather over a fixed-order neighbour list: each
//! particle writes only its own rates, so it runs in parallel without locks and gives the same
//! bits for any thread count. Pair terms are antisymmetric, so the internal forces conserve
//! linear momentum to round-off.

use super::kernel::Wendland;
use crate::domain::ImageShifts;
use crate::neighbor::NeighborList;
use glam::DVec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Which discretisation of Eqs. (6)-(7); see the module doc.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum PressureForm {
    /// Eqs. (6)-(7) as printed, with `m_j` and `P/(n rho)^2`.
    Paper,
    /// Volume-weighted: exact for uniform pressure across porosity changes.
    #[default]
    Volume,
}

/// The kernel correction of the pressure gradient, continuity and viscous operators; see the
/// module doc.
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

/// What the pair loop reads of one point (fluid particle or dummy), packed so that one
/// neighbour costs about one and a half cache lines.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C)]
pub(crate) struct Point {
    /// Position (m), as binned (unwrapped since the last rebuild).
    pub x: DVec3,
    /// Velocity for the viscous term (m/s): the fluid's own, or `u_w` of Eq. (14).
    pub v_visc: DVec3,
    /// Velocity for continuity (m/s): with carried porosity the fluid's own, or the wall's
    /// `u_0`; with a porosity field the superficial flux `n u` (a dummy's `n_w u_w`).
    pub v_cont: DVec3,
    /// Mass `m` (kg) for the paper form, volume `V = m / rs` (m^3) for the volume form, in
    /// which `m_j / (rs_i rs_j) = V_j / rs_i` lets the `1 / rs_i` leave the pair loop.
    pub mw: f64,
    /// `1 / rs` (m^3/kg).
    pub inv_rs: f64,
    /// `P / rs^2` for the paper form, `P` for the volume form; its sign is the pressure's.
    pub pv: f64,
    /// Half the pressure-gradient correction `c_i / 2` (1/2 without correction), so that a
    /// pair's factor is `hc_i + hc_j`. Fluid points only.
    pub hc: f64,
    /// Half the viscous correction `cv_i / 2`, as `hc`.
    pub hcv: f64,
}

/// Constants of the pair loop.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PairConstants {
    /// `mu_i + mu_j` (Pa s).
    pub mu_sum: f64,
    /// The viscous regulariser `0.01 h^2` (m^2).
    pub eta2: f64,
    /// `1 / W(dp, h)` (m^3).
    pub inv_w_dp: f64,
    /// Uniform body acceleration `g` (m/s^2).
    pub gravity: DVec3,
    pub form: PressureForm,
}

impl PressureForm {
    /// The value a point carries in [`Point::mw`] for mass `m` and density `rs`.
    #[inline]
    pub(crate) fn mw(self, m: f64, rs: f64) -> f64 {
        match self {
            PressureForm::Paper => m,
            PressureForm::Volume => m / rs,
        }
    }

    /// The value a point carries in [`Point::pv`] for pressure `p` and density `rs`.
    #[inline]
    pub(crate) fn pv(self, p: f64, rs: f64) -> f64 {
        match self {
            PressureForm::Paper => p / (rs * rs),
            PressureForm::Volume => p,
        }
    }
}

/// The moment traces `[tr M_i, tr Mv_i]` of the first `out.len()` points (the fluid) at the
/// present configuration, a gather over their neighbours in `list` (fluid and dummies). The
/// same sums, term for term and in the same order, as those [`fluid_rates`] returns, so that
/// both give the same bits for one configuration.
pub(crate) fn moment_traces(
    list: &NeighborList,
    points: &[Point],
    shifts: &ImageShifts,
    kernel: &Wendland,
    c: &PairConstants,
    out: &mut [[f64; 2]],
) {
    let support2 = kernel.support2();
    let volume_form = c.form == PressureForm::Volume;
    out.par_iter_mut().enumerate().for_each(|(i, m_out)| {
        let xi = points[i].x;
        let mut tr = 0.0;
        let mut trv = 0.0;
        for nb in list.of(i) {
            let pj = &points[nb.j as usize];
            let r = xi - (pj.x + shifts.get(nb.image));
            let r2 = r.length_squared();
            if r2 >= support2 {
                continue;
            }
            let (_, f) = kernel.w_and_f_inside(r2);
            let vj = if volume_form {
                pj.mw
            } else {
                pj.mw * pj.inv_rs
            };
            let vf = vj * f;
            let vfg = vf * (r2 / (r2 + c.eta2));
            tr -= vf * r2;
            trv -= vfg * r2;
        }
        *m_out = [tr, trv];
    });
}

/// Rates of the first `acc.len()` points (the fluid): acceleration without the external force
/// (m/s^2) and `d rs/dt` (kg/m^3/s); and the moment traces `[tr M_i, tr Mv_i]` of the
/// configuration (as [`moment_traces`]), written into the first half of each `moments[i]`
/// after its old first half has been moved to the second (the history the factors of the
/// next evaluation are extrapolated from).
#[allow(clippy::too_many_arguments)]
pub(crate) fn fluid_rates(
    list: &NeighborList,
    points: &[Point],
    shifts: &ImageShifts,
    kernel: &Wendland,
    c: &PairConstants,
    acc: &mut [DVec3],
    drs: &mut [f64],
    moments: &mut [[f64; 4]],
) {
    // One monomorphised loop per form, so that the form is not tested per pair.
    match c.form {
        PressureForm::Volume => rates::<true>(list, points, shifts, kernel, c, acc, drs, moments),
        PressureForm::Paper => rates::<false>(list, points, shifts, kernel, c, acc, drs, moments),
    }
}

#[allow(clippy::too_many_arguments)]
fn rates<const VOLUME: bool>(
    list: &NeighborList,
    points: &[Point],
    shifts: &ImageShifts,
    kernel: &Wendland,
    c: &PairConstants,
    acc: &mut [DVec3],
    drs: &mut [f64],
    moments: &mut [[f64; 4]],
) {
    let support2 = kernel.support2();
    let nf = acc.len() as u32;
    acc.par_iter_mut()
        .zip(drs.par_iter_mut())
        .zip(moments.par_iter_mut())
        .enumerate()
        .for_each(|(i, ((a_out, d_out), m_out))| {
            let pi = points[i];
            let mut a = DVec3::ZERO;
            let mut d = 0.0;
            let mut tr = 0.0;
            let mut trv = 0.0;
            for nb in list.of(i) {
                let pj = &points[nb.j as usize];
                let r = pi.x - (pj.x + shifts.get(nb.image));
                let r2 = r.length_squared();
                if r2 >= support2 {
                    // Inside the Verlet skin but outside the kernel.
                    continue;
                }
                // grad W = f r: kept as the scalar f, so that each term below multiplies r
                // (or a velocity difference) once by a scalar coefficient.
                let (w, f) = kernel.w_and_f_inside(r2);
                // Pair factors of the kernel correction: (c_i + c_j) / 2, with c_j = c_i for
                // a dummy (1 for both without correction).
                let (hc, hcv) = if nb.j < nf {
                    (pj.hc, pj.hcv)
                } else {
                    (pi.hc, pi.hcv)
                };
                let cp = pi.hc + hc;
                let cv = pi.hcv + hcv;
                // Eq. (7) pressure term with the tensile correction of Eq. (9). In the volume
                // form `m_j (P_i + P_j) / (rs_i rs_j) = V_j (P_i + P_j) / rs_i`; the common
                // positive factor `1 / rs_i` does not change the sign tests of Eq. (9) and is
                // applied after the loop.
                let sum = pi.pv + pj.pv;
                let rij = if pi.pv > 0.0 && pj.pv > 0.0 {
                    0.01 * sum
                } else {
                    0.2 * (pi.pv.abs() + pj.pv.abs())
                };
                let ratio = w * c.inv_w_dp;
                let ratio2 = ratio * ratio;
                let fc = f * cp;
                let pressure = -pj.mw * (sum + rij * ratio2 * ratio2) * fc;
                // Eq. (8): r . grad W = f r^2, so the term is
                // `(mu_i + mu_j) V_j f r^2 / (r^2 + eta^2) / rs_i` times the velocity
                // difference (`1 / rs_i` after the loop in the volume form). The moment terms
                // (module doc) are `-V_j f r^2` and `-V_j f r^2 r^2 / (r^2 + eta^2)`, summed
                // as in `moment_traces`.
                let vj = if VOLUME { pj.mw } else { pj.mw * pj.inv_rs };
                let vf = vj * f;
                let vfg = vf * (r2 / (r2 + c.eta2));
                tr -= vf * r2;
                trv -= vfg * r2;
                let visc = if VOLUME {
                    c.mu_sum * cv * vfg
                } else {
                    c.mu_sum * cv * vfg * pi.inv_rs
                };
                a += pressure * r + visc * (pi.v_visc - pj.v_visc);
                // Eq. (6), with m_j (paper) or V_j (volume form, times rs_i after the loop), and
                // the pressure term's correction (the conjugate pair).
                d += pj.mw * fc * (pi.v_cont - pj.v_cont).dot(r);
            }
            *a_out = if VOLUME { a * pi.inv_rs } else { a } + c.gravity;
            *d_out = if VOLUME { d / pi.inv_rs } else { d };
            *m_out = [tr, trv, m_out[0], m_out[1]];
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

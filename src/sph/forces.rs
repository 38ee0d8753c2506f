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
//! with the no-slip velocity of Eq. (14) for a dummy `j`; continuity uses the wall's own
//! velocity for a dummy.
//!
//! The external force `f_i/m_i` is added by the integrator (it is held over a step), so this
//! module returns the rest. The loop is a gather over a fixed-order neighbour list: each
//! particle writes only its own rates, so it runs in parallel without locks and gives the same
//! bits for any thread count. Pair terms are antisymmetric, so the internal forces conserve
//! linear momentum to round-off.

use super::kernel::Wendland;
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

/// What the pair loop reads of one point (fluid particle or dummy), packed so that one
/// neighbour costs about one and a half cache lines.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C)]
pub(crate) struct Point {
    /// Position (m), as binned (unwrapped since the last rebuild).
    pub x: DVec3,
    /// Velocity for the viscous term (m/s): the fluid's own, or `u_w` of Eq. (14).
    pub v_visc: DVec3,
    /// Velocity for continuity (m/s): the fluid's own, or the wall's `u_0`.
    pub v_cont: DVec3,
    /// Mass `m` (kg) for the paper form, volume `V = m / rs` (m^3) for the volume form, in
    /// which `m_j / (rs_i rs_j) = V_j / rs_i` lets the `1 / rs_i` leave the pair loop.
    pub mw: f64,
    /// `1 / rs` (m^3/kg).
    pub inv_rs: f64,
    /// `P / rs^2` for the paper form, `P` for the volume form; its sign is the pressure's.
    pub pv: f64,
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

/// Rates of the first `acc.len()` points (the fluid): acceleration without the external force
/// (m/s^2) and `d rs/dt` (kg/m^3/s).
pub(crate) fn fluid_rates(
    list: &NeighborList,
    points: &[Point],
    shifts: &[DVec3; 27],
    kernel: &Wendland,
    c: &PairConstants,
    acc: &mut [DVec3],
    drs: &mut [f64],
) {
    // One monomorphised loop per form, so that the form is not tested per pair.
    match c.form {
        PressureForm::Volume => rates::<true>(list, points, shifts, kernel, c, acc, drs),
        PressureForm::Paper => rates::<false>(list, points, shifts, kernel, c, acc, drs),
    }
}

fn rates<const VOLUME: bool>(
    list: &NeighborList,
    points: &[Point],
    shifts: &[DVec3; 27],
    kernel: &Wendland,
    c: &PairConstants,
    acc: &mut [DVec3],
    drs: &mut [f64],
) {
    let support2 = kernel.support2();
    acc.par_iter_mut()
        .zip(drs.par_iter_mut())
        .enumerate()
        .for_each(|(i, (a_out, d_out))| {
            let pi = points[i];
            let mut a = DVec3::ZERO;
            let mut d = 0.0;
            for nb in list.of(i) {
                let pj = &points[nb.j as usize];
                let r = pi.x - (pj.x + shifts[nb.image.0 as usize]);
                let r2 = r.length_squared();
                if r2 >= support2 {
                    // Inside the Verlet skin but outside the kernel.
                    continue;
                }
                // grad W = f r: kept as the scalar f, so that each term below multiplies r
                // (or a velocity difference) once by a scalar coefficient.
                let (w, f) = kernel.w_and_f_inside(r2);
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
                let pressure = -pj.mw * (sum + rij * ratio2 * ratio2) * f;
                // Eq. (8): r . grad W = f r^2; `1 / (rs_i rs_j)` (paper) or `1 / rs_i` after
                // the loop (volume form).
                let visc = if VOLUME {
                    pj.mw * c.mu_sum * f * r2 / (r2 + c.eta2)
                } else {
                    pj.mw * c.mu_sum * f * r2 * pi.inv_rs * pj.inv_rs / (r2 + c.eta2)
                };
                a += pressure * r + visc * (pi.v_visc - pj.v_visc);
                // Eq. (6), with m_j (paper) or V_j (volume form, times rs_i after the loop).
                d += pj.mw * f * (pi.v_cont - pj.v_cont).dot(r);
            }
            *a_out = if VOLUME { a * pi.inv_rs } else { a } + c.gravity;
            *d_out = if VOLUME { d / pi.inv_rs } else { d };
        });
}

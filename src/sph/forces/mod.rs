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
//! with the no-slip velocity of Eq. (14) for a dummy `j`; continuity uses what `Point::v_cont`
//! holds: the velocity (carried porosity: a dummy's is the wall's own) or the superficial flux
//! `n u` (a porosity field: a dummy's is `n_w` times its Eq. 14 velocity; `integrator` module
//! doc).
//!
//! Two refinements the paper does not have live in modules of their own: the background
//! pressure split off the volume form's pair sums, its exact gradient added after the loop
//! ([`super::background`], [`super::BackgroundPressure`], off by default: why the saturated
//! deposit needs it, and what it costs), and the kernel correction of the operators
//! ([`correction`], [`KernelCorrection`], on by default).
//!
//! The external force `f_i/m_i` is added by the integrator (it is held over a step), so this
//! module returns the rest. The loop is a gather over a fixed-order neighbour list: each
//! particle writes only its own rates, so it runs in parallel without locks and gives the same
//! bits for any thread count. Pair terms are antisymmetric, so the internal forces conserve
//! linear momentum to round-off. The loop takes two neighbours per pass in two `f64` lanes
//! (`crate::lanes` at `W = 2`: SSE2 on x86-64, the same IEEE operations elsewhere), each
//! lane summing its share of the neighbours and the two shares added at the end; a neighbour
//! outside the kernel (inside the Verlet skin) or the missing second of an odd list gets
//! `f = 0`, which zeroes all its terms. That cut the instructions of a step of the
//! 50,000-particle bench tank by 19 % against one neighbour per pass (`BENCHMARKS.md`); the
//! unit test of this module checks the lanes against that scalar loop.
//!
//! Files: this one holds the momentum loop ([`PressureForm`], the points it reads);
//! `continuity` the half-step continuity pass; [`correction`] the kernel correction and its
//! moment pass; `pairs` the two-neighbour loads that the three loops share.

mod continuity;
pub mod correction;
mod pairs;

pub(crate) use continuity::fluid_continuity;
pub use correction::KernelCorrection;
pub(crate) use correction::{correction_factor, moment_traces};

use crate::domain::ImageShifts;
use crate::lanes::F;
use crate::neighbor::NeighborList;
use crate::sph::background::BackgroundPressure;
use crate::sph::kernel::Wendland;
use glam::DVec3;
use pairs::{kernel_lanes, lane_pair, length2, pair_factor, splat3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Which discretisation of Eqs. (6)-(7); see the [`forces`](self) module doc.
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
    /// What the pair sums of the pressure gradient take: `pv` itself, less the background
    /// pressure `P_b(x)` (Pa) in the volume form with a background (`background` module doc),
    /// for fluid particles and dummies alike.
    pub pe: f64,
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
    /// The background pressure whose exact gradient the loop adds (`background` module doc),
    /// and the reference density it is taken with (kg/m^3).
    pub background: BackgroundPressure,
    pub rho0: f64,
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
/// (m/s^2; continuity, Eq. 6, is [`fluid_continuity`], evaluated at the half step by the
/// integrator); and the moment traces `[tr M_i, tr Mv_i]` of the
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
    moments: &mut [[f64; 4]],
) {
    // One monomorphised loop per form, so that the form is not tested per pair.
    match c.form {
        PressureForm::Volume => rates::<true>(list, points, shifts, kernel, c, acc, moments),
        PressureForm::Paper => rates::<false>(list, points, shifts, kernel, c, acc, moments),
    }
}

/// The pair loop, two neighbours per pass (`pairs::lane_pair`; `crate::lanes` module doc):
/// each lane sums its own share of the neighbours, and the two shares are added at the end.
#[allow(clippy::too_many_arguments)]
fn rates<const VOLUME: bool>(
    list: &NeighborList,
    points: &[Point],
    shifts: &ImageShifts,
    kernel: &Wendland,
    c: &PairConstants,
    acc: &mut [DVec3],
    moments: &mut [[f64; 4]],
) {
    let support2 = F::splat(kernel.support2());
    let nf = acc.len() as u32;
    let zero = F::splat(0.0);
    let (eta2, inv_w_dp, mu_sum) = (F::splat(c.eta2), F::splat(c.inv_w_dp), F::splat(c.mu_sum));
    acc.par_iter_mut()
        .zip(moments.par_iter_mut())
        .enumerate()
        .for_each(|(i, (a_out, m_out))| {
            let pi = points[i];
            let (hci, hcvi) = (F::splat(pi.hc), F::splat(pi.hcv));
            let pvi = F::splat(pi.pv);
            let pei = F::splat(pi.pe);
            let pvi_abs = pvi.abs();
            let pi_positive = pi.pv > 0.0;
            let inv_rsi = F::splat(pi.inv_rs);
            let (vv, xl) = (splat3(pi.v_visc), splat3(pi.x));
            let nbs = list.of(i);
            let (mut ax, mut ay, mut az) = (zero, zero, zero);
            let (mut tr, mut trv) = (zero, zero);
            let mut k = 0;
            while k < nbs.len() {
                let (j, [p0, p1], r, live) = lane_pair(nbs, k, points, shifts, xl);
                k += 2;
                let r2 = length2(r);
                // grad W = f r: kept as the scalar f, so that each term below multiplies r
                // (or a velocity difference) once by a scalar coefficient; f = 0 zeroes every
                // term of a lane outside the kernel.
                let (w, f) = kernel_lanes(kernel, r2, support2, live);
                // Pair factors of the kernel correction (1 for both without correction).
                let cp = pair_factor(hci, j, nf, p0.hc, p1.hc);
                let cv = pair_factor(hcvi, j, nf, p0.hcv, p1.hcv);
                // Eq. (7) pressure term with the tensile correction of Eq. (9). In the volume
                // form `m_j (P_i + P_j) / (rs_i rs_j) = V_j (P_i + P_j) / rs_i`; the common
                // positive factor `1 / rs_i` does not change the sign tests of Eq. (9) and is
                // applied after the loop. The pressure sum takes the pressures less the
                // background (`background` module doc), the tensile term the full ones.
                let pvj = F([p0.pv, p1.pv]);
                let sum = pvi + pvj;
                let sum_e = pei + F([p0.pe, p1.pe]);
                let tensile = F::splat(0.2) * (pvi_abs + pvj.abs());
                let rij = if pi_positive {
                    pvj.gt(zero).select(F::splat(0.01) * sum, tensile)
                } else {
                    tensile
                };
                let ratio = w * inv_w_dp;
                let ratio2 = ratio * ratio;
                let fc = f * cp;
                let mw = F([p0.mw, p1.mw]);
                let pressure = (zero - mw) * (sum_e + rij * ratio2 * ratio2) * fc;
                // Eq. (8): r . grad W = f r^2, so the term is
                // `(mu_i + mu_j) V_j f r^2 / (r^2 + eta^2) / rs_i` times the velocity
                // difference (`1 / rs_i` after the loop in the volume form). The moment terms
                // (`correction` module doc) are `-V_j f r^2` and
                // `-V_j f r^2 r^2 / (r^2 + eta^2)`, summed as in `moment_traces`.
                let vj = if VOLUME {
                    mw
                } else {
                    mw * F([p0.inv_rs, p1.inv_rs])
                };
                let vf = vj * f;
                let vfg = vf * (r2 / (r2 + eta2));
                tr = tr - vf * r2;
                trv = trv - vfg * r2;
                let visc = if VOLUME {
                    mu_sum * cv * vfg
                } else {
                    mu_sum * cv * vfg * inv_rsi
                };
                ax = ax + (pressure * r.0 + visc * (vv.0 - F([p0.v_visc.x, p1.v_visc.x])));
                ay = ay + (pressure * r.1 + visc * (vv.1 - F([p0.v_visc.y, p1.v_visc.y])));
                az = az + (pressure * r.2 + visc * (vv.2 - F([p0.v_visc.z, p1.v_visc.z])));
            }
            let a = DVec3::new(ax.sum(), ay.sum(), az.sum());
            let (tr, trv) = (tr.sum(), trv.sum());
            // The background's gradient, exact (`background` module doc).
            let b = c.background.gradient(c.rho0, c.gravity, pi.x.z) * -pi.inv_rs;
            *a_out = if VOLUME { a * pi.inv_rs + b } else { a } + c.gravity;
            *m_out = [tr, trv, m_out[0], m_out[1]];
        });
}

/// The acceleration (m/s^2) that neighbour `pj` at `r = x_i - x_j` (m, image shift included)
/// gives fluid point `pi`: the pressure, tensile and viscous terms of Eqs. (7)-(9) that the
/// pair loop sums two at a time, one neighbour in plain scalar code; zero outside the kernel.
/// `fluid_j` says whether `pj` is a fluid particle (a dummy takes `pi`'s correction factors).
/// For a fluid pair, `m_i` times this is the negative of `m_j` times the reverse: the
/// fluid's internal forces cancel pair by pair (`background` module doc).
pub(crate) fn pair_acceleration(
    pi: &Point,
    pj: &Point,
    r: DVec3,
    fluid_j: bool,
    kernel: &Wendland,
    c: &PairConstants,
) -> DVec3 {
    let r2 = r.length_squared();
    if r2 >= kernel.support2() {
        return DVec3::ZERO;
    }
    let volume = c.form == PressureForm::Volume;
    let (w, f) = kernel.w_and_f_inside(r2);
    let (hc, hcv) = if fluid_j {
        (pj.hc, pj.hcv)
    } else {
        (pi.hc, pi.hcv)
    };
    let (cp, cv) = (pi.hc + hc, pi.hcv + hcv);
    let sum = pi.pv + pj.pv;
    let rij = if pi.pv > 0.0 && pj.pv > 0.0 {
        0.01 * sum
    } else {
        0.2 * (pi.pv.abs() + pj.pv.abs())
    };
    let ratio = w * c.inv_w_dp;
    let pressure = -pj.mw * ((pi.pe + pj.pe) + rij * ratio.powi(4)) * f * cp;
    let vj = if volume { pj.mw } else { pj.mw * pj.inv_rs };
    let visc = c.mu_sum * cv * vj * f * r2 / (r2 + c.eta2);
    // Both terms carry `1 / rs_i` in the volume form, the viscous one alone in the paper's.
    if volume {
        (pressure * r + visc * (pi.v_visc - pj.v_visc)) * pi.inv_rs
    } else {
        pressure * r + visc * pi.inv_rs * (pi.v_visc - pj.v_visc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Domain;
    use crate::neighbor::CellGrid;
    use rand::{RngExt, SeedableRng};

    /// The pair loop one neighbour at a time, in plain scalar code: the reference of the
    /// two-lane loop (the same terms; only the order of the sums differs).
    fn scalar_rates(
        list: &NeighborList,
        points: &[Point],
        shifts: &ImageShifts,
        kernel: &Wendland,
        c: &PairConstants,
        nf: usize,
    ) -> Vec<(DVec3, f64, [f64; 2])> {
        let volume = c.form == PressureForm::Volume;
        (0..nf)
            .map(|i| {
                let pi = points[i];
                let (mut a, mut d, mut tr, mut trv) = (DVec3::ZERO, 0.0, 0.0, 0.0);
                for nb in list.of(i) {
                    let pj = &points[nb.j as usize];
                    let r = pi.x - (pj.x + shifts.get(nb.image));
                    let r2 = r.length_squared();
                    if r2 >= kernel.support2() {
                        continue;
                    }
                    let fluid_j = (nb.j as usize) < nf;
                    a += pair_acceleration(&pi, pj, r, fluid_j, kernel, c);
                    let f = kernel.w_and_f_inside(r2).1;
                    let hc = if fluid_j { pj.hc } else { pi.hc };
                    let vj = if volume { pj.mw } else { pj.mw * pj.inv_rs };
                    let vfg = vj * f * r2 / (r2 + c.eta2);
                    tr -= vj * f * r2;
                    trv -= vfg * r2;
                    d += pj.mw * f * (pi.hc + hc) * (pi.v_cont - pj.v_cont).dot(r);
                }
                let b = c.background.gradient(c.rho0, c.gravity, pi.x.z) * -pi.inv_rs;
                let a = if volume { a + b } else { a } + c.gravity;
                let d = if volume { d / pi.inv_rs } else { d };
                (a, d, [tr, trv])
            })
            .collect()
    }

    /// The three pair loops (`fluid_rates`, `fluid_continuity`, `moment_traces`) against
    /// [`scalar_rates`] for both forms, and the background's share of the acceleration by
    /// brute force. One long test: the jittered configuration, its wall and its lists are
    /// built once and every check reads them.
    #[test]
    fn two_lane_pair_loop_matches_the_scalar_reference() {
        // A jittered lattice in a box periodic in x and y, the lowest layers "dummies" (index
        // nf and above), pressures of both signs so that both branches of Eq. (9) occur,
        // and odd and even neighbour counts.
        let dp = 0.004;
        let h = 0.005;
        let (nx, ny, nz) = (7, 6, 7);
        let domain = Domain::new(
            DVec3::ZERO,
            DVec3::new(nx as f64 * dp, ny as f64 * dp, nz as f64 * dp),
            [true, true, false],
        )
        .unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut jitter = |s: f64| {
            DVec3::new(
                rng.random_range(-s..s),
                rng.random_range(-s..s),
                rng.random_range(-s..s),
            )
        };
        let mut fluid = Vec::new();
        let mut dummies = Vec::new();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let x = DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * dp
                        + jitter(0.2 * dp);
                    if k < 2 {
                        dummies.push(x)
                    } else {
                        fluid.push(x)
                    }
                }
            }
        }
        let nf = fluid.len();
        let positions: Vec<DVec3> = fluid.iter().chain(&dummies).copied().collect();
        let kernel = Wendland::new(h);
        let mut grid = CellGrid::new(&domain, 2.0 * h + 0.0005).unwrap();
        grid.bin(&positions);
        let mut list = NeighborList::new();
        let nf32 = nf as u32;
        list.build(&grid, &positions, false, |i, j, _| i < nf32 || j < nf32);
        assert!((0..nf).any(|i| !list.of(i).len().is_multiple_of(2)));
        assert!((0..nf).any(|i| list.of(i).len().is_multiple_of(2)));
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let points: Vec<Point> = positions
            .iter()
            .enumerate()
            .map(|(k, &x)| {
                let rs = 1000.0 * rng.random_range(0.4..1.0);
                let m = rs * dp * dp * dp;
                let v = DVec3::new(
                    rng.random_range(-0.1..0.1),
                    rng.random_range(-0.1..0.1),
                    rng.random_range(-0.1..0.1),
                );
                let p = rng.random_range(-2e3..2e4);
                Point {
                    x,
                    v_visc: v,
                    v_cont: if k < nf { v * 0.9 } else { DVec3::ZERO },
                    mw: m,
                    inv_rs: 1.0 / rs,
                    pv: p,
                    hc: 0.5 * rng.random_range(0.95..1.1),
                    hcv: 0.5 * rng.random_range(0.95..1.1),
                    pe: p,
                }
            })
            .collect();
        let shifts = ImageShifts::new(&domain);
        for form in [PressureForm::Volume, PressureForm::Paper] {
            let points: Vec<Point> = points
                .iter()
                .map(|p| {
                    let rs = 1.0 / p.inv_rs;
                    let m = p.mw;
                    Point {
                        mw: form.mw(m, rs),
                        pv: form.pv(p.pv, rs),
                        pe: form.pv(p.pv, rs),
                        ..*p
                    }
                })
                .collect();
            let c = PairConstants {
                mu_sum: 1.2,
                eta2: 0.01 * h * h,
                inv_w_dp: 1.0 / kernel.w_and_f(dp * dp).0,
                gravity: DVec3::new(0.0, 0.0, -294.3),
                form,
                background: BackgroundPressure::None,
                rho0: 1000.0,
            };
            let mut acc = vec![DVec3::ZERO; nf];
            let mut moments = vec![[0.0; 4]; nf];
            fluid_rates(&list, &points, &shifts, &kernel, &c, &mut acc, &mut moments);
            let mut drs = vec![0.0; nf];
            fluid_continuity(&list, &points, &shifts, &kernel, &c, &mut drs);
            let mut traces = vec![[0.0; 2]; nf];
            moment_traces(&list, &points, &shifts, &kernel, &c, &mut traces);
            let reference = scalar_rates(&list, &points, &shifts, &kernel, &c, nf);
            let scale_a = reference.iter().map(|r| r.0.length()).fold(0.0, f64::max);
            let scale_d = reference.iter().map(|r| r.1.abs()).fold(0.0, f64::max);
            for i in 0..nf {
                let (a, d, m) = reference[i];
                assert!((acc[i] - a).length() < 1e-12 * scale_a, "{form:?} a {i}");
                assert!((drs[i] - d).abs() < 1e-12 * scale_d, "{form:?} d {i}");
                for k in 0..2 {
                    assert!(
                        (moments[i][k] - m[k]).abs() < 1e-12 * m[k].abs(),
                        "{form:?} m {i}"
                    );
                    // The separate pass is the same sums in the same order: the same bits.
                    assert_eq!(traces[i][k], moments[i][k]);
                }
            }
            if form == PressureForm::Volume {
                // A background `b` changes the acceleration by
                // `(1 / rs_i) sum_j V_j (b_i + b_j) c_ij grad W - grad b_i / rs_i`, summed
                // here by brute force over every point and image (`background` module doc);
                // the surface cuts the box, so that some points lie above it.
                let bg = BackgroundPressure::Hydrostatic {
                    surface: 0.6 * nz as f64 * dp,
                };
                let b = |p: &Point| bg.at(c.rho0, c.gravity, p.x.z);
                let split: Vec<Point> = points
                    .iter()
                    .map(|p| Point {
                        pe: p.pv - b(p),
                        ..*p
                    })
                    .collect();
                let cb = PairConstants {
                    background: bg,
                    ..c
                };
                let mut acc_b = vec![DVec3::ZERO; nf];
                fluid_rates(
                    &list,
                    &split,
                    &shifts,
                    &kernel,
                    &cb,
                    &mut acc_b,
                    &mut moments,
                );
                let mut largest = 0.0f64;
                for i in 0..nf {
                    let pi = &points[i];
                    let mut sum = DVec3::ZERO;
                    for (j, pj) in points.iter().enumerate() {
                        // The images of the periodic x and y only.
                        for c in (0..27u8).filter(|&c| crate::domain::Image(c).periods()[2] == 0) {
                            let s = domain.image_shift(crate::domain::Image(c));
                            let r = pi.x - (pj.x + s);
                            let r2 = r.length_squared();
                            if (j == i && r2 == 0.0) || r2 >= kernel.support2() {
                                continue;
                            }
                            let cj = if j < nf { pj.hc } else { pi.hc };
                            sum +=
                                pj.mw * (b(pi) + b(pj)) * (pi.hc + cj) * kernel.w_and_f(r2).1 * r;
                        }
                    }
                    let expected = (sum - bg.gradient(cb.rho0, cb.gravity, pi.x.z)) * pi.inv_rs;
                    largest = largest.max(expected.length());
                    let change = acc_b[i] - acc[i];
                    assert!(
                        (change - expected).length() < 1e-9 * expected.length().max(1.0),
                        "background {i}: {change} against {expected}"
                    );
                }
                // Not a vacuous check: the jittered lattice and its wall have G_i != 0.
                assert!(largest > 100.0, "largest background change {largest} m/s^2");
            }
        }
    }
}

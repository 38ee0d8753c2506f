//! Continuity, Eq. (6), alone: the density rate `d rs/dt` (kg/m^3/s) that the integrator
//! evaluates at the half step, a pass over the neighbour lists of its own (`integrator`
//! module doc says why).

use super::pairs::{kernel_lanes, lane_pair, length2, pair_factor, splat3};
use super::{PairConstants, Point, PressureForm};
use crate::domain::ImageShifts;
use crate::lanes::F;
use crate::neighbor::NeighborList;
use crate::sph::kernel::Wendland;
use rayon::prelude::*;

/// `d rs/dt` (kg/m^3/s) of the first `out.len()` points (the fluid), Eq. (6) in the form of
/// [`super::PressureForm`], with the pressure term's pair factors `c_ij`, for the integrator's
/// density update at the half step (`integrator` module doc). Reads `x`, `v_cont`, `mw`,
/// `inv_rs` (volume form) and `hc`.
pub(crate) fn fluid_continuity(
    list: &NeighborList,
    points: &[Point],
    shifts: &ImageShifts,
    kernel: &Wendland,
    c: &PairConstants,
    out: &mut [f64],
) {
    let support2 = F::splat(kernel.support2());
    let nf = out.len() as u32;
    let zero = F::splat(0.0);
    let volume_form = c.form == PressureForm::Volume;
    out.par_iter_mut().enumerate().for_each(|(i, d_out)| {
        let pi = points[i];
        let hci = F::splat(pi.hc);
        let (vc, xl) = (splat3(pi.v_cont), splat3(pi.x));
        let nbs = list.of(i);
        let mut d = zero;
        let mut k = 0;
        while k < nbs.len() {
            let (j, [p0, p1], r, live) = lane_pair(nbs, k, points, shifts, xl);
            k += 2;
            let r2 = length2(r);
            let (_, f) = kernel_lanes(kernel, r2, support2, live);
            let fc = f * pair_factor(hci, j, nf, p0.hc, p1.hc);
            let mw = F([p0.mw, p1.mw]);
            let dot = (vc.0 - F([p0.v_cont.x, p1.v_cont.x])) * r.0
                + (vc.1 - F([p0.v_cont.y, p1.v_cont.y])) * r.1
                + (vc.2 - F([p0.v_cont.z, p1.v_cont.z])) * r.2;
            d = d + mw * fc * dot;
        }
        let d = d.sum();
        *d_out = if volume_form { d / pi.inv_rs } else { d };
    });
}

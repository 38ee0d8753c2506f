//! The excess pore pressure's push on the grains ([`GrainPressure::Gradient`], the `exchange`
//! module doc says why) and its reaction on the fluid.
//!
//! Each slot `s` of the pair list (a grain or a ghost grain) gets the Shepard mean of the
//! excess pressure `p'` over the fluid in its support, `p'_s = sum_i V_i W p'_i / S_s`, and the
//! pair sums `V_s sum_i V_i (p'_i - p'_s) grad W(x_i - x_s)`. A grain's push is its own sum
//! plus its ghosts' mirrored back onto it (a ghost is the grain mirrored, so Eq. 10's
//! derivative through it is the mirrored gradient). Against the fluid's sum of `p'_i grad W`
//! alone, which is exactly minus the derivative of the compression energy through Eq. 10, the
//! mean takes out `p'_s V_s grad S_s`: the change of the fluid's total solid share as a grain
//! moves across the particle lattice. That term pushes grains toward lattice sites with a
//! force of the whole excess pressure (with it, 11.6 % of `V_a |grad p'|` at the worst
//! position under a pressure of 2.4 `|grad p'| h`; without, 3.4 %) and carries no gradient;
//! it is dropped. The reaction is spread over the fluid with Eq. 26's weights, with the drag,
//! so that momentum balances to round-off. Given pair by pair instead, `-V_s V_i (p'_i -
//! p'_s) grad W`, each fluid particle would receive the solids' `(1 - n_i) grad p'` at its own
//! position rather than spread over the kernel, but at the grain scale: the held column of
//! `validate::consolidation::drainage` then rang in alternating rows of particles, growing to
//! 700 Pa by `T_v` 0.6 under a 5 kPa raise.

use super::{Exchange, GrainPressure};
use crate::sph::FluidState;
use glam::DVec3;
use rayon::prelude::*;

impl Exchange {
    /// The excess pressure `p'` (Pa) of fluid particle `j` against the background.
    #[inline]
    fn excess(&self, pressure: &[f64], j: usize) -> f64 {
        let mat = &self.material;
        pressure[j] - self.background.at(mat.density, mat.gravity, self.fx[j].z)
    }

    /// Per slot the Shepard mean of `p'` and the pair sum `V_s sum_i V_i (p'_i - p'_s) grad W`
    /// (ghosts mirrored back), then each grain's push into `self.push`. Needs pass 2's weights.
    pub(super) fn pressure_pass(&mut self, fluid: &FluidState) {
        debug_assert_eq!(self.params.pressure, GrainPressure::Gradient);
        let slots = self.gx.len();
        let n = self.n_real;
        let mut sums = std::mem::take(&mut self.slot_push);
        sums.resize(slots, DVec3::ZERO);
        let me = &*self;
        sums.par_iter_mut().enumerate().for_each(|(s, sum)| {
            let p = &me.pairs;
            let qs = p.g_start[s] as usize..p.g_start[s + 1] as usize;
            let (mut sw, mut swp) = (0.0, 0.0);
            for q in qs.clone() {
                let j = p.g_fluid[q] as usize;
                let w = me.weights[p.g_pair[q] as usize] * me.fvol[j];
                sw += w;
                swp += w * me.excess(&fluid.pressure, j);
            }
            let m = if sw > 0.0 { swp / sw } else { 0.0 };
            let mut acc = DVec3::ZERO;
            for q in qs {
                let j = p.g_fluid[q] as usize;
                let r = me.near.of(me.fx[j] - me.gx[s]);
                let f = me.kernel.w_and_f(r.length_squared()).1;
                acc += (me.fvol[j] * (me.excess(&fluid.pressure, j) - m) * f) * r;
            }
            *sum = me.slot_mirror(s, acc) * me.gvol[s];
        });
        self.push.clear();
        self.push.extend_from_slice(&sums[..n]);
        for (k, &a) in self.ghost_of.iter().enumerate() {
            self.push[a] += sums[n + k];
        }
        self.slot_push = sums;
    }

    /// `v` mirrored across slot `s`'s mirror if it is a ghost, else `v`.
    #[inline]
    fn slot_mirror(&self, s: usize, v: DVec3) -> DVec3 {
        if s < self.n_real {
            v
        } else {
            let m = self.mirrors[self.ghost_mirror[s - self.n_real]].normal;
            v - 2.0 * v.dot(m) * m
        }
    }
}

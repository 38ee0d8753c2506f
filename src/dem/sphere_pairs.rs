//! The pair pass of a system of spheres only: SIMD over contacts.
//!
//! Each task takes a contiguous block of candidate pairs, as the general pass does, in two
//! sweeps:
//! 1. the distance test of every pair; the touching ones are listed, and a pair that came
//!    apart has its history, output and shares cleared (as in the general pass);
//! 2. the touching pairs in groups of `W` ([`super::lanes`]): their grains' positions,
//!    velocities and spins and their histories are gathered into lanes, the contact point
//!    and relative velocity computed and the contact law evaluated for the `W` at once
//!    ([`ContactLaw::evaluate_lanes`]), and the results scattered into the pairs' slots,
//!    outputs and shares.
//!
//! Every lane computes the operations of the general pass (`contact_sphere_sphere`, the
//! relative velocity, [`ContactLaw::evaluate`], the shares' torques) in the same order, so
//! both passes give the same bits (tested), whatever `W`. `W` is chosen at run time from the
//! instruction set: 8 lanes with AVX-512, 4 with AVX2, 2 otherwise (SSE2, the x86-64
//! baseline); the law runs at that width, while the gathers and scatters stay scalar loads and
//! stores.

use super::contacts::{ContactList, PairInputs, PairOut, PairScratch, PairSlot, Share};
use super::lanes::{F, V3};
use super::law::{ContactHistory, HistoryLanes, KinematicsLanes};
use glam::DVec3;
use rayon::prelude::*;

impl ContactList {
    /// [`ContactList::compute`] for a system whose grains are all spheres (`inp.sphere_r`
    /// positive for every grain), `lanes` at a time: 0 for the widest this processor runs
    /// fast; 2, 4 or 8 for that width in baseline code (for tests: any width gives the same
    /// bits).
    pub fn compute_spheres(&mut self, inp: &PairInputs, scratch: &mut [PairScratch], lanes: usize) {
        let n = self.slots.len();
        if n == 0 {
            return;
        }
        let shares = &self.shares[..];
        let chunk = n.div_ceil(scratch.len()).max(1);
        let run = |slots: &mut [PairSlot], outs: &mut [PairOut], sc: &mut PairScratch| match lanes {
            2 => sphere_block::<2>(slots, outs, inp, shares, sc),
            4 => sphere_block::<4>(slots, outs, inp, shares, sc),
            8 => sphere_block::<8>(slots, outs, inp, shares, sc),
            _ => pairs_of_spheres(slots, outs, inp, shares, sc),
        };
        if scratch.len() == 1 {
            run(&mut self.slots, &mut self.out, &mut scratch[0]);
            return;
        }
        self.slots
            .par_chunks_mut(chunk)
            .zip(self.out.par_chunks_mut(chunk))
            .zip(scratch.par_iter_mut())
            .for_each(|((slots, outs), sc)| run(slots, outs, sc));
    }
}

/// One task's block of pairs at the widest lanes this processor has.
fn pairs_of_spheres(
    slots: &mut [PairSlot],
    outs: &mut [PairOut],
    inp: &PairInputs,
    shares: &[Share],
    sc: &mut PairScratch,
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the processor has AVX-512F, the only feature the function enables.
            return unsafe { pairs_avx512(slots, outs, inp, shares, sc) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2, the only feature the function enables.
            return unsafe { pairs_avx2(slots, outs, inp, shares, sc) };
        }
    }
    sphere_block::<2>(slots, outs, inp, shares, sc);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn pairs_avx512(
    slots: &mut [PairSlot],
    outs: &mut [PairOut],
    inp: &PairInputs,
    shares: &[Share],
    sc: &mut PairScratch,
) {
    sphere_block::<8>(slots, outs, inp, shares, sc);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn pairs_avx2(
    slots: &mut [PairSlot],
    outs: &mut [PairOut],
    inp: &PairInputs,
    shares: &[Share],
    sc: &mut PairScratch,
) {
    sphere_block::<4>(slots, outs, inp, shares, sc);
}

/// The two sweeps of the module doc over one block of pairs, `W` lanes at a time.
#[inline(always)]
fn sphere_block<const W: usize>(
    slots: &mut [PairSlot],
    outs: &mut [PairOut],
    inp: &PairInputs,
    shares: &[Share],
    sc: &mut PairScratch,
) {
    let st = inp.state;
    let r = inp.sphere_r;
    let touching = &mut sc.touching;
    touching.clear();
    for (p, (slot, out)) in slots.iter_mut().zip(outs.iter_mut()).enumerate() {
        let (a, b) = (slot.a as usize, slot.b as usize);
        let d = (st.position[b] + inp.shifts.get(slot.image)) - st.position[a];
        let dist2 = d.length_squared();
        let reach = r[a] + r[b];
        if dist2 < reach * reach && dist2 != 0.0 {
            touching.push(p as u32);
        } else if slot.live {
            slot.hist = ContactHistory::default();
            *out = PairOut::default();
            shares[slot.at_a as usize].store(DVec3::ZERO, DVec3::ZERO);
            shares[slot.at_b as usize].store(DVec3::ZERO, DVec3::ZERO);
            slot.live = false;
        }
    }
    for group in touching.chunks(W) {
        // Short groups repeat their last pair; its lanes are computed and not stored.
        let mut idx = [group[group.len() - 1] as usize; W];
        idx[..group.len()]
            .iter_mut()
            .zip(group)
            .for_each(|(i, &p)| *i = p as usize);
        let mut xa = V3::<W>::default();
        let mut xb = V3::<W>::default();
        let mut va = V3::<W>::default();
        let mut vb = V3::<W>::default();
        let mut wa = V3::<W>::default();
        let mut wb = V3::<W>::default();
        let mut hist = HistoryLanes::<W>::default();
        let (mut ra, mut rb) = (F::<W>::splat(0.0), F::<W>::splat(0.0));
        let (mut m_eff, mut r_roll) = (F::<W>::splat(0.0), F::<W>::splat(0.0));
        for (l, &p) in idx.iter().enumerate() {
            let s = &slots[p];
            let (a, b) = (s.a as usize, s.b as usize);
            xa.set(l, st.position[a]);
            xb.set(l, st.position[b] + inp.shifts.get(s.image));
            va.set(l, st.velocity[a]);
            vb.set(l, st.velocity[b]);
            wa.set(l, st.angular_velocity[a]);
            wb.set(l, st.angular_velocity[b]);
            hist.shear.set(l, s.hist.shear);
            hist.roll.set(l, s.hist.roll);
            ra.0[l] = r[a];
            rb.0[l] = r[b];
            m_eff.0[l] = s.m_eff;
            r_roll.0[l] = s.r_roll;
        }
        // contact_sphere_sphere, then the point relative to each centre as the general pass
        // forms it (through the world point).
        let d = xb - xa;
        let dist = d.length_squared().sqrt();
        let normal = d.scale(F::splat(1.0) / dist);
        let depth = (ra + rb) - dist;
        let point = xa + normal.scale(ra - F::splat(0.5) * depth);
        let (arm_a, arm_b) = (point - xa, point - xb);
        let vrel = (vb + wb.cross(arm_b)) - (va + wa.cross(arm_a));
        let kin = KinematicsLanes {
            normal,
            depth,
            vrel,
            wrel: wb - wa,
            m_eff,
            r_roll,
        };
        let f = inp.law.evaluate_lanes(&kin, inp.dt, &mut hist);
        let ta = -arm_a.cross(f.force) - f.moment;
        let tb = arm_b.cross(f.force) + f.moment;
        for (l, &p) in idx.iter().enumerate().take(group.len()) {
            let s = &mut slots[p];
            s.live = true;
            s.hist = ContactHistory {
                shear: hist.shear.lane(l),
                roll: hist.roll.lane(l),
            };
            let force = f.force.lane(l);
            shares[s.at_a as usize].store(-force, ta.lane(l));
            shares[s.at_b as usize].store(force, tb.lane(l));
            outs[p] = PairOut {
                force,
                fn_: f.fn_.0[l],
                depth: depth.0[l],
                branch: arm_a.lane(l),
                branch_b: arm_b.lane(l),
            };
        }
    }
}

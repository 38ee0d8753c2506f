//! The pair pass of a system of spheres only: SIMD over contacts.
//!
//! Each task takes a contiguous block of candidate pairs, as the general pass does, in two
//! sweeps:
//! 1. the distance test of every pair; the touching ones are listed, their inputs (centre
//!    offset, velocities, spins, history) copied into [`Columns`], and a pair that came
//!    apart has its history, output and shares cleared (as in the general pass);
//! 2. the touching pairs in groups of `W` ([`super::lanes`]): each input loaded as `W`
//!    contiguous values, the contact point and relative velocity computed and the contact
//!    law evaluated for the `W` at once ([`ContactLaw::evaluate_lanes`]), and the results
//!    stored into the pairs' slots, outputs and shares.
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

/// The inputs of a block's touching pairs, one column per scalar in blocks of 8 rows, so
/// that a group of `W` pairs loads each input as `W` contiguous values: lanes assembled from
/// scattered scalar stores just before a vector load would stall the load (a store-forwarding
/// failure each).
#[derive(Debug, Default, Clone)]
pub(crate) struct Columns(Vec<[[f64; ROWS]; COLUMNS]>);

/// Rows per block of [`Columns`]: the widest lanes.
const ROWS: usize = 8;

/// The columns: the centre offset `d = x_b - x_a` (3), the velocities and spins of `a` and
/// `b` (12), the shear and rolling history (6), the two radii, the effective mass and the
/// rolling radius.
const COLUMNS: usize = 25;

impl Columns {
    /// Row `row`: the vectors' components in columns 0-20, then the scalars.
    #[inline(always)]
    fn put(&mut self, row: usize, vectors: [DVec3; 7], scalars: [f64; 4]) {
        let (block, at) = (&mut self.0[row / ROWS], row % ROWS);
        for (c, v) in vectors.into_iter().enumerate() {
            block[3 * c][at] = v.x;
            block[3 * c + 1][at] = v.y;
            block[3 * c + 2][at] = v.z;
        }
        for (c, v) in scalars.into_iter().enumerate() {
            block[21 + c][at] = v;
        }
    }
}

/// Lanes `at ..` of column `c` of a block.
#[inline(always)]
fn lanes<const W: usize>(block: &[[f64; ROWS]; COLUMNS], c: usize, at: usize) -> F<W> {
    F(std::array::from_fn(|l| block[c][at + l]))
}

#[inline(always)]
fn lanes3<const W: usize>(block: &[[f64; ROWS]; COLUMNS], c: usize, at: usize) -> V3<W> {
    V3 {
        x: lanes(block, c, at),
        y: lanes(block, c + 1, at),
        z: lanes(block, c + 2, at),
    }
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
    let (touching, cols) = (&mut sc.touching, &mut sc.columns);
    touching.clear();
    // A row for every candidate, allocated once: 200 bytes per candidate pair, beside the
    // 248 of its slot. Growing the rows as pairs come to touch was measured 10 % slower (the
    // check in the copy loop).
    if cols.0.len() < slots.len().div_ceil(ROWS) {
        cols.0
            .resize(slots.len().div_ceil(ROWS), [[0.0; ROWS]; COLUMNS]);
    }
    for (p, (slot, out)) in slots.iter_mut().zip(outs.iter_mut()).enumerate() {
        let (a, b) = (slot.a as usize, slot.b as usize);
        let d = (st.position[b] + inp.shifts.get(slot.image)) - st.position[a];
        let dist2 = d.length_squared();
        let reach = r[a] + r[b];
        // The general pass's test, written the same way so that a NaN position (a blown-up
        // step) touches there and here alike.
        if !(dist2 >= reach * reach || dist2 == 0.0) {
            let (va, vb) = (st.velocity[a], st.velocity[b]);
            let (wa, wb) = (st.angular_velocity[a], st.angular_velocity[b]);
            let (sh, ro) = (slot.hist.shear, slot.hist.roll);
            cols.put(
                touching.len(),
                [d, va, vb, wa, wb, sh, ro],
                [r[a], r[b], slot.m_eff, slot.r_roll],
            );
            touching.push(p as u32);
        } else if slot.live {
            slot.hist = ContactHistory::default();
            *out = PairOut::default();
            // SAFETY: these shares are this pair's, written by this task only (`Share`).
            unsafe {
                shares[slot.at_a as usize].store(DVec3::ZERO, DVec3::ZERO);
                shares[slot.at_b as usize].store(DVec3::ZERO, DVec3::ZERO);
            }
            slot.live = false;
        }
    }
    // The rows past the last pair hold old or zero inputs: their lanes are computed (may be
    // NaN) and not stored.
    for (bi, block) in cols.0[..touching.len().div_ceil(ROWS)].iter().enumerate() {
        for at in (0..ROWS).step_by(W) {
            let first = bi * ROWS + at;
            if first >= touching.len() {
                break;
            }
            let group = &touching[first..(first + W).min(touching.len())];
            group_of_spheres::<W>(block, at, group, slots, outs, inp, shares);
        }
    }
}

/// The `group.len() <= W` touching pairs of `group`, whose inputs are rows `at ..` of
/// `block`.
#[inline(always)]
fn group_of_spheres<const W: usize>(
    block: &[[f64; ROWS]; COLUMNS],
    at: usize,
    group: &[u32],
    slots: &mut [PairSlot],
    outs: &mut [PairOut],
    inp: &PairInputs,
    shares: &[Share],
) {
    let d = lanes3::<W>(block, 0, at);
    let (va, vb) = (lanes3::<W>(block, 3, at), lanes3::<W>(block, 6, at));
    let (wa, wb) = (lanes3::<W>(block, 9, at), lanes3::<W>(block, 12, at));
    let mut hist = HistoryLanes {
        shear: lanes3::<W>(block, 15, at),
        roll: lanes3::<W>(block, 18, at),
    };
    let (ra, rb) = (lanes::<W>(block, 21, at), lanes::<W>(block, 22, at));
    // contact_sphere_sphere, and the arms as the general pass forms them.
    let dist = d.length_squared().sqrt();
    let normal = d.scale(F::splat(1.0) / dist);
    let depth = (ra + rb) - dist;
    let arm_a = normal.scale(ra - F::splat(0.5) * depth);
    let arm_b = arm_a - d;
    let vrel = (vb + wb.cross(arm_b)) - (va + wa.cross(arm_a));
    let kin = KinematicsLanes {
        normal,
        depth,
        vrel,
        wrel: wb - wa,
        m_eff: lanes::<W>(block, 23, at),
        r_roll: lanes::<W>(block, 24, at),
    };
    let f = inp.law.evaluate_lanes(&kin, inp.dt, &mut hist);
    let ta = -arm_a.cross(f.force) - f.moment;
    let tb = arm_b.cross(f.force) + f.moment;
    for (l, &p) in group.iter().enumerate() {
        let p = p as usize;
        let s = &mut slots[p];
        s.live = true;
        s.hist = ContactHistory {
            shear: hist.shear.lane(l),
            roll: hist.roll.lane(l),
        };
        let force = f.force.lane(l);
        // SAFETY: these shares are this pair's, written by this task only (`Share`).
        unsafe {
            shares[s.at_a as usize].store(-force, ta.lane(l));
            shares[s.at_b as usize].store(force, tb.lane(l));
        }
        outs[p] = PairOut {
            force,
            fn_: f.fn_.0[l],
            depth: depth.0[l],
            branch: arm_a.lane(l),
            branch_b: arm_b.lane(l),
        };
    }
}

//! Grain-grain contacts: persistent per-pair state, the parallel per-pair force pass, and the
//! fixed-order gather onto grains.
//!
//! Every candidate pair of the broad phase has a slot holding its contact history (shear
//! displacement, rolling moment) and its narrow-phase cache. Slots are sorted by a
//! [`ContactKey`] made of the two grains' ids and the periodic shift between their *unwrapped*
//! positions, which does not change when a grain is wrapped into the box: on a rebuild the new
//! candidate list is sorted by key and merged with the old one, so that history survives
//! rebuilds and periodic wraps, and the slot order (hence every sum) is independent of the
//! grid's traversal and of the thread count.
//!
//! Forces are computed per pair in parallel; each pair writes its force and torque on each of
//! its two grains into that grain's entry of a CSR table built at rebuild (one entry per
//! (grain, pair), written by that pair only), and each grain then sums its entries in CSR
//! order. The sums are read sequentially, and their order is fixed: no accumulation across
//! threads, no float atomics. An entry ([`Share`]) is one cache line written through an
//! `UnsafeCell` by its one pair, whichever task holds it, and read only after the pass: no
//! two threads touch an entry at once.

use super::law::{ContactForce, ContactHistory, ContactKinematics, ContactLaw};
use super::{GrainState, Shape, ShapeLibrary};
use crate::domain::{Image, ImageShifts};
use crate::geometry::Pose;
use crate::geometry::contact_sphere::{contact_block_sphere, contact_sphere_sphere};
use crate::geometry::narrow::{NarrowStats, PairCache, narrow_block_block};
use crate::geometry::overlap_block_block::OverlapScratch;
use crate::lanes::F;
use crate::neighbor::CandidatePair;
use glam::{DMat3, DVec3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::cell::UnsafeCell;

/// Identity of a grain-grain contact: ids `a < b` and the periodic shift `k` (box lengths per
/// axis) such that the separation is `unwrapped(b) + k L - unwrapped(a)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct ContactKey {
    pub a: u64,
    pub b: u64,
    pub shift: [i32; 3],
}

/// One candidate pair: grain indices (`id[a] < id[b]`), the image of `b` seen from `a`, and its
/// persistent state. `repr(C)`: what the distance test of a pair apart reads (indices, image,
/// `live`) shares the first cache line with the history.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct PairSlot {
    pub a: u32,
    pub b: u32,
    /// Positions of this pair's entries in the CSR table of `a` and of `b`.
    #[serde(skip)]
    pub at_a: u32,
    #[serde(skip)]
    pub at_b: u32,
    pub image: Image,
    /// Whether the pair's history or output may be non-zero; a pair that stays apart with
    /// this false costs its distance test only, no writes.
    #[serde(default = "yes")]
    pub live: bool,
    pub hint: u32,
    /// Effective mass `m_a m_b / (m_a + m_b)` (kg) and rolling radius `r_a r_b / (r_a + r_b)`
    /// of two spheres, else 0 (m): constants of the pair, set at each rebuild.
    #[serde(skip)]
    pub m_eff: f64,
    #[serde(skip)]
    pub r_roll: f64,
    pub hist: ContactHistory,
    pub key: ContactKey,
    pub cache: PairCache,
}

fn yes() -> bool {
    true
}

/// What one pair did this step, for observers (the forces on grains go through [`Share`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct PairOut {
    /// Force on `b` (N); `a` gets the opposite.
    pub force: DVec3,
    /// Signed normal force (N).
    pub fn_: f64,
    /// Overlap depth (m), 0 when not touching.
    pub depth: f64,
    /// Contact point (world, relative to `a`'s centroid) (m).
    pub branch: DVec3,
    /// Contact point relative to `b`'s centroid (m); the lever arms are the two lengths
    /// (taken where they are needed, not at every step).
    pub branch_b: DVec3,
}

/// One grain's share of one pair this step: the force (N) in lanes 0-2 and the torque about
/// the centroid (N m) in lanes 4-6 of one cache line (lanes 3 and 7 zero), so that the gather
/// adds a share as one vector. Zero for a pair that does not touch.
///
/// Each share belongs to one (grain, pair) of the CSR table and is written by that pair only,
/// from whichever task holds the pair, during the pair pass; it is read by the grain's gather
/// only after the pass has joined. So no two threads ever touch a share at once, which
/// [`Share::store`]'s contract states and its callers keep; nothing is accumulated across
/// threads.
#[repr(C, align(64))]
#[derive(Debug, Default)]
pub(crate) struct Share(UnsafeCell<[f64; 8]>);

// SAFETY: a share is written only through `Share::store`, whose callers guarantee that no
// other thread reads or writes that share during the call (the pass structure above).
unsafe impl Sync for Share {}

impl Share {
    /// Sets the force and torque.
    ///
    /// # Safety
    /// No other thread may read or write this share during the call: the caller is the pass
    /// that owns the share's pair, and the share is read only once that pass has joined.
    #[inline]
    pub unsafe fn store(&self, f: DVec3, t: DVec3) {
        // SAFETY: exclusive during the call, by the contract.
        unsafe { *self.0.get() = [f.x, f.y, f.z, 0.0, t.x, t.y, t.z, 0.0] };
    }

    /// The lanes: force in 0-2, torque in 4-6.
    #[inline]
    pub fn lanes(&self) -> F<8> {
        // SAFETY: no store runs on this share while it is read (see `store`).
        F(unsafe { *self.0.get() })
    }
}

impl Clone for Share {
    fn clone(&self) -> Share {
        Share(UnsafeCell::new(self.lanes().0))
    }
}

/// Per-task scratch for the pair pass.
#[derive(Debug, Default, Clone)]
pub(crate) struct PairScratch {
    pub overlap: OverlapScratch,
    pub stats: NarrowStats,
}

/// The persistent grain-grain contact list.
#[derive(Debug, Clone, Default)]
pub(crate) struct ContactList {
    pub slots: Vec<PairSlot>,
    pub out: Vec<PairOut>,
    /// `csr[csr_start[k]..csr_start[k + 1]]`: the pairs of grain `k` as `(pair, is_b)`.
    pub csr_start: Vec<u32>,
    pub csr: Vec<(u32, bool)>,
    /// `shares[e]`: what the pair of `csr[e]` does to its grain this step.
    pub shares: Vec<Share>,
    /// The pairs as rows, for a system of spheres ([`super::sphere_pairs`]).
    pub rows: Vec<super::sphere_pairs::PairRows>,
    /// Whether the rows are in use: then they, not the slots, hold the history, and the
    /// results are theirs, not `out`'s.
    pub rows_live: bool,
    /// Row of each pair (slot order) while the rows are in use.
    pub row_of: Vec<u32>,
    spare: Vec<PairSlot>,
    cursor: Vec<u32>,
}

/// Read-only inputs of the pair pass.
pub(crate) struct PairInputs<'a> {
    pub state: &'a GrainState,
    pub rot: &'a [DMat3],
    /// Bounding radius per grain (m).
    pub radii: &'a [f64],
    /// Sphere radius per grain (m), 0 for a block.
    pub sphere_r: &'a [f64],
    pub library: &'a ShapeLibrary,
    pub shifts: &'a ImageShifts,
    pub law: &'a ContactLaw,
    pub dt: f64,
}

impl ContactList {
    /// Replaces the candidate pairs with `pairs` (grid order), carrying the state of pairs
    /// that were already candidates. Allocation-free once buffers have grown.
    /// `sphere_r`: sphere radius per grain (m), 0 for a block.
    /// The rows are given up (their history taken back into the slots first).
    pub fn rebuild(&mut self, pairs: &[CandidatePair], state: &GrainState, sphere_r: &[f64]) {
        self.rows_to_slots();
        self.spare.clear();
        for p in pairs {
            let (mut a, mut b, mut image) = (p.i, p.j, p.image);
            if state.id[a as usize] > state.id[b as usize] {
                std::mem::swap(&mut a, &mut b);
                image = image.inverse();
            }
            let s = image.periods();
            let (pa, pb) = (state.periods[a as usize], state.periods[b as usize]);
            let key = ContactKey {
                a: state.id[a as usize],
                b: state.id[b as usize],
                shift: [
                    s[0] - pb[0] + pa[0],
                    s[1] - pb[1] + pa[1],
                    s[2] - pb[2] + pa[2],
                ],
            };
            let (ma, mb) = (state.mass[a as usize], state.mass[b as usize]);
            let (ra, rb) = (sphere_r[a as usize], sphere_r[b as usize]);
            self.spare.push(PairSlot {
                a,
                b,
                at_a: 0,
                at_b: 0,
                image,
                m_eff: ma * mb / (ma + mb),
                r_roll: if ra > 0.0 && rb > 0.0 {
                    ra * rb / (ra + rb)
                } else {
                    0.0
                },
                key,
                hist: ContactHistory::default(),
                cache: PairCache::new(DVec3::ZERO),
                hint: 0,
                live: true,
            });
        }
        self.spare.sort_unstable_by_key(|s| s.key);
        // Merge: both lists are sorted by key.
        let mut old = 0;
        for new in self.spare.iter_mut() {
            while old < self.slots.len() && self.slots[old].key < new.key {
                old += 1;
            }
            if old < self.slots.len() && self.slots[old].key == new.key {
                let o = &self.slots[old];
                new.hist = o.hist;
                new.cache = o.cache;
                new.hint = o.hint;
            } else {
                // A fresh pair: a zero axis asks the pair pass to seed the narrow phase with
                // the centroid direction.
                new.cache.axis = DVec3::ZERO;
            }
        }
        std::mem::swap(&mut self.slots, &mut self.spare);
        self.out.clear();
        self.out.resize(self.slots.len(), PairOut::default());
        // CSR of pairs per grain, in slot order.
        let n = state.len();
        self.csr_start.clear();
        self.csr_start.resize(n + 1, 0);
        for s in &self.slots {
            self.csr_start[s.a as usize + 1] += 1;
            self.csr_start[s.b as usize + 1] += 1;
        }
        for k in 0..n {
            self.csr_start[k + 1] += self.csr_start[k];
        }
        self.csr.clear();
        self.csr.resize(self.csr_start[n] as usize, (0, false));
        // Fill with a cursor per grain, in slot order.
        let cursor = &mut self.cursor;
        cursor.clear();
        cursor.extend_from_slice(&self.csr_start[..n]);
        for (p, s) in self.slots.iter_mut().enumerate() {
            let ca = &mut cursor[s.a as usize];
            self.csr[*ca as usize] = (p as u32, false);
            s.at_a = *ca;
            *ca += 1;
            let cb = &mut cursor[s.b as usize];
            self.csr[*cb as usize] = (p as u32, true);
            s.at_b = *cb;
            *cb += 1;
        }
        self.shares.clear();
        self.shares.resize_with(self.csr.len(), Share::default);
    }

    /// The per-pair force pass, in parallel over `scratch.len()` contiguous blocks of pairs.
    pub fn compute(&mut self, inp: &PairInputs, scratch: &mut [PairScratch]) {
        let n = self.slots.len();
        if n == 0 {
            return;
        }
        let shares = &self.shares[..];
        if scratch.len() == 1 {
            let sc = &mut scratch[0];
            for (slot, out) in self.slots.iter_mut().zip(self.out.iter_mut()) {
                pair_force(slot, inp, sc, out, shares);
            }
            return;
        }
        let chunk = n.div_ceil(scratch.len()).max(1);
        self.slots
            .par_chunks_mut(chunk)
            .zip(self.out.par_chunks_mut(chunk))
            .zip(scratch.par_iter_mut())
            .for_each(|((slots, outs), sc)| {
                for (slot, out) in slots.iter_mut().zip(outs.iter_mut()) {
                    pair_force(slot, inp, sc, out, shares);
                }
            });
    }
}

/// The geometry of one pair's contact, in the world frame: unit normal from `a` to `b`, depth,
/// and the contact point relative to `a`'s centroid and to `b`'s (taken from the shape that
/// found it, not through the world point, so that no digits are lost to the positions).
#[inline]
fn pair_geometry(
    slot: &mut PairSlot,
    inp: &PairInputs,
    xa: DVec3,
    xb: DVec3,
    sc: &mut PairScratch,
) -> Option<(DVec3, f64, DVec3, DVec3)> {
    let (a, b) = (slot.a as usize, slot.b as usize);
    let st = inp.state;
    let reach = inp.radii[a] + inp.radii[b];
    let d = xb - xa;
    if d.length_squared() >= reach * reach {
        return None;
    }
    let (sra, srb) = (inp.sphere_r[a], inp.sphere_r[b]);
    if sra > 0.0 && srb > 0.0 {
        return contact_sphere_sphere(sra, srb, d)
            .map(|c| (c.normal, c.depth, c.point, c.point - d));
    }
    let sa = &inp.library.shapes()[st.shape[a] as usize];
    let sb = &inp.library.shapes()[st.shape[b] as usize];
    match (sa, sb) {
        (Shape::Sphere(ra), Shape::Sphere(rb)) => {
            contact_sphere_sphere(*ra, *rb, d).map(|c| (c.normal, c.depth, c.point, c.point - d))
        }
        (Shape::Block(pa), Shape::Block(pb)) => {
            let ra = inp.rot[a];
            // A provably separated pair costs its cache check only, not a relative pose.
            if slot.cache.provably_apart(
                pa.bounding_radius(),
                pb.bounding_radius(),
                &st.odometer[a],
                &st.odometer[b],
            ) {
                sc.stats.skipped += 1;
                return None;
            }
            let pose_a = Pose { rot: ra, pos: xa };
            let pose_b = Pose {
                rot: inp.rot[b],
                pos: xb,
            };
            let rel = pose_a.relative(&pose_b);
            if slot.cache.axis.length_squared() == 0.0 {
                slot.cache = PairCache::new(rel.pos);
            }
            let o = narrow_block_block(
                pa,
                pb,
                &rel,
                &st.odometer[a],
                &st.odometer[b],
                &mut slot.cache,
                &mut sc.overlap,
                &mut sc.stats,
            )?;
            // The geometry keeps the overlap centroid inside the lens, down to vanishing
            // overlaps (geometry::overlap_block_block).
            let arm = ra * o.centroid;
            Some((ra * o.normal, o.depth, arm, arm - d))
        }
        (Shape::Block(pa), Shape::Sphere(rb)) => {
            let ra = inp.rot[a];
            let c = ra.transpose() * d;
            let pc = contact_block_sphere(pa, *rb, c, &mut slot.hint)?;
            let arm = ra * pc.point;
            Some((ra * pc.normal, pc.depth, arm, arm - d))
        }
        (Shape::Sphere(ra_), Shape::Block(pb)) => {
            let rb = inp.rot[b];
            let c = rb.transpose() * (-d);
            let pc = contact_block_sphere(pb, *ra_, c, &mut slot.hint)?;
            let arm = rb * pc.point;
            Some((-(rb * pc.normal), pc.depth, arm + d, arm))
        }
    }
}

/// One pair's force this step into `out` and into its grains' shares; resets the history of
/// a pair that no longer touches.
#[inline]
fn pair_force(
    slot: &mut PairSlot,
    inp: &PairInputs,
    sc: &mut PairScratch,
    out: &mut PairOut,
    shares: &[Share],
) {
    let (a, b) = (slot.a as usize, slot.b as usize);
    let st = inp.state;
    let xa = st.position[a];
    let xb = st.position[b] + inp.shifts.get(slot.image);
    let Some((normal, depth, ra, rb)) = pair_geometry(slot, inp, xa, xb, sc) else {
        if slot.live {
            slot.hist = ContactHistory::default();
            *out = PairOut::default();
            // SAFETY: these shares are this pair's, written by this task only (`Share`).
            unsafe {
                shares[slot.at_a as usize].store(DVec3::ZERO, DVec3::ZERO);
                shares[slot.at_b as usize].store(DVec3::ZERO, DVec3::ZERO);
            }
            slot.live = false;
        }
        return;
    };
    slot.live = true;
    let (wa, wb) = (st.angular_velocity[a], st.angular_velocity[b]);
    let vrel = (st.velocity[b] + wb.cross(rb)) - (st.velocity[a] + wa.cross(ra));
    let kin = ContactKinematics {
        normal,
        depth,
        vrel,
        wrel: wb - wa,
        m_eff: slot.m_eff,
        r_roll: slot.r_roll,
    };
    let ContactForce { force, moment, fn_ } = inp.law.evaluate(&kin, inp.dt, &mut slot.hist);
    // SAFETY: these shares are this pair's, written by this task only (`Share`).
    unsafe {
        shares[slot.at_a as usize].store(-force, -ra.cross(force) - moment);
        shares[slot.at_b as usize].store(force, rb.cross(force) + moment);
    }
    *out = PairOut {
        force,
        fn_,
        depth,
        branch: ra,
        branch_b: rb,
    };
}

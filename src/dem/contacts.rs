//! Grain-grain contacts: persistent per-pair state and the parallel per-pair force pass (the
//! fixed-order sum onto grains is [`super::gather`]).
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

use super::law::{ContactForce, ContactHistory, ContactKinematics, NormalModel};
use super::pairs::{ContactKey, PairInputs, PairOut, PairScratch, PairSlot, Share};
use super::sphere_pairs::RowSet;
use super::{GrainState, Shape};
use crate::domain::ImageShifts;
use crate::geometry::Pose;
use crate::geometry::contact_sphere::{contact_block_sphere, contact_sphere_sphere};
use crate::geometry::narrow::{PairCache, narrow_block_block};
use crate::neighbor::CandidatePair;
use glam::DVec3;
use rayon::prelude::*;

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
    /// The pairs as rows, for a system of spheres ([`super::sphere_pairs`]); while they are
    /// in use they, not the slots, hold the history, and the results are theirs, not `out`'s.
    pub rows: RowSet,
    spare: Vec<PairSlot>,
    cursor: Vec<u32>,
}

impl ContactList {
    /// A list as a checkpoint holds it (`super::checkpoint`): slots with their CSR places and
    /// last results, the CSR table; the per-step shares are allocated, the rows not in use.
    pub fn restored(
        slots: Vec<PairSlot>,
        out: Vec<PairOut>,
        csr_start: Vec<u32>,
        csr: Vec<(u32, bool)>,
    ) -> ContactList {
        let mut shares = Vec::new();
        shares.resize_with(csr.len(), Share::default);
        ContactList {
            slots,
            out,
            csr_start,
            csr,
            shares,
            ..ContactList::default()
        }
    }

    /// Replaces the candidate pairs with `pairs` (grid order), carrying the state of pairs
    /// that were already candidates. Allocation-free once buffers have grown.
    /// `sphere_r`: sphere radius per grain (m), 0 for a block.
    /// The rows are given up (their history taken back into the slots first).
    pub fn rebuild(&mut self, pairs: &[CandidatePair], state: &GrainState, sphere_r: &[f64]) {
        self.rows.give_back(&mut self.slots);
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
        // One instance of the pass per normal model: the depth law's pays nothing for the
        // other's.
        if inp.law.normal_model == NormalModel::Volume {
            self.compute_as::<true>(inp, scratch);
        } else {
            self.compute_as::<false>(inp, scratch);
        }
    }

    fn compute_as<const VOLUME: bool>(&mut self, inp: &PairInputs, scratch: &mut [PairScratch]) {
        let n = self.slots.len();
        let shares = &self.shares[..];
        if scratch.len() == 1 {
            let sc = &mut scratch[0];
            for (slot, out) in self.slots.iter_mut().zip(self.out.iter_mut()) {
                pair_force::<VOLUME>(slot, inp, sc, out, shares);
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
                    pair_force::<VOLUME>(slot, inp, sc, out, shares);
                }
            });
    }

    /// Puts the candidate pairs into rows (`on`: the SIMD sphere pass runs next), or takes
    /// their history back into the slots (`on` false: the general pass runs next). Nothing
    /// happens when the rows already are as asked.
    pub fn use_rows(
        &mut self,
        on: bool,
        state: &GrainState,
        sphere_r: &[f64],
        shifts: &ImageShifts,
    ) {
        if on == self.rows.live() {
            return;
        }
        if on {
            self.rows.fill(&self.slots, state, sphere_r, shifts);
        } else {
            self.rows.give_back(&mut self.slots);
        }
    }

    /// The pairs of grain `i` as `(pair, is_b)`, in CSR order (none before the first build).
    pub fn grain_pairs(&self, i: usize) -> &[(u32, bool)] {
        let cs = &self.csr_start;
        if cs.len() <= i + 1 {
            return &[];
        }
        &self.csr[cs[i] as usize..cs[i + 1] as usize]
    }

    /// The history of pair `p` (slot order).
    pub fn history(&self, p: usize) -> ContactHistory {
        if self.rows.live() {
            self.rows.history(p)
        } else {
            self.slots[p].hist
        }
    }

    /// What pair `p` did at the last evaluation.
    pub fn output(&self, p: usize) -> PairOut {
        if self.rows.live() {
            self.rows.output(p)
        } else {
            self.out[p]
        }
    }

    /// [`ContactList::compute`] for a system whose grains are all spheres, from the rows
    /// ([`ContactList::use_rows`] first), in `tasks` contiguous runs of blocks, `lanes` pairs
    /// at a time: 0 for the widest this processor runs fast; 2, 4 or 8 for that width in
    /// baseline code (for tests: any width gives the same bits).
    pub fn compute_spheres(&mut self, inp: &PairInputs, tasks: usize, lanes: usize) {
        self.rows.compute(inp, &self.shares, tasks, lanes);
    }
}

/// The geometry of one pair's contact, in the world frame.
struct PairGeometry {
    /// Unit normal from `a` to `b`.
    normal: DVec3,
    /// The normal spring's compression (m): the depth, or the overlap volume over `A_ref`.
    depth: f64,
    /// Tangent stiffness of the normal spring over `k_n`: 1, or `A / A_ref`.
    stiffening: f64,
    /// The overlap's spread about its centroid (m^2, `ContactKinematics::spread`).
    spread: f64,
    /// Contact point relative to `a`'s centroid and to `b`'s (taken from the shape that
    /// found it, not through the world point, so that no digits are lost to the positions).
    ra: DVec3,
    rb: DVec3,
}

impl PairGeometry {
    /// A contact of the depth law.
    #[inline]
    fn depth(normal: DVec3, depth: f64, ra: DVec3, rb: DVec3) -> PairGeometry {
        PairGeometry {
            normal,
            depth,
            stiffening: 1.0,
            spread: 0.0,
            ra,
            rb,
        }
    }
}

/// The geometry of one pair's contact ([`PairGeometry`]); `VOLUME`: whether the law's normal
/// model is [`NormalModel::Volume`].
#[inline]
fn pair_geometry<const VOLUME: bool>(
    slot: &mut PairSlot,
    inp: &PairInputs,
    xa: DVec3,
    xb: DVec3,
    sc: &mut PairScratch,
) -> Option<PairGeometry> {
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
            .map(|c| PairGeometry::depth(c.normal, c.depth, c.point, c.point - d));
    }
    let sa = &inp.library.shapes()[st.shape[a] as usize];
    let sb = &inp.library.shapes()[st.shape[b] as usize];
    match (sa, sb) {
        (Shape::Sphere(ra), Shape::Sphere(rb)) => contact_sphere_sphere(*ra, *rb, d)
            .map(|c| PairGeometry::depth(c.normal, c.depth, c.point, c.point - d)),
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
            let normal = ra * o.normal;
            Some(if VOLUME {
                let a_ref = NormalModel::reference_area(pa.volume().min(pb.volume()));
                PairGeometry {
                    normal,
                    depth: o.volume / a_ref,
                    stiffening: o.area / a_ref,
                    spread: o.area / (4.0 * std::f64::consts::PI),
                    ra: arm,
                    rb: arm - d,
                }
            } else {
                PairGeometry::depth(normal, o.depth, arm, arm - d)
            })
        }
        (Shape::Block(pa), Shape::Sphere(rb)) => {
            let ra = inp.rot[a];
            let c = ra.transpose() * d;
            let pc = contact_block_sphere(pa, *rb, c, &mut slot.hint)?;
            let arm = ra * pc.point;
            Some(PairGeometry::depth(ra * pc.normal, pc.depth, arm, arm - d))
        }
        (Shape::Sphere(ra_), Shape::Block(pb)) => {
            let rb = inp.rot[b];
            let c = rb.transpose() * (-d);
            let pc = contact_block_sphere(pb, *ra_, c, &mut slot.hint)?;
            let arm = rb * pc.point;
            Some(PairGeometry::depth(
                -(rb * pc.normal),
                pc.depth,
                arm + d,
                arm,
            ))
        }
    }
}

/// One pair's force this step into `out` and into its grains' shares; resets the history of
/// a pair that no longer touches.
#[inline]
fn pair_force<const VOLUME: bool>(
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
    let Some(PairGeometry {
        normal,
        depth,
        stiffening,
        spread,
        ra,
        rb,
    }) = pair_geometry::<VOLUME>(slot, inp, xa, xb, sc)
    else {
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
        stiffening,
        spread,
    };
    let ContactForce { force, moment, fn_ } =
        inp.law.evaluate_as::<VOLUME>(&kin, inp.dt, &mut slot.hist);
    // SAFETY: these shares are this pair's, written by this task only (`Share`).
    unsafe {
        shares[slot.at_a as usize].store(-force, -ra.cross(force) - moment);
        shares[slot.at_b as usize].store(force, rb.cross(force) + moment);
    }
    *out = PairOut {
        force,
        fn_,
        depth,
        stiffening,
        branch: ra,
        branch_b: rb,
    };
}

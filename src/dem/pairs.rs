//! The types that the two pair passes share: a candidate pair's persistent slot
//! ([`PairSlot`], keyed by [`ContactKey`]), what it did this step ([`PairOut`]), a grain's
//! share of it ([`Share`]), and the read-only inputs of a pass ([`PairInputs`]).
//!
//! The general pass ([`super::contacts`]) and the SIMD pass of systems of spheres
//! ([`super::sphere_pairs`]) both read and write these; neither knows the other's internals.
//! A share is one cache line written through an `UnsafeCell` by its one pair, whichever task
//! holds it, and read only after the pass has joined: no two threads touch a share at once.

use super::law::{ContactHistory, ContactLaw};
use super::{GrainState, ShapeLibrary};
use crate::domain::{Image, ImageShifts};
use crate::geometry::narrow::{NarrowStats, PairCache};
use crate::geometry::overlap_block_block::OverlapScratch;
use crate::lanes::F;
use glam::{DMat3, DVec3};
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
    pub at_a: u32,
    pub at_b: u32,
    pub image: Image,
    /// Whether the pair's history or output may be non-zero; a pair that stays apart with
    /// this false costs its distance test only, no writes.
    #[serde(default = "yes")]
    pub live: bool,
    pub hint: u32,
    /// Effective mass `m_a m_b / (m_a + m_b)` (kg) and rolling radius `r_a r_b / (r_a + r_b)`
    /// of two spheres, else 0 (m): constants of the pair, set at each rebuild.
    pub m_eff: f64,
    pub r_roll: f64,
    pub hist: ContactHistory,
    pub key: ContactKey,
    pub cache: PairCache,
}

fn yes() -> bool {
    true
}

/// What one pair did this step, for observers (the forces on grains go through [`Share`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct PairOut {
    /// Force on `b` (N); `a` gets the opposite.
    pub force: DVec3,
    /// Signed normal force (N).
    pub fn_: f64,
    /// Compression of the normal spring (m, [`super::law::ContactKinematics::depth`]), 0 when
    /// not touching.
    pub depth: f64,
    /// Tangent stiffness of the normal spring over `k_n`: 1, or `A / A_ref` under
    /// [`super::NormalModel::Volume`].
    pub stiffening: f64,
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

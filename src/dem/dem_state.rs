//! [`DemState`]: what a DEM run is at an instant, apart from its parameters and shapes.
//! Everything a step needs besides this lives in the [`Pipeline`](super::Pipeline) and is
//! rebuilt from it (see its doc for the one difference), so this is what a checkpoint must
//! hold.

use super::contacts::ContactList;
use super::wall::WallContact;
use super::{GrainState, Wall};

/// What a DEM run is at an instant: grains, walls, the contact history of grain-grain and
/// grain-wall pairs (with each pair's last result), and the clock. Everything else a step
/// uses lives in the [`Pipeline`](super::Pipeline) and is rebuilt from this.
#[derive(Debug, Clone)]
pub struct DemState {
    pub(super) grains: GrainState,
    pub(super) walls: Vec<Wall>,
    /// The candidate grain-grain pairs, sorted by key, with their history.
    pub(super) contacts: ContactList,
    /// `wall_contacts[k * stride + w]`, `stride = max(walls, 1)`.
    pub(super) wall_contacts: Vec<WallContact>,
    /// `wall_live[k * stride + w]`: whether that wall contact may hold non-zero state.
    pub(super) wall_live: Vec<bool>,
    /// Model time (s) and steps taken.
    pub(super) time: f64,
    pub(super) steps: u64,
}

impl DemState {
    /// Stride of the per-(grain, wall) arrays.
    pub(super) fn wall_stride(&self) -> usize {
        self.walls.len().max(1)
    }
}

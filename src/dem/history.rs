//! Saving and restoring contact history (shear displacements, rolling moments), so that a
//! saved deposit reloads in the equilibrium it was saved in: without it the shear springs
//! restart from zero and the deposit sags and rings as they take up load again.
//!
//! Grain-grain history is keyed by [`ContactKey`] (ids and the periodic shift between
//! unwrapped positions), which survives a save and load of the grain state with its periodic
//! counters; grain-wall history by grain index and wall index.

use super::law::ContactHistory;
use super::pairs::{PairOut, PairSlot};
use super::{ContactKey, DemError, DemSystem};
use crate::domain::Image;
use crate::geometry::narrow::PairCache;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Contact history of a system, for a deposit file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SavedContacts {
    /// Grain-grain contacts with a non-zero history, sorted by key.
    pub pairs: Vec<(ContactKey, ContactHistory)>,
    /// Grain-wall contacts with a non-zero history: grain index, wall index, history.
    pub walls: Vec<(u32, u32, ContactHistory)>,
}

impl SavedContacts {
    /// Whether nothing is saved.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty() && self.walls.is_empty()
    }
}

fn is_zero(h: &ContactHistory) -> bool {
    h.shear == DVec3::ZERO && h.roll == DVec3::ZERO
}

impl DemSystem {
    /// The contact history of the last force evaluation.
    pub fn saved_contacts(&self) -> SavedContacts {
        let pairs = self
            .state
            .contacts
            .slots
            .iter()
            .enumerate()
            .map(|(p, s)| (s.key, self.state.contacts.history(p)))
            .filter(|(_, h)| !is_zero(h))
            .collect();
        let stride = self.state.walls.len().max(1);
        let walls = self
            .state
            .wall_contacts
            .iter()
            .enumerate()
            .filter(|(i, wc)| i % stride < self.state.walls.len() && !is_zero(&wc.hist))
            .map(|(i, wc)| ((i / stride) as u32, (i % stride) as u32, wc.hist))
            .collect();
        SavedContacts { pairs, walls }
    }

    /// Restores saved contact history; only before the first step (the first broad-phase
    /// build merges it by key into the candidate pairs; a saved pair that is no longer a
    /// candidate is dropped there).
    pub fn restore_contacts(&mut self, saved: &SavedContacts) -> Result<(), DemError> {
        if self.pipe.primed() {
            return Err(DemError::State(
                "contact history can only be restored before the first step".into(),
            ));
        }
        let n = self.state.grains.len();
        let nw = self.state.walls.len();
        let stride = nw.max(1);
        // Everything is checked before anything is written, so that a refusal leaves the
        // system as it was.
        if let Some(&(k, w, _)) = saved
            .walls
            .iter()
            .find(|&&(k, w, _)| k as usize >= n || w as usize >= nw)
        {
            return Err(DemError::State(format!(
                "saved wall contact of grain {k} with wall {w}: the system has {n} grains \
                 and {nw} walls"
            )));
        }
        if n == 0 && !saved.pairs.is_empty() {
            return Err(DemError::State(format!(
                "saved contact history has {} grain pairs, but the system has no grains",
                saved.pairs.len()
            )));
        }
        let mut slots: Vec<PairSlot> = saved
            .pairs
            .iter()
            .map(|&(key, hist)| PairSlot {
                a: 0,
                b: 0,
                at_a: 0,
                at_b: 0,
                image: Image::IDENTITY,
                m_eff: 0.0,
                r_roll: 0.0,
                key,
                hist,
                cache: PairCache {
                    // A zero axis: the pair pass seeds the narrow phase afresh.
                    axis: DVec3::ZERO,
                    ..PairCache::new(DVec3::ZERO)
                },
                hint: 0,
                live: true,
            })
            .collect();
        slots.sort_unstable_by_key(|s| s.key);
        if slots.windows(2).any(|w| w[0].key == w[1].key) {
            return Err(DemError::State(
                "saved contact history names a contact twice".into(),
            ));
        }
        for &(k, w, h) in &saved.walls {
            self.state.wall_contacts[k as usize * stride + w as usize].hist = h;
            self.state.wall_live[k as usize * stride + w as usize] = true;
        }
        self.state.contacts.slots = slots;
        self.state.contacts.rows.drop_rows();
        // No pair has been evaluated: the observers see none touching.
        self.state.contacts.out.clear();
        self.state
            .contacts
            .out
            .resize(self.state.contacts.slots.len(), PairOut::default());
        // The restored slots have no grain indices or shares yet: the next force evaluation
        // must rebuild (merging them by key) before any pair pass runs, which an empty
        // record of travel forces.
        self.pipe.force_rebuild();
        Ok(())
    }
}

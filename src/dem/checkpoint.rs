//! A DEM run's exact state for a checkpoint ([`DemCheckpoint`]), and its restoration into a
//! system of the same parameters and shapes, after which the run continues bit for bit.
//!
//! A fresh [`Pipeline`](super::Pipeline) would re-evaluate the forces of the present
//! positions before its first kick (with the end-of-step velocities, not the half-step ones
//! the last evaluation saw) and rebuild the candidate pairs at once (wrapping positions at
//! another moment than the uninterrupted run): both change the bits. So the checkpoint holds,
//! besides the [`DemState`](super::DemState) (grains with the forces of the last evaluation,
//! walls, every candidate pair with its history, narrow-phase cache, last result and CSR
//! place, grain-wall pairs, clock), the pipeline's memory of when it last rebuilt (each
//! grain's odometer travel then), which walls each grain may touch, and the walls' forces of
//! the last evaluation, which the load servo reads before the next one. Everything else the
//! pipeline keeps (rotation matrices, half-kick factors, per-task buffers) is recomputed from
//! these before it is read.

use super::contacts::ContactList;
use super::pairs::{PairOut, PairSlot};
use super::wall::WallContact;
use super::{DemError, DemSystem, GrainState, Wall};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The exact state of a [`DemSystem`] (module doc); [`DemSystem::checkpoint`] makes one and
/// [`DemSystem::restore`] puts it back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DemCheckpoint {
    grains: GrainState,
    walls: Vec<Wall>,
    slots: Vec<PairSlot>,
    out: Vec<PairOut>,
    csr_start: Vec<u32>,
    pub(super) csr: Vec<(u32, bool)>,
    wall_contacts: Vec<WallContact>,
    wall_live: Vec<bool>,
    time: f64,
    steps: u64,
    travel_at_build: Vec<f64>,
    wall_near: Vec<u64>,
    wall_marked: Vec<(DVec3, DVec3)>,
    wall_force: Vec<DVec3>,
    primed: bool,
}

impl DemCheckpoint {
    /// Model time (s) and steps taken at the checkpoint.
    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Number of grains.
    pub fn len(&self) -> usize {
        self.grains.len()
    }

    /// Whether it holds no grain.
    pub fn is_empty(&self) -> bool {
        self.grains.is_empty()
    }
}

impl DemSystem {
    /// The exact state of the system (module doc). Pairs held in SIMD rows (a system of
    /// spheres) are written with their history taken back into the slots, as a rebuild does.
    pub fn checkpoint(&self) -> DemCheckpoint {
        let c = &self.state.contacts;
        let mut slots = c.slots.clone();
        c.rows.clone().give_back(&mut slots);
        // While rows are in use the last results are theirs.
        let out = (0..slots.len()).map(|p| c.output(p)).collect();
        DemCheckpoint {
            grains: self.state.grains.clone(),
            walls: self.state.walls.clone(),
            slots,
            out,
            csr_start: c.csr_start.clone(),
            csr: c.csr.clone(),
            wall_contacts: self.state.wall_contacts.clone(),
            wall_live: self.state.wall_live.clone(),
            time: self.state.time,
            steps: self.state.steps,
            travel_at_build: self.pipe.travel_at_build.clone(),
            wall_near: self.pipe.wall_near.clone(),
            wall_marked: self.pipe.wall_marked.clone(),
            wall_force: self.pipe.wall_force.clone(),
            primed: self.pipe.primed,
        }
    }

    /// Puts the state of `c` into this system, which must have the parameters and shapes of
    /// the one it came from (the same grains by id and shape, the same number of walls). The
    /// next step is the one the checkpointed system would have taken. Every size and index is
    /// checked first; a refusal leaves the system as it was.
    pub fn restore(&mut self, c: DemCheckpoint) -> Result<(), DemError> {
        let n = self.state.grains.len();
        let bad = |what: String| Err(DemError::State(format!("checkpoint: {what}")));
        if c.grains.id != self.state.grains.id || c.grains.shape != self.state.grains.shape {
            return bad(format!(
                "its {} grains are not this system's {n} (ids and shapes must match)",
                c.grains.len()
            ));
        }
        let nw = self.state.walls.len();
        if c.walls.len() != nw {
            return bad(format!("{} walls, this system has {nw}", c.walls.len()));
        }
        let stride = nw.max(1);
        let pairs = c.slots.len();
        let csr_ok = c.csr_start.windows(2).all(|w| w[0] <= w[1])
            && c.csr_start.first() == Some(&0)
            && c.slots.iter().enumerate().all(|(p, s)| {
                let within = |k: u32, at: u32| {
                    let k = k as usize;
                    k + 1 < c.csr_start.len() && (c.csr_start[k]..c.csr_start[k + 1]).contains(&at)
                };
                c.csr.get(s.at_a as usize) == Some(&(p as u32, false))
                    && c.csr.get(s.at_b as usize) == Some(&(p as u32, true))
                    && within(s.a, s.at_a)
                    && within(s.b, s.at_b)
            });
        let consistent = csr_ok
            && c.grains.check_lengths().is_ok()
            && c.out.len() == pairs
            && c.csr_start.len() == n + 1
            && c.csr_start
                .last()
                .is_some_and(|&e| e as usize == c.csr.len())
            && c.csr.len() == 2 * pairs
            && c.csr.iter().all(|&(p, _)| (p as usize) < pairs)
            && c.slots.iter().all(|s| {
                (s.a as usize) < n
                    && (s.b as usize) < n
                    && (s.at_a as usize) < c.csr.len()
                    && (s.at_b as usize) < c.csr.len()
            })
            && c.wall_contacts.len() == n * stride
            && c.wall_live.len() == n * stride
            && c.wall_near.len() == n
            && c.wall_force.len() == nw
            && (c.travel_at_build.is_empty() || c.travel_at_build.len() == n)
            && c.grains.position.len() == n
            && c.grains.force.len() == n
            && c.grains.odometer.len() == n;
        if !consistent {
            return bad("its arrays do not fit together (a damaged or foreign file)".into());
        }
        // A fresh pipeline: its broad phase must rebuild when the checkpointed one would have.
        let mut pipe = super::Pipeline::new(&self.config, &self.library, &c.grains, nw)?;
        let list = ContactList::restored(c.slots, c.out, c.csr_start, c.csr);
        self.state.grains = c.grains;
        self.state.walls = c.walls;
        self.state.contacts = list;
        self.state.wall_contacts = c.wall_contacts;
        self.state.wall_live = c.wall_live;
        self.state.time = c.time;
        self.state.steps = c.steps;
        pipe.travel_at_build = c.travel_at_build;
        pipe.wall_near = c.wall_near;
        pipe.wall_marked = c.wall_marked;
        pipe.wall_force = c.wall_force;
        pipe.primed = c.primed;
        self.pipe = pipe;
        Ok(())
    }
}

//! The DEM engine: the solid phase of the paper (Section 2.2, Table 1), which PFC3D's rigid
//! blocks did for the authors. Convex polyhedral blocks (and spheres) move as rigid bodies with
//! their full principal inertia, touch through linear spring-dashpot contacts with Coulomb
//! friction, and meet rigid planar walls (the shaking base) and periodic faces in x and y.
//!
//! # State and pipeline
//! A [`DemSystem`] is its parameters ([`DemConfig`]), its shapes ([`ShapeLibrary`]), its
//! [`DemState`] (grains, walls, the contact history of grain-grain and grain-wall pairs, the
//! clock: what a checkpoint must hold) and its [`Pipeline`] (candidate pairs, per-grain
//! constants, rotation matrices, half-kick factors, per-task buffers: derivable from the state,
//! and rebuilt from it at the first step of a fresh pipeline). The stages are files of their
//! own: `config` and `system` (parameters, building, access), `dem_state`, `pipeline`
//! (kick-drift, broad phase, pair pass), `contacts` and `sphere_pairs` (the two pair passes
//! over the types of `pairs`), `gather`, `timestep`, `history` (saving and restoring contact
//! history), `observe` (read-only measures).
//!
//! # One step ([`Pipeline::step`], velocity Verlet / central difference as PFC)
//! 1. half kick of linear and angular momentum with the forces of time `t`, fused per grain
//!    with the drift: positions by `v dt`, orientations by the splitting of [`integrate`];
//! 2. walls to `t + dt`;
//! 3. broad phase when a grain has travelled half the Verlet skin (wrap into the box, rebuild,
//!    merge contact history by key), narrow phase and contact law per candidate pair in
//!    parallel, each pair writing what it does to each of its grains into that grain's entry
//!    of a CSR table;
//! 4. per grain, in parallel: its CSR entries in order, its wall contacts, gravity, the
//!    external (fluid) force and torque slots, PFC local damping, then its second half kick.
//!
//! So a step makes three passes over the grains and one over the pairs. Spheres take their own
//! paths through the pair pass and the walls (no shape lookup, no rotation matrix); a pair or
//! a (grain, wall) pair that stays apart costs a distance test and no write.
//!
//! # Systems of spheres only: SIMD over contacts and grains
//! When every grain is a sphere, the candidate pairs are also kept as rows (indices,
//! constants, history and results one column per scalar, those touching at the last rebuild
//! first in each run of 256), and the pair pass evaluates `W` consecutive rows at a time
//! (module `sphere_pairs`, with the contact law over lanes, of which [`ContactLaw::evaluate`]
//! is the `W = 1` case); the kick-drift moves `W` grains at a time (`sphere_motion`). `W` is
//! 8 with AVX-512, 4 with AVX2, 2 otherwise, chosen at run time (`crate::lanes::run_lanes`). The
//! lanes compute the scalar code's operations in its order (no fused multiply-adds, every
//! operation correctly rounded), so the results are the same bits as the general passes' at
//! any width. The tests
//! compare them at the width chosen at run time and at 2, 4 and 8 lanes of baseline code,
//! and with the pairs handed between the general slots and the rows mid-run; the AVX2 build
//! of the passes runs only where AVX-512 is missing.
//!
//! Units: SI (m, kg, s, N, N m). World frame for every vector stored per grain; body frames
//! only inside the narrow phase and Euler's equations.
//!
//! # Determinism
//! Per-pair results depend only on that pair; each grain sums its CSR entries (its pairs,
//! sorted by contact key at rebuild) in order, and the wall forces are summed over fixed
//! blocks of grains, so the results are bit-identical for any thread count. No float
//! atomics and no locks (an entry is one cache line written by its one pair through an
//! `UnsafeCell`, and read only after the pair pass has joined), and no allocation in the
//! step once buffers are warm.

mod checkpoint;
mod config;
mod contacts;
mod dem_state;
mod gather;
mod history;
pub mod integrate;
pub mod law;
mod observe;
mod pairs;
mod pipeline;
mod shape;
mod sphere_motion;
mod sphere_pairs;
mod state;
mod system;
pub mod testing;
pub mod timestep;
mod wall;

#[cfg(test)]
mod tests;

pub use checkpoint::DemCheckpoint;
pub use config::{DemConfig, GrainInit, MAX_WALLS};
pub use dem_state::DemState;
pub use history::SavedContacts;
pub use law::{ContactLaw, NormalDamping, NormalModel, RollingModel};
pub use observe::{ContactView, WallContactView};
pub use pairs::ContactKey;
pub use pipeline::Pipeline;
pub use shape::{Shape, ShapeLibrary};
pub use state::GrainState;
pub use system::DemSystem;
pub use timestep::CriticalStep;
pub use wall::{Servo, Wall, WallMotion};

use crate::neighbor::GridError;

/// Bad input to the DEM engine. Every variant names the value and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DemError {
    /// A parameter outside its allowed range.
    #[error("{name} = {value:e} is not allowed: {allowed}")]
    Parameter {
        name: &'static str,
        value: f64,
        allowed: &'static str,
    },
    /// A vector parameter that is not finite (or not a unit vector where one is needed).
    #[error("{name} = {value:?} is not allowed: {allowed}")]
    Vector {
        name: &'static str,
        value: [f64; 3],
        allowed: &'static str,
    },
    /// The requested time step exceeds the critical step times the safety factor.
    #[error(
        "time step {requested:e} s is above the stable limit {allowed:e} s (critical step \
         {critical:e} s of grain {grain} ({kind}) times safety factor {safety}); use at most \
         {allowed:e} s"
    )]
    TimeStep {
        requested: f64,
        critical: f64,
        allowed: f64,
        safety: f64,
        grain: u64,
        kind: &'static str,
    },
    /// A grain refers to a shape the library does not hold.
    #[error("grain {id} uses shape {shape}, but the shape library holds {len} shapes")]
    UnknownShape { id: u64, shape: usize, len: usize },
    /// Two grains with the same id.
    #[error("grain id {0} is used twice: ids must be unique")]
    DuplicateId(u64),
    /// A block not stored in its principal frame.
    #[error(
        "block shape {index} is not in its principal frame (centroid offset {centroid:e} m, \
         off-diagonal inertia share {off_diagonal:e}); call Polyhedron::to_principal first"
    )]
    NotPrincipal {
        index: usize,
        centroid: f64,
        off_diagonal: f64,
    },
    /// A grain that does not fit the broad-phase grid or the box.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// A bad box.
    #[error(transparent)]
    Domain(#[from] crate::domain::DomainError),
    /// A grain shape that cannot be made.
    #[error(transparent)]
    Shape(#[from] crate::geometry::ShapeError),
    /// A malformed saved state.
    #[error("inconsistent grain state: {0}")]
    State(String),
}

/// A finite, strictly positive parameter, or an error naming it.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, DemError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(DemError::Parameter {
            name,
            value,
            allowed: "must be finite and > 0",
        })
    }
}

/// A finite parameter `>= 0`, or an error naming it.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, DemError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(DemError::Parameter {
            name,
            value,
            allowed: "must be finite and >= 0",
        })
    }
}

/// A finite vector, or an error naming it.
pub(crate) fn finite_vec(name: &'static str, v: glam::DVec3) -> Result<glam::DVec3, DemError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(DemError::Vector {
            name,
            value: v.to_array(),
            allowed: "every component must be finite",
        })
    }
}

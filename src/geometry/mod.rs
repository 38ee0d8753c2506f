//! Pure geometry of grains: knows nothing of DEM or SPH.
//!
//! Frames: a pair routine takes the pose of body 2 relative to body 1 and answers in body 1's
//! frame. Lengths in metres.

pub mod polyhedron;

pub use polyhedron::{GeometryError, Polyhedron};

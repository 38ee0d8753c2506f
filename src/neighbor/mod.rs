//! Neighbour search: a cell grid with periodic images and a fixed iteration order.
//!
//! One mechanism serves the fluid (pairs within the kernel support `2h`, paper Section 2.4) and
//! the grains' broad phase (bounding spheres plus a Verlet skin). Cells are at least the cutoff
//! wide, so every pair closer than the cutoff lies in the same or an adjacent cell, and each
//! periodic axis must be at least twice the cutoff long (two cells or more). With two cells the
//! stencil visits the other cell twice, through images one period apart, of which at most one
//! lies within the cutoff: every neighbour is still found exactly once, with its image.
//!
//! Lists are stored with a fixed stride per particle (no allocation once sized), filled in
//! parallel and in a fixed order, so results never depend on the thread count.

mod grid;
mod list;
mod verlet;

pub use grid::{CellGrid, GridError};
pub use list::{Neighbor, NeighborList, brute_force_neighbors};
pub use verlet::{CandidatePair, VerletPairs};

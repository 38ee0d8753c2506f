//! quicksand: SPH-DEM simulation of saturated granular soil under earthquake shaking,
//! after Sizkow & El Shamy (see `shared/spec/paper.txt`).
//!
//! Units are SI throughout (m, kg, s, N, Pa).

pub mod dem;
pub mod domain;
pub mod geometry;
pub mod neighbor;

//! Fluid-grain coupling (paper Sections 2.3-2.4). The coupling owns only the exchange: the
//! DEM and SPH modules do not know of each other.
//!
//! Built so far: the drag laws (Eqs. 19, 22-25) behind a small interface, and the
//! Kozeny-Carman permeability used to report a deposit's initial permeability (NOTES, Eq. 32
//! erratum).

pub mod drag;

pub use drag::{DragInput, DragLaw, ErgunWenYu, kozeny_carman_permeability};

//! The paper's validation cases at full size (`quicksand validate <case>`): each runs, prints
//! its comparison table against the closed forms, and writes CSV and PNG into an output folder.
//! The integration tests in `tests/` run reduced versions of the same code.

pub mod porous_block;
pub mod sedimentation;
pub mod static_deposit;

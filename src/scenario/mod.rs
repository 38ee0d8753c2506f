//! Initial states of named cases: builders only, no time loop. Validations and the command
//! line build their runs here, so a test and a `quicksand validate` case start from the same
//! state.

pub mod deposit;
pub mod fill;
pub mod porous_block;
pub mod saturated;
pub mod sedimentation;
pub mod shaking_table;

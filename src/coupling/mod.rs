//! Fluid-grain coupling (paper Sections 2.3-2.4). The coupling owns only the exchange: the
//! DEM and SPH modules do not know of each other.
//!
//! - [`drag`]: the drag laws (Eqs. 19, 22-25) behind a small interface, and the Kozeny-Carman
//!   permeability used to report a deposit's initial permeability (NOTES, Eq. 32 erratum);
//! - [`exchange`]: porosity (Eq. 10, with ghost grains across the base), interpolation to the
//!   grains (Eqs. 20-21), interaction force (Eq. 25) and its momentum-conserving reaction
//!   (Eq. 26 corrected);
//! - the loop that uses them is [`crate::step::Simulation`].

pub mod drag;
pub mod exchange;
mod exchange_params;
mod pairs;

pub use drag::{DragInput, DragLaw, DragModel, ErgunWenYu, kozeny_carman_permeability};
pub use exchange::{
    Buoyancy, Exchange, ExchangeError, ExchangeParams, ExchangeStats, FluidMaterial, GrainCoupling,
    GrainsView, MirrorPlane,
};

//! Measurements of the coupled state (paper Section 4.3; NOTES "Measurements" and
//! "Conventions"). Everything here only reads the simulation (ARCHITECTURE.md: compute, never
//! fix): no measurement changes a velocity, a force or a pressure, so an output cadence can
//! never change a result.
//!
//! - [`volume`]: measurement spheres and horizontal slabs; a grain or fluid particle belongs to
//!   one by its centroid.
//! - [`probe`]: what a volume records at the output cadence: excess pore pressure (the mean of
//!   [`crate::sph::excess_pressure`] over the fluid inside, read at the centre's height:
//!   [`pressure`]) and `r_u` against the initial
//!   vertical effective stress, taken from the measured contact stress just before shaking and
//!   cross-checked against the buoyant weight above; mean grain velocity and acceleration;
//!   the normalised vertical drag (Eq. 25's `F_D / n` over the buoyant weight); the contact
//!   stress; the velocity gradient and its integral, the strain; the coordination number.
//! - [`stress`]: the contact stress tensor (PFC's measurement-sphere formula, with its volume
//!   convention) and the coordination number.
//! - [`strain`]: the least-squares velocity gradient and the strain integrated from it.
//! - [`profile`]: profiles over the whole column (excess pore pressure, `r_u`, lateral
//!   displacement relative to the base).
//! - [`gauge`]: a strain gauge between two buried groups of grains (the consolidation case's
//!   interior strain).
//! - [`modulus`]: the shear modulus and damping ratio fitted to a volume's stress-strain loops
//!   (the small-strain run's `G_max`).
//! - [`load`]: what the base carries, and the excess pore pressure of fixed sets of fluid
//!   particles (the validation cases' rows).
//!
//! Units: SI, model scale; the experiment's output scales them to the prototype.

pub mod gauge;
pub mod load;
pub mod modulus;
pub mod pressure;
pub mod probe;
pub mod profile;
pub mod strain;
pub mod stress;
pub mod volume;

pub use gauge::Gauge;
pub use load::{base_load, set_excess};
pub use probe::{Probes, Reference, Sample, sample};
pub use profile::{Profile, Profiles};
pub use stress::Sym;
pub use volume::Volume;

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_coupled;

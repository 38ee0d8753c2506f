//! Pure geometry of grains: knows nothing of DEM or SPH.
//!
//! Frames: a pair routine takes the pose of body 2 relative to body 1 and answers in body 1's
//! frame. Lengths in metres.

pub mod polyhedron;

pub mod gradation;
pub mod mass;
pub mod mesh;
pub mod shape;
pub mod sphere;

pub use gradation::{Gradation, GradationError};
pub use mass::MassProperties;
pub use polyhedron::{BodyFrame, GeometryError, Polyhedron};
pub use shape::{BlockGenerator, ShapeError};
pub use sphere::Sphere;

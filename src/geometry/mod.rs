//! Pure geometry of grains: knows nothing of DEM or SPH.
//!
//! Frames: a pair routine takes the pose of body 2 relative to body 1 and answers in body 1's
//! frame. Lengths in metres.

pub mod clip;
pub mod contact_sphere;
pub mod gjk;
pub mod narrow;
pub mod overlap_block_block;
pub mod overlap_block_wall;
pub mod overlap_edge_corner;
pub mod overlap_edge_edge;
pub mod overlap_vertex_edge;
pub mod overlap_vertex_face;
pub mod polyhedron;
pub mod pose;
pub mod support;
#[doc(hidden)]
pub mod testing;

pub mod gradation;
pub mod mass;
pub mod mesh;
pub mod shape;
pub mod sphere;

pub use gradation::{Gradation, GradationError};
pub use mass::MassProperties;
pub use polyhedron::{GeometryError, Polyhedron};
pub use pose::Pose;
pub use shape::{BlockGenerator, ShapeError};
pub use sphere::Sphere;

//! quicksand: SPH-DEM simulation of saturated granular soil under earthquake shaking, after
//! Sizkow & El Shamy, "SPH-DEM simulations of saturated granular soils liquefaction
//! incorporating particles of irregular shape" (`shared/spec/paper.txt`; setup facts and errata
//! in `shared/spec/NOTES.md`).
//!
//! Units are SI throughout (m, kg, s, N, Pa); `f64` everywhere.
//!
//! # The main loop (paper Section 2.4), as it is being built
//! One SPH step of the pore fluid, then the fluid-grain interaction forces, then N DEM
//! sub-steps with those forces held. Built so far: the grain geometry every DEM sub-step rests
//! on (shapes, mass properties, the broad phase, the narrow phase of block contacts), the SPH
//! pore fluid on its own ([`sph`], porosity supplied from outside), and the drag laws of the
//! coupling ([`coupling`]), and the DEM engine ([`dem`]: rigid blocks and spheres, contact
//! law, walls, periodic sides).
//!
//! # Where the paper lives in the code
//! | paper | what | where |
//! |---|---|---|
//! | Sec. 2.2 | convex rigid blocks of triangular facets | [`geometry::Polyhedron`] |
//! | Sec. 2.2, 4.1 | blocks of sphericity 0.98, 1.5-2.5 mm | [`geometry::BlockGenerator`], [`geometry::Gradation`] |
//! | Sec. 2.2 | block mass and rotational inertia | [`geometry::MassProperties`] |
//! | Sec. 2.2 | GJK contact detection (Ong & Gilbert 1997) | [`geometry::gjk::gjk_distance`] |
//! | Sec. 2.2 | contact point at the centroid of the overlap volume | [`geometry::overlap_block_block`], [`geometry::overlap_block_wall`] |
//! | Table 1 | spheres (rolling friction applies to them only) | [`geometry::Sphere`], [`geometry::contact_sphere`] |
//! | Sec. 2.4 | cell grid for neighbour search, periodic sides | [`neighbor`], [`domain`] |
//! | Sec. 2.2, Table 1 | linear contact law, damping, friction, rigid-body motion | [`dem`] |
//! | Eqs. 5-17 | SPH kernel, continuity, momentum, equation of state, walls | [`sph`] (its own table) |
//! | Eqs. 19, 22-25 | drag (Ergun / Wen-Yu) and total interaction force | [`coupling::drag`] |
//! | Eq. 32 (erratum) | Kozeny-Carman permeability | [`coupling::kozeny_carman_permeability`] |
//!
//! # Contact geometry definitions (NOTES, "contact geometry choices")
//! Block-block: contact point = centroid of the overlap volume; normal = area vector of the
//! part of the overlap boundary on the first block (continuous under rotation); depth =
//! thickness of the overlap along that normal (the penetration of the deepest point for
//! face-face, edge-face and vertex-face contacts). Block-wall: centroid of the part beyond the
//! wall, wall normal, deepest vertex. See [`geometry::overlap_block_block`].

pub mod coupling;
pub mod dem;
pub mod domain;
pub mod geometry;
pub mod neighbor;
pub mod sph;
pub mod validate;

//! quicksand: SPH-DEM simulation of saturated granular soil under earthquake shaking, after
//! Sizkow & El Shamy, "SPH-DEM simulations of saturated granular soils liquefaction
//! incorporating particles of irregular shape" (`shared/spec/paper.txt`; setup facts and errata
//! in `shared/spec/NOTES.md`).
//!
//! Units are SI throughout (m, kg, s, N, Pa); `f64` everywhere.
//!
//! # The main loop (paper Section 2.4)
//! [`step::Simulation::step`], one SPH step of `N dt_dem`:
//! 1. the fluid velocity and porosity at each grain (Eqs. 20-21), the interaction force on it
//!    (Eqs. 19, 22-25) and its reaction on the fluid (Eq. 26 corrected);
//! 2. N DEM sub-steps ([`dem`]) with the interaction forces held;
//! 3. the porosity at the fluid particles (Eq. 10) from the grains' new positions (after the
//!    sub-steps, not first as the paper has it: `docs/decisions/0001`);
//! 4. one SPH step of the pore fluid ([`sph`]) with the reaction held.
//!
//! The exchange conserves momentum to round-off over every step. Each phase is a state (what a
//! checkpoint must hold: [`dem::DemState`], [`sph::FluidState`]) and a pipeline of scratch
//! and caches rebuilt from it ([`dem::Pipeline`], [`sph::Solver`]). Initial states of the named cases
//! are built in [`scenario`]; files are read and written only in [`io`]; measurements, which
//! only read the state, are in [`measure`]; the paper's validation
//! cases run in [`validate`], its shaking-table experiment in [`experiment`]. The modules form layers, each importing only from those below
//! (README, "Layout"; checked by `tests/layout.rs`).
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
//! | Eq. 10 | porosity at fluid particles, ghost grains across the base | [`coupling::Exchange::porosity_field`] |
//! | Eqs. 20-21 | fluid velocity and porosity at a grain | [`coupling::Exchange::interaction`] |
//! | Eqs. 19, 22-25 | drag (Ergun / Wen-Yu) and total interaction force | [`coupling::drag`] |
//! | Eq. 26 (erratum) | momentum-conserving reaction on the fluid | [`coupling::Exchange::interaction`] |
//! | Sec. 2.4 | exchange, N DEM sub-steps with forces held, porosity, SPH step | [`step::Simulation::step`] |
//! | Sec. 3.1, Figs. 2-3 | sedimentation | [`scenario::sedimentation`], [`validate::sedimentation`] |
//! | Sec. 3.2, Fig. 5 | flow through a porous block | [`scenario::porous_block`], [`validate::porous_block`] |
//! | Sec. 4.1 | deposit preparation: loose lattice, settling, measurement | [`scenario::deposit`], [`validate::deposit`] |
//! | Sec. 4 | a deposit under its pore fluid | [`scenario::saturated`], [`validate::static_deposit`] |
//! | Eq. 32 (erratum) | Kozeny-Carman permeability | [`coupling::kozeny_carman_permeability`] |
//! | Sec. 4 | base shaking: the signal and its closed-form integrals, one clock for both bases | [`shaking::BaseMotion`], [`step::Simulation::step`] |
//! | Sec. 4 | g-level and slope, one gravity for grains, fluid and Eq. 25 | [`gravity::Gravity`], [`step::Simulation::set_gravity`] |
//! | Sec. 4, Table 1 | the shaking-table experiment from one scenario file | [`scenario::shaking_table`], [`io::scenario`], [`experiment::run`] |
//! | Sec. 4.3 | measurement spheres: excess pore pressure, r_u, drag, stress, strain, coordination | [`measure`] |
//! | Figs. 7-22 | the run's time histories, profiles and their plots | [`experiment::output`], [`experiment::plots`] |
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
pub mod experiment;
pub mod geometry;
pub mod gravity;
pub mod io;
mod lanes;
pub mod measure;
pub mod neighbor;
pub mod scenario;
pub mod shaking;
pub mod sph;
pub mod step;
pub mod validate;

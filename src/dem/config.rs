//! The run parameters of a DEM system ([`DemConfig`]) and the grains to place ([`GrainInit`]).

use super::ContactLaw;
use crate::domain::Domain;
use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// Run parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DemConfig {
    /// The box; periodic axes wrap grains and see contacts across faces.
    pub domain: Domain,
    /// Time step (s).
    pub dt: f64,
    /// Gravity (m/s^2), any direction (the 2 degree slope is gravity tilted in x).
    pub gravity: DVec3,
    /// Grain-grain contact law.
    pub law: ContactLaw,
    /// Grain-wall contact law; `None` uses the grain-grain law (NOTES).
    pub wall_law: Option<ContactLaw>,
    /// PFC local (non-viscous) damping coefficient alpha in [0, 1): each component of the
    /// total force loses `alpha |F_i|` against the velocity component (and likewise torques).
    /// For quasi-static preparation only (NOTES, "Damping").
    pub local_damping: f64,
    /// Verlet skin (m); `None`: a fifth of the largest bounding radius.
    pub skin: Option<f64>,
    /// Safety factor on the critical step, in (0, 1] (see [`super::timestep`]).
    pub safety: f64,
    /// Expected coordination for the critical-step bound before contacts exist.
    pub expected_coordination: f64,
}

impl DemConfig {
    /// Defaults: no gravity, Table 1 contact law, no local damping, safety 1, expected
    /// coordination 6 (NOTES: "with 6 contacts").
    pub fn new(domain: Domain, dt: f64) -> DemConfig {
        DemConfig {
            domain,
            dt,
            gravity: DVec3::ZERO,
            law: ContactLaw::table1(),
            wall_law: None,
            local_damping: 0.0,
            skin: None,
            safety: 1.0,
            expected_coordination: 6.0,
        }
    }
}

/// A grain to place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrainInit {
    /// Stable unique id.
    pub id: u64,
    /// Index into the shape library.
    pub shape: usize,
    /// Centroid (m).
    pub position: DVec3,
    /// Body-to-world rotation (normalised here).
    pub orientation: DQuat,
    /// Velocity (m/s).
    pub velocity: DVec3,
    /// Angular velocity, world frame (rad/s).
    pub angular_velocity: DVec3,
    /// Density (kg/m^3).
    pub density: f64,
}

impl GrainInit {
    /// A grain at rest, unrotated.
    pub fn at_rest(id: u64, shape: usize, position: DVec3, density: f64) -> GrainInit {
        GrainInit {
            id,
            shape,
            position,
            orientation: DQuat::IDENTITY,
            velocity: DVec3::ZERO,
            angular_velocity: DVec3::ZERO,
            density,
        }
    }
}

/// Most walls a system may have (the gather keeps one bit per wall and grain).
pub const MAX_WALLS: usize = 64;

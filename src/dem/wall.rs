//! Rigid planar walls with prescribed motion (the shaking base of paper Section 4), their
//! contacts with grains, and the force each wall receives.
//!
//! A wall is the plane `n . (x - p) = 0` with unit normal `n` pointing into the free space (the
//! grains' side) and a reference point `p` that moves with the wall's velocity. In a contact the
//! wall is body 1 and the grain body 2: the normal is `n`, the relative velocity is the grain's
//! contact point velocity minus the wall's, and the wall's mass is infinite, so the effective
//! mass of the dashpot is the grain's. Contact history per (grain, wall) lives in a dense table,
//! since there are few walls: no search, no allocation.

use super::law::{ContactForce, ContactHistory, ContactKinematics, ContactLaw};
use super::{DemError, GrainState, Shape, ShapeLibrary};
use crate::geometry::overlap_block_wall::{WallPlane, WallScratch, overlap_block_wall};
use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

/// How a wall moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum WallMotion {
    /// At rest.
    Fixed,
    /// Constant velocity (m/s); set [`Wall::motion`] anew to drive it step by step.
    Velocity(DVec3),
    /// Harmonic displacement `u(t) = amplitude sin(2 pi frequency t)` (m, Hz) about the initial
    /// point; the velocity is its exact derivative, so that the wall does not drift.
    Harmonic { amplitude: DVec3, frequency: f64 },
}

/// A rigid plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// Unit normal into the free space.
    pub normal: DVec3,
    /// Initial reference point on the plane (m).
    pub origin: DVec3,
    /// Current reference point (m).
    pub point: DVec3,
    /// Current velocity (m/s).
    pub velocity: DVec3,
    /// Prescribed motion.
    pub motion: WallMotion,
}

impl Wall {
    /// A wall through `point` with normal `normal` (normalised here) pointing toward the grains.
    pub fn new(normal: DVec3, point: DVec3, motion: WallMotion) -> Result<Wall, DemError> {
        super::finite_vec("wall point (m)", point)?;
        let len = normal.length();
        if !(len.is_finite() && len > 0.0) {
            return Err(DemError::Vector {
                name: "wall normal",
                value: normal.to_array(),
                allowed: "must be finite and non-zero",
            });
        }
        match motion {
            WallMotion::Fixed => {}
            WallMotion::Velocity(v) => {
                super::finite_vec("wall velocity (m/s)", v)?;
            }
            WallMotion::Harmonic {
                amplitude,
                frequency,
            } => {
                super::finite_vec("wall amplitude (m)", amplitude)?;
                super::non_negative("wall frequency (Hz)", frequency)?;
            }
        }
        let mut w = Wall {
            normal: normal / len,
            origin: point,
            point,
            velocity: DVec3::ZERO,
            motion,
        };
        w.advance(0.0, 0.0);
        Ok(w)
    }

    /// Moves the wall to time `t` (s), `dt` (s) after its last position.
    pub fn advance(&mut self, t: f64, dt: f64) {
        match self.motion {
            WallMotion::Fixed => self.velocity = DVec3::ZERO,
            WallMotion::Velocity(v) => {
                self.point += v * dt;
                self.velocity = v;
            }
            WallMotion::Harmonic {
                amplitude,
                frequency,
            } => {
                let om = std::f64::consts::TAU * frequency;
                self.point = self.origin + amplitude * (om * t).sin();
                self.velocity = amplitude * om * (om * t).cos();
            }
        }
    }
}

/// Persistent and per-step state of one (grain, wall) pair.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct WallContact {
    pub hist: ContactHistory,
    pub hint: u32,
    /// Force on the grain this step (N); the wall receives the opposite.
    #[serde(skip)]
    pub force: DVec3,
    #[serde(skip)]
    pub torque: DVec3,
    #[serde(skip)]
    pub depth: f64,
    #[serde(skip)]
    pub fn_: f64,
    #[serde(skip)]
    pub arm: f64,
}

/// One grain against one wall: updates `wc` (force, torque on the grain, history).
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn grain_wall(
    k: usize,
    wall: &Wall,
    st: &GrainState,
    rot: &DMat3,
    library: &ShapeLibrary,
    law: &ContactLaw,
    dt: f64,
    wc: &mut WallContact,
    scratch: &mut WallScratch,
) {
    let x = st.position[k];
    let shape = &library.shapes()[st.shape[k] as usize];
    let n = wall.normal;
    let height = n.dot(x - wall.point);
    wc.force = DVec3::ZERO;
    wc.torque = DVec3::ZERO;
    wc.depth = 0.0;
    wc.fn_ = 0.0;
    wc.arm = 0.0;
    let hit = if height >= shape.bounding_radius() {
        None
    } else {
        match shape {
            Shape::Sphere(r) => {
                let depth = r - height;
                (depth > 0.0).then(|| (depth, x - n * (r - 0.5 * depth), *r))
            }
            Shape::Block(p) => {
                let plane = WallPlane {
                    normal: rot.transpose() * n,
                    offset: n.dot(wall.point - x),
                };
                overlap_block_wall(p, plane, &mut wc.hint, scratch, None)
                    .map(|o| (o.depth, x + *rot * o.centroid, 0.0))
            }
        }
    };
    let Some((depth, point, r_roll)) = hit else {
        wc.hist = ContactHistory::default();
        return;
    };
    let r = point - x;
    let w = st.angular_velocity[k];
    let kin = ContactKinematics {
        normal: n,
        depth,
        vrel: st.velocity[k] + w.cross(r) - wall.velocity,
        wrel: w,
        m_eff: st.mass[k],
        r_roll,
    };
    let ContactForce { force, moment, fn_ } = law.evaluate(&kin, dt, &mut wc.hist);
    wc.force = force;
    wc.torque = r.cross(force) + moment;
    wc.depth = depth;
    wc.fn_ = fn_;
    wc.arm = r.length();
}

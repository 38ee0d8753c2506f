//! Rigid planar walls with prescribed motion (the shaking base of paper Section 4), their
//! contacts with grains, and the force each wall receives.
//!
//! A wall is the plane `n . (x - p) = 0` with unit normal `n` pointing into the free space (the
//! grains' side) and a reference point `p` that moves with the wall's velocity. In a contact the
//! wall is body 1 and the grain body 2: the normal is `n`, the relative velocity is the grain's
//! contact point velocity minus the wall's, and the wall's mass is infinite, so the effective
//! mass of the dashpot is the grain's. Contact history per (grain, wall) lives in a dense table,
//! since there are few walls: no search, no allocation.

use super::law::{ContactForce, ContactHistory, ContactKinematics, ContactLaw, NormalModel};
use super::{DemError, GrainState, Shape, ShapeLibrary};
use crate::geometry::overlap_block_wall::{WallPlane, WallScratch, overlap_block_wall};
use crate::shaking::BaseMotion;
use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

/// How a wall moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum WallMotion {
    /// At rest.
    Fixed,
    /// Constant velocity (m/s); set [`Wall::motion`] anew to drive it step by step.
    Velocity(DVec3),
    /// The shaking table's motion about the initial point ([`BaseMotion`]: the closed-form
    /// integrals of the prescribed acceleration, starting from rest), the same signal the SPH
    /// base follows.
    Prescribed(BaseMotion),
    /// Load control: the wall moves along its normal so that the grains push on it with a
    /// prescribed stress ([`Servo`], PFC's servo-controlled wall).
    Servo(Servo),
}

/// A load-controlled wall: the grains are to push on it with `stress` (Pa, compressive) over
/// `area` (m^2, the box's cross-section for a plate across a periodic box). Before each step
/// its speed along its normal becomes `relaxation (F_target - F) / sum_c (k_n dt + c_n,c)`,
/// capped at `max_speed` (m/s), with `F` the grains' push at the last force evaluation and the
/// sum over the grains touching it (at least one term): `k_n dt + c_n` is how much one
/// contact's force changes over a step per unit speed of the wall, its spring's share and its
/// dashpot's (`c_n = 2 beta_n sqrt(m k_n)`). Against a rigid packing the force error then
/// shrinks by `1 - relaxation` per step. PFC's gain has the spring alone; with Table 1's
/// dashpot and a step of 1e-7 s the dashpot's share is twenty times the spring's, and that
/// gain made the wall oscillate. Against a packing that keeps settling at speed `v` the wall
/// lags by `F - F_target = -v sum_c (k_n dt + c_n) / relaxation`: report [`Wall::velocity`]
/// beside the force.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Servo {
    pub stress: f64,
    pub area: f64,
    pub relaxation: f64,
    pub max_speed: f64,
}

impl Servo {
    /// The wall's speed along its normal (m/s) for the grains' push `push` (N) and the
    /// touching contacts' summed response `response = sum_c (k_c dt + c_n,c)` (N s/m, `k_c`
    /// each contact's tangent stiffness, `k_n` under the paper's normal force; one contact's
    /// worth when none touches).
    pub fn speed(&self, push: f64, response: f64) -> f64 {
        let target = self.stress * self.area;
        let v = self.relaxation * (target - push) / response;
        v.clamp(-self.max_speed, self.max_speed)
    }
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
            WallMotion::Prescribed(m) => {
                super::finite_vec("base motion direction", m.direction)?;
                super::non_negative("base motion amplitude (m/s^2)", m.amplitude)?;
                super::non_negative("base motion frequency (Hz)", m.frequency)?;
                super::non_negative("base motion start (s)", m.start)?;
                if !m.envelope.is_valid() {
                    return Err(DemError::Parameter {
                        name: "base motion envelope end (s)",
                        value: m.envelope.ramp_down_end,
                        allowed: "breakpoints must be finite with 0 <= ramp-up end <= hold end \
                                  <= ramp-down end, and the end positive",
                    });
                }
            }
            WallMotion::Servo(s) => {
                super::non_negative("servo stress (Pa)", s.stress)?;
                super::positive("servo area (m^2)", s.area)?;
                super::positive("servo relaxation", s.relaxation)?;
                if s.relaxation > 1.0 {
                    return Err(DemError::Parameter {
                        name: "servo relaxation",
                        value: s.relaxation,
                        allowed: "must lie in (0, 1]: above 1 the force error grows step by step",
                    });
                }
                super::positive("servo max_speed (m/s)", s.max_speed)?;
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
            WallMotion::Prescribed(m) => {
                let [u, v, _] = m.vectors(t);
                self.point = self.origin + u;
                self.velocity = v;
            }
            // The velocity was set by the servo before the step (`Wall::servo`).
            WallMotion::Servo(_) => self.point += self.velocity * dt,
        }
    }

    /// For a load-controlled wall, sets its velocity for the next step from the grains' push
    /// `force` (N, the force the wall received) and the touching contacts' response (N s/m,
    /// [`Servo::speed`]); other walls are left alone.
    pub fn servo(&mut self, force: DVec3, response: f64) {
        if let WallMotion::Servo(s) = self.motion {
            // The grains push the wall against its normal.
            let push = -force.dot(self.normal);
            self.velocity = s.speed(push, response) * self.normal;
        }
    }
}

/// Persistent and per-step state of one (grain, wall) pair.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct WallContact {
    pub hist: ContactHistory,
    /// Compression of the normal spring this step (m, [`ContactKinematics::depth`]), 0 when
    /// not touching.
    pub depth: f64,
    /// Tangent stiffness of the normal spring over `k_n` (1 under the depth law).
    pub stiffening: f64,
    pub fn_: f64,
    /// Force on the grain this step (N); the wall receives the opposite.
    pub force: DVec3,
    pub torque: DVec3,
    /// Contact point relative to the grain's centroid (m), for the stress measurement.
    pub branch: DVec3,
    pub arm: f64,
    pub hint: u32,
}

impl WallContact {
    /// Clears a pair that no longer touches, keeping its support hint.
    #[inline]
    fn release(&mut self) {
        let hint = self.hint;
        *self = WallContact {
            hint,
            ..WallContact::default()
        };
    }
}

/// What the wall test needs of one grain: its index and centroid, its velocities now (the gather owns
/// them), its bounding radius, its sphere radius (0 for a block) and its rotation matrix.
pub(crate) struct GrainWall<'a> {
    pub k: usize,
    /// Centroid (m).
    pub x: DVec3,
    pub v: DVec3,
    pub w: DVec3,
    pub radius: f64,
    pub sphere_r: f64,
    pub rot: &'a DMat3,
}

/// A grain touching a wall: the normal spring's compression (m), tangent stiffness over `k_n`,
/// the overlap's spread (m^2, `ContactKinematics::spread`), the contact point (m) and the
/// rolling radius (m, 0 for a block).
struct Touch {
    depth: f64,
    stiffening: f64,
    spread: f64,
    point: DVec3,
    r_roll: f64,
}

impl Touch {
    /// A contact of the depth law.
    #[inline]
    fn depth(depth: f64, point: DVec3, r_roll: f64) -> Touch {
        Touch {
            depth,
            stiffening: 1.0,
            spread: 0.0,
            point,
            r_roll,
        }
    }
}

/// One grain against one wall: updates `wc` (force, torque on the grain, history) and says
/// whether they touch. `live` says whether `wc` may hold anything but zeros: most (grain,
/// wall) pairs of a box are far apart every step, and those cost a plane distance only, without
/// touching `wc`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn grain_wall(
    g: &GrainWall,
    wall: &Wall,
    st: &GrainState,
    library: &ShapeLibrary,
    law: &ContactLaw,
    dt: f64,
    wc: &mut WallContact,
    live: &mut bool,
    scratch: &mut WallScratch,
) -> bool {
    let x = g.x;
    let n = wall.normal;
    let height = n.dot(x - wall.point);
    let sphere = |r: f64| {
        let depth = r - height;
        (depth > 0.0).then(|| Touch::depth(depth, x - n * (r - 0.5 * depth), r))
    };
    let hit = if height >= g.radius {
        if !*live {
            return false;
        }
        None
    } else if g.sphere_r > 0.0 {
        sphere(g.sphere_r)
    } else {
        match &library.shapes()[st.shape[g.k] as usize] {
            Shape::Sphere(r) => sphere(*r),
            Shape::Block(p) => {
                let rot = g.rot;
                let plane = WallPlane {
                    normal: rot.transpose() * n,
                    offset: n.dot(wall.point - x),
                };
                overlap_block_wall(p, plane, &mut wc.hint, scratch, None).map(|o| {
                    let point = x + *rot * o.centroid;
                    match law.normal_model {
                        NormalModel::Depth => Touch::depth(o.depth, point, 0.0),
                        NormalModel::Volume => {
                            let a_ref = NormalModel::reference_area(p.volume());
                            Touch {
                                depth: o.volume / a_ref,
                                stiffening: o.area / a_ref,
                                spread: o.area / (4.0 * std::f64::consts::PI),
                                point,
                                r_roll: 0.0,
                            }
                        }
                    }
                })
            }
        }
    };
    let Some(Touch {
        depth,
        stiffening,
        spread,
        point,
        r_roll,
    }) = hit
    else {
        if *live {
            wc.release();
            *live = false;
        }
        return false;
    };
    *live = true;
    let r = point - x;
    let kin = ContactKinematics {
        normal: n,
        depth,
        vrel: g.v + g.w.cross(r) - wall.velocity,
        wrel: g.w,
        m_eff: st.mass[g.k],
        r_roll,
        stiffening,
        spread,
    };
    let ContactForce { force, moment, fn_ } = law.evaluate(&kin, dt, &mut wc.hist);
    wc.force = force;
    wc.torque = r.cross(force) + moment;
    wc.depth = depth;
    wc.stiffening = stiffening;
    wc.fn_ = fn_;
    wc.branch = r;
    wc.arm = r.length();
    true
}

//! Solid walls after Adami, Hu & Adams (2012): planar walls of dummy particles, paper
//! Eqs. (14)-(17).
//!
//! Each wall is a plane with a unit normal pointing into the fluid and a prescribed rigid
//! motion (displacement, velocity and acceleration as functions of time, [`WallMotion`]; the
//! base shaking plugs in here). Behind the plane lie `ceil(2h/dp)` layers of dummy particles on
//! the fluid's `dp` lattice ([`super::SphParams::wall_layers`]), enough to complete the kernel
//! support of the first fluid row. Every evaluation gives each dummy particle `w`:
//!
//! - velocity for the viscous term, no-slip, Eqs. (14)-(15): `u_w = 2 u_0 - u~_w` with
//!   `u~_w = sum_j u_j W_wj / sum_j W_wj` over fluid neighbours `j`; the continuity equation
//!   uses the wall's own velocity `u_0` (as Adami et al. do: the wall does not move
//!   through the fluid);
//! - pressure, Eq. (16) with the wall's acceleration `a_w`:
//!   `P_w = [sum_j P_j W_wj + sum_j rs_j (g + f_j/m_j - a_w) . r_wj W_wj] / sum_j W_wj`.
//!   This is the paper's form generalised to porous fluid: the pressure gradient that holds the
//!   fluid at rest relative to the wall is `rs (g + f/m - a_w)`. For pure fluid without external
//!   force (`n = 1`, `f = 0`) it is Eq. (16) term for term; with the grains' buoyancy reaction
//!   `f = m g (1-n)/n` it gives `rho g`, which is Eq. (16) with the intrinsic density;
//! - intrinsic density from the inverse equation of state, Eq. (17);
//! - porosity: the Shepard average of the fluid neighbours' porosity (the dummy layers continue
//!   the fluid, stated choice), so `rs_w = n_w rho_w`, and mass `m_w = rs_w dp^3` (volume
//!   `dp^3`, like a fluid particle's `m/rs`).
//!
//! A dummy particle with no fluid neighbour is inert (no fluid particle sees it either).

use super::eos::Tait;
use super::kernel::Wendland;
use super::{SphError, SphParams};
use crate::domain::{Domain, ImageShifts};
use crate::neighbor::NeighborList;
use glam::DVec3;
use rayon::prelude::*;

/// A prescribed rigid motion of a wall: displacement from its initial place (m), velocity
/// (m/s) and acceleration (m/s^2) at time `t` (s). They must be consistent (velocity the
/// derivative of displacement); that is the implementer's contract.
pub trait WallMotion: Send + Sync + std::fmt::Debug {
    fn displacement(&self, t: f64) -> DVec3;
    fn velocity(&self, t: f64) -> DVec3;
    fn acceleration(&self, t: f64) -> DVec3;
}

/// A wall at rest.
#[derive(Debug, Clone, Copy, Default)]
pub struct Fixed;

impl WallMotion for Fixed {
    fn displacement(&self, _t: f64) -> DVec3 {
        DVec3::ZERO
    }
    fn velocity(&self, _t: f64) -> DVec3 {
        DVec3::ZERO
    }
    fn acceleration(&self, _t: f64) -> DVec3 {
        DVec3::ZERO
    }
}

/// A wall moving at constant velocity from `t = 0` (an impulsive start: Couette flow).
#[derive(Debug, Clone, Copy)]
pub struct ConstantVelocity(pub DVec3);

impl WallMotion for ConstantVelocity {
    fn displacement(&self, t: f64) -> DVec3 {
        self.0 * t
    }
    fn velocity(&self, _t: f64) -> DVec3 {
        self.0
    }
    fn acceleration(&self, _t: f64) -> DVec3 {
        DVec3::ZERO
    }
}

/// A wall starting from rest at `t = 0` with constant acceleration (m/s^2).
#[derive(Debug, Clone, Copy)]
pub struct ConstantAcceleration(pub DVec3);

impl WallMotion for ConstantAcceleration {
    fn displacement(&self, t: f64) -> DVec3 {
        0.5 * self.0 * t * t
    }
    fn velocity(&self, t: f64) -> DVec3 {
        self.0 * t
    }
    fn acceleration(&self, _t: f64) -> DVec3 {
        self.0
    }
}

/// The shaking table's base motion (`shaking::BaseMotion`): the same closed-form signal the
/// DEM base wall follows, so that both bases sit at the same place at the same time.
impl WallMotion for crate::shaking::BaseMotion {
    fn displacement(&self, t: f64) -> DVec3 {
        self.vectors(t)[0]
    }
    fn velocity(&self, t: f64) -> DVec3 {
        self.vectors(t)[1]
    }
    fn acceleration(&self, t: f64) -> DVec3 {
        self.vectors(t)[2]
    }
}

/// An infinite plane through `point` with unit `normal` (into the fluid), moving rigidly.
#[derive(Debug)]
pub struct PlanarWall {
    pub point: DVec3,
    pub normal: DVec3,
    pub motion: Box<dyn WallMotion>,
}

/// The derived state of one dummy particle at the last evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dummy {
    /// `u_w` of Eq. (14) (m/s), used in the viscous term.
    pub velocity: DVec3,
    /// `P_w` of Eq. (16) (Pa).
    pub pressure: f64,
    /// `rho_w` of Eq. (17) (kg/m^3), intrinsic.
    pub density: f64,
    /// Porosity continued from the fluid.
    pub porosity: f64,
}

/// The walls and their dummy particles.
#[derive(Debug)]
pub struct WallSet {
    walls: Vec<PlanarWall>,
    /// Dummy positions with the wall at its initial place (m).
    reference: Vec<DVec3>,
    /// Whole periods added to keep dummies of a sliding wall inside periodic axes, fixed at
    /// each list build from the wall's displacement alone (so a restart recomputes them).
    periods: Vec<[i32; 3]>,
    lengths: DVec3,
    wall_of: Vec<u32>,
    volume: f64,
    /// Per wall at the present time: displacement, velocity, acceleration.
    pub(crate) kinematics: Vec<[DVec3; 3]>,
    pub(crate) dummies: Vec<Dummy>,
}

impl WallSet {
    /// No walls (a fully periodic box).
    pub fn none() -> WallSet {
        WallSet {
            walls: Vec::new(),
            reference: Vec::new(),
            periods: Vec::new(),
            lengths: DVec3::ZERO,
            wall_of: Vec::new(),
            volume: 0.0,
            kinematics: Vec::new(),
            dummies: Vec::new(),
        }
    }

    /// Builds the dummy layers of each wall. A wall's normal must be a coordinate axis that is
    /// not periodic, and the two axes along the wall must be periodic with lengths a whole
    /// number of `dp` (side walls, which would need corners, are not supported).
    pub fn new(
        walls: Vec<PlanarWall>,
        domain: &Domain,
        params: &SphParams,
    ) -> Result<WallSet, SphError> {
        params.validate()?;
        let dp = params.dp;
        let layers = params.wall_layers();
        let mut set = WallSet::none();
        set.volume = dp * dp * dp;
        for (w, wall) in walls.iter().enumerate() {
            let bad = |reason: String| SphError::BadWall { wall: w, reason };
            let nrm = wall.normal;
            let axis = (0..3)
                .find(|&k| (nrm[k].abs() - 1.0).abs() < 1e-12)
                .filter(|&k| (0..3).all(|l| l == k || nrm[l] == 0.0))
                .ok_or_else(|| bad(format!("normal {nrm} must be a unit coordinate axis")))?;
            if !wall.point.is_finite() {
                return Err(bad(format!("point {} must be finite", wall.point)));
            }
            if domain.periodic()[axis] {
                return Err(bad(format!(
                    "normal along axis {axis}, which is periodic; a wall needs a bounded axis"
                )));
            }
            let tang: Vec<usize> = (0..3).filter(|&k| k != axis).collect();
            let mut counts = [0usize; 2];
            for (c, &k) in tang.iter().enumerate() {
                if !domain.periodic()[k] {
                    return Err(bad(format!(
                        "tangential axis {k} is not periodic; side walls are not supported"
                    )));
                }
                let len = domain.lengths()[k];
                let cells = (len / dp).round();
                if (cells * dp - len).abs() > 1e-9 * len || cells < 1.0 {
                    return Err(bad(format!(
                        "periodic length {len} m along axis {k} is not a whole number of dp = \
                         {dp} m"
                    )));
                }
                counts[c] = cells as usize;
            }
            let side = nrm[axis];
            for layer in 0..layers {
                let depth = (layer as f64 + 0.5) * dp;
                for b in 0..counts[1] {
                    for a in 0..counts[0] {
                        let mut x = DVec3::ZERO;
                        x[tang[0]] = domain.lo()[tang[0]] + (a as f64 + 0.5) * dp;
                        x[tang[1]] = domain.lo()[tang[1]] + (b as f64 + 0.5) * dp;
                        x[axis] = wall.point[axis] - side * depth;
                        set.reference.push(x);
                        set.wall_of.push(w as u32);
                    }
                }
            }
        }
        let n = set.reference.len();
        set.periods = vec![[0; 3]; n];
        set.lengths = domain.lengths();
        set.dummies = vec![
            Dummy {
                velocity: DVec3::ZERO,
                pressure: 0.0,
                density: params.rho0,
                porosity: 1.0,
            };
            n
        ];
        set.kinematics = vec![[DVec3::ZERO; 3]; walls.len()];
        set.walls = walls;
        Ok(set)
    }

    /// Number of dummy particles.
    pub fn len(&self) -> usize {
        self.reference.len()
    }

    /// True when there is no dummy particle.
    pub fn is_empty(&self) -> bool {
        self.reference.is_empty()
    }

    /// The walls.
    pub fn walls(&self) -> &[PlanarWall] {
        &self.walls
    }

    /// Which wall each dummy particle belongs to.
    pub fn wall_of(&self) -> &[u32] {
        &self.wall_of
    }

    /// Volume of a dummy particle, `dp^3` (m^3).
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// The dummies' derived state at the last evaluation.
    pub fn dummies(&self) -> &[Dummy] {
        &self.dummies
    }

    /// Wall `w`'s displacement from its initial place (m), velocity (m/s) and acceleration
    /// (m/s^2) at the present time.
    pub fn kinematics(&self, w: usize) -> [DVec3; 3] {
        self.kinematics[w]
    }

    /// Sets every wall's kinematics to time `t`.
    pub(crate) fn move_to(&mut self, t: f64) {
        for (k, w) in self.kinematics.iter_mut().zip(&self.walls) {
            *k = [
                w.motion.displacement(t),
                w.motion.velocity(t),
                w.motion.acceleration(t),
            ];
        }
    }

    /// Position of dummy `k` at the present kinematics (m).
    #[inline]
    pub fn position(&self, k: usize) -> DVec3 {
        let p = self.periods[k];
        self.reference[k]
            + self.kinematics[self.wall_of[k] as usize][0]
            + DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) * self.lengths
    }

    /// Chooses, for the present kinematics, the whole periods that bring every dummy into the
    /// periodic box (at a list build).
    pub(crate) fn wrap_periods(&mut self, domain: &Domain) {
        for k in 0..self.reference.len() {
            let x = self.reference[k] + self.kinematics[self.wall_of[k] as usize][0];
            self.periods[k] = domain.wrap(x).1;
        }
    }

    /// Velocity `u_0` of the wall of dummy `k` (m/s).
    #[inline]
    pub fn wall_velocity(&self, k: usize) -> DVec3 {
        self.kinematics[self.wall_of[k] as usize][1]
    }

    /// Signed distance (m) of `x` from wall `w` at the present kinematics, positive on the
    /// fluid side.
    pub fn signed_distance(&self, w: usize, x: DVec3) -> f64 {
        let wall = &self.walls[w];
        (x - wall.point - self.kinematics[w][0]).dot(wall.normal)
    }

    /// Eqs. (14)-(17) for every dummy: a gather over its fluid neighbours in `list` (entries
    /// `nf..` of the combined point arrays are the dummies).
    pub(crate) fn extrapolate(
        &mut self,
        list: &NeighborList,
        points: &[DVec3],
        shifts: &ImageShifts,
        fluid: &FluidFields<'_>,
        kernel: &Wendland,
        eos: &Tait,
    ) {
        let nf = fluid.velocity.len();
        let kin = &self.kinematics;
        let wall_of = &self.wall_of;
        self.dummies.par_iter_mut().enumerate().for_each(|(k, d)| {
            let xw = points[nf + k];
            let [_, u0, aw] = kin[wall_of[k] as usize];
            let mut sw = 0.0;
            let mut su = DVec3::ZERO;
            let mut sp = 0.0;
            let mut sn = 0.0;
            let mut sh = 0.0;
            for nb in list.of(nf + k) {
                let j = nb.j as usize;
                let r = xw - (points[j] + shifts.get(nb.image));
                let (w, _) = kernel.w_and_f(r.length_squared());
                if w == 0.0 {
                    continue;
                }
                sw += w;
                su += w * fluid.velocity[j];
                sp += w * fluid.pressure[j];
                sn += w * fluid.porosity[j];
                sh += w * fluid.superficial_density[j] * (fluid.body_accel[j] - aw).dot(r);
            }
            *d = if sw > 0.0 {
                let p = (sp + sh) / sw;
                Dummy {
                    velocity: 2.0 * u0 - su / sw,
                    pressure: p,
                    density: eos.density(p),
                    porosity: sn / sw,
                }
            } else {
                Dummy {
                    velocity: u0,
                    pressure: 0.0,
                    density: eos.rho0,
                    porosity: 1.0,
                }
            };
        });
    }
}

/// Borrowed fluid fields the wall extrapolation reads (all of the fluid's length).
pub(crate) struct FluidFields<'a> {
    pub velocity: &'a [DVec3],
    pub pressure: &'a [f64],
    pub porosity: &'a [f64],
    pub superficial_density: &'a [f64],
    /// `g + f_ext / m` per fluid particle (m/s^2).
    pub body_accel: &'a [DVec3],
}

#[cfg(test)]
mod tests {
    use super::*;

    fn domain() -> Domain {
        Domain::new(
            DVec3::ZERO,
            DVec3::new(0.048, 0.048, 0.2),
            [true, true, false],
        )
        .unwrap()
    }

    #[test]
    fn base_wall_gets_three_layers_below() {
        let p = SphParams::paper();
        let walls = vec![PlanarWall {
            point: DVec3::ZERO,
            normal: DVec3::Z,
            motion: Box::new(Fixed),
        }];
        let set = WallSet::new(walls, &domain(), &p).unwrap();
        assert_eq!(set.len(), 3 * 12 * 12);
        let zs: Vec<f64> = (0..set.len()).map(|k| set.position(k).z).collect();
        assert!(zs.iter().all(|&z| z < 0.0 && z > -0.0101));
        assert!(zs.iter().any(|&z| (z + 0.010).abs() < 1e-12));
    }

    #[test]
    fn unsupported_walls_are_refused_with_reasons() {
        let p = SphParams::paper();
        let mk = |n: DVec3| {
            vec![PlanarWall {
                point: DVec3::ZERO,
                normal: n,
                motion: Box::new(Fixed),
            }]
        };
        let e = WallSet::new(mk(DVec3::new(0.6, 0.0, 0.8)), &domain(), &p).unwrap_err();
        assert!(e.to_string().contains("unit coordinate axis"), "{e}");
        let e = WallSet::new(mk(DVec3::X), &domain(), &p).unwrap_err();
        assert!(e.to_string().contains("periodic"), "{e}");
        let d = Domain::new(
            DVec3::ZERO,
            DVec3::new(0.05, 0.048, 0.2),
            [true, true, false],
        )
        .unwrap();
        let e = WallSet::new(mk(DVec3::Z), &d, &p).unwrap_err();
        assert!(e.to_string().contains("whole number of dp"), "{e}");
    }
}

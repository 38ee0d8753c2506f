//! Rigid-body integration: velocity Verlet (kick, drift, kick), the central-difference scheme
//! of PFC, second order in time, with the full principal inertia of each block.
//!
//! # Translation
//! `v += F/m dt/2; x += v dt; (forces at t + dt); v += F/m dt/2`.
//!
//! # Rotation (Euler's equations with the gyroscopic term)
//! The kicks act on the world-frame angular momentum, `L += T dt/2`, which is exact for the
//! torque part of `dL/dt = T`. The drift solves the torque-free motion, whose body-frame form
//! is Euler's equations `I dw/dt + w x (I w) = 0` (gyroscopic term included), by the symmetric
//! splitting of Dullweber, Leimkuhler & McLachlan (1997) / NO_SQUISH (Miller et al. 2002,
//! used by LAMMPS's rigid integrators): exact rotations about the body axes,
//! `x(dt/2) y(dt/2) z(dt) y(dt/2) x(dt/2)`, each by the angle `h L_a / I_a`. Each sub-rotation
//! keeps `|L|` exactly and its own energy term, the composition is symmetric (so second order
//! and time reversible) and symplectic, so free rotation conserves kinetic energy to a bounded
//! `O((w dt)^2)` error without drift. The orientation is a unit quaternion, renormalised
//! after each drift. For isotropic inertia (spheres) the drift is the exact rotation by
//! `w dt`.
//!
//! Odometers: `travel += |v| dt`, `turn +=` the sum of the sub-rotation angles (a bound on the
//! rotation angle), as the narrow phase's skip test needs.

use super::GrainState;
use crate::geometry::narrow::Odometer;
use glam::{DQuat, DVec3};
use rayon::prelude::*;

/// World angular momentum from the world angular velocity.
#[inline]
pub fn angular_momentum(q: DQuat, inertia: DVec3, w: DVec3) -> DVec3 {
    q * (inertia * (q.inverse() * w))
}

/// World angular velocity from the world angular momentum.
#[inline]
pub fn angular_velocity(q: DQuat, inertia: DVec3, l: DVec3) -> DVec3 {
    q * ((q.inverse() * l) / inertia)
}

/// Below this many grains the per-grain loops run on the calling thread: a parallel dispatch
/// costs more than the work.
pub const PARALLEL_MIN: usize = 1024;

// One grain's state in, one out: bundling the arguments would only rename them.
#[allow(clippy::too_many_arguments)]
#[inline]
fn kick_one(v: &mut DVec3, w: &mut DVec3, f: DVec3, t: DVec3, m: f64, i: DVec3, q: DQuat, h: f64) {
    *v += f * (h / m);
    if i.x == i.y && i.y == i.z {
        *w += t * (h / i.x);
    } else {
        let l = angular_momentum(q, i, *w) + t * h;
        *w = angular_velocity(q, i, l);
    }
}

/// Half kick: `v += F/m h`, `L += T h` with `h = dt/2` (or any `h`).
pub fn kick(s: &mut GrainState, h: f64) {
    if s.len() < PARALLEL_MIN {
        for k in 0..s.len() {
            kick_one(
                &mut s.velocity[k],
                &mut s.angular_velocity[k],
                s.force[k],
                s.torque[k],
                s.mass[k],
                s.inertia[k],
                s.orientation[k],
                h,
            );
        }
        return;
    }
    (
        s.velocity.par_iter_mut(),
        s.angular_velocity.par_iter_mut(),
        s.force.par_iter(),
        s.torque.par_iter(),
        s.mass.par_iter(),
        s.inertia.par_iter(),
        s.orientation.par_iter(),
    )
        .into_par_iter()
        .for_each(|(v, w, f, t, m, i, q)| kick_one(v, w, *f, *t, *m, *i, *q, h));
}

#[inline]
fn drift_one(
    x: &mut DVec3,
    q: &mut DQuat,
    w: &mut DVec3,
    odo: &mut Odometer,
    v: DVec3,
    i: DVec3,
    dt: f64,
) {
    *x += v * dt;
    odo.travel += v.length() * dt;
    let (nq, turn) = rotate_free(*q, i, *w, dt);
    odo.turn += turn;
    if !(i.x == i.y && i.y == i.z) {
        let l = angular_momentum(*q, i, *w);
        *w = angular_velocity(nq, i, l);
    }
    *q = nq;
}

/// Drift over `dt`: positions, orientations (free rotation), odometers. The angular velocity
/// is updated to the new orientation at the same angular momentum.
pub fn drift(s: &mut GrainState, dt: f64) {
    if s.len() < PARALLEL_MIN {
        for k in 0..s.len() {
            drift_one(
                &mut s.position[k],
                &mut s.orientation[k],
                &mut s.angular_velocity[k],
                &mut s.odometer[k],
                s.velocity[k],
                s.inertia[k],
                dt,
            );
        }
        return;
    }
    (
        s.position.par_iter_mut(),
        s.orientation.par_iter_mut(),
        s.angular_velocity.par_iter_mut(),
        s.odometer.par_iter_mut(),
        s.velocity.par_iter(),
        s.inertia.par_iter(),
    )
        .into_par_iter()
        .for_each(|(x, q, w, odo, v, i)| drift_one(x, q, w, odo, *v, *i, dt));
}

/// Torque-free rotation of a body over `dt` (see the module doc). Returns the new unit
/// orientation and a bound on the angle turned (rad).
#[inline]
pub fn rotate_free(q: DQuat, inertia: DVec3, w: DVec3, dt: f64) -> (DQuat, f64) {
    if inertia.x == inertia.y && inertia.y == inertia.z {
        let angle = w.length() * dt;
        let nq = (DQuat::from_scaled_axis(w * dt) * q).normalize();
        return (nq, angle);
    }
    let mut lb = inertia * (q.inverse() * w);
    let mut q = q;
    let mut turned = 0.0;
    for (axis, frac) in [(0, 0.5), (1, 0.5), (2, 1.0), (1, 0.5), (0, 0.5)] {
        let theta = frac * dt * lb[axis] / inertia[axis];
        turned += theta.abs();
        let (sn, cs) = (0.5 * theta).sin_cos();
        let mut v = DVec3::ZERO;
        v[axis] = sn;
        let r = DQuat::from_xyzw(v.x, v.y, v.z, cs);
        q *= r;
        lb = r.inverse() * lb;
    }
    (q.normalize(), turned)
}

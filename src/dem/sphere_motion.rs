//! The first half of a step ([`super::integrate::kick_drift`]) for a system of spheres only,
//! `W` grains at a time ([`crate::lanes`]).
//!
//! Each lane computes what the scalar code computes for an isotropic grain, in the same order:
//! the half kick with the cached factors, the drift of the position and the path odometer,
//! the rotation by `w dt` from the half-angle series (glam's quaternion product and the
//! Newton renormalisation), so both give the same bits (tested). A group in which some lane
//! leaves the series' range (half angle >= 1e-2 rad) or needs the exact renormalisation is
//! done by the scalar code, grain by grain. The width is chosen at run time as for the pair
//! pass ([`crate::lanes::run_lanes`]).

use super::GrainState;
use super::integrate::{Block, Kick, cos_series, in_blocks, kick_drift_one, sin_series};
use crate::lanes::{F, LaneJob, V3, run_lanes};
use glam::{DQuat, DVec3};

/// [`super::integrate::kick_drift`] for grains that are all isotropic (`per_inertia > 0` in
/// every [`Kick`]; a group with a lane that is not is done by the scalar code), `lanes` at a
/// time: 0 for the widest this processor runs fast, 2, 4 or 8 for that width in baseline
/// code (for tests).
pub(crate) fn kick_drift_spheres(
    s: &mut GrainState,
    kicks: &[Kick],
    h: f64,
    dt: f64,
    lanes: usize,
) {
    in_blocks(s, kicks, |b| run_lanes(lanes, MotionJob { b, h, dt }));
}

/// The kick-drift of one block of grains.
struct MotionJob<'a> {
    b: Block<'a>,
    h: f64,
    dt: f64,
}

impl LaneJob for MotionJob<'_> {
    #[inline(always)]
    fn run<const W: usize>(self) {
        block::<W>(self.b, self.h, self.dt);
    }
}

/// Lanes of `v[j ..]`.
#[inline(always)]
fn load3<const W: usize>(v: &[DVec3], j: usize) -> V3<W> {
    let v: &[DVec3; W] = v[j..j + W].try_into().expect("W grains");
    V3 {
        x: F(std::array::from_fn(|l| v[l].x)),
        y: F(std::array::from_fn(|l| v[l].y)),
        z: F(std::array::from_fn(|l| v[l].z)),
    }
}

/// The grains of the block, `W` at a time; the remainder and the groups out of the lanes'
/// range by the scalar code.
#[inline(always)]
fn block<const W: usize>(mut b: Block, h: f64, dt: f64) {
    let len = b.x.len();
    let groups = len / W * W;
    for j in (0..groups).step_by(W) {
        if !group::<W>(j, &mut b, dt) {
            for jj in j..j + W {
                kick_drift_one(&mut b, jj, h, dt);
            }
        }
    }
    for j in groups..len {
        kick_drift_one(&mut b, j, h, dt);
    }
}

/// Grains `j .. j + W` of the block, unless some lane is out of range (then nothing is
/// written and it says so).
#[inline(always)]
#[allow(clippy::needless_range_loop)] // lane `l` indexes the results and six arrays
fn group<const W: usize>(j: usize, m: &mut Block, dt: f64) -> bool {
    let kick: &[Kick; W] = m.kicks[j..j + W].try_into().expect("W grains");
    let per_mass = F::<W>(std::array::from_fn(|l| kick[l].per_mass));
    let per_inertia = F::<W>(std::array::from_fn(|l| kick[l].per_inertia));
    let dt_ = F::splat(dt);
    let v = load3::<W>(m.v, j) + load3::<W>(m.force, j).scale(per_mass);
    let w = load3::<W>(m.w, j) + load3::<W>(m.torque, j).scale(per_inertia);
    // The rotation by w dt (integrate::rotation_by) and its product with q.
    let angle = w.length_squared().sqrt() * dt_;
    let a = F::splat(0.5) * angle;
    let a2 = a * a;
    let s = F::splat(0.5 * dt) * sin_series(a2);
    let c = cos_series(a2);
    let r = w.scale(s);
    let q: &[DQuat; W] = m.q[j..j + W].try_into().expect("W grains");
    let (x1, y1, z1, w1) = (
        F::<W>(std::array::from_fn(|l| q[l].x)),
        F::<W>(std::array::from_fn(|l| q[l].y)),
        F::<W>(std::array::from_fn(|l| q[l].z)),
        F::<W>(std::array::from_fn(|l| q[l].w)),
    );
    let (x0, y0, z0, w0) = (r.x, r.y, r.z, c);
    let nq = [
        w0 * x1 + x0 * w1 + y0 * z1 - z0 * y1,
        w0 * y1 - x0 * z1 + y0 * w1 + z0 * x1,
        w0 * z1 + x0 * y1 - y0 * x1 + z0 * w1,
        w0 * w1 - x0 * x1 - y0 * y1 - z0 * z1,
    ];
    let e = nq[0] * nq[0] + nq[1] * nq[1] + nq[2] * nq[2] + nq[3] * nq[3] - F::splat(1.0);
    let in_range = (0..W).all(|l| per_inertia.0[l] > 0.0 && a.0[l] < 1e-2 && e.0[l].abs() < 1e-8);
    if !in_range {
        return false;
    }
    let scale = F::splat(1.0) - F::splat(0.5) * e;
    let x = load3::<W>(m.x, j) + v.scale(dt_);
    let speed = v.length_squared().sqrt() * dt_;
    // The results first as whole lanes, then into the grains' arrays: stored straight from
    // the lanes, the components of one grain, adjacent in memory, led the compiler to
    // vectorize across them instead of across the grains.
    let lanes = std::hint::black_box([
        v.x.0,
        v.y.0,
        v.z.0,
        w.x.0,
        w.y.0,
        w.z.0,
        x.x.0,
        x.y.0,
        x.z.0,
        (nq[0] * scale).0,
        (nq[1] * scale).0,
        (nq[2] * scale).0,
        (nq[3] * scale).0,
        speed.0,
        angle.0,
    ]);
    for l in 0..W {
        let c = |k: usize| lanes[k][l];
        m.v[j + l] = DVec3::new(c(0), c(1), c(2));
        m.w[j + l] = DVec3::new(c(3), c(4), c(5));
        m.x[j + l] = DVec3::new(c(6), c(7), c(8));
        m.q[j + l] = DQuat::from_xyzw(c(9), c(10), c(11), c(12));
        let o = &mut m.odo[j + l];
        o.travel += c(13);
        o.turn += c(14);
    }
    true
}

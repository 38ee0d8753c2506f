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
use crate::lanes::F;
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

/// A grain's half-kick factors for a half step `h` (s): `h / m` (s/kg) and, for isotropic
/// inertia (spheres), `h / I` (s/(kg m^2)), else 0 (unused: the kick of an anisotropic grain
/// goes through its body frame). Computed once per time step instead of two divisions per
/// grain and half kick; the products are the same bits.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Kick {
    pub per_mass: f64,
    pub per_inertia: f64,
}

impl Kick {
    /// The factors of a grain of mass `m` and principal moments `i` for the half step `h`.
    pub fn new(m: f64, i: DVec3, h: f64) -> Kick {
        Kick {
            per_mass: h / m,
            per_inertia: if i.x == i.y && i.y == i.z {
                h / i.x
            } else {
                0.0
            },
        }
    }
}

/// [`Kick`]s of every grain of `s` for the half step `h` (s), into `out`.
pub fn kicks(s: &GrainState, h: f64, out: &mut Vec<Kick>) {
    out.clear();
    out.extend(
        s.mass
            .iter()
            .zip(&s.inertia)
            .map(|(&m, &i)| Kick::new(m, i, h)),
    );
}

// One grain's state in, one out: bundling the arguments would only rename them.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn kick_one(
    v: &mut DVec3,
    w: &mut DVec3,
    f: DVec3,
    t: DVec3,
    kick: Kick,
    i: DVec3,
    q: DQuat,
    h: f64,
) {
    *v += f * kick.per_mass;
    if i.x == i.y && i.y == i.z {
        *w += t * kick.per_inertia;
    } else {
        // `L += T h` at fixed orientation changes `w = R I^-1 R^T L` by `R I^-1 R^T T h`: two
        // rotations instead of the four of going through `L`.
        *w += q * ((q.inverse() * (t * h)) / i);
    }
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
    if i.x == i.y && i.y == i.z {
        let (nq, turn) = rotate_free(*q, i, *w, dt);
        odo.turn += turn;
        *q = nq;
    } else {
        let (nq, turn, lb) = rotate_free_body(*q, i, i * (q.inverse() * *w), dt);
        odo.turn += turn;
        // The angular momentum is carried through the sub-rotations in the body frame, so the
        // new angular velocity is one rotation away.
        *w = nq * (lb / i);
        *q = nq;
    }
}

/// The first half of a step, in one pass per grain: half kick by `h` (`v += F/m h`,
/// `L += T h`, with the factors `kicks` that [`kicks`] made for this same `h`: others give a
/// wrong kick) with the forces held in the state, then drift over `dt` (positions, orientations by the free rotation, odometers; the
/// angular velocity follows the new orientation at the same angular momentum). In parallel
/// over one contiguous block of grains per thread.
pub fn kick_drift(s: &mut GrainState, kicks: &[Kick], h: f64, dt: f64) {
    in_blocks(s, kicks, |mut b| {
        for j in 0..b.x.len() {
            kick_drift_one(&mut b, j, h, dt);
        }
    });
}

/// A contiguous block of grains: what the kick and drift change, and what they read.
pub(crate) struct Block<'a> {
    pub x: &'a mut [DVec3],
    pub q: &'a mut [DQuat],
    pub v: &'a mut [DVec3],
    pub w: &'a mut [DVec3],
    pub odo: &'a mut [Odometer],
    pub force: &'a [DVec3],
    pub torque: &'a [DVec3],
    pub inertia: &'a [DVec3],
    pub kicks: &'a [Kick],
}

/// [`kick_drift`] of grain `j` of a block.
#[inline(always)]
pub(crate) fn kick_drift_one(b: &mut Block, j: usize, h: f64, dt: f64) {
    let g = Grain {
        x: &mut b.x[j],
        q: &mut b.q[j],
        v: &mut b.v[j],
        w: &mut b.w[j],
        odo: &mut b.odo[j],
    };
    kick_drift_grain(g, b.force[j], b.torque[j], b.kicks[j], b.inertia[j], h, dt);
}

/// `each` on one contiguous [`Block`] of the grains per thread, in parallel (on the calling
/// thread below [`PARALLEL_MIN`] grains).
pub(crate) fn in_blocks(s: &mut GrainState, kicks: &[Kick], each: impl Fn(Block) + Sync) {
    let n = s.len();
    assert_eq!(kicks.len(), n, "one kick per grain");
    let GrainState {
        position,
        orientation,
        velocity,
        angular_velocity,
        odometer,
        force,
        torque,
        inertia,
        ..
    } = s;
    let (force, torque, inertia) = (&force[..], &torque[..], &inertia[..]);
    let block = |k0: usize,
                 x: &'_ mut [DVec3],
                 q: &'_ mut [DQuat],
                 v: &'_ mut [DVec3],
                 w: &'_ mut [DVec3],
                 odo: &'_ mut [Odometer]| {
        let len = x.len();
        assert!(q.len() == len && v.len() == len && w.len() == len && odo.len() == len);
        each(Block {
            x,
            q,
            v,
            w,
            odo,
            force: &force[k0..][..len],
            torque: &torque[k0..][..len],
            inertia: &inertia[k0..][..len],
            kicks: &kicks[k0..][..len],
        });
    };
    if n < PARALLEL_MIN {
        return block(
            0,
            position,
            orientation,
            velocity,
            angular_velocity,
            odometer,
        );
    }
    let chunk = n.div_ceil(rayon::current_num_threads().max(1));
    position
        .par_chunks_mut(chunk)
        .zip(orientation.par_chunks_mut(chunk))
        .zip(velocity.par_chunks_mut(chunk))
        .zip(angular_velocity.par_chunks_mut(chunk))
        .zip(odometer.par_chunks_mut(chunk))
        .enumerate()
        .for_each(|(c, ((((x, q), v), w), odo))| block(c * chunk, x, q, v, w, odo));
}

/// One grain's moving state, for loops that own the grain.
pub(crate) struct Grain<'a> {
    pub x: &'a mut DVec3,
    pub q: &'a mut DQuat,
    pub v: &'a mut DVec3,
    pub w: &'a mut DVec3,
    pub odo: &'a mut Odometer,
}

/// [`kick_drift`] of one grain with force `f` and torque `t`, principal moments `i`.
#[inline]
pub(crate) fn kick_drift_grain(
    g: Grain,
    f: DVec3,
    t: DVec3,
    kick: Kick,
    i: DVec3,
    h: f64,
    dt: f64,
) {
    kick_one(g.v, g.w, f, t, kick, i, *g.q, h);
    drift_one(g.x, g.q, g.w, g.odo, *g.v, i, dt);
}

/// Half kick of one grain of principal moments `i` and orientation `q`, for loops that own
/// the grain (the gather applies it as soon as the grain's force is summed).
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn kick_grain(
    f: DVec3,
    t: DVec3,
    v: &mut DVec3,
    w: &mut DVec3,
    kick: Kick,
    i: DVec3,
    q: DQuat,
    h: f64,
) {
    kick_one(v, w, f, t, kick, i, q, h);
}

/// Torque-free rotation of a body over `dt` (see the module doc). Returns the new unit
/// orientation and a bound on the angle turned (rad).
#[inline]
pub fn rotate_free(q: DQuat, inertia: DVec3, w: DVec3, dt: f64) -> (DQuat, f64) {
    if inertia.x == inertia.y && inertia.y == inertia.z {
        let angle = w.length() * dt;
        return (renormalise(rotation_by(w, dt, angle) * q), angle);
    }
    let (q, turned, _) = rotate_free_body(q, inertia, inertia * (q.inverse() * w), dt);
    (q, turned)
}

/// The splitting of the module doc for body-frame angular momentum `lb` (kg m^2/s): the new
/// unit orientation, the sum of the sub-rotation angles (rad) and the body-frame angular
/// momentum in the new orientation. Each sub-rotation about body axis `a` by `theta` is
/// written out: the quaternion product with `(sin(theta/2) e_a, cos(theta/2))` and the plane
/// rotation of `lb` by `-theta` touch only the components that change.
#[inline]
fn rotate_free_body(q: DQuat, inertia: DVec3, lb: DVec3, dt: f64) -> (DQuat, f64, DVec3) {
    let mut qv = [q.x, q.y, q.z, q.w];
    let mut l = lb.to_array();
    let inv = (1.0 / inertia).to_array();
    let mut turned = 0.0;
    // Written out with constant axes, so that the indices fold away.
    sub_rotation::<0, 1, 2>(&mut qv, &mut l, &inv, 0.5 * dt, &mut turned);
    sub_rotation::<1, 2, 0>(&mut qv, &mut l, &inv, 0.5 * dt, &mut turned);
    sub_rotation::<2, 0, 1>(&mut qv, &mut l, &inv, dt, &mut turned);
    sub_rotation::<1, 2, 0>(&mut qv, &mut l, &inv, 0.5 * dt, &mut turned);
    sub_rotation::<0, 1, 2>(&mut qv, &mut l, &inv, 0.5 * dt, &mut turned);
    let q = renormalise(DQuat::from_array(qv));
    (q, turned, DVec3::from_array(l))
}

/// One sub-rotation of the splitting, about body axis `A` (`J`, `K` the next two, cyclic) over
/// `h`: the quaternion `q = [x, y, z, w]` times `(s e_A, c)` with `s, c` the sine and cosine of
/// half the angle `theta = h L_A / I_A`, and `l` rotated by `-theta` about `e_A`.
#[inline(always)]
fn sub_rotation<const A: usize, const J: usize, const K: usize>(
    q: &mut [f64; 4],
    l: &mut [f64; 3],
    inv: &[f64; 3],
    h: f64,
    turned: &mut f64,
) {
    let theta = h * l[A] * inv[A];
    *turned += theta.abs();
    let (s, c) = sin_cos_small(0.5 * theta);
    let (qa, qj, qk, qw) = (q[A], q[J], q[K], q[3]);
    q[A] = qw * s + c * qa;
    q[J] = c * qj + s * qk;
    q[K] = c * qk - s * qj;
    q[3] = qw * c - s * qa;
    // cos(theta) = 1 - 2 s^2, sin(theta) = 2 s c.
    let (ct, st) = (1.0 - 2.0 * s * s, 2.0 * s * c);
    let (lj, lk) = (l[J], l[K]);
    l[J] = ct * lj + st * lk;
    l[K] = ct * lk - st * lj;
}

/// `q / |q|` for a quaternion within 1e-8 of unit length (a unit one times a rotation, to
/// rounding): one Newton step for `1 / sqrt(|q|^2)`, whose error is `O((|q|^2 - 1)^2)`, below
/// 1e-16 there, with no square root or division; farther from unit length, the exact one.
#[inline]
fn renormalise(q: DQuat) -> DQuat {
    let e = q.length_squared() - 1.0;
    if e.abs() < 1e-8 {
        q * (1.0 - 0.5 * e)
    } else {
        q.normalize()
    }
}

/// `(sin x, cos x)`, by the Taylor series below `|x| = 1e-2` (every sub-rotation of a DEM
/// step), whose first omitted terms are below 3e-22 relative, i.e. exact in `f64`.
#[inline]
fn sin_cos_small(x: f64) -> (f64, f64) {
    if x.abs() >= 1e-2 {
        return x.sin_cos();
    }
    let x2 = F([x * x]);
    (x * sin_series(x2).0[0], cos_series(x2).0[0])
}

/// `sin(x) / x` from `x^2`, below `|x| = 1e-2`, by Horner's rule on the Taylor series with the
/// coefficients' reciprocals as constants (a division costs ten multiplications' time); in
/// lanes, for [`super::sphere_motion`].
#[inline(always)]
pub(crate) fn sin_series<const W: usize>(x2: F<W>) -> F<W> {
    let c = |v: f64| F::splat(v);
    let one = c(1.0);
    one - x2 * c(1.0 / 6.0) * (one - x2 * c(1.0 / 20.0) * (one - x2 * c(1.0 / 42.0)))
}

/// `cos(x)` from `x^2`, below `|x| = 1e-2`, as [`sin_series`].
#[inline(always)]
pub(crate) fn cos_series<const W: usize>(x2: F<W>) -> F<W> {
    let c = |v: f64| F::splat(v);
    let one = c(1.0);
    let inner = one - x2 * c(1.0 / 30.0) * (one - x2 * c(1.0 / 56.0));
    one - c(0.5) * x2 * (one - x2 * c(1.0 / 12.0) * inner)
}

/// The rotation by the vector `w dt` (rad), `angle = |w| dt`. Below a half angle of 1e-2 rad
/// (every step of a DEM run: `|w| dt` is about 1e-4 there) the half-angle sine and cosine come
/// from their Taylor series, whose first omitted terms are below 3e-22 relative, i.e. exact in
/// `f64`; that replaces a `sin_cos` and a division by the angle.
#[inline]
fn rotation_by(w: DVec3, dt: f64, angle: f64) -> DQuat {
    let a = 0.5 * angle;
    if a >= 1e-2 {
        return DQuat::from_scaled_axis(w * dt);
    }
    let a2 = F([a * a]);
    // sin(a) / angle = (1/2) sin(a) / a.
    let s = 0.5 * dt * sin_series(a2).0[0];
    let c = cos_series(a2).0[0];
    let v = w * s;
    DQuat::from_xyzw(v.x, v.y, v.z, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The written-out sub-rotations against glam's quaternion products of the splitting:
    /// the same orientation, angle and body angular momentum to rounding, and the momentum's
    /// length kept.
    #[test]
    fn written_out_splitting_equals_the_quaternion_products() {
        let inertia = DVec3::new(2.0e-9, 3.1e-9, 4.5e-9);
        let dt = 1e-6;
        for (k, w) in [
            DVec3::new(300.0, -500.0, 800.0),
            DVec3::new(-2.0e4, 1.0e3, 5.0),
            DVec3::new(0.0, 0.0, 1.0e5),
        ]
        .into_iter()
        .enumerate()
        {
            let q = DQuat::from_euler(glam::EulerRot::XYZ, 0.3 * k as f64, -0.7, 1.1);
            let lb0 = inertia * (q.inverse() * w);
            let (mut rq, mut rl, mut rturn) = (q, lb0, 0.0);
            for (axis, frac) in [(0, 0.5), (1, 0.5), (2, 1.0), (1, 0.5), (0, 0.5)] {
                let theta = frac * dt * rl[axis] / inertia[axis];
                rturn += f64::abs(theta);
                let mut v = DVec3::ZERO;
                v[axis] = (0.5 * theta).sin();
                let r = DQuat::from_xyzw(v.x, v.y, v.z, (0.5 * theta).cos());
                rq *= r;
                rl = r.inverse() * rl;
            }
            let (nq, turn, lb) = rotate_free_body(q, inertia, lb0, dt);
            assert!(
                (nq - rq.normalize()).length() < 4.0 * f64::EPSILON,
                "{nq:?} {rq:?}"
            );
            assert!(
                (lb - rl).length() < 8.0 * f64::EPSILON * lb0.length(),
                "{lb} {rl}"
            );
            assert!((turn - rturn).abs() <= 4.0 * f64::EPSILON * rturn);
            assert!((lb.length() - lb0.length()).abs() < 8.0 * f64::EPSILON * lb0.length());
            assert_eq!(rotate_free(q, inertia, w, dt), (nq, turn));
        }
    }

    /// The series rotation against glam's `sin_cos` one, over half angles from 1e-9 to just
    /// below the series' limit: the same rotation to rounding.
    #[test]
    fn series_rotation_equals_the_trigonometric_one() {
        let dt = 1e-6;
        let dirs = [
            DVec3::new(0.3, -0.5, 0.8).normalize(),
            DVec3::X,
            DVec3::new(-1.0, 2.0, 0.5).normalize(),
        ];
        let mut worst: f64 = 0.0;
        for d in dirs {
            for e in -9..=0 {
                for m in [1.0, 3.0, 9.9] {
                    let half = m * 10f64.powi(e) * 1e-3;
                    let angle = 2.0 * half;
                    let w = d * (angle / dt);
                    let a = rotation_by(w, dt, w.length() * dt);
                    let b = DQuat::from_scaled_axis(w * dt);
                    worst = worst.max((a - b).length());
                }
            }
        }
        assert!(worst < 4.0 * f64::EPSILON, "largest difference {worst:e}");
        // The series sine and cosine against libm's, below and at the limit.
        for x in [1e-12, -3e-7, 2e-4, -9.9e-3, 1e-2, 0.3] {
            let (s, c) = sin_cos_small(x);
            assert!((s - x.sin()).abs() <= f64::EPSILON * x.abs(), "sin {x}");
            assert!((c - x.cos()).abs() <= f64::EPSILON, "cos {x}");
        }
        // The Newton renormalisation against the exact one, near and far from unit length.
        let q = DQuat::from_xyzw(0.3, -0.4, 0.5, 0.7).normalize();
        for scale in [1.0 + 1e-16, 1.0 - 3e-9, 1.0 + 4.9e-9, 1.01] {
            let r = renormalise(q * scale);
            assert!(
                (r - q).length() < 2.0 * f64::EPSILON,
                "scale {scale}: {r:?}"
            );
        }
        // Above the limit it is the trigonometric rotation itself.
        let w = DVec3::new(0.0, 0.0, 0.05 / dt);
        assert_eq!(
            rotation_by(w, dt, w.length() * dt),
            DQuat::from_scaled_axis(w * dt)
        );
    }
}

//! Seeded random convex blocks of a given size and sphericity (paper Section 2.2 and 4.1: blocks
//! of sphericity about 0.98, 1.5-2.5 mm).
//!
//! A block is the convex hull of `N` points: an evenly spread Fibonacci lattice on the unit sphere,
//! jittered and stretched into an ellipsoid with random axes, both by one roughness parameter `t`:
//!
//! `p_i = S(t) (u_i + t (1 - w) JITTER h j_i)`,  `S(t) = Q diag(exp(t a)) Q^T`,
//!
//! with `u_i` the lattice, `h = sqrt(4 pi / N)` its spacing, `j_i` random in the unit ball, `Q` a
//! random rotation, `a` random log-stretches with `max a - min a = w` (so `exp(t w)` is the
//! largest axis ratio) and `w` uniform in `[MIN_STRETCH_SHARE, 1]`: how a grain's loss of
//! roundness splits between elongation and irregular facets is itself random, so blocks of one
//! sphericity differ in form. At `t = 0` the hull is the bare lattice, the roundest an `N`-point hull
//! gets; its sphericity falls as `t` grows, continuously (hull volume and area are continuous in the
//! points), so bisection on `t` finds the target. `N` is the smallest lattice whose bare hull is
//! rounder than the target by [`ROUGHNESS_SHARE`] of the gap `1 - target`: the rest of the gap
//! is spent on random stretch and jitter, which makes the blocks differ. Fewer vertices make every
//! contact cheaper (design/PERFORMANCE.md): at 0.98 this gives 47 vertices, at 0.90 13.
//!
//! The result is scaled to the requested volume-equivalent diameter exactly and stored in its
//! principal frame (see [`Polyhedron::to_principal`]). Invariants of every block made:
//! `|sphericity - target| <= AIM` (within [`SPHERICITY_TOLERANCE`] with a wide margin) and
//! `d_eq` equal to the request to round-off.
//!
//! Reproducibility: grain `k` of seed `s` draws from ChaCha8 seeded with `s`, stream `k`
//! ([`grain_rng`]), so it does not depend on how many grains were made before or on threads.

use glam::{DMat3, DQuat, DVec3};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::gradation::Gradation;
use super::mass::MassProperties;
use super::polyhedron::{GeometryError, Polyhedron};

/// The sphericity every generated block is guaranteed to be within of its target.
pub const SPHERICITY_TOLERANCE: f64 = 0.01;
/// The bisection stops this close to the target: well inside the guarantee, so that the mean
/// sphericity of a sample is the target too.
pub const AIM: f64 = 1e-3;
/// The lowest target accepted. Below it blocks would be needles or plates, which this
/// one-parameter family of near-ellipsoids does not model well.
pub const MIN_SPHERICITY: f64 = 0.6;
/// The largest lattice used; it sets the highest target reachable.
pub const MAX_POINTS: usize = 2000;
/// Share of the gap `1 - target` left to random stretch and jitter (the rest comes from the
/// lattice's faceting). Larger gives more varied shapes but more vertices.
pub const ROUGHNESS_SHARE: f64 = 0.15;
/// Jitter amplitude per unit `t`, in lattice spacings.
pub const JITTER: f64 = 0.5;
/// Smallest share of stretch in a grain's roughness. Kept above 0 so that large `t` always
/// ends in a needle, which brackets every target down to [`MIN_SPHERICITY`].
pub const MIN_STRETCH_SHARE: f64 = 0.2;
/// Largest log axis ratio `t w` tried when bracketing (axis ratio e^10 ~ 2e4: far flatter than
/// any accepted target needs).
const MAX_LOG_RATIO: f64 = 10.0;

/// Bad request for a block.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShapeError {
    /// Sphericity outside (0, 1].
    #[error("sphericity {value} is outside (0, 1]: Wadell sphericity is positive and at most 1")]
    Sphericity { value: f64 },
    /// A valid sphericity that this generator cannot make.
    #[error(
        "sphericity {value} cannot be generated: the block generator makes sphericities from \
         {min} to {max}"
    )]
    Unreachable { value: f64, min: f64, max: f64 },
    /// A diameter that is not finite and positive.
    #[error("diameter {value:e} m is not allowed: diameters must be finite and positive")]
    Diameter { value: f64 },
    /// The shape search did not reach the target (not expected: the sphericity is continuous in
    /// the roughness parameter, and the lattice and bracket are chosen to contain the target).
    #[error("the block shape search for sphericity {target} stopped at {reached}")]
    NoConvergence { target: f64, reached: f64 },
    /// The hull construction failed (not expected for generated points).
    #[error(transparent)]
    Geometry(#[from] GeometryError),
}

/// The random stream of grain `index` under `seed`: ChaCha8 keyed by the seed, one stream per
/// grain, so grains are independent of one another and of the order they are made in.
pub fn grain_rng(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}

/// `n` points evenly spread on the unit sphere (the Fibonacci, or golden-spiral, lattice).
pub fn fibonacci_sphere(n: usize) -> Vec<DVec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * i as f64;
            DVec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// Volume and area of the convex hull of `points`, without building adjacency.
fn hull_mass(points: &[DVec3]) -> Result<MassProperties, GeometryError> {
    let (v, f) = super::polyhedron::hull_mesh(points)?;
    Ok(MassProperties::of_mesh(&v, &f))
}

fn lattice_sphericity(n: usize) -> f64 {
    hull_mass(&fibonacci_sphere(n))
        .map(|m| m.sphericity())
        .unwrap_or(0.0)
}

/// A generator of random convex blocks of one target sphericity.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockGenerator {
    target: f64,
    lattice: Vec<DVec3>,
}

impl BlockGenerator {
    /// A generator for Wadell sphericity `target`, in `[MIN_SPHERICITY, max]` where `max` is
    /// what the largest lattice leaves room for. Chooses the lattice size once (a few hull
    /// builds).
    pub fn new(target: f64) -> Result<BlockGenerator, ShapeError> {
        if !(target > 0.0 && target <= 1.0) {
            return Err(ShapeError::Sphericity { value: target });
        }
        let goal = |s: f64| 1.0 - (1.0 - ROUGHNESS_SHARE) * (1.0 - s);
        // The highest target whose goal the largest lattice still meets.
        let max = 1.0 - (1.0 - lattice_sphericity(MAX_POINTS)) / (1.0 - ROUGHNESS_SHARE);
        if target < MIN_SPHERICITY || target > max {
            return Err(ShapeError::Unreachable {
                value: target,
                min: MIN_SPHERICITY,
                max,
            });
        }
        // Smallest n with a round enough bare lattice: bisection assuming the lattice's
        // sphericity grows with n, then a forward scan because it does so only on the whole.
        let g = goal(target);
        let (mut lo, mut hi) = (3usize, MAX_POINTS);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if lattice_sphericity(mid) >= g {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let mut n = hi;
        while lattice_sphericity(n) < g && n < MAX_POINTS {
            n += 1;
        }
        Ok(BlockGenerator {
            target,
            lattice: fibonacci_sphere(n),
        })
    }

    /// The target sphericity.
    pub fn target(&self) -> f64 {
        self.target
    }

    /// Points per block before the hull (the vertex count, unless jitter buries a point).
    pub fn points(&self) -> usize {
        self.lattice.len()
    }

    /// Grain `index` of `seed`: its diameter drawn from `gradation`, then its shape, both from
    /// [`grain_rng`]`(seed, index)`. In its principal frame.
    pub fn grain(
        &self,
        gradation: &Gradation,
        seed: u64,
        index: u64,
    ) -> Result<Polyhedron, ShapeError> {
        let mut rng = grain_rng(seed, index);
        let d = gradation.sample(&mut rng);
        self.generate(d, &mut rng)
    }

    /// Grains `0..count` of `seed` (see [`BlockGenerator::grain`]), made in parallel; the result
    /// is the same for any thread count because each grain has its own stream.
    pub fn grains(
        &self,
        gradation: &Gradation,
        seed: u64,
        count: usize,
    ) -> Result<Vec<Polyhedron>, ShapeError> {
        use rayon::prelude::*;
        (0..count as u64)
            .into_par_iter()
            .map(|k| self.grain(gradation, seed, k))
            .collect()
    }

    /// A block of volume-equivalent diameter `d_eq` (m) and the target sphericity, in its
    /// principal frame, drawn from `rng`.
    pub fn generate<R: Rng + ?Sized>(
        &self,
        d_eq: f64,
        rng: &mut R,
    ) -> Result<Polyhedron, ShapeError> {
        if !(d_eq > 0.0 && d_eq.is_finite()) {
            return Err(ShapeError::Diameter { value: d_eq });
        }
        let n = self.lattice.len();
        let q = random_rotation(rng);
        let w: f64 = MIN_STRETCH_SHARE + (1.0 - MIN_STRETCH_SHARE) * rng.random::<f64>();
        let a = log_stretches(rng) * w;
        let h = (4.0 * std::f64::consts::PI / n as f64).sqrt();
        let amp = (1.0 - w) * JITTER * h;
        let jitter: Vec<DVec3> = (0..n).map(|_| unit_ball(rng) * amp).collect();
        let rot = DMat3::from_quat(q);
        let points = |t: f64| -> Vec<DVec3> {
            let s = rot * DMat3::from_diagonal((a * t).exp()) * rot.transpose();
            self.lattice
                .iter()
                .zip(&jitter)
                .map(|(&u, &j)| s * (u + j * t))
                .collect()
        };
        let sph = |t: f64| -> Result<f64, ShapeError> { Ok(hull_mass(&points(t))?.sphericity()) };
        let target = self.target;
        // The lattice was chosen rounder than the target, s0 > target. Stopping within half the
        // gap at most keeps every grain off t = 0, so even near-spherical targets get random
        // blocks rather than copies of the bare lattice.
        let s0 = sph(0.0)?;
        if s0.is_nan() || s0 <= target {
            return Err(ShapeError::NoConvergence {
                target,
                reached: s0,
            });
        }
        let tol = AIM.min(0.5 * (s0 - target));
        let (mut lo, mut hi) = (0.0, 0.25);
        // Bracket: f(lo) > target >= f(hi).
        let mut s = sph(hi)?;
        while s > target {
            lo = hi;
            hi *= 2.0;
            if hi * w > MAX_LOG_RATIO {
                return Err(ShapeError::NoConvergence { target, reached: s });
            }
            s = sph(hi)?;
        }
        let mut t = hi;
        for _ in 0..200 {
            if (s - target).abs() <= tol {
                break;
            }
            t = 0.5 * (lo + hi);
            s = sph(t)?;
            if s > target {
                lo = t;
            } else {
                hi = t;
            }
        }
        // Continuity guarantees convergence; this only guards against a broken invariant.
        let miss = (s - target).abs();
        if miss.is_nan() || miss > AIM {
            return Err(ShapeError::NoConvergence { target, reached: s });
        }
        let mut pts = points(t);
        let d0 = hull_mass(&pts)?.equivalent_diameter();
        for p in &mut pts {
            *p *= d_eq / d0;
        }
        Ok(Polyhedron::principal(&pts)?.0)
    }
}

/// A uniformly distributed rotation (Shoemake's method from three uniforms).
fn random_rotation<R: Rng + ?Sized>(rng: &mut R) -> DQuat {
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = 2.0 * std::f64::consts::PI;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    DQuat::from_xyzw(
        a * (tau * u2).sin(),
        a * (tau * u2).cos(),
        b * (tau * u3).sin(),
        b * (tau * u3).cos(),
    )
    .normalize()
}

/// Log-stretches of the three axes: random, zero mean, spread `max - min` exactly 1.
fn log_stretches<R: Rng + ?Sized>(rng: &mut R) -> DVec3 {
    loop {
        let a = DVec3::new(rng.random(), rng.random(), rng.random());
        let spread = a.max_element() - a.min_element();
        // A spread this small has probability ~1e-12; redraw rather than divide by it.
        if spread > 1e-6 {
            return (a - DVec3::splat(a.element_sum() / 3.0)) / spread;
        }
    }
}

/// A point uniform in the unit ball (by rejection from the cube: 52 % acceptance).
fn unit_ball<R: Rng + ?Sized>(rng: &mut R) -> DVec3 {
    loop {
        let p = DVec3::new(rng.random(), rng.random(), rng.random()) * 2.0 - DVec3::ONE;
        if p.length_squared() <= 1.0 {
            return p;
        }
    }
}

#[cfg(test)]
#[path = "shape_tests.rs"]
mod tests;

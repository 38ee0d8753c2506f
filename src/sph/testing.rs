//! Systems shared by the SPH benchmark and its profiling driver (not used by the solver).

use super::state::lattice;
use super::{Fixed, FluidState, KernelCorrection, PlanarWall, Solver, SphError, SphParams};
use super::{Tait, WallSet};
use crate::domain::Domain;
use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The benchmark tank: 50 x 50 x 20 particles at dp = 4 mm (h = 5 mm, the paper's fluid at
/// 30 g, c_s = 500 m/s, mu = 0.6 Pa s), periodic in x and y (200 x 200 mm), a fixed base wall
/// of dummies, hydrostatic start with random velocities of up to 0.05 m/s (seed 1). Returns
/// the solver, the fluid, the walls and the largest admissible step (s).
pub fn tank(
    skin: f64,
    correction: KernelCorrection,
) -> Result<(Solver, FluidState, WallSet, f64), SphError> {
    let p = SphParams {
        skin,
        correction,
        ..SphParams::paper()
    };
    let (nx, nz) = (50, 20);
    let side = nx as f64 * p.dp;
    let height = nz as f64 * p.dp;
    let domain = Domain::new(
        DVec3::ZERO,
        DVec3::new(side, side, height + 0.02),
        [true, true, false],
    )
    .expect("a valid box");
    let eos = Tait::new(p.rho0, p.c_s);
    let g = p.gravity.length();
    let pos = lattice(DVec3::ZERO, [nx, nx, nz], p.dp);
    let n = pos.len();
    let rho = pos
        .iter()
        .map(|x| eos.density(p.rho0 * g * (height - x.z)))
        .collect();
    let mut s = FluidState::on_lattice(pos, p.dp, vec![1.0; n], rho, &eos)?;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for v in s.velocity.iter_mut() {
        *v = 0.05
            * DVec3::new(
                rng.random::<f64>() - 0.5,
                rng.random::<f64>() - 0.5,
                rng.random::<f64>() - 0.5,
            );
    }
    let mut walls = WallSet::new(
        vec![PlanarWall {
            point: DVec3::ZERO,
            normal: DVec3::Z,
            motion: Box::new(Fixed),
        }],
        &domain,
        &p,
    )?;
    let solver = Solver::new(&domain, p, &s, &mut walls)?;
    let dt = solver.limits(&s).max_dt();
    Ok((solver, s, walls, dt))
}

//! Steps the SPH benchmark's tank for a profile (load-independent instruction counts):
//!
//! ```sh
//! cargo build --release --example profile_sph_step
//! RAYON_NUM_THREADS=1 valgrind --tool=callgrind target/release/examples/profile_sph_step 12
//! RAYON_NUM_THREADS=1 valgrind --tool=callgrind target/release/examples/profile_sph_step 2
//! ```
//!
//! A second argument sets the Verlet skin (m; default 0.001).
//!
//! The tank of `benches/sph.rs` (50 x 50 x 20 particles at dp 4 mm, h 5 mm, periodic in x and
//! y, a base wall of 3 dummy layers, 30 g, c_s 500 m/s, mu 0.6 Pa s, random velocities of
//! 0.05 m/s, skin 1 mm unless given, default kernel correction), stepped `STEPS` times (default 12) at the
//! largest admissible step. The difference of two runs over the difference of their steps is
//! the cost of one step; over 50,000, of one particle-step.

use glam::DVec3;
use quicksand::domain::Domain;
use quicksand::sph::state::lattice;
use quicksand::sph::{Fixed, FluidState, PlanarWall, Solver, SphParams, Tait, WallSet};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let steps: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(12);
    let skin: f64 = std::env::args()
        .nth(2)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(0.001);
    let p = SphParams {
        skin,
        ..SphParams::paper()
    };
    let (nx, nz) = (50, 20);
    let side = nx as f64 * p.dp;
    let height = nz as f64 * p.dp;
    let domain = Domain::new(
        DVec3::ZERO,
        DVec3::new(side, side, height + 0.02),
        [true, true, false],
    )?;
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
    let mut solver = Solver::new(&domain, p, &s, &mut walls)?;
    let dt = solver.limits(&s).max_dt();
    for _ in 0..steps {
        solver.step(&mut s, &mut walls, dt)?;
    }
    println!(
        "{steps} steps, t = {:.3e} s, largest speed {:.3e} m/s",
        s.time,
        s.max_speed()
    );
    Ok(())
}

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
//! The tank of `benches/sph.rs` (`quicksand::sph::testing::tank`: 50 x 50 x 20 particles at dp 4 mm, h 5 mm, periodic in x and
//! y, a base wall of 3 dummy layers, 30 g, c_s 500 m/s, mu 0.6 Pa s, random velocities of
//! 0.05 m/s, skin 1 mm unless given, default kernel correction), stepped `STEPS` times (default 12) at the
//! largest admissible step. The difference of two runs over the difference of their steps is
//! the cost of one step; over 50,000, of one particle-step.

use quicksand::sph::KernelCorrection;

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
    let (mut solver, mut s, mut walls, dt) =
        quicksand::sph::testing::tank(skin, KernelCorrection::default())?;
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

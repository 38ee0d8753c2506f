//! Systems for benchmarks and profiles (ARCHITECTURE.md: one definition of a benchmark's
//! system, shared by `benches/` and `examples/`).

use super::{
    ContactLaw, DemConfig, DemError, DemSystem, GrainInit, GrainState, ShapeLibrary, Wall,
    WallMotion,
};
use crate::domain::Domain;
use glam::DVec3;
use rand::{RngExt, SeedableRng};

/// The five fixed walls (base and four sides) of a square box of side `side` (m).
fn box_walls(side: f64) -> Result<Vec<Wall>, DemError> {
    [
        (DVec3::Z, DVec3::ZERO),
        (DVec3::X, DVec3::ZERO),
        (-DVec3::X, DVec3::new(side, 0.0, 0.0)),
        (DVec3::Y, DVec3::ZERO),
        (-DVec3::Y, DVec3::new(0.0, side, 0.0)),
    ]
    .into_iter()
    .map(|(n, p)| Wall::new(n, p, WallMotion::Fixed))
    .collect()
}

/// The sphere benchmark system: 1,024 spheres of diameters uniform in 1.5-2.5 mm (2650
/// kg/m^3), dropped from a loose lattice into a 28.8 x 28.8 mm box with five walls, settled for
/// `settle` seconds at 30 g with local damping 0.3 at the step 6e-7 s, then stepped 500 steps
/// with Table 1's law (linear springs, tangential history, rolling resistance 0.2) and no local
/// damping. `settle = 0.05` is the benchmark's bed (coordination about 2.7).
pub fn sphere_box(settle: f64) -> Result<DemSystem, DemError> {
    let mut sys = sphere_box_start()?;
    sys.steps((settle / sys.config().dt) as u64);
    let mut sys = sphere_box_resume(&sys, sys.state().clone())?;
    sys.steps(500);
    Ok(sys)
}

/// The sphere box before settling: the lattice at rest, local damping 0.3.
pub fn sphere_box_start() -> Result<DemSystem, DemError> {
    let (n, side, d_min, d_max): (usize, f64, f64, f64) = (1024, 0.0288, 1.5e-3, 2.5e-3);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let cell = 1.05 * d_max;
    let per = (side / cell).floor() as usize;
    let layers = n.div_ceil(per * per);
    let height = (layers as f64 + 1.0) * cell;
    let domain = Domain::new(DVec3::ZERO, DVec3::new(side, side, height), [false; 3])?;
    let mut lib = ShapeLibrary::new();
    let mut grains = Vec::with_capacity(n);
    for k in 0..n {
        let r = 0.5 * (d_min + (d_max - d_min) * rng.random::<f64>());
        let s = lib.add_sphere(r)?;
        let (ix, iy, iz) = (k % per, (k / per) % per, k / (per * per));
        let jitter = (cell - 2.0 * r) * (rng.random::<f64>() - 0.5);
        let c = side / per as f64;
        let p = DVec3::new(
            (ix as f64 + 0.5) * c + jitter,
            (iy as f64 + 0.5) * c - jitter,
            (iz as f64 + 0.5) * cell,
        );
        grains.push(GrainInit::at_rest(k as u64, s, p, 2650.0));
    }
    let mut cfg = DemConfig::new(domain, 6e-7);
    cfg.gravity = DVec3::new(0.0, 0.0, -30.0 * 9.81);
    cfg.law = ContactLaw::table1();
    cfg.local_damping = 0.3;
    DemSystem::new(cfg, lib, &grains, box_walls(side)?)
}

/// The sphere box of `start`'s shapes and walls with grain state `state`, without local
/// damping (the benchmark's stepping; a saved state reloads with it).
pub fn sphere_box_resume(start: &DemSystem, state: GrainState) -> Result<DemSystem, DemError> {
    let mut cfg = *start.config();
    cfg.local_damping = 0.0;
    DemSystem::from_state(cfg, start.library().clone(), state, start.walls().to_vec())
}

//! What the base carries and what the fluid's particles sum to: the static checks of a
//! saturated deposit (issue of the pore pressure: the base carries fluid and grains, the
//! fluid's internal forces sum to zero), and the mean excess pore pressure of a fixed set of
//! fluid particles (a row of the initial lattice, which follows the fluid).

use crate::sph::excess_pressure;
use crate::step::Simulation;
use glam::DVec3;

/// The base load over the weight of fluid and grains: the fluid's container
/// ([`crate::sph::FluidForces::container`]) and the grains' wall contacts, along `-g`; and the
/// length of the fluid's internal pair forces over the weight.
pub fn base_load(sim: &Simulation) -> (f64, f64) {
    let g = sim.solver().params().gravity;
    let up = -g.normalize_or_zero();
    let weight = (sim.fluid().mass.iter().sum::<f64>()
        + sim.dem().state().mass.iter().sum::<f64>())
        * g.length();
    let ff = sim.fluid_forces();
    let grains: DVec3 = sim.dem().wall_forces().iter().map(|f| -*f).sum();
    (
        (ff.container() + grains).dot(up) / weight,
        ff.internal.length() / weight,
    )
}

/// The mean excess pore pressure (Pa) of each set of fluid particles in `sets`, against the
/// free surface `z_s` (m).
pub fn set_excess(sim: &Simulation, sets: &[Vec<usize>], z_s: f64) -> Vec<f64> {
    let f = sim.fluid();
    let p = sim.solver().params();
    sets.iter()
        .map(|r| {
            r.iter()
                .map(|&i| excess_pressure(f.pressure[i], f.position[i].z, p.rho0, p.gravity, z_s))
                .sum::<f64>()
                / r.len().max(1) as f64
        })
        .collect()
}

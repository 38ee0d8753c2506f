//! Filling a box with fluid particles (NOTES, "Saturation"): particles on the `dp` lattice,
//! each with the mass that makes its intrinsic density start at the value of its pressure,
//! `m = n rho(P) dp^3`, with `n` the porosity at its position.

use crate::coupling::exchange::{Exchange, ExchangeParams, FluidMaterial, GrainsView, MirrorPlane};
use crate::dem::DemSystem;
use crate::domain::Domain;
use crate::sph::state::lattice;
use crate::sph::{Fixed, FluidState, PlanarWall, SphError, SphParams, Tait, WallMotion, WallSet};
use crate::step::CouplingError;
use glam::DVec3;

/// Cell-centred lattice points of spacing `dp` over the box's x and y extent and from `z0` up
/// to `z1` (m): rows at `z0 + (k + 1/2) dp`, as many as fit below `z1`.
pub fn lattice_points(domain: &Domain, dp: f64, z0: f64, z1: f64) -> Vec<DVec3> {
    let len = domain.lengths();
    let nx = (len.x / dp).round() as usize;
    let ny = (len.y / dp).round() as usize;
    let nz = ((z1 - z0) / dp + 1e-9).floor().max(0.0) as usize;
    lattice(
        DVec3::new(domain.lo().x, domain.lo().y, z0),
        [nx, ny, nz],
        dp,
    )
}

/// Fluid particles at `points` with porosity `porosity` and intrinsic density `eos.density(P)`
/// for the pressure `pressure(x)` (Pa) at each, at rest.
pub fn fluid_at_pressure(
    points: Vec<DVec3>,
    porosity: Vec<f64>,
    dp: f64,
    eos: &Tait,
    pressure: impl Fn(DVec3) -> f64,
) -> Result<FluidState, SphError> {
    let rho = points.iter().map(|x| eos.density(pressure(*x))).collect();
    FluidState::on_lattice(points, dp, porosity, rho, eos)
}

/// The hydrostatic pressure `rho0 |g_z| (surface - z)` (Pa) under gravity `g` along z, zero
/// above the surface.
pub fn hydrostatic(rho0: f64, g: DVec3, surface: f64) -> impl Fn(DVec3) -> f64 {
    move |x: DVec3| rho0 * g.z.abs() * (surface - x.z).max(0.0)
}

/// Eq. 10 at `points` for the grains of `dem` (for the initial fill); 1 with one-way coupling.
pub fn porosity_of(
    domain: &Domain,
    params: &SphParams,
    dem: &DemSystem,
    points: &[DVec3],
    exchange: ExchangeParams,
    mirrors: &[MirrorPlane],
) -> Result<Vec<f64>, CouplingError> {
    let st = dem.state();
    let lib = dem.library();
    let volume: Vec<f64> = st
        .shape
        .iter()
        .map(|&s| lib.shapes()[s as usize].volume())
        .collect();
    let diameter: Vec<f64> = st
        .shape
        .iter()
        .map(|&s| lib.shapes()[s as usize].equivalent_diameter())
        .collect();
    let material = FluidMaterial {
        h: params.h,
        density: params.rho0,
        viscosity: params.mu,
        gravity: dem.config().gravity,
    };
    let mut n = vec![1.0; points.len()];
    if !exchange.two_way {
        // One-way: the fluid does not see the grains.
        return Ok(n);
    }
    let mut ex = Exchange::new(domain, material, exchange, mirrors.to_vec())?;
    ex.porosity_at(
        points,
        &GrainsView {
            position: &st.position,
            velocity: &st.velocity,
            volume: &volume,
            diameter: &diameter,
            mass: &st.mass,
        },
        &mut n,
    )?;
    Ok(n)
}

/// The fluid's fixed base wall at z = 0 (normal +z), with its dummy layers.
pub fn fixed_base(domain: &Domain, params: &SphParams) -> Result<WallSet, SphError> {
    moving_base(domain, params, Box::new(Fixed))
}

/// The fluid's base wall at z = 0 (normal +z) moving with `motion` (the shaking table's, say).
pub fn moving_base(
    domain: &Domain,
    params: &SphParams,
    motion: Box<dyn WallMotion>,
) -> Result<WallSet, SphError> {
    WallSet::new(
        vec![PlanarWall {
            point: DVec3::ZERO,
            normal: DVec3::Z,
            motion,
        }],
        domain,
        params,
    )
}

//! Particle sedimentation, paper Section 3.1 (setup and pitfalls in NOTES): a 4.8 x 4.8 x 6 cm
//! fluid column (periodic sides, base wall, free surface), dp 4 mm, h 5 mm, water density,
//! mu = 5 Pa s; three spheres of density 2000 kg/m^3 and radii 0.5, 0.75 and 1 mm released from
//! rest in the upper half, under g = 9.81 m/s^2.
//!
//! Closed forms (NOTES, Eq. 28 erratum): terminal velocity `v_t = 2 (rho_p - rho_f) g r^2 /
//! (9 mu)` and history `v(t) = v_t (1 - exp(-t / tau))` with `tau = 2 rho_p r^2 / (9 mu)`.

use crate::coupling::exchange::{ExchangeParams, MirrorPlane};
use crate::dem::{DemConfig, DemSystem, GrainInit, ShapeLibrary, Wall, WallMotion};
use crate::domain::Domain;
use crate::scenario::fill::{
    fixed_base, fluid_at_pressure, hydrostatic, lattice_points, porosity_of,
};
use crate::sph::{FluidState, PressureForm, SphParams, Tait};
use crate::step::{CoupledConfig, CouplingError, GrainMotion, Simulation};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// One settling grain.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SettlingGrain {
    /// Radius (m).
    pub radius: f64,
    /// Release position (m).
    pub position: DVec3,
}

/// The case's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sedimentation {
    /// Periodic side of the column (m).
    pub side: f64,
    /// Fluid depth (m).
    pub depth: f64,
    /// SPH spacing and smoothing length (m).
    pub dp: f64,
    pub h: f64,
    /// Fluid density (kg/m^3), viscosity (Pa s), speed of sound (m/s).
    pub rho_f: f64,
    pub mu: f64,
    pub c_s: f64,
    /// Grain density (kg/m^3).
    pub rho_p: f64,
    /// Gravity magnitude (m/s^2), along -z.
    pub g: f64,
    pub grains: Vec<SettlingGrain>,
    /// DEM step (s) and DEM sub-steps per SPH step.
    pub dt_dem: f64,
    pub substeps: u32,
    /// Two-way coupling (the reaction on the fluid) or one-way.
    pub two_way: bool,
}

impl Sedimentation {
    /// The paper's case. Grains in the upper half at 40 mm, 24 mm apart laterally (more than
    /// the kernel support 2h = 10 mm, so each grain sees its own fluid). c_s = 50 m/s is
    /// above the hydrostatic minimum `sqrt(100 g H)` = 7.7 m/s; the step `dt_sph` = 1e-5 s is
    /// set by the smallest grain's drag relaxation time `rho_p d^2 / (18 mu)` = 2.2e-5 s (at
    /// most half of it), with 20 DEM sub-steps of 5e-7 s (below the isolated sphere's
    /// rotational critical step 9e-7 s).
    pub fn paper() -> Sedimentation {
        let mm = 1e-3;
        Sedimentation {
            side: 48.0 * mm,
            depth: 60.0 * mm,
            dp: 4.0 * mm,
            h: 5.0 * mm,
            rho_f: 1000.0,
            mu: 5.0,
            c_s: 50.0,
            rho_p: 2000.0,
            g: 9.81,
            grains: vec![
                SettlingGrain {
                    radius: 0.5 * mm,
                    position: DVec3::new(12.0, 12.0, 40.0) * mm,
                },
                SettlingGrain {
                    radius: 0.75 * mm,
                    position: DVec3::new(36.0, 12.0, 40.0) * mm,
                },
                SettlingGrain {
                    radius: 1.0 * mm,
                    position: DVec3::new(24.0, 36.0, 40.0) * mm,
                },
            ],
            dt_dem: 5e-7,
            substeps: 20,
            two_way: true,
        }
    }

    /// The larger-signal companion of the paper's case for Fig. 3 (NOTES: three grains weigh
    /// about 0.03 Pa over the section, below the noise): the same column, fluid and grain
    /// density, with `layers` layers of 4 x 4 grains of radius 0.75 mm on a 12 mm lattice
    /// (layers 4 mm apart from 42 mm down, every other layer offset by half a spacing), so
    /// that each layer adds 16 grains' buoyant weight (0.12 Pa) and the top row, 54 mm up,
    /// stays more than the kernel support 2h above the highest grain. The grains settle 25 um
    /// in 0.1 s, far from the base and from each other.
    pub fn cloud(layers: usize) -> Sedimentation {
        let mm = 1e-3;
        let paper = Sedimentation::paper();
        let mut grains = Vec::new();
        for l in 0..layers {
            let off = if l % 2 == 1 { 6.0 } else { 0.0 };
            for i in 0..4 {
                for j in 0..4 {
                    grains.push(SettlingGrain {
                        radius: 0.75 * mm,
                        position: DVec3::new(
                            6.0 + off + 12.0 * i as f64,
                            6.0 + off + 12.0 * j as f64,
                            42.0 - 4.0 * l as f64,
                        ) * mm,
                    });
                }
            }
        }
        Sedimentation { grains, ..paper }
    }

    /// The period of the column's slowest acoustic mode (s): a quarter wave between the closed
    /// base and the free surface, `4 depth / c_s` (4.8 ms for the paper's column).
    pub fn acoustic_period(&self) -> f64 {
        4.0 * self.depth / self.c_s
    }

    /// Stokes' terminal velocity of grain `k` (m/s, positive downward).
    pub fn stokes_velocity(&self, k: usize) -> f64 {
        let r = self.grains[k].radius;
        2.0 * (self.rho_p - self.rho_f) * self.g * r * r / (9.0 * self.mu)
    }

    /// The time constant of Eq. 28 corrected, `2 rho_p r^2 / (9 mu)` (s).
    pub fn time_constant(&self, k: usize) -> f64 {
        let r = self.grains[k].radius;
        2.0 * self.rho_p * r * r / (9.0 * self.mu)
    }

    /// The closed-form settling speed of grain `k` at time `t` after release (m/s).
    pub fn closed_form(&self, k: usize, t: f64) -> f64 {
        self.stokes_velocity(k) * (1.0 - (-t / self.time_constant(k)).exp())
    }

    /// Total buoyant weight of the grains over the column's cross-section (Pa): the pressure
    /// their drag adds at the base once they settle at terminal velocity.
    pub fn buoyant_weight_pressure(&self) -> f64 {
        let vol: f64 = self
            .grains
            .iter()
            .map(|g| 4.0 / 3.0 * PI * g.radius.powi(3))
            .sum();
        (self.rho_p - self.rho_f) * self.g * vol / (self.side * self.side)
    }

    /// The fluid's parameters.
    pub fn sph_params(&self) -> SphParams {
        SphParams {
            h: self.h,
            dp: self.dp,
            rho0: self.rho_f,
            c_s: self.c_s,
            mu: self.mu,
            gravity: DVec3::new(0.0, 0.0, -self.g),
            skin: 0.2 * self.h,
            form: PressureForm::Volume,
            ..SphParams::paper()
        }
    }

    /// The box: periodic in x and y, from below the dummies to above the surface.
    pub fn domain(&self) -> Result<Domain, CouplingError> {
        Domain::new(
            DVec3::new(0.0, 0.0, -3.0 * self.dp),
            DVec3::new(self.side, self.side, self.depth + 4.0 * self.h),
            [true, true, false],
        )
        .map_err(|e| CouplingError::Dem(e.into()))
    }

    /// The coupled system at rest, grains `motion` (held for the fluid's start or for the
    /// reference run of the pressure measurement).
    pub fn build(&self, motion: GrainMotion) -> Result<Simulation, CouplingError> {
        self.build_with_fluid(motion, None)
    }

    /// As [`Sedimentation::build`], with the grains at their release positions and at rest
    /// but the fluid taken from `fluid` (a state relaxed beforehand) when given.
    pub fn build_with_fluid(
        &self,
        motion: GrainMotion,
        fluid: Option<FluidState>,
    ) -> Result<Simulation, CouplingError> {
        let domain = self.domain()?;
        let params = self.sph_params();
        // Grains.
        let mut library = ShapeLibrary::new();
        let mut inits = Vec::new();
        for (k, g) in self.grains.iter().enumerate() {
            let shape = library.add_sphere(g.radius)?;
            inits.push(GrainInit::at_rest(k as u64, shape, g.position, self.rho_p));
        }
        let mut config = DemConfig::new(domain, self.dt_dem);
        config.gravity = params.gravity;
        // The grains never touch each other; the bound counts one contact (the base).
        config.expected_coordination = 1.0;
        let base = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed)?;
        let dem = DemSystem::new(config, library, &inits, vec![base])?;
        // Fluid: lattice, porosity from the grains (Eq. 10), hydrostatic intrinsic density.
        let mirrors = vec![MirrorPlane {
            point: DVec3::ZERO,
            normal: DVec3::Z,
        }];
        let exchange = ExchangeParams {
            two_way: self.two_way,
            ..ExchangeParams::default()
        };
        let fluid = match fluid {
            Some(f) => f,
            None => {
                let points = lattice_points(&domain, self.dp, 0.0, self.depth);
                let porosity = porosity_of(&domain, &params, &dem, &points, exchange, &mirrors)?;
                let eos = Tait::new(self.rho_f, self.c_s);
                fluid_at_pressure(
                    points,
                    porosity,
                    self.dp,
                    &eos,
                    hydrostatic(self.rho_f, params.gravity, self.depth),
                )?
            }
        };
        let walls = fixed_base(&domain, &params)?;
        let config = CoupledConfig {
            substeps: self.substeps,
            grains: motion,
            exchange,
            ..CoupledConfig::default()
        };
        Simulation::new(params, fluid, walls, dem, config, mirrors)
    }
}

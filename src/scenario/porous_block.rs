//! Flow through a porous block, paper Section 3.2 as NOTES defines it: a box periodic in all
//! three directions, 4.8 x 4.8 x 7.2 cm, a simple cubic packing of 2 mm grains held fixed
//! (porosity `1 - pi/6` = 0.476), dp 4 mm, no gravity, a body force of 1 m/s^2 along z on the
//! fluid only, viscosity from 1e-4 to 0.04 Pa s, run to steady flow.
//!
//! Measured at steady state: `Delta P / H`, the total fluid force on the grains per unit box
//! volume (it equals `n rho_f b`); `v_s`, the analytic porosity times the mean fluid velocity.
//! Ergun (Eqs. 29-31, with the analytic porosity) then gives `f_p = 150 / Gr_p + 1.75`.

use crate::coupling::exchange::ExchangeParams;
use crate::dem::{DemConfig, DemSystem, GrainInit, ShapeLibrary};
use crate::domain::Domain;
use crate::scenario::fill::{fluid_at_pressure, lattice_points, porosity_of};
use crate::sph::{PressureForm, SphParams, Tait, WallSet};
use crate::step::{CoupledConfig, CouplingError, GrainMotion, Simulation};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The case's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PorousBlock {
    /// Box edges (m).
    pub size: DVec3,
    /// Grain diameter = lattice spacing of the packing (m).
    pub d: f64,
    pub dp: f64,
    pub h: f64,
    pub rho_f: f64,
    pub mu: f64,
    pub c_s: f64,
    /// Body force on the fluid along +z (m/s^2).
    pub body_force: f64,
    /// SPH step (s): one DEM "sub-step" of this length (the grains are held).
    pub dt: f64,
}

impl PorousBlock {
    /// The paper's box at viscosity `mu`. c_s = 5 m/s keeps the Mach number at 0.02 in the
    /// fastest case (about 0.1 m/s at mu = 1e-4); the step is the smaller of the CFL limit
    /// `0.25 h sqrt(n) / c_s` and half the fluid's viscous drag relaxation time
    /// `n^2 rho / beta` (0.26 ms at mu = 0.04), with a 10 % margin.
    pub fn paper(mu: f64) -> PorousBlock {
        let mut case = PorousBlock {
            size: DVec3::new(0.048, 0.048, 0.072),
            d: 0.002,
            dp: 0.004,
            h: 0.005,
            rho_f: 1000.0,
            mu,
            c_s: 5.0,
            body_force: 1.0,
            dt: 0.0,
        };
        case.dt = case.stable_step();
        case
    }

    /// The step the limits allow, with a 10 % margin (s).
    pub fn stable_step(&self) -> f64 {
        let n = self.analytic_porosity();
        let cfl = 0.25 * self.h * n.sqrt() / self.c_s;
        let beta = 150.0 * (1.0 - n).powi(2) / n * self.mu / (self.d * self.d);
        let relax = n * n * self.rho_f / beta;
        0.9 * cfl.min(0.5 * relax)
    }

    /// Porosity of the packing, `1 - pi / 6`.
    pub fn analytic_porosity(&self) -> f64 {
        1.0 - PI / 6.0
    }

    /// Ergun's friction factor, Eq. 29, at the modified Reynolds number `gr`.
    pub fn ergun(gr: f64) -> f64 {
        150.0 / gr + 1.75
    }

    /// The steady superficial velocity Ergun predicts (m/s): the root of
    /// `n rho b = 150 mu (1-n)^2 v / (n^3 d^2) + 1.75 (1-n) rho v^2 / (n^3 d)`.
    pub fn ergun_superficial_velocity(&self) -> f64 {
        let n = self.analytic_porosity();
        let a = 1.75 * (1.0 - n) * self.rho_f / (n.powi(3) * self.d);
        let b = 150.0 * self.mu * (1.0 - n).powi(2) / (n.powi(3) * self.d * self.d);
        let c = -n * self.rho_f * self.body_force;
        (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a)
    }

    /// The fluid's parameters (gravity is the body force; the grains feel none).
    pub fn sph_params(&self) -> SphParams {
        SphParams {
            h: self.h,
            dp: self.dp,
            rho0: self.rho_f,
            c_s: self.c_s,
            mu: self.mu,
            gravity: DVec3::new(0.0, 0.0, self.body_force),
            skin: 0.2 * self.h,
            form: PressureForm::Volume,
            ..SphParams::paper()
        }
    }

    /// The coupled system with the fluid at rest.
    pub fn build(&self) -> Result<Simulation, CouplingError> {
        let domain = Domain::new(DVec3::ZERO, self.size, [true; 3])
            .map_err(|e| CouplingError::Dem(e.into()))?;
        let params = self.sph_params();
        let mut library = ShapeLibrary::new();
        let shape = library.add_sphere(0.5 * self.d)?;
        let c = (self.size / self.d).round();
        let mut inits = Vec::new();
        for k in 0..c.z as usize {
            for j in 0..c.y as usize {
                for i in 0..c.x as usize {
                    let x = (DVec3::new(i as f64, j as f64, k as f64) + 0.5) * self.d;
                    inits.push(GrainInit::at_rest(inits.len() as u64, shape, x, 2650.0));
                }
            }
        }
        // The grains are held: the DEM step only has to pass the DEM's own check.
        let mut config = DemConfig::new(domain, 1e-7);
        config.gravity = DVec3::ZERO;
        let dem = DemSystem::new(config, library, &inits, Vec::new())?;
        let exchange = ExchangeParams::default();
        let points = lattice_points(&domain, self.dp, 0.0, self.size.z);
        let porosity = porosity_of(&domain, &params, &dem, &points, exchange, &[])?;
        let eos = Tait::new(self.rho_f, self.c_s);
        let fluid = fluid_at_pressure(points, porosity, self.dp, &eos, |_| 0.0)?;
        let substeps = (self.dt / 1e-7).round().max(1.0) as u32;
        let config = CoupledConfig {
            substeps,
            grains: GrainMotion::Held,
            exchange,
            ..CoupledConfig::default()
        };
        Simulation::new(params, fluid, WallSet::none(), dem, config, Vec::new())
    }
}

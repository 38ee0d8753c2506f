//! A settled DEM deposit under its pore fluid (paper Section 4, NOTES "Saturation"): fluid
//! particles on the `dp` lattice fill the box from the base to a free surface above the soil,
//! each with the mass `m = n rho(z) dp^3` that starts its intrinsic density at the hydrostatic
//! value, with `n` from Eq. 10 (grains mirrored across the base).
//!
//! The dry deposit was settled under its full weight; under water its grains carry their
//! buoyant weight. So the skeleton is first brought to rest under `g (1 - rho_f / rho_s)`
//! (DEM only, PFC local damping, from the saved contact history where the file has it), and only then
//! coupled: at that moment Eq. 25's buoyancy takes over exactly the weight removed, and the
//! skeleton starts in equilibrium with its fluid.

use crate::coupling::exchange::{ExchangeParams, MirrorPlane};
use crate::dem::deposit::Deposit;
use crate::dem::{ContactLaw, DemConfig, DemSystem, Wall, WallMotion};
use crate::domain::Domain;
use crate::scenario::fill::{
    fixed_base, fluid_at_pressure, hydrostatic, lattice_points, porosity_of,
};
use crate::sph::{PressureForm, SphParams, Tait};
use crate::step::{CoupledConfig, CouplingError, GrainMotion, Simulation};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// How to saturate a deposit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Saturation {
    /// The fluid (the paper's: h 5 mm, dp 4 mm, mu 0.6 Pa s, c_s 500 m/s, 30 g).
    pub sph: SphParams,
    /// Free water above the highest grain (m) (NOTES: 10 mm).
    pub free_water: f64,
    /// Contact law of the coupled run (Table 1).
    pub law: ContactLaw,
    /// DEM step (s) and sub-steps per SPH step.
    pub dt_dem: f64,
    pub substeps: u32,
    /// DEM steps of the buoyant re-settling, and its local damping.
    pub resettle_steps: u64,
    pub resettle_damping: f64,
}

impl Saturation {
    /// The paper's fluid at 30 g; DEM step 6e-7 s (the paper's), two sub-steps per SPH step
    /// (the porous CFL limit `0.25 h sqrt(n) / c_s` is 1.6e-6 s at n = 0.43).
    pub fn paper() -> Saturation {
        Saturation {
            sph: SphParams::paper(),
            free_water: 0.010,
            law: ContactLaw::table1(),
            dt_dem: 6e-7,
            substeps: 2,
            resettle_steps: 20_000,
            resettle_damping: 0.3,
        }
    }

    /// The coupled system over `deposit` (grains `motion`), and the height of the free surface.
    pub fn build(
        &self,
        deposit: &Deposit,
        motion: GrainMotion,
    ) -> Result<(Simulation, f64), CouplingError> {
        let g = self.sph.gravity;
        let dp = self.sph.dp;
        let height = deposit.report.height;
        let surface = ((height + self.free_water) / dp).ceil() * dp;
        let lo = deposit.domain.lo();
        let hi = deposit.domain.hi();
        let domain = Domain::new(
            lo,
            DVec3::new(hi.x, hi.y, hi.z.max(surface + 4.0 * self.sph.h)),
            deposit.domain.periodic(),
        )
        .map_err(|e| CouplingError::Dem(e.into()))?;
        let rho_s = deposit.spec.density;
        let mut config = DemConfig::new(domain, self.dt_dem);
        config.law = self.law;
        config.gravity = g * (1.0 - self.sph.rho0 / rho_s);
        config.local_damping = self.resettle_damping;
        let base = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed)?;
        let mut dem = DemSystem::from_state(
            config,
            deposit.library.clone(),
            deposit.state.clone(),
            vec![base],
        )?;
        dem.restore_contacts(&deposit.contacts)?;
        dem.steps(self.resettle_steps);
        dem.state_mut()
            .velocity
            .iter_mut()
            .for_each(|v| *v = DVec3::ZERO);
        dem.state_mut()
            .angular_velocity
            .iter_mut()
            .for_each(|v| *v = DVec3::ZERO);
        dem.set_local_damping(0.0)?;
        dem.set_gravity(g)?;
        let params = SphParams {
            form: PressureForm::Volume,
            ..self.sph
        };
        let mirrors = vec![MirrorPlane {
            point: DVec3::ZERO,
            normal: DVec3::Z,
        }];
        let exchange = ExchangeParams::default();
        let points = lattice_points(&domain, dp, 0.0, surface);
        let porosity = porosity_of(&domain, &params, &dem, &points, exchange, &mirrors)?;
        let eos = Tait::new(params.rho0, params.c_s);
        let fluid = fluid_at_pressure(
            points,
            porosity,
            dp,
            &eos,
            hydrostatic(params.rho0, g, surface),
        )?;
        let walls = fixed_base(&domain, &params)?;
        let coupled = CoupledConfig {
            substeps: self.substeps,
            grains: motion,
            exchange,
            ..CoupledConfig::default()
        };
        let sim = Simulation::new(params, fluid, walls, dem, coupled, mirrors)?;
        Ok((sim, surface))
    }
}

/// `deposit` repeated `nx` x `ny` times across its periodic sides (a settled periodic deposit
/// tiles into a settled one; contact history starts afresh, which the buoyant re-settling of
/// [`Saturation::build`] rebuilds). [`Deposit::tiled_contacts`] would carry the history over;
/// it is not used here because with it the tiled fixture moved more when released under its
/// fluid after the same re-settling (grain speeds 3.7e-3 against 2e-4 m/s 0.4 ms after release,
/// 2 x 2 tiles, 20,000 re-settling steps; issue 5 notes).
pub fn tiled(deposit: &Deposit, nx: usize, ny: usize) -> Result<Deposit, crate::dem::DemError> {
    let (domain, state) = deposit.tiled(nx, ny)?;
    let mut spec = deposit.spec.clone();
    spec.side = [domain.lengths().x, domain.lengths().y];
    spec.grains = state.len();
    Ok(Deposit {
        spec,
        domain,
        library: deposit.library.clone(),
        state,
        report: deposit.report,
        contacts: Default::default(),
    })
}

//! The run's stability guard, checked at every record: a run that goes wrong stops with a
//! diagnosis (what, where, by how much) and keeps its histories, instead of writing garbage or
//! dying later with a symptom (a fluid particle through a wall).
//!
//! - the DEM step against the critical step of the present contacts (grains that come into
//!   contact after liquefaction have more contacts and a shorter critical step: a run at 0.975
//!   of the settled deposit's critical step blew up once the shaking had stopped);
//! - no grain faster than `speed_limit`: twice the free-fall speed over the box's height plus
//!   the base's peak velocity, which no physical motion here exceeds;
//! - every fluid particle's intrinsic density within `density_tolerance` (2 %) of the
//!   reference: at c_s = 500 m/s 1 % is 2.6 MPa of Tait pressure, two hundred times the
//!   effective stress at the base of the paper's column;
//! - every pressure, position and velocity finite;
//! - no fluid particle faster than `c_s / 10` (Eq. 13);
//! - no contact's normal spring compressed by more than `overlap_limit` (5 %) of the smaller
//!   grain's equivalent diameter: Table 1's stiffness holds a grain's buoyant weight at about
//!   1e-6 of it, so such an overlap means the grains went through each other.

use crate::step::Simulation;

/// Bounds of the guard.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Guard {
    /// Largest grain speed (m/s).
    pub speed_limit: f64,
    /// Largest relative deviation of a fluid particle's intrinsic density from `rho_0`.
    pub density_tolerance: f64,
    /// Largest compression of a contact's normal spring over the smaller grain's
    /// equivalent diameter.
    pub overlap_limit: f64,
}

impl Guard {
    /// The bounds for `sim` shaken at a peak base velocity `v_base` (m/s).
    pub fn for_run(sim: &Simulation, v_base: f64) -> Guard {
        let height = sim.dem().config().domain.lengths().z;
        let g = sim.gravity().length();
        Guard {
            speed_limit: 2.0 * ((2.0 * g * height).sqrt() + v_base),
            density_tolerance: 0.02,
            overlap_limit: 0.05,
        }
    }

    /// The first violation in `sim`, described, or `None`.
    pub fn check(&self, sim: &mut Simulation) -> Option<String> {
        if let Err(e) = sim.check_time_step() {
            return Some(format!(
                "DEM step no longer stable for the present contacts: {e}"
            ));
        }
        // Overlaps first: grains through each other are the cause of the speeds that follow.
        let vol = sim.grain_volumes();
        let d = |a: usize| (6.0 * vol[a] / std::f64::consts::PI).cbrt();
        if let Some(c) = sim
            .dem()
            .contacts()
            .find(|c| c.depth > self.overlap_limit * d(c.a).min(d(c.b)))
        {
            let st = sim.dem().state();
            return Some(format!(
                "grains id {} and {} overlap by {:.3e} m, above the bound {} x the smaller \
                 grain's equivalent diameter ({:.3e} m): they went through each other",
                st.id[c.a],
                st.id[c.b],
                c.depth,
                self.overlap_limit,
                d(c.a).min(d(c.b))
            ));
        }
        let st = sim.dem().state();
        for (k, (x, v)) in st.position.iter().zip(&st.velocity).enumerate() {
            if !(x.is_finite() && v.is_finite()) || v.length() > self.speed_limit {
                return Some(format!(
                    "grain id {} at {:?} m moves at {:.3e} m/s, above the bound {:.3e} m/s (twice \
                     the free fall over the box and the base's peak velocity)",
                    st.id[k],
                    x.to_array(),
                    v.length(),
                    self.speed_limit
                ));
            }
        }
        let f = sim.fluid();
        let rho0 = sim.solver().params().rho0;
        for i in 0..f.len() {
            let dev = f.density[i] / rho0 - 1.0;
            if !(f.pressure[i].is_finite() && dev.abs() <= self.density_tolerance) {
                return Some(format!(
                    "fluid particle id {} at {:?} m: density {:.6e} kg/m^3 ({:+.2} % of rho_0, \
                     bound {} %), pressure {:.3e} Pa",
                    f.id[i],
                    f.position[i].to_array(),
                    f.density[i],
                    100.0 * dev,
                    100.0 * self.density_tolerance,
                    f.pressure[i]
                ));
            }
        }
        // Eq. 13: the density error is about Mach^2; the paper keeps the Mach number at most
        // 0.1.
        if let Err(e) = sim.solver().check_mach(f) {
            return Some(format!("Eq. 13's Mach limit: {e}"));
        }
        None
    }
}

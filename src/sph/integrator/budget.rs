//! The fluid's force budget at the last evaluation of its rates: which force comes from where,
//! so that what the walls carry and what the fluid's pair forces sum to can be read and
//! tested. A diagnostic at output cadence, not part of the step: it allocates one vector.

use super::Solver;
use crate::sph::forces::{PressureForm, pair_acceleration};
use crate::sph::state::FluidState;
use glam::DVec3;
use rayon::prelude::*;

/// The forces on the whole fluid (N) at the last evaluation, by origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FluidForces {
    /// The pair forces between fluid particles (pressure, tensile, viscous terms), summed:
    /// zero to round-off, since they cancel pair by pair.
    pub internal: DVec3,
    /// The pair forces of the walls' dummies on the fluid: the walls' push, of which each wall
    /// carries the opposite.
    pub walls: DVec3,
    /// The background's exact gradient `sum_i -V_i grad P_b` (`background` module doc): the
    /// push of the hydrostatic pressure on the fluid, which in the continuum the base exerts.
    pub background: DVec3,
    /// `sum_i m_i g`.
    pub gravity: DVec3,
    /// `sum_i f_i` of the external forces (the grains' reaction, Eq. 26).
    pub external: DVec3,
}

impl FluidForces {
    /// What the container exerts on the fluid (N): its walls' dummies and the background
    /// pressure's gradient. The base carries the opposite.
    pub fn container(&self) -> DVec3 {
        self.walls + self.background
    }

    /// The sum of every force on the fluid (N): its rate of momentum.
    pub fn total(&self) -> DVec3 {
        self.internal + self.walls + self.background + self.gravity + self.external
    }
}

impl Solver {
    /// The budget of the rates of the last step's end (or of the last evaluation, if a step
    /// failed): the same points, correction factors and neighbours the accelerations were
    /// summed from, one neighbour at a time.
    pub fn fluid_forces(&self, state: &FluidState) -> FluidForces {
        let nf = state.len();
        if self.points.len() < nf || !state.rates_valid {
            return FluidForces::default();
        }
        let c = &self.constants;
        let per: Vec<[DVec3; 3]> = (0..nf)
            .into_par_iter()
            .map(|i| {
                let pi = &self.points[i];
                let (mut inner, mut wall) = (DVec3::ZERO, DVec3::ZERO);
                for nb in self.list.of(i) {
                    let j = nb.j as usize;
                    let pj = &self.points[j];
                    let r = pi.x - (pj.x + self.shifts.get(nb.image));
                    let a = pair_acceleration(pi, pj, r, j < nf, &self.kernel, c);
                    if j < nf {
                        inner += a;
                    } else {
                        wall += a;
                    }
                }
                let m = state.mass[i];
                let b = match c.form {
                    PressureForm::Volume => {
                        c.background.gradient(c.rho0, c.gravity, pi.x.z) * -pi.inv_rs
                    }
                    PressureForm::Paper => DVec3::ZERO,
                };
                [m * inner, m * wall, m * b]
            })
            .collect();
        let mut out = FluidForces::default();
        for (i, [inner, wall, b]) in per.into_iter().enumerate() {
            out.internal += inner;
            out.walls += wall;
            out.background += b;
            out.gravity += state.mass[i] * c.gravity;
            out.external += state.external_force[i];
        }
        out
    }
}

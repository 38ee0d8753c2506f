//! The fluid-grain exchange of one SPH step: porosity (Eq. 10), fluid velocity and porosity at
//! the grains (Eqs. 20-21), the interaction force (Eqs. 19, 22-25) and its reaction on the
//! fluid (Eq. 26 in the corrected form of NOTES).
//!
//! Three gather passes, each parallel over its own index and summing its neighbours in the
//! cell grid's fixed order, so the bits do not depend on the thread count (no atomics). Pass 1
//! is [`Exchange::porosity_field`], passes 2 and 3 [`Exchange::interaction`]: the coupled loop
//! runs pass 1 after the grains' sub-steps, so that the fluid's pressure sees the grains at the
//! time level it is evaluated at (`crate::step` module doc):
//! 1. fluid over grains (and ghost grains): `n_i = 1 - sum_a W(r_ai, h) V_a`, Eq. 10, and its
//!    spatial gradient `grad n_i = -sum_a V_a grad W(r_ai, h)` at fixed grains, which the
//!    fluid's continuity needs to follow a particle through the porosity field (the
//!    `sph::integrator` module doc says why);
//! 2. grain over fluid: `S_a = sum_j V_j W(r_aj, h)`, `u_a = sum_j V_j W u_j / S_a` (Eq. 20),
//!    `n_a = sum_j V_j W n_j / S_a` (Eq. 21), then the drag and `F_a = F_D / n_a - V_a rho_f g`
//!    (Eq. 25);
//! 3. fluid over grains: `f_i = - sum_a V_i W(r_ai, h) / S_a F_a` (Eq. 26 corrected), so that
//!    `sum_i f_i = - sum_a F_a` to round-off.
//!
//! Choices NOTES asks to be stated:
//! - a fluid particle stands for the volume `V_j = m_j / rs_j` wherever the paper writes
//!   `m_j / rho_j` (its share of mixture space, about `dp^3`);
//! - the walls' dummy particles take no part in Eqs. 20, 21 and 26: the grains exchange momentum
//!   with fluid particles only, and none leaks into a wall. The dummies' porosity is the Shepard
//!   continuation of the fluid's ([`crate::sph::WallSet`]) and their mass `n_w rho_w dp^3`;
//! - ghost grains: each grain closer than `2h` to a mirror plane (the base wall) is mirrored
//!   across it, for Eq. 10 only, as the dummies mirror the fluid; without them the first
//!   particle row sees no solid below the wall and its porosity comes out about 0.57 instead of
//!   0.43 (NOTES). Ghosts carry no force;
//! - porosity is floored at [`ExchangeParams::porosity_floor`] (a grain cluster denser than the
//!   kernel can resolve would drive Eq. 10 to zero or below); floored particles are counted in
//!   [`ExchangeStats::floored`];
//! - a grain with no fluid particle in its support (above the free surface) feels no fluid force
//!   and gives none;
//! - the buoyancy of Eq. 25 and its reaction take Eq. 26's weights ([`Buoyancy::Spread`],
//!   the default) or Eq. 10's ([`Buoyancy::Porosity`]: the fluid receives exactly
//!   `(1 - n_i) rho_f g V_i`, ghosts included, and each grain the sum of what it gives),
//!   which the saturated deposit uses.
//!
//! Units: SI. Periodic images come from [`Domain`] through the cell grid.

use super::drag::{DragInput, DragLaw};
pub use super::exchange_params::{
    Buoyancy, ExchangeError, ExchangeParams, FluidMaterial, MirrorPlane,
};
use crate::domain::{Domain, Image};
use crate::neighbor::CellGrid;
use crate::sph::{FluidState, Wendland};
use glam::DVec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// What the exchange reads of the grains (one entry per grain in each slice).
#[derive(Debug, Clone, Copy)]
pub struct GrainsView<'a> {
    /// Centroids (m); may lie outside the box along periodic axes (wrapped here).
    pub position: &'a [DVec3],
    /// Velocities (m/s).
    pub velocity: &'a [DVec3],
    /// Volumes `V_a` (m^3).
    pub volume: &'a [f64],
    /// Volume-equivalent diameters `d_a` (m).
    pub diameter: &'a [f64],
    /// Masses (kg), for the grains' drag relaxation time.
    pub mass: &'a [f64],
}

/// The exchange's results at one grain.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct GrainCoupling {
    /// Fluid velocity at the grain, Eq. 20 (m/s).
    pub fluid_velocity: DVec3,
    /// Porosity at the grain, Eq. 21.
    pub porosity: f64,
    /// `S_a = sum_j V_j W(r_aj, h)`: the fluid's share of the kernel (about 1 inside the fluid).
    pub shepard: f64,
    /// Total interaction force, Eq. 25 (N).
    pub force: DVec3,
    /// Its drag part `F_D / n_a` (N), the quantity the paper normalises by the buoyant weight.
    pub drag: DVec3,
    /// Drag coefficient `K` (N s/m): `F_D / n_a = K (u_fluid - u_grain)`.
    pub coefficient: f64,
}

/// Summary of one exchange.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExchangeStats {
    /// Fluid particles whose Eq. 10 porosity fell below the floor.
    pub floored: usize,
    /// Smallest fluid porosity (after the floor).
    pub min_porosity: f64,
    /// Grains with no fluid in their support.
    pub dry_grains: usize,
    /// Shortest drag relaxation time of a grain, `m_a / K_a` (s), and its index.
    pub grain_relaxation: (f64, usize),
    /// Shortest drag relaxation time of the fluid around a grain,
    /// `n_a rho_f V_a / ((1 - n_a) K_a)` (s), and the grain's index.
    pub fluid_relaxation: (f64, usize),
}

/// Parameters and scratch buffers of the exchange (reused, so a step allocates nothing once
/// warm). State belongs to the caller.
#[derive(Debug)]
pub struct Exchange {
    params: ExchangeParams,
    material: FluidMaterial,
    kernel: Wendland,
    domain: Domain,
    mirrors: Vec<MirrorPlane>,
    shifts: [DVec3; 27],
    grain_grid: CellGrid,
    fluid_grid: CellGrid,
    /// Wrapped grain centroids, then ghosts, and the grain each ghost mirrors.
    gx: Vec<DVec3>,
    gvol: Vec<f64>,
    ghost_of: Vec<usize>,
    /// Each ghost's Shepard sum over the fluid, and their sum per grain
    /// ([`Buoyancy::Porosity`]).
    ghost_shepard: Vec<f64>,
    ghost_extra: Vec<f64>,
    n_real: usize,
    /// Wrapped fluid positions and volumes `m / rs`.
    fx: Vec<DVec3>,
    fvol: Vec<f64>,
    grains: Vec<GrainCoupling>,
}

impl Exchange {
    /// An exchange in `domain` for a fluid of `material`, with grains mirrored across `mirrors`.
    pub fn new(
        domain: &Domain,
        material: FluidMaterial,
        params: ExchangeParams,
        mirrors: Vec<MirrorPlane>,
    ) -> Result<Exchange, ExchangeError> {
        let bad = |key, value, allowed| ExchangeError::BadParameter {
            key,
            value,
            allowed,
        };
        if !(params.porosity_floor > 0.0 && params.porosity_floor < 1.0) {
            return Err(bad(
                "porosity_floor",
                params.porosity_floor,
                "must lie in (0, 1): porosity divides the fluid's density",
            ));
        }
        for (key, v) in [
            ("h", material.h),
            ("fluid density", material.density),
            ("viscosity", material.viscosity),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(key, v, "must be a positive finite number"));
            }
        }
        if !material.gravity.is_finite() {
            return Err(bad(
                "gravity",
                material.gravity.max_element(),
                "must be finite",
            ));
        }
        for m in &mirrors {
            if !(m.point.is_finite() && (m.normal.length() - 1.0).abs() < 1e-12) {
                return Err(bad(
                    "mirror normal length",
                    m.normal.length(),
                    "a mirror plane needs a finite point and a unit normal",
                ));
            }
        }
        let kernel = Wendland::new(material.h);
        let mut shifts = [DVec3::ZERO; 27];
        for (c, s) in shifts.iter_mut().enumerate() {
            *s = domain.image_shift(Image(c as u8));
        }
        Ok(Exchange {
            params,
            material,
            // Grains are dense (about 500 per fluid particle's support): small cells and a wide
            // stencil visit 3.4 times fewer candidates; fluid particles are sparser.
            grain_grid: CellGrid::subdivided(domain, kernel.support(), 3)?,
            fluid_grid: CellGrid::subdivided(domain, kernel.support(), 2)?,
            kernel,
            domain: *domain,
            mirrors,
            shifts,
            gx: Vec::new(),
            gvol: Vec::new(),
            ghost_of: Vec::new(),
            ghost_shepard: Vec::new(),
            ghost_extra: Vec::new(),
            n_real: 0,
            fx: Vec::new(),
            fvol: Vec::new(),
            grains: Vec::new(),
        })
    }

    /// The options.
    pub fn params(&self) -> &ExchangeParams {
        &self.params
    }

    /// The fluid constants.
    pub fn material(&self) -> &FluidMaterial {
        &self.material
    }

    /// Sets the gravity of Eq. 25's buoyancy (m/s^2), with the DEM's and the SPH's
    /// (`step::Simulation::set_gravity`).
    pub fn set_gravity(&mut self, gravity: DVec3) -> Result<(), ExchangeError> {
        if !gravity.is_finite() {
            return Err(ExchangeError::BadParameter {
                key: "gravity",
                value: gravity.max_element(),
                allowed: "must be finite",
            });
        }
        self.material.gravity = gravity;
        Ok(())
    }

    /// Per-grain results of the last [`Exchange::exchange`].
    pub fn grains(&self) -> &[GrainCoupling] {
        &self.grains
    }

    /// Bins the grains and their ghosts.
    fn bin_grains(&mut self, grains: &GrainsView<'_>) -> Result<(), ExchangeError> {
        let n = grains.position.len();
        for (field, got) in [
            ("velocity", grains.velocity.len()),
            ("volume", grains.volume.len()),
            ("diameter", grains.diameter.len()),
            ("mass", grains.mass.len()),
        ] {
            if got != n {
                return Err(ExchangeError::LengthMismatch {
                    field,
                    expected: n,
                    got,
                });
            }
        }
        self.gx.clear();
        self.gvol.clear();
        self.ghost_of.clear();
        let domain = self.domain;
        self.gx
            .extend(grains.position.iter().map(|x| domain.wrap(*x).0));
        self.gvol.extend_from_slice(grains.volume);
        self.n_real = n;
        let reach = self.kernel.support();
        for m in &self.mirrors {
            for a in 0..n {
                let d = (self.gx[a] - m.point).dot(m.normal);
                if d >= 0.0 && d < reach {
                    let ghost = domain.wrap(self.gx[a] - 2.0 * d * m.normal).0;
                    self.gx.push(ghost);
                    self.gvol.push(grains.volume[a]);
                    self.ghost_of.push(a);
                }
            }
        }
        self.grain_grid.bin(&self.gx);
        Ok(())
    }

    /// Eq. 10 at `points` (wrapped here), with ghosts, floored; returns how many were floored.
    /// Usable on its own, e.g. to give each fluid particle its initial mass.
    pub fn porosity_at(
        &mut self,
        points: &[DVec3],
        grains: &GrainsView<'_>,
        out: &mut [f64],
    ) -> Result<usize, ExchangeError> {
        if out.len() != points.len() {
            return Err(ExchangeError::LengthMismatch {
                field: "porosity output",
                expected: points.len(),
                got: out.len(),
            });
        }
        self.bin_grains(grains)?;
        Ok(self.porosity_pass(points, out))
    }

    /// Eq. 10 at `x` (wrapped here) and its spatial gradient `-sum_a V_a grad W(x - x_a)`
    /// (1/m) at fixed grains, both floored: a floored porosity has no gradient. The flag says
    /// whether the floor applied.
    fn porosity_and_gradient(&self, x: DVec3) -> (f64, DVec3, bool) {
        let x = self.domain.wrap(x).0;
        let mut solid = 0.0;
        let mut grad = DVec3::ZERO;
        let (gx, gvol, shifts) = (&self.gx, &self.gvol, &self.shifts);
        self.grain_grid.for_each_candidate(x, |a, image| {
            let a = a as usize;
            let r = x - (gx[a] + shifts[image.0 as usize]);
            let (w, f) = self.kernel.w_and_f(r.length_squared());
            solid += w * gvol[a];
            grad -= (f * gvol[a]) * r;
        });
        let n = 1.0 - solid;
        if n < self.params.porosity_floor {
            (self.params.porosity_floor, DVec3::ZERO, true)
        } else {
            (n, grad, false)
        }
    }

    fn porosity_pass(&self, points: &[DVec3], out: &mut [f64]) -> usize {
        out.par_iter_mut()
            .zip(points)
            .map(|(n, x)| {
                let (v, _, floored) = self.porosity_and_gradient(*x);
                *n = v;
                usize::from(floored)
            })
            .sum()
    }

    /// As [`Exchange::porosity_pass`], with the gradient into `grad`.
    fn porosity_gradient_pass(
        &self,
        points: &[DVec3],
        out: &mut [f64],
        grad: &mut [DVec3],
    ) -> usize {
        out.par_iter_mut()
            .zip(grad.par_iter_mut())
            .zip(points)
            .map(|((n, g), x)| {
                let (v, gv, floored) = self.porosity_and_gradient(*x);
                *n = v;
                *g = gv;
                usize::from(floored)
            })
            .sum()
    }

    /// One exchange at the present state: [`Exchange::porosity_field`] then
    /// [`Exchange::interaction`].
    pub fn exchange(
        &mut self,
        fluid: &mut FluidState,
        grains: &GrainsView<'_>,
    ) -> Result<ExchangeStats, ExchangeError> {
        let floored = self.porosity_field(fluid, grains)?;
        self.interaction(fluid, grains, floored)
    }

    /// Pass 1 at the present state: writes `fluid.porosity` (Eq. 10) and, with two-way
    /// coupling, `fluid.porosity_gradient`; returns how many particles were floored.
    /// Two-way: a porosity field with its gradient (the fluid's continuity follows the particles
    /// through it, `sph::integrator` module doc). One-way: pure fluid, carried.
    pub fn porosity_field(
        &mut self,
        fluid: &mut FluidState,
        grains: &GrainsView<'_>,
    ) -> Result<usize, ExchangeError> {
        self.bin_grains(grains)?;
        let mut porosity = std::mem::take(&mut fluid.porosity);
        let mut gradient = std::mem::take(&mut fluid.porosity_gradient);
        porosity.resize(fluid.position.len(), 1.0);
        let floored = if self.params.two_way {
            gradient.resize(fluid.position.len(), DVec3::ZERO);
            self.porosity_gradient_pass(&fluid.position, &mut porosity, &mut gradient)
        } else {
            porosity.iter_mut().for_each(|n| *n = 1.0);
            gradient.clear();
            0
        };
        fluid.porosity = porosity;
        fluid.porosity_gradient = gradient;
        Ok(floored)
    }

    /// Passes 2 and 3 at the present state, with the fluid's porosity as it stands (from
    /// [`Exchange::porosity_field`], possibly carried along its gradient since): the per-grain
    /// results read by [`Exchange::grains`] (Eqs. 20-21, 25) and `fluid.external_force`
    /// (Eq. 26 corrected; zero with one-way coupling). `floored` (pass 1's count) goes into the
    /// statistics.
    pub fn interaction(
        &mut self,
        fluid: &mut FluidState,
        grains: &GrainsView<'_>,
        floored: usize,
    ) -> Result<ExchangeStats, ExchangeError> {
        self.bin_grains(grains)?;
        if fluid.porosity.len() != fluid.position.len() {
            return Err(ExchangeError::LengthMismatch {
                field: "fluid porosity (run the porosity pass first)",
                expected: fluid.position.len(),
                got: fluid.porosity.len(),
            });
        }
        self.at_grains(fluid, grains);
        self.reaction(fluid);
        Ok(self.stats(grains, floored, &fluid.porosity))
    }

    /// Pass 2: fluid velocity and porosity at each grain (Eqs. 20-21), its drag and
    /// interaction force (Eqs. 19, 22-25), into `self.grains`; also the fluid's wrapped
    /// positions and volumes `m / rs`, binned, which pass 3 reuses.
    fn at_grains(&mut self, fluid: &FluidState, grains: &GrainsView<'_>) {
        let domain = self.domain;
        self.fx.clear();
        self.fx
            .extend(fluid.position.iter().map(|x| domain.wrap(*x).0));
        self.fvol.clear();
        self.fvol.extend(
            fluid
                .mass
                .iter()
                .zip(&fluid.superficial_density)
                .map(|(m, rs)| m / rs),
        );
        self.fluid_grid.bin(&self.fx);
        let n = self.n_real;
        self.grains.resize(n, GrainCoupling::default());
        let (grid, fx, fvol, shifts, kernel) = (
            &self.fluid_grid,
            &self.fx,
            &self.fvol,
            &self.shifts,
            &self.kernel,
        );
        let porosity_buoyancy = self.params.buoyancy == Buoyancy::Porosity;
        self.ghost_shepard.clear();
        if porosity_buoyancy {
            let shepard = |x: DVec3| {
                let mut s = 0.0;
                grid.for_each_candidate(x, |j, image| {
                    let j = j as usize;
                    let r2 = (x - (fx[j] + shifts[image.0 as usize])).length_squared();
                    s += kernel.w_and_f(r2).0 * fvol[j];
                });
                s
            };
            self.gx[n..]
                .par_iter()
                .map(|&x| shepard(x))
                .collect_into_vec(&mut self.ghost_shepard);
        }
        // Each grain's ghosts' Shepard sums, summed in ghost order (ghosts of one grain lie
        // against different mirrors).
        self.ghost_extra.clear();
        self.ghost_extra.resize(n, 0.0);
        for (&a, &sg) in self.ghost_of.iter().zip(&self.ghost_shepard) {
            self.ghost_extra[a] += sg;
        }
        let ghost_extra = &self.ghost_extra;
        let gx = &self.gx;
        let mat = self.material;
        let law = self.params.drag;
        let fluid_v = &fluid.velocity;
        let fluid_n = &fluid.porosity;
        self.grains.par_iter_mut().enumerate().for_each(|(a, out)| {
            let x = gx[a];
            let (mut s, mut su, mut sn) = (0.0, DVec3::ZERO, 0.0);
            grid.for_each_candidate(x, |j, image| {
                let j = j as usize;
                let r2 = (x - (fx[j] + shifts[image.0 as usize])).length_squared();
                let w = kernel.w_and_f(r2).0 * fvol[j];
                s += w;
                su += w * fluid_v[j];
                sn += w * fluid_n[j];
            });
            *out = if s > 0.0 {
                let input = DragInput {
                    porosity: sn / s,
                    slip: su / s - grains.velocity[a],
                    diameter: grains.diameter[a],
                    fluid_density: mat.density,
                    viscosity: mat.viscosity,
                };
                let vol = grains.volume[a];
                let drag = law.drag(&input, vol) / input.porosity;
                // The submerged share of the buoyancy (`Buoyancy`): 1, or the Shepard sums of
                // the grain and of its ghosts.
                let submerged = if porosity_buoyancy {
                    s + ghost_extra[a]
                } else {
                    1.0
                };
                GrainCoupling {
                    fluid_velocity: su / s,
                    porosity: input.porosity,
                    shepard: s,
                    force: drag - submerged * vol * mat.density * mat.gravity,
                    drag,
                    coefficient: law.coefficient(&input, vol),
                }
            } else {
                GrainCoupling {
                    porosity: 1.0,
                    ..GrainCoupling::default()
                }
            };
        });
    }

    /// Pass 3: the reaction on the fluid (Eq. 26 corrected) into `fluid.external_force`, zero
    /// with one-way coupling; from pass 2's per-grain forces and Shepard sums.
    fn reaction(&self, fluid: &mut FluidState) {
        let two_way = self.params.two_way;
        let n = self.n_real;
        let (fx, fvol, shifts, kernel, gx, gvol) = (
            &self.fx,
            &self.fvol,
            &self.shifts,
            &self.kernel,
            &self.gx,
            &self.gvol,
        );
        let porosity_buoyancy = self.params.buoyancy == Buoyancy::Porosity;
        let (rho_f, g) = (self.material.density, self.material.gravity);
        let (ggrid, gres) = (&self.grain_grid, &self.grains);
        fluid
            .external_force
            .resize(fluid.position.len(), DVec3::ZERO);
        fluid
            .external_force
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, f)| {
                let mut sum = DVec3::ZERO;
                let mut solid = 0.0;
                if two_way {
                    let x = fx[i];
                    ggrid.for_each_candidate(x, |a, image| {
                        let a = a as usize;
                        let wet = a < n && gres[a].shepard > 0.0;
                        if !(wet || porosity_buoyancy) {
                            // Eq. 26's weights: ghosts and dry grains give nothing.
                            return;
                        }
                        let r2 = (x - (gx[a] + shifts[image.0 as usize])).length_squared();
                        let w = kernel.w_and_f(r2).0;
                        if w == 0.0 {
                            return;
                        }
                        if porosity_buoyancy {
                            // Ghosts included: Eq. 10's sum.
                            solid += w * gvol[a];
                            if wet {
                                sum += (w / gres[a].shepard) * gres[a].drag;
                            }
                        } else {
                            sum += (w / gres[a].shepard) * gres[a].force;
                        }
                    });
                }
                *f = -fvol[i] * sum + (fvol[i] * solid * rho_f) * g;
            });
    }

    fn stats(&self, grains: &GrainsView<'_>, floored: usize, porosity: &[f64]) -> ExchangeStats {
        let mut st = ExchangeStats {
            floored,
            min_porosity: porosity.iter().copied().fold(1.0, f64::min),
            dry_grains: 0,
            grain_relaxation: (f64::INFINITY, 0),
            fluid_relaxation: (f64::INFINITY, 0),
        };
        for (a, g) in self.grains.iter().enumerate() {
            if g.shepard == 0.0 {
                st.dry_grains += 1;
                continue;
            }
            if g.coefficient > 0.0 {
                let ts = grains.mass[a] / g.coefficient;
                if ts < st.grain_relaxation.0 {
                    st.grain_relaxation = (ts, a);
                }
                let solid = 1.0 - g.porosity;
                if solid > 0.0 {
                    let tf = g.porosity * self.material.density * grains.volume[a]
                        / (solid * g.coefficient);
                    if tf < st.fluid_relaxation.0 {
                        st.fluid_relaxation = (tf, a);
                    }
                }
            }
        }
        st
    }
}

#[cfg(test)]
#[path = "exchange_tests.rs"]
mod tests;

//! The exchange's three passes over its pair list (module doc of [`super`]): Eq. 10 and its
//! gradient at the fluid (pass 1), the kernel weights and Eqs. 20-21 and 25 at the grains
//! (pass 2), the reaction of Eq. 26 on the fluid (pass 3), each a gather in the list's
//! canonical order.

use super::{Buoyancy, Exchange, GrainCoupling, GrainPressure, GrainsView};
use crate::coupling::drag::{DragInput, DragLaw};
use crate::sph::FluidState;
use glam::DVec3;
use rayon::prelude::*;

impl Exchange {
    /// Eq. 10 at fluid point `i` of the list, at `x` (wrapped), and its spatial gradient
    /// `-sum_a V_a grad W(x - x_a)` (1/m) at fixed grains, both floored: a floored porosity
    /// has no gradient. The flag says whether the floor applied.
    pub(super) fn porosity_and_gradient(&self, i: usize, x: DVec3) -> (f64, DVec3, bool) {
        let mut solid = 0.0;
        let mut grad = DVec3::ZERO;
        let p = &self.pairs;
        for &a in &p.slot[p.f_start[i] as usize..p.f_start[i + 1] as usize] {
            let a = a as usize;
            let r = self.near.of(x - self.gx[a]);
            let (w, f) = self.kernel.w_and_f(r.length_squared());
            solid += w * self.gvol[a];
            grad -= (f * self.gvol[a]) * r;
        }
        let n = 1.0 - solid;
        if n < self.params.porosity_floor {
            (self.params.porosity_floor, DVec3::ZERO, true)
        } else {
            (n, grad, false)
        }
    }

    /// Eq. 10 at the list's fluid points `points` (wrapped) into `out`, and with `grad` its
    /// gradient; returns how many were floored.
    pub(super) fn porosity_pass(&self, points: &[DVec3], out: &mut [f64]) -> usize {
        out.par_iter_mut()
            .zip(points)
            .enumerate()
            .map(|(i, (n, x))| {
                let (v, _, floored) = self.porosity_and_gradient(i, *x);
                *n = v;
                usize::from(floored)
            })
            .sum()
    }

    /// As [`Exchange::porosity_pass`], with the gradient into `grad`.
    pub(super) fn porosity_gradient_pass(
        &self,
        points: &[DVec3],
        out: &mut [f64],
        grad: &mut [DVec3],
    ) -> usize {
        out.par_iter_mut()
            .zip(grad.par_iter_mut())
            .zip(points)
            .enumerate()
            .map(|(i, ((n, g), x))| {
                let (v, gv, floored) = self.porosity_and_gradient(i, *x);
                *n = v;
                *g = gv;
                usize::from(floored)
            })
            .sum()
    }

    /// The fluid's wrapped positions into `fx` and its volumes `m / rs` into `fvol`.
    pub(super) fn wrap_fluid(&mut self, fluid: &FluidState) {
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
    }

    /// Pass 2: the listed pairs' kernel weights at the present positions (which pass 3
    /// reuses), then the fluid velocity and porosity at each grain (Eqs. 20-21), its drag and
    /// interaction force (Eqs. 19, 22-25), into `self.grains`.
    pub(super) fn at_grains(&mut self, fluid: &FluidState, grains: &GrainsView<'_>) {
        let n = self.n_real;
        let (p, fx, gx, kernel, near) = (&self.pairs, &self.fx, &self.gx, &self.kernel, &self.near);
        self.weights.resize(p.len(), 0.0);
        self.weights
            .par_iter_mut()
            .with_min_len(1024)
            .enumerate()
            .for_each(|(k, w)| {
                let (i, a) = (p.fluid[k] as usize, p.slot[k] as usize);
                let r = near.of(fx[i] - gx[a]);
                *w = kernel.w_and_f(r.length_squared()).0;
            });
        self.grains.resize(n, GrainCoupling::default());
        if self.params.pressure == GrainPressure::Gradient {
            self.pressure_pass(fluid);
        }
        let (p, gx) = (&self.pairs, &self.gx);
        let (weights, fvol) = (&self.weights, &self.fvol);
        // The Shepard sum of slot `s`, and with it the sums of `u` and `n` (Eq. 20-21).
        let gather = |s: usize, with: bool| {
            let (mut sum, mut su, mut sn) = (0.0, DVec3::ZERO, 0.0);
            for q in p.g_start[s] as usize..p.g_start[s + 1] as usize {
                let j = p.g_fluid[q] as usize;
                let w = weights[p.g_pair[q] as usize] * fvol[j];
                sum += w;
                if with {
                    su += w * fluid.velocity[j];
                    sn += w * fluid.porosity[j];
                }
            }
            (sum, su, sn)
        };
        let porosity_buoyancy = self.params.buoyancy == Buoyancy::Porosity;
        self.ghost_shepard.clear();
        if porosity_buoyancy {
            (n..gx.len())
                .into_par_iter()
                .map(|s| gather(s, false).0)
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
        let mat = self.material;
        let law = self.params.drag;
        let gradient = self.params.pressure == GrainPressure::Gradient;
        let push = &self.push;
        self.grains.par_iter_mut().enumerate().for_each(|(a, out)| {
            let (s, su, sn) = gather(a, true);
            *out = if s > 0.0 {
                let input = DragInput {
                    porosity: sn / s,
                    slip: su / s - grains.velocity[a],
                    diameter: grains.diameter[a],
                    fluid_density: mat.density,
                    viscosity: mat.viscosity,
                };
                let vol = grains.volume[a];
                let (drag, coefficient) = if gradient {
                    (
                        law.drag(&input, vol) + push[a],
                        law.coefficient(&input, vol) * input.porosity,
                    )
                } else {
                    (
                        law.drag(&input, vol) / input.porosity,
                        law.coefficient(&input, vol),
                    )
                };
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
                    coefficient,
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
    /// with one-way coupling; from pass 2's weights, per-grain forces and Shepard sums.
    pub(super) fn reaction(&self, fluid: &mut FluidState) {
        let two_way = self.params.two_way;
        let n = self.n_real;
        let (p, weights, fvol, gvol) = (&self.pairs, &self.weights, &self.fvol, &self.gvol);
        let porosity_buoyancy = self.params.buoyancy == Buoyancy::Porosity;
        let (rho_f, g) = (self.material.density, self.material.gravity);
        let gres = &self.grains;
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
                    let pairs = p.f_start[i] as usize..p.f_start[i + 1] as usize;
                    for (&a, &w) in p.slot[pairs.clone()].iter().zip(&weights[pairs]) {
                        let a = a as usize;
                        let wet = a < n && gres[a].shepard > 0.0;
                        if w == 0.0 || !(wet || porosity_buoyancy) {
                            // Outside the support; or Eq. 26's weights: ghosts and dry grains
                            // give nothing.
                            continue;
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
                    }
                }
                *f = -fvol[i] * sum + (fvol[i] * solid * rho_f) * g;
            });
    }
}

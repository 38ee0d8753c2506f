//! One evaluation of the fluid's rates for the integrator: the points the pair loops read
//! (fluid particles, then the walls' dummies with their Eqs. 14-17 values), the kernel
//! correction's factors, then continuity (at the half step) or the accelerations (at the end
//! of the step), as the `integrator` module doc describes.

use super::{Pass, Solver};
use crate::sph::forces::{
    KernelCorrection, Point, PressureForm, correction_factor, fluid_continuity, fluid_rates,
    moment_traces,
};
use crate::sph::state::FluidState;
use crate::sph::wall::{FluidFields, WallSet};
use glam::DVec3;
use rayon::prelude::*;

impl Solver {
    /// Rates at the present positions, the velocities and superficial densities in `v_pred`,
    /// `rs_pred`, and time `t` (walls moved there): `state.density_rate` for
    /// [`Pass::Continuity`], `state.acceleration` (and the kernel moments' history) for
    /// [`Pass::Forces`]. May wrap `state.position` when it rebuilds the lists.
    pub(super) fn evaluate(
        &mut self,
        state: &mut FluidState,
        walls: &mut WallSet,
        t: f64,
        pass: Pass,
    ) {
        walls.move_to(t);
        self.update_lists(state, walls, t);
        self.fluid_points(state);
        self.dummy_points(state, walls, pass);
        self.correction_factors(state, t);
        if pass == Pass::Continuity {
            self.continuity(state);
        } else {
            self.accelerations(state, t);
        }
    }

    /// The fluid's points at the predicted state (`v_pred`, `rs_pred`, positions in
    /// `points_x`), with their pressures in `p_pred` and body accelerations `g + f/m` (m/s^2)
    /// in `body_acc`, the fields the walls read; correction factors `1` until
    /// [`Solver::correction_factors`].
    fn fluid_points(&mut self, state: &FluidState) {
        let nf = state.len();
        // Fluid points and the fields the walls read.
        let eos = self.eos;
        let g = self.params.gravity;
        let form = self.params.form;
        let field = !state.porosity_gradient.is_empty();
        let (background, rho0) = (self.params.background, self.params.rho0);
        (&mut self.points[..nf], &mut self.p_pred, &mut self.body_acc)
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (pt, p, b))| {
                let rs = self.rs_pred[i];
                let n = state.porosity[i];
                *p = eos.pressure(rs / n);
                *b = g + state.external_force[i] / state.mass[i];
                let v = self.v_pred[i];
                *pt = Point {
                    x: self.points_x[i],
                    v_visc: v,
                    // The superficial flux n u in field mode (`integrator` module doc).
                    v_cont: if field { n * v } else { v },
                    mw: form.mw(state.mass[i], rs),
                    inv_rs: 1.0 / rs,
                    pv: form.pv(*p, rs),
                    hc: 0.5,
                    hcv: 0.5,
                    // `validate` refuses a background with the paper form.
                    pe: form.pv(*p, rs) - background.at(rho0, g, self.points_x[i].z),
                };
            });
    }

    /// The dummies' points: for continuity with carried porosity in the volume form only their
    /// positions, the wall's velocity and volume; otherwise the walls' extrapolation of the
    /// fluid's fields, Eqs. (14)-(17).
    fn dummy_points(&mut self, state: &FluidState, walls: &mut WallSet, pass: Pass) {
        let nf = state.len();
        let eos = self.eos;
        let field = !state.porosity_gradient.is_empty();
        let volume = walls.volume();
        let form = self.params.form;
        if pass == Pass::Continuity && !field && form == PressureForm::Volume {
            // Continuity with carried porosity reads of a dummy only its position, the wall's
            // velocity and its volume `dp^3`: no extrapolation (Eqs. 14-17) is needed. Its
            // pressure and density are not read; NaN would make a mistake loud.
            let walls_ref = &*walls;
            self.points[nf..]
                .par_iter_mut()
                .enumerate()
                .for_each(|(k, pt)| {
                    *pt = Point {
                        x: self.points_x[nf + k],
                        v_visc: DVec3::ZERO,
                        v_cont: walls_ref.wall_velocity(k),
                        mw: volume,
                        inv_rs: f64::NAN,
                        pv: f64::NAN,
                        hc: 0.5,
                        hcv: 0.5,
                        pe: f64::NAN,
                    };
                });
        } else {
            let fields = FluidFields {
                velocity: &self.v_pred,
                pressure: &self.p_pred,
                porosity: &state.porosity,
                superficial_density: &self.rs_pred,
                body_accel: &self.body_acc,
            };
            walls.extrapolate(
                &self.list,
                &self.points_x,
                &self.shifts,
                &fields,
                &self.kernel,
                &eos,
            );
            let walls_ref = &*walls;
            let (background, rho0, g) = (
                self.params.background,
                self.params.rho0,
                self.params.gravity,
            );
            self.points[nf..]
                .par_iter_mut()
                .enumerate()
                .for_each(|(k, pt)| {
                    let d = walls_ref.dummies()[k];
                    let rs = d.porosity * d.density;
                    let x = self.points_x[nf + k];
                    *pt = Point {
                        x,
                        v_visc: d.velocity,
                        // Field mode: the dummy's superficial flux with its Eq. (14) velocity,
                        // the mirror of the fluid's as its pressure is (`integrator` module doc).
                        v_cont: if field {
                            d.porosity * d.velocity
                        } else {
                            walls_ref.wall_velocity(k)
                        },
                        mw: form.mw(rs * volume, rs),
                        inv_rs: 1.0 / rs,
                        pv: form.pv(d.pressure, rs),
                        hc: 0.5,
                        hcv: 0.5,
                        pe: form.pv(d.pressure, rs) - background.at(rho0, g, x.z),
                    };
                });
        }
    }

    /// `state.density_rate` (kg/m^3/s) at the half step: the pair loop's, plus with a porosity
    /// field the particle's passage along it (`integrator` module doc).
    fn continuity(&mut self, state: &mut FluidState) {
        let field = !state.porosity_gradient.is_empty();
        fluid_continuity(
            &self.list,
            &self.points,
            &self.shifts,
            &self.kernel,
            &self.constants,
            &mut state.density_rate,
        );
        if field {
            // The loop returned rs_i sum_j V_j c_ij (n_i u_i - n_j u_j) . grad W; add the
            // particle's passage along the field (`integrator` module doc).
            let (rs_pred, v_pred) = (&self.rs_pred, &self.v_pred);
            state
                .density_rate
                .par_iter_mut()
                .zip(&state.porosity)
                .zip(&state.porosity_gradient)
                .enumerate()
                .for_each(|(i, ((d, &n), g))| {
                    *d = (*d + rs_pred[i] * v_pred[i].dot(*g)) / n;
                });
        }
    }

    /// `state.acceleration` (m/s^2, without the external force) at the end of the step, and
    /// the kernel moments' history the next evaluations extrapolate from.
    fn accelerations(&mut self, state: &mut FluidState, t: f64) {
        let nf = state.len();
        if state.kernel_moments.len() != nf {
            state.kernel_moments.clear();
            state.kernel_moments.resize(nf, [0.0; 4]);
            state.kernel_moment_count = 0;
        }
        fluid_rates(
            &self.list,
            &self.points,
            &self.shifts,
            &self.kernel,
            &self.constants,
            &mut state.acceleration,
            &mut state.kernel_moments,
        );
        state.kernel_moment_times = [t, state.kernel_moment_times[0]];
        state.kernel_moment_count = (state.kernel_moment_count + 1).min(2);
    }

    /// Sets the kernel-correction factors of the fluid points for an evaluation at time `t`
    /// (`forces::correction` module doc). [`KernelCorrection::Renormalised`] extrapolates the
    /// moment traces of the last two evaluations linearly to `t`, an error of order `dt^2` like
    /// the predicted velocities and densities the rates are evaluated at (a second pass over
    /// the neighbour lists, which computing them at the present configuration needs, costs a
    /// third more per step); without two earlier evaluations (the first steps, or after the
    /// rates were invalidated) and for [`KernelCorrection::RenormalisedExact`] they are
    /// computed at the present configuration.
    fn correction_factors(&mut self, state: &FluidState, t: f64) {
        let nf = state.len();
        let mode = self.params.correction;
        if mode == KernelCorrection::Off {
            return;
        }
        let [t0, t1] = state.kernel_moment_times;
        let history = mode == KernelCorrection::Renormalised
            && state.kernel_moment_count >= 2
            && state.kernel_moments.len() == nf
            && t > t0
            && t0 > t1;
        if history {
            let s = (t - t0) / (t0 - t1);
            self.points[..nf]
                .par_iter_mut()
                .zip(&state.kernel_moments)
                .for_each(|(pt, m)| {
                    pt.hc = 0.5 * correction_factor(m[0] + s * (m[0] - m[2]));
                    pt.hcv = 0.5 * correction_factor(m[1] + s * (m[1] - m[3]));
                });
        } else {
            self.traces.resize(nf, [0.0; 2]);
            moment_traces(
                &self.list,
                &self.points,
                &self.shifts,
                &self.kernel,
                &self.constants,
                &mut self.traces,
            );
            self.points[..nf]
                .par_iter_mut()
                .zip(&self.traces)
                .for_each(|(pt, m)| {
                    pt.hc = 0.5 * correction_factor(m[0]);
                    pt.hcv = 0.5 * correction_factor(m[1]);
                });
        }
    }
}

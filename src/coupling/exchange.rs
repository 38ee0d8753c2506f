//! The fluid-grain exchange of one SPH step: porosity (Eq. 10), fluid velocity and porosity at
//! the grains (Eqs. 20-21), the interaction force (Eqs. 19, 22-25) and its reaction on the
//! fluid (Eq. 26 in the corrected form of NOTES).
//!
//! Three gather passes over one list of the grain-fluid pairs kept between steps with a skin
//! (`pairs` module: rebuilt once something has moved half the skin), each parallel over its
//! own index and summing in the list's canonical order, so the bits depend neither on the
//! thread count (no atomics) nor on when the list was built. Pass 2 computes the pairs'
//! kernel weights, which pass 3 reuses; pass 1 runs at other positions and has its own
//! (the passes are in `passes`). Pass 1
//! is [`Exchange::porosity_field`], passes 2 and 3 [`Exchange::interaction`]: the coupled loop
//! runs pass 1 after the grains' sub-steps, so that the fluid's pressure sees the grains at the
//! time level it is evaluated at (`crate::step` module doc):
//! 1. fluid over grains (and ghost grains): `n_i = 1 - sum_a W(r_ai, h) V_a`, Eq. 10, and its
//!    spatial gradient `grad n_i = -sum_a V_a grad W(r_ai, h)` at fixed grains, which the
//!    fluid's continuity needs to follow a particle through the porosity field (the
//!    `sph::integrator` module doc says why);
//! 2. grain over fluid: `S_a = sum_j V_j W(r_aj, h)`, `u_a = sum_j V_j W u_j / S_a` (Eq. 20),
//!    `n_a = sum_j V_j W n_j / S_a` (Eq. 21), then the drag and `F_a = F_D / n_a - V_a rho_f g`
//!    (Eq. 25), or with [`GrainPressure::Gradient`] `F_D` plus the excess pressure's push
//!    (below) in place of `F_D / n_a`;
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
//! # The excess pore pressure on the grains
//!
//! Eq. 25 as printed ([`GrainPressure::Drag`]) lets the excess pore pressure `p' = p - P_b`
//! reach a grain only through `F_D / n`, which equals the drag plus the solids' share of the
//! pressure gradient, `F_D - V_a grad p'`, only where the fluid does not accelerate
//! (`-n grad p' = F_D` per unit volume). The pressure that a moving grain builds, by giving its
//! neighbours less porosity (Eq. 10, so a higher intrinsic density `rs / n` and Tait pressure),
//! then pushes nothing back on it: the coupling is not the gradient of an energy, and it feeds
//! motions that the drag, seeing the kernel-averaged fluid velocity, damps too little. In the
//! dense 2,200-block deposit (porosity 0.40, 20 mm side), which the DEM alone holds at rest, a
//! box-scale horizontal flow of the pore fluid grew tenfold every 3.6-4 ms, faster at half the
//! viscosity or twice `c_s`, slower at half the step, and not at all with the grains held
//! (`docs/decisions/0009`). [`GrainPressure::Gradient`] gives each grain the drag `F_D`
//! plus the push `V_a sum_i V_i (p'_i - p'_a) grad W(x_i - x_a)`, with `p'_a` the Shepard
//! mean of `p'` at the grain and its ghosts' sums mirrored back onto it (`push` module): the
//! derivative through Eq. 10, with respect to the grain's position, of the fluid's
//! compression energy against that mean (`dE / dn_i = -V_i (p'_i - p'_a)`), so the pressure
//! differences a grain builds and the push it feels from them exchange energy. Per unit
//! volume the grains feel `-(1 - n) grad p'`, and the reaction, spread with Eq. 26's weights,
//! leaves the fluid about `-n grad p'`, the force its continuity is the adjoint of
//! (`sph::background` module doc). In steady seepage it is Eq. 25's force.
//! `tests/static_deposit.rs`
//! (`a_dense_deposit_rests_under_its_fluid_when_the_grains_feel_the_pressure`) shows the
//! growth with the printed form and none with the push. `p'` is taken against the fluid's
//! background ([`Exchange::set_background`]), so the hydrostatic part stays the exact
//! buoyancy of [`Buoyancy`]. It is an option, not the default: on the held columns of
//! `validate::consolidation::drainage` it drains a few per cent faster than Eq. 25 does
//! (`k` fitted 1.057 of Ergun's against 1.034; base t50 0.93 of the series against 0.97).
//!
//! Units: SI. A pair's vector is the nearest periodic image ([`Domain::min_image`]): every
//! periodic side must be at least `4h`, so that a grain and a fluid particle meet through
//! one image.

pub use super::exchange_params::{
    Buoyancy, ExchangeError, ExchangeParams, FluidMaterial, GrainPressure, MirrorPlane,
};
use super::pairs::{Nearest, PAIR_SKIN, PairList};
use crate::domain::Domain;
use crate::sph::{BackgroundPressure, FluidState, Wendland};
use glam::DVec3;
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
    /// Its drag part `F_D / n_a` (N), the quantity the paper normalises by the buoyant weight;
    /// with [`GrainPressure::Gradient`] the drag `F_D` plus the excess pressure's push, which
    /// in steady seepage is the same force.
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
    /// The pair list's skin (m, [`PAIR_SKIN`] of `h`) and its pairs.
    skin: f64,
    pairs: PairList,
    near: Nearest,
    /// Kernel weights `W(r_ai, h)` of the listed pairs at the interaction's positions.
    weights: Vec<f64>,
    /// Wrapped grain centroids, then ghosts, the grain each ghost mirrors and the mirror.
    gx: Vec<DVec3>,
    gvol: Vec<f64>,
    ghost_of: Vec<usize>,
    ghost_mirror: Vec<usize>,
    /// Each ghost's Shepard sum over the fluid, and their sum per grain
    /// ([`Buoyancy::Porosity`]).
    ghost_shepard: Vec<f64>,
    ghost_extra: Vec<f64>,
    /// The pressure the excess of [`GrainPressure::Gradient`] is taken against.
    background: BackgroundPressure,
    /// [`GrainPressure::Gradient`]: per slot the mirrored pair sum, per grain the push (`push`
    /// module).
    slot_push: Vec<DVec3>,
    push: Vec<DVec3>,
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
        let len = domain.lengths();
        for k in 0..3 {
            if domain.periodic()[k] && len[k] < 2.0 * kernel.support() {
                return Err(bad(
                    "periodic side",
                    len[k],
                    "must be at least 4h, twice the kernel support, so that a grain and a \
                     fluid particle meet through one periodic image",
                ));
            }
        }
        Ok(Exchange {
            params,
            material,
            skin: PAIR_SKIN * material.h,
            pairs: PairList::default(),
            near: Nearest::new(domain),
            weights: Vec::new(),
            kernel,
            domain: *domain,
            mirrors,
            gx: Vec::new(),
            gvol: Vec::new(),
            ghost_of: Vec::new(),
            ghost_mirror: Vec::new(),
            ghost_shepard: Vec::new(),
            ghost_extra: Vec::new(),
            slot_push: Vec::new(),
            push: Vec::new(),
            background: BackgroundPressure::None,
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

    /// The fluid's background pressure ([`crate::sph::SphParams::background`]), against which
    /// [`GrainPressure::Gradient`] takes the excess pressure that pushes the grains.
    pub fn set_background(&mut self, background: BackgroundPressure) {
        self.background = background;
    }

    /// Per-grain results of the last [`Exchange::exchange`].
    pub fn grains(&self) -> &[GrainCoupling] {
        &self.grains
    }

    /// The grains' wrapped centroids and their ghosts' for fluid at `fx` (wrapped), the pair
    /// list rebuilt if it is stale (`pairs` module doc). Ghosts are the grains closer than
    /// `2h + skin` to a mirror at the list's build, so that the slots stay those of the list;
    /// a ghost further than `2h` from the fluid weighs nothing.
    fn prepare(&mut self, fx: &[DVec3], grains: &GrainsView<'_>) -> Result<(), ExchangeError> {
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
        let domain = self.domain;
        self.gx.clear();
        self.gx
            .extend(grains.position.iter().map(|x| domain.wrap(*x).0));
        self.n_real = n;
        let stale = self.pairs.stale(&self.near, fx, &self.gx, self.skin);
        let reach = self.kernel.support() + self.skin;
        if stale {
            self.ghost_of.clear();
            self.ghost_mirror.clear();
            for (k, m) in self.mirrors.iter().enumerate() {
                for a in 0..n {
                    let d = (self.gx[a] - m.point).dot(m.normal);
                    if d >= 0.0 && d < reach {
                        self.ghost_of.push(a);
                        self.ghost_mirror.push(k);
                    }
                }
            }
        }
        for (&a, &k) in self.ghost_of.iter().zip(&self.ghost_mirror) {
            let m = self.mirrors[k];
            let d = (self.gx[a] - m.point).dot(m.normal);
            self.gx.push(domain.wrap(self.gx[a] - 2.0 * d * m.normal).0);
        }
        self.gvol.clear();
        self.gvol.extend_from_slice(grains.volume);
        self.gvol
            .extend(self.ghost_of.iter().map(|&a| grains.volume[a]));
        if stale {
            self.pairs.build(&domain, fx, &self.gx, n, reach);
        }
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
        let pts: Vec<DVec3> = points.iter().map(|x| self.domain.wrap(*x).0).collect();
        self.prepare(&pts, grains)?;
        Ok(self.porosity_pass(&pts, out))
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
        let mut porosity = std::mem::take(&mut fluid.porosity);
        let mut gradient = std::mem::take(&mut fluid.porosity_gradient);
        porosity.resize(fluid.position.len(), 1.0);
        let floored = if self.params.two_way {
            self.wrap_fluid(fluid);
            let fx = std::mem::take(&mut self.fx);
            let ready = self.prepare(&fx, grains);
            let floored = ready.map(|_| {
                gradient.resize(fluid.position.len(), DVec3::ZERO);
                self.porosity_gradient_pass(&fx, &mut porosity, &mut gradient)
            });
            self.fx = fx;
            match floored {
                Ok(f) => f,
                Err(e) => {
                    fluid.porosity = porosity;
                    fluid.porosity_gradient = gradient;
                    return Err(e);
                }
            }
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
        if fluid.porosity.len() != fluid.position.len() {
            return Err(ExchangeError::LengthMismatch {
                field: "fluid porosity (run the porosity pass first)",
                expected: fluid.position.len(),
                got: fluid.porosity.len(),
            });
        }
        self.wrap_fluid(fluid);
        let fx = std::mem::take(&mut self.fx);
        let ready = self.prepare(&fx, grains);
        self.fx = fx;
        ready?;
        self.at_grains(fluid, grains);
        self.reaction(fluid);
        Ok(self.stats(grains, floored, &fluid.porosity))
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

#[path = "passes.rs"]
mod passes;
#[path = "push.rs"]
mod push;

#[cfg(test)]
#[path = "exchange_tests.rs"]
mod tests;

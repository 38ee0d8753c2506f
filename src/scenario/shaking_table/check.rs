//! The scenario's checks and what they produce: every value is checked in the order of the
//! file, and the first bad one is named with its key (`section.key`), its value and what is
//! allowed and why ([`ScenarioError`]). What passes becomes a [`Plan`]: the builders' inputs in
//! model SI units.

use super::Scenario;
use crate::coupling::exchange::Buoyancy;
use crate::dem::{ContactLaw, RollingModel};
use crate::gravity::{Gravity, STANDARD_GRAVITY};
use crate::scenario::deposit::DepositSpec;
use crate::scenario::saturated::Saturation;
use crate::shaking::{BaseMotion, Envelope};
use crate::sph::{SphParams, background::BackgroundPressure};
use glam::DVec3;

/// A value the scenario refuses: `key` (`section.key`), the value as written, what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{key}` = {value} is not allowed: {allowed}")]
pub struct ScenarioError {
    pub key: String,
    pub value: String,
    pub allowed: String,
}

pub(super) fn bad(key: &str, value: impl ToString, allowed: impl ToString) -> ScenarioError {
    ScenarioError {
        key: key.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// `value` if finite and `ok`, else the error naming `key`.
pub(super) fn need(
    key: &str,
    value: f64,
    ok: bool,
    allowed: impl ToString,
) -> Result<f64, ScenarioError> {
    if value.is_finite() && ok {
        Ok(value)
    } else {
        Err(bad(key, value, allowed))
    }
}

/// A checked scenario in model SI units: what the experiment builds and runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub name: String,
    /// The deposit to generate, or that a saved one must match.
    pub deposit: DepositSpec,
    /// The saved deposit to start from (as written, relative to the scenario's folder).
    pub deposit_file: Option<String>,
    /// The fluid, contact law, steps, re-settling and the base motion (its start is the end of
    /// the relaxation).
    pub saturation: Saturation,
    /// Gravity of the dynamic phases; its level is the centrifuge scale `N`.
    pub gravity: Gravity,
    /// Model time (s) of the relaxation's end (the shaking's start), the shaking's end, and the
    /// run's end.
    pub relax_end: f64,
    pub shaking_end: f64,
    pub end: f64,
    /// Model time between records (s).
    pub record_every: f64,
    /// Depths of the slabs below the deposit's surface (m, model) and their thickness (m).
    pub depths: Vec<f64>,
    pub slab: f64,
    /// Radius of the measurement spheres (m), or slabs of `slab` where none.
    pub sphere_radius: Option<f64>,
    /// Model time between profiles (s) and the profiles' slice thickness (m).
    pub profile_every: f64,
    pub profile_slice: f64,
    /// Model time between ParaView frames (s), if any.
    pub vtk_every: Option<f64>,
    /// Model time (s) and wall time (s) between checkpoints, if any.
    pub checkpoint_every: Option<f64>,
    pub checkpoint_wall: Option<f64>,
    /// The skeleton's constrained modulus for the drainage estimate (Pa).
    pub modulus: f64,
}

impl Plan {
    /// The centrifuge scale `N` (the g-level).
    pub fn scale(&self) -> f64 {
        self.gravity.level
    }

    /// Drainage of a column of `height` (m) and porosity `n` drained at the top (NOTES
    /// "Drainage"): the Ergun-linear conductivity `k = n^3 d^2 rho_f |g| / (150 (1 - n)^2 mu)`
    /// (m/s) with the mean diameter, `c_v = k / (rho_f |g| (1 / M + n / K_f))` (m^2/s), and the
    /// time to 90 % consolidation `0.85 H^2 / c_v` (s, model).
    pub fn drainage(&self, height: f64, n: f64) -> Drainage {
        let sph = &self.saturation.sph;
        let g = self.gravity.magnitude();
        let d = self.deposit.gradation.mean_diameter();
        let conductivity = n.powi(3) * d * d * sph.rho0 * g / (150.0 * (1.0 - n).powi(2) * sph.mu);
        let k_f = sph.rho0 * sph.c_s * sph.c_s;
        let c_v = conductivity / (sph.rho0 * g * (1.0 / self.modulus + n / k_f));
        let kozeny_carman = crate::coupling::kozeny_carman_permeability(sph.rho0, g, n, d, sph.mu);
        Drainage {
            conductivity,
            kozeny_carman,
            c_v,
            time: 0.85 * height * height / c_v,
            period: 1.0 / self.saturation.base.frequency,
        }
    }
}

/// A column's drainage against its loading (model units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drainage {
    /// Hydraulic conductivity (m/s), Ergun's linear term, and Kozeny-Carman's (180).
    pub conductivity: f64,
    pub kozeny_carman: f64,
    /// Consolidation coefficient (m^2/s).
    pub c_v: f64,
    /// Time to 90 % consolidation (s) and the loading period (s).
    pub time: f64,
    pub period: f64,
}

impl Scenario {
    /// Checks every value and returns the plan (module doc).
    pub fn check(&self) -> Result<Plan, ScenarioError> {
        if self.format != super::FORMAT {
            return Err(bad(
                "format",
                format!("{:?}", self.format),
                format!("must be \"{}\"", super::FORMAT),
            ));
        }
        if self.name.is_empty() || self.name.contains(['/', '\\']) {
            return Err(bad(
                "name",
                format!("{:?}", self.name),
                "a non-empty name without path separators (it names the run folder)",
            ));
        }
        let law = self.law()?;
        let (sph, substeps, dt_dem) = self.fluid_and_steps()?;
        let mut sph = sph;
        let deposit = self.deposit_spec(&law, &sph, dt_dem)?;
        // The Verlet skin of the fluid's lists: 0.2 h, less where a periodic side leaves less
        // room above `2 x 2h` (zero rebuilds the lists every step).
        let side = deposit.side[0].min(deposit.side[1]);
        sph.skin = (0.2 * sph.h).min(0.5 * side - 2.0 * sph.h).max(0.0);
        let gravity = self.gravity_of()?;
        let n = gravity.level;
        let sh = &self.shaking;
        let amplitude = need(
            "shaking.amplitude_g",
            sh.amplitude_g,
            (0.0..=2.0).contains(&sh.amplitude_g),
            "from 0 to 2 g (prototype)",
        )?;
        let f = need(
            "shaking.frequency_hz",
            sh.frequency_hz,
            sh.frequency_hz > 0.0 && sh.frequency_hz <= 100.0,
            "above 0 and at most 100 Hz (prototype)",
        )?;
        let mut marks = Vec::new();
        for (key, t) in [
            ("shaking.ramp_up_end_s", sh.ramp_up_end_s),
            ("shaking.hold_end_s", sh.hold_end_s),
            ("shaking.ramp_down_end_s", sh.ramp_down_end_s),
        ] {
            let prev = marks.last().copied().unwrap_or(0.0);
            need(
                key,
                t,
                t >= prev,
                format!("at least the breakpoint before it ({prev} s)"),
            )?;
            let halves = 2.0 * f * t;
            if (halves - halves.round()).abs() > 1e-9 * halves.max(1.0) {
                let lo = halves.floor() / (2.0 * f);
                let hi = halves.ceil() / (2.0 * f);
                return Err(bad(
                    key,
                    t,
                    format!(
                        "must be a whole number of half periods of {f} Hz (say {lo} or {hi} s): \
                         elsewhere the integrated base velocity keeps a mean and the base drifts"
                    ),
                ));
            }
            marks.push(t);
        }
        need(
            "shaking.ramp_down_end_s",
            marks[2],
            marks[2] > 0.0,
            "above 0 s: the shaking must last",
        )?;
        let post = need(
            "shaking.post_shaking_s",
            sh.post_shaking_s,
            sh.post_shaking_s >= 0.0,
            "at least 0 s (prototype)",
        )?;
        let relax = need(
            "steps.relax_ms",
            self.steps.relax_ms,
            self.steps.relax_ms >= 0.0,
            "at least 0 ms (model)",
        )? * 1e-3;
        let dt_sph = substeps as f64 * dt_dem;
        let out = &self.output;
        let record_every = need(
            "output.record_every_s",
            out.record_every_s,
            out.record_every_s >= dt_sph,
            format!("at least one SPH step, {dt_sph:e} s (model)"),
        )?;
        if out.depths_m.is_empty() {
            return Err(bad(
                "output.depths_m",
                "[]",
                "at least one depth (m, prototype)",
            ));
        }
        for &d in &out.depths_m {
            need(
                "output.depths_m",
                d,
                d > 0.0,
                "each above 0 m (prototype, below the surface)",
            )?;
        }
        let slab = need(
            "output.slab_mm",
            out.slab_mm,
            out.slab_mm >= 0.5 * self.fluid.dp_mm,
            format!(
                "at least half a particle spacing, {} mm",
                0.5 * self.fluid.dp_mm
            ),
        )? * 1e-3;
        let side = self.deposit.side_x_mm.min(self.deposit.side_y_mm);
        let radius = need(
            "output.sphere_radius_mm",
            out.sphere_radius_mm,
            out.sphere_radius_mm == 0.0
                || (out.sphere_radius_mm >= self.fluid.dp_mm && 2.0 * out.sphere_radius_mm < side),
            format!(
                "0 (slabs of output.slab_mm) or from a particle spacing, {} mm, to under half \
                 the smaller periodic side, {} mm: a sphere must not meet its own image",
                self.fluid.dp_mm,
                0.5 * side
            ),
        )? * 1e-3;
        let profile_every = need(
            "output.profile_every_s",
            out.profile_every_s,
            out.profile_every_s >= record_every,
            format!(
                "at least one record interval, output.record_every_s = {record_every} s (model)"
            ),
        )?;
        let profile_slice = need(
            "output.profile_slice_mm",
            out.profile_slice_mm,
            out.profile_slice_mm >= self.fluid.dp_mm,
            format!(
                "at least a particle spacing, {} mm, so that every slice holds fluid",
                self.fluid.dp_mm
            ),
        )? * 1e-3;
        let vtk_every = need(
            "output.vtk_every_s",
            out.vtk_every_s,
            out.vtk_every_s == 0.0 || out.vtk_every_s >= dt_sph,
            format!("0 (no ParaView output) or at least one SPH step, {dt_sph:e} s (model)"),
        )?;
        let checkpoint_every = need(
            "output.checkpoint_every_s",
            out.checkpoint_every_s,
            out.checkpoint_every_s == 0.0 || out.checkpoint_every_s >= dt_sph,
            format!("0 (none by model time) or at least one SPH step, {dt_sph:e} s (model)"),
        )?;
        let checkpoint_wall = need(
            "output.checkpoint_wall_s",
            out.checkpoint_wall_s,
            out.checkpoint_wall_s >= 0.0 && out.checkpoint_wall_s.is_finite(),
            "0 (none by wall time) or a positive number of seconds",
        )?;
        let modulus = need(
            "estimate.constrained_modulus_mpa",
            self.estimate.constrained_modulus_mpa,
            self.estimate.constrained_modulus_mpa > 0.0
                && self.estimate.constrained_modulus_mpa <= 1e6,
            "above 0 and at most 1e6 MPa (steel is 2e5)",
        )? * 1e6;
        let envelope = Envelope {
            ramp_up_end: marks[0] / n,
            hold_end: marks[1] / n,
            ramp_down_end: marks[2] / n,
        };
        let base = BaseMotion {
            amplitude: amplitude * STANDARD_GRAVITY * n,
            frequency: f * n,
            direction: DVec3::X,
            envelope,
            start: relax,
        };
        // Breakpoints on half periods leave no drift but for two cases: no ramp-up (a step to
        // full amplitude) and no ramp-down (a cut from full amplitude), each leaving the base a
        // velocity of order A / w (`shaking` module doc).
        let (v_peak, _) = base.peaks();
        if base.drift().abs() > 1e-9 * v_peak {
            let (key, t) = if marks[0] == 0.0 {
                ("shaking.ramp_up_end_s", marks[0])
            } else {
                ("shaking.ramp_down_end_s", marks[2])
            };
            return Err(bad(
                key,
                t,
                format!(
                    "with a non-zero amplitude the envelope must ramp up from 0 and ramp down to \
                     0 over at least half a period each (ramp_up_end_s > 0, ramp_down_end_s > \
                     hold_end_s): a step leaves the base a mean velocity of {:.3e} m/s and it \
                     drifts",
                    base.drift().abs()
                ),
            ));
        }
        let saturation = Saturation {
            sph: SphParams {
                gravity: gravity.vector(),
                ..sph
            },
            free_water: need(
                "fluid.free_water_mm",
                self.fluid.free_water_mm,
                self.fluid.free_water_mm >= 0.0,
                "at least 0 mm",
            )? * 1e-3,
            law,
            dt_dem,
            substeps,
            resettle_steps: self.deposit.resettle_steps,
            resettle_damping: deposit.local_damping,
            max_split: self.max_split()?,
            hydrostatic_background: true,
            buoyancy: Buoyancy::Porosity,
            base,
            porosity_floor: self.porosity_floor()?,
            grain_pressure: self.coupling.grain_pressure,
        };
        Ok(Plan {
            name: self.name.clone(),
            deposit_file: (!self.deposit.file.is_empty()).then(|| self.deposit.file.clone()),
            deposit,
            saturation,
            gravity,
            relax_end: relax,
            shaking_end: relax + envelope.ramp_down_end,
            end: relax + envelope.ramp_down_end + post / n,
            record_every,
            vtk_every: (vtk_every > 0.0).then_some(vtk_every),
            checkpoint_every: (checkpoint_every > 0.0).then_some(checkpoint_every),
            checkpoint_wall: (checkpoint_wall > 0.0).then_some(checkpoint_wall),
            depths: out.depths_m.iter().map(|d| d / n).collect(),
            slab,
            sphere_radius: (radius > 0.0).then_some(radius),
            profile_every,
            profile_slice,
            modulus,
        })
    }

    fn law(&self) -> Result<ContactLaw, ScenarioError> {
        let c = &self.contact;
        let kn = need(
            "contact.kn_n_per_m",
            c.kn_n_per_m,
            c.kn_n_per_m > 0.0,
            "above 0 N/m (a contact must push back)",
        )?;
        let ks = need(
            "contact.ks_n_per_m",
            c.ks_n_per_m,
            c.ks_n_per_m >= 0.0,
            "at least 0 N/m",
        )?;
        let mu = need(
            "contact.friction",
            c.friction,
            c.friction >= 0.0,
            "at least 0",
        )?;
        let ratio = |key: &str, b: f64| need(key, b, (0.0..1.0).contains(&b), "in [0, 1)");
        let beta_n = ratio("contact.damping_normal", c.damping_normal)?;
        let beta_s = ratio("contact.damping_shear", c.damping_shear)?;
        let mu_r = need(
            "contact.rolling_friction",
            c.rolling_friction,
            c.rolling_friction >= 0.0,
            "at least 0",
        )?;
        Ok(ContactLaw {
            kn,
            ks,
            mu,
            beta_n,
            beta_s,
            rolling: RollingModel::Linear { mu_r },
            normal_model: c.normal_force,
            ..ContactLaw::table1()
        })
    }

    fn porosity_floor(&self) -> Result<f64, ScenarioError> {
        let p = self.coupling.porosity_floor;
        need(
            "coupling.porosity_floor",
            p,
            p > 0.0 && p < 1.0,
            "a porosity, in (0, 1)",
        )
    }

    /// The fluid's parameters (gravity set later), the sub-steps and the DEM step, with the
    /// step checked against the fluid's CFL limit `0.25 h / c_s` (the porous one, with
    /// `sqrt(n)`, is checked when the fluid is built).
    fn fluid_and_steps(&self) -> Result<(SphParams, u32, f64), ScenarioError> {
        let fl = &self.fluid;
        let pos = |key: &str, v: f64, unit: &str| need(key, v, v > 0.0, format!("above 0 {unit}"));
        let dp = need(
            "fluid.dp_mm",
            fl.dp_mm,
            fl.dp_mm > 0.0 && fl.dp_mm <= 1e3,
            "above 0 and at most 1000 mm",
        )? * 1e-3;
        let h = need(
            "fluid.h_mm",
            fl.h_mm,
            fl.h_mm >= fl.dp_mm && fl.h_mm <= 3.0 * fl.dp_mm,
            format!("from dp to 3 dp ({} to {} mm)", fl.dp_mm, 3.0 * fl.dp_mm),
        )? * 1e-3;
        // Physical ranges: outside them a run is meaningless (and its estimates overflow).
        let within = |key: &str, v: f64, lo: f64, hi: f64, why: &str| {
            need(
                key,
                v,
                v > lo && v <= hi,
                format!("above {lo} and at most {hi} ({why})"),
            )
        };
        let mu = within(
            "fluid.viscosity_pa_s",
            fl.viscosity_pa_s,
            0.0,
            1e4,
            "Pa s; water 1e-3, a centrifuge's scaled pore fluid about 1",
        )?;
        let rho0 = within(
            "fluid.density_kg_m3",
            fl.density_kg_m3,
            500.0,
            2e4,
            "kg/m^3, a liquid; water 1000",
        )?;
        let c_s = within(
            "fluid.sound_speed_m_s",
            fl.sound_speed_m_s,
            0.0,
            1e5,
            "m/s; water's physical 1,480, the paper's weakly compressible 500",
        )?;
        let st = &self.steps;
        if st.substeps == 0 {
            return Err(bad(
                "steps.substeps",
                0,
                "at least 1 DEM sub-step per SPH step",
            ));
        }
        let dt_dem = pos("steps.dt_dem_s", st.dt_dem_s, "s")?;
        let cfl = 0.25 * h / c_s;
        let dt_sph = st.substeps as f64 * dt_dem;
        if dt_sph > cfl {
            return Err(bad(
                "steps.dt_dem_s",
                dt_dem,
                format!(
                    "the SPH step {} x {dt_dem:e} = {dt_sph:e} s exceeds the fluid's CFL limit \
                     0.25 h / c_s = {cfl:e} s: use a DEM step of at most {:e} s or fewer \
                     sub-steps",
                    st.substeps,
                    cfl / st.substeps as f64
                ),
            ));
        }
        let paper = SphParams::paper();
        Ok((
            SphParams {
                h,
                dp,
                rho0,
                c_s,
                mu,
                background: BackgroundPressure::None,
                ..paper
            },
            st.substeps,
            dt_dem,
        ))
    }

    fn gravity_of(&self) -> Result<Gravity, ScenarioError> {
        let g = &self.gravity;
        let level = need(
            "gravity.g_level",
            g.g_level,
            g.g_level >= 1.0 && g.g_level <= 1000.0,
            "from 1 to 1000 (a centrifuge's g-level)",
        )?;
        let slope = need(
            "gravity.slope_deg",
            g.slope_deg,
            (0.0..=30.0).contains(&g.slope_deg),
            "from 0 to 30 degrees (gravity tilted toward +x)",
        )?;
        Ok(Gravity {
            level,
            slope: slope.to_radians(),
        })
    }

    /// `steps.max_split`, from 1 to 1000.
    fn max_split(&self) -> Result<u32, ScenarioError> {
        let k = self.steps.max_split;
        if !(1..=1000).contains(&k) {
            return Err(bad(
                "steps.max_split",
                k,
                "from 1 (a step the drag relaxation time does not allow stops the run) to 1000",
            ));
        }
        Ok(k)
    }
}

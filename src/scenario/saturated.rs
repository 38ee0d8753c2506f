//! A settled DEM deposit under its pore fluid (paper Section 4, NOTES "Saturation"): fluid
//! particles on the `dp` lattice fill the box from the base to a free surface above the soil,
//! each with the mass `m = n rho(z) dp^3` that starts its intrinsic density at the hydrostatic
//! value, with `n` from Eq. 10 (grains mirrored across the base).
//!
//! The dry deposit was settled under its full weight; under water its grains carry their
//! buoyant weight (and on a slope the pore fluid's downslope weight as well:
//! [`Saturation::buoyant_gravity`]). So the skeleton is first brought to rest under that load
//! (DEM only, PFC local damping, from the saved contact history where the file has it), and only then
//! coupled: at that moment Eq. 25's buoyancy takes over exactly the weight removed, and the
//! skeleton starts in equilibrium with its fluid.

use crate::coupling::exchange::{Buoyancy, ExchangeParams, GrainPressure, MirrorPlane};
use crate::dem::{ContactLaw, DemConfig, DemSystem, Wall, WallMotion};
use crate::domain::Domain;
use crate::scenario::deposit::{Deposit, Resettled};
use crate::scenario::fill::{
    fluid_at_pressure, hydrostatic, lattice_points, moving_base, porosity_of,
};
use crate::shaking::BaseMotion;
use crate::sph::{BackgroundPressure, PressureForm, SphParams, Tait, free_surface};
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
    /// Splits allowed of an SPH step for the drag relaxation time
    /// ([`CoupledConfig::max_split`]; 1 by default: refused).
    #[serde(default = "one_split")]
    pub max_split: u32,
    /// Split the hydrostatic pressure below the free surface of the fluid's mass off the
    /// fluid's pair sums ([`BackgroundPressure::Hydrostatic`]; on by default). Without it the
    /// pore fluid of a deposit at 30 g is unstable (`sph::background` module doc); off is kept
    /// as the diagnostic that shows it.
    #[serde(default = "yes")]
    pub hydrostatic_background: bool,
    /// The weights of the buoyancy and its reaction ([`Buoyancy`]; Eq. 10's by default: with
    /// Eq. 26's, the excess pore pressure at rest showed a grain-scale pattern of up to 63 Pa
    /// at the top of the 1,200-block deposit, against 30 Pa with these).
    #[serde(default = "porosity_weights")]
    pub buoyancy: Buoyancy,
    /// The base's motion, followed by the DEM base wall and the SPH base dummies alike (at rest
    /// by default).
    #[serde(default = "BaseMotion::none")]
    pub base: BaseMotion,
    /// Lowest porosity Eq. 10 may return ([`ExchangeParams::porosity_floor`]).
    #[serde(default = "porosity_floor")]
    pub porosity_floor: f64,
    /// How the excess pore pressure reaches the grains ([`GrainPressure`]).
    #[serde(default)]
    pub grain_pressure: GrainPressure,
}

fn one_split() -> u32 {
    1
}

fn porosity_floor() -> f64 {
    ExchangeParams::default().porosity_floor
}

fn yes() -> bool {
    true
}

fn porosity_weights() -> Buoyancy {
    Buoyancy::Porosity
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
            max_split: 1,
            hydrostatic_background: true,
            buoyancy: Buoyancy::Porosity,
            base: BaseMotion::none(),
            porosity_floor: porosity_floor(),
            grain_pressure: GrainPressure::Drag,
        }
    }

    /// The body force per unit grain mass of the buoyant re-settling (m/s^2): the load the
    /// grains carry once coupled. Across the layer (z) the pore pressure's gradient takes
    /// `rho_f / rho_s` of it: `g_z (1 - rho_f / rho_s)`. Along a slope (gravity tilted toward
    /// +x, NOTES) no pressure gradient can balance the pore fluid's own weight in a periodic
    /// layer: it seeps downslope and its drag hands that weight to the grains, so each carries
    /// `g_x (1 + n / (1 - n) rho_f / rho_s)` with the deposit's porosity `n`. Re-settled under
    /// the level deposit's `g (1 - rho_f / rho_s)` instead, a sloping deposit met about twice
    /// its downslope load when coupled and slid (grains at 6.5e-3 m/s 2 ms after release).
    pub fn buoyant_gravity(&self, deposit: &Deposit) -> DVec3 {
        let g = self.sph.gravity;
        let r = self.sph.rho0 / deposit.spec.density;
        let across = DVec3::new(0.0, 0.0, g.z) * (1.0 - r);
        if g.x == 0.0 && g.y == 0.0 {
            return across;
        }
        let n = deposit.report.porosity();
        across + DVec3::new(g.x, g.y, 0.0) * (1.0 + n / (1.0 - n) * r)
    }

    /// The steps of this re-settling (same buoyant gravity and damping) that `deposit` records
    /// as done already (0 for a dry deposit or another re-settling).
    pub fn steps_done(&self, deposit: &Deposit) -> u64 {
        match deposit.resettled {
            Some(r)
                if r.gravity == self.buoyant_gravity(deposit).to_array()
                    && r.damping == self.resettle_damping =>
            {
                r.steps
            }
            _ => 0,
        }
    }

    /// `deposit` re-settled under the buoyant gravity of its pore fluid for `resettle_steps`
    /// DEM steps with `resettle_damping`, then brought to rest (velocities zeroed), its
    /// contact history kept. A deposit already re-settled this way (its
    /// [`Deposit::resettled`] records the same gravity and damping) is taken `steps` further
    /// only if it had fewer, so that a re-settled file saves the work. A dry deposit settled
    /// under `g` is not at rest under `g` less buoyancy: its contacts carry the dry weight, and
    /// released under its fluid the grains creep (20,000 steps were too few for
    /// the committed fixture, 60,000 enough).
    pub fn resettle(&self, deposit: &Deposit) -> Result<Deposit, CouplingError> {
        self.resettle_with(deposit, |_, _| {})
    }

    /// [`Saturation::resettle`], telling `progress` the steps taken and to take every 1,000
    /// steps (the same steps: the result is the same bits).
    pub fn resettle_with(
        &self,
        deposit: &Deposit,
        mut progress: impl FnMut(u64, u64),
    ) -> Result<Deposit, CouplingError> {
        let gravity = self.buoyant_gravity(deposit);
        let done = self.steps_done(deposit);
        if done >= self.resettle_steps {
            return Ok(deposit.clone());
        }
        let mut dem = self.grains(deposit, deposit.domain, gravity, self.resettle_damping, &[])?;
        let left = self.resettle_steps - done;
        let mut taken = 0;
        while taken < left {
            let n = (left - taken).min(1000);
            dem.steps(n);
            taken += n;
            progress(taken, left);
        }
        Ok(Deposit {
            state: at_rest(&dem),
            contacts: dem.saved_contacts(),
            resettled: Some(Resettled {
                steps: self.resettle_steps,
                gravity: gravity.to_array(),
                damping: self.resettle_damping,
            }),
            ..deposit.clone()
        })
    }

    /// How far `deposit` is from rest under the load its grains carry once coupled
    /// ([`Saturation::buoyant_gravity`]): its grains stepped `steps` DEM steps with no local
    /// damping (Table 1's contact damping alone), from their saved contact history. A
    /// re-settled deposit shows a base load equal to its buoyant weight and grains that stay
    /// put: the check of a tiled deposit against its column.
    pub fn rest_check(&self, deposit: &Deposit, steps: u64) -> Result<RestCheck, CouplingError> {
        let gravity = self.buoyant_gravity(deposit);
        let mut dem = self.grains(deposit, deposit.domain, gravity, 0.0, &[])?;
        dem.steps(steps);
        let st = dem.state();
        let weight = -gravity.z * st.mass.iter().sum::<f64>();
        let domain = dem.config().domain;
        let moved = (0..st.len())
            .map(|k| {
                domain
                    .min_image(st.position[k] - deposit.state.position[k])
                    .length()
            })
            .sum::<f64>()
            / st.len().max(1) as f64;
        let mut speeds: Vec<f64> = st.velocity.iter().map(|v| v.length()).collect();
        speeds.sort_by(f64::total_cmp);
        let at = |q: f64| speeds[((speeds.len() - 1) as f64 * q).round() as usize];
        Ok(RestCheck {
            steps,
            base_load_ratio: -dem.wall_forces()[0].z / weight,
            max_speed: speeds.last().copied().unwrap_or(0.0),
            speed_p99: if speeds.is_empty() { 0.0 } else { at(0.99) },
            median_speed: if speeds.is_empty() { 0.0 } else { at(0.5) },
            mean_displacement: moved,
        })
    }

    /// The grains of `deposit` in `domain` over the fixed base wall z = 0 (and `extra` walls
    /// after it), under `gravity` with PFC local damping `damping`, this saturation's law and
    /// step, its contact history restored.
    pub(crate) fn grains(
        &self,
        deposit: &Deposit,
        domain: Domain,
        gravity: DVec3,
        damping: f64,
        extra: &[Wall],
    ) -> Result<DemSystem, CouplingError> {
        let mut config = DemConfig::new(domain, self.dt_dem);
        config.law = self.law;
        config.gravity = gravity;
        config.local_damping = damping;
        let base = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed)?;
        let mut dem = DemSystem::from_state(
            config,
            deposit.library.clone(),
            deposit.state.clone(),
            std::iter::once(base).chain(extra.iter().copied()).collect(),
        )?;
        dem.restore_contacts(&deposit.contacts)?;
        Ok(dem)
    }

    /// The coupled system over `deposit` (grains `motion`), and the height `z_s` (m) of the
    /// free surface of its fluid's mass ([`free_surface`]), the reference of the excess pore
    /// pressure.
    /// The deposit is first re-settled under its fluid's buoyancy ([`Saturation::resettle`]);
    /// the fluid fills the box from the base to `free_water` above the deposit's reported
    /// height (rounded up to a whole particle spacing), at hydrostatic pressure, with the
    /// porosity of Eq. 10.
    pub fn build(
        &self,
        deposit: &Deposit,
        motion: GrainMotion,
    ) -> Result<(Simulation, f64), CouplingError> {
        self.build_with_walls(deposit, motion, &[])
    }

    /// As [`Saturation::build`], with `walls` for the grains beside the base (DEM walls 1..,
    /// which the fluid does not see: a load plate, say).
    pub fn build_with_walls(
        &self,
        deposit: &Deposit,
        motion: GrainMotion,
        walls: &[Wall],
    ) -> Result<(Simulation, f64), CouplingError> {
        let deposit = self.resettle(deposit)?;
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
        let mut dem = self.grains(&deposit, domain, g, 0.0, walls)?;
        dem.walls_mut()[0].motion = WallMotion::Prescribed(self.base);
        let mut params = SphParams {
            form: PressureForm::Volume,
            ..self.sph
        };
        let mirrors = vec![MirrorPlane {
            point: DVec3::ZERO,
            normal: DVec3::Z,
        }];
        let exchange = ExchangeParams {
            buoyancy: self.buoyancy,
            pressure: self.grain_pressure,
            porosity_floor: self.porosity_floor,
            ..ExchangeParams::default()
        };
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
        // The free surface of the fluid's mass (`sph::free_surface`): the reference of the
        // excess pore pressure, and the background's surface.
        let solids: f64 = {
            let st = dem.state();
            let lib = dem.library();
            st.shape
                .iter()
                .map(|&s| lib.shapes()[s as usize].volume())
                .sum()
        };
        let lengths = domain.lengths();
        let z_s = free_surface(
            fluid.mass.iter().sum(),
            params.rho0,
            solids,
            lengths.x * lengths.y,
        );
        if self.hydrostatic_background {
            params.background = BackgroundPressure::Hydrostatic { surface: z_s };
        }
        let walls = moving_base(&domain, &params, Box::new(self.base))?;
        let coupled = CoupledConfig {
            substeps: self.substeps,
            grains: motion,
            exchange,
            max_split: self.max_split,
            ..CoupledConfig::default()
        };
        let sim = Simulation::new(params, fluid, walls, dem, coupled, mirrors)?;
        Ok((sim, z_s))
    }
}

/// The grains of `dem` brought to rest: its state with every velocity zeroed.
pub(crate) fn at_rest(dem: &DemSystem) -> crate::dem::GrainState {
    let mut state = dem.state().clone();
    state.velocity.iter_mut().for_each(|v| *v = DVec3::ZERO);
    state
        .angular_velocity
        .iter_mut()
        .for_each(|v| *v = DVec3::ZERO);
    state
}

/// What [`Saturation::rest_check`] measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestCheck {
    /// DEM steps taken, undamped.
    pub steps: u64,
    /// Vertical force on the base over the grains' weight under the buoyant gravity.
    pub base_load_ratio: f64,
    /// The largest grain speed at the end (m/s), the 99th percentile (a few loose grains
    /// at the surface can move while the skeleton is at rest) and the median.
    pub max_speed: f64,
    pub speed_p99: f64,
    pub median_speed: f64,
    /// Mean distance of the grains from where they started (m).
    pub mean_displacement: f64,
}

/// `deposit` repeated `nx` x `ny` times across its periodic sides (a settled periodic deposit
/// tiles into a settled one; contact history starts afresh, which the buoyant re-settling of
/// [`Saturation::build`] rebuilds). [`Deposit::tiled_contacts`] would carry the history over;
/// it is not used here because with it the tiled fixture moved more when released under its
/// fluid after the same re-settling (grain speeds 3.7e-3 against 2e-4 m/s 0.4 ms after release,
/// 2 x 2 tiles, 20,000 re-settling steps).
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
        resettled: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::deposit::{from_json, load, to_json};
    use std::path::Path;

    fn fixture() -> Deposit {
        load(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/fixtures/deposit_300_12mm.json"
        )))
        .unwrap()
    }

    fn with_steps(steps: u64) -> Saturation {
        Saturation {
            resettle_steps: steps,
            ..Saturation::paper()
        }
    }

    #[test]
    fn a_tiled_deposit_stores_its_shapes_by_reference() {
        let d = tiled(&fixture(), 2, 1).unwrap();
        assert_eq!((d.state.len(), d.library.len()), (600, 300));
        let text = to_json(&d).unwrap();
        assert!(text.contains("\"Generated\""), "shapes stored in full");
        assert_eq!(from_json(&text).unwrap(), d);
        // More generated shapes than grains is refused by name.
        let bad = text.replacen("\"count\":300", "\"count\":601", 1);
        let e = from_json(&bad).unwrap_err().to_string();
        assert!(
            e.contains("601 generated shapes") && e.contains("1 to 600"),
            "{e}"
        );
    }

    #[test]
    fn on_a_slope_the_grains_resettle_under_the_downslope_weight_of_grains_and_pore_fluid() {
        let d = fixture();
        let mut sat = Saturation::paper();
        let theta = 2f64.to_radians();
        let g = 30.0 * 9.81;
        sat.sph.gravity = DVec3::new(g * theta.sin(), 0.0, -g * theta.cos());
        let a = sat.buoyant_gravity(&d);
        let lib = &d.library;
        let solids: f64 = d
            .state
            .shape
            .iter()
            .map(|&s| lib.shapes()[s as usize].volume())
            .sum();
        let grains = d.spec.density * solids;
        // The pore fluid of the deposit: porosity n of the bulk volume V_s / (1 - n).
        let n = d.report.porosity();
        let fluid = sat.sph.rho0 * n * solids / (1.0 - n);
        // Along the slope the skeleton carries the weight of both (no pressure gradient can
        // hold the fluid in a periodic layer); across it, the grains' weight less the fluid
        // they displace.
        let along = grains * a.x;
        let want = (grains + fluid) * g * theta.sin();
        assert!(
            (along - want).abs() < 1e-12 * want,
            "{along} against {want}"
        );
        let across = grains * a.z;
        let want = -(grains - sat.sph.rho0 * solids) * g * theta.cos();
        assert!(
            (across - want).abs() < 1e-12 * want.abs(),
            "{across} against {want}"
        );
        assert_eq!(a.y, 0.0);
        // Level: the buoyant weight alone, bit for bit as before the slope had its own term.
        sat.sph.gravity = DVec3::new(0.0, 0.0, -g);
        let level = sat.buoyant_gravity(&d);
        assert_eq!(
            level,
            sat.sph.gravity * (1.0 - sat.sph.rho0 / d.spec.density)
        );
    }

    #[test]
    fn resettling_is_recorded_kept_in_the_file_and_not_repeated() {
        let d = fixture();
        assert_eq!(d.resettled, None);
        let sat = with_steps(40);
        let r = sat.resettle(&d).unwrap();
        let g = sat.buoyant_gravity(&d);
        // Buoyant weight at 30 g with rho_s 2650: 1 - 1000 / 2650 of the full gravity.
        let full = 30.0 * 9.81;
        assert!((g.z + full * (1.0 - 1000.0 / d.spec.density)).abs() < 1e-9 * full);
        assert_eq!(
            r.resettled,
            Some(Resettled {
                steps: 40,
                gravity: g.to_array(),
                damping: 0.3
            })
        );
        assert_ne!(r.state.position, d.state.position, "the grains moved");
        assert!(r.state.velocity.iter().all(|v| *v == DVec3::ZERO));
        assert!(r.state.angular_velocity.iter().all(|v| *v == DVec3::ZERO));
        assert!(!r.contacts.is_empty());
        let back = from_json(&to_json(&r).unwrap()).unwrap();
        assert_eq!(back, r);
        // As many steps or fewer: nothing to do. More: only the difference is taken.
        assert_eq!(with_steps(40).resettle(&back).unwrap(), r);
        assert_eq!(with_steps(10).resettle(&back).unwrap(), r);
        let more = with_steps(60).resettle(&back).unwrap();
        assert_eq!(more.resettled.unwrap().steps, 60);
        assert_ne!(more.state.position, r.state.position);
        // Another damping (or gravity) is another re-settling: done again from the file's
        // state for the whole count.
        let other = Saturation {
            resettle_damping: 0.5,
            ..with_steps(40)
        };
        let again = other.resettle(&r).unwrap();
        assert_eq!(again.resettled.unwrap().damping, 0.5);
        assert_ne!(again.state.position, r.state.position);
    }

    #[test]
    fn a_re_settled_column_tiled_with_its_contacts_is_at_rest_as_the_column_is() {
        // The committed 1,200-block deposit, re-settled under buoyancy with its history.
        let column = load(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/fixtures/deposit_1200_resettled.json"
        )))
        .unwrap();
        let sat = with_steps(60_000);
        assert_eq!(sat.steps_done(&column), 60_000);
        let d = column.tiled_at_rest(2, 1).unwrap();
        assert_eq!((d.state.len(), d.spec.grains), (2400, 2400));
        assert_eq!(d.spec.tiles, [2, 1]);
        assert_eq!(d.spec.column().side, column.spec.side);
        assert_eq!(d.spec.column().grains, column.spec.grains);
        // The re-settling holds for the copies: saturating the tiled deposit repeats none of it.
        assert_eq!(sat.steps_done(&d), 60_000);
        assert_eq!(sat.resettle(&d).unwrap(), d);
        // Undamped, both stay at rest alike: by periodicity the copies carry the column's
        // forces, so the base carries the same fraction of the weight and the grains move as
        // little (their motion differs only by the rounding of the shifted positions).
        let steps = 400;
        let one = sat.rest_check(&column, steps).unwrap();
        let two = sat.rest_check(&d, steps).unwrap();
        eprintln!("column {one:?}\ntiled {two:?}");
        assert!((one.base_load_ratio - 1.0).abs() < 2e-3, "{one:?}");
        assert!(
            (two.base_load_ratio - one.base_load_ratio).abs() < 1e-9,
            "{two:?} vs {one:?}"
        );
        assert!(
            (two.max_speed / one.max_speed - 1.0).abs() < 1e-3,
            "{two:?} vs {one:?}"
        );
        assert!(
            (two.mean_displacement / one.mean_displacement - 1.0).abs() < 1e-3,
            "{two:?} vs {one:?}"
        );
        // The control: tiled without the contact history, the same state is not at rest (its
        // shear springs start unloaded).
        let bare = tiled(&column, 2, 1).unwrap();
        let three = sat.rest_check(&bare, steps).unwrap();
        eprintln!("tiled without history {three:?}");
        assert!(three.max_speed > 10.0 * one.max_speed, "{three:?}");
        // Round trip: the key is written for a tiled deposit and read back.
        let text = to_json(&d).unwrap();
        assert!(text.contains("\"tiles\":[2,1]"));
        assert_eq!(from_json(&text).unwrap(), d);
        assert!(!to_json(&column).unwrap().contains("tiles"));
    }
}

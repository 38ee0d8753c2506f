//! `quicksand validate consolidation`: Terzaghi's one-dimensional consolidation of the
//! saturated deposit (NOTES "Drainage and consolidation"), drained at its top, impermeable at
//! its base, at 30 g, under a surcharge `q` that a load-controlled plate on the grains applies
//! ([`crate::dem::Servo`]; the fluid does not see the plate, so the top drains freely into the
//! water above).
//!
//! Two cases. [`drainage`]: the grains held, a uniform excess pore pressure raised at once;
//! that checks the pore fluid's drainage apart from the skeleton, at several column heights
//! ([`boundary`]), which give the depth `delta` below the layer's top at which the model's
//! layer is drained. This module: the load plate on the free grains, the issue of record's
//! oedometer, compared with the series for the layer drained at `H' = H - delta`.
//!
//! Procedure: seat the plate on the dry skeleton under the buoyant gravity, from 1 um above
//! the highest vertex, under `seat_stress` and then back under the preload (so the loading is
//! a reload: the skeleton's past maximum is above `q`); measure `M_oed` on a copy by a dry
//! reload to `q`; saturate ([`Saturation::build_with_walls`]), relax the fluid with the grains
//! held (damped, as `static_deposit` does), release the grains under the preload, then ramp
//! the plate's stress to `q` over a few wave transit times (a step load would ring: Terzaghi
//! assumes quasi-static loading) and hold it until the base's excess pore pressure has fallen
//! below 1 % of its peak or `max_duration`. Time zero of the comparison is the ramp's
//! midpoint.
//!
//! Everything the closed form needs is measured, not set:
//! - the layer's height `H`: the plate's height at release, and `H' = H - delta` with the
//!   [`boundary`] study's `delta` (set by the command; 0 from [`run`]);
//! - its porosity `n`: the grains' volume over `A H`, an oedometer specimen's;
//! - hydraulic conductivity `k = kappa rho_f |g| / mu` with the Ergun linear term
//!   `kappa = n^3 d^2 / (150 (1 - n)^2)`, the diameter `d` the volume-weighted harmonic-square
//!   mean `d^2 = sum V_a / sum (V_a / d_a^2)`: that is the mean the model's own drag sums to,
//!   since each grain's linear drag per unit volume goes as `V_a / d_a^2` (Eqs. 19, 22, 25);
//! - the constrained modulus `M_oed` from the dry reload's interior gauge (grains at 20-35 %
//!   and 65-80 % of `H`) at the end of its hold (one ramp after the ramp it is the same
//!   within 1 %: the interior does not creep). The plate's own settlement is reported, not
//!   used: it adds the compliance of the plate's few contacts and of the rough top layer (an
//!   oedometer's bedding error, which creeps), which the pore pressure below does not feel;
//! - `K_f = rho_0 c_s^2`.
//!
//! Then `u0 = (q - preload) / (1 + n M_oed / K_f)`, `c_v = k / (rho_f |g| (1 / M_oed + n /
//! K_f))`, and the series of [`terzaghi`] at `H'`. The interior gauge's degree of
//! consolidation (its shortening beyond the undrained one, over the dry reload's drained
//! shortening) is compared with the series' mean over the gauge's part of the layer
//! ([`terzaghi::mean_pressure_ratio`]). Excess pore pressure is the SPH pressure less the
//! hydrostatic pressure below the free surface of the fluid's mass
//! (`crate::sph::excess_pressure`), row by row (rows of particles `dp` thick).
//!
//! Measured (committed dense deposit [`FIXTURE`], `c_s` = 500 m/s, [`PLATE_VISCOSITY`], `q`
//! = 10 kPa from a 2 kPa preload over 0.3 ms, seated under 15 kPa; `H` 41.3 mm, `n` 0.415,
//! `M_oed` 114 MPa, `delta` 3.68 mm):
//! - the pore pressure follows the series: the base's t50 and t10 are 1.010 and 1.013 of it
//!   at `H'` (0.84 at `H`), the mid-depth t50 1.00, the five profiles within 0.034 q; the
//!   consolidation takes 133 wave transit times;
//! - `u0` is 0.927 of the formula (6.25 against 6.74 kPa): the skeleton takes 22 % of the
//!   load at once, not 16 %. The interior gauge's strain at the ramp's end (1.6e-5) agrees
//!   with that `u0` through `M_oed`, but is 1.5 times the pore fluid's compression `n u0 /
//!   K_f`, while the held skeleton's drainage finds that storage right: where the difference
//!   goes is open;
//! - the interior gauge consolidates about twice slower than the series for its part of the
//!   layer (t50 2.0, t90 2.1), and at `T_v` 1.8 has 0.92 of the dry reload's shortening,
//!   though the pore pressure around it has dissipated on time: the wet skeleton's strain
//!   lags its effective stress, which the dry reload's does not. Open. The plate's
//!   settlement, bedding included, has t50 1.00 and t90 1.26.
//!
//! On the loose quick
//! fixture (porosity 0.45) the seating itself failed: under 15 kPa its grains moved at
//! 0.1-0.3 m/s after 30 ms and the plate kept sinking, and a plate that met it at speed in the
//! fluid liquefied it.

pub mod boundary;
pub mod drainage;
pub mod report;
mod seating;
pub mod terzaghi;

use crate::dem::{Servo, Wall, WallMotion};
use crate::scenario::deposit::Deposit;
use crate::scenario::saturated::Saturation;
use crate::step::{CouplingError, GrainMotion};
use glam::DVec3;
use seating::{dry_reload, interior_gauge, seat};

/// The time factors of the profiles compared with the series.
pub const PROFILE_TIMES: [f64; 5] = [0.05, 0.1, 0.2, 0.5, 1.0];

/// What to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConsolidationPlan {
    /// Damped fluid relaxation with the grains held (s).
    pub relax: f64,
    /// The plate's preload (Pa) and the time the freed grains settle under it (s).
    pub preload: f64,
    pub preload_time: f64,
    /// The surcharge `q` (Pa) and its linear ramp (s).
    pub surcharge: f64,
    pub ramp: f64,
    /// Longest time after the ramp's start (s).
    pub max_duration: f64,
    /// Record every this many steps.
    pub every: u64,
    /// The plate's largest speed (m/s).
    pub max_speed: f64,
    /// How long the plate is seated on the dry skeleton (s), under `seat_stress` (Pa, the
    /// skeleton's largest past stress: at least `surcharge`, so that the loading is a reload),
    /// then as long again under the preload.
    pub seat_time: f64,
    pub seat_stress: f64,
    /// How long the dry reload that measures `M_oed` holds `q` after its ramp (s).
    pub dry_time: f64,
}

/// The deposit the validation consolidates by default: 2,200 blocks in a 20 x 20 mm periodic
/// column, settled at 30 g with friction 0.1 (`quicksand deposit --grains 2200 --side-x 20
/// --side-y 20 --friction 0.1`: slab porosity 0.399, coordination 5.5, 42.1 mm high) and
/// re-settled under buoyancy with Table 1's friction (`quicksand resettle ... --steps
/// 60000`). A dense skeleton: the loose quick fixture (porosity 0.45) collapsed under the
/// seating plate, its grains at 0.1-0.3 m/s after 30 ms under 15 kPa.
pub const FIXTURE: &str = "fixtures/deposit_dense_2200.json";

/// The plate case's viscosity (Pa s, model): five times the paper's, so that the 0.3 ms ramp
/// is 4 % of the consolidation time (at the paper's 0.6 Pa s the top drained during the
/// ramp and no `u0` could be measured) and that time over 150 wave transit times.
pub const PLATE_VISCOSITY: f64 = 3.0;

/// The fluid of the case at speed of sound `c_s` (m/s): the paper's, 30 g, with the SPH step
/// inside the porous CFL limit `0.25 h sqrt(n) / c_s` and the lists' skin zero (the 20 mm
/// periodic side leaves none above `2 x 2h`).
pub fn saturation(c_s: f64) -> Saturation {
    let mut s = Saturation::paper();
    s.sph.c_s = c_s;
    s.sph.skin = 0.0;
    s.max_split = 16;
    if c_s > 500.0 {
        s.dt_dem = 3e-7;
        s.substeps = 2;
    }
    s
}

/// The grains' total volume (m^3) and the drag's mean diameter (m), the volume-weighted
/// harmonic-square mean `d^2 = sum V_a / sum (V_a / d_a^2)` (module doc), of grains of these
/// shapes.
pub fn solids_and_diameter(shapes: &[u32], library: &crate::dem::ShapeLibrary) -> (f64, f64) {
    let (solids, harmonic) = shapes.iter().fold((0.0, 0.0), |(v, hm), &s| {
        let shape = &library.shapes()[s as usize];
        let (va, da) = (shape.volume(), shape.equivalent_diameter());
        (v + va, hm + va / (da * da))
    });
    (solids, (solids / harmonic).sqrt())
}

/// Hydraulic conductivity (m/s) from the Ergun linear term of Eq. 22 at porosity `n`, mean
/// diameter `d` (m), unit weight `rho_f |g|` (N/m^3) and viscosity `mu` (Pa s):
/// `kappa rho_f |g| / mu`, `kappa = n^3 d^2 / (150 (1 - n)^2)`.
pub fn ergun_conductivity(n: f64, d: f64, unit_weight: f64, mu: f64) -> f64 {
    n.powi(3) * d * d / (150.0 * (1.0 - n).powi(2)) * unit_weight / mu
}

impl ConsolidationPlan {
    /// The validation's plan: seated dry under 15 kPa, then loaded from a 2 kPa preload to
    /// `q` = 10 kPa over 0.3 ms, held for at most 14 ms (at [`PLATE_VISCOSITY`], `T_v` about
    /// 1.8 at the drained boundary: the base is below 3 % of `u0`).
    pub fn full() -> ConsolidationPlan {
        ConsolidationPlan {
            relax: 0.001,
            preload: 2e3,
            preload_time: 0.001,
            surcharge: 10e3,
            ramp: 3e-4,
            max_duration: 0.014,
            every: 20,
            max_speed: 0.05,
            seat_time: 0.015,
            seat_stress: 15e3,
            dry_time: 0.004,
        }
    }
}

/// One record after loading began.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Time since the ramp's midpoint (s).
    pub t: f64,
    /// Plate settlement since loading began (m), and the stress the grains put on it (Pa).
    pub settlement: f64,
    pub plate_stress: f64,
    /// The interior gauge's shortening since loading began (m).
    pub gauge: f64,
    /// Excess pore pressure per row (Pa), base row first.
    pub excess: Vec<f64>,
    /// The fluid's largest speed (m/s).
    pub fluid_speed: f64,
}

/// The measured response and the closed form's inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct ConsolidationResult {
    pub grains: usize,
    pub fluid_particles: usize,
    pub surcharge: f64,
    /// The preload the plate held before the load step (Pa).
    pub preload: f64,
    pub sound_speed: f64,
    pub viscosity: f64,
    /// Layer height (m), porosity, the drag's mean diameter (m).
    pub height: f64,
    pub porosity: f64,
    pub diameter: f64,
    /// Hydraulic conductivity (m/s), constrained modulus (Pa) of the dry reload from its
    /// interior gauge, fluid bulk modulus (Pa).
    pub conductivity: f64,
    pub modulus: f64,
    /// The dry reload's modulus from the plate's settlement, `(q - preload) H / s` (Pa).
    pub plate_modulus: f64,
    /// The dry reload's settlement over the second half of its hold, over its whole.
    pub dry_creep: f64,
    /// The grains' largest speed at the end of the seating (m/s).
    pub seat_speed: f64,
    /// The constrained modulus from the dry reload's plate settlement one ramp after its
    /// ramp (Pa).
    pub early_modulus: f64,
    /// The constrained modulus from the dry reload's interior gauge one ramp after its ramp
    /// (Pa): equal to `modulus` if the interior does not creep (the plate's settlement does).
    pub instant_modulus: f64,
    /// The constrained modulus from the saturated run's own plate settlement under `q` at its
    /// end (Pa): equal to `plate_modulus` once drained, if the skeleton is the same wet and
    /// dry.
    pub wet_modulus: f64,
    pub bulk_modulus: f64,
    /// `c_v` (m^2/s), and the time `H^2 / c_v` (s).
    pub cv: f64,
    pub time_scale: f64,
    /// How far below `H` the layer is drained (m): 0 from [`run`]; the command sets the
    /// depth [`boundary`] measures, and every comparison with the series then takes the
    /// layer `H' = H - drained_depth`.
    pub drained_depth: f64,
    /// The interior gauge's two mean heights at loading (m), its length then (m), and the
    /// shortening the dry reload's strain gives it once drained (m).
    pub gauge_marks: (f64, f64),
    pub gauge_length: f64,
    pub gauge_final: f64,
    /// The undrained wave transit time `H / sqrt((M + K_f / n) / rho_sat)` (s).
    pub transit: f64,
    /// Row mid-heights (m) and their initial vertical effective stress (Pa).
    pub rows: Vec<f64>,
    pub sigma_v: Vec<f64>,
    /// Rows below the top two grain layers (compared with the series).
    pub compared_rows: usize,
    pub records: Vec<Record>,
}

impl ConsolidationResult {
    /// `u0` from the formula, `(q - preload) / (1 + n M_oed / K_f)` (Pa): the preload was
    /// applied and drained before, so the load step is the increment.
    pub fn u0_formula(&self) -> f64 {
        (self.surcharge - self.preload) / (1.0 + self.porosity * self.modulus / self.bulk_modulus)
    }

    /// The height of the drained boundary, `H' = H - drained_depth` (m).
    pub fn top(&self) -> f64 {
        self.height - self.drained_depth
    }

    /// `H'^2 / c_v` (s).
    pub fn scale(&self) -> f64 {
        self.top().powi(2) / self.cv
    }

    /// The series at row `k`, time `t` (s), for an initial pressure `u0` (Pa).
    pub fn series(&self, k: usize, t: f64, u0: f64) -> f64 {
        u0 * terzaghi::pressure_ratio(self.rows[k] / self.top(), self.tv(t))
    }

    /// The time factor of time `t` (s), at `H'`.
    pub fn tv(&self, t: f64) -> f64 {
        (t / self.scale()).max(0.0)
    }

    /// The measured `u0` (Pa): over the records from the ramp's end to one ramp after it, the
    /// mean excess of the compared rows that the series says still hold at least 99 % of
    /// their initial pressure at that moment (NaN if none does).
    pub fn u0_measured(&self, ramp: f64) -> f64 {
        let window: Vec<f64> = self
            .records
            .iter()
            .filter(|r| r.t >= 0.5 * ramp && r.t <= 1.5 * ramp)
            .filter_map(|r| {
                let held: Vec<f64> = (0..self.compared_rows)
                    .filter(|&k| {
                        terzaghi::pressure_ratio(self.rows[k] / self.top(), self.tv(r.t)) >= 0.99
                    })
                    .map(|k| r.excess[k])
                    .collect();
                (!held.is_empty()).then(|| held.iter().sum::<f64>() / held.len() as f64)
            })
            .collect();
        if window.is_empty() {
            f64::NAN
        } else {
            window.iter().sum::<f64>() / window.len() as f64
        }
    }

    /// The first time (s) row `k`'s excess falls to `fraction` of `u0` (linear between
    /// records), after the ramp.
    pub fn time_to(&self, k: usize, fraction: f64, u0: f64) -> f64 {
        let target = fraction * u0;
        let mut last: Option<(f64, f64)> = None;
        for r in self.records.iter().filter(|r| r.t > 0.0) {
            let u = r.excess[k];
            if let Some((t0, u0p)) = last
                && u0p > target
                && u <= target
            {
                return t0 + (r.t - t0) * (u0p - target) / (u0p - u);
            }
            last = Some((r.t, u));
        }
        f64::NAN
    }

    /// The first time (s) the plate's degree of settlement reaches `degree`: settlement
    /// beyond the instant (undrained) one at the ramp's end, over its last value.
    pub fn settlement_time(&self, degree: f64, ramp: f64) -> f64 {
        let s_f = self.records.last().map_or(0.0, |r| r.settlement);
        self.degree_time(|r| r.settlement, s_f, degree, ramp)
    }

    /// The first time (s) the interior gauge's degree of consolidation reaches `degree`: its
    /// shortening beyond the instant one at the ramp's end, over the drained shortening the
    /// dry reload gives it less that instant one.
    pub fn gauge_time(&self, degree: f64, ramp: f64) -> f64 {
        self.degree_time(|r| r.gauge, self.gauge_final, degree, ramp)
    }

    /// The first time (s) `measure` of the records, from its value at the ramp's end to
    /// `last`, goes `degree` of the way (linear between records).
    fn degree_time(&self, measure: fn(&Record) -> f64, last: f64, degree: f64, ramp: f64) -> f64 {
        let s_i = self
            .records
            .iter()
            .find(|r| r.t >= 0.5 * ramp)
            .map_or(0.0, measure);
        let target = s_i + degree * (last - s_i);
        let mut prev: Option<(f64, f64)> = None;
        for r in self.records.iter().filter(|r| r.t >= 0.5 * ramp) {
            let s = measure(r);
            if let Some((t0, s0)) = prev
                && s0 < target
                && s >= target
            {
                return t0 + (r.t - t0) * (target - s0) / (s - s0);
            }
            prev = Some((r.t, s));
        }
        f64::NAN
    }
}

/// Runs the case on `deposit` under `saturation` (its fluid's viscosity and speed of sound
/// are the case's), calling `progress` with the time since loading and the base's excess
/// pore pressure at each record.
pub fn run(
    deposit: &Deposit,
    saturation: &Saturation,
    plan: &ConsolidationPlan,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<ConsolidationResult, CouplingError> {
    let l = deposit.domain.lengths();
    let area = l.x * l.y;
    let servo_at = |stress, max_speed| Servo {
        stress,
        area,
        relaxation: 0.5,
        max_speed,
    };
    // The approach under the preload is fast; the loading is held to `max_speed`.
    let servo = |stress| servo_at(stress, plan.max_speed);
    // Seat the plate on the dry skeleton first, under the buoyant gravity the grains feel
    // in their fluid (a lab oedometer's cap is seated before the cell is flooded): a random
    // packing's surface is rough by about a grain, and the plate flattens it only after
    // travelling most of a diameter, which in the fluid would be a loading of its own; a
    // plate that met the loose packing at speed in the fluid liquefied it (excess pore
    // pressure of the grains' whole buoyant weight under a 1 kPa plate). Seating under
    // `seat_stress` >= q makes the loading a reload, on which the skeleton is nearly linear,
    // as Terzaghi's layer is.
    let (seated, plate_z, seat_speed) = seat(
        deposit,
        saturation,
        servo_at(plan.preload, 0.2),
        plan.seat_stress,
        plan.seat_time,
    )?;
    let deposit = &seated;
    // `M_oed` from the same skeleton's drained reload to `q`, dry.
    let reload = dry_reload(
        deposit,
        saturation,
        servo(plan.preload),
        plate_z,
        plan.surcharge,
        (plan.ramp, plan.dry_time),
    )?;
    let plate = Wall::new(
        -DVec3::Z,
        DVec3::new(0.0, 0.0, plate_z),
        WallMotion::Servo(servo(plan.preload)),
    )?;
    let (mut sim, surface) = saturation.build_with_walls(deposit, GrainMotion::Held, &[plate])?;
    let damp = (-sim.dt() / 2e-4).exp();
    while sim.time() < plan.relax {
        sim.step()?;
        sim.fluid_mut().velocity.iter_mut().for_each(|v| *v *= damp);
    }
    sim.set_grain_motion(GrainMotion::Free);
    let gauge = interior_gauge(sim.dem(), sim.dem().walls()[1].point.z);
    let mut gauge_at_load = gauge.length(sim.dem());
    sim.dem_mut().walls_mut()[1].motion = WallMotion::Servo(servo(plan.preload));
    let sph = *sim.solver().params();
    let dp = sph.dp;
    let g = sph.gravity.length();
    let height = sim.dem().walls()[1].point.z;
    let plate0 = height;
    // Rows wholly below the plate, by height at loading.
    let nrows = (height / dp).floor() as usize;
    let mut rows: Vec<Vec<usize>> = vec![Vec::new(); nrows];
    for (i, x) in sim.fluid().position.iter().enumerate() {
        let k = (x.z / dp).floor();
        if k >= 0.0 && (k as usize) < nrows {
            rows[k as usize].push(i);
        }
    }
    let heights: Vec<f64> = (0..nrows).map(|k| (k as f64 + 0.5) * dp).collect();
    let sigma_v: Vec<f64> = heights
        .iter()
        .map(|&z| sim.buoyant_weight_above(z, g, sph.rho0) / area)
        .collect();
    let (solids, diameter) = solids_and_diameter(&sim.dem().state().shape, sim.dem().library());
    let porosity = 1.0 - solids / (area * height);
    let mean_d = diameter;
    let compared_rows = heights
        .iter()
        .filter(|&&z| z + 0.5 * dp <= height - 2.0 * mean_d)
        .count();
    // Free under the preload, then load: ramp, then hold until the base has drained.
    let t_load = sim.time() + plan.preload_time;
    let mid = t_load + 0.5 * plan.ramp;
    let mut records = Vec::new();
    let mut peak: f64 = 0.0;
    let mut settled_at_load = 0.0;
    loop {
        let t = sim.time() - t_load;
        if t < 0.0 {
            settled_at_load = plate0 - sim.dem().walls()[1].point.z;
            gauge_at_load = gauge.length(sim.dem());
        }
        let stress =
            plan.preload + (plan.surcharge - plan.preload) * (t / plan.ramp).clamp(0.0, 1.0);
        sim.dem_mut().walls_mut()[1].motion = WallMotion::Servo(servo(stress));
        sim.step()?;
        if !(sim.steps()).is_multiple_of(plan.every) {
            continue;
        }
        let excess = crate::measure::set_excess(&sim, &rows, surface);
        let wall = &sim.dem().walls()[1];
        let push = sim.dem().wall_forces()[1].z;
        let r = Record {
            t: sim.time() - mid,
            settlement: plate0 - wall.point.z,
            plate_stress: push / area,
            gauge: gauge_at_load - gauge.length(sim.dem()),
            fluid_speed: sim.fluid().max_speed(),
            excess,
        };
        progress(r.t, r.excess[0]);
        if t >= 0.0 {
            peak = peak.max(r.excess[0]);
        }
        let drained = t > plan.ramp && peak > 0.1 * plan.surcharge && r.excess[0] < 0.01 * peak;
        records.push(r);
        if drained || t >= plan.max_duration {
            break;
        }
    }
    let last = records.last().map_or(0.0, |r| r.settlement);
    let step = plan.surcharge - plan.preload;
    // The interior gauge's modulus: the plate's settlement adds the compliance of its own
    // few contacts and of the rough top layer (an oedometer's bedding error), which the pore
    // pressure of the layer below does not feel.
    let modulus = step / reload.strain.max(1e-300);
    let plate_modulus = step * height / reload.end.max(1e-300);
    let wet_modulus = step * height / (last - settled_at_load).max(1e-300);
    let bulk_modulus = sph.rho0 * sph.c_s * sph.c_s;
    let conductivity = ergun_conductivity(porosity, diameter, sph.rho0 * g, sph.mu);
    let cv = conductivity / (sph.rho0 * g * (1.0 / modulus + porosity / bulk_modulus));
    let rho_sat = {
        let st = sim.dem().state();
        (st.mass.iter().sum::<f64>() + sph.rho0 * porosity * area * height) / (area * height)
    };
    let transit = height / ((modulus + bulk_modulus / porosity) / rho_sat).sqrt();
    Ok(ConsolidationResult {
        grains: sim.dem().state().len(),
        fluid_particles: sim.fluid().len(),
        surcharge: plan.surcharge,
        preload: plan.preload,
        sound_speed: sph.c_s,
        viscosity: sph.mu,
        height,
        porosity,
        diameter,
        conductivity,
        modulus,
        dry_creep: (reload.end - reload.mid) / reload.end,
        plate_modulus,
        seat_speed,
        early_modulus: step * height / reload.early.max(1e-300),
        instant_modulus: step / reload.early_strain.max(1e-300),
        wet_modulus,
        bulk_modulus,
        cv,
        time_scale: height * height / cv,
        drained_depth: 0.0,
        gauge_marks: gauge.marks,
        gauge_length: gauge_at_load,
        gauge_final: reload.strain * gauge_at_load,
        transit,
        rows: heights,
        sigma_v,
        compared_rows,
        records,
    })
}

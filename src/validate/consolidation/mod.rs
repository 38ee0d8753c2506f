//! `quicksand validate consolidation`: Terzaghi's one-dimensional consolidation of the
//! saturated deposit (NOTES "Drainage and consolidation"), drained at its top, impermeable at
//! its base, at 30 g, under a surcharge `q` that a load-controlled plate on the grains applies
//! ([`crate::dem::Servo`]; the fluid does not see the plate, so the top drains freely into the
//! water above).
//!
//! Procedure: saturate ([`Saturation::build_with_walls`]), relax the fluid with the grains
//! held (damped, as `static_deposit` does), release the grains under a small preload of the
//! plate, then ramp the plate's stress to `q` over a few wave transit times (a step load would
//! ring: Terzaghi assumes quasi-static loading) and hold it until the base's excess pore
//! pressure has fallen below 1 % of its peak. Time zero of the comparison is the ramp's
//! midpoint.
//!
//! Everything the closed form needs is measured on the run, not set:
//! - the layer's height `H`: the plate's height at loading;
//! - its porosity `n`: the grains' volume over `A H`;
//! - hydraulic conductivity `k = kappa rho_f |g| / mu` with the Ergun linear term
//!   `kappa = n^3 d^2 / (150 (1 - n)^2)`, the diameter `d` the volume-weighted harmonic-square
//!   mean `d^2 = sum V_a / sum (V_a / d_a^2)`: that is the mean the model's own drag sums to,
//!   since each grain's linear drag per unit volume goes as `V_a / d_a^2` (Eqs. 19, 22, 25);
//! - the constrained modulus `M_oed = q H / s`, `s` the plate's settlement when drained;
//! - `K_f = rho_0 c_s^2`.
//!
//! Then `u0 = q / (1 + n M_oed / K_f)`, `c_v = k / (rho_f |g| (1 / M_oed + n / K_f))`, and
//! the series of [`terzaghi`]. Excess pore pressure is the SPH pressure less the hydrostatic
//! pressure below the free surface of the fluid's mass (`crate::sph::excess_pressure`), row
//! by row (rows of particles `dp` thick, by their height at loading).
//!
//! # Status: not a validation yet
//!
//! The runner works; the committed deposit does not yet consolidate as Terzaghi's layer does,
//! so no command runs it and nothing checks it against the series (the series itself is
//! tested in [`terzaghi`]). What was measured on the 1,200-block deposit, `mu` = 1.8 Pa s,
//! `c_s` = 500 m/s, `q` = 10 kPa over a 0.3 ms ramp, plate seated dry under 2 kPa for 30 ms:
//! - unseated, the plate travelled most of a grain diameter at its speed limit under 0-600 Pa
//!   before it carried any load (the packing's rough top); that is why it is seated first;
//! - seated, the plate held 9.2-9.95 kPa after the ramp, `H` = 18.3 mm, porosity 0.486,
//!   `k` = 2.0e-3 m/s, and the settlement's t50 and t90 came out 1.11 and 0.89 times
//!   Terzaghi's with `M_oed` = 6.7 MPa from the settlement at 7 ms, which was still creeping;
//! - but the base's excess pore pressure peaked at 5.3 kPa, about half of `u0 = q / (1 + n
//!   M / K_f)` = 9.9 kPa, and had halved again 0.4 ms later: the undrained response, the
//!   contraction-to-pore-pressure mechanism of liquefaction, is about half what it should be.
//!   Its cause (drainage through the kernel's 10 mm support in an 18 mm column, the
//!   porosity's smoothing by Eq. 10, or the coupling itself) is the next thing to find, on a
//!   taller column.

pub mod terzaghi;

use crate::dem::{Servo, Wall, WallMotion};
use crate::scenario::deposit::Deposit;
use crate::scenario::saturated::Saturation;
use crate::step::{CouplingError, GrainMotion};
use glam::DVec3;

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
    /// How long the plate is seated under the preload on the dry skeleton (s).
    pub seat_time: f64,
}

/// `deposit` with a load plate seated on it: DEM only, under `g (1 - rho_f / rho_s)`, the
/// plate `servo` started a bounding radius above the grains and run for `time` (s), then the
/// grains brought to rest with their contact history kept. Returns the deposit and the
/// plate's height (m).
fn seat(
    deposit: &Deposit,
    saturation: &Saturation,
    servo: Servo,
    time: f64,
) -> Result<(Deposit, f64), CouplingError> {
    let plate = Wall::new(
        -DVec3::Z,
        DVec3::new(0.0, 0.0, deposit.report.height + 1e-5),
        WallMotion::Servo(servo),
    )?;
    let gravity = saturation.buoyant_gravity(deposit);
    let mut dem = saturation.grains(deposit, deposit.domain, gravity, 0.0, &[plate])?;
    dem.steps((time / saturation.dt_dem).round() as u64);
    let state = crate::scenario::saturated::at_rest(&dem);
    let z = dem.walls()[1].point.z;
    Ok((
        Deposit {
            state,
            contacts: dem.saved_contacts(),
            ..deposit.clone()
        },
        z,
    ))
}

/// One record after loading began.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Time since the ramp's midpoint (s).
    pub t: f64,
    /// Plate settlement since loading began (m), and the stress the grains put on it (Pa).
    pub settlement: f64,
    pub plate_stress: f64,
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
    pub sound_speed: f64,
    pub viscosity: f64,
    /// Layer height (m), porosity, the drag's mean diameter (m).
    pub height: f64,
    pub porosity: f64,
    pub diameter: f64,
    /// Hydraulic conductivity (m/s), constrained modulus (Pa), fluid bulk modulus (Pa).
    pub conductivity: f64,
    pub modulus: f64,
    pub bulk_modulus: f64,
    /// `c_v` (m^2/s), and the time `H^2 / c_v` (s).
    pub cv: f64,
    pub time_scale: f64,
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
    /// `u0` from the formula, `q / (1 + n M / K_f)` (Pa).
    pub fn u0_formula(&self) -> f64 {
        self.surcharge / (1.0 + self.porosity * self.modulus / self.bulk_modulus)
    }

    /// The series at row `k`, time `t` (s), for an initial pressure `u0` (Pa).
    pub fn series(&self, k: usize, t: f64, u0: f64) -> f64 {
        u0 * terzaghi::pressure_ratio(self.rows[k] / self.height, self.tv(t))
    }

    /// The time factor of time `t` (s).
    pub fn tv(&self, t: f64) -> f64 {
        (t / self.time_scale).max(0.0)
    }

    /// The measured `u0` (Pa): the mean excess of the compared rows while the series says
    /// every one of them still holds at least 99 % of `u0` (from the ramp's end).
    pub fn u0_measured(&self, ramp: f64) -> f64 {
        let rows = self.compared_rows.max(1);
        let top = self.rows[rows - 1] / self.height;
        let until = terzaghi::time_factor_at(top, 0.99) * self.time_scale;
        let window: Vec<f64> = self
            .records
            .iter()
            .filter(|r| r.t >= 0.5 * ramp && r.t <= until.max(0.5 * ramp))
            .map(|r| r.excess[..rows].iter().sum::<f64>() / rows as f64)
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

    /// The first time (s) the degree of settlement reaches `degree`: settlement beyond the
    /// instant (undrained) one at the ramp's end, over its final value.
    pub fn settlement_time(&self, degree: f64, ramp: f64) -> f64 {
        let s_i = self
            .records
            .iter()
            .find(|r| r.t >= 0.5 * ramp)
            .map_or(0.0, |r| r.settlement);
        let s_f = self.records.last().map_or(0.0, |r| r.settlement);
        let target = s_i + degree * (s_f - s_i);
        let mut last: Option<(f64, f64)> = None;
        for r in self.records.iter().filter(|r| r.t >= 0.5 * ramp) {
            if let Some((t0, s0)) = last
                && s0 < target
                && r.settlement >= target
            {
                return t0 + (r.t - t0) * (target - s0) / (r.settlement - s0);
            }
            last = Some((r.t, r.settlement));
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
    // travelling most of a diameter, which in the fluid would be a loading of its own.
    let seat_time = plan.seat_time;
    let (seated, plate_z) = seat(deposit, saturation, servo_at(plan.preload, 0.05), seat_time)?;
    let deposit = &seated;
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
    sim.dem_mut().walls_mut()[1].motion = WallMotion::Servo(servo(plan.preload));
    let t_pre = sim.time();
    while sim.time() - t_pre < plan.preload_time {
        sim.step()?;
    }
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
    let (solids, harmonic) = {
        let st = sim.dem().state();
        let lib = sim.dem().library();
        st.shape.iter().fold((0.0, 0.0), |(v, hm), &s| {
            let shape = &lib.shapes()[s as usize];
            let (va, da) = (shape.volume(), shape.equivalent_diameter());
            (v + va, hm + va / (da * da))
        })
    };
    let porosity = 1.0 - solids / (area * height);
    let diameter = (solids / harmonic).sqrt();
    let mean_d = diameter;
    let compared_rows = heights
        .iter()
        .filter(|&&z| z + 0.5 * dp <= height - 2.0 * mean_d)
        .count();
    // Load: ramp, then hold until the base has drained.
    let t_load = sim.time();
    let mid = t_load + 0.5 * plan.ramp;
    let mut records = Vec::new();
    let mut peak: f64 = 0.0;
    loop {
        let t = sim.time() - t_load;
        let stress = plan.preload + (plan.surcharge - plan.preload) * (t / plan.ramp).min(1.0);
        sim.dem_mut().walls_mut()[1].motion = WallMotion::Servo(servo(stress));
        sim.step()?;
        if !(sim.steps()).is_multiple_of(plan.every) {
            continue;
        }
        let excess = crate::validate::static_deposit::row_excess(&sim, &rows, surface);
        let wall = &sim.dem().walls()[1];
        let push = sim.dem().wall_forces()[1].z;
        let r = Record {
            t: sim.time() - mid,
            settlement: plate0 - wall.point.z,
            plate_stress: push / area,
            fluid_speed: sim.fluid().max_speed(),
            excess,
        };
        progress(r.t, r.excess[0]);
        peak = peak.max(r.excess[0]);
        let drained = t > plan.ramp && peak > 0.1 * plan.surcharge && r.excess[0] < 0.01 * peak;
        records.push(r);
        if drained || t >= plan.max_duration {
            break;
        }
    }
    let last = records.last().map_or(0.0, |r| r.settlement);
    let modulus = plan.surcharge * height / last.max(1e-300);
    let bulk_modulus = sph.rho0 * sph.c_s * sph.c_s;
    let kappa = porosity.powi(3) * diameter * diameter / (150.0 * (1.0 - porosity).powi(2));
    let conductivity = kappa * sph.rho0 * g / sph.mu;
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
        sound_speed: sph.c_s,
        viscosity: sph.mu,
        height,
        porosity,
        diameter,
        conductivity,
        modulus,
        bulk_modulus,
        cv,
        time_scale: height * height / cv,
        transit,
        rows: heights,
        sigma_v,
        compared_rows,
        records,
    })
}

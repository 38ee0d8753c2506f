//! The pore fluid's own consolidation: a saturated deposit whose grains are held, given a
//! uniform excess pore pressure `u0` in its pores at once, drains through its top. With a
//! rigid skeleton (`M_oed` infinite) Terzaghi's equation still holds, with the storage of the
//! compressible pore fluid alone: `c_v = k K_f / (rho_f |g| n)`. So this checks, apart from
//! any property of the skeleton, that the excess pore pressure diffuses through the model's
//! drag at the rate of the hydraulic conductivity `k` that [`super`] takes from the Ergun
//! linear term (Eq. 22): a drag, a porosity weighting or a pressure gradient that differed
//! from the continuum's by a factor would move every time here by that factor.
//!
//! Layer height: the height `H = V_s / ((1 - n) A)` of a uniform layer at the slab porosity
//! `n` (clear of base and surface) that holds every grain's volume `V_s`; the rough top
//! grain layer, half solid, lies across it. Excess pore pressure is raised by `u0` in every
//! fluid particle below the highest grain top, by inverting the equation of state.
//!
//! The layer is drained below `H`, at `H' = H - delta`, with `delta` fitted to columns of
//! several heights ([`super::boundary`], which says why): the checks compare with the series
//! at `H'` and the Ergun `k`, and report the times against `H` beside them. Measured at
//! 6 Pa s: the whole 40.1 mm column's base t50 and t10 are 0.83 and 0.81 of Terzaghi's at
//! `H`, and 1.00 and 0.99 at `H'` (`delta` = 3.68 mm); at c_s 1,000 m/s, where `c_v` is four
//! times, 0.99 and 0.98 at `H'`. The profiles at `H'` are within 0.087 `u0` at 500 m/s; at
//! 1,000 m/s the drainage takes 31 wave transit times and the early profiles (`T_v` 0.05-0.2)
//! still ring with the waves of the sudden raise (0.18 `u0`, alternating row by row), so
//! there the times are checked and the profiles reported.

use super::PROFILE_TIMES;
use super::report::check;
use super::terzaghi;
use crate::io::IoError;
use crate::io::csv::write_csv;
use crate::io::plot::{Mark, Plot, Series, write_png};
use crate::measure::set_excess;
use crate::scenario::deposit::Deposit;
use crate::scenario::saturated::Saturation;
use crate::sph::Tait;
use crate::step::{CouplingError, GrainMotion};
use crate::validate::{Check, Summary};
use std::path::Path;

/// Allowed relative error of the base's times to 50 % and 10 % of `u0`.
pub const TIME_TOLERANCE: f64 = 0.05;
/// Allowed profile error below the top two grain layers, as a fraction of `u0`.
pub const PROFILE_TOLERANCE: f64 = 0.1;

/// The validation's viscosity (Pa s, model): ten times the paper's, so that the drainage
/// time of the rigid skeleton is about 50 wave transit times (Terzaghi assumes quasi-static
/// flow; at the paper's 0.6 Pa s it is five).
pub const VISCOSITY: f64 = 6.0;

/// What to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrainPlan {
    /// Damped relaxation of the fluid before the pressure is raised (s).
    pub relax: f64,
    /// The excess pore pressure raised at once (Pa).
    pub u0: f64,
    /// The run after it, in time factors `T_v`.
    pub until_tv: f64,
    /// Record every this many steps.
    pub every: u64,
    /// Stop earlier, once the base row has fallen to this fraction of `u0` (0: never).
    pub stop_fraction: f64,
}

impl DrainPlan {
    /// The validation's plan: 5 kPa raised after 0.5 ms of relaxation, run to `T_v` = 1
    /// (about 1.2 at the drained boundary, [`super::boundary`]).
    pub fn full() -> DrainPlan {
        DrainPlan {
            relax: 5e-4,
            u0: 5e3,
            until_tv: 1.0,
            every: 10,
            stop_fraction: 0.0,
        }
    }
}

/// The measured drainage and the closed form's inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Drainage {
    pub grains: usize,
    pub fluid_particles: usize,
    pub u0: f64,
    pub viscosity: f64,
    /// `|g|` (m/s^2) and `rho_0` (kg/m^3).
    pub gravity: f64,
    pub density: f64,
    /// Layer height (m), slab porosity, the drag's mean diameter (m), `k` (m/s), `K_f` (Pa).
    pub height: f64,
    pub porosity: f64,
    pub diameter: f64,
    pub conductivity: f64,
    pub bulk_modulus: f64,
    /// `c_v = k K_f / (rho_f |g| n)` (m^2/s) and `H^2 / c_v` (s).
    pub cv: f64,
    pub time_scale: f64,
    /// The wave transit time `H / sqrt(K_f / (n rho_f))` (s).
    pub transit: f64,
    /// The SPH smoothing length `h` (m).
    pub smoothing: f64,
    /// Row mid-heights (m) and how many lie below the top two grain layers.
    pub rows: Vec<f64>,
    pub compared_rows: usize,
    /// Records: time since the pressure was raised (s), excess per row (Pa).
    pub records: Vec<(f64, Vec<f64>)>,
}

/// Runs the case on `deposit` under `saturation`.
pub fn run(
    deposit: &Deposit,
    saturation: &Saturation,
    plan: &DrainPlan,
) -> Result<Drainage, CouplingError> {
    let (mut sim, surface) = saturation.build(deposit, GrainMotion::Held)?;
    let damp = (-sim.dt() / 2e-4).exp();
    while sim.time() < plan.relax {
        sim.step()?;
        sim.fluid_mut().velocity.iter_mut().for_each(|v| *v *= damp);
    }
    let sph = *sim.solver().params();
    let g = sph.gravity.length();
    let l = deposit.domain.lengths();
    let area = l.x * l.y;
    let (solids, diameter) = super::solids_and_diameter(&deposit.state.shape, &deposit.library);
    let porosity = deposit.report.porosity();
    let height = solids / ((1.0 - porosity) * area);
    let bulk_modulus = sph.rho0 * sph.c_s * sph.c_s;
    let conductivity = super::ergun_conductivity(porosity, diameter, sph.rho0 * g, sph.mu);
    let cv = conductivity * bulk_modulus / (sph.rho0 * g * porosity);
    let time_scale = height * height / cv;
    let transit = height / (bulk_modulus / (porosity * sph.rho0)).sqrt();
    let dp = sph.dp;
    let nrows = (height / dp).floor() as usize;
    let mut rows: Vec<Vec<usize>> = vec![Vec::new(); nrows];
    let eos = Tait::new(sph.rho0, sph.c_s);
    let top = deposit.report.height;
    {
        let f = sim.fluid_mut();
        for i in 0..f.position.len() {
            let z = f.position[i].z;
            if z < top {
                let rho = eos.density(eos.pressure(f.density[i]) + plan.u0);
                f.superficial_density[i] *= rho / f.density[i];
                f.density[i] = rho;
                f.pressure[i] = eos.pressure(rho);
            }
            let k = (z / dp).floor();
            if k >= 0.0 && (k as usize) < nrows {
                rows[k as usize].push(i);
            }
        }
        f.rates_valid = false;
    }
    let heights: Vec<f64> = (0..nrows).map(|k| (k as f64 + 0.5) * dp).collect();
    let compared_rows = heights
        .iter()
        .filter(|&&z| z + 0.5 * dp <= height - 2.0 * diameter)
        .count();
    let t0 = sim.time();
    let mut records = Vec::new();
    while sim.time() - t0 < plan.until_tv * time_scale {
        sim.step()?;
        if !sim.steps().is_multiple_of(plan.every) {
            continue;
        }
        let excess = set_excess(&sim, &rows, surface);
        let base: f64 = excess[0];
        records.push((sim.time() - t0, excess));
        if base <= plan.stop_fraction * plan.u0 {
            break;
        }
    }
    Ok(Drainage {
        grains: deposit.state.len(),
        fluid_particles: sim.fluid().len(),
        u0: plan.u0,
        viscosity: sph.mu,
        gravity: g,
        density: sph.rho0,
        height,
        porosity,
        diameter,
        conductivity,
        bulk_modulus,
        cv,
        time_scale,
        transit,
        smoothing: sph.h,
        rows: heights,
        compared_rows,
        records,
    })
}

impl Drainage {
    /// The series at row `k`, time `t` (s), for a layer drained at height `top` (m).
    pub fn series(&self, k: usize, t: f64, top: f64) -> f64 {
        self.u0 * terzaghi::pressure_ratio(self.rows[k] / top, t / self.scale(top))
    }

    /// `top^2 / c_v` (s): the time scale of a layer drained at height `top` (m).
    pub fn scale(&self, top: f64) -> f64 {
        self.time_scale * (top / self.height).powi(2)
    }

    /// The first time (s) row `k` falls to `fraction` of `u0` (linear between records; NaN
    /// if it does not within the run).
    pub fn time_to(&self, k: usize, fraction: f64) -> f64 {
        let target = fraction * self.u0;
        self.records
            .windows(2)
            .find(|w| w[0].1[k] > target && w[1].1[k] <= target)
            .map_or(f64::NAN, |w| {
                let (t0, u0) = (w[0].0, w[0].1[k]);
                let (t1, u1) = (w[1].0, w[1].1[k]);
                t0 + (t1 - t0) * (u0 - target) / (u0 - u1)
            })
    }

    /// Measured over Terzaghi's time for row `k` to fall to `fraction` of `u0`, for a layer
    /// drained at height `top` (m) with the Ergun `c_v`.
    pub fn time_ratio(&self, k: usize, fraction: f64, top: f64) -> f64 {
        let zeta = self.rows[k] / top;
        self.time_to(k, fraction) / (terzaghi::time_factor_at(zeta, fraction) * self.scale(top))
    }

    /// The record nearest time factor `tv` of a layer drained at `top` (m); `None` past the
    /// run's end.
    fn at(&self, tv: f64, top: f64) -> Option<&(f64, Vec<f64>)> {
        let t = tv * self.scale(top);
        let last = self.records.last()?;
        if t > last.0 * 1.001 {
            return None;
        }
        self.records
            .iter()
            .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
    }

    /// The largest `|u - series| / u0` over the compared rows at time factor `tv`, for a
    /// layer drained at `top` (m); NaN past the run's end.
    pub fn profile_error(&self, tv: f64, top: f64) -> f64 {
        self.at(tv, top).map_or(f64::NAN, |(t, u)| {
            (0..self.compared_rows)
                .map(|k| (u[k] - self.series(k, *t, top)).abs() / self.u0)
                .fold(0.0, super::report::worst)
        })
    }
}

/// The checks of one column drained at `depth` (m) below its layer height: the base's t50
/// and t10 against Terzaghi with the Ergun `c_v`, and the drainage time over the wave
/// transit time.
pub fn time_checks(d: &Drainage, depth: f64) -> Vec<Check> {
    let (lo, hi) = (1.0 - TIME_TOLERANCE, 1.0 + TIME_TOLERANCE);
    let top = d.height - depth;
    vec![
        check(
            "base t50 / Terzaghi's at H'",
            d.time_ratio(0, 0.5, top),
            lo,
            hi,
        ),
        check(
            "base t10 / Terzaghi's at H'",
            d.time_ratio(0, 0.1, top),
            lo,
            hi,
        ),
        check(
            "drainage time / wave transit time",
            d.time_scale / d.transit,
            20.0,
            f64::INFINITY,
        ),
    ]
}

/// The case's checks for one column drained at `depth` (m) below its layer height `H`
/// (`H' = H - depth`): [`time_checks`], and the five profiles if `profiles` (else their
/// error is a figure), with the figures, the times against `H` itself (the issue of
/// record's literal criterion) among them.
pub fn summary(d: &Drainage, depth: f64, profiles: bool) -> Summary {
    let top = d.height - depth;
    let worst_profile = PROFILE_TIMES
        .iter()
        .map(|&tv| d.profile_error(tv, top))
        .fold(0.0, super::report::worst);
    let mut checks = time_checks(d, depth);
    let profile = check(
        "largest |u - series at H'| / u0, five profiles",
        worst_profile,
        0.0,
        PROFILE_TOLERANCE,
    );
    let mut figures: Vec<(String, f64)> = Vec::new();
    if profiles {
        checks.push(profile);
    } else {
        figures.push((profile.name, profile.value));
    }
    let mid = d.compared_rows / 2;
    figures.extend([
        ("grains".into(), d.grains as f64),
        ("fluid particles".into(), d.fluid_particles as f64),
        ("u0 (Pa)".into(), d.u0),
        ("mu (Pa s)".into(), d.viscosity),
        ("H (m)".into(), d.height),
        ("H' = H - drained depth (m)".into(), top),
        ("slab porosity".into(), d.porosity),
        ("drag mean diameter (m)".into(), d.diameter),
        ("k, Ergun linear term (m/s)".into(), d.conductivity),
        ("c_v = k K_f / (rho_f g n) (m^2/s)".into(), d.cv),
        ("H^2 / c_v (s)".into(), d.time_scale),
        (
            "mid-depth t50 / Terzaghi's at H'".into(),
            d.time_ratio(mid, 0.5, top),
        ),
        (
            "base t50 / Terzaghi's at H".into(),
            d.time_ratio(0, 0.5, d.height),
        ),
        (
            "base t10 / Terzaghi's at H".into(),
            d.time_ratio(0, 0.1, d.height),
        ),
        (
            "mid-depth t50 / Terzaghi's at H".into(),
            d.time_ratio(mid, 0.5, d.height),
        ),
    ]);
    for tv in PROFILE_TIMES {
        figures.push((
            format!("largest |u - series at H| / u0 at T_v(H) = {tv}"),
            d.profile_error(tv, d.height),
        ));
    }
    Summary {
        case: "drainage".into(),
        checks,
        figures,
    }
}

/// Writes `drainage.csv` (every record), `drainage_profiles.png` (the profiles at
/// [`PROFILE_TIMES`] against the series of the layer drained at `depth` (m) below `H`) and
/// `drainage_base.png` (base, mid-depth and upper compared rows against time) into `dir`.
pub fn write(d: &Drainage, depth: f64, dir: &Path) -> Result<(), IoError> {
    let top = d.height - depth;
    crate::io::writable(&dir.join("drainage.csv"))?;
    let names: Vec<String> = d
        .rows
        .iter()
        .map(|z| format!("u_at_{:.1}mm_pa", z * 1e3))
        .collect();
    let mut header = vec!["t_s", "tv"];
    header.extend(names.iter().map(String::as_str));
    let table: Vec<Vec<f64>> = d
        .records
        .iter()
        .map(|(t, u)| {
            let mut row = vec![*t, t / d.time_scale];
            row.extend(u);
            row
        })
        .collect();
    write_csv(&dir.join("drainage.csv"), &header, &table)?;
    let mut profiles = Vec::new();
    for (c, &tv) in PROFILE_TIMES.iter().enumerate() {
        let Some((t, u)) = d.at(tv, top) else {
            continue;
        };
        profiles.push(Series {
            name: format!("T_v = {tv}"),
            points: (0..d.rows.len())
                .map(|k| (u[k] / d.u0, d.rows[k] / top))
                .collect(),
            mark: Mark::Points,
            colour: c,
        });
        profiles.push(Series {
            name: format!("Terzaghi, T_v = {tv}"),
            points: (0..=50)
                .map(|j| {
                    let zeta = j as f64 / 50.0;
                    (terzaghi::pressure_ratio(zeta, t / d.scale(top)), zeta)
                })
                .collect(),
            mark: Mark::Dashed,
            colour: c,
        });
    }
    write_png(
        &dir.join("drainage_profiles.png"),
        &Plot {
            title: "Held skeleton draining: excess pore pressure against Terzaghi".into(),
            x_label: "excess pore pressure / u0".into(),
            y_label: "height above the base / H'".into(),
            series: profiles,
            log_x: false,
            log_y: false,
        },
    )?;
    let mid = d.compared_rows / 2;
    let upper = d.compared_rows.saturating_sub(1);
    let mut series = Vec::new();
    for (c, k) in [0, mid, upper].into_iter().enumerate() {
        let label = format!("z = {:.1} mm", d.rows[k] * 1e3);
        series.push(Series {
            name: label.clone(),
            points: d.records.iter().map(|(t, u)| (t * 1e3, u[k])).collect(),
            mark: Mark::Line,
            colour: c,
        });
        series.push(Series {
            name: format!("Terzaghi, {label}"),
            points: d
                .records
                .iter()
                .map(|(t, _)| (t * 1e3, d.series(k, *t, top)))
                .collect(),
            mark: Mark::Dashed,
            colour: c,
        });
    }
    write_png(
        &dir.join("drainage_base.png"),
        &Plot {
            title: "Held skeleton draining: excess pore pressure against time".into(),
            x_label: "time (ms, model)".into(),
            y_label: "excess pore pressure (Pa)".into(),
            series,
            log_x: false,
            log_y: false,
        },
    )
}

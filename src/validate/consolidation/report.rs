//! What `quicksand validate consolidation` checks against Terzaghi, and the CSV and PNG it
//! writes.

use super::terzaghi;
use super::{ConsolidationPlan, ConsolidationResult, PROFILE_TIMES};
use crate::io::IoError;
use crate::io::csv::write_csv;
use crate::io::plot::{Mark, Plot, Series, write_png};
use crate::validate::{Check, Summary};
use std::path::Path;

/// Allowed relative error of `u0` and of the base's times to 50 % and 10 % of `u0`.
pub const TIME_TOLERANCE: f64 = 0.05;
/// Allowed profile error, as a fraction of `q`, below the top two grain layers.
pub const PROFILE_TOLERANCE: f64 = 0.1;
/// Allowed relative error of the settlement's t90.
pub const SETTLEMENT_TOLERANCE: f64 = 0.15;

impl ConsolidationResult {
    /// Measured over Terzaghi's time (s) for row `k`'s pressure to fall to `fraction` of
    /// `u0`, both from the ramp's midpoint, at `H'`.
    pub fn time_ratio(&self, k: usize, fraction: f64, u0: f64) -> f64 {
        let zeta = self.rows[k] / self.top();
        let closed = terzaghi::time_factor_at(zeta, fraction) * self.scale();
        self.time_to(k, fraction, u0) / closed
    }

    /// The record nearest time `t` (s).
    fn record_at(&self, t: f64) -> Option<&super::Record> {
        self.records
            .iter()
            .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
    }

    /// The largest `|u - series| / q` over the compared rows at each of [`PROFILE_TIMES`].
    pub fn profile_errors(&self, u0: f64) -> Vec<f64> {
        PROFILE_TIMES
            .iter()
            .map(|&tv| {
                let t = tv * self.scale();
                self.record_at(t).map_or(f64::NAN, |r| {
                    (0..self.compared_rows)
                        .map(|k| (r.excess[k] - self.series(k, r.t, u0)).abs() / self.surcharge)
                        .fold(0.0, worst)
                })
            })
            .collect()
    }

    /// The plate settlement's time (s) to degree `u`, over Terzaghi's at `H'`.
    pub fn settlement_ratio(&self, u: f64, ramp: f64) -> f64 {
        self.settlement_time(u, ramp) / (terzaghi::settlement_time_factor(u) * self.scale())
    }

    /// The interior gauge's time (s) to degree `u`, over Terzaghi's for its part of the layer
    /// at `H'` ([`terzaghi::gauge_time_factor`]).
    pub fn gauge_ratio(&self, u: f64, ramp: f64) -> f64 {
        let (a, b) = (
            self.gauge_marks.0 / self.top(),
            self.gauge_marks.1 / self.top(),
        );
        self.gauge_time(u, ramp) / (terzaghi::gauge_time_factor(a, b, u) * self.scale())
    }
}

/// The larger of two errors, NaN if either is: an error that could not be measured (no
/// `u0`, no record) must fail its check, not vanish into `f64::max`.
pub(super) fn worst(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// A check named `name` of `value` against `lo ..= hi`.
pub(super) fn check(name: &str, value: f64, lo: f64, hi: f64) -> Check {
    Check {
        name: name.into(),
        value,
        lo,
        hi,
    }
}

/// The checks of the case (the pore-pressure issue's figures) and its reported figures.
pub fn summary(r: &ConsolidationResult, plan: &ConsolidationPlan) -> Summary {
    let u0 = r.u0_measured(plan.ramp);
    let (lo, hi) = (1.0 - TIME_TOLERANCE, 1.0 + TIME_TOLERANCE);
    let mid = r.compared_rows / 2;
    let worst_profile = r.profile_errors(u0).into_iter().fold(0.0, worst);
    let above = (0..r.compared_rows).filter(|&k| u0 > r.sigma_v[k]).count();
    let largest_speed = r.records.iter().map(|x| x.fluid_speed).fold(0.0, f64::max);
    Summary {
        case: "consolidation".into(),
        checks: vec![
            check(
                "u0 / ((q - preload) / (1 + n M_oed / K_f))",
                u0 / r.u0_formula(),
                lo,
                hi,
            ),
            check(
                "base t50 / Terzaghi's at H'",
                r.time_ratio(0, 0.5, u0),
                lo,
                hi,
            ),
            check(
                "base t10 / Terzaghi's at H'",
                r.time_ratio(0, 0.1, u0),
                lo,
                hi,
            ),
            check(
                "largest |u - series at H'| / q, five profiles",
                worst_profile,
                0.0,
                PROFILE_TOLERANCE,
            ),
            check(
                "interior gauge's t90 / Terzaghi's for its part of the layer",
                r.gauge_ratio(0.9, plan.ramp),
                1.0 - SETTLEMENT_TOLERANCE,
                1.0 + SETTLEMENT_TOLERANCE,
            ),
            check(
                "consolidation time / wave transit time",
                r.time_scale / r.transit,
                20.0,
                f64::INFINITY,
            ),
        ],
        figures: vec![
            ("grains".into(), r.grains as f64),
            ("fluid particles".into(), r.fluid_particles as f64),
            ("q (Pa)".into(), r.surcharge),
            ("c_s (m/s)".into(), r.sound_speed),
            ("mu (Pa s)".into(), r.viscosity),
            ("H (m)".into(), r.height),
            ("drained depth below H (m)".into(), r.drained_depth),
            ("porosity".into(), r.porosity),
            ("drag mean diameter (m)".into(), r.diameter),
            ("k (m/s)".into(), r.conductivity),
            ("M_oed, dry reload, interior gauge (Pa)".into(), r.modulus),
            (
                "M_oed, dry reload, interior gauge one ramp after it (Pa)".into(),
                r.instant_modulus,
            ),
            (
                "M_oed, dry reload, plate settlement (Pa)".into(),
                r.plate_modulus,
            ),
            ("dry reload creep over its second half".into(), r.dry_creep),
            ("largest grain speed, seated (m/s)".into(), r.seat_speed),
            (
                "M_oed, dry reload one ramp after it (Pa)".into(),
                r.early_modulus,
            ),
            (
                "M_oed, wet plate settlement / dry plate".into(),
                r.wet_modulus / r.plate_modulus,
            ),
            ("K_f (Pa)".into(), r.bulk_modulus),
            ("c_v (m^2/s)".into(), r.cv),
            ("H^2 / c_v (s)".into(), r.time_scale),
            ("u0 measured (Pa)".into(), u0),
            ("u0 formula (Pa)".into(), r.u0_formula()),
            (
                "rows with u0 above sigma'_v, of compared".into(),
                above as f64 / r.compared_rows.max(1) as f64,
            ),
            (
                "mid-depth t50 / Terzaghi's at H'".into(),
                r.time_ratio(mid, 0.5, u0),
            ),
            (
                "interior gauge's t50 / Terzaghi's".into(),
                r.gauge_ratio(0.5, plan.ramp),
            ),
            (
                "plate settlement t50 / Terzaghi's at H'".into(),
                r.settlement_ratio(0.5, plan.ramp),
            ),
            (
                "plate settlement t90 / Terzaghi's at H'".into(),
                r.settlement_ratio(0.9, plan.ramp),
            ),
            (
                "interior gauge's shortening at the end / the dry reload's".into(),
                r.records.last().map_or(f64::NAN, |x| x.gauge) / r.gauge_final,
            ),
            ("largest fluid speed (m/s)".into(), largest_speed),
        ],
    }
}

/// Writes `history.csv` (every record), `profiles.csv` (measured and series at the five time
/// factors), `profiles.png`, `pressure.png` (base, mid-depth and upper compared rows against
/// time) and `settlement.png` (the plate's and the interior gauge's degree of settlement
/// against Terzaghi's) into `dir`.
pub fn write(r: &ConsolidationResult, plan: &ConsolidationPlan, dir: &Path) -> Result<(), IoError> {
    crate::io::writable(&dir.join("history.csv"))?;
    let u0 = r.u0_measured(plan.ramp);
    let row_names: Vec<String> = r
        .rows
        .iter()
        .map(|z| format!("u_at_{:.1}mm_pa", z * 1e3))
        .collect();
    let mut header = vec![
        "t_s",
        "tv",
        "settlement_m",
        "plate_stress_pa",
        "gauge_shortening_m",
        "fluid_speed_m_s",
    ];
    header.extend(row_names.iter().map(String::as_str));
    let rows: Vec<Vec<f64>> = r
        .records
        .iter()
        .map(|x| {
            let mut row = vec![
                x.t,
                r.tv(x.t),
                x.settlement,
                x.plate_stress,
                x.gauge,
                x.fluid_speed,
            ];
            row.extend(&x.excess);
            row
        })
        .collect();
    write_csv(&dir.join("history.csv"), &header, &rows)?;

    let mut header = vec!["z_m".to_string(), "sigma_v_pa".to_string()];
    let mut profiles = Vec::new();
    let mut plot = Plot {
        title: format!(
            "Excess pore pressure under q = {:.0} Pa against Terzaghi",
            r.surcharge
        ),
        x_label: "excess pore pressure / q".into(),
        y_label: "height above the base / H'".into(),
        series: Vec::new(),
        log_x: false,
        log_y: false,
    };
    for (c, &tv) in PROFILE_TIMES.iter().enumerate() {
        let t = tv * r.scale();
        let Some(rec) = r.record_at(t) else { continue };
        header.push(format!("u_tv{tv}_pa"));
        header.push(format!("series_tv{tv}_pa"));
        let measured: Vec<(f64, f64)> = (0..r.rows.len())
            .map(|k| (rec.excess[k] / r.surcharge, r.rows[k] / r.top()))
            .collect();
        let closed: Vec<(f64, f64)> = (0..=50)
            .map(|j| {
                let zeta = j as f64 / 50.0;
                (
                    u0 * terzaghi::pressure_ratio(zeta, r.tv(rec.t)) / r.surcharge,
                    zeta,
                )
            })
            .collect();
        profiles.push((rec, measured));
        plot.series.push(Series {
            name: format!("T_v = {tv}"),
            points: profiles.last().map(|p| p.1.clone()).unwrap_or_default(),
            mark: Mark::Points,
            colour: c,
        });
        plot.series.push(Series {
            name: format!("Terzaghi, T_v = {tv}"),
            points: closed,
            mark: Mark::Dashed,
            colour: c,
        });
    }
    let table: Vec<Vec<f64>> = (0..r.rows.len())
        .map(|k| {
            let mut row = vec![r.rows[k], r.sigma_v[k]];
            for (rec, _) in &profiles {
                row.push(rec.excess[k]);
                row.push(r.series(k, rec.t, u0));
            }
            row
        })
        .collect();
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(&dir.join("profiles.csv"), &header_refs, &table)?;
    write_png(&dir.join("profiles.png"), &plot)?;

    let mid = r.compared_rows / 2;
    let upper = r.compared_rows.saturating_sub(1);
    let mut series = Vec::new();
    for (c, k) in [0, mid, upper].into_iter().enumerate() {
        let label = format!("z = {:.1} mm", r.rows[k] * 1e3);
        series.push(Series {
            name: label.clone(),
            points: r.records.iter().map(|x| (x.t * 1e3, x.excess[k])).collect(),
            mark: Mark::Line,
            colour: c,
        });
        series.push(Series {
            name: format!("Terzaghi, {label}"),
            points: r
                .records
                .iter()
                .filter(|x| x.t > 0.0)
                .map(|x| (x.t * 1e3, r.series(k, x.t, u0)))
                .collect(),
            mark: Mark::Dashed,
            colour: c,
        });
    }
    let pressure = Plot {
        title: "Excess pore pressure against time (from the ramp's midpoint)".into(),
        x_label: "time (ms, model)".into(),
        y_label: "excess pore pressure (Pa)".into(),
        series,
        log_x: false,
        log_y: false,
    };
    write_png(&dir.join("pressure.png"), &pressure)?;

    let s_i = r
        .records
        .iter()
        .find(|x| x.t >= 0.5 * plan.ramp)
        .map_or(0.0, |x| x.settlement);
    let s_f = r.records.last().map_or(1.0, |x| x.settlement);
    let after: Vec<&super::Record> = r
        .records
        .iter()
        .filter(|x| x.t >= 0.5 * plan.ramp)
        .collect();
    let g_i = after.first().map_or(0.0, |x| x.gauge);
    let (a, b) = (r.gauge_marks.0 / r.top(), r.gauge_marks.1 / r.top());
    let settlement = Plot {
        title: "Degree of settlement against Terzaghi".into(),
        x_label: "time (ms, model)".into(),
        y_label: "U".into(),
        series: vec![
            Series {
                name: "plate".into(),
                points: after
                    .iter()
                    .map(|x| (x.t * 1e3, (x.settlement - s_i) / (s_f - s_i)))
                    .collect(),
                mark: Mark::Line,
                colour: 0,
            },
            Series {
                name: "Terzaghi".into(),
                points: after
                    .iter()
                    .map(|x| (x.t * 1e3, terzaghi::degree(r.tv(x.t))))
                    .collect(),
                mark: Mark::Dashed,
                colour: 0,
            },
            Series {
                name: "interior gauge".into(),
                points: after
                    .iter()
                    .map(|x| (x.t * 1e3, (x.gauge - g_i) / (r.gauge_final - g_i)))
                    .collect(),
                mark: Mark::Line,
                colour: 1,
            },
            Series {
                name: "Terzaghi, the gauge's part of the layer".into(),
                points: after
                    .iter()
                    .map(|x| {
                        (
                            x.t * 1e3,
                            1.0 - terzaghi::mean_pressure_ratio(a, b, r.tv(x.t)),
                        )
                    })
                    .collect(),
                mark: Mark::Dashed,
                colour: 1,
            },
        ],
        log_x: false,
        log_y: false,
    };
    write_png(&dir.join("settlement.png"), &settlement)
}

#[cfg(test)]
mod tests {
    /// An unmeasured error fails: NaN anywhere in the fold stays NaN.
    #[test]
    fn an_error_that_could_not_be_measured_is_not_dropped() {
        let errors = [0.01, f64::NAN, 0.02];
        assert!(errors.into_iter().fold(0.0, super::worst).is_nan());
        assert_eq!([0.01, 0.03, 0.02].into_iter().fold(0.0, super::worst), 0.03);
        assert!([0.01, f64::NAN, 0.02].into_iter().fold(0.0, f64::max) == 0.02);
    }
}

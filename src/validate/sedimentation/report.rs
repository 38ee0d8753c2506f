//! The sedimentation case's outputs: the comparison table as text, the CSV tables of the
//! velocity histories (m/s) and the normalised excess pressures, and the Fig. 2 and Fig. 3
//! analogues as PNG plots (times in ms for Fig. 2, s for Fig. 3; speeds in mm/s).

use super::SedimentationResult;
use crate::io::IoError;
use crate::io::csv::write_csv;
use crate::io::plot::{Mark, Plot, Series, write_png};
use std::fmt::Write as _;
use std::path::Path;

/// The comparison table as text.
pub fn table(r: &SedimentationResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Sedimentation (paper Section 3.1): terminal settling speeds\n\
         {:>8} {:>6} {:>11} {:>11} {:>8} {:>11} {:>8} {:>10} {:>10}",
        "r (mm)", "h/d", "Stokes", "one-way", "dev %", "two-way", "dev %", "Eq.28 err%", "fluid %"
    );
    for g in &r.grains {
        let _ = writeln!(
            s,
            "{:>8.2} {:>6.2} {:>11.4e} {:>11.4e} {:>8.2} {:>11.4e} {:>8.2} {:>10.2} {:>10.3}",
            g.radius * 1e3,
            g.h_over_d,
            g.stokes,
            g.one_way,
            100.0 * (g.one_way / g.stokes - 1.0),
            g.two_way,
            100.0 * (g.two_way / g.stokes - 1.0),
            100.0 * g.history_error,
            100.0 * g.history_fluid
        );
    }
    let _ = writeln!(
        s,
        "Fig. 3 (excess pressure of the free run over the held-grain run / buoyant weight over \
         the section, {:.4} Pa):\n  base row {:.3} (noise {:.3}), top row {:.3}; expected 1 \
         and 0\nMomentum exchange: largest relative imbalance {:.2e}",
        r.signal, r.base, r.base_noise, r.top, r.max_imbalance
    );
    if let Some(c) = &r.cloud {
        let _ = writeln!(
            s,
            "Fig. 3, larger-signal case ({} grains, {:.4} Pa), means over {:.3}-{:.3} s (whole \
             acoustic periods of {:.2} ms): base row {:.3}, top row {:.3}; expected 1 and 0\n  \
             spread of the per-step values (the column's acoustic ringing) {:.3} and {:.3}; \
             of their period means {:.3} and {:.3}",
            c.speeds.len(),
            c.signal,
            c.window.0,
            c.window.1,
            c.period * 1e3,
            c.base,
            c.top,
            c.base_noise,
            c.top_noise,
            c.base_period_spread,
            c.top_period_spread
        );
    }
    s
}

/// Writes CSV tables, the Fig. 2 and Fig. 3 analogues as PNG, and the table into `out`.
/// One file after the other, each a few lines of columns and series: kept as one list.
pub fn write(r: &SedimentationResult, out: &Path) -> Result<(), IoError> {
    let ng = r.grains.len();
    let names: Vec<String> = r
        .grains
        .iter()
        .map(|g| format!("r = {:.2} mm", g.radius * 1e3))
        .collect();
    let mut header = vec!["t_s".to_string()];
    header.extend((0..ng).map(|k| format!("v_{k}_m_s")));
    header.extend((0..ng).map(|k| format!("eq28_{k}_m_s")));
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    write_csv(&out.join("fig2_history.csv"), &h, &r.history)?;
    let mut header = vec!["t_s".to_string()];
    header.extend((0..ng).map(|k| format!("v_{k}_m_s")));
    header.extend(
        [
            "base_normalised",
            "top_normalised",
            "base_period_mean",
            "top_period_mean",
        ]
        .map(String::from),
    );
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    write_csv(&out.join("fig3_two_way.csv"), &h, &r.two_way_series)?;
    let mut series = Vec::new();
    for k in 0..ng {
        series.push(Series {
            name: format!("{} one-way", names[k]),
            points: r
                .history
                .iter()
                .map(|row| (row[0] * 1e3, row[1 + k] * 1e3))
                .collect(),
            mark: Mark::Line,
            colour: k,
        });
        series.push(Series {
            name: format!("{} Eq. 28", names[k]),
            points: r
                .history
                .iter()
                .map(|row| (row[0] * 1e3, row[1 + ng + k] * 1e3))
                .collect(),
            mark: Mark::Dashed,
            // The reference in the references' near-black, over the run's colour.
            colour: 6,
        });
    }
    write_png(
        &out.join("fig2_velocity.png"),
        &Plot {
            title: "Settling velocity (Fig. 2 analogue)".into(),
            x_label: "t (ms)".into(),
            y_label: "settling speed (mm/s)".into(),
            series,
            log_x: false,
            log_y: false,
        },
    )?;
    let col = |c: usize| -> Vec<(f64, f64)> {
        r.two_way_series
            .iter()
            .map(|row| (row[0], row[c]))
            .collect()
    };
    write_png(
        &out.join("fig3_pressure.png"),
        &fig3_plot(
            "Normalised excess pressure (Fig. 3 analogue)".into(),
            [col(ng + 1), col(ng + 2), col(ng + 3), col(ng + 4)],
        ),
    )?;
    if let Some(c) = &r.cloud {
        let n = c.speeds.len();
        let rows: Vec<Vec<f64>> = c
            .series
            .iter()
            .map(|row| vec![row[0], row[n + 1], row[n + 2], row[n + 3], row[n + 4]])
            .collect();
        write_csv(
            &out.join("fig3_cloud.csv"),
            &[
                "t_s",
                "base_normalised",
                "top_normalised",
                "base_period_mean",
                "top_period_mean",
            ],
            &rows,
        )?;
        let col = |k: usize| -> Vec<(f64, f64)> { rows.iter().map(|r| (r[0], r[k])).collect() };
        write_png(
            &out.join("fig3_cloud_pressure.png"),
            &fig3_plot(
                format!("Fig. 3 analogue, {n} grains"),
                [col(1), col(2), col(3), col(4)],
            ),
        )?;
    }
    std::fs::write(out.join("summary.txt"), table(r)).map_err(|e| IoError::new(out, e))
}

/// The Fig. 3 plot: the base and top rows at every step (they swing with the column's
/// acoustic ringing) and their means over the last acoustic period (the settled values).
fn fig3_plot(title: String, [base, top, base_mean, top_mean]: [Vec<(f64, f64)>; 4]) -> Plot {
    let line = |name: &str, points, colour| Series {
        name: name.into(),
        points,
        mark: Mark::Line,
        colour,
    };
    Plot {
        title,
        x_label: "t (s)".into(),
        y_label: "dP / (buoyant weight / area)".into(),
        series: vec![
            line("base row", base, 0),
            line("top row", top, 1),
            line("base row, period mean", base_mean.clone(), 2),
            line("top row, period mean", top_mean, 3),
            Series {
                name: "reference: buoyant weight at the base (1), none at the top (0)".into(),
                points: {
                    let (a, b) = (
                        base_mean.first().map_or(0.0, |p| p.0),
                        base_mean.last().map_or(1.0, |p| p.0),
                    );
                    vec![(a, 1.0), (b, 1.0), (f64::NAN, f64::NAN), (a, 0.0), (b, 0.0)]
                },
                mark: Mark::Dashed,
                colour: 6,
            },
        ],
        log_x: false,
        log_y: false,
    }
}

//! The run folder's time histories: CSV tables whose header names each column with its unit and
//! whether it is model (`_model`) or prototype (`_proto`) (NOTES "Conventions": lengths and
//! times x N, accelerations / N, stress and velocity unchanged), and PNG plots of them against
//! prototype time.

use super::record::Recorder;
use crate::gravity::STANDARD_GRAVITY;
use crate::io::IoError;
use crate::io::csv::write_csv;
use crate::io::plot::{Mark, Plot, Series, write_png};
use std::path::Path;

/// Centrifuge scaling of one quantity from model to prototype units (NOTES "Conventions").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scaled {
    /// Length and time: x N.
    Length,
    /// Acceleration and frequency: / N.
    Acceleration,
    /// Stress, velocity, density, strain: unchanged.
    Same,
}

impl Scaled {
    /// The prototype value of the model value `v` at scale `n`.
    pub fn to_prototype(self, v: f64, n: f64) -> f64 {
        match self {
            Scaled::Length => v * n,
            Scaled::Acceleration => v / n,
            Scaled::Same => v,
        }
    }
}

/// Writes `base_motion.csv`, `pore_pressure.csv` and `acceleration.csv` and their plots into
/// `dir`, at scale `n`.
pub fn write(dir: &Path, rec: &Recorder, n: f64) -> Result<(), IoError> {
    let r = &rec.records;
    let t = |i: usize| [r[i].time, Scaled::Length.to_prototype(r[i].time, n)];
    // Base motion: the signal, and where each phase's base is.
    let rows: Vec<Vec<f64>> = (0..r.len())
        .map(|i| {
            let [a, v, u] = r[i].base;
            let mut row = t(i).to_vec();
            row.extend([
                a,
                v,
                u,
                r[i].dem_base,
                r[i].sph_base,
                Scaled::Acceleration.to_prototype(a, n) / STANDARD_GRAVITY,
                v,
                Scaled::Length.to_prototype(u, n),
            ]);
            row
        })
        .collect();
    write_csv(
        &dir.join("base_motion.csv"),
        &[
            "time_model_s",
            "time_proto_s",
            "acceleration_model_m_s2",
            "velocity_m_s",
            "displacement_model_m",
            "dem_base_displacement_model_m",
            "sph_base_displacement_model_m",
            "acceleration_proto_g",
            "velocity_proto_m_s",
            "displacement_proto_m",
        ],
        &rows,
    )?;
    // Pore pressure per slab, named by its prototype depth.
    let depth = |d: f64| format!("{:.2}m", Scaled::Length.to_prototype(d, n));
    let mut header = vec!["time_model_s".to_string(), "time_proto_s".to_string()];
    for s in &rec.slabs {
        header.push(format!("excess_pressure_pa_at_{}_proto", depth(s.depth)));
        header.push(format!("ru_at_{}_proto", depth(s.depth)));
    }
    let rows: Vec<Vec<f64>> = (0..r.len())
        .map(|i| {
            let mut row = t(i).to_vec();
            for s in 0..rec.slabs.len() {
                row.extend([r[i].excess[s], r[i].ru[s]]);
            }
            row
        })
        .collect();
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(&dir.join("pore_pressure.csv"), &h, &rows)?;
    // Base and surface acceleration.
    let surface = rec.surface_acceleration();
    let rows: Vec<Vec<f64>> = (0..r.len())
        .map(|i| {
            let mut row = t(i).to_vec();
            row.extend([
                r[i].base[0],
                surface[i],
                Scaled::Acceleration.to_prototype(r[i].base[0], n) / STANDARD_GRAVITY,
                Scaled::Acceleration.to_prototype(surface[i], n) / STANDARD_GRAVITY,
                r[i].surface_velocity,
                r[i].free_water_velocity,
                r[i].grain_speed_max,
            ]);
            row.extend(&r[i].velocity);
            row
        })
        .collect();
    let mut header: Vec<String> = [
        "time_model_s",
        "time_proto_s",
        "base_acceleration_model_m_s2",
        "surface_acceleration_model_m_s2",
        "base_acceleration_proto_g",
        "surface_acceleration_proto_g",
        "surface_velocity_m_s",
        "free_water_velocity_x_m_s",
        "grain_speed_max_m_s",
    ]
    .map(String::from)
    .to_vec();
    for s in &rec.slabs {
        header.push(format!("grain_velocity_x_m_s_at_{}_proto", depth(s.depth)));
    }
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    write_csv(&dir.join("acceleration.csv"), &h, &rows)?;
    plots(dir, rec, n, &surface)
}

fn plots(dir: &Path, rec: &Recorder, n: f64, surface: &[f64]) -> Result<(), IoError> {
    let r = &rec.records;
    let tp = |i: usize| Scaled::Length.to_prototype(r[i].time, n);
    let per_slab = |f: &dyn Fn(usize, usize) -> f64| -> Vec<Series> {
        rec.slabs
            .iter()
            .enumerate()
            .map(|(s, slab)| Series {
                name: format!("{:.2} m", Scaled::Length.to_prototype(slab.depth, n)),
                points: (0..r.len()).map(|i| (tp(i), f(i, s))).collect(),
                mark: Mark::Line,
                colour: s,
            })
            .collect()
    };
    let plot = |title: &str, y: &str, series: Vec<Series>| Plot {
        title: title.to_string(),
        x_label: "time (s, prototype)".to_string(),
        y_label: y.to_string(),
        series,
        log_x: false,
        log_y: false,
    };
    write_png(
        &dir.join("ru.png"),
        &plot(
            "Excess pore pressure ratio r_u by depth (prototype)",
            "r_u",
            per_slab(&|i, s| r[i].ru[s]),
        ),
    )?;
    write_png(
        &dir.join("excess_pressure.png"),
        &plot(
            "Excess pore pressure by depth (prototype)",
            "excess pore pressure (Pa)",
            per_slab(&|i, s| r[i].excess[s]),
        ),
    )?;
    let g = |a: f64| Scaled::Acceleration.to_prototype(a, n) / STANDARD_GRAVITY;
    write_png(
        &dir.join("acceleration.png"),
        &plot(
            "Base and surface acceleration (prototype)",
            "horizontal acceleration (g)",
            vec![
                Series {
                    name: "base".to_string(),
                    points: (0..r.len()).map(|i| (tp(i), g(r[i].base[0]))).collect(),
                    mark: Mark::Line,
                    colour: 0,
                },
                Series {
                    name: "surface".to_string(),
                    points: (0..r.len()).map(|i| (tp(i), g(surface[i]))).collect(),
                    mark: Mark::Line,
                    colour: 1,
                },
            ],
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prototype_values_follow_the_scaling_laws() {
        // At 30 g: the model's 1/90 s period is the prototype's 1/3 s; 73.6 m/s^2 is 0.25 g.
        let n = 30.0;
        assert!((Scaled::Length.to_prototype(1.0 / 90.0, n) - 1.0 / 3.0).abs() < 1e-15);
        let a = 0.25 * STANDARD_GRAVITY * n;
        assert!((Scaled::Acceleration.to_prototype(a, n) / STANDARD_GRAVITY - 0.25).abs() < 1e-15);
        assert_eq!(Scaled::Same.to_prototype(1234.5, n), 1234.5);
    }
}

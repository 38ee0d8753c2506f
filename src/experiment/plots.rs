//! The run folder's plots, drawn from its CSV tables alone (`output`), so that `quicksand plot
//! RUN_DIR` redraws every one of them from a finished or interrupted run. The analogues of the
//! paper's figures, against prototype time: `r_u` and excess pore pressure by depth (Figs. 7-8,
//! 15-16), accelerations (Figs. 9, 17), normalised drag (Fig. 10), stress-strain loops and
//! effective stress paths (Figs. 12-13, 20-21), shear strain (Fig. 22), coordination number,
//! profiles of pore pressure, `r_u` and lateral displacement (Figs. 14, 18), and the contact
//! network at chosen instants (Fig. 11). In every plot the run is drawn solid and its
//! reference (the base's motion, `r_u = 1`, the initial effective stress, floating drag) dashed,
//! and the legend shows each as drawn.

use crate::io::IoError;
use crate::io::csv::{Table, read_csv};
use crate::io::plot::{Mark, Plot, Segment, Series, write_network_png, write_png};
use std::path::Path;

/// The volumes' labels (`0.15m`) of a table whose columns are `{prefix}_at_{label}_proto`.
fn labels(t: &Table, prefix: &str) -> Vec<String> {
    let head = format!("{prefix}_at_");
    t.header
        .iter()
        .filter_map(|h| h.strip_prefix(&head)?.strip_suffix("_proto"))
        .map(str::to_string)
        .collect()
}

fn col(t: &Table, name: &str, path: &Path) -> Result<Vec<f64>, IoError> {
    t.require(name, path)
}

fn series(name: String, x: &[f64], y: &[f64], mark: Mark, colour: usize) -> Series {
    Series {
        name,
        points: x.iter().copied().zip(y.iter().copied()).collect(),
        mark,
        colour,
    }
}

fn plot(title: &str, x: &str, y: &str, series: Vec<Series>) -> Plot {
    Plot {
        title: title.to_string(),
        x_label: x.to_string(),
        y_label: y.to_string(),
        series,
        log_x: false,
        log_y: false,
    }
}

const TIME: &str = "time (s, prototype)";
/// The palette index of references drawn in black-like grey beside the volumes' colours.
const REFERENCE: usize = 6;

/// One line per volume of `table`'s `{prefix}_at_*` columns against prototype time, with
/// `scale` applied, and the given reference series.
fn per_volume(
    dir: &Path,
    file: &str,
    prefix: &str,
    scale: f64,
    refs: Vec<Series>,
    (png, title, y): (&str, &str, &str),
) -> Result<(), IoError> {
    let path = dir.join(file);
    let t = read_csv(&path)?;
    let time = col(&t, "time_proto_s", &path)?;
    let mut s = Vec::new();
    for (k, l) in labels(&t, prefix).iter().enumerate() {
        let y: Vec<f64> = col(&t, &format!("{prefix}_at_{l}_proto"), &path)?
            .iter()
            .map(|v| v * scale)
            .collect();
        s.push(series(
            l.replace('m', " m"),
            &time,
            &y,
            Mark::Line,
            k % REFERENCE,
        ));
    }
    s.extend(refs);
    write_png(&dir.join(png), &plot(title, TIME, y, s))
}

/// A horizontal reference line at `y` over the time span of `file`.
fn level(dir: &Path, file: &str, y: f64, name: &str) -> Result<Series, IoError> {
    let path = dir.join(file);
    let time = col(&read_csv(&path)?, "time_proto_s", &path)?;
    let (a, b) = (
        time.first().copied().unwrap_or(0.0),
        time.last().copied().unwrap_or(1.0),
    );
    Ok(series(
        name.into(),
        &[a, b],
        &[y, y],
        Mark::Dashed,
        REFERENCE,
    ))
}

/// Draws every plot of the run folder `dir` from its CSV tables.
pub fn draw(dir: &Path) -> Result<(), IoError> {
    per_volume(
        dir,
        "pore_pressure.csv",
        "ru",
        1.0,
        vec![level(
            dir,
            "pore_pressure.csv",
            1.0,
            "r_u = 1 (liquefaction)",
        )?],
        ("ru.png", "Excess pore pressure ratio r_u by depth", "r_u"),
    )?;
    // Excess pressure, with the initial effective stress it reaches at liquefaction.
    let reference = read_csv(&dir.join("reference.csv"))?;
    let path = dir.join("pore_pressure.csv");
    let t = read_csv(&path)?;
    let time = col(&t, "time_proto_s", &path)?;
    let (a, b) = (
        time.first().copied().unwrap_or(0.0),
        time.last().copied().unwrap_or(1.0),
    );
    let mut s = Vec::new();
    for (k, l) in labels(&t, "ru").iter().enumerate() {
        let y = col(&t, &format!("excess_pressure_pa_at_{l}_proto"), &path)?;
        s.push(series(l.replace('m', " m"), &time, &y, Mark::Line, k));
        if let Some(row) = reference.rows.get(k) {
            let sv = if row[2].is_finite() { row[2] } else { row[3] };
            s.push(series(
                format!("{} initial sigma'_v", l.replace('m', " m")),
                &[a, b],
                &[sv, sv],
                Mark::Dashed,
                k,
            ));
        }
    }
    write_png(
        &dir.join("excess_pressure.png"),
        &plot(
            "Excess pore pressure by depth",
            TIME,
            "excess pore pressure (Pa)",
            s,
        ),
    )?;
    let path = dir.join("acceleration.csv");
    let t = read_csv(&path)?;
    let time = col(&t, "time_proto_s", &path)?;
    let base = col(&t, "base_acceleration_proto_g", &path)?;
    let base_series = || {
        series(
            "base (prescribed)".into(),
            &time,
            &base,
            Mark::Dashed,
            REFERENCE,
        )
    };
    write_png(
        &dir.join("acceleration.png"),
        &plot(
            "Base and surface acceleration",
            TIME,
            "horizontal acceleration (g, prototype)",
            vec![
                base_series(),
                series(
                    "surface layer".into(),
                    &time,
                    &col(&t, "surface_acceleration_proto_g", &path)?,
                    Mark::Line,
                    0,
                ),
            ],
        ),
    )?;
    per_volume(
        dir,
        "acceleration.csv",
        "acceleration_x_proto_g",
        1.0,
        vec![base_series()],
        (
            "acceleration_depths.png",
            "Horizontal grain acceleration by depth",
            "horizontal acceleration (g, prototype)",
        ),
    )?;
    per_volume(
        dir,
        "drag.csv",
        "drag_ratio",
        1.0,
        vec![level(dir, "drag.csv", 1.0, "1: grains floating")?],
        (
            "drag.png",
            "Normalised vertical drag F_D/n over the buoyant weight",
            "normalised vertical drag",
        ),
    )?;
    per_volume(
        dir,
        "strain.csv",
        "shear_strain_xz",
        100.0,
        vec![],
        (
            "shear_strain.png",
            "Shear strain gamma_xz by depth",
            "shear strain gamma_xz (%)",
        ),
    )?;
    per_volume(
        dir,
        "coordination.csv",
        "coordination",
        1.0,
        vec![],
        (
            "coordination.png",
            "Coordination number by depth",
            "coordination number",
        ),
    )?;
    loops(dir)?;
    profiles(dir)?;
    networks(dir)
}

/// Stress-strain loops and effective stress paths per volume.
fn loops(dir: &Path) -> Result<(), IoError> {
    let (sp, ep) = (dir.join("stress.csv"), dir.join("strain.csv"));
    let (st, et) = (read_csv(&sp)?, read_csv(&ep)?);
    let (mut ss, mut path) = (Vec::new(), Vec::new());
    for (k, l) in labels(&st, "tau_xz_pa").iter().enumerate() {
        let tau = col(&st, &format!("tau_xz_pa_at_{l}_proto"), &sp)?;
        let sv = col(&st, &format!("sigma_zz_pa_at_{l}_proto"), &sp)?;
        let gamma: Vec<f64> = col(&et, &format!("shear_strain_xz_at_{l}_proto"), &ep)?
            .iter()
            .map(|g| 100.0 * g)
            .collect();
        ss.push(series(l.replace('m', " m"), &gamma, &tau, Mark::Line, k));
        path.push(series(l.replace('m', " m"), &sv, &tau, Mark::Line, k));
    }
    write_png(
        &dir.join("stress_strain.png"),
        &plot(
            "Shear stress against shear strain",
            "shear strain gamma_xz (%)",
            "shear stress tau_xz (Pa)",
            ss,
        ),
    )?;
    write_png(
        &dir.join("stress_path.png"),
        &plot(
            "Effective stress paths",
            "vertical effective stress sigma'_zz (Pa)",
            "shear stress tau_xz (Pa)",
            path,
        ),
    )
}

/// Profiles of excess pore pressure, `r_u` and lateral displacement at up to six instants.
fn profiles(dir: &Path) -> Result<(), IoError> {
    let path = dir.join("profiles.csv");
    let t = read_csv(&path)?;
    let (time, depth) = (
        col(&t, "time_proto_s", &path)?,
        col(&t, "depth_proto_m", &path)?,
    );
    let mut instants: Vec<f64> = Vec::new();
    for &x in &time {
        if instants.last() != Some(&x) {
            instants.push(x);
        }
    }
    let pick: Vec<f64> = if instants.len() <= 6 {
        instants.clone()
    } else {
        (0..6)
            .map(|i| instants[i * (instants.len() - 1) / 5])
            .collect()
    };
    let rows = |at: f64| -> Vec<usize> { (0..time.len()).filter(|&i| time[i] == at).collect() };
    let draw = |name: &str, scale: f64, png: &str, title: &str, x: &str, refs: Vec<Series>| {
        let v = col(&t, name, &path)?;
        let mut s: Vec<Series> = pick
            .iter()
            .enumerate()
            .map(|(k, &at)| {
                let r = rows(at);
                let xs: Vec<f64> = r.iter().map(|&i| v[i] * scale).collect();
                let ys: Vec<f64> = r.iter().map(|&i| -depth[i]).collect();
                series(format!("t = {at:.2} s"), &xs, &ys, Mark::Line, k)
            })
            .collect();
        s.extend(refs);
        write_png(
            &dir.join(png),
            &plot(
                title,
                x,
                "depth below the surface (m, prototype; negative down)",
                s,
            ),
        )
    };
    // The initial effective stress profile, which the excess pressure reaches at liquefaction.
    let (e, ru) = (col(&t, "excess_pressure_pa", &path)?, col(&t, "ru", &path)?);
    let first = instants.first().map(|&a| rows(a)).unwrap_or_default();
    let sv: Vec<(f64, f64)> = first
        .iter()
        .filter(|&&i| (e[i] / ru[i]).is_finite())
        .map(|&i| (e[i] / ru[i], -depth[i]))
        .collect();
    let sv = Series {
        name: "initial sigma'_v (buoyant weight above)".into(),
        points: sv,
        mark: Mark::Dashed,
        colour: REFERENCE,
    };
    draw(
        "excess_pressure_pa",
        1.0,
        "pore_pressure_profiles.png",
        "Excess pore pressure profiles",
        "excess pore pressure (Pa)",
        vec![sv],
    )?;
    let one = Series {
        name: "r_u = 1".into(),
        points: vec![
            (1.0, 0.0),
            (1.0, -depth.iter().fold(0.0, |m: f64, d| m.max(*d))),
        ],
        mark: Mark::Dashed,
        colour: REFERENCE,
    };
    draw(
        "ru",
        1.0,
        "ru_profiles.png",
        "r_u profiles",
        "r_u",
        vec![one],
    )?;
    draw(
        "lateral_displacement_proto_m",
        1.0,
        "displacement_profiles.png",
        "Lateral displacement relative to the base since the shaking began",
        "lateral displacement (m, prototype)",
        vec![],
    )
}

/// The contact network pictures, one per `network_*.csv`.
fn networks(dir: &Path) -> Result<(), IoError> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    let mut files: Vec<_> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("network_") && n.ends_with(".csv"))
        })
        .collect();
    files.sort();
    for f in files {
        let t = read_csv(&f)?;
        let c = |n: &str| col(&t, n, &f);
        let (xa, za, xb, zb, fz) = (
            c("x_a_m")?,
            c("z_a_m")?,
            c("x_b_m")?,
            c("z_b_m")?,
            c("normal_force_n")?,
        );
        let time = c("time_proto_s")?.first().copied().unwrap_or(f64::NAN);
        let segments: Vec<Segment> = (0..xa.len())
            .map(|i| Segment {
                a: (xa[i] * 1e3, za[i] * 1e3),
                b: (xb[i] * 1e3, zb[i] * 1e3),
                weight: fz[i],
            })
            .collect();
        let png = f.with_extension("png");
        write_network_png(
            &png,
            &format!("Contact normal forces at t = {time:.2} s (prototype)"),
            &segments,
        )?;
    }
    Ok(())
}

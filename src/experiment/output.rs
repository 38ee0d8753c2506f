//! The run folder's time histories and profiles as CSV tables, whose header names each column
//! with its unit and whether it is model (`_model`) or prototype (`_proto`) (NOTES
//! "Conventions": lengths and times x N, accelerations / N, stress, velocity and strain
//! unchanged); the plots are drawn from these files alone (`plots`), so that `quicksand plot`
//! redraws them from a finished or interrupted run.
//!
//! | file | per row |
//! |---|---|
//! | `base_motion.csv` | the signal, and where the DEM and SPH bases are |
//! | `pore_pressure.csv` | per volume: excess pore pressure (Pa), `r_u` |
//! | `acceleration.csv` | base and surface acceleration; per volume mean grain velocity and acceleration |
//! | `drag.csv` | per volume: the normalised vertical drag |
//! | `stress.csv` | per volume: the contact (effective) stress tensor (Pa, compression positive) |
//! | `strain.csv` | per volume: shear and volumetric strain from the start of shaking (contraction positive) |
//! | `coordination.csv` | per volume: coordination number, grains and fluid particles inside |
//! | `reference.csv` | per volume: the initial vertical effective stress, measured and cross-checked |
//! | `profiles.csv` | per profile and slice: excess pore pressure, `r_u`, lateral displacement |

use super::record::Recorder;
use crate::gravity::STANDARD_GRAVITY;
use crate::io::IoError;
use crate::io::csv::write_csv;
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

/// The label of a volume at model depth `d` (m) in column names: its prototype depth.
pub fn depth_label(d: f64, n: f64) -> String {
    format!("{:.2}m", Scaled::Length.to_prototype(d, n))
}

/// One table: its header and rows, each row starting with model and prototype time.
struct Columns {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Columns {
    fn timed(times: &[f64], n: f64) -> Columns {
        Columns {
            header: vec!["time_model_s".into(), "time_proto_s".into()],
            rows: times
                .iter()
                .map(|&t| vec![t, Scaled::Length.to_prototype(t, n)])
                .collect(),
        }
    }

    /// Adds a column `name` of `f(row)`.
    fn add(&mut self, name: String, f: impl Fn(usize) -> f64) {
        self.header.push(name);
        for (i, r) in self.rows.iter_mut().enumerate() {
            r.push(f(i));
        }
    }

    fn write(&self, path: &Path) -> Result<(), IoError> {
        let h: Vec<&str> = self.header.iter().map(String::as_str).collect();
        write_csv(path, &h, &self.rows)
    }
}

/// Writes the CSV tables (module doc) into `dir` at scale `n`, then draws the plots from them.
pub fn write(dir: &Path, rec: &Recorder, n: f64) -> Result<(), IoError> {
    let r = &rec.records;
    let times: Vec<f64> = r.iter().map(|x| x.time).collect();
    let p = &rec.probes;
    let labels: Vec<String> = rec.depths.iter().map(|&d| depth_label(d, n)).collect();
    let g = |a: f64| Scaled::Acceleration.to_prototype(a, n) / STANDARD_GRAVITY;

    let mut t = Columns::timed(&times, n);
    t.add("acceleration_model_m_s2".into(), |i| r[i].base[0]);
    t.add("velocity_m_s".into(), |i| r[i].base[1]);
    t.add("displacement_model_m".into(), |i| r[i].base[2]);
    t.add("dem_base_displacement_model_m".into(), |i| r[i].dem_base);
    t.add("sph_base_displacement_model_m".into(), |i| r[i].sph_base);
    t.add("acceleration_proto_g".into(), |i| g(r[i].base[0]));
    t.add("velocity_proto_m_s".into(), |i| r[i].base[1]);
    t.add("displacement_proto_m".into(), |i| {
        Scaled::Length.to_prototype(r[i].base[2], n)
    });
    t.write(&dir.join("base_motion.csv"))?;

    let mut t = Columns::timed(&times, n);
    for (v, l) in labels.iter().enumerate() {
        t.add(format!("excess_pressure_pa_at_{l}_proto"), |i| {
            p.samples[i][v].excess
        });
        t.add(format!("ru_at_{l}_proto"), |i| rec.ru(i, v));
    }
    t.write(&dir.join("pore_pressure.csv"))?;

    let surface = rec.surface_acceleration();
    let mut t = Columns::timed(&times, n);
    t.add("base_acceleration_model_m_s2".into(), |i| r[i].base[0]);
    t.add("surface_acceleration_model_m_s2".into(), |i| surface[i]);
    t.add("base_acceleration_proto_g".into(), |i| g(r[i].base[0]));
    t.add("surface_acceleration_proto_g".into(), |i| g(surface[i]));
    t.add("surface_velocity_m_s".into(), |i| r[i].surface_velocity);
    t.add("free_water_velocity_x_m_s".into(), |i| {
        r[i].free_water_velocity
    });
    t.add("grain_speed_max_m_s".into(), |i| r[i].grain_speed_max);
    for (v, l) in labels.iter().enumerate() {
        let a = p.acceleration(v);
        t.add(format!("grain_velocity_x_m_s_at_{l}_proto"), |i| {
            p.samples[i][v].velocity.x
        });
        t.add(format!("grain_velocity_z_m_s_at_{l}_proto"), |i| {
            p.samples[i][v].velocity.z
        });
        t.add(
            format!("acceleration_x_proto_g_at_{l}_proto"),
            |i| g(a[i].x),
        );
        t.add(
            format!("acceleration_z_proto_g_at_{l}_proto"),
            |i| g(a[i].z),
        );
    }
    t.write(&dir.join("acceleration.csv"))?;

    let mut t = Columns::timed(&times, n);
    for (v, l) in labels.iter().enumerate() {
        t.add(format!("drag_ratio_at_{l}_proto"), |i| {
            p.samples[i][v].drag_ratio
        });
    }
    t.write(&dir.join("drag.csv"))?;

    let mut t = Columns::timed(&times, n);
    let names = [
        "sigma_xx", "sigma_yy", "sigma_zz", "tau_xy", "tau_xz", "tau_yz",
    ];
    for (v, l) in labels.iter().enumerate() {
        for (k, name) in names.iter().enumerate() {
            t.add(format!("{name}_pa_at_{l}_proto"), |i| {
                p.samples[i][v].stress[k]
            });
        }
    }
    t.write(&dir.join("stress.csv"))?;

    let mut t = Columns::timed(&times, n);
    let from = rec.shaking_from.unwrap_or(f64::INFINITY);
    for (v, l) in labels.iter().enumerate() {
        let e = p.strain(v, from);
        t.add(format!("shear_strain_xz_at_{l}_proto"), |i| 2.0 * e[i][4]);
        t.add(format!("shear_strain_yz_at_{l}_proto"), |i| 2.0 * e[i][5]);
        t.add(format!("vertical_strain_at_{l}_proto"), |i| e[i][2]);
        t.add(format!("volumetric_strain_at_{l}_proto"), |i| {
            e[i][0] + e[i][1] + e[i][2]
        });
    }
    t.write(&dir.join("strain.csv"))?;

    let mut t = Columns::timed(&times, n);
    for (v, l) in labels.iter().enumerate() {
        t.add(format!("coordination_at_{l}_proto"), |i| {
            p.samples[i][v].coordination
        });
        t.add(format!("grains_at_{l}_proto"), |i| {
            p.samples[i][v].grains as f64
        });
        t.add(format!("fluid_particles_at_{l}_proto"), |i| {
            p.samples[i][v].fluid as f64
        });
    }
    t.write(&dir.join("coordination.csv"))?;

    let rows: Vec<Vec<f64>> = rec
        .depths
        .iter()
        .enumerate()
        .map(|(v, &d)| {
            let contact = p.contact.as_ref().map_or(f64::NAN, |c| c.contact[v]);
            vec![
                d,
                Scaled::Length.to_prototype(d, n),
                contact,
                p.buoyant[v],
                contact / p.buoyant[v],
            ]
        })
        .collect();
    write_csv(
        &dir.join("reference.csv"),
        &[
            "depth_model_m",
            "depth_proto_m",
            "contact_stress_zz_pa",
            "buoyant_weight_above_pa",
            "ratio",
        ],
        &rows,
    )?;

    let pr = &rec.profiles;
    let centres = pr.centres();
    let mut rows = Vec::new();
    for (i, prof) in pr.profiles.iter().enumerate() {
        let ru = pr.ru(i);
        for (s, &z) in centres.iter().enumerate() {
            let depth = rec.surface - z;
            rows.push(vec![
                prof.time,
                Scaled::Length.to_prototype(prof.time, n),
                z,
                Scaled::Length.to_prototype(depth, n),
                prof.excess[s],
                ru[s],
                prof.displacement[s],
                Scaled::Length.to_prototype(prof.displacement[s], n),
            ]);
        }
    }
    write_csv(
        &dir.join("profiles.csv"),
        &[
            "time_model_s",
            "time_proto_s",
            "height_model_m",
            "depth_proto_m",
            "excess_pressure_pa",
            "ru",
            "lateral_displacement_model_m",
            "lateral_displacement_proto_m",
        ],
        &rows,
    )?;
    super::plots::draw(dir)
}

/// Writes the contact network of `sim` now (paper Fig. 11) as `network_{name}.csv` in `dir`:
/// per grain-grain contact with a compressive normal force, the two centroids (model m; `b`
/// at the image nearest `a`, so that no segment spans the box) and the force (N). The plot
/// projects it on the x-z plane.
pub fn write_network(
    dir: &Path,
    sim: &crate::step::Simulation,
    name: &str,
    n: f64,
) -> Result<(), IoError> {
    let dem = sim.dem();
    let x = &dem.state().position;
    let domain = dem.config().domain;
    let t = sim.time();
    let rows: Vec<Vec<f64>> = dem
        .contacts()
        .filter(|c| c.normal_force > 0.0)
        .map(|c| {
            let a = x[c.a];
            let b = a + domain.min_image(x[c.b] - a);
            vec![
                t,
                Scaled::Length.to_prototype(t, n),
                a.x,
                a.z,
                b.x,
                b.z,
                c.normal_force,
            ]
        })
        .collect();
    write_csv(
        &dir.join(format!("network_{name}.csv")),
        &[
            "time_model_s",
            "time_proto_s",
            "x_a_m",
            "z_a_m",
            "x_b_m",
            "z_b_m",
            "normal_force_n",
        ],
        &rows,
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

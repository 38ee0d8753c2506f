//! `quicksand validate porous-block`: paper Section 3.2, Fig. 5, as NOTES defines it.
//!
//! For each viscosity the fluid starts at rest and runs until its mean velocity changes by
//! less than a part in 10^4 per drag relaxation time `n^2 rho / beta` (or a time cap). Then
//! `Delta P / H` is the total fluid force on the grains per unit box volume, `v_s` the
//! analytic porosity times the mean fluid velocity, and `f_p` (Eq. 30) against `Gr_p`
//! (Eq. 31), both with the analytic porosity, is compared with Ergun (Eq. 29).

use crate::io::IoError;
use crate::io::csv::write_csv;
use crate::io::plot::{Mark, Plot, Series, write_png};
use crate::scenario::porous_block::PorousBlock;
use crate::step::CouplingError;
use glam::DVec3;
use std::fmt::Write as _;
use std::path::Path;

/// One viscosity's outcome.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PorousResult {
    pub mu: f64,
    /// Mean porosity Eq. 10 gave the fluid, against the analytic 0.476.
    pub model_porosity: f64,
    /// Steady mean fluid velocity along the body force (m/s).
    pub mean_velocity: f64,
    /// `Delta P / H` (Pa/m) and the momentum balance's `n rho b` for comparison.
    pub pressure_gradient: f64,
    pub balance: f64,
    pub gr: f64,
    pub friction: f64,
    pub ergun: f64,
    /// Model time run (s) and whether it stopped on the steadiness test.
    pub time: f64,
    pub steady: bool,
}

impl PorousResult {
    /// `f_p / f_Ergun - 1`.
    pub fn deviation(&self) -> f64 {
        self.friction / self.ergun - 1.0
    }
}

/// The paper's range, 1e-4 to 0.04 Pa s, eight viscosities.
pub fn paper_viscosities() -> Vec<f64> {
    vec![1e-4, 3e-4, 1e-3, 3e-3, 0.01, 0.02, 0.03, 0.04]
}

/// Runs `case` at viscosity `mu` for at most `t_max` seconds.
pub fn run_one(case: &PorousBlock, t_max: f64) -> Result<PorousResult, CouplingError> {
    let mut sim = case.build()?;
    let n_true = case.analytic_porosity();
    let volume = case.size.x * case.size.y * case.size.z;
    let mean_u = |sim: &crate::step::Simulation| {
        let f = sim.fluid();
        let m: f64 = f.mass.iter().sum();
        f.velocity
            .iter()
            .zip(&f.mass)
            .map(|(v, m)| v.z * m)
            .sum::<f64>()
            / m
    };
    let mut last = (0.0, 0.0);
    let mut steady = false;
    while sim.time() < t_max {
        sim.step()?;
        // Relaxation time of the fluid from the exchange's own drag coefficients.
        let tau = sim
            .last_exchange()
            .map(|s| s.fluid_relaxation.0)
            .unwrap_or(f64::INFINITY)
            .min(t_max);
        if sim.time() - last.0 >= tau {
            let u = mean_u(&sim);
            if u > 0.0 && (u - last.1).abs() < 1e-4 * u && sim.time() > 5.0 * tau {
                steady = true;
                break;
            }
            last = (sim.time(), u);
        }
    }
    let u = mean_u(&sim);
    let on_grains: DVec3 = sim.exchange().grains().iter().map(|g| g.force).sum();
    let dpdh = on_grains.z / volume;
    let f = sim.fluid();
    let balance = f.mass.iter().sum::<f64>() * case.body_force / volume;
    let vs = n_true * u;
    let gr = case.rho_f * vs * case.d / ((1.0 - n_true) * case.mu);
    let friction = dpdh * case.d / (case.rho_f * vs * vs) * n_true.powi(3) / (1.0 - n_true);
    Ok(PorousResult {
        mu: case.mu,
        model_porosity: f.porosity.iter().sum::<f64>() / f.len() as f64,
        mean_velocity: u,
        pressure_gradient: dpdh,
        balance,
        gr,
        friction,
        ergun: PorousBlock::ergun(gr),
        time: sim.time(),
        steady,
    })
}

/// The comparison table as text.
pub fn table(rows: &[PorousResult]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Porous block (paper Section 3.2, Fig. 5): friction factor against Ergun\n\
         {:>9} {:>8} {:>11} {:>11} {:>11} {:>10} {:>10} {:>8} {:>8} {:>7}",
        "mu Pa s",
        "n Eq.10",
        "u m/s",
        "dP/H Pa/m",
        "n rho b",
        "Gr_p",
        "f_p",
        "Ergun",
        "dev %",
        "steady"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{:>9.1e} {:>8.4} {:>11.4e} {:>11.3} {:>11.3} {:>10.4e} {:>10.4e} {:>8.3e} {:>8.2} {:>7}",
            r.mu,
            r.model_porosity,
            r.mean_velocity,
            r.pressure_gradient,
            r.balance,
            r.gr,
            r.friction,
            r.ergun,
            100.0 * r.deviation(),
            if r.steady { "yes" } else { "no" }
        );
    }
    s
}

/// Writes the CSV, the Fig. 5 analogue and the table into `out`.
pub fn write(rows: &[PorousResult], out: &Path) -> Result<(), IoError> {
    let data: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| {
            vec![
                r.mu,
                r.model_porosity,
                r.mean_velocity,
                r.pressure_gradient,
                r.balance,
                r.gr,
                r.friction,
                r.ergun,
                r.time,
            ]
        })
        .collect();
    write_csv(
        &out.join("fig5_friction.csv"),
        &[
            "mu_pa_s",
            "porosity_eq10",
            "mean_velocity_m_s",
            "dp_dh_pa_m",
            "n_rho_b_pa_m",
            "gr_p",
            "f_p",
            "f_ergun",
            "t_s",
        ],
        &data,
    )?;
    let (lo, hi) = rows.iter().fold((f64::INFINITY, 0.0f64), |(l, h), r| {
        (l.min(r.gr), h.max(r.gr))
    });
    let ergun: Vec<(f64, f64)> = (0..=100)
        .map(|k| {
            let g = (lo / 2.0) * ((hi * 2.0) / (lo / 2.0)).powf(k as f64 / 100.0);
            (g, PorousBlock::ergun(g))
        })
        .collect();
    write_png(
        &out.join("fig5_friction.png"),
        &Plot {
            title: "Friction factor of the porous block (Fig. 5 analogue)".into(),
            x_label: "Gr_p".into(),
            y_label: "f_p".into(),
            series: vec![
                Series {
                    name: "Ergun, Eq. 29".into(),
                    points: ergun,
                    mark: Mark::Dashed,
                    colour: 0,
                },
                Series {
                    name: "SPH-DEM".into(),
                    points: rows.iter().map(|r| (r.gr, r.friction)).collect(),
                    mark: Mark::Points,
                    colour: 1,
                },
            ],
            log_x: true,
            log_y: true,
        },
    )?;
    std::fs::write(out.join("summary.txt"), table(rows)).map_err(|e| IoError::new(out, e))
}

/// The case's checks: Ergun within 10 %, steady flow, Eq. 10 within 2 %.
pub fn summary(rows: &[PorousResult]) -> super::Summary {
    let mut s = super::Summary {
        case: "porous-block".into(),
        ..Default::default()
    };
    let exact = 1.0 - std::f64::consts::PI / 6.0;
    for r in rows {
        s.checks.push(super::Check {
            name: format!(
                "f_p / Ergun - 1 at mu = {} Pa s (Gr_p = {:.4e})",
                r.mu, r.gr
            ),
            value: r.deviation(),
            lo: -0.1,
            hi: 0.1,
        });
        s.checks.push(super::Check {
            name: format!("steady at mu = {} Pa s (1 = yes)", r.mu),
            value: if r.steady { 1.0 } else { 0.0 },
            lo: 1.0,
            hi: 1.0,
        });
        s.checks.push(super::Check {
            name: format!("Eq. 10 porosity / (1 - pi/6) - 1 at mu = {} Pa s", r.mu),
            value: r.model_porosity / exact - 1.0,
            lo: -0.02,
            hi: 0.02,
        });
    }
    s
}

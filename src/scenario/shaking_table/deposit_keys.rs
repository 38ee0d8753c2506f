//! The `[deposit]` keys' checks: the deposit's spec from them, its sides against the kernel
//! and its steps against the critical step.

use super::Scenario;
use super::check::{ScenarioError, bad, need};
use crate::dem::ContactLaw;
use crate::geometry::Gradation;
use crate::scenario::deposit::DepositSpec;
use crate::sph::SphParams;

impl Scenario {
    /// The deposit's spec, with its sides checked against `2 x 2h` (NOTES "Small domains") and
    /// the DEM steps against the critical step of the smallest grain with six contacts
    /// (`sqrt(m / 6 k_n)`, NOTES).
    pub(super) fn deposit_spec(
        &self,
        law: &ContactLaw,
        sph: &SphParams,
        dt_dem: f64,
    ) -> Result<DepositSpec, ScenarioError> {
        let d = &self.deposit;
        if d.grains == 0 {
            return Err(bad("deposit.grains", 0, "at least 1 grain"));
        }
        let min_side = 4.0 * self.fluid.h_mm;
        for (key, v) in [
            ("deposit.side_x_mm", d.side_x_mm),
            ("deposit.side_y_mm", d.side_y_mm),
        ] {
            need(
                key,
                v,
                v >= min_side * (1.0 - 1e-12),
                format!(
                    "at least 2 x 2h = {min_side} mm: a shorter periodic side lets the kernel \
                     see one neighbour through two images"
                ),
            )?;
        }
        let [tx, ty] = d.tiles;
        for t in [tx, ty] {
            need(
                "deposit.tiles",
                t as f64,
                (1..=16).contains(&t),
                "each a whole number from 1 to 16 (copies of the settled column along x and y)",
            )?;
        }
        need(
            "deposit.tiles",
            (tx * ty) as f64,
            d.grains.is_multiple_of(tx * ty),
            format!(
                "[{tx}, {ty}] makes {} copies of one column, which must divide deposit.grains \
                 = {}",
                tx * ty,
                d.grains
            ),
        )?;
        let column = (d.side_x_mm / tx as f64).min(d.side_y_mm / ty as f64);
        if [tx, ty] != [1, 1] {
            need(
                "deposit.tiles",
                (tx * ty) as f64,
                d.d_max_mm <= 0.5 * column,
                format!(
                    "[{tx}, {ty}] leaves a column of side {column} mm, under twice the largest \
                     grain (deposit.d_max_mm = {} mm): a grain would touch its own image",
                    d.d_max_mm
                ),
            )?;
        }
        let half_side = 0.5 * d.side_x_mm.min(d.side_y_mm);
        need(
            "deposit.d_max_mm",
            d.d_max_mm,
            d.d_max_mm <= half_side,
            format!(
                "at most half the periodic side, {half_side} mm: a larger grain touches its own \
                 image"
            ),
        )?;
        let gradation = match Gradation::uniform(d.d_min_mm * 1e-3, d.d_max_mm * 1e-3) {
            Ok(g) => g,
            Err(e) => return Err(bad("deposit.d_min_mm", d.d_min_mm, e)),
        };
        need(
            "deposit.sphericity",
            d.sphericity,
            d.sphericity > 0.5 && d.sphericity < 1.0,
            "in (0.5, 1): a block's sphericity is below a sphere's 1",
        )?;
        let density = need(
            "deposit.density_kg_m3",
            d.density_kg_m3,
            d.density_kg_m3 > sph.rho0 && d.density_kg_m3 <= 3e4,
            format!(
                "above the fluid's {} kg/m^3 (grains must sink) and at most 30,000 (osmium is \
                 22,600)",
                sph.rho0
            ),
        )?;
        need("deposit.g_level", d.g_level, d.g_level >= 1.0, "at least 1")?;
        need(
            "deposit.friction",
            d.friction,
            d.friction >= 0.0,
            "at least 0",
        )?;
        need(
            "deposit.local_damping",
            d.local_damping,
            (0.0..1.0).contains(&d.local_damping),
            "in [0, 1)",
        )?;
        need("deposit.ke_ratio", d.ke_ratio, d.ke_ratio > 0.0, "above 0")?;
        let m_min = density * std::f64::consts::PI * gradation.d_min().powi(3) / 6.0;
        let critical = (m_min / (6.0 * law.kn)).sqrt();
        for (key, dt) in [("deposit.dt_s", d.dt_s), ("steps.dt_dem_s", dt_dem)] {
            need(
                key,
                dt,
                dt > 0.0 && dt <= critical,
                format!(
                    "above 0 and at most the DEM critical step {critical:.3e} s (the smallest \
                     grain, {:.2} mm, with six contacts of {} N/m)",
                    gradation.d_min() * 1e3,
                    law.kn
                ),
            )?;
        }
        if d.max_steps == 0 || d.resettle_steps == 0 {
            let key = if d.max_steps == 0 {
                "deposit.max_steps"
            } else {
                "deposit.resettle_steps"
            };
            return Err(bad(key, 0, "at least 1 step"));
        }
        Ok(DepositSpec {
            side: [d.side_x_mm * 1e-3, d.side_y_mm * 1e-3],
            grains: d.grains,
            gradation,
            sphericity: d.sphericity,
            density,
            seed: d.seed,
            g_level: d.g_level,
            law: ContactLaw {
                mu: d.friction,
                ..*law
            },
            local_damping: d.local_damping,
            ke_ratio: d.ke_ratio,
            dt: d.dt_s,
            max_steps: d.max_steps,
            tiles: d.tiles,
        })
    }
}

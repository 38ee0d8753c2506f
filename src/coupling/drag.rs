//! Drag on a grain from the surrounding fluid (paper Eqs. 19, 22-25).
//!
//! A [`DragLaw`] gives the interphase momentum exchange coefficient `beta` (kg m^-3 s^-1) from
//! the local porosity and slip; the drag on a grain of volume `V_a` is then Eq. 19,
//! `F_D = beta V_a / (1 - n_a) (u_fluid - u_grain)`, and the total interaction force Eq. 25,
//! `F_int = F_D / n_a - V_a rho_f g` (drag plus the pressure-gradient force of a fluid whose
//! only pressure gradient comes from the grains and gravity; the second term is buoyancy).
//! The interface is small so that other laws (Di Felice, Beetstra) can be added beside
//! [`ErgunWenYu`].
//!
//! Units: SI. Porosity `n` is dimensionless in (0, 1]; velocities m/s; `mu` Pa s.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// What a drag law sees of one grain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DragInput {
    /// Porosity at the grain, Eq. 21 (dimensionless).
    pub porosity: f64,
    /// Fluid velocity at the grain minus the grain's velocity, Eq. 20 (m/s).
    pub slip: DVec3,
    /// Volume-equivalent diameter of the grain (m).
    pub diameter: f64,
    /// Fluid density (kg/m^3).
    pub fluid_density: f64,
    /// Dynamic viscosity (Pa s).
    pub viscosity: f64,
}

/// A law for the interphase momentum exchange coefficient.
pub trait DragLaw: Sync {
    /// `beta` (kg m^-3 s^-1) of Eq. 19.
    fn beta(&self, input: &DragInput) -> f64;

    /// `beta / (1 - n)` (kg m^-3 s^-1), finite as `n -> 1`: a grain alone in clear fluid
    /// takes the law's own limit (Eq. 19's ratio, evaluated just below `n = 1`).
    fn beta_per_solid(&self, input: &DragInput) -> f64 {
        let solid = 1.0 - input.porosity;
        let eps = 1e-9;
        if solid <= eps {
            let probe = DragInput {
                porosity: 1.0 - eps,
                ..*input
            };
            return self.beta(&probe) / eps;
        }
        self.beta(input) / solid
    }

    /// Drag force on the grain, Eq. 19 (N), for a grain of volume `volume` (m^3).
    fn drag(&self, input: &DragInput, volume: f64) -> DVec3 {
        self.beta_per_solid(input) * volume * input.slip
    }

    /// The coefficient `K` (N s/m) of the drag term of Eq. 25 at this slip:
    /// `F_D / n = K (u_fluid - u_grain)`. A grain of mass `m` relaxes to the fluid in `m / K`;
    /// the fluid around it in `n rho_f V / ((1 - n) K)` (NOTES: `n (1 - n) rho_s / beta` and
    /// `n^2 rho_f / beta`).
    fn coefficient(&self, input: &DragInput, volume: f64) -> f64 {
        self.beta_per_solid(input) * volume / input.porosity
    }

    /// Total fluid force on the grain, Eq. 25 (N): drag over porosity plus buoyancy, for
    /// gravity `g` (m/s^2).
    fn interaction(&self, input: &DragInput, volume: f64, g: DVec3) -> DVec3 {
        self.drag(input, volume) / input.porosity - volume * input.fluid_density * g
    }
}

/// Ergun (1952) for dense beds and Wen & Yu (1966) for dilute ones, switched at n = 0.8
/// (Eq. 22), with the Schiller-Naumann drag coefficient (Eq. 23) and the particle Reynolds
/// number of Eq. 24. The two branches do not meet at n = 0.8 (a known jump of this classic
/// combination, kept as the paper uses it).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ErgunWenYu;

/// The porosity at which Eq. 22 switches from Ergun to Wen-Yu.
pub const ERGUN_LIMIT: f64 = 0.8;

/// Particle Reynolds number, Eq. 24.
#[inline]
pub fn particle_reynolds(input: &DragInput) -> f64 {
    input.slip.length() * input.porosity * input.fluid_density * input.diameter / input.viscosity
}

/// Drag coefficient of a sphere, Eq. 23 (Schiller-Naumann, constant above Re = 1000).
#[inline]
pub fn drag_coefficient(re: f64) -> f64 {
    if re > 1000.0 {
        0.44
    } else {
        24.0 / re * (1.0 + 0.15 * re.powf(0.687))
    }
}

impl DragLaw for ErgunWenYu {
    fn beta(&self, i: &DragInput) -> f64 {
        let n = i.porosity;
        let slip = i.slip.length();
        let d = i.diameter;
        if n <= ERGUN_LIMIT {
            150.0 * (1.0 - n).powi(2) / n * i.viscosity / (d * d)
                + 1.75 * (1.0 - n) * i.fluid_density / d * slip
        } else {
            let re = particle_reynolds(i);
            if re <= 0.0 {
                // C_d |u| -> 24 mu / (n rho d) as the slip vanishes: the Stokes limit.
                return 0.75 * 24.0 * i.viscosity / (n * i.fluid_density * d) * n * (1.0 - n) / d
                    * i.fluid_density
                    * n.powf(-2.65);
            }
            0.75 * drag_coefficient(re) * n * (1.0 - n) / d * i.fluid_density * slip * n.powf(-2.65)
        }
    }
}

/// The drag laws a run can name (static dispatch: the per-grain loop calls no trait object).
/// New laws (Di Felice, Beetstra) join here.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DragModel {
    /// [`ErgunWenYu`], the paper's law.
    #[default]
    ErgunWenYu,
}

impl DragLaw for DragModel {
    #[inline]
    fn beta(&self, input: &DragInput) -> f64 {
        match self {
            DragModel::ErgunWenYu => ErgunWenYu.beta(input),
        }
    }
}

/// Permeability (hydraulic conductivity, m/s) of a bed of grains of diameter `d` (m) and
/// porosity `n` by Kozeny-Carman in its standard form `k = rho g n^3 d^2 / (180 mu (1 - n)^2)`
/// (NOTES: the paper's Eq. 32 is garbled in print).
pub fn kozeny_carman_permeability(rho: f64, g: f64, n: f64, d: f64, mu: f64) -> f64 {
    rho * g * n.powi(3) * d * d / (180.0 * mu * (1.0 - n).powi(2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn input(n: f64, slip: f64) -> DragInput {
        DragInput {
            porosity: n,
            slip: DVec3::new(0.0, 0.0, slip),
            diameter: 2e-3,
            fluid_density: 1000.0,
            viscosity: 5.0,
        }
    }

    #[test]
    fn dilute_creeping_limit_is_stokes_drag() {
        // Paper Eq. 27: n -> 1 and Re << 1 give F = 3 pi mu d v.
        let v = 1e-4;
        let i = input(1.0, v);
        let vol = PI / 6.0 * 8e-9;
        let f = ErgunWenYu.drag(&i, vol);
        let stokes = 3.0 * PI * 5.0 * 2e-3 * v;
        // Eq. 23 keeps the Schiller-Naumann inertial correction, 1.4e-4 here.
        let re = v * 1000.0 * 2e-3 / 5.0;
        let corrected = stokes * (1.0 + 0.15 * re.powf(0.687));
        assert!(
            (f.z - corrected).abs() < 1e-6 * stokes,
            "{} vs {corrected}",
            f.z
        );
        assert!((f.z - stokes).abs() < 2e-4 * stokes);
        // Just below n = 1 the law is continuous with that limit (n^-2.65 factor).
        let f = ErgunWenYu.drag(&input(0.999, v), vol);
        let expect = stokes
            * 0.999f64.powf(-2.65)
            * (1.0 + 0.15 * particle_reynolds(&input(0.999, v)).powf(0.687));
        assert!((f.z - expect).abs() < 1e-9 * expect);
    }

    #[test]
    fn dense_bed_reproduces_ergun_friction_factor() {
        // A bed of grains with number density (1 - n) / V at slip u carries, per unit volume,
        // a fluid force (Eq. 25 without gravity) sum F_D / n = beta u / n. With the superficial
        // velocity v_s = n u this must be Ergun's pressure gradient, Eqs. 29-31:
        // f_p = (dP/H) d / (rho v_s^2) n^3 / (1 - n) = 150 / Gr_p + 1.75.
        for &(n, u, mu) in &[
            (0.476, 0.01, 1e-3),
            (0.43, 1e-3, 0.6),
            (0.4, 0.3, 1e-4),
            (0.7, 0.05, 0.04),
        ] {
            let mut i = input(n, u);
            i.viscosity = mu;
            let vol = PI / 6.0 * i.diameter.powi(3);
            let per_volume = ErgunWenYu.drag(&i, vol).z / i.porosity * (1.0 - n) / vol;
            let vs = n * u;
            let fp = per_volume * i.diameter / (i.fluid_density * vs * vs) * n.powi(3) / (1.0 - n);
            let gr = i.fluid_density * vs * i.diameter / ((1.0 - n) * mu);
            let ergun = 150.0 / gr + 1.75;
            assert!((fp - ergun).abs() < 1e-12 * ergun, "n {n}: {fp} vs {ergun}");
        }
    }

    #[test]
    fn interaction_adds_buoyancy_and_drag_opposes_slip() {
        let g = DVec3::new(0.0, 0.0, -9.81);
        let vol = 1e-9;
        let still = ErgunWenYu.interaction(&input(0.5, 0.0), vol, g);
        assert!((still - DVec3::new(0.0, 0.0, vol * 1000.0 * 9.81)).length() < 1e-18);
        // A grain sinking through still fluid (slip = fluid - grain points up) is pushed up.
        let f = ErgunWenYu.drag(&input(0.5, 1e-3), vol);
        assert!(f.z > 0.0);
    }

    #[test]
    fn drag_coefficient_nearly_meets_its_cap() {
        // 24 / Re (1 + 0.15 Re^0.687) at Re = 1000 is 0.4383: within 0.4 % of the cap.
        let below = drag_coefficient(1000.0);
        assert!((below - 0.44).abs() < 0.004 * 0.44, "{below}");
        assert!((drag_coefficient(1.0) - 24.0 * 1.15).abs() < 1e-12);
        assert_eq!(drag_coefficient(1000.1), 0.44);
    }

    #[test]
    fn prototype_permeability_is_coarse_sand() {
        // NOTES: the prototype (mu = 0.02 Pa s in the 1 g prototype, d = 2 mm, n = 0.43) has
        // the permeability of coarse sand in water, about 2.7 mm/s.
        let k = kozeny_carman_permeability(1000.0, 9.81, 0.43, 2e-3, 0.02);
        assert!((k - 2.7e-3).abs() < 0.1e-3, "{k}");
    }
}

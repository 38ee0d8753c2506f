//! Fluid particle state, struct of arrays, serialisable (a checkpoint is this and the time).
//!
//! Per particle: stable id, position (m), velocity (m/s), mass (kg), superficial density
//! `rs = n rho` (kg/m^3, what Eq. 6 evolves), porosity `n` (supplied from outside; the coupling
//! fills it with Eq. 10), intrinsic density `rho = rs / n` (kg/m^3, Eq. 11's), pressure (Pa),
//! and an external force (N) that the coupling fills (the `f_int` of Eq. 7, with its sign).
//!
//! Porosity comes in one of two kinds, told apart by [`FluidState::porosity_gradient`]:
//! - *carried* (the gradient is empty): each particle keeps its porosity as it moves, as a
//!   fluid with its own fixed porosity would (the SPH tests' porous columns);
//! - *field* (a gradient per particle): the porosity is a field of space, such as Eq. 10's
//!   around held or slowly moving grains, given at each particle with its spatial gradient.
//!   Between two evaluations of the field the integrator moves the porosity along that
//!   gradient with the particle, and continuity takes the gradient into account, so that a
//!   particle moving through a fixed porous medium keeps its intrinsic density (the
//!   `integrator` module doc says why that matters).
//!
//! The integrator also keeps the rates of its last force evaluation (acceleration without the
//! external force, density rate) and the positions at its last neighbour-list build, so that a
//! restored checkpoint continues bit for bit.
//!
//! Positions along periodic axes lie in the box up to half the Verlet skin: they are wrapped
//! when the neighbour lists are rebuilt, not every step.

use super::SphError;
use super::eos::Tait;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The fluid particles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FluidState {
    /// Simulated time (s).
    pub time: f64,
    /// Stable particle ids (never reused, independent of array order).
    pub id: Vec<u64>,
    /// Positions (m).
    pub position: Vec<DVec3>,
    /// Velocities (m/s).
    pub velocity: Vec<DVec3>,
    /// Masses (kg); constant, so total mass is conserved exactly.
    pub mass: Vec<f64>,
    /// Superficial density `rs = n rho` (kg/m^3), Eq. (6).
    pub superficial_density: Vec<f64>,
    /// Porosity `n` in (0, 1] (1 = pure fluid), supplied from outside.
    pub porosity: Vec<f64>,
    /// Spatial gradient of the porosity field at each particle (1/m), at fixed grains: empty
    /// for carried porosity, one per particle for a porosity field (module doc).
    #[serde(default)]
    pub porosity_gradient: Vec<DVec3>,
    /// Intrinsic density `rho = rs / n` (kg/m^3), kept consistent by the integrator.
    pub density: Vec<f64>,
    /// Pressure (Pa), Eq. (11), kept consistent by the integrator.
    pub pressure: Vec<f64>,
    /// External force per particle (N), e.g. the reaction of the grains (Eq. 26).
    pub external_force: Vec<DVec3>,
    /// Acceleration of the last evaluation without `external_force / mass` (m/s^2).
    pub acceleration: Vec<DVec3>,
    /// Rate of `rs` at the half step of the last step (kg/m^3/s; the integrator moves `rs`
    /// with it, and predicts the next half step's volumes from it).
    pub density_rate: Vec<f64>,
    /// Whether `acceleration` and `density_rate` belong to the present state. Clear it after
    /// changing positions, velocities or porosity by hand to force a fresh evaluation.
    pub rates_valid: bool,
    /// Fluid positions at the last neighbour-list build, and its time (s): a solver created
    /// for a restored state rebuilds the very same lists from them, so that a run continues
    /// bit for bit. Empty before the first build (or to force a fresh one).
    #[serde(default)]
    pub list_anchor: Vec<DVec3>,
    #[serde(default)]
    pub list_time: f64,
    /// Moment traces of the kernel correction (`[tr M, tr Mv]`, `forces::correction` module
    /// doc) per particle at the last evaluation, then at the one before: the next evaluation's
    /// correction factors are extrapolated from them. Empty before the first evaluation.
    #[serde(default)]
    pub kernel_moments: Vec<[f64; 4]>,
    /// Times (s) of those two evaluations, newest first.
    #[serde(default)]
    pub kernel_moment_times: [f64; 2],
    /// How many of the two are recorded (0 to 2); the integrator resets it when the rates are
    /// invalidated.
    #[serde(default)]
    pub kernel_moment_count: u8,
}

impl FluidState {
    /// Particles of spacing `dp` at `positions`, each with its porosity `n` and the intrinsic
    /// density `rho` it starts at: mass `m = n rho dp^3` (NOTES: so that the intrinsic density
    /// starts where it should inside the soil), `rs = n rho`, at rest. Ids are `0..N`.
    pub fn on_lattice(
        positions: Vec<DVec3>,
        dp: f64,
        porosity: Vec<f64>,
        intrinsic_density: Vec<f64>,
        eos: &Tait,
    ) -> Result<FluidState, SphError> {
        let n = positions.len();
        for (field, got) in [
            ("porosity", porosity.len()),
            ("intrinsic_density", intrinsic_density.len()),
        ] {
            if got != n {
                return Err(SphError::LengthMismatch {
                    field,
                    expected: n,
                    got,
                });
            }
        }
        let vol = dp * dp * dp;
        let rs: Vec<f64> = porosity
            .iter()
            .zip(&intrinsic_density)
            .map(|(n, r)| n * r)
            .collect();
        let s = FluidState {
            time: 0.0,
            id: (0..n as u64).collect(),
            mass: rs.iter().map(|r| r * vol).collect(),
            pressure: intrinsic_density.iter().map(|&r| eos.pressure(r)).collect(),
            density: intrinsic_density,
            superficial_density: rs,
            porosity,
            porosity_gradient: Vec::new(),
            velocity: vec![DVec3::ZERO; n],
            external_force: vec![DVec3::ZERO; n],
            acceleration: vec![DVec3::ZERO; n],
            density_rate: vec![0.0; n],
            rates_valid: false,
            list_anchor: Vec::new(),
            list_time: 0.0,
            kernel_moments: Vec::new(),
            kernel_moment_times: [0.0; 2],
            kernel_moment_count: 0,
            position: positions,
        };
        s.validate()?;
        Ok(s)
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// True when there is no particle.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Checks lengths and values; the error names the field and particle.
    pub fn validate(&self) -> Result<(), SphError> {
        let n = self.id.len();
        for (field, got) in [
            ("position", self.position.len()),
            ("velocity", self.velocity.len()),
            ("mass", self.mass.len()),
            ("superficial_density", self.superficial_density.len()),
            ("porosity", self.porosity.len()),
            ("density", self.density.len()),
            ("pressure", self.pressure.len()),
            ("external_force", self.external_force.len()),
            ("acceleration", self.acceleration.len()),
            ("density_rate", self.density_rate.len()),
        ] {
            if got != n {
                return Err(SphError::LengthMismatch {
                    field,
                    expected: n,
                    got,
                });
            }
        }
        if !(self.porosity_gradient.is_empty() || self.porosity_gradient.len() == n) {
            return Err(SphError::LengthMismatch {
                field: "porosity_gradient (empty for carried porosity)",
                expected: n,
                got: self.porosity_gradient.len(),
            });
        }
        for i in 0..n {
            let id = self.id[i];
            let bad = |field, value: f64, allowed| {
                Err(SphError::BadValue {
                    field,
                    id,
                    value,
                    allowed,
                })
            };
            let (x, v, f) = (self.position[i], self.velocity[i], self.external_force[i]);
            for k in 0..3 {
                if !x[k].is_finite() {
                    return bad("position", x[k], "must be finite");
                }
                if !v[k].is_finite() {
                    return bad("velocity", v[k], "must be finite");
                }
                if !f[k].is_finite() {
                    return bad("external_force", f[k], "must be finite");
                }
            }
            if let Some(g) = self.porosity_gradient.get(i)
                && !g.is_finite()
            {
                return bad("porosity_gradient", g.max_element(), "must be finite");
            }
            let por = self.porosity[i];
            if !(por.is_finite() && por > 0.0 && por <= 1.0) {
                return bad("porosity", por, "must lie in (0, 1]");
            }
            let m = self.mass[i];
            if !(m.is_finite() && m > 0.0) {
                return bad("mass", m, "must be positive and finite");
            }
            let rs = self.superficial_density[i];
            if !(rs.is_finite() && rs > 0.0) {
                return bad("superficial_density", rs, "must be positive and finite");
            }
        }
        Ok(())
    }

    /// Total mass (kg), summed in index order.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// Total linear momentum (kg m/s), summed in index order.
    pub fn momentum(&self) -> DVec3 {
        self.mass
            .iter()
            .zip(&self.velocity)
            .map(|(&m, &v)| m * v)
            .sum()
    }

    /// Total kinetic energy (J), summed in index order.
    pub fn kinetic_energy(&self) -> f64 {
        self.mass
            .iter()
            .zip(&self.velocity)
            .map(|(&m, v)| 0.5 * m * v.length_squared())
            .sum()
    }

    /// Largest speed (m/s).
    pub fn max_speed(&self) -> f64 {
        self.velocity.iter().map(|v| v.length()).fold(0.0, f64::max)
    }
}

/// Cell-centred lattice points `lo + (i + 1/2) dp` for `counts` cells per axis.
pub fn lattice(lo: DVec3, counts: [usize; 3], dp: f64) -> Vec<DVec3> {
    let mut out = Vec::with_capacity(counts[0] * counts[1] * counts[2]);
    for k in 0..counts[2] {
        for j in 0..counts[1] {
            for i in 0..counts[0] {
                out.push(lo + DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * dp);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_masses_follow_porosity() {
        let eos = Tait::new(1000.0, 50.0);
        let pos = lattice(DVec3::ZERO, [2, 2, 2], 0.004);
        let n = vec![0.43; 8];
        let rho = vec![1001.0; 8];
        let s = FluidState::on_lattice(pos, 0.004, n, rho, &eos).unwrap();
        let m = 0.43 * 1001.0 * 0.004f64.powi(3);
        assert!(s.mass.iter().all(|&x| (x - m).abs() < 1e-15));
        // Volume m / rs is dp^3.
        assert!((s.mass[0] / s.superficial_density[0] - 0.004f64.powi(3)).abs() < 1e-20);
    }

    #[test]
    fn bad_values_are_named() {
        let eos = Tait::new(1000.0, 50.0);
        let pos = lattice(DVec3::ZERO, [2, 1, 1], 0.004);
        let e = FluidState::on_lattice(pos.clone(), 0.004, vec![0.0, 1.0], vec![1e3; 2], &eos)
            .unwrap_err();
        assert!(e.to_string().contains("porosity"), "{e}");
        let e =
            FluidState::on_lattice(pos.clone(), 0.004, vec![1.0], vec![1e3; 2], &eos).unwrap_err();
        assert!(e.to_string().contains("porosity") && e.to_string().contains("1"));
        let mut s = FluidState::on_lattice(pos, 0.004, vec![1.0; 2], vec![1e3; 2], &eos).unwrap();
        s.velocity[1].y = f64::NAN;
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("id 1") && e.contains("velocity"), "{e}");
    }
}

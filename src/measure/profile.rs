//! Profiles over the whole column at chosen instants: excess pore pressure, `r_u` and the
//! lateral displacement relative to the base, in horizontal slices from the base to the
//! deposit's surface.
//!
//! - `r_u` of a slice divides its excess pore pressure, read at its centre
//!   ([`super::pressure`]), by the buoyant weight of the grains above its centre per unit area
//!   when the profiles were set.
//! - Lateral displacement (NOTES "Conventions"): the grains' mean displacement along x since
//!   the origin was taken (the start of shaking), unwrapped across the periodic sides, less the
//!   base's over the same time; grains are placed in slices by their present heights.

use super::pressure::CentreFit;
use super::probe::ROW_SPREAD;
use crate::sph::excess_pressure;
use crate::step::Simulation;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// One profile: its model time and per slice the excess pore pressure (Pa) and the lateral
/// displacement (m, NaN before the origin is taken).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    pub time: f64,
    pub excess: Vec<f64>,
    pub displacement: Vec<f64>,
}

/// The slices of a column and the profiles taken.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profiles {
    /// Slice boundaries from the base up (m).
    pub edges: Vec<f64>,
    /// Buoyant weight above each slice's centre per unit area at setting (Pa).
    pub buoyant: Vec<f64>,
    pub free_surface: f64,
    /// The grains' unwrapped centroids and the base's displacement (m) at the origin.
    pub origin: Option<(Vec<DVec3>, f64)>,
    pub profiles: Vec<Profile>,
}

/// The DEM base wall's displacement along x (m).
fn base_displacement(sim: &Simulation) -> f64 {
    sim.dem()
        .walls()
        .first()
        .map_or(0.0, |w| (w.point - w.origin).x)
}

impl Profiles {
    /// Slices of about `thickness` (m) between `base` and `surface` (m) of `sim` as it is
    /// now, excess pressures against the free surface `z_s` (m).
    pub fn new(sim: &Simulation, base: f64, surface: f64, thickness: f64, z_s: f64) -> Profiles {
        let n = ((surface - base) / thickness).round().max(1.0) as usize;
        let edges: Vec<f64> = (0..=n)
            .map(|i| base + (surface - base) * i as f64 / n as f64)
            .collect();
        let g = -sim.gravity().z;
        let rho_f = sim.solver().params().rho0;
        let l = sim.dem().config().domain.lengths();
        let buoyant = edges
            .windows(2)
            .map(|w| sim.buoyant_weight_above(0.5 * (w[0] + w[1]), g, rho_f) / (l.x * l.y))
            .collect();
        Profiles {
            edges,
            buoyant,
            free_surface: z_s,
            origin: None,
            profiles: Vec::new(),
        }
    }

    /// The slices' centres (m).
    pub fn centres(&self) -> Vec<f64> {
        self.edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
    }

    fn slice(&self, z: f64) -> Option<usize> {
        if z < self.edges[0] || z >= *self.edges.last()? {
            return None;
        }
        Some(self.edges.partition_point(|&e| e <= z) - 1)
    }

    /// Takes the grains' present positions and the base's as the displacements' origin.
    pub fn set_origin(&mut self, sim: &Simulation) {
        let dem = sim.dem();
        let x = (0..dem.state().len())
            .map(|k| dem.unwrapped_position(k))
            .collect();
        self.origin = Some((x, base_displacement(sim)));
    }

    /// Takes a profile of `sim` now.
    pub fn record(&mut self, sim: &Simulation) {
        let ns = self.edges.len() - 1;
        let mut fits = vec![CentreFit::default(); ns];
        let fluid = sim.fluid();
        let p = sim.solver().params();
        let centres = self.centres();
        for (i, x) in fluid.position.iter().enumerate() {
            if let Some(s) = self.slice(x.z) {
                fits[s].add(
                    x.z - centres[s],
                    excess_pressure(fluid.pressure[i], x.z, p.rho0, p.gravity, self.free_surface),
                );
            }
        }
        let (mut u, mut ng) = (vec![0.0; ns], vec![0usize; ns]);
        if let Some((x0, b0)) = &self.origin {
            let dem = sim.dem();
            let base = base_displacement(sim) - b0;
            for (k, x) in dem.state().position.iter().enumerate() {
                if let Some(s) = self.slice(x.z) {
                    u[s] += (dem.unwrapped_position(k).x - x0[k].x) - base;
                    ng[s] += 1;
                }
            }
        }
        let mean = |v: &[f64], n: &[usize]| -> Vec<f64> {
            v.iter()
                .zip(n)
                .map(|(s, &c)| if c > 0 { s / c as f64 } else { f64::NAN })
                .collect()
        };
        self.profiles.push(Profile {
            time: sim.time(),
            excess: fits
                .iter()
                .map(|f| f.at_centre(ROW_SPREAD * p.dp))
                .collect(),
            displacement: mean(&u, &ng),
        });
    }

    /// `r_u` of profile `i` (module doc).
    pub fn ru(&self, i: usize) -> Vec<f64> {
        self.profiles[i]
            .excess
            .iter()
            .zip(&self.buoyant)
            .map(|(e, b)| e / b)
            .collect()
    }
}

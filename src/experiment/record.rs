//! The experiment's basic time histories (the measurement spheres and the rest are a later
//! module): the base motion as both phases see it, and in horizontal slabs at the scenario's
//! depths the excess pore pressure, its ratio `r_u` and the grains' mean horizontal velocity,
//! from which the surface's acceleration follows. Reads the simulation, never changes it.
//!
//! - Excess pore pressure: the mean over the fluid particles in the slab of the SPH pressure
//!   less the hydrostatic pressure below the free surface of the fluid's mass
//!   (`sph::excess_pressure`, NOTES "Conventions").
//! - `r_u`: that over the initial vertical effective stress at the slab's centre, here the
//!   buoyant weight of the grains whose centroids lie above it per unit area,
//!   `sum m_a (1 - rho_f / rho_s) |g_z| / A`, at the saturation (NOTES' cross-check; the
//!   contact-stress measurement comes with the measurement spheres).
//! - Acceleration of the surface layer: the central difference of its grains' mean velocity
//!   over the records either side (an average over two record intervals, as an accelerometer's
//!   low-pass).

use crate::sph::excess_pressure;
use crate::step::Simulation;

/// A horizontal slab `[z_lo, z_hi)` (m, model) at `depth` (m, model) below the surface.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Slab {
    pub depth: f64,
    pub z_lo: f64,
    pub z_hi: f64,
    /// Initial vertical effective stress at the centre (Pa).
    pub stress: f64,
}

impl Slab {
    /// The centre's height (m).
    pub fn centre(&self) -> f64 {
        0.5 * (self.z_lo + self.z_hi)
    }

    fn contains(&self, z: f64) -> bool {
        (self.z_lo..self.z_hi).contains(&z)
    }
}

/// One record: model time, the base as the DEM and the SPH see it, and per slab the mean
/// excess pore pressure, `r_u` and the grains' mean horizontal velocity.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Record {
    pub time: f64,
    /// The signal's acceleration, velocity and displacement along x (closed form).
    pub base: [f64; 3],
    /// The DEM base wall's and the SPH base's displacement along x (m).
    pub dem_base: f64,
    pub sph_base: f64,
    pub excess: Vec<f64>,
    pub ru: Vec<f64>,
    pub velocity: Vec<f64>,
    /// Mean horizontal velocity of the surface layer's grains (m/s).
    pub surface_velocity: f64,
    /// Mean velocity along x of the free water above the deposit (m/s): on a slope it flows
    /// downslope before any shaking (NOTES "Setup facts").
    pub free_water_velocity: f64,
    /// The grains' largest speed (m/s).
    pub grain_speed_max: f64,
}

/// The slabs of a run and what they record.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Recorder {
    pub slabs: Vec<Slab>,
    /// The surface layer: grains with centroids above this height (m).
    pub surface_from: f64,
    /// The deposit's surface (m): fluid above it is free water.
    pub surface: f64,
    /// The free surface of the fluid's mass (m), the reference of the excess pressure.
    pub free_surface: f64,
    pub records: Vec<Record>,
}

impl Recorder {
    /// Slabs of thickness `slab` (m) centred at `depths` (m) below `surface` (m, the deposit's
    /// height), their initial effective stress from the grains of `sim` as they are now.
    pub fn new(sim: &Simulation, surface: f64, depths: &[f64], slab: f64, z_s: f64) -> Recorder {
        let g = -sim.gravity().z;
        let rho_f = sim.solver().params().rho0;
        let area = {
            let l = sim.dem().config().domain.lengths();
            l.x * l.y
        };
        let slabs = depths
            .iter()
            .map(|&d| {
                let zc = surface - d;
                let stress = sim.buoyant_weight_above(zc, g, rho_f) / area;
                Slab {
                    depth: d,
                    z_lo: zc - 0.5 * slab,
                    z_hi: zc + 0.5 * slab,
                    stress,
                }
            })
            .collect();
        Recorder {
            slabs,
            surface_from: surface - slab,
            surface,
            free_surface: z_s,
            records: Vec::new(),
        }
    }

    /// Records the present state of `sim`, whose base follows `base`.
    pub fn record(&mut self, sim: &Simulation, base: &crate::shaking::BaseMotion) {
        let fluid = sim.fluid();
        let p = sim.solver().params();
        let n = self.slabs.len();
        let (mut excess, mut count) = (vec![0.0; n], vec![0usize; n]);
        let (mut free, mut free_n) = (0.0, 0usize);
        for (i, x) in fluid.position.iter().enumerate() {
            if x.z > self.surface {
                free += fluid.velocity[i].x;
                free_n += 1;
            }
            for (s, slab) in self.slabs.iter().enumerate() {
                if slab.contains(x.z) {
                    excess[s] += excess_pressure(
                        fluid.pressure[i],
                        x.z,
                        p.rho0,
                        p.gravity,
                        self.free_surface,
                    );
                    count[s] += 1;
                }
            }
        }
        let st = sim.dem().state();
        let (mut vel, mut grains) = (vec![0.0; n], vec![0usize; n]);
        let (mut top, mut top_n) = (0.0, 0usize);
        for (x, v) in st.position.iter().zip(&st.velocity) {
            for (s, slab) in self.slabs.iter().enumerate() {
                if slab.contains(x.z) {
                    vel[s] += v.x;
                    grains[s] += 1;
                }
            }
            if x.z >= self.surface_from {
                top += v.x;
                top_n += 1;
            }
        }
        let mean = |sum: f64, n: usize| if n > 0 { sum / n as f64 } else { f64::NAN };
        let excess: Vec<f64> = excess
            .iter()
            .zip(&count)
            .map(|(e, &c)| mean(*e, c))
            .collect();
        let ru = excess
            .iter()
            .zip(&self.slabs)
            .map(|(e, s)| e / s.stress)
            .collect();
        let k = base.at(sim.time());
        let wall = sim.dem().walls()[0];
        self.records.push(Record {
            time: sim.time(),
            base: [k.acceleration, k.velocity, k.displacement],
            dem_base: (wall.point - wall.origin).x,
            sph_base: sim.walls().kinematics(0)[0].x,
            excess,
            ru,
            velocity: vel.iter().zip(&grains).map(|(v, &c)| mean(*v, c)).collect(),
            surface_velocity: mean(top, top_n),
            free_water_velocity: mean(free, free_n),
            grain_speed_max: st.velocity.iter().map(|v| v.length()).fold(0.0, f64::max),
        });
    }

    /// The surface layer's acceleration (m/s^2) at each record: the change of its mean velocity
    /// from the record before (0 at the first).
    pub fn surface_acceleration(&self) -> Vec<f64> {
        let r = &self.records;
        (0..r.len())
            .map(|i| {
                if i == 0 {
                    0.0
                } else {
                    (r[i].surface_velocity - r[i - 1].surface_velocity)
                        / (r[i].time - r[i - 1].time)
                }
            })
            .collect()
    }

    /// The largest `r_u` of slab `s` between model times `t0` and `t1` (s).
    pub fn peak_ru(&self, s: usize, t0: f64, t1: f64) -> f64 {
        self.records
            .iter()
            .filter(|r| r.time >= t0 && r.time <= t1)
            .map(|r| r.ru[s])
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

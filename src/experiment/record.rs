//! The experiment's time histories: the base motion as both phases see it, the measurement
//! volumes' records (`measure::Probes`: excess pore pressure, `r_u`, velocity and
//! acceleration, normalised drag, contact stress, strain, coordination) at the scenario's
//! depths, the surface layer's velocity, and profiles over the whole column
//! (`measure::Profiles`). Reads the simulation, never changes it.
//!
//! - The volumes are spheres of `output.sphere_radius_mm` on the column's axis, or slabs of
//!   `output.slab_mm` over the whole section where the column is too narrow for a sphere.
//! - `r_u` divides the excess pore pressure by the initial vertical effective stress of each
//!   volume: its contact stress `sigma'_zz` averaged over the second half of the relaxation,
//!   taken when the shaking starts (NOTES "Conventions"), and until then the buoyant weight of
//!   the grains above per unit area, the cross-check, which the run prints beside it.
//! - Strains and lateral displacements count from the start of shaking.
//! - Acceleration of the surface layer: the central difference of its grains' mean velocity
//!   over the records either side (an average over two record intervals, as an accelerometer's
//!   low-pass).

use crate::measure::{Probes, Profiles, Volume};
use crate::step::Simulation;
use glam::DVec3;

/// One record of what the volumes do not hold: model time, the base as the DEM and the SPH see
/// it, the surface layer and the free water.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Record {
    pub time: f64,
    /// The signal's acceleration, velocity and displacement along x (closed form).
    pub base: [f64; 3],
    /// The DEM base wall's and the SPH base's displacement along x (m).
    pub dem_base: f64,
    pub sph_base: f64,
    /// `r_u` per volume against the reference of the time (module doc).
    pub ru: Vec<f64>,
    /// Mean horizontal velocity of the surface layer's grains (m/s).
    pub surface_velocity: f64,
    /// Mean velocity along x of the free water above the deposit (m/s): on a slope it flows
    /// downslope before any shaking (NOTES "Setup facts").
    pub free_water_velocity: f64,
    /// The grains' largest speed (m/s).
    pub grain_speed_max: f64,
}

/// The volumes of a run and what they record.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Recorder {
    /// Depth of each volume's centre below the deposit's surface (m, model).
    pub depths: Vec<f64>,
    pub probes: Probes,
    pub profiles: Profiles,
    /// Model time of the next profile (s).
    pub next_profile: f64,
    /// Model time profiles are taken at (s).
    pub profile_every: f64,
    /// Model time the shaking started (s), once it has.
    pub shaking_from: Option<f64>,
    /// The surface layer: grains with centroids above this height (m).
    pub surface_from: f64,
    /// The deposit's surface (m): fluid above it is free water.
    pub surface: f64,
    /// The free surface of the fluid's mass (m), the reference of the excess pressure.
    pub free_surface: f64,
    pub records: Vec<Record>,
}

/// How the volumes are laid out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// Sphere radius (m), or slabs of `slab` (m) where none.
    pub sphere_radius: Option<f64>,
    pub slab: f64,
    /// Profiles: model time between them (s) and their slices' thickness (m).
    pub profile_every: f64,
    pub profile_slice: f64,
}

impl Layout {
    /// The volume whose centre is `depth` (m) below `surface` (m) in `sim`'s box.
    pub fn volume(&self, sim: &Simulation, surface: f64, depth: f64) -> Volume {
        let zc = surface - depth;
        match self.sphere_radius {
            Some(radius) => {
                let d = sim.dem().config().domain;
                let c = 0.5 * (d.lo() + d.hi());
                Volume::Sphere {
                    centre: DVec3::new(c.x, c.y, zc),
                    radius,
                }
            }
            None => Volume::Slab {
                z_lo: zc - 0.5 * self.slab,
                z_hi: zc + 0.5 * self.slab,
            },
        }
    }
}

impl Recorder {
    /// Volumes centred at `depths` (m) below `surface` (m, the deposit's height) as `layout`
    /// says, their reference stress from the grains of `sim` as they are now, excess pressures
    /// against the free surface `z_s` (m).
    pub fn new(
        sim: &Simulation,
        surface: f64,
        depths: &[f64],
        layout: &Layout,
        z_s: f64,
    ) -> Recorder {
        let volumes = depths
            .iter()
            .map(|&d| layout.volume(sim, surface, d))
            .collect();
        Recorder {
            depths: depths.to_vec(),
            probes: Probes::new(sim, volumes, z_s),
            profiles: Profiles::new(sim, 0.0, surface, layout.profile_slice, z_s),
            next_profile: sim.time(),
            profile_every: layout.profile_every,
            shaking_from: None,
            surface_from: surface - layout.slab,
            surface,
            free_surface: z_s,
            records: Vec::new(),
        }
    }

    /// The shaking starts: the reference stresses are taken from the contact stress of the
    /// records since model time `since` (s), strains and displacements count from now.
    pub fn start_shaking(&mut self, sim: &Simulation, since: f64) {
        let now = crate::measure::sample(sim, &self.probes.volumes, self.free_surface);
        self.probes.take_reference(since, &now);
        self.profiles.set_origin(sim);
        self.shaking_from = Some(sim.time());
    }

    /// Records the present state of `sim`, whose base follows `base`.
    pub fn record(&mut self, sim: &Simulation, base: &crate::shaking::BaseMotion) {
        self.probes.record(sim);
        if sim.time() >= self.next_profile - 0.5 * sim.dt() {
            self.profiles.record(sim);
            while self.next_profile <= sim.time() + 0.5 * sim.dt() {
                self.next_profile += self.profile_every;
            }
        }
        let i = self.probes.times.len() - 1;
        let ru = (0..self.depths.len())
            .map(|v| self.probes.ru(i, v))
            .collect();
        let fluid = sim.fluid();
        let (mut free, mut free_n) = (0.0, 0usize);
        for (x, v) in fluid.position.iter().zip(&fluid.velocity) {
            if x.z > self.surface {
                free += v.x;
                free_n += 1;
            }
        }
        let st = sim.dem().state();
        let (mut top, mut top_n) = (0.0, 0usize);
        for (x, v) in st.position.iter().zip(&st.velocity) {
            if x.z >= self.surface_from {
                top += v.x;
                top_n += 1;
            }
        }
        let mean = |sum: f64, n: usize| if n > 0 { sum / n as f64 } else { f64::NAN };
        let k = base.at(sim.time());
        let wall = sim.dem().walls()[0];
        self.records.push(Record {
            time: sim.time(),
            base: [k.acceleration, k.velocity, k.displacement],
            dem_base: (wall.point - wall.origin).x,
            sph_base: sim.walls().kinematics(0)[0].x,
            ru,
            surface_velocity: mean(top, top_n),
            free_water_velocity: mean(free, free_n),
            grain_speed_max: st.velocity.iter().map(|v| v.length()).fold(0.0, f64::max),
        });
    }

    /// The surface layer's acceleration (m/s^2) at each record: the central difference of its
    /// mean velocity over the records either side (one-sided at the ends).
    pub fn surface_acceleration(&self) -> Vec<f64> {
        let times: Vec<f64> = self.records.iter().map(|r| r.time).collect();
        crate::measure::probe::central_difference(&times, |i| self.records[i].surface_velocity)
    }

    /// `r_u` of volume `v` at record `i` against the reference taken at the shaking's start
    /// (the buoyant weight above before it is taken).
    pub fn ru(&self, i: usize, v: usize) -> f64 {
        self.probes.ru(i, v)
    }

    /// The largest `r_u` of volume `v` between model times `t0` and `t1` (s).
    pub fn peak_ru(&self, v: usize, t0: f64, t1: f64) -> f64 {
        (0..self.records.len())
            .filter(|&i| self.records[i].time >= t0 && self.records[i].time <= t1)
            .map(|i| self.ru(i, v))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Whether the histories fit `volumes` volumes and `grains` grains (a checkpoint's check).
    pub fn fits(&self, volumes: usize, grains: usize) -> bool {
        let slices = self.profiles.edges.len().saturating_sub(1);
        self.depths.len() == volumes
            && self.probes.volumes.len() == volumes
            && self.probes.buoyant.len() == volumes
            && self
                .probes
                .contact
                .as_ref()
                .is_none_or(|c| c.contact.len() == volumes)
            && self.probes.samples.len() == self.records.len()
            && self.probes.times.len() == self.records.len()
            && self.profiles.buoyant.len() == slices
            && self
                .profiles
                .profiles
                .iter()
                .all(|p| p.excess.len() == slices && p.displacement.len() == slices)
            && self.probes.samples.iter().all(|s| s.len() == volumes)
            && self.records.iter().all(|r| r.ru.len() == volumes)
            && self
                .profiles
                .origin
                .as_ref()
                .is_none_or(|(x, _)| x.len() == grains)
    }
}

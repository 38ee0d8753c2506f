//! [`Probes`]: measurement volumes and what they record at the output cadence (module doc of
//! [`crate::measure`] for each quantity).

use super::pressure::CentreFit;
use super::strain::{integrate, velocity_gradient};
use super::stress::{Legs, Sym, contact_stress};
use super::volume::Volume;
use crate::sph::excess_pressure;
use crate::step::Simulation;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The spread of heights (in particle spacings) above which a volume's excess pressure is
/// read off a fitted line at its centre rather than averaged ([`super::pressure`]): a quarter
/// spacing, well above the jitter of one row and well below two rows' half spacing.
pub(crate) const ROW_SPREAD: f64 = 0.25;

/// What one volume holds at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Grains and fluid particles inside.
    pub grains: u32,
    pub fluid: u32,
    /// Excess pore pressure of the fluid particles inside, at the centre's height (Pa; NaN
    /// with none): their mean, read off a least-squares line in height where they spread
    /// over more than one row ([`super::pressure`]).
    pub excess: f64,
    /// Mean grain velocity (m/s).
    pub velocity: DVec3,
    /// Mean vertical drag `F_D / n` (Eq. 25) over the mean buoyant weight
    /// `(m - rho_f V) |g_z|` of the grains inside: 1 when they float.
    pub drag_ratio: f64,
    /// Contact stress, compression positive (Pa), `[xx, yy, zz, xy, xz, yz]`.
    pub stress: Sym,
    /// Velocity gradient `dv_i / dx_j` (1/s), row-major.
    pub gradient: [f64; 9],
    /// Coordination number.
    pub coordination: f64,
}

/// The reference vertical effective stress of each volume, for `r_u`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// From the contact stress `sigma_zz`, its mean over the records from model time `since`
    /// (s) to when it was taken (Pa).
    pub contact: Vec<f64>,
    pub since: f64,
    /// The buoyant weight of the grains whose centroids lie above each volume's centre, per
    /// unit area, when the probes were set (Pa): NOTES' cross-check.
    pub buoyant: Vec<f64>,
}

/// Measurement volumes and their records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Probes {
    pub volumes: Vec<Volume>,
    /// The free surface of the fluid's mass (m), the reference of the excess pressure.
    pub free_surface: f64,
    /// The buoyant weight above each volume's centre per unit area when set (Pa).
    pub buoyant: Vec<f64>,
    /// The contact-stress reference, once taken ([`Probes::take_reference`]).
    pub contact: Option<Reference>,
    /// Model times of the records (s).
    pub times: Vec<f64>,
    /// `samples[record][volume]`.
    pub samples: Vec<Vec<Sample>>,
}

impl Probes {
    /// Probes of `volumes` in `sim` as it is now, excess pressures against the free surface
    /// `z_s` (m).
    pub fn new(sim: &Simulation, volumes: Vec<Volume>, z_s: f64) -> Probes {
        let g = -sim.gravity().z;
        let rho_f = sim.solver().params().rho0;
        let area = {
            let l = sim.dem().config().domain.lengths();
            l.x * l.y
        };
        let buoyant = volumes
            .iter()
            .map(|v| sim.buoyant_weight_above(v.centre_height(), g, rho_f) / area)
            .collect();
        Probes {
            volumes,
            free_surface: z_s,
            buoyant,
            contact: None,
            times: Vec::new(),
            samples: Vec::new(),
        }
    }

    /// Records every volume's sample of `sim` now.
    pub fn record(&mut self, sim: &Simulation) {
        let s = sample(sim, &self.volumes, self.free_surface);
        self.times.push(sim.time());
        self.samples.push(s);
    }

    /// Takes the reference effective stress of each volume from its contact stress
    /// `sigma_zz`, averaged over the records from model time `since` (s) on, or `now` (the
    /// volumes' samples at this instant) when no record is that late.
    pub fn take_reference(&mut self, since: f64, now: &[Sample]) {
        let from = self
            .times
            .iter()
            .position(|&t| t >= since)
            .unwrap_or(self.times.len());
        let rows: Vec<&[Sample]> = if from < self.samples.len() {
            self.samples[from..].iter().map(Vec::as_slice).collect()
        } else {
            vec![now]
        };
        let contact = (0..self.volumes.len())
            .map(|v| rows.iter().map(|r| r[v].stress[2]).sum::<f64>() / rows.len() as f64)
            .collect();
        self.contact = Some(Reference {
            contact,
            since,
            buoyant: self.buoyant.clone(),
        });
    }

    /// The reference effective stress of volume `v` (Pa): the contact stress once taken, the
    /// buoyant weight above before.
    pub fn reference(&self, v: usize) -> f64 {
        self.contact
            .as_ref()
            .map_or(self.buoyant[v], |r| r.contact[v])
    }

    /// `r_u` of volume `v` at record `i`.
    pub fn ru(&self, i: usize, v: usize) -> f64 {
        self.samples[i][v].excess / self.reference(v)
    }

    /// The mean grain acceleration of volume `v` at each record (m/s^2): the central
    /// difference of the mean velocity over the records either side (one-sided at the ends),
    /// an average over two record intervals, as an accelerometer's low-pass.
    pub fn acceleration(&self, v: usize) -> Vec<DVec3> {
        central_difference(&self.times, |i| self.samples[i][v].velocity)
    }

    /// The strain of volume `v` at each record from the record at or after model time `from`
    /// (s) (`strain::integrate`).
    pub fn strain(&self, v: usize, from: f64) -> Vec<Sym> {
        let start = self
            .times
            .iter()
            .position(|&t| t >= from)
            .unwrap_or(self.times.len());
        let g: Vec<[f64; 9]> = self.samples.iter().map(|r| r[v].gradient).collect();
        if start >= self.times.len() {
            return vec![[0.0; 6]; self.times.len()];
        }
        integrate(&self.times, &g, start)
    }
}

/// The rate of change of `value` at each of `times` (s): the central difference over the
/// records either side (one-sided at the ends), zero with fewer than two records.
pub fn central_difference<T>(times: &[f64], value: impl Fn(usize) -> T) -> Vec<T>
where
    T: Copy + Default + std::ops::Sub<Output = T> + std::ops::Div<f64, Output = T>,
{
    let n = times.len();
    (0..n)
        .map(|i| {
            if n < 2 {
                return T::default();
            }
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            (value(b) - value(a)) / (times[b] - times[a])
        })
        .collect()
}

/// Each volume's sample of `sim` now, excess pressures against the free surface `z_s` (m).
pub fn sample(sim: &Simulation, volumes: &[Volume], z_s: f64) -> Vec<Sample> {
    let dem = sim.dem();
    let domain = dem.config().domain;
    let st = dem.state();
    let inside: Vec<Vec<bool>> = volumes
        .iter()
        .map(|v| v.flags(&domain, &st.position))
        .collect();
    let stress = contact_stress(dem, volumes, &inside, Legs::Clipped);
    let fluid = sim.fluid();
    let p = sim.solver().params();
    let g = -sim.gravity().z;
    let coupling = sim.exchange().grains();
    let vol = sim.grain_volumes();
    volumes
        .iter()
        .enumerate()
        .map(|(v, volume)| {
            let members: Vec<usize> = (0..st.len()).filter(|&k| inside[v][k]).collect();
            let mut fit = CentreFit::default();
            let zc = volume.centre_height();
            for (i, &x) in fluid.position.iter().enumerate() {
                if volume.contains(&domain, x) {
                    fit.add(
                        x.z - zc,
                        excess_pressure(fluid.pressure[i], x.z, p.rho0, p.gravity, z_s),
                    );
                }
            }
            let ng = members.len();
            let velocity = members.iter().map(|&k| st.velocity[k]).sum::<DVec3>() / ng as f64;
            let drag: f64 = members
                .iter()
                .map(|&k| coupling.get(k).map_or(0.0, |c| c.drag.z))
                .sum();
            let weight: f64 = members
                .iter()
                .map(|&k| (st.mass[k] - p.rho0 * vol[k]) * g)
                .sum();
            Sample {
                grains: ng as u32,
                fluid: fit.count(),
                excess: fit.at_centre(ROW_SPREAD * p.dp),
                velocity,
                drag_ratio: drag / weight,
                stress: stress[v].0,
                gradient: velocity_gradient(volume, &domain, &st.position, &st.velocity, &members),
                coordination: stress[v].1,
            }
        })
        .collect()
}

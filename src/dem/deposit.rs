//! Deposit preparation (paper Section 4.1): blocks of a gradation placed loosely without
//! overlaps on a lattice in a tall box periodic in x and y over a base wall, settled under a
//! g-level until the kinetic energy falls below a fraction of the potential energy released,
//! then measured (porosity, coordination number, height, the load on the base).
//!
//! Porosity is steered by the friction used while settling (paper Section 4.1: about 0.43);
//! PFC local damping speeds the settling up (NOTES: preparation only).
//!
//! Saved deposits are JSON (serde_json): shapes, grain state, box and report, readable and
//! diffable. The file format belongs in `io/` once that module exists.

use super::{
    ContactLaw, DemConfig, DemError, DemSystem, GrainInit, GrainState, ShapeLibrary, Wall,
    WallMotion,
};
use crate::domain::Domain;
use crate::geometry::shape::grain_rng;
use crate::geometry::{BlockGenerator, Gradation};
use glam::{DQuat, DVec3};
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// What to prepare.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DepositSpec {
    /// Periodic box sides in x and y (m).
    pub side: [f64; 2],
    /// Number of grains.
    pub grains: usize,
    /// Diameters (volume-equivalent).
    pub gradation: Gradation,
    /// Wadell sphericity of the blocks.
    pub sphericity: f64,
    /// Grain density (kg/m^3).
    pub density: f64,
    /// Seed of shapes and orientations.
    pub seed: u64,
    /// g-level: gravity is `-g_level 9.81` along z (m/s^2).
    pub g_level: f64,
    /// Contact law while settling (its friction steers the porosity).
    pub law: ContactLaw,
    /// PFC local damping while settling, in [0, 1).
    pub local_damping: f64,
    /// Settled when kinetic energy / potential energy released falls below this.
    pub ke_ratio: f64,
    /// Time step (s).
    pub dt: f64,
    /// Give up after this many steps.
    pub max_steps: u64,
}

/// Measurements of a settled deposit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DepositReport {
    /// Steps taken and model time (s).
    pub steps: u64,
    pub time: f64,
    /// Kinetic over released potential energy at the end.
    pub ke_ratio: f64,
    /// Height of the highest grain top above the base (m).
    pub height: f64,
    /// Porosity with the height above: `1 - sum V / (A height)` (biased high by the rough
    /// surface).
    pub porosity_bulk: f64,
    /// Porosity of the slab from one largest diameter above the base to one below the highest
    /// centroid, counting grains whose centroids lie in it (`None` if the deposit is too thin).
    pub porosity_slab: Option<f64>,
    /// Mean coordination number (grain-grain contacts with non-zero normal force x 2 / N).
    pub coordination: f64,
    /// Vertical force on the base over the total weight.
    pub base_load_ratio: f64,
}

/// A deposit: everything needed to rebuild the system.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Deposit {
    pub spec: DepositSpec,
    pub domain: Domain,
    pub library: ShapeLibrary,
    pub state: GrainState,
    pub report: DepositReport,
}

/// A uniform random rotation (Shoemake) from three uniforms.
fn uniform_rotation(u1: f64, u2: f64, u3: f64) -> DQuat {
    let tau = std::f64::consts::TAU;
    DQuat::from_xyzw(
        (1.0 - u1).sqrt() * (tau * u2).sin(),
        (1.0 - u1).sqrt() * (tau * u2).cos(),
        u1.sqrt() * (tau * u3).sin(),
        u1.sqrt() * (tau * u3).cos(),
    )
    .normalize()
}

impl DepositSpec {
    /// Checks the numbers, naming the first bad one.
    pub fn validate(&self) -> Result<(), DemError> {
        super::positive("deposit side x (m)", self.side[0])?;
        super::positive("deposit side y (m)", self.side[1])?;
        if self.grains == 0 {
            return Err(DemError::Parameter {
                name: "deposit grain count",
                value: 0.0,
                allowed: "must be at least 1",
            });
        }
        super::positive("grain density (kg/m^3)", self.density)?;
        super::positive("g-level", self.g_level)?;
        super::positive("settling kinetic energy ratio", self.ke_ratio)?;
        self.law.validate()
    }

    /// The loose initial system: grains on a lattice of cells one largest bounding diameter
    /// (plus 5 %) wide, lowest first, jittered within their cells, at rest with random
    /// orientations.
    pub fn initial_system(&self) -> Result<DemSystem, DemError> {
        self.validate()?;
        let generator = BlockGenerator::new(self.sphericity)?;
        let blocks = generator.grains(&self.gradation, self.seed, self.grains)?;
        let mut library = ShapeLibrary::new();
        for b in blocks {
            library.add_block(b)?;
        }
        let cell = 2.1 * library.max_bounding_radius();
        let nx = (self.side[0] / cell).floor() as usize;
        let ny = (self.side[1] / cell).floor() as usize;
        if nx == 0 || ny == 0 {
            return Err(DemError::Parameter {
                name: "deposit side (m)",
                value: self.side[0].min(self.side[1]),
                allowed: "must hold at least one grain diameter",
            });
        }
        let (cx, cy) = (self.side[0] / nx as f64, self.side[1] / ny as f64);
        let layers = self.grains.div_ceil(nx * ny);
        let top = (layers as f64 + 1.0) * cell;
        let domain = Domain::new(
            DVec3::ZERO,
            DVec3::new(self.side[0], self.side[1], top),
            [true, true, false],
        )?;
        let grains: Vec<GrainInit> = (0..self.grains)
            .map(|k| {
                let (ix, iy, iz) = (k % nx, (k / nx) % ny, k / (nx * ny));
                // An orientation stream apart from the shape streams of the same seed.
                let mut rng = grain_rng(self.seed ^ 0x005e_ed0f_0de9, k as u64);
                let q = uniform_rotation(rng.random(), rng.random(), rng.random());
                // Jitter within the cell's free margin, so that grains do not fall in columns
                // straight onto one another (which friction can hold as towers).
                let free = 0.5 * cx.min(cy).min(cell) - library.shapes()[k].bounding_radius();
                let jitter = DVec3::new(
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                ) * (2.0 * free.max(0.0));
                GrainInit {
                    orientation: q,
                    ..GrainInit::at_rest(
                        k as u64,
                        k,
                        DVec3::new(
                            (ix as f64 + 0.5) * cx,
                            (iy as f64 + 0.5) * cy,
                            (iz as f64 + 0.5) * cell,
                        ) + jitter,
                        self.density,
                    )
                }
            })
            .collect();
        let mut cfg = DemConfig::new(domain, self.dt);
        cfg.gravity = DVec3::new(0.0, 0.0, -9.81 * self.g_level);
        cfg.law = self.law;
        cfg.local_damping = self.local_damping;
        let base = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed)?;
        DemSystem::new(cfg, library, &grains, vec![base])
    }

    /// Prepares a settled deposit. Checks the energy ratio every 500 steps.
    pub fn prepare(&self) -> Result<Deposit, DemError> {
        let mut sys = self.initial_system()?;
        let z0: Vec<f64> = sys.state().position.iter().map(|x| x.z).collect();
        let g = 9.81 * self.g_level;
        // JSON has no infinity: the largest finite number stands for "not yet measured".
        let mut ratio = f64::MAX;
        while sys.step_count() < self.max_steps {
            sys.steps(500);
            let st = sys.state();
            let released: f64 = (0..st.len())
                .map(|k| st.mass[k] * g * (z0[k] - st.position[k].z))
                .sum();
            ratio = sys.kinetic_energy() / released;
            if released > 0.0 && ratio < self.ke_ratio {
                break;
            }
        }
        let report = measure(&sys, sys.step_count(), ratio);
        Ok(Deposit {
            spec: self.clone(),
            domain: sys.config().domain,
            library: sys.library().clone(),
            state: sys.state().clone(),
            report,
        })
    }
}

/// Measures a deposit in `sys` (base wall first among its walls).
pub fn measure(sys: &DemSystem, steps: u64, ke_ratio: f64) -> DepositReport {
    let st = sys.state();
    let lib = sys.library();
    let area = {
        let l = sys.config().domain.lengths();
        l.x * l.y
    };
    let mut height = 0.0f64;
    let mut zc_max = 0.0f64;
    let mut volume = 0.0;
    let mut weight = 0.0;
    let mut dmax = 0.0f64;
    for k in 0..st.len() {
        let s = &lib.shapes()[st.shape[k] as usize];
        height = height.max(st.position[k].z + s.bounding_radius());
        zc_max = zc_max.max(st.position[k].z);
        volume += s.volume();
        weight += st.mass[k];
        dmax = dmax.max(2.0 * s.bounding_radius());
    }
    weight *= -sys.config().gravity.z;
    let (lo, hi) = (dmax, zc_max - dmax);
    let porosity_slab = if hi > lo {
        let v: f64 = (0..st.len())
            .filter(|&k| (lo..hi).contains(&st.position[k].z))
            .map(|k| lib.shapes()[st.shape[k] as usize].volume())
            .sum();
        Some(1.0 - v / (area * (hi - lo)))
    } else {
        None
    };
    DepositReport {
        steps,
        time: sys.time(),
        ke_ratio,
        height,
        porosity_bulk: 1.0 - volume / (area * height),
        porosity_slab,
        coordination: sys.coordination_number(),
        base_load_ratio: sys.wall_forces().first().map_or(0.0, |f| -f.z) / weight,
    }
}

impl Deposit {
    /// The deposit as JSON text.
    pub fn to_json(&self) -> Result<String, DemError> {
        serde_json::to_string(self).map_err(|e| DemError::State(e.to_string()))
    }

    /// A deposit from JSON text, checked for consistency.
    pub fn from_json(text: &str) -> Result<Deposit, DemError> {
        let d: Deposit = serde_json::from_str(text).map_err(|e| DemError::State(e.to_string()))?;
        d.state.check_lengths().map_err(DemError::State)?;
        Ok(d)
    }

    /// A system over this deposit's grains with `config` (its domain is replaced by the
    /// deposit's) and the given walls. Contact history starts afresh.
    pub fn system(&self, mut config: DemConfig, walls: Vec<Wall>) -> Result<DemSystem, DemError> {
        config.domain = self.domain;
        DemSystem::from_state(config, self.library.clone(), self.state.clone(), walls)
    }
}

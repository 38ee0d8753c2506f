//! Deposit preparation (paper Section 4.1): blocks of a gradation placed loosely without
//! overlaps on a lattice in a tall box periodic in x and y over a base wall, settled under a
//! g-level until the kinetic energy falls below a fraction of the potential energy released,
//! then measured (porosity, coordination number, height, the load on the base).
//!
//! Porosity is steered by the friction used while settling (paper Section 4.1: about 0.43);
//! PFC local damping speeds the settling up (NOTES: preparation only).
//!
//! This module owns the spec ([`DepositSpec`]), the loose start and the measurement, and the
//! in-memory deposit ([`Deposit`]: everything needed to rebuild the system); the settling loop
//! is in `settle`, the tiling of a periodic deposit in `tile`. A deposit is plain state
//! (serde-serialisable); its file format (`quicksand-deposit-1`, JSON) is
//! [`crate::io::deposit`]. Units: SI (m, kg, s).

use crate::dem::{
    ContactLaw, DemConfig, DemError, DemSystem, GrainInit, GrainState, SavedContacts, ShapeLibrary,
    Wall, WallMotion, positive,
};
use crate::domain::Domain;
use crate::geometry::shape::grain_rng;
use crate::geometry::{BlockGenerator, Gradation};
use glam::{DQuat, DVec3};
use rand::RngExt;
use serde::{Deserialize, Serialize};

mod settle;
mod tile;

#[cfg(test)]
pub(crate) mod tests;

pub use settle::{CHECK_EVERY, SettleProgress};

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
    /// Copies of one settled column along x and y (`[1, 1]`: the deposit is settled whole).
    /// A tiled deposit is a column of `grains / (tiles_x tiles_y)` grains on sides
    /// `side / tiles`, settled (and re-settled) alone and repeated across its periodic faces
    /// with its contact history ([`Deposit::tiled_at_rest`]): the same forces on every copy,
    /// so the tiled deposit is at rest as the column was, for the column's cost. Its fabric
    /// repeats with the column's period. Files of untiled deposits do not write the key.
    #[serde(default = "untiled", skip_serializing_if = "is_untiled")]
    pub tiles: [usize; 2],
}

fn untiled() -> [usize; 2] {
    [1, 1]
}

fn is_untiled(t: &[usize; 2]) -> bool {
    *t == [1, 1]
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

impl DepositReport {
    /// The deposit's porosity: the interior slab's where the deposit is thick enough to have
    /// one, else the bulk value.
    pub fn porosity(&self) -> f64 {
        self.porosity_slab.unwrap_or(self.porosity_bulk)
    }
}

/// A deposit: everything needed to rebuild the system.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Deposit {
    pub spec: DepositSpec,
    pub domain: Domain,
    pub library: ShapeLibrary,
    pub state: GrainState,
    pub report: DepositReport,
    /// Contact history at the save (empty in files written before it was kept), restored by
    /// [`Deposit::system`] so that the deposit reloads in the equilibrium it was saved in.
    pub contacts: SavedContacts,
    /// The buoyant re-settling under a pore fluid already applied to this state, if any
    /// ([`Saturation::resettle`](crate::scenario::saturated::Saturation::resettle)); `None` for a deposit as settled dry.
    pub resettled: Option<Resettled>,
}

/// A re-settling of a deposit under a reduced (buoyant) gravity, as recorded in its file, so
/// that saturating it again does not repeat it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Resettled {
    /// DEM steps taken.
    pub steps: u64,
    /// The gravity they were taken under (m/s^2).
    pub gravity: [f64; 3],
    /// The PFC local damping they were taken with.
    pub damping: f64,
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
    /// The full-size deposit of paper Section 4.1, checked by the `deposit` validation case
    /// and the defaults of `quicksand deposit`: 2,000 blocks of d_eq uniform in 1.5-2.5 mm and
    /// sphericity 0.98 settled at 30 g in a 24 x 24 mm periodic box.
    pub fn paper() -> DepositSpec {
        DepositSpec {
            side: [0.024, 0.024],
            grains: 2000,
            gradation: Gradation::uniform(1.5e-3, 2.5e-3).expect("valid gradation"),
            sphericity: 0.98,
            density: 2650.0,
            seed: 2026,
            g_level: 30.0,
            // Table 1's law; its friction 0.5 steers the porosity.
            law: ContactLaw::table1(),
            local_damping: 0.3,
            ke_ratio: 1e-8,
            // The paper's DEM step; below the critical-step bound for 6 contacts per grain.
            dt: 6e-7,
            max_steps: 400_000,
            tiles: untiled(),
        }
    }

    /// The column that a tiled spec is settled as (module doc of [`DepositSpec::tiles`]): the
    /// sides divided by the tiles, the grains by their product, one tile. An untiled spec is
    /// its own column. Call [`DepositSpec::validate`] first: it checks that the grains divide.
    pub fn column(&self) -> DepositSpec {
        let [tx, ty] = self.tiles;
        DepositSpec {
            side: [self.side[0] / tx as f64, self.side[1] / ty as f64],
            grains: self.grains / (tx * ty).max(1),
            tiles: untiled(),
            ..self.clone()
        }
    }

    /// Checks the numbers, naming the first bad one.
    pub fn validate(&self) -> Result<(), DemError> {
        positive("deposit side x (m)", self.side[0])?;
        positive("deposit side y (m)", self.side[1])?;
        if self.grains == 0 {
            return Err(DemError::Parameter {
                name: "deposit grain count",
                value: 0.0,
                allowed: "must be at least 1",
            });
        }
        let [tx, ty] = self.tiles;
        if tx == 0 || ty == 0 || !self.grains.is_multiple_of(tx * ty) {
            return Err(DemError::Parameter {
                name: "deposit tiles (x times y) dividing the grain count",
                value: (tx * ty) as f64,
                allowed: "each at least 1, their product a divisor of the grain count",
            });
        }
        positive("grain density (kg/m^3)", self.density)?;
        positive("g-level", self.g_level)?;
        positive("settling kinetic energy ratio", self.ke_ratio)?;
        self.law.validate()
    }

    /// The loose initial system: grains on a lattice of cells one largest bounding diameter
    /// (plus 5 %) wide, lowest first, jittered within their cells, at rest with random
    /// orientations.
    pub fn initial_system(&self) -> Result<DemSystem, DemError> {
        self.validate()?;
        let library = self.library()?;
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

impl DepositSpec {
    /// The shape library of this spec: blocks `0..grains` of its seed, in order.
    pub fn library(&self) -> Result<ShapeLibrary, DemError> {
        self.library_of(self.grains)
    }

    /// The library of this spec's seed and gradation with `count` blocks (the library of the
    /// same spec with `grains = count`).
    pub fn library_of(&self, count: usize) -> Result<ShapeLibrary, DemError> {
        let generator = BlockGenerator::new(self.sphericity)?;
        let blocks = generator.grains(&self.gradation, self.seed, count)?;
        let mut library = ShapeLibrary::new();
        for b in blocks {
            library.add_block(b)?;
        }
        Ok(library)
    }
}

impl Deposit {
    /// A system over this deposit's grains with `config` (its domain is replaced by the
    /// deposit's) and the given walls, the base wall first (the deposit's wall contacts are
    /// those of its base, wall 0), with the saved contact history restored.
    pub fn system(&self, mut config: DemConfig, walls: Vec<Wall>) -> Result<DemSystem, DemError> {
        config.domain = self.domain;
        let mut sys =
            DemSystem::from_state(config, self.library.clone(), self.state.clone(), walls)?;
        sys.restore_contacts(&self.contacts)?;
        Ok(sys)
    }
}

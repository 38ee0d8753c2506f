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

use super::law::ContactHistory;
use super::{
    ContactKey, ContactLaw, DemConfig, DemError, DemSystem, GrainInit, GrainState, SavedContacts,
    ShapeLibrary, Wall, WallMotion,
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

/// Steps between two checks of the settling criterion.
pub const CHECK_EVERY: u64 = 500;

/// Where a settling run stands, at each check of its criterion.
#[derive(Debug, Clone, Copy)]
pub struct SettleProgress<'a> {
    /// The system being settled (to snapshot it: [`DepositSpec::snapshot`]).
    pub system: &'a DemSystem,
    /// Steps taken and the limit.
    pub steps: u64,
    pub max_steps: u64,
    /// Model time (s).
    pub time: f64,
    /// Kinetic over released potential energy (`f64::MAX` before any is released).
    pub ke_ratio: f64,
    /// Vertical force on the base over the total weight.
    pub base_load_ratio: f64,
    /// Touching grain-grain contacts.
    pub contacts: usize,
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
    /// (`scenario::saturated::Saturation::resettle`); `None` for a deposit as settled dry.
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

    /// Prepares a settled deposit. Checks the energy ratio every [`CHECK_EVERY`] steps.
    pub fn prepare(&self) -> Result<Deposit, DemError> {
        self.prepare_with(|_| {})
    }

    /// [`DepositSpec::prepare`], calling `progress` at every check of the energy ratio.
    pub fn prepare_with(
        &self,
        mut progress: impl FnMut(&SettleProgress),
    ) -> Result<Deposit, DemError> {
        self.settle(self.initial_system()?, None, &mut progress)
    }

    /// Goes on settling from `from`, a deposit of this spec not yet settled (a checkpoint of
    /// [`DepositSpec::prepare_with`]): the same criterion, the released energy counted from
    /// the same loose start, the step count and model time carried on, and the checkpoint's
    /// contact history restored. The restart differs from a run that was never stopped only in
    /// the normal dashpots of its first force evaluation (full-step instead of half-step
    /// velocities), so it is a preparation, not a bit-reproducible trajectory.
    pub fn resume_with(
        &self,
        from: &Deposit,
        mut progress: impl FnMut(&SettleProgress),
    ) -> Result<Deposit, DemError> {
        if from.spec != *self {
            return Err(DemError::State(
                "the deposit to resume was prepared from another spec".into(),
            ));
        }
        let start = self.initial_system()?;
        let z0 = start.state().position.iter().map(|x| x.z).collect();
        let mut sys = from.system(*start.config(), start.walls().to_vec())?;
        sys.set_clock(from.report.time, from.report.steps)?;
        self.settle(sys, Some(z0), &mut progress)
    }

    fn settle(
        &self,
        mut sys: DemSystem,
        z0: Option<Vec<f64>>,
        progress: &mut impl FnMut(&SettleProgress),
    ) -> Result<Deposit, DemError> {
        let z0: Vec<f64> = z0.unwrap_or_else(|| sys.state().position.iter().map(|x| x.z).collect());
        let g = 9.81 * self.g_level;
        let weight = g * sys.state().mass.iter().sum::<f64>();
        // JSON has no infinity: the largest finite number stands for "not yet measured".
        let mut ratio = f64::MAX;
        while sys.step_count() < self.max_steps {
            sys.steps(CHECK_EVERY.min(self.max_steps - sys.step_count()));
            let st = sys.state();
            // Unwrapped z: z is not periodic, so the stored z is the true height.
            let released: f64 = (0..st.len())
                .map(|k| st.mass[k] * g * (z0[k] - st.position[k].z))
                .sum();
            ratio = if released > 0.0 {
                sys.kinetic_energy() / released
            } else {
                f64::MAX
            };
            progress(&SettleProgress {
                system: &sys,
                steps: sys.step_count(),
                max_steps: self.max_steps,
                time: sys.time(),
                ke_ratio: ratio,
                base_load_ratio: sys.wall_forces().first().map_or(0.0, |f| -f.z) / weight,
                contacts: sys.contacts().count(),
            });
            if ratio < self.ke_ratio {
                break;
            }
        }
        Ok(self.snapshot(&sys, ratio))
    }

    /// The deposit that `sys` (a system of this spec being settled) holds now, with the
    /// energy ratio measured last.
    pub fn snapshot(&self, sys: &DemSystem, ke_ratio: f64) -> Deposit {
        Deposit {
            spec: self.clone(),
            domain: sys.config().domain,
            library: sys.library().clone(),
            state: sys.state().clone(),
            report: measure(sys, sys.step_count(), ke_ratio),
            contacts: sys.saved_contacts(),
            resettled: None,
        }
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

/// The format tag of deposit files.
pub const FORMAT: &str = "quicksand-deposit-1";

/// Where a deposit file's shapes come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum ShapeSource {
    /// Regenerated on load from the spec (sphericity, gradation, seed; grain shape `k` is
    /// block `k` of the seed), and checked against the fingerprint of the saved shapes.
    Generated { count: usize, fingerprint: u64 },
    /// Stored in full.
    Stored(ShapeLibrary),
}

/// The file form of a [`Deposit`]: shapes by reference when they can be regenerated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct DepositFile {
    format: String,
    spec: DepositSpec,
    domain: Domain,
    shapes: ShapeSource,
    state: GrainState,
    report: DepositReport,
    #[serde(default)]
    contacts: SavedContacts,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    resettled: Option<Resettled>,
}

/// FNV-1a over every number that defines the shapes (vertex bits, faces, sphere radii).
pub fn library_fingerprint(library: &ShapeLibrary) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for s in library.shapes() {
        match s {
            super::Shape::Block(p) => {
                eat(1);
                for v in p.vertices() {
                    v.to_array().iter().for_each(|c| eat(c.to_bits()));
                }
                for f in p.faces() {
                    f.iter().for_each(|&i| eat(i as u64));
                }
            }
            super::Shape::Sphere(r) => {
                eat(2);
                eat(r.to_bits());
            }
        }
    }
    h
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
    /// The deposit as JSON text. Shapes that the spec regenerates are stored as a
    /// fingerprint only (a 2,000-block deposit is then about 2 MB instead of 20).
    pub fn to_json(&self) -> Result<String, DemError> {
        let fp = library_fingerprint(&self.library);
        // A tiled deposit repeats the shapes of its source: the first `len` blocks of the seed.
        let generated = self.library.len() <= self.spec.grains
            && self
                .spec
                .library_of(self.library.len())
                .is_ok_and(|l| library_fingerprint(&l) == fp && l == self.library);
        let file = DepositFile {
            format: FORMAT.to_string(),
            spec: self.spec.clone(),
            domain: self.domain,
            shapes: if generated {
                ShapeSource::Generated {
                    count: self.library.len(),
                    fingerprint: fp,
                }
            } else {
                ShapeSource::Stored(self.library.clone())
            },
            state: self.state.clone(),
            report: self.report,
            contacts: self.contacts.clone(),
            resettled: self.resettled,
        };
        serde_json::to_string(&file).map_err(|e| DemError::State(e.to_string()))
    }

    /// A deposit from JSON text, checked for consistency: array lengths, shape indices,
    /// regenerated shapes against the fingerprint, and each grain's mass against its shape.
    pub fn from_json(text: &str) -> Result<Deposit, DemError> {
        let f: DepositFile =
            serde_json::from_str(text).map_err(|e| DemError::State(e.to_string()))?;
        if f.format != FORMAT {
            return Err(DemError::State(format!(
                "format {:?} is not allowed: expected {FORMAT:?}",
                f.format
            )));
        }
        f.state.check_lengths().map_err(DemError::State)?;
        let library = match f.shapes {
            ShapeSource::Stored(l) => l,
            ShapeSource::Generated { count, fingerprint } => {
                if count == 0 || count > f.spec.grains {
                    return Err(DemError::State(format!(
                        "{count} generated shapes for a spec of {} grains: allowed are 1 to \
                         {} (a tiled deposit repeats fewer shapes than it has grains)",
                        f.spec.grains, f.spec.grains
                    )));
                }
                let l = f.spec.library_of(count)?;
                let got = library_fingerprint(&l);
                if got != fingerprint {
                    return Err(DemError::State(format!(
                        "regenerated shapes have fingerprint {got:#x}, the file says \
                         {fingerprint:#x}: the shape generator has changed since the file was \
                         written"
                    )));
                }
                l
            }
        };
        for (k, &s) in f.state.shape.iter().enumerate() {
            let shape = library.get(s as usize).ok_or(DemError::UnknownShape {
                id: f.state.id[k],
                shape: s as usize,
                len: library.len(),
            })?;
            let m = f.spec.density * shape.volume();
            if (f.state.mass[k] - m).abs() > 1e-12 * m {
                return Err(DemError::State(format!(
                    "grain {} has mass {:e} kg, its shape and density give {m:e} kg",
                    f.state.id[k], f.state.mass[k]
                )));
            }
        }
        Ok(Deposit {
            spec: f.spec,
            domain: f.domain,
            library,
            state: f.state,
            report: f.report,
            contacts: f.contacts,
            resettled: f.resettled,
        })
    }

    /// Writes the deposit to `path` ([`Deposit::to_json`]).
    pub fn save(&self, path: &std::path::Path) -> Result<(), DemError> {
        let text = self.to_json()?;
        std::fs::write(path, text).map_err(|e| DemError::File {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// Reads a deposit from `path` ([`Deposit::from_json`]).
    pub fn load(path: &std::path::Path) -> Result<Deposit, DemError> {
        let err = |message: String| DemError::File {
            path: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        Deposit::from_json(&text).map_err(|e| err(e.to_string()))
    }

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

impl Deposit {
    /// The deposit repeated `nx x ny` times in x and y: a valid dense deposit of `nx ny` times
    /// the grains in a periodic box `nx x ny` times as large (the original box is periodic, so
    /// contacts across its faces become contacts between neighbouring tiles). Grain `k` of tile
    /// `t = tx + nx ty` gets index and id `t N + k` (`N` grains per tile; ids `t (max id + 1) +
    /// id`) and the deposit's shape; the library is the deposit's.
    pub fn tiled(&self, nx: usize, ny: usize) -> Result<(Domain, GrainState), DemError> {
        if nx == 0 || ny == 0 {
            return Err(DemError::Parameter {
                name: "tiles per side",
                value: nx.min(ny) as f64,
                allowed: "must be at least 1",
            });
        }
        let (lo, hi) = (self.domain.lo(), self.domain.hi());
        let len = hi - lo;
        let domain = Domain::new(
            lo,
            DVec3::new(lo.x + nx as f64 * len.x, lo.y + ny as f64 * len.y, hi.z),
            [true, true, false],
        )?;
        let span = self.state.id.iter().max().map_or(0, |m| m + 1);
        let mut st = GrainState::default();
        for ty in 0..ny {
            for tx in 0..nx {
                let t = (tx + nx * ty) as u64;
                let shift = DVec3::new(tx as f64 * len.x, ty as f64 * len.y, 0.0);
                let s = &self.state;
                st.id.extend(s.id.iter().map(|&i| t * span + i));
                st.shape.extend_from_slice(&s.shape);
                st.position.extend(s.position.iter().map(|&x| x + shift));
                st.periods.extend(s.periods.iter().map(|_| [0; 3]));
                st.orientation.extend_from_slice(&s.orientation);
                st.velocity.extend_from_slice(&s.velocity);
                st.angular_velocity.extend_from_slice(&s.angular_velocity);
                st.mass.extend_from_slice(&s.mass);
                st.inertia.extend_from_slice(&s.inertia);
                st.force.extend_from_slice(&s.force);
                st.torque.extend_from_slice(&s.torque);
                st.external_force.extend_from_slice(&s.external_force);
                st.external_torque.extend_from_slice(&s.external_torque);
                st.odometer.extend_from_slice(&s.odometer);
            }
        }
        Ok((domain, st))
    }

    /// The saved contact history of [`Deposit::tiled`]`(nx, ny)`: every contact of the
    /// periodic deposit in every tile, so that the tiled deposit starts with its shear springs
    /// loaded as the original's (without them it sags and rings while they take up load
    /// again). A contact of ids `a < b` whose separation crosses `m` small-box periods (`m =
    /// k + P_b - P_a` for key shift `k` and the grains' periods `P`) joins `a` of tile
    /// `(tx, ty)` to `b` of tile `(tx + m_x, ty + m_y)` taken modulo the tiles, across
    /// `floor((tx + m_x) / nx)` (and alike in y) periods of the tiled box. Keys whose ids come
    /// out in the other order are swapped, with the shift and the history negated (the history
    /// is that of body 2 relative to body 1). Wall contacts repeat per tile.
    pub fn tiled_contacts(&self, nx: usize, ny: usize) -> Result<SavedContacts, DemError> {
        if nx == 0 || ny == 0 {
            return Err(DemError::Parameter {
                name: "tiles per side",
                value: nx.min(ny) as f64,
                allowed: "must be at least 1",
            });
        }
        let s = &self.state;
        let n = s.len();
        let span = s.id.iter().max().map_or(0, |m| m + 1);
        let index: std::collections::HashMap<u64, usize> =
            s.id.iter().enumerate().map(|(k, &id)| (id, k)).collect();
        let (nx_i, ny_i) = (nx as i64, ny as i64);
        let mut pairs = Vec::with_capacity(self.contacts.pairs.len() * nx * ny);
        for &(key, hist) in &self.contacts.pairs {
            let (Some(&ia), Some(&ib)) = (index.get(&key.a), index.get(&key.b)) else {
                return Err(DemError::State(format!(
                    "saved contact of ids {} and {} names a grain the deposit lacks",
                    key.a, key.b
                )));
            };
            let (pa, pb) = (s.periods[ia], s.periods[ib]);
            let m = [
                (key.shift[0] + pb[0] - pa[0]) as i64,
                (key.shift[1] + pb[1] - pa[1]) as i64,
            ];
            for ty in 0..ny_i {
                for tx in 0..nx_i {
                    let (bx, by) = (tx + m[0], ty + m[1]);
                    let t_a = (tx + nx_i * ty) as u64;
                    let t_b = (bx.rem_euclid(nx_i) + nx_i * by.rem_euclid(ny_i)) as u64;
                    let shift = [
                        bx.div_euclid(nx_i) as i32,
                        by.div_euclid(ny_i) as i32,
                        key.shift[2] + pb[2] - pa[2],
                    ];
                    let (a, b) = (t_a * span + key.a, t_b * span + key.b);
                    pairs.push(if a < b {
                        (ContactKey { a, b, shift }, hist)
                    } else {
                        (
                            ContactKey {
                                a: b,
                                b: a,
                                shift: shift.map(|v| -v),
                            },
                            ContactHistory {
                                shear: -hist.shear,
                                roll: -hist.roll,
                            },
                        )
                    });
                }
            }
        }
        pairs.sort_unstable_by_key(|p| p.0);
        let mut walls = Vec::with_capacity(self.contacts.walls.len() * nx * ny);
        for t in 0..nx * ny {
            walls.extend(
                self.contacts
                    .walls
                    .iter()
                    .map(|&(k, w, h)| ((t * n) as u32 + k, w, h)),
            );
        }
        Ok(SavedContacts { pairs, walls })
    }
}

//! [`Pipeline`]: the stages of one DEM step over a [`DemState`], and the scratch and caches
//! they keep between steps (the broad phase's candidate pairs, per-grain constants, rotation
//! matrices, half-kick factors, wall markings, per-task buffers). A fresh pipeline over the
//! same state rebuilds all of it at its first step, with one difference: it evaluates the
//! forces of the present positions again (without a history step) before its first kick, and
//! rebuilds the candidate pairs then, so a run continued that way is not bit-identical to the
//! uninterrupted one.
//!
//! One step ([`Pipeline::step`]) is, in order: half kick fused with the drift
//! ([`super::integrate`]), walls to `t + dt`, the broad phase when stale
//! ([`Pipeline::broad_phase`]), the pair pass ([`super::contacts`] or, for spheres only,
//! [`super::sphere_pairs`]), and the gather with the second half kick
//! ([`super::gather`]).

use super::config::DemConfig;
use super::dem_state::DemState;
use super::integrate::{Kick, kick_drift, kicks};
use super::pairs::{PairInputs, PairScratch};
use super::sphere_motion::kick_drift_spheres;
use super::{DemError, GrainState, Shape, ShapeLibrary, positive};
use crate::domain::ImageShifts;
use crate::geometry::narrow::NarrowStats;
use crate::geometry::overlap_block_wall::WallScratch;
use crate::neighbor::VerletPairs;
use glam::{DMat3, DVec3};

/// Tasks per thread of the pair pass and the gather, for balance (1 measured no faster).
const TASKS_PER_THREAD: usize = 4;

/// Grains per partial sum of the wall forces (whole blocks per task of the gather).
pub(super) const WALL_BLOCK: usize = 64;

/// The scratch and caches of the DEM step (module doc).
#[derive(Debug, Clone)]
pub struct Pipeline {
    pub(super) broad: VerletPairs,
    /// The periodic images' shifts, for the pair pass.
    pub(super) shifts: ImageShifts,
    /// Each grain's odometer travel at the last rebuild; empty: rebuild at the next step.
    pub(super) travel_at_build: Vec<f64>,
    /// Bounding radius per grain (m).
    pub(super) radii: Vec<f64>,
    /// Sphere radius per grain (m), 0 for a block: the pair pass and the walls take the
    /// sphere paths from it without a shape lookup.
    pub(super) sphere_r: Vec<f64>,
    /// Whether any grain is a block (only blocks need `rot`).
    pub(super) has_blocks: bool,
    /// The pair pass and the kick-drift of a system of spheres only: 0, the SIMD ones at the
    /// widest lanes ([`super::contacts::ContactList::compute_spheres`],
    /// [`kick_drift_spheres`]); 2, 4 or 8, the SIMD ones at that width; 1, the general ones.
    /// Other than 0 only to compare them in tests.
    pub(super) sphere_lanes: usize,
    /// Body-to-world rotation matrices of the blocks (identity for spheres).
    pub(super) rot: Vec<DMat3>,
    /// Per grain, bit `w` set when the grain may touch wall `w` before the next marking
    /// ([`Pipeline::mark_near_walls`]); the gather tests only those walls.
    pub(super) wall_near: Vec<u64>,
    /// Each wall's normal and point at the last marking; empty: not marked.
    pub(super) wall_marked: Vec<(DVec3, DVec3)>,
    /// The force on each wall at the last evaluation (N).
    pub(super) wall_force: Vec<DVec3>,
    /// Per-block partial sums of the force on each wall, `wall_partial[b * stride + w]` over
    /// grains `b * WALL_BLOCK ..`: fixed blocks, so the sum is the same for any thread count.
    pub(super) wall_partial: Vec<DVec3>,
    pub(super) pair_scratch: Vec<PairScratch>,
    pub(super) wall_scratch: Vec<WallScratch>,
    /// Half-kick factors per grain, for the half step `kicks_for` (s); NaN: to recompute
    /// (after a change of time step, or of masses through `DemSystem::state_mut`).
    pub(super) kicks: Vec<Kick>,
    pub(super) kicks_for: f64,
    /// Whether the forces of the present positions have been evaluated.
    pub(super) primed: bool,
}

impl Pipeline {
    /// The pipeline of `grains` of `library` meeting `walls` walls.
    pub(super) fn new(
        config: &DemConfig,
        library: &ShapeLibrary,
        grains: &GrainState,
        walls: usize,
    ) -> Result<Pipeline, DemError> {
        let rmax = library.max_bounding_radius().max(f64::MIN_POSITIVE);
        let skin = match config.skin {
            Some(s) => positive("Verlet skin (m)", s)?,
            None => 0.2 * rmax,
        };
        let broad = VerletPairs::new(&config.domain, rmax, skin)?;
        let n = grains.len();
        let stride = walls.max(1);
        let shape = |s: u32| &library.shapes()[s as usize];
        let radii = grains
            .shape
            .iter()
            .map(|&s| shape(s).bounding_radius())
            .collect();
        let sphere_r: Vec<f64> = grains
            .shape
            .iter()
            .map(|&s| match shape(s) {
                Shape::Sphere(r) => *r,
                Shape::Block(_) => 0.0,
            })
            .collect();
        Ok(Pipeline {
            broad,
            shifts: ImageShifts::new(&config.domain),
            travel_at_build: Vec::new(),
            radii,
            has_blocks: sphere_r.contains(&0.0),
            sphere_r,
            sphere_lanes: 0,
            rot: vec![DMat3::IDENTITY; n],
            wall_near: vec![0; n],
            wall_marked: Vec::new(),
            wall_force: vec![DVec3::ZERO; walls],
            wall_partial: vec![DVec3::ZERO; n.div_ceil(WALL_BLOCK) * stride],
            pair_scratch: Vec::new(),
            wall_scratch: Vec::new(),
            kicks: Vec::new(),
            kicks_for: f64::NAN,
            primed: false,
        })
    }

    /// Advances `state` one step of `config.dt` (velocity Verlet). The first half kick is
    /// fused with the drift, and the second is applied to each grain by the gather as soon
    /// as its force is summed: three passes over the grains per step instead of five.
    pub fn step(&mut self, config: &DemConfig, library: &ShapeLibrary, state: &mut DemState) {
        let t = state.time + config.dt;
        self.step_to(config, library, state, t);
    }

    /// [`Pipeline::step`], landing on the model time `t` (s), which the caller computed as the
    /// step's end (a coupled loop that keeps one clock for the fluid and the grains).
    pub fn step_to(
        &mut self,
        config: &DemConfig,
        library: &ShapeLibrary,
        state: &mut DemState,
        t: f64,
    ) {
        if !self.primed {
            self.compute_forces(config, library, state, 0.0, None);
            self.primed = true;
        }
        let dt = config.dt;
        let h = 0.5 * dt;
        if self.kicks_for != h {
            kicks(&state.grains, h, &mut self.kicks);
            self.kicks_for = h;
        }
        match self.simd_spheres() {
            Some(lanes) => kick_drift_spheres(&mut state.grains, &self.kicks, h, dt, lanes),
            None => kick_drift(&mut state.grains, &self.kicks, h, dt),
        }
        state.time = t;
        self.servo_walls(config, state);
        state.walls.iter_mut().for_each(|w| w.advance(t, dt));
        self.compute_forces(config, library, state, dt, Some(h));
        state.steps += 1;
    }

    /// Sets the velocity of each load-controlled wall from its push at the last force
    /// evaluation (`wall::Servo`); a pass over the grain-wall table per such wall.
    fn servo_walls(&self, config: &DemConfig, state: &mut DemState) {
        let stride = state.wall_stride();
        for w in 0..state.walls.len() {
            if !matches!(state.walls[w].motion, super::WallMotion::Servo(_)) {
                continue;
            }
            let (law, dt) = (&config.law, config.dt);
            // A wall's mass is infinite: the dashpot's effective mass is the grain's. Each
            // contact's stiffness is its tangent stiffness (`NormalModel`).
            let one = |m: f64, stiffening: f64| {
                let k = law.kn * stiffening;
                k * dt + 2.0 * law.beta_n * (m * k).sqrt()
            };
            let (sum, touching) = state
                .wall_contacts
                .iter()
                .skip(w)
                .step_by(stride)
                .zip(&state.grains.mass)
                .filter(|(c, _)| c.depth > 0.0)
                .fold((0.0, 0usize), |(s, n), (c, &m)| {
                    (s + one(m, c.stiffening), n + 1)
                });
            let response = if touching == 0 {
                let grains = state.grains.len().max(1) as f64;
                one(state.grains.mass.iter().sum::<f64>() / grains, 1.0)
            } else {
                sum
            };
            state.walls[w].servo(self.wall_force[w], response);
        }
    }

    /// The lanes of the SIMD sphere passes (see `sphere_lanes`), or `None` for the general
    /// passes (a system with blocks, or a test asking for them).
    fn simd_spheres(&self) -> Option<usize> {
        (!self.has_blocks && self.sphere_lanes != 1).then_some(self.sphere_lanes)
    }

    /// Forces and torques at the current positions; `dt_hist` is the time over which
    /// tangential history advances (0 when priming, so that a restart does not add a step);
    /// `kick`, the half kick each grain gets once its force is known.
    fn compute_forces(
        &mut self,
        config: &DemConfig,
        library: &ShapeLibrary,
        state: &mut DemState,
        dt_hist: f64,
        kick: Option<f64>,
    ) {
        // One task on the calling thread for small systems (a dispatch costs more than the
        // work); otherwise four per thread, for balance. Results do not depend on it.
        let tasks = if state.grains.len() < super::integrate::PARALLEL_MIN {
            1
        } else {
            TASKS_PER_THREAD * rayon::current_num_threads().max(1)
        };
        if self.pair_scratch.len() != tasks {
            self.pair_scratch.resize_with(tasks, PairScratch::default);
            self.wall_scratch.resize_with(tasks, WallScratch::default);
        }
        if self.has_blocks {
            let rs = self.rot.iter_mut().zip(&state.grains.orientation);
            for ((r, q), &sr) in rs.zip(&self.sphere_r) {
                if sr == 0.0 {
                    *r = DMat3::from_quat(*q);
                }
            }
        }
        self.broad_phase(config, state);
        let spheres = self.simd_spheres();
        state.contacts.use_rows(
            spheres.is_some(),
            &state.grains,
            &self.sphere_r,
            &self.shifts,
        );
        let inputs = PairInputs {
            state: &state.grains,
            rot: &self.rot,
            radii: &self.radii,
            sphere_r: &self.sphere_r,
            library,
            shifts: &self.shifts,
            law: &config.law,
            dt: dt_hist,
        };
        match spheres {
            Some(lanes) => state.contacts.compute_spheres(&inputs, tasks, lanes),
            None => state.contacts.compute(&inputs, &mut self.pair_scratch),
        }
        self.gather(config, library, state, dt_hist, kick);
    }

    /// Wraps and rebuilds when some grain travelled more than half the skin since the last
    /// build (the same test [`VerletPairs::update`] makes, so that wrapping happens exactly at
    /// rebuilds and images stay valid in between), then marks the walls in reach.
    pub(super) fn broad_phase(&mut self, config: &DemConfig, state: &mut DemState) {
        let rebuilt = self.rebuild_if_stale(config, state);
        self.mark_near_walls(state, rebuilt);
    }

    /// Marks, per grain, the walls it may touch until the next marking: those closer than its
    /// bounding radius plus the skin, and those it touched at the last evaluation. Until the
    /// next rebuild no grain moves more than half the skin (the rebuild criterion), and a
    /// wall that moves more than half the skin along its normal, or turns, triggers a new
    /// marking here, so an unmarked (grain, wall) pair cannot touch.
    fn mark_near_walls(&mut self, state: &DemState, rebuilt: bool) {
        let half = 0.5 * self.broad.skin();
        let walls = &state.walls;
        let moved = self.wall_marked.len() != walls.len()
            || walls
                .iter()
                .zip(&self.wall_marked)
                .any(|(w, (n, p))| w.normal != *n || w.normal.dot(w.point - *p).abs() > half);
        if !(rebuilt || moved) {
            return;
        }
        let stride = state.wall_stride();
        let reach = 2.0 * half;
        for (k, near) in self.wall_near.iter_mut().enumerate() {
            let x = state.grains.position[k];
            *near = 0;
            for (w, wall) in walls.iter().enumerate() {
                if wall.normal.dot(x - wall.point) < self.radii[k] + reach
                    || state.wall_live[k * stride + w]
                {
                    *near |= 1 << w;
                }
            }
        }
        self.wall_marked.clear();
        self.wall_marked
            .extend(walls.iter().map(|w| (w.normal, w.point)));
    }

    /// Wraps and rebuilds the candidate pairs when some grain travelled more than half the
    /// skin since the last build; says whether it did.
    fn rebuild_if_stale(&mut self, config: &DemConfig, state: &mut DemState) -> bool {
        let half = 0.5 * self.broad.skin();
        let grains = &mut state.grains;
        let odo = &grains.odometer;
        let stale = self.travel_at_build.len() != odo.len()
            || odo
                .iter()
                .zip(&self.travel_at_build)
                .any(|(o, t0)| o.travel - t0 > half);
        if !stale {
            return false;
        }
        let domain = config.domain;
        for (x, p) in grains.position.iter_mut().zip(&mut grains.periods) {
            let (w, crossed) = domain.wrap(*x);
            *x = w;
            for k in 0..3 {
                p[k] -= crossed[k];
            }
        }
        self.travel_at_build.clear();
        self.travel_at_build
            .extend(grains.odometer.iter().map(|o| o.travel));
        let travel = &self.travel_at_build;
        let rebuilt = self.broad.update(&grains.position, &self.radii, travel);
        // Same criterion on the same odometers: VerletPairs rebuilds exactly when we do.
        debug_assert!(rebuilt);
        state
            .contacts
            .rebuild(self.broad.pairs(), grains, &self.sphere_r);
        true
    }

    /// Whether the forces of the present positions have been evaluated.
    pub(super) fn primed(&self) -> bool {
        self.primed
    }

    /// Asks for the half-kick factors to be recomputed (masses may have changed).
    pub(super) fn forget_kicks(&mut self) {
        self.kicks_for = f64::NAN;
    }

    /// Asks for a rebuild of the candidate pairs at the next force evaluation.
    pub(super) fn force_rebuild(&mut self) {
        self.travel_at_build.clear();
    }

    /// The force each wall received from the grains at the last force evaluation (N).
    pub(super) fn wall_forces(&self) -> &[DVec3] {
        &self.wall_force
    }

    /// Broad-phase rebuilds so far.
    pub(super) fn rebuilds(&self) -> u64 {
        self.broad.builds()
    }

    /// Narrow-phase counters summed over tasks.
    pub(super) fn narrow_stats(&self) -> NarrowStats {
        let mut s = NarrowStats::default();
        for p in &self.pair_scratch {
            s.skipped += p.stats.skipped;
            s.axis_tests += p.stats.axis_tests;
            s.gjk_calls += p.stats.gjk_calls;
            s.overlaps += p.stats.overlaps;
            s.vertex_face += p.stats.vertex_face;
            s.edge_edge += p.stats.edge_edge;
            s.vertex_edge += p.stats.vertex_edge;
            s.edge_corner += p.stats.edge_corner;
        }
        s
    }
}

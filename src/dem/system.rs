//! [`DemSystem`]: owns the grains, shapes, walls, contacts and broad phase, and advances them
//! (the loop is in the [module doc](super)).

use super::contacts::{ContactList, PairInputs, PairScratch};
use super::integrate::{Kick, kick_drift, kick_grain, kicks};
use super::sphere_motion::kick_drift_spheres;
use super::timestep::CriticalStep;
use super::wall::{GrainWall, WallContact, grain_wall};
use super::{
    ContactLaw, DemError, GrainState, Shape, ShapeLibrary, Wall, finite_vec, non_negative, positive,
};
use crate::domain::{Domain, ImageShifts};
use crate::geometry::narrow::{NarrowStats, Odometer};
use crate::geometry::overlap_block_wall::WallScratch;
use crate::lanes::F;
use crate::neighbor::VerletPairs;
use glam::{DMat3, DQuat, DVec3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Run parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DemConfig {
    /// The box; periodic axes wrap grains and see contacts across faces.
    pub domain: Domain,
    /// Time step (s).
    pub dt: f64,
    /// Gravity (m/s^2), any direction (the 2 degree slope is gravity tilted in x).
    pub gravity: DVec3,
    /// Grain-grain contact law.
    pub law: ContactLaw,
    /// Grain-wall contact law; `None` uses the grain-grain law (NOTES).
    pub wall_law: Option<ContactLaw>,
    /// PFC local (non-viscous) damping coefficient alpha in [0, 1): each component of the
    /// total force loses `alpha |F_i|` against the velocity component (and likewise torques).
    /// For quasi-static preparation only (NOTES, "Damping").
    pub local_damping: f64,
    /// Verlet skin (m); `None`: a fifth of the largest bounding radius.
    pub skin: Option<f64>,
    /// Safety factor on the critical step, in (0, 1] (see [`super::timestep`]).
    pub safety: f64,
    /// Expected coordination for the critical-step bound before contacts exist.
    pub expected_coordination: f64,
}

impl DemConfig {
    /// Defaults: no gravity, Table 1 contact law, no local damping, safety 1, expected
    /// coordination 6 (NOTES: "with 6 contacts").
    pub fn new(domain: Domain, dt: f64) -> DemConfig {
        DemConfig {
            domain,
            dt,
            gravity: DVec3::ZERO,
            law: ContactLaw::table1(),
            wall_law: None,
            local_damping: 0.0,
            skin: None,
            safety: 1.0,
            expected_coordination: 6.0,
        }
    }
}

/// A grain to place.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrainInit {
    /// Stable unique id.
    pub id: u64,
    /// Index into the shape library.
    pub shape: usize,
    /// Centroid (m).
    pub position: DVec3,
    /// Body-to-world rotation (normalised here).
    pub orientation: DQuat,
    /// Velocity (m/s).
    pub velocity: DVec3,
    /// Angular velocity, world frame (rad/s).
    pub angular_velocity: DVec3,
    /// Density (kg/m^3).
    pub density: f64,
}

impl GrainInit {
    /// A grain at rest, unrotated.
    pub fn at_rest(id: u64, shape: usize, position: DVec3, density: f64) -> GrainInit {
        GrainInit {
            id,
            shape,
            position,
            orientation: DQuat::IDENTITY,
            velocity: DVec3::ZERO,
            angular_velocity: DVec3::ZERO,
            density,
        }
    }
}

/// Most walls a system may have (the gather keeps one bit per wall and grain).
pub const MAX_WALLS: usize = 64;

/// Tasks per thread of the pair pass and the gather, for balance (1 measured no faster).
const TASKS_PER_THREAD: usize = 4;

/// Grains per partial sum of the wall forces.
const WALL_BLOCK: usize = 64;

/// Grains, walls and contacts in motion.
#[derive(Debug, Clone)]
pub struct DemSystem {
    pub(super) config: DemConfig,
    pub(super) library: ShapeLibrary,
    pub(super) state: GrainState,
    pub(super) walls: Vec<Wall>,
    /// `wall_contacts[k * stride + w]`, `stride = max(walls, 1)`.
    pub(super) wall_contacts: Vec<WallContact>,
    /// `wall_live[k * stride + w]`: whether that wall contact may hold non-zero state.
    pub(super) wall_live: Vec<bool>,
    /// Per grain, bit `w` set when the grain may touch wall `w` before the next marking
    /// ([`DemSystem::mark_near_walls`]); the gather tests only those walls.
    pub(super) wall_near: Vec<u64>,
    /// Each wall's normal and point at the last marking; empty: not marked.
    pub(super) wall_marked: Vec<(DVec3, DVec3)>,
    pub(super) wall_force: Vec<DVec3>,
    pub(super) contacts: ContactList,
    pub(super) broad: VerletPairs,
    /// The periodic images' shifts, for the pair pass.
    pub(super) shifts: ImageShifts,
    pub(super) travel_at_build: Vec<f64>,
    pub(super) radii: Vec<f64>,
    /// Sphere radius per grain (m), 0 for a block: the pair pass and the walls take the
    /// sphere paths from it without a shape lookup.
    pub(super) sphere_r: Vec<f64>,
    /// Whether any grain is a block (only blocks need `rot`).
    pub(super) has_blocks: bool,
    /// The pair pass and the kick-drift of a system of spheres only: 0, the SIMD ones at the
    /// widest lanes ([`ContactList::compute_spheres`], [`kick_drift_spheres`]); 2, 4 or 8,
    /// the SIMD ones at that width; 1, the general ones. Other than 0 only to compare them in
    /// tests.
    pub(super) sphere_lanes: usize,
    /// Body-to-world rotation matrices of the blocks (identity for spheres).
    pub(super) rot: Vec<DMat3>,
    /// Per-block partial sums of the force on each wall, `wall_partial[b * stride + w]` over
    /// grains `b * WALL_BLOCK ..`: fixed blocks, so the sum is the same for any thread count.
    pub(super) wall_partial: Vec<DVec3>,
    pub(super) pair_scratch: Vec<PairScratch>,
    pub(super) wall_scratch: Vec<WallScratch>,
    /// Half-kick factors per grain, for the half step `kicks_for` (s); NaN: to recompute
    /// (after a change of time step, or of masses through [`DemSystem::state_mut`]).
    pub(super) kicks: Vec<Kick>,
    pub(super) kicks_for: f64,
    pub(super) time: f64,
    pub(super) steps: u64,
    pub(super) primed: bool,
}

impl DemSystem {
    /// Builds a system; checks every input and refuses a time step above the critical step
    /// bound for the expected coordination.
    pub fn new(
        config: DemConfig,
        library: ShapeLibrary,
        grains: &[GrainInit],
        walls: Vec<Wall>,
    ) -> Result<DemSystem, DemError> {
        config.law.validate()?;
        if let Some(l) = &config.wall_law {
            l.validate()?;
        }
        positive("time step dt (s)", config.dt)?;
        finite_vec("gravity (m/s^2)", config.gravity)?;
        if !(config.local_damping.is_finite() && (0.0..1.0).contains(&config.local_damping)) {
            return Err(DemError::Parameter {
                name: "local damping alpha",
                value: config.local_damping,
                allowed: "must lie in [0, 1)",
            });
        }
        if !(config.safety.is_finite() && config.safety > 0.0 && config.safety <= 1.0) {
            return Err(DemError::Parameter {
                name: "time-step safety factor",
                value: config.safety,
                allowed: "must lie in (0, 1]",
            });
        }
        non_negative("expected coordination", config.expected_coordination)?;
        let mut state = GrainState::default();
        let mut ids: Vec<u64> = grains.iter().map(|g| g.id).collect();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(DemError::DuplicateId(w[0]));
        }
        for g in grains {
            let shape = library.get(g.shape).ok_or(DemError::UnknownShape {
                id: g.id,
                shape: g.shape,
                len: library.len(),
            })?;
            positive("grain density (kg/m^3)", g.density)?;
            finite_vec("grain position (m)", g.position)?;
            finite_vec("grain velocity (m/s)", g.velocity)?;
            finite_vec("grain angular velocity (rad/s)", g.angular_velocity)?;
            let ql = g.orientation.length();
            if !(ql.is_finite() && ql > 0.0) {
                return Err(DemError::Vector {
                    name: "grain orientation (quaternion x, y, z)",
                    value: [g.orientation.x, g.orientation.y, g.orientation.z],
                    allowed: "must be a finite, non-zero quaternion",
                });
            }
            state.id.push(g.id);
            state.shape.push(g.shape as u32);
            state.position.push(g.position);
            state.periods.push([0; 3]);
            state.orientation.push(g.orientation / ql);
            state.velocity.push(g.velocity);
            state.angular_velocity.push(g.angular_velocity);
            state.mass.push(g.density * shape.volume());
            state.inertia.push(g.density * shape.body_moments());
            state.force.push(DVec3::ZERO);
            state.torque.push(DVec3::ZERO);
            state.external_force.push(DVec3::ZERO);
            state.external_torque.push(DVec3::ZERO);
            state.odometer.push(Odometer::default());
        }
        DemSystem::from_state(config, library, state, walls)
    }

    /// A system from a saved grain state (contact history starts afresh).
    pub fn from_state(
        config: DemConfig,
        library: ShapeLibrary,
        state: GrainState,
        walls: Vec<Wall>,
    ) -> Result<DemSystem, DemError> {
        state.check_lengths().map_err(DemError::State)?;
        if walls.len() > MAX_WALLS {
            return Err(DemError::State(format!(
                "{} walls: at most {MAX_WALLS} are supported (the gather keeps one bit per \
                 wall and grain for the walls in reach)",
                walls.len()
            )));
        }
        for (k, &s) in state.shape.iter().enumerate() {
            if s as usize >= library.len() {
                return Err(DemError::UnknownShape {
                    id: state.id[k],
                    shape: s as usize,
                    len: library.len(),
                });
            }
        }
        let rmax = library.max_bounding_radius();
        let skin = match config.skin {
            Some(s) => positive("Verlet skin (m)", s)?,
            None => 0.2 * rmax.max(f64::MIN_POSITIVE),
        };
        let broad = VerletPairs::new(&config.domain, rmax.max(f64::MIN_POSITIVE), skin)?;
        let n = state.len();
        let stride = walls.len().max(1);
        let radii = state
            .shape
            .iter()
            .map(|&s| library.shapes()[s as usize].bounding_radius())
            .collect();
        let sphere_r: Vec<f64> = state
            .shape
            .iter()
            .map(|&s| match &library.shapes()[s as usize] {
                Shape::Sphere(r) => *r,
                Shape::Block(_) => 0.0,
            })
            .collect();
        let has_blocks = sphere_r.contains(&0.0);
        let mut sys = DemSystem {
            config,
            library,
            walls,
            wall_contacts: vec![WallContact::default(); n * stride],
            wall_live: vec![false; n * stride],
            wall_near: vec![0; n],
            wall_marked: Vec::new(),
            wall_force: Vec::new(),
            contacts: ContactList::default(),
            broad,
            shifts: ImageShifts::new(&config.domain),
            travel_at_build: Vec::new(),
            radii,
            sphere_r,
            has_blocks,
            sphere_lanes: 0,
            rot: vec![DMat3::IDENTITY; n],
            wall_partial: vec![DVec3::ZERO; n.div_ceil(WALL_BLOCK) * stride],
            pair_scratch: Vec::new(),
            wall_scratch: Vec::new(),
            kicks: Vec::new(),
            kicks_for: f64::NAN,
            time: 0.0,
            steps: 0,
            primed: false,
            state,
        };
        sys.wall_force = vec![DVec3::ZERO; sys.walls.len()];
        sys.set_time_step(config.dt)?;
        Ok(sys)
    }

    /// Sets the time step, refusing one above `safety x` the critical step (the larger of the
    /// expected-coordination bound and the current contacts' estimate).
    pub fn set_time_step(&mut self, dt: f64) -> Result<(), DemError> {
        positive("time step dt (s)", dt)?;
        let mut c = self.critical_step_bound();
        let now = self.critical_step();
        if now.critical < c.critical {
            c = now;
        }
        let allowed = self.config.safety * c.critical;
        if dt > allowed {
            return Err(DemError::TimeStep {
                requested: dt,
                critical: c.critical,
                allowed,
                safety: self.config.safety,
                grain: c.grain,
                kind: c.kind(),
            });
        }
        self.config.dt = dt;
        Ok(())
    }

    /// Checks the current step against the current contacts' critical step.
    pub fn check_time_step(&mut self) -> Result<(), DemError> {
        self.set_time_step(self.config.dt)
    }

    fn stiffness_max(&self) -> f64 {
        let mut k = self.config.law.kn.max(self.config.law.ks);
        if let Some(l) = &self.config.wall_law {
            k = k.max(l.kn.max(l.ks));
        }
        k
    }

    /// The critical step bound for the expected coordination, every lever arm at the
    /// bounding radius.
    pub fn critical_step_bound(&self) -> CriticalStep {
        let z = self.config.expected_coordination;
        let k = self.stiffness_max();
        let mut c = CriticalStep::NONE;
        for i in 0..self.state.len() {
            let r = self.radii[i];
            let imin = self.state.inertia[i].min_element();
            c.include(
                self.state.id[i],
                self.state.mass[i],
                imin,
                z * k,
                z * k * r * r,
            );
        }
        c
    }

    /// The critical step over the contacts of the last force evaluation (PFC's estimate).
    pub fn critical_step(&self) -> CriticalStep {
        let n = self.state.len();
        let kg = self.config.law.kn.max(self.config.law.ks);
        let kw = self.config.wall_law.map_or(kg, |l| l.kn.max(l.ks));
        let stride = self.walls.len().max(1);
        let mut c = CriticalStep::NONE;
        for i in 0..n {
            let (mut sk, mut skr) = (0.0, 0.0);
            for &(p, is_b) in self.grain_pairs(i) {
                let o = self.contacts.output(p as usize);
                if o.depth > 0.0 {
                    let arm = if is_b { o.branch_b } else { o.branch }.length();
                    sk += kg;
                    skr += kg * arm * arm;
                }
            }
            for w in 0..self.walls.len() {
                let wc = &self.wall_contacts[i * stride + w];
                if wc.depth > 0.0 {
                    sk += kw;
                    skr += kw * wc.arm * wc.arm;
                }
            }
            let imin = self.state.inertia[i].min_element();
            c.include(self.state.id[i], self.state.mass[i], imin, sk, skr);
        }
        c
    }

    fn grain_pairs(&self, i: usize) -> &[(u32, bool)] {
        let cs = &self.contacts.csr_start;
        if cs.len() <= i + 1 {
            return &[];
        }
        &self.contacts.csr[cs[i] as usize..cs[i + 1] as usize]
    }

    /// Advances one step of `dt` (velocity Verlet). The first half kick is fused with the
    /// drift, and the second is applied to each grain by the gather as soon as its force is
    /// summed: three passes over the grains per step instead of five. (Fusing the next step's
    /// first half kick and drift into the gather too was measured slower, session 10.)
    pub fn step(&mut self) {
        if !self.primed {
            self.compute_forces(0.0, None);
            self.primed = true;
        }
        let dt = self.config.dt;
        let h = 0.5 * dt;
        if self.kicks_for != h {
            kicks(&self.state, h, &mut self.kicks);
            self.kicks_for = h;
        }
        match self.simd_spheres() {
            Some(lanes) => kick_drift_spheres(&mut self.state, &self.kicks, h, dt, lanes),
            None => kick_drift(&mut self.state, &self.kicks, h, dt),
        }
        self.time += dt;
        let t = self.time;
        self.walls.iter_mut().for_each(|w| w.advance(t, dt));
        self.compute_forces(dt, Some(h));
        self.steps += 1;
    }

    /// The lanes of the SIMD sphere passes (see `sphere_lanes`), or `None` for the general
    /// passes (a system with blocks, or a test asking for them).
    fn simd_spheres(&self) -> Option<usize> {
        (!self.has_blocks && self.sphere_lanes != 1).then_some(self.sphere_lanes)
    }

    /// Advances `n` steps.
    pub fn steps(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// Forces and torques at the current positions; `dt_hist` is the time over which
    /// tangential history advances (0 when priming, so that a restart does not add a step);
    /// `kick`, the half kick each grain gets once its force is known.
    fn compute_forces(&mut self, dt_hist: f64, kick: Option<f64>) {
        // One task on the calling thread for small systems (a dispatch costs more than the
        // work); otherwise four per thread, for balance. Results do not depend on it.
        let tasks = if self.state.len() < super::integrate::PARALLEL_MIN {
            1
        } else {
            TASKS_PER_THREAD * rayon::current_num_threads().max(1)
        };
        if self.pair_scratch.len() != tasks {
            self.pair_scratch.resize_with(tasks, PairScratch::default);
            self.wall_scratch.resize_with(tasks, WallScratch::default);
        }
        if self.has_blocks {
            let rs = self.rot.iter_mut().zip(&self.state.orientation);
            for ((r, q), &sr) in rs.zip(&self.sphere_r) {
                if sr == 0.0 {
                    *r = DMat3::from_quat(*q);
                }
            }
        }
        self.broad_phase();
        self.contacts.use_rows(
            self.simd_spheres().is_some(),
            &self.state,
            &self.sphere_r,
            &self.shifts,
        );
        let inputs = PairInputs {
            state: &self.state,
            rot: &self.rot,
            radii: &self.radii,
            sphere_r: &self.sphere_r,
            library: &self.library,
            shifts: &self.shifts,
            law: &self.config.law,
            dt: dt_hist,
        };
        match self.simd_spheres() {
            Some(lanes) => self.contacts.compute_spheres(&inputs, tasks, lanes),
            None => self.contacts.compute(&inputs, &mut self.pair_scratch),
        }
        self.gather(dt_hist, kick);
    }

    /// Wraps and rebuilds when some grain travelled more than half the skin since the last
    /// build (the same test [`VerletPairs::update`] makes, so that wrapping happens exactly at
    /// rebuilds and images stay valid in between), then marks the walls in reach.
    fn broad_phase(&mut self) {
        let rebuilt = self.rebuild_if_stale();
        self.mark_near_walls(rebuilt);
    }

    /// Marks, per grain, the walls it may touch until the next marking: those closer than its
    /// bounding radius plus the skin, and those it touched at the last evaluation. Until the
    /// next rebuild no grain moves more than half the skin (the rebuild criterion), and a
    /// wall that moves more than half the skin along its normal, or turns, triggers a new
    /// marking here, so an unmarked (grain, wall) pair cannot touch.
    fn mark_near_walls(&mut self, rebuilt: bool) {
        let half = 0.5 * self.broad.skin();
        let moved = self.wall_marked.len() != self.walls.len()
            || self
                .walls
                .iter()
                .zip(&self.wall_marked)
                .any(|(w, (n, p))| w.normal != *n || w.normal.dot(w.point - *p).abs() > half);
        if !(rebuilt || moved) {
            return;
        }
        let stride = self.walls.len().max(1);
        let reach = 2.0 * half;
        for (k, near) in self.wall_near.iter_mut().enumerate() {
            let x = self.state.position[k];
            *near = 0;
            for (w, wall) in self.walls.iter().enumerate() {
                if wall.normal.dot(x - wall.point) < self.radii[k] + reach
                    || self.wall_live[k * stride + w]
                {
                    *near |= 1 << w;
                }
            }
        }
        self.wall_marked.clear();
        self.wall_marked
            .extend(self.walls.iter().map(|w| (w.normal, w.point)));
    }

    /// Wraps and rebuilds the candidate pairs when some grain travelled more than half the
    /// skin since the last build; says whether it did.
    fn rebuild_if_stale(&mut self) -> bool {
        let half = 0.5 * self.broad.skin();
        let odo = &self.state.odometer;
        let stale = self.travel_at_build.len() != odo.len()
            || odo
                .iter()
                .zip(&self.travel_at_build)
                .any(|(o, t0)| o.travel - t0 > half);
        if !stale {
            return false;
        }
        let domain = self.config.domain;
        for (x, p) in self.state.position.iter_mut().zip(&mut self.state.periods) {
            let (w, crossed) = domain.wrap(*x);
            *x = w;
            for k in 0..3 {
                p[k] -= crossed[k];
            }
        }
        self.travel_at_build.clear();
        self.travel_at_build
            .extend(self.state.odometer.iter().map(|o| o.travel));
        let travel = &self.travel_at_build;
        let rebuilt = self.broad.update(&self.state.position, &self.radii, travel);
        // Same criterion on the same odometers: VerletPairs rebuilds exactly when we do.
        debug_assert!(rebuilt);
        self.contacts
            .rebuild(self.broad.pairs(), &self.state, &self.sphere_r);
        true
    }

    /// Per grain: contact forces in CSR order, walls, gravity, external slots, local damping,
    /// then the grain's half kick by `kick` (none when priming).
    fn gather(&mut self, dt_hist: f64, kick: Option<f64>) {
        let n = self.state.len();
        if n == 0 {
            return;
        }
        let tasks = self.wall_scratch.len();
        // Whole wall blocks per task, so that a block's partial sum never spans two tasks.
        let chunk = n.div_ceil(tasks).div_ceil(WALL_BLOCK).max(1) * WALL_BLOCK;
        let stride = self.walls.len().max(1);
        let mut force = std::mem::take(&mut self.state.force);
        let mut torque = std::mem::take(&mut self.state.torque);
        let mut velocity = std::mem::take(&mut self.state.velocity);
        let mut spin = std::mem::take(&mut self.state.angular_velocity);
        let st = &self.state;
        let contacts = &self.contacts;
        let walls = &self.walls;
        let wall_near = &self.wall_near;
        let rot = &self.rot;
        let (radii, sphere_r) = (&self.radii, &self.sphere_r);
        let library = &self.library;
        let wall_law = self.config.wall_law.as_ref().unwrap_or(&self.config.law);
        let kicks = &self.kicks;
        let g = self.config.gravity;
        let alpha = self.config.local_damping;
        let per_chunk = |c: usize,
                         fs: &mut [DVec3],
                         ts: &mut [DVec3],
                         vs: &mut [DVec3],
                         ws: &mut [DVec3],
                         wcs: &mut [WallContact],
                         live: &mut [bool],
                         partial: &mut [DVec3],
                         scratch: &mut WallScratch| {
            partial.fill(DVec3::ZERO);
            // Everything per grain sliced to the chunk once, so that the loop needs no
            // bounds checks.
            let (len, k0) = (fs.len(), c * chunk);
            let csr = &contacts.csr_start[k0..k0 + len + 1];
            let (x, rad, sr) = (
                &st.position[k0..][..len],
                &radii[k0..][..len],
                &sphere_r[k0..][..len],
            );
            let (q, inertia) = (&st.orientation[k0..][..len], &st.inertia[k0..][..len]);
            let (mass, rt, near_of) = (
                &st.mass[k0..][..len],
                &rot[k0..][..len],
                &wall_near[k0..][..len],
            );
            let (ext_f, ext_t) = (
                &st.external_force[k0..][..len],
                &st.external_torque[k0..][..len],
            );
            let kick_of = if kick.is_some() {
                &kicks[k0..][..len]
            } else {
                &[][..]
            };
            assert!(ts.len() == len && vs.len() == len && ws.len() == len);
            for j in 0..len {
                let k = k0 + j;
                // Lane by lane the sums of the components, in CSR order.
                let mut sum = F::<8>::splat(0.0);
                for share in &contacts.shares[csr[j] as usize..csr[j + 1] as usize] {
                    sum = sum + share.lanes();
                }
                let s = sum.0;
                let mut fk = DVec3::new(s[0], s[1], s[2]);
                let mut tk = DVec3::new(s[4], s[5], s[6]);
                let mut near = near_of[j];
                if near != 0 {
                    let grain = GrainWall {
                        k,
                        x: x[j],
                        v: vs[j],
                        w: ws[j],
                        radius: rad[j],
                        sphere_r: sr[j],
                        rot: &rt[j],
                    };
                    let block = &mut partial[(j / WALL_BLOCK) * stride..];
                    while near != 0 {
                        let w = near.trailing_zeros() as usize;
                        near &= near - 1;
                        let (wc, lv) = (&mut wcs[j * stride + w], &mut live[j * stride + w]);
                        if grain_wall(
                            &grain, &walls[w], st, library, wall_law, dt_hist, wc, lv, scratch,
                        ) {
                            fk += wc.force;
                            tk += wc.torque;
                            block[w] -= wc.force;
                        }
                    }
                }
                fk += mass[j] * g + ext_f[j];
                tk += ext_t[j];
                if alpha > 0.0 {
                    fk -= alpha * fk.abs() * signum0(vs[j]);
                    tk -= alpha * tk.abs() * signum0(ws[j]);
                }
                fs[j] = fk;
                ts[j] = tk;
                if let Some(h) = kick {
                    kick_grain(
                        fk, tk, &mut vs[j], &mut ws[j], kick_of[j], inertia[j], q[j], h,
                    );
                }
            }
        };
        let partial = &mut self.wall_partial;
        partial.resize(n.div_ceil(WALL_BLOCK) * stride, DVec3::ZERO);
        if tasks == 1 {
            per_chunk(
                0,
                &mut force,
                &mut torque,
                &mut velocity,
                &mut spin,
                &mut self.wall_contacts,
                &mut self.wall_live,
                partial,
                &mut self.wall_scratch[0],
            );
        } else {
            force
                .par_chunks_mut(chunk)
                .zip(torque.par_chunks_mut(chunk))
                .zip(velocity.par_chunks_mut(chunk))
                .zip(spin.par_chunks_mut(chunk))
                .zip(self.wall_contacts.par_chunks_mut(chunk * stride))
                .zip(self.wall_live.par_chunks_mut(chunk * stride))
                .zip(partial.par_chunks_mut(chunk / WALL_BLOCK * stride))
                .zip(self.wall_scratch.par_iter_mut())
                .enumerate()
                .for_each(|(c, (((((((fs, ts), vs), ws), wcs), lv), pw), scratch))| {
                    per_chunk(c, fs, ts, vs, ws, wcs, lv, pw, scratch)
                });
        }
        self.state.force = force;
        self.state.torque = torque;
        self.state.velocity = velocity;
        self.state.angular_velocity = spin;
        for (w, total) in self.wall_force.iter_mut().enumerate() {
            *total = partial.iter().skip(w).step_by(stride).sum();
        }
    }

    /// The grains.
    pub fn state(&self) -> &GrainState {
        &self.state
    }

    /// The grains, mutable: change values (velocities, external slots), never the lengths.
    /// Forces are re-evaluated at the next step only through its own loop, so a change of
    /// position takes effect one half-kick late; set positions before the first step.
    pub fn state_mut(&mut self) -> &mut GrainState {
        self.kicks_for = f64::NAN;
        &mut self.state
    }

    /// External force slots (N), kept until changed (the fluid coupling fills them).
    pub fn external_force_mut(&mut self) -> &mut [DVec3] {
        &mut self.state.external_force
    }

    /// Replaces the external force slots with `forces` (N) so that they act over the whole of
    /// the next step: the force of the last evaluation, which the first half kick uses, is
    /// corrected by the change. A coupling that holds its forces over N steps then passes
    /// exactly `F N dt` of impulse (exact without local damping, whose nonlinear term is
    /// re-evaluated only at the next evaluation).
    pub fn set_external_forces(&mut self, forces: &[DVec3]) -> Result<(), DemError> {
        if forces.len() != self.state.len() {
            return Err(DemError::State(format!(
                "{} external forces for {} grains",
                forces.len(),
                self.state.len()
            )));
        }
        if let Some(k) = forces.iter().position(|f| !f.is_finite()) {
            return Err(DemError::Vector {
                name: "external force",
                value: forces[k].to_array(),
                allowed: "every component must be finite",
            });
        }
        let primed = self.primed;
        for ((slot, total), f) in self
            .state
            .external_force
            .iter_mut()
            .zip(self.state.force.iter_mut())
            .zip(forces)
        {
            if primed {
                *total += *f - *slot;
            }
            *slot = *f;
        }
        Ok(())
    }

    /// External torque slots (N m).
    pub fn external_torque_mut(&mut self) -> &mut [DVec3] {
        &mut self.state.external_torque
    }

    /// Sets gravity (m/s^2), e.g. to ramp a g-level or a tilt.
    pub fn set_gravity(&mut self, g: DVec3) -> Result<(), DemError> {
        self.config.gravity = finite_vec("gravity (m/s^2)", g)?;
        Ok(())
    }

    /// Sets the PFC local damping coefficient in [0, 1) (on for a quasi-static preparation,
    /// off for dynamics).
    pub fn set_local_damping(&mut self, alpha: f64) -> Result<(), DemError> {
        if !(alpha.is_finite() && (0.0..1.0).contains(&alpha)) {
            return Err(DemError::Parameter {
                name: "local damping",
                value: alpha,
                allowed: "must lie in [0, 1)",
            });
        }
        self.config.local_damping = alpha;
        Ok(())
    }

    /// Position of grain `k` with the periodic crossings undone (m).
    pub fn unwrapped_position(&self, k: usize) -> DVec3 {
        let p = self.state.periods[k];
        let len = self.config.domain.lengths();
        self.state.position[k] + DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) * len
    }

    /// The shape library.
    pub fn library(&self) -> &ShapeLibrary {
        &self.library
    }

    /// The run parameters.
    pub fn config(&self) -> &DemConfig {
        &self.config
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The walls, mutable (to drive a wall's motion step by step).
    pub fn walls_mut(&mut self) -> &mut [Wall] {
        &mut self.walls
    }

    /// The force each wall received from the grains at the last force evaluation (N).
    pub fn wall_forces(&self) -> &[DVec3] {
        &self.wall_force
    }

    /// Model time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.steps
    }

    /// Broad-phase rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.broad.builds()
    }

    /// Narrow-phase counters summed over tasks.
    pub fn narrow_stats(&self) -> NarrowStats {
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

#[inline]
fn signum0(v: DVec3) -> DVec3 {
    let s = |x: f64| {
        if x > 0.0 {
            1.0
        } else if x < 0.0 {
            -1.0
        } else {
            0.0
        }
    };
    DVec3::new(s(v.x), s(v.y), s(v.z))
}

//! The pair pass of a system of spheres only: SIMD over candidate pairs, stored as rows.
//!
//! For such a system the candidate pairs also live in [`PairRows`], blocks of 8 pairs holding,
//! one column per scalar: the grain indices and share positions, the pair's constants (the
//! periodic shift of `b`, the radii, the effective mass and the rolling radius), its contact
//! history, and its results of the last evaluation (for observers). While the rows are in use
//! they hold the history, and the slots' copy is brought up to date only at a rebuild
//! ([`super::contacts::ContactList::rebuild`]) or when the rows are given up ([`RowSet::give_back`]).
//!
//! The rows are in slot order within runs of 256 pairs, those touching when the rows are
//! filled (at a rebuild) first in each run. Contacts last many steps, so groups of lanes stay
//! all touching or all apart: a group all apart whose pairs hold nothing costs its distance
//! test only. Runs rather than the whole list keep a task's rows those of its nearby grains,
//! whose shares its own gather mostly reads, and spread the work evenly over tasks (touching
//! first over the whole list was twice as slow on two threads). The order changes no bit.
//!
//! The pass takes `W` consecutive rows at a time ([`crate::lanes`]): the distance test of all
//! `W`, then, unless none touches or held anything, their contact point, relative velocity and
//! contact law at once ([`ContactLaw::evaluate_lanes`]); the results are stored as whole
//! columns, zero where a pair does not touch, and into the pairs' shares, which the gather
//! sums as for the general pass. Nothing is copied into lanes but the grains' positions,
//! velocities and spins.
//!
//! Every lane computes the operations of the general pass (`contact_sphere_sphere`, the
//! relative velocity, [`ContactLaw::evaluate`], the shares' torques) in the same order, so
//! both passes give the same bits (tested), whatever `W`. The inputs of a pair that does not
//! touch are zeroed before the law, so that its lane never asks for the Coulomb or the rolling
//! cap. `W` is chosen at run time from the instruction set ([`run_lanes`]): 8 lanes with
//! AVX-512, 4 with AVX2, 2 otherwise (SSE2, the x86-64 baseline).

use super::GrainState;
use super::law::{ContactHistory, ContactLaw, HistoryLanes, KinematicsLanes};
use super::pairs::{PairInputs, PairOut, PairSlot, Share};
use crate::domain::ImageShifts;
use crate::lanes::{F, LaneJob, M, V3, run_lanes};
use glam::DVec3;
use rayon::prelude::*;

/// Pairs per block of [`PairRows`]: the widest lanes.
pub(crate) const ROWS: usize = 8;

/// Pairs per run of the row order ([`RowSet::fill`]).
const REGION: usize = 256;

/// Three columns: the components of a vector.
type Col3 = [[f64; ROWS]; 3];

/// Eight candidate pairs of spheres, one column per scalar (see the module doc). A row past
/// the last pair (`len`) has `a = b = 0`; it is computed with its group and never stored.
#[repr(C, align(64))]
#[derive(Debug, Clone, Default)]
pub(crate) struct PairRows {
    a: [u32; ROWS],
    b: [u32; ROWS],
    /// The pairs' shares ([`Share`]) of `a` and of `b`.
    at_a: [u32; ROWS],
    at_b: [u32; ROWS],
    /// Rows that are pairs (8 but in the last block).
    len: usize,
    /// Whether each row may hold non-zero history, results or shares (a pair that stays
    /// apart with this false costs its distance test only, no writes).
    live: [bool; ROWS],
    /// Periodic shift of `b` (m).
    shift: Col3,
    /// Radii (m), effective mass (kg), rolling radius (m).
    ra: [f64; ROWS],
    rb: [f64; ROWS],
    m_eff: [f64; ROWS],
    r_roll: [f64; ROWS],
    /// Shear displacement (m) and rolling moment (N m).
    shear: Col3,
    roll: Col3,
    /// Force on `b` (N).
    force: Col3,
    /// Contact point from the centre of `a` and of `b` (m); signed normal force (N), depth (m).
    arm_a: Col3,
    arm_b: Col3,
    fn_: [f64; ROWS],
    depth: [f64; ROWS],
}

#[inline(always)]
fn get3(c: &Col3, r: usize) -> DVec3 {
    DVec3::new(c[0][r], c[1][r], c[2][r])
}

#[inline(always)]
fn put3(c: &mut Col3, r: usize, v: DVec3) {
    c[0][r] = v.x;
    c[1][r] = v.y;
    c[2][r] = v.z;
}

/// The candidate pairs as rows, while a system of spheres uses them (module doc).
#[derive(Debug, Clone, Default)]
pub(crate) struct RowSet {
    rows: Vec<PairRows>,
    /// Row of each pair (slot order).
    row_of: Vec<u32>,
    /// Whether the rows are in use: then they, not the slots, hold the history.
    live: bool,
}

impl RowSet {
    /// Whether the rows are in use.
    pub fn live(&self) -> bool {
        self.live
    }

    /// Puts `slots` into rows, which hold their history from now on. In each run of REGION
    /// pairs, those that touch now take the first rows and those apart the rest (each in
    /// slot order): contacts last for many steps, so most groups of lanes then stay all
    /// touching or all apart, and a group all apart costs its distance test only. Runs, not
    /// the whole list, so that a task's rows stay its slots (those of nearby grains): the
    /// shares it writes are mostly the ones its own gather reads, and the work spreads evenly
    /// over tasks. The order does not change a bit of the results, only which pairs share a
    /// group.
    pub fn fill(
        &mut self,
        slots: &[PairSlot],
        state: &GrainState,
        sphere_r: &[f64],
        shifts: &ImageShifts,
    ) {
        let x = &state.position;
        let touches = |s: &PairSlot| {
            let d = (x[s.b as usize] + shifts.get(s.image)) - x[s.a as usize];
            let reach = sphere_r[s.a as usize] + sphere_r[s.b as usize];
            d.length_squared() < reach * reach
        };
        // Each pair's group first (0 touching, 1 apart), then its row.
        self.row_of.clear();
        self.row_of
            .extend(slots.iter().map(|s| u32::from(!touches(s))));
        for (run, groups) in self.row_of.chunks_mut(REGION).enumerate() {
            let first = run * REGION;
            let mut next = [first, first + groups.iter().filter(|&&g| g == 0).count()];
            for g in groups {
                let group = *g as usize;
                *g = next[group] as u32;
                next[group] += 1;
            }
        }
        self.rows.clear();
        self.rows
            .resize(slots.len().div_ceil(ROWS), PairRows::default());
        for (p, s) in slots.iter().enumerate() {
            let q = self.row_of[p] as usize;
            let (rows, r) = (&mut self.rows[q / ROWS], q % ROWS);
            rows.a[r] = s.a;
            rows.b[r] = s.b;
            rows.at_a[r] = s.at_a;
            rows.at_b[r] = s.at_b;
            rows.len = rows.len.max(r + 1);
            rows.live[r] = true;
            put3(&mut rows.shift, r, shifts.get(s.image));
            rows.ra[r] = sphere_r[s.a as usize];
            rows.rb[r] = sphere_r[s.b as usize];
            rows.m_eff[r] = s.m_eff;
            rows.r_roll[r] = s.r_roll;
            put3(&mut rows.shear, r, s.hist.shear);
            put3(&mut rows.roll, r, s.hist.roll);
        }
        self.live = true;
    }

    /// Row of pair `p` (slot order): its block and its place in the block.
    #[inline]
    fn row(&self, p: usize) -> (&PairRows, usize) {
        let q = self.row_of[p] as usize;
        (&self.rows[q / ROWS], q % ROWS)
    }

    /// Brings the slots' history up to date from the rows and gives the rows up (nothing when
    /// they are not in use).
    pub fn give_back(&mut self, slots: &mut [PairSlot]) {
        if !self.live {
            return;
        }
        for (p, slot) in slots.iter_mut().enumerate() {
            slot.hist = self.history(p);
            // The slots' `live` and outputs are those of the last general pass: marked live,
            // every pair is rewritten or cleared by the next one.
            slot.live = true;
        }
        self.live = false;
    }

    /// Gives the rows up without taking their history back (the slots' history was just set).
    pub fn drop_rows(&mut self) {
        self.live = false;
    }

    /// The history of pair `p` (slot order); the rows must be in use.
    pub fn history(&self, p: usize) -> ContactHistory {
        let (rows, r) = self.row(p);
        ContactHistory {
            shear: get3(&rows.shear, r),
            roll: get3(&rows.roll, r),
        }
    }

    /// What pair `p` did at the last evaluation; the rows must be in use.
    pub fn output(&self, p: usize) -> PairOut {
        let (rows, r) = self.row(p);
        PairOut {
            force: get3(&rows.force, r),
            fn_: rows.fn_[r],
            depth: rows.depth[r],
            stiffening: 1.0,
            branch: get3(&rows.arm_a, r),
            branch_b: get3(&rows.arm_b, r),
        }
    }

    /// The pair pass from the rows, in `tasks` contiguous runs of blocks, `lanes` pairs at a
    /// time, into the pairs' `shares`.
    pub fn compute(&mut self, inp: &PairInputs, shares: &[Share], tasks: usize, lanes: usize) {
        assert!(self.live, "the sphere pass runs on rows (use_rows)");
        let n = self.rows.len();
        if n == 0 {
            return;
        }
        let run = |rows: &mut [PairRows]| run_lanes(lanes, PairJob { rows, inp, shares });
        if tasks <= 1 {
            run(&mut self.rows);
            return;
        }
        self.rows.par_chunks_mut(n.div_ceil(tasks)).for_each(run);
    }
}

/// The pair pass over a task's blocks.
struct PairJob<'a, 'b> {
    rows: &'a mut [PairRows],
    inp: &'a PairInputs<'b>,
    shares: &'a [Share],
}

impl LaneJob for PairJob<'_, '_> {
    #[inline(always)]
    fn run<const W: usize>(self) {
        sphere_blocks::<W>(self.rows, self.inp, self.shares);
    }
}

/// The grains' vectors, all of one length, for lane-wise loads.
struct Grains<'a> {
    x: &'a [DVec3],
    v: &'a [DVec3],
    w: &'a [DVec3],
}

impl Grains<'_> {
    /// Whether every index of the block is a grain.
    #[inline(always)]
    fn holds(&self, rows: &PairRows) -> bool {
        let n = self.x.len();
        rows.a.iter().chain(&rows.b).all(|&i| (i as usize) < n)
    }

    /// Lanes of `of[idx[at ..]]`.
    ///
    /// # Safety
    /// Every `idx[at + l]` is below the grains' length (checked per block by
    /// [`Grains::holds`]), and `at + W <= ROWS`.
    #[inline(always)]
    unsafe fn load<const W: usize>(of: &[DVec3], idx: &[u32; ROWS], at: usize) -> V3<W> {
        // SAFETY: in bounds by the contract.
        let v = |l: usize| unsafe { *of.get_unchecked(*idx.get_unchecked(at + l) as usize) };
        let vs: [DVec3; W] = std::array::from_fn(v);
        V3 {
            x: F(std::array::from_fn(|l| vs[l].x)),
            y: F(std::array::from_fn(|l| vs[l].y)),
            z: F(std::array::from_fn(|l| vs[l].z)),
        }
    }
}

/// Lanes `at ..` of a column.
#[inline(always)]
fn col<const W: usize>(c: &[f64; ROWS], at: usize) -> F<W> {
    F(std::array::from_fn(|l| c[at + l]))
}

#[inline(always)]
fn col3<const W: usize>(c: &Col3, at: usize) -> V3<W> {
    V3 {
        x: col(&c[0], at),
        y: col(&c[1], at),
        z: col(&c[2], at),
    }
}

/// Stores `v` where `m`, zero elsewhere, into lanes `at ..` of a column.
#[inline(always)]
fn set<const W: usize>(c: &mut [f64; ROWS], at: usize, m: M<W>, v: F<W>) {
    let v = m.select(v, F::splat(0.0));
    c[at..at + W].copy_from_slice(&v.0);
}

#[inline(always)]
fn set3<const W: usize>(c: &mut Col3, at: usize, m: M<W>, v: V3<W>) {
    set(&mut c[0], at, m, v.x);
    set(&mut c[1], at, m, v.y);
    set(&mut c[2], at, m, v.z);
}

/// Every pair of the blocks, `W` at a time.
#[inline(always)]
fn sphere_blocks<const W: usize>(blocks: &mut [PairRows], inp: &PairInputs, shares: &[Share]) {
    let st = inp.state;
    const { assert!(ROWS.is_multiple_of(W), "the groups tile the blocks") };
    let g = Grains {
        x: &st.position,
        v: &st.velocity,
        w: &st.angular_velocity,
    };
    assert!(g.v.len() == g.x.len() && g.w.len() == g.x.len());
    for rows in blocks {
        assert!(
            g.holds(rows),
            "a pair names a grain the system does not have"
        );
        for at in (0..ROWS).step_by(W) {
            // SAFETY: the block's indices were checked against the grains just above, and
            // `at + W <= ROWS` (W divides ROWS).
            unsafe { group::<W>(rows, at, &g, inp.law, inp.dt, shares) };
        }
    }
}

/// Pairs `at .. at + W` of a block.
///
/// # Safety
/// As [`Grains::load`].
#[inline(always)]
unsafe fn group<const W: usize>(
    rows: &mut PairRows,
    at: usize,
    g: &Grains,
    law: &ContactLaw,
    dt: f64,
    shares: &[Share],
) {
    // SAFETY: by the contract.
    let (xa, xb) = unsafe {
        (
            Grains::load::<W>(g.x, &rows.a, at),
            Grains::load::<W>(g.x, &rows.b, at),
        )
    };
    let d = (xb + col3(&rows.shift, at)) - xa;
    let dist2 = d.length_squared();
    let (ra, rb) = (col::<W>(&rows.ra, at), col::<W>(&rows.rb, at));
    let reach = ra + rb;
    // contact_sphere_sphere's test, written the same way so that a NaN position (a blown-up
    // step) touches there and here alike.
    let touch = M(std::array::from_fn(|l| {
        !(dist2.0[l] >= reach.0[l] * reach.0[l] || dist2.0[l] == 0.0)
    }));
    let live = M::<W>(std::array::from_fn(|l| rows.live[at + l]));
    if !touch.any() && !live.any() {
        return;
    }
    rows.live[at..at + W].copy_from_slice(&touch.0);
    if !touch.any() {
        let zero = F::<W>::splat(0.0);
        let z3 = V3::<W>::splat(DVec3::ZERO);
        for c in [
            &mut rows.shear,
            &mut rows.roll,
            &mut rows.force,
            &mut rows.arm_a,
            &mut rows.arm_b,
        ] {
            set3(c, at, touch, z3);
        }
        set(&mut rows.fn_, at, touch, zero);
        set(&mut rows.depth, at, touch, zero);
        store_shares(rows, at, shares, z3, z3, z3);
        return;
    }
    // SAFETY: by the contract.
    let (va, vb, wa, wb) = unsafe {
        (
            Grains::load::<W>(g.v, &rows.a, at),
            Grains::load::<W>(g.v, &rows.b, at),
            Grains::load::<W>(g.w, &rows.a, at),
            Grains::load::<W>(g.w, &rows.b, at),
        )
    };
    let zero3 = V3::<W>::splat(DVec3::ZERO);
    let mut hist = HistoryLanes {
        shear: touch.select3(col3(&rows.shear, at), zero3),
        roll: touch.select3(col3(&rows.roll, at), zero3),
    };
    // contact_sphere_sphere, and the arms as the general pass forms them.
    let dist = dist2.sqrt();
    let normal = d.scale(F::splat(1.0) / dist);
    let depth = reach - dist;
    let arm_a = normal.scale(ra - F::splat(0.5) * depth);
    let arm_b = arm_a - d;
    let vrel = (vb + wb.cross(arm_b)) - (va + wa.cross(arm_a));
    // Zero motion in the lanes that do not touch: no cap is computed for them.
    let kin = KinematicsLanes {
        normal,
        depth,
        vrel: touch.select3(vrel, zero3),
        wrel: touch.select3(wb - wa, zero3),
        m_eff: col(&rows.m_eff, at),
        r_roll: col(&rows.r_roll, at),
        stiffening: F::splat(1.0),
        spread: F::splat(0.0),
    };
    let f = law.evaluate_lanes::<_, false>(&kin, dt, &mut hist);
    let ta = -arm_a.cross(f.force) - f.moment;
    let tb = arm_b.cross(f.force) + f.moment;
    set3(&mut rows.shear, at, touch, hist.shear);
    set3(&mut rows.roll, at, touch, hist.roll);
    set3(&mut rows.force, at, touch, f.force);
    let force = touch.select3(f.force, zero3);
    let (ta, tb) = (touch.select3(ta, zero3), touch.select3(tb, zero3));
    store_shares(rows, at, shares, force, ta, tb);
    set3(&mut rows.arm_a, at, touch, arm_a);
    set3(&mut rows.arm_b, at, touch, arm_b);
    set(&mut rows.fn_, at, touch, f.fn_);
    set(&mut rows.depth, at, touch, depth);
}

/// The shares of the pairs `at .. at + W` of a block: `-force` and `ta` on `a`, `force` and
/// `tb` on `b`; none for the rows past the last pair.
#[inline(always)]
fn store_shares<const W: usize>(
    rows: &PairRows,
    at: usize,
    shares: &[Share],
    force: V3<W>,
    ta: V3<W>,
    tb: V3<W>,
) {
    for l in 0..W {
        if at + l < rows.len {
            // SAFETY: these shares are this pair's, written by this task only (`Share`).
            unsafe {
                shares[rows.at_a[at + l] as usize].store(-force.lane(l), ta.lane(l));
                shares[rows.at_b[at + l] as usize].store(force.lane(l), tb.lane(l));
            }
        }
    }
}

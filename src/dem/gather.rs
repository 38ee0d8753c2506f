//! The gather of one DEM step: per grain, in parallel over fixed chunks of grains, its pair
//! shares in CSR order, its wall contacts, gravity, the external (fluid) force and torque
//! slots, PFC local damping, then its second half kick.
//!
//! Each grain sums only its own entries, in an order fixed at the rebuild, and the force on
//! each wall is summed over fixed blocks of [`WALL_BLOCK`] grains (whole blocks per chunk),
//! so every result is the same bits for any thread count: no atomics, no locks.

use super::config::DemConfig;
use super::contacts::ContactList;
use super::dem_state::DemState;
use super::integrate::{Kick, kick_grain};
use super::pipeline::{Pipeline, WALL_BLOCK};
use super::wall::{GrainWall, WallContact, grain_wall};
use super::{ContactLaw, GrainState, ShapeLibrary, Wall};
use crate::geometry::overlap_block_wall::WallScratch;
use crate::lanes::F;
use glam::{DMat3, DVec3};
use rayon::prelude::*;

/// What every chunk of the gather reads.
struct GatherInputs<'a> {
    st: &'a GrainState,
    contacts: &'a ContactList,
    walls: &'a [Wall],
    wall_near: &'a [u64],
    rot: &'a [DMat3],
    radii: &'a [f64],
    sphere_r: &'a [f64],
    library: &'a ShapeLibrary,
    wall_law: &'a ContactLaw,
    kicks: &'a [Kick],
    gravity: DVec3,
    alpha: f64,
    dt_hist: f64,
    kick: Option<f64>,
    /// Grains per chunk (whole wall blocks).
    chunk: usize,
    /// Stride of the per-(grain, wall) arrays.
    stride: usize,
}

/// What one chunk of the gather writes: its grains' force, torque, velocity and spin, their
/// wall contacts, and its blocks' partial wall forces.
struct GatherChunk<'a> {
    force: &'a mut [DVec3],
    torque: &'a mut [DVec3],
    velocity: &'a mut [DVec3],
    spin: &'a mut [DVec3],
    wall_contacts: &'a mut [WallContact],
    wall_live: &'a mut [bool],
    partial: &'a mut [DVec3],
    scratch: &'a mut WallScratch,
}

impl Pipeline {
    /// The gather (module doc); `kick` is the half step of the second half kick (none when
    /// priming), `dt_hist` the time over which wall contacts' history advances.
    pub(super) fn gather(
        &mut self,
        config: &DemConfig,
        library: &ShapeLibrary,
        state: &mut DemState,
        dt_hist: f64,
        kick: Option<f64>,
    ) {
        let n = state.grains.len();
        if n == 0 {
            return;
        }
        let tasks = self.wall_scratch.len();
        // Whole wall blocks per task, so that a block's partial sum never spans two tasks.
        let chunk = n.div_ceil(tasks).div_ceil(WALL_BLOCK).max(1) * WALL_BLOCK;
        let stride = state.wall_stride();
        // The written arrays are taken out of the grains so that the read-only rest can be
        // borrowed by every chunk at once.
        let mut force = std::mem::take(&mut state.grains.force);
        let mut torque = std::mem::take(&mut state.grains.torque);
        let mut velocity = std::mem::take(&mut state.grains.velocity);
        let mut spin = std::mem::take(&mut state.grains.angular_velocity);
        let inp = GatherInputs {
            st: &state.grains,
            contacts: &state.contacts,
            walls: &state.walls,
            wall_near: &self.wall_near,
            rot: &self.rot,
            radii: &self.radii,
            sphere_r: &self.sphere_r,
            library,
            wall_law: config.wall_law.as_ref().unwrap_or(&config.law),
            kicks: &self.kicks,
            gravity: config.gravity,
            alpha: config.local_damping,
            dt_hist,
            kick,
            chunk,
            stride,
        };
        let partial = &mut self.wall_partial;
        partial.resize(n.div_ceil(WALL_BLOCK) * stride, DVec3::ZERO);
        if tasks == 1 {
            let part = GatherChunk {
                force: &mut force,
                torque: &mut torque,
                velocity: &mut velocity,
                spin: &mut spin,
                wall_contacts: &mut state.wall_contacts,
                wall_live: &mut state.wall_live,
                partial,
                scratch: &mut self.wall_scratch[0],
            };
            gather_chunk(&inp, 0, part);
        } else {
            force
                .par_chunks_mut(chunk)
                .zip(torque.par_chunks_mut(chunk))
                .zip(velocity.par_chunks_mut(chunk))
                .zip(spin.par_chunks_mut(chunk))
                .zip(state.wall_contacts.par_chunks_mut(chunk * stride))
                .zip(state.wall_live.par_chunks_mut(chunk * stride))
                .zip(partial.par_chunks_mut(chunk / WALL_BLOCK * stride))
                .zip(self.wall_scratch.par_iter_mut())
                .enumerate()
                .for_each(|(c, (((((((fs, ts), vs), ws), wcs), lv), pw), scratch))| {
                    let part = GatherChunk {
                        force: fs,
                        torque: ts,
                        velocity: vs,
                        spin: ws,
                        wall_contacts: wcs,
                        wall_live: lv,
                        partial: pw,
                        scratch,
                    };
                    gather_chunk(&inp, c, part)
                });
        }
        state.grains.force = force;
        state.grains.torque = torque;
        state.grains.velocity = velocity;
        state.grains.angular_velocity = spin;
        for (w, total) in self.wall_force.iter_mut().enumerate() {
            *total = partial.iter().skip(w).step_by(stride).sum();
        }
    }
}

/// The gather of chunk `c` (grains `c * inp.chunk ..`).
fn gather_chunk(inp: &GatherInputs, c: usize, out: GatherChunk) {
    let GatherChunk {
        force: fs,
        torque: ts,
        velocity: vs,
        spin: ws,
        wall_contacts: wcs,
        wall_live: live,
        partial,
        scratch,
    } = out;
    let (st, stride) = (inp.st, inp.stride);
    let (walls, library, wall_law) = (inp.walls, inp.library, inp.wall_law);
    let (g, alpha, dt_hist, kick) = (inp.gravity, inp.alpha, inp.dt_hist, inp.kick);
    partial.fill(DVec3::ZERO);
    // Everything per grain sliced to the chunk once, so that the loop needs no bounds
    // checks.
    let (len, k0) = (fs.len(), c * inp.chunk);
    let csr = &inp.contacts.csr_start[k0..k0 + len + 1];
    let shares = &inp.contacts.shares[..];
    let (x, rad, sr) = (
        &st.position[k0..][..len],
        &inp.radii[k0..][..len],
        &inp.sphere_r[k0..][..len],
    );
    let (q, inertia) = (&st.orientation[k0..][..len], &st.inertia[k0..][..len]);
    let (mass, rt, near_of) = (
        &st.mass[k0..][..len],
        &inp.rot[k0..][..len],
        &inp.wall_near[k0..][..len],
    );
    let (ext_f, ext_t) = (
        &st.external_force[k0..][..len],
        &st.external_torque[k0..][..len],
    );
    let kick_of = if kick.is_some() {
        &inp.kicks[k0..][..len]
    } else {
        &[][..]
    };
    assert!(ts.len() == len && vs.len() == len && ws.len() == len);
    for j in 0..len {
        let k = k0 + j;
        // Lane by lane the sums of the components, in CSR order.
        let mut sum = F::<8>::splat(0.0);
        for share in &shares[csr[j] as usize..csr[j + 1] as usize] {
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
}

/// The sign of each component, 0 for 0 (PFC's local damping leaves a grain at rest alone).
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

//! The neighbour lists of the fluid and its wall dummies: when they are rebuilt, and how a
//! restored state gets back the lists it was using.
//!
//! Neighbour lists reach `2h + skin` and are rebuilt (positions wrapped into the periodic box
//! at that moment) when some point has moved more than `skin / 2` since the last build; every
//! reduction is order-fixed, so the bits do not depend on the thread count. The positions of
//! the last build and its time are kept in the state ([`FluidState::list_anchor`]); a new
//! solver for a restored state rebuilds the same lists from them, so a restart continues bit
//! for bit. Dummies of a sliding wall are brought into the periodic box by whole periods chosen
//! at each build from the wall's displacement alone, for the same reason.

use super::Solver;
use crate::sph::forces::Point;
use crate::sph::state::FluidState;
use crate::sph::wall::WallSet;
use glam::DVec3;
use rayon::prelude::*;

impl Solver {
    /// Sets `points_x` to the fluid's positions and the walls' dummies at time `t` (walls
    /// already moved there), rebuilding the lists first from a restored state's anchors and
    /// then whenever some point has moved more than `skin / 2` since the last build (module
    /// doc). May wrap `state.position`.
    pub(super) fn update_lists(&mut self, state: &mut FluidState, walls: &mut WallSet, t: f64) {
        let nf = state.len();
        let n = nf + walls.len();
        self.points_x.resize(n, DVec3::ZERO);
        self.points_x[..nf].copy_from_slice(&state.position);
        for k in 0..walls.len() {
            self.points_x[nf + k] = walls.position(k);
        }
        if !self.built && self.params.skin > 0.0 && state.list_anchor.len() == nf {
            // A restored state: rebuild the lists it was using, from its anchors.
            self.rebuild_from_anchor(state, walls, t);
        }
        let need = !self.built
            || self.params.skin == 0.0
            || self.x_at_build.len() != n
            || self
                .points_x
                .par_iter()
                .zip(&self.x_at_build)
                .map(|(a, b)| (*a - *b).length_squared())
                .reduce(|| 0.0, f64::max)
                > 0.25 * self.params.skin * self.params.skin;
        if need {
            self.rebuild(state, walls, t);
        }
    }

    /// Wraps every point into the periodic box, bins, and builds the lists: fluid particles
    /// see fluid and dummies, dummies see fluid only.
    fn rebuild(&mut self, state: &mut FluidState, walls: &mut WallSet, t: f64) {
        let nf = state.len();
        let domain = self.domain;
        for (i, x) in state.position.iter_mut().enumerate() {
            *x = domain.wrap(*x).0;
            self.points_x[i] = *x;
        }
        walls.wrap_periods(&domain);
        for k in 0..walls.len() {
            self.points_x[nf + k] = walls.position(k);
        }
        state.list_anchor.clear();
        state.list_anchor.extend_from_slice(&state.position);
        state.list_time = t;
        self.build_lists(nf);
    }

    /// The lists of the last build recorded in `state`: fluid at its anchors, walls as they
    /// stood at the anchor time. Leaves `points_x` at the present time `t`.
    fn rebuild_from_anchor(&mut self, state: &FluidState, walls: &mut WallSet, t: f64) {
        let nf = state.len();
        walls.move_to(state.list_time);
        walls.wrap_periods(&self.domain);
        self.points_x[..nf].copy_from_slice(&state.list_anchor);
        for k in 0..walls.len() {
            self.points_x[nf + k] = walls.position(k);
        }
        self.build_lists(nf);
        walls.move_to(t);
        self.points_x[..nf].copy_from_slice(&state.position);
        for k in 0..walls.len() {
            self.points_x[nf + k] = walls.position(k);
        }
    }

    /// Bins `points_x` and builds the lists from it.
    fn build_lists(&mut self, nf: usize) {
        self.grid.bin(&self.points_x);
        let nf32 = nf as u32;
        self.list
            .build(&self.grid, &self.points_x, false, |i, j, _| {
                i < nf32 || j < nf32
            });
        self.x_at_build.clear();
        self.x_at_build.extend_from_slice(&self.points_x);
        self.points.resize(self.points_x.len(), Point::default());
        self.built = true;
        self.rebuilds += 1;
    }
}

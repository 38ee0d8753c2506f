//! Read-only observations of a [`DemSystem`]: energies, touching contacts, coordination.
//! Nothing here writes state (ARCHITECTURE.md: measurements never write state).

use super::{ContactKey, DemSystem};
use glam::DVec3;

impl DemSystem {
    /// Kinetic energy, translational and rotational (J).
    pub fn kinetic_energy(&self) -> f64 {
        self.state.grains.kinetic_energy()
    }

    /// Elastic energy stored in the normal and shear springs of all contacts (J). Under
    /// [`super::NormalModel::Volume`] a normal spring's is estimated as `F^2 / (2 k)`, `k` its
    /// tangent stiffness: exact for a face contact of uniform depth, two thirds of the
    /// potential for a vertex in a face.
    pub fn elastic_energy(&self) -> f64 {
        let l = &self.config.law;
        let wl = self.config.wall_law.as_ref().unwrap_or(l);
        let mut e = 0.0;
        for p in 0..self.state.contacts.slots.len() {
            let o = self.state.contacts.output(p);
            if o.depth > 0.0 {
                let shear = self.state.contacts.history(p).shear;
                e += 0.5 * l.kn * o.depth * o.depth / o.stiffening
                    + 0.5 * l.ks * shear.length_squared();
            }
        }
        for wc in &self.state.wall_contacts {
            if wc.depth > 0.0 {
                e += 0.5 * wl.kn * wc.depth * wc.depth / wc.stiffening
                    + 0.5 * wl.ks * wc.hist.shear.length_squared();
            }
        }
        e
    }

    /// Grain-grain contacts touching at the last force evaluation: key, indices, force on
    /// `b` (N), signed normal force (N), the normal spring's compression (m).
    pub fn contacts(&self) -> impl Iterator<Item = ContactView> + '_ {
        self.state
            .contacts
            .slots
            .iter()
            .enumerate()
            .map(|(p, s)| (s, self.state.contacts.output(p)))
            .filter(|(_, o)| o.depth > 0.0)
            .map(|(s, o)| ContactView {
                key: s.key,
                a: s.a as usize,
                b: s.b as usize,
                force: o.force,
                normal_force: o.fn_,
                depth: o.depth,
                branch: o.branch,
                branch_b: o.branch_b,
            })
    }

    /// Grain-wall contacts touching at the last force evaluation.
    pub fn wall_contacts(&self) -> impl Iterator<Item = WallContactView> + '_ {
        let stride = self.state.wall_stride();
        self.state
            .wall_contacts
            .iter()
            .enumerate()
            .filter(|(_, c)| c.depth > 0.0)
            .map(move |(i, c)| WallContactView {
                grain: i / stride,
                wall: i % stride,
                force: c.force,
                normal_force: c.fn_,
                branch: c.branch,
            })
    }

    /// Mean coordination number: grain-grain contacts with a non-zero normal force, times
    /// two, over the number of grains (NOTES, "Conventions").
    pub fn coordination_number(&self) -> f64 {
        let n = self.state.grains.len();
        if n == 0 {
            return 0.0;
        }
        let c = self.contacts().filter(|c| c.normal_force != 0.0).count();
        2.0 * c as f64 / n as f64
    }
}

/// One touching grain-grain contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactView {
    pub key: ContactKey,
    /// Grain indices.
    pub a: usize,
    pub b: usize,
    /// Force on `b` (N).
    pub force: DVec3,
    /// Signed normal force (N).
    pub normal_force: f64,
    /// Compression of the normal spring (m): the overlap depth under the paper's normal force,
    /// the overlap volume over `A_ref` under [`super::NormalModel::Volume`].
    pub depth: f64,
    /// Contact point relative to `a`'s centroid (m).
    pub branch: DVec3,
    /// Contact point relative to `b`'s centroid (m).
    pub branch_b: DVec3,
}

/// One touching grain-wall contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallContactView {
    /// Grain and wall indices.
    pub grain: usize,
    pub wall: usize,
    /// Force on the grain (N); the wall receives the opposite.
    pub force: DVec3,
    /// Signed normal force (N).
    pub normal_force: f64,
    /// Contact point relative to the grain's centroid (m).
    pub branch: DVec3,
}

//! The critical time step, estimated per grain as PFC does (NOTES, "Time steps"):
//! translation `sqrt(m / sum k)` and rotation `sqrt(I_min / sum k r^2)` over the grain's
//! contacts, `k` being the larger of the normal and shear stiffness of each contact and `r`
//! its lever arm (contact point to centroid). Before contacts exist the sums are bounded for
//! an expected coordination `Z` with every lever arm at the bounding radius.
//!
//! Safety factor: the step allowed is `safety * min over grains`; the default safety is 1.
//! PFC's estimate already sits a factor 2 below the stability limit `2 sqrt(m / k)` of the
//! central difference scheme for a single spring, and for a sphere the coupled
//! translation-rotation mode of a shear spring (`omega^2 = k (1/m + r^2/I)`) is still 1.7
//! times slower than the rotational estimate; smaller safety factors cover coordinations above
//! the expected one.

use super::DemSystem;
use serde::{Deserialize, Serialize};

/// The binding estimate of the critical step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CriticalStep {
    /// Smallest per-grain critical step (s); infinite with no grain or no stiffness.
    pub critical: f64,
    /// Id of the grain that sets it.
    pub grain: u64,
    /// Whether translation or rotation sets it.
    pub rotation: bool,
}

impl CriticalStep {
    /// No bound yet.
    pub const NONE: CriticalStep = CriticalStep {
        critical: f64::INFINITY,
        grain: 0,
        rotation: false,
    };

    /// Takes the smaller of `self` and the estimate for one grain of mass `m` (kg), smallest
    /// principal moment `i_min` (kg m^2), summed stiffness `sum_k` (N/m) and summed rotational
    /// stiffness `sum_kr2` (N m).
    #[inline]
    pub fn include(&mut self, id: u64, m: f64, i_min: f64, sum_k: f64, sum_kr2: f64) {
        if sum_k > 0.0 {
            let t = (m / sum_k).sqrt();
            if t < self.critical {
                *self = CriticalStep {
                    critical: t,
                    grain: id,
                    rotation: false,
                };
            }
        }
        if sum_kr2 > 0.0 {
            let t = (i_min / sum_kr2).sqrt();
            if t < self.critical {
                *self = CriticalStep {
                    critical: t,
                    grain: id,
                    rotation: true,
                };
            }
        }
    }

    /// "translation" or "rotation".
    pub fn kind(&self) -> &'static str {
        if self.rotation {
            "rotation"
        } else {
            "translation"
        }
    }
}

impl DemSystem {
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
        let g = &self.state.grains;
        let mut c = CriticalStep::NONE;
        for i in 0..g.len() {
            let r = self.pipe.radii[i];
            let imin = g.inertia[i].min_element();
            c.include(g.id[i], g.mass[i], imin, z * k, z * k * r * r);
        }
        c
    }

    /// The critical step over the contacts of the last force evaluation (PFC's estimate), each
    /// contact's normal stiffness its tangent stiffness ([`super::NormalModel`]). Under
    /// [`super::NormalModel::Volume`] a contact also resists rocking, with stiffness about
    /// `k s`, `s = A / (4 pi)` the spread of its overlap of area `A` (`ContactKinematics`):
    /// the rotational sum takes `k (r^2 + s)`.
    pub fn critical_step(&self) -> CriticalStep {
        let g = &self.state.grains;
        let law = &self.config.law;
        let wl = self.config.wall_law.as_ref().unwrap_or(law);
        let shapes = self.library.shapes();
        // The rocking spread of a contact of tangent stiffness `stiffening` k_n between grains
        // whose smaller volume is `v`: A = stiffening A_ref.
        let spread = |volume: bool, stiffening: f64, v: f64| {
            if volume {
                stiffening * super::NormalModel::reference_area(v) / (4.0 * std::f64::consts::PI)
            } else {
                0.0
            }
        };
        let vol = |k: usize| shapes[g.shape[k] as usize].volume();
        let (pv, wv) = (
            law.normal_model == super::NormalModel::Volume,
            wl.normal_model == super::NormalModel::Volume,
        );
        let nw = self.state.walls.len();
        let stride = self.state.wall_stride();
        let contacts = &self.state.contacts;
        let mut c = CriticalStep::NONE;
        for i in 0..g.len() {
            let (mut sk, mut skr) = (0.0, 0.0);
            for &(p, is_b) in contacts.grain_pairs(i) {
                let o = contacts.output(p as usize);
                if o.depth > 0.0 {
                    let arm = if is_b { o.branch_b } else { o.branch }.length();
                    let k = (law.kn * o.stiffening).max(law.ks);
                    let slot = &contacts.slots[p as usize];
                    let v = vol(slot.a as usize).min(vol(slot.b as usize));
                    sk += k;
                    skr += k * (arm * arm + spread(pv, o.stiffening, v));
                }
            }
            for wc in &self.state.wall_contacts[i * stride..][..nw] {
                if wc.depth > 0.0 {
                    let k = (wl.kn * wc.stiffening).max(wl.ks);
                    sk += k;
                    skr += k * (wc.arm * wc.arm + spread(wv, wc.stiffening, vol(i)));
                }
            }
            let imin = g.inertia[i].min_element();
            c.include(g.id[i], g.mass[i], imin, sk, skr);
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn notes_figure_for_the_smallest_grain() {
        // NOTES: about 1.2e-6 s for the smallest grains (1.5 mm, quartz 2650 kg/m^3) with six
        // contacts of 5e5 N/m.
        let m = 2650.0 * std::f64::consts::PI / 6.0 * 1.5e-3f64.powi(3);
        let mut c = CriticalStep::NONE;
        c.include(7, m, 1.0, 6.0 * 5e5, 0.0);
        assert!((c.critical - 1.25e-6).abs() < 0.05e-6, "{}", c.critical);
        assert_eq!((c.grain, c.kind()), (7, "translation"));
    }
}

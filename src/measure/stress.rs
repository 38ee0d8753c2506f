//! The stress carried by the grain contacts in a volume, and the coordination number there.
//!
//! **Stress.** PFC's measurement-sphere formula averages over the grains `p` whose centroids
//! lie in the volume, and each contact `c` of `p` (grains and walls),
//!
//! `sigma = -(1 - n) / sum_p V_p  sum_p sum_c sym((x_c - x_p) (x) F_c,p)`,
//!
//! with `F_c,p` the contact force on `p` (N) and `x_c` the contact point (m). Counting the
//! porosity by the same centroids, `(1 - n) / sum V_p` is `1 / V`, `V` the volume's size
//! (m^3): that is the convention here. The sign is soil mechanics': compression positive.
//! Only contact forces count (not the grains' weight, nor the fluid's drag and pressure), so
//! in a saturated deposit this is the effective stress.
//!
//! [`Legs::Clipped`], the default, refines the formula: each leg `x_p -> x_c` counts by the
//! fraction of it inside the volume, wherever its grain is (PFC's, [`Legs::Whole`], counts a
//! leg whole when its grain's centroid is inside and not at all otherwise). Then, for a slab
//! over the whole periodic section, `sigma_zz` is exactly the mean over the slab's heights of
//! the vertical contact force across each height per unit area, which at rest is the weight
//! (when saturated, the buoyant weight) of the grains above: the contacts across a height are
//! those between grains whose centroids lie on either side of it, and the legs of each make a
//! path from one centroid to the other. Whole legs add a term from the contacts cut by the
//! volume's faces, which does not vanish in a volume a few grains thick (the test beside this
//! module shows both).
//!
//! **Coordination number** (NOTES "Conventions"): grain-grain contacts with a non-zero normal
//! force, times two, over the grains in the volume. A contact counts once for each of its
//! grains inside, so that the number is each inside grain's contact count, averaged.

use super::volume::Volume;
use crate::dem::DemSystem;
use glam::DVec3;

/// A symmetric tensor's components `[xx, yy, zz, xy, xz, yz]`.
pub type Sym = [f64; 6];

/// How a contact's legs count in a volume (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legs {
    /// By the fraction of each leg inside the volume.
    #[default]
    Clipped,
    /// Whole when the leg's grain is inside (PFC's measurement sphere).
    Whole,
}

/// `w` times the symmetric part of the tensor product `r (x) f`, added to `acc`.
fn add_outer(acc: &mut Sym, r: DVec3, f: DVec3, w: f64) {
    acc[0] += w * r.x * f.x;
    acc[1] += w * r.y * f.y;
    acc[2] += w * r.z * f.z;
    acc[3] += w * 0.5 * (r.x * f.y + r.y * f.x);
    acc[4] += w * 0.5 * (r.x * f.z + r.z * f.x);
    acc[5] += w * 0.5 * (r.y * f.z + r.z * f.y);
}

/// Contact stress (Pa, compression positive) and coordination number in each of `volumes`,
/// whose grains are `inside[v][grain]`, from the contacts of `dem`'s last force evaluation.
/// A volume with no grain gives NaN coordination.
pub fn contact_stress(
    dem: &DemSystem,
    volumes: &[Volume],
    inside: &[Vec<bool>],
    legs: Legs,
) -> Vec<(Sym, f64)> {
    let domain = dem.config().domain;
    let x = &dem.state().position;
    let nv = volumes.len();
    let mut moment = vec![[0.0; 6]; nv];
    let mut touching = vec![0usize; nv];
    // The weight of the leg from grain `k` (offset `o` from the volume's centre) along `r`.
    let weight = |v: usize, k: usize, r: DVec3| match legs {
        Legs::Whole => {
            if inside[v][k] {
                1.0
            } else {
                0.0
            }
        }
        Legs::Clipped => {
            let o = volumes[v].offset(&domain, x[k]);
            volumes[v].segment_fraction(o, o + r)
        }
    };
    for c in dem.contacts() {
        for v in 0..nv {
            add_outer(&mut moment[v], c.branch, -c.force, weight(v, c.a, c.branch));
            add_outer(
                &mut moment[v],
                c.branch_b,
                c.force,
                weight(v, c.b, c.branch_b),
            );
            if c.normal_force != 0.0 {
                touching[v] += inside[v][c.a] as usize + inside[v][c.b] as usize;
            }
        }
    }
    for c in dem.wall_contacts() {
        for (v, m) in moment.iter_mut().enumerate() {
            add_outer(m, c.branch, c.force, weight(v, c.grain, c.branch));
        }
    }
    (0..nv)
        .map(|v| {
            let grains = inside[v].iter().filter(|&&b| b).count();
            let z = if grains > 0 {
                touching[v] as f64 / grains as f64
            } else {
                f64::NAN
            };
            let size = volumes[v].size(&domain);
            (moment[v].map(|m| -m / size), z)
        })
        .collect()
}

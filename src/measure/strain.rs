//! Strain from the grains' motion: the velocity gradient in a volume by least squares, and its
//! integral in time.
//!
//! In a volume, `v(x) = v0 + L (x - x0)` is fitted to the grains' centroid velocities:
//! `L = B C^-1` with `C = sum d d^T`, `B = sum (v - v_mean) d^T` and `d` the offsets from the
//! grains' mean position, which a rigid or affine motion reproduces exactly. A slab covers the
//! whole periodic section, where a mean lateral gradient cannot exist (the motion is periodic),
//! so only its column `L_iz = dv_i / dz` is fitted and the others are zero.
//!
//! The strain is the time integral of the rate of deformation `sym(L)` (trapezoidal between
//! records), small-strain, in soil mechanics' sign: contraction positive, so that a contracting
//! volume has positive volumetric strain and the shear modulus comes out positive against the
//! contact stress of [`super::stress`]. The engineering shear strain is `gamma_xz = 2 eps_xz`.

use super::stress::Sym;
use super::volume::Volume;
use crate::domain::Domain;
use glam::{DMat3, DVec3};

/// The velocity gradient `L_ij = dv_i / dx_j` (1/s), row-major, fitted to the grains
/// `members` of `positions` and `velocities` in `volume`; NaN when the grains do not span
/// the volume (fewer than four, or coplanar, in a sphere; fewer than two heights in a slab).
pub fn velocity_gradient(
    volume: &Volume,
    domain: &Domain,
    positions: &[DVec3],
    velocities: &[DVec3],
    members: &[usize],
) -> [f64; 9] {
    let nan = [f64::NAN; 9];
    let n = members.len() as f64;
    if members.is_empty() {
        return nan;
    }
    let d: Vec<DVec3> = members
        .iter()
        .map(|&k| volume.offset(domain, positions[k]))
        .collect();
    let dm = d.iter().copied().sum::<DVec3>() / n;
    let vm = members.iter().map(|&k| velocities[k]).sum::<DVec3>() / n;
    let (mut c, mut b) = (DMat3::ZERO, DMat3::ZERO);
    for (i, &k) in members.iter().enumerate() {
        let o = d[i] - dm;
        let w = velocities[k] - vm;
        // Columns j hold the j-th component of the offset.
        c += DMat3::from_cols(o * o.x, o * o.y, o * o.z);
        b += DMat3::from_cols(w * o.x, w * o.y, w * o.z);
    }
    let l = match volume {
        Volume::Slab { .. } => {
            let czz = c.z_axis.z;
            let thick = czz / n;
            if members.len() < 2 || thick.is_nan() || thick <= 0.0 {
                return nan;
            }
            DMat3::from_cols(DVec3::ZERO, DVec3::ZERO, b.z_axis / czz)
        }
        Volume::Sphere { .. } => {
            // Well conditioned only if the grains spread in all three directions.
            let scale = (c.x_axis.x + c.y_axis.y + c.z_axis.z).powi(3);
            let det = c.determinant().abs();
            if members.len() < 4 || det.is_nan() || det <= 1e-9 * scale {
                return nan;
            }
            b * c.inverse()
        }
    };
    // Row-major: L_ij = column j, component i.
    let m = l.to_cols_array_2d();
    [
        m[0][0], m[1][0], m[2][0], m[0][1], m[1][1], m[2][1], m[0][2], m[1][2], m[2][2],
    ]
}

/// The rate of deformation `sym(L)` (1/s) of a row-major gradient, as `[xx, yy, zz, xy, xz,
/// yz]`.
pub fn deformation_rate(l: &[f64; 9]) -> Sym {
    [
        l[0],
        l[4],
        l[8],
        0.5 * (l[1] + l[3]),
        0.5 * (l[2] + l[6]),
        0.5 * (l[5] + l[7]),
    ]
}

/// The strain at each of `times` (s) from the gradients there, from zero at `times[from]`
/// (zero before it too), contraction positive (module doc). A NaN gradient makes the strain
/// NaN from there on.
pub fn integrate(times: &[f64], gradients: &[[f64; 9]], from: usize) -> Vec<Sym> {
    let mut out = vec![[0.0; 6]; times.len()];
    for i in (from + 1)..times.len() {
        let (a, b) = (
            deformation_rate(&gradients[i - 1]),
            deformation_rate(&gradients[i]),
        );
        let dt = times[i] - times[i - 1];
        for k in 0..6 {
            out[i][k] = out[i - 1][k] - 0.5 * (a[k] + b[k]) * dt;
        }
    }
    out
}

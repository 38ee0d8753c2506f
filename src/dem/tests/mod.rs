//! Tests of the DEM engine against independent references (closed forms, finely integrated
//! ODEs, conservation laws). Slow full-length versions are `#[ignore]`d with the reason.

mod checkpoint;
mod collisions;
mod determinism;
mod external;
mod history;
mod incline;
mod resting;
mod restitution;
mod rocking;
mod rotation;
mod sphere_kernel;
mod walls;

use super::*;
use crate::domain::Domain;
use crate::geometry::Polyhedron;
use glam::DVec3;

/// A closed (non-periodic) cube of side `side` (m) centred on the origin.
pub(super) fn open_box(side: f64) -> Domain {
    Domain::new(
        DVec3::splat(-0.5 * side),
        DVec3::splat(0.5 * side),
        [false; 3],
    )
    .unwrap()
}

/// A block moved into its principal frame.
pub(super) fn principal(p: Polyhedron) -> Polyhedron {
    p.to_principal().unwrap().0
}

/// An elastic, frictionless law of stiffness `kn`.
pub(super) fn elastic(kn: f64) -> ContactLaw {
    ContactLaw {
        kn,
        normal_model: NormalModel::Depth,
        ks: kn,
        mu: 0.0,
        beta_n: 0.0,
        beta_s: 0.0,
        normal_damping: NormalDamping::MayPull,
        rolling: RollingModel::Off,
    }
}

/// A base shaken from `t = 0`, at full amplitude after a ramp of half a period (which leaves no
/// drift, `shaking` module doc): displacement amplitude `amplitude` (m, its direction the
/// shaking's) at `frequency` (Hz).
fn shaking_base(amplitude: DVec3, frequency: f64) -> crate::shaking::BaseMotion {
    let om = std::f64::consts::TAU * frequency;
    crate::shaking::BaseMotion {
        amplitude: amplitude.length() * om * om,
        frequency,
        direction: amplitude.normalize(),
        envelope: crate::shaking::Envelope {
            ramp_up_end: 0.5 / frequency,
            hold_end: 1.0,
            ramp_down_end: 1.0,
        },
        start: 0.0,
    }
}

/// Half sides (m) of the 2 x 2 x 1 mm quartz box that rests on its 2 x 2 mm face in the
/// incline, rocking and resting tests, and its density (kg/m^3).
pub(super) const BOX_HALF: DVec3 = DVec3::new(1e-3, 1e-3, 0.5e-3);
pub(super) const BOX_RHO: f64 = 2650.0;

/// The box's mass (kg).
pub(super) fn box_mass() -> f64 {
    BOX_RHO * 8.0 * BOX_HALF.x * BOX_HALF.y * BOX_HALF.z
}

/// Normal stiffness (N/m) of the box's face on a plane under a law of normal stiffness `kn`:
/// `kn`, or `k_v A = kn A / A_ref` under [`NormalModel::Volume`] (its face's area `A` is
/// `2^(2/3) A_ref`).
pub(super) fn box_face_stiffness(model: NormalModel, kn: f64) -> f64 {
    match model {
        NormalModel::Depth => kn,
        NormalModel::Volume => {
            let v = 8.0 * BOX_HALF.x * BOX_HALF.y * BOX_HALF.z;
            kn * 4.0 * BOX_HALF.x * BOX_HALF.y / NormalModel::reference_area(v)
        }
    }
}

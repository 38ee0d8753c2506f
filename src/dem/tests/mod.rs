//! Tests of the DEM engine against independent references (closed forms, finely integrated
//! ODEs, conservation laws). Slow full-length versions are `#[ignore]`d with the reason.

mod collisions;
mod determinism;
mod external;
mod history;
mod incline;
mod restitution;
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

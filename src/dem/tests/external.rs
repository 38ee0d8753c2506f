//! The external force slots the coupling fills: a force set with
//! `DemSystem::set_external_forces` and held over N steps gives exactly `F N dt` of impulse,
//! also when it changes between calls (the first half kick of each call already uses it).

use super::*;

#[test]
fn held_external_forces_pass_exactly_their_impulse() {
    let mut lib = ShapeLibrary::new();
    let s = lib.add_sphere(1e-3).unwrap();
    let grains = [GrainInit::at_rest(0, s, DVec3::ZERO, 2650.0)];
    let dt = 1e-6;
    let mut sys =
        DemSystem::new(DemConfig::new(open_box(0.1), dt), lib, &grains, Vec::new()).unwrap();
    let m = sys.state().mass[0];
    let forces = [
        DVec3::new(1e-4, -2e-4, 3e-4),
        DVec3::new(-5e-4, 1e-4, 0.0),
        DVec3::new(2e-4, 2e-4, -7e-4),
    ];
    let n = 7u64;
    let mut impulse = DVec3::ZERO;
    for f in forces {
        sys.set_external_forces([f]).unwrap();
        sys.steps(n);
        impulse += f * (n as f64 * dt);
    }
    let p = sys.state().velocity[0] * m;
    assert!(
        (p - impulse).length() <= 1e-12 * impulse.length(),
        "momentum {p} against impulse {impulse}"
    );
    // A wrong length or a non-finite force is refused by name.
    let e = sys
        .set_external_forces(std::iter::empty())
        .unwrap_err()
        .to_string();
    assert!(e.contains("0 external forces for 1 grains"), "{e}");
    let e = sys
        .set_external_forces([DVec3::new(f64::NAN, 0.0, 0.0)])
        .unwrap_err()
        .to_string();
    assert!(e.contains("external force"), "{e}");
}

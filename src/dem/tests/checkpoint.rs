//! A checkpoint restored into a fresh system continues bit for bit, across broad-phase
//! rebuilds and periodic wraps, and through its binary encoding; the old restart (grain state
//! and contact history only) does not, which is why the checkpoint holds more.

use super::determinism::mixed_bed;
use super::*;

fn bits(s: &GrainState) -> Vec<u64> {
    let v = |v: &[DVec3]| v.iter().flat_map(|x| x.to_array()).collect::<Vec<_>>();
    [
        v(&s.position),
        v(&s.velocity),
        v(&s.angular_velocity),
        v(&s.force),
        v(&s.torque),
    ]
    .concat()
    .into_iter()
    .chain(s.orientation.iter().flat_map(|q| q.to_array()))
    .map(f64::to_bits)
    .collect()
}

/// A system's grains and wall forces at the end of a run.
type End = (GrainState, Vec<DVec3>);

/// Runs `a` `before` steps, checkpoints it through postcard, runs it `after` more; restores the
/// checkpoint into `fresh` and runs that `after` steps. Returns both states, the wall forces
/// and the rebuilds during `after` of each.
fn continued(mut a: DemSystem, mut fresh: DemSystem, before: u64, after: u64) -> (End, End, u64) {
    a.steps(before);
    let bytes = postcard::to_allocvec(&a.checkpoint()).unwrap();
    let c: DemCheckpoint = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(c, a.checkpoint(), "the encoding loses nothing");
    let r0 = a.rebuilds();
    a.steps(after);
    fresh.restore(c).unwrap();
    fresh.steps(after);
    (
        (a.state().clone(), a.wall_forces().to_vec()),
        (fresh.state().clone(), fresh.wall_forces().to_vec()),
        a.rebuilds() - r0,
    )
}

#[test]
fn a_restored_checkpoint_continues_bit_for_bit_across_rebuilds() {
    // Blocks and spheres falling onto a shaken base, with friction and damping, streaming
    // along x at 6 m/s so that grains leave the periodic box and are wrapped at rebuilds.
    let mut start = mixed_bed();
    start
        .state_mut()
        .velocity
        .iter_mut()
        .for_each(|v| v.x += 6.0);
    let ((a, wa), (b, wb), rebuilds) = continued(start, mixed_bed(), 1500, 2500);
    eprintln!("checkpoint: {rebuilds} rebuilds after it");
    assert!(rebuilds >= 2, "the test must cross rebuilds: {rebuilds}");
    assert!(a.periods.iter().any(|p| p[0] != 0), "and periodic wraps");
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.periods, b.periods);
    assert_eq!(a.odometer, b.odometer);
    let w = |v: &[DVec3]| {
        v.iter()
            .flat_map(|x| x.to_array().map(f64::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(w(&wa), w(&wb));
}

#[test]
fn spheres_in_simd_rows_continue_bit_for_bit() {
    let start = || crate::dem::testing::sphere_box_start().unwrap();
    let ((a, _), (b, _), rebuilds) = continued(start(), start(), 3000, 1000);
    eprintln!("sphere checkpoint: {rebuilds} rebuilds after it");
    assert!(rebuilds >= 1, "the test must cross a rebuild: {rebuilds}");
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn the_grain_state_and_contact_history_alone_do_not_continue_bit_for_bit() {
    // The control: a restart from what a deposit file holds (the grains and their contact
    // history) re-evaluates the forces with the end-of-step velocities and rebuilds the pairs
    // at once.
    let mut a = mixed_bed();
    a.steps(1500);
    let mut b = DemSystem::from_state(
        *a.config(),
        a.library().clone(),
        a.state().clone(),
        a.walls().to_vec(),
    )
    .unwrap();
    b.restore_contacts(&a.saved_contacts()).unwrap();
    a.steps(200);
    b.steps(200);
    assert_ne!(bits(a.state()), bits(b.state()));
}

#[test]
fn a_checkpoint_of_other_grains_is_refused_and_changes_nothing() {
    let mut a = mixed_bed();
    a.steps(10);
    let mut c = a.checkpoint();
    let mut other = crate::dem::testing::sphere_box_start().unwrap();
    let before = bits(other.state());
    let e = other.restore(c.clone()).unwrap_err();
    assert!(
        e.to_string().contains("grains are not this system's"),
        "{e}"
    );
    assert_eq!(bits(other.state()), before);
    // Arrays that do not fit together (a damaged file) are refused too.
    c.csr.pop();
    let e = mixed_bed().restore(c).unwrap_err();
    assert!(e.to_string().contains("do not fit together"), "{e}");
}

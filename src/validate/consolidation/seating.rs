//! The load plate's seating on the dry skeleton and the dry reload that measures `M_oed`
//! (the procedure of [`super`]).

use crate::dem::{DemSystem, Servo, Wall, WallMotion};
use crate::measure::Gauge;
use crate::scenario::deposit::Deposit;
use crate::scenario::saturated::Saturation;
use crate::step::CouplingError;
use glam::DVec3;

/// The highest point of the grains (m): their highest vertices, not their bounding spheres.
fn grains_top(deposit: &Deposit) -> f64 {
    let st = &deposit.state;
    let shapes = deposit.library.shapes();
    (0..st.len())
        .map(|k| st.position[k].z + shapes[st.shape[k] as usize].reach(st.orientation[k], DVec3::Z))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The dry skeleton of `deposit` under the buoyant gravity `g (1 - rho_f / rho_s)` with a
/// plate at `z` (m) driven by `servo` (DEM walls: the base, then the plate).
fn dry(
    deposit: &Deposit,
    saturation: &Saturation,
    z: f64,
    servo: Servo,
) -> Result<DemSystem, CouplingError> {
    // Local damping (the re-settling's) brings each stage to its static state sooner; it
    // does not move that state.
    let plate = Wall::new(-DVec3::Z, DVec3::new(0.0, 0.0, z), WallMotion::Servo(servo))?;
    let gravity = saturation.buoyant_gravity(deposit);
    saturation.grains(
        deposit,
        deposit.domain,
        gravity,
        saturation.resettle_damping,
        &[plate],
    )
}

/// `deposit` with a load plate seated on it: DEM only, under the buoyant gravity, the plate
/// started 1 um above the highest vertex and driven to `stress` by `servo` for `time` (s),
/// then back to `servo`'s own stress for as long again (the skeleton's past maximum is
/// `stress`), and the grains brought to rest with their contact history kept. Returns the
/// deposit, the plate's height (m) and the grains' largest speed at the end (m/s), which
/// says whether the skeleton had come to rest.
pub(super) fn seat(
    deposit: &Deposit,
    saturation: &Saturation,
    servo: Servo,
    stress: f64,
    time: f64,
) -> Result<(Deposit, f64, f64), CouplingError> {
    let top = grains_top(deposit) + 1e-6;
    let mut dem = dry(deposit, saturation, top, Servo { stress, ..servo })?;
    let steps = (time / saturation.dt_dem).round() as u64;
    dem.steps(steps);
    dem.walls_mut()[1].motion = WallMotion::Servo(servo);
    dem.steps(steps);
    let speed = dem
        .state()
        .velocity
        .iter()
        .map(|v| v.length())
        .fold(0.0, f64::max);
    let state = crate::scenario::saturated::at_rest(&dem);
    let z = dem.walls()[1].point.z;
    Ok((
        Deposit {
            state,
            contacts: dem.saved_contacts(),
            ..deposit.clone()
        },
        z,
        speed,
    ))
}

/// What the dry reload measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Reload {
    /// The plate's settlement (m) one ramp after the ramp, at half the hold and at its end.
    pub(super) early: f64,
    pub(super) mid: f64,
    pub(super) end: f64,
    /// The interior's strain one ramp after the ramp and at the end of the hold: the
    /// [`Gauge`]'s shortening over its length.
    pub(super) early_strain: f64,
    pub(super) strain: f64,
}

/// The interior gauge ([`Gauge`]): the grains centred at 20-35 % and at 65-80 % of the
/// plate's height `plate_z` (m) when marked. A strain measured inside the layer, free of the
/// plate's bedding (its own few contacts and the rough top).
pub(super) fn interior_gauge(dem: &DemSystem, plate_z: f64) -> Gauge {
    Gauge::mark(
        dem,
        (0.2 * plate_z, 0.35 * plate_z),
        (0.65 * plate_z, 0.8 * plate_z),
    )
}

/// The dry skeleton's drained reload, which gives `M_oed`: the seated `deposit`, plate at
/// `plate_z` (m) under `servo`'s stress, loaded to `to` (Pa) over `ramp` (s) and held for
/// `hold` (s), DEM only under the buoyant gravity.
pub(super) fn dry_reload(
    deposit: &Deposit,
    saturation: &Saturation,
    servo: Servo,
    plate_z: f64,
    to: f64,
    (ramp, hold): (f64, f64),
) -> Result<Reload, CouplingError> {
    let mut dem = dry(deposit, saturation, plate_z, servo)?;
    let gauge = interior_gauge(&dem, plate_z);
    let length = gauge.length(&dem);
    let dt = saturation.dt_dem;
    let ramp_steps = (ramp / dt).round().max(1.0) as u64;
    for k in 0..ramp_steps {
        let f = (k + 1) as f64 / ramp_steps as f64;
        let stress = servo.stress + (to - servo.stress) * f;
        dem.walls_mut()[1].motion = WallMotion::Servo(Servo { stress, ..servo });
        dem.steps(1);
    }
    dem.steps(ramp_steps);
    let early = plate_z - dem.walls()[1].point.z;
    let early_strain = (length - gauge.length(&dem)) / length;
    let half = (0.5 * hold / dt).round() as u64;
    dem.steps(half.saturating_sub(ramp_steps));
    let mid = plate_z - dem.walls()[1].point.z;
    dem.steps(half);
    let strain = (length - gauge.length(&dem)) / length;
    Ok(Reload {
        early,
        early_strain,
        mid,
        end: plate_z - dem.walls()[1].point.z,
        strain,
    })
}

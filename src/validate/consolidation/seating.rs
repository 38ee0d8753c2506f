//! The load plate's seating on the dry skeleton and the dry reload that measures `M_oed`
//! (the procedure of [`super`]).

use crate::dem::{DemSystem, Servo, Wall, WallMotion};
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
    /// The interior's strain at the end of the hold: the shortening of the gauge between
    /// the mean heights of the grains centred at 20-35 % and at 65-80 % of the plate's height,
    /// over its length.
    pub(super) strain: f64,
}

/// The indices of the grains whose initial centroids `z0` lie in `lo..hi` (m).
fn gauge_mark(z0: &[f64], lo: f64, hi: f64) -> Vec<usize> {
    (0..z0.len())
        .filter(|&k| z0[k] >= lo && z0[k] < hi)
        .collect()
}

/// The mean height (m) of `grains`.
fn mean_height(dem: &DemSystem, grains: &[usize]) -> f64 {
    let p = &dem.state().position;
    grains.iter().map(|&k| p[k].z).sum::<f64>() / grains.len().max(1) as f64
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
    let z0: Vec<f64> = dem.state().position.iter().map(|p| p.z).collect();
    let lower = gauge_mark(&z0, 0.2 * plate_z, 0.35 * plate_z);
    let upper = gauge_mark(&z0, 0.65 * plate_z, 0.8 * plate_z);
    let gauge = mean_height(&dem, &upper) - mean_height(&dem, &lower);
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
    let half = (0.5 * hold / dt).round() as u64;
    dem.steps(half.saturating_sub(ramp_steps));
    let mid = plate_z - dem.walls()[1].point.z;
    dem.steps(half);
    let strain = (gauge - (mean_height(&dem, &upper) - mean_height(&dem, &lower))) / gauge;
    Ok(Reload {
        early,
        mid,
        end: plate_z - dem.walls()[1].point.z,
        strain,
    })
}

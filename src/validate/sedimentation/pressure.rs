//! The Fig. 3 measurement of the sedimentation case (paper Section 3.1, NOTES): the excess
//! pressure (Pa) of a two-way run with free grains over a reference run with the grains held,
//! at the base row and a row near the surface, normalised by the grains' buoyant weight over
//! the section (so 1 at the base and 0 at the top when the column carries the grains). The
//! excess is taken over the hydrostatic pressure at each particle's present height, and the
//! means over whole periods of the column's slowest acoustic mode, which the release of the
//! grains sets ringing ([`fig3`]).

use super::{SedimentationRun, damped_start, imbalance, speeds};
use crate::measure::set_excess;
use crate::scenario::sedimentation::Sedimentation;
use crate::sph::FluidState;
use crate::step::{CouplingError, GrainMotion};

/// The Fig. 3 measurement of a two-way case.
#[derive(Debug, Clone, PartialEq)]
pub struct Fig3 {
    /// Window means of the normalised excess pressure at the base row and the top row.
    pub base: f64,
    pub top: f64,
    /// Standard deviations of the normalised base and top values over the window (mostly the
    /// column's acoustic ringing, see [`fig3`]).
    pub base_noise: f64,
    pub top_noise: f64,
    /// Standard deviations over the window of their means over one acoustic period: what is
    /// left when the ringing is averaged out.
    pub base_period_spread: f64,
    pub top_period_spread: f64,
    /// The averaging window (s after the release): a whole number of acoustic periods.
    pub window: (f64, f64),
    /// The column's slowest acoustic period `4 depth / c_s` (s).
    pub period: f64,
    /// The buoyant weight over the section (Pa).
    pub signal: f64,
    /// Largest relative momentum imbalance of the exchange.
    pub max_imbalance: f64,
    /// Each grain's mean settling speed over the window (m/s).
    pub speeds: Vec<f64>,
    /// (t, v per grain, normalised base, normalised top, and both averaged over the last
    /// acoustic period).
    pub series: Vec<Vec<f64>>,
}

/// Fig. 3 as NOTES defines it: a two-way run of `case` with free grains and a reference run
/// with the grains held, both from the same fluid relaxed with the grains held; at each step
/// the row means of the excess pressure (pressure minus the hydrostatic pressure at each
/// particle's present height) of the free run minus those of the held run, normalised by the
/// grains' buoyant weight over the section, at the base row and at the row one and a half
/// spacings below the surface.
///
/// Releasing the grains loads the column with their drag at once, a step load, so the column
/// rings in its slowest acoustic mode ([`Sedimentation::acoustic_period`], 4.8 ms) about the
/// new equilibrium: measured, the base value swings between about 0.1 and 1.9 for 0.1 s
/// (its amplitude falls only from 1.1 to 0.6 of the signal in 0.3 s). Sampled at a few
/// milliseconds this ringing aliases
/// into a slow swing (every 5 ms: a rise to 1.9 at 0.06 s, a beat of 0.13 s). So the window
/// is a whole number of periods ending at the end of the run, as long as fits in the last
/// `1 - window_from` of it, and the series carry the means over the last period too.
pub fn fig3(case: &Sedimentation, plan: &SedimentationRun) -> Result<Fig3, CouplingError> {
    let ng = case.grains.len();
    let mut start = case.build(GrainMotion::Held)?;
    let fluid_two = damped_start(&mut start, plan.start)?;
    let mut free = case.build_with_fluid(GrainMotion::Free, Some(fluid_two.clone()))?;
    let mut held = case.build_with_fluid(GrainMotion::Held, Some(fluid_two))?;
    let (base_row, top_row) = rows(case, free.fluid());
    let sets = [base_row, top_row];
    let signal = case.buoyant_weight_pressure();
    let t0 = free.time();
    let period_steps = ((case.acoustic_period() / free.dt()).round() as usize).max(1);
    let mut series: Vec<Vec<f64>> = Vec::new();
    let mut max_imbalance: f64 = 0.0;
    let (mut base_sum, mut top_sum) = (0.0, 0.0);
    while free.time() - t0 < plan.two_way - 0.5 * free.dt() {
        free.step()?;
        held.step()?;
        max_imbalance = max_imbalance.max(imbalance(&free));
        let t = free.time() - t0;
        // The hydrostatic part is taken at each particle's present height below the initial
        // free surface: fluid dragged along by a grain moves particles by micrometres, and
        // `rho g` times that exceeds the grains' whole signal.
        let (e_free, e_held) = (
            set_excess(&free, &sets, case.depth),
            set_excess(&held, &sets, case.depth),
        );
        let base = (e_free[0] - e_held[0]) / signal;
        let top = (e_free[1] - e_held[1]) / signal;
        // Running sums over the last period (the first period: over the steps so far).
        base_sum += base;
        top_sum += top;
        if let Some(old) = series.len().checked_sub(period_steps).map(|k| &series[k]) {
            base_sum -= old[ng + 1];
            top_sum -= old[ng + 2];
        }
        let count = (series.len() + 1).min(period_steps) as f64;
        let mut row = vec![t];
        row.extend(speeds(&free));
        row.extend([base, top, base_sum / count, top_sum / count]);
        series.push(row);
    }
    let available = ((1.0 - plan.window_from) * series.len() as f64).floor() as usize;
    let periods = available / period_steps;
    let len = if periods > 0 {
        periods * period_steps
    } else {
        available.max(1)
    };
    let window = &series[series.len().saturating_sub(len)..];
    let count = window.len().max(1) as f64;
    let mean = |col: usize| window.iter().map(|r| r[col]).sum::<f64>() / count;
    let spread = |col: usize, m: f64| {
        (window.iter().map(|r| (r[col] - m).powi(2)).sum::<f64>() / count).sqrt()
    };
    let base = mean(ng + 1);
    let top = mean(ng + 2);
    Ok(Fig3 {
        base,
        top,
        base_noise: spread(ng + 1, base),
        top_noise: spread(ng + 2, top),
        base_period_spread: spread(ng + 3, base),
        top_period_spread: spread(ng + 4, top),
        window: (window[0][0], window[window.len() - 1][0]),
        period: case.acoustic_period(),
        signal,
        max_imbalance,
        speeds: (0..ng).map(|k| mean(1 + k)).collect(),
        series,
    })
}

/// Indices of the bottom fluid row and of the row one and a half spacings below the surface.
fn rows(case: &Sedimentation, fluid: &FluidState) -> (Vec<usize>, Vec<usize>) {
    let near = |z: f64| {
        (0..fluid.len())
            .filter(|&i| (fluid.position[i].z - z).abs() < 0.25 * case.dp)
            .collect::<Vec<_>>()
    };
    (near(0.5 * case.dp), near(case.depth - 1.5 * case.dp))
}

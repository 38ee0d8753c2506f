//! Terzaghi's one-dimensional consolidation (NOTES "Drainage and consolidation"): a layer of
//! height `H` drained at its top, impermeable at its base, under a sudden surcharge that
//! raises its pore pressure by `u0` at once. With `z` the height above the base and the time
//! factor `T_v = c_v t / H^2`:
//!
//! `u(z, t) = sum_m (2 u0 / M_m) sin(M_m (H - z) / H) exp(-M_m^2 T_v)`, `M_m = (2m + 1) pi / 2`,
//!
//! and the degree of settlement `U(T_v) = 1 - sum_m (2 / M_m^2) exp(-M_m^2 T_v)`. The series
//! is summed until its terms fall below 1e-16 of the first (at `T_v = 0` the pressure series
//! converges slowly: it is summed to a fixed 20,000 terms there).

use std::f64::consts::PI;

/// Terms of the series summed at most.
const TERMS: usize = 20_000;

/// `u / u0` at relative height `zeta = z / H` (0 at the base, 1 at the drained top) and time
/// factor `tv`.
pub fn pressure_ratio(zeta: f64, tv: f64) -> f64 {
    let mut sum = 0.0;
    for m in 0..TERMS {
        let big_m = (2 * m + 1) as f64 * PI / 2.0;
        let decay = (-big_m * big_m * tv).exp();
        sum += 2.0 / big_m * (big_m * (1.0 - zeta)).sin() * decay;
        if tv > 0.0 && decay < 1e-16 {
            break;
        }
    }
    sum
}

/// The degree of settlement `U(T_v)` (0 at the start, 1 when drained).
pub fn degree(tv: f64) -> f64 {
    let mut sum = 0.0;
    for m in 0..TERMS {
        let big_m = (2 * m + 1) as f64 * PI / 2.0;
        let term = 2.0 / (big_m * big_m) * (-big_m * big_m * tv).exp();
        sum += term;
        if term < 1e-18 {
            break;
        }
    }
    1.0 - sum
}

/// The mean of `u / u0` over the relative heights `a ..= b` (`0 <= a < b <= 1`) at time
/// factor `tv`: `sum_m (2 / M_m) (cos(M_m (1 - b)) - cos(M_m (1 - a))) / (M_m (b - a))
/// exp(-M_m^2 T_v)`. One minus it is the degree of consolidation of that part of the layer,
/// which a gauge between heights `a H` and `b H` measures as its shortening over its final
/// shortening (the skeleton's strain follows the effective stress, `q - u`).
pub fn mean_pressure_ratio(a: f64, b: f64, tv: f64) -> f64 {
    let mut sum = 0.0;
    for m in 0..TERMS {
        let big_m = (2 * m + 1) as f64 * PI / 2.0;
        let decay = (-big_m * big_m * tv).exp();
        let band = ((big_m * (1.0 - b)).cos() - (big_m * (1.0 - a)).cos()) / (big_m * (b - a));
        sum += 2.0 / big_m * band * decay;
        if tv > 0.0 && decay < 1e-16 {
            break;
        }
    }
    sum
}

/// The time factor at which the decreasing function `f(T_v)` reaches `target`, by bisection
/// on `[0, 10]` (both functions here fall monotonically in `T_v`).
fn time_factor_where(f: impl Fn(f64) -> f64, target: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 10.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The time factor at which the base pore pressure has fallen to `fraction` of `u0`.
pub fn base_time_factor(fraction: f64) -> f64 {
    time_factor_where(|tv| pressure_ratio(0.0, tv), fraction)
}

/// The time factor at which the pressure at relative height `zeta` has fallen to `fraction`.
pub fn time_factor_at(zeta: f64, fraction: f64) -> f64 {
    time_factor_where(|tv| pressure_ratio(zeta, tv), fraction)
}

/// The time factor at which the part of the layer between relative heights `a` and `b` has
/// consolidated to degree `u` (in (0, 1)).
pub fn gauge_time_factor(a: f64, b: f64, u: f64) -> f64 {
    time_factor_where(|tv| mean_pressure_ratio(a, b, tv), 1.0 - u)
}

/// The time factor at which the degree of settlement reaches `degree` (in (0, 1)).
pub fn settlement_time_factor(u: f64) -> f64 {
    time_factor_where(|tv| 1.0 - degree(tv), 1.0 - u)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_series_meets_its_boundary_conditions_and_the_textbook_values() {
        // Drained top: zero pressure; at the start the whole layer at u0 (a Fourier series of
        // a constant, whose partial sums oscillate: mid-height is a fair point).
        assert!(pressure_ratio(1.0, 0.1).abs() < 1e-14);
        assert!((pressure_ratio(0.5, 0.0) - 1.0).abs() < 1e-3);
        // Impermeable base: zero gradient, by a centred difference.
        let d = 1e-6;
        let slope = (pressure_ratio(d, 0.3) - pressure_ratio(-d, 0.3)) / (2.0 * d);
        assert!(slope.abs() < 1e-8, "{slope}");
        // The degree of settlement against the tabulated T_50 = 0.197 and T_90 = 0.848, and
        // its early form U = sqrt(4 T_v / pi).
        assert!((settlement_time_factor(0.5) - 0.1967).abs() < 1e-3);
        assert!((settlement_time_factor(0.9) - 0.8481).abs() < 1e-3);
        let tv = 0.01;
        assert!((degree(tv) - (4.0 * tv / PI).sqrt()).abs() < 1e-6);
        // The settlement is the integral of the dissipated pressure: U = 1 - mean(u) / u0,
        // by the midpoint rule over the layer.
        let n = 2000;
        let mean: f64 = (0..n)
            .map(|k| pressure_ratio((k as f64 + 0.5) / n as f64, 0.2))
            .sum::<f64>()
            / n as f64;
        assert!((degree(0.2) - (1.0 - mean)).abs() < 1e-6);
    }

    #[test]
    fn a_gauge_consolidates_as_the_mean_of_its_part_of_the_layer() {
        // The whole layer is the degree of settlement.
        for tv in [0.01, 0.2, 1.0] {
            assert!((1.0 - mean_pressure_ratio(0.0, 1.0, tv) - degree(tv)).abs() < 1e-9);
        }
        // A part of it, against the midpoint rule over the pressure series.
        let (a, b, n) = (0.27, 0.73, 2000);
        for tv in [0.05, 0.3] {
            let mean: f64 = (0..n)
                .map(|k| pressure_ratio(a + (b - a) * (k as f64 + 0.5) / n as f64, tv))
                .sum::<f64>()
                / n as f64;
            assert!((mean_pressure_ratio(a, b, tv) - mean).abs() < 1e-6, "{tv}");
        }
        // The deeper part consolidates later than the layer as a whole.
        assert!(gauge_time_factor(a, b, 0.9) > settlement_time_factor(0.9));
        assert!((1.0 - mean_pressure_ratio(a, b, gauge_time_factor(a, b, 0.5)) - 0.5).abs() < 1e-9);
    }
}

//! The small-strain shear modulus and damping ratio from a volume's shear stress-strain loops
//! (paper Section 4.2; NOTES "Small-strain modulus").
//!
//! Over a window of whole loading periods, the shear stress `tau_xz(t)` (Pa, compression
//! positive, [`super::stress`]) and the engineering shear strain `gamma_xz(t)`
//! ([`super::strain`]) each have their straight-line trend in time taken off: the static
//! shear stress of a slope, and any slow creep of the strain. What is left is fitted by least
//! squares, `tau' = G gamma' + eta d(gamma')/dt`. Over whole periods of a sine the
//! strain and its rate are orthogonal, so `G` is the loops' in-phase slope, exactly, however
//! wide the loops are. `eta` gives the damping ratio `xi = eta omega / (2 G)`, which equals the
//! loop's area over `4 pi` times its peak elastic energy for an elliptic loop. The strain
//! amplitude, the strain `G` was measured at, is that of the sine at the loading frequency
//! fitted to the strain together with its trend. `r2` is the fraction of the stress's variance the fit explains: below about
//! 0.5 the loops are mostly contact noise.

/// A fitted loop (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopFit {
    /// Shear modulus `G` (Pa).
    pub modulus: f64,
    /// Damping ratio `xi = eta omega / (2 G)`.
    pub damping: f64,
    /// Strain amplitude: the loading frequency's sine in the strain.
    pub strain_amplitude: f64,
    /// Fraction of the detrended stress's variance explained by the fit.
    pub r2: f64,
    /// Samples in the window.
    pub samples: usize,
}

/// Fits the loops of `tau` (Pa) against `gamma` sampled at `times` (s), using the samples
/// with `window.0 <= t <= window.1`, at the loading frequency `frequency` (Hz, model). None
/// when fewer than 8 finite samples fall in the window or the strain does not vary.
pub fn fit_loops(
    times: &[f64],
    tau: &[f64],
    gamma: &[f64],
    window: (f64, f64),
    frequency: f64,
) -> Option<LoopFit> {
    let idx: Vec<usize> = (0..times.len())
        .filter(|&i| {
            (window.0..=window.1).contains(&times[i]) && tau[i].is_finite() && gamma[i].is_finite()
        })
        .collect();
    if idx.len() < 8 {
        return None;
    }
    let t: Vec<f64> = idx.iter().map(|&i| times[i]).collect();
    let s = detrend(&t, &idx.iter().map(|&i| tau[i]).collect::<Vec<_>>());
    let e = detrend(&t, &idx.iter().map(|&i| gamma[i]).collect::<Vec<_>>());
    let rate = central_rate(&t, &e);
    // Normal equations of tau' = G gamma' + eta rate.
    let (see, ser, srr) = (dot(&e, &e), dot(&e, &rate), dot(&rate, &rate));
    let (sse, ssr) = (dot(&s, &e), dot(&s, &rate));
    let det = see * srr - ser * ser;
    // A strain that does not vary beyond round-off of its own size has no loops.
    let scale = idx.iter().map(|&i| gamma[i].abs()).fold(0.0, f64::max);
    if see <= (1e-9 * scale).powi(2) * e.len() as f64 || det <= 0.0 {
        return None;
    }
    let g = (sse * srr - ssr * ser) / det;
    let eta = (ssr * see - sse * ser) / det;
    let sss = dot(&s, &s);
    let residual: f64 = (0..s.len())
        .map(|k| (s[k] - g * e[k] - eta * rate[k]).powi(2))
        .sum();
    Some(LoopFit {
        modulus: g,
        damping: eta * std::f64::consts::TAU * frequency / (2.0 * g),
        strain_amplitude: harmonic_amplitude(
            &t,
            &idx.iter().map(|&i| gamma[i]).collect::<Vec<_>>(),
            frequency,
        ),
        r2: if sss > 0.0 { 1.0 - residual / sss } else { 0.0 },
        samples: s.len(),
    })
}

/// The amplitude `|(a, b)|` of `y = c0 + c1 t + a sin(w t) + b cos(w t)` fitted by least
/// squares at `w = 2 pi frequency`: a straight-line trend taken off first would take part of
/// the sine with it (over whole periods a sine is not orthogonal to `t`).
pub fn harmonic_amplitude(t: &[f64], y: &[f64], frequency: f64) -> f64 {
    use glam::{DMat4, DVec4};
    let w = std::f64::consts::TAU * frequency;
    let tm = t.iter().sum::<f64>() / t.len() as f64;
    let (mut a, mut b) = (DMat4::ZERO, DVec4::ZERO);
    for (&ti, &yi) in t.iter().zip(y) {
        let x = DVec4::new(1.0, ti - tm, (w * ti).sin(), (w * ti).cos());
        a += DMat4::from_cols(x * x.x, x * x.y, x * x.z, x * x.w);
        b += x * yi;
    }
    let c = a.inverse() * b;
    c.z.hypot(c.w)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `y` less its least-squares straight line in `t`.
fn detrend(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len() as f64;
    let (tm, ym) = (t.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let stt: f64 = t.iter().map(|x| (x - tm).powi(2)).sum();
    let sty: f64 = t.iter().zip(y).map(|(x, v)| (x - tm) * (v - ym)).sum();
    let slope = if stt > 0.0 { sty / stt } else { 0.0 };
    t.iter()
        .zip(y)
        .map(|(x, v)| v - ym - slope * (x - tm))
        .collect()
}

/// The time derivative of `y` by central differences (one-sided at the ends).
fn central_rate(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len();
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            (y[b] - y[a]) / (t[b] - t[a])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// A Kelvin-Voigt loop, `tau = G gamma + eta gamma_dot`, on a static stress and a creeping
    /// strain, sampled 60 times a period over three periods.
    fn loops(g: f64, xi: f64, f: f64, noise: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let w = TAU * f;
        let eta = 2.0 * xi * g / w;
        let (amp, creep, static_tau) = (3e-5, 2e-4, 850.0);
        let n = 180;
        let mut state = 12345u64;
        let mut rand = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let t: Vec<f64> = (0..=n).map(|k| k as f64 / (60.0 * f)).collect();
        let gamma: Vec<f64> = t.iter().map(|&t| amp * (w * t).sin() + creep * t).collect();
        let tau = t
            .iter()
            .map(|&t| {
                static_tau
                    + g * amp * (w * t).sin()
                    + eta * amp * w * (w * t).cos()
                    + g * creep * t
                    + noise * g * amp * rand()
            })
            .collect();
        (t, tau, gamma)
    }

    #[test]
    fn a_viscoelastic_loop_gives_its_modulus_damping_and_strain_amplitude() {
        let (g, xi, f) = (20e6, 0.05, 90.0);
        let (t, tau, gamma) = loops(g, xi, f, 0.0);
        let fit = fit_loops(&t, &tau, &gamma, (0.0, 3.0 / f), f).unwrap();
        // Central differences of a sine 60 samples a period: the rate is sin(w dt)/(w dt) of
        // the true one, 1 - 1.8e-3, which only eta sees.
        assert!((fit.modulus - g).abs() < 1e-3 * g, "{fit:?}");
        assert!((fit.damping - xi).abs() < 3e-3 * xi, "{fit:?}");
        assert!((fit.strain_amplitude - 3e-5).abs() < 1e-9 * 3e-5, "{fit:?}");
        // The one-sided rates at the window's ends leave the only residual.
        assert!(fit.r2 > 0.9999, "{fit:?}");
        assert_eq!(fit.samples, 181);
    }

    #[test]
    fn contact_noise_lowers_r2_but_not_the_modulus() {
        let (g, f) = (20e6, 90.0);
        let (t, tau, gamma) = loops(g, 0.0, f, 1.0);
        let fit = fit_loops(&t, &tau, &gamma, (0.0, 3.0 / f), f).unwrap();
        // Uniform noise of the stress amplitude's width: its variance 1/12 against 1/2.
        assert!((fit.modulus - g).abs() < 0.1 * g, "{fit:?}");
        assert!(fit.r2 > 0.7 && fit.r2 < 0.95, "{fit:?}");
    }

    #[test]
    fn a_window_without_samples_or_strain_gives_none() {
        let (t, tau, gamma) = loops(20e6, 0.0, 90.0, 0.0);
        assert_eq!(fit_loops(&t, &tau, &gamma, (1.0, 2.0), 90.0), None);
        let flat = vec![1e-4; t.len()];
        assert_eq!(fit_loops(&t, &tau, &flat, (0.0, 1.0), 90.0), None);
    }
}

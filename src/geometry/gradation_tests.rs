//! Tests of [`Gradation`]: closed forms against sampling, with tolerances from the sample size.
//!
//! Statistical checks use `Z` standard errors: a correct sampler fails one with probability
//! below 1e-6, and the seeds are fixed, so the tests are deterministic.

use super::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const MM: f64 = 1e-3;
/// Standard errors allowed (one-sided tail probability of a normal variate beyond 5: 2.9e-7).
const Z: f64 = 5.0;
const N: usize = 200_000;

/// Upper `Z`-sigma quantile of chi-square with `k` degrees of freedom (Wilson-Hilferty).
fn chi2_critical(k: f64) -> f64 {
    let h = 2.0 / (9.0 * k);
    k * (1.0 - h + Z * h.sqrt()).powi(3)
}

fn paper() -> Gradation {
    Gradation::uniform(1.5 * MM, 2.5 * MM).unwrap()
}

#[test]
fn uniform_mean_grain_volume_is_the_closed_form() {
    // E[d^3] = (b^4 - a^4) / (4 (b - a)) = (39.0625 - 5.0625) / 4 = 8.5 mm^3.
    let expect = std::f64::consts::PI / 6.0 * 8.5 * MM.powi(3);
    let v = paper().mean_grain_volume();
    assert!((v - expect).abs() < 1e-12 * expect, "{v:e} vs {expect:e}");
    // NOTES.md: "about 4.45 mm^3".
    assert!((v / MM.powi(3) - 4.45).abs() < 0.005);
    assert!((paper().mean_diameter() - 2.0 * MM).abs() < 1e-15);
    let one = Gradation::uniform(2.0 * MM, 2.0 * MM).unwrap();
    assert!(
        (one.mean_grain_volume() - std::f64::consts::PI / 6.0 * 8.0 * MM.powi(3)).abs() < 1e-24
    );
}

#[test]
fn uniform_sampling_matches_mean_and_histogram() {
    let g = paper();
    let (a, b) = (1.5 * MM, 2.5 * MM);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let d: Vec<f64> = (0..N).map(|_| g.sample(&mut rng)).collect();
    assert!(d.iter().all(|&x| (a..=b).contains(&x)));
    // Mean of d^3 against the closed form; sigma from the closed-form E[d^6].
    let m3 = g.mean_grain_volume() * 6.0 / std::f64::consts::PI;
    let m6 = (b.powi(7) - a.powi(7)) / (7.0 * (b - a));
    let sigma = (m6 - m3 * m3).sqrt() / (N as f64).sqrt();
    let mean3 = d.iter().map(|x| x.powi(3)).sum::<f64>() / N as f64;
    assert!(
        (mean3 - m3).abs() < Z * sigma,
        "E[d^3] {mean3:e} vs {m3:e} (sigma {sigma:e})"
    );
    // Histogram: 20 equal bins, each expecting N/20 grains.
    let bins = 20;
    let mut count = vec![0usize; bins];
    for x in &d {
        count[(((x - a) / (b - a) * bins as f64) as usize).min(bins - 1)] += 1;
    }
    let e = N as f64 / bins as f64;
    let chi2: f64 = count.iter().map(|&c| (c as f64 - e).powi(2) / e).sum();
    let crit = chi2_critical((bins - 1) as f64);
    assert!(chi2 < crit, "chi-square {chi2} over {crit} for {count:?}");
    // The mass curve of a uniform-by-number gradation: (d^4 - a^4) / (b^4 - a^4).
    let mid = 2.0 * MM;
    let frac = (mid.powi(4) - a.powi(4)) / (b.powi(4) - a.powi(4));
    assert!((g.mass_passing(mid) - frac).abs() < 1e-15);
}

/// A sand-like curve, deliberately unsorted, with a flat (empty) segment from 4 to 5 mm.
fn curve() -> Vec<(f64, f64)> {
    vec![
        (2.0 * MM, 60.0),
        (0.5 * MM, 0.0),
        (1.0 * MM, 10.0),
        (4.0 * MM, 95.0),
        (5.0 * MM, 95.0),
        (8.0 * MM, 100.0),
    ]
}

#[test]
fn sieve_closed_form_moments_match_numerical_integration() {
    let g = Gradation::sieve(&curve()).unwrap();
    // Independent reference: the number density is the mass density over d^3, with the mass
    // density the derivative of the (log-linear) percent passing; integrate on a fine grid.
    let mut pts = curve();
    pts.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (mut n0, mut n1, mut n3) = (0.0, 0.0, 0.0);
    for w in pts.windows(2) {
        let ((a, pa), (b, pb)) = (w[0], w[1]);
        let steps = 100_000;
        let h = (b - a) / steps as f64;
        for k in 0..steps {
            let d = a + (k as f64 + 0.5) * h;
            let mass_density = (pb - pa) / 100.0 / (d * (b / a).ln());
            let number = mass_density / d.powi(3) * h;
            n0 += number;
            n1 += number * d;
            n3 += number * d.powi(3);
        }
    }
    let (mean1, mean3) = (n1 / n0, n3 / n0);
    assert!((g.mean_diameter() - mean1).abs() < 1e-8 * mean1);
    let v = std::f64::consts::PI / 6.0 * mean3;
    assert!((g.mean_grain_volume() - v).abs() < 1e-8 * v);
    assert_eq!(g.d_min(), 0.5 * MM);
    assert_eq!(g.d_max(), 8.0 * MM);
}

#[test]
fn sieve_samples_reproduce_the_mass_curve() {
    let g = Gradation::sieve(&curve()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let d: Vec<f64> = (0..N).map(|_| g.sample(&mut rng)).collect();
    assert!(d.iter().all(|&x| (0.5 * MM..=8.0 * MM).contains(&x)));
    // Nothing falls inside the empty segment.
    assert!(!d.iter().any(|&x| x > 4.0 * MM && x < 5.0 * MM));
    let total: f64 = d.iter().map(|x| x.powi(3)).sum();
    let mean_y = total / N as f64;
    // The sieve points, and between them (geometric midpoints: half the segment's mass).
    let mut sizes: Vec<f64> = vec![1.0, 2.0, 4.0, 5.0];
    sizes.extend([
        (0.5f64 * 1.0).sqrt(),
        (1.0f64 * 2.0).sqrt(),
        8f64.sqrt(),
        40f64.sqrt(),
    ]);
    for s in sizes.into_iter().map(|s| s * MM) {
        let curve_value = g.mass_passing(s);
        // Ratio estimator R = sum X / sum Y, X = d^3 [d <= s], Y = d^3; its standard error by
        // the delta method is sqrt(Var(X - R Y) / N) / E[Y], estimated from the sample.
        let passing: f64 = d.iter().filter(|&&x| x <= s).map(|x| x.powi(3)).sum();
        let r = passing / total;
        let var = d
            .iter()
            .map(|&x| {
                let y = x.powi(3);
                let xx = if x <= s { y } else { 0.0 };
                (xx - r * y).powi(2)
            })
            .sum::<f64>()
            / (N - 1) as f64;
        let se = (var / N as f64).sqrt() / mean_y;
        assert!(
            (r - curve_value).abs() < Z * se,
            "at {s:e} m: sampled {r} vs curve {curve_value} (se {se:e})"
        );
    }
    // The curve through its own points.
    for (dd, p) in curve() {
        assert!((g.mass_passing(dd) - p / 100.0).abs() < 1e-15);
    }
    assert!((g.mass_passing(2f64.sqrt() * MM) - 0.35).abs() < 1e-15);
    // By number the mean of d^3 is the closed form.
    let m3 = g.mean_grain_volume() * 6.0 / std::f64::consts::PI;
    let sd = (d.iter().map(|x| (x.powi(3) - mean_y).powi(2)).sum::<f64>() / (N - 1) as f64).sqrt();
    assert!((mean_y - m3).abs() < Z * sd / (N as f64).sqrt());
}

#[test]
fn sampling_is_reproducible() {
    let g = Gradation::sieve(&curve()).unwrap();
    let draw = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..100).map(|_| g.sample(&mut rng)).collect::<Vec<_>>()
    };
    assert_eq!(draw(3), draw(3));
    assert_ne!(draw(3), draw(4));
}

#[test]
fn bad_gradations_get_the_right_error() {
    use GradationError as E;
    let err = |r: Result<Gradation, E>| {
        let e = r.unwrap_err();
        assert!(!e.to_string().is_empty());
        e
    };
    assert!(matches!(
        err(Gradation::uniform(0.0, 1.0)),
        E::Diameter { .. }
    ));
    assert!(matches!(
        err(Gradation::uniform(1e-3, f64::NAN)),
        E::Diameter { .. }
    ));
    assert!(matches!(
        err(Gradation::uniform(2e-3, 1e-3)),
        E::Range { .. }
    ));
    assert!(matches!(
        err(Gradation::sieve(&[(1e-3, 0.0)])),
        E::TooFewPoints { count: 1 }
    ));
    assert!(matches!(
        err(Gradation::sieve(&[(1e-3, 0.0), (-2e-3, 100.0)])),
        E::Diameter { .. }
    ));
    assert!(matches!(
        err(Gradation::sieve(&[(1e-3, 0.0), (2e-3, 101.0)])),
        E::Percent { index: 1, .. }
    ));
    assert!(matches!(
        err(Gradation::sieve(&[(1e-3, -1.0), (2e-3, 100.0)])),
        E::Percent { index: 0, .. }
    ));
    assert!(matches!(
        err(Gradation::sieve(&[
            (1e-3, 0.0),
            (2e-3, 70.0),
            (3e-3, 50.0),
            (4e-3, 100.0)
        ])),
        E::NotMonotonic { .. }
    ));
    assert!(matches!(
        err(Gradation::sieve(&[
            (1e-3, 0.0),
            (1e-3, 50.0),
            (4e-3, 100.0)
        ])),
        E::RepeatedDiameter { .. }
    ));
    assert!(matches!(
        err(Gradation::sieve(&[(1e-3, 0.0), (4e-3, 90.0)])),
        E::DoesNotReachHundred { .. }
    ));
    assert!(matches!(
        err(Gradation::sieve(&[(1e-3, 5.0), (4e-3, 100.0)])),
        E::DoesNotStartAtZero { .. }
    ));
}

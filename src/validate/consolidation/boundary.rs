//! Where the model's layer is drained: the held skeleton's drainage ([`super::drainage`]) at
//! several column heights, cut from one deposit, separates the model's conductivity from the
//! height of its drained boundary, which one column cannot.
//!
//! Why the boundary is not at the layer height `H`. The fluid sees the grains only through
//! the kernel: Eq. 10's porosity, Eq. 20's fluid velocity at a grain and Eq. 26's reaction are
//! averages over the support `2h` (10 mm at the paper's `h`, five grain diameters). Across
//! the top of the layer the porosity rises from the slab's 0.40 to 1 over that support, and
//! the top grains' drag takes a fluid velocity averaged with the clear fluid above; the
//! resistance there is far below the slab's, so the excess pore pressure falls to zero below
//! `H`, not at it. A layer drained at `H' = H - delta` with the model's `c_v` then describes
//! the whole column: with `t_f = T_f(z / H') H'^2 / c_v` at each height, columns of different
//! `H` and one `delta` fix both `delta` and `c_v`.
//!
//! The fit ([`fit_boundary`]): the base row's t50 and t10 of every column, least squares in
//! their logarithms over `delta`, with `c_v` for each `delta` in closed form (the mean log
//! misfit). It returns `delta`, the conductivity ratio `k_model / k_Ergun` (the columns'
//! storage `n / K_f` is known, so `c_v` gives `k`) and the largest misfit of a time to the
//! fitted layers. Measured on the dense deposit at 6 Pa s, columns 19.8, 29.7 and 40.1 mm
//! (`quicksand validate consolidation`): `delta` = 3.68 mm (0.74 `h`, 1.8 grain diameters),
//! `k` 1.004 of Ergun's, the six times within 1.0 % of the fitted layers; against `H` itself
//! the base's t50 is 0.66, 0.77 and 0.83 of Terzaghi's: the top layer's early drainage is the
//! whole of the difference. The suite's two columns (24.7 and 19.8 mm) give 3.45 mm and
//! 1.03.

use super::PROFILE_TIMES;
use super::drainage::{self, Drainage};
use super::report::check;
use crate::scenario::deposit::Deposit;
use crate::validate::Summary;

/// Allowed relative difference of the fitted conductivity from the Ergun linear term's.
pub const CONDUCTIVITY_TOLERANCE: f64 = 0.05;

/// The heights (m) at which the deposit is cut for the shorter columns of the validation
/// (grains whose centroids lie below them), beside the whole deposit.
pub const CUTS: [f64; 2] = [0.030, 0.020];

/// `deposit` with only the grains whose centroids lie below `top` (m): a shorter column for
/// the held drainage, whose grains do not move. Its reported height is re-measured (highest
/// centroid plus bounding radius, as [`crate::scenario::deposit::measure`] does) and its
/// contact history dropped; its slab porosity stays the whole deposit's, the same grains'.
pub fn column(deposit: &Deposit, top: f64) -> Deposit {
    let keep: Vec<usize> = (0..deposit.state.len())
        .filter(|&k| deposit.state.position[k].z < top)
        .collect();
    let mut d = deposit.clone();
    d.state = deposit.state.select(&keep);
    d.contacts = Default::default();
    let shapes = deposit.library.shapes();
    d.report.height = keep
        .iter()
        .map(|&k| {
            deposit.state.position[k].z + shapes[deposit.state.shape[k] as usize].bounding_radius()
        })
        .fold(0.0, f64::max);
    d
}

/// The drained boundary fitted to several columns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Boundary {
    /// How far below the layer height `H` the layer is drained (m).
    pub depth: f64,
    /// The model's conductivity over the Ergun linear term's.
    pub conductivity_ratio: f64,
    /// The largest relative misfit of a fitted time.
    pub misfit: f64,
    /// The times fitted.
    pub times: usize,
}

/// The base row's measured times to 50 % and 10 % of `u0` over the series' at `H - depth`
/// with each column's Ergun `c_v`, of every column.
fn ratios(runs: &[Drainage], depth: f64) -> Vec<f64> {
    runs.iter()
        .flat_map(|d| [0.5, 0.1].map(|f| d.time_ratio(0, f, d.height - depth)))
        .filter(|r| r.is_finite())
        .collect()
}

/// The drained depth and conductivity that fit the base times of `runs` (columns of one
/// deposit at different heights) best; `None` with fewer than two heights or three times.
pub fn fit_boundary(runs: &[Drainage]) -> Option<Boundary> {
    let lowest = runs.iter().map(|d| d.height).fold(f64::INFINITY, f64::min);
    let highest = runs.iter().map(|d| d.height).fold(0.0, f64::max);
    if runs.len() < 2 || highest - lowest < 1e-3 || ratios(runs, 0.0).len() < 3 {
        return None;
    }
    // Spread of the log ratios about their mean: the misfit left once `c_v` is fitted.
    let spread = |depth: f64| {
        let logs: Vec<f64> = ratios(runs, depth).iter().map(|r| r.ln()).collect();
        let mean = logs.iter().sum::<f64>() / logs.len() as f64;
        logs.iter().map(|l| (l - mean).powi(2)).sum::<f64>()
    };
    // A grid over [0, H_min / 2], then golden-section search in the best cell's neighbours.
    let cells = 100;
    let step = 0.5 * lowest / cells as f64;
    let best = (0..=cells)
        .min_by(|&a, &b| spread(a as f64 * step).total_cmp(&spread(b as f64 * step)))
        .unwrap_or(0);
    let (mut a, mut b) = (
        (best as f64 - 1.0).max(0.0) * step,
        (best as f64 + 1.0) * step,
    );
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (c, d) = (b - phi * (b - a), a + phi * (b - a));
        if spread(c) < spread(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let depth = 0.5 * (a + b);
    let r = ratios(runs, depth);
    let mean_log = r.iter().map(|x| x.ln()).sum::<f64>() / r.len() as f64;
    // Measured over predicted times go as `c_v,Ergun / c_v,model`.
    let ratio = (-mean_log).exp();
    let misfit = r
        .iter()
        .map(|x| (x * ratio - 1.0).abs())
        .fold(0.0, f64::max);
    Some(Boundary {
        depth,
        conductivity_ratio: ratio,
        misfit,
        times: r.len(),
    })
}

/// The study's checks: the fitted conductivity against Ergun's, and at `H'` the tallest
/// column's [`drainage::summary`] and the others' [`drainage::time_checks`]; the fitted
/// boundary among the figures. `runs` tallest first.
pub fn summary(runs: &[Drainage], boundary: Option<Boundary>) -> Summary {
    let depth = boundary.map_or(f64::NAN, |b| b.depth);
    let mut s = Summary {
        case: "drainage at several heights".into(),
        checks: vec![check(
            "k fitted with the drained boundary / Ergun's",
            boundary.map_or(f64::NAN, |b| b.conductivity_ratio),
            1.0 - CONDUCTIVITY_TOLERANCE,
            1.0 + CONDUCTIVITY_TOLERANCE,
        )],
        figures: vec![
            ("columns".into(), runs.len() as f64),
            ("drained depth below H (m)".into(), depth),
            (
                "drained depth / h".into(),
                runs.first().map_or(f64::NAN, |d| depth / d.smoothing),
            ),
            (
                "drained depth / drag mean diameter".into(),
                runs.first().map_or(f64::NAN, |d| depth / d.diameter),
            ),
            (
                "largest misfit of a base time to the fitted layers".into(),
                boundary.map_or(f64::NAN, |b| b.misfit),
            ),
        ],
    };
    for (j, d) in runs.iter().enumerate() {
        let tag = format!("H {:.1} mm: ", d.height * 1e3);
        if j == 0 {
            s.absorb(&tag, drainage::summary(d, depth, true));
        } else {
            s.absorb(
                &tag,
                Summary {
                    case: String::new(),
                    checks: drainage::time_checks(d, depth),
                    figures: vec![
                        ("grains".into(), d.grains as f64),
                        (
                            "base t50 / Terzaghi's at H".into(),
                            d.time_ratio(0, 0.5, d.height),
                        ),
                        (
                            "largest |u - series at H'| / u0, five profiles".into(),
                            PROFILE_TIMES
                                .iter()
                                .map(|&tv| d.profile_error(tv, d.height - depth))
                                .fold(0.0, super::report::worst),
                        ),
                    ],
                },
            );
        }
    }
    s
}

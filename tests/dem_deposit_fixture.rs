//! The small committed deposit (`fixtures/deposit_300_12mm.json`: 300 blocks of d_eq uniform
//! 1.5-2.5 mm, sphericity 0.98, settled at 30 g in a 12 x 12 mm periodic box over a base wall
//! by `quicksand deposit --grains 300 --side-x 12 --side-y 12`), checked fast against
//! references computed here: the weight from the shapes' volumes, a Monte Carlo porosity from
//! point-in-block tests, and the grains' displacements over a short run.

use glam::DVec3;
use quicksand::dem::Shape;
use quicksand::io;
use quicksand::scenario::deposit::Deposit;
use quicksand::validate::deposit::{base_wall, settled_config};
use rand::{RngExt, SeedableRng};
use std::path::Path;

const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/fixtures/deposit_300_12mm.json"
);

fn fixture() -> Deposit {
    io::deposit::load(Path::new(FIXTURE)).expect("the committed fixture loads")
}

#[test]
fn fixture_loads_and_saves_bit_exactly() {
    let text = std::fs::read_to_string(FIXTURE).unwrap();
    let d = io::deposit::from_json(&text).unwrap();
    // Writing the loaded deposit gives the file back byte for byte: every f64 survived.
    assert_eq!(io::deposit::to_json(&d).unwrap(), text);
    assert_eq!(
        io::deposit::from_json(&io::deposit::to_json(&d).unwrap()).unwrap(),
        d
    );
    assert_eq!(d.state.len(), 300);
    assert_eq!(d.library.len(), 300);
}

/// Porosity of the slab `z in [lo, hi)` by sampling points and testing them against every
/// block (minimum periodic image in x and y).
fn monte_carlo_porosity(d: &Deposit, lo: f64, hi: f64, samples: usize) -> f64 {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let len = d.domain.lengths();
    let inside = |x: DVec3| {
        (0..d.state.len()).any(|k| {
            let Shape::Block(p) = &d.library.shapes()[d.state.shape[k] as usize] else {
                unreachable!("the fixture holds blocks")
            };
            let r = d.domain.min_image(x - d.state.position[k]);
            if r.length() > p.bounding_radius() {
                return false;
            }
            let b = d.state.orientation[k].inverse() * r;
            p.normals()
                .iter()
                .zip(p.offsets())
                .all(|(n, &o)| n.dot(b) <= o)
        })
    };
    let solid = (0..samples)
        .filter(|_| {
            let x = DVec3::new(
                rng.random::<f64>() * len.x,
                rng.random::<f64>() * len.y,
                lo + rng.random::<f64>() * (hi - lo),
            );
            inside(x)
        })
        .count();
    1.0 - solid as f64 / samples as f64
}

#[test]
fn fixture_is_a_settled_deposit_at_rest_carrying_its_weight() {
    let d = fixture();
    let spec = &d.spec;
    let g = 9.81 * spec.g_level;
    // Weight from the shapes' exact volumes and the density, not from the stored masses.
    let weight: f64 = d
        .state
        .shape
        .iter()
        .map(|&s| spec.density * d.library.shapes()[s as usize].volume() * g)
        .sum();
    // A short run without local damping, the saved contact history restored. Over the run the
    // mean base force is the weight plus the change of the grains' vertical momentum over its
    // duration: the base carries the deposit, at rest, when that mean is the weight (and it
    // still is if the deposit rings: without its contact history this file's deposit sags and
    // its base load swings by about 2 % within the 0.9 ms run, while the mean stayed within
    // 1 %; the fundamental vertical mode of a 19 mm deposit has a period of about 0.2 ms). The
    // last step's load is checked too.
    let steps = 1500;
    let mut sys = d
        .system(settled_config(&d), vec![base_wall().unwrap()])
        .unwrap();
    let start: Vec<DVec3> = (0..d.state.len())
        .map(|k| sys.unwrapped_position(k))
        .collect();
    let mut sum = 0.0;
    for _ in 0..steps {
        sys.step();
        sum += -sys.wall_forces()[0].z;
    }
    let load = sum / steps as f64 / weight;
    let now = -sys.wall_forces()[0].z / weight;
    assert!(
        (load - 1.0).abs() < 0.005 && (now - 1.0).abs() < 0.005,
        "mean base load / weight {load} over {steps} steps (last {now})"
    );
    let d_min = spec.gradation.d_min();
    let moved = (0..d.state.len())
        .map(|k| (sys.unwrapped_position(k) - start[k]).length())
        .fold(0.0, f64::max);
    assert!(
        moved < 1e-3 * d_min,
        "a grain moved {moved:e} m in {steps} steps ({} s)",
        steps as f64 * spec.dt
    );
    // Porosity: the slab one largest diameter clear of the base and of the highest centroid,
    // by Monte Carlo (2 sigma about 0.007 at 20,000 samples), in the paper's range and close to
    // the report's count of grain volumes by centroid.
    let dmax = d
        .library
        .shapes()
        .iter()
        .map(|s| 2.0 * s.bounding_radius())
        .fold(0.0, f64::max);
    let zc = d.state.position.iter().map(|x| x.z).fold(0.0, f64::max);
    let n_mc = monte_carlo_porosity(&d, dmax, zc - dmax, 20_000);
    let n_rep = d.report.porosity_slab.expect("thick enough for a slab");
    eprintln!(
        "fixture: mean base load {load:.5} (last step {now:.5}), max displacement {moved:.2e} m, porosity {n_mc:.4} (Monte \
         Carlo) / {n_rep:.4} (report), coordination {:.3}",
        d.report.coordination
    );
    assert!((0.38..=0.46).contains(&n_mc), "porosity {n_mc}");
    assert!((n_mc - n_rep).abs() < 0.03, "{n_mc} vs {n_rep}");
}

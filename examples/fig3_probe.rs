//! Fig. 3 of the sedimentation case (paper or cloud of LAYERS x 16 grains): window means.
use quicksand::scenario::sedimentation::Sedimentation;
use quicksand::validate::sedimentation::{SedimentationRun, fig3};
fn main() {
    let layers: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(0);
    let t: f64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(0.1);
    let case = if layers == 0 {
        Sedimentation::paper()
    } else {
        Sedimentation::cloud(layers)
    };
    let plan = SedimentationRun {
        two_way: t,
        ..SedimentationRun::full()
    };
    let f = fig3(&case, &plan).unwrap();
    println!(
        "grains {} signal {:.4} Pa: base {:.3} (noise {:.3}) top {:.3} (noise {:.3}) imbalance {:.1e}",
        case.grains.len(),
        f.signal,
        f.base,
        f.base_noise,
        f.top,
        f.top_noise,
        f.max_imbalance
    );
    for r in f.series.iter().step_by(f.series.len() / 20) {
        let n = r.len();
        println!("t {:.4} base {:.3} top {:.3}", r[0], r[n - 2], r[n - 1]);
    }
}

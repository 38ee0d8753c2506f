//! Prepares a small deposit (development aid): `cargo run --release --example
//! prepare_small_deposit -- N SIDE_MM OUT.json`.
use quicksand::dem::ContactLaw;
use quicksand::dem::deposit::DepositSpec;
use quicksand::geometry::Gradation;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a[1].parse().unwrap();
    let side: f64 = a[2].parse::<f64>().unwrap() * 1e-3;
    let spec = DepositSpec {
        side: [side, side],
        grains: n,
        gradation: Gradation::uniform(1.5e-3, 2.5e-3).unwrap(),
        sphericity: 0.98,
        density: 2650.0,
        seed: 2026,
        g_level: 30.0,
        law: ContactLaw::table1(),
        local_damping: 0.3,
        ke_ratio: 1e-8,
        dt: 4e-7,
        max_steps: 600_000,
    };
    let t = std::time::Instant::now();
    let d = spec.prepare().unwrap();
    eprintln!("{:?} in {:.1} s", d.report, t.elapsed().as_secs_f64());
    std::fs::write(&a[3], d.to_json().unwrap()).unwrap();
}

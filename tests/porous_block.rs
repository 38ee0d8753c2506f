//! Paper Section 3.2 (Fig. 5), reduced for the suite: a 24 mm fully periodic box of the same
//! packing, resolution and body force, at three viscosities that reach steady flow quickly.
//! The paper's box at eight viscosities from 1e-4 to 0.04 Pa s is `quicksand validate
//! porous-block` and the ignored test below.

use glam::DVec3;
use quicksand::scenario::porous_block::PorousBlock;
use quicksand::validate::porous_block::{paper_viscosities, run_one, table, write};
use std::path::PathBuf;

fn out(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

fn check(rows: &[quicksand::validate::porous_block::PorousResult]) {
    for r in rows {
        assert!(r.steady, "mu {} not steady after {} s", r.mu, r.time);
        // Eq. 10 on the packing against 1 - pi/6, within 2 %.
        assert!((r.model_porosity / (1.0 - std::f64::consts::PI / 6.0) - 1.0).abs() < 0.02);
        // At steady state the fluid's body force is all carried by the grains.
        assert!((r.pressure_gradient / r.balance - 1.0).abs() < 1e-3);
        // Ergun within 10 %.
        assert!(
            r.deviation().abs() < 0.1,
            "mu {}: {:.2} %",
            r.mu,
            100.0 * r.deviation()
        );
    }
}

#[test]
fn friction_factor_follows_ergun_in_a_small_periodic_block() {
    let rows: Vec<_> = [0.04, 0.01, 3e-3]
        .into_iter()
        .map(|mu| {
            let case = PorousBlock {
                size: DVec3::splat(0.024),
                ..PorousBlock::paper(mu)
            };
            run_one(&case, 0.1).unwrap()
        })
        .collect();
    println!("{}", table(&rows));
    write(&rows, &out("porous-block-reduced")).unwrap();
    check(&rows);
}

#[test]
#[ignore = "the paper's box at eight viscosities, long: cargo test --release -- --ignored"]
fn full_porous_block_reproduces_fig5() {
    let rows: Vec<_> = paper_viscosities()
        .into_iter()
        .map(|mu| run_one(&PorousBlock::paper(mu), 1.5).unwrap())
        .collect();
    println!("{}", table(&rows));
    write(&rows, &out("porous-block-full")).unwrap();
    check(&rows);
}

//! The default command (no subcommand). Until the default liquefaction scenario exists, it
//! demonstrates the grain geometry that is built: a few blocks of the paper's gradation and
//! sphericity, and the contact geometry of two of them.

use glam::DVec3;
use quicksand::geometry::gjk::gjk_distance;
use quicksand::geometry::overlap_block_block::{OverlapScratch, SlabOutcome, overlap_block_block};
use quicksand::geometry::{BlockGenerator, Gradation, Pose};
use std::process::ExitCode;

use super::CmdResult;

pub fn run() -> CmdResult {
    println!("quicksand {}", env!("CARGO_PKG_VERSION"));
    println!("SPH-DEM simulation of saturated granular soil (Sizkow & El Shamy).");
    println!(
        "Built so far: grain geometry, the DEM engine, the SPH pore fluid and their coupling, with\n\
         their validation cases (`quicksand validate`). The liquefaction scenario, which will be\n\
         this default run, is being built.\n"
    );
    let gradation = Gradation::uniform(1.5e-3, 2.5e-3)?;
    let generator = BlockGenerator::new(0.98)?;
    let grains = generator.grains(&gradation, 2026, 5)?;
    println!(
        "Five blocks of the paper's soil (d_eq uniform 1.5-2.5 mm, sphericity 0.98, seed 2026):"
    );
    println!(
        "  {:>8} {:>10} {:>9} {:>11} {:>22}",
        "vertices", "d_eq (mm)", "sphericity", "mass (mg)", "principal I (kg m^2)"
    );
    for g in &grains {
        let m = 2650.0 * g.volume();
        let i = g.principal_moments() * 2650.0;
        println!(
            "  {:>8} {:>10.4} {:>9.4} {:>11.4} {:>9.3e} {:.3e} {:.3e}",
            g.vertices().len(),
            g.equivalent_diameter() * 1e3,
            g.sphericity(),
            m * 1e6,
            i.x,
            i.y,
            i.z
        );
    }
    // Two of them, apart along x, then pushed 2 micrometres past first contact along the
    // closest-point direction that GJK finds.
    let (a, b) = (&grains[0], &grains[1]);
    let mut rel = Pose {
        rot: glam::DMat3::IDENTITY,
        pos: DVec3::X * (a.bounding_radius() + b.bounding_radius()),
    };
    let mut hints = [0, 0];
    let g = gjk_distance(a, b, &rel, DVec3::X, &mut hints, 1e-12);
    println!(
        "\nBlocks 1 and 2 at centre distance {:.4} mm: GJK distance {:.4e} m",
        rel.pos.length() * 1e3,
        g.distance
    );
    rel.pos -= g.axis * (g.distance + 2e-6);
    let mut scratch = OverlapScratch::new();
    if let SlabOutcome::Overlapping(o) =
        overlap_block_block(a, b, &rel, g.axis, &mut hints, &mut scratch)
    {
        println!("Pushed 2 um past first contact:");
        println!(
            "  overlap volume {:.4e} m^3, depth {:.4e} m, contact point ({:.4e}, {:.4e}, {:.4e}) m, normal ({:.4}, {:.4}, {:.4})",
            o.volume,
            o.depth,
            o.centroid.x,
            o.centroid.y,
            o.centroid.z,
            o.normal.x,
            o.normal.y,
            o.normal.z
        );
    }
    println!(
        "\nSettle a deposit with `quicksand deposit --help`; validation cases with `quicksand validate deposit`."
    );
    println!("Run the test suite with `cargo test --release`; benchmarks with `cargo bench`.");
    Ok(ExitCode::SUCCESS)
}

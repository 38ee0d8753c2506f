use quicksand::scenario::sedimentation::Sedimentation;
use quicksand::step::GrainMotion;
fn main() {
    let case = Sedimentation::paper();
    let mut sim = case.build(GrainMotion::Held).unwrap();
    let damp = (-sim.dt() / 1e-3).exp();
    for _ in 0..1000 { sim.step().unwrap(); sim.fluid_mut().velocity.iter_mut().for_each(|v| *v *= damp); }
    let f0 = sim.fluid().clone();
    let mut free = case.build_with_fluid(GrainMotion::Free, Some(f0.clone())).unwrap();
    let mut held = case.build_with_fluid(GrainMotion::Held, Some(f0)).unwrap();
    let top: Vec<usize> = (0..free.fluid().len()).filter(|&i| free.fluid().position[i].z > 0.057).collect();
    for k in 0..3000 {
        free.step().unwrap(); held.step().unwrap();
        if k % 300 == 299 {
            let vol = |s: &quicksand::step::Simulation| s.fluid().mass.iter().zip(&s.fluid().superficial_density).map(|(m, r)| m / r).sum::<f64>();
            let ztop = |s: &quicksand::step::Simulation| top.iter().map(|&i| s.fluid().position[i].z).sum::<f64>() / top.len() as f64;
            let sn = |s: &quicksand::step::Simulation| s.fluid().porosity.iter().map(|n| 1.0 - n).sum::<f64>() * 0.004f64.powi(3);
            println!("t {:.3} dVol {:.3e} dztop {:.3e} solid(free) {:.4e} solid(held) {:.4e}", free.time(), vol(&free) - vol(&held), ztop(&free) - ztop(&held), sn(&free), sn(&held));
        }
    }
}

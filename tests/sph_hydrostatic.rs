//! Hydrostatic columns at 30 g (paper Section 4 geometry: 48 x 48 mm periodic, dp 4 mm,
//! h 5 mm), pure fluid and with a prescribed porosity field, against `P = rho0 g z`.
//!
//! The full 200 mm column is `#[ignore]`d (slow); the suite runs an honest shallower column
//! (40 mm, c_s = 100 m/s) with the same resolution, g-level and boundary treatment.
//!
//! Settling: the columns start from the hydrostatic density on a lattice; the free surface and
//! the lattice's kernel moments leave a small imbalance that launches acoustic modes of the
//! column. Physical viscosity damps them far too slowly (`nu k^2` is about 1/s at mu = 0.6 Pa s),
//! so without help the 40 mm column still swings after 0.02 s (measured: kinetic energy at half
//! its peak, pressure errors 2.2 % max and 1 % mean). The tests therefore relax velocities
//! (time constant 0.25 ms) for 0.01 s, a settling procedure applied by the test to the state,
//! and then run the solver free for 0.01 s; all assertions concern the free phase and the end.
//!
//! The discretisation fact that decides the figures (computed independently in this file): the
//! kernel-gradient lattice moment `M` is 0.979 at h/dp = 1.25 (the paper's 5 mm / 4 mm; 0.982
//! with the tensile term's share) and 1.0006 at h/dp = 1.5, and without correction the settled
//! pressure is `rho g z / M`, 2 % high at the paper's resolution. The default kernel correction
//! (`KernelCorrection::Renormalised`) divides the configuration's own moment out, so that all
//! figures are against `rho g z` itself; what remains is the tensile term's share of the
//! moment (0.3 %, not divided out). A one-evaluation test checks both residuals against the
//! lattice sums.

use glam::DVec3;
use quicksand::domain::Domain;
use quicksand::sph::state::lattice;
use quicksand::sph::{
    ConstantAcceleration, Fixed, FluidState, KernelCorrection, PlanarWall, PressureForm, Solver,
    SphParams, Tait, WallSet,
};

const G30: f64 = 30.0 * 9.81;
/// Particles per periodic side of the reduced columns: 40 mm, the smallest whole number of dp
/// that holds three neighbour cells of 2h + skin at h = 6 mm (the paper's 48 mm, used by the
/// full column, costs 44 % more and changes nothing in a laterally uniform column).
const NSIDE: usize = 10;

struct Column {
    state: FluidState,
    walls: WallSet,
    solver: Solver,
    surface: f64,
    rho0: f64,
    /// Upward acceleration of the base (m/s^2).
    base_accel: f64,
}

/// A column of `layers` rows of `NSIDE` x `NSIDE` particles on a fixed base at z = 0, porosity `n(z)`,
/// masses `m = n rho_h(z) dp^3` with the hydrostatic intrinsic density, and the grains'
/// buoyancy reaction `m g (1 - n) / n` as external force.
fn column(layers: usize, h: f64, c_s: f64, mu: f64, porosity: impl Fn(f64) -> f64) -> Column {
    column_on_base(NSIDE, layers, h, c_s, mu, porosity, 0.0)
}

/// As [`column`], on a base accelerating upward at `a` from rest: in the base's frame gravity
/// is `g + a`, which only the wall acceleration term of Eq. (16) tells the dummies.
fn column_on_base(
    nside: usize,
    layers: usize,
    h: f64,
    c_s: f64,
    mu: f64,
    porosity: impl Fn(f64) -> f64,
    a: f64,
) -> Column {
    let dp = 0.004;
    let surface = layers as f64 * dp;
    let params = SphParams {
        h,
        dp,
        rho0: 1000.0,
        c_s,
        mu,
        gravity: DVec3::new(0.0, 0.0, -G30),
        skin: 0.001,
        form: Default::default(),
        correction: Default::default(),
        background: Default::default(),
    };
    let domain = Domain::new(
        DVec3::ZERO,
        DVec3::new(
            nside as f64 * dp,
            nside as f64 * dp,
            surface + 0.02 + if a > 0.0 { 0.1 } else { 0.0 },
        ),
        [true, true, false],
    )
    .unwrap();
    let eos = Tait::new(params.rho0, c_s);
    let pos = lattice(DVec3::ZERO, [nside, nside, layers], dp);
    let n: Vec<f64> = pos.iter().map(|x| porosity(x.z)).collect();
    let rho: Vec<f64> = pos
        .iter()
        .map(|x| eos.density(params.rho0 * (G30 + a) * (surface - x.z)))
        .collect();
    let mut state = FluidState::on_lattice(pos, dp, n, rho, &eos).unwrap();
    for i in 0..state.len() {
        let n = state.porosity[i];
        state.external_force[i] = state.mass[i] * params.gravity * (1.0 - n) / n;
    }
    let mut walls = WallSet::new(
        vec![PlanarWall {
            point: DVec3::ZERO,
            normal: DVec3::Z,
            motion: if a > 0.0 {
                Box::new(ConstantAcceleration(DVec3::new(0.0, 0.0, a)))
            } else {
                Box::new(Fixed)
            },
        }],
        &domain,
        &params,
    )
    .unwrap();
    let solver = Solver::new(&domain, params, &state, &mut walls).unwrap();
    Column {
        state,
        walls,
        solver,
        surface,
        rho0: params.rho0,
        base_accel: a,
    }
}

struct Outcome {
    /// Largest `|P / P_ref - 1|` below the first two rows.
    max_p_err: f64,
    mean_p_err: f64,
    max_rho_dev: f64,
    min_z: f64,
    ke_peak: f64,
    /// Largest kinetic energy of the free phase (J).
    ke_free: f64,
    max_speed: f64,
}

/// Runs for `t_end` seconds and compares below the first two rows. During the first
/// `t_relax` seconds velocities are relaxed with time constant `tau` (a settling procedure
/// applied by the test to the state, not part of the solver); the rest runs free.
fn settle(c: &mut Column, t_relax: f64, tau: f64, t_end: f64) -> Outcome {
    let dt = c.solver.limits(&c.state).max_dt();
    let steps = (t_end / dt).ceil() as usize;
    let mut ke_peak: f64 = 0.0;
    let mut ke_free: f64 = 0.0;
    let factor = (-dt / tau).exp();
    for s in 0..steps {
        c.solver.step(&mut c.state, &mut c.walls, dt).unwrap();
        if c.state.time <= t_relax {
            // Relax the velocity relative to the base.
            let u = DVec3::new(0.0, 0.0, c.base_accel * c.state.time);
            c.state
                .velocity
                .iter_mut()
                .for_each(|v| *v = u + (*v - u) * factor);
        }
        // Kinetic energy relative to the base.
        let u = DVec3::new(0.0, 0.0, c.base_accel * c.state.time);
        let ke: f64 = c
            .state
            .mass
            .iter()
            .zip(&c.state.velocity)
            .map(|(m, v)| 0.5 * m * (*v - u).length_squared())
            .sum();
        ke_peak = ke_peak.max(ke);
        if c.state.time > t_relax {
            ke_free = ke_free.max(ke);
        }
        if std::env::var("SPH_VERBOSE").is_ok() && s % (steps / 20).max(1) == 0 {
            eprintln!("t {:.5} ke {:.3e}", c.state.time, ke);
        }
    }
    let g = G30 + c.base_accel;
    let lift = 0.5 * c.base_accel * c.state.time * c.state.time;
    let (mut max_e, mut sum_e, mut cnt): (f64, f64, usize) = (0.0, 0.0, 0);
    let mut max_rho_dev: f64 = 0.0;
    for i in 0..c.state.len() {
        let z = c.state.position[i].z - lift;
        max_rho_dev = max_rho_dev.max((c.state.density[i] / c.rho0 - 1.0).abs());
        let depth = c.surface - z;
        if depth > 2.0 * 0.004 {
            let reference = c.rho0 * g * depth;
            let e = (c.state.pressure[i] - reference).abs() / reference;
            max_e = max_e.max(e);
            sum_e += e;
            cnt += 1;
        }
    }
    if std::env::var("SPH_VERBOSE").is_ok() {
        let layers = (c.surface / 0.004).round() as usize;
        for l in 0..layers {
            let (mut sp, mut sz, mut k) = (0.0, 0.0, 0);
            for i in 0..c.state.len() {
                let z = c.state.position[i].z - lift;
                if ((z / 0.004) as usize) == l {
                    sp += c.state.pressure[i];
                    sz += z;
                    k += 1;
                }
            }
            let (p, z) = (sp / k as f64, sz / k as f64);
            eprintln!(
                "layer {l}: z {z:.5} P {p:.2} ref {:.2} ratio {:.5}",
                c.rho0 * g * (c.surface - z),
                p / (c.rho0 * g * (c.surface - z))
            );
        }
    }
    Outcome {
        max_p_err: max_e,
        mean_p_err: sum_e / cnt as f64,
        max_rho_dev,
        min_z: c
            .state
            .position
            .iter()
            .map(|x| x.z - lift)
            .fold(f64::INFINITY, f64::min),
        ke_peak,
        ke_free,
        max_speed: c
            .state
            .velocity
            .iter()
            .map(|v| (*v - DVec3::new(0.0, 0.0, c.base_accel * c.state.time)).length())
            .fold(0.0, f64::max),
    }
}

fn report(name: &str, o: &Outcome) {
    eprintln!(
        "{name}: pressure error max {:.3e} (mean {:.3e}); density deviation {:.3e}; min z \
         {:.4e} m; KE peak {:.3e} J, free phase {:.3e} J; max speed {:.3e} m/s",
        o.max_p_err, o.mean_p_err, o.max_rho_dev, o.min_z, o.ke_peak, o.ke_free, o.max_speed
    );
}

/// The lattice moment `M = -sum_j dp^3 (r_ij)_z (grad_i W_ij)_z` of a simple cubic lattice of
/// spacing `dp` for `h = ratio dp`, and the tensile term's share `T` of it (the sum weighted by
/// `0.01 (W/W(dp))^4`, its positive-pressure branch). In the continuum `M = 1`; on the lattice
/// the discrete pressure force is `M + T` times `grad P / rs` without correction and
/// `(M + T) / M` with it. Computed here from the kernel formula, independently of the solver.
fn lattice_moment(ratio: f64) -> (f64, f64) {
    let h = ratio;
    let alpha = 21.0 / (16.0 * std::f64::consts::PI * h.powi(3));
    let w = |r: f64| {
        let q = r / h;
        if q >= 2.0 {
            0.0
        } else {
            alpha * (1.0 - q / 2.0).powi(4) * (1.0 + 2.0 * q)
        }
    };
    let dwdr = |r: f64| {
        let q = r / h;
        if q >= 2.0 {
            0.0
        } else {
            -5.0 * alpha * q * (1.0 - q / 2.0).powi(3) / h
        }
    };
    let (mut m, mut t) = (0.0, 0.0);
    for i in -4i32..=4 {
        for j in -4i32..=4 {
            for k in -4i32..=4 {
                let r = ((i * i + j * j + k * k) as f64).sqrt();
                if r == 0.0 {
                    continue;
                }
                let term = -dwdr(r) * (k * k) as f64 / r;
                m += term;
                t += term * (w(r) / w(1.0)).powi(4);
            }
        }
    }
    (m, 0.01 * t)
}

/// Porosity 0.43 below `z1`, 1 above `z2`, a half-cosine in between.
fn soil_porosity(z1: f64, z2: f64) -> impl Fn(f64) -> f64 {
    move |z| {
        if z <= z1 {
            0.43
        } else if z >= z2 {
            1.0
        } else {
            let s = (z - z1) / (z2 - z1);
            0.43 + 0.57 * 0.5 * (1.0 - (std::f64::consts::PI * s).cos())
        }
    }
}

fn assert_at_rest(o: &Outcome) {
    assert!(o.max_rho_dev < 0.01, "density deviation {}", o.max_rho_dev);
    assert!(
        o.min_z > 0.0,
        "a particle reached the wall: z = {}",
        o.min_z
    );
    assert!(
        o.ke_free < 1e-6 * o.ke_peak,
        "KE {} of peak {}",
        o.ke_free,
        o.ke_peak
    );
    assert!(o.max_speed < 1e-6, "spurious flow: {} m/s", o.max_speed);
}

/// Relaxation: 0.01 s with time constant 0.25 ms (about one acoustic period of the 40 mm
/// column over 2 pi at c_s = 100 m/s), then 0.01 s free.
const RELAX: (f64, f64, f64) = (0.01, 2.5e-4, 0.02);

#[test]
fn hydrostatic_column_paper_resolution() {
    // h/dp = 1.25 as in the paper, kernel correction on (default): within 1 % of rho g z.
    let mut c = column(10, 0.005, 100.0, 0.6, |_| 1.0);
    let o = settle(&mut c, RELAX.0, RELAX.1, RELAX.2);
    report("hydrostatic h/dp = 1.25", &o);
    assert!(o.max_p_err < 0.01, "{}", o.max_p_err);
    assert_at_rest(&o);
}

#[test]
fn hydrostatic_column_h_over_dp_1_5() {
    // The h/dp option: h = 6 mm, M = 1.0006.
    let mut c = column(10, 0.006, 100.0, 0.6, |_| 1.0);
    let o = settle(&mut c, RELAX.0, RELAX.1, RELAX.2);
    report("hydrostatic h/dp = 1.5", &o);
    assert!(o.max_p_err < 0.01, "{}", o.max_p_err);
    assert_at_rest(&o);
}

#[test]
fn porous_column_paper_resolution() {
    let mut c = column(10, 0.005, 100.0, 0.6, soil_porosity(0.016, 0.028));
    let o = settle(&mut c, RELAX.0, RELAX.1, RELAX.2);
    report("porous h/dp = 1.25", &o);
    assert!(o.max_p_err < 0.01, "{}", o.max_p_err);
    assert_at_rest(&o);
}

#[test]
fn porous_column_h_over_dp_1_5() {
    let mut c = column(10, 0.006, 100.0, 0.6, soil_porosity(0.016, 0.028));
    let o = settle(&mut c, RELAX.0, RELAX.1, RELAX.2);
    report("porous h/dp = 1.5", &o);
    assert!(o.max_p_err < 0.01, "{}", o.max_p_err);
    assert_at_rest(&o);
}

#[test]
fn porous_column_at_twice_the_sound_speed() {
    // NOTES: results must not hinge on c_s. At 200 m/s instead of 100 m/s the settled porous
    // column meets the same figure (relaxation time halved with the acoustic period).
    let mut c = column(10, 0.005, 200.0, 0.6, soil_porosity(0.016, 0.028));
    let o = settle(&mut c, RELAX.0, 0.5 * RELAX.1, RELAX.2);
    report("porous h/dp = 1.25 at c_s = 200 m/s", &o);
    assert!(o.max_p_err < 0.01, "{}", o.max_p_err);
    assert_at_rest(&o);
}

#[test]
fn column_on_an_accelerating_base() {
    // The base accelerates upward at 10 g from rest: the pressure must follow rho (g + a) z,
    // through the wall acceleration term of Eq. (16). (Without it the dummies would hold only
    // rho g z and the column would sink into the base.)
    let mut c = column_on_base(NSIDE, 10, 0.005, 100.0, 0.6, |_| 1.0, 10.0 * 9.81);
    let o = settle(&mut c, RELAX.0, RELAX.1, RELAX.2);
    report("accelerating base h/dp = 1.25", &o);
    assert!(o.max_p_err < 0.01, "{}", o.max_p_err);
    assert_at_rest(&o);
}

#[test]
fn kernel_correction_divides_out_the_lattice_moment() {
    // One evaluation of the unsettled hydrostatic lattice column at h/dp = 1.25, with pressure
    // exactly rho0 g z on the lattice: the pressure force per unit mass is `k rho0 g / rs`,
    // with `k = M + T` uncorrected and `k = (M + T) / M` corrected (M and T the lattice sums of
    // [`lattice_moment`]), so the residual vertical acceleration is `(k rho0 / rs - 1) g`.
    // Checked where the whole support has the bulk factor: rows 4 to 8 from the surface. (Rows
    // 0 and 1 have truncated supports, the top one is uncorrected and the second corrected by
    // its own moment, 0.967; rows 2 and 3 reach them, so the unsettled lattice is not in
    // balance there and the settled pressure adjusts, within 1 % as the settling tests show.
    // Row 9 meets the wall's dummies, whose extrapolated pressure uses the fluid's density
    // rather than rho0: 5e-4 g in both modes.) Both modes of the correction (extrapolated and
    // exact) are the same at the first evaluations.
    let (m, t) = lattice_moment(1.25);
    let residual = |correction: KernelCorrection, k: f64| {
        let mut c = column(10, 0.005, 100.0, 0.6, |_| 1.0);
        let mut p = *c.solver.params();
        p.correction = correction;
        let domain = Domain::new(
            DVec3::ZERO,
            DVec3::new(NSIDE as f64 * 0.004, NSIDE as f64 * 0.004, c.surface + 0.02),
            [true, true, false],
        )
        .unwrap();
        c.solver = Solver::new(&domain, p, &c.state, &mut c.walls).unwrap();
        c.solver.step(&mut c.state, &mut c.walls, 1e-9).unwrap();
        let mut rows = vec![0.0f64; 10];
        for i in 0..c.state.len() {
            let row = ((c.surface - c.state.position[i].z) / 0.004) as usize;
            let predicted = k * c.rho0 / c.state.superficial_density[i] - 1.0;
            let e = (c.state.acceleration[i].z / G30 - predicted).abs();
            rows[row.min(9)] = rows[row.min(9)].max(e);
        }
        (c.state.acceleration.clone(), rows)
    };
    let (a_off, off) = residual(KernelCorrection::Off, m + t);
    let (a_on, on) = residual(KernelCorrection::Renormalised, (m + t) / m);
    let (a_exact, _) = residual(KernelCorrection::RenormalisedExact, (m + t) / m);
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|e| format!("{e:.1e}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    eprintln!(
        "lattice sums M = {m:.5}, T = {t:.5}; largest deviation of the residual acceleration / g \
         from the prediction, by row from the surface: uncorrected [{}], corrected [{}]",
        fmt(&off),
        fmt(&on)
    );
    assert!(off[4..9].iter().all(|&e| e < 1e-4), "uncorrected {off:?}");
    assert!(on[4..9].iter().all(|&e| e < 1e-4), "corrected {on:?}");
    assert_eq!(a_on, a_exact);
    assert_ne!(a_on, a_off);
}

/// The paper's full column: 200 mm deep, c_s = 500 m/s (NOTES), porosity 0.43 up to the
/// deposit top at 190 mm. Slow: `cargo test --release -- --ignored`.
#[test]
#[ignore]
fn full_columns_200_mm() {
    for (name, h, soil) in [
        ("full hydrostatic h/dp = 1.25", 0.005, false),
        ("full porous h/dp = 1.25", 0.005, true),
        ("full porous h/dp = 1.5", 0.006, true),
    ] {
        let n = soil_porosity(0.184, 0.196);
        let mut c = column_on_base(
            12,
            50,
            h,
            500.0,
            0.6,
            |z| if soil { n(z) } else { 1.0 },
            0.0,
        );
        // The acoustic period 4 H / c_s is 1.6 ms: relax over 6 periods, then 3 free.
        let o = settle(&mut c, 0.01, 2.5e-4, 0.015);
        report(name, &o);
        assert!(o.max_p_err < 0.01, "{name}: {}", o.max_p_err);
        assert_at_rest(&o);
    }
}

#[test]
fn paper_pressure_form_is_unbalanced_across_a_porosity_step() {
    // Why the volume form is the default: at rest, in the hydrostatic state, the first
    // evaluation of each form across the soil surface (0.43 -> 1 over 12 mm). The total
    // acceleration (pressure, gravity and the buoyancy reaction) should vanish; the lattice
    // moment alone leaves (1 - M) g / n, about 12 m/s^2 at n = 0.43.
    let worst = |form: PressureForm| {
        let mut c = column(10, 0.005, 100.0, 0.6, soil_porosity(0.016, 0.028));
        let mut p = *c.solver.params();
        p.form = form;
        let domain = Domain::new(
            DVec3::ZERO,
            DVec3::new(NSIDE as f64 * 0.004, NSIDE as f64 * 0.004, c.surface + 0.02),
            [true, true, false],
        )
        .unwrap();
        c.solver = Solver::new(&domain, p, &c.state, &mut c.walls).unwrap();
        let dt = 1e-9;
        c.solver.step(&mut c.state, &mut c.walls, dt).unwrap();
        (0..c.state.len())
            .filter(|&i| c.surface - c.state.position[i].z > 0.008)
            .map(|i| {
                (c.state.acceleration[i] + c.state.external_force[i] / c.state.mass[i]).length()
            })
            .fold(0.0, f64::max)
    };
    let (paper, volume) = (worst(PressureForm::Paper), worst(PressureForm::Volume));
    eprintln!(
        "largest residual acceleration below two rows: paper form {paper:.1} m/s^2, volume form {volume:.1} m/s^2"
    );
    assert!(volume < 0.05 * G30, "volume form {volume}");
    assert!(paper > 0.5 * G30, "paper form {paper}");
}

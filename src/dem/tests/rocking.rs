//! A box rocking on its face against a wall, undamped and frictionless: the energy balance of
//! each normal model over many rocking periods (law::NormalModel), measured against the
//! potential computed here from the block's overlap with the plane.

use super::*;
use crate::geometry::overlap_block_wall::{WallPlane, WallScratch, overlap_block_wall};
use crate::geometry::testing::cuboid;

/// The box of `incline.rs` ([`BOX_HALF`]): its face's area is `2^(2/3) A_ref`, so its static
/// overlap under [`NormalModel::Volume`] is that of the depth law over `2^(2/3)`.
const HALF: DVec3 = BOX_HALF;
const K: f64 = 5e5;
/// 30 g, the centrifuge's level: a static overlap of 6.2 nm.
const G: f64 = 30.0 * 9.81;

/// What a rocking run measured: the energy each time the box passes level with its tilt
/// growing (once per period) relative to the start, over the rocking energy put in. Level, all
/// four bottom corners are equally deep and both models' heave potential is exact (any law of
/// a potential must have `k delta^2 / 2` there, the integral of its level force), so a change
/// between two passes is net work of the contact over a cycle.
struct Rocking {
    /// `(E_k - E_0) / E_rock`, one per period.
    drift: Vec<f64>,
    /// Largest `|E - E_0| / E_rock` at any step.
    worst: f64,
    /// Rocking period (s), from the crossings.
    period: f64,
}

impl Rocking {
    /// Mean energy change per period over the rocking energy, least squares over the periods.
    fn per_period(&self) -> f64 {
        let n = self.drift.len() as f64;
        let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
        for (k, &e) in self.drift.iter().enumerate() {
            let x = k as f64;
            sx += x;
            sy += e;
            sxx += x * x;
            sxy += x * e;
        }
        (n * sxy - sx * sy) / (n * sxx - sx * sx)
    }
}

fn mass() -> f64 {
    box_mass()
}

/// Moment of inertia about y (kg m^2).
fn inertia() -> f64 {
    mass() / 3.0 * (HALF.x * HALF.x + HALF.z * HALF.z)
}

fn face_stiffness(model: NormalModel) -> f64 {
    box_face_stiffness(model, K)
}

/// Static overlap under the box's weight (m).
fn static_overlap(model: NormalModel) -> f64 {
    mass() * G / face_stiffness(model)
}

/// Rocks the box, starting level at its static overlap with spin `w0` (rad/s) about y, for
/// `periods` rocking periods at step `dt` (s). The energy is kinetic plus gravity's plus the contact's:
/// for [`NormalModel::Volume`] the Winkler potential `k_v V g(centroid)` of the part beyond the
/// plane; for [`NormalModel::Depth`], which has none, `k_n delta^2 / 2` of the deepest point
/// (its heave potential, exact when level).
fn rock(model: NormalModel, w0: f64, periods: usize, dt: f64) -> Rocking {
    let mut lib = ShapeLibrary::new();
    let block = cuboid(HALF);
    let shape = lib.add_block(block.clone()).unwrap();
    let m = mass();
    let mut cfg = DemConfig::new(open_box(0.5), dt);
    cfg.law = ContactLaw {
        normal_model: model,
        ..elastic(K)
    };
    cfg.gravity = DVec3::new(0.0, 0.0, -G);
    let wall = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed).unwrap();
    let a_ref = NormalModel::reference_area(8.0 * HALF.x * HALF.y * HALF.z);
    let z0 = HALF.z - static_overlap(model);
    let grain = GrainInit {
        angular_velocity: DVec3::new(0.0, w0, 0.0),
        ..GrainInit::at_rest(0, shape, DVec3::new(0.0, 0.0, z0), BOX_RHO)
    };
    let mut sys = DemSystem::new(cfg, lib, &[grain], vec![wall]).unwrap();
    let mut scratch = WallScratch::default();
    let mut hint = 0;
    let mut energy = |sys: &DemSystem| {
        let st = sys.state();
        let (x, q) = (st.position[0], st.orientation[0]);
        // The wall z = 0 in the block's frame.
        let n = q.inverse() * DVec3::Z;
        let plane = WallPlane {
            normal: n,
            offset: -x.z,
        };
        let contact =
            overlap_block_wall(&block, plane, &mut hint, &mut scratch, None).map_or(0.0, |o| {
                match model {
                    NormalModel::Volume => {
                        K / a_ref * o.volume * (plane.offset - n.dot(o.centroid))
                    }
                    NormalModel::Depth => 0.5 * K * o.depth * o.depth,
                }
            });
        st.kinetic_energy() + m * G * x.z + contact
    };
    let e0 = energy(&sys);
    let e_rock = 0.5 * inertia() * w0 * w0;
    let (mut drift, mut worst) = (Vec::new(), 0.0f64);
    let mut crossings = Vec::new();
    let mut last = 0.0;
    while crossings.len() <= periods {
        sys.step();
        let e = energy(&sys);
        worst = worst.max((e - e0).abs() / e_rock);
        // The tilt: the body's z axis leaning toward +x.
        let w = (sys.state().orientation[0] * DVec3::Z).x;
        if last <= 0.0 && w > 0.0 {
            crossings.push(sys.time());
            drift.push((e - e0) / e_rock);
        }
        last = w;
        assert!(sys.step_count() < 10_000_000, "no rocking");
    }
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    Rocking {
        drift,
        worst,
        period,
    }
}

#[test]
fn the_volumetric_normal_force_conserves_a_rocking_blocks_energy_and_the_depth_law_does_not() {
    for lift in [0.5, 3.0] {
        let mut growth = Vec::new();
        for model in [NormalModel::Volume, NormalModel::Depth] {
            // Rocking stiffness of a Winkler face about the centroid, `k a^2 / 3` with `k` the
            // face's normal stiffness and `a` its half width.
            let omega = (face_stiffness(model) * HALF.x * HALF.x / 3.0 / inertia()).sqrt();
            // Amplitude `lift` times the tilt at which an edge leaves the plane.
            let w0 = lift * static_overlap(model) / HALF.x * omega;
            let r = rock(model, w0, 100, 0.005 / omega);
            let at = |k: usize| r.drift[k];
            eprintln!(
                "{model:?}, amplitude {lift} x lift-off tilt: period {:.2} us (Winkler {:.2} \
                 us); energy gained over the rocking energy after 1, 10, 100 periods {:+.2e} \
                 {:+.2e} {:+.2e}, {:+.2e} per period, worst {:.2e}",
                r.period * 1e6,
                std::f64::consts::TAU / omega * 1e6,
                at(1),
                at(10),
                at(100),
                r.per_period(),
                r.worst,
            );
            growth.push(r);
        }
        let (vol, dep) = (&growth[0], &growth[1]);
        assert!(vol.worst < 1e-4, "volumetric energy error {}", vol.worst);
        assert!(vol.per_period().abs() < 1e-6, "{}", vol.per_period());
        // The measurement can tell: the paper's law gains energy from the first periods.
        assert!(dep.drift[10] > 100.0 * vol.worst, "{}", dep.drift[10]);
    }
}

#[test]
fn a_box_rocking_on_a_box_keeps_its_energy_under_the_volumetric_force() {
    // The grain-pair path: a smaller box B (1.6 x 1.6 x 1 mm) rocks on box A's top face, A
    // rests on the wall, undamped and frictionless. B's footprint lies inside A's top face, so
    // the pair's overlap lies under that face and its potential is `k_v V g`, `g` the
    // centroid's depth below the face, in A's frame, `k_v = k_n / A_ref` with B's `A_ref`
    // (the smaller grain's; NormalModel). Two equal faces laid edge on edge would not do: the
    // overlap would then reach A's side faces, where `g` is not zero, and the normal, an
    // average over its boundary, would not be the face's (4 times the rocking energy off).
    use crate::geometry::Pose;
    use crate::geometry::overlap_block_block::{OverlapScratch, SlabOutcome, overlap_block_block};
    let model = NormalModel::Volume;
    let half_b = DVec3::new(0.8e-3, 0.8e-3, 0.5e-3);
    let (block_a, block_b) = (cuboid(HALF), cuboid(half_b));
    let mut lib = ShapeLibrary::new();
    let sa = lib.add_block(block_a.clone()).unwrap();
    let sb = lib.add_block(block_b.clone()).unwrap();
    let vol = |h: DVec3| 8.0 * h.x * h.y * h.z;
    let (ma, mb) = (BOX_RHO * vol(HALF), BOX_RHO * vol(half_b));
    let (ref_a, ref_b) = (
        NormalModel::reference_area(vol(HALF)),
        NormalModel::reference_area(vol(half_b)),
    );
    // Face stiffnesses k_v A of the wall contact and of the pair.
    let k_wall = K / ref_a * 4.0 * HALF.x * HALF.y;
    let k_pair = K / ref_b * 4.0 * half_b.x * half_b.y;
    let i_b = mb / 3.0 * (half_b.x * half_b.x + half_b.z * half_b.z);
    let omega = (k_pair * half_b.x * half_b.x / 3.0 / i_b).sqrt();
    let mut cfg = DemConfig::new(open_box(0.5), 0.005 / omega);
    cfg.law = ContactLaw {
        normal_model: model,
        ..elastic(K)
    };
    cfg.gravity = DVec3::new(0.0, 0.0, -G);
    let wall = Wall::new(DVec3::Z, DVec3::ZERO, WallMotion::Fixed).unwrap();
    let za = HALF.z - (ma + mb) * G / k_wall;
    let zb = za + HALF.z + half_b.z - mb * G / k_pair;
    let w0 = 0.5 * mb * G / k_pair / half_b.x * omega;
    let grains = [
        GrainInit::at_rest(0, sa, DVec3::new(0.0, 0.0, za), BOX_RHO),
        GrainInit {
            angular_velocity: DVec3::new(0.0, w0, 0.0),
            ..GrainInit::at_rest(1, sb, DVec3::new(0.0, 0.0, zb), BOX_RHO)
        },
    ];
    let mut sys = DemSystem::new(cfg, lib, &grains, vec![wall]).unwrap();
    let (mut ws, mut os) = (WallScratch::default(), OverlapScratch::new());
    let (mut hint, mut hints) = (0, [0, 0]);
    let mut energy = |sys: &DemSystem| {
        let st = sys.state();
        let pose = |k: usize| Pose {
            rot: glam::DMat3::from_quat(st.orientation[k]),
            pos: st.position[k],
        };
        let (pa, pb) = (pose(0), pose(1));
        let n = pa.rot.transpose() * DVec3::Z;
        let plane = WallPlane {
            normal: n,
            offset: -pa.pos.z,
        };
        let wall = overlap_block_wall(&block_a, plane, &mut hint, &mut ws, None).map_or(0.0, |o| {
            K / ref_a * o.volume * (plane.offset - n.dot(o.centroid))
        });
        let rel = pa.relative(&pb);
        let pair =
            match overlap_block_block(&block_a, &block_b, &rel, DVec3::Z, &mut hints, &mut os) {
                SlabOutcome::Overlapping(o) => K / ref_b * o.volume * (HALF.z - o.centroid.z),
                _ => panic!("the boxes separated"),
            };
        st.kinetic_energy() + G * (ma * pa.pos.z + mb * pb.pos.z) + wall + pair
    };
    let e0 = energy(&sys);
    let e_rock = 0.5 * i_b * w0 * w0;
    let (mut worst, mut periods, mut last) = (0.0f64, 0, 0.0);
    while periods < 50 {
        sys.step();
        worst = worst.max((energy(&sys) - e0).abs() / e_rock);
        let tilt = (sys.state().orientation[1] * DVec3::Z).x;
        if last <= 0.0 && tilt > 0.0 {
            periods += 1;
        }
        last = tilt;
        assert!(sys.step_count() < 1_000_000, "no rocking");
    }
    eprintln!(
        "box on a box, volumetric: worst energy error {worst:.1e} of the rocking energy over 50 \
         periods"
    );
    assert!(worst < 1e-4, "{worst}");
}

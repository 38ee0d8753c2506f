//! The contact law, composed of sub-models as in LAMMPS's granular pair style and shared by
//! grain-grain and grain-wall contacts (paper Section 2.2: the linear elastic contact model;
//! Table 1 for the numbers).
//!
//! * **Normal**: a linear spring on the overlap, `F_n = k_n delta` (N, with `k_n` in N/m and
//!   `delta` in m), where `delta` is the deepest point's depth (the paper's law,
//!   [`NormalModel::Depth`]) or, for blocks, the overlap volume over a reference area
//!   ([`NormalModel::Volume`], which derives from a potential: [`NormalModel`]); plus a viscous
//!   dashpot `-c_n v_n` with `c_n = 2 beta_n sqrt(m_eff k_n)` (`beta_n` the critical damping
//!   ratio, `m_eff = m1 m2 / (m1 + m2)`, the grain's mass against a wall; under
//!   [`NormalModel::Volume`] `k_n` is the contact's tangent stiffness and the dashpot also
//!   resists bending, [`NormalModel`]). By default the dashpot may pull near the end of a contact, as PFC's
//!   default linear model does, so that an isolated collision has the restitution coefficient
//!   `e = exp(-pi beta / sqrt(1 - beta^2))`; [`NormalDamping::NoTension`] clamps `F_n >= 0`.
//! * **Tangential**: a linear spring `k_s` on the accumulated tangential displacement `s`
//!   (m, world frame), rotated into the current contact plane every step (projected and
//!   rescaled to keep its length, as LAMMPS does), a dashpot `c_s = 2 beta_s sqrt(m_eff k_s)`
//!   (Table 1: `beta_s = 0`), and Coulomb slip: `|F_t| <= mu max(F_n, 0)`; on slip `s` is reset
//!   to the displacement that gives the capped force, so that reversal starts elastically.
//! * **Rolling** (spheres only: NOTES, errata on Table 1): PFC's rolling-resistance linear
//!   model, a moment spring `k_r = k_s R^2` on the relative bending rotation with `R` the
//!   effective radius, capped at `mu_r R F_n`.
//!
//! Sign conventions: `normal` is the unit vector from body 1 toward body 2, the relative
//! velocity is that of body 2's contact point minus body 1's, and the force returned acts on
//! body 2 (its opposite on body 1). Everything in the world frame.

use super::DemError;
use crate::lanes::{F, V3};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// What the normal dashpot may do near the end of a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum NormalDamping {
    /// The total normal force may become attractive while the grains still overlap (PFC's
    /// default linear model).
    MayPull,
    /// The total normal force is clamped at zero (no tension).
    NoTension,
}

/// What the normal spring of a block contact acts on. Both act at the overlap's centroid along
/// the contact normal (`geometry::overlap_block_block`); spheres always take the depth.
///
/// # Why two
/// The paper's law ([`NormalModel::Depth`]) is not the gradient of any energy: its magnitude
/// follows the deepest vertex while its point of action follows the overlap's centroid. Rocking
/// on a face, the deepest corner's depth grows with the tilt's magnitude, so the force swells
/// twice per rocking period and, applied at the centroid, feeds the heave and the rocking:
/// undamped, a box rocking on its face gains half its rocking energy in the first period
/// (`dem/tests/rocking.rs`). [`NormalModel::Volume`] is the gradient of a potential. For a
/// block against a wall of normal `n`, with `Omega` the part of the block beyond the plane and
/// `g(x)` the depth of `x` beyond it, take `W = k_v integral_Omega g dV` (a Winkler foundation
/// of modulus `k_v`, N/m^3). A rigid motion `dx = d + w x (x - c)` changes it by
/// `dW = k_v integral_dOmega g (dx . n_out) dS`; `g` vanishes on the cut, so by the divergence
/// theorem (`div dx = 0`, `grad g = -n`) `dW = -k_v integral_Omega n . dx dV`: the force on
/// the block is `k_v V n` and its moment is that force applied at the centroid of `Omega`,
/// exactly what this model applies. The same argument holds for a grain pair whose overlap
/// lies under one face of one grain (a vertex in a face, two faces flat on each other: the
/// normal is then that face's), `g` measured from the face's plane; for edge contacts the
/// normal, an average over the overlap's boundary, is not exactly the potential's.
///
/// # Stiffness
/// `k_v = k_n / A_ref`, with `A_ref = V_g^(2/3)` of the smaller grain of the pair (of the
/// grain, against a wall): a face contact of area `A_ref` (a cube's face) carries the same
/// load at the same depth as under [`NormalModel::Depth`]; a face of area `A` sits at
/// `A_ref / A` of that depth, and a vertex in a face, whose overlap grows as the cube of its
/// depth, sits much deeper (a settled deposit of near-spherical blocks sinks by about 2 % of
/// its height when it changes to this model). The contact's tangent stiffness is
/// `k_n A / A_ref`, `A` the overlap's area: the critical step takes it
/// ([`super::timestep`]), and so does the dashpot, `c_n = 2 beta_n sqrt(m_eff k_n A / A_ref)`,
/// so that `beta_n` is each contact's damping ratio.
///
/// # Dashpot
/// The dashpot is spread over the overlap as the spring is. Its resultant is the dashpot at
/// the centroid; its couple, `-c_n s w_b` with `w_b` the relative spin about axes in the
/// contact plane and `s = A / (4 pi)` the mean square distance from a diameter over a disc
/// of the overlap's area (a square face has `A / 12`), damps rocking, which the dashpot at the centroid alone leaves undamped (a
/// face rocking about its centroid does not move it along the normal). Always dissipative,
/// and a pure couple, so momentum and angular momentum stay conserved.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NormalModel {
    /// `delta` = depth of the deepest point (paper Section 2.2).
    #[default]
    Depth,
    /// `delta` = overlap volume / `A_ref`: a force that derives from a potential.
    Volume,
}

impl NormalModel {
    /// Whether this is the paper's [`NormalModel::Depth`].
    pub fn is_depth(&self) -> bool {
        *self == NormalModel::Depth
    }

    /// The reference area `A_ref` (m^2) of a block of volume `v` (m^3): `v^(2/3)`.
    #[inline]
    pub fn reference_area(v: f64) -> f64 {
        let l = v.cbrt();
        l * l
    }
}

/// Rolling resistance; applied to sphere-sphere and sphere-wall contacts only.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum RollingModel {
    /// No rolling resistance.
    Off,
    /// PFC's rolling-resistance linear model with coefficient `mu_r` (Table 1: 0.2).
    Linear { mu_r: f64 },
}

/// Parameters of the linear contact law (Table 1 units: N/m, dimensionless ratios).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactLaw {
    /// Normal stiffness (N/m).
    pub kn: f64,
    /// What the normal spring of a block contact acts on; left out of files when it is the
    /// paper's, so that files of the default law read and write as before.
    #[serde(default, skip_serializing_if = "NormalModel::is_depth")]
    pub normal_model: NormalModel,
    /// Shear stiffness (N/m).
    pub ks: f64,
    /// Coulomb friction coefficient.
    pub mu: f64,
    /// Normal critical damping ratio, in [0, 1).
    pub beta_n: f64,
    /// Shear critical damping ratio, in [0, 1).
    pub beta_s: f64,
    /// Whether the normal dashpot may pull.
    pub normal_damping: NormalDamping,
    /// Rolling resistance for spheres.
    pub rolling: RollingModel,
}

impl ContactLaw {
    /// Table 1 of the paper: k_n = k_s = 5e5 N/m, damping ratios 0.1 and 0, mu = 0.5, rolling
    /// friction 0.2 (spheres only), dashpot may pull.
    pub fn table1() -> ContactLaw {
        ContactLaw {
            kn: 5.0e5,
            normal_model: NormalModel::Depth,
            ks: 5.0e5,
            mu: 0.5,
            beta_n: 0.1,
            beta_s: 0.0,
            normal_damping: NormalDamping::MayPull,
            rolling: RollingModel::Linear { mu_r: 0.2 },
        }
    }

    /// Checks every parameter, naming the first bad one.
    pub fn validate(&self) -> Result<(), DemError> {
        super::positive("normal stiffness k_n (N/m)", self.kn)?;
        super::non_negative("shear stiffness k_s (N/m)", self.ks)?;
        super::non_negative("friction coefficient mu", self.mu)?;
        for (name, b) in [
            ("normal critical damping ratio beta_n", self.beta_n),
            ("shear critical damping ratio beta_s", self.beta_s),
        ] {
            if !(b.is_finite() && (0.0..1.0).contains(&b)) {
                return Err(DemError::Parameter {
                    name,
                    value: b,
                    allowed: "must lie in [0, 1) (1 is critical damping)",
                });
            }
        }
        if let RollingModel::Linear { mu_r } = self.rolling {
            super::non_negative("rolling friction coefficient mu_r", mu_r)?;
        }
        Ok(())
    }
}

/// Contact history carried from step to step (world frame).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ContactHistory {
    /// Accumulated tangential displacement of body 2 relative to body 1 (m).
    pub shear: DVec3,
    /// Accumulated rolling moment on body 2 (N m).
    pub roll: DVec3,
}

/// Geometry and kinematics of one contact at one step.
#[derive(Debug, Clone, Copy)]
pub struct ContactKinematics {
    /// Unit normal from body 1 toward body 2.
    pub normal: DVec3,
    /// Compression of the normal spring (m), > 0: the overlap depth, or the overlap volume
    /// over `A_ref` ([`NormalModel`]).
    pub depth: f64,
    /// Velocity of body 2's material point at the contact minus body 1's (m/s).
    pub vrel: DVec3,
    /// Angular velocity of body 2 minus body 1 (rad/s), for rolling resistance.
    pub wrel: DVec3,
    /// Effective mass (kg).
    pub m_eff: f64,
    /// Effective rolling radius (m); 0 for contacts without rolling resistance.
    pub r_roll: f64,
    /// Tangent stiffness of the normal spring over `k_n`: 1 under [`NormalModel::Depth`],
    /// `A / A_ref` under [`NormalModel::Volume`]; the normal dashpot's `c_n` takes it.
    pub stiffening: f64,
    /// Spread of the overlap about its centroid (m^2), `A / (4 pi)` (the mean square distance
    /// from a diameter, over a disc of the overlap's area `A`) under [`NormalModel::Volume`],
    /// else 0: the bending couple of the dashpot distributed over the overlap.
    pub spread: f64,
}

/// What a contact exerts on body 2 (body 1 gets the opposite).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactForce {
    /// Force on body 2 at the contact point (N).
    pub force: DVec3,
    /// Pure moment on body 2 (rolling resistance) (N m).
    pub moment: DVec3,
    /// Normal force (N), signed: negative when the dashpot pulls.
    pub fn_: f64,
}

impl ContactLaw {
    /// The force of one contact over a step of `dt` (s), updating its history: the `W = 1`
    /// case of `ContactLaw::evaluate_lanes` (the law over lanes, crate-internal).
    #[inline(always)]
    pub fn evaluate(&self, k: &ContactKinematics, dt: f64, h: &mut ContactHistory) -> ContactForce {
        // One instance per model, so that the depth law's reads neither `stiffening` nor
        // `spread`.
        if self.normal_model == NormalModel::Volume {
            self.evaluate_as::<true>(k, dt, h)
        } else {
            self.evaluate_as::<false>(k, dt, h)
        }
    }

    /// [`ContactLaw::evaluate`] for `VOLUME` = whether the model is [`NormalModel::Volume`].
    #[inline]
    pub(crate) fn evaluate_as<const VOLUME: bool>(
        &self,
        k: &ContactKinematics,
        dt: f64,
        h: &mut ContactHistory,
    ) -> ContactForce {
        let kin = KinematicsLanes {
            normal: k.normal.into(),
            depth: F([k.depth]),
            vrel: k.vrel.into(),
            wrel: k.wrel.into(),
            m_eff: F([k.m_eff]),
            r_roll: F([k.r_roll]),
            stiffening: F([k.stiffening]),
            spread: F([k.spread]),
        };
        let mut hl = HistoryLanes {
            shear: h.shear.into(),
            roll: h.roll.into(),
        };
        let f = self.evaluate_lanes::<1, VOLUME>(&kin, dt, &mut hl);
        h.shear = hl.shear.lane(0);
        h.roll = hl.roll.lane(0);
        ContactForce {
            force: f.force.lane(0),
            moment: f.moment.lane(0),
            fn_: f.fn_.0[0],
        }
    }

    /// The law for `W` contacts at once, lane by lane the same operations in the same order
    /// ([`crate::lanes`]), so each lane gives the bits of [`ContactLaw::evaluate`]. Branches on
    /// a lane's values are selects: both sides are computed where any lane needs the costly
    /// one (the Coulomb and rolling caps), and a division or square root of a side not taken
    /// may be infinite or NaN without harm.
    /// `VOLUME`: whether the law is [`NormalModel::Volume`] (spheres, which always take the
    /// depth, pass `false`).
    #[inline(always)]
    pub(crate) fn evaluate_lanes<const W: usize, const VOLUME: bool>(
        &self,
        k: &KinematicsLanes<W>,
        dt: f64,
        h: &mut HistoryLanes<W>,
    ) -> ForceLanes<W> {
        let n = k.normal;
        let zero = F::splat(0.0);
        let vn = k.vrel.dot(n);
        let mut fn_ = F::splat(self.kn) * k.depth;
        let mut bend = None;
        if self.beta_n > 0.0 {
            let mut mk = k.m_eff * F::splat(self.kn);
            if VOLUME {
                mk = mk * k.stiffening;
            }
            let cn = F::splat(2.0 * self.beta_n) * mk.sqrt();
            fn_ = fn_ - cn * vn;
            if VOLUME {
                // The dashpot spread over the overlap as the spring is: its resultant is the
                // dashpot at the centroid, its couple resists bending (NormalModel).
                let wb = k.wrel - n.scale(k.wrel.dot(n));
                bend = Some(wb.scale(-(cn * k.spread)));
            }
        }
        if self.normal_damping == NormalDamping::NoTension {
            fn_ = fn_.positive_part();
        }
        // Tangential spring: rotate the old displacement into the current plane.
        let vt = k.vrel - n.scale(vn);
        let mut s = rotate_into_plane(h.shear, n) + vt.scale(F::splat(dt));
        let mut ft = s.scale(F::splat(-self.ks));
        let cs = if self.beta_s > 0.0 {
            F::splat(2.0 * self.beta_s) * (k.m_eff * F::splat(self.ks)).sqrt()
        } else {
            zero
        };
        if self.beta_s > 0.0 {
            ft = cs.gt(zero).select3(ft - vt.scale(cs), ft);
        }
        let cap = F::splat(self.mu) * fn_.positive_part();
        let ft2 = ft.length_squared();
        let slip = ft2.gt(cap * cap);
        if slip.any() {
            let capped = ft.scale(cap / ft2.sqrt());
            // The spring displacement that, with the dashpot, gives the capped force.
            let s_slip = if self.ks > 0.0 {
                // One reciprocal per law, not three divisions per contact: the lanes share
                // the divider, which the contact pass keeps busy.
                (capped + vt.scale(cs)).scale(F::splat(-1.0 / self.ks))
            } else {
                V3::default()
            };
            ft = slip.select3(capped, ft);
            s = slip.select3(s_slip, s);
        }
        h.shear = s;
        let mut moment = V3::default();
        let has = k.r_roll.gt(zero);
        if let RollingModel::Linear { mu_r } = self.rolling
            && has.any()
        {
            let kr = F::splat(self.ks) * k.r_roll * k.r_roll;
            let wb = k.wrel - n.scale(k.wrel.dot(n));
            let mut m = rotate_into_plane(h.roll, n) - wb.scale(kr).scale(F::splat(dt));
            let mcap = F::splat(mu_r) * k.r_roll * fn_.positive_part();
            let m2 = m.length_squared();
            let over = m2.gt(mcap * mcap);
            if over.any() {
                m = over.select3(m.scale(mcap / m2.sqrt()), m);
            }
            h.roll = has.select3(m, h.roll);
            moment = has.select3(m, moment);
        }
        if let Some(b) = bend {
            moment = moment + b;
        }
        ForceLanes {
            force: n.scale(fn_) + ft,
            moment,
            fn_,
        }
    }
}

/// [`ContactKinematics`] of `W` contacts.
#[derive(Clone, Copy, Debug)]
pub(crate) struct KinematicsLanes<const W: usize> {
    pub normal: V3<W>,
    pub depth: F<W>,
    pub vrel: V3<W>,
    pub wrel: V3<W>,
    pub m_eff: F<W>,
    pub r_roll: F<W>,
    pub stiffening: F<W>,
    pub spread: F<W>,
}

/// [`ContactHistory`] of `W` contacts.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct HistoryLanes<const W: usize> {
    pub shear: V3<W>,
    pub roll: V3<W>,
}

/// [`ContactForce`] of `W` contacts.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ForceLanes<const W: usize> {
    pub force: V3<W>,
    pub moment: V3<W>,
    pub fn_: F<W>,
}

/// `v` with its component along the unit `n` removed and rescaled to its old length; zero
/// where the projection is lost to rounding (no direction to rescale), `v` where `v` is zero.
#[inline(always)]
fn rotate_into_plane<const W: usize>(v: V3<W>, n: V3<W>) -> V3<W> {
    let l2 = v.length_squared();
    let p = v - n.scale(v.dot(n));
    let p2 = p.length_squared();
    let kept = p2
        .gt(F::splat(1e-24) * l2)
        .select3(p.scale((l2 / p2).sqrt()), V3::default());
    l2.eq(F::splat(0.0)).select3(v, kept)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kin(depth: f64, vrel: DVec3) -> ContactKinematics {
        ContactKinematics {
            normal: DVec3::Z,
            depth,
            vrel,
            wrel: DVec3::ZERO,
            m_eff: 1e-5,
            r_roll: 0.0,
            stiffening: 1.0,
            spread: 0.0,
        }
    }

    /// Over tilts of the old vector from none to large: in the plane, with the old length; a
    /// vector along the normal (no projection left) and a zero one give zero.
    #[test]
    fn rotate_into_plane_keeps_the_length_in_the_plane() {
        let n = DVec3::new(0.2, -0.3, 0.9).normalize();
        let u = n.any_orthonormal_vector();
        for tilt in [0.0, 1e-12, 1e-7, 3e-4, 9.9e-3, 1e-2, 0.03, 0.5] {
            let v = (u + tilt * n) * 2.5e-6;
            let r = rotate_into_plane(V3::<1>::from(v), n.into()).lane(0);
            assert!((r.length() - v.length()).abs() <= 4.0 * f64::EPSILON * v.length());
            assert!(r.dot(n).abs() <= 4.0 * f64::EPSILON * v.length());
        }
        let rip = |v: DVec3| rotate_into_plane(V3::<1>::from(v), n.into()).lane(0);
        assert_eq!(rip(n), DVec3::ZERO);
        assert_eq!(rip(DVec3::ZERO), DVec3::ZERO);
    }

    #[test]
    fn spring_dashpot_and_coulomb_cap_by_hand() {
        let law = ContactLaw {
            beta_n: 0.5,
            ..ContactLaw::table1()
        };
        let mut h = ContactHistory::default();
        // Approaching at 0.1 m/s with 1 um overlap: 0.5 N spring + 2*0.5*sqrt(5)*0.1 dashpot.
        let f = law.evaluate(&kin(1e-6, DVec3::new(0.0, 0.0, -0.1)), 1e-6, &mut h);
        let c = 2.0 * 0.5 * (1e-5f64 * 5e5).sqrt();
        assert!((f.fn_ - (0.5 + c * 0.1)).abs() < 1e-12);
        // Separating fast: the dashpot pulls, unless no tension.
        let f = law.evaluate(&kin(1e-7, DVec3::new(0.0, 0.0, 1.0)), 1e-6, &mut h);
        assert!(f.fn_ < 0.0);
        let nt = ContactLaw {
            normal_damping: NormalDamping::NoTension,
            ..law
        };
        assert_eq!(nt.evaluate(&kin(1e-7, DVec3::Z), 1e-6, &mut h).fn_, 0.0);
        // Sliding: shear spring grows by vt dt until mu F_n caps it.
        let mut h = ContactHistory::default();
        let v = DVec3::new(1e-3, 0.0, 0.0);
        let f = law.evaluate(&kin(1e-6, v), 1e-6, &mut h);
        assert!((f.force.x + 5e5 * 1e-9).abs() < 1e-15);
        for _ in 0..2000 {
            law.evaluate(&kin(1e-6, v), 1e-6, &mut h);
        }
        let f = law.evaluate(&kin(1e-6, v), 1e-6, &mut h);
        assert!((f.force.x + 0.5 * 0.5).abs() < 1e-12, "{:?}", f.force);
        assert!((h.shear.x - 0.25 / 5e5).abs() < 1e-15);
    }

    /// Eight contacts at once give, lane by lane, the bits of eight scalar evaluations, for
    /// every variant of the law, over steps that go through sticking, sliding, the rolling
    /// cap, separation (`F_n < 0`) and zero history.
    #[test]
    fn eight_lanes_give_the_scalar_bits() {
        use crate::lanes::{F, V3};
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let unit = |rng: &mut rand_chacha::ChaCha8Rng| {
            DVec3::new(rng.random(), rng.random(), rng.random()) * 2.0 - DVec3::ONE
        };
        let t1 = ContactLaw::table1();
        let laws = [
            t1,
            ContactLaw {
                normal_damping: NormalDamping::NoTension,
                beta_n: 0.5,
                ..t1
            },
            ContactLaw { beta_s: 0.3, ..t1 },
            ContactLaw {
                ks: 0.0,
                rolling: RollingModel::Off,
                ..t1
            },
        ];
        let (mut slid, mut rolled_cap) = (0, 0);
        for law in laws {
            let mut scalar = [ContactHistory::default(); 8];
            let mut lanes = HistoryLanes::<8>::default();
            for step in 0..60 {
                let mut kin = KinematicsLanes::<8> {
                    normal: V3::default(),
                    depth: F::splat(0.0),
                    vrel: V3::default(),
                    wrel: V3::default(),
                    m_eff: F::splat(0.0),
                    r_roll: F::splat(0.0),
                    stiffening: F::splat(1.0),
                    spread: F::splat(0.0),
                };
                let mut each = Vec::new();
                for (l, hist) in scalar.iter_mut().enumerate() {
                    let k = ContactKinematics {
                        normal: unit(&mut rng).normalize(),
                        depth: 1e-6 * rng.random::<f64>(),
                        vrel: unit(&mut rng) * if l % 2 == 0 { 1e-3 } else { 0.3 },
                        wrel: unit(&mut rng) * 500.0,
                        m_eff: 1e-5 * (0.5 + rng.random::<f64>()),
                        r_roll: if l == 7 { 0.0 } else { 5e-4 },
                        stiffening: 1.0,
                        spread: 0.0,
                    };
                    kin.normal.set(l, k.normal);
                    kin.depth.0[l] = k.depth;
                    kin.vrel.set(l, k.vrel);
                    kin.wrel.set(l, k.wrel);
                    kin.m_eff.0[l] = k.m_eff;
                    kin.r_roll.0[l] = k.r_roll;
                    if step % 20 == 0 && l == 3 {
                        *hist = ContactHistory::default();
                        lanes.shear.set(l, DVec3::ZERO);
                        lanes.roll.set(l, DVec3::ZERO);
                    }
                    each.push(law.evaluate(&k, 1e-6, hist));
                }
                let f = law.evaluate_lanes::<8, false>(&kin, 1e-6, &mut lanes);
                for (l, e) in each.iter().enumerate() {
                    let bits = |v: DVec3| v.to_array().map(f64::to_bits);
                    assert_eq!(bits(f.force.lane(l)), bits(e.force), "{law:?} lane {l}");
                    assert_eq!(bits(f.moment.lane(l)), bits(e.moment));
                    assert_eq!(f.fn_.0[l].to_bits(), e.fn_.to_bits());
                    assert_eq!(bits(lanes.shear.lane(l)), bits(scalar[l].shear));
                    assert_eq!(bits(lanes.roll.lane(l)), bits(scalar[l].roll));
                    let ft = e.force - e.fn_ * kin.normal.lane(l);
                    slid += usize::from(e.fn_ > 0.0 && ft.length() > 0.999 * law.mu * e.fn_);
                    rolled_cap +=
                        usize::from(e.fn_ > 0.0 && e.moment.length() > 0.999 * 0.2 * 5e-4 * e.fn_);
                }
            }
        }
        assert!(
            slid > 100 && rolled_cap > 100,
            "{slid} sliding, {rolled_cap} rolling"
        );
    }

    #[test]
    fn the_normal_model_is_written_only_when_it_is_not_the_papers() {
        let depth = serde_json::to_string(&ContactLaw::table1()).unwrap();
        assert!(!depth.contains("normal_model"), "{depth}");
        let volume = ContactLaw {
            normal_model: NormalModel::Volume,
            ..ContactLaw::table1()
        };
        let text = serde_json::to_string(&volume).unwrap();
        assert!(text.contains("\"normal_model\":\"volume\""), "{text}");
        let back: ContactLaw = serde_json::from_str(&text).unwrap();
        assert_eq!(back, volume);
        let old: ContactLaw = serde_json::from_str(&depth).unwrap();
        assert_eq!(old, ContactLaw::table1());
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = ContactLaw {
            beta_n: 1.0,
            ..ContactLaw::table1()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("beta_n") && e.to_string().contains("[0, 1)"));
        let e = ContactLaw {
            kn: -1.0,
            ..ContactLaw::table1()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("k_n"), "{e}");
    }
}

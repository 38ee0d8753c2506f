//! The contact law, composed of sub-models as in LAMMPS's granular pair style and shared by
//! grain-grain and grain-wall contacts (paper Section 2.2: the linear elastic contact model;
//! Table 1 for the numbers).
//!
//! * **Normal**: a linear spring on the overlap depth, `F_n = k_n delta` (N, with `k_n` in N/m
//!   and `delta` in m), plus a viscous dashpot `-c_n v_n` with `c_n = 2 beta_n sqrt(m_eff k_n)`
//!   (`beta_n` the critical damping ratio, `m_eff = m1 m2 / (m1 + m2)`, the grain's mass
//!   against a wall). By default the dashpot may pull near the end of a contact, as PFC's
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
    /// Overlap depth (m), > 0.
    pub depth: f64,
    /// Velocity of body 2's material point at the contact minus body 1's (m/s).
    pub vrel: DVec3,
    /// Angular velocity of body 2 minus body 1 (rad/s), for rolling resistance.
    pub wrel: DVec3,
    /// Effective mass (kg).
    pub m_eff: f64,
    /// Effective rolling radius (m); 0 for contacts without rolling resistance.
    pub r_roll: f64,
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
    /// The force of one contact over a step of `dt` (s), updating its history.
    #[inline]
    pub fn evaluate(&self, k: &ContactKinematics, dt: f64, h: &mut ContactHistory) -> ContactForce {
        let n = k.normal;
        let vn = k.vrel.dot(n);
        let mut fn_ = self.kn * k.depth;
        if self.beta_n > 0.0 {
            fn_ -= 2.0 * self.beta_n * (k.m_eff * self.kn).sqrt() * vn;
        }
        if self.normal_damping == NormalDamping::NoTension {
            fn_ = fn_.max(0.0);
        }
        // Tangential spring: rotate the old displacement into the current plane.
        let vt = k.vrel - vn * n;
        let mut s = rotate_into_plane(h.shear, n);
        s += vt * dt;
        let mut ft = -self.ks * s;
        let cs = if self.beta_s > 0.0 {
            2.0 * self.beta_s * (k.m_eff * self.ks).sqrt()
        } else {
            0.0
        };
        if cs > 0.0 {
            ft -= cs * vt;
        }
        let cap = self.mu * fn_.max(0.0);
        let ft2 = ft.length_squared();
        if ft2 > cap * cap {
            ft *= cap / ft2.sqrt();
            // The spring displacement that, with the dashpot, gives the capped force.
            s = if self.ks > 0.0 {
                -(ft + cs * vt) / self.ks
            } else {
                DVec3::ZERO
            };
        }
        h.shear = s;
        let mut moment = DVec3::ZERO;
        if let RollingModel::Linear { mu_r } = self.rolling
            && k.r_roll > 0.0
        {
            let kr = self.ks * k.r_roll * k.r_roll;
            let wb = k.wrel - k.wrel.dot(n) * n;
            let mut m = rotate_into_plane(h.roll, n) - kr * wb * dt;
            let mcap = mu_r * k.r_roll * fn_.max(0.0);
            let m2 = m.length_squared();
            if m2 > mcap * mcap {
                m *= mcap / m2.sqrt();
            }
            h.roll = m;
            moment = m;
        }
        ContactForce {
            force: fn_ * n + ft,
            moment,
            fn_,
        }
    }
}

/// `v` with its component along the unit `n` removed and rescaled to its old length.
#[inline]
fn rotate_into_plane(v: DVec3, n: DVec3) -> DVec3 {
    let l2 = v.length_squared();
    if l2 == 0.0 {
        return v;
    }
    let p = v - v.dot(n) * n;
    let p2 = p.length_squared();
    // A projection lost to rounding has no direction to rescale.
    if p2 > 1e-24 * l2 {
        p * (l2 / p2).sqrt()
    } else {
        DVec3::ZERO
    }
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
            let r = rotate_into_plane(v, n);
            assert!((r.length() - v.length()).abs() <= 4.0 * f64::EPSILON * v.length());
            assert!(r.dot(n).abs() <= 4.0 * f64::EPSILON * v.length());
        }
        assert_eq!(rotate_into_plane(n, n), DVec3::ZERO);
        assert_eq!(rotate_into_plane(DVec3::ZERO, n), DVec3::ZERO);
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

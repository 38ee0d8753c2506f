//! Rigid poses: the placement of a body frame in a parent frame.

use glam::{DMat3, DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// A rotation followed by a translation: `x_parent = rot * x_body + pos`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Rotation matrix (orthonormal, right-handed).
    pub rot: DMat3,
    /// Position of the body origin in the parent frame (m).
    pub pos: DVec3,
}

impl Pose {
    /// The identity pose.
    pub const IDENTITY: Pose = Pose {
        rot: DMat3::IDENTITY,
        pos: DVec3::ZERO,
    };

    /// A pose from a unit quaternion and a position (m).
    pub fn new(q: DQuat, pos: DVec3) -> Pose {
        Pose {
            rot: DMat3::from_quat(q),
            pos,
        }
    }

    /// A point of the body in the parent frame.
    #[inline]
    pub fn apply(&self, x: DVec3) -> DVec3 {
        self.rot * x + self.pos
    }

    /// A parent-frame point in the body frame.
    #[inline]
    pub fn apply_inverse(&self, x: DVec3) -> DVec3 {
        self.rot.transpose() * (x - self.pos)
    }

    /// The pose of `other` seen from `self`'s body frame: `self^-1 * other`.
    #[inline]
    pub fn relative(&self, other: &Pose) -> Pose {
        let rt = self.rot.transpose();
        Pose {
            rot: rt * other.rot,
            pos: rt * (other.pos - self.pos),
        }
    }
}

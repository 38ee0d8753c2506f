//! Grain state as a struct of arrays (ARCHITECTURE.md: flat arrays that can be packed and sent,
//! identity in stable ids, not array positions).
//!
//! Every vector is in the world frame; `orientation` maps body to world. Positions are kept
//! inside the box along periodic axes (wrapped at each broad-phase rebuild, so they may stray
//! outside by at most half the Verlet skin in between), and `periods` counts the box lengths
//! crossed, so that the unwrapped position is `position + periods * box length`.
//!
//! Units: m, m/s, rad/s, kg, kg m^2, N, N m.

use crate::geometry::narrow::Odometer;
use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// All grains, one entry per grain in every array.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GrainState {
    /// Stable ids (unique).
    pub id: Vec<u64>,
    /// Index into the [`ShapeLibrary`](super::ShapeLibrary).
    pub shape: Vec<u32>,
    /// Centroid position, wrapped (m).
    pub position: Vec<DVec3>,
    /// Periodic box lengths crossed per axis.
    pub periods: Vec<[i32; 3]>,
    /// Body-to-world rotation, unit quaternion.
    pub orientation: Vec<DQuat>,
    /// Velocity (m/s).
    pub velocity: Vec<DVec3>,
    /// Angular velocity, world frame (rad/s).
    pub angular_velocity: Vec<DVec3>,
    /// Mass (kg).
    pub mass: Vec<f64>,
    /// Principal moments about the body axes (kg m^2).
    pub inertia: Vec<DVec3>,
    /// Total force of the last force evaluation: contacts, walls, gravity, external, local
    /// damping (N).
    pub force: Vec<DVec3>,
    /// Total torque about the centroid of the last force evaluation, world frame (N m).
    pub torque: Vec<DVec3>,
    /// External force slot, added every step (the fluid coupling fills it) (N).
    pub external_force: Vec<DVec3>,
    /// External torque slot, world frame (N m).
    pub external_torque: Vec<DVec3>,
    /// Motion odometers (path length, rotation angle): the narrow phase and the Verlet list
    /// skip work with them.
    pub odometer: Vec<Odometer>,
}

impl GrainState {
    /// Number of grains.
    #[inline]
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// Whether there are no grains.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Checks that every array has one entry per grain.
    pub fn check_lengths(&self) -> Result<(), String> {
        let n = self.id.len();
        let lens = [
            ("shape", self.shape.len()),
            ("position", self.position.len()),
            ("periods", self.periods.len()),
            ("orientation", self.orientation.len()),
            ("velocity", self.velocity.len()),
            ("angular_velocity", self.angular_velocity.len()),
            ("mass", self.mass.len()),
            ("inertia", self.inertia.len()),
            ("force", self.force.len()),
            ("torque", self.torque.len()),
            ("external_force", self.external_force.len()),
            ("external_torque", self.external_torque.len()),
            ("odometer", self.odometer.len()),
        ];
        for (name, len) in lens {
            if len != n {
                return Err(format!("{name} has {len} entries for {n} grains"));
            }
        }
        Ok(())
    }

    /// Translational plus rotational kinetic energy (J).
    pub fn kinetic_energy(&self) -> f64 {
        let mut e = 0.0;
        for k in 0..self.len() {
            e += 0.5 * self.mass[k] * self.velocity[k].length_squared();
            let wb = self.orientation[k].inverse() * self.angular_velocity[k];
            e += 0.5 * (self.inertia[k] * wb * wb).element_sum();
        }
        e
    }

    /// Total linear momentum (kg m/s).
    pub fn momentum(&self) -> DVec3 {
        (0..self.len()).fold(DVec3::ZERO, |p, k| p + self.mass[k] * self.velocity[k])
    }

    /// Angular momentum of grain `k` about its centroid, world frame (kg m^2/s).
    pub fn spin_momentum(&self, k: usize) -> DVec3 {
        let q = self.orientation[k];
        q * (self.inertia[k] * (q.inverse() * self.angular_velocity[k]))
    }

    /// The grains at indices `keep`, in that order, every array alike; ids stay the grains'
    /// own (a part of the state cut out by space, as a domain's share would be).
    pub fn select(&self, keep: &[usize]) -> GrainState {
        fn pick<T: Copy>(v: &[T], keep: &[usize]) -> Vec<T> {
            keep.iter().map(|&k| v[k]).collect()
        }
        GrainState {
            id: pick(&self.id, keep),
            shape: pick(&self.shape, keep),
            position: pick(&self.position, keep),
            periods: pick(&self.periods, keep),
            orientation: pick(&self.orientation, keep),
            velocity: pick(&self.velocity, keep),
            angular_velocity: pick(&self.angular_velocity, keep),
            mass: pick(&self.mass, keep),
            inertia: pick(&self.inertia, keep),
            force: pick(&self.force, keep),
            torque: pick(&self.torque, keep),
            external_force: pick(&self.external_force, keep),
            external_torque: pick(&self.external_torque, keep),
            odometer: pick(&self.odometer, keep),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_selection_keeps_each_grain_whole() {
        let n = 5;
        let f = |k: usize| DVec3::new(k as f64, 2.0 * k as f64, -(k as f64));
        let st = GrainState {
            id: (0..n as u64).map(|k| 10 + k).collect(),
            shape: (0..n as u32).collect(),
            position: (0..n).map(f).collect(),
            periods: (0..n as i32).map(|k| [k, -k, 0]).collect(),
            orientation: (0..n).map(|k| DQuat::from_rotation_z(k as f64)).collect(),
            velocity: (0..n).map(|k| 3.0 * f(k)).collect(),
            angular_velocity: (0..n).map(|k| 4.0 * f(k)).collect(),
            mass: (0..n).map(|k| k as f64 + 0.5).collect(),
            inertia: (0..n).map(|k| 5.0 * f(k)).collect(),
            force: (0..n).map(|k| 6.0 * f(k)).collect(),
            torque: (0..n).map(|k| 7.0 * f(k)).collect(),
            external_force: (0..n).map(|k| 8.0 * f(k)).collect(),
            external_torque: (0..n).map(|k| 9.0 * f(k)).collect(),
            odometer: vec![Odometer::default(); n],
        };
        let keep = [3, 0, 4];
        let part = st.select(&keep);
        part.check_lengths().unwrap();
        assert_eq!(part.id, vec![13, 10, 14]);
        for (j, &k) in keep.iter().enumerate() {
            assert_eq!(part.shape[j], st.shape[k]);
            assert_eq!(part.position[j], st.position[k]);
            assert_eq!(part.periods[j], st.periods[k]);
            assert_eq!(part.orientation[j], st.orientation[k]);
            assert_eq!(part.velocity[j], st.velocity[k]);
            assert_eq!(part.angular_velocity[j], st.angular_velocity[k]);
            assert_eq!(part.mass[j], st.mass[k]);
            assert_eq!(part.inertia[j], st.inertia[k]);
            assert_eq!(part.force[j], st.force[k]);
            assert_eq!(part.torque[j], st.torque[k]);
            assert_eq!(part.external_force[j], st.external_force[k]);
            assert_eq!(part.external_torque[j], st.external_torque[k]);
        }
        assert_eq!(st.select(&[]).len(), 0);
    }
}

//! The narrow phase of one block pair across consecutive steps, with temporal coherence.
//!
//! Each candidate pair keeps a [`PairCache`]: the last contact normal or separating axis (in
//! A's frame), support-vertex hints, and for a separated pair the gap along that axis together
//! with both grains' motion odometers when it was measured. A grain's odometers bound how far
//! any of its points can have moved since (path length of the centroid plus bounding radius
//! times accumulated rotation angle), so while the sum of both grains' bounds stays below the
//! gap, the pair is provably still separated and costs a few flops (PERFORMANCE.md: "keep the
//! separating plane per candidate pair and skip the test while the accumulated relative motion
//! is below the margin"). A touching pair whose overlap is one of the four common contacts of
//! near-spherical blocks keeps its features and takes that contact's exact closed form while
//! its conditions hold: a vertex through a face
//! ([`overlap_vertex_face`](super::overlap_vertex_face)), an edge across an edge
//! ([`overlap_edge_edge`](super::overlap_edge_edge)), a vertex through an edge
//! ([`overlap_vertex_edge`](super::overlap_vertex_edge)) or an edge across a corner
//! ([`overlap_edge_corner`](super::overlap_edge_corner)); in a settled deposit that is 99 % of
//! the overlaps. Any other touching pair re-clips its overlap every step, with only the faces
//! around last step's normal taking part, and the features are identified again from the
//! faces the clipped overlap lies on (or, after a refusal, after a back-off).

use super::gjk::gjk_distance;
use super::overlap_block_block::{Overlap, OverlapScratch, SlabOutcome, overlap_block_block};
use super::overlap_edge_corner::{EdgeCorner, edge_across_corner, find_edge_corner};
use super::overlap_edge_edge::{EdgePair, edge_pair_of_pieces, edge_through_edge, find_edge_edge};
use super::overlap_vertex_edge::{VertexEdge, find_vertex_edge, vertex_in_edge};
use super::overlap_vertex_face::{VertexFace, find_vertex_face, vertex_in_face};
use super::{Polyhedron, Pose};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Motion odometers of one grain: accumulated path length of its centroid (m) and accumulated
/// rotation angle (rad), both non-decreasing. Maintained by the integrator.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometer {
    pub travel: f64,
    pub turn: f64,
}

impl Odometer {
    /// Upper bound on how far any point within `radius` of the centroid has moved since `then`.
    #[inline]
    pub fn moved_since(&self, then: &Odometer, radius: f64) -> f64 {
        (self.travel - then.travel) + radius * (self.turn - then.turn)
    }
}

/// The contact features of a pair's last overlap, when they make it a closed form.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub enum ContactFeature {
    /// None known: the general method runs.
    #[default]
    None,
    /// A vertex of B in a face of A.
    FaceOfA(VertexFace),
    /// A vertex of A in a face of B.
    FaceOfB(VertexFace),
    /// An edge of A across an edge of B.
    EdgeEdge(EdgePair),
    /// A vertex of B through an edge of A.
    EdgeOfA(VertexEdge),
    /// A vertex of A through an edge of B.
    EdgeOfB(VertexEdge),
    /// An edge of A across a corner of B.
    CornerOfB(EdgeCorner),
    /// An edge of B across a corner of A.
    CornerOfA(EdgeCorner),
}

/// What the narrow phase remembers about a candidate pair between steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairCache {
    /// Last contact normal or separating axis, unit, in A's body frame, from A toward B.
    pub axis: DVec3,
    /// Support-vertex hints for A and B.
    pub hints: [u32; 2],
    /// Proven clearance along `axis` at the last test (m); 0 forces a test.
    pub gap: f64,
    /// Odometers of A and B when `gap` was measured.
    pub odo: [Odometer; 2],
    /// The vertex-face contact of the last overlap, if it was one.
    #[serde(default)]
    pub feature: ContactFeature,
    /// General overlaps left before identifying features again: a pair whose contact has no
    /// closed form (or whose closed form was just refused and would be identified again)
    /// keeps its configuration for many steps, and need not pay the identification at each.
    #[serde(default)]
    pub retry: u8,
}

/// General overlaps between identifications after one that found no usable closed form.
const RETRY_AFTER: u8 = 16;

impl PairCache {
    /// A fresh cache for a pair whose B centroid sits at `rel_pos` in A's frame.
    pub fn new(rel_pos: DVec3) -> PairCache {
        let axis = if rel_pos.length_squared() > 0.0 {
            rel_pos.normalize()
        } else {
            DVec3::Z
        };
        PairCache {
            axis,
            hints: [0, 0],
            gap: 0.0,
            odo: [Odometer::default(); 2],
            feature: ContactFeature::None,
            retry: 0,
        }
    }
}

impl PairCache {
    /// True when the pair is provably still separated: the clearance measured at the last test
    /// exceeds how far any point of either grain can have moved since. Callers may check this
    /// before even forming the relative pose.
    #[inline]
    pub fn provably_apart(
        &self,
        radius_a: f64,
        radius_b: f64,
        odo_a: &Odometer,
        odo_b: &Odometer,
    ) -> bool {
        self.gap > 0.0
            && odo_a.moved_since(&self.odo[0], radius_a) + odo_b.moved_since(&self.odo[1], radius_b)
                < self.gap
    }
}

/// Counters of what the narrow phase did (for benchmarks and profiles).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NarrowStats {
    /// Pairs skipped on the motion bound alone.
    pub skipped: u64,
    /// Pairs whose cached axis still separated them.
    pub axis_tests: u64,
    /// GJK calls.
    pub gjk_calls: u64,
    /// Overlaps computed.
    pub overlaps: u64,
    /// Of those, overlaps taken in the vertex-face closed form.
    pub vertex_face: u64,
    /// Of those, overlaps taken in the edge-edge closed form.
    pub edge_edge: u64,
    /// Of those, overlaps taken in the vertex-edge closed form.
    pub vertex_edge: u64,
    /// Of those, overlaps taken in the edge-across-corner closed form.
    pub edge_corner: u64,
}

/// Advances one block pair: B posed by `rel` in A's frame, odometers of both grains now.
/// Returns the overlap in A's frame if the blocks overlap.
#[allow(clippy::too_many_arguments)]
pub fn narrow_block_block(
    a: &Polyhedron,
    b: &Polyhedron,
    rel: &Pose,
    odo_a: &Odometer,
    odo_b: &Odometer,
    cache: &mut PairCache,
    scratch: &mut OverlapScratch,
    stats: &mut NarrowStats,
) -> Option<Overlap> {
    if cache.provably_apart(a.bounding_radius(), b.bounding_radius(), odo_a, odo_b) {
        stats.skipped += 1;
        return None;
    }
    if let Some(o) = closed_form(a, b, rel, &cache.feature) {
        stats.overlaps += 1;
        match cache.feature {
            ContactFeature::EdgeEdge(_) => stats.edge_edge += 1,
            ContactFeature::EdgeOfA(_) | ContactFeature::EdgeOfB(_) => stats.vertex_edge += 1,
            ContactFeature::CornerOfA(_) | ContactFeature::CornerOfB(_) => stats.edge_corner += 1,
            ContactFeature::FaceOfA(_) | ContactFeature::FaceOfB(_) | ContactFeature::None => {
                stats.vertex_face += 1
            }
        }
        cache.axis = o.normal;
        cache.gap = 0.0;
        return Some(o);
    }
    let refused = std::mem::take(&mut cache.feature);
    match overlap_block_block(a, b, rel, cache.axis, &mut cache.hints, scratch) {
        SlabOutcome::Overlapping(o) => {
            stats.overlaps += 1;
            cache.axis = o.normal;
            cache.gap = 0.0;
            if cache.retry > 0 {
                cache.retry -= 1;
            } else {
                let found = feature_of(a, b, rel, &o, cache.hints, scratch.piece_faces());
                if found == ContactFeature::None || found == refused {
                    cache.retry = RETRY_AFTER;
                } else {
                    cache.feature = found;
                }
            }
            Some(o)
        }
        SlabOutcome::Separated { gap } => {
            stats.axis_tests += 1;
            cache.gap = gap;
            cache.odo = [*odo_a, *odo_b];
            None
        }
        SlabOutcome::NoVolume => {
            // The cached axis no longer separates: ask GJK for the best one, then measure the
            // exact clearance along it.
            stats.gjk_calls += 1;
            let g = gjk_distance(a, b, rel, cache.axis, &mut cache.hints, 1e-6);
            cache.axis = g.axis;
            cache.gap = 0.0;
            if !g.intersecting
                && let SlabOutcome::Separated { gap } =
                    overlap_block_block(a, b, rel, g.axis, &mut cache.hints, scratch)
            {
                cache.gap = gap;
                cache.odo = [*odo_a, *odo_b];
            }
            None
        }
    }
}

/// The pose of A in B's frame, from B's in A's.
#[inline]
fn inverse(rel: &Pose) -> Pose {
    let rot = rel.rot.transpose();
    Pose {
        rot,
        pos: -(rot * rel.pos),
    }
}

/// An overlap found in B's frame (normal from B toward A), in A's frame.
#[inline]
fn from_b(rel: &Pose, o: Overlap) -> Overlap {
    Overlap {
        centroid: rel.apply(o.centroid),
        normal: -(rel.rot * o.normal),
        ..o
    }
}

/// The overlap by the closed form of the cached contact features, in A's frame, if its
/// conditions hold.
#[inline]
fn closed_form(a: &Polyhedron, b: &Polyhedron, rel: &Pose, f: &ContactFeature) -> Option<Overlap> {
    match f {
        ContactFeature::None => None,
        ContactFeature::FaceOfA(vf) => vertex_in_face(a, b, rel, vf),
        ContactFeature::EdgeEdge(e) => edge_through_edge(a, b, rel, e),
        ContactFeature::FaceOfB(vf) => Some(from_b(rel, vertex_in_face(b, a, &inverse(rel), vf)?)),
        ContactFeature::EdgeOfA(ve) => vertex_in_edge(a, b, rel, ve),
        ContactFeature::EdgeOfB(ve) => Some(from_b(rel, vertex_in_edge(b, a, &inverse(rel), ve)?)),
        ContactFeature::CornerOfB(ec) => edge_across_corner(a, b, rel, ec),
        ContactFeature::CornerOfA(ec) => {
            Some(from_b(rel, edge_across_corner(b, a, &inverse(rel), ec)?))
        }
    }
}

/// The closed-form contact behind the general overlap `o`, if it is one: by the faces its
/// boundary lies on (`pieces`, of A and of B), a vertex in an edge, an edge across an edge or
/// an edge across a corner; else by its normal, a face of A whose normal is `o`'s, a face of B
/// whose normal is its opposite, or an edge of each whose faces' normals bracket it.
fn feature_of(
    a: &Polyhedron,
    b: &Polyhedron,
    rel: &Pose,
    o: &Overlap,
    hints: [u32; 2],
    pieces: (&[u32], &[u32]),
) -> ContactFeature {
    let (on_a, on_b) = pieces;
    if on_a.len() == 2 && on_b.len() > 2 {
        if let Some(ve) = find_vertex_edge(a, b, on_a, on_b) {
            return ContactFeature::EdgeOfA(ve);
        }
        if let Some(ec) = find_edge_corner(a, b, on_a, on_b) {
            return ContactFeature::CornerOfB(ec);
        }
    }
    if on_a.len() == 2
        && on_b.len() == 2
        && let Some(e) = edge_pair_of_pieces(a, b, on_a, on_b)
    {
        return ContactFeature::EdgeEdge(e);
    }
    if on_b.len() == 2 && on_a.len() > 2 {
        if let Some(ve) = find_vertex_edge(b, a, on_b, on_a) {
            return ContactFeature::EdgeOfB(ve);
        }
        if let Some(ec) = find_edge_corner(b, a, on_b, on_a) {
            return ContactFeature::CornerOfA(ec);
        }
    }
    let near_a = a.support_from(o.normal, hints[0]);
    if let Some(vf) = find_vertex_face(a, b, rel, o.normal, near_a, hints[1]) {
        return ContactFeature::FaceOfA(vf);
    }
    let inv = inverse(rel);
    let nb = rel.rot.transpose() * -o.normal;
    let near_b = b.support_from(nb, hints[1]);
    if let Some(vf) = find_vertex_face(b, a, &inv, nb, near_b, hints[0]) {
        return ContactFeature::FaceOfB(vf);
    }
    match find_edge_edge(a, b, rel, o.normal, near_a, near_b) {
        Some(e) => ContactFeature::EdgeEdge(e),
        None => ContactFeature::None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::testing::{
        agrees_with_general, general_overlap, pushed_into_contact, random_block, random_rotation,
        random_unit,
    };
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// B's odometer along a prescribed path, kept as the integrator keeps it.
    #[derive(Default)]
    struct Path {
        odo: Odometer,
        at: Option<(DVec3, glam::DQuat)>,
    }

    impl Path {
        /// Moves B to `pos`, turned by `q`, and returns its pose.
        fn to(&mut self, pos: DVec3, q: glam::DQuat) -> Pose {
            if let Some((p0, q0)) = self.at {
                self.odo.travel += (pos - p0).length();
                self.odo.turn += (q * q0.inverse()).to_axis_angle().1.abs();
            }
            self.at = Some((pos, q));
            Pose::new(q, pos)
        }
    }

    /// Moving pairs through approach, contact and separation: the cached narrow phase must
    /// give exactly what a fresh computation gives at every step.
    #[test]
    fn cached_narrow_phase_equals_fresh_evaluation_along_trajectories() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let r = 1e-3;
        let (mut skipped, mut touching_steps, mut closed) = (0, 0, 0);
        for k in 0..20 {
            let a = random_block(k, 40, r);
            let b = random_block(k + 77, 40, r);
            let u = random_unit(&mut rng);
            let q0 = random_rotation(&mut rng);
            let spin = random_unit(&mut rng) * 2e-4; // rad per step
            let mut cache = PairCache::new(u);
            let mut scratch = OverlapScratch::new();
            let mut fresh = OverlapScratch::new();
            let mut stats = NarrowStats::default();
            let odo_a = Odometer::default();
            let mut path = Path::default();
            let steps = 400;
            for step in 0..steps {
                // B approaches from 2.3 r to 1.8 r centre distance and back, turning.
                let s = step as f64 / steps as f64;
                let dist = r * (2.3 - 1.0 * (std::f64::consts::PI * s).sin());
                let pos = u * dist;
                let q = glam::DQuat::from_scaled_axis(spin * step as f64) * q0;
                let rel = path.to(pos, q);
                let got = narrow_block_block(
                    &a,
                    &b,
                    &rel,
                    &odo_a,
                    &path.odo,
                    &mut cache,
                    &mut scratch,
                    &mut stats,
                );
                let mut h = [0, 0];
                let reference = match overlap_block_block(&a, &b, &rel, u, &mut h, &mut fresh) {
                    SlabOutcome::Overlapping(o) => Some(o),
                    _ => None,
                };
                match (got, reference) {
                    (Some(x), Some(y)) => {
                        touching_steps += 1;
                        assert!((x.volume - y.volume).abs() <= 1e-9 * y.volume);
                        assert!((x.centroid - y.centroid).length() <= 1e-12);
                        assert!((x.normal - y.normal).length() <= 1e-9);
                    }
                    (None, None) => {}
                    (x, y) => panic!("pair {k} step {step}: cached {x:?} fresh {y:?}"),
                }
            }
            skipped += stats.skipped;
            closed += stats.vertex_face + stats.edge_edge + stats.vertex_edge + stats.edge_corner;
        }
        assert!(touching_steps > 1000, "{touching_steps}");
        assert!(skipped > 1000, "the motion bound must skip work: {skipped}");
        // Both ways of computing a touching pair take part: the closed forms (rare here: these
        // overlaps reach 0.35 of a radius), and the general clipping.
        assert!(
            closed > 0 && closed < touching_steps,
            "{closed} of {touching_steps} in closed form"
        );
        eprintln!(
            "touching steps {touching_steps} ({closed} in closed form), skipped tests {skipped}"
        );
    }

    /// Shallow contacts of a settled deposit's kind (depths up to 3e-3 of the radius) while B
    /// turns: the features change, every closed form takes part, and the cached narrow phase
    /// must still give at every step what the general method gives afresh.
    #[test]
    fn shallow_contacts_use_every_closed_form_and_equal_the_general_method() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let r = 1e-3;
        let mut total = NarrowStats::default();
        let mut touching_steps = 0;
        let mut fresh = OverlapScratch::new();
        for k in 0..60 {
            let a = random_block(k, 47, r);
            let b = random_block(k + 300, 47, r);
            let u = random_unit(&mut rng);
            let q0 = random_rotation(&mut rng);
            let spin = random_unit(&mut rng) * 1e-3; // rad per step
            // Where they touch along u at the start.
            let rot0 = glam::DMat3::from_quat(q0);
            let hi = pushed_into_contact(&a, &b, rot0, u, 0.0, &mut fresh)
                .pos
                .dot(u);
            let mut cache = PairCache::new(u);
            let mut scratch = OverlapScratch::new();
            let mut stats = NarrowStats::default();
            let odo_a = Odometer::default();
            let mut path = Path::default();
            for step in 0..300 {
                let s = step as f64 / 300.0;
                let depth = 3e-3 * r * (std::f64::consts::PI * s).sin() - 2e-4 * r;
                let pos = u * (hi - depth);
                let q = glam::DQuat::from_scaled_axis(spin * step as f64) * q0;
                let rel = path.to(pos, q);
                let got = narrow_block_block(
                    &a,
                    &b,
                    &rel,
                    &odo_a,
                    &path.odo,
                    &mut cache,
                    &mut scratch,
                    &mut stats,
                );
                let reference = general_overlap(&a, &b, &rel, u, &mut fresh);
                if agrees_with_general(got, reference, false, &format!("pair {k} step {step}")) {
                    touching_steps += 1;
                }
            }
            total.overlaps += stats.overlaps;
            total.vertex_face += stats.vertex_face;
            total.edge_edge += stats.edge_edge;
            total.vertex_edge += stats.vertex_edge;
            total.edge_corner += stats.edge_corner;
        }
        eprintln!("{touching_steps} touching steps: {total:?}");
        assert!(
            total.vertex_face > 0
                && total.edge_edge > 0
                && total.vertex_edge > 0
                && total.edge_corner > 0,
            "every closed form takes part: {total:?}"
        );
        let closed = total.vertex_face + total.edge_edge + total.vertex_edge + total.edge_corner;
        assert!(
            closed < total.overlaps,
            "the general method takes part: {total:?}"
        );
    }
}

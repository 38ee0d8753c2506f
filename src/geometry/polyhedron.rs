//! Convex polyhedra with triangular facets (paper Section 2.2: PFC rigid blocks).
//!
//! A [`Polyhedron`] stores its vertices, outward triangular faces with their planes, and the
//! vertex adjacency that hill-climbing support queries walk. Invariant: every vertex lies on or
//! below every face plane (`n_f . v <= d_f` up to round-off), faces are counter-clockwise seen
//! from outside, and each edge is shared by exactly two faces.
//!
//! Every polyhedron also carries its exact mass properties ([`MassProperties`], per unit density)
//! in the frame it is stored in. [`Polyhedron::convex_hull`] and [`Polyhedron::from_mesh`] keep
//! the input frame; [`Polyhedron::principal`] and [`Polyhedron::to_principal`] move the body to
//! its principal frame (centroid at the origin, axes along the principal axes of inertia, moments
//! ascending), which is how grains are stored, and return the [`Pose`] that places it back.

use super::Pose;
use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

use super::mass::MassProperties;

/// Error building a polyhedron from points or a mesh.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// Fewer than four points, or all points (nearly) coplanar: no volume.
    #[error("degenerate point set: {0}")]
    Degenerate(String),
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate {value:?}")]
    NonFinite { index: usize, value: [f64; 3] },
    /// A face refers to a vertex that does not exist.
    #[error(
        "face {face} refers to vertex {index}, but there are only {vertex_count} vertices \
         (indices must be below {vertex_count})"
    )]
    IndexOutOfRange {
        face: usize,
        index: u32,
        vertex_count: usize,
    },
    /// A face with a repeated vertex or (nearly) collinear corners.
    #[error(
        "face {face} {vertices:?} has zero area ({area:e} m^2); every face needs three distinct, \
         non-collinear corners"
    )]
    ZeroAreaFace {
        face: usize,
        vertices: [u32; 3],
        area: f64,
    },
    /// A directed edge whose reverse no face traverses: the mesh has a hole there.
    #[error(
        "the mesh is open: edge {from}->{to} of face {face} has no neighbouring face traversing \
         {to}->{from}; a closed mesh has every edge shared by exactly two faces"
    )]
    OpenMesh { from: u32, to: u32, face: usize },
    /// Two faces traverse the same edge in the same direction: their orientations disagree (or
    /// more than two faces share the edge).
    #[error(
        "faces {first} and {second} both traverse edge {from}->{to}: neighbouring faces must \
         traverse a shared edge in opposite directions (consistent orientation), and an edge \
         belongs to exactly two faces"
    )]
    InconsistentOrientation {
        from: u32,
        to: u32,
        first: usize,
        second: usize,
    },
    /// A vertex that no face uses (it would be a dead end for adjacency walks).
    #[error("vertex {index} is used by no face; remove it")]
    UnusedVertex { index: usize },
    /// Two vertices at the same place.
    #[error(
        "vertices {first} and {second} coincide ({distance:e} m apart): every vertex must be \
         distinct"
    )]
    DuplicateVertex {
        first: usize,
        second: usize,
        distance: f64,
    },
    /// A closed, oriented mesh that is not one sphere-like surface (several pieces, or a handle).
    #[error(
        "the mesh has Euler characteristic V - E + F = {euler}: a convex body's surface is one \
         piece without handles (V - E + F = 2)"
    )]
    Topology { euler: i64 },
    /// Consistently oriented but clockwise seen from outside.
    #[error(
        "the mesh is inside out (signed volume {volume:e} m^3): faces must be counter-clockwise \
         seen from outside; reverse the vertex order of every face"
    )]
    InsideOut { volume: f64 },
    /// A vertex lies above the plane of a face: the body is not convex.
    #[error(
        "the mesh is not convex: vertex {vertex} lies {height:e} m above the plane of face \
         {face} (allowed: {tolerance:e} m); every vertex must lie on or below every face plane"
    )]
    NonConvex {
        vertex: usize,
        face: usize,
        height: f64,
        tolerance: f64,
    },
}

/// A closed convex polyhedron with triangular faces.
///
/// Around every vertex `v`, the neighbours and the faces run counter-clockwise seen from
/// outside, and face `k` of `v` is `(v, neighbors(v)[k], neighbors(v)[k + 1])` (indices
/// cyclic), so that walks around a vertex need no search. Files written before this order
/// was kept are put in it when read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self")]
pub struct Polyhedron {
    vertices: Vec<DVec3>,
    faces: Vec<[u32; 3]>,
    /// Unit outward normal per face.
    normals: Vec<DVec3>,
    /// Plane offset per face: the face plane is `normal . x = offset`.
    offsets: Vec<f64>,
    /// CSR adjacency: neighbours of vertex `v` are `adj[adj_start[v]..adj_start[v + 1]]`,
    /// in cyclic order.
    adj_start: Vec<u32>,
    adj: Vec<u32>,
    /// CSR incidence: faces around vertex `v`, in the neighbours' cyclic order.
    vf_start: Vec<u32>,
    vf: Vec<u32>,
    /// Largest distance of a vertex from the origin (m).
    bounding_radius: f64,
    /// Exact volume, centroid, inertia about the centroid and area in the stored frame.
    mass: MassProperties,
    /// Principal moments per unit density (m^5), ascending.
    principal_moments: DVec3,
    /// Principal axes (columns) in the stored frame, right-handed, matching the moments.
    principal_axes: DMat3,
    /// Volume-equivalent diameter (m).
    equivalent_diameter: f64,
    /// Wadell sphericity, in (0, 1].
    sphericity: f64,
}

impl Serialize for Polyhedron {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        Polyhedron::serialize(self, s)
    }
}

impl<'de> Deserialize<'de> for Polyhedron {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Polyhedron, D::Error> {
        Polyhedron::deserialize(d)?
            .ordered_around_vertices()
            .map_err(|e| serde::de::Error::custom(format!("polyhedron: {e}")))
    }
}

impl Polyhedron {
    /// The convex hull of `points` (m), in the points' own frame.
    pub fn convex_hull(points: &[DVec3]) -> Result<Polyhedron, GeometryError> {
        for (index, p) in points.iter().enumerate() {
            if !p.is_finite() {
                return Err(GeometryError::NonFinite {
                    index,
                    value: p.to_array(),
                });
            }
        }
        if points.len() < 4 {
            return Err(GeometryError::Degenerate(format!(
                "{} points cannot enclose a volume (at least 4 needed)",
                points.len()
            )));
        }
        let (vertices, faces) = hull_mesh(points)?;
        Polyhedron::from_convex_mesh(vertices, faces)
    }

    /// The convex hull of `points` (m), moved to its principal frame, with the frame change that
    /// places it back over the points: `frame.apply(body vertex)` is a hull vertex of `points`.
    pub fn principal(points: &[DVec3]) -> Result<(Polyhedron, Pose), GeometryError> {
        Polyhedron::convex_hull(points)?.to_principal()
    }

    /// This body moved to its principal frame: centroid at the origin, axes along the principal
    /// axes with moments ascending along x, y, z. Faces keep their indices and orientation (the
    /// map is a proper rotation). Returns the frame change back to the current frame. It fails
    /// only if round-off in the motion makes a face of a barely valid body lose its area.
    pub fn to_principal(&self) -> Result<(Polyhedron, Pose), GeometryError> {
        let frame = Pose {
            rot: self.principal_axes,
            pos: self.mass.centroid,
        };
        let vertices = self
            .vertices
            .iter()
            .map(|&v| frame.apply_inverse(v))
            .collect();
        let body = Polyhedron::from_convex_mesh(vertices, self.faces.clone())?;
        Ok((body, frame))
    }

    /// A polyhedron from a closed convex triangle mesh given with outward (counter-clockwise)
    /// faces. Topology and convexity are trusted here; use a validating constructor for user
    /// input.
    pub(crate) fn from_convex_mesh(
        vertices: Vec<DVec3>,
        faces: Vec<[u32; 3]>,
    ) -> Result<Polyhedron, GeometryError> {
        let nv = vertices.len();
        let mass = MassProperties::of_mesh(&vertices, &faces);
        // Measured from the centroid, so that a small body far from the origin is not flat.
        let extent = vertices
            .iter()
            .map(|v| (*v - mass.centroid).length())
            .fold(0.0, f64::max);
        // A flat or inside-out hull has no positive volume.
        let volume = mass.volume;
        if volume.is_nan() || volume <= 1e-9 * extent.powi(3) {
            return Err(GeometryError::Degenerate(format!(
                "the points span no volume (hull volume {volume:e} m^3 for extent {extent:e} m): \
                 they are coplanar or collinear"
            )));
        }
        let mut normals = Vec::with_capacity(faces.len());
        let mut offsets = Vec::with_capacity(faces.len());
        for f in &faces {
            let [a, b, c] = f.map(|i| vertices[i as usize]);
            let n = (b - a).cross(c - a);
            let len = n.length();
            if len <= 0.0 || !len.is_finite() {
                return Err(GeometryError::Degenerate(format!(
                    "face {f:?} has zero area"
                )));
            }
            let n = n / len;
            normals.push(n);
            offsets.push(n.dot((a + b + c) / 3.0));
        }
        let mut nbrs: Vec<Vec<u32>> = vec![Vec::new(); nv];
        let mut vfs: Vec<Vec<u32>> = vec![Vec::new(); nv];
        for (fi, f) in faces.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                if !nbrs[a as usize].contains(&b) {
                    nbrs[a as usize].push(b);
                }
                if !nbrs[b as usize].contains(&a) {
                    nbrs[b as usize].push(a);
                }
                vfs[a as usize].push(fi as u32);
            }
        }
        let (adj_start, adj) = csr(&nbrs);
        let (vf_start, vf) = csr(&vfs);
        let bounding_radius = vertices.iter().map(|v| v.length()).fold(0.0, f64::max);
        let (principal_moments, principal_axes) = mass.principal();
        Polyhedron {
            equivalent_diameter: mass.equivalent_diameter(),
            sphericity: mass.sphericity(),
            mass,
            principal_moments,
            principal_axes,
            vertices,
            faces,
            normals,
            offsets,
            adj_start,
            adj,
            vf_start,
            vf,
            bounding_radius,
        }
        .ordered_around_vertices()
        .map_err(GeometryError::Degenerate)
    }

    /// The same body with each vertex's neighbours and faces in cyclic order (the type's
    /// invariant), derived from the faces; an error names a vertex whose faces do not close
    /// one fan around it.
    fn ordered_around_vertices(mut self) -> Result<Polyhedron, String> {
        let nv = self.vertices.len();
        if self.adj_start.len() != nv + 1 || self.vf_start.len() != nv + 1 {
            return Err(format!(
                "adjacency for {} and incidence for {} vertices, but {nv} vertices",
                self.adj_start.len().saturating_sub(1),
                self.vf_start.len().saturating_sub(1)
            ));
        }
        let mut fan = Vec::new();
        for v in 0..nv {
            let (a0, a1) = (self.adj_start[v] as usize, self.adj_start[v + 1] as usize);
            let (f0, f1) = (self.vf_start[v] as usize, self.vf_start[v + 1] as usize);
            let ranges_ok = a0 < a1 && a1 <= self.adj.len() && f0 < f1 && f1 <= self.vf.len();
            if !ranges_ok || a1 - a0 != f1 - f0 {
                return Err(format!(
                    "vertex {v} has neighbours {a0}..{a1} and faces {f0}..{f1}: a vertex of a \
                     closed mesh has as many of each, at least one"
                ));
            }
            // Each face (v, a, b), counter-clockwise, links a to b.
            fan.clear();
            for &f in &self.vf[f0..f1] {
                let t = self.faces.get(f as usize).copied().unwrap_or([u32::MAX; 3]);
                let Some(i) = t.iter().position(|&x| x as usize == v) else {
                    return Err(format!("face {f} listed at vertex {v} does not contain it"));
                };
                fan.push((t[(i + 1) % 3], t[(i + 2) % 3], f));
            }
            // Starting from the lowest neighbour, so that one body has one description.
            let start = fan.iter().copied().min_by_key(|l| l.0).unwrap_or(fan[0]);
            let mut at = start;
            for k in 0..fan.len() {
                self.adj[a0 + k] = at.0;
                self.vf[f0 + k] = at.2;
                let mut next = fan.iter().filter(|l| l.0 == at.1);
                let (Some(&n), None) = (next.next(), next.next()) else {
                    return Err(format!(
                        "the faces at vertex {v} do not form one fan: not exactly one of \
                         them continues from vertex {}",
                        at.1
                    ));
                };
                at = n;
            }
            if at != start || {
                let mut seen: Vec<u32> = self.vf[f0..f1].to_vec();
                seen.sort_unstable();
                seen.windows(2).any(|w| w[0] == w[1])
            } {
                return Err(format!("the faces at vertex {v} do not close one fan"));
            }
        }
        Ok(self)
    }

    /// Vertices (m).
    #[inline]
    pub fn vertices(&self) -> &[DVec3] {
        &self.vertices
    }

    /// Triangular faces, counter-clockwise seen from outside.
    #[inline]
    pub fn faces(&self) -> &[[u32; 3]] {
        &self.faces
    }

    /// The corners of face `f` (m), counter-clockwise seen from outside.
    #[inline]
    pub fn face_corners(&self, f: u32) -> [DVec3; 3] {
        let [i, j, k] = self.faces[f as usize];
        let v = &self.vertices;
        [v[i as usize], v[j as usize], v[k as usize]]
    }

    /// Unit outward face normals.
    #[inline]
    pub fn normals(&self) -> &[DVec3] {
        &self.normals
    }

    /// Face plane offsets (m): face `f` lies in `normals[f] . x = offsets[f]`.
    #[inline]
    pub fn offsets(&self) -> &[f64] {
        &self.offsets
    }

    /// Vertices adjacent to vertex `v` along an edge.
    #[inline]
    pub fn neighbors(&self, v: u32) -> &[u32] {
        &self.adj[self.adj_start[v as usize] as usize..self.adj_start[v as usize + 1] as usize]
    }

    /// Faces incident to vertex `v`.
    #[inline]
    pub fn vertex_faces(&self, v: u32) -> &[u32] {
        &self.vf[self.vf_start[v as usize] as usize..self.vf_start[v as usize + 1] as usize]
    }

    /// Largest vertex distance from the origin (m): the bounding sphere about the origin.
    #[inline]
    pub fn bounding_radius(&self) -> f64 {
        self.bounding_radius
    }

    /// Volume (m^3).
    #[inline]
    pub fn volume(&self) -> f64 {
        self.mass.volume
    }

    /// Surface area (m^2).
    #[inline]
    pub fn surface_area(&self) -> f64 {
        self.mass.area
    }

    /// Centroid in the stored frame (m): zero to round-off for a body in its principal frame.
    #[inline]
    pub fn centroid(&self) -> DVec3 {
        self.mass.centroid
    }

    /// Inertia tensor about the centroid in the stored frame's axes, per unit density (m^5):
    /// diagonal to round-off for a body in its principal frame.
    #[inline]
    pub fn inertia(&self) -> DMat3 {
        self.mass.inertia
    }

    /// All mass properties at once, per unit density.
    #[inline]
    pub fn mass_properties(&self) -> &MassProperties {
        &self.mass
    }

    /// Principal moments of inertia per unit density (m^5), ascending. Multiply by the density
    /// (kg/m^3) for kg m^2.
    #[inline]
    pub fn principal_moments(&self) -> DVec3 {
        self.principal_moments
    }

    /// Principal axes as the columns of a right-handed rotation, in the stored frame (about the
    /// identity for a body in its principal frame, up to a choice among equal moments).
    #[inline]
    pub fn principal_axes(&self) -> DMat3 {
        self.principal_axes
    }

    /// Volume-equivalent diameter `(6 V / pi)^(1/3)` (m).
    #[inline]
    pub fn equivalent_diameter(&self) -> f64 {
        self.equivalent_diameter
    }

    /// Wadell sphericity `pi^(1/3) (6 V)^(2/3) / A`, in (0, 1].
    #[inline]
    pub fn sphericity(&self) -> f64 {
        self.sphericity
    }
}

/// Vertices and outward triangles of the convex hull of `points` (parry's quickhull).
pub(crate) fn hull_mesh(points: &[DVec3]) -> Result<(Vec<DVec3>, Vec<[u32; 3]>), GeometryError> {
    let pts: Vec<parry3d_f64::math::Vector> = points
        .iter()
        .map(|p| parry3d_f64::math::Vector::new(p.x, p.y, p.z))
        .collect();
    let (hv, hf) = parry3d_f64::transformation::try_convex_hull(&pts)
        .map_err(|e| GeometryError::Degenerate(format!("convex hull failed: {e}")))?;
    Ok((hv.iter().map(|p| DVec3::new(p.x, p.y, p.z)).collect(), hf))
}

fn csr(lists: &[Vec<u32>]) -> (Vec<u32>, Vec<u32>) {
    let mut start = Vec::with_capacity(lists.len() + 1);
    let mut flat = Vec::new();
    start.push(0);
    for l in lists {
        flat.extend_from_slice(l);
        start.push(flat.len() as u32);
    }
    (start, flat)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Around every vertex of a random hull, face k is (v, neighbour k, neighbour k + 1)
    /// in its own counter-clockwise order; a file with the old, unordered lists is read back
    /// into that order, and one whose faces do not close a fan is refused.
    #[test]
    fn neighbours_and_faces_run_around_each_vertex() {
        let p = crate::geometry::testing::random_block(3, 47, 1e-3);
        for v in 0..p.vertices().len() as u32 {
            let (nb, vf) = (p.neighbors(v), p.vertex_faces(v));
            assert_eq!(nb.len(), vf.len());
            for k in 0..nb.len() {
                let t = p.faces()[vf[k] as usize];
                let i = t.iter().position(|&x| x == v).unwrap();
                assert_eq!(
                    (t[(i + 1) % 3], t[(i + 2) % 3]),
                    (nb[k], nb[(k + 1) % nb.len()])
                );
            }
        }
        let mut scrambled = p.clone();
        for v in 0..p.vertices().len() {
            let (a0, a1) = (p.adj_start[v] as usize, p.adj_start[v + 1] as usize);
            scrambled.adj[a0..a1].reverse();
            let (f0, f1) = (p.vf_start[v] as usize, p.vf_start[v + 1] as usize);
            scrambled.vf[f0..f1].rotate_left(1);
        }
        assert!(scrambled != p);
        let back: Polyhedron =
            serde_json::from_str(&serde_json::to_string(&scrambled).unwrap()).unwrap();
        assert!(back == p, "read back in another order");
        let mut broken = p.clone();
        broken.vf.swap(0, p.vf.len() - 1);
        let err = serde_json::from_str::<Polyhedron>(&serde_json::to_string(&broken).unwrap())
            .unwrap_err()
            .to_string();
        assert!(err.contains("does not contain it"), "{err}");
    }

    #[test]
    fn hull_of_cube_corners_has_twelve_outward_triangles() {
        let mut pts = Vec::new();
        for i in 0..8 {
            pts.push(DVec3::new(
                (i & 1) as f64 - 0.5,
                ((i >> 1) & 1) as f64 - 0.5,
                ((i >> 2) & 1) as f64 - 0.5,
            ));
        }
        pts.push(DVec3::ZERO); // an interior point is dropped
        let p = Polyhedron::convex_hull(&pts).unwrap();
        assert_eq!(p.vertices().len(), 8);
        assert_eq!(p.faces().len(), 12);
        for (n, d) in p.normals().iter().zip(p.offsets()) {
            assert!(
                (d - 0.5).abs() < 1e-12,
                "outward plane at 0.5, got {d} for {n}"
            );
            for v in p.vertices() {
                assert!(n.dot(*v) <= d + 1e-12);
            }
        }
        for v in 0..8 {
            assert!(p.neighbors(v).len() >= 3);
        }
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        let flat: Vec<DVec3> = (0..10)
            .map(|i| DVec3::new(i as f64, (i * i) as f64, 0.0))
            .collect();
        assert!(matches!(
            Polyhedron::convex_hull(&flat),
            Err(GeometryError::Degenerate(_))
        ));
        let few = [DVec3::ZERO, DVec3::X, DVec3::Y];
        assert!(Polyhedron::convex_hull(&few).is_err());
        let nan = [
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            DVec3::new(0.0, 0.0, f64::NAN),
        ];
        assert!(matches!(
            Polyhedron::convex_hull(&nan),
            Err(GeometryError::NonFinite { index: 3, .. })
        ));
    }
}

//! Convex polyhedra with triangular facets (paper Section 2.2: PFC rigid blocks).
//!
//! A [`Polyhedron`] stores its vertices, outward triangular faces with their planes, and the
//! vertex adjacency that hill-climbing support queries walk. Invariant: every vertex lies on or
//! below every face plane (`n_f . v <= d_f` up to round-off), faces are counter-clockwise seen
//! from outside, and each edge is shared by exactly two faces.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Error building a polyhedron from points or a mesh.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// Fewer than four points, or all points (nearly) coplanar: no volume.
    #[error("degenerate point set: {0}")]
    Degenerate(String),
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate {value:?}")]
    NonFinite { index: usize, value: [f64; 3] },
}

/// A closed convex polyhedron with triangular faces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Polyhedron {
    vertices: Vec<DVec3>,
    faces: Vec<[u32; 3]>,
    /// Unit outward normal per face.
    normals: Vec<DVec3>,
    /// Plane offset per face: the face plane is `normal . x = offset`.
    offsets: Vec<f64>,
    /// CSR adjacency: neighbours of vertex `v` are `adj[adj_start[v]..adj_start[v + 1]]`.
    adj_start: Vec<u32>,
    adj: Vec<u32>,
    /// CSR incidence: faces around vertex `v`.
    vf_start: Vec<u32>,
    vf: Vec<u32>,
    /// Largest distance of a vertex from the origin (m).
    bounding_radius: f64,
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
        let pts: Vec<parry3d_f64::math::Vector> = points
            .iter()
            .map(|p| parry3d_f64::math::Vector::new(p.x, p.y, p.z))
            .collect();
        let (hv, hf) = parry3d_f64::transformation::try_convex_hull(&pts)
            .map_err(|e| GeometryError::Degenerate(format!("convex hull failed: {e}")))?;
        let vertices: Vec<DVec3> = hv.iter().map(|p| DVec3::new(p.x, p.y, p.z)).collect();
        Polyhedron::from_convex_mesh(vertices, hf)
    }

    /// A polyhedron from a closed convex triangle mesh given with outward (counter-clockwise)
    /// faces. Topology and convexity are trusted here; use a validating constructor for user
    /// input.
    pub(crate) fn from_convex_mesh(
        vertices: Vec<DVec3>,
        faces: Vec<[u32; 3]>,
    ) -> Result<Polyhedron, GeometryError> {
        let nv = vertices.len();
        let extent = vertices.iter().map(|v| v.length()).fold(0.0, f64::max);
        // Signed volume by the divergence theorem: a flat or inside-out hull has none.
        let volume: f64 = faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| vertices[i as usize]);
                a.dot(b.cross(c)) / 6.0
            })
            .sum();
        if volume.is_nan() || volume <= 1e-9 * extent.powi(3) {
            return Err(GeometryError::Degenerate(format!(
                "the points span no volume (hull volume {volume:e} m^3 for extent {extent:e} m):                  they are coplanar or collinear"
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
        Ok(Polyhedron {
            vertices,
            faces,
            normals,
            offsets,
            adj_start,
            adj,
            vf_start,
            vf,
            bounding_radius,
        })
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

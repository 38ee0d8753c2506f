//! Validation of user-supplied triangle meshes for [`Polyhedron::from_mesh`].
//!
//! A grain mesh from a user (or a CAD export) is checked before anything trusts it, because the
//! contact code walks vertex adjacency and assumes convexity: a hole, a flipped face or a dent
//! would make hill-climbing support queries silently wrong. The checks, in order:
//!
//! 1. finite coordinates, at least 4 vertices and 4 faces;
//! 2. indices in range; every face of positive area (relative to the body's size squared);
//! 3. no two vertices closer than 1e-12 of the size; closed and consistently oriented: every
//!    directed edge `a->b` occurs exactly once and its reverse `b->a` exactly once; every vertex
//!    used by some face; one surface without handles (Euler characteristic `V - E + F = 2`);
//! 4. outward: positive signed volume (a consistently oriented closed mesh that encloses negative
//!    volume is inside out); a volume that is not negligible against the size cubed;
//! 5. convex: no vertex above any face plane by more than [`CONVEXITY_TOLERANCE`] times the
//!    body's size (its largest vertex distance from the centroid).
//!
//! Lengths in metres. Cost O(V F) for the convexity check and O(V^2) for the duplicate check,
//! fine for grain meshes (a 2,562-vertex icosphere takes milliseconds).

use std::collections::HashMap;

use glam::DVec3;

use super::mass::MassProperties;
use super::polyhedron::{GeometryError, Polyhedron};

/// Largest height of a vertex above a face plane accepted as round-off, relative to the body's
/// size. Hill-climbing support queries on a mesh within it err by at most this much of the size:
/// 1e-9 of a 2 mm grain is 2e-12 m against contact overlaps of about 2e-7 m.
pub const CONVEXITY_TOLERANCE: f64 = 1e-9;

/// Vertices closer than this, relative to the body's size, are the same point written twice:
/// far above coordinate round-off (1e-16), far below any real feature of a grain.
pub const DUPLICATE_TOLERANCE: f64 = 1e-12;

/// Smallest face area accepted, relative to the body's size squared: below it a face has no
/// trustworthy normal.
pub const AREA_TOLERANCE: f64 = 1e-12;

impl Polyhedron {
    /// A polyhedron from a user mesh: `vertices` (m) and triangular `faces` indexing them,
    /// counter-clockwise seen from outside. The mesh is validated (see the module docs) and kept
    /// in its own frame; call [`Polyhedron::to_principal`] to store it as a grain. Every failure
    /// is an error naming the offending face, edge or vertex, never a panic.
    pub fn from_mesh(
        vertices: Vec<DVec3>,
        faces: Vec<[u32; 3]>,
    ) -> Result<Polyhedron, GeometryError> {
        validate(&vertices, &faces)?;
        Polyhedron::from_convex_mesh(vertices, faces)
    }
}

/// The checks of the module doc, in order: values and faces, topology, then volume and
/// convexity (each needs the ones before to be meaningful).
fn validate(vertices: &[DVec3], faces: &[[u32; 3]]) -> Result<(), GeometryError> {
    let size = check_values(vertices, faces)?;
    check_topology(vertices.len(), faces)?;
    check_shape(vertices, faces, size)
}

/// Finite vertices, enough of them, indices in range, no duplicate vertex, no face without
/// area; returns the mesh's size (the largest distance from the vertex mean, m).
fn check_values(vertices: &[DVec3], faces: &[[u32; 3]]) -> Result<f64, GeometryError> {
    for (index, p) in vertices.iter().enumerate() {
        if !p.is_finite() {
            return Err(GeometryError::NonFinite {
                index,
                value: p.to_array(),
            });
        }
    }
    if vertices.len() < 4 || faces.len() < 4 {
        return Err(GeometryError::Degenerate(format!(
            "{} vertices and {} faces cannot enclose a volume (at least 4 of each needed)",
            vertices.len(),
            faces.len()
        )));
    }
    let nv = vertices.len();
    for (face, f) in faces.iter().enumerate() {
        if let Some(&index) = f.iter().find(|&&i| i as usize >= nv) {
            return Err(GeometryError::IndexOutOfRange {
                face,
                index,
                vertex_count: nv,
            });
        }
    }
    // Size from the vertex mean: the centroid is not trustworthy before the topology is.
    let mean = vertices.iter().copied().sum::<DVec3>() / nv as f64;
    let size = vertices
        .iter()
        .map(|v| (*v - mean).length())
        .fold(0.0, f64::max);
    // O(V^2), but exact about the tolerance, unlike sorting by a coordinate.
    let close = DUPLICATE_TOLERANCE * size;
    for (first, p) in vertices.iter().enumerate() {
        for (second, q) in vertices.iter().enumerate().skip(first + 1) {
            let distance = (*p - *q).length();
            if distance <= close {
                return Err(GeometryError::DuplicateVertex {
                    first,
                    second,
                    distance,
                });
            }
        }
    }
    for (face, f) in faces.iter().enumerate() {
        let [a, b, c] = f.map(|i| vertices[i as usize]);
        let area = 0.5 * (b - a).cross(c - a).length();
        let repeated = f[0] == f[1] || f[1] == f[2] || f[2] == f[0];
        if repeated || area.is_nan() || area <= AREA_TOLERANCE * size * size {
            return Err(GeometryError::ZeroAreaFace {
                face,
                vertices: *f,
                area,
            });
        }
    }
    Ok(size)
}

/// Every edge traversed once each way (a closed, consistently oriented surface), every vertex
/// used, Euler characteristic 2 (one body).
fn check_topology(nv: usize, faces: &[[u32; 3]]) -> Result<(), GeometryError> {
    // Directed edge -> the face traversing it.
    let mut edges: HashMap<(u32, u32), usize> = HashMap::with_capacity(3 * faces.len());
    for (face, f) in faces.iter().enumerate() {
        for k in 0..3 {
            let e = (f[k], f[(k + 1) % 3]);
            if let Some(&first) = edges.get(&e) {
                return Err(GeometryError::InconsistentOrientation {
                    from: e.0,
                    to: e.1,
                    first,
                    second: face,
                });
            }
            edges.insert(e, face);
        }
    }
    // Report the open edge of the lowest face, so that the message does not depend on hashing.
    for (face, f) in faces.iter().enumerate() {
        for k in 0..3 {
            let (from, to) = (f[k], f[(k + 1) % 3]);
            if !edges.contains_key(&(to, from)) {
                return Err(GeometryError::OpenMesh { from, to, face });
            }
        }
    }
    let mut used = vec![false; nv];
    for f in faces {
        for &i in f {
            used[i as usize] = true;
        }
    }
    if let Some(index) = used.iter().position(|&u| !u) {
        return Err(GeometryError::UnusedVertex { index });
    }
    // Every directed edge has its reverse, so there are edges.len() / 2 edges. Two coincident
    // copies of a surface, or two separate bodies, pass every local check but this one.
    let euler = nv as i64 - (edges.len() / 2) as i64 + faces.len() as i64;
    if euler != 2 {
        return Err(GeometryError::Topology { euler });
    }
    Ok(())
}

/// A positive volume (not inside out, not flat) and no vertex above any face's plane.
fn check_shape(vertices: &[DVec3], faces: &[[u32; 3]], size: f64) -> Result<(), GeometryError> {
    let mass = MassProperties::of_mesh(vertices, faces);
    let tiny = 1e-9 * size.powi(3);
    if mass.volume < -tiny {
        return Err(GeometryError::InsideOut {
            volume: mass.volume,
        });
    }
    if mass.volume.is_nan() || mass.volume <= tiny {
        return Err(GeometryError::Degenerate(format!(
            "the mesh encloses no volume ({:e} m^3 for size {size:e} m): it is flat",
            mass.volume
        )));
    }
    let tolerance = CONVEXITY_TOLERANCE * size;
    for (face, f) in faces.iter().enumerate() {
        let [a, b, c] = f.map(|i| vertices[i as usize]);
        let n = (b - a).cross(c - a).normalize();
        let offset = n.dot((a + b + c) / 3.0);
        for (vertex, v) in vertices.iter().enumerate() {
            let height = n.dot(*v) - offset;
            if height > tolerance {
                return Err(GeometryError::NonConvex {
                    vertex,
                    face,
                    height,
                    tolerance,
                });
            }
        }
    }
    Ok(())
}

/// The regular icosahedron with its 12 vertices on the unit sphere and its 20 triangles
/// counter-clockwise seen from outside, written out by hand (so that it checks the hull in
/// the tests rather than coming from it): a sphere's surface for output, and the seed of
/// subdivided spheres.
pub fn icosahedron() -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let v = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .map(|(x, y, z)| DVec3::new(x, y, z).normalize())
    .to_vec();
    let f = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    (v, f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn cube() -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let p = Polyhedron::convex_hull(
            &(0..8)
                .map(|i| DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
                .collect::<Vec<_>>(),
        )
        .unwrap();
        (p.vertices().to_vec(), p.faces().to_vec())
    }

    /// A subdivided icosahedron with its vertices on the unit sphere; each level splits every
    /// triangle into four. Built by hand, so it is a check of the hull, not a product of it.
    fn icosphere(levels: u32) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let (mut v, mut f) = icosahedron();
        for _ in 0..levels {
            let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
            let mut next = Vec::with_capacity(4 * f.len());
            for &[a, b, c] in &f {
                let mut m = |i: u32, j: u32| {
                    *mid.entry((i.min(j), i.max(j))).or_insert_with(|| {
                        v.push(((v[i as usize] + v[j as usize]) / 2.0).normalize());
                        v.len() as u32 - 1
                    })
                };
                let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
                next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
            }
            f = next;
        }
        (v, f)
    }

    #[test]
    fn fine_icosphere_approaches_the_sphere() {
        let (v, f) = icosphere(4);
        let p = Polyhedron::from_mesh(v, f).unwrap();
        let (vol, moment) = (4.0 / 3.0 * PI, 8.0 / 15.0 * PI); // 2/5 m r^2, r = 1
        let dv = (p.volume() - vol) / vol;
        // Inscribed in the sphere: smaller, but by less than 0.5 %.
        assert!(dv < 0.0 && dv > -5e-3, "volume error {dv:e}");
        for k in 0..3 {
            let dm = (p.principal_moments()[k] - moment) / moment;
            assert!(dm < 0.0 && dm > -5e-3, "moment error {dm:e}");
        }
        let s = p.sphericity();
        assert!(s < 1.0 && s > 0.995, "sphericity {s}");
        println!("icosphere(4): volume error {dv:e}, sphericity {s}");
    }

    #[test]
    fn valid_cube_passes_and_matches_the_hull() {
        let (v, f) = cube();
        let p = Polyhedron::from_mesh(v, f).unwrap();
        assert!((p.volume() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn bad_meshes_get_the_right_error() {
        use GeometryError as E;
        let (v, f) = cube();
        let check = |v: Vec<DVec3>, f: Vec<[u32; 3]>| {
            let e = Polyhedron::from_mesh(v, f).unwrap_err();
            // Every message names what is required, and it must print.
            assert!(!e.to_string().is_empty());
            e
        };
        let mut nan = v.clone();
        nan[5].y = f64::INFINITY;
        assert!(matches!(
            check(nan, f.clone()),
            E::NonFinite { index: 5, .. }
        ));
        assert!(matches!(
            check(v[..3].to_vec(), f.clone()),
            E::Degenerate(_)
        ));
        let mut out = f.clone();
        out[7][1] = 8;
        assert!(matches!(
            check(v.clone(), out),
            E::IndexOutOfRange {
                face: 7,
                index: 8,
                vertex_count: 8
            }
        ));
        let mut rep = f.clone();
        rep[3][2] = rep[3][0];
        assert!(matches!(
            check(v.clone(), rep),
            E::ZeroAreaFace { face: 3, .. }
        ));
        // A collinear face: move a vertex onto the line of two others of one face.
        let mut col = v.clone();
        let [a, b, c] = f[0];
        col[c as usize] = (col[a as usize] + col[b as usize]) / 2.0;
        assert!(matches!(
            check(col, f.clone()),
            E::ZeroAreaFace { face: 0, .. }
        ));
        let mut open = f.clone();
        open.remove(4);
        assert!(matches!(check(v.clone(), open), E::OpenMesh { .. }));
        let mut flip = f.clone();
        flip[2].swap(0, 1);
        assert!(matches!(
            check(v.clone(), flip),
            E::InconsistentOrientation { .. }
        ));
        let inside_out: Vec<[u32; 3]> = f.iter().map(|&[a, b, c]| [a, c, b]).collect();
        assert!(matches!(check(v.clone(), inside_out), E::InsideOut { .. }));
        let mut extra = v.clone();
        extra.push(DVec3::splat(0.5));
        assert!(matches!(
            check(extra, f.clone()),
            E::UnusedVertex { index: 8 }
        ));
        let mut dup = v.clone();
        dup.push(v[7]);
        assert!(matches!(
            check(dup, f.clone()),
            E::DuplicateVertex {
                first: 7,
                second: 8,
                ..
            }
        ));
        // Two separate cubes: closed, oriented, outward and each convex, but two pieces.
        let mut two_v = v.clone();
        two_v.extend(v.iter().map(|p| *p + DVec3::new(3.0, 0.0, 0.0)));
        let mut two_f = f.clone();
        two_f.extend(f.iter().map(|t| t.map(|i| i + 8)));
        assert!(matches!(check(two_v, two_f), E::Topology { euler: 4 }));
        // A dent: push one corner inwards, past the planes of the faces opposite it.
        let mut dent = v.clone();
        let k = dent.iter().position(|p| *p == DVec3::ONE).unwrap();
        dent[k] = DVec3::splat(0.6);
        assert!(matches!(check(dent, f.clone()), E::NonConvex { .. }));
        // A flat but closed and consistently oriented mesh: a square and its reverse, split
        // along different diagonals so that no edge is shared by more than two faces.
        let flat_v = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0)];
        let flat_f = vec![[0, 1, 3], [0, 3, 2], [0, 2, 1], [1, 2, 3]];
        assert!(matches!(check(flat_v, flat_f), E::Degenerate(_)));
    }

    #[test]
    fn round_off_on_coplanar_faces_is_accepted() {
        // A cube face split into two triangles has its fourth corner on the plane only up to
        // round-off once the cube is rotated and moved; that must not count as a dent.
        let (v, f) = cube();
        let q = glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.3, 1.2, -0.7);
        let moved: Vec<DVec3> = v
            .iter()
            .map(|&p| q * p + DVec3::new(3.0, -2.0, 1e3))
            .collect();
        let p = Polyhedron::from_mesh(moved, f).unwrap();
        assert!((p.volume() - 1.0).abs() < 1e-11);
    }

    #[test]
    fn the_icosahedron_is_closed_and_its_faces_point_outward() {
        let (v, f) = icosahedron();
        // Divergence theorem: sum over faces of (centroid . area-normal) / 3 is the volume,
        // positive only if every face is counter-clockwise from outside; the exact volume of
        // the unit-circumradius icosahedron is (5/12)(3 + sqrt 5) a^3, a = 4 / sqrt(10 + 2 sqrt 5).
        let vol: f64 = f
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| v[i as usize]);
                a.dot(b.cross(c)) / 6.0
            })
            .sum();
        let a = 4.0 / (10.0 + 2.0 * 5f64.sqrt()).sqrt();
        let want = 5.0 / 12.0 * (3.0 + 5f64.sqrt()) * a.powi(3);
        assert!((vol - want).abs() < 1e-12, "{vol} against {want}");
        // Every edge is shared by exactly two faces, in opposite directions.
        let mut edges = std::collections::HashMap::new();
        for t in &f {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        assert_eq!(edges.len(), 60);
        assert!(edges.keys().all(|&(a, b)| edges.get(&(b, a)) == Some(&1)));
    }
}

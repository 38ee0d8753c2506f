//! Exact mass properties of a closed triangulated body (paper Section 2.2: the blocks rotate with
//! their own inertia tensor).
//!
//! The body is cut into tetrahedra, one per face, with a common apex; each contributes its exact
//! signed volume, first and second moments (the divergence theorem in discrete form, as in Tonon
//! 2004, "Explicit exact formulas for the 3-D tetrahedron inertia tensor"). Everything is per unit
//! density: volume in m^3, first moment in m^4, inertia in m^5 (multiply by the density in kg/m^3
//! for kg m^2).
//!
//! Round-off: the apex of the volume pass is the mean vertex and the apex of the second-moment
//! pass is the centroid, so a body far from the origin loses no digits to the parallel-axis shift
//! (no `m c c^T` subtraction of two large numbers).
//!
//! Invariants of the results: `inertia` is symmetric; for a closed outward mesh `volume > 0` and the
//! principal moments obey the triangle inequalities `I_a + I_b >= I_c`.

use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

/// Volume, centroid, inertia and surface of a closed triangle mesh, per unit density.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MassProperties {
    /// Signed volume (m^3): positive for outward (counter-clockwise) faces.
    pub volume: f64,
    /// Centroid (m), in the mesh's frame.
    pub centroid: DVec3,
    /// Inertia tensor about the centroid, axes of the mesh's frame, per unit density (m^5).
    pub inertia: DMat3,
    /// Surface area (m^2).
    pub area: f64,
}

impl MassProperties {
    /// The mass properties of the closed mesh `faces` over `vertices` (m). The mesh must be
    /// closed and consistently oriented for the result to mean anything; that is checked by the
    /// polyhedron constructors, not here. Faces must index into `vertices`.
    pub fn of_mesh(vertices: &[DVec3], faces: &[[u32; 3]]) -> MassProperties {
        let tri = |f: &[u32; 3]| f.map(|i| vertices[i as usize]);
        let mut apex = DVec3::ZERO;
        for f in faces {
            let [a, b, c] = tri(f);
            apex += a + b + c;
        }
        if !faces.is_empty() {
            apex /= 3.0 * faces.len() as f64;
        }
        // Pass 1: volume and first moment about the apex.
        let mut volume = 0.0;
        let mut first = DVec3::ZERO;
        let mut area = 0.0;
        for f in faces {
            let [a, b, c] = tri(f).map(|p| p - apex);
            let det = a.dot(b.cross(c));
            volume += det / 6.0;
            // The centroid of a tetrahedron is the mean of its four vertices (apex at 0).
            first += (a + b + c) * (det / 24.0);
            area += 0.5 * (b - a).cross(c - a).length();
        }
        let centroid = if volume != 0.0 {
            apex + first / volume
        } else {
            apex
        };
        // Pass 2: covariance C = integral of x x^T about the centroid. For a tetrahedron with
        // vertices 0, a, b, c: C = det/120 (a a^T + b b^T + c c^T + s s^T) with s = a + b + c.
        let mut cov = [[0.0f64; 3]; 3];
        for f in faces {
            let [a, b, c] = tri(f).map(|p| p - centroid);
            let det = a.dot(b.cross(c));
            let s = a + b + c;
            let (a, b, c, s) = (a.to_array(), b.to_array(), c.to_array(), s.to_array());
            for i in 0..3 {
                for j in i..3 {
                    cov[i][j] +=
                        det / 120.0 * (a[i] * a[j] + b[i] * b[j] + c[i] * c[j] + s[i] * s[j]);
                }
            }
        }
        let tr = cov[0][0] + cov[1][1] + cov[2][2];
        let mut m = [[0.0f64; 3]; 3];
        for i in 0..3 {
            for j in i..3 {
                let v = if i == j { tr - cov[i][i] } else { -cov[i][j] };
                m[i][j] = v;
                m[j][i] = v;
            }
        }
        MassProperties {
            volume,
            centroid,
            inertia: from_rows(m),
            area,
        }
    }

    /// Principal moments (ascending, m^5) and axes (the columns, a right-handed rotation).
    pub fn principal(&self) -> (DVec3, DMat3) {
        symmetric_eigen(self.inertia)
    }

    /// Diameter of the sphere of the same volume (m): `(6 V / pi)^(1/3)`.
    pub fn equivalent_diameter(&self) -> f64 {
        (6.0 * self.volume / std::f64::consts::PI).cbrt()
    }

    /// Wadell sphericity: the surface of the volume-equivalent sphere over the body's surface,
    /// `pi^(1/3) (6 V)^(2/3) / A`; 1 for a sphere, below 1 for anything else.
    pub fn sphericity(&self) -> f64 {
        std::f64::consts::PI.cbrt() * (6.0 * self.volume).powf(2.0 / 3.0) / self.area
    }
}

fn from_rows(m: [[f64; 3]; 3]) -> DMat3 {
    // DMat3 is column-major; the matrices here are symmetric, but keep the meaning exact.
    DMat3::from_cols_array_2d(&m).transpose()
}

/// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations.
///
/// Returns the eigenvalues in ascending order and the matrix whose columns are the matching unit
/// eigenvectors, made right-handed (determinant +1) by flipping the last column if needed. Jacobi
/// is used rather than a closed form because it keeps full relative accuracy for the small and
/// nearly equal eigenvalues of near-spherical grains, where the trigonometric closed form loses
/// digits. Only the upper triangle of `m` is read.
pub fn symmetric_eigen(m: DMat3) -> (DVec3, DMat3) {
    let mut a = [[0.0f64; 3]; 3];
    for (i, row) in a.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            let (r, c) = if i <= j { (i, j) } else { (j, i) };
            *x = m.col(c)[r];
        }
    }
    // v accumulates the rotations: its columns become the eigenvectors.
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let scale = a.iter().flatten().map(|x| x.abs()).fold(0.0, f64::max);
    if scale > 0.0 && scale.is_finite() {
        for _sweep in 0..64 {
            let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
            if off <= f64::EPSILON * 1e-3 * scale {
                break;
            }
            for (p, q) in [(0, 1), (0, 2), (1, 2)] {
                let apq = a[p][q];
                if apq == 0.0 {
                    continue;
                }
                // Rotation angle that zeroes a[p][q]; the small-root tangent avoids cancellation.
                let theta = (a[q][q] - a[p][p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                // A <- J^T A J: first the columns p, q, then the rows p, q.
                for row in a.iter_mut() {
                    let (akp, akq) = (row[p], row[q]);
                    row[p] = c * akp - s * akq;
                    row[q] = s * akp + c * akq;
                }
                let (rp, rq) = (a[p], a[q]);
                a[p] = std::array::from_fn(|k| c * rp[k] - s * rq[k]);
                a[q] = std::array::from_fn(|k| s * rp[k] + c * rq[k]);
                // Exactly zero by construction of the angle; storing it keeps round-off out.
                a[p][q] = 0.0;
                a[q][p] = 0.0;
                for row in v.iter_mut() {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| a[i][i].total_cmp(&a[j][j]));
    let vals = DVec3::new(
        a[order[0]][order[0]],
        a[order[1]][order[1]],
        a[order[2]][order[2]],
    );
    let col = |k: usize| DVec3::new(v[0][k], v[1][k], v[2][k]);
    let (e0, e1) = (col(order[0]), col(order[1]));
    let mut e2 = col(order[2]);
    if e0.cross(e1).dot(e2) < 0.0 {
        e2 = -e2;
    }
    (vals, DMat3::from_cols(e0, e1, e2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DQuat;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }

    /// Closed-form covariance of a tetrahedron (Tonon 2004, written out per entry, not through
    /// the compact s s^T form used by the code): with V the volume and x_k the coordinates,
    /// integral x_i x_j = V/20 (sum_k x_ki x_kj + sum_k x_ki sum_k x_kj).
    fn tet_reference(p: [DVec3; 4]) -> (f64, DVec3, DMat3) {
        let vol = (p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0])) / 6.0;
        let c = (p[0] + p[1] + p[2] + p[3]) / 4.0;
        let q = p.map(|x| (x - c).to_array());
        let mut cov = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let mut sum_prod = 0.0;
                for x in &q {
                    sum_prod += x[i] * x[j];
                }
                // About the centroid the coordinate sums vanish: the second term is zero.
                cov[i][j] = vol / 20.0 * sum_prod;
            }
        }
        let tr = cov[0][0] + cov[1][1] + cov[2][2];
        let inertia =
            DMat3::from_cols_array_2d(&cov) * -1.0 + DMat3::from_diagonal(DVec3::splat(tr));
        (vol, c, inertia)
    }

    fn tet_faces() -> Vec<[u32; 3]> {
        // Outward for a positively oriented tetrahedron (p1-p0, p2-p0, p3-p0 right-handed).
        vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    }

    fn mat_close(a: DMat3, b: DMat3, tol: f64) -> bool {
        let scale = b
            .to_cols_array()
            .iter()
            .map(|x| x.abs())
            .fold(0.0, f64::max);
        a.to_cols_array()
            .iter()
            .zip(b.to_cols_array())
            .all(|(x, y)| (x - y).abs() <= tol * scale)
    }

    #[test]
    fn irregular_tetrahedron_matches_closed_form() {
        let p = [
            DVec3::new(0.3, -0.2, 0.1),
            DVec3::new(2.1, 0.4, -0.3),
            DVec3::new(0.5, 1.7, 0.2),
            DVec3::new(0.2, 0.6, 1.3),
        ];
        let (vol, c, inertia) = tet_reference(p);
        assert!(vol > 0.0);
        let mp = MassProperties::of_mesh(&p, &tet_faces());
        assert!(rel(mp.volume, vol) < 1e-13, "{} vs {vol}", mp.volume);
        assert!((mp.centroid - c).length() < 1e-13 * c.length());
        assert!(
            mat_close(mp.inertia, inertia, 1e-12),
            "{} vs {inertia}",
            mp.inertia
        );
        let area: f64 = tet_faces()
            .iter()
            .map(|f| {
                0.5 * (p[f[1] as usize] - p[f[0] as usize])
                    .cross(p[f[2] as usize] - p[f[0] as usize])
                    .length()
            })
            .sum();
        assert!(rel(mp.area, area) < 1e-14);
    }

    #[test]
    fn regular_tetrahedron_is_isotropic_with_known_moment() {
        // Edge a = 2 sqrt 2: vertices at alternate cube corners. Volume a^3 / (6 sqrt 2) = 8/3;
        // the moment about any centroidal axis is m a^2 / 20 = V a^2 / 20.
        let p = [
            DVec3::new(1.0, 1.0, 1.0),
            DVec3::new(1.0, -1.0, -1.0),
            DVec3::new(-1.0, 1.0, -1.0),
            DVec3::new(-1.0, -1.0, 1.0),
        ];
        let faces = if (p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0])) > 0.0 {
            tet_faces()
        } else {
            tet_faces().into_iter().map(|[a, b, c]| [a, c, b]).collect()
        };
        let mp = MassProperties::of_mesh(&p, &faces);
        let a2: f64 = 8.0;
        assert!(rel(mp.volume, 8.0 / 3.0) < 1e-14);
        let (moments, _) = mp.principal();
        for k in 0..3 {
            assert!(rel(moments[k], 8.0 / 3.0 * a2 / 20.0) < 1e-13, "{moments}");
        }
        assert!(mp.centroid.length() < 1e-15);
    }

    #[test]
    fn jacobi_recovers_a_rotated_diagonal_matrix() {
        let q = DQuat::from_euler(glam::EulerRot::ZYX, 0.7, -1.1, 2.3);
        let r = DMat3::from_quat(q);
        let d = DVec3::new(3.0, 1e-3, 2.0);
        let m = r * DMat3::from_diagonal(d) * r.transpose();
        let (vals, axes) = symmetric_eigen(m);
        assert!(rel(vals.x, 1e-3) < 1e-11 && rel(vals.y, 2.0) < 1e-14 && rel(vals.z, 3.0) < 1e-14);
        assert!((axes.determinant() - 1.0).abs() < 1e-14);
        let back = axes * DMat3::from_diagonal(vals) * axes.transpose();
        assert!(mat_close(back, m, 1e-14));
        // The axis of the smallest value is r's second column, up to sign.
        assert!((axes.col(0).dot(r.col(1)).abs() - 1.0).abs() < 1e-13);
    }

    #[test]
    fn jacobi_handles_equal_and_zero_eigenvalues() {
        let (vals, axes) = symmetric_eigen(DMat3::from_diagonal(DVec3::splat(2.0)));
        assert_eq!(vals, DVec3::splat(2.0));
        assert_eq!(axes, DMat3::IDENTITY);
        let (vals, axes) = symmetric_eigen(DMat3::ZERO);
        assert_eq!(vals, DVec3::ZERO);
        assert_eq!(axes.determinant(), 1.0);
    }

    /// The eight corners of an `a x b x c` box centred at the origin, axes along x, y, z.
    fn box_corners(e: DVec3) -> Vec<DVec3> {
        (0..8)
            .map(|i| {
                DVec3::new(
                    ((i & 1) as f64 - 0.5) * e.x,
                    (((i >> 1) & 1) as f64 - 0.5) * e.y,
                    (((i >> 2) & 1) as f64 - 0.5) * e.z,
                )
            })
            .collect()
    }

    #[test]
    fn unit_cube_is_exact_in_its_own_frame() {
        let p = crate::geometry::Polyhedron::convex_hull(&box_corners(DVec3::ONE)).unwrap();
        assert!(rel(p.volume(), 1.0) < 1e-15);
        assert!(rel(p.surface_area(), 6.0) < 1e-15);
        assert!(p.centroid().length() < 1e-16);
        // I = m (1 + 1) / 12 about every axis, no products of inertia.
        assert!(mat_close(
            p.inertia(),
            DMat3::from_diagonal(DVec3::splat(1.0 / 6.0)),
            1e-15
        ));
        let psi = (std::f64::consts::PI / 6.0).cbrt(); // Wadell sphericity of a cube
        assert!(rel(p.sphericity(), psi) < 1e-14);
        assert!(rel(p.equivalent_diameter(), (6.0 / std::f64::consts::PI).cbrt()) < 1e-15);
    }

    /// Boxes of several aspects, rotated and moved: the principal frame must recover the box's
    /// own axes and centre, with the closed-form moments V (b^2 + c^2) / 12 etc.
    #[test]
    fn boxes_in_any_pose_recover_their_principal_frame() {
        let poses = [
            (DQuat::IDENTITY, DVec3::ZERO),
            (
                DQuat::from_euler(glam::EulerRot::XYZ, 0.4, -1.3, 2.2),
                DVec3::new(3.0, -1.0, 7.5),
            ),
            (
                DQuat::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), 2.9),
                DVec3::splat(-40.0),
            ),
        ];
        let aspects = [
            DVec3::ONE,
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(0.3, 5.0, 0.8),
            DVec3::new(1e-3, 1.1e-3, 0.9e-3),
            DVec3::new(10.0, 1.0, 1.0),
        ];
        for e in aspects {
            let vol = e.x * e.y * e.z;
            let mut expect = [
                vol * (e.y * e.y + e.z * e.z) / 12.0,
                vol * (e.x * e.x + e.z * e.z) / 12.0,
                vol * (e.x * e.x + e.y * e.y) / 12.0,
            ];
            expect.sort_by(f64::total_cmp);
            let area = 2.0 * (e.x * e.y + e.y * e.z + e.z * e.x);
            let size = e.max_element();
            for (q, t) in poses {
                // Offsets in units of the box size: a 1 mm box placed 40 m away has coordinates
                // rounded by 40 m x 1.1e-16 = 4e-12 of its size before any computation starts.
                let t = t * size;
                let pts: Vec<DVec3> = box_corners(e).iter().map(|&x| q * x + t).collect();
                let (body, frame) = crate::geometry::Polyhedron::principal(&pts).unwrap();
                assert!(
                    rel(body.volume(), vol) < 1e-12,
                    "{e} volume {}",
                    body.volume()
                );
                assert!(rel(body.surface_area(), area) < 1e-12);
                for (k, &want) in expect.iter().enumerate() {
                    let m = body.principal_moments()[k];
                    assert!(rel(m, want) < 1e-12, "{e} moment {k}: {m} vs {want}");
                    // In the body frame the tensor is diagonal with these moments.
                    assert!(rel(body.inertia().col(k)[k], want) < 1e-12);
                }
                let off = body.inertia() - DMat3::from_diagonal(body.principal_moments());
                assert!(mat_close(
                    off + DMat3::from_diagonal(DVec3::splat(expect[2])),
                    DMat3::from_diagonal(DVec3::splat(expect[2])),
                    1e-12
                ));
                assert!(body.centroid().length() < 1e-12 * size);
                assert!((frame.pos - t).length() < 1e-12 * size.max(t.length()));
                assert!((frame.rot.determinant() - 1.0).abs() < 1e-12);
                // Every body vertex maps back onto an input corner.
                for v in body.vertices() {
                    let x = frame.apply(*v);
                    let d = pts
                        .iter()
                        .map(|p| (*p - x).length())
                        .fold(f64::MAX, f64::min);
                    assert!(d < 1e-12 * size.max(t.length()), "{e}: vertex off by {d}");
                }
                // The bounding radius about the centroid is the half-diagonal.
                assert!(rel(body.bounding_radius(), 0.5 * e.length()) < 1e-12);
                // Distinct moments fix the axes up to sign: the smallest moment is about the
                // longest side.
                let sides = [q * DVec3::X, q * DVec3::Y, q * DVec3::Z];
                let mut by_len = [(e.x, 0), (e.y, 1), (e.z, 2)];
                by_len.sort_by(|a, b| b.0.total_cmp(&a.0));
                let distinct = by_len[0].0 != by_len[1].0 && by_len[1].0 != by_len[2].0;
                if distinct {
                    for (k, &(_, side)) in by_len.iter().enumerate() {
                        let c = frame.rot.col(k).dot(sides[side]).abs();
                        assert!((c - 1.0).abs() < 1e-12, "{e}: axis {k} off by {}", 1.0 - c);
                    }
                }
            }
        }
    }

    #[test]
    fn tetrahedron_moments_are_invariant_under_rigid_motion() {
        let p = [
            DVec3::new(0.3, -0.2, 0.1),
            DVec3::new(2.1, 0.4, -0.3),
            DVec3::new(0.5, 1.7, 0.2),
            DVec3::new(0.2, 0.6, 1.3),
        ];
        let (vol, _, inertia) = tet_reference(p);
        let (expect, _) = symmetric_eigen(inertia);
        let q = DQuat::from_euler(glam::EulerRot::YXZ, -2.0, 0.9, 0.25);
        let t = DVec3::new(-5.0, 12.0, 0.5);
        let moved: Vec<DVec3> = p.iter().map(|&x| q * x + t).collect();
        let (body, frame) = crate::geometry::Polyhedron::principal(&moved).unwrap();
        assert!(rel(body.volume(), vol) < 1e-12);
        for k in 0..3 {
            assert!(rel(body.principal_moments()[k], expect[k]) < 1e-12);
        }
        let c = (p[0] + p[1] + p[2] + p[3]) / 4.0;
        assert!((frame.pos - (q * c + t)).length() < 1e-12 * t.length());
    }
}

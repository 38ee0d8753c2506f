//! Half-space clipping of convex polygons (Sutherland-Hodgman), allocation-free given buffers.

use glam::DVec3;

/// A plane `normal . x = offset`; its inside is `normal . x <= offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    pub normal: DVec3,
    pub offset: f64,
}

/// Clips the convex polygon in `poly` by the inside of `plane`, writing into `out`
/// (cleared first). Vertices on the plane are kept.
#[inline]
pub fn clip_polygon(poly: &[DVec3], plane: Plane, out: &mut Vec<DVec3>) {
    out.clear();
    let n = poly.len();
    if n == 0 {
        return;
    }
    let mut p = poly[n - 1];
    let mut dp = plane.normal.dot(p) - plane.offset;
    for &q in poly {
        let dq = plane.normal.dot(q) - plane.offset;
        if dp <= 0.0 {
            out.push(p);
        }
        if (dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0) {
            let t = dp / (dp - dq);
            out.push(p + (q - p) * t);
        }
        p = q;
        dp = dq;
    }
}

/// Clips `poly` by every plane in turn (ping-ponging between `poly` and `tmp`); the result is
/// left in `poly`, empty if nothing is left. Each plane's signed distances are computed once:
/// a plane with every vertex inside is skipped, one with every vertex outside empties the
/// polygon at once (the common outcomes for the faces around a thin contact lens).
#[inline]
pub fn clip_by_planes(poly: &mut Vec<DVec3>, planes: &[Plane], tmp: &mut Vec<DVec3>) {
    let mut dist = [0.0f64; 16];
    for &pl in planes {
        let n = poly.len();
        if n > dist.len() {
            // Unreachable for the few faces of a contact; stay correct regardless.
            clip_polygon(poly, pl, tmp);
            std::mem::swap(poly, tmp);
            if poly.len() < 3 {
                poly.clear();
                return;
            }
            continue;
        }
        let (mut any_out, mut all_out) = (false, true);
        for (k, x) in poly.iter().enumerate() {
            let d = pl.normal.dot(*x) - pl.offset;
            dist[k] = d;
            any_out |= d > 0.0;
            all_out &= d > 0.0;
        }
        if !any_out {
            continue;
        }
        if all_out {
            poly.clear();
            return;
        }
        tmp.clear();
        let mut p = poly[n - 1];
        let mut dp = dist[n - 1];
        for k in 0..n {
            let q = poly[k];
            let dq = dist[k];
            if dp <= 0.0 {
                tmp.push(p);
            }
            if (dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0) {
                tmp.push(p + (q - p) * (dp / (dp - dq)));
            }
            p = q;
            dp = dq;
        }
        std::mem::swap(poly, tmp);
        if poly.len() < 3 {
            poly.clear();
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_clipped_by_diagonal_keeps_half_its_area() {
        let sq = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let mut out = Vec::new();
        let pl = Plane {
            normal: DVec3::new(1.0, 1.0, 0.0).normalize(),
            offset: 0.5f64.sqrt(),
        };
        clip_polygon(&sq, pl, &mut out);
        let area: f64 = (1..out.len() - 1)
            .map(|i| (out[i] - out[0]).cross(out[i + 1] - out[0]).z * 0.5)
            .sum();
        assert!((area - 0.5).abs() < 1e-15, "{area}");
        let mut poly = sq.clone();
        let mut tmp = Vec::new();
        let away = Plane {
            normal: DVec3::X,
            offset: -1.0,
        };
        clip_by_planes(&mut poly, &[pl, away], &mut tmp);
        assert!(poly.is_empty());
    }
}

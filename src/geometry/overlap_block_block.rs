//! The overlap of two convex blocks: volume, centroid (the contact point, paper Section 2.2),
//! contact normal and depth.
//!
//! # Method
//! Given any unit axis `n` (in practice the pair's previous normal), the overlap `A ∩ B` lies in
//! the slab `hB <= n.x <= hA` between B's lowest and A's highest support values along `n`.
//! Inside the slab, A equals the intersection of the half-spaces of its faces that reach into
//! the slab (a convex polytope is the intersection of its facets' half-spaces), and likewise
//! for B. The boundary of `A ∩ B` is then made of A's slab faces clipped by B's slab planes
//! (plus the slab's lower plane) and B's slab faces clipped by A's: each piece is a convex
//! polygon, so volume and centroid follow from the divergence theorem without building any
//! topology. The result is exact for every axis; a good axis only makes the slab thin, so that
//! for the thin lenses of a settled deposit a handful of faces take part ("clip only what can
//! overlap", PERFORMANCE.md). Faces reaching into the slab are found by a walk over the vertex
//! graph from the support vertex: the vertices above a level form a connected subgraph of a
//! convex polytope.
//!
//! # Normal and depth (NOTES, "contact geometry choices", option (b))
//! * Normal: the area vector of the part of the overlap's boundary that lies on A's surface
//!   (it points out of A, into B), averaged with the opposite of B's part (the two are equal
//!   and opposite for a closed boundary). It is an integral over the overlap, so it turns
//!   continuously as the blocks rotate, unlike the face-switching EPA direction.
//! * Depth: the thickness of the overlap region along that normal. For a face-face, an
//!   edge-face and a vertex-face contact this is the penetration of the deepest point, the
//!   quantity a linear spring of Table 1's stiffness (N per metre of overlap) is meant to act
//!   on; it also matches the block-wall definition (deepest vertex). Volume / area would give a
//!   third of it for a vertex poking into a face and half for an edge.
//!
//! Frames: B is posed by `rel` in A's frame; every output is in A's frame. Lengths in m.

use super::clip::{Plane, clip_by_planes};
use super::{Polyhedron, Pose};
use glam::DVec3;

/// Geometry of an overlapping pair, in A's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Overlap {
    /// Volume of `A ∩ B` (m^3).
    pub volume: f64,
    /// Centroid of `A ∩ B`: the contact point (m).
    pub centroid: DVec3,
    /// Unit contact normal, from A toward B.
    pub normal: DVec3,
    /// Thickness of the overlap along `normal` (m).
    pub depth: f64,
    /// Area of the part of the overlap boundary on either body (m^2).
    pub area: f64,
}

/// Outcome of a slab query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SlabOutcome {
    /// The supports along the axis do not overlap: the axis separates the bodies by `gap` (m).
    Separated { gap: f64 },
    /// The bodies overlap with positive volume.
    Overlapping(Overlap),
    /// The projections overlap but the bodies do not (or only touch): the axis is no
    /// separating axis; ask GJK for one.
    NoVolume,
}

/// Reusable buffers for overlap queries (one per thread); no allocation once warmed up.
#[derive(Debug, Default, Clone)]
pub struct OverlapScratch {
    walk_a: SlabWalk,
    walk_b: SlabWalk,
    epoch: u32,
    queue: Vec<u32>,
    planes_a: Vec<Plane>,
    planes_b: Vec<Plane>,
    /// The faces behind `planes_a[1..]` and `planes_b[1..]`: the only ones that can bound
    /// the overlap.
    kept_a: Vec<u32>,
    kept_b: Vec<u32>,
    poly: Vec<DVec3>,
    tmp: Vec<DVec3>,
    lens: Vec<DVec3>,
    /// The clipped boundary polygons: (first point in `lens`, point count, on A's surface).
    pieces: Vec<(u32, u32, bool)>,
    /// The faces of A and of B that bound the last overlap (those with a piece).
    piece_faces_a: Vec<u32>,
    piece_faces_b: Vec<u32>,
}

impl OverlapScratch {
    /// Empty buffers; they grow to the largest shapes met.
    pub fn new() -> OverlapScratch {
        OverlapScratch::default()
    }

    /// The faces of A and of B on which the boundary of the last overlap found lies: what
    /// kind of contact it is (a vertex in a face is one face against all those around a
    /// vertex, an edge across an edge two against two).
    pub fn piece_faces(&self) -> (&[u32], &[u32]) {
        (&self.piece_faces_a, &self.piece_faces_b)
    }

    /// Faces of A and of B that were clipped in the last overlap query (for profiles).
    pub fn last_face_counts(&self) -> (usize, usize) {
        (self.kept_a.len(), self.kept_b.len())
    }

    fn next_epoch(&mut self, a: &Polyhedron, b: &Polyhedron) {
        self.walk_a.fit(a);
        self.walk_b.fit(b);
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            // Wrapped: old stamps could alias the new epoch.
            self.walk_a.clear_stamps();
            self.walk_b.clear_stamps();
            self.epoch = 1;
        }
    }
}

/// Per-body buffers of the walk that finds the faces reaching into the slab.
#[derive(Debug, Default, Clone)]
struct SlabWalk {
    /// Visit stamps per vertex and per face (equal to the epoch when visited).
    stamp: Vec<u32>,
    fstamp: Vec<u32>,
    /// The faces found.
    faces: Vec<u32>,
    /// The vertices of the body's part inside the slab: vertices above the level and the
    /// points where their edges cross it (the part is their convex hull).
    points: Vec<DVec3>,
}

impl SlabWalk {
    fn fit(&mut self, p: &Polyhedron) {
        if self.stamp.len() < p.vertices().len() {
            self.stamp.resize(p.vertices().len(), 0);
        }
        if self.fstamp.len() < p.faces().len() {
            self.fstamp.resize(p.faces().len(), 0);
        }
    }

    fn clear_stamps(&mut self) {
        self.stamp.iter_mut().for_each(|s| *s = 0);
        self.fstamp.iter_mut().for_each(|s| *s = 0);
    }

    /// Collects the faces of `p` having a vertex with `dir . v > level`, walking from `start`
    /// (a vertex maximising `dir . v`), and the vertices of `p ∩ {dir . x >= level}`.
    fn collect(
        &mut self,
        p: &Polyhedron,
        dir: DVec3,
        level: f64,
        start: u32,
        epoch: u32,
        queue: &mut Vec<u32>,
    ) {
        queue.clear();
        self.faces.clear();
        self.points.clear();
        let verts = p.vertices();
        self.stamp[start as usize] = epoch;
        queue.push(start);
        let mut head = 0;
        while head < queue.len() {
            let v = queue[head];
            head += 1;
            for &f in p.vertex_faces(v) {
                if self.fstamp[f as usize] != epoch {
                    self.fstamp[f as usize] = epoch;
                    self.faces.push(f);
                }
            }
            let xv = verts[v as usize];
            let hv = dir.dot(xv);
            self.points.push(xv);
            for &u in p.neighbors(v) {
                let xu = verts[u as usize];
                let hu = dir.dot(xu);
                if hu > level {
                    if self.stamp[u as usize] != epoch {
                        self.stamp[u as usize] = epoch;
                        queue.push(u);
                    }
                } else {
                    self.points
                        .push(xv + (xu - xv) * ((hv - level) / (hv - hu)));
                }
            }
        }
    }
}

/// The smallest and largest signed distances (m) of the points beyond the plane.
#[inline]
fn excess_range(pl: Plane, pts: &[DVec3]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in pts {
        let d = pl.normal.dot(*x) - pl.offset;
        if d < lo {
            lo = d;
        }
        if d > hi {
            hi = d;
        }
    }
    (lo, hi)
}

/// Sorts one body's slab faces against the other body's slab part (vertices `pts`): the
/// planes that cut it become clippers (after the slab plane, which cuts the most), the faces
/// that reach it become polygons to clip. Returns false if a plane has every point outside:
/// it separates the bodies.
fn prune(
    faces: impl Iterator<Item = (u32, Plane)>,
    slab: Plane,
    pts: &[DVec3],
    eps: f64,
    planes: &mut Vec<Plane>,
    kept: &mut Vec<u32>,
) -> bool {
    planes.clear();
    kept.clear();
    planes.push(slab);
    for (f, pl) in faces {
        let (least, excess) = excess_range(pl, pts);
        if least > 0.0 {
            return false;
        }
        if excess > 0.0 {
            planes.push(pl);
        }
        if excess > -eps {
            kept.push(f);
        }
    }
    true
}

/// Running sums of the divergence-theorem integrals over boundary polygons.
struct Integrals {
    origin: DVec3,
    vol6: f64,
    moment: DVec3,
}

impl Integrals {
    #[inline]
    fn add(&mut self, poly: &[DVec3]) -> DVec3 {
        let o = self.origin;
        let p0 = poly[0] - o;
        let mut area = DVec3::ZERO;
        for k in 1..poly.len() - 1 {
            let p1 = poly[k] - o;
            let p2 = poly[k + 1] - o;
            let v6 = p0.dot(p1.cross(p2));
            self.vol6 += v6;
            self.moment += v6 * (p0 + p1 + p2);
            area += (p1 - p0).cross(p2 - p0);
        }
        0.5 * area
    }
}

/// The overlap of A and B (posed by `rel` in A's frame) using the slab along the unit `axis`
/// (A's frame, pointing from A toward B). `hints` are support-vertex hints for A and B,
/// updated in place.
///
/// One function, longer than most: its steps (support planes, faces in the slab, clipping of
/// each against the other body, the sums of the closed surface) share the clipped polygons and
/// the running sums, and are read top to bottom as the module doc's algorithm.
pub fn overlap_block_block(
    a: &Polyhedron,
    b: &Polyhedron,
    rel: &Pose,
    axis: DVec3,
    hints: &mut [u32; 2],
    s: &mut OverlapScratch,
) -> SlabOutcome {
    let rt = rel.rot.transpose();
    let axis_b = rt * axis;
    let ia = a.support_from(axis, hints[0]);
    let ib = b.support_from(-axis_b, hints[1]);
    hints[0] = ia;
    hints[1] = ib;
    let va = a.vertices()[ia as usize];
    let vb = rel.apply(b.vertices()[ib as usize]);
    let h_a = axis.dot(va);
    let h_b = axis.dot(vb);
    if h_a <= h_b {
        return SlabOutcome::Separated { gap: h_b - h_a };
    }
    s.next_epoch(a, b);
    let epoch = s.epoch;
    s.walk_a.collect(a, axis, h_b, ia, epoch, &mut s.queue);
    // B's vertices below A's top, in B's frame: -axis_b . v > -(h_a - axis . t).
    let level_b = -(h_a - axis.dot(rel.pos));
    s.walk_b
        .collect(b, -axis_b, level_b, ib, epoch, &mut s.queue);
    // B's slab part in A's frame.
    for x in s.walk_b.points.iter_mut() {
        *x = rel.apply(*x);
    }
    // Prune with the other body's slab part (the hull of its points). A plane holding all of
    // them inside cannot cut the polygons clipped against it, which lie in that part: it is
    // dropped as a clipper. If it holds them all strictly inside (by more than round-off),
    // its own face cannot meet that part either and bounds no piece of the overlap: it is
    // dropped as a polygon. A plane with all of them outside separates the bodies.
    let eps = 1e-12 * (a.bounding_radius() + b.bounding_radius());
    let slab_a = Plane {
        normal: axis,
        offset: h_a,
    };
    let slab_b = Plane {
        normal: -axis,
        offset: -h_b,
    };
    let faces_a = s.walk_a.faces.iter().map(|&f| {
        let pl = Plane {
            normal: a.normals()[f as usize],
            offset: a.offsets()[f as usize],
        };
        (f, pl)
    });
    if !prune(
        faces_a,
        slab_a,
        &s.walk_b.points,
        eps,
        &mut s.planes_a,
        &mut s.kept_a,
    ) {
        return SlabOutcome::NoVolume;
    }
    let faces_b = s.walk_b.faces.iter().map(|&f| {
        let n = rel.rot * b.normals()[f as usize];
        let pl = Plane {
            normal: n,
            offset: b.offsets()[f as usize] + n.dot(rel.pos),
        };
        (f, pl)
    });
    if !prune(
        faces_b,
        slab_b,
        &s.walk_a.points,
        eps,
        &mut s.planes_b,
        &mut s.kept_b,
    ) {
        return SlabOutcome::NoVolume;
    }
    // Clip first, integrate after: the divergence-theorem origin must lie in the lens itself,
    // or for a vanishing overlap the tetrahedra from a far origin cancel to round-off and the
    // centroid lands anywhere (seen at depth 2e-10 m: 33 mm away).
    s.lens.clear();
    s.pieces.clear();
    s.piece_faces_a.clear();
    s.piece_faces_b.clear();
    let av = a.vertices();
    for &f in &s.kept_a {
        let [i, j, k] = a.faces()[f as usize];
        s.poly.clear();
        s.poly
            .extend_from_slice(&[av[i as usize], av[j as usize], av[k as usize]]);
        clip_by_planes(&mut s.poly, &s.planes_b, &mut s.tmp);
        if s.poly.len() >= 3 {
            s.pieces
                .push((s.lens.len() as u32, s.poly.len() as u32, true));
            s.piece_faces_a.push(f);
            s.lens.extend_from_slice(&s.poly);
        }
    }
    let bv = b.vertices();
    for &f in &s.kept_b {
        let [i, j, k] = b.faces()[f as usize];
        s.poly.clear();
        s.poly.extend_from_slice(&[
            rel.apply(bv[i as usize]),
            rel.apply(bv[j as usize]),
            rel.apply(bv[k as usize]),
        ]);
        clip_by_planes(&mut s.poly, &s.planes_a, &mut s.tmp);
        if s.poly.len() >= 3 {
            s.pieces
                .push((s.lens.len() as u32, s.poly.len() as u32, false));
            s.piece_faces_b.push(f);
            s.lens.extend_from_slice(&s.poly);
        }
    }
    if s.lens.is_empty() {
        return SlabOutcome::NoVolume;
    }
    let (mut lo, mut hi) = (s.lens[0], s.lens[0]);
    for p in &s.lens {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let mut acc = Integrals {
        origin: 0.5 * (lo + hi),
        vol6: 0.0,
        moment: DVec3::ZERO,
    };
    let (mut area_a, mut area_b) = (DVec3::ZERO, DVec3::ZERO);
    for &(start, len, on_a) in &s.pieces {
        let piece = &s.lens[start as usize..(start + len) as usize];
        let av = acc.add(piece);
        if on_a {
            area_a += av;
        } else {
            area_b += av;
        }
    }
    let volume = acc.vol6 / 6.0;
    let svec = area_a - area_b;
    let slen = svec.length();
    if volume.is_nan() || slen.is_nan() || volume <= 0.0 || slen <= 0.0 {
        return SlabOutcome::NoVolume;
    }
    let mut centroid = acc.origin + acc.moment / (4.0 * acc.vol6);
    // Last line of defence for lenses thinner than round-off resolves: the centroid of a
    // convex region lies within its bounding box; outside it, the box centre stands in.
    let margin = 1e-9 * (hi - lo).length();
    if centroid.cmplt(lo - DVec3::splat(margin)).any()
        || centroid.cmpgt(hi + DVec3::splat(margin)).any()
    {
        centroid = acc.origin;
    }
    let normal = svec / slen;
    let (mut dlo, mut dhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in &s.lens {
        let h = normal.dot(*p);
        dlo = dlo.min(h);
        dhi = dhi.max(h);
    }
    SlabOutcome::Overlapping(Overlap {
        volume,
        centroid,
        normal,
        depth: dhi - dlo,
        area: 0.5 * slen,
    })
}

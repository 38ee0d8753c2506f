//! ParaView output: VTK XML unstructured grids (`.vtu`) and a time-series index (`.pvd`).
//!
//! Each frame is three files, one per part of the PVD index:
//! - `grains_NNNNNN.vtu`: every grain one VTK_POLYHEDRON cell, its faces the block's hull
//!   triangles (a sphere: an icosahedron of its radius), with cell data `grain_id`,
//!   `velocity` (m/s), `spin` (rad/s), `coordination` (contacts with a non-zero normal force),
//!   `displacement` (m, the unwrapped centroid's since the reference the caller gives, the
//!   shaking's start in a run). One cell a grain keeps the file at about 4 kB a block, a
//!   fifth of what triangles with the fields repeated on them take;
//! - `fluid_NNNNNN.vtu`: the SPH particles as VTK_VERTEX cells with point data `id`,
//!   `pressure` and `excess_pressure` (Pa), `porosity`, `density` (kg/m^3), `velocity` (m/s);
//! - `contacts_NNNNNN.vtu`: each touching grain-grain contact as a VTK_LINE from one
//!   centroid to the other's nearest periodic image, with cell data `normal_force` and
//!   `shear_force` (N, magnitudes; the shear part is `sqrt(|F|^2 - F_n^2)`) and `force` (N,
//!   on the second grain).
//!
//! Arrays are `format="binary"`: base64 of a UInt64 byte count followed by the little-endian
//! values, as VTK's own writer makes them. Positions are the wrapped ones of the state, so a
//! block across a periodic side sticks out of the box rather than being cut. The index
//! `series.pvd` lists every frame with its model time (s) and is rewritten through a
//! temporary file at each frame, so that a run stopped at any point leaves a valid index of
//! the frames written.

use super::IoError;
use crate::dem::{DemSystem, Shape};
use base64::Engine;
use glam::DVec3;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const POLYHEDRON: u8 = 42;
const VERTEX: u8 = 1;
const LINE: u8 = 3;

/// A fluid as the VTU file shows it: the state's arrays and the excess pressure per particle.
#[derive(Debug, Clone, Copy)]
pub struct FluidView<'a> {
    pub fluid: &'a crate::sph::FluidState,
    /// Excess pore pressure per particle (Pa), in the state's order.
    pub excess: &'a [f64],
}

/// A series of frames in one folder with its PVD index (module doc).
#[derive(Debug, Clone)]
pub struct Series {
    dir: PathBuf,
    /// Model time (s) of each frame written.
    times: Vec<f64>,
}

impl Series {
    /// A series in `dir` (created if missing), with no frame yet.
    pub fn create(dir: &Path) -> Result<Series, IoError> {
        std::fs::create_dir_all(dir).map_err(|e| IoError::new(dir, e))?;
        Ok(Series {
            dir: dir.to_path_buf(),
            times: Vec::new(),
        })
    }

    /// A series in `dir` that already holds the frames at model times `times` (a resumed
    /// run's): the index is rewritten to list just those, and the next frame written is the
    /// one after them.
    pub fn restore(dir: &Path, times: Vec<f64>, with_fluid: bool) -> Result<Series, IoError> {
        let s = Series {
            times,
            ..Series::create(dir)?
        };
        if !s.times.is_empty() {
            s.index(with_fluid)?;
        }
        Ok(s)
    }

    /// Model times (s) of the frames written.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Frames written so far.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether no frame was written.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Model time of the last frame (s).
    pub fn last_time(&self) -> Option<f64> {
        self.times.last().copied()
    }

    /// The folder of the series.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Writes one frame at model time `time` (s): the grains of `dem` with displacements
    /// against the unwrapped centroids `reference` (m, by grain index; none gives zero), the
    /// fluid if there is one, the contacts; then the index.
    pub fn write(
        &mut self,
        time: f64,
        dem: &DemSystem,
        reference: Option<&[DVec3]>,
        fluid: Option<FluidView<'_>>,
    ) -> Result<(), IoError> {
        let k = self.times.len();
        let path = |part: &str| self.dir.join(format!("{part}_{k:06}.vtu"));
        write_file(&path("grains"), &grains(dem, reference))?;
        if let Some(f) = fluid {
            write_file(&path("fluid"), &fluid_points(f))?;
        }
        write_file(&path("contacts"), &contacts(dem))?;
        self.times.push(time);
        self.index(fluid.is_some())
    }

    fn index(&self, with_fluid: bool) -> Result<(), IoError> {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" \
             byte_order=\"LittleEndian\">\n<Collection>\n",
        );
        let parts: &[&str] = if with_fluid {
            &["grains", "fluid", "contacts"]
        } else {
            &["grains", "contacts"]
        };
        for (k, t) in self.times.iter().enumerate() {
            for (p, part) in parts.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "<DataSet timestep=\"{t:e}\" part=\"{p}\" name=\"{part}\" \
                     file=\"{part}_{k:06}.vtu\"/>"
                );
            }
        }
        s += "</Collection>\n</VTKFile>\n";
        let path = self.dir.join("series.pvd");
        let tmp = self.dir.join("series.pvd.tmp");
        write_file(&tmp, &s)?;
        std::fs::rename(&tmp, &path).map_err(|e| IoError::new(&path, e))
    }
}

fn write_file(path: &Path, text: &str) -> Result<(), IoError> {
    std::fs::write(path, text).map_err(|e| IoError::new(path, e))
}

/// An unstructured grid under construction: points, cells and their data arrays.
#[derive(Default)]
struct Grid {
    points: Vec<DVec3>,
    connectivity: Vec<i64>,
    offsets: Vec<i64>,
    types: Vec<u8>,
    /// Polyhedra only: per cell its face count, then each face's point count and points;
    /// and the end of each cell's stream.
    faces: Vec<i64>,
    faceoffsets: Vec<i64>,
    point_data: Vec<(String, Array)>,
    cell_data: Vec<(String, Array)>,
}

enum Array {
    F64 { components: usize, values: Vec<f64> },
    I64(Vec<i64>),
}

impl Array {
    fn vectors(v: impl Iterator<Item = DVec3>) -> Array {
        Array::F64 {
            components: 3,
            values: v.flat_map(|x| x.to_array()).collect(),
        }
    }

    fn scalars(v: impl Iterator<Item = f64>) -> Array {
        Array::F64 {
            components: 1,
            values: v.collect(),
        }
    }
}

impl Grid {
    fn cell(&mut self, kind: u8, points: impl Iterator<Item = i64>) {
        self.connectivity.extend(points);
        self.offsets.push(self.connectivity.len() as i64);
        self.types.push(kind);
    }

    fn fits_i32(&self) -> bool {
        let max = |v: &[i64]| v.last().copied().unwrap_or(0);
        let limit = i32::MAX as i64;
        self.points.len() as i64 <= limit
            && max(&self.offsets) <= limit
            && self.faces.len() as i64 <= limit
    }

    fn xml(&self) -> String {
        let mut s = format!(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" \
             byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n\
             <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n<Points>\n",
            self.points.len(),
            self.types.len()
        );
        let coords = self.points.iter().flat_map(|p| p.to_array());
        data_array(&mut s, "Points", "Float64", 3, bytes_f64(coords));
        s += "</Points>\n<Cells>\n";
        let ints = |v: &[i64]| bytes_i64(v.iter().copied());
        // Cell arrays as Int32 (VTK converts them to its id type): a third of the grains'
        // file is their faces. Counts past 2^31 need Int64.
        let narrow = self.fits_i32();
        let kind = if narrow { "Int32" } else { "Int64" };
        let cells = |v: &[i64]| -> Vec<u8> {
            if narrow {
                v.iter().flat_map(|&x| (x as i32).to_le_bytes()).collect()
            } else {
                bytes_i64(v.iter().copied())
            }
        };
        data_array(&mut s, "connectivity", kind, 1, cells(&self.connectivity));
        data_array(&mut s, "offsets", kind, 1, cells(&self.offsets));
        data_array(&mut s, "types", "UInt8", 1, self.types.clone());
        if !self.faces.is_empty() {
            data_array(&mut s, "faces", kind, 1, cells(&self.faces));
            data_array(&mut s, "faceoffsets", kind, 1, cells(&self.faceoffsets));
        }
        s += "</Cells>\n";
        for (tag, list) in [
            ("PointData", &self.point_data),
            ("CellData", &self.cell_data),
        ] {
            s += &format!("<{tag}>\n");
            for (name, a) in list {
                match a {
                    Array::F64 { components, values } => data_array(
                        &mut s,
                        name,
                        "Float64",
                        *components,
                        bytes_f64(values.iter().copied()),
                    ),
                    Array::I64(v) => data_array(&mut s, name, "Int64", 1, ints(v)),
                }
            }
            s += &format!("</{tag}>\n");
        }
        s += "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
        s
    }
}

fn bytes_f64(v: impl Iterator<Item = f64>) -> Vec<u8> {
    v.flat_map(f64::to_le_bytes).collect()
}

fn bytes_i64(v: impl Iterator<Item = i64>) -> Vec<u8> {
    v.flat_map(i64::to_le_bytes).collect()
}

/// One `DataArray` in VTK's inline binary form: base64 of the byte count (UInt64) and bytes.
fn data_array(s: &mut String, name: &str, kind: &str, components: usize, bytes: Vec<u8>) {
    let mut block = (bytes.len() as u64).to_le_bytes().to_vec();
    block.extend(bytes);
    // Scalars carry no component count: readers then give one value per item, not rows of 1.
    let comps = if components == 1 {
        String::new()
    } else {
        format!(" NumberOfComponents=\"{components}\"")
    };
    let _ = writeln!(
        s,
        "<DataArray type=\"{kind}\" Name=\"{name}\"{comps} format=\"binary\">{}</DataArray>",
        base64::engine::general_purpose::STANDARD.encode(block)
    );
}

/// The grains as polyhedra with their cell data (module doc).
fn grains(dem: &DemSystem, reference: Option<&[DVec3]>) -> String {
    let st = dem.state();
    let shapes = dem.library().shapes();
    let lengths = dem.config().domain.lengths();
    let mut coordination = vec![0i64; st.len()];
    for c in dem.contacts().filter(|c| c.normal_force != 0.0) {
        coordination[c.a] += 1;
        coordination[c.b] += 1;
    }
    let mut g = Grid::default();
    let ico = crate::geometry::mesh::icosahedron();
    for a in 0..st.len() {
        let (vertices, faces): (Vec<DVec3>, &[[u32; 3]]) = match &shapes[st.shape[a] as usize] {
            Shape::Block(p) => (p.vertices().to_vec(), p.faces()),
            Shape::Sphere(r) => (ico.0.iter().map(|v| *v * *r).collect(), &ico.1),
        };
        let base = g.points.len() as i64;
        let (x, q) = (st.position[a], st.orientation[a]);
        g.points.extend(vertices.iter().map(|v| x + q * *v));
        g.cell(POLYHEDRON, (0..vertices.len() as i64).map(|i| base + i));
        g.faces.push(faces.len() as i64);
        for f in faces {
            g.faces.push(3);
            g.faces.extend(f.iter().map(|&i| base + i as i64));
        }
        g.faceoffsets.push(g.faces.len() as i64);
    }
    let unwrapped = |a: usize| {
        let p = st.periods[a];
        st.position[a] + DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) * lengths
    };
    let per = |f: &dyn Fn(usize) -> DVec3| Array::vectors((0..st.len()).map(f));
    g.cell_data = vec![
        (
            "grain_id".into(),
            Array::I64(st.id.iter().map(|&i| i as i64).collect()),
        ),
        ("velocity".into(), per(&|a| st.velocity[a])),
        ("spin".into(), per(&|a| st.angular_velocity[a])),
        ("coordination".into(), Array::I64(coordination)),
        (
            "displacement".into(),
            per(&|a| reference.map_or(DVec3::ZERO, |r| unwrapped(a) - r[a])),
        ),
    ];
    g.xml()
}

/// The fluid particles as points (module doc).
fn fluid_points(v: FluidView<'_>) -> String {
    let f = v.fluid;
    let mut g = Grid {
        points: f.position.clone(),
        ..Grid::default()
    };
    for i in 0..f.len() {
        g.cell(VERTEX, std::iter::once(i as i64));
    }
    let s = |x: &[f64]| Array::scalars(x.iter().copied());
    g.point_data = vec![
        (
            "id".into(),
            Array::I64(f.id.iter().map(|&i| i as i64).collect()),
        ),
        ("pressure".into(), s(&f.pressure)),
        ("excess_pressure".into(), s(v.excess)),
        ("porosity".into(), s(&f.porosity)),
        ("density".into(), s(&f.density)),
        (
            "velocity".into(),
            Array::vectors(f.velocity.iter().copied()),
        ),
    ];
    g.xml()
}

/// The touching contacts as lines (module doc).
fn contacts(dem: &DemSystem) -> String {
    let st = dem.state();
    let domain = dem.config().domain;
    let mut g = Grid::default();
    let (mut normal, mut shear, mut force) = (Vec::new(), Vec::new(), Vec::new());
    for c in dem.contacts() {
        let xa = st.position[c.a];
        let xb = xa + domain.min_image(st.position[c.b] - xa);
        let k = g.points.len() as i64;
        g.points.extend([xa, xb]);
        g.cell(LINE, [k, k + 1].into_iter());
        normal.push(c.normal_force.abs());
        shear.push(
            (c.force.length_squared() - c.normal_force * c.normal_force)
                .max(0.0)
                .sqrt(),
        );
        force.push(c.force);
    }
    g.cell_data = vec![
        ("normal_force".into(), Array::scalars(normal.into_iter())),
        ("shear_force".into(), Array::scalars(shear.into_iter())),
        ("force".into(), Array::vectors(force.into_iter())),
    ];
    g.xml()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_binary_array_is_its_byte_count_then_its_little_endian_values_in_base64() {
        let mut s = String::new();
        data_array(
            &mut s,
            "x",
            "Float64",
            1,
            bytes_f64([1.5, -2.0].into_iter()),
        );
        let text = s.split('>').nth(1).unwrap().split('<').next().unwrap();
        let raw = base64::engine::general_purpose::STANDARD
            .decode(text)
            .unwrap();
        assert_eq!(u64::from_le_bytes(raw[..8].try_into().unwrap()), 16);
        assert_eq!(f64::from_le_bytes(raw[8..16].try_into().unwrap()), 1.5);
        assert_eq!(f64::from_le_bytes(raw[16..24].try_into().unwrap()), -2.0);
    }
}

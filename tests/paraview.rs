//! The ParaView files, read back by an independent reader: Python's `meshio` (and the PVD
//! index by Python's own XML parser). The saturated 1,200-block deposit after one coupled
//! step is written as one frame; the reader must find the counts, the fields' values and the
//! grains' volumes (from each polyhedron's faces by the divergence theorem, which also needs
//! every face to point outward) that the state holds.
//!
//! The same frame goes through VTK's own XML reader (ParaView's), whose polyhedron cells must
//! give the same volumes. `.ci/run` installs meshio and vtk and sets
//! `QUICKSAND_REQUIRE_VTK_READERS=1`, so there the test cannot pass without both readers;
//! elsewhere, without Python and the modules, it says so and passes.

use glam::DVec3;
use quicksand::dem::Shape;
use quicksand::io;
use quicksand::io::vtk::{FluidView, Series};
use quicksand::scenario::saturated::Saturation;
use quicksand::step::GrainMotion;
use std::path::Path;
use std::process::Command;

const READER: &str = r#"
import json, sys
import xml.etree.ElementTree as ET
import meshio
import numpy as np

d = sys.argv[1]
out = {}
g = meshio.read(d + "/grains_000000.vtu")
out["cell_kinds"] = sorted({b.type.rstrip("0123456789") for b in g.cells})
cells = [c for b in g.cells for c in b.data]
p = g.points
out["grain_points"] = len(p)
out["triangles"] = sum(len(c) for c in cells)
def volume(c):
    t = np.array(c)
    return float(np.einsum("ij,ij->i", p[t[:, 0]], np.cross(p[t[:, 1]], p[t[:, 2]])).sum() / 6.0)
out["volumes_sorted"] = sorted(volume(c) for c in cells)
gid = np.concatenate(g.cell_data["grain_id"])
out["grain_ids_sorted"] = sorted(int(k) for k in gid)
disp = np.concatenate(g.cell_data["displacement"])
out["displacement_x"] = [float(disp[:, 0].min()), float(disp[:, 0].max())]
out["velocity_sum"] = np.concatenate(g.cell_data["velocity"]).sum(axis=0).tolist()
out["coordination_sum"] = int(np.concatenate(g.cell_data["coordination"]).sum())
f = meshio.read(d + "/fluid_000000.vtu")
out["fluid_points"] = len(f.points)
out["vertex_cells"] = int(sum(len(b.data) for b in f.cells if b.type == "vertex"))
out["pressure_17"] = float(f.point_data["pressure"][17])
out["excess_17"] = float(f.point_data["excess_pressure"][17])
out["porosity_mean"] = float(np.mean(f.point_data["porosity"]))
out["fluid_z_17"] = float(f.points[17, 2])
c = meshio.read(d + "/contacts_000000.vtu")
out["lines"] = int(sum(len(b.data) for b in c.cells if b.type == "line"))
out["normal_force_sum"] = float(np.concatenate(c.cell_data["normal_force"]).sum())
out["shear_force_sum"] = float(np.concatenate(c.cell_data["shear_force"]).sum())
seg = c.points[1::2] - c.points[0::2]
out["longest_line"] = float(np.linalg.norm(seg, axis=1).max())
pvd = ET.parse(d + "/series.pvd").getroot()
out["pvd"] = [(s.get("part"), s.get("file"), float(s.get("timestep"))) for s in pvd.iter("DataSet")]
print(json.dumps(out))
"#;

/// The same files through VTK's own XML reader (ParaView's), where Python has `vtk`.
const VTK_READER: &str = r#"
import json, sys
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy
d = sys.argv[1]
def read(part):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(d + "/" + part + "_000000.vtu")
    r.Update()
    return r.GetOutput()
g = read("grains")
p = vtk_to_numpy(g.GetPoints().GetData())
vol = 0.0
for i in range(g.GetNumberOfCells()):
    cell = g.GetCell(i)
    for k in range(cell.GetNumberOfFaces()):
        face = cell.GetFace(k)
        a, b, c = (p[face.GetPointId(j)] for j in range(3))
        vol += float(np.dot(a, np.cross(b, c))) / 6.0
f = read("fluid")
c = read("contacts")
print(json.dumps({
    "cells": g.GetNumberOfCells(),
    "types": sorted({g.GetCellType(i) for i in range(g.GetNumberOfCells())}),
    "volume": vol,
    "fluid": f.GetNumberOfPoints(),
    "pressure_17": float(vtk_to_numpy(f.GetPointData().GetArray("pressure"))[17]),
    "lines": c.GetNumberOfCells(),
}))
"#;

/// Runs `script` on `dir` with python3; `None` if python3 or the module it imports is not
/// here (and `required` is false).
fn python(script: &str, dir: &Path, required: bool) -> Option<serde_json::Value> {
    let run = Command::new("python3")
        .arg("-c")
        .arg(script)
        .arg(dir)
        .output();
    match run {
        Ok(o) if o.status.success() => Some(serde_json::from_slice(&o.stdout).unwrap()),
        other => {
            let why = match other {
                Ok(o) => String::from_utf8_lossy(&o.stderr).into_owned(),
                Err(e) => e.to_string(),
            };
            assert!(!required, "the reader is required but failed: {why}");
            eprintln!("skipped: the reader failed or is not here ({why})");
            None
        }
    }
}

fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing: {v}"))
}

fn close(a: f64, b: f64, rel: f64, what: &str) {
    assert!(
        (a - b).abs() <= rel * b.abs().max(1e-300),
        "{what}: read {a}, state {b}"
    );
}

#[test]
fn a_frame_reads_back_in_meshio_with_the_states_counts_fields_and_volumes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let d = io::deposit::load(&root.join("fixtures/deposit_1200_resettled.json")).unwrap();
    let sat = Saturation {
        resettle_steps: 60_000,
        ..Saturation::paper()
    };
    let (mut sim, z_s) = sat.build(&d, GrainMotion::Free).unwrap();
    sim.step().unwrap();
    let dir = root.join("out/tests/paraview");
    let _ = std::fs::remove_dir_all(&dir);
    let mut series = Series::create(&dir).unwrap();
    // Displacements against a reference 1 mm behind each unwrapped centroid along x.
    let dem = sim.dem();
    let st = dem.state();
    let l = dem.config().domain.lengths();
    let shift = DVec3::new(1e-3, 0.0, 0.0);
    let reference: Vec<DVec3> = (0..st.len())
        .map(|a| {
            let p = st.periods[a];
            st.position[a] + DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) * l - shift
        })
        .collect();
    let f = sim.fluid();
    let g = sim.gravity();
    let excess: Vec<f64> = (0..f.len())
        .map(|i| quicksand::sph::excess_pressure(f.pressure[i], f.position[i].z, 1000.0, g, z_s))
        .collect();
    series
        .write(
            sim.time(),
            dem,
            Some(&reference),
            Some(FluidView {
                fluid: f,
                excess: &excess,
            }),
        )
        .unwrap();

    let required = std::env::var_os("QUICKSAND_REQUIRE_VTK_READERS").is_some();
    let Some(v) = python(READER, &dir, required) else {
        return;
    };

    // The state's own counts and sums.
    let shapes = dem.library().shapes();
    let (mut points, mut triangles, mut volumes) = (0, 0, Vec::new());
    for a in 0..st.len() {
        let Shape::Block(p) = &shapes[st.shape[a] as usize] else {
            panic!("the deposit is of blocks");
        };
        points += p.vertices().len();
        triangles += p.faces().len();
        volumes.push(p.volume());
    }
    volumes.sort_by(f64::total_cmp);
    let mut ids = st.id.clone();
    ids.sort();
    let touching: Vec<_> = dem.contacts().collect();
    let coordination = 2 * touching.iter().filter(|c| c.normal_force != 0.0).count();
    let normal: f64 = touching.iter().map(|c| c.normal_force.abs()).sum();
    assert_eq!(v["cell_kinds"], serde_json::json!(["polyhedron"]));
    assert_eq!(v["grain_points"], points);
    assert_eq!(v["triangles"], triangles);
    assert_eq!(v["grain_ids_sorted"], serde_json::json!(ids));
    // The divergence theorem over each written polyhedron gives the grains' volumes, grain by
    // grain (sorted, since the reader groups cells by their point count).
    let read: Vec<f64> = serde_json::from_value(v["volumes_sorted"].clone()).unwrap();
    assert_eq!(read.len(), volumes.len());
    for (k, (r, w)) in read.iter().zip(&volumes).enumerate() {
        close(*r, *w, 1e-9, &format!("volume {k}"));
    }
    for (k, x) in v["displacement_x"].as_array().unwrap().iter().enumerate() {
        close(
            x.as_f64().unwrap(),
            1e-3,
            1e-9,
            &format!("displacement bound {k}"),
        );
    }
    let sum: Vec<f64> = serde_json::from_value(v["velocity_sum"].clone()).unwrap();
    let scale: f64 = st.velocity.iter().map(|v| v.length()).sum();
    let want = st.velocity.iter().copied().sum::<DVec3>();
    for k in 0..3 {
        assert!(
            (sum[k] - want[k]).abs() <= 1e-12 * scale,
            "velocity sum {k}: read {}, state {}",
            sum[k],
            want[k]
        );
    }
    assert_eq!(v["coordination_sum"], coordination);
    assert_eq!(v["fluid_points"], f.len());
    assert_eq!(v["vertex_cells"], f.len());
    assert_eq!(num(&v, "pressure_17"), f.pressure[17]);
    assert_eq!(num(&v, "excess_17"), excess[17]);
    assert_eq!(num(&v, "fluid_z_17"), f.position[17].z);
    let n_mean = f.porosity.iter().sum::<f64>() / f.len() as f64;
    close(num(&v, "porosity_mean"), n_mean, 1e-12, "mean porosity");
    assert_eq!(v["lines"], touching.len());
    close(
        num(&v, "normal_force_sum"),
        normal,
        1e-12,
        "normal force sum",
    );
    assert!(num(&v, "shear_force_sum").is_finite());
    // Lines join the nearest images: none longer than two bounding radii.
    let r_max = dem.library().max_bounding_radius();
    assert!(
        num(&v, "longest_line") <= 2.0 * r_max,
        "{}",
        v["longest_line"]
    );
    // The index names the three parts of frame 0 at the state's time.
    let pvd = v["pvd"].as_array().unwrap();
    assert_eq!(pvd.len(), 3, "{pvd:?}");
    for (k, part) in ["grains", "fluid", "contacts"].into_iter().enumerate() {
        assert_eq!(pvd[k][0], k.to_string());
        assert_eq!(pvd[k][1], format!("{part}_000000.vtu"));
        close(pvd[k][2].as_f64().unwrap(), sim.time(), 1e-12, "frame time");
    }
    // ParaView's own reader sees the same grains, fluid and contacts, and its polyhedron
    // cells' faces give the same volumes. (Not VTK's own cell volume: `vtkCellSizeFilter`
    // reads up to 4e-4 low on 468 of these 1,200 polyhedra, against the divergence theorem
    // over the faces it parsed.)
    if let Some(k) = python(VTK_READER, &dir, required) {
        assert_eq!(k["cells"], st.len());
        assert_eq!(k["types"], serde_json::json!([42]));
        close(
            num(&k, "volume"),
            volumes.iter().sum(),
            1e-9,
            "VTK's volume",
        );
        assert_eq!(k["fluid"], f.len());
        assert_eq!(num(&k, "pressure_17"), f.pressure[17]);
        assert_eq!(k["lines"], touching.len());
    }
}

//! Deposit files, format `quicksand-deposit-1`: a [`Deposit`] as one line of JSON
//! (serde_json with `float_roundtrip`, so every f64 loads back to the same bits and a loaded
//! file saves back byte for byte). Units are those of the deposit (SI: m, kg, s).
//!
//! The file holds the spec, the box, the grain state, the report, the contact history and the
//! record of a buoyant re-settling. Shapes that the spec regenerates (blocks `0..count` of its
//! seed) are stored as a count and an FNV-1a fingerprint of every number that defines them, so
//! a 2,000-block deposit is about 2 MB instead of 20; loading regenerates them and refuses a
//! file whose fingerprint no longer matches (the shape generator has changed). Other libraries
//! are stored in full. Loading checks the array lengths, the shape indices, and each grain's
//! mass against its shape and the spec's density.

use super::DepositFileError;
use crate::dem::{DemError, GrainState, SavedContacts, Shape, ShapeLibrary};
use crate::domain::Domain;
use crate::scenario::deposit::{Deposit, DepositReport, DepositSpec, Resettled};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The format tag of deposit files.
pub const FORMAT: &str = "quicksand-deposit-1";

/// Where a deposit file's shapes come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum ShapeSource {
    /// Regenerated on load from the spec (sphericity, gradation, seed; grain shape `k` is
    /// block `k` of the seed), and checked against the fingerprint of the saved shapes.
    Generated { count: usize, fingerprint: u64 },
    /// Stored in full.
    Stored(ShapeLibrary),
}

/// The file form of a [`Deposit`]: shapes by reference when they can be regenerated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct DepositFile {
    format: String,
    spec: DepositSpec,
    domain: Domain,
    shapes: ShapeSource,
    state: GrainState,
    report: DepositReport,
    #[serde(default)]
    contacts: SavedContacts,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    resettled: Option<Resettled>,
}

/// FNV-1a over every number that defines the shapes (vertex bits, faces, sphere radii).
pub fn library_fingerprint(library: &ShapeLibrary) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for s in library.shapes() {
        match s {
            Shape::Block(p) => {
                eat(1);
                for v in p.vertices() {
                    v.to_array().iter().for_each(|c| eat(c.to_bits()));
                }
                for f in p.faces() {
                    f.iter().for_each(|&i| eat(i as u64));
                }
            }
            Shape::Sphere(r) => {
                eat(2);
                eat(r.to_bits());
            }
        }
    }
    h
}

/// The deposit as JSON text. Shapes that the spec regenerates are stored as a
/// fingerprint only (a 2,000-block deposit is then about 2 MB instead of 20).
pub fn to_json(deposit: &Deposit) -> Result<String, DemError> {
    let fp = library_fingerprint(&deposit.library);
    // A tiled deposit repeats the shapes of its source: the first `len` blocks of the seed.
    let generated = deposit.library.len() <= deposit.spec.grains
        && deposit
            .spec
            .library_of(deposit.library.len())
            .is_ok_and(|l| library_fingerprint(&l) == fp && l == deposit.library);
    let file = DepositFile {
        format: FORMAT.to_string(),
        spec: deposit.spec.clone(),
        domain: deposit.domain,
        shapes: if generated {
            ShapeSource::Generated {
                count: deposit.library.len(),
                fingerprint: fp,
            }
        } else {
            ShapeSource::Stored(deposit.library.clone())
        },
        state: deposit.state.clone(),
        report: deposit.report,
        contacts: deposit.contacts.clone(),
        resettled: deposit.resettled,
    };
    serde_json::to_string(&file).map_err(|e| DemError::State(e.to_string()))
}

/// A deposit from JSON text, checked for consistency: array lengths, shape indices,
/// regenerated shapes against the fingerprint, and each grain's mass against its shape.
pub fn from_json(text: &str) -> Result<Deposit, DemError> {
    let f: DepositFile = serde_json::from_str(text).map_err(|e| DemError::State(e.to_string()))?;
    if f.format != FORMAT {
        return Err(DemError::State(format!(
            "format {:?} is not allowed: expected {FORMAT:?}",
            f.format
        )));
    }
    f.state.check_lengths().map_err(DemError::State)?;
    let library = match f.shapes {
        ShapeSource::Stored(l) => l,
        ShapeSource::Generated { count, fingerprint } => {
            if count == 0 || count > f.spec.grains {
                return Err(DemError::State(format!(
                    "{count} generated shapes for a spec of {} grains: allowed are 1 to \
                     {} (a tiled deposit repeats fewer shapes than it has grains)",
                    f.spec.grains, f.spec.grains
                )));
            }
            let l = f.spec.library_of(count)?;
            let got = library_fingerprint(&l);
            if got != fingerprint {
                return Err(DemError::State(format!(
                    "regenerated shapes have fingerprint {got:#x}, the file says \
                     {fingerprint:#x}: the shape generator has changed since the file was \
                     written"
                )));
            }
            l
        }
    };
    for (k, &s) in f.state.shape.iter().enumerate() {
        let shape = library.get(s as usize).ok_or(DemError::UnknownShape {
            id: f.state.id[k],
            shape: s as usize,
            len: library.len(),
        })?;
        let m = f.spec.density * shape.volume();
        if (f.state.mass[k] - m).abs() > 1e-12 * m {
            return Err(DemError::State(format!(
                "grain {} has mass {:e} kg, its shape and density give {m:e} kg",
                f.state.id[k], f.state.mass[k]
            )));
        }
    }
    Ok(Deposit {
        spec: f.spec,
        domain: f.domain,
        library,
        state: f.state,
        report: f.report,
        contacts: f.contacts,
        resettled: f.resettled,
    })
}

/// Writes the deposit to `path` ([`to_json`]).
pub fn save(deposit: &Deposit, path: &Path) -> Result<(), DepositFileError> {
    let text = to_json(deposit)?;
    std::fs::write(path, text).map_err(|e| DepositFileError::Access {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Reads a deposit from `path` ([`from_json`]).
pub fn load(path: &Path) -> Result<Deposit, DepositFileError> {
    let err = |message: String| DepositFileError::Access {
        path: path.display().to_string(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    from_json(&text).map_err(|e| err(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::{from_json, to_json};
    use crate::dem::ShapeLibrary;
    use crate::scenario::deposit::tests::small_spec;

    #[test]
    fn deposit_files_regenerate_shapes_and_refuse_a_changed_generator() {
        let spec = small_spec(12, 0.0095);
        let mut sys = spec.initial_system().unwrap();
        sys.steps(3);
        let d = spec.snapshot(&sys, 0.5);
        let text = to_json(&d).unwrap();
        // Shapes by reference: no vertex arrays in the file.
        assert!(text.contains("\"Generated\"") && !text.contains("\"vertices\""));
        let back = from_json(&text).unwrap();
        assert_eq!(back, d);
        assert_eq!(to_json(&back).unwrap(), text);
        // Another seed regenerates other shapes: refused by the fingerprint.
        let seed = format!("\"seed\":{}", spec.seed);
        let tampered = text.replacen(&seed, "\"seed\":7", 1);
        let e = from_json(&tampered).unwrap_err().to_string();
        assert!(e.contains("fingerprint"), "{e}");
        // A library the spec does not generate is stored in full and loads back.
        let mut other = d.clone();
        other.library = ShapeLibrary::new();
        for s in d.library.shapes() {
            other.library.add_sphere(s.bounding_radius()).unwrap();
        }
        other.state.mass = other
            .state
            .shape
            .iter()
            .map(|&s| spec.density * other.library.shapes()[s as usize].volume())
            .collect();
        let t2 = to_json(&other).unwrap();
        assert!(t2.contains("\"Stored\""));
        assert_eq!(from_json(&t2).unwrap(), other);
        // A mass that does not fit the shape is refused, naming the grain.
        let mut bad = d.clone();
        bad.state.mass[3] *= 1.01;
        let e = from_json(&to_json(&bad).unwrap()).unwrap_err().to_string();
        assert!(e.contains("grain 3 has mass"), "{e}");
    }
}

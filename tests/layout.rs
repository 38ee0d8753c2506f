//! The crate's layering, read from its sources: each top-level module imports only modules of
//! lower layers (no arrow upward, so no cycle), and the physics modules know nothing of files.
//!
//! The layers, bottom to top (README, "Layout"):
//!
//! | layer | modules | what they own |
//! |---|---|---|
//! | 0 | `lanes` | lane-wise `f64` arithmetic and its run-time width |
//! | 1 | `geometry`, `domain`, `gravity`, `shaking` | pure geometry; the box and its periodic images; gravity; the base motion |
//! | 2 | `neighbor` | cell grids and pair lists |
//! | 3 | `dem`, `sph` | the two phases, neither knowing the other |
//! | 4 | `coupling` | Eqs. 10, 19-26 between them |
//! | 5 | `step` | the coupled loop |
//! | 6 | `scenario` | initial states of the named cases, deposit building |
//! | 7 | `io`, `measure` | file formats: deposit, settings, checkpoints, CSV, plots; read-only measurements of the coupled state |
//! | 8 | `validate`, `experiment` | the paper's validation cases; the shaking-table experiment |
//! | 9 | `cli` | the command line (binary only) |
//!
//! A module's imports are the `crate::X` and `quicksand::X` paths in its files (comments
//! removed), which is how every file of this crate names another module. Tests count for the
//! layers (a module's tests must not reach above it either), except that they may read their
//! fixture files through `io`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const LAYERS: &[(&str, u32)] = &[
    ("lanes", 0),
    ("geometry", 1),
    ("domain", 1),
    ("gravity", 1),
    ("shaking", 1),
    ("neighbor", 2),
    ("dem", 3),
    ("sph", 3),
    ("coupling", 4),
    ("step", 5),
    ("scenario", 6),
    ("measure", 7),
    ("io", 7),
    ("validate", 8),
    ("experiment", 8),
    ("cli", 9),
];

/// Modules that must not read or write files.
const PHYSICS: &[&str] = &[
    "lanes", "geometry", "domain", "gravity", "shaking", "neighbor", "dem", "sph", "coupling",
    "measure",
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The source without its comments (line comments, doc comments included).
fn code(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every top-level module's files, by module name.
fn modules() -> BTreeMap<String, Vec<(PathBuf, String)>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut by_module: BTreeMap<String, Vec<(PathBuf, String)>> = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        let name = first.trim_end_matches(".rs").to_string();
        if name == "lib" || name == "main" {
            continue;
        }
        let text = code(&std::fs::read_to_string(&f).unwrap());
        by_module.entry(name).or_default().push((f, text));
    }
    by_module
}

fn layer(name: &str) -> Option<u32> {
    LAYERS.iter().find(|(m, _)| *m == name).map(|&(_, l)| l)
}

/// `module` -> the top-level modules its files name, with one file that names each.
fn imports(files: &[(PathBuf, String)]) -> BTreeMap<String, PathBuf> {
    let mut out = BTreeMap::new();
    for (path, text) in files {
        for prefix in ["crate::", "quicksand::"] {
            for (i, _) in text.match_indices(prefix) {
                let rest = &text[i + prefix.len()..];
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                    .collect();
                if layer(&name).is_some() {
                    out.entry(name).or_insert_with(|| path.clone());
                }
            }
        }
    }
    out
}

#[test]
fn every_module_has_a_layer() {
    for name in modules().keys() {
        assert!(
            layer(name).is_some(),
            "src/{name}: a top-level module with no layer; give it one in tests/layout.rs and \
             the README's layout"
        );
    }
}

#[test]
fn no_module_imports_its_own_layer_or_above() {
    let mut wrong = Vec::new();
    for (name, files) in modules() {
        let Some(own) = layer(&name) else { continue };
        let library: Vec<_> = files
            .iter()
            .map(|(p, t)| (p.clone(), library_code(p, t).to_string()))
            .collect();
        let tests: Vec<_> = files
            .iter()
            .map(|(p, t)| (p.clone(), t[library_code(p, t).len()..].to_string()))
            .collect();
        let found = imports(&library).into_iter().chain(
            // Tests may read their fixtures through `io`, and nothing else above.
            imports(&tests).into_iter().filter(|(to, _)| to != "io"),
        );
        for (to, path) in found {
            let theirs = layer(&to).unwrap();
            if to != name && theirs >= own {
                wrong.push(format!(
                    "{name} (layer {own}) imports {to} (layer {theirs}) in {}",
                    path.display()
                ));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "upward or sideways imports:\n{}",
        wrong.join("\n")
    );
}

/// The library part of a file: none for a file of tests (in a `tests` folder, or named
/// `tests.rs` or `*_tests.rs`), else the text before its `#[cfg(test)]` module. Tests may read
/// fixtures and round-trip through a format.
fn library_code<'a>(path: &Path, text: &'a str) -> &'a str {
    let stem = path.file_stem().unwrap_or_default().to_string_lossy();
    if stem == "tests"
        || stem.ends_with("_tests")
        || path.components().any(|c| c.as_os_str() == "tests")
    {
        return "";
    }
    text.split("#[cfg(test)]").next().unwrap_or("")
}

#[test]
fn physics_modules_know_nothing_of_files() {
    let mut wrong = Vec::new();
    for (name, files) in modules() {
        if !PHYSICS.contains(&name.as_str()) {
            continue;
        }
        for (path, text) in &files {
            let text = library_code(path, text);
            for what in ["std::fs", "serde_json", "toml::", "File::", "std::path"] {
                if text.contains(what) {
                    wrong.push(format!("{} uses {what}", path.display()));
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "file access in physics modules:\n{}",
        wrong.join("\n")
    );
}

/// The checker itself: an import upward in a made-up file is caught, one downward is not.
#[test]
fn the_layer_check_sees_an_upward_import() {
    let files = vec![(
        PathBuf::from("src/dem/x.rs"),
        code("use crate::geometry::Pose;\nuse crate::validate::run; // crate::io in a comment"),
    )];
    let found = imports(&files);
    assert!(found.contains_key("validate") && found.contains_key("geometry"));
    assert!(!found.contains_key("io"), "comments are not imports");
    let file = "use std::fs;\n#[cfg(test)]\nmod tests { use serde_json; }";
    let lib = library_code(Path::new("src/dem/x.rs"), file);
    assert!(lib.contains("std::fs") && !lib.contains("serde_json"));
    assert_eq!(library_code(Path::new("src/dem/tests/x.rs"), file), "");
}

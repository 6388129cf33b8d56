//! The layering rule of hexapod-sim and hexapod-py, read off their sources: each layer (a
//! folder of `src/`, or a file at its top) names only itself and the layers below it, and
//! names them by their module (`crate::engine::...`), never through the crate root's
//! re-exports, so that the rule is visible in every `use` line. `lib.rs` only declares,
//! re-exports and registers; `src/bin/` uses its crate as any user does.
//!
//! - hexapod-sim: `engine` <- `control` <- `walk` <- `log` <- `app`;
//! - hexapod-py: `common` <- `kinematics` <- `dynamics`, `distribution` <- `gait` <- `sim`,
//!   as the Rust crates beneath them (kin <- dyn <- sim).

use std::path::{Path, PathBuf};

/// hexapod-sim's layers, lowest first, each with its rank: a file in one may name only
/// layers of its rank or below (and its own).
const SIM_LAYERS: &[(&str, usize)] = &[
    ("engine", 0),
    ("control", 1),
    ("walk", 2),
    ("log", 3),
    ("app", 4),
];

/// hexapod-py's layers, as [`SIM_LAYERS`]; `dynamics` and `distribution` are peers.
const PY_LAYERS: &[(&str, usize)] = &[
    ("common", 0),
    ("kinematics", 1),
    ("dynamics", 2),
    ("distribution", 2),
    ("gait", 3),
    ("sim", 4),
];

/// The layer of `name` (a folder, or a top file's stem) and its rank.
fn rank(layers: &[(&str, usize)], name: &str) -> Option<usize> {
    layers
        .iter()
        .find(|(layer, _)| *layer == name)
        .map(|(_, r)| *r)
}

/// The layer a file at `relative` (to `src/`) belongs to: its folder, or its stem.
fn layer_of(relative: &Path) -> String {
    let first = relative
        .components()
        .next()
        .and_then(|c| c.as_os_str().to_str())
        .unwrap_or_default();
    first.strip_suffix(".rs").unwrap_or(first).to_string()
}

/// `src/` of the workspace's crate `name`.
fn crate_src(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("crates")
        .join(name)
        .join("src")
}

/// Every `.rs` file under `dir`.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).expect("the source folder reads") {
        let path = entry.expect("a folder entry").path();
        if path.is_dir() {
            files.extend(sources(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    files.sort();
    files
}

/// The module named right after each `crate::` in the code of `text` (comments and doc
/// comments aside), with its line number.
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (number, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            rest = &rest[at + "crate::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '{')
                .collect();
            found.push((number + 1, name));
        }
    }
    found
}

/// The rule's breaches in the sources under `src` with `layers`: `file:line: what`.
fn breaches(src: &Path, layers: &[(&str, usize)]) -> Vec<String> {
    let names: Vec<&str> = layers.iter().map(|(name, _)| *name).collect();
    let mut found = Vec::new();
    for file in sources(src) {
        let relative = file.strip_prefix(src).expect("under src");
        let top = layer_of(relative);
        let Some(own) = rank(layers, &top) else {
            continue;
        };
        let text = std::fs::read_to_string(&file).expect("a source file reads");
        for (line, name) in crate_paths(&text) {
            let at = format!("src/{}:{line}", relative.display());
            match rank(layers, &name) {
                Some(other) if other > own => found.push(format!(
                    "{at}: {top} imports crate::{name}, a layer above it"
                )),
                Some(_) => {}
                None => found.push(format!(
                    "{at}: crate::{name} is not a layer (name the layer: {})",
                    names.join(", ")
                )),
            }
        }
    }
    found
}

/// The files under `src` in no layer of `layers` (besides `lib.rs` and `bin/`).
fn outside(src: &Path, layers: &[(&str, usize)]) -> Vec<String> {
    sources(src)
        .iter()
        .map(|f| f.strip_prefix(src).expect("under src").to_path_buf())
        .filter(|f| f != Path::new("lib.rs") && !f.starts_with("bin"))
        .filter(|f| rank(layers, &layer_of(f)).is_none())
        .map(|f| f.display().to_string())
        .collect()
}

#[test]
fn each_layer_of_hexapod_sim_imports_only_the_layers_below_it() {
    let src = crate_src("hexapod-sim");
    let found = breaches(&src, SIM_LAYERS);
    assert!(found.is_empty(), "layering breaches:\n{}", found.join("\n"));
    assert_eq!(outside(&src, SIM_LAYERS), Vec::<String>::new());
}

#[test]
fn each_layer_of_hexapod_py_imports_only_the_layers_below_it() {
    let src = crate_src("hexapod-py");
    let found = breaches(&src, PY_LAYERS);
    assert!(found.is_empty(), "layering breaches:\n{}", found.join("\n"));
    assert_eq!(outside(&src, PY_LAYERS), Vec::<String>::new());
}

#[test]
fn the_check_finds_an_upward_import() {
    // A file of the engine that names the walk, and one that goes through the crate root.
    let dir = std::env::temp_dir().join(format!("hexapod-layers-{}", std::process::id()));
    let engine = dir.join("engine");
    std::fs::create_dir_all(&engine).expect("a temporary folder");
    std::fs::write(
        engine.join("bad.rs"),
        "//! Mentions crate::walk in a comment only.\n\
         use crate::engine::SimError;\n\
         use crate::walk::WalkConfig;\n\
         fn f() -> crate::Simulation { todo!() } // crate::app\n",
    )
    .expect("a temporary file");
    let found = breaches(&dir, SIM_LAYERS);
    assert_eq!(found.len(), 2, "{found:?}");
    assert!(found[0].ends_with("bad.rs:3: engine imports crate::walk, a layer above it"));
    assert!(found[1].contains("bad.rs:4: crate::Simulation is not a layer"));
    // A top file of hexapod-py's kinematics that names the simulation.
    std::fs::write(
        dir.join("kinematics.rs"),
        "use crate::sim::state::SimState;\n",
    )
    .expect("a temporary file");
    std::fs::remove_dir_all(&engine).expect("the engine folder goes");
    let found = breaches(&dir, PY_LAYERS);
    assert_eq!(
        found,
        ["src/kinematics.rs:1: kinematics imports crate::sim, a layer above it"]
    );
    std::fs::remove_dir_all(&dir).expect("the temporary folder goes");
}

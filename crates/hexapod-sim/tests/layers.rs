//! The crate's layering rule, read off its sources: each folder of `src/` imports only the
//! folders below it, `engine` <- `control` <- `walk` <- `log` <- `app`, and names them by
//! their folder (`crate::engine::...`), never through the crate root's re-exports, so that
//! the rule is visible in every `use` line. `lib.rs` only declares and re-exports; the `walk`
//! program (`src/bin/`) uses the crate as any user does.

use std::path::{Path, PathBuf};

/// The layers, lowest first: a file in one may name only itself and those before it.
const LAYERS: [&str; 5] = ["engine", "control", "walk", "log", "app"];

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

/// The rule's breaches in the crate's sources under `src`: `file:line: what`.
fn breaches(src: &Path) -> Vec<String> {
    let mut found = Vec::new();
    for file in sources(src) {
        let relative = file.strip_prefix(src).expect("under src");
        let top = relative
            .components()
            .next()
            .and_then(|c| c.as_os_str().to_str())
            .unwrap_or_default();
        let Some(rank) = LAYERS.iter().position(|layer| *layer == top) else {
            continue;
        };
        let text = std::fs::read_to_string(&file).expect("a source file reads");
        for (line, name) in crate_paths(&text) {
            let at = format!("src/{}:{line}", relative.display());
            match LAYERS.iter().position(|layer| *layer == name) {
                Some(other) if other > rank => found.push(format!(
                    "{at}: {top} imports crate::{name}, a layer above it"
                )),
                Some(_) => {}
                None => found.push(format!(
                    "{at}: crate::{name} is not a layer's folder (name the folder: {})",
                    LAYERS.join(", ")
                )),
            }
        }
    }
    found
}

#[test]
fn each_layer_imports_only_the_layers_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let found = breaches(&src);
    assert!(found.is_empty(), "layering breaches:\n{}", found.join("\n"));
}

#[test]
fn every_source_file_is_in_a_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let outside: Vec<String> = sources(&src)
        .iter()
        .map(|f| {
            f.strip_prefix(&src)
                .expect("under src")
                .display()
                .to_string()
        })
        .filter(|f| f != "lib.rs" && !f.starts_with("bin/"))
        .filter(|f| {
            !LAYERS
                .iter()
                .any(|layer| f.starts_with(&format!("{layer}/")))
        })
        .collect();
    assert!(outside.is_empty(), "files outside the layers: {outside:?}");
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
    let found = breaches(&dir);
    std::fs::remove_dir_all(&dir).expect("the temporary folder goes");
    assert_eq!(found.len(), 2, "{found:?}");
    assert!(found[0].ends_with("bad.rs:3: engine imports crate::walk, a layer above it"));
    assert!(found[1].contains("bad.rs:4: crate::Simulation is not a layer's folder"));
}

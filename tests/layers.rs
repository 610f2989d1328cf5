//! The crate's modules depend downward only: every `crate::<module>` reference in `src/`
//! (outside the bindings in `src/python/`) names a module of a strictly lower layer than the
//! file's own module, or that module itself. The table is the one drawn at the top of `src/lib.rs`.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

/// Layers, lowest first.
const LAYERS: &[&[&str]] = &[
    &["names", "scratch", "splitmix"],
    &["tensions", "trajectory"],
    &["error"],
    &["shapes", "cable_properties", "signals", "winches"],
    &["model"],
    &["pose", "presets"],
    &["data"],
    &["kinematics"],
    &["statics", "dynamics", "workspace", "calibration", "cables"],
    &["interference", "control", "study", "plant", "plan"],
    &["description", "controllers"],
    &["closed_loop"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The code of a file without its `//` comments (doc links are not dependencies).
fn code(text: &str) -> String {
    text.lines()
        .map(|line| line.find("//").map_or(line, |at| &line[..at]))
        .collect::<Vec<_>>()
        .join("\n")
}

fn identifier(text: &str) -> &str {
    let end = text
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(text.len());
    &text[..end]
}

/// Item name → module, from `src/lib.rs`'s `pub use module::...` re-exports.
fn root_exports(lib: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for statement in code(lib).split(';') {
        let Some(rest) = statement.trim().strip_prefix("pub use ") else {
            continue;
        };
        let module = identifier(rest).to_string();
        for name in rest.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')) {
            if name.starts_with(|c: char| c.is_ascii_uppercase()) {
                out.insert(name.to_string(), module.clone());
            }
        }
    }
    out
}

/// The modules that one file's code names through `crate::`.
fn references(text: &str, exports: &BTreeMap<String, String>) -> Vec<String> {
    let code = code(text);
    let mut out = Vec::new();
    let mut push = |name: &str| {
        if let Some(module) = exports.get(name) {
            out.push(module.clone());
        } else if name.starts_with(|c: char| c.is_ascii_lowercase()) {
            out.push(name.to_string());
        }
    };
    for (at, _) in code.match_indices("crate::") {
        let rest = &code[at + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let group = &group[..group.find('}').unwrap_or(group.len())];
            let mut depth = 0;
            let mut start = true;
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => start = true,
                    c if start && !c.is_whitespace() => {
                        push(identifier(&group[i..]));
                        start = false;
                    }
                    _ => {}
                }
            }
        } else {
            push(identifier(rest));
        }
    }
    out
}

/// (file, its module, the module it names) for every reference that does not point down.
fn upward_edges(src: &Path) -> Vec<(String, String, String)> {
    let exports = root_exports(&fs::read_to_string(src.join("lib.rs")).unwrap());
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut bad = Vec::new();
    for file in files {
        let relative = file.strip_prefix(src).unwrap().to_string_lossy().replace('\\', "/");
        if relative.starts_with("python/") || relative == "lib.rs" {
            continue;
        }
        let own = identifier(&relative).to_string();
        let own_layer = layer_of(&own).unwrap_or_else(|| panic!("{relative}: module {own} is in no layer"));
        for used in references(&fs::read_to_string(&file).unwrap(), &exports) {
            if used == own {
                continue;
            }
            match layer_of(&used) {
                Some(layer) if layer < own_layer => {}
                _ => bad.push((relative.clone(), own.clone(), used)),
            }
        }
    }
    bad.sort();
    bad.dedup();
    bad
}

#[test]
fn every_module_uses_only_lower_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let bad = upward_edges(&src);
    assert!(
        bad.is_empty(),
        "edges that do not point down (file, module, uses): {bad:#?}"
    );
}

#[test]
fn the_reference_scan_sees_paths_groups_and_root_exports() {
    let exports = root_exports("pub use data::Data;\npub use model::{Robot, Sense};\n");
    let text = "use crate::{error::Result, model::Robot};\nuse crate::pose::Pose;\n\
                fn f() -> crate::Data { crate::tensions::x() } // crate::workspace::Doc\n";
    assert_eq!(
        references(text, &exports),
        ["error", "model", "pose", "data", "tensions"]
    );
    assert_eq!(layer_of("error"), Some(2));
    assert!(layer_of("not_a_module").is_none());
}

//! The library's imports flow one way (issue 15): physics ← control ← sim ← setup ←
//! experiments ← report ← cli (the front end `main.rs` calls). Every `crate::<module>`
//! reference outside comments and `#[cfg(test)]` code is read from the sources; a module
//! may use only modules of a lower layer or of its own, and the module graph has no cycle.
//! Run with `cargo test -p hybrid-sim --test module_graph`.

use std::collections::BTreeMap;

/// Layer of every module of `src/`.
const LAYERS: [(&str, u8); 20] = [
    ("dynamics", 0),
    ("environment", 0),
    ("trajectory", 0),
    ("plant", 0),
    ("control", 1),
    ("control/fuzzy", 1),
    ("rules", 1),
    // RK4 is a numerical primitive with no imports; the plant's stepper uses it.
    ("integrator", 0),
    ("sim", 2),
    ("metrics", 2),
    ("scenario", 3),
    ("draws", 3),
    ("compare", 4),
    ("sweep", 4),
    ("tune", 4),
    ("output", 5),
    ("plot", 5),
    ("sweep_plot", 5),
    ("report", 5),
    ("cli", 6),
];

fn layer(m: &str) -> Option<u8> {
    LAYERS.iter().find(|(n, _)| *n == m).map(|(_, l)| *l)
}

/// `crate::x` references of a source text, outside comments and test modules.
fn uses(text: &str) -> Vec<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or(text);
    let mut v = Vec::new();
    for line in code.lines() {
        let l = line.trim_start();
        if l.starts_with("//") {
            continue;
        }
        for (i, _) in l.match_indices("crate::") {
            let rest = &l[i + 7..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                v.push(name);
            }
        }
        // `use crate::{a, b}` groups
        if let Some(g) = l.strip_prefix("use crate::{") {
            for part in g.split([',', '}']) {
                let name: String = part
                    .trim()
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    v.push(name);
                }
            }
        }
    }
    v
}

#[test]
fn imports_flow_one_way_without_cycles() {
    let src = concat!(env!("CARGO_MANIFEST_DIR"), "/src");
    let mut graph: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut files = Vec::new();
    for e in std::fs::read_dir(src).unwrap().flatten() {
        files.push(e.path());
    }
    for e in std::fs::read_dir(format!("{src}/control")).unwrap().flatten() {
        files.push(e.path());
    }
    for path in files {
        let rel = path.strip_prefix(src).unwrap().with_extension("");
        let module = rel.to_string_lossy().replace('\\', "/");
        if module == "lib" || module == "main" || path.is_dir() {
            continue;
        }
        let Some(own) = layer(&module) else {
            panic!("module `{module}` has no layer in LAYERS");
        };
        let text = std::fs::read_to_string(&path).unwrap();
        let mut deps: Vec<String> = uses(&text).into_iter().filter(|d| *d != module).collect();
        deps.sort();
        deps.dedup();
        for d in &deps {
            let dl = layer(d).unwrap_or_else(|| panic!("`{module}` uses unknown module `{d}`"));
            assert!(
                dl <= own,
                "`{module}` (layer {own}) imports `{d}` (layer {dl}): imports must flow down"
            );
        }
        graph.insert(module, deps);
    }
    // No cycle (depth-first search with colours).
    fn visit(m: &str, g: &BTreeMap<String, Vec<String>>, state: &mut BTreeMap<String, u8>, path: &mut Vec<String>) {
        match state.get(m) {
            Some(2) => return,
            Some(1) => panic!("import cycle: {} -> {m}", path.join(" -> ")),
            _ => {}
        }
        state.insert(m.to_string(), 1);
        path.push(m.to_string());
        for d in g.get(m).into_iter().flatten() {
            // `control/fuzzy` is part of `control`: a child may use its parent.
            if m.starts_with(&format!("{d}/")) {
                continue;
            }
            visit(d, g, state, path);
        }
        path.pop();
        state.insert(m.to_string(), 2);
    }
    let mut state = BTreeMap::new();
    for m in graph.keys() {
        visit(m, &graph, &mut state, &mut Vec::new());
    }
    assert!(graph.len() >= 19, "{graph:?}");
}

#[test]
fn main_only_parses_arguments() {
    let main = include_str!("../src/main.rs");
    let code: Vec<&str> = main.lines().filter(|l| !l.trim_start().starts_with("//")).collect();
    assert!(code.len() < 60, "main.rs has {} lines of code", code.len());
    for word in ["Scenario", "std::fs", "eprintln", "run_one", "write_"] {
        assert!(!main.contains(word), "main.rs mentions `{word}`");
    }
}

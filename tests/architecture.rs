//! The workspace is layered by role and each layer points one way: the command line
//! (`cli/`, crate `mps-cli`) uses the experiments (`lab/`, `mps-lab`), the experiments use the
//! core (`src/`, `mps`), the core uses the kernels (`kernels/`, `mps-kernels`), never the
//! other way; the core pulls no command-line or plotting crate. Within each crate the module
//! graph has no cycle. Read from the source: every `crate::` and `super::` path (in `use`
//! items and in code) is an edge from the file it is written in to the file of the module it
//! names; every crate's `[dependencies]` from its Cargo.toml.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The crates' folders, lowest layer first.
const CRATES: [&str; 4] = ["kernels", ".", "lab", "cli"];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Module path of every file under `<krate>/src/`, e.g. `["stages", "boundary"]`.
fn modules(krate: &str) -> BTreeMap<Vec<String>, String> {
    fn walk(dir: &Path, prefix: &[String], out: &mut BTreeMap<Vec<String>, String>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_stem().unwrap().to_string_lossy().to_string();
            if path.is_dir() {
                let mut p = prefix.to_vec();
                p.push(name);
                walk(&path, &p, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let mut p = prefix.to_vec();
                if !["mod", "lib", "main"].contains(&name.as_str()) {
                    p.push(name);
                }
                out.insert(p, std::fs::read_to_string(&path).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(&root().join(krate).join("src"), &[], &mut out);
    out
}

/// Strips comments and string literals (a path in a doc comment is not an import).
fn code_only(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        let line = line.split("//").next().unwrap_or("");
        let mut in_string = false;
        for c in line.chars() {
            if c == '"' {
                in_string = !in_string;
            } else if !in_string {
                out.push(c);
            }
        }
        out.push('\n');
    }
    out
}

/// Every path written as `crate::a::b` or `super::a`, with `use` groups expanded.
fn paths(code: &str) -> Vec<Vec<String>> {
    fn expand(prefix: &str, tree: &str, out: &mut Vec<String>) {
        let tree = tree.trim();
        if let Some(open) = tree.find('{') {
            // A `use` inside a macro body is no import of the crate's.
            let Some(close) = tree.rfind('}').filter(|&close| close > open) else {
                return;
            };
            let head = &tree[..open];
            let body = &tree[open + 1..close];
            let (mut depth, mut start) = (0, 0);
            for (i, c) in body.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        expand(&format!("{prefix}{head}"), &body[start..i], out);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            expand(&format!("{prefix}{head}"), &body[start..], out);
        } else if !tree.is_empty() {
            out.push(format!("{prefix}{tree}"));
        }
    }
    let mut flat = Vec::new();
    for statement in code.split(';') {
        let s = statement.trim();
        let s = s.strip_prefix("pub ").unwrap_or(s);
        let s = s.strip_prefix("pub(crate) ").unwrap_or(s);
        if let Some(tree) = s.strip_prefix("use ") {
            expand("", tree, &mut flat);
        }
    }
    // Paths in code: `crate::x::y` and `super::x`.
    for start in ["crate::", "super::"] {
        for (at, _) in code.match_indices(start) {
            let before = code[..at].chars().last().unwrap_or(' ');
            if before.is_alphanumeric() || before == '_' || before == ':' {
                continue;
            }
            let path: String = code[at..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                .collect();
            flat.push(path);
        }
    }
    flat.iter()
        .map(|p| {
            p.split(" as ")
                .next()
                .unwrap()
                .split("::")
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .collect()
        })
        .collect()
}

/// The file-module a path written in module `from` names (the longest module prefix).
fn resolve(
    from: &[String],
    path: &[String],
    modules: &BTreeMap<Vec<String>, String>,
) -> Option<Vec<String>> {
    let mut absolute: Vec<String> = Vec::new();
    let mut rest = path;
    match rest.first().map(String::as_str) {
        Some("crate") => rest = &rest[1..],
        Some("super") => {
            // Module paths already say where a file sits: `a/b.rs` is [a, b] and `a/mod.rs`
            // is [a], so `super` drops the last segment in both.
            absolute = from.to_vec();
            while rest.first().map(String::as_str) == Some("super") {
                absolute.pop();
                rest = &rest[1..];
            }
        }
        _ => return None,
    }
    absolute.extend(rest.iter().cloned());
    (0..=absolute.len())
        .rev()
        .map(|n| absolute[..n].to_vec())
        .find(|m| modules.contains_key(m))
        .filter(|m| !m.is_empty())
}

fn graph(krate: &str) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let modules = modules(krate);
    let mut edges = BTreeMap::new();
    for (module, text) in &modules {
        if module.is_empty() {
            continue; // lib.rs / main.rs declare the modules (and the core's prelude)
        }
        let targets: BTreeSet<Vec<String>> = paths(&code_only(text))
            .iter()
            .filter_map(|p| resolve(module, p, &modules))
            .filter(|t| t != module)
            .collect();
        edges.insert(module.clone(), targets);
    }
    edges
}

#[test]
fn no_crate_has_an_import_cycle() {
    for krate in CRATES {
        assert!(!modules(krate).is_empty(), "{krate}/src has modules");
        no_cycle(krate, &graph(krate));
    }
}

fn no_cycle(krate: &str, edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) {
    // Depth-first search with colours; report the first cycle found.
    fn visit(
        node: &Vec<String>,
        edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        state.insert(node.clone(), 1);
        stack.push(node.clone());
        for next in edges.get(node).into_iter().flatten() {
            match state.get(next).copied().unwrap_or(0) {
                1 => {
                    let at = stack.iter().position(|n| n == next).unwrap();
                    return Some(stack[at..].to_vec());
                }
                0 => {
                    if let Some(cycle) = visit(next, edges, state, stack) {
                        return Some(cycle);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(node.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for node in edges.keys() {
        if state.get(node).copied().unwrap_or(0) == 0 {
            let cycle = visit(node, edges, &mut state, &mut Vec::new());
            assert!(
                cycle.is_none(),
                "import cycle in {krate}: {}",
                cycle
                    .unwrap()
                    .iter()
                    .map(|m| m.join("::"))
                    .collect::<Vec<_>>()
                    .join(" -> ")
            );
        }
    }
}

/// The names in `<krate>/Cargo.toml`'s `[dependencies]` table.
fn dependencies(krate: &str) -> Vec<String> {
    let text = std::fs::read_to_string(root().join(krate).join("Cargo.toml")).unwrap();
    let mut inside = false;
    let mut out = Vec::new();
    for line in text.lines().map(str::trim) {
        if line.starts_with('[') {
            inside = line == "[dependencies]";
        } else if inside && !line.is_empty() && !line.starts_with('#') {
            let name = line.split(['=', '.']).next().unwrap().trim();
            out.push(name.to_string());
        }
    }
    out
}

#[test]
fn layers_point_one_way() {
    let crate_of = |folder: &str| match folder {
        "." => "mps".to_string(),
        other => format!("mps-{other}"),
    };
    // Crates only the layers above the core may pull: the command line's and the charts'.
    let above_core = ["clap", "indicatif", "ctrlc", "plotters", "dejavu"];
    for (layer, krate) in CRATES.iter().enumerate() {
        let deps = dependencies(krate);
        assert!(!deps.is_empty(), "{krate}/Cargo.toml has dependencies");
        for higher in &CRATES[layer..] {
            assert!(
                !deps.contains(&crate_of(higher)),
                "{} depends on {}: layers point down only",
                crate_of(krate),
                crate_of(higher)
            );
        }
        if layer <= 1 {
            for d in &deps {
                assert!(
                    !above_core.contains(&d.as_str()),
                    "{} depends on {d}: the core builds no command-line or plotting crate",
                    crate_of(krate)
                );
            }
        }
    }
    assert!(dependencies("cli").iter().any(|d| d == "mps-lab"));
    assert!(dependencies("lab").iter().any(|d| d == "mps"));
}

//! The module map of DESIGN.md is the law: every `crate::X` a top-level module of `src/`
//! names outside its unit tests and comments must be in that module's "uses" column, and the
//! "uses" graph has no cycle (arrows point only downwards).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `module -> uses` from the table under "## Modules" in DESIGN.md: the names in backticks
/// of the "uses" cell (`everything below` is every module listed after it).
fn design_map() -> BTreeMap<String, BTreeSet<String>> {
    let text = std::fs::read_to_string(root().join("DESIGN.md")).unwrap();
    let rows: Vec<(String, String)> = text
        .lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            let name = cells[1].trim_matches('`').trim_end_matches('/').to_string();
            (name, cells[3].to_string())
        })
        .collect();
    let mut map = BTreeMap::new();
    for (i, (name, uses)) in rows.iter().enumerate() {
        let set: BTreeSet<String> = if uses.contains("everything below") {
            rows[i + 1..].iter().map(|(n, _)| n.clone()).collect()
        } else {
            // The names in backticks; the words around them are notes.
            uses.split('`').skip(1).step_by(2).map(|u| u.trim_end_matches('/').to_string()).collect()
        };
        map.insert(name.clone(), set);
    }
    map
}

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

/// Top-level modules named as `crate::X` in library code of `file`: comment lines and
/// everything from the first `#[cfg(test)]` on are left out.
fn references(file: &Path, modules: &BTreeSet<String>) -> BTreeSet<String> {
    let text = std::fs::read_to_string(file).unwrap();
    let mut found = BTreeSet::new();
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with("#[cfg(test)]") {
            break;
        }
        if t.starts_with("//") {
            continue;
        }
        for (at, _) in line.match_indices("crate::") {
            let rest = &line[at + "crate::".len()..];
            let names: Vec<&str> = if let Some(group) = rest.strip_prefix('{') {
                group.split([',', '}']).map(|s| s.trim().split("::").next().unwrap_or("")).collect()
            } else {
                vec![rest.split(|c: char| !(c.is_alphanumeric() || c == '_')).next().unwrap_or("")]
            };
            found.extend(names.into_iter().filter(|n| modules.contains(*n)).map(str::to_string));
        }
    }
    found
}

#[test]
fn every_module_uses_only_what_design_md_allows() {
    let map = design_map();
    let modules: BTreeSet<String> = map.keys().cloned().collect();
    assert!(modules.len() >= 12, "DESIGN.md module table not found: {modules:?}");
    let src = root().join("src");
    let mut violations = Vec::new();
    let mut seen_modules = BTreeSet::new();
    for entry in std::fs::read_dir(&src).unwrap() {
        let p = entry.unwrap().path();
        let name = p.file_stem().unwrap().to_string_lossy().to_string();
        if name == "lib" || name == "main" {
            continue;
        }
        let allowed = map.get(&name).unwrap_or_else(|| panic!("src/{name} is not in DESIGN.md's module table"));
        seen_modules.insert(name.clone());
        let mut files = Vec::new();
        if p.is_dir() {
            rust_files(&p, &mut files);
        } else {
            files.push(p.clone());
        }
        for f in files {
            for r in references(&f, &modules) {
                if r != name && !allowed.contains(&r) {
                    violations.push(format!("{} uses crate::{r}, not in {name}'s row", f.display()));
                }
            }
        }
    }
    assert!(violations.is_empty(), "upward or undeclared dependencies:\n{}", violations.join("\n"));
    let missing: Vec<_> = modules.difference(&seen_modules).collect();
    assert!(missing.is_empty(), "DESIGN.md lists modules that src/ does not have: {missing:?}");
}

#[test]
fn design_md_layers_have_no_cycle() {
    let map = design_map();
    // Depth-first search with colours; a grey node reached again closes a cycle.
    fn visit(
        n: &str,
        map: &BTreeMap<String, BTreeSet<String>>,
        colour: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        match colour.get(n) {
            Some(2) => return None,
            Some(1) => {
                let start = path.iter().position(|p| p == n).unwrap_or(0);
                let mut cycle = path[start..].to_vec();
                cycle.push(n.to_string());
                return Some(cycle);
            }
            _ => {}
        }
        colour.insert(n.to_string(), 1);
        path.push(n.to_string());
        for m in map.get(n).into_iter().flatten() {
            if let Some(c) = visit(m, map, colour, path) {
                return Some(c);
            }
        }
        path.pop();
        colour.insert(n.to_string(), 2);
        None
    }
    let mut colour = BTreeMap::new();
    for n in map.keys() {
        if let Some(cycle) = visit(n, &map, &mut colour, &mut Vec::new()) {
            panic!("module cycle: {}", cycle.join(" -> "));
        }
    }
}

#[test]
fn the_checker_sees_a_reference() {
    // Guard against a vacuous pass: the scan finds what is plainly there.
    let modules: BTreeSet<String> = ["face", "fap", "io"].map(String::from).into();
    let found = references(&root().join("src/animate/deform.rs"), &modules);
    assert!(found.contains("face"), "{found:?}");
}

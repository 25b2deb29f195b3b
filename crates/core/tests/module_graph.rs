//! The import graph of the core's top-level modules has no cycle.
//!
//! A module is a top-level module of the crate (`model`, `contact`, `run`,
//! ...), with every file under it. It imports another when any of its files
//! names `crate::other` outside a comment (in a `use` line or a path in the
//! code), or an item the crate root re-exports from `other`. Code built for
//! tests only (a `#[cfg(test)]` or `#[cfg(any(test, ...))]` module, inline or
//! a file of its own) is left out: it may reach anywhere.
//!
//! `cargo test --release -p broadside-core --test module_graph -- --nocapture`
//! prints the graph. The imports in [`KNOWN`] are the ones still to break.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

type Graph = BTreeMap<String, BTreeSet<String>>;

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every `.rs` file under `dir`, relative to the crate's `src`.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).expect("read src") {
        let path = entry.expect("dir entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The code of a file without comments, one entry a line.
fn code_lines(text: &str) -> Vec<String> {
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => l[..i].to_string(),
            None => l.to_string(),
        })
        .collect()
}

fn is_test_cfg(line: &str) -> bool {
    let l = line.trim();
    l.starts_with("#[cfg(") && (l.contains("(test") || l.contains(" test"))
}

/// The name after `mod` on a line `[pub[(..)]] mod name;` or `... mod name {`.
fn mod_decl(line: &str) -> Option<(String, bool)> {
    let l = line.trim();
    let rest = l
        .split_once("mod ")
        .filter(|(head, _)| head.is_empty() || head.trim_start().starts_with("pub"))?;
    let name: String = rest
        .1
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect();
    let after = rest.1[name.len()..].trim();
    if name.is_empty() {
        return None;
    }
    Some((name, after.starts_with('{')))
}

/// The file's code outside its test-only inline modules, and the names of
/// the child modules it declares test-only (`#[cfg(test)] mod name;`).
fn live_code(text: &str) -> (Vec<String>, BTreeSet<String>) {
    let lines = code_lines(text);
    let mut live = Vec::new();
    let mut test_children = BTreeSet::new();
    let mut i = 0;
    while i < lines.len() {
        if is_test_cfg(&lines[i]) {
            let mut j = i + 1;
            while j < lines.len() && lines[j].trim().starts_with("#[") {
                j += 1;
            }
            if let Some((name, inline)) = lines.get(j).and_then(|l| mod_decl(l)) {
                if inline {
                    let mut depth = 0i64;
                    loop {
                        depth += lines[j].matches('{').count() as i64;
                        depth -= lines[j].matches('}').count() as i64;
                        j += 1;
                        if depth <= 0 || j >= lines.len() {
                            break;
                        }
                    }
                } else {
                    test_children.insert(name);
                    j += 1;
                }
                i = j;
                continue;
            }
        }
        live.push(lines[i].clone());
        i += 1;
    }
    (live, test_children)
}

fn ident_at(s: &str) -> String {
    s.chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// The first segment of every `crate::` path in `code` (each name of a
/// `crate::{a, b::c}` group).
fn crate_paths(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let after = &rest[i + "crate::".len()..];
        let glued = rest[..i]
            .chars()
            .last()
            .is_some_and(|c| c.is_alphanumeric() || c == '_');
        if !glued {
            if let Some(group) = after.strip_prefix('{') {
                let inner = &group[..group.find('}').unwrap_or(group.len())];
                out.extend(
                    inner
                        .split(',')
                        .map(|p| ident_at(p.trim()))
                        .filter(|p| !p.is_empty()),
                );
            } else {
                out.push(ident_at(after));
            }
        }
        rest = after;
    }
    out
}

/// The top-level module each item the crate root re-exports comes from.
fn root_reexports(lib: &str) -> BTreeMap<String, String> {
    let mut map = BTreeMap::new();
    let code = code_lines(lib).join("\n");
    for stmt in code.split(';') {
        let Some(path) = stmt.trim().strip_prefix("pub use ") else {
            continue;
        };
        let module = ident_at(path);
        let names = match path.find('{') {
            Some(b) => path[b + 1..path.rfind('}').unwrap_or(path.len())].to_string(),
            None => path.rsplit("::").next().unwrap_or("").to_string(),
        };
        for name in names.split(',') {
            let name = name.trim().rsplit("::").next().unwrap_or("").to_string();
            let name = name.split(" as ").last().unwrap_or("").trim().to_string();
            if !name.is_empty() && name != "self" {
                map.insert(name, module.clone());
            }
        }
    }
    map
}

/// The graph of the crate's top-level modules.
fn module_graph() -> Graph {
    let src = src_dir();
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut test_only: BTreeSet<PathBuf> = BTreeSet::new();
    let mut code: BTreeMap<PathBuf, Vec<String>> = BTreeMap::new();
    for f in &files {
        let (live, test_children) = live_code(&fs::read_to_string(f).expect("read file"));
        let dir = match f.file_name().and_then(|n| n.to_str()) {
            Some("lib.rs") | Some("mod.rs") => f.parent().unwrap().to_path_buf(),
            _ => f.with_extension(""),
        };
        for child in test_children {
            test_only.insert(dir.join(&child));
        }
        code.insert(f.clone(), live);
    }
    let is_test_only = |f: &Path| {
        test_only
            .iter()
            .any(|t| f.starts_with(t) || f.with_extension("") == *t)
    };
    let top = |f: &Path| -> String {
        let rel = f.strip_prefix(&src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_str()
            .unwrap();
        first.trim_end_matches(".rs").to_string()
    };
    let modules: BTreeSet<String> = files
        .iter()
        .map(|f| top(f))
        .filter(|m| m != "lib")
        .collect();
    let reexports = root_reexports(&fs::read_to_string(src.join("lib.rs")).unwrap());
    let mut graph = Graph::new();
    for (f, lines) in &code {
        let from = top(f);
        if from == "lib" || is_test_only(f) {
            continue;
        }
        let edges = graph.entry(from.clone()).or_default();
        for name in crate_paths(&lines.join("\n")) {
            let to = if modules.contains(&name) {
                Some(&name)
            } else {
                reexports.get(&name)
            };
            if let Some(to) = to.filter(|t| **t != from && modules.contains(*t)) {
                edges.insert(to.clone());
            }
        }
    }
    graph
}

/// A cycle of `graph`, as the modules along it with the first repeated at the
/// end, if there is one.
fn find_cycle(graph: &Graph) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        g: &Graph,
        done: &mut BTreeSet<String>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == n) {
            let mut cycle = path[i..].to_vec();
            cycle.push(n.to_string());
            return Some(cycle);
        }
        if done.contains(n) {
            return None;
        }
        path.push(n.to_string());
        for next in g.get(n).into_iter().flatten() {
            if let Some(c) = visit(next, g, done, path) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|n| visit(n, graph, &mut done, &mut Vec::new()))
}

/// The imports still to be broken, each closing a cycle (none now: the
/// contact models read what they need of the model through
/// `contact::Scene`, not the `Model` that holds them). Add an entry only
/// for a cycle being broken; the test fails while a listed import no
/// longer exists.
const KNOWN: &[(&str, &str)] = &[];

#[test]
fn the_core_module_graph_has_no_cycle() {
    let mut graph = module_graph();
    for (from, to) in &graph {
        let to: Vec<&str> = to.iter().map(String::as_str).collect();
        println!("{from} -> {}", to.join(", "));
    }
    assert!(
        graph.contains_key("model") && graph.contains_key("contact"),
        "the graph was not read: {graph:?}"
    );
    for (from, to) in KNOWN {
        let edges = graph.get_mut(*from).expect("a known module");
        assert!(
            edges.remove(*to),
            "{from} no longer imports {to}: take it off KNOWN"
        );
    }
    if let Some(cycle) = find_cycle(&graph) {
        panic!(
            "the core's module graph has a cycle: {}",
            cycle.join(" -> ")
        );
    }
}

#[test]
fn the_cycle_finder_finds_a_cycle() {
    let mut g = Graph::new();
    g.entry("a".into()).or_default().insert("b".into());
    g.entry("b".into()).or_default().insert("c".into());
    g.entry("c".into()).or_default().insert("a".into());
    g.entry("d".into()).or_default().insert("a".into());
    assert_eq!(
        find_cycle(&g),
        Some(vec!["a".into(), "b".into(), "c".into(), "a".into()])
    );
    g.get_mut("c").unwrap().clear();
    assert_eq!(find_cycle(&g), None);
}

#[test]
fn test_only_code_and_comments_are_left_out() {
    let text = "use crate::a::X; // crate::b\n#[cfg(test)]\nmod tests {\n    use crate::c;\n}\n#[cfg(any(test, feature = \"o\"))]\npub(crate) mod oracle;\nfn f() { crate::d::g(); }\n";
    let (live, test_children) = live_code(text);
    assert_eq!(crate_paths(&live.join("\n")), vec!["a", "d"]);
    assert_eq!(test_children, BTreeSet::from(["oracle".to_string()]));
    assert_eq!(crate_paths("use crate::{a, b::c};"), vec!["a", "b"]);
}

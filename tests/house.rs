//! The house rule that a reader can hold a function in their head: no
//! function outside tests runs past 100 lines, in any crate or in the
//! command line. The scan reads the sources as text: it skips comments,
//! string and character literals, and everything from a `#[cfg(test)]`
//! module on, and measures a function from its `fn` line to the line of
//! its closing brace.

use std::fs;
use std::path::{Path, PathBuf};

/// The longest a function may be, in lines from `fn` to its closing brace.
const MAX_LINES: usize = 100;

/// The Rust sources under `dir`, tests, examples and benches left out.
fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            if !matches!(name.as_str(), "tests" | "examples" | "benches" | "target") {
                sources(&path, out);
            }
        } else if name.ends_with(".rs") && name != "tests.rs" && !name.starts_with("tests_") {
            out.push(path);
        }
    }
}

/// The source with comments and the insides of string and character
/// literals blanked (newlines kept, so lines still count).
fn code_only(src: &str) -> String {
    let b: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    if b[i] == '\n' {
                        out.push('\n');
                    }
                    i += 1;
                }
            }
        } else if c == 'r' && (next == Some('#') || next == Some('"')) && raw_start(&b, i) {
            // r"..." or r#"..."#
            let mut j = i + 1;
            let mut hashes = 0;
            while b[j] == '#' {
                hashes += 1;
                j += 1;
            }
            j += 1; // the opening quote
            out.push_str("\"\"");
            loop {
                if j >= b.len() {
                    break;
                }
                if b[j] == '"' && (0..hashes).all(|h| b.get(j + 1 + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                if b[j] == '\n' {
                    out.push('\n');
                }
                j += 1;
            }
            i = j;
        } else if c == '"' {
            out.push_str("\"\"");
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    i += 1;
                }
                if b.get(i) == Some(&'\n') {
                    out.push('\n');
                }
                i += 1;
            }
            i += 1;
        } else if c == '\'' {
            // A character literal ('x', '\n', '\u{..}'), not a lifetime.
            let close = if next == Some('\\') {
                (i + 2..b.len().min(i + 12)).find(|&j| b[j] == '\'')
            } else {
                (b.get(i + 2) == Some(&'\'')).then_some(i + 2)
            };
            match close {
                Some(j) => {
                    out.push_str("' '");
                    i = j + 1;
                }
                None => {
                    out.push(c);
                    i += 1;
                }
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// Whether the `r` at `i` starts a raw string (not the end of a name).
fn raw_start(b: &[char], i: usize) -> bool {
    let before = if i == 0 { ' ' } else { b[i - 1] };
    if before.is_alphanumeric() || before == '_' {
        return false;
    }
    let mut j = i + 1;
    while j < b.len() && b[j] == '#' {
        j += 1;
    }
    b.get(j) == Some(&'"')
}

/// Whether a line (code only) starts a function with a body.
fn fn_name(line: &str) -> Option<String> {
    let mut words = line.split_whitespace().peekable();
    while let Some(w) = words.next() {
        let w = w
            .trim_start_matches("pub(crate)")
            .trim_start_matches("pub(super)");
        match w {
            "" | "pub" | "const" | "async" | "unsafe" | "extern" | "\"C\"" => continue,
            "fn" => {
                let name = words.next()?;
                let end = name
                    .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .unwrap_or(name.len());
                return Some(name[..end].to_string());
            }
            w if w.starts_with("pub(") => continue,
            _ => return None,
        }
    }
    None
}

/// The functions of one file longer than [`MAX_LINES`]: (name, first line, lines).
fn long_functions(src: &str) -> Vec<(String, usize, usize)> {
    let code = code_only(src);
    let lines: Vec<&str> = code.lines().collect();
    // The test module: `#[cfg(test)]` on a `mod` (the attribute's own
    // line or the next).
    let is_mod = |l: &str| {
        let l = l.trim_start().trim_start_matches("pub ");
        l.starts_with("mod ")
    };
    let end = (0..lines.len())
        .find(|&i| {
            let l = lines[i].trim_start();
            l.starts_with("#[cfg(test)]")
                && (is_mod(&l["#[cfg(test)]".len()..])
                    || lines.get(i + 1).is_some_and(|n| is_mod(n)))
        })
        .unwrap_or(lines.len());
    let mut long = Vec::new();
    for (i, line) in lines[..end].iter().enumerate() {
        let Some(name) = fn_name(line) else {
            continue;
        };
        let (mut depth, mut opened) = (0i64, false);
        let mut last = None;
        'scan: for (j, l) in lines.iter().enumerate().skip(i) {
            for ch in l.chars() {
                match ch {
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => depth -= 1,
                    // A declaration without a body (a trait's method).
                    ';' if !opened => break 'scan,
                    _ => {}
                }
                if opened && depth == 0 {
                    last = Some(j);
                    break 'scan;
                }
            }
        }
        if let Some(j) = last {
            let n = j - i + 1;
            if n > MAX_LINES {
                long.push((name, i + 1, n));
            }
        }
    }
    long
}

#[test]
fn no_function_outside_tests_runs_past_100_lines() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    sources(&root.join("crates"), &mut files);
    sources(&root.join("src"), &mut files);
    assert!(files.len() > 100, "{} source files found", files.len());
    let mut long = Vec::new();
    for path in &files {
        // The kernel oracle is a frozen copy of an earlier kernel, kept
        // verbatim for the tests that compare against it.
        if path.components().any(|c| c.as_os_str() == "oracle") {
            continue;
        }
        let src = fs::read_to_string(path).unwrap();
        for (name, line, n) in long_functions(&src) {
            let rel = path.strip_prefix(root).unwrap().display().to_string();
            long.push(format!("{rel}:{line} {name}: {n} lines"));
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_LINES} lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn the_scan_measures_a_function_from_fn_to_its_closing_brace() {
    let body = |n: usize| "    let x = 1;\n".repeat(n);
    let src = format!(
        "/// doc with a brace {{\nfn short() {{\n{}}}\n\npub(crate) fn long(a: &str) -> char {{\n    let s = \"}}\";\n    let c = '{{';\n{}    c\n}}\ntrait T {{ fn decl(&self); }}\n#[cfg(test)]\nmod tests {{\n    fn in_tests() {{\n{}    }}\n}}\n",
        body(98),
        body(97),
        body(200)
    );
    // short: 100 lines (fn, 98, brace); long, from line 103: 102 lines.
    assert_eq!(long_functions(&src), vec![("long".to_string(), 103, 102)]);
}

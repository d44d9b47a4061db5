//! The layout rules of the code base, checked on every run of the tests: no import cycle
//! between the files of a crate, no file over 500 lines, no function over 80 lines, and no
//! path that leaves the repository.
//!
//! A file depends on another when it names a module of it (`use crate::a::b`,
//! `super::x`, an inline `crate::a::f()`), an item the crate root re-exports counting as a
//! use of the file that defines it. Cargo already refuses cycles between crates.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use crate::support::repo_root;

const MAX_FILE_LINES: usize = 500;
const MAX_FN_LINES: usize = 80;

/// Every crate of the workspace: its `src` folder.
fn crate_sources() -> Vec<PathBuf> {
    let root = repo_root();
    let mut out = Vec::new();
    for dir in [
        "protocol",
        "world",
        "agent",
        "orchestrator",
        "orchestrator/studies",
        "orchestrator/viz",
        "orchestrator/bridge",
        "orchestrator/cli",
    ] {
        let src = root.join(dir).join("src");
        assert!(src.is_dir(), "{} is a crate of the workspace", src.display());
        out.push(src);
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file of crate `src` (`[]` for the crate root).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap();
    let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let last = parts.pop().unwrap();
    match last.as_str() {
        "lib.rs" | "main.rs" | "mod.rs" => {}
        name => parts.push(name.trim_end_matches(".rs").to_string()),
    }
    parts
}

/// The code of a file without its unit tests (`#[cfg(test)] mod tests`, whose `super`
/// is the file itself) and without comments.
fn code_of(text: &str) -> String {
    let end = text.find("#[cfg(test)]\nmod tests").unwrap_or(text.len());
    text[..end]
        .lines()
        .map(|l| match l.find("//") {
            Some(i) if !l[..i].contains('"') => &l[..i],
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// `code` with each path that starts at a child module (`store::read`, `use b::x`)
/// spelled from `self::`.
fn with_self_paths(code: &str, children: &[&str]) -> String {
    let mut out = String::with_capacity(code.len());
    let chars: Vec<char> = code.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let boundary =
            i == 0 || !(chars[i - 1].is_alphanumeric() || chars[i - 1] == '_' || chars[i - 1] == ':');
        if boundary {
            if let Some(c) = children.iter().find(|c| {
                let n = c.chars().count();
                chars[i..].iter().take(n).copied().eq(c.chars())
                    && chars.get(i + n) == Some(&':')
                    && chars.get(i + n + 1) == Some(&':')
            }) {
                out.push_str("self::");
                out.push_str(c);
                i += c.chars().count();
                continue;
            }
        }
        out.push(chars[i]);
        i += 1;
    }
    out
}

/// Every `crate::...`, `super::...` and `self::...` path of `code`, and the paths a
/// braced `use` lists (`use super::{a::B, c}` gives `super::a::B` and `super::c`).
fn paths_in(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let bytes: Vec<char> = code.chars().collect();
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut i = 0;
    while i < bytes.len() {
        let start_ok = i == 0 || !(is_ident(bytes[i - 1]) || bytes[i - 1] == ':');
        let rest: String = bytes[i..bytes.len().min(i + 7)].iter().collect();
        if start_ok
            && (rest.starts_with("crate::") || rest.starts_with("super::") || rest.starts_with("self::"))
        {
            let mut j = i;
            let mut prefix = Vec::new();
            loop {
                let s = j;
                while j < bytes.len() && is_ident(bytes[j]) {
                    j += 1;
                }
                prefix.push(bytes[s..j].iter().collect::<String>());
                if j + 1 < bytes.len() && bytes[j] == ':' && bytes[j + 1] == ':' {
                    j += 2;
                    if j < bytes.len() && bytes[j] == '{' {
                        let close = find_close(&bytes, j);
                        if close <= j {
                            break;
                        }
                        let inner: String = bytes[j + 1..close].iter().collect();
                        for item in split_top(&inner) {
                            let mut p = prefix.clone();
                            p.extend(
                                item.split("::")
                                    .map(|x| x.trim().split(' ').next().unwrap_or("").to_string()),
                            );
                            out.push(p);
                        }
                        j = close;
                        break;
                    }
                } else {
                    out.push(prefix.clone());
                    break;
                }
            }
            i = j.max(i + 1);
        } else {
            i += 1;
        }
    }
    out
}

fn find_close(b: &[char], open: usize) -> usize {
    let mut depth = 0;
    for (k, &c) in b.iter().enumerate().skip(open) {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return k;
                }
            }
            _ => {}
        }
    }
    b.len() - 1
}

fn split_top(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth) = (Vec::new(), String::new(), 0);
    for c in s.chars() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                out.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur);
    // nested braces are flattened by their prefix only: enough to find the file
    out.into_iter()
        .map(|x| x.split('{').next().unwrap_or("").trim().trim_end_matches("::").to_string())
        .collect()
}

/// The file dependency graph of one crate.
fn graph_of(src: &Path) -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let modules: BTreeMap<Vec<String>, PathBuf> =
        files.iter().map(|f| (module_of(src, f), f.clone())).collect();
    let code: BTreeMap<PathBuf, String> = modules
        .iter()
        .map(|(m, f)| {
            let children: Vec<&str> = modules
                .keys()
                .filter(|k| k.len() == m.len() + 1 && k.starts_with(m))
                .map(|k| k[m.len()].as_str())
                .collect();
            (f.clone(), with_self_paths(&code_of(&std::fs::read_to_string(f).unwrap()), &children))
        })
        .collect();
    // `pub use a::b::Item;` of a module file: a use of `Item` through it goes to `a::b`
    let mut reexports: BTreeMap<(Vec<String>, String), Vec<String>> = BTreeMap::new();
    for (m, f) in &modules {
        let text = &code[f];
        let statements =
            text.match_indices("pub use ").map(|(i, _)| &text[i..i + text[i..].find(';').unwrap_or(0)]);
        for statement in statements {
            let body = statement.trim_start_matches("pub use ");
            let path =
                if body.starts_with("crate::") || body.starts_with("super::") || body.starts_with("self::") {
                    body.to_string()
                } else {
                    format!("self::{body}")
                };
            for p in paths_in(&path) {
                if let Some(resolved) = absolute(m, &p) {
                    let item = resolved.last().cloned().unwrap_or_default();
                    reexports.insert((m.clone(), item), resolved[..resolved.len() - 1].to_vec());
                }
            }
        }
    }
    let mut graph = BTreeMap::new();
    for (m, f) in &modules {
        let mut deps = BTreeSet::new();
        for p in paths_in(&code[f]) {
            let Some(abs) = absolute(m, &p) else { continue };
            if let Some(target) = file_of(&abs, &modules, &reexports) {
                if &target != f {
                    deps.insert(target);
                }
            }
        }
        graph.insert(f.clone(), deps);
    }
    graph
}

/// `p` relative to module `m`, as a path from the crate root.
fn absolute(m: &[String], p: &[String]) -> Option<Vec<String>> {
    let mut base: Vec<String> = m.to_vec();
    let mut rest = p;
    match rest.first().map(String::as_str) {
        Some("crate") => {
            base.clear();
            rest = &rest[1..];
        }
        Some("self") => rest = &rest[1..],
        Some("super") => {
            while rest.first().map(String::as_str) == Some("super") {
                base.pop()?;
                rest = &rest[1..];
            }
        }
        _ => return None,
    }
    base.extend(rest.iter().filter(|s| !s.is_empty() && *s != "*" && *s != "self").cloned());
    Some(base)
}

/// The file a path from the crate root lands in: its longest module prefix, following a
/// re-export of the item after it.
fn file_of(
    abs: &[String],
    modules: &BTreeMap<Vec<String>, PathBuf>,
    reexports: &BTreeMap<(Vec<String>, String), Vec<String>>,
) -> Option<PathBuf> {
    for k in (0..=abs.len()).rev() {
        if let Some(f) = modules.get(&abs[..k]) {
            if let Some(item) = abs.get(k) {
                if let Some(target) = reexports.get(&(abs[..k].to_vec(), item.clone())) {
                    if target.as_slice() != &abs[..k] {
                        return file_of(target, modules, reexports);
                    }
                }
            }
            return Some(f.clone());
        }
    }
    None
}

/// A cycle of `graph`, if it has one.
fn find_cycle(graph: &BTreeMap<PathBuf, BTreeSet<PathBuf>>) -> Option<Vec<PathBuf>> {
    fn visit(
        n: &PathBuf,
        g: &BTreeMap<PathBuf, BTreeSet<PathBuf>>,
        state: &mut BTreeMap<PathBuf, u8>,
        stack: &mut Vec<PathBuf>,
    ) -> Option<Vec<PathBuf>> {
        state.insert(n.clone(), 1);
        stack.push(n.clone());
        for d in g.get(n).into_iter().flatten() {
            match state.get(d).copied().unwrap_or(0) {
                1 => {
                    let from = stack.iter().position(|x| x == d).unwrap();
                    let mut c = stack[from..].to_vec();
                    c.push(d.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(d, g, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if state.get(n).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(n, graph, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

fn rel(p: &Path) -> String {
    let root = repo_root().canonicalize().unwrap();
    let p = p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
    p.strip_prefix(&root).unwrap_or(&p).display().to_string()
}

#[test]
fn no_file_of_a_crate_imports_itself_through_another() {
    let mut cycles = Vec::new();
    for src in crate_sources() {
        // every cycle, not just the first: cut the closing edge of each one found
        let mut g = graph_of(&src);
        while let Some(c) = find_cycle(&g) {
            cycles.push(c.iter().map(|p| rel(p)).collect::<Vec<_>>().join(" -> "));
            let (from, to) = (&c[c.len() - 2], &c[c.len() - 1]);
            g.get_mut(from).unwrap().remove(to);
        }
    }
    assert!(cycles.is_empty(), "import cycles:\n  {}", cycles.join("\n  "));
}

#[test]
fn the_cycle_finder_finds_a_cycle_through_a_super_import_and_a_reexport() {
    // the checker itself: a mod.rs using its child while the child uses the mod.rs's item
    let dir = crate::support::scratch("structure");
    std::fs::create_dir_all(dir.join("a")).unwrap();
    std::fs::write(dir.join("lib.rs"), "pub mod a;\npub use a::b::Thing;\n").unwrap();
    std::fs::write(dir.join("a/mod.rs"), "pub mod b;\nuse b::helper;\npub struct Top;\n").unwrap();
    std::fs::write(dir.join("a/b.rs"), "use super::Top;\npub struct Thing;\npub fn helper() {}\n").unwrap();
    let g = graph_of(&dir);
    assert!(g[&dir.join("a/b.rs")].contains(&dir.join("a/mod.rs")), "{g:?}");
    assert!(find_cycle(&g).is_some(), "`use b::helper` starts at a child module: {g:?}");
    std::fs::write(dir.join("a/mod.rs"), "pub mod b;\npub struct Top;\n").unwrap();
    assert!(find_cycle(&graph_of(&dir)).is_none());
    std::fs::write(dir.join("a/mod.rs"), "pub mod b;\npub struct Top;\nfn f() -> crate::Thing { todo!() }\n")
        .unwrap();
    assert!(find_cycle(&graph_of(&dir)).is_some(), "crate::Thing is a::b's");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn no_file_is_over_500_lines_and_no_function_over_80() {
    let mut long = Vec::new();
    for src in crate_sources().into_iter().chain([repo_root().join("tests")]) {
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            let lines: Vec<&str> = text.lines().collect();
            if lines.len() > MAX_FILE_LINES {
                long.push(format!("{}: {} lines", rel(&f), lines.len()));
            }
            for (name, n, at) in function_lengths(&lines) {
                if n > MAX_FN_LINES {
                    long.push(format!("{}:{at}: fn {name} is {n} lines", rel(&f)));
                }
            }
        }
    }
    assert!(
        long.is_empty(),
        "over the limits ({MAX_FILE_LINES} lines a file, {MAX_FN_LINES} a function):\n  {}",
        long.join("\n  ")
    );
}

/// Each function of rustfmt-formatted `lines`: (name, lines from `fn` to its closing
/// brace, line number).
fn function_lengths(lines: &[&str]) -> Vec<(String, usize, usize)> {
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        let indent = l.len() - t.len();
        let head = t
            .trim_start_matches("pub ")
            .trim_start_matches("pub(crate) ")
            .trim_start_matches("const ")
            .trim_start_matches("async ")
            .trim_start_matches("unsafe ");
        let Some(rest) = head.strip_prefix("fn ") else { continue };
        let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        // a declaration without a body (a trait's) ends with `;` before any `{`
        let mut end = None;
        for (k, m) in lines.iter().enumerate().skip(i) {
            if k > i && m.trim_end().ends_with(';') && !lines[i..k].iter().any(|x| x.contains('{')) {
                break;
            }
            if m.len() - m.trim_start().len() == indent && m.trim_start().starts_with('}') && k > i {
                end = Some(k);
                break;
            }
            if k == i && m.trim_end().ends_with('}') {
                end = Some(k);
                break;
            }
        }
        if let Some(e) = end {
            out.push((name, e - i + 1, i + 1));
        }
    }
    out
}

#[test]
fn the_function_measure_counts_from_fn_to_its_closing_brace() {
    let code = "fn a() {\n    1;\n}\n\nimpl X {\n    pub fn b(\n        x: u8,\n    ) -> u8 {\n        x\n    }\n    fn c();\n}\n";
    let lines: Vec<&str> = code.lines().collect();
    let got = function_lengths(&lines);
    assert_eq!(got, vec![("a".into(), 3, 1), ("b".into(), 5, 6)]);
}

#[test]
fn no_tracked_file_points_outside_the_repository() {
    // the first reading of the paper lives beside this repository on our machines, never
    // in it: a test or doc that reaches for it fails on a fresh clone
    let mut bad = Vec::new();
    let mut files = Vec::new();
    for dir in ["protocol", "world", "agent", "orchestrator", "tests", "docs", "scripts", ".ci"] {
        collect_text(&repo_root().join(dir), &mut files);
    }
    files.extend(["README.md", "Cargo.toml"].map(|f| repo_root().join(f)));
    for f in files {
        let Ok(text) = std::fs::read_to_string(&f) else { continue };
        for (i, line) in text.lines().enumerate() {
            // spelled in pieces, so this file does not match itself
            let outside = [["..", "/shared"].concat(), ["/wo", "rk/"].concat(), ["/ro", "ot/"].concat()];
            if outside.iter().any(|p| line.contains(p.as_str())) {
                bad.push(format!("{}:{}: {}", rel(&f), i + 1, line.trim()));
            }
        }
    }
    assert!(bad.is_empty(), "paths that leave the repository:\n  {}", bad.join("\n  "));
}

fn collect_text(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            collect_text(&p, out);
        } else {
            out.push(p);
        }
    }
}

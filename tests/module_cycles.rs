//! The crate's module graph has no cycles: every `crate::…`, `super::…` and
//! `self::…` path in a source file (outside its `#[cfg(test)]` part) is an
//! edge from that file's module to the deepest module the path names;
//! a module naming its own descendants is containment, not an edge.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

type Module = Vec<String>;

/// Every module of `src/` (file → module path), `src/bin` left out.
fn modules(src: &Path) -> BTreeMap<Module, String> {
    let mut out = BTreeMap::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).expect("readable src") {
            let p = entry.expect("entry").path();
            if p.is_dir() {
                if p.file_name().is_some_and(|n| n != "bin") || dir != src {
                    stack.push(p);
                }
                continue;
            }
            if p.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let rel = p.strip_prefix(src).expect("under src");
            let mut m: Module = rel
                .with_extension("")
                .iter()
                .map(|s| s.to_string_lossy().into_owned())
                .collect();
            if matches!(m.last().map(String::as_str), Some("mod" | "lib" | "main")) {
                m.pop();
            }
            let text = std::fs::read_to_string(&p).expect("readable file");
            out.insert(m, text);
        }
    }
    out
}

/// Source without comments, string and char literals, and the `#[cfg(test)]` tail.
fn code(text: &str) -> String {
    let text = match text.find("#[cfg(test)]") {
        Some(i) => &text[..i],
        None => text,
    };
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            i += 2;
            while i + 1 < b.len() && !(b[i] == '*' && b[i + 1] == '/') {
                i += 1;
            }
            i += 2;
        } else if c == '"' {
            i += 1;
            while i < b.len() && b[i] != '"' {
                i += if b[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if c == '\'' && next.is_some() && b.get(i + 2) == Some(&'\'') {
            i += 3;
        } else if c == '\'' && next == Some('\\') {
            i += 3;
            while i < b.len() && b[i] != '\'' {
                i += 1;
            }
            i += 1;
        } else if c == 'r' && matches!(next, Some('#' | '"')) && (i == 0 || !ident_char(b[i - 1])) {
            // Raw string r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while j < b.len() && b[j] == '#' {
                hashes += 1;
                j += 1;
            }
            if j < b.len() && b[j] == '"' {
                j += 1;
                while j < b.len() {
                    if b[j] == '"' && (1..=hashes).all(|h| b.get(j + h) == Some(&'#')) {
                        j += 1 + hashes;
                        break;
                    }
                    j += 1;
                }
                i = j;
                out.push_str("\"\"");
            } else {
                out.push(c);
                i += 1;
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn ident_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Paths starting with `crate`, `super` or `self`, `use` groups expanded one level.
fn paths(code: &str) -> Vec<Vec<String>> {
    let b: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if !ident_char(b[i]) || (i > 0 && (ident_char(b[i - 1]) || b[i - 1] == ':')) {
            i += 1;
            continue;
        }
        let start = i;
        while i < b.len() && ident_char(b[i]) {
            i += 1;
        }
        let head: String = b[start..i].iter().collect();
        if !matches!(head.as_str(), "crate" | "super" | "self") {
            continue;
        }
        let mut path = vec![head];
        loop {
            let mut j = i;
            while j < b.len() && b[j].is_whitespace() {
                j += 1;
            }
            if !(j + 1 < b.len() && b[j] == ':' && b[j + 1] == ':') {
                break;
            }
            j += 2;
            while j < b.len() && b[j].is_whitespace() {
                j += 1;
            }
            if j < b.len() && b[j] == '{' {
                // `a::{b, c::d, self}`: each first segment of the group.
                let mut depth = 0;
                let mut k = j;
                let mut item = String::new();
                let mut items = Vec::new();
                while k < b.len() {
                    match b[k] {
                        '{' => depth += 1,
                        '}' => {
                            depth -= 1;
                            if depth == 0 {
                                break;
                            }
                        }
                        ',' if depth == 1 => items.push(std::mem::take(&mut item)),
                        c if depth == 1 => item.push(c),
                        _ => {}
                    }
                    k += 1;
                }
                items.push(item);
                for it in items {
                    let mut p = path.clone();
                    for seg in it.split("::") {
                        let seg: String =
                            seg.trim().chars().take_while(|&c| ident_char(c)).collect();
                        if seg.is_empty() || seg == "self" {
                            break;
                        }
                        p.push(seg);
                    }
                    out.push(p);
                }
                i = k;
                path.clear();
                break;
            }
            let s = j;
            while j < b.len() && ident_char(b[j]) {
                j += 1;
            }
            if s == j {
                break;
            }
            path.push(b[s..j].iter().collect());
            i = j;
        }
        out.push(path);
    }
    // A bare `crate`/`self` names no other module; `super::*` names the parent.
    out.retain(|p| p.len() > 1 || p.first().is_some_and(|h| h == "super"));
    out
}

/// The module a path from `from` names (its deepest existing prefix).
fn resolve(from: &Module, path: &[String], mods: &BTreeMap<Module, String>) -> Option<Module> {
    let mut cur: Module = Vec::new();
    let mut rest = path;
    match path[0].as_str() {
        "crate" => rest = &path[1..],
        "self" | "super" => {
            cur = from.clone();
            while let Some(s) = rest.first() {
                match s.as_str() {
                    "self" => {}
                    "super" => {
                        cur.pop()?;
                    }
                    _ => break,
                }
                rest = &rest[1..];
            }
        }
        _ => return None,
    }
    for seg in rest {
        let mut next = cur.clone();
        next.push(seg.clone());
        if mods.contains_key(&next) {
            cur = next;
        } else {
            break;
        }
    }
    Some(cur)
}

fn name(m: &Module) -> String {
    if m.is_empty() {
        "crate".into()
    } else {
        m.join("::")
    }
}

/// Module → the modules it refers to (containment left out).
fn graph(src: &Path) -> BTreeMap<Module, BTreeSet<Module>> {
    let mods = modules(src);
    let mut g = BTreeMap::new();
    for (m, text) in &mods {
        let mut to = BTreeSet::new();
        for p in paths(&code(text)) {
            if let Some(t) = resolve(m, &p, &mods) {
                if !t.starts_with(m) {
                    to.insert(t);
                }
            }
        }
        g.insert(m.clone(), to);
    }
    g
}

/// Strongly connected components with more than one module (Tarjan).
fn cycles(g: &BTreeMap<Module, BTreeSet<Module>>) -> Vec<Vec<Module>> {
    struct T<'a> {
        g: &'a BTreeMap<Module, BTreeSet<Module>>,
        index: BTreeMap<Module, usize>,
        low: BTreeMap<Module, usize>,
        stack: Vec<Module>,
        on: BTreeSet<Module>,
        out: Vec<Vec<Module>>,
    }
    fn visit(t: &mut T, v: &Module) {
        let n = t.index.len();
        t.index.insert(v.clone(), n);
        t.low.insert(v.clone(), n);
        t.stack.push(v.clone());
        t.on.insert(v.clone());
        for w in t.g.get(v).into_iter().flatten() {
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).expect("visited");
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).expect("visited");
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            loop {
                let w = t.stack.pop().expect("on stack");
                t.on.remove(&w);
                let done = &w == v;
                comp.push(w);
                if done {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in g.keys() {
        if !t.index.contains_key(v) {
            visit(&mut t, v);
        }
    }
    t.out
}

#[test]
fn no_import_cycles() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let g = graph(&src);
    assert!(g.len() > 50, "only {} modules found", g.len());
    let found = cycles(&g);
    let mut report = String::new();
    for comp in &found {
        report.push_str(&format!("cycle of {} modules:\n", comp.len()));
        for m in comp {
            let to: Vec<String> = g[m].iter().filter(|t| comp.contains(t)).map(name).collect();
            report.push_str(&format!("  {} -> {}\n", name(m), to.join(", ")));
        }
    }
    assert!(found.is_empty(), "{report}");
}

/// The parser sees the paths it must: a made-up three-module cycle is found,
/// a child naming its parent is an edge, a parent naming its child is not.
#[test]
fn detects_a_cycle() {
    let mut mods = BTreeMap::new();
    for m in [&["a"][..], &["a", "x"], &["b"], &["c"]] {
        mods.insert(m.iter().map(|s| s.to_string()).collect::<Module>(), ());
    }
    let modules: BTreeMap<Module, String> =
        mods.keys().map(|k| (k.clone(), String::new())).collect();
    let texts = [
        (
            vec!["a"],
            "use crate::b::Thing; use self::x::Y; // crate::c::nope\n",
        ),
        (vec!["a", "x"], "use super::*;\n"),
        (vec!["b"], "fn f() { crate::c::g(\"crate::a\") }\n"),
        (vec!["c"], "use crate::{a::x::Y, b};\n"),
    ];
    let mut g = BTreeMap::new();
    for (m, text) in texts {
        let m: Module = m.iter().map(|s| s.to_string()).collect();
        let mut to = BTreeSet::new();
        for p in paths(&code(text)) {
            if let Some(t) = resolve(&m, &p, &modules) {
                if !t.starts_with(&m) {
                    to.insert(t);
                }
            }
        }
        g.insert(m, to);
    }
    let s = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Module>();
    assert_eq!(g[&s(&["a"])], BTreeSet::from([s(&["b"])]));
    assert_eq!(g[&s(&["a", "x"])], BTreeSet::from([s(&["a"])]));
    assert_eq!(g[&s(&["b"])], BTreeSet::from([s(&["c"])]));
    assert_eq!(g[&s(&["c"])], BTreeSet::from([s(&["a", "x"]), s(&["b"])]));
    let found = cycles(&g);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].len(), 4);
}

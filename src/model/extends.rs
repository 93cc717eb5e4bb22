//! `extends = "base.toml"`: a description that changes a few values of another.
//!
//! A file whose top level has `extends = "PATH"` (relative to that file) is
//! the base description with this file's tables merged in: tables (also
//! inline tables) merge key by key, recursively, except that a table giving
//! its own `type` (an element, a drive, a profile: another kind of thing)
//! replaces the base's table whole; any other value replaces the base's. An optional top-level `remove = ["loops.fl_ball", …]` lists dotted
//! keys deleted from the base before the merge (a key that is not there is
//! an error). A base may itself extend another (up to 8 levels; a cycle is an
//! error). Every relative path a base names is written relative to the base's
//! own folder; before the merge it is re-anchored to the top file's folder
//! (where the loader resolves paths), so the files are found wherever the
//! base lives: `[model] urdf`, every element's `tir` (the `.tir` of a
//! `magic_formula` tyre) and a csv road's `[road] profile.path`
//! ([`PATH_KEYS`]). Paths the extending file writes itself stay relative to
//! it; absolute paths stay as they are. `--set` overrides apply after the
//! merge (a path given there is relative to the top file).

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Maximum depth of an `extends` chain.
const MAX_DEPTH: usize = 8;

/// The path-valued keys of a description, relative to the file that writes
/// them: `[model] urdf`, `elements.*.tir`, `[road] profile.path` (csv road).
pub const PATH_KEYS: [&str; 3] = ["model.urdf", "elements.*.tir", "road.profile.path"];

/// Prefixes every relative path of [`PATH_KEYS`] in `table` with `rel`.
fn reanchor_paths(table: &mut toml::Table, rel: &Path) {
    let fix = |v: &mut toml::Value| {
        if let toml::Value::String(p) = v {
            if Path::new(p.as_str()).is_relative() {
                *p = rel.join(p.as_str()).to_string_lossy().into_owned();
            }
        }
    };
    if let Some(toml::Value::Table(m)) = table.get_mut("model") {
        if let Some(u) = m.get_mut("urdf") {
            fix(u);
        }
    }
    if let Some(toml::Value::Table(els)) = table.get_mut("elements") {
        for (_, e) in els.iter_mut() {
            if let toml::Value::Table(e) = e {
                if let Some(t) = e.get_mut("tir") {
                    fix(t);
                }
            }
        }
    }
    if let Some(toml::Value::Table(r)) = table.get_mut("road") {
        if let Some(toml::Value::Table(p)) = r.get_mut("profile") {
            if let Some(path) = p.get_mut("path") {
                fix(path);
            }
        }
    }
}

/// Whether a parsed description table extends another.
pub fn extends(table: &toml::Table) -> bool {
    table.contains_key("extends")
}

/// Resolves the `extends` chain of `table` (read from `path`): the merged
/// table and the base files read, nearest first.
pub fn resolve(path: &Path, table: toml::Table) -> Result<(toml::Table, Vec<PathBuf>)> {
    let mut bases = Vec::new();
    let merged = resolve_at(path, table, Path::new(""), &mut bases, 0)?;
    Ok((merged, bases))
}

/// `rel`: folder of `path` relative to the top file's folder.
fn resolve_at(
    path: &Path,
    mut table: toml::Table,
    rel: &Path,
    bases: &mut Vec<PathBuf>,
    depth: usize,
) -> Result<toml::Table> {
    // Paths as written are relative to this file; make them relative to the top file.
    if !rel.as_os_str().is_empty() {
        reanchor_paths(&mut table, rel);
    }
    let Some(ext) = table.remove("extends") else {
        return Ok(table);
    };
    let toml::Value::String(ext) = ext else {
        return Err(Error::input(
            path,
            "extends must be a string: the path of the base description",
        ));
    };
    if depth >= MAX_DEPTH {
        return Err(Error::input(
            path,
            format!("extends: more than {MAX_DEPTH} levels (a cycle?)"),
        ));
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let base_path = dir.join(&ext);
    if bases.iter().any(|b| same_file(b, &base_path)) || same_file(path, &base_path) {
        return Err(Error::input(
            path,
            format!("extends = '{ext}': the chain of bases is a cycle"),
        ));
    }
    let text = std::fs::read_to_string(&base_path).map_err(|e| {
        Error::input(
            path,
            format!(
                "extends = '{ext}': cannot read {}: {e}",
                base_path.display()
            ),
        )
    })?;
    let base: toml::Table = toml::from_str(&text)
        .map_err(|e| Error::input(&base_path, super::values::excerpt(e.to_string().trim_end())))?;
    bases.push(base_path.clone());
    let base_rel = rel.join(Path::new(&ext).parent().unwrap_or(Path::new("")));
    let mut merged = resolve_at(&base_path, base, &base_rel, bases, depth + 1)?;
    if let Some(r) = table.remove("remove") {
        let keys: Vec<String> = match r {
            toml::Value::Array(a) => a
                .into_iter()
                .map(|v| match v {
                    toml::Value::String(s) => Ok(s),
                    other => Err(Error::input(
                        path,
                        format!("remove: entries must be dotted keys as strings (got {other})"),
                    )),
                })
                .collect::<Result<_>>()?,
            _ => {
                return Err(Error::input(
                    path,
                    "remove must be an array of dotted keys, e.g. [\"loops.fl_ball\"]",
                ));
            }
        };
        for k in keys {
            if !remove_key(&mut merged, &k) {
                return Err(Error::input(
                    path,
                    format!("remove: '{k}' is not a key of the base description"),
                ));
            }
        }
    }
    merge(&mut merged, table);
    Ok(merged)
}

/// Deletes a dotted key; whether it existed.
fn remove_key(t: &mut toml::Table, key: &str) -> bool {
    match key.split_once('.') {
        None => t.remove(key).is_some(),
        Some((head, rest)) => match t.get_mut(head) {
            Some(toml::Value::Table(sub)) => remove_key(sub, rest),
            _ => false,
        },
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}

/// Merges `over` into `base`: tables recursively (a table with a `type`
/// key replaces the base's), other values replaced.
pub fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) if !o.contains_key("type") => {
                merge(b, o)
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(s: &str) -> toml::Table {
        toml::from_str(s).unwrap()
    }

    #[test]
    fn merge_is_recursive_and_replaces_values() {
        let mut b =
            table("a = 1\n[t]\nx = 1\ny = [1, 2]\n[t.u]\nz = 3\n[r]\np = { k = 1, c = 2 }\n");
        merge(
            &mut b,
            table("a = 2\n[t]\ny = [5]\n[t.u]\nw = 4\n[r]\np = { c = 9 }\n[n]\nq = true\n"),
        );
        let want = table(
            "a = 2\n[t]\nx = 1\ny = [5]\n[t.u]\nz = 3\nw = 4\n[r]\np = { k = 1, c = 9 }\n[n]\nq = true\n",
        );
        assert_eq!(b, want);
        // A table naming its type is another thing: it replaces, it does not merge.
        let mut b = table("[d]\ntype = \"pmsm\"\numf = true\n[d.pmsm]\npreset = \"x\"\n");
        merge(&mut b, table("[d]\ntype = \"ideal_lag\"\ntau_s = 0.001\n"));
        assert_eq!(b, table("[d]\ntype = \"ideal_lag\"\ntau_s = 0.001\n"));
    }

    #[test]
    fn chain_reanchors_urdf_and_detects_cycles() {
        let d = std::env::temp_dir().join(format!("emvib_extends_{}", std::process::id()));
        let sub = d.join("sub");
        std::fs::create_dir_all(&sub).unwrap();
        std::fs::write(
            sub.join("base.toml"),
            "[model]\nurdf = \"../u/v.urdf\"\nname = \"b\"\n[x]\nk = 1\n\
             [elements.t]\ntype = \"magic_formula\"\ntir = \"tyres/t.tir\"\n\
             [elements.u]\ntype = \"magic_formula\"\ntir = \"/abs/u.tir\"\n\
             [road]\nprofile = { type = \"csv\", path = \"r.csv\" }\n",
        )
        .unwrap();
        std::fs::write(
            d.join("mid.toml"),
            "extends = \"sub/base.toml\"\n[x]\nk = 2\n",
        )
        .unwrap();
        let top = table("extends = \"mid.toml\"\nremove = [\"model.name\"]\n[x]\nc = 3\n");
        let (m, bases) = resolve(&d.join("top.toml"), top).unwrap();
        assert_eq!(bases.len(), 2);
        let model = m["model"].as_table().unwrap();
        assert_eq!(
            Path::new(model["urdf"].as_str().unwrap()),
            Path::new("sub").join("../u/v.urdf")
        );
        // Every relative path of the base is re-anchored to its folder; absolute ones stay.
        let els = m["elements"].as_table().unwrap();
        assert_eq!(
            Path::new(els["t"]["tir"].as_str().unwrap()),
            Path::new("sub").join("tyres/t.tir")
        );
        assert_eq!(els["u"]["tir"].as_str(), Some("/abs/u.tir"));
        assert_eq!(
            Path::new(m["road"]["profile"]["path"].as_str().unwrap()),
            Path::new("sub").join("r.csv")
        );
        // A path the extending file writes itself stays relative to it.
        let top2 = table(
            "extends = \"mid.toml\"\n[road]\nprofile = { type = \"csv\", path = \"mine.csv\" }\n",
        );
        let (m2, _) = resolve(&d.join("top.toml"), top2).unwrap();
        assert_eq!(m2["road"]["profile"]["path"].as_str(), Some("mine.csv"));
        assert_eq!(m["x"].as_table().unwrap()["k"].as_integer(), Some(2));
        assert_eq!(m["x"].as_table().unwrap()["c"].as_integer(), Some(3));
        assert!(!model.contains_key("name"), "removed before the merge");
        let bad = table("extends = \"mid.toml\"\nremove = [\"x.nothing\"]\n");
        let e = resolve(&d.join("top.toml"), bad).unwrap_err();
        assert!(e.to_string().contains("x.nothing"), "{e}");
        std::fs::write(d.join("a.toml"), "extends = \"b.toml\"\n").unwrap();
        std::fs::write(d.join("b.toml"), "extends = \"a.toml\"\n").unwrap();
        let e = resolve(&d.join("a.toml"), table("extends = \"b.toml\"\n")).unwrap_err();
        assert!(e.to_string().contains("cycle"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }
}

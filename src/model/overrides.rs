//! `--set PATH=VALUE` overrides on the description's TOML tree.
//!
//! `PATH` is a dotted key path (`elements.front_spring.stiffness`); `VALUE` is
//! any TOML value (`55e3`, `true`, `"text"`, `[0, 0, 1]`); a bare word that is
//! not valid TOML is taken as a string (`scenario.road=B` ≡ `"B"`). A path to
//! a named entry that does not exist (`elements.sprng.stiffness`) or to an
//! unknown top-level table is an error listing the nearest valid keys; missing
//! tables inside the fixed schema (`scenario.initial.joint_positions.z=0.01`)
//! are created, and every new key is checked when the description is re-read
//! (an unknown one is named with the valid keys).

use crate::error::{Error, Result};

/// Top-level tables whose keys are names chosen by the model's author.
const USER_MAPS: [&str; 5] = ["elements", "sensors", "inputs", "loops", "switches"];

/// Top-level tables of the description that a model may leave out.
const OPTIONAL_TABLES: [&str; 9] = [
    "elements", "sensors", "inputs", "loops", "road", "railway", "analysis", "driver", "drive",
];

/// One parsed override.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    pub path: Vec<String>,
    pub raw: String,
    pub value: toml::Value,
}

impl Override {
    pub fn key(&self) -> String {
        self.path.join(".")
    }
}

/// Parses `PATH=VALUE`.
pub fn parse(s: &str) -> Result<Override> {
    let (path, value) = s.split_once('=').ok_or_else(|| {
        Error::input(
            "--set",
            format!("'{s}' is not of the form PATH=VALUE (e.g. scenario.dt=1e-4)"),
        )
    })?;
    let path: Vec<String> = path
        .trim()
        .split('.')
        .map(|p| p.trim().to_string())
        .collect();
    if path.iter().any(|p| p.is_empty()) {
        return Err(Error::input("--set", format!("'{s}': empty key in path")));
    }
    let raw = value.trim().to_string();
    let value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
        Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(raw.clone())),
        Err(_) => toml::Value::String(raw.clone()),
    };
    let o = Override { path, raw, value };
    if let Some((k, v)) = super::values::find_non_finite(&o.value, "") {
        let at = if k.is_empty() {
            String::new()
        } else {
            format!(" (at {k})")
        };
        let what = if v.is_nan() {
            "nan is not a number".to_string()
        } else {
            format!("{v} is not a finite number")
        };
        return Err(Error::input(
            "--set",
            format!(
                "{}={}: {what}{at}; give a finite value",
                o.key(),
                super::values::excerpt(&o.raw)
            ),
        ));
    }
    Ok(o)
}

/// The kind of value the model has at a key, when a new value cannot take its place.
fn kind_clash(old: &toml::Value, new: &toml::Value) -> Option<&'static str> {
    use toml::Value as V;
    match (old, new) {
        (V::Float(_) | V::Integer(_), V::Float(_) | V::Integer(_)) => None,
        (V::Float(_) | V::Integer(_), _) => Some("a number"),
        (V::Boolean(_), V::Boolean(_)) => None,
        (V::Boolean(_), _) => Some("true or false"),
        (V::Array(_), V::Array(_)) => None,
        (V::Array(_), _) => Some("an array"),
        (V::String(_), V::Integer(_) | V::Float(_) | V::Boolean(_)) => Some("a string"),
        _ => None,
    }
}

/// Applies overrides in order. Returns, for each, whether the key already existed.
pub fn apply(root: &mut toml::Table, sets: &[Override]) -> Result<Vec<bool>> {
    let mut existed = Vec::with_capacity(sets.len());
    for o in sets {
        let mut table = &mut *root;
        for (depth, seg) in o.path[..o.path.len() - 1].iter().enumerate() {
            let here = o.path[..depth].join(".");
            let keys: Vec<String> = table.keys().cloned().collect();
            // A missing table is created when it is a fixed part of the schema
            // (e.g. `scenario.initial`), which the re-read then checks; a missing
            // *named* entry (`elements.NAME`, `sensors.NAME`, …) is a typo.
            let named_map = depth == 1 && USER_MAPS.contains(&o.path[0].as_str());
            // `[switches]` is a plain map of flags, checked against the
            // model's elements when the world is built: created when absent.
            let creatable = depth > 0 || seg == "switches";
            if !table.contains_key(seg) && !named_map && creatable {
                table.insert(seg.clone(), toml::Value::Table(toml::Table::new()));
            }
            if depth == 0 && !table.contains_key(seg) && OPTIONAL_TABLES.contains(&seg.as_str()) {
                return Err(Error::input(
                    "--set",
                    format!(
                        "{}: the model has no [{seg}] table, and --set only changes what a description has; add the table to the description (or to a file that extends it) first, e.g. the lines \"[{seg}]\" and \"{} = {}\"",
                        o.key(),
                        o.path[1..].join("."),
                        super::values::excerpt(&o.raw)
                    ),
                ));
            }
            match table.get_mut(seg) {
                Some(toml::Value::Table(t)) => table = t,
                Some(_) => {
                    return Err(Error::input(
                        "--set",
                        format!(
                            "{}: '{}' is a value, not a table",
                            o.key(),
                            join(&here, seg)
                        ),
                    ));
                }
                None => {
                    return Err(Error::input(
                        "--set",
                        format!(
                            "{}: no key '{}'{}",
                            o.key(),
                            join(&here, seg),
                            suggest(seg, &keys, &here)
                        ),
                    ));
                }
            }
        }
        let last = o.path.last().expect("non-empty path");
        if let Some(old) = table.get(last) {
            if let Some(want) = kind_clash(old, &o.value) {
                return Err(Error::input(
                    "--set",
                    format!(
                        "{}={}: the model's value there is {want} ({}); give {want}",
                        o.key(),
                        super::values::excerpt(&o.raw),
                        super::values::excerpt(&old.to_string())
                    ),
                ));
            }
        }
        existed.push(table.contains_key(last));
        table.insert(last.clone(), o.value.clone());
    }
    Ok(existed)
}

fn join(prefix: &str, seg: &str) -> String {
    if prefix.is_empty() {
        seg.to_string()
    } else {
        format!("{prefix}.{seg}")
    }
}

/// " (nearest: a.b, a.c; valid: …)" for an unknown key among `keys`.
pub fn suggest(seg: &str, keys: &[String], prefix: &str) -> String {
    if keys.is_empty() {
        return format!(" (the table '{prefix}' is empty)");
    }
    let mut scored: Vec<(usize, &String)> = keys.iter().map(|k| (levenshtein(seg, k), k)).collect();
    scored.sort();
    let nearest: Vec<String> = scored
        .iter()
        .take(3)
        .map(|(_, k)| join(prefix, k))
        .collect();
    format!("; nearest valid: {}", nearest.join(", "))
}

/// Edit distance (insertions, deletions, substitutions).
pub fn levenshtein(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let sub = prev[j - 1] + usize::from(a[i - 1] != b[j - 1]);
            cur[j] = sub.min(prev[j] + 1).min(cur[j - 1] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_values() {
        assert_eq!(parse("a.b=55e3").unwrap().value, toml::Value::Float(55e3));
        assert_eq!(parse("a=true").unwrap().value, toml::Value::Boolean(true));
        assert_eq!(parse("a=B").unwrap().value, toml::Value::String("B".into()));
        assert!(parse("nokey").is_err());
    }

    #[test]
    fn applies_and_suggests() {
        let mut t: toml::Table = toml::from_str("[elements.spring]\nstiffness = 1.0\n").unwrap();
        apply(&mut t, &[parse("elements.spring.stiffness=2").unwrap()]).unwrap();
        assert_eq!(t["elements"]["spring"]["stiffness"].as_integer(), Some(2));
        let e = apply(&mut t, &[parse("elements.sprng.stiffness=2").unwrap()]).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("no key 'elements.sprng'") && m.contains("elements.spring"),
            "{m}"
        );
    }
}

//! No input panics: seeded random mutations of the shipped descriptions, a
//! URDF, a `.tir` file and `--set` overrides are either accepted or refused
//! with an error; the loader and the world assembly never panic.
//!
//! A short pass by default (a few hundred cases, seed 1); set
//! `EMVIB_FUZZ_CASES` (cases per parser) and `EMVIB_FUZZ_SEED` for a longer
//! or different one.

mod common;
use common::*;
use rand::{Rng, SeedableRng};
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn cases() -> usize {
    std::env::var("EMVIB_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(120)
}

fn rng(salt: u64) -> rand_chacha::ChaCha8Rng {
    let seed: u64 = std::env::var("EMVIB_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ salt)
}

/// Tokens that tend to break parsers and solvers.
const TOKENS: [&str; 24] = [
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "0",
    "-1",
    "1e-320",
    "\"\"",
    "[",
    "]",
    "{",
    "}",
    "=",
    "\"x\"",
    "[]",
    "true",
    "[1, 2]",
    "{ a = 1 }",
    "\n[elements.x]\n",
    "\"../x\"",
    ".",
    "9999999999999999999999",
    "#",
];

/// One random edit of `s`: delete, duplicate, insert a token, replace a
/// number, or truncate.
fn mutate(s: &str, r: &mut impl Rng) -> String {
    let mut v: Vec<char> = s.chars().collect();
    let edits = r.random_range(1..4);
    for _ in 0..edits {
        if v.is_empty() {
            v.extend("x = 1".chars());
        }
        let at = r.random_range(0..v.len());
        match r.random_range(0..6) {
            0 => {
                let n = r.random_range(1..20).min(v.len() - at);
                v.drain(at..at + n);
            }
            1 => {
                let n = r.random_range(1..40).min(v.len() - at);
                let dup: Vec<char> = v[at..at + n].to_vec();
                v.splice(at..at, dup);
            }
            2 | 3 => {
                let t = TOKENS[r.random_range(0..TOKENS.len())];
                v.splice(at..at, t.chars());
            }
            4 => {
                // Replace the number that starts at or after `at`.
                if let Some(k) = (at..v.len()).find(|&k| v[k].is_ascii_digit()) {
                    let mut e = k;
                    while e < v.len() && (v[e].is_ascii_digit() || ".eE-+".contains(v[e])) {
                        e += 1;
                    }
                    let t =
                        ["nan", "inf", "1e308", "-5", "0", "1e-300", "-0.0"][r.random_range(0..7)];
                    v.splice(k..e, t.chars());
                }
            }
            _ => v.truncate(at),
        }
    }
    v.into_iter().collect()
}

/// Runs `f`; a panic fails the test with the input that caused it.
fn no_panic(what: &str, input: &str, f: impl FnOnce()) {
    if std::panic::catch_unwind(AssertUnwindSafe(f)).is_err() {
        let cut: String = input.chars().take(4000).collect();
        panic!("{what} panicked on this input:\n{cut}");
    }
}

/// Loads a description and, when it loads, assembles its world.
fn load_and_build(p: &Path, sets: &[String]) {
    if let Ok(m) = emvib::model::load(p, sets) {
        let _ = emvib::world::World::new(Arc::new(m));
    }
}

/// A description of the repository whose relative files point into it.
fn anchored(name: &str) -> String {
    let root = repo("");
    let text = std::fs::read_to_string(repo(&format!("models/{name}"))).unwrap();
    text.replace("\"../urdf/", &format!("\"{}/urdf/", root.display()))
        .replace("\"tyres/", &format!("\"{}/models/tyres/", root.display()))
}

fn quiet_panics() {
    std::panic::set_hook(Box::new(|_| {}));
}

#[test]
fn descriptions_never_panic() {
    quiet_panics();
    let d = tmpdir("fuzz_toml");
    let bases: Vec<String> = ["quarter_car.toml", "half_car_rig.toml", "one_sixth.toml"]
        .iter()
        .map(|n| anchored(n))
        .collect();
    let mut r = rng(0x70_4d);
    let p = d.join("fuzz.toml");
    for _ in 0..cases() {
        let base = &bases[r.random_range(0..bases.len())];
        let text = mutate(base, &mut r);
        std::fs::write(&p, &text).unwrap();
        no_panic("model::load", &text, || load_and_build(&p, &[]));
    }
}

#[test]
fn urdf_never_panics() {
    quiet_panics();
    let d = tmpdir("fuzz_urdf");
    let urdf = std::fs::read_to_string(repo("urdf/quarter_car.urdf")).unwrap();
    let desc = std::fs::read_to_string(repo("models/quarter_car.toml"))
        .unwrap()
        .replace("\"../urdf/quarter_car.urdf\"", "\"fuzz.urdf\"");
    let p = d.join("m.toml");
    std::fs::write(&p, desc).unwrap();
    let mut r = rng(0x0d_f1);
    for _ in 0..cases() {
        let text = mutate(&urdf, &mut r);
        std::fs::write(d.join("fuzz.urdf"), &text).unwrap();
        no_panic("URDF load", &text, || load_and_build(&p, &[]));
    }
}

#[test]
fn tir_never_panics() {
    quiet_panics();
    let d = tmpdir("fuzz_tir");
    let tir = std::fs::read_to_string(repo("models/tyres/passenger_205_60R15.tir")).unwrap();
    let p: PathBuf = d.join("fuzz.tir");
    let mut r = rng(0x71_12);
    for _ in 0..cases() {
        let text = mutate(&tir, &mut r);
        std::fs::write(&p, &text).unwrap();
        no_panic(".tir read", &text, || {
            if let Ok(t) = emvib::tyre::Tir::read(&p) {
                if let Ok(mf) = emvib::tyre::Mf52Longitudinal::from_tir(&t) {
                    let _ = mf.fx(0.1, 4000.0);
                }
            }
        });
    }
}

#[test]
fn overrides_never_panic() {
    quiet_panics();
    let p = repo("models/quarter_car.toml");
    let keys = [
        "elements.tyre.stiffness",
        "elements.suspension.damping",
        "scenario.dt",
        "scenario.duration",
        "scenario.excitation.signal.amplitude",
        "model.gravity",
        "model.name",
        "road.profile.type",
        "switches.road",
        "elements",
        "scenario",
        "a.b.c",
        "elements.tyre",
        "sensors.body_acc.type",
        "",
        ".",
        "scenario..dt",
    ];
    let values = [
        "1",
        "nan",
        "inf",
        "-1",
        "abc",
        "[1,2]",
        "{}",
        "\"x\"",
        "true",
        "1e308",
        "",
        "=",
        "[",
        "{ type = \"x\" }",
        "0",
        "1e-300",
    ];
    let mut r = rng(0x5e_70);
    for _ in 0..cases() {
        let n = r.random_range(1..3);
        let sets: Vec<String> = (0..n)
            .map(|_| {
                let k = keys[r.random_range(0..keys.len())];
                let v = values[r.random_range(0..values.len())];
                if r.random_range(0..8) == 0 {
                    k.to_string()
                } else {
                    format!("{k}={v}")
                }
            })
            .collect();
        let shown = sets.join(" ");
        no_panic("--set", &shown, || load_and_build(&p, &sets));
    }
}

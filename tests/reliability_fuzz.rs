//! No input panics: property tests (proptest) over random edits of shipped
//! descriptions, of a URDF, of a `.tir` file, and over random `--set`
//! overrides. Every case is either accepted or refused with an error; the
//! loader, the world assembly and the tyre law never panic.
//!
//! A short seeded pass by default (`CASES` per parser, seed 1, no failure
//! files written); `EMVIB_FUZZ_CASES` (cases per parser) and
//! `EMVIB_FUZZ_SEED` run a longer or a different one. A failure prints the
//! smallest input proptest found that still panics.

mod common;
use common::*;
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::path::Path;
use std::sync::Arc;

/// Cases per parser in the default pass.
const CASES: u32 = 96;

fn config() -> Config {
    let cases = std::env::var("EMVIB_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(CASES);
    let seed = std::env::var("EMVIB_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        max_shrink_iters: 256,
        ..Config::default()
    }
}

/// Tokens that tend to break parsers and solvers.
static TOKENS: [&str; 26] = [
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
    "<",
    "/>",
];

/// Numbers that replace one of the text's numbers.
static NUMBERS: [&str; 9] = [
    "nan", "inf", "1e308", "-5", "0", "1e-300", "-0.0", "1e12", "1e-12",
];

/// One edit of a text.
#[derive(Clone, Debug)]
enum Edit {
    Delete(Index, usize),
    Duplicate(Index, usize),
    Insert(Index, &'static str),
    Number(Index, &'static str),
    Truncate(Index),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        1 => (any::<Index>(), 1usize..20).prop_map(|(i, n)| Edit::Delete(i, n)),
        1 => (any::<Index>(), 1usize..40).prop_map(|(i, n)| Edit::Duplicate(i, n)),
        2 => (any::<Index>(), proptest::sample::select(&TOKENS[..]))
            .prop_map(|(i, t)| Edit::Insert(i, t)),
        2 => (any::<Index>(), proptest::sample::select(&NUMBERS[..]))
            .prop_map(|(i, t)| Edit::Number(i, t)),
        1 => any::<Index>().prop_map(Edit::Truncate),
    ]
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    proptest::collection::vec(edit(), 1..4)
}

/// `s` with the edits applied in order.
fn apply(s: &str, edits: &[Edit]) -> String {
    let mut v: Vec<char> = s.chars().collect();
    for e in edits {
        if v.is_empty() {
            v.extend("x = 1".chars());
        }
        let n = v.len();
        match e {
            Edit::Delete(i, k) => {
                let at = i.index(n);
                let k = (*k).min(n - at);
                v.drain(at..at + k);
            }
            Edit::Duplicate(i, k) => {
                let at = i.index(n);
                let k = (*k).min(n - at);
                let dup: Vec<char> = v[at..at + k].to_vec();
                v.splice(at..at, dup);
            }
            Edit::Insert(i, t) => {
                let at = i.index(n);
                v.splice(at..at, t.chars());
            }
            Edit::Number(i, t) => {
                // The number that starts at or after the index.
                let at = i.index(n);
                if let Some(k) = (at..n).find(|&k| v[k].is_ascii_digit()) {
                    let mut e = k;
                    while e < n && (v[e].is_ascii_digit() || ".eE-+".contains(v[e])) {
                        e += 1;
                    }
                    v.splice(k..e, t.chars());
                }
            }
            Edit::Truncate(i) => v.truncate(i.index(n)),
        }
    }
    v.into_iter().collect()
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

/// Runs the property; a panic is a failure, reported with the smallest
/// input found.
fn check<S: Strategy>(strategy: S, f: impl Fn(S::Value)) -> usize
where
    S::Value: std::fmt::Debug,
{
    let mut runner = TestRunner::new(config());
    let cases = std::cell::Cell::new(0usize);
    let r = runner.run(&strategy, |v| {
        cases.set(cases.get() + 1);
        f(v);
        Ok(())
    });
    if let Err(e) = r {
        panic!("{e}");
    }
    cases.get()
}

#[test]
fn descriptions_never_panic() {
    let d = tmpdir("fuzz_toml");
    let bases: Vec<String> = ["quarter_car.toml", "half_car_rig.toml", "one_sixth.toml"]
        .iter()
        .map(|n| anchored(n))
        .collect();
    let p = d.join("fuzz.toml");
    let n = check((0..bases.len(), edits()), |(b, e)| {
        let text = apply(&bases[b], &e);
        std::fs::write(&p, &text).unwrap();
        load_and_build(&p, &[]);
    });
    println!("{n} edited descriptions loaded or refused");
}

#[test]
fn urdf_never_panics() {
    let d = tmpdir("fuzz_urdf");
    let urdf = std::fs::read_to_string(repo("urdf/quarter_car.urdf")).unwrap();
    let desc = std::fs::read_to_string(repo("models/quarter_car.toml"))
        .unwrap()
        .replace("\"../urdf/quarter_car.urdf\"", "\"fuzz.urdf\"");
    let p = d.join("m.toml");
    std::fs::write(&p, desc).unwrap();
    let n = check(edits(), |e| {
        std::fs::write(d.join("fuzz.urdf"), apply(&urdf, &e)).unwrap();
        load_and_build(&p, &[]);
    });
    println!("{n} edited URDF files loaded or refused");
}

#[test]
fn tir_never_panics() {
    let d = tmpdir("fuzz_tir");
    let tir = std::fs::read_to_string(repo("models/tyres/passenger_205_60R15.tir")).unwrap();
    let p = d.join("fuzz.tir");
    let n = check(edits(), |e| {
        std::fs::write(&p, apply(&tir, &e)).unwrap();
        if let Ok(t) = emvib::road::tyre::Tir::read(&p) {
            if let Ok(mf) = emvib::road::tyre::Mf52Longitudinal::from_tir(&t) {
                let _ = mf.fx(0.1, 4000.0);
            }
        }
    });
    println!("{n} edited .tir files read or refused");
}

static KEYS: [&str; 17] = [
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

static VALUES: [&str; 16] = [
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

/// One `--set` argument: a key and a listed value, a key and any printable
/// text, or a key alone.
fn set_arg() -> impl Strategy<Value = String> {
    let key = proptest::sample::select(&KEYS[..]);
    prop_oneof![
        4 => (key.clone(), proptest::sample::select(&VALUES[..]))
            .prop_map(|(k, v)| format!("{k}={v}")),
        2 => (key.clone(), "[ -~]{0,16}").prop_map(|(k, v)| format!("{k}={v}")),
        1 => key.prop_map(|k| k.to_string()),
    ]
}

#[test]
fn overrides_never_panic() {
    let p = repo("models/quarter_car.toml");
    let n = check(proptest::collection::vec(set_arg(), 1..3), |sets| {
        load_and_build(&p, &sets);
    });
    println!("{n} --set combinations applied or refused");
}

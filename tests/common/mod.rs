//! Helpers shared by the integration tests: temporary model files.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// A fresh temporary directory for one test.
pub fn tmpdir(tag: &str) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("emvib_test_{}_{}_{}", tag, std::process::id(), n));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `urdf` and `toml` into a temp dir; returns the description path.
/// The TOML's `[model]` must use `urdf = "model.urdf"`.
pub fn write_model(tag: &str, urdf: &str, toml: &str) -> PathBuf {
    let d = tmpdir(tag);
    std::fs::write(d.join("model.urdf"), urdf).unwrap();
    let p = d.join("model.toml");
    std::fs::write(&p, toml).unwrap();
    p
}

/// Path of a file in the repository.
pub fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// A link with a diagonal inertia.
pub fn link(name: &str, mass: f64, ixx: f64, iyy: f64, izz: f64) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{mass}"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial></link>"#
    )
}

/// A prismatic or revolute joint.
pub fn joint(
    name: &str,
    kind: &str,
    parent: &str,
    child: &str,
    xyz: &str,
    rpy: &str,
    axis: &str,
) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/><limit lower="-10" upper="10" effort="1e9" velocity="1e9"/></joint>"#
    )
}

/// Scenario block.
pub fn scenario(duration: f64, dt: f64, rate: f64, equilibrium: bool) -> String {
    format!(
        "[scenario]\nduration = {duration}\ndt = {dt}\noutput_rate_hz = {rate}\ndisplay_rate_hz = 20.0\nequilibrium = {equilibrium}\nseed = 1\n"
    )
}

/// Zero crossings (upward) of a sampled signal, linearly interpolated.
pub fn up_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for i in 1..x.len() {
        if x[i - 1] < 0.0 && x[i] >= 0.0 {
            let f = -x[i - 1] / (x[i] - x[i - 1]);
            out.push(t[i - 1] + f * (t[i] - t[i - 1]));
        }
    }
    out
}

/// Runs the `emvib` binary; its exit code and stdout + stderr. Fails the test
/// on a panic message.
pub fn emvib(args: &[&str]) -> (i32, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_emvib"))
        .args(args)
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!text.contains("panicked"), "panic: {text}");
    (out.status.code().unwrap_or(-1), text)
}

/// The shipped description files, `models/*.toml`, sorted.
pub fn shipped_models() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(repo("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().and_then(|x| x.to_str()) == Some("toml"))
        .collect();
    v.sort();
    v
}

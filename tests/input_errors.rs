//! Bad input gets a clear error naming the file, the element and what to
//! change, with exit code 2 (1 for a simulation failure); nothing panics.

mod common;
use common::*;
use std::path::Path;

const GOOD_URDF: &str = r#"<robot name="m"><link name="world"/>
<link name="mass"><inertial><origin xyz="0 0 0"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
<joint name="slide" type="prismatic"><parent link="world"/><child link="mass"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;

fn good_toml() -> String {
    format!(
        r#"[model]
name = "m"
urdf = "model.urdf"
root = "fixed"
gravity = [0.0, 0.0, -9.81]
[elements.spring]
type = "joint_spring"
joint = "slide"
stiffness = 1000.0
damping = 1.0
preload = 19.62
[sensors.z]
type = "joint_position"
joint = "slide"
{}"#,
        scenario(0.01, 1e-4, 1000.0, true)
    )
}

fn check_err(tag: &str, urdf: &str, toml: &str, needles: &[&str]) {
    let p = write_model(tag, urdf, toml);
    let (code, text) = emvib(&["check", p.to_str().unwrap()]);
    println!("{tag}: {text}");
    assert_eq!(code, 2, "{tag}: exit code, output: {text}");
    for n in needles {
        assert!(text.contains(n), "{tag}: '{n}' not in: {text}");
    }
}

#[test]
fn good_model_passes() {
    let p = write_model("good", GOOD_URDF, &good_toml());
    let (code, text) = emvib(&["check", p.to_str().unwrap()]);
    assert_eq!(code, 0, "{text}");
}

#[test]
fn malformed_urdf_names_file() {
    check_err(
        "bad_xml",
        "<robot name=\"m\"><link name=\"a\"></robot>",
        &good_toml(),
        &["model.urdf", "malformed URDF"],
    );
}

#[test]
fn malformed_toml_names_line() {
    let t = good_toml().replace("stiffness = 1000.0", "stiffness = = 1000.0");
    check_err("bad_toml", GOOD_URDF, &t, &["model.toml", "line 9"]);
}

#[test]
fn unknown_key_is_named() {
    let t = good_toml().replace("stiffness = 1000.0", "stiffnes = 1000.0");
    check_err(
        "unknown_key",
        GOOD_URDF,
        &t,
        &["model.toml", "unknown field `stiffnes`", "stiffness"],
    );
}

#[test]
fn missing_link_joint_and_element_references() {
    let t = format!(
        "{}\n[sensors.a]\ntype = \"point_position\"\nlink = \"mas\"\npoint = [0.0, 0.0, 0.0]\naxes = \"world\"\ncomponents = \"z\"\n",
        good_toml()
    );
    check_err(
        "missing_link",
        GOOD_URDF,
        &t,
        &["sensors.a", "link 'mas'", "mass"],
    );
    let t = good_toml().replace(
        "joint = \"slide\"\nstiffness",
        "joint = \"slid\"\nstiffness",
    );
    check_err(
        "missing_joint",
        GOOD_URDF,
        &t,
        &["elements.spring", "joint 'slid'", "slide"],
    );
    let t = format!(
        "{}\n[sensors.f]\ntype = \"element\"\nelement = \"sprin\"\n",
        good_toml()
    );
    check_err(
        "missing_element",
        GOOD_URDF,
        &t,
        &["sensors.f", "no element 'sprin'", "spring"],
    );
}

#[test]
fn bad_masses_and_inertias() {
    check_err(
        "zero_mass",
        &GOOD_URDF.replace("mass value=\"2\"", "mass value=\"0\""),
        &good_toml(),
        &["model.urdf", "line 2", "'mass'", "must be > 0"],
    );
    check_err(
        "neg_mass",
        &GOOD_URDF.replace("mass value=\"2\"", "mass value=\"-1\""),
        &good_toml(),
        &["must be > 0"],
    );
    check_err(
        "not_pd",
        &GOOD_URDF.replace("ixx=\"0.1\"", "ixx=\"0\""),
        &good_toml(),
        &["not positive definite"],
    );
    check_err(
        "triangle",
        &GOOD_URDF.replace("izz=\"0.1\"", "izz=\"0.3\""),
        &good_toml(),
        &["triangle inequality"],
    );
}

#[test]
fn two_parents_and_cycles() {
    let two = GOOD_URDF.replace(
        "</robot>",
        r#"<link name="b"/><joint name="j2" type="fixed"><parent link="b"/><child link="mass"/></joint></robot>"#,
    );
    check_err(
        "two_parents",
        &two,
        &good_toml(),
        &["two parents", "'mass'"],
    );
    let cyc = GOOD_URDF.replace(
        "</robot>",
        r#"<joint name="j2" type="fixed"><parent link="mass"/><child link="world"/></joint></robot>"#,
    );
    check_err("cycle", &cyc, &good_toml(), &["cycle"]);
}

#[test]
fn bad_step() {
    check_err(
        "dt_zero",
        GOOD_URDF,
        &good_toml().replace("dt = 0.0001", "dt = 0.0"),
        &["[scenario] dt", "must be > 0"],
    );
    check_err(
        "dt_neg",
        GOOD_URDF,
        &good_toml().replace("dt = 0.0001", "dt = -1e-3"),
        &["[scenario] dt"],
    );
    // Too large for a stiff spring: 1e9 N/m on 2 kg → 3.6 kHz, limit ≈ 9e-5 s.
    let t = good_toml()
        .replace("stiffness = 1000.0", "stiffness = 1.0e9")
        .replace("preload = 19.62", "preload = 0.0");
    let p = write_model("dt_large", GOOD_URDF, &t);
    let (code, text) = emvib(&[
        "run",
        p.to_str().unwrap(),
        "--out",
        p.with_extension("rrd").to_str().unwrap(),
    ]);
    println!("{text}");
    assert_eq!(code, 2);
    assert!(
        text.contains("too large") && text.contains("unstable above dt = 8.944e-5"),
        "{text}"
    );
}

#[test]
fn unknown_override_path_lists_nearest() {
    let p = write_model("set", GOOD_URDF, &good_toml());
    let (code, text) = emvib(&[
        "check",
        p.to_str().unwrap(),
        "--set",
        "elements.sprng.stiffness=5",
    ]);
    assert_eq!(code, 2);
    assert!(
        text.contains("no key 'elements.sprng'") && text.contains("elements.spring"),
        "{text}"
    );
    let (code, text) = emvib(&[
        "check",
        p.to_str().unwrap(),
        "--set",
        "elements.spring.stifness=5",
    ]);
    assert_eq!(code, 2);
    assert!(
        text.contains("stifness") && text.contains("stiffness"),
        "{text}"
    );
}

#[test]
fn usage_errors_exit_2() {
    let (code, _) = emvib(&["run"]);
    assert_eq!(code, 2);
    let (code, _) = emvib(&["frobnicate"]);
    assert_eq!(code, 2);
    let (code, text) = emvib(&["check", "does/not/exist.toml"]);
    assert_eq!(code, 2);
    assert!(text.contains("does/not/exist.toml"));
}

/// A mass on a vertical slide tied sideways to the world by an absurdly stiff
/// spring at its free length: at the start the spring adds no vertical
/// stiffness (the step check passes), but as the mass moves the spring's
/// vertical stiffness k·(z/L)² grows until explicit integration blows up. The
/// run stops with exit 1, names the time and the body, and leaves a valid
/// recording of everything before.
#[test]
fn non_finite_state_stops_the_run_and_keeps_the_recording() {
    let urdf = GOOD_URDF.to_string();
    let t = r#"[model]
name = "blowup"
urdf = "model.urdf"
root = "fixed"
gravity = [0.0, 0.0, 0.0]
[elements.side]
type = "spring_damper"
link1 = "world"
point1 = [1.0, 0.0, 0.0]
link2 = "mass"
point2 = [0.0, 0.0, 0.0]
stiffness = 1.0e16
damping = 0.0
free_length = 1.0
[sensors.z]
type = "joint_position"
joint = "slide"
[scenario]
duration = 2.0
dt = 1.0e-4
output_rate_hz = 1000.0
display_rate_hz = 20.0
equilibrium = false
seed = 1
[scenario.initial]
joint_velocities = { slide = 10.0 }
"#;
    let p = write_model("blowup", &urdf, t);
    let rrd = p.with_extension("rrd");
    let (code, text) = emvib(&["run", p.to_str().unwrap(), "--out", rrd.to_str().unwrap()]);
    println!("{text}");
    assert_eq!(code, 1, "{text}");
    assert!(
        text.contains("non-finite state of body 'mass'")
            && text.contains("simulation failed at t = "),
        "{text}"
    );
    // The recording is readable.
    let f = std::io::BufReader::new(std::fs::File::open(&rrd).unwrap());
    let mut n = 0;
    for m in rerun::external::re_log_encoding::DecoderApp::decode_eager(f).unwrap() {
        let _ = m.unwrap();
        n += 1;
    }
    assert!(n > 3);
    let _ = Path::new(".");
}

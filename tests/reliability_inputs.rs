//! No unchecked value reaches the solver: non-finite and out-of-range
//! numbers, bands above the Nyquist rate, oversized sweeps and runs are
//! refused with exit 2 and a message naming the file or flag and the key; a
//! run that blows up after the start stops with exit 1 naming time, body and
//! element; `check` refuses what `run` refuses; the watchdog never trips on
//! a shipped model.

mod common;
use common::*;
use std::sync::Arc;

fn expect(args: &[&str], code: i32, needles: &[&str]) -> String {
    let (c, text) = emvib(args);
    println!("{args:?}: exit {c}: {text}");
    assert_eq!(c, code, "{args:?}: {text}");
    for n in needles {
        assert!(text.contains(n), "'{n}' not in: {text}");
    }
    text
}

#[test]
fn non_finite_and_oversized_values_are_refused() {
    let qc = repo("models/quarter_car.toml");
    let q = qc.to_str().unwrap();
    let tir = repo("models/tyres/passenger_205_60R15.tir");
    let t = tir.to_str().unwrap();
    let d = tmpdir("inputs");
    let out = d.join("x.rrd");
    let o = out.to_str().unwrap();
    expect(
        &["run", q, "--duration", "nan", "--out", o],
        2,
        &["--duration", "NaN"],
    );
    expect(
        &["run", q, "--duration", "1e18", "--out", o],
        2,
        &["--allow-large", "steps"],
    );
    expect(&["run", q, "--dt", "-1", "--out", o], 2, &["--dt"]);
    expect(
        &[
            "run",
            q,
            "--set",
            "scenario.excitation.signal.amplitude=nan",
            "--out",
            o,
        ],
        2,
        &["scenario.excitation.signal.amplitude"],
    );
    for f in ["inf", "1e12"] {
        let set = format!(
            "scenario.excitation.signal={{ type = \"random\", rms = 0.001, f_low_hz = 0.5, f_high_hz = {f} }}"
        );
        expect(&["run", q, "--set", &set, "--out", o], 2, &["f_high_hz"]);
    }
    expect(
        &[
            "frf",
            q,
            "--input",
            "road",
            "--output",
            "body_acc.z",
            "--points",
            "100000000",
        ],
        2,
        &["--points", "--allow-large"],
    );
    expect(
        &[
            "tyre",
            t,
            "--fz",
            "4000",
            "--slip",
            "-0.1..0.1",
            "--points",
            "100000000",
        ],
        2,
        &["--points", "--allow-large"],
    );
    expect(
        &["tyre", t, "--fz", "1e300", "--slip", "-0.1..0.1"],
        2,
        &["--fz", "1e300"],
    );
    expect(
        &[
            "frf",
            q,
            "--input",
            "road",
            "--output",
            "body_acc.z",
            "--fmax",
            "inf",
        ],
        2,
        &["--fmax"],
    );
    assert!(!out.exists());
}

#[test]
fn set_errors_name_the_key() {
    let q = repo("models/quarter_car.toml");
    let q = q.to_str().unwrap();
    expect(
        &["check", q, "--set", "elements.tyre.stiffness=abc"],
        2,
        &["elements.tyre.stiffness", "abc"],
    );
    expect(
        &["check", q, "--set", "elements.tyre.stiffness=[1,2]"],
        2,
        &["elements.tyre.stiffness"],
    );
    expect(
        &["check", q, "--set", "elements.tyre.stiffness=nan"],
        2,
        &["elements.tyre.stiffness", "finite"],
    );
    // A table the model lacks: [switches] is created (its keys are checked
    // against the model's elements); a fixed section says how to add it.
    expect(&["check", q, "--set", "switches.road=false"], 0, &[]);
    expect(
        &["check", q, "--set", "switches.nothing=false"],
        2,
        &["switches.nothing"],
    );
    expect(
        &["check", q, "--set", "railway.x=1"],
        2,
        &["[railway]", "add"],
    );
}

#[test]
fn a_run_that_blows_up_stops_with_exit_1_naming_body_and_element() {
    let q = repo("models/quarter_car.toml");
    let d = tmpdir("blowup");
    let rrd = d.join("b.rrd");
    let csv = d.join("b.csv");
    let text = expect(
        &[
            "run",
            q.to_str().unwrap(),
            "--no-equilibrium",
            "--duration",
            "0.5",
            "--quiet",
            "--set",
            "elements.tyre.stiffness=1e15",
            "--set",
            "elements.tyre.radius=0.29",
            "--out",
            rrd.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
        ],
        1,
        &["blew up", "body '", "element '", "t = "],
    );
    assert!(!text.contains("806"));
    // The recording is still valid and holds the failure.
    let f = std::io::BufReader::new(std::fs::File::open(&rrd).unwrap());
    let n = rerun::external::re_log_encoding::DecoderApp::decode_eager(f)
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap()
        .len();
    assert!(n > 0);
    assert!(std::fs::read_to_string(&csv).unwrap().lines().count() > 10);
    // A road amplitude of 1e6 m does not "succeed" either.
    expect(
        &[
            "run",
            q.to_str().unwrap(),
            "--duration",
            "0.5",
            "--quiet",
            "--set",
            "scenario.excitation.signal.amplitude=1e6",
            "--out",
            rrd.to_str().unwrap(),
        ],
        1,
        &["blew up"],
    );
}

#[test]
fn equilibrium_failure_names_the_element_and_the_way_out() {
    let q = repo("models/quarter_car.toml");
    let (c, text) = emvib(&[
        "modal",
        q.to_str().unwrap(),
        "--set",
        "elements.tyre.stiffness=1e11",
    ]);
    println!("exit {c}: {text}");
    assert_eq!(c, 1, "{text}");
    assert!(
        text.contains("--no-equilibrium") && text.contains("element '"),
        "{text}"
    );
}

#[test]
fn check_refuses_what_run_refuses() {
    let bad_origin = r#"<robot name="m"><link name="world"/>
<link name="mass"><inertial><origin xyz="0 0 0"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
<joint name="slide" type="prismatic"><parent link="world"/><child link="mass"/><origin xyz="1e308 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;
    // A massless leaf on a moving joint: nothing gives its coordinate inertia.
    let massless = r#"<robot name="m"><link name="world"/>
<link name="mass"><inertial><origin xyz="0 0 0"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
<link name="arm"/>
<joint name="slide" type="prismatic"><parent link="world"/><child link="mass"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="hinge" type="revolute"><parent link="mass"/><child link="arm"/><origin xyz="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;
    let toml = format!(
        "[model]\nname = \"m\"\nurdf = \"model.urdf\"\nroot = \"fixed\"\ngravity = [0.0, 0.0, -9.81]\n[elements.spring]\ntype = \"joint_spring\"\njoint = \"slide\"\nstiffness = 1000.0\ndamping = 1.0\npreload = 19.62\n[sensors.z]\ntype = \"joint_position\"\njoint = \"slide\"\n{}",
        scenario(0.01, 1e-4, 1000.0, false)
    );
    for (tag, urdf) in [("origin", bad_origin), ("massless", massless)] {
        let p = write_model(tag, urdf, &toml);
        let out = p.with_file_name("o.rrd");
        let (rc, rt) = emvib(&[
            "run",
            p.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        let (cc, ct) = emvib(&["check", p.to_str().unwrap()]);
        println!("{tag}: run exit {rc}: {rt}\ncheck exit {cc}: {ct}");
        assert_ne!(rc, 0, "{tag}: run accepted it");
        assert_eq!(cc, rc, "{tag}: check and run disagree");
    }
}

#[test]
fn huge_lines_are_not_repeated_in_errors() {
    let d = tmpdir("huge");
    let big: String = (0..200_000).map(|i| format!("{i}.0, ")).collect();
    let text = std::fs::read_to_string(repo("models/quarter_car.toml"))
        .unwrap()
        .replace("../urdf/", &format!("{}/urdf/", repo("").display()))
        .replace(
            "gravity = [0.0, 0.0, -9.81]",
            &format!("gravity = [{big} x]"),
        );
    let p = d.join("huge.toml");
    std::fs::write(&p, text).unwrap();
    let (c, msg) = emvib(&["check", p.to_str().unwrap()]);
    println!("exit {c}, message of {} bytes", msg.len());
    assert_eq!(c, 2);
    assert!(msg.len() < 4000, "{} bytes", msg.len());
    assert!(msg.contains("huge.toml"));
}

#[test]
fn the_watchdog_never_trips_on_a_shipped_model() {
    let mut tried = 0;
    for p in shipped_models() {
        let m = emvib::model::load(&p, &[]).unwrap();
        let dt = m.desc.scenario.dt;
        let m = emvib::model::load(&p, &[format!("scenario.duration={}", 256.0 * dt)]).unwrap();
        let s = emvib::sim::run(Arc::new(m), &emvib::sim::RunOptions::default(), None)
            .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(s.failure.is_none(), "{}: {:?}", p.display(), s.failure);
        assert_eq!(s.steps, 256, "{}", p.display());
        tried += 1;
    }
    println!("{tried} shipped models ran 256 steps with the watchdog on");
    assert!(tried >= 10);
}

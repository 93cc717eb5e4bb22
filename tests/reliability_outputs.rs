//! No output destroys an input or another output; a second run on the same
//! path is refused while the first writes; SIGTERM, SIGHUP and SIGINT end a
//! run with exit 130 and valid files (complete CSV rows, a decodable `.rrd`
//! with its footer); a write error (a size-limited file standing in for a
//! full disk) ends the run with exit 1 within seconds and keeps the complete
//! rows written before it.

mod common;
use common::*;
use rerun::external::re_log_encoding::DecoderApp;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_emvib"))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A copy of the quarter car (description, URDF) in a fresh folder.
fn quarter_car(tag: &str) -> (PathBuf, PathBuf) {
    let d = tmpdir(tag);
    let urdf = d.join("quarter_car.urdf");
    std::fs::copy(repo("urdf/quarter_car.urdf"), &urdf).unwrap();
    let text = std::fs::read_to_string(repo("models/quarter_car.toml"))
        .unwrap()
        .replace("../urdf/quarter_car.urdf", "quarter_car.urdf");
    let m = d.join("qc.toml");
    std::fs::write(&m, text).unwrap();
    (m, urdf)
}

fn assert_refused(args: &[&str], needles: &[&str], untouched: &[&Path]) {
    let before: Vec<Vec<u8>> = untouched
        .iter()
        .map(|p| std::fs::read(p).unwrap())
        .collect();
    let (code, text) = emvib(args);
    println!("{args:?}: exit {code}: {text}");
    assert_eq!(code, 2, "{args:?}: {text}");
    for n in needles {
        assert!(text.contains(n), "'{n}' not in: {text}");
    }
    for (p, b) in untouched.iter().zip(before) {
        assert_eq!(std::fs::read(p).unwrap(), b, "{} changed", p.display());
    }
}

#[test]
fn outputs_never_overwrite_inputs_or_each_other() {
    let (m, urdf) = quarter_car("out_in");
    let d = m.parent().unwrap().to_path_buf();
    let base = d.join("base.toml");
    std::fs::copy(&m, &base).unwrap();
    let ext = d.join("ext.toml");
    std::fs::write(
        &ext,
        "extends = \"base.toml\"\n[scenario]\nduration = 0.01\n",
    )
    .unwrap();
    let tir = d.join("t.tir");
    std::fs::copy(repo("models/tyres/passenger_205_60R15.tir"), &tir).unwrap();
    let all: [&Path; 5] = [&m, &urdf, &base, &ext, &tir];
    let short = ["--duration", "0.01", "--quiet"];
    let run = |extra: &[&str]| {
        let mut v = vec!["run", s(&m)];
        v.extend_from_slice(&short);
        v.extend_from_slice(extra);
        v.iter().map(|x| x.to_string()).collect::<Vec<String>>()
    };
    let a = run(&["--out", s(&m)]);
    assert_refused(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        &["qc.toml", "input file"],
        &all,
    );
    let a = run(&["--csv", s(&urdf)]);
    assert_refused(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        &["quarter_car.urdf"],
        &all,
    );
    // Through a folder that does not exist yet and back.
    let via = d.join("nothere/../qc.toml");
    let a = run(&["--csv", s(&via)]);
    assert_refused(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        &["qc.toml"],
        &all,
    );
    let same = d.join("o.out");
    let a = run(&["--out", s(&same), "--csv", s(&same)]);
    assert_refused(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        &["--out", "--csv"],
        &all,
    );
    assert!(!same.exists());
    assert_refused(
        &["run", s(&ext), "--quiet", "--out", s(&base)],
        &["base.toml"],
        &all,
    );
    assert_refused(
        &["linearize", s(&ext), "--out", s(&base)],
        &["base.toml"],
        &all,
    );
    assert_refused(
        &[
            "frf",
            s(&m),
            "--input",
            "road",
            "--output",
            "body_acc.z",
            "--csv",
            s(&urdf),
        ],
        &["quarter_car.urdf"],
        &all,
    );
    assert_refused(
        &[
            "tyre",
            s(&tir),
            "--fz",
            "4000",
            "--slip",
            "-0.1..0.1",
            "--csv",
            s(&tir),
        ],
        &["t.tir"],
        &all,
    );
    assert_refused(
        &[
            "tyre",
            s(&tir),
            "--fz",
            "4000",
            "--slip",
            "-0.1..0.1",
            "--plot",
            s(&d.join("x.jpg")),
        ],
        &[".png or .svg"],
        &all,
    );
    assert!(!d.join("x.jpg").exists());
}

#[test]
fn model_name_cannot_leave_the_recordings_folder() {
    let (m, _) = quarter_car("name");
    let t = std::fs::read_to_string(&m)
        .unwrap()
        .replace("name = \"quarter_car\"", "name = \"../../escape\"");
    std::fs::write(&m, t).unwrap();
    let (code, text) = emvib(&["check", s(&m)]);
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("[model] name") && text.contains("qc.toml"),
        "{text}"
    );
}

/// Waits for `p` to appear (the run has started writing), at most 60 s.
fn wait_for(p: &Path, child: &mut Child) {
    let t0 = Instant::now();
    while !p.exists() {
        if let Ok(Some(st)) = child.try_wait() {
            panic!("run ended early with {st}");
        }
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "{} never appeared",
            p.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Waits for the child to end, at most `limit`; kills it and fails otherwise.
fn wait_exit(child: &mut Child, limit: Duration) -> (i32, String) {
    let t0 = Instant::now();
    loop {
        if let Some(st) = child.try_wait().unwrap() {
            let mut err = String::new();
            use std::io::Read;
            if let Some(mut e) = child.stderr.take() {
                let _ = e.read_to_string(&mut err);
            }
            return (st.code().unwrap_or(-1), err);
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            panic!("the run did not end within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn signal(child: &Child, sig: i32) {
    // SAFETY: sending a signal to our own child process.
    unsafe {
        libc::kill(child.id() as i32, sig);
    }
}

/// Every data row has the header's number of fields and parses.
fn csv_rows(p: &Path) -> usize {
    let text = std::fs::read_to_string(p).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let n = lines.next().unwrap().split(',').count();
    let mut rows = 0;
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f.len(), n, "incomplete row '{l}'");
        for x in f {
            x.parse::<f64>()
                .unwrap_or_else(|_| panic!("bad field '{x}' in '{l}'"));
        }
        rows += 1;
    }
    assert!(text.ends_with('\n'));
    rows
}

/// Decodes the whole `.rrd`; the number of data messages.
fn rrd_messages(p: &Path) -> usize {
    let f = std::io::BufReader::new(std::fs::File::open(p).unwrap());
    let mut n = 0;
    for m in DecoderApp::decode_eager(f).unwrap() {
        let _ = m.unwrap();
        n += 1;
    }
    n
}

#[test]
fn signals_end_a_run_with_valid_files_and_exit_130() {
    let (m, _) = quarter_car("sig");
    let d = m.parent().unwrap().to_path_buf();
    for (sig, name) in [
        (libc::SIGTERM, "SIGTERM"),
        (libc::SIGHUP, "SIGHUP"),
        (libc::SIGINT, "SIGINT"),
    ] {
        let csv = d.join(format!("{name}.csv"));
        let rrd = d.join(format!("{name}.rrd"));
        let mut child = bin()
            .args([
                "run",
                s(&m),
                "--duration",
                "1000",
                "--quiet",
                "--out",
                s(&rrd),
                "--csv",
                s(&csv),
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        wait_for(
            &PathBuf::from(format!("{}.partial", csv.display())),
            &mut child,
        );
        std::thread::sleep(Duration::from_millis(300));
        signal(&child, sig);
        let (code, err) = wait_exit(&mut child, Duration::from_secs(30));
        println!("{name}: exit {code}: {err}");
        assert_eq!(code, 130, "{name}: {err}");
        assert!(err.contains("interrupted") && err.contains(name), "{err}");
        let rows = csv_rows(&csv);
        let msgs = rrd_messages(&rrd);
        println!("{name}: {rows} CSV rows, {msgs} rrd messages");
        assert!(rows > 0 && msgs > 0);
        assert!(!PathBuf::from(format!("{}.partial", csv.display())).exists());
    }
}

#[test]
fn a_second_run_on_the_same_path_is_refused_at_once() {
    let (m, _) = quarter_car("lock");
    let d = m.parent().unwrap().to_path_buf();
    let csv = d.join("same.csv");
    let rrd = d.join("same.rrd");
    let mut first = bin()
        .args([
            "run",
            s(&m),
            "--duration",
            "1000",
            "--quiet",
            "--out",
            s(&rrd),
            "--csv",
            s(&csv),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(
        &PathBuf::from(format!("{}.partial", csv.display())),
        &mut first,
    );
    let t0 = Instant::now();
    let (code, text) = emvib(&[
        "run",
        s(&m),
        "--duration",
        "0.05",
        "--quiet",
        "--out",
        s(&rrd),
        "--csv",
        s(&csv),
    ]);
    println!("second run: exit {code} after {:?}: {text}", t0.elapsed());
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("another emvib run"), "{text}");
    signal(&first, libc::SIGTERM);
    let (code, err) = wait_exit(&mut first, Duration::from_secs(30));
    assert_eq!(code, 130, "{err}");
    // The first run's files are whole: one header, rows of one run.
    let rows = csv_rows(&csv);
    assert!(rows > 0);
    assert!(rrd_messages(&rrd) > 0);
}

#[test]
fn a_full_disk_ends_the_run_with_exit_1_and_complete_rows() {
    // RLIMIT_FSIZE stands in for a full disk: writes past 256 kB fail with
    // EFBIG (SIGXFSZ ignored, as the shell's trap passes on to emvib).
    let (m, _) = quarter_car("full");
    let d = m.parent().unwrap().to_path_buf();
    for (what, args) in [
        (
            "csv",
            vec![
                "--csv".to_string(),
                s(&d.join("full.csv")).to_string(),
                "--out".into(),
                s(&d.join("small.rrd")).into(),
            ],
        ),
        (
            "rrd",
            vec!["--out".to_string(), s(&d.join("full.rrd")).to_string()],
        ),
    ] {
        let cmd = format!(
            "trap '' XFSZ; ulimit -f 512; exec '{}' run '{}' --duration 1000 --quiet {}",
            env!("CARGO_BIN_EXE_emvib"),
            s(&m),
            args.iter()
                .map(|a| format!("'{a}'"))
                .collect::<Vec<_>>()
                .join(" ")
        );
        let t0 = Instant::now();
        let mut child = Command::new("bash")
            .args(["-c", &cmd])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let (code, err) = wait_exit(&mut child, Duration::from_secs(120));
        println!("{what}: exit {code} after {:?}: {err}", t0.elapsed());
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("write failed"), "{err}");
        if what == "csv" {
            let rows = csv_rows(&d.join("full.csv"));
            println!("{rows} complete rows kept");
            assert!(rows > 100);
        } else {
            let n = rrd_messages(&d.join("full.rrd"));
            println!("{n} complete messages kept");
            assert!(n > 0);
        }
    }
}

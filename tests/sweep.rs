//! A sweep's table does not depend on how its cases were run: the local
//! parallel run and the Slurm array script executed task by task (task id
//! set as Slurm sets it) then `--collect` give byte-identical CSV and Arrow
//! tables; finished cases are skipped on a re-run; a failing case is
//! recorded with its error; bad sweep files fail before anything runs.

mod common;
use common::*;
use emvib::error::Error;
use std::path::{Path, PathBuf};
use std::process::Command;

const TINY: &str = "models/sweeps/quarter_car_tiny.toml";

fn emvib() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_emvib"));
    c.current_dir(repo(""));
    c
}

fn ok(mut c: Command) -> String {
    let o = c.output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(
        o.status.success(),
        "{c:?} failed: {}\n{out}\n{}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

fn tables(dir: &Path) -> (Vec<u8>, Vec<u8>) {
    (
        std::fs::read(dir.join("quarter_car_tiny.csv")).unwrap(),
        std::fs::read(dir.join("quarter_car_tiny.arrow")).unwrap(),
    )
}

#[test]
fn parallel_run_equals_array_tasks_run_one_by_one() {
    let d = tmpdir("sweep_eq");
    let local = d.join("local");
    let tasks = d.join("tasks");
    let mut c = emvib();
    c.args(["sweep", TINY, "--jobs", "2", "--quiet", "--out"])
        .arg(&local);
    ok(c);
    // The job-array script, run as Slurm runs each task.
    let mut c = emvib();
    c.args(["sweep", TINY, "--slurm", "--out"]).arg(&tasks);
    let s = ok(c);
    assert!(s.contains("4 array tasks"), "{s}");
    let script = tasks.join("quarter_car_tiny.sbatch");
    let text = std::fs::read_to_string(&script).unwrap();
    assert!(text.contains("#SBATCH --array=0-3"), "{text}");
    assert!(text.contains("--case \"$SLURM_ARRAY_TASK_ID\""), "{text}");
    for k in 0..4 {
        let mut c = Command::new("bash");
        c.arg(&script)
            .env("SLURM_ARRAY_TASK_ID", k.to_string())
            .current_dir(repo(""));
        ok(c);
    }
    let mut c = emvib();
    c.args(["sweep", TINY, "--collect", "--out"]).arg(&tasks);
    ok(c);
    let (a_csv, a_arrow) = tables(&local);
    let (b_csv, b_arrow) = tables(&tasks);
    let text = String::from_utf8_lossy(&a_csv);
    println!("{text}");
    assert_eq!(text.lines().filter(|l| !l.starts_with('#')).count(), 5);
    assert!(text.contains("k_suspension [N/m]") && text.contains("body_acc.z.rms [m/s²]"));
    assert!(!text.contains(",failed,"), "{text}");
    assert!(a_csv == b_csv, "CSV tables differ");
    assert!(a_arrow == b_arrow, "Arrow tables differ");
    // A re-run skips every finished case and rewrites the same table.
    let mut c = emvib();
    c.args(["sweep", TINY, "--out"]).arg(&local);
    let s = ok(c);
    assert!(s.contains("0 run") && s.contains("4 already done"), "{s}");
    assert!(tables(&local).0 == b_csv);
    // The Arrow file reads back with the same row count and units.
    let f = std::fs::File::open(local.join("quarter_car_tiny.arrow")).unwrap();
    let r = rerun::external::arrow::ipc::reader::FileReader::try_new(f, None).unwrap();
    let schema = r.schema();
    let k = schema.field_with_name("k_suspension").unwrap();
    assert_eq!(k.metadata().get("unit").map(String::as_str), Some("N/m"));
    let rows: usize = r.map(|b| b.unwrap().num_rows()).sum();
    assert_eq!(rows, 4);
}

fn write_sweep(tag: &str, body: &str) -> PathBuf {
    let d = tmpdir(tag);
    let p = d.join("s.toml");
    let base = repo("models/quarter_car.toml");
    std::fs::write(&p, body.replace("BASE", &base.display().to_string())).unwrap();
    p
}

fn input_err(body: &str) -> String {
    let p = write_sweep("sweep_bad", body);
    match emvib::sweep::plan(&p, None) {
        Err(e @ Error::Input { .. }) => e.to_string(),
        other => panic!("expected an input error, got {other:?}"),
    }
}

const EVAL: &str = "[modal]\nmodes = [{ name = \"b\", contains = \"body\" }]\n";

#[test]
fn bad_sweep_files_fail_before_running() {
    let head = "[sweep]\nname = \"s\"\nbase = \"BASE\"\n";
    let par = "[[parameter]]\nname = \"k\"\npaths = [\"elements.suspension.stiffness\"]\n";
    // Unknown key.
    let m = input_err(&format!("{head}colour = 1\n{par}values = [1.0]\n{EVAL}"));
    assert!(m.contains("unknown field `colour`"), "{m}");
    // Missing base.
    let m = input_err(&format!(
        "[sweep]\nname = \"s\"\nbase = \"nowhere.toml\"\n{par}values = [1.0]\n{EVAL}"
    ));
    assert!(m.contains("no such file"), "{m}");
    // Empty range and empty list.
    let m = input_err(&format!(
        "{head}{par}range = {{ from = 1.0, to = 2.0, steps = 0 }}\n{EVAL}"
    ));
    assert!(m.contains("empty range"), "{m}");
    let m = input_err(&format!("{head}{par}values = []\n{EVAL}"));
    assert!(m.contains("no values"), "{m}");
    // Case count above the stated limit.
    let m = input_err(&format!(
        "{head}max_cases = 3\n{par}range = {{ from = 1e4, to = 2e4, steps = 4 }}\n{EVAL}"
    ));
    assert!(m.contains("4 cases exceed max_cases = 3"), "{m}");
    // A wrong override path names the nearest valid keys.
    let m = input_err(&format!(
        "{head}[[parameter]]\nname = \"k\"\npaths = [\"elements.suspenson.stiffness\"]\nvalues = [1.0]\n{EVAL}"
    ));
    assert!(m.contains("elements.suspension"), "{m}");
    // An unknown channel.
    let m = input_err(&format!(
        "{head}{par}values = [16e3]\n[run]\nduration = 0.1\nchannels = [\"body_ac.z\"]\n"
    ));
    assert!(m.contains("body_acc.z"), "{m}");
    // Exit code 2 from the command line, nothing written.
    let p = write_sweep("sweep_bad_cli", &format!("{head}{par}values = []\n{EVAL}"));
    let out = p.parent().unwrap().join("out");
    let o = emvib()
        .args(["sweep"])
        .arg(&p)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.exists());
}

#[test]
fn a_failing_case_is_recorded_and_the_others_run() {
    let p = write_sweep(
        "sweep_fail",
        "[sweep]\nname = \"f\"\nbase = \"BASE\"\n\
         [[case]]\nname = \"fine\"\nset = { \"elements.suspension.stiffness\" = 16e3 }\n\
         [[case]]\nname = \"stiff_tyre\"\nset = { \"elements.suspension.stiffness\" = 16e3, \"elements.tyre.stiffness\" = 1e12 }\n\
         [run]\nduration = 0.1\nchannels = [\"body_acc\"]\nmetrics = [\"rms\"]\n",
    );
    let out = p.parent().unwrap().join("out");
    let plan = emvib::sweep::plan(&p, Some(&out)).unwrap();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let r = emvib::sweep::run_cases(&plan, &[0, 1], 2, false, false, stop).unwrap();
    assert_eq!(r.ran, 2);
    assert_eq!(r.failed.len(), 1, "{:?}", r.failed);
    assert_eq!(r.failed[0].0, "stiff_tyre");
    // A 1e12 N/m tyre: no static equilibrium (or a step above the stability limit).
    let msg = &r.failed[0].1;
    assert!(
        msg.contains("equilibrium not found") || msg.contains("too large"),
        "{msg}"
    );
    let res = emvib::sweep::table::gather(&plan);
    let (csv, _) = emvib::sweep::table::write(&plan, &res).unwrap();
    let text = std::fs::read_to_string(csv).unwrap();
    println!("{text}");
    let rows: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert!(rows[1].starts_with("0,fine,ok,,16000,"), "{}", rows[1]);
    assert!(rows[2].starts_with("1,stiff_tyre,failed,"), "{}", rows[2]);
}

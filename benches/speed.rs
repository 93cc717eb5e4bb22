//! Step cost of the shipped vehicles (`cargo bench --bench speed [-- quick]`).
//!
//! For each run of the speed table: µs per step and real-time factor (RTF =
//! simulated / wall time) of the bare step loop (no sensors, no recording)
//! and of `sim::run` with the default recording of `emvib run` (every sensor
//! decimated into a rerun `.rrd` file), on the calling thread (one core),
//! and the ratio of the recorded step cost to the reference numbers measured
//! before the speed work (µs/step of `emvib run`, 2-core VM). Durations are
//! shortened (scale-free numbers: µs/step, RTF); `quick` shortens them more.
//!
//! MuJoCo anchor: when `python3 -c 'import mujoco'` works, the two MJCF mirrors
//! in benches/mujoco/ are timed by benches/mujoco/bench_mj.py (`--serve`: one
//! Python process per mirror model) alternating with the matching emvib run's
//! bare loop, so that the two share the machine's state of the moment: each of
//! [`MIRROR_REPEATS`] repeats takes [`MIRROR_RUNS`] runs of each side, and its
//! ratio is the median emvib run over the median MuJoCo run. The median of the
//! per-repeat emvib/MuJoCo step-cost ratios is printed with their range;
//! without the package the MuJoCo lines are skipped.
//!
//! `SPEED_BENCH_ONLY=substring` runs only the runs whose label contains it.
//!
//! Each run is measured [`REPEATS`] times, bare and recorded alternating, and
//! the median of each is printed: a shared VM's speed drifts by tens of per
//! cent within seconds, and the median of alternating repeats keeps one slow
//! spell from deciding a figure (the `spread` column is the largest over the
//! smallest recorded µs/step of the repeats).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use std::time::Instant;

/// Measurements of each run (bare and recorded, alternating); the median is printed.
const REPEATS: usize = 3;

/// Repeats of a MuJoCo mirror, each giving one emvib/MuJoCo ratio; the median of
/// the ratios is printed.
const MIRROR_REPEATS: usize = 5;

/// Runs behind each side of a mirror's ratio, emvib and MuJoCo alternating; each
/// side is the median of its runs.
const MIRROR_RUNS: usize = 3;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// One run of the table.
struct Spec {
    label: &'static str,
    file: &'static str,
    sets: &'static [&'static str],
    /// Simulated seconds timed (full, quick).
    duration: (f64, f64),
    /// µs/step of `emvib run` before the speed work (None: no reference).
    reference_us: Option<f64>,
    /// MJCF mirror of this run in benches/mujoco/ (MuJoCo anchor).
    mujoco_xml: &'static [&'static str],
}

const RUNS: &[Spec] = &[
    Spec {
        label: "coupled EV launch, dt 25 µs",
        file: "models/four_hub_ev_stiff_bearing.toml",
        sets: &[],
        duration: (1.0, 0.25),
        reference_us: Some(68.0),
        mujoco_xml: &[],
    },
    Spec {
        label: "coupled EV, UMF on",
        file: "models/four_hub_ev_stiff_bearing.toml",
        sets: &[],
        duration: (0.5, 0.1),
        reference_us: Some(83.0),
        mujoco_xml: &[],
    },
    Spec {
        label: "coupled EV, UMF off",
        file: "models/four_hub_ev_stiff_bearing.toml",
        sets: &["drive.umf=false"],
        duration: (0.5, 0.1),
        reference_us: Some(45.0),
        mujoco_xml: &[],
    },
    Spec {
        label: "EV ideal launch, dt 500 µs",
        file: "models/four_hub_ev_ideal.toml",
        sets: &[],
        duration: (12.0, 3.0),
        reference_us: Some(44.0),
        mujoco_xml: &[],
    },
    Spec {
        label: "six-by-six C30 road, dt 200 µs",
        file: "models/six_by_six_road_c30.toml",
        sets: &["scenario.dt=2e-4"],
        duration: (2.0, 0.5),
        reference_us: Some(83.0),
        mujoco_xml: &[],
    },
    Spec {
        label: "metro car, dt 100 µs",
        file: "models/metro_car.toml",
        sets: &[],
        duration: (1.0, 0.25),
        reference_us: Some(142.0),
        mujoco_xml: &[],
    },
    Spec {
        label: "EV mirror (MuJoCo anchor)",
        file: "benches/mujoco/four_hub_ev_ideal_mirror.toml",
        sets: &[],
        duration: (10.0, 2.0),
        reference_us: None,
        mujoco_xml: &["benches/mujoco/four_hub_ev_ideal.xml"],
    },
    Spec {
        label: "six-by-six mirror (MuJoCo anchor)",
        file: "benches/mujoco/six_by_six_mirror.toml",
        sets: &[],
        duration: (4.0, 1.0),
        reference_us: None,
        mujoco_xml: &[
            "benches/mujoco/six_by_six_mirror.xml",
            "benches/mujoco/six_by_six_min.xml",
        ],
    },
];

/// CPU time of the calling thread [s] (None where /proc is not available).
fn thread_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn load(spec: &Spec, duration: f64) -> Arc<emvib::model::Model> {
    let mut sets: Vec<String> = spec.sets.iter().map(|s| s.to_string()).collect();
    sets.push(format!("scenario.duration={duration}"));
    Arc::new(emvib::model::load(&root().join(spec.file), &sets).expect("model loads"))
}

/// Bare step loop: (µs/step by wall time, by thread CPU time).
fn bare(spec: &Spec, duration: f64) -> (f64, f64) {
    let model = load(spec, duration);
    let sc = model.desc.scenario.clone();
    let (mut w, _, _) = emvib::sim::prepare(model, sc.equilibrium).expect("prepare");
    let n = (duration / sc.dt).round() as usize;
    let c0 = thread_cpu_s();
    let t0 = Instant::now();
    for _ in 0..n {
        w.step().expect("step");
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = thread_cpu_s().zip(c0).map(|(a, b)| a - b).unwrap_or(wall);
    (1e6 * wall / n as f64, 1e6 * cpu / n as f64)
}

/// `sim::run` with the default recording: µs/step by wall time of the step
/// loop (recording included, set-up and the final flush not).
fn recorded(spec: &Spec, duration: f64, dir: &Path) -> f64 {
    let model = load(spec, duration);
    let opts = emvib::sim::RunOptions {
        rrd: Some(dir.join("speed.rrd")),
        quiet: true,
        ..Default::default()
    };
    let s = emvib::sim::run(model, &opts, None).expect("run");
    assert!(s.failure.is_none(), "{}: {:?}", spec.label, s.failure);
    1e6 * s.wall_s / s.steps as f64
}

/// MuJoCo's `mj_step` on one mirror, timed by benches/mujoco/bench_mj.py in
/// `--serve` mode: the model is loaded once, and each [`Self::time`] is one run
/// of `nsteps` steps, so the runs alternate with emvib's within a fraction of a
/// second (no Python start between them).
struct Mujoco {
    child: std::process::Child,
    out: std::io::BufReader<std::process::ChildStdout>,
    version: String,
}

impl Mujoco {
    /// Starts the script on `xml` (None if it does not start or load the model).
    fn start(xml: &str, nsteps: usize) -> Option<Self> {
        use std::io::BufRead;
        use std::process::Stdio;
        let mut child = Command::new("python3")
            .arg(root().join("benches/mujoco/bench_mj.py"))
            .arg(root().join(xml))
            .arg(nsteps.to_string())
            .arg("--serve")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .ok()?;
        let mut out = std::io::BufReader::new(child.stdout.take()?);
        let mut line = String::new();
        out.read_line(&mut line).ok()?;
        let v: serde_json::Value = serde_json::from_str(&line).ok()?;
        let version = v["version"].as_str()?.to_string();
        Some(Self {
            child,
            out,
            version,
        })
    }

    /// One timed run: µs per step (None if the script failed).
    fn time(&mut self) -> Option<f64> {
        use std::io::{BufRead, Write};
        let stdin = self.child.stdin.as_mut()?;
        stdin.write_all(b"run\n").ok()?;
        stdin.flush().ok()?;
        let mut line = String::new();
        self.out.read_line(&mut line).ok()?;
        let v: serde_json::Value = serde_json::from_str(&line).ok()?;
        v["us_per_step"].as_f64()
    }
}

impl Drop for Mujoco {
    fn drop(&mut self) {
        // End of input ends the script.
        drop(self.child.stdin.take());
        let _ = self.child.wait();
    }
}

fn mujoco_available() -> bool {
    Command::new("python3")
        .args(["-c", "import mujoco"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let only = std::env::var("SPEED_BENCH_ONLY").ok();
    let dir = std::env::temp_dir().join(format!("emvib_speed_bench_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    println!(
        "emvib speed bench ({}), one core; bare = step loop without sensors, recorded = sim::run with the default .rrd recording",
        if quick { "quick" } else { "full" }
    );
    println!(
        "{:<36} {:>7} {:>10} {:>10} {:>8} {:>11} {:>8} {:>10} {:>7}",
        "run",
        "sim s",
        "bare µs",
        "bare CPU",
        "bare RTF",
        "rec µs",
        "rec RTF",
        "rec/before",
        "spread"
    );
    let wants_mujoco = RUNS.iter().any(|spec| {
        !spec.mujoco_xml.is_empty()
            && only
                .as_ref()
                .is_none_or(|o| spec.label.contains(o.as_str()))
    });
    let mujoco_ok = wants_mujoco && mujoco_available();
    if wants_mujoco && !mujoco_ok {
        println!(
            "MuJoCo: python package `mujoco` not found; skipped (pip install mujoco to compare)"
        );
    }
    let mj_steps = if quick { 5000 } else { 20000 };
    // Per mirror: (xml, MuJoCo µs/step per repeat, emvib/MuJoCo per repeat, version).
    let mut anchors: Vec<(&str, Vec<f64>, Vec<f64>, String)> = Vec::new();
    for spec in RUNS {
        if let Some(o) = &only {
            if !spec.label.contains(o.as_str()) {
                continue;
            }
        }
        let duration = if quick {
            spec.duration.1
        } else {
            spec.duration.0
        };
        let (mut b_us, mut b_cpu, mut r_us) = (Vec::new(), Vec::new(), Vec::new());
        let first_anchor = anchors.len();
        if mujoco_ok {
            for &xml in spec.mujoco_xml {
                anchors.push((xml, Vec::new(), Vec::new(), String::new()));
            }
        }
        // One MuJoCo process per mirror model, kept for all repeats.
        let mut servers: Vec<Option<Mujoco>> = anchors[first_anchor..]
            .iter()
            .map(|a| Mujoco::start(a.0, mj_steps))
            .collect();
        let mirror = !servers.is_empty();
        let repeats = if mirror { MIRROR_REPEATS } else { REPEATS };
        for _ in 0..repeats {
            // A mirror's repeat: MIRROR_RUNS emvib bare runs, each followed by one
            // MuJoCo run per model; each side of a ratio is the median of its runs.
            let runs = if mirror { MIRROR_RUNS } else { 1 };
            let (mut us_runs, mut cpu_runs) = (Vec::new(), Vec::new());
            let mut mj_runs: Vec<Vec<f64>> = vec![Vec::new(); servers.len()];
            for _ in 0..runs {
                let (us, cpu_us) = bare(spec, duration);
                us_runs.push(us);
                cpu_runs.push(cpu_us);
                for (server, runs) in servers.iter_mut().zip(mj_runs.iter_mut()) {
                    if let Some(t) = server.as_mut().and_then(Mujoco::time) {
                        runs.push(t);
                    }
                }
            }
            let (us, cpu_us) = (median(&mut us_runs), median(&mut cpu_runs));
            b_us.push(us);
            b_cpu.push(cpu_us);
            for ((a, server), runs) in anchors[first_anchor..]
                .iter_mut()
                .zip(&servers)
                .zip(mj_runs.iter_mut())
            {
                if let (Some(server), false) = (server, runs.is_empty()) {
                    let mj = median(runs);
                    a.1.push(mj);
                    a.2.push(us / mj);
                    a.3 = server.version.clone();
                }
            }
            r_us.push(recorded(spec, duration, &dir));
        }
        // End the MuJoCo processes before the next run is timed.
        servers.clear();
        let spread = r_us.iter().fold(0.0f64, |m, &v| m.max(v))
            / r_us.iter().fold(f64::INFINITY, |m, &v| m.min(v));
        let (us, cpu_us, rec_us) = (median(&mut b_us), median(&mut b_cpu), median(&mut r_us));
        // Simulated over wall time: dt / (µs/step).
        let dt_us = 1e6 * load(spec, duration).desc.scenario.dt;
        let (rtf, rec_rtf) = (dt_us / us, dt_us / rec_us);
        let ratio = spec
            .reference_us
            .map(|r| format!("{:.2}", rec_us / r))
            .unwrap_or_else(|| "-".into());
        println!(
            "{:<36} {duration:>7.2} {us:>10.2} {cpu_us:>10.2} {rtf:>8.2} {rec_us:>11.2} {rec_rtf:>8.2} {ratio:>10} {spread:>7.2}",
            spec.label
        );
    }
    // MuJoCo on the mirrors, timed beside each repeat of the emvib run.
    for (xml, mut mj, mut ratio, version) in anchors {
        if mj.is_empty() {
            println!("MuJoCo {xml}: the script failed");
            continue;
        }
        let (lo, hi) = (
            ratio.iter().fold(f64::INFINITY, |m, &v| m.min(v)),
            ratio.iter().fold(0.0f64, |m, &v| m.max(v)),
        );
        println!(
            "MuJoCo {version} {xml}: {:.2} µs/step (median of {}); emvib/MuJoCo {:.2} (median of the per-repeat ratios, range {lo:.2}–{hi:.2})",
            median(&mut mj),
            mj.len(),
            median(&mut ratio)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

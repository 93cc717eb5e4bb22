//! Benchmark of the four-hub-motor EV scenario with ideal torque sources
//! (models/four_hub_ev_ideal.toml: 12 s launch 0 → 65 km/h at 1.5 m/s² on an
//! ISO 8608 class B road; the coupled drives and UMF are timed by
//! `four_hub_ev_coupled_bench`): wall time and real-time factor of
//! 1. the bare step loop (driver, elements, rapier, road; no sensors),
//! 2. `sim::run` with all sensors and no files,
//! 3. `sim::run` writing the rerun recording and the CSV.
//!
//! Besides wall time it reports the CPU time of the main thread (Linux
//! `/proc/thread-self/schedstat`), which does not depend on what else the
//! machine is running; "cpu RTF" is simulated time over that CPU time.
//!
//! `cargo run --release --example four_hub_ev_bench [-- --set KEY=VALUE ...]`

use emvib::sim::{RunOptions, run};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// CPU time of the calling thread [s] (None where /proc is not available).
fn thread_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

fn report(what: &str, sim: f64, wall: f64, cpu: Option<f64>) {
    let cpu_txt = match cpu {
        Some(c) => format!(", main-thread CPU {c:.3} s, cpu RTF {:7.2}", sim / c),
        None => String::new(),
    };
    println!(
        "{what:<16} {wall:8.3} s wall, real-time factor {:7.2}{cpu_txt}",
        sim / wall
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sets: Vec<String> = args
        .chunks(2)
        .filter(|c| c.len() == 2 && c[0] == "--set")
        .map(|c| c[1].clone())
        .collect();
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/four_hub_ev_ideal.toml");
    let model = Arc::new(emvib::model::load(&path, &sets).expect("model"));
    let sc = model.desc.scenario.clone();
    println!(
        "four_hub_ev: {} s at dt = {} s ({} steps), {} DOF",
        sc.duration,
        sc.dt,
        (sc.duration / sc.dt).round(),
        model.tree_dofs()
    );

    let (mut w, _, _) = emvib::sim::prepare(model.clone(), sc.equilibrium).expect("prepare");
    let n = (sc.duration / sc.dt).round() as usize;
    let c0 = thread_cpu_s();
    let t0 = Instant::now();
    for _ in 0..n {
        w.step().expect("step");
    }
    let wall = t0.elapsed().as_secs_f64();
    let cpu = thread_cpu_s().zip(c0).map(|(a, b)| a - b);
    let body = model.link("body").unwrap().body;
    report("step loop:", sc.duration, wall, cpu);
    println!(
        "                 {:6.2} µs/step (CPU), end speed {:.2} km/h",
        1e6 * cpu.unwrap_or(wall) / n as f64,
        3.6 * w.body_states()[body].linvel.x
    );

    let c0 = thread_cpu_s();
    let s = run(model.clone(), &RunOptions::default(), None).expect("run");
    let cpu = thread_cpu_s().zip(c0).map(|(a, b)| a - b);
    report("run, sensors:", s.sim_time, s.wall_s, cpu);

    let dir = std::env::temp_dir().join("emvib_four_hub_ev_bench");
    let opts = RunOptions {
        rrd: Some(dir.join("four_hub_ev.rrd")),
        csv: Some(dir.join("four_hub_ev.csv")),
        ..Default::default()
    };
    let c0 = thread_cpu_s();
    let s = run(model.clone(), &opts, None).expect("run");
    let cpu = thread_cpu_s().zip(c0).map(|(a, b)| a - b);
    report("run, rrd + csv:", s.sim_time, s.wall_s, cpu);
    let opts = RunOptions {
        rrd: Some(dir.join("four_hub_ev.rrd")),
        ..Default::default()
    };
    let c0 = thread_cpu_s();
    let s = run(model, &opts, None).expect("run");
    let cpu = thread_cpu_s().zip(c0).map(|(a, b)| a - b);
    report("run, rrd:", s.sim_time, s.wall_s, cpu);
    println!("(CPU times of runs include their set-up: equilibrium and step check)");
    let _ = std::fs::remove_dir_all(&dir);
}

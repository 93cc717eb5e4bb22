//! Benchmark of the coupled four-hub-motor EV: the 12 s launch 0 → 65 km/h at
//! 1.5 m/s² on an ISO 8608 class B road with four PMSM drives (FOC, SVPWM with
//! the eq. 17 switching frequency, dead time, event-driven exact switching)
//! and the air-gap UMF of each motor, at the model's mechanical step
//! (25 µs: the electromagnetic forces are sampled at 40 kHz).
//!
//! Reports, all in the same run, on the main thread (one core):
//! 1. the bare step loop (driver, drives, air gaps, rapier, road; no sensors):
//!    wall time, main-thread CPU time and real-time factors;
//! 2. `sim::run` with all sensors, the rerun recording and the maps;
//! 3. the closed-form UMF against its α-quadrature reference
//!    (`benchmark_closed_form_vs_quadrature`, random operating points);
//! 4. event-driven switching against the 0.2 µs fixed-step RK4 reference
//!    (`benchmark_600rpm`: 0.1 s at 600 rpm and rated torque).
//!
//! The Table-1 model (models/four_hub_ev.toml) stops with rotor–stator
//! contact after about 0.1 s (see models/four_hub_ev_stiff_bearing.toml), so
//! the launch timed here is the stiff-bearing variant by default; the step
//! cost is the same.
//!
//! `cargo run --release --example four_hub_ev_coupled_bench [-- MODEL.toml] [--set KEY=VALUE ...]`

use emvib::machines::airgap::{AirgapModel, MachineGeometry, benchmark_closed_form_vs_quadrature};
use emvib::machines::pmsm::benchmark_600rpm;
use emvib::machines::switching::IntegratorKind;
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
        Some(c) => format!(", main-thread CPU {c:.3} s, cpu RTF {:6.3}", sim / c),
        None => String::new(),
    };
    println!(
        "{what:<22} {wall:8.3} s wall, real-time factor {:6.3}{cpu_txt}",
        sim / wall
    );
}

/// Times `f` and returns (result, wall s, thread CPU s).
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, Option<f64>) {
    let c0 = thread_cpu_s();
    let t0 = Instant::now();
    let r = f();
    let wall = t0.elapsed().as_secs_f64();
    (r, wall, thread_cpu_s().zip(c0).map(|(a, b)| a - b))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut sets = Vec::new();
    let mut file =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/four_hub_ev_stiff_bearing.toml");
    let mut i = 0;
    while i < args.len() {
        if args[i] == "--set" && i + 1 < args.len() {
            sets.push(args[i + 1].clone());
            i += 2;
        } else {
            file = PathBuf::from(&args[i]);
            i += 1;
        }
    }
    let model = Arc::new(emvib::model::load(&file, &sets).expect("model"));
    let sc = model.desc.scenario.clone();
    let n = (sc.duration / sc.dt).round() as usize;
    println!(
        "{}: {} s at dt = {} s ({n} steps), {} DOF, {} force elements",
        file.display(),
        sc.duration,
        sc.dt,
        model.tree_dofs(),
        model.desc.elements.len()
    );

    // 1. Bare step loop.
    let (mut w, _, _) = emvib::sim::prepare(model.clone(), sc.equilibrium).expect("prepare");
    let body = model.link("body").unwrap().body;
    let (done, wall, cpu) = timed(|| {
        for k in 0..n {
            if let Err(e) = w.step() {
                println!("stopped: {e}");
                return k;
            }
        }
        n
    });
    let sim_t = done as f64 * sc.dt;
    report("step loop:", sim_t, wall, cpu);
    println!(
        "                       {:6.2} µs/step (CPU), end speed {:.2} km/h",
        1e6 * cpu.unwrap_or(wall) / done.max(1) as f64,
        3.6 * w.body_states()[body].linvel.x
    );

    // 2. Full run with sensors, recording and maps.
    let dir = std::env::temp_dir().join("emvib_four_hub_ev_coupled_bench");
    let opts = RunOptions {
        rrd: Some(dir.join("launch.rrd")),
        plots: Some(dir.join("maps")),
        ..Default::default()
    };
    let (s, _, cpu) = timed(|| run(model.clone(), &opts, None).expect("run"));
    report("run, sensors+rrd+maps:", s.sim_time, s.wall_s, cpu);
    if let Some(f) = &s.failure {
        println!("                       stopped: {f}");
    }
    println!("                       (its CPU time includes set-up and the maps)");

    // 3. Closed-form UMF vs quadrature.
    let ag = AirgapModel::new(&MachineGeometry::four_hub_ev_36s32p()).expect("air gap");
    let b = benchmark_closed_form_vs_quadrature(&ag, 4000, 11).expect("benchmark");
    println!(
        "UMF closed form {:.2} µs/call (direct sums {:.2} µs), quadrature ({} points) stator only {:.1} µs ({:.0}×), stator + rotor {:.1} µs ({:.0}×); max force difference {:.1e} of l r ∫|p_r| dα",
        1e6 * b.closed_form_s,
        1e6 * b.closed_form_direct_s,
        b.quadrature_points,
        1e6 * b.quadrature_stator_s,
        b.quadrature_stator_s / b.closed_form_s,
        1e6 * b.quadrature_full_s,
        b.quadrature_full_s / b.closed_form_s,
        b.max_force_difference
    );

    // 4. Event-driven vs fixed-step PWM.
    let (ev, w_ev, c_ev) = timed(|| benchmark_600rpm(IntegratorKind::EventDriven));
    let (rf, w_rf, c_rf) =
        timed(|| benchmark_600rpm(IntegratorKind::FixedStepReference { step: 0.2e-6 }));
    let rms = |v: &[[f64; 3]]| (v.iter().map(|x| x[0] * x[0]).sum::<f64>() / v.len() as f64).sqrt();
    let diff: Vec<[f64; 3]> = ev
        .i_abc
        .iter()
        .zip(&rf.i_abc)
        .map(|(a, b)| [a[0] - b[0], 0.0, 0.0])
        .collect();
    let (te, tr) = (c_ev.unwrap_or(w_ev), c_rf.unwrap_or(w_rf));
    println!(
        "PWM 0.1 s at 600 rpm: event-driven {:.2} ms, fixed-step RK4 0.2 µs {:.1} ms ({:.0}×); i_a difference {:.2} % RMS",
        1e3 * te,
        1e3 * tr,
        tr / te,
        100.0 * rms(&diff) / rms(&ev.i_abc)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

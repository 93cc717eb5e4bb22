//! Step, hook-layer, linearization, modal and FRF timings (`cargo bench --bench step`).
//!
//! Prints µs per step of the quarter car and of a 50-link multibody chain with
//! 50 joint springs, the share of the force-element hook layer (evaluate +
//! apply) against rapier's own step, and the wall time of modal analysis of
//! a 40-DOF chain and of an FRF with 400 frequencies × 10 outputs, and the
//! cost of the blow-up watchdog per step.

use emvib::linear::{frf, linearize, modal};
use emvib::world::World;
use std::sync::Arc;
use std::time::Instant;

fn chain_model(n: usize) -> Arc<emvib::model::Model> {
    let dir = std::env::temp_dir().join(format!("emvib_bench_chain_{n}"));
    std::fs::create_dir_all(&dir).unwrap();
    let mut urdf = String::from("<robot name=\"chain\"><link name=\"world\"/>");
    let mut toml = String::from(
        "[model]\nname = \"chain\"\nurdf = \"chain.urdf\"\nroot = \"fixed\"\ngravity = [0.0, 0.0, -9.81]\n",
    );
    for i in 0..n {
        urdf.push_str(&format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"0.05 0 -0.05\"/><mass value=\"{}\"/><inertia ixx=\"0.02\" ixy=\"0\" ixz=\"0\" iyy=\"0.03\" iyz=\"0\" izz=\"0.04\"/></inertial></link>",
            5.0 + i as f64 * 0.1
        ));
        let parent = if i == 0 {
            "world".to_string()
        } else {
            format!("l{}", i - 1)
        };
        let (kind, axis, k) = if i % 2 == 0 {
            ("prismatic", "0 0 1", 2.0e5)
        } else {
            ("revolute", "0 1 0", 5.0e3)
        };
        urdf.push_str(&format!(
            "<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"l{i}\"/><origin xyz=\"0.1 0 -0.05\"/><axis xyz=\"{axis}\"/><limit lower=\"-1\" upper=\"1\" effort=\"1e9\" velocity=\"100\"/></joint>"
        ));
        toml.push_str(&format!(
            "[elements.s{i}]\ntype = \"joint_spring\"\njoint = \"j{i}\"\nstiffness = {k}\ndamping = 20.0\npreload = 0.0\n"
        ));
        if i % 5 == 0 {
            toml.push_str(&format!(
                "[sensors.a{i}]\ntype = \"point_acceleration\"\nlink = \"l{i}\"\npoint = [0.0, 0.0, 0.0]\naxes = \"world\"\ncomponents = \"z\"\n"
            ));
        }
    }
    urdf.push_str("</robot>");
    toml.push_str("[inputs.f]\ntype = \"force\"\nlink = \"l0\"\npoint = [0.0, 0.0, 0.0]\ndirection = [0.0, 0.0, 1.0]\n");
    toml.push_str("[scenario]\nduration = 1.0\ndt = 1.0e-4\noutput_rate_hz = 1000.0\ndisplay_rate_hz = 20.0\nequilibrium = false\nseed = 1\n");
    std::fs::write(dir.join("chain.urdf"), urdf).unwrap();
    std::fs::write(dir.join("chain.toml"), toml).unwrap();
    Arc::new(emvib::model::load(&dir.join("chain.toml"), &[]).unwrap())
}

fn time_steps(w: &mut World, n: usize) -> f64 {
    let t0 = Instant::now();
    for _ in 0..n {
        w.step().unwrap();
    }
    t0.elapsed().as_secs_f64() / n as f64 * 1e6
}

fn main() {
    // Quarter car.
    let qc =
        Arc::new(emvib::model::load(std::path::Path::new("models/quarter_car.toml"), &[]).unwrap());
    let mut w = emvib::sim::prepare(qc, true).unwrap().0;
    time_steps(&mut w, 2000);
    println!("quarter car: {:.2} µs/step", time_steps(&mut w, 50_000));

    // Blow-up watchdog (`sim::watchdog`): its cost per step against a step.
    let n = 50_000;
    let mut dog = emvib::sim::watchdog::Watchdog::new(&w);
    let t0 = Instant::now();
    for _ in 0..n {
        w.step().unwrap();
        dog.after_step(&mut w).unwrap();
    }
    let with = t0.elapsed().as_secs_f64() / n as f64 * 1e6;
    let without = time_steps(&mut w, n);
    let t0 = Instant::now();
    for _ in 0..n {
        std::hint::black_box(dog.after_step(&mut w)).unwrap();
    }
    let alone = t0.elapsed().as_secs_f64() / n as f64 * 1e6;
    println!(
        "quarter car watchdog: {alone:.4} µs per step alone ({:.3} % of a {without:.2} µs step); steps with it {with:.2} µs",
        100.0 * alone / without
    );

    // 50-link chain with 50 joint springs.
    let m = chain_model(50);
    let mut w = World::new(m.clone()).unwrap();
    time_steps(&mut w, 500);
    let full = time_steps(&mut w, 10_000);
    let mut dog = emvib::sim::watchdog::Watchdog::new(&w);
    let t0 = Instant::now();
    for _ in 0..10_000 {
        std::hint::black_box(dog.after_step(&mut w)).unwrap();
    }
    let alone = t0.elapsed().as_secs_f64() / 10_000.0 * 1e6;
    println!(
        "50-link chain watchdog: {alone:.4} µs per step ({:.3} % of a {full:.1} µs step)",
        100.0 * alone / full
    );
    let mut forces = emvib::force::Forces::new(w.model.bodies.len());
    let t0 = Instant::now();
    let reps = 10_000;
    for _ in 0..reps {
        w.eval_forces(&mut forces);
        w.apply_forces(&forces);
    }
    let hook = t0.elapsed().as_secs_f64() / reps as f64 * 1e6;
    let t0 = Instant::now();
    for _ in 0..reps {
        w.phys.step();
    }
    let rapier = t0.elapsed().as_secs_f64() / reps as f64 * 1e6;
    println!(
        "50-link chain ({} DOF, {} elements): {full:.1} µs/step; hook layer (evaluate + apply) {hook:.2} µs vs rapier step {rapier:.1} µs (ratio {:.3})",
        w.ndofs,
        w.elements.len(),
        hook / rapier
    );

    // Modal analysis of a 40-DOF chain.
    let m40 = chain_model(40);
    let mut w = World::new(m40).unwrap();
    let t0 = Instant::now();
    let lm = linearize(&mut w, &[], &[]).unwrap();
    let t_lin = t0.elapsed().as_secs_f64();
    let res = modal::modal(&w, &lm);
    let t_modal = t0.elapsed().as_secs_f64();
    println!(
        "modal, 40 DOF: linearize {:.3} s, total {:.3} s ({} modes)",
        t_lin,
        t_modal,
        res.modes.len()
    );

    // FRF: 400 frequencies × 10 outputs on the 50-link chain.
    let mut w = World::new(m).unwrap();
    let outs: Vec<String> = (0..10).map(|i| format!("a{}.z", 5 * i)).collect();
    let lm = linearize(&mut w, &["f".into()], &outs).unwrap();
    let freqs = frf::log_grid(0.1, 100.0, 400);
    let t0 = Instant::now();
    let h = frf::frf_fast(&lm, "f", &freqs);
    let t_fast = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let _ = frf::frf_direct(&lm, "f", &freqs);
    let t_direct = t0.elapsed().as_secs_f64();
    println!(
        "FRF 400 × {} outputs, {} coordinates: fast (Hessenberg) {:.4} s, direct (second-order LU) {:.4} s",
        h.outputs.len(),
        lm.ncoords(),
        t_fast,
        t_direct
    );
}

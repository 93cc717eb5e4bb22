//! Metro motor car benchmark (`cargo bench --bench metro`): 10 s at uniform
//! speed (59.6 km/h) with two inverters feeding four DTC-controlled motors,
//! German track irregularity, every sensor of models/metro_car.toml sampled
//! (no files written). Prints the wall time, the real-time factor (simulated
//! / wall time) and the step cost, and the same with the ideal-torque supply
//! and with a perfect track for the share of the drives and the track.

use std::sync::Arc;
use std::time::Instant;

fn run(sets: &[&str], duration: f64) -> (f64, f64, usize) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/metro_car.toml");
    let mut sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    sets.push(format!("scenario.duration={duration}"));
    let model = Arc::new(emvib::model::load(&path, &sets).expect("model loads"));
    let t0 = Instant::now();
    let opts = emvib::sim::RunOptions {
        quiet: true,
        ..Default::default()
    };
    let s = emvib::sim::run(model.clone(), &opts, None).expect("run");
    assert!(s.failure.is_none(), "{:?}", s.failure);
    let total = t0.elapsed().as_secs_f64();
    (s.wall_s, total, s.steps as usize)
}

fn main() {
    let duration: f64 = std::env::var("METRO_BENCH_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10.0);
    println!("metro_car: {duration} s at 59.6 km/h, dt = 1e-4 s");
    for (label, sets) in [
        ("DTC inverter drives, track irregularity", vec![]),
        (
            "ideal-torque supply, track irregularity",
            vec!["railway.drive.supply=ideal_torque"],
        ),
        (
            "DTC inverter drives, perfect track",
            vec!["switches.track=false"],
        ),
    ] {
        let (wall, total, steps) = run(&sets, duration);
        println!(
            "  {label}: {wall:.2} s wall for the steps ({:.1} µs/step), real-time factor {:.3}; {total:.2} s with set-up (equilibrium, step check)",
            1e6 * wall / steps as f64,
            duration / wall
        );
    }
}

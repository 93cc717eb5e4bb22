//! The metro paper's drive and mesh lines at the test-engineer sensor
//! positions: for uniform speed and coasting, with and without track
//! irregularity, the amplitude and the prominence over the local background
//! of the 6 f₁ (≈ 12 × rotor) line and of the mesh line (z_p × pinion
//! speed), each evaluated at the frequency computed from the simulated
//! stator frequency and pinion speed.
//!
//! Line measure: one Hann window over the record after the settling time
//! (resolution 1/record), `emvib::signal::psd::line_and_background` with
//! spacing 80 Hz (peak within ±2 bins, background the median over ±40 Hz
//! without ±4 bins); prominence = peak / background.
//!
//! Run: `CARGO_PROFILE_DEV_OPT_LEVEL=3 cargo run --example metro_lines -- [seconds] [settle] [extra --set ...]`
//! (defaults 3.0 s, 1.0 s settling). Prints a Markdown table.

use emvib::sensor::SensorSet;
use emvib::signal::psd::{WelchConfig, amplitude_spectrum, line_and_background};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

const SPACING_HZ: f64 = 80.0;

fn run(
    sets: &[String],
    duration: f64,
    channels: &[String],
) -> Result<HashMap<String, (f64, Vec<f64>)>, String> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/metro_car.toml");
    let m = Arc::new(emvib::model::load(&path, sets).map_err(|e| e.to_string())?);
    let eq = m.desc.scenario.equilibrium;
    let (mut w, _, _) = emvib::sim::prepare(m, eq).map_err(|e| e.to_string())?;
    let mut s = SensorSet::new(&w).map_err(|e| e.to_string())?;
    let keep: Vec<bool> = s
        .channels
        .iter()
        .map(|c| channels.contains(&c.name))
        .collect();
    let mut out: Vec<Vec<f64>> = vec![Vec::new(); s.channels.len()];
    let n = (duration / w.dt).round() as usize;
    s.sample(&w);
    for _ in 0..n {
        w.step().map_err(|e| e.to_string())?;
        s.sample(&w);
        s.decimate(|c, v| {
            if keep[c] {
                out[c].push(v)
            }
        });
    }
    let mut map = HashMap::new();
    for (c, x) in out.into_iter().enumerate() {
        if keep[c] {
            map.insert(s.channels[c].name.clone(), (s.channels[c].rate_hz, x));
        }
    }
    for c in channels {
        if !map.contains_key(c) {
            return Err(format!("no channel {c}"));
        }
    }
    Ok(map)
}

fn mean_after(t: &(f64, Vec<f64>), skip: f64) -> f64 {
    let k0 = (skip * t.0).round() as usize;
    let x = &t.1[k0..];
    x.iter().sum::<f64>() / x.len() as f64
}

/// (amplitude [unit], prominence) of the line at `f`.
fn line(t: &(f64, Vec<f64>), skip: f64, f: f64) -> (f64, f64) {
    let k0 = (skip * t.0).round() as usize;
    let x = &t.1[k0..];
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let y: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let a = amplitude_spectrum(&y, t.0, &WelchConfig::hann(y.len())).unwrap();
    let df = t.0 / y.len() as f64;
    match line_and_background(&a.amplitude, df, f, SPACING_HZ) {
        Some((pk, bg)) => (pk, pk / bg),
        None => (f64::NAN, f64::NAN),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let duration: f64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(3.0);
    let settle: f64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(1.0);
    let extra: Vec<String> = args.iter().skip(2).cloned().collect();
    let sensors: Vec<(&str, &str)> = vec![
        (
            "frame 1 at motor seat 1, lateral",
            "frame_1_motor_seat_1_acc.y",
        ),
        (
            "frame 1 at motor seat 1, vertical",
            "frame_1_motor_seat_1_acc.z",
        ),
        (
            "frame 1 at gearbox link 1, lateral",
            "frame_1_gearbox_link_1_acc.y",
        ),
        (
            "frame 1 at gearbox link 1, vertical",
            "frame_1_gearbox_link_1_acc.z",
        ),
        ("axle box 1 left top, lateral", "ab1_l_top_acc.y"),
        ("axle box 1 left top, vertical", "ab1_l_top_acc.z"),
        ("axle box 1 right top, lateral", "ab1_r_top_acc.y"),
        ("axle box 1 right top, vertical", "ab1_r_top_acc.z"),
        ("frame 1 centre of mass, lateral", "frame_1_acc.y"),
        ("frame 1 centre of mass, vertical", "frame_1_acc.z"),
        ("motor 1 torque [N m]", "drive_1.torque_1"),
        ("mesh 1 force [N]", "mesh_1.force"),
    ];
    let mut channels: Vec<String> = sensors.iter().map(|s| s.1.to_string()).collect();
    for c in [
        "drive_1.stator_frequency",
        "drive_1.speed_1",
        "mesh_1.mesh_frequency",
        "mesh_1.load",
    ] {
        channels.push(c.to_string());
    }
    let cases = [
        ("uniform, track", vec![]),
        ("uniform, no track", vec!["switches.track=false"]),
        ("coasting, track", vec!["railway.operation=coasting"]),
        (
            "coasting, no track",
            vec!["railway.operation=coasting", "switches.track=false"],
        ),
    ];
    let mut results = Vec::new();
    for (label, sets) in &cases {
        // The mesh's transmitted load is not among the shipped sensor's outputs.
        let mut s = vec![r#"sensors.mesh_1.outputs=["force","mesh_frequency","load"]"#.to_string()];
        s.extend(sets.iter().map(|x| x.to_string()));
        s.extend(extra.iter().cloned());
        let t0 = std::time::Instant::now();
        let ch = match run(&s, duration, &channels) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("{label}: {e}");
                std::process::exit(1);
            }
        };
        let f1 = mean_after(&ch["drive_1.stator_frequency"], settle);
        let fr = mean_after(&ch["drive_1.speed_1"], settle) / std::f64::consts::TAU;
        let fm = mean_after(&ch["mesh_1.mesh_frequency"], settle);
        let load = mean_after(&ch["mesh_1.load"], settle);
        let tq = mean_after(&ch["drive_1.torque_1"], settle);
        eprintln!(
            "{label}: {:.1} s wall; f1 {f1:.3} Hz, 6 f1 {:.2} Hz, rotor {fr:.3} Hz (12x {:.2} Hz), mesh {fm:.2} Hz, mean torque {tq:.2} N m, mesh load {load:.0} N",
            t0.elapsed().as_secs_f64(),
            6.0 * f1,
            12.0 * fr
        );
        let mut rows = Vec::new();
        for (name, c) in &sensors {
            let a6 = line(&ch[*c], settle, 6.0 * f1);
            let am = line(&ch[*c], settle, fm);
            rows.push((name.to_string(), a6, am));
        }
        results.push((label.to_string(), f1, fr, fm, tq, load, rows));
    }
    let res = 1.0 / (duration - settle);
    println!(
        "Record {:.1} s after {settle:.1} s settling, one Hann window ({res:.2} Hz bins); line = peak within ±2 bins of the computed frequency, background = median over ±{:.0} Hz without ±4 bins (spacing {SPACING_HZ:.0} Hz); accelerations in m/s² (peak amplitude).\n",
        duration - settle,
        SPACING_HZ / 2.0
    );
    for (label, f1, fr, fm, tq, load, _) in &results {
        println!(
            "- {label}: f1 = {f1:.3} Hz, 6 f1 = {:.2} Hz, 12 × rotor = {:.2} Hz, mesh = {fm:.2} Hz; mean motor torque {tq:.1} N m, mesh load {load:.0} N",
            6.0 * f1,
            12.0 * fr
        );
    }
    println!();
    let mut head = "| sensor |".to_string();
    let mut sep = "|---|".to_string();
    for (label, ..) in &results {
        head += &format!(" 6 f1: {label} | mesh: {label} |");
        sep += "---|---|";
    }
    println!("{head}\n{sep}");
    for (i, (name, _)) in sensors.iter().enumerate() {
        let mut row = format!("| {name} |");
        for r in &results {
            let (_, a6, am) = &r.6[i];
            row += &format!(
                " {:.2e} ({:.0}×) | {:.2e} ({:.0}×) |",
                a6.0, a6.1, am.0, am.1
            );
        }
        println!("{row}");
    }
}

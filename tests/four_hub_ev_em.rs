//! Coupled four-hub EV at constant speed on the class B road: the air-gap
//! UMF puts its strongest lines, f_s ± 3 f_c (the 0-order rule of
//! `emvib::machines::em_orders`), into the stator's vertical acceleration at
//! least 20 dB above the same run with `drive.umf=false` (road excitation
//! only, the paper's comparison).
//!
//! The other lines of the paper's stator list are printed, not asserted: in
//! this model 6 f_c, 12 f_c and f_s ± 9 f_c of the net UMF lie below what the
//! road (point contact, no enveloping) and the torque ripple (through the
//! reaction torque, F_x and pitch) put at the same frequencies without UMF,
//! and 2, 4, 8, 10 f_c and f_s ± f_c belong to the N_t-order stress wave,
//! which exerts no net force on a symmetric 36/32 machine.
//!
//! Short windows (0.35 s after 0.15 s of settling at 40 km/h,
//! models/four_hub_ev_cruise.toml) keep the test fast; the 4 s cruise and
//! the 12 s launch maps are the shipped scenarios.

mod common;
use common::*;
use emvib::sensor::SensorSet;
use std::sync::Arc;

const SETTLE_S: f64 = 0.15;
const WINDOW_S: f64 = 0.35;

struct Run {
    rate: f64,
    /// Stator vertical acceleration, rear left [m/s²].
    stator_z: Vec<f64>,
    /// Rotor speed [rpm] and switching frequency [Hz], window means.
    rpm: f64,
    f_s: f64,
}

fn run(sets: &[&str]) -> Run {
    let mut s: Vec<String> = sets.iter().map(|x| x.to_string()).collect();
    s.push(format!("scenario.duration={}", SETTLE_S + WINDOW_S));
    let m = Arc::new(emvib::model::load(&repo("models/four_hub_ev_cruise.toml"), &s).unwrap());
    let (mut w, _, _) = emvib::sim::prepare(m, true).unwrap();
    let mut sensors = SensorSet::new(&w).unwrap();
    let ch = |n: &str| {
        sensors
            .channels
            .iter()
            .position(|c| c.name == n)
            .unwrap_or_else(|| panic!("no channel {n}"))
    };
    let (c_acc, c_rpm, c_fs) = (
        ch("stator_acc_rl.z"),
        ch("motor_rl.speed_rpm"),
        ch("motor_rl.f_s"),
    );
    let n_settle = (SETTLE_S / w.dt).round() as usize;
    let n = (WINDOW_S / w.dt).round() as usize;
    let mut r = Run {
        rate: 1.0 / w.dt,
        stator_z: Vec::with_capacity(n),
        rpm: 0.0,
        f_s: 0.0,
    };
    sensors.sample(&w);
    for k in 0..n_settle + n {
        w.step().unwrap();
        let v = sensors.sample(&w);
        if k >= n_settle {
            r.stator_z.push(v[c_acc]);
            r.rpm += v[c_rpm] / n as f64;
            r.f_s += v[c_fs] / n as f64;
        }
    }
    r
}

/// One-sided amplitude spectrum with a Hann window (one segment, mean
/// removed): bin width, amplitudes.
fn spectrum(x: &[f64], rate: f64) -> (f64, Vec<f64>) {
    use emvib::signal::psd::{WelchConfig, amplitude_spectrum};
    let a = amplitude_spectrum(x, rate, &WelchConfig::hann(x.len())).unwrap();
    (rate / x.len() as f64, a.amplitude)
}

/// Amplitude of a line: the largest bin within ±1.5 bins of `f`.
fn line(spec: &(f64, Vec<f64>), f: f64) -> f64 {
    let (df, a) = spec;
    let k = (f / df).round() as i64;
    (k - 1..=k + 1)
        .filter(|&i| i >= 0 && (i as usize) < a.len())
        .map(|i| a[i as usize])
        .fold(0.0, f64::max)
}

fn db(a: f64, b: f64) -> f64 {
    20.0 * (a / b).log10()
}

#[test]
fn umf_puts_the_zero_order_lines_into_the_stator_acceleration() {
    // The paper's comparison: coupling excitation against road excitation only.
    let on = run(&[]);
    let off = run(&["drive.umf=false"]);
    let f_c = 16.0 * on.rpm / 60.0;
    let f_s = on.f_s;
    println!(
        "40 km/h: n = {:.1} rpm, f_c = {f_c:.2} Hz, f_s = {f_s:.0} Hz (UMF off: {:.1} rpm, {:.0} Hz)",
        on.rpm, off.rpm, off.f_s
    );
    assert!((on.rpm - off.rpm).abs() < 0.5 && (on.f_s - off.f_s).abs() < 1.0);
    let (s_on, s_off) = (
        spectrum(&on.stator_z, on.rate),
        spectrum(&off.stator_z, off.rate),
    );
    // The strongest lines of the net UMF (K ≡ 0 mod 3): asserted.
    let predicted = [
        ("f_s - 3 f_c", f_s - 3.0 * f_c),
        ("f_s + 3 f_c", f_s + 3.0 * f_c),
    ];
    // The paper's other stator lines: reported (see the file's doc).
    let reported = [
        ("6 f_c", 6.0 * f_c),
        ("12 f_c", 12.0 * f_c),
        ("f_s - 9 f_c", f_s - 9.0 * f_c),
        ("f_s + 9 f_c", f_s + 9.0 * f_c),
        ("2 f_c", 2.0 * f_c),
        ("4 f_c", 4.0 * f_c),
        ("8 f_c", 8.0 * f_c),
        ("10 f_c", 10.0 * f_c),
        ("f_s - f_c", f_s - f_c),
        ("f_s + f_c", f_s + f_c),
    ];
    let mut worst = f64::INFINITY;
    for (name, f) in predicted {
        let (a, b) = (line(&s_on, f), line(&s_off, f));
        println!(
            "  {name:>12} = {f:7.1} Hz: UMF on {a:.3e}, off {b:.3e} m/s² ({:+.1} dB)",
            db(a, b)
        );
        worst = worst.min(db(a, b));
        assert!(
            db(a, b) >= 20.0,
            "{name} ({f:.1} Hz): UMF on {a:e} vs off {b:e} m/s² is only {:.1} dB",
            db(a, b)
        );
    }
    for (name, f) in reported {
        let (a, b) = (line(&s_on, f), line(&s_off, f));
        println!(
            "  {name:>12} = {f:7.1} Hz: UMF on {a:.3e}, off {b:.3e} m/s² ({:+.1} dB)",
            db(a, b)
        );
    }
    println!("  weakest predicted line: {worst:+.1} dB above the UMF-off run");
}

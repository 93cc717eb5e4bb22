//! Vertical transmissibility of the six-by-six vehicle from the motor rotors
//! to the car body (Liu et al. 2024 §4.1.2, Figs. 16–22): plots, CSV and a
//! summary beside the paper's statements.
//!
//! ```sh
//! cargo run --release --example six_by_six_transmissibility [-- OUT_DIR]
//! ```
//!
//! Input: prescribed vertical acceleration of one rotor centre (the rotor's
//! other five DOF held; a 1 g amplitude is only a scale for a linear FRF).
//! Outputs: vertical acceleration at the five body points of Table 8. The
//! transmissibility is `20 lg |a_out / a_in|` (eq. 16), 0.1–100 Hz.
//! Figures: 16–18 right rear, middle, front input (85 N/mm, damped);
//! 19 right front input → centroid for 55, 70, 85 and 100 N/mm; 20 right
//! front input at 55 N/mm; 21 right front input → centroid with and without
//! the suspension dampers; 22 right front input at 85 N/mm, damped, 4–8 Hz
//! band at the centroid. Files go to OUT_DIR (default recordings/six_by_six).
//!
//! Sine dwells check the paper's level statements in the time domain at
//! millimetre amplitude (1 mm rotor displacement, Hann ramp-in over 2 s,
//! 4 s settling, 4 s analysed by a DFT at the drive frequency): the ratio
//! of body to rotor acceleration beside the linear FRF.

use emvib::linear::{frf, linearize};
use emvib::record::plot::LinePlot;
use emvib::world::InputKind;
use std::path::{Path, PathBuf};
use std::sync::Arc;

const POINTS: [&str; 5] = [
    "acc_rr.z",
    "acc_rf.z",
    "acc_lr.z",
    "acc_lf.z",
    "acc_centroid.z",
];
const CORNERS: [&str; 6] = ["fl", "fr", "ml", "mr", "rl", "rr"];

struct Curves {
    freqs: Vec<f64>,
    db: Vec<Vec<f64>>,
}

fn spring_sets(k_n_per_mm: f64) -> Vec<String> {
    CORNERS
        .iter()
        .map(|c| format!("elements.{c}_spring.stiffness={}", k_n_per_mm * 1e3))
        .collect()
}

fn curves(sets: &[String], input: &str, outputs: &[&str], freqs: &[f64]) -> Curves {
    curves_of("models/six_by_six.toml", sets, input, outputs, freqs)
}

fn curves_of(model: &str, sets: &[String], input: &str, outputs: &[&str], freqs: &[f64]) -> Curves {
    let m = Arc::new(emvib::model::load(Path::new(model), sets).expect("model loads"));
    let (mut w, _, _) = emvib::sim::prepare(m, true).expect("equilibrium");
    let outs: Vec<String> = outputs.iter().map(|s| s.to_string()).collect();
    let lm = linearize(&mut w, &[input.to_string()], &outs).expect("linearizes");
    let r = frf::frf_fast(&lm, input, freqs);
    Curves {
        freqs: freqs.to_vec(),
        db: (0..outs.len()).map(|o| r.db(o)).collect(),
    }
}

/// The five-point FRFs of one rotor input, plotted as `figFIG_INPUT.svg`.
fn input_figure(out: &Path, freqs: &[f64], fig: u32, input: &str, title: &str) -> Curves {
    let c = curves(&[], input, &POINTS, freqs);
    let s: Vec<(String, &[f64], &[f64])> = POINTS
        .iter()
        .enumerate()
        .map(|(o, p)| (p.to_string(), &c.freqs[..], &c.db[o][..]))
        .collect();
    plot(&out.join(format!("fig{fig}_{input}.svg")), title, &s);
    c
}

fn plot(path: &Path, title: &str, series: &[(String, &[f64], &[f64])]) {
    let mut lp = LinePlot::new(title, "Frequency [Hz]", "Transmissibility [dB]").log_x();
    for (name, f, d) in series {
        lp = lp.series(name.clone(), f.to_vec(), d.to_vec());
    }
    let svg = lp.to_svg().expect("plot renders");
    std::fs::write(path, svg).expect("plot written");
    println!("wrote {}", path.display());
}

fn at(c: &Curves, o: usize, f: f64) -> f64 {
    let i = c
        .freqs
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - f).abs().total_cmp(&(b.1 - f).abs()))
        .unwrap()
        .0;
    c.db[o][i]
}

fn band_max(c: &Curves, o: usize, lo: f64, hi: f64) -> (f64, f64) {
    c.freqs
        .iter()
        .zip(&c.db[o])
        .filter(|(f, _)| **f >= lo && **f <= hi)
        .fold((f64::NEG_INFINITY, 0.0), |a, (f, d)| {
            if *d > a.0 { (*d, *f) } else { a }
        })
}

fn band_min(c: &Curves, o: usize, lo: f64, hi: f64) -> (f64, f64) {
    c.freqs
        .iter()
        .zip(&c.db[o])
        .filter(|(f, _)| **f >= lo && **f <= hi)
        .fold(
            (f64::INFINITY, 0.0),
            |a, (f, d)| if *d < a.0 { (*d, *f) } else { a },
        )
}

/// Sine dwell: |a_out/a_in| in dB at frequency `f` for rotor displacement
/// amplitude `amp` [m], per output.
fn sine_dwell(input: &str, outputs: &[&str], f: f64, amp: f64) -> Vec<f64> {
    let m = Arc::new(
        emvib::model::load(Path::new("models/six_by_six.toml"), &[]).expect("model loads"),
    );
    let (mut w, _, _) = emvib::sim::prepare(m, true).expect("equilibrium");
    let k = w
        .inputs
        .iter()
        .position(|i| i.name == input)
        .expect("input");
    let InputKind::Prescribed {
        body, direction, ..
    } = w.inputs[k].kind.clone()
    else {
        panic!("{input} is not a prescribed motion");
    };
    w.activate_prescribed(k).expect("prescribed");
    let mut sensors = emvib::sensor::SensorSet::new(&w).expect("sensors");
    let idx: Vec<usize> = outputs
        .iter()
        .map(|o| {
            sensors
                .channels
                .iter()
                .position(|c| c.name == *o)
                .expect("channel")
        })
        .collect();
    let tau = std::f64::consts::TAU;
    let (t_ramp, t_settle) = (2.0, 4.0);
    let t_meas = (4.0 * f).ceil() / f;
    let n = ((t_ramp + t_settle + t_meas) / w.dt).round() as usize;
    let n0 = ((t_ramp + t_settle) / w.dt).round() as usize;
    let p = |t: f64| {
        let r = if t < t_ramp {
            (0.5 * std::f64::consts::PI * t / t_ramp).sin().powi(2)
        } else {
            1.0
        };
        amp * r * (tau * f * t).sin()
    };
    let mut vprev = w.body_states()[body].linvel.dot(direction);
    let (mut x, mut y) = (
        num_complex::Complex64::new(0.0, 0.0),
        vec![num_complex::Complex64::new(0.0, 0.0); idx.len()],
    );
    sensors.sample(&w);
    for step in 0..n {
        w.input_values[k] = p(w.t + w.dt);
        w.step().expect("step");
        let raw = sensors.sample(&w).to_vec();
        let v = w.body_states()[body].linvel.dot(direction);
        let a_in = (v - vprev) / w.dt;
        vprev = v;
        if step >= n0 {
            // Both accelerations are means over the last step: centred half a step back.
            let e = num_complex::Complex64::from_polar(1.0, -tau * f * (w.t - 0.5 * w.dt));
            x += e * a_in;
            for (yk, &c) in y.iter_mut().zip(&idx) {
                *yk += e * raw[c];
            }
        }
    }
    y.iter()
        .map(|yk| 20.0 * (yk.norm() / x.norm()).log10())
        .collect()
}

fn main() {
    let out: PathBuf = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("recordings/six_by_six"));
    std::fs::create_dir_all(&out).expect("output folder");
    let freqs = frf::log_grid(0.1, 100.0, 500);
    let mut csv = String::from("figure,input,variant,output,frequency_hz,db\n");
    let mut summary = Vec::new();
    for (fig, input, label) in [
        (16, "rr_rotor_z", "right rear"),
        (17, "mr_rotor_z", "right middle"),
        (18, "fr_rotor_z", "right front"),
    ] {
        let c = input_figure(
            &out,
            &freqs,
            fig,
            input,
            &format!("Fig. {fig}: input at the {label} rotor, 85 N/mm"),
        );
        for (o, p) in POINTS.iter().enumerate() {
            for (f, d) in c.freqs.iter().zip(&c.db[o]) {
                csv.push_str(&format!("{fig},{input},85,{p},{f:.6},{d:.4}\n"));
            }
        }
        summary.push((fig, input, c));
    }
    // Fig. 19: stiffness sweep, right front input, centroid.
    let ks = [55.0, 70.0, 85.0, 100.0];
    let sweep: Vec<Curves> = ks
        .iter()
        .map(|k| curves(&spring_sets(*k), "fr_rotor_z", &["acc_centroid.z"], &freqs))
        .collect();
    let s: Vec<(String, &[f64], &[f64])> = ks
        .iter()
        .zip(&sweep)
        .map(|(k, c)| (format!("{k} N/mm"), &c.freqs[..], &c.db[0][..]))
        .collect();
    plot(
        &out.join("fig19_fr_rotor_z_stiffness.svg"),
        "Fig. 19: right front input -> centroid, suspension stiffness",
        &s,
    );
    // Fig. 20: 55 N/mm, all points.
    let c55 = curves_of(
        "models/six_by_six_k55.toml",
        &[],
        "fr_rotor_z",
        &POINTS,
        &freqs,
    );
    let s: Vec<(String, &[f64], &[f64])> = POINTS
        .iter()
        .enumerate()
        .map(|(o, p)| (p.to_string(), &c55.freqs[..], &c55.db[o][..]))
        .collect();
    plot(
        &out.join("fig20_fr_rotor_z_55.svg"),
        "Fig. 20: right front input, 55 N/mm",
        &s,
    );
    // Fig. 21: damping on/off, centroid (and the front-right point).
    let undamped = curves_of(
        "models/six_by_six_undamped.toml",
        &[],
        "fr_rotor_z",
        &["acc_centroid.z", "acc_rf.z"],
        &freqs,
    );
    let damped = &summary[2].2;
    plot(
        &out.join("fig21_fr_rotor_z_damping.svg"),
        "Fig. 21: right front input, with and without suspension damping",
        &[
            (
                "centroid, damped".into(),
                &damped.freqs[..],
                &damped.db[4][..],
            ),
            (
                "centroid, undamped".into(),
                &undamped.freqs[..],
                &undamped.db[0][..],
            ),
            (
                "right front, damped".into(),
                &damped.freqs[..],
                &damped.db[1][..],
            ),
            (
                "right front, undamped".into(),
                &undamped.freqs[..],
                &undamped.db[1][..],
            ),
        ],
    );
    // Fig. 22: 85 N/mm damped, centroid in 4–8 Hz.
    plot(
        &out.join("fig22_fr_rotor_z_85_centroid.svg"),
        "Fig. 22: right front input, 85 N/mm, damped: centroid",
        &[("centroid".into(), &damped.freqs[..], &damped.db[4][..])],
    );
    std::fs::write(out.join("transmissibility.csv"), csv).expect("csv");

    // Summary beside the paper's statements.
    println!("\nTransmissibility rotor → body (dB), 85 N/mm, damped:");
    println!(
        "{:<12} {:<16} {:>8} {:>16} {:>8} {:>14} {:>10}",
        "input", "output", "0.1 Hz", "peak 1-10 Hz", "4 Hz", "max >10 Hz", ">0 dB 1-10"
    );
    for (_, input, c) in &summary {
        for (o, p) in POINTS.iter().enumerate() {
            let (pk, fpk) = band_max(c, o, 1.0, 10.0);
            let (hi, _) = band_max(c, o, 10.0, 100.0);
            let above = c
                .freqs
                .iter()
                .zip(&c.db[o])
                .filter(|(f, d)| **f >= 1.0 && **f <= 10.0 && **d > 0.0)
                .count();
            let n = c.freqs.iter().filter(|f| **f >= 1.0 && **f <= 10.0).count();
            println!(
                "{:<12} {:<16} {:>8.2} {:>8.2} @{:>5.2} {:>8.2} {:>14.2} {:>5}/{:<4}",
                input,
                p,
                at(c, o, 0.1),
                pk,
                fpk,
                at(c, o, 4.0),
                hi,
                above,
                n
            );
        }
    }
    // The same inputs with the rotor's other five DOF free (only its centre
    // moves vertically as prescribed, as an ADAMS motion on one DOF).
    println!("\nThe same with the rotor's other five DOF free (inputs *_rotor_z_free), dB:");
    println!(
        "{:<16} {:<16} {:>8} {:>16} {:>8} {:>14}",
        "input", "output", "0.1 Hz", "peak 1-10 Hz", "4 Hz", "max >10 Hz"
    );
    for (fig, input, label) in [
        (16, "rr_rotor_z_free", "right rear"),
        (17, "mr_rotor_z_free", "right middle"),
        (18, "fr_rotor_z_free", "right front"),
    ] {
        let c = input_figure(
            &out,
            &freqs,
            fig,
            input,
            &format!("Fig. {fig}: input at the {label} rotor (other DOF free), 85 N/mm"),
        );
        for (o, p) in POINTS.iter().enumerate() {
            let (pk, fpk) = band_max(&c, o, 1.0, 10.0);
            let (hi, fhi) = band_max(&c, o, 10.0, 100.0);
            println!(
                "{:<16} {:<16} {:>8.2} {:>8.2} @{:>5.2} {:>8.2} {:>7.2} @{:>6.2}",
                input,
                p,
                at(&c, o, 0.1),
                pk,
                fpk,
                at(&c, o, 4.0),
                hi,
                fhi
            );
        }
    }
    // The paper's input (§4.1.2): the rotor's other five DOF free and "the
    // corresponding tire fixed to the ground" (its rim held at the static
    // pose; inputs *_rotor_z_tyre_fixed).
    println!(
        "\nThe paper's input: rotor's other DOF free, that rim fixed (inputs *_rotor_z_tyre_fixed), dB:"
    );
    println!(
        "{:<22} {:<16} {:>8} {:>16} {:>8} {:>20}",
        "input", "output", "0.1 Hz", "peak 1-10 Hz", "4 Hz", "max >10 Hz"
    );
    for (fig, input, label) in [
        (16, "rr_rotor_z_tyre_fixed", "right rear"),
        (17, "mr_rotor_z_tyre_fixed", "right middle"),
        (18, "fr_rotor_z_tyre_fixed", "right front"),
    ] {
        let c = input_figure(
            &out,
            &freqs,
            fig,
            input,
            &format!("Fig. {fig}: input at the {label} rotor (other DOF free, rim fixed), 85 N/mm"),
        );
        for (o, p) in POINTS.iter().enumerate() {
            let (pk, fpk) = band_max(&c, o, 1.0, 10.0);
            let (hi, fhi) = band_max(&c, o, 10.0, 100.0);
            println!(
                "{:<22} {:<16} {:>8.2} {:>8.2} @{:>5.2} {:>8.2} {:>11.2} @{:>6.2}",
                input,
                p,
                at(&c, o, 0.1),
                pk,
                fpk,
                at(&c, o, 4.0),
                hi,
                fhi
            );
        }
    }
    // The rotor's other five DOF are held by a prescribed motion, which pins
    // the body to the ground at that corner through the stiff bearing. For
    // contrast: the ratio of body to rotor acceleration when the same corner
    // is excited through its tyre by the road (rotor free).
    println!(
        "\nRatio body / rotor acceleration under road excitation of the same tyre (rotor free), dB:"
    );
    println!(
        "{:<12} {:<16} {:>8} {:>16} {:>8} {:>14}",
        "road input", "output", "0.1 Hz", "peak 1-10 Hz", "4 Hz", "max >10 Hz"
    );
    let mut ratio_csv = String::from("road_input,output,frequency_hz,db\n");
    for corner in ["rr", "mr", "fr"] {
        let rotor = format!("{corner}_rotor_acc.z");
        let mut outs: Vec<&str> = POINTS.to_vec();
        outs.push(&rotor);
        let c = curves(&[], &format!("{corner}_road"), &outs, &freqs);
        let ratio = Curves {
            freqs: c.freqs.clone(),
            db: (0..POINTS.len())
                .map(|o| {
                    c.db[o]
                        .iter()
                        .zip(&c.db[POINTS.len()])
                        .map(|(b, r)| b - r)
                        .collect()
                })
                .collect(),
        };
        for (o, p) in POINTS.iter().enumerate() {
            let (pk, fpk) = band_max(&ratio, o, 1.0, 10.0);
            let (hi, _) = band_max(&ratio, o, 10.0, 100.0);
            println!(
                "{:<12} {:<16} {:>8.2} {:>8.2} @{:>5.2} {:>8.2} {:>14.2}",
                format!("{corner}_road"),
                p,
                at(&ratio, o, 0.1),
                pk,
                fpk,
                at(&ratio, o, 4.0),
                hi
            );
            for (f, d) in ratio.freqs.iter().zip(&ratio.db[o]) {
                ratio_csv.push_str(&format!("{corner}_road,{p},{f:.6},{d:.4}\n"));
            }
        }
    }
    std::fs::write(out.join("ratio_road_input.csv"), ratio_csv).expect("csv");
    let cen = &summary[2].2;
    let (lo48, flo) = band_min(cen, 4, 4.0, 8.0);
    let (hi48, fhi) = band_max(cen, 4, 4.0, 8.0);
    println!(
        "\nFig. 22 (right front input, centroid, 4–8 Hz): {:.1} dB at 4 Hz, between {lo48:.1} dB ({flo:.2} Hz) and {hi48:.1} dB ({fhi:.2} Hz), {:.1} dB at 8 Hz; paper: −29.1 → −35.5 (4.2 Hz) → −29.0 (4.4 Hz) → −39.9 dB",
        at(cen, 4, 4.0),
        at(cen, 4, 8.0)
    );
    let red = |db: f64| 100.0 * (1.0 - 10f64.powf(db / 20.0));
    println!(
        "reduction 1 − |a_o/a_i| at the centroid (right front input): {:.1} % at 4 Hz, {:.1} % at 8 Hz, {:.1} % at 20 Hz (paper: 97–99 %)",
        red(at(cen, 4, 4.0)),
        red(at(cen, 4, 8.0)),
        red(at(cen, 4, 20.0))
    );
    println!("\nFig. 19 (right front input → centroid), stiffness sweep:");
    for (k, c) in ks.iter().zip(&sweep) {
        let (pk, fpk) = band_max(c, 0, 0.5, 10.0);
        println!(
            "  {k:>5} N/mm: peak {pk:.2} dB at {fpk:.2} Hz; 4 Hz {:.2} dB; 6 Hz {:.2} dB; 10 Hz {:.2} dB",
            at(c, 0, 4.0),
            at(c, 0, 6.0),
            at(c, 0, 10.0)
        );
    }
    println!(
        "\nSine dwells, 1 mm rotor displacement (right front input), time domain vs linear FRF [dB]:"
    );
    for (input, f) in [4.0, 10.0, 20.0, 50.0]
        .iter()
        .map(|f| ("fr_rotor_z", *f))
        .chain([10.0, 20.0, 50.0].iter().map(|f| ("fr_rotor_z_free", *f)))
    {
        let td = sine_dwell(input, &["acc_centroid.z", "acc_rf.z"], f, 1e-3);
        let lin = curves(&[], input, &["acc_centroid.z", "acc_rf.z"], &[f]);
        println!(
            "  {input:<15} {f:>5.1} Hz (rotor {:.2} g): centroid {:.2} (FRF {:.2}), right front {:.2} (FRF {:.2}); centroid reduction {:.1} %",
            1e-3 * (std::f64::consts::TAU * f).powi(2) / 9.81,
            td[0],
            lin.db[0][0],
            td[1],
            lin.db[1][0],
            100.0 * (1.0 - 10f64.powf(td[0] / 20.0))
        );
    }
    println!("\nFig. 21 (right front input), damping:");
    for (o, (name, d)) in [("centroid", 4usize), ("right front", 1usize)]
        .iter()
        .enumerate()
    {
        let (pd, fd) = band_max(damped, *d, 0.5, 10.0);
        let (pu, fu) = band_max(&undamped, o, 0.5, 10.0);
        println!(
            "  {name}: peak damped {pd:.2} dB at {fd:.2} Hz, undamped {pu:.2} dB at {fu:.2} Hz"
        );
    }
}

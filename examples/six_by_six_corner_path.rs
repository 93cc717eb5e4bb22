//! What carries the rotor's vertical motion to the corners of the
//! six-by-six car body above 10 Hz (Liu et al., Machines 2024, 12, 624,
//! §4.1.2: "each point is below −40 dB after 10 Hz").
//!
//! ```sh
//! cargo run --example six_by_six_corner_path [-- INPUT]
//! ```
//!
//! INPUT defaults to `fr_rotor_z_tyre_fixed` (the paper's input: the rotor
//! centre driven vertically, its other five DOF free, that rim held still).
//! Printed:
//!
//! 1. the three rotor inputs (other DOF held, free, free with the rim fixed)
//!    side by side: 20 lg |a_out/a_in| at 10, 20 and 50 Hz and the largest
//!    value above 10 Hz with its frequency, per Table 8 point;
//! 2. a modal decomposition of INPUT's FRF: with `A = V Λ V⁻¹` the state
//!    response is `Σ_k v_k (w_kᵀ F(ω)) / (jω − λ_k)` exactly, so each output
//!    splits into per-mode terms (plus the input's direct term); listed are
//!    the six car-body modes (below 6 Hz) together and the largest others;
//! 3. ablations of the excited corner (its strut spring, its damper), which
//!    show which force carries the response.

use emvib::linear::{frf, linearize, modal};
use num_complex::Complex64;
use rapier3d_f64::na::{DMatrix, DVector};
use std::path::Path;
use std::sync::Arc;

const POINTS: [&str; 5] = [
    "acc_rr.z",
    "acc_rf.z",
    "acc_lr.z",
    "acc_lf.z",
    "acc_centroid.z",
];

fn world(sets: &[String]) -> emvib::world::World {
    let m = Arc::new(
        emvib::model::load(Path::new("models/six_by_six.toml"), sets).expect("model loads"),
    );
    emvib::sim::prepare(m, true).expect("equilibrium").0
}

fn lin(
    sets: &[String],
    input: &str,
    outs: &[&str],
) -> (emvib::world::World, linearize::LinearModel) {
    let mut w = world(sets);
    let o: Vec<String> = outs.iter().map(|s| s.to_string()).collect();
    let lm = linearize::linearize(&mut w, &[input.to_string()], &o).expect("linearizes");
    (w, lm)
}

fn db(h: Complex64) -> f64 {
    20.0 * h.norm().max(1e-300).log10()
}

fn summary(label: &str, lm: &linearize::LinearModel, input: &str) {
    let hi = frf::log_grid(10.0, 100.0, 400);
    let r = frf::frf_fast(lm, input, &hi);
    for (o, p) in POINTS.iter().enumerate() {
        let d = r.db(o);
        let (k, mx) =
            d.iter().enumerate().fold(
                (0, f64::NEG_INFINITY),
                |a, (k, v)| if *v > a.1 { (k, *v) } else { a },
            );
        let at = |f: f64| {
            let k = hi
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1 - f).abs().total_cmp(&(b.1 - f).abs()))
                .unwrap()
                .0;
            d[k]
        };
        println!(
            "{label:<28} {p:<16} {:>8.2} {:>8.2} {:>8.2} {:>8.2} @{:>6.2} Hz",
            at(10.0),
            at(20.0),
            at(50.0),
            mx,
            hi[k]
        );
    }
}

fn main() {
    let input = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "fr_rotor_z_tyre_fixed".into());
    let corner = &input[..2];
    println!("1. Transmissibility [dB] above 10 Hz, three kinds of rotor input");
    println!(
        "{:<28} {:<16} {:>8} {:>8} {:>8} {:>17}",
        "input", "output", "10 Hz", "20 Hz", "50 Hz", "max > 10 Hz"
    );
    for kind in ["rotor_z", "rotor_z_free", "rotor_z_tyre_fixed"] {
        let name = format!("{corner}_{kind}");
        let (_, lm) = lin(&[], &name, &POINTS);
        summary(&name, &lm, &name);
    }

    // 2. Modal decomposition of INPUT's FRF.
    let (w, lm) = lin(&[], &input, &POINTS);
    let res = modal::modal(&w, &lm);
    let rr = lm.ncoords();
    let a = lm.a_matrix();
    let (vals, vecs) = modal::eigen(&a).expect("eigen");
    let n = 2 * rr;
    let v = DMatrix::from_fn(n, n, |i, j| vecs[j][i]);
    let winv = v.clone().try_inverse().expect("diagonalizable");
    let chol = lm.m.clone().cholesky().expect("mass matrix");
    let inp = &lm.inputs[0];
    let name_of = |lam: Complex64| -> String {
        let f = lam.norm() / std::f64::consts::TAU;
        res.modes
            .iter()
            .min_by(|x, y| {
                (x.frequency_hz - f)
                    .abs()
                    .total_cmp(&(y.frequency_hz - f).abs())
            })
            .map(|m| format!("{:.2} Hz {}", m.frequency_hz, m.description))
            .unwrap_or_default()
    };
    println!("\n2. Modal decomposition of {input} (complex terms, dB of |term|; exact sum = FRF)");
    for f in [10.0, 20.0, 50.0] {
        let om = std::f64::consts::TAU * f;
        let jw = Complex64::new(0.0, om);
        // F(ω): [0; M⁻¹ (B₀ + jωB₁ − ω²B₂)] per unit acceleration (× −1/ω²).
        let rhs_re = chol.solve(&(&inp.b0 - om * om * &inp.b2));
        let rhs_im = chol.solve(&(om * &inp.b1));
        let scale = Complex64::new(-1.0 / (om * om), 0.0);
        let mut fvec = DVector::<Complex64>::zeros(n);
        for i in 0..rr {
            fvec[rr + i] = Complex64::new(rhs_re[i], rhs_im[i]) * scale;
        }
        let coef = &winv * &fvec;
        for (o, p) in POINTS.iter().enumerate() {
            if *p != "acc_centroid.z" && *p != format!("acc_{}.z", corner_point(corner)) {
                continue;
            }
            // Output row in state space: (Cq + jωCv − ω²Ca) z.
            let row: Vec<Complex64> = (0..rr)
                .map(|i| {
                    Complex64::new(lm.cq[(o, i)] - om * om * lm.ca[(o, i)], om * lm.cv[(o, i)])
                })
                .collect();
            let direct = Complex64::new(inp.d0[o] - om * om * inp.d2[o], om * inp.d1[o]) * scale;
            let mut terms: Vec<(Complex64, Complex64)> = Vec::new();
            let mut total = direct;
            for k in 0..n {
                let yk: Complex64 = (0..rr).map(|i| row[i] * v[(i, k)]).sum::<Complex64>()
                    * coef[k]
                    / (jw - vals[k]);
                total += yk;
                terms.push((vals[k], yk));
            }
            // Pair conjugate terms into one per mode.
            let mut modes: Vec<(Complex64, Complex64)> = Vec::new();
            for (lam, y) in terms {
                let key = Complex64::new(lam.re, lam.im.abs());
                match modes
                    .iter_mut()
                    .find(|(l, _)| (l - key).norm() < 1e-6 * key.norm().max(1.0))
                {
                    Some(e) => e.1 += y,
                    None => modes.push((key, y)),
                }
            }
            let body: Complex64 = modes
                .iter()
                .filter(|(l, _)| l.norm() / std::f64::consts::TAU < 6.0)
                .map(|(_, y)| *y)
                .sum();
            let fe = frf::frf_fast(&lm, &input, &[f]).h[o][0];
            println!(
                "  {f:>5.1} Hz {p:<16} FRF {:>7.2} dB (sum of terms {:>7.2}); car-body modes (< 6 Hz) together {:>7.2} dB, direct {:>7.2} dB",
                db(fe),
                db(total),
                db(body),
                db(direct)
            );
            modes.sort_by(|a, b| b.1.norm().total_cmp(&a.1.norm()));
            for (lam, y) in modes
                .iter()
                .filter(|(l, _)| l.norm() / std::f64::consts::TAU >= 6.0)
                .take(4)
            {
                println!("      {:>7.2} dB  {}", db(*y), name_of(*lam));
            }
        }
    }

    // 3. Ablations at the excited corner.
    println!("\n3. Ablations of the excited corner ({corner}), input {input} [dB]");
    println!(
        "{:<28} {:<16} {:>8} {:>8} {:>8} {:>17}",
        "variant", "output", "10 Hz", "20 Hz", "50 Hz", "max > 10 Hz"
    );
    for (label, sets) in [
        ("as modelled", vec![]),
        (
            "strut spring k = 1 N/m",
            vec![format!("elements.{corner}_spring.stiffness=1")],
        ),
        (
            "strut damper c = 0",
            vec![format!("elements.{corner}_damper.damping=0")],
        ),
        (
            "spring and damper 0",
            vec![
                format!("elements.{corner}_spring.stiffness=1"),
                format!("elements.{corner}_damper.damping=0"),
            ],
        ),
    ] {
        let (_, lm) = lin(&sets, &input, &POINTS);
        summary(label, &lm, &input);
    }
}

/// Table 8 point nearest a corner: "rf" for fr, "rr" for rr, the middle
/// corners' side ("rf" for mr).
fn corner_point(corner: &str) -> &'static str {
    match corner {
        "rr" => "rr",
        "rl" => "lr",
        "fl" | "ml" => "lf",
        _ => "rf",
    }
}

//! Full-band time-domain check of the six-by-six transmissibility: H1 from a
//! simulated run with the rotor moved kinematically (periodic random
//! multisine, 1 mm RMS displacement) against the linear FRF, 0.1–100 Hz,
//! wherever the coherence exceeds 0.95 (the 1–100 Hz part is a test in
//! tests/six_by_six.rs).
//!
//! ```sh
//! cargo run --release --example six_by_six_verify [-- INPUT [RMS_M]]
//! ```
//!
//! INPUT: rr_rotor_z (default), mr_rotor_z or fr_rotor_z; RMS_M the rotor
//! displacement RMS (default 1e-5 m: the multisine's high lines would drive
//! the suspension's geometric nonlinearity into the small low-frequency body
//! response at millimetre levels, see models/six_by_six.md). Below 1 Hz the
//! analysis segment is 4/f_lo = 40 s, so one check simulates 120 s.

use std::path::Path;
use std::sync::Arc;

fn main() {
    let input = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "rr_rotor_z".into());
    let rms: f64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().expect("RMS_M is a number"))
        .unwrap_or(1e-5);
    let m = Arc::new(emvib::model::load(Path::new("models/six_by_six.toml"), &[]).expect("model"));
    let outs: Vec<String> = [
        "acc_rr.z",
        "acc_rf.z",
        "acc_lr.z",
        "acc_lf.z",
        "acc_centroid.z",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let t0 = std::time::Instant::now();
    let r = emvib::linear::verify::verify_at(m, &input, &outs, 0.1, 100.0, 80.0, 3, Some(rms))
        .expect("verify");
    println!(
        "{input} at {rms:e} m RMS: {:.0} s simulated in {:.1} s wall, H1 at {} Hz sampling:",
        r.simulated_s,
        t0.elapsed().as_secs_f64(),
        r.fs_hz
    );
    for (o, (d, f, n)) in r.outputs.iter().zip(&r.worst) {
        let below1 = r
            .freqs_hz
            .iter()
            .zip(&r.coherence[outs.iter().position(|x| x == o).unwrap()])
            .filter(|(f, c)| **f >= 0.1 && **f < 1.0 && **c > 0.95)
            .count();
        println!(
            "  {o:<16} largest |ΔdB| {d:.3} at {f:.2} Hz over {n} coherent frequencies ({below1} of them below 1 Hz): {}",
            if *n > 0 && *d <= 1.0 { "ok" } else { "DIFFERS" }
        );
    }
}

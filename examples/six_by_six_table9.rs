//! Table 9 of Liu et al. 2024 (§4.3): peak and RMS vertical acceleration at
//! the five body points of Table 8 on random roads (class C at 10 and 30 m/s,
//! class E at 10 m/s; 10 s), beside the paper's values, with the ISO 2631-1
//! W_k-weighted RMS at the centroid and the driver's seat and the RMS ratio
//! body centroid / rotor (the "multi-stage vibration reduction").
//!
//! ```sh
//! cargo run --release --example six_by_six_table9 [-- independent] [-- seed N]
//! ```
//!
//! `independent`: independent left and right tracks instead of the paper's
//! one profile for both sides. Each case is `emvib ride` on
//! models/six_by_six_road_{c10,c30,e10}.toml.

use std::path::Path;
use std::sync::Arc;

/// (class, speed, position, peak, RMS) of the paper's Table 9.
const PAPER: [(&str, u32, &str, f64, f64); 15] = [
    ("C", 10, "Centroid", 1.671, 0.619),
    ("C", 10, "RR", 6.180, 1.750),
    ("C", 10, "RF", 6.550, 1.995),
    ("C", 10, "LR", 6.977, 2.075),
    ("C", 10, "LF", 6.369, 1.837),
    ("C", 30, "Centroid", 6.673, 2.399),
    ("C", 30, "RR", 11.082, 3.781),
    ("C", 30, "RF", 10.612, 3.641),
    ("C", 30, "LR", 12.103, 4.113),
    ("C", 30, "LF", 12.286, 3.539),
    ("E", 10, "Centroid", 12.291, 2.970),
    ("E", 10, "RR", 33.973, 8.802),
    ("E", 10, "RF", 34.871, 9.917),
    ("E", 10, "LR", 42.979, 10.463),
    ("E", 10, "LF", 40.914, 8.729),
];

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let independent = args.iter().any(|a| a == "independent");
    let seed = args
        .iter()
        .position(|a| a == "seed")
        .and_then(|i| args.get(i + 1))
        .map(|s| s.parse::<u64>().expect("seed is an integer"))
        .unwrap_or(1);
    let channels: Vec<String> = [
        "acc_centroid.z",
        "acc_rr.z",
        "acc_rf.z",
        "acc_lr.z",
        "acc_lf.z",
        "acc_driver.z",
        "rr_rotor_acc.z",
        "fr_rotor_acc.z",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    println!(
        "Table 9 beside emvib (10 s, seed {seed}, left/right {}):",
        if independent {
            "independent"
        } else {
            "identical"
        }
    );
    println!(
        "{:<6} {:>5} {:<9} {:>12} {:>12} {:>12} {:>12}",
        "class", "m/s", "position", "peak paper", "peak emvib", "RMS paper", "RMS emvib"
    );
    for (file, class, speed) in [("c10", "C", 10), ("c30", "C", 30), ("e10", "E", 10)] {
        let mut sets = vec![format!("road.profile.seed={seed}")];
        if independent {
            sets.push("road.profile.left_right=independent".into());
        }
        let m = Arc::new(
            emvib::model::load(
                Path::new(&format!("models/six_by_six_road_{file}.toml")),
                &sets,
            )
            .expect("model loads"),
        );
        let r = emvib::sim::ride::ride(m, &channels, 0.0, true).expect("run");
        for (k, pos) in ["Centroid", "RR", "RF", "LR", "LF"].iter().enumerate() {
            let p = PAPER
                .iter()
                .find(|p| p.0 == class && p.1 == speed && p.2 == *pos)
                .expect("paper row");
            let c = &r.channels[k];
            println!(
                "{:<6} {:>5} {:<9} {:>12.3} {:>12.3} {:>12.3} {:>12.3}",
                class, speed, pos, p.3, c.peak, p.4, c.rms
            );
        }
        let ch = |n: &str| r.channels.iter().find(|c| c.name == n).expect("channel");
        let (cen, drv) = (ch("acc_centroid.z"), ch("acc_driver.z"));
        let (rr, fr) = (ch("rr_rotor_acc.z"), ch("fr_rotor_acc.z"));
        println!(
            "       W_k RMS: centroid {:.3}, driver {:.3} m/s²; rotor RMS rr {:.2}, fr {:.2} m/s² → centroid/rotor {:.1} % ({:.1} % reduction); {:.1} s in {:.1} s wall, loop gap {:.1e}",
            cen.weighted_rms.unwrap_or(f64::NAN),
            drv.weighted_rms.unwrap_or(f64::NAN),
            rr.rms,
            fr.rms,
            100.0 * cen.rms / fr.rms,
            100.0 * (1.0 - cen.rms / fr.rms),
            r.simulated_s,
            r.wall_s,
            r.max_loop_error
        );
    }
}

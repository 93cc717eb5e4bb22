//! Six-by-six vehicle timings (`cargo bench --bench six_by_six`): the 10 s
//! class C road run at 30 m/s (dt = 2e-4 s, models/six_by_six_road_c30.toml) in the three joint layouts —
//! default (small multibodies, ball joints and top mounts as loop joints),
//! one multibody (top mounts only) and maximal coordinates (every joint a
//! loop joint) — with wall and CPU time, real-time factor, the largest loop
//! gap and the body RMS accelerations against the one-multibody run; and the
//! modal analysis of the full model (equilibrium + linearization + eigen).
//!
//! `cargo bench --bench six_by_six -- quick` runs 2 s instead of 10 s.

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

fn cpu_s() -> f64 {
    // Process CPU time (user + system) from getrusage.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let dur = if quick { 2.0 } else { 10.0 };
    let channels: Vec<String> = [
        "acc_centroid.z",
        "acc_rr.z",
        "acc_rf.z",
        "acc_lr.z",
        "acc_lf.z",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut reference: Option<Vec<f64>> = None;
    for (label, file) in [
        (
            "one multibody (tree)",
            "models/six_by_six_tree_road_c30.toml",
        ),
        ("default", "models/six_by_six_road_c30.toml"),
        (
            "maximal coordinates",
            "models/six_by_six_maximal_road_c30.toml",
        ),
    ] {
        let sets = vec![format!("scenario.duration={dur}")];
        let m = Arc::new(emvib::model::load(Path::new(file), &sets).unwrap());
        let c0 = cpu_s();
        let t0 = Instant::now();
        let r = emvib::sim::ride::ride(m, &channels, 0.0, true).unwrap();
        let (wall, cpu) = (t0.elapsed().as_secs_f64(), cpu_s() - c0);
        let rms: Vec<f64> = r.channels.iter().map(|c| c.rms).collect();
        let dev = reference.as_ref().map(|r0| {
            rms.iter()
                .zip(r0)
                .map(|(a, b)| (a - b).abs() / b)
                .fold(0.0f64, f64::max)
        });
        println!(
            "{label:<22} {dur} s road run: stepping {:.2} s wall (RTF {:.2}); whole run incl. equilibrium {wall:.2} s wall, {cpu:.2} s CPU (RTF {:.2} by CPU); {:.1} µs/step; loop gap {:.1e}; centroid RMS {:.4} m/s²{}",
            r.wall_s,
            r.simulated_s / r.wall_s,
            r.simulated_s / cpu,
            r.wall_s / r.steps as f64 * 1e6,
            r.max_loop_error,
            rms[0],
            dev.map(|d| format!(
                "; largest RMS difference to the tree run {:.2} %",
                100.0 * d
            ))
            .unwrap_or_default()
        );
        if reference.is_none() {
            reference = Some(rms);
        }
    }
    // Modal analysis of the full model.
    let m = Arc::new(emvib::model::load(Path::new("models/six_by_six.toml"), &[]).unwrap());
    let t0 = Instant::now();
    let (mut w, _, _) = emvib::sim::prepare(m, true).unwrap();
    let t_prep = t0.elapsed().as_secs_f64();
    let lm = emvib::linear::linearize(&mut w, &[], &[]).unwrap();
    let t_lin = t0.elapsed().as_secs_f64();
    let res = emvib::linear::modal::modal(&w, &lm);
    let t_all = t0.elapsed().as_secs_f64();
    println!(
        "modal analysis ({} DOF, {} modes): equilibrium + step check {t_prep:.3} s, linearize {:.3} s, eigen {:.3} s, total {t_all:.3} s",
        lm.ncoords(),
        res.modes.len(),
        t_lin - t_prep,
        t_all - t_lin
    );
}

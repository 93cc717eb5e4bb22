//! DTC on the vehicle at steady state (motor bogie on a rolling rig at 2360 rpm, 600 N m per motor, two motors per inverter): the sampled flux and torque estimates stay within their hysteresis bands plus the largest change one sampling period allows, and the motor torque spectrum carries the 6th and 12th electrical orders.

mod metro_common;

use metro_common::*;

/// Hann-windowed one-sided amplitude spectrum of `x` minus its mean (one
/// segment over the whole record, the signal toolkit's).
fn amplitude_spectrum(x: &[f64]) -> Vec<f64> {
    use emvib::signal::psd::{WelchConfig, amplitude_spectrum};
    amplitude_spectrum(x, 1.0, &WelchConfig::hann(x.len()))
        .unwrap()
        .amplitude
}

/// (peak within ±2 bins of h f1, median over [h − ½, h + ½] f1 without ±4 bins).
fn order(amp: &[f64], df: f64, f1: f64, h: f64) -> (f64, f64) {
    emvib::signal::psd::line_and_background(amp, df, h * f1, f1).unwrap()
}

#[test]
fn dtc_bands_and_torque_orders_on_the_vehicle() {
    let t_ref = 600.0;
    let sets = [
        "railway.rig_speed_kmh=59.6",
        "elements.drive_1.reference={type=\"torque\",torque_nm=600.0}",
        "switches.track=false",
    ];
    // 3.3 s after the start-up: 0.31 Hz bins, so that the lines stand out of
    // the broadband hysteresis ripple (see the detection criterion below).
    let ch = run("models/metro_bogie_rig.toml", &sets, 3.4, &[]);
    let skip = 0.1;
    let k0 = (skip * 10_000.0) as usize;
    let get = |n: &str| &ch[&format!("drive_1.{n}")].x[k0..];
    // Drive preset (Appendix II) as in models/metro_bogie_rig.toml.
    let (vdc, ts, r_s, r_r, np) = (1500.0, 25e-6, 0.111, 0.099, 2.0);
    let (lss, lsr, lm) = (1.511e-3, 1.511e-3, 45.03e-3);
    let (ls, lr) = (lm + lss, lm + lsr);
    let sigma = 1.0 - lm * lm / (ls * lr);
    let (flux_band, torque_band) = (0.01, 10.0);
    // Largest magnitudes seen (both motors).
    let mut i_s: f64 = 0.0;
    let mut psi_s: f64 = 0.0;
    let mut psi_r: f64 = 0.0;
    let mut w: f64 = 0.0;
    for k in 1..=2 {
        let (a, b, c) = (
            get(&format!("i_a_{k}")),
            get(&format!("i_b_{k}")),
            get(&format!("i_c_{k}")),
        );
        for j in 0..a.len() {
            i_s = i_s.max((a[j] * a[j] + b[j] * b[j] + c[j] * c[j]).sqrt());
        }
        psi_s = psi_s.max(
            get(&format!("flux_s_{k}"))
                .iter()
                .fold(0.0, |m: f64, v| m.max(*v)),
        );
        psi_r = psi_r.max(
            get(&format!("flux_r_{k}"))
                .iter()
                .fold(0.0, |m: f64, v| m.max(*v)),
        );
        w = w.max(
            get(&format!("speed_{k}"))
                .iter()
                .fold(0.0, |m: f64, v| m.max(v.abs())),
        );
    }
    // |i_r| ≤ (|ψ_r| + (L_m/L_s)|ψ_s|)/(σ L_r).
    let i_r = (psi_r + lm / ls * psi_s) / (sigma * lr);
    // One period's largest changes (as the DTC law's band test):
    // |Δψ̂| ≤ T_s (U + R_s I_s), |ΔT| ≤ T_s n_p (|ψ̇_s| I_s + |ψ_s| |i̇_s|).
    let u = (2.0f64 / 3.0).sqrt() * vdc;
    let dpsi_dt = u + r_s * i_s;
    let di_dt = (dpsi_dt + lm / lr * (r_r * i_r + np * w * psi_r)) / (sigma * ls);
    let (d_psi, d_t) = (ts * dpsi_dt, ts * np * (dpsi_dt * i_s + psi_s * di_dt));
    let (fe, fr, te) = (get("flux_est"), get("flux_ref"), get("torque_est"));
    let mut worst_flux: f64 = 0.0;
    let (mut t_lo, mut t_hi) = (f64::MAX, f64::MIN);
    for j in 0..fe.len() {
        worst_flux = worst_flux.max((fe[j] - fr[j]).abs());
        t_lo = t_lo.min(te[j]);
        t_hi = t_hi.max(te[j]);
    }
    eprintln!(
        "flux ref {:.4} Wb: |est − ref| ≤ {worst_flux:.4} (bound {:.4}); torque est in [{t_lo:.1}, {t_hi:.1}] (bound [{:.1}, {:.1}]); rotor {:.1} rpm",
        fr[0],
        flux_band + d_psi,
        t_ref - torque_band - d_t,
        t_ref + d_t,
        w * 30.0 / std::f64::consts::PI
    );
    assert!(get("torque_ref").iter().all(|&t| t == t_ref));
    assert!(worst_flux <= flux_band + d_psi);
    assert!(t_lo >= t_ref - torque_band - d_t && t_hi <= t_ref + d_t);
    // Torque spectrum: step-mean torque of motor 1 at 10 kHz.
    let tq = get("torque_1");
    let n = tq.len();
    let amp = amplitude_spectrum(tq);
    let df = 10_000.0 / n as f64;
    let f1 = get("stator_frequency").iter().sum::<f64>() / n as f64;
    let mut line = String::new();
    for h in [1.0, 5.0, 6.0, 7.0, 11.0, 12.0, 13.0, 18.0] {
        let (pk, bg) = order(&amp, df, f1, h);
        line += &format!(
            " order {h}: {pk:.3} N m at {:.1} Hz ({:.1}x background)",
            h * f1,
            pk / bg
        );
    }
    eprintln!("{line}");
    // Detection: peak ≥ 5 × the median of the neighbouring bins. Hann
    // amplitudes of a broadband background are Rayleigh distributed, so a
    // bin exceeds 5 × their median with probability exp(−(5·1.177)²/2) ≈ 3e-8.
    for h in [6.0, 12.0] {
        let (pk, bg) = order(&amp, df, f1, h);
        assert!(pk >= 5.0 * bg && pk >= 0.1, "order {h}: {pk} vs {bg}");
    }
    eprintln!("f1 {f1:.2} Hz, {df:.2} Hz bins:{line}");
    // The 6th-order torque comes from the 5th and 7th current harmonics
    // (and the 12th from the 11th and 13th) acting with the fundamental flux.
    let ia = amplitude_spectrum(get("i_a_1"));
    let mut cur = String::new();
    for h in [1.0, 5.0, 7.0, 11.0, 13.0] {
        let (pk, bg) = order(&ia, df, f1, h);
        cur += &format!(" {h}: {pk:.2} A ({:.0}x)", pk / bg);
        if h == 5.0 || h == 7.0 {
            assert!(pk >= 5.0 * bg, "current harmonic {h}: {pk} vs {bg}");
        }
    }
    eprintln!("phase current harmonics (peak):{cur}");
}

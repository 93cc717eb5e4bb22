//! The car body's low-frequency (0.5–100 Hz) vertical and lateral accelerations change little (RMS within 10 %) with and without traction force, as the paper reports: same track, same start, drives on (uniform speed) or switched off (coasting with the drive line turning freely). The longitudinal RMS is reported: the speed loop damps the longitudinal modes (its proportional gain acts like a ~21 kN s/m damper per motor at the wheels), so it is lower with traction.

mod metro_common;

use metro_common::*;

/// RMS over 0.5–100 Hz of the samples after `skip` s (from the Welch PSD).
fn band_rms(t: &Trace, skip: f64) -> f64 {
    let p = psd(t, skip, 2500);
    let df = p.df_hz();
    p.freqs_hz
        .iter()
        .zip(&p.density)
        .filter(|(f, _)| **f >= 0.5 && **f < 100.0)
        .map(|(_, d)| d * df)
        .sum::<f64>()
        .sqrt()
}

#[test]
fn car_body_low_frequency_response_with_and_without_traction() {
    let chans = [
        "car_centre_acc.x",
        "car_centre_acc.y",
        "car_centre_acc.z",
        "drive_1.torque_1",
    ];
    let (dur, skip) = (2.5, 1.0);
    let on = run("models/metro_car.toml", &[], dur, &chans);
    let off = run(
        "models/metro_car.toml",
        &["switches.traction=false"],
        dur,
        &chans,
    );
    let t_on = mean_after(&on["drive_1.torque_1"], skip);
    let t_off = mean_after(&off["drive_1.torque_1"], skip);
    eprintln!("mean motor torque: traction {t_on:.1} N m, coasting {t_off:.1} N m");
    assert!(t_on > 10.0 && t_off == 0.0);
    for c in ["car_centre_acc.z", "car_centre_acc.y", "car_centre_acc.x"] {
        let (a, b) = (band_rms(&on[c], skip), band_rms(&off[c], skip));
        eprintln!(
            "{c}: 0.5-100 Hz RMS {a:.4e} m/s2 with traction, {b:.4e} without: ratio {:.3}",
            a / b
        );
        assert!(a > 0.0 && b > 0.0);
        if !c.ends_with(".x") {
            assert!((a / b - 1.0).abs() < 0.1, "{c}: ratio {}", a / b);
        }
    }
}

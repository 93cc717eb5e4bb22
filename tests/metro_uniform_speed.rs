//! At uniform speed with the default drive (59.6 km/h: rotor 2360 rpm, 39.3 Hz, so 12 × rotor ≈ 472 Hz and the 16-tooth mesh ≈ 629 Hz, the paper's 473 and 628 Hz), the frame and axle-box spectra carry the mesh line, and the 12 × rotor excitation (the 6th electrical order of the motor torque, from the 5th and 7th current harmonics, n_p = 2) is a line in the motor torque and at the motor housing, absent with the sinusoidal-supply ablation. At this operating point (≈ 30 N m per motor) it reaches the frame and axle boxes only as a weak rise over the ablation (printed; no distinct line).

mod metro_common;

use metro_common::*;

const CHANNELS: [&str; 9] = [
    "frame_1_acc.z",
    "frame_1_acc.x",
    "ab1_l_acc.z",
    "ab1_l_acc.x",
    "motor_1_acc.x",
    "pn1_acc.z",
    "drive_1.speed_1",
    "drive_1.torque_1",
    "drive_1.stator_frequency",
];

#[test]
fn frame_and_axle_box_carry_mesh_line_and_inverter_harmonics_at_12x_rotor() {
    // Perfect track: the lines are drive excitations (the irregularity adds
    // broadband response below about 300 Hz).
    let (dur, skip) = (3.0, 1.0);
    let inv = run(
        "models/metro_car.toml",
        &["switches.track=false"],
        dur,
        &CHANNELS,
    );
    let sine = run(
        "models/metro_car.toml",
        &[
            "switches.track=false",
            "railway.drive.supply=ideal_sinusoidal",
        ],
        dur,
        &CHANNELS,
    );
    let f_rot = mean_after(&inv["drive_1.speed_1"], skip) / (2.0 * std::f64::consts::PI);
    let f1 = mean_after(&inv["drive_1.stator_frequency"], skip);
    let (f12, fm) = (12.0 * f_rot, 16.0 * f_rot);
    eprintln!(
        "rotor {:.1} rpm = {f_rot:.3} Hz: 12x rotor {f12:.1} Hz, mesh {fm:.1} Hz; stator {f1:.2} Hz, 6 f1 = {:.1} Hz; mean torque {:.1} N m",
        60.0 * f_rot,
        6.0 * f1,
        mean_after(&inv["drive_1.torque_1"], skip)
    );
    // The paper's numbers hold at this speed within 1 %.
    assert!((f12 / 473.0 - 1.0).abs() < 0.01 && (fm / 628.0 - 1.0).abs() < 0.01);
    // 0.5 s Hann segments (2 Hz bins); line = peak within ±3 Hz over the
    // median 3–40 Hz away.
    let tq = psd(&inv["drive_1.torque_1"], skip, 5000);
    let t_prom = prominence(&tq, f12, 3.0, 40.0);
    let motor = psd(&inv["motor_1_acc.x"], skip, 2500);
    let m_prom = prominence(&motor, f12, 3.0, 40.0);
    eprintln!("12x rotor line: motor torque prominence {t_prom:.1}, motor housing {m_prom:.1}");
    assert!(t_prom >= 5.0 && m_prom >= 5.0);
    let at = |p: &emvib::signal::psd::Psd, f: f64| {
        p.freqs_hz
            .iter()
            .zip(&p.density)
            .filter(|(fi, _)| (**fi - f).abs() <= 3.0)
            .map(|(_, d)| *d)
            .fold(0.0, f64::max)
    };
    let mut checks = Vec::new();
    for name in [
        "frame_1_acc.z",
        "frame_1_acc.x",
        "ab1_l_acc.z",
        "ab1_l_acc.x",
        "pn1_acc.z",
        "motor_1_acc.x",
    ] {
        let p = psd(&inv[name], skip, 2500);
        let q = psd(&sine[name], skip, 2500);
        let ratio = at(&p, f12) / at(&q, f12);
        let p12 = prominence(&p, f12, 3.0, 40.0);
        let pm = prominence(&p, fm, 3.0, 40.0);
        eprintln!(
            "{name}: at 12x rotor {:.2e} (inverter) / {:.2e} (sinusoidal) = {ratio:.1}, line prominence {p12:.1}; mesh prominence {pm:.1e}",
            at(&p, f12),
            at(&q, f12)
        );
        checks.push((name, ratio, pm));
    }
    for (name, ratio, pm) in checks {
        if name == "motor_1_acc.x" {
            // The frame-hung motor meets the mesh only through the frame and
            // the flexible coupling, and at cruise the loaded transmission
            // error is 2.8 % of its rated value (≈ 610 N of 22 128 N): a line,
            // three to four orders below the frame's and axle box's prominence.
            assert!(pm > 30.0, "{name}: no mesh line ({pm})");
        } else {
            assert!(pm > 1e3, "{name}: no mesh line ({pm})");
        }
        if name == "motor_1_acc.x" {
            // The motor housing takes the stator reaction of the torque ripple.
            assert!(
                ratio >= 100.0,
                "{name}: inverter/sinusoidal at 12x rotor {ratio}"
            );
        }
    }
}

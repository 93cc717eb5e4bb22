//! Gear mesh at constant speed: the axle-box vertical spectrum peaks at the mesh frequency z_p·f_pinion, and the peak moves with speed in proportion (motor bogie on a rolling rig, constant torque, ideal-torque supply so that no supply harmonic is present).

mod metro_common;

use metro_common::*;

#[test]
fn axle_box_peak_at_mesh_frequency_moves_with_speed() {
    let (zg, r0) = (101.0, 0.423);
    let mut peaks = Vec::new();
    for v_kmh in [40.0, 59.6] {
        let rig = format!("railway.rig_speed_kmh={v_kmh}");
        let sets = [
            rig.as_str(),
            "railway.drive.supply=ideal_torque",
            "elements.drive_1.reference={type=\"torque\",torque_nm=300.0}",
            "switches.track=false",
        ];
        let ch = run(
            "models/metro_bogie_rig.toml",
            &sets,
            0.6,
            &["ab1_l_acc.z", "ab2_r_acc.z", "mesh_1.mesh_frequency"],
        );
        // Mesh frequency from the pinion speed (element output) and from the
        // rig speed by kinematics: z_g V / (2π r₀).
        let f_meas = mean_after(&ch["mesh_1.mesh_frequency"], 0.1);
        let f_kin = zg * v_kmh / 3.6 / (2.0 * std::f64::consts::PI * r0);
        for name in ["ab1_l_acc.z", "ab2_r_acc.z"] {
            let p = psd(&ch[name], 0.1, 1024);
            let (f_pk, _) = peak_in(&p, 200.0, 1500.0);
            let prom = prominence(&p, f_meas, 1.5 * p.df_hz(), 60.0);
            eprintln!(
                "{v_kmh} km/h {name}: mesh {f_meas:.1} Hz (kinematic {f_kin:.1}), spectrum peak {f_pk:.1} Hz, prominence {prom:.0}, bin {:.2} Hz",
                p.df_hz()
            );
            assert!((f_pk - f_meas).abs() <= 1.5 * p.df_hz());
            assert!(prom > 30.0);
            if name == "ab1_l_acc.z" {
                peaks.push(f_pk);
            }
        }
        assert!((f_meas / f_kin - 1.0).abs() < 5e-3);
    }
    // The peak follows the speed: 59.6/40 within one bin at each speed.
    let ratio = peaks[1] / peaks[0];
    eprintln!("peak ratio {ratio:.4}, speed ratio {:.4}", 59.6 / 40.0);
    assert!((ratio - 59.6 / 40.0).abs() < 0.02);
}

//! Gear mesh at constant speed: the axle-box vertical spectrum peaks at the mesh frequency z_p·f_pinion, the peak moves with speed in proportion, and the mesh line is proportional to the transmitted tooth force (motor bogie on a rolling rig, constant torque, ideal-torque supply so that no supply harmonic is present).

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

/// With the loaded transmission error (shipped), the axle-box mesh line is
/// proportional to the tooth force the mesh transmits: the mechanism of the
/// paper's weaker mesh line when coasting (Figs. 8, 12).
#[test]
fn axle_box_mesh_line_is_proportional_to_transmitted_load() {
    let mut rows = Vec::new();
    for torque in [0.0, 100.0, 300.0] {
        let reference =
            format!("elements.drive_1.reference={{type=\"torque\",torque_nm={torque}}}");
        let sets = [
            "railway.rig_speed_kmh=59.6",
            "railway.drive.supply=ideal_torque",
            reference.as_str(),
            "switches.track=false",
            "sensors.mesh_1.outputs=[\"mesh_frequency\",\"load\"]",
        ];
        let ch = run(
            "models/metro_bogie_rig.toml",
            &sets,
            0.6,
            &["ab1_l_acc.z", "mesh_1.mesh_frequency", "mesh_1.load"],
        );
        let fm = mean_after(&ch["mesh_1.mesh_frequency"], 0.1);
        let load = mean_after(&ch["mesh_1.load"], 0.1);
        let p = psd(&ch["ab1_l_acc.z"], 0.1, 1024);
        let (_, d) = peak_in(&p, fm - 1.5 * p.df_hz(), fm + 1.5 * p.df_hz());
        // Line amplitude ∝ √(peak density) at a fixed resolution.
        rows.push((torque, load, d.sqrt()));
        eprintln!(
            "{torque:5.0} N m: transmitted load {load:8.1} N, mesh {fm:.1} Hz, axle-box line √PSD {:.4e}",
            d.sqrt()
        );
    }
    let (_, l1, a1) = rows[1];
    let (_, l3, a3) = rows[2];
    let (_, l0, a0) = rows[0];
    // Linear response to an excitation ∝ load: amplitude ratio = load ratio.
    let expect = l3 / l1;
    eprintln!(
        "300/100 N m: amplitude ratio {:.3}, load ratio {expect:.3}; 0/300 N m: amplitude {:.3e}, load {:.3e}",
        a3 / a1,
        a0 / a3,
        (l0 / l3).abs()
    );
    assert!((a3 / a1 / expect - 1.0).abs() < 0.1);
    // Without torque the mesh transmits only the losses: under 1 % of the
    // 300 N m line.
    assert!(a0 / a3 < 0.01);
}

//! Four-hub EV on Table 1's bearing: the air gap's magnetic negative
//! stiffness k_mag (from the air-gap model of the description's own machine)
//! softens the rotor's support to k_b − k_mag, so a quasi-static change of the
//! tyre load moves the rotor relative to the stator by 1/(1 − k_mag/k_b)
//! times more with UMF than without; and the drive's ψ_f is the air-gap
//! model's.
//!
//! The launch test runs 0.5 s of the 0 → 65 km/h launch of
//! models/four_hub_ev.toml on a flat road (no road lines, only the load
//! transfer of the launch), once with UMF and once with `drive.umf=false`.

mod common;
use common::*;
use emvib::machines::airgap::{AirgapModel, MachineGeometry};
use emvib::machines::pmsm::PmsmDriveConfig;
use emvib::sensor::SensorSet;
use std::f64::consts::TAU;
use std::sync::Arc;

/// The drive data and air-gap machine of a description's `[drive]` table.
fn machine_of(path: &str) -> (PmsmDriveConfig, MachineGeometry, f64) {
    let m = emvib::model::load(&repo(path), &[]).unwrap();
    let d = m.desc.drive.as_ref().expect("[drive]");
    let cfg = d.pmsm.as_ref().expect("[drive.pmsm]").resolve().unwrap();
    let geo = d
        .airgap
        .as_ref()
        .expect("[drive.airgap]")
        .machine
        .resolve()
        .unwrap();
    // Radial bearing stiffness of the rear-left corner.
    let k_b = match m.desc.elements.get("bearing_rl") {
        Some(e) => bearing_radial_stiffness(e),
        None => panic!("no bearing_rl"),
    };
    (cfg, geo, k_b)
}

fn bearing_radial_stiffness(e: &emvib::force::registry::ElementDesc) -> f64 {
    match e.get::<emvib::machines::bearing::Bearing>() {
        Some(d) => d.radial_stiffness,
        None => panic!("bearing_rl is not a bearing"),
    }
}

/// Magnetic stiffness k_mag = dF_z,stator/de [N/m] at e = 0 with sinusoidal
/// currents i_d = 0, i_q = `i_q_pk` [A peak], averaged over one electrical
/// period (positive: destabilising, the gap's pull grows with e).
fn k_mag(model: &AirgapModel, pole_pairs: f64, i_q_pk: f64) -> f64 {
    let h = 1e-6;
    let n = 48;
    let mut k = 0.0;
    for j in 0..n {
        let th_e = TAU * j as f64 / n as f64;
        let th_m = th_e / pole_pairs;
        let i = |shift: f64| -i_q_pk * (th_e - shift).sin();
        let i_abc = [i(0.0), i(TAU / 3.0), i(-TAU / 3.0)];
        let up = model.evaluate(i_abc, th_m, h).unwrap().f_stator_z;
        let dn = model.evaluate(i_abc, th_m, -h).unwrap().f_stator_z;
        k += (up - dn) / (2.0 * h) / n as f64;
    }
    k
}

#[test]
fn the_450_nm_variants_keep_the_reference_machine_exactly() {
    // Written out in full, these files carry exactly the presets they used
    // to inherit, so their results (and tests/four_hub_ev_em.rs) are unchanged.
    for path in [
        "models/four_hub_ev_stiff_bearing.toml",
        "models/four_hub_ev_cruise.toml",
        "models/four_hub_ev_450nm_table1.toml",
    ] {
        let (cfg, geo, _) = machine_of(path);
        assert_eq!(cfg, PmsmDriveConfig::six_by_six_iwm(), "{path}");
        assert_eq!(geo, MachineGeometry::four_hub_ev_36s32p(), "{path}");
    }
}

#[test]
fn drive_flux_linkage_is_the_air_gap_models() {
    for path in [
        "models/four_hub_ev.toml",
        "models/four_hub_ev_stiff_bearing.toml",
        "models/four_hub_ev_cruise.toml",
    ] {
        let (cfg, geo, k_b) = machine_of(path);
        let am = AirgapModel::new(&geo).unwrap();
        let p = cfg.motor.pole_pairs as f64;
        let psi_gap = am.pm_flux_linkage();
        let rel = cfg.motor.psi_f / psi_gap - 1.0;
        let k0 = k_mag(&am, p, 0.0);
        // At the design torque: the sizing's peak (269.4 N m) for the sized
        // machine, the rated 450 N m for the reference machine.
        let t_design = if geo.stack_length_m < 0.05 {
            269.39
        } else {
            450.0
        };
        let i_design = t_design / (1.5 * p * cfg.motor.psi_f);
        let k1 = k_mag(&am, p, i_design);
        println!(
            "  k_mag at {t_design} N m ({:.1} A RMS) = {:.3} MN/m; k_b - k_mag = {:.3} / {:.3} MN/m",
            i_design / std::f64::consts::SQRT_2,
            k1 * 1e-6,
            (k_b - k0) * 1e-6,
            (k_b - k1) * 1e-6
        );
        println!(
            "{path}: l = {:.1} mm, psi_f drive {:.6} Wb, air gap {psi_gap:.6} Wb ({:+.3} %), \
             k_mag(0 A) = {:.3} MN/m, k_b = {:.2} MN/m",
            geo.stack_length_m * 1e3,
            cfg.motor.psi_f,
            100.0 * rel,
            k0 * 1e-6,
            k_b * 1e-6
        );
        // The sized machine takes ψ_f from this air-gap model (to 6 digits);
        // the 450 N m machine's drive ψ_f comes from its rated point (the
        // six-by-six paper's 450 N m at 57.7 A RMS), which its air-gap
        // geometry reproduces to 0.3 %.
        let tol = if geo.stack_length_m < 0.05 {
            1e-5
        } else {
            5e-3
        };
        assert!(rel.abs() < tol, "{path}: drive psi_f off by {rel:e}");
        assert!(k0 > 0.0);
    }
}

/// Window means of a launch on a flat road: eccentricity e − e_0 (ez_dyn),
/// tyre-load change F_z − F_z(0), rotor vertical acceleration, and i_q, per
/// corner (rear left, front left).
struct LaunchMeans {
    e: [f64; 2],
    dfz: [f64; 2],
    acc: [f64; 2],
    i_q: [f64; 2],
}

const T0: f64 = 0.2;
const T1: f64 = 0.6;

fn launch(umf: bool) -> LaunchMeans {
    // Flat road (the road's lines would only add noise to the quasi-static
    // load transfer), a 0.1 ms step (the PWM drive is event-driven and keeps
    // its own time; the rotor-on-bearing modes lie below 100 Hz) and no maps.
    let sets: Vec<String> = [
        "switches.road=false".to_string(),
        format!("drive.umf={umf}"),
        "scenario.dt=1e-4".into(),
        "scenario.output_rate_hz=10000".into(),
        "analysis.spectrograms={}".into(),
        format!("scenario.duration={T1}"),
    ]
    .into();
    let m = Arc::new(emvib::model::load(&repo("models/four_hub_ev.toml"), &sets).unwrap());
    let (mut w, _, _) = emvib::sim::prepare(m, true).unwrap();
    let mut sensors = SensorSet::new(&w).unwrap();
    let ch = |n: &str| {
        sensors
            .channels
            .iter()
            .position(|c| c.name == n)
            .unwrap_or_else(|| panic!("no channel {n}"))
    };
    let corners = ["rl", "fl"];
    let c_e: Vec<usize> = corners
        .iter()
        .map(|c| ch(&format!("ecc_{c}.ez_dyn")))
        .collect();
    let c_fz: Vec<usize> = corners
        .iter()
        .map(|c| ch(&format!("tyre_{c}.fz")))
        .collect();
    let c_a: Vec<usize> = corners
        .iter()
        .map(|c| ch(&format!("rotor_acc_{c}.z")))
        .collect();
    let c_i = ch("motor_rl.i_q");
    let c_i_fl = ch("motor_fl.i_q");
    let v0 = sensors.sample(&w);
    let fz0 = [v0[c_fz[0]], v0[c_fz[1]]];
    let n = (T1 / w.dt).round() as usize;
    let n0 = (T0 / w.dt).round() as usize;
    let mut r = LaunchMeans {
        e: [0.0; 2],
        dfz: [0.0; 2],
        acc: [0.0; 2],
        i_q: [0.0; 2],
    };
    let k = (n - n0) as f64;
    for step in 0..n {
        w.step().unwrap_or_else(|e| panic!("umf = {umf}: {e}"));
        let v = sensors.sample(&w);
        if step >= n0 {
            for j in 0..2 {
                r.e[j] += v[c_e[j]] / k;
                r.dfz[j] += (v[c_fz[j]] - fz0[j]) / k;
                r.acc[j] += v[c_a[j]] / k;
            }
            r.i_q[0] += v[c_i] / k;
            r.i_q[1] += v[c_i_fl] / k;
        }
    }
    r
}

#[test]
fn umf_amplifies_the_launch_eccentricity_by_the_static_estimate() {
    let (cfg, geo, k_b) = machine_of("models/four_hub_ev.toml");
    let am = AirgapModel::new(&geo).unwrap();
    let p = cfg.motor.pole_pairs as f64;
    let on = launch(true);
    let off = launch(false);
    // Rotor mass (Table 1: rotor and tyre) for the inertia share of the load.
    let m_r = 40.0;
    for (j, name) in ["rear left", "front left"].iter().enumerate() {
        // The air gap's stiffness at the window's mean current of this motor.
        let km = k_mag(&am, p, on.i_q[j]);
        let predicted = 1.0 / (1.0 - km / k_b);
        let c_on = on.e[j] / on.dfz[j];
        let c_off = off.e[j] / off.dfz[j];
        let ratio = c_on / c_off;
        let inertia = (m_r * on.acc[j] / on.dfz[j])
            .abs()
            .max((m_r * off.acc[j] / off.dfz[j]).abs());
        println!(
            "{name}: i_q {:.1} A, k_mag {:.3} MN/m of k_b {:.2} MN/m; dF_z on {:+.1} N, off {:+.1} N; \
             e on {:+.4} mm, off {:+.4} mm; compliance on {:.3e}, off {:.3e} m/N; \
             amplification {ratio:.3} vs 1/(1 - k_mag/k_b) = {predicted:.3} ({:+.2} %); \
             rotor inertia share of dF_z {:.2} %",
            on.i_q[j],
            km * 1e-6,
            k_b * 1e-6,
            on.dfz[j],
            off.dfz[j],
            on.e[j] * 1e3,
            off.e[j] * 1e3,
            c_on,
            c_off,
            100.0 * (ratio / predicted - 1.0),
            100.0 * inertia
        );
        // The bearing alone carries the load change without UMF.
        assert!(
            (c_off.abs() * k_b - 1.0).abs() < 0.03,
            "{name}: without UMF the compliance {c_off:e} m/N is not 1/k_b"
        );
        // Margin: the rotor's mean acceleration over the window (its
        // inertia force is part of the load the bearing does not see) is
        // checked below 2 % of the load change; the UMF's nonlinearity in ε
        // (ε = e/δ < 0.05 here) is below 0.3 %; the current ripple moves
        // k_mag by less than 1 %. 5 % covers their sum with a margin.
        assert!(inertia < 0.02, "{name}: rotor inertia share {inertia}");
        assert!(
            (ratio / predicted - 1.0).abs() < 0.05,
            "{name}: amplification {ratio} vs static estimate {predicted}"
        );
    }
}

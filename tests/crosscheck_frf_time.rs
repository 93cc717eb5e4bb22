//! Time-domain H1 estimates from simulated random excitation agree with the
//! linear FRF within 1 dB wherever the coherence exceeds 0.95 over 1–100 Hz,
//! for force, road-displacement and prescribed-motion (millimetre amplitude)
//! inputs (the body's other DOF held, or free), on the quarter car and on a
//! 16-DOF half-car rig.

mod common;
use common::*;
use std::sync::Arc;

fn check(model: &str, input: &str, outputs: &[&str]) {
    let m = Arc::new(emvib::model::load(&repo(model), &[]).unwrap());
    let outs: Vec<String> = outputs.iter().map(|s| s.to_string()).collect();
    let r = emvib::linear::verify::verify_at(m, input, &outs, 1.0, 100.0, 20.0, 11, None).unwrap();
    for (o, (d, f, n)) in r.outputs.iter().zip(&r.worst) {
        println!("{model} {input} → {o}: largest |ΔdB| {d:.3} at {f:.2} Hz over {n} frequencies");
        assert!(*n > 300, "too few coherent frequencies ({n})");
        assert!(*d < 1.0, "{o}: {d} dB at {f} Hz");
    }
}

#[test]
fn quarter_car_road_input() {
    check(
        "models/quarter_car.toml",
        "road",
        &["body_acc.z", "wheel_acc.z"],
    );
}

#[test]
fn half_car_rig_force_input() {
    check(
        "models/half_car_rig.toml",
        "body_force",
        &["body_front_acc.z", "rear_stator_acc.z", "pitch_acc.y"],
    );
}

#[test]
fn half_car_rig_road_input() {
    check(
        "models/half_car_rig.toml",
        "front_road",
        &["body_front_acc.z", "body_rear_acc.z", "front_stator_acc.z"],
    );
}

#[test]
fn half_car_rig_prescribed_rotor_motion() {
    check(
        "models/half_car_rig.toml",
        "rear_rotor_z",
        &["body_front_acc.z", "body_rear_acc.z", "rear_stator_acc.z"],
    );
}

#[test]
fn half_car_rig_prescribed_rotor_motion_other_dofs_free() {
    check(
        "models/half_car_rig.toml",
        "rear_rotor_z_free",
        &["body_front_acc.z", "body_rear_acc.z", "rear_stator_acc.z"],
    );
}

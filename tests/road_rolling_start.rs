//! The road vehicle's rolling start, computed from the model (the driver's
//! constant 40 km/h and each tyre's rolling radius), gives every body the
//! speed V and every wheel the spin V / r_e: the start that
//! `four_hub_ev_cruise.toml` used to type in by hand (11.1111 m/s,
//! 38.3142 rad/s), to the rounding of those figures.

use std::path::Path;
use std::sync::Arc;

#[test]
fn cruise_starts_rolling_at_the_driver_speed() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/four_hub_ev_cruise.toml");
    let m = Arc::new(emvib::model::load(&p, &[]).unwrap());
    let (w, _, _) = emvib::sim::prepare(m.clone(), true).unwrap();
    let v = 40.0 / 3.6;
    let r_e = 0.29;
    let slide = m.resolve_joint("x_slide", "test").unwrap();
    let qd = w.joint_states()[slide].qd[0];
    assert!((qd - v).abs() < 1e-9, "x_slide {qd}");
    // The figures typed in before, to their rounding.
    assert!((qd - 11.1111).abs() < 5e-5);
    for rotor in ["rotor_fl", "rotor_fr", "rotor_rl", "rotor_rr"] {
        let b = m.resolve_link(rotor, "test").unwrap().body;
        let s = w.body_states()[b];
        assert!((s.linvel.x - v).abs() < 1e-9, "{rotor}: {:?}", s.linvel);
        assert!(s.linvel.y.abs() < 1e-9 && s.linvel.z.abs() < 1e-9);
        assert!(
            (s.angvel.y - v / r_e).abs() < 1e-9,
            "{rotor}: {:?}",
            s.angvel
        );
        assert!((s.angvel.y - 38.3142).abs() < 5e-5);
        assert!(s.angvel.x.abs() < 1e-9 && s.angvel.z.abs() < 1e-9);
    }
    // Every other moving body travels at V without turning.
    for (b, s) in w.body_states().iter().enumerate().skip(1) {
        assert!(
            (s.linvel.x - v).abs() < 1e-9,
            "{}: {:?}",
            m.bodies[b].name,
            s.linvel
        );
    }
}

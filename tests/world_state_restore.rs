//! A complete saved world state (bodies, element internal states — drive
//! currents, PWM events, controller integrators, tyre relaxation, UMF — the
//! driver, inputs and road) restored mid-run reproduces the coupled
//! four-hub-motor EV run bit for bit.

use emvib::world::World;
use std::path::Path;
use std::sync::Arc;

/// Bits of every body state and every element output after each of `n` steps.
fn trace(w: &mut World, n: usize) -> Vec<u64> {
    let mut out = Vec::new();
    let mut vals = Vec::new();
    for _ in 0..n {
        w.step().unwrap();
        for s in w.body_states() {
            out.extend(s.pose.translation.to_array().map(f64::to_bits));
            out.extend(s.pose.rotation.to_array().map(f64::to_bits));
            out.extend(s.linvel.to_array().map(f64::to_bits));
            out.extend(s.angvel.to_array().map(f64::to_bits));
        }
        let v = w.view();
        for e in &w.elements {
            vals.clear();
            e.eval_outputs(&v, &mut vals);
            out.extend(vals.iter().map(|x| x.to_bits()));
        }
        out.extend(w.input_values.iter().map(|x| x.to_bits()));
    }
    out
}

#[test]
fn restored_state_reproduces_the_coupled_ev_run() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/four_hub_ev_cruise.toml");
    let m = Arc::new(emvib::model::load(&p, &[]).unwrap());
    let (mut w, _, _) = emvib::sim::prepare(m, true).unwrap();
    // Into the run: drives switching, tyres slipping, the driver integrating.
    trace(&mut w, 200);
    let saved = w.save_full_state();
    let first = trace(&mut w, 200);
    // Disturb everything a restore must put back, then restore.
    trace(&mut w, 50);
    w.restore_full_state(&saved);
    let second = trace(&mut w, 200);
    assert_eq!(first.len(), second.len());
    let diff = first.iter().zip(&second).position(|(a, b)| a != b);
    assert!(diff.is_none(), "runs differ first at value {diff:?}");
    // The restore is needed: the mechanical state alone does not reproduce it.
    let mech = w.save_state();
    let full = w.save_full_state();
    let a = trace(&mut w, 100);
    w.restore_full_state(&full);
    trace(&mut w, 30);
    w.restore_state(&mech);
    let b = trace(&mut w, 100);
    assert_ne!(a, b, "element states made no difference");
}

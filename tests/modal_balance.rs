//! The general eigen-solution terminates and is right on a badly scaled state matrix: a six-by-six variant (car-body inertias, centre-of-mass height and axle position inside the fit bounds of `examples/six_by_six_paper_fit.rs`) whose unbalanced state matrix made faer 0.24's Schur iteration loop; balanced, its modes come out and satisfy A v = λ v.

#[path = "../examples/shared/six_by_six_geometry.rs"]
#[allow(dead_code)]
mod geometry;

mod common;

use emvib::linear::{linearize, modal};
use num_complex::Complex64;
use rapier3d_f64::na::DVector;
use std::sync::Arc;
use std::sync::mpsc;
use std::time::Duration;

#[test]
fn eigen_of_an_unbalanced_six_by_six_state_matrix_terminates() {
    // The values at which the unbalanced solve did not return.
    let body = geometry::BodyParams {
        inertia: [1073.7934592423933, 10537.969066984027, 9483.249013296925],
        com_height: 0.969508786327919,
        axle_x: 1.3944771627030592,
        note: "eigen-solver regression case",
    };
    let dir = common::tmpdir("modal_balance");
    let toml = geometry::write_variant(
        &dir,
        "six_by_six_case",
        &common::repo("models/six_by_six.toml"),
        &body,
    )
    .unwrap();
    // At the static equilibrium (as `emvib modal` and the start-of-run step
    // check linearize it); a hang shows as a timeout (the balanced solve
    // takes milliseconds).
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let m = Arc::new(emvib::model::load(&toml, &[]).unwrap());
        let (mut w, _, _) = emvib::sim::prepare(m, true).unwrap();
        let lm = linearize::linearize(&mut w, &[], &[]).unwrap();
        let a = lm.a_matrix();
        let _ = tx.send((modal::eigen(&a), a));
    });
    let (res, a) = rx
        .recv_timeout(Duration::from_secs(120))
        .expect("equilibrium, step check and eigen-solution did not return within 120 s");
    let (vals, vecs) = res.expect("eigen-solution failed");
    let ac = a.map(|x| Complex64::new(x, 0.0));
    let scale = a.abs().max();
    let mut worst: f64 = 0.0;
    for (lam, v) in vals.iter().zip(&vecs) {
        let v = DVector::from_vec(v.clone());
        worst = worst.max((&ac * &v - v.map(|c| c * lam)).norm() / scale);
    }
    let slowest = vals.iter().map(|l| l.norm()).fold(f64::INFINITY, f64::min);
    eprintln!(
        "{} eigenvalues, slowest |λ| {slowest:.4} rad/s, worst residual |A v − λ v| / max|A| = {worst:.1e}",
        vals.len()
    );
    assert_eq!(vals.len(), a.nrows());
    assert!(worst < 1e-9);
}

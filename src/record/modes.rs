//! Recording of mode shapes: each mode is animated for two cycles (one cycle
//! per second of the `sim_time` timeline, mode k starting at t = 2(k−1) s) on
//! the 3D model, scaled so that the largest point displacement is 5 % of the
//! model's size; `modes/current` names the mode on screen.

use crate::error::Result;
use crate::linear::modal::ModalResult;
use crate::record::rerun_out::RerunWriter;
use crate::world::World;
use std::path::Path;

pub fn write_modes(path: &Path, w: &mut World, res: &ModalResult) -> Result<()> {
    let model = w.model.clone();
    let prov = model.provenance.lines();
    let rec = RerunWriter::create(path, &model, &prov, &[], &[])?;
    let saved = w.save_state();
    // Model size from the body positions at equilibrium.
    let ps: Vec<_> = w
        .body_states()
        .iter()
        .skip(1)
        .map(|s| s.pose.translation)
        .collect();
    let mut size: f64 = 0.0;
    for a in &ps {
        for b in &ps {
            size = size.max((*a - *b).length());
        }
    }
    let size = size.max(0.5);
    let frames = 24;
    for (k, m) in res.modes.iter().enumerate() {
        let peak = m
            .shape
            .iter()
            .fold(0.0f64, |x, c| x.max(c.norm()))
            .max(1e-12);
        let amp = 0.05 * size / peak;
        let t0 = 2.0 * k as f64;
        rec.stream().set_duration_secs("sim_time", t0);
        rec.stream()
            .log(
                "modes/current",
                &rerun::TextDocument::new(format!(
                    "mode {}: {:.4} Hz, zeta {:.4}\n{}",
                    m.index, m.frequency_hz, m.damping_ratio, m.description
                )),
            )
            .map_err(|e| crate::error::Error::output(path, e))?;
        for f in 0..2 * frames {
            let ph = std::f64::consts::TAU * f as f64 / frames as f64;
            let rot = num_complex::Complex64::from_polar(1.0, ph);
            let dq: Vec<f64> = m.shape.iter().map(|c| amp * (c * rot).re).collect();
            w.restore_state(&saved);
            w.displace(&dq);
            rec.log_poses(&model, t0 + f as f64 / frames as f64, w.body_states())?;
        }
    }
    w.restore_state(&saved);
    rec.finish()
}

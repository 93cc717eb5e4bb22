//! `emvib modal`: natural frequencies, damping ratios and mode shapes.
use super::{ModelArgs, load};
use crate::error::Result;
use crate::linear::{linearize, modal};
use crate::sim;
use std::path::PathBuf;

/// Natural frequencies, damping ratios and mode shapes at static equilibrium.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  emvib modal models/quarter_car.toml
  emvib modal models/six_by_six.toml --json > recordings/six_modes.json
  emvib modal models/quarter_car.toml --out recordings/qc_modes.rrd && rerun recordings/qc_modes.rrd

--json lists every mode with its shape in the generalized coordinates and the
motion of every body (translation [m], rotation vector [rad], complex).")]
pub struct ModalCmd {
    #[command(flatten)]
    pub m: ModelArgs,
    /// Print JSON (frequencies [Hz], damping ratios, energy shares, mode
    /// shapes per DOF and per body) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Recording animating each mode shape (two cycles per mode).
    #[arg(long, value_name = "FILE.rrd")]
    pub out: Option<PathBuf>,
    /// Linearize at the URDF pose instead of static equilibrium.
    #[arg(long)]
    pub no_equilibrium: bool,
}

impl ModalCmd {
    pub fn exec(self) -> Result<u8> {
        let ModalCmd {
            m,
            json,
            out,
            no_equilibrium,
        } = self;
        let model = load(&m, &[])?;
        super::checks::outputs(&model, &[(out.as_deref(), "--out")])?;
        let (mut w, _, _) = sim::prepare(model.clone(), !no_equilibrium)?;
        let lm = linearize(&mut w, &[], &[])?;
        let res = modal::modal(&w, &lm);
        if json {
            let mut v = modes_json(&mut w, &res);
            if let Some(o) = v.as_object_mut() {
                o.insert("model".into(), model.name.clone().into());
                o.insert("provenance".into(), model.provenance.lines().into());
            }
            println!(
                "{}",
                serde_json::to_string_pretty(&v).expect("serializable")
            );
        } else {
            print_modes(&res);
        }
        if let Some(p) = out {
            crate::record::modes::write_modes(&p, &mut w, &res)?;
            if !json {
                println!("wrote {}", p.display());
            }
        }
        Ok(0)
    }
}

/// The modal result as JSON with every mode's shape: `shape` in the
/// generalized coordinates (one `{dof, re, im}` per DOF, largest entry 1)
/// and `bodies`, each body's motion in the world for that shape
/// (`translation` [m] and `rotation` [rad, rotation vector] per unit modal
/// amplitude, complex as `re`/`im` triples, from the world displaced along
/// the real and the imaginary part of the shape by a small step).
pub fn modes_json(w: &mut crate::world::World, res: &modal::ModalResult) -> serde_json::Value {
    let names = w.dof_names();
    let saved = w.save_state();
    let base: Vec<_> = w.body_states().to_vec();
    let h = 1e-6;
    let bodies: Vec<String> = w.model.bodies.iter().map(|b| b.name.clone()).collect();
    let mut motion = |dq: &[f64]| -> Vec<([f64; 3], [f64; 3])> {
        w.restore_state(&saved);
        let step: Vec<f64> = dq.iter().map(|x| h * x).collect();
        w.displace(&step);
        let out = w
            .body_states()
            .iter()
            .zip(&base)
            .map(|(s, b)| {
                let d = (s.pose.translation - b.pose.translation) / h;
                let r =
                    crate::math::rotation_vector(s.pose.rotation * b.pose.rotation.inverse()) / h;
                ([d.x, d.y, d.z], [r.x, r.y, r.z])
            })
            .collect();
        w.restore_state(&saved);
        out
    };
    let one = |m: &modal::Mode, motion: &mut dyn FnMut(&[f64]) -> BodyMotion| {
        let mut v = serde_json::to_value(m).unwrap_or_default();
        let re: Vec<f64> = m.shape.iter().map(|c| c.re).collect();
        let im: Vec<f64> = m.shape.iter().map(|c| c.im).collect();
        let (mr, mi) = (motion(&re), motion(&im));
        if let Some(o) = v.as_object_mut() {
            o.insert(
                "shape".into(),
                serde_json::Value::Array(
                    m.shape
                        .iter()
                        .enumerate()
                        .map(|(k, c)| {
                            serde_json::json!({"dof": names.get(k).cloned().unwrap_or_default(), "re": c.re, "im": c.im})
                        })
                        .collect(),
                ),
            );
            o.insert(
                "bodies".into(),
                serde_json::Value::Array(
                    mr.iter()
                        .zip(&mi)
                        .enumerate()
                        .skip(1)
                        .map(|(b, (r, i))| {
                            serde_json::json!({
                                "body": bodies[b],
                                "translation": {"re": r.0, "im": i.0},
                                "rotation": {"re": r.1, "im": i.1},
                            })
                        })
                        .collect(),
                ),
            );
        }
        v
    };
    let modes: Vec<serde_json::Value> = res.modes.iter().map(|m| one(m, &mut motion)).collect();
    let rigid: Vec<serde_json::Value> = res
        .rigid_body_modes
        .iter()
        .map(|m| one(m, &mut motion))
        .collect();
    serde_json::json!({
        "dof_names": names,
        "modes": modes,
        "rigid_body_modes": rigid,
    })
}

/// Translation and rotation vector of every body for one shape.
type BodyMotion = Vec<([f64; 3], [f64; 3])>;

fn print_modes(res: &modal::ModalResult) {
    println!(
        "{:>4} {:>11} {:>9} {:>11}  description (kinetic-energy shares)",
        "mode", "f_n [Hz]", "zeta", "f_d [Hz]"
    );
    for m in &res.modes {
        let shares: Vec<String> = m
            .energy_by_body
            .iter()
            .take(3)
            .map(|(b, s)| format!("{b} {:.0}%", 100.0 * s))
            .collect();
        println!(
            "{:>4} {:>11.4} {:>9.4} {:>11.4}  {} ({})",
            m.index,
            m.frequency_hz,
            m.damping_ratio,
            m.damped_frequency_hz,
            m.description,
            shares.join(", ")
        );
    }
    if !res.rigid_body_modes.is_empty() {
        println!("rigid-body (zero-frequency) modes:");
        for m in &res.rigid_body_modes {
            println!("   - {}", m.description);
        }
    }
}

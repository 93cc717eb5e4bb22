//! `emvib modal`: natural frequencies, damping ratios and mode shapes.
use super::{ModelArgs, load};
use crate::error::Result;
use crate::linear::{linearize, modal};
use crate::sim::{self};
use std::path::PathBuf;

/// Natural frequencies, damping ratios and mode shapes at static equilibrium.
#[derive(clap::Args, Debug)]
pub struct ModalCmd {
    #[command(flatten)]
    pub m: ModelArgs,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
    /// Recording animating each mode shape.
    #[arg(long)]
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
        {
            let model = load(&m, &[])?;
            super::checks::outputs(&model, &[(out.as_deref(), "--out")])?;
            let (mut w, _, _) = sim::prepare(model.clone(), !no_equilibrium)?;
            let lm = linearize(&mut w, &[], &[])?;
            let res = modal::modal(&w, &lm);
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&res).expect("serializable")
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
}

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

//! `emvib linearize`: export the continuous-time state-space model.
use super::{ModelArgs, load, write_file};
use crate::error::Result;
use crate::linear::{linearize, ss};
use crate::sim::{self};
use std::path::PathBuf;

/// Export the continuous-time state-space model (A, B, C, D) as JSON.
#[derive(clap::Args, Debug)]
pub struct LinearizeCmd {
    #[command(flatten)]
    pub m: ModelArgs,
    #[arg(long, value_delimiter = ',')]
    pub input: Vec<String>,
    #[arg(long, value_delimiter = ',')]
    pub output: Vec<String>,
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long)]
    pub no_equilibrium: bool,
}

impl LinearizeCmd {
    pub fn exec(self) -> Result<u8> {
        let LinearizeCmd {
            m,
            input,
            output,
            out,
            no_equilibrium,
        } = self;
        {
            let model = load(&m, &[])?;
            super::checks::outputs(&model, &[(Some(&out), "--out")])?;
            let (mut w, _, _) = sim::prepare(model.clone(), !no_equilibrium)?;
            let lm = linearize(&mut w, &input, &output)?;
            let s = ss::state_space(&lm);
            let op: Vec<(String, f64)> = w
                .model
                .joints
                .iter()
                .enumerate()
                .map(|(k, j)| (j.name.clone(), w.joint_states()[k].q[0]))
                .collect();
            let text = s.to_json(&model.provenance.lines(), &op);
            write_file(&out, &text)?;
            println!(
                "wrote {} ({} states, {} inputs, {} outputs)",
                out.display(),
                s.a.nrows(),
                s.b.ncols(),
                s.c.nrows()
            );
            Ok(0)
        }
    }
}

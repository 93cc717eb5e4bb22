//! `emvib linearize`: export the continuous-time state-space model, the
//! second-order matrices and a MATLAB MAT-file.
use super::{ModelArgs, load, write_file};
use crate::error::{Error, Result};
use crate::linear::{linearize, ss};
use crate::record::mat::{MatVar, write as write_mat};
use crate::sim;
use rapier3d_f64::na::DMatrix;
use std::path::PathBuf;

/// Export the linear model: state space (A, B, C, D) as JSON, M, C, K as
/// JSON, all of them as a MATLAB .mat file.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  emvib linearize models/quarter_car.toml --input road --output body_acc.z --out recordings/qc_ss.json
  emvib linearize models/quarter_car.toml --input road --output body_acc.z,travel --mat recordings/qc.mat
  emvib linearize models/six_by_six.toml --mck recordings/six_mck.json

In MATLAB: S = load('recordings/qc.mat'); sys = ss(S.A, S.B, S.C, S.D);
In Python: scipy.io.loadmat('recordings/qc.mat')['A'].")]
pub struct LinearizeCmd {
    #[command(flatten)]
    pub m: ModelArgs,
    /// Inputs (entries of [inputs]), comma separated; force inputs in N or
    /// N m, road and prescribed inputs as velocity [m/s] states.
    #[arg(long, value_delimiter = ',')]
    pub input: Vec<String>,
    /// Output sensor channels, comma separated (in their units, see `emvib check`).
    #[arg(long, value_delimiter = ',')]
    pub output: Vec<String>,
    /// State space (A, B, C, D) with state, input and output names and the
    /// operating point, as JSON (SI units).
    #[arg(long, value_name = "FILE.json")]
    pub out: Option<PathBuf>,
    /// Mass, damping and stiffness matrices M [kg, kg m²], C [N s/m, N m s],
    /// K [N/m, N m/rad] in the reduced coordinates z (q = T z), with the
    /// coordinate names and T, as JSON.
    #[arg(long, value_name = "FILE.json")]
    pub mck: Option<PathBuf>,
    /// MATLAB Level 5 MAT-file with A, B, C, D, M, Cdamp (the damping
    /// matrix), K and T.
    #[arg(long, value_name = "FILE.mat")]
    pub mat: Option<PathBuf>,
    /// Linearize at the URDF pose instead of static equilibrium.
    #[arg(long)]
    pub no_equilibrium: bool,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect())
        .collect()
}

fn mat_var(name: &str, m: &DMatrix<f64>) -> MatVar {
    MatVar {
        name: name.to_string(),
        rows: m.nrows(),
        cols: m.ncols(),
        data: rows(m).into_iter().flatten().collect(),
    }
}

impl LinearizeCmd {
    pub fn exec(self) -> Result<u8> {
        let LinearizeCmd {
            m,
            input,
            output,
            out,
            mck,
            mat,
            no_equilibrium,
        } = self;
        if out.is_none() && mck.is_none() && mat.is_none() {
            return Err(Error::input(
                "--out/--mck/--mat",
                "name at least one output file (e.g. --out abcd.json or --mat model.mat)",
            ));
        }
        let model = load(&m, &[])?;
        super::checks::outputs(
            &model,
            &[
                (out.as_deref(), "--out"),
                (mck.as_deref(), "--mck"),
                (mat.as_deref(), "--mat"),
            ],
        )?;
        let (mut w, _, _) = sim::prepare(model.clone(), !no_equilibrium)?;
        let lm = linearize(&mut w, &input, &output)?;
        let s = ss::state_space(&lm);
        if let Some(out) = &out {
            let op: Vec<(String, f64)> = w
                .model
                .joints
                .iter()
                .enumerate()
                .map(|(k, j)| (j.name.clone(), w.joint_states()[k].q[0]))
                .collect();
            let text = s.to_json(&model.provenance.lines(), &op);
            write_file(out, &text)?;
            println!(
                "wrote {} ({} states, {} inputs, {} outputs)",
                out.display(),
                s.a.nrows(),
                s.b.ncols(),
                s.c.nrows()
            );
        }
        if let Some(p) = &mck {
            let j = serde_json::json!({
                "provenance": model.provenance.lines(),
                "coordinates": lm.coord_names,
                "dof_names": lm.dof_names,
                "units": "SI: M [kg or kg m²], C [N s/m or N m s/rad], K [N/m or N m/rad]; q = T z",
                "M": rows(&lm.m),
                "C": rows(&lm.c),
                "K": rows(&lm.k),
                "T": rows(&lm.t),
            });
            write_file(
                p,
                &(serde_json::to_string_pretty(&j).unwrap_or_default() + "\n"),
            )?;
            println!("wrote {} ({} coordinates)", p.display(), lm.m.nrows());
        }
        if let Some(p) = &mat {
            let vars = [
                mat_var("A", &s.a),
                mat_var("B", &s.b),
                mat_var("C", &s.c),
                mat_var("D", &s.d),
                mat_var("M", &lm.m),
                mat_var("Cdamp", &lm.c),
                mat_var("K", &lm.k),
                mat_var("T", &lm.t),
            ];
            write_mat(p, &vars, &format!("emvib linear model of {}", model.name))?;
            println!("wrote {} (A B C D M Cdamp K T)", p.display());
        }
        Ok(0)
    }
}

//! Command-line interface (`emvib --help`): one file per subcommand.

pub mod check;
pub mod checks;
pub mod frf;
pub mod linearize;
pub mod modal;
pub mod ride;
pub mod run;
pub mod sweep;
pub mod tyre;

use crate::error::Result;
use crate::model::{self, Model};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// emvib — electro-mechanical vehicle vibration simulator.
#[derive(Parser, Debug)]
#[command(
    name = "emvib",
    version,
    about = "Electro-mechanical vehicle vibration: multibody vehicles (URDF + TOML) on rapier3d-f64, electric drives, road and track excitation, modal and frequency-response analysis.",
    after_help = "Examples:\n  emvib run models/quarter_car.toml --duration 2 --csv recordings/qc.csv\n  rerun recordings/quarter_car-<hash>.rrd   (the recording of that run; rerun viewer 0.36)\n  emvib check models/quarter_car.toml\n  emvib modal models/quarter_car.toml --json\n  emvib frf models/quarter_car.toml --input road --output body_acc.z --plot recordings/qc_frf.svg\n  emvib run models/quarter_car.toml --set elements.suspension.stiffness=25e3\n  emvib tyre models/tyres/passenger_205_60R15.tir --fz 3000,4000 --slip -0.3..0.3 --points 61\n\nExit codes: 0 ok, 1 simulation failure or write error, 2 bad input or usage, 130 interrupted (SIGINT, SIGTERM or SIGHUP: the outputs hold everything up to then)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// Allow runs of more than 1e8 steps or output samples and sweeps of more
    /// than 1e5 points (refused by default as a likely typo).
    #[arg(long, global = true)]
    pub allow_large: bool,
}

#[derive(clap::Args, Debug, Clone)]
pub struct ModelArgs {
    /// Description file (TOML).
    pub model: PathBuf,
    /// Override a description value, e.g. --set elements.spring.stiffness=55e3 (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<String>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run the model's scenario and record sensors (rerun .rrd, CSV).
    Run(run::RunCmd),
    /// Load and validate a model; print its structure.
    Check(check::CheckCmd),
    /// Natural frequencies, damping ratios and mode shapes at static equilibrium.
    Modal(modal::ModalCmd),
    /// Frequency response / transmissibility from one input to sensor outputs.
    Frf(frf::FrfCmd),
    /// Run the scenario and print peak, RMS and ISO 2631-1 weighted RMS of acceleration channels.
    Ride(ride::RideCmd),
    /// Steady-state tyre rig: F_x(κ) curves of a .tir file at fixed wheel loads.
    Tyre(tyre::TyreCmd),
    /// Export the continuous-time state-space model (A, B, C, D) as JSON.
    Linearize(linearize::LinearizeCmd),
    /// Run a parameter sweep (TOML sweep file) locally on every core or as a Slurm job array.
    Sweep(sweep::SweepCmd),
}

/// Loads a model with overrides.
pub fn load(m: &ModelArgs, extra: &[String]) -> Result<Arc<Model>> {
    let mut sets = m.sets.clone();
    sets.extend_from_slice(extra);
    Ok(Arc::new(model::load(&m.model, &sets)?))
}

/// Entry point used by the binary; returns the process exit code.
pub fn main_with(cli: Cli) -> u8 {
    checks::set_allow_large(cli.allow_large);
    match dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    }
}

fn dispatch(cli: Cli) -> Result<u8> {
    match cli.command {
        Command::Run(c) => c.exec(),
        Command::Check(c) => c.exec(),
        Command::Modal(c) => c.exec(),
        Command::Frf(c) => c.exec(),
        Command::Ride(c) => c.exec(),
        Command::Tyre(c) => c.exec(),
        Command::Linearize(c) => c.exec(),
        Command::Sweep(c) => c.exec(),
    }
}

/// Writes a text file, creating its folder (through a locked
/// `<name>.partial` renamed when complete, [`crate::record::output`]).
pub fn write_file(path: &Path, text: &str) -> Result<()> {
    crate::record::output::write_text(path, text)
}

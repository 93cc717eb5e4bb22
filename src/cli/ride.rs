//! `emvib ride`: run the scenario and print ride metrics of acceleration
//! channels.
use super::{ModelArgs, load, write_file};
use crate::error::Result;
use std::path::PathBuf;

/// Run the scenario and print peak, RMS and ISO 2631-1 weighted RMS of acceleration channels.
#[derive(clap::Args, Debug)]
pub struct RideCmd {
    #[command(flatten)]
    pub m: ModelArgs,
    /// Simulated duration [s] (overrides scenario.duration).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Channels or sensors, comma separated (default: every acceleration channel).
    #[arg(long, value_delimiter = ',')]
    pub channels: Vec<String>,
    /// Leave the first S seconds out of the statistics.
    #[arg(long, default_value_t = 0.0)]
    pub skip: f64,
    /// Also write the table as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    #[arg(long)]
    pub json: bool,
    #[arg(long)]
    pub no_equilibrium: bool,
}

impl RideCmd {
    pub fn exec(self) -> Result<u8> {
        let RideCmd {
            m,
            duration,
            channels,
            skip,
            csv,
            json,
            no_equilibrium,
        } = self;
        {
            let extra = super::checks::run_flags(duration, None)?;
            let model = load(&m, &extra)?;
            super::checks::run_size(&model)?;
            super::checks::outputs(&model, &[(csv.as_deref(), "--csv")])?;
            let r = crate::sim::ride::ride(model.clone(), &channels, skip, !no_equilibrium)?;
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&r).expect("serializable")
                );
            } else {
                print!("{}", r.table());
            }
            if let Some(p) = csv {
                write_file(&p, &r.csv(&model.provenance.lines()))?;
                if !json {
                    println!("wrote {}", p.display());
                }
            }
            Ok(0)
        }
    }
}

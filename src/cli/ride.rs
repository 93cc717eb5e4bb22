//! `emvib ride`: run the scenario and print ride metrics of acceleration
//! channels.
use super::{ModelArgs, load, write_file};
use crate::error::Result;
use std::path::PathBuf;

/// Run the scenario and print peak, RMS, crest factor and the ISO 2631-1
/// weighted RMS, MTVV and VDV of acceleration channels.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  emvib ride models/quarter_car.toml --duration 1 --channels body_acc.z
  emvib ride models/four_hub_ev_cruise.toml --skip 1 --json
  emvib ride models/metro_car.toml --channels car_centre_acc --csv recordings/metro_ride.csv

The scenario runs exactly as `emvib run` runs it (equilibrium, excitation,
road, driver, railway operation), without writing a recording.")]
pub struct RideCmd {
    #[command(flatten)]
    pub m: ModelArgs,
    /// Simulated duration [s] (overrides scenario.duration).
    #[arg(long, allow_negative_numbers = true, value_name = "S")]
    pub duration: Option<f64>,
    /// Channels or sensors, comma separated (default: every acceleration channel).
    #[arg(long, value_delimiter = ',')]
    pub channels: Vec<String>,
    /// Leave the first S seconds [s] out of the statistics.
    #[arg(
        long,
        allow_negative_numbers = true,
        default_value_t = 0.0,
        value_name = "S"
    )]
    pub skip: f64,
    /// Also write the table as CSV (one header row; provenance in FILE.meta.json).
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Print the report as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Start from the URDF pose instead of static equilibrium.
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
        let extra = super::checks::run_flags(duration, None)?;
        let model = load(&m, &extra)?;
        super::checks::run_size(&model)?;
        let csv_meta = csv.as_deref().map(crate::record::csv::meta_path);
        super::checks::outputs(
            &model,
            &[
                (csv.as_deref(), "--csv"),
                (csv_meta.as_deref(), "--csv (its .meta.json)"),
            ],
        )?;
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
            write_file(&p, &r.csv())?;
            let meta = serde_json::json!({
                "model": model.name,
                "provenance": model.provenance.lines(),
                "overrides": model.provenance.overrides,
                "simulated_s": r.simulated_s,
                "skipped_s": r.skipped_s,
                "max_loop_error": r.max_loop_error,
            });
            let mp = crate::record::csv::meta_path(&p);
            write_file(
                &mp,
                &(serde_json::to_string_pretty(&meta).unwrap_or_default() + "\n"),
            )?;
            if !json {
                println!("wrote {} and {}", p.display(), mp.display());
            }
        }
        Ok(0)
    }
}

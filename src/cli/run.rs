//! `emvib run`: the model's scenario with its sensors recorded (rerun `.rrd`,
//! CSV, maps).
use super::{ModelArgs, load};
use crate::error::{Error, Result};
use crate::sim::{self, RunOptions};
use std::path::PathBuf;

/// Run the model's scenario and record sensors (rerun .rrd, CSV).
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  emvib run models/quarter_car.toml                      # → recordings/quarter_car.rrd
  rerun recordings/quarter_car.rrd                       # open it (rerun viewer 0.36)
  emvib run models/four_hub_ev_stiff_bearing.toml --plots recordings/maps
  emvib run models/quarter_car.toml --duration 2 --csv recordings/qc.csv
  emvib run models/quarter_car.toml --set elements.suspension.stiffness=25e3
                                    # a variant: recordings/quarter_car-<hash>.rrd
  emvib run models/four_hub_ev.toml --rate '*=1000'      # every sensor at 1 kHz

Overrides (--set, --duration, --dt, --rate) name the outputs
<model>-<8 hex digits of their SHA-256>, so variants never overwrite each other.")]
pub struct RunCmd {
    #[command(flatten)]
    pub m: ModelArgs,
    /// Simulated duration [s] (overrides scenario.duration).
    #[arg(long, allow_negative_numbers = true, value_name = "S")]
    pub duration: Option<f64>,
    /// Step [s] (overrides scenario.dt).
    #[arg(long, allow_negative_numbers = true, value_name = "S")]
    pub dt: Option<f64>,
    /// Output rate of a sensor [Hz], NAME=HZ, or '*=HZ' for every sensor
    /// (repeatable; sets sensors.NAME.rate_hz, which must divide 1/dt).
    #[arg(long = "rate", value_name = "NAME=HZ")]
    pub rates: Vec<String>,
    /// Recording path (default recordings/<model>.rrd, or
    /// recordings/<model>-<hash>.rrd with overrides).
    #[arg(long, value_name = "FILE.rrd")]
    pub out: Option<PathBuf>,
    /// Also write the sensors as CSV (one header row `name [unit]`; other
    /// rates in FILE.<rate>hz.csv; provenance in FILE.meta.json).
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Write the `[analysis]` spectra and time-frequency maps as PNG files,
    /// with the numbers behind each as CSV, into this folder.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// Start from the URDF pose instead of static equilibrium.
    #[arg(long)]
    pub no_equilibrium: bool,
    /// No progress bar and no summary.
    #[arg(long)]
    pub quiet: bool,
}

/// `--rate NAME=HZ` as `--set sensors.NAME.rate_hz=HZ` (`*`: every sensor).
pub fn rate_sets(m: &ModelArgs, rates: &[String]) -> Result<Vec<String>> {
    if rates.is_empty() {
        return Ok(Vec::new());
    }
    let base = load(m, &[])?;
    let mut out = Vec::new();
    for r in rates {
        let (name, hz) = r.split_once('=').ok_or_else(|| {
            Error::input(
                "--rate",
                format!("'{r}': expected NAME=HZ, e.g. body_acc=1000"),
            )
        })?;
        let hz: f64 = hz
            .trim()
            .parse()
            .map_err(|_| Error::input("--rate", format!("'{r}': '{hz}' is not a rate in Hz")))?;
        let name = name.trim();
        if name == "*" {
            for s in base.desc.sensors.keys() {
                out.push(format!("sensors.{s}.rate_hz={hz}"));
            }
        } else {
            out.push(format!("sensors.{name}.rate_hz={hz}"));
        }
    }
    Ok(out)
}

/// Default recording of a model: `recordings/<model>[-<hash>].rrd`.
pub fn default_recording(model: &crate::model::Model) -> PathBuf {
    crate::record::default_output(model, "rrd")
}

impl RunCmd {
    pub fn exec(self) -> Result<u8> {
        let RunCmd {
            m,
            duration,
            dt,
            rates,
            out,
            csv,
            plots,
            no_equilibrium,
            quiet,
        } = self;
        let mut extra = super::checks::run_flags(duration, dt)?;
        extra.extend(rate_sets(&m, &rates)?);
        let model = load(&m, &extra)?;
        super::checks::run_size(&model)?;
        for w in &model.warnings {
            eprintln!("warning: {w}");
        }
        let out = out.unwrap_or_else(|| default_recording(&model));
        let stop = crate::sim::interrupt::install();
        let opts = RunOptions {
            rrd: Some(out),
            csv,
            equilibrium: if no_equilibrium { Some(false) } else { None },
            progress: !quiet,
            quiet,
            plots,
            ..Default::default()
        };
        let s = sim::run(model.clone(), &opts, Some(stop))?;
        if !quiet {
            if let Some(eq) = &s.equilibrium {
                println!(
                    "static equilibrium: {} Newton iterations, residual {:.2e} (N or N m), loop error {:.1e}",
                    eq.iterations, eq.residual, eq.constraint_error
                );
            }
            if let Some(l) = &s.step_limit {
                println!(
                    "step: dt = {:.3e} s; stability limit {:.3e} s (mode at {:.1} Hz)",
                    model.desc.scenario.dt, l.dt_max, l.frequency_hz
                );
            }
            let rtf = if s.wall_s > 0.0 {
                s.sim_time / s.wall_s
            } else {
                f64::INFINITY
            };
            println!(
                "{} steps, {:.3} s simulated in {:.3} s wall, real-time factor {:.2}{}",
                s.steps,
                s.sim_time,
                s.wall_s,
                rtf,
                if s.interrupted { " (interrupted)" } else { "" }
            );
            for o in &s.outputs {
                println!("wrote {}", o.display());
            }
            if let Some(o) = s
                .outputs
                .iter()
                .find(|o| o.extension().is_some_and(|e| e == "rrd"))
            {
                println!("open with: rerun {} (rerun viewer 0.36)", o.display());
            }
        }
        if let Some(f) = s.failure {
            eprintln!("error: {f}");
            return Ok(1);
        }
        Ok(if s.interrupted {
            super::checks::interrupted(&s)
        } else {
            0
        })
    }
}

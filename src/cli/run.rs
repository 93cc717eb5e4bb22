//! `emvib run`: the model's scenario with its sensors recorded (rerun `.rrd`,
//! CSV, maps).
use super::{ModelArgs, load};
use crate::error::Result;
use crate::sim::{self, RunOptions};
use std::path::PathBuf;

/// Run the model's scenario and record sensors (rerun .rrd, CSV).
#[derive(clap::Args, Debug)]
pub struct RunCmd {
    #[command(flatten)]
    pub m: ModelArgs,
    /// Simulated duration [s] (overrides scenario.duration).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Step [s] (overrides scenario.dt).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Recording path (default recordings/<model>.rrd).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the sensors as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write the `[analysis]` spectra and spectrograms and the
    /// `[[spectrograms]]` maps as PNG files into this folder.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// Start from the URDF pose instead of static equilibrium.
    #[arg(long)]
    pub no_equilibrium: bool,
    /// No progress bar and no summary.
    #[arg(long)]
    pub quiet: bool,
}

impl RunCmd {
    pub fn exec(self) -> Result<u8> {
        let RunCmd {
            m,
            duration,
            dt,
            out,
            csv,
            plots,
            no_equilibrium,
            quiet,
        } = self;
        {
            let extra = super::checks::run_flags(duration, dt)?;
            let model = load(&m, &extra)?;
            super::checks::run_size(&model)?;
            for w in &model.warnings {
                eprintln!("warning: {w}");
            }
            let out =
                out.unwrap_or_else(|| PathBuf::from(format!("recordings/{}.rrd", model.name)));
            let stop = crate::sim::interrupt::install();
            let opts = RunOptions {
                rrd: Some(out),
                csv,
                equilibrium: if no_equilibrium { Some(false) } else { None },
                progress: !quiet,
                quiet,
                plots,
                keep_channels: false,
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
}

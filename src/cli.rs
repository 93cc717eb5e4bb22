//! Command-line interface (`emvib --help`).

use crate::error::Result;
use crate::linear::{frf, linearize, modal, ss};
use crate::model::{self, BodyParent, Model};
use crate::sim::{self, RunOptions};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub mod checks;

/// emvib — electro-mechanical vehicle vibration simulator.
#[derive(Parser, Debug)]
#[command(
    name = "emvib",
    version,
    about = "Electro-mechanical vehicle vibration: multibody vehicles (URDF + TOML) on rapier3d-f64, electric drives, road and track excitation, modal and frequency-response analysis.",
    after_help = "Examples:\n  emvib run models/quarter_car.toml --duration 2 --csv recordings/qc.csv\n  emvib check models/quarter_car.toml\n  emvib modal models/quarter_car.toml --json\n  emvib frf models/quarter_car.toml --input road --output body_acc.z --plot recordings/qc_frf.svg\n  emvib run models/quarter_car.toml --set elements.suspension.stiffness=25e3\n  emvib tyre models/tyres/passenger_205_60R15.tir --fz 3000,4000 --slip -0.3..0.3 --points 61\n\nExit codes: 0 ok, 1 simulation failure or write error, 2 bad input or usage, 130 interrupted (SIGINT, SIGTERM or SIGHUP: the outputs hold everything up to then)."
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
    Run {
        #[command(flatten)]
        m: ModelArgs,
        /// Simulated duration [s] (overrides scenario.duration).
        #[arg(long)]
        duration: Option<f64>,
        /// Step [s] (overrides scenario.dt).
        #[arg(long)]
        dt: Option<f64>,
        /// Recording path (default recordings/<model>.rrd).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Also write the sensors as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Write the `[analysis]` spectra and spectrograms and the
        /// `[[spectrograms]]` maps as PNG files into this folder.
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
        /// Start from the URDF pose instead of static equilibrium.
        #[arg(long)]
        no_equilibrium: bool,
        /// No progress bar and no summary.
        #[arg(long)]
        quiet: bool,
    },
    /// Load and validate a model; print its structure.
    Check {
        #[command(flatten)]
        m: ModelArgs,
    },
    /// Natural frequencies, damping ratios and mode shapes at static equilibrium.
    Modal {
        #[command(flatten)]
        m: ModelArgs,
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
        /// Recording animating each mode shape.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Linearize at the URDF pose instead of static equilibrium.
        #[arg(long)]
        no_equilibrium: bool,
    },
    /// Frequency response / transmissibility from one input to sensor outputs.
    Frf {
        #[command(flatten)]
        m: ModelArgs,
        /// Input name (an entry of [inputs]).
        #[arg(long)]
        input: String,
        /// Output channels, comma separated.
        #[arg(long, value_delimiter = ',', required = true)]
        output: Vec<String>,
        #[arg(long, default_value_t = 0.1)]
        fmin: f64,
        #[arg(long, default_value_t = 100.0)]
        fmax: f64,
        #[arg(long, default_value_t = 400)]
        points: usize,
        #[arg(long)]
        csv: Option<PathBuf>,
        #[arg(long)]
        json: bool,
        /// Plot file (.svg or .png).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Also estimate H1 from a time-domain run and report the largest dB difference.
        #[arg(long)]
        verify: bool,
        /// RMS level of the --verify excitation (N, N m or m; default: 0.1 % of the
        /// weight for forces, 1 mm for road and prescribed motion).
        #[arg(long)]
        verify_rms: Option<f64>,
        #[arg(long)]
        no_equilibrium: bool,
    },
    /// Run the scenario and print peak, RMS and ISO 2631-1 weighted RMS of acceleration channels.
    Ride {
        #[command(flatten)]
        m: ModelArgs,
        /// Simulated duration [s] (overrides scenario.duration).
        #[arg(long)]
        duration: Option<f64>,
        /// Channels or sensors, comma separated (default: every acceleration channel).
        #[arg(long, value_delimiter = ',')]
        channels: Vec<String>,
        /// Leave the first S seconds out of the statistics.
        #[arg(long, default_value_t = 0.0)]
        skip: f64,
        /// Also write the table as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
        #[arg(long)]
        json: bool,
        #[arg(long)]
        no_equilibrium: bool,
    },
    /// Steady-state tyre rig: F_x(κ) curves of a .tir file at fixed wheel loads.
    Tyre {
        /// Tyre property file (.tir).
        tir: PathBuf,
        /// Wheel loads [N], comma separated, e.g. 3000,4000.
        #[arg(long)]
        fz: String,
        /// Slip range FROM..TO, e.g. -0.3..0.3.
        #[arg(long, allow_hyphen_values = true)]
        slip: String,
        /// Number of slip points (default 201).
        #[arg(long)]
        points: Option<usize>,
        /// Machine-readable output.
        #[arg(long)]
        json: bool,
        /// Also write the curves as CSV.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Plot file (.png or .svg).
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Export the continuous-time state-space model (A, B, C, D) as JSON.
    Linearize {
        #[command(flatten)]
        m: ModelArgs,
        #[arg(long, value_delimiter = ',')]
        input: Vec<String>,
        #[arg(long, value_delimiter = ',')]
        output: Vec<String>,
        #[arg(long)]
        out: PathBuf,
        #[arg(long)]
        no_equilibrium: bool,
    },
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
        Command::Run {
            m,
            duration,
            dt,
            out,
            csv,
            plots,
            no_equilibrium,
            quiet,
        } => {
            let extra = checks::run_flags(duration, dt)?;
            let model = load(&m, &extra)?;
            checks::run_size(&model)?;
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
                checks::interrupted(&s)
            } else {
                0
            })
        }
        Command::Check { m } => {
            let model = load(&m, &[])?;
            check(&model)?;
            // Everything `run` checks before its first step, too.
            if let Some(l) = checks::like_run(&model)? {
                println!(
                    "step: dt = {:.3e} s; stability limit {:.3e} s (mode at {:.1} Hz)",
                    model.desc.scenario.dt, l.dt_max, l.frequency_hz
                );
            }
            Ok(0)
        }
        Command::Modal {
            m,
            json,
            out,
            no_equilibrium,
        } => {
            let model = load(&m, &[])?;
            checks::outputs(&model, &[(out.as_deref(), "--out")])?;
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
        Command::Frf {
            m,
            input,
            output,
            fmin,
            fmax,
            points,
            csv,
            json,
            plot,
            verify,
            verify_rms,
            no_equilibrium,
        } => {
            checks::frf_args(fmin, fmax, points)?;
            let model = load(&m, &[])?;
            checks::outputs(
                &model,
                &[(csv.as_deref(), "--csv"), (plot.as_deref(), "--plot")],
            )?;
            let (mut w, _, _) = sim::prepare(model.clone(), !no_equilibrium)?;
            let lm = linearize(&mut w, std::slice::from_ref(&input), &output)?;
            let freqs = frf::log_grid(fmin, fmax, points);
            let res = frf::frf_fast(&lm, &input, &freqs);
            crate::cli_frf::report(
                &model,
                &mut w,
                &lm,
                &res,
                csv.as_deref(),
                json,
                plot.as_deref(),
                verify,
                verify_rms,
            )
        }
        Command::Ride {
            m,
            duration,
            channels,
            skip,
            csv,
            json,
            no_equilibrium,
        } => {
            let extra = checks::run_flags(duration, None)?;
            let model = load(&m, &extra)?;
            checks::run_size(&model)?;
            checks::outputs(&model, &[(csv.as_deref(), "--csv")])?;
            let r = crate::ride::ride(model.clone(), &channels, skip, !no_equilibrium)?;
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
        Command::Tyre {
            tir,
            fz,
            slip,
            points,
            json,
            csv,
            plot,
        } => crate::cli_tyre::run(&crate::cli_tyre::TyreArgs {
            tir: &tir,
            fz: &fz,
            slip: &slip,
            points,
            json,
            csv: csv.as_deref(),
            plot: plot.as_deref(),
        }),
        Command::Linearize {
            m,
            input,
            output,
            out,
            no_equilibrium,
        } => {
            let model = load(&m, &[])?;
            checks::outputs(&model, &[(Some(&out), "--out")])?;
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

/// Writes a text file, creating its folder (through a locked
/// `<name>.partial` renamed when complete, [`crate::record::output`]).
pub fn write_file(path: &Path, text: &str) -> Result<()> {
    crate::record::output::write_text(path, text)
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

/// `emvib check`.
pub fn check(model: &Model) -> Result<()> {
    let w = crate::world::World::new(Arc::new(model.clone()))?;
    println!("model '{}' ({})", model.name, model.path.display());
    println!(
        "URDF {} — {} links, {} joints",
        model.urdf.path.display(),
        model.urdf.links.len(),
        model.urdf.joints.len()
    );
    println!(
        "bodies ({}; fixed joints merged, body 0 = world):",
        model.bodies.len()
    );
    for (b, body) in model.bodies.iter().enumerate() {
        let kind = match body.parent {
            BodyParent::Ground => "ground".to_string(),
            BodyParent::Welded => "welded to world".to_string(),
            BodyParent::Free => "free body (6 DOF, tied by force elements)".to_string(),
            BodyParent::Joint(j) => format!(
                "child of {} joint '{}'",
                model.joints[j].kind.name(),
                model.joints[j].name
            ),
        };
        let links: Vec<&str> = body
            .links
            .iter()
            .map(|&l| model.urdf.links[l].name.as_str())
            .collect();
        println!(
            "  [{b}] {:<20} {:>10.3} kg  {kind}  links: {}",
            body.name,
            body.mass,
            links.join(", ")
        );
    }
    println!("multibody joints ({}):", model.joints.len());
    for j in &model.joints {
        println!(
            "  {:<24} {:<10} {} DOF  {} → {}",
            j.name,
            j.kind.name(),
            j.ndofs,
            model.bodies[j.parent_body].name,
            model.bodies[j.child_body].name
        );
    }
    let nc = w.n_constraints();
    println!(
        "loop closures ({}, {} scalar constraints):",
        w.loops.len(),
        nc
    );
    for l in &w.loops {
        println!(
            "  {:<24} {} ↔ {} ({} locked)",
            l.name,
            model.bodies[l.body1].name,
            model.bodies[l.body2].name,
            l.locked.count_ones()
        );
    }
    let tree = model.tree_dofs();
    println!(
        "degrees of freedom: {} (tree) − {} (loop constraints) = {}",
        tree,
        nc,
        tree as isize - nc as isize
    );
    println!("total mass: {:.3} kg", model.total_mass());
    println!("force elements ({}):", w.elements.len());
    for (e, on) in w.elements.iter().zip(&w.enabled) {
        let bodies: Vec<&str> = e
            .bodies()
            .iter()
            .map(|&b| model.bodies[b].name.as_str())
            .collect();
        println!(
            "  {:<28} {:<14} {}{}",
            e.name(),
            e.type_name(),
            bodies.join(" ↔ "),
            if *on { "" } else { "  [switched off]" }
        );
    }
    let sensors = crate::sensor::SensorSet::new(&w)?;
    println!("sensor channels ({}):", sensors.channels.len());
    for c in &sensors.channels {
        println!("  {:<32} {:>8} Hz  {}", c.name, c.rate_hz, c.unit);
    }
    if !w.inputs.is_empty() {
        println!("inputs:");
        for i in &w.inputs {
            println!("  {:<24} {:?}", i.name, i.kind);
        }
    }
    if let Some(d) = &model.desc.driver {
        println!(
            "driver: speed of '{}', {:?}, torque demands into {}",
            d.speed_link,
            d.profile,
            d.torque_inputs.join(", ")
        );
    }
    let s = &model.desc.scenario;
    println!(
        "scenario: {} s at dt = {} s, outputs at {} Hz, equilibrium start: {}",
        s.duration, s.dt, s.output_rate_hz, s.equilibrium
    );
    for wmsg in &model.warnings {
        println!("warning: {wmsg}");
    }
    Ok(())
}

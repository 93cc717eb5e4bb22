//! Running a scenario: world set-up (equilibrium, initial conditions, step
//! check), the fixed-step loop with sensors and outputs, and its summary.

pub mod interrupt;
pub mod ride;
pub mod watchdog;

use crate::error::{Error, Result};
use crate::linear::{linearize, modal};
use crate::model::Model;
use crate::model::description::SignalDesc;
use crate::record::csv::CsvSink;
use crate::record::rerun_out::RerunWriter;
use crate::record::sink::{RunEnd, Sink, Sinks};
use crate::sensor::SensorSet;
use crate::world::equilibrium::EquilibriumReport;
use crate::world::{InputKind, World};
use rand::SeedableRng;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Largest stable step of symplectic Euler over the model's linear modes.
#[derive(Clone, Debug)]
pub struct StepLimit {
    /// Largest stable dt [s].
    pub dt_max: f64,
    /// Natural frequency of the limiting mode [Hz].
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    pub description: String,
}

/// Estimates the stability limit from the linearized model at the current
/// state: a mode of natural frequency ω and damping ratio ζ under explicit
/// (symplectic Euler) integration is stable for `ω dt < 2(√(1+ζ²) − ζ)`;
/// a real eigenvalue −a needs `a dt < 1`.
pub fn step_limit(w: &mut World) -> Result<StepLimit> {
    let saved = w.save_state();
    let lm = linearize(w, &[], &[])?;
    w.restore_state(&saved);
    let a = lm.a_matrix();
    let (vals, _) = modal::eigen(&a).unwrap_or_default();
    let mut best = StepLimit {
        dt_max: f64::INFINITY,
        frequency_hz: 0.0,
        damping_ratio: 0.0,
        description: "no dynamics".into(),
    };
    for lam in vals {
        let mag = lam.norm();
        if mag < 1e-9 {
            continue;
        }
        let (dt, zeta) = if lam.im.abs() > 1e-12 * mag {
            let z = (-lam.re / mag).max(0.0);
            (2.0 * ((z * z + 1.0).sqrt() - z) / mag, z)
        } else {
            (1.0 / mag, 1.0)
        };
        if dt < best.dt_max {
            best = StepLimit {
                dt_max: dt,
                frequency_hz: mag / (2.0 * std::f64::consts::PI),
                damping_ratio: zeta,
                description: String::new(),
            };
        }
    }
    Ok(best)
}

/// Options of a run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    pub rrd: Option<PathBuf>,
    pub csv: Option<PathBuf>,
    /// Override of `scenario.equilibrium`.
    pub equilibrium: Option<bool>,
    pub progress: bool,
    pub quiet: bool,
    /// Folder for the PNG files (and the numbers behind them, CSV) of
    /// `[analysis]` (default: none).
    pub plots: Option<PathBuf>,
    /// Track the largest loop-closure error over the run.
    pub loop_error: bool,
    /// Time every sink call (benchmarks; see [`RunSummary::sink_times`]).
    pub time_sinks: bool,
    /// Keep every channel in memory and return it in [`RunSummary::recorded`]
    /// (for library callers: the Python bindings, sweeps; default: no).
    pub keep_channels: bool,
}

/// Channels kept in memory by a run with [`RunOptions::keep_channels`]: the
/// samples a recording holds (decimated, at each channel's rate, on the
/// recording time axis from t = 0, delay compensated).
#[derive(Clone, Debug, Default)]
pub struct Recorded {
    pub channels: Vec<crate::sensor::Channel>,
    /// `t[channel][sample]` [s].
    pub t: Vec<Vec<f64>>,
    /// `v[channel][sample]` [channel unit].
    pub v: Vec<Vec<f64>>,
    /// Provenance lines (as in the recording's header).
    pub provenance: Vec<String>,
}

/// The in-memory sink of [`RunOptions::keep_channels`].
struct MemorySink(std::rc::Rc<std::cell::RefCell<Recorded>>);

impl Sink for MemorySink {
    fn name(&self) -> &'static str {
        "memory"
    }
    fn sample(&mut self, c: usize, t: f64, v: f64) -> Result<()> {
        let mut r = self.0.borrow_mut();
        r.t[c].push(t);
        r.v[c].push(v);
        Ok(())
    }
    fn finish(
        &mut self,
        _end: &RunEnd,
        _artifacts: &mut Vec<crate::record::sink::Artifact>,
    ) -> Result<Vec<PathBuf>> {
        Ok(Vec::new())
    }
}

/// Summary of a run.
#[derive(Debug)]
pub struct RunSummary {
    pub steps: u64,
    pub sim_time: f64,
    pub wall_s: f64,
    /// Wall time spent in the output sinks (recording, CSV, maps) [s].
    pub sink_s: f64,
    pub equilibrium: Option<EquilibriumReport>,
    pub step_limit: Option<StepLimit>,
    pub interrupted: bool,
    /// The failure that stopped the run early (outputs are still valid).
    pub failure: Option<Error>,
    pub outputs: Vec<PathBuf>,
    /// Largest loop-closure error over the run [m or rad] (with `loop_error`).
    pub max_loop_error: f64,
    /// (sink, wall time [s]) with `time_sinks` (finishing always timed).
    pub sink_times: Vec<(String, f64)>,
    /// The channels, with [`RunOptions::keep_channels`].
    pub recorded: Option<Recorded>,
}

/// Builds the world, solves equilibrium (if asked), applies initial conditions
/// and checks the step against the stability limit.
pub fn prepare(
    model: Arc<Model>,
    equilibrium: bool,
) -> Result<(World, Option<EquilibriumReport>, Option<StepLimit>)> {
    let mut w = World::new(model.clone())?;
    let eq = if equilibrium {
        let r = w.solve_equilibrium(50);
        if !r.converged {
            let culprit = watchdog::largest_element_on_dof(&w, &r.worst_dof)
                .map(|e| format!(", where the largest force comes from {e}"))
                .unwrap_or_default();
            return Err(Error::simulation(
                0.0,
                format!(
                    "static equilibrium not found after {} iterations: residual {:.3e} on '{}'{culprit}; check supports and preloads (a very stiff element also stalls the solver), or start from the URDF pose with --no-equilibrium, where the step check then tells whether dt suits that stiffness",
                    r.iterations, r.residual, r.worst_dof
                ),
            ));
        }
        Some(r)
    } else {
        None
    };
    // Elements measuring from the start state (equilibrium) capture it.
    w.set_reference_state();
    // Initial conditions.
    if let Some(init) = &model.desc.scenario.initial {
        let n = w.ndofs;
        let mut dq = vec![0.0; n];
        for (j, v) in &init.joint_positions {
            let k = model.resolve_joint(j, "scenario.initial.joint_positions")?;
            dq[w.joint_dof(k)] += v;
        }
        w.displace(&dq);
        let mut vel = w.velocities();
        for (j, v) in &init.joint_velocities {
            let k = model.resolve_joint(j, "scenario.initial.joint_velocities")?;
            vel[w.joint_dof(k)] = *v;
        }
        for (l, v) in init
            .linear_velocities
            .iter()
            .map(|(l, v)| (l, (0, v)))
            .chain(init.angular_velocities.iter().map(|(l, v)| (l, (3, v))))
        {
            let lf = model.resolve_link(l, "scenario.initial")?;
            let off = w.body_dof(lf.body).ok_or_else(|| {
                Error::input(&model.path, format!("scenario.initial: link '{l}' is not a free body; give its joint velocities instead"))
            })?;
            for a in 0..3 {
                vel[off + v.0 + a] = v.1[a];
            }
        }
        w.set_velocities(&vel);
    }
    // Domain start hooks (rolling starts at the model's initial speed).
    for hook in crate::force::registry::START_HOOKS {
        hook(&mut w)?;
    }
    // Step check.
    let limit = if w.ndofs > 0 && w.ndofs <= 600 {
        let saved = w.save_state();
        let l = step_limit(&mut w)?;
        w.restore_state(&saved);
        if w.dt >= l.dt_max {
            return Err(Error::input(
                &model.path,
                format!(
                    "[scenario] dt = {:.3e} s is too large: the stiffest mode ({:.1} Hz, ζ = {:.3}) is unstable above dt = {:.3e} s; use dt ≤ {:.2e} s (about a tenth of the limit for accuracy)",
                    w.dt,
                    l.frequency_hz,
                    l.damping_ratio,
                    l.dt_max,
                    0.1 * l.dt_max
                ),
            ));
        }
        Some(l)
    } else {
        None
    };
    Ok((w, eq, limit))
}

/// Time history of the scenario excitation signal.
struct Signal {
    spec: SignalDesc,
    input: usize,
    /// Random: sum of sines with random phases (flat band, given RMS).
    comps: Vec<(f64, f64, f64)>,
}

impl Signal {
    fn new(spec: SignalDesc, input: usize, seed: u64, duration: f64) -> Signal {
        let mut comps = Vec::new();
        if let SignalDesc::Random {
            rms,
            f_low_hz,
            f_high_hz,
        } = spec
        {
            // Frequencies on the 1/duration grid inside the band: periodic random
            // (multisine) with equal amplitudes, random phases.
            use rand::Rng;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x5EED_0001);
            let df = 1.0 / duration.max(1e-9);
            let k0 = (f_low_hz / df).ceil().max(1.0) as usize;
            let k1 = (f_high_hz / df).floor() as usize;
            let count = (k1 + 1).saturating_sub(k0).max(1);
            let amp = rms * (2.0 / count as f64).sqrt();
            for k in k0..=k1.max(k0) {
                let ph: f64 = rng.random::<f64>() * std::f64::consts::TAU;
                comps.push((k as f64 * df, amp, ph));
            }
        }
        Signal { spec, input, comps }
    }

    /// Value and rate at time t.
    fn eval(&self, t: f64, duration: f64) -> (f64, f64) {
        let tau = std::f64::consts::TAU;
        match self.spec {
            SignalDesc::Sine {
                amplitude,
                frequency_hz,
            } => {
                let w = tau * frequency_hz;
                (amplitude * (w * t).sin(), amplitude * w * (w * t).cos())
            }
            SignalDesc::Sweep {
                amplitude,
                f_start_hz,
                f_end_hz,
            } => {
                let k = (f_end_hz - f_start_hz) / duration.max(1e-12);
                let ph = tau * (f_start_hz * t + 0.5 * k * t * t);
                let w = tau * (f_start_hz + k * t);
                (amplitude * ph.sin(), amplitude * w * ph.cos())
            }
            SignalDesc::Random { .. } => {
                let mut v = 0.0;
                let mut d = 0.0;
                for &(f, a, p) in &self.comps {
                    let w = tau * f;
                    v += a * (w * t + p).sin();
                    d += a * w * (w * t + p).cos();
                }
                (v, d)
            }
        }
    }
}

/// Provenance of a run as JSON (the CSV sidecar).
fn provenance_json(model: &Model, lines: &[String], equilibrium: bool) -> serde_json::Value {
    let sc = &model.desc.scenario;
    serde_json::json!({
        "model": model.name,
        "description": model.path.display().to_string(),
        "emvib": model.provenance.emvib_version,
        "files": model.provenance.files.iter().map(|(p, h)| serde_json::json!({"path": p, "sha256": h})).collect::<Vec<_>>(),
        "overrides": model.provenance.overrides,
        "seed": sc.seed,
        "dt_s": sc.dt,
        "duration_s": sc.duration,
        "output_rate_hz": sc.output_rate_hz,
        "equilibrium": equilibrium,
        "provenance": lines,
        "time_axis": "channels on k/rate_hz from t = 0 to the last simulated instant; anti-alias FIR (Kaiser-windowed sinc, passband 0.8 x output Nyquist, >= 80 dB alias rejection), delay compensated",
    })
}

/// The sinks of a run, in finishing order: the analysis (it publishes
/// images), the caller's extra sinks, CSV, the recording (stores the images).
/// A new sink is one more `push` here.
fn build_sinks(
    model: &Arc<Model>,
    opts: &RunOptions,
    sensors: &SensorSet,
    provenance: &[String],
    equilibrium: bool,
    extra: Vec<Box<dyn Sink>>,
) -> Result<Sinks> {
    let ch = &sensors.channels;
    let delays: Vec<f64> = (0..ch.len()).map(|c| sensors.delay(c)).collect();
    let wants_maps = opts.rrd.is_some() || opts.plots.is_some();
    let mut sinks = Sinks::default();
    if let (Some(a), true) = (&model.desc.analysis, wants_maps) {
        sinks.push(Box::new(crate::analysis::AnalysisSink::new(
            a,
            ch,
            &model.path,
            opts.plots.clone(),
            opts.quiet,
        )?));
    }
    for s in extra {
        sinks.push(s);
    }
    if let Some(p) = &opts.csv {
        sinks.push(Box::new(CsvSink::create(
            p,
            ch,
            &delays,
            model.desc.scenario.output_rate_hz,
            provenance_json(model, provenance, equilibrium),
        )?));
    }
    if let Some(p) = &opts.rrd {
        sinks.push(Box::new(RerunWriter::create(
            p, model, provenance, ch, &delays,
        )?));
    }
    Ok(sinks)
}

fn progress_bar(duration: f64) -> indicatif::ProgressBar {
    let b = indicatif::ProgressBar::new((duration * 1000.0).round().max(1.0) as u64);
    b.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {msg} simulated, {elapsed} elapsed, ETA {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    b
}

/// Runs the model's scenario. `stop` interrupts the run cleanly when set.
pub fn run(
    model: Arc<Model>,
    opts: &RunOptions,
    stop: Option<Arc<AtomicBool>>,
) -> Result<RunSummary> {
    run_with(model, opts, stop, Vec::new())
}

/// The scenario's excitation signal on its input (none without
/// `[scenario.excitation]`).
fn excitation(model: &Model, w: &World) -> Result<Option<Signal>> {
    let sc = &model.desc.scenario;
    Ok(match &sc.excitation {
        None => None,
        Some(ex) => {
            let k = w
                .inputs
                .iter()
                .position(|i| i.name == ex.input)
                .ok_or_else(|| {
                    Error::input(
                        &model.path,
                        format!(
                            "scenario.excitation.input = '{}': no such entry in [inputs]",
                            ex.input
                        ),
                    )
                })?;
            if matches!(w.inputs[k].kind, InputKind::Prescribed { .. }) {
                return Err(Error::input(
                    &model.path,
                    "scenario.excitation: prescribed-motion inputs are driven by `emvib frf --verify`, not by a run",
                ));
            }
            Some(Signal::new(ex.signal.clone(), k, sc.seed, sc.duration))
        }
    })
}

/// Largest loop-closure error of the world's constraints.
fn loop_error(w: &World) -> f64 {
    w.constraint_errors()
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
}

/// What the step loop reads: the excitation, the options, the stop flag,
/// the scenario and the run's start time.
struct LoopInputs<'a> {
    signal: Option<&'a Signal>,
    opts: &'a RunOptions,
    stop: Option<&'a AtomicBool>,
    sc: &'a crate::model::description::ScenarioDesc,
    t0: std::time::Instant,
}

/// The step loop's account: steps done, what stopped it, the largest loop
/// error and the time spent in the sinks.
struct StepLoop {
    steps: u64,
    failure: Option<Error>,
    interrupted: bool,
    max_loop: f64,
    sink_s: f64,
}

impl StepLoop {
    /// Steps the world to the scenario's end (or a failure, a write error or
    /// the stop flag), feeding every step's samples and the display-rate
    /// poses to the sinks.
    fn run(
        &mut self,
        w: &mut World,
        sensors: &mut SensorSet,
        sinks: &mut Sinks,
        dog: &mut watchdog::Watchdog,
        inputs: &LoopInputs,
    ) {
        let sc = inputs.sc;
        let n_steps = (sc.duration / sc.dt).round() as u64;
        let display_every = ((1.0 / sc.display_rate_hz) / sc.dt).round().max(1.0) as u64;
        let mut bar: Option<indicatif::ProgressBar> = None;
        let mut write_err = None;
        for step in 0..n_steps {
            if self.failure.is_some() {
                break;
            }
            if inputs.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                self.interrupted = true;
                break;
            }
            if let Some(sig) = inputs.signal {
                let (v, d) = sig.eval(w.t, inputs.sc.duration);
                w.input_values[sig.input] = v;
                w.input_rates[sig.input] = d;
                w.update_excitation();
            }
            if let Err(e) = w.step().and_then(|_| dog.after_step(w)) {
                self.failure = Some(e);
                break;
            }
            self.steps += 1;
            if inputs.opts.loop_error {
                self.max_loop = self.max_loop.max(loop_error(w));
            }
            sensors.sample(w);
            let ts = std::time::Instant::now();
            sensors.decimate_at(|c, t, v| {
                if let Err(e) = sinks.sample(c, t, v) {
                    write_err.get_or_insert(e);
                }
            });
            if (step + 1) % display_every == 0 && write_err.is_none() {
                if let Err(e) = sinks.poses(w.t, w.body_states()) {
                    write_err = Some(e);
                }
            }
            self.sink_s += ts.elapsed().as_secs_f64();
            if let Some(e) = write_err.take() {
                self.failure = Some(e);
                break;
            }
            if inputs.opts.progress && bar.is_none() && inputs.t0.elapsed().as_secs_f64() > 1.0 {
                bar = Some(progress_bar(inputs.sc.duration));
            }
            if let Some(b) = &bar {
                if step % 256 == 0 {
                    b.set_position((w.t * 1000.0).round() as u64);
                    b.set_message(format!("{:.3} s of {:.3} s", w.t, inputs.sc.duration));
                }
            }
        }
        if let Some(b) = bar {
            b.finish_and_clear();
        }
    }
}

/// [`run`] with extra sinks fed beside the outputs of `opts` (e.g. the ride
/// statistics of [`ride`]).
pub fn run_with(
    model: Arc<Model>,
    opts: &RunOptions,
    stop: Option<Arc<AtomicBool>>,
    extra: Vec<Box<dyn Sink>>,
) -> Result<RunSummary> {
    let sc = model.desc.scenario.clone();
    let equilibrium = opts.equilibrium.unwrap_or(sc.equilibrium);
    // Outputs never overwrite an input or each other (exit 2 before any work).
    let mut claimed = crate::record::output::OutputSet::for_model(&model);
    claimed.claim_all(&[
        (opts.rrd.as_deref(), "--out"),
        (opts.csv.as_deref(), "--csv"),
    ])?;
    if let Some(d) = &opts.plots {
        claimed.claim_dir(d, "--plots")?;
    }
    let (mut w, eq, limit) = prepare(model.clone(), equilibrium)?;
    let mut sensors = SensorSet::new(&w)?;
    sensors.align_output_grid();
    // The CSV's sidecar and its files of other rates are outputs too.
    if let Some(p) = &opts.csv {
        claimed.claim(&crate::record::csv::meta_path(p), "--csv (its .meta.json)")?;
        for r in crate::record::csv::rates(&sensors.channels) {
            let q = crate::record::csv::path_for_rate(p, r, sc.output_rate_hz);
            if q != *p {
                claimed.claim(&q, "--csv (the file of another rate)")?;
            }
        }
    }
    let mut provenance = model.provenance.lines();
    provenance.push(format!("seed {}", sc.seed));
    provenance.push(format!("dt {}", sc.dt));
    provenance.push(format!("equilibrium {}", equilibrium));

    // Excitation signal.
    let signal = excitation(&model, &w)?;

    let mem = opts.keep_channels.then(|| {
        let n = sensors.channels.len();
        std::rc::Rc::new(std::cell::RefCell::new(Recorded {
            channels: sensors.channels.clone(),
            t: vec![Vec::new(); n],
            v: vec![Vec::new(); n],
            provenance: provenance.clone(),
        }))
    });
    let mut extra = extra;
    if let Some(m) = &mem {
        extra.push(Box::new(MemorySink(m.clone())));
    }
    let mut sinks = build_sinks(&model, opts, &sensors, &provenance, equilibrium, extra)?;
    sinks.timed = opts.time_sinks;
    let t0 = std::time::Instant::now();
    let mut sink_s = 0.0;
    let mut failure = None;
    let mut max_loop = 0.0f64;
    if opts.loop_error {
        max_loop = loop_error(&w);
    }
    // The start state is the first sample of every channel (t = 0).
    let ts = std::time::Instant::now();
    sensors.sample(&w);
    let mut write_err = None;
    sensors.decimate_at(|c, t, v| {
        if let Err(e) = sinks.sample(c, t, v) {
            write_err.get_or_insert(e);
        }
    });
    if write_err.is_none() {
        if let Err(e) = sinks.poses(w.t, w.body_states()) {
            write_err = Some(e);
        }
    }
    sink_s += ts.elapsed().as_secs_f64();
    if let Some(e) = write_err.take() {
        failure = Some(e);
    }
    let mut dog = watchdog::Watchdog::new(&w).with_step_check(limit.as_ref());
    let mut lp = StepLoop {
        steps: 0,
        failure,
        interrupted: false,
        max_loop,
        sink_s,
    };
    let inputs = LoopInputs {
        signal: signal.as_ref(),
        opts,
        stop: stop.as_deref(),
        sc: &sc,
        t0,
    };
    lp.run(&mut w, &mut sensors, &mut sinks, &mut dog, &inputs);
    let StepLoop {
        steps,
        mut failure,
        interrupted,
        max_loop,
        mut sink_s,
    } = lp;
    let mut warnings = Vec::new();
    if let (Some(m), None) = (&dog.step_warning, &failure) {
        if !opts.quiet {
            eprintln!("warning: {m}");
        }
        warnings.push(m.clone());
    }
    let wall_s = t0.elapsed().as_secs_f64();
    // The last outputs up to the last simulated instant (also after a
    // failure or an interruption).
    let ts = std::time::Instant::now();
    let mut write_err = None;
    sensors.flush(|c, t, v| {
        if let Err(e) = sinks.sample(c, t, v) {
            write_err.get_or_insert(e);
        }
    });
    let end = RunEnd {
        t: w.t,
        interrupted,
        failure: failure
            .as_ref()
            .map(|f: &Error| f.to_string())
            .or_else(|| write_err.as_ref().map(|e| e.to_string())),
        warnings,
    };
    let (outputs, _) = sinks.finish(&end)?;
    sink_s += ts.elapsed().as_secs_f64();
    if let (Some(e), None) = (write_err, &failure) {
        failure = Some(e);
    }
    Ok(RunSummary {
        steps,
        sim_time: w.t,
        wall_s,
        sink_s,
        equilibrium: eq,
        step_limit: limit,
        interrupted,
        failure,
        outputs,
        max_loop_error: max_loop,
        sink_times: sinks.timings(),
        recorded: mem.map(|m| m.take()),
    })
}

//! Running a scenario: world set-up (equilibrium, initial conditions, step
//! check), the fixed-step loop with sensors and outputs, and its summary.

pub mod interrupt;
pub mod ride;
pub mod watchdog;

use crate::error::{Error, Result};
use crate::linear::{linearize, modal};
use crate::model::Model;
use crate::model::description::SignalDesc;
use crate::record::csv::{CsvWriter, path_for_rate};
use crate::record::rerun_out::RerunWriter;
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
    /// Folder for the PNG files of `[analysis]` and `[[spectrograms]]` (default: none).
    pub plots: Option<PathBuf>,
    /// Keep every channel in memory and return it in [`RunSummary::recorded`]
    /// (for library callers: the Python bindings, sweeps; default: no).
    pub keep_channels: bool,
}

/// Channels kept in memory by a run with [`RunOptions::keep_channels`]: the
/// samples a recording would hold (decimated, at each channel's rate, times
/// shifted by the anti-alias filter delay as in the `.rrd`).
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

/// Summary of a run.
#[derive(Debug)]
pub struct RunSummary {
    pub steps: u64,
    pub sim_time: f64,
    pub wall_s: f64,
    pub equilibrium: Option<EquilibriumReport>,
    pub step_limit: Option<StepLimit>,
    pub interrupted: bool,
    /// The failure that stopped the run early (outputs are still valid).
    pub failure: Option<Error>,
    pub outputs: Vec<PathBuf>,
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

/// Runs the model's scenario. `stop` interrupts the run cleanly when set.
pub fn run(
    model: Arc<Model>,
    opts: &RunOptions,
    stop: Option<Arc<AtomicBool>>,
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
    let mut provenance = model.provenance.lines();
    provenance.push(format!("seed {}", sc.seed));
    provenance.push(format!("dt {}", sc.dt));
    provenance.push(format!("equilibrium {}", equilibrium));
    let mut outputs = Vec::new();

    // Excitation signal.
    let signal = match &sc.excitation {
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
    };

    // Writers.
    let mut rrd = match &opts.rrd {
        Some(p) => {
            outputs.push(p.clone());
            Some(RerunWriter::create(
                p,
                &model,
                &provenance,
                &sensors.channels,
            )?)
        }
        None => None,
    };
    let mut csvs: Vec<CsvWriter> = Vec::new();
    let mut csv_of = vec![(usize::MAX, 0usize); sensors.channels.len()];
    if let Some(p) = &opts.csv {
        let mut rates: Vec<f64> = Vec::new();
        for c in &sensors.channels {
            if !rates
                .iter()
                .any(|r| (r - c.rate_hz).abs() < 1e-9 * c.rate_hz)
            {
                rates.push(c.rate_hz);
            }
        }
        for r in rates {
            let cols: Vec<usize> = (0..sensors.channels.len())
                .filter(|&c| (sensors.channels[c].rate_hz - r).abs() < 1e-9 * r)
                .collect();
            let names: Vec<String> = cols
                .iter()
                .map(|&c| sensors.channels[c].name.clone())
                .collect();
            let path = path_for_rate(p, r, sc.output_rate_hz);
            if path != *p {
                claimed.claim(&path, "--csv (the file of another rate)")?;
            }
            let fi = csvs.len();
            for (k, &c) in cols.iter().enumerate() {
                csv_of[c] = (fi, k);
            }
            outputs.push(path.clone());
            csvs.push(CsvWriter::create(&path, &provenance, &names, cols)?);
        }
    }

    // Time–frequency maps: channels to keep in memory for the end of the run.
    let spectro_jobs =
        if (rrd.is_some() || opts.plots.is_some()) && !model.desc.spectrograms.is_empty() {
            crate::record::spectrogram::plan(&model.desc.spectrograms, &sensors.channels)
                .map_err(|e| Error::input(&model.path, e))?
        } else {
            Vec::new()
        };
    let mut keep = vec![false; sensors.channels.len()];
    for j in &spectro_jobs {
        for c in [Some(j.channel), j.speed, j.switching]
            .into_iter()
            .flatten()
        {
            keep[c] = true;
        }
    }
    let mut kept: Vec<crate::record::spectrogram::Record> =
        vec![Default::default(); sensors.channels.len()];
    // Spectra and spectrograms of `[analysis]`, kept in memory during the run.
    let mut analysis =
        match &model.desc.analysis {
            Some(a) if opts.plots.is_some() || rrd.is_some() => Some(
                crate::analysis::Collector::new(a, &sensors.channels, &model.path)?,
            ),
            _ => None,
        };

    let n_steps = (sc.duration / sc.dt).round() as u64;
    let display_every = ((1.0 / sc.display_rate_hz) / sc.dt).round().max(1.0) as u64;
    let t0 = std::time::Instant::now();
    let mut bar: Option<indicatif::ProgressBar> = None;
    let mut failure = None;
    let mut interrupted = false;
    let mut steps = 0;
    let delays: Vec<f64> = (0..sensors.channels.len())
        .map(|c| sensors.delay(c))
        .collect();
    let mut mem = opts.keep_channels.then(|| Recorded {
        channels: sensors.channels.clone(),
        t: vec![Vec::new(); sensors.channels.len()],
        v: vec![Vec::new(); sensors.channels.len()],
        provenance: provenance.clone(),
    });
    if let Some(r) = &rrd {
        r.log_poses(&model, w.t, w.body_states())?;
    }
    sensors.sample(&w);
    let mut dog = watchdog::Watchdog::new(&w).with_step_check(limit.as_ref());
    for step in 0..n_steps {
        if stop
            .as_ref()
            .map(|s| s.load(Ordering::Relaxed))
            .unwrap_or(false)
        {
            interrupted = true;
            break;
        }
        if let Some(sig) = &signal {
            let (v, d) = sig.eval(w.t, sc.duration);
            w.input_values[sig.input] = v;
            w.input_rates[sig.input] = d;
            w.update_excitation();
        }
        if let Err(e) = w.step().and_then(|_| dog.after_step(&mut w)) {
            failure = Some(e);
            break;
        }
        steps += 1;
        sensors.sample(&w);
        let t = w.t;
        let mut write_err = None;
        sensors.decimate(|c, v| {
            let tc = t - delays[c];
            if let Some(r) = rrd.as_mut() {
                if let Err(e) = r.push(c, tc, v) {
                    write_err.get_or_insert(e);
                }
            }
            if keep[c] {
                kept[c].t.push(tc);
                kept[c].v.push(v);
            }
            if let Some(m) = mem.as_mut() {
                m.t[c].push(tc);
                m.v[c].push(v);
            }
            if let Some(a) = analysis.as_mut() {
                a.push(c, tc, v);
            }
            let (fi, k) = csv_of[c];
            if fi != usize::MAX {
                if let Err(e) = csvs[fi].set(k, tc, v) {
                    write_err.get_or_insert(e);
                }
            }
        });
        if let Some(e) = write_err {
            failure = Some(e);
            break;
        }
        if (step + 1) % display_every == 0 {
            if let Some(r) = &rrd {
                r.log_poses(&model, w.t, w.body_states())?;
            }
        }
        if opts.progress && bar.is_none() && t0.elapsed().as_secs_f64() > 1.0 {
            let b = indicatif::ProgressBar::new(n_steps);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} steps, {elapsed} elapsed, eta {eta}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            bar = Some(b);
        }
        if let Some(b) = &bar {
            if step % 256 == 0 {
                b.set_position(step + 1);
            }
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if let (Some(m), None) = (&dog.step_warning, &failure) {
        if !opts.quiet {
            eprintln!("warning: {m}");
        }
        if let Some(r) = &rrd {
            let _ = r.log_text("warnings/step_check", m);
        }
    }
    let wall_s = t0.elapsed().as_secs_f64();
    // Maps of what was recorded (also after a failure: up to that moment).
    if let Some(dir) = &opts.plots {
        if !spectro_jobs.is_empty() {
            std::fs::create_dir_all(dir).map_err(|e| Error::output(dir, e))?;
        }
    }
    for j in &spectro_jobs {
        match crate::record::spectrogram::render(j, &kept) {
            Ok(img) => {
                if let Some(dir) = &opts.plots {
                    let p = dir.join(format!("{}.png", j.name));
                    img.write_png(&p).map_err(|e| Error::output(&p, e))?;
                    outputs.push(p);
                }
                if let Some(r) = &rrd {
                    r.log_image(&format!("spectrograms/{}", j.name), &img)?;
                }
            }
            Err(e) => {
                if !opts.quiet {
                    eprintln!("warning: {e}");
                }
            }
        }
    }
    if let (Some(a), None, false) = (&analysis, &failure, interrupted) {
        let (files, skipped) = a.finish(opts.plots.as_deref(), rrd.as_ref().map(|r| r.stream()))?;
        outputs.extend(files);
        for m in skipped {
            if !opts.quiet {
                eprintln!("warning: analysis skipped: {m}");
            }
            if let Some(r) = &rrd {
                let _ = r.log_text("analysis/skipped", &m);
            }
        }
    }
    // Every output is closed, also when one of them fails.
    let mut close_err = None;
    if let Some(r) = rrd.take() {
        if let Some(f) = &failure {
            let _ = r.log_text("failure", &f.to_string());
        }
        if let Err(e) = r.finish() {
            close_err.get_or_insert(e);
        }
    }
    for c in csvs {
        if let Err(e) = c.finish() {
            close_err.get_or_insert(e);
        }
    }
    if let Some(e) = close_err {
        failure.get_or_insert(e);
    }
    Ok(RunSummary {
        steps,
        sim_time: w.t,
        wall_s,
        equilibrium: eq,
        step_limit: limit,
        interrupted,
        failure,
        outputs,
        recorded: mem,
    })
}

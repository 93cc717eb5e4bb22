//! Time-domain cross-validation of an FRF: the same world is excited by a
//! periodic random multisine (flat amplitude spectrum, random phases, one
//! period per analysis segment so the estimate is leakage-free) on the input,
//! the input and the outputs are anti-alias decimated by the sensors' FIR,
//! and the H1 estimate `G_xy/G_xx` (Welch, rectangular window on whole periods, 50 % overlap) is compared with
//! the linear FRF where the coherence exceeds 0.95.
//!
//! Excitation levels keep the run linear: force inputs at 0.1 % of the
//! model's weight RMS, road inputs at 1 mm RMS, prescribed motion at 1 mm RMS
//! displacement (the body then moves kinematically; the input signal for H1
//! is its measured acceleration along the input direction).
//!
//! Start: the run begins on the linear model's periodic steady state of the
//! multisine, `q(0) = T Σ Im(Z_k U_k)`, `q̇(0) = T Σ Im(jω_k Z_k U_k)` with
//! `Z_k = (K − ω_k²M + jω_k C)⁻¹ (B₀ + jω_k B₁ − ω_k²B₂)` and `U_k` the line's
//! complex amplitude (plus the prescribed body's own displacement and
//! velocity), so that lightly damped modes do not leave a start-up transient
//! in the analysed record (a mode of damping ratio ζ decays over `1/(ζω)`,
//! far longer than the one-period settling for ζ ≈ 0.002 at 2 Hz). The time
//! domain is still the nonlinear simulation: an error of the linear model
//! shows up as a transient and as the simulated steady state.

use super::frf;
use super::linearize::{InputQuantity, LinearModel, linearize};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::sensor::SensorSet;
use crate::signal::decimate::Decimator;
use crate::signal::psd::{WelchConfig, frf_h1};
use crate::world::{InputKind, World};
use rand::{Rng, SeedableRng};
use std::sync::Arc;

/// Result of a verification run.
#[derive(Clone, Debug)]
pub struct VerifyReport {
    pub outputs: Vec<String>,
    /// Per output: (largest |ΔdB|, frequency [Hz] where it occurs, points compared).
    pub worst: Vec<(f64, f64, usize)>,
    /// H1 frequencies [Hz], H1 magnitude [dB], coherence and linear FRF [dB], per output.
    pub freqs_hz: Vec<f64>,
    pub h1_db: Vec<Vec<f64>>,
    pub coherence: Vec<Vec<f64>>,
    pub linear_db: Vec<Vec<f64>>,
    pub simulated_s: f64,
    pub fs_hz: f64,
}

/// Runs the time-domain check of the FRF from `input` to `outputs` over
/// `[f_lo, f_hi]` with `duration` seconds of analysed excitation, at the RMS
/// level `rms` of the input signal (N, N m, m of road or m of prescribed
/// displacement; `None`: the default levels of the module doc). A
/// smaller level keeps a model with strong kinematic nonlinearity near the
/// input in its linear range where the outputs are far below the input.
pub fn verify_at(
    model: Arc<Model>,
    input: &str,
    outputs: &[String],
    f_lo: f64,
    f_hi: f64,
    duration: f64,
    seed: u64,
    rms: Option<f64>,
) -> Result<VerifyReport> {
    if let Some(r) = rms {
        if !(r > 0.0 && r.is_finite()) {
            return Err(Error::input("--verify-rms", format!("{r} must be > 0")));
        }
    }
    let (mut w, _, _) = crate::sim::prepare(model.clone(), true)?;
    let saved = w.save_state();
    let lm = linearize(&mut w, &[input.to_string()], outputs)?;
    w.restore_state(&saved);
    let k = w
        .inputs
        .iter()
        .position(|i| i.name == input)
        .expect("linearize resolved it");
    let quantity = lm.inputs[0].quantity;

    let plan = RunPlan::new(w.dt, f_lo, f_hi, duration);
    let lines = multisine_lines(&plan, f_lo, f_hi, seed);
    let rms = rms.unwrap_or(match quantity {
        InputQuantity::Force => 1e-3 * model.total_mass() * model.gravity.length().max(1.0),
        InputQuantity::Displacement | InputQuantity::Acceleration => 1e-3,
    });
    let amp = rms * (2.0 / lines.len().max(1) as f64).sqrt();
    let sine = Multisine { lines, amp };

    // Channels: input measure + selected outputs.
    let mut sensors = SensorSet::new(&w)?;
    let out_idx: Vec<usize> = lm
        .output_names
        .iter()
        .map(|n| {
            sensors
                .channels
                .iter()
                .position(|c| &c.name == n)
                .expect("resolved")
        })
        .collect();
    let mut dec: Vec<Decimator> = (0..=out_idx.len())
        .map(|_| Decimator::new(plan.factor).map_err(|e| Error::input("--verify", e.to_string())))
        .collect::<Result<_>>()?;
    if let InputKind::Prescribed { .. } = w.inputs[k].kind {
        w.activate_prescribed(k)?;
    }
    start_on_steady_state(&mut w, &lm, k, &sine);
    let (x, ys) = record(&mut w, &mut sensors, &mut dec, &out_idx, k, &sine, &plan)?;
    compare(&lm, input, &x, &ys, &plan, f_lo, f_hi)
}

/// Analysis rate, segment length and run length of a verification run.
struct RunPlan {
    /// Decimation factor from the step rate to the analysis rate.
    factor: usize,
    /// Analysis sampling rate [Hz].
    fs: f64,
    /// Samples per analysis segment (one multisine period).
    nperseg: usize,
    /// Segment (period) length [s].
    t_seg: f64,
    /// Settling time before the analysed record [s].
    settle: f64,
    /// Simulated time [s].
    total: f64,
}

impl RunPlan {
    /// Plans the run for step `dt`, band `[f_lo, f_hi]` and `duration` s of analysed excitation.
    fn new(dt: f64, f_lo: f64, f_hi: f64, duration: f64) -> Self {
        // Analysis rate: the largest decimation of the step rate that keeps 4 f_hi.
        let step_rate = 1.0 / dt;
        let factor = ((step_rate / (4.0 * f_hi)).floor() as usize).max(1);
        let fs = step_rate / factor as f64;
        // Segment of 4 s (0.25 Hz resolution) or longer if f_lo needs it.
        let t_seg = (4.0f64).max(4.0 / f_lo);
        let nperseg = (t_seg * fs).round() as usize;
        let t_seg = nperseg as f64 / fs;
        let n_per = (duration / t_seg).ceil().max(2.0) as usize;
        let settle = t_seg; // one period to let the transient die away
        let total = settle + n_per as f64 * t_seg;
        RunPlan {
            factor,
            fs,
            nperseg,
            t_seg,
            settle,
            total,
        }
    }
}

/// Lines (frequency [Hz], random phase) of the multisine on the segment's frequency grid.
fn multisine_lines(plan: &RunPlan, f_lo: f64, f_hi: f64, seed: u64) -> Vec<(f64, f64)> {
    let df = 1.0 / plan.t_seg;
    let k0 = (f_lo / df).ceil().max(1.0) as usize;
    let k1 = ((f_hi * 1.05).min(0.45 * plan.fs) / df).floor() as usize;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (k0..=k1)
        .map(|i| (i as f64 * df, rng.random::<f64>() * std::f64::consts::TAU))
        .collect()
}

/// The excitation signal: a sum of sines of equal amplitude.
struct Multisine {
    /// (frequency [Hz], phase [rad]) per line.
    lines: Vec<(f64, f64)>,
    /// Amplitude of each line.
    amp: f64,
}

impl Multisine {
    /// Value and time derivative of the signal at `t`.
    fn at(&self, t: f64) -> (f64, f64) {
        let tau = std::f64::consts::TAU;
        let amp = self.amp;
        let mut v = 0.0;
        let mut d = 0.0;
        for &(f, ph) in &self.lines {
            let a = tau * f * t + ph;
            v += amp * a.sin();
            d += amp * tau * f * a.cos();
        }
        (v, d)
    }
}

/// Puts `w` on the linear model's periodic steady state of the multisine at t = 0 (see module doc).
fn start_on_steady_state(w: &mut World, lm: &LinearModel, k: usize, sine: &Multisine) {
    use num_complex::Complex64;
    use rapier3d_f64::na::{DMatrix, DVector};
    let tau = std::f64::consts::TAU;
    let amp = sine.amp;
    let li = &lm.inputs[0];
    let r = lm.ncoords();
    let n = w.ndofs;
    let c = |x: f64| Complex64::new(x, 0.0);
    let mut z0 = DVector::<f64>::zeros(r);
    let mut zd0 = DVector::<f64>::zeros(r);
    for &(f, ph) in &sine.lines {
        let om = tau * f;
        let jw = Complex64::new(0.0, om);
        let dm = DMatrix::from_fn(r, r, |i, j| {
            c(lm.k[(i, j)] - om * om * lm.m[(i, j)]) + jw * lm.c[(i, j)]
        });
        let rhs = DVector::from_fn(r, |i, _| c(li.b0[i] - om * om * li.b2[i]) + jw * li.b1[i]);
        let Some(zk) = dm.lu().solve(&rhs) else {
            continue;
        };
        // u(t) = amp sin(ωt + φ) = Im(amp e^{j(ωt + φ)}).
        let u0 = Complex64::from_polar(amp, ph);
        for i in 0..r {
            z0[i] += (zk[i] * u0).im;
            zd0[i] += (zk[i] * u0 * jw).im;
        }
    }
    let mut q0 = &lm.t * &z0;
    let mut v0 = &lm.t * &zd0;
    if let InputKind::Prescribed {
        body, direction, ..
    } = w.inputs[k].kind
    {
        let (p0, pd0) = sine.at(0.0);
        let off = w.body_dof(body).expect("prescribed body is free");
        for a in 0..3 {
            q0[off + a] += direction[a] * p0;
            v0[off + a] += direction[a] * pd0;
        }
    }
    debug_assert_eq!(q0.len(), n);
    let mut vel = w.velocities();
    w.displace(q0.as_slice());
    for (v, d) in vel.iter_mut().zip(v0.iter()) {
        *v += d;
    }
    w.set_velocities(&vel);
}

/// Steps the excited world and returns the decimated input measure and
/// outputs (`out_idx` channels) after the settling period.
fn record(
    w: &mut World,
    sensors: &mut SensorSet,
    dec: &mut [Decimator],
    out_idx: &[usize],
    k: usize,
    sine: &Multisine,
    plan: &RunPlan,
) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let kind = w.inputs[k].kind.clone();
    let mut x = Vec::new();
    let mut ys = vec![Vec::new(); out_idx.len()];
    let skip_steps = (plan.settle / w.dt).round() as usize;
    let n_steps = (plan.total / w.dt).round() as usize;
    let (mut prev_v, body_dir) = match kind {
        InputKind::Prescribed {
            body, direction, ..
        } => (
            w.body_states()[body].linvel.dot(direction),
            Some((body, direction)),
        ),
        _ => (0.0, None),
    };
    sensors.sample(w);
    for n in 0..n_steps {
        let t = w.t;
        match kind {
            InputKind::Prescribed { .. } => {
                let (p, pd) = sine.at(t + w.dt);
                w.input_values[k] = p;
                w.input_rates[k] = pd;
            }
            _ => {
                let (v, d) = sine.at(t);
                w.input_values[k] = v;
                w.input_rates[k] = d;
                w.update_excitation();
            }
        }
        let u_now = w.input_values[k];
        w.step()?;
        let raw = sensors.sample(w).to_vec();
        let xin = match body_dir {
            Some((b, d)) => {
                let v = w.body_states()[b].linvel.dot(d);
                let a = (v - prev_v) / w.dt;
                prev_v = v;
                a
            }
            None => u_now,
        };
        let keep = n >= skip_steps;
        if let Some(v) = dec[0].push(xin) {
            if keep {
                x.push(v);
            }
        }
        for (j, &c) in out_idx.iter().enumerate() {
            if let Some(v) = dec[j + 1].push(raw[c]) {
                if keep {
                    ys[j].push(v);
                }
            }
        }
    }
    Ok((x, ys))
}

/// H1 estimates of the recorded signals against the linear FRF of `lm`,
/// compared over `[f_lo, f_hi]` where the coherence exceeds 0.95.
fn compare(
    lm: &LinearModel,
    input: &str,
    x: &[f64],
    ys: &[Vec<f64>],
    plan: &RunPlan,
    f_lo: f64,
    f_hi: f64,
) -> Result<VerifyReport> {
    let fs = plan.fs;
    let nperseg = plan.nperseg;
    // The excitation repeats every segment: a rectangular window is leakage-free.
    let cfg = WelchConfig::hann(nperseg)
        .with_window(crate::signal::window::WindowKind::Rectangular)
        .with_overlap(nperseg / 2);
    let mut worst = Vec::new();
    let mut h1_db = Vec::new();
    let mut coh = Vec::new();
    let mut lin_db = Vec::new();
    let mut freqs = Vec::new();
    for (j, y) in ys.iter().enumerate() {
        let n = x.len().min(y.len());
        let est = frf_h1(&x[..n], &y[..n], fs, &cfg)
            .map_err(|e| Error::input("--verify", e.to_string()))?;
        let lin = frf::frf_fast(lm, input, &est.freqs_hz);
        let mut w_db: (f64, f64, usize) = (0.0, f64::NAN, 0);
        let hdb: Vec<f64> = est
            .h1
            .iter()
            .map(|h| 20.0 * h.norm().max(1e-300).log10())
            .collect();
        let ldb = lin.db(j);
        for (i, f) in est.freqs_hz.iter().enumerate() {
            if *f < f_lo || *f > f_hi || est.coherence[i] <= 0.95 || !hdb[i].is_finite() {
                continue;
            }
            let d = (hdb[i] - ldb[i]).abs();
            w_db.2 += 1;
            if d > w_db.0 {
                w_db.0 = d;
                w_db.1 = *f;
            }
        }
        worst.push(w_db);
        h1_db.push(hdb);
        coh.push(est.coherence.clone());
        lin_db.push(ldb);
        freqs = est.freqs_hz.clone();
    }
    Ok(VerifyReport {
        outputs: lm.output_names.clone(),
        worst,
        freqs_hz: freqs,
        h1_db,
        coherence: coh,
        linear_db: lin_db,
        simulated_s: plan.total,
        fs_hz: fs,
    })
}

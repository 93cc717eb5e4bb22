//! Ride statistics of a scenario run (`emvib ride`): peak, RMS, crest
//! factor and the ISO 2631-1 frequency-weighted measures of acceleration
//! channels.
//!
//! The scenario runs through [`crate::sim::run_with`], the code path of
//! `emvib run` (static equilibrium, initial conditions, the excitation
//! signal, road, driver and railway operation of the description), without
//! files: a sink keeps the chosen channels, each at its sensor rate on the
//! recording time axis (anti-alias filtered, decimated and delay
//! compensated as in a recording), from `skip` seconds on. Each is reduced to
//!
//! - RMS `√((1/N) Σ a²)`, peak `max |a|` and crest factor peak/RMS
//!   ([`crate::signal::metrics`]),
//! - for z components (W_k) and x, y components (W_d) of ISO 2631-1:1997
//!   Annex A (axis multipliers `k` of §7.2 not applied), on the weighted
//!   signal `a_w` ([`crate::signal::iso2631::weight_fft`], exact weighting on
//!   the DFT bins of the record): the weighted RMS (eq. 1), the weighted
//!   crest factor, the maximum transient vibration value MTVV (eq. 3,
//!   running RMS with integration time τ = 1 s, the largest value over the
//!   record) and the vibration dose value VDV `(∫ a_w⁴ dt)^¼` (eq. 5) [m/s^1.75].
//!
//! The largest loop-closure error over the run (the gap the rapier impulse
//! joints leave, [`crate::world::World::constraint_errors`]) is reported beside.

use crate::error::{Error, Result};
use crate::model::Model;
use crate::record::sink::{Artifact, RunEnd, Sink};
use crate::sensor::Channel;
use crate::signal::iso2631::{Weighting, mtvv, vdv, weight_fft};
use crate::signal::metrics;
use serde::Serialize;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// Integration time of the running RMS for MTVV [s] (ISO 2631-1 §6.3.1).
pub const MTVV_TAU_S: f64 = 1.0;

/// Statistics of one channel.
#[derive(Clone, Debug, Serialize)]
pub struct ChannelStats {
    pub name: String,
    pub unit: String,
    pub rate_hz: f64,
    pub samples: usize,
    /// [unit]
    pub rms: f64,
    /// [unit]
    pub peak: f64,
    /// peak / RMS [1]
    pub crest_factor: f64,
    /// Weighting applied for the weighted measures (`Wk`, `Wd`), if any.
    pub weighting: Option<String>,
    /// ISO 2631-1 weighted RMS [m/s²].
    pub weighted_rms: Option<f64>,
    /// Crest factor of the weighted signal [1].
    pub weighted_crest_factor: Option<f64>,
    /// Maximum transient vibration value (τ = 1 s) [m/s²].
    pub mtvv: Option<f64>,
    /// Vibration dose value [m/s^1.75].
    pub vdv: Option<f64>,
}

/// Result of a ride run.
#[derive(Clone, Debug, Serialize)]
pub struct RideReport {
    pub model: String,
    pub simulated_s: f64,
    pub skipped_s: f64,
    pub wall_s: f64,
    pub steps: u64,
    /// Largest loop-closure error over the run [m or rad] (0 without loops).
    pub max_loop_error: f64,
    pub channels: Vec<ChannelStats>,
}

/// Keeps the chosen channels' samples from `skip` s on.
struct Keep {
    chosen: Vec<bool>,
    skip: f64,
    series: Arc<Mutex<Vec<Vec<f64>>>>,
}

impl Sink for Keep {
    fn name(&self) -> &'static str {
        "ride"
    }

    fn sample(&mut self, c: usize, t: f64, v: f64) -> Result<()> {
        if self.chosen[c] && t >= self.skip - 1e-12 {
            if let Ok(mut s) = self.series.lock() {
                s[c].push(v);
            }
        }
        Ok(())
    }
    fn finish(&mut self, _: &RunEnd, _: &mut Vec<Artifact>) -> Result<Vec<PathBuf>> {
        Ok(Vec::new())
    }
}

/// Weighting of a channel by its name: W_k for `.z`, W_d for `.x`/`.y`
/// components of accelerations (m/s²).
pub fn weighting_of(ch: &Channel) -> Option<Weighting> {
    if ch.unit != "m/s²" {
        None
    } else if ch.name.ends_with(".z") {
        Some(Weighting::Wk)
    } else if ch.name.ends_with(".x") || ch.name.ends_with(".y") {
        Some(Weighting::Wd)
    } else {
        None
    }
}

/// The statistics of one record `x` of channel `ch`.
pub fn stats(ch: &Channel, x: &[f64]) -> std::result::Result<ChannelStats, String> {
    let bad = |e: crate::signal::SignalError| format!("channel {}: {e}", ch.name);
    let s = metrics::summary(x).map_err(bad)?;
    let weighting = weighting_of(ch);
    let (mut aw_rms, mut aw_cf, mut mt, mut vd) = (None, None, None, None);
    if let (Some(wt), true) = (weighting, x.len() >= 2) {
        let aw = weight_fft(x, ch.rate_hz, wt).map_err(bad)?;
        let r = metrics::rms(&aw).map_err(bad)?;
        aw_rms = Some(r);
        aw_cf = Some(if r > 0.0 {
            metrics::peak(&aw).map_err(bad)? / r
        } else {
            0.0
        });
        mt = Some(mtvv(&aw, ch.rate_hz, MTVV_TAU_S).map_err(bad)?);
        vd = Some(vdv(&aw, ch.rate_hz).map_err(bad)?);
    }
    Ok(ChannelStats {
        name: ch.name.clone(),
        unit: ch.unit.to_string(),
        rate_hz: ch.rate_hz,
        samples: x.len(),
        rms: s.rms,
        peak: s.peak,
        crest_factor: if s.rms > 0.0 { s.peak / s.rms } else { 0.0 },
        weighting: weighting.map(|w| format!("{w:?}")),
        weighted_rms: aw_rms,
        weighted_crest_factor: aw_cf,
        mtvv: mt,
        vdv: vd,
    })
}

/// Runs the scenario of `model` and reduces the chosen channels (all
/// acceleration channels when `channels` is empty; a name selects a channel
/// or every channel of a sensor). `skip` seconds at the start are left out.
pub fn ride(
    model: Arc<Model>,
    channels: &[String],
    skip: f64,
    equilibrium: bool,
) -> Result<RideReport> {
    let sc = model.desc.scenario.clone();
    if !(skip >= 0.0 && skip < sc.duration) {
        return Err(Error::input(
            "--skip",
            format!(
                "{skip} s must be ≥ 0 and below the scenario duration {} s",
                sc.duration
            ),
        ));
    }
    // The channel list as the run will build it.
    let w = crate::world::World::new(model.clone())?;
    let chans = crate::sensor::SensorSet::new(&w)?.channels;
    drop(w);
    let chosen = select(&model, &chans, channels)?;
    let mut mask = vec![false; chans.len()];
    for &c in &chosen {
        mask[c] = true;
    }
    let series = Arc::new(Mutex::new(vec![Vec::new(); chans.len()]));
    let keep = Keep {
        chosen: mask,
        skip,
        series: series.clone(),
    };
    let opts = crate::sim::RunOptions {
        equilibrium: Some(equilibrium),
        quiet: true,
        loop_error: true,
        ..Default::default()
    };
    let s = crate::sim::run_with(model.clone(), &opts, None, vec![Box::new(keep)])?;
    if let Some(f) = s.failure {
        return Err(f);
    }
    let series = series
        .lock()
        .map_err(|_| Error::simulation(s.sim_time, "ride: sample store poisoned"))?;
    let mut out = Vec::new();
    for &c in &chosen {
        out.push(stats(&chans[c], &series[c]).map_err(|e| Error::simulation(s.sim_time, e))?);
    }
    Ok(RideReport {
        model: model.name.clone(),
        simulated_s: s.sim_time,
        skipped_s: skip,
        wall_s: s.wall_s,
        steps: s.steps,
        max_loop_error: s.max_loop_error,
        channels: out,
    })
}

fn select(model: &Model, chans: &[Channel], names: &[String]) -> Result<Vec<usize>> {
    if names.is_empty() {
        let v: Vec<usize> = (0..chans.len())
            .filter(|&c| chans[c].unit == "m/s²")
            .collect();
        if v.is_empty() {
            return Err(Error::input(
                &model.path,
                "the model has no point_acceleration sensor; add one or name channels with --channels",
            ));
        }
        return Ok(v);
    }
    let mut v = Vec::new();
    for n in names {
        let hits: Vec<usize> = (0..chans.len())
            .filter(|&c| &chans[c].name == n || &chans[c].sensor == n)
            .collect();
        if hits.is_empty() {
            let all: Vec<String> = chans.iter().map(|c| c.name.clone()).collect();
            return Err(Error::input(
                &model.path,
                format!(
                    "--channels {n}: no sensor channel of that name{}",
                    crate::model::overrides::suggest(n, &all, "sensors")
                ),
            ));
        }
        v.extend(hits);
    }
    Ok(v)
}

fn opt(v: Option<f64>, w: usize) -> String {
    match v {
        Some(x) => format!("{x:>w$.4}"),
        None => format!("{:>w$}", "-"),
    }
}

impl RideReport {
    /// Text table.
    pub fn table(&self) -> String {
        let mut s = format!(
            "{}: {:.3} s simulated ({} steps, statistics from t = {} s) in {:.2} s wall, real-time factor {:.2}; largest loop-closure error {:.2e}\n",
            self.model,
            self.simulated_s,
            self.steps,
            self.skipped_s,
            self.wall_s,
            if self.wall_s > 0.0 {
                self.simulated_s / self.wall_s
            } else {
                f64::INFINITY
            },
            self.max_loop_error
        );
        s.push_str(&format!(
            "{:<28} {:>8} {:>10} {:>10} {:>6} {:>4} {:>10} {:>6} {:>10} {:>10}\n",
            "channel", "unit", "peak", "RMS", "crest", "wt", "a_w RMS", "crest", "MTVV", "VDV"
        ));
        for c in &self.channels {
            s.push_str(&format!(
                "{:<28} {:>8} {:>10.4} {:>10.4} {:>6.2} {:>4} {} {} {} {}\n",
                c.name,
                c.unit,
                c.peak,
                c.rms,
                c.crest_factor,
                c.weighting.clone().unwrap_or_else(|| "-".into()),
                opt(c.weighted_rms, 10),
                match c.weighted_crest_factor {
                    Some(x) => format!("{x:>6.2}"),
                    None => format!("{:>6}", "-"),
                },
                opt(c.mtvv, 10),
                opt(c.vdv, 10),
            ));
        }
        s.push_str("a_w RMS, MTVV [m/s²] (τ = 1 s) and VDV [m/s^1.75] per ISO 2631-1 (W_k for z, W_d for x and y; no axis multipliers)\n");
        s
    }

    /// CSV: one header row (provenance in the `.meta.json` sidecar).
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "channel,unit,rate_hz,samples,peak,rms,crest_factor,weighting,weighted_rms [m/s²],weighted_crest_factor,mtvv [m/s²],vdv [m/s^1.75]\n",
        );
        let o = |v: Option<f64>| v.map(|x| format!("{x:.6e}")).unwrap_or_default();
        for c in &self.channels {
            s.push_str(&format!(
                "{},{},{},{},{:.6e},{:.6e},{:.6},{},{},{},{},{}\n",
                c.name,
                c.unit,
                c.rate_hz,
                c.samples,
                c.peak,
                c.rms,
                c.crest_factor,
                c.weighting.clone().unwrap_or_default(),
                o(c.weighted_rms),
                o(c.weighted_crest_factor),
                o(c.mtvv),
                o(c.vdv),
            ));
        }
        s
    }
}

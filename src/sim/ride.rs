//! Ride statistics of a scenario run (`emvib ride`): RMS, peak and ISO 2631-1
//! frequency-weighted RMS of acceleration channels.
//!
//! The scenario runs as `emvib run` does (static equilibrium, the road or
//! excitation of the description), without recordings. Each chosen channel is
//! taken at its sensor rate (anti-alias filtered and decimated as in a
//! recording) from `skip` seconds on, and reduced to
//!
//! - RMS `√((1/N) Σ a²)` and peak `max |a|` ([`crate::signal::metrics`]),
//! - the weighted RMS `a_w` of ISO 2631-1:1997 eq. 1 with weighting W_k for
//!   z components and W_d for x and y components (Annex A; axis multipliers
//!   `k` of §7.2 are not applied), through [`crate::signal::iso2631::weighted_rms`]
//!   (exact weighting on the DFT bins of the record).
//!
//! The largest loop-closure error over the run (the gap the rapier impulse
//! joints leave, [`World::constraint_errors`]) is reported beside.

use crate::error::{Error, Result};
use crate::model::Model;
use crate::sensor::SensorSet;
use crate::signal::iso2631::{Weighting, weighted_rms};
use crate::signal::metrics;
use crate::world::World;
use serde::Serialize;
use std::sync::Arc;

/// Statistics of one channel.
#[derive(Clone, Debug, Serialize)]
pub struct ChannelStats {
    pub name: String,
    pub rate_hz: f64,
    pub samples: usize,
    /// [m/s²]
    pub rms: f64,
    /// [m/s²]
    pub peak: f64,
    /// Weighting applied for `weighted_rms` (`Wk`, `Wd`), if any.
    pub weighting: Option<String>,
    /// ISO 2631-1 weighted RMS [m/s²].
    pub weighted_rms: Option<f64>,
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
    let (mut w, _, limit) = crate::sim::prepare(model.clone(), equilibrium)?;
    let mut sensors = SensorSet::new(&w)?;
    let chosen = select(&w, &sensors, channels)?;
    let mut series: Vec<Vec<f64>> = vec![Vec::new(); sensors.channels.len()];
    let delays: Vec<f64> = (0..sensors.channels.len())
        .map(|c| sensors.delay(c))
        .collect();
    let n_steps = (sc.duration / sc.dt).round() as u64;
    let mut max_loop = loop_error(&w);
    let t0 = std::time::Instant::now();
    sensors.sample(&w);
    let mut dog = crate::sim::watchdog::Watchdog::new(&w).with_step_check(limit.as_ref());
    for _ in 0..n_steps {
        w.step()?;
        dog.after_step(&mut w)?;
        max_loop = max_loop.max(loop_error(&w));
        sensors.sample(&w);
        let t = w.t;
        sensors.decimate(|c, v| {
            if chosen.contains(&c) && t - delays[c] >= skip - 1e-12 {
                series[c].push(v);
            }
        });
    }
    let wall_s = t0.elapsed().as_secs_f64();
    let mut out = Vec::new();
    for &c in &chosen {
        let ch = &sensors.channels[c];
        let x = &series[c];
        let bad = |e: crate::signal::SignalError| {
            Error::simulation(w.t, format!("channel {}: {e}", ch.name))
        };
        let s = metrics::summary(x).map_err(bad)?;
        let weighting = if ch.name.ends_with(".z") {
            Some(Weighting::Wk)
        } else if ch.name.ends_with(".x") || ch.name.ends_with(".y") {
            Some(Weighting::Wd)
        } else {
            None
        };
        let aw = match weighting {
            Some(wt) if x.len() >= 2 => Some(weighted_rms(x, ch.rate_hz, wt).map_err(bad)?),
            _ => None,
        };
        out.push(ChannelStats {
            name: ch.name.clone(),
            rate_hz: ch.rate_hz,
            samples: x.len(),
            rms: s.rms,
            peak: s.peak,
            weighting: weighting.map(|w| format!("{w:?}")),
            weighted_rms: aw,
        });
    }
    Ok(RideReport {
        model: model.name.clone(),
        simulated_s: w.t,
        skipped_s: skip,
        wall_s,
        steps: n_steps,
        max_loop_error: max_loop,
        channels: out,
    })
}

fn loop_error(w: &World) -> f64 {
    w.constraint_errors()
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
}

fn select(w: &World, sensors: &SensorSet, names: &[String]) -> Result<Vec<usize>> {
    if names.is_empty() {
        let v: Vec<usize> = (0..sensors.channels.len())
            .filter(|&c| sensors.channels[c].unit == "m/s²")
            .collect();
        if v.is_empty() {
            return Err(Error::input(
                &w.model.path,
                "the model has no point_acceleration sensor; add one or name channels with --channels",
            ));
        }
        return Ok(v);
    }
    let mut v = Vec::new();
    for n in names {
        let hits: Vec<usize> = (0..sensors.channels.len())
            .filter(|&c| &sensors.channels[c].name == n || &sensors.channels[c].sensor == n)
            .collect();
        if hits.is_empty() {
            let all: Vec<String> = sensors.channels.iter().map(|c| c.name.clone()).collect();
            return Err(Error::input(
                &w.model.path,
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
            "{:<28} {:>12} {:>12} {:>16}\n",
            "channel", "peak [m/s²]", "RMS [m/s²]", "weighted RMS"
        ));
        for c in &self.channels {
            let aw = match (&c.weighting, c.weighted_rms) {
                (Some(wt), Some(v)) => format!("{v:.4} ({wt})"),
                _ => "-".into(),
            };
            s.push_str(&format!(
                "{:<28} {:>12.4} {:>12.4} {:>16}\n",
                c.name, c.peak, c.rms, aw
            ));
        }
        s
    }

    /// CSV with a provenance header.
    pub fn csv(&self, provenance: &[String]) -> String {
        let mut s = String::new();
        for l in provenance {
            s.push_str(&format!("# {l}\n"));
        }
        s.push_str(&format!(
            "# simulated_s {} skipped_s {} max_loop_error {:e}\n",
            self.simulated_s, self.skipped_s, self.max_loop_error
        ));
        s.push_str("channel,rate_hz,samples,peak_m_s2,rms_m_s2,weighting,weighted_rms_m_s2\n");
        for c in &self.channels {
            s.push_str(&format!(
                "{},{},{},{:.6},{:.6},{},{}\n",
                c.name,
                c.rate_hz,
                c.samples,
                c.peak,
                c.rms,
                c.weighting.clone().unwrap_or_default(),
                c.weighted_rms
                    .map(|v| format!("{v:.6}"))
                    .unwrap_or_default()
            ));
        }
        s
    }
}

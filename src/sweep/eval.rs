//! Evaluations of one sweep case: a scenario run reduced to channel metrics,
//! named modes of a modal analysis, FRF peaks and point values.
//!
//! Run metrics of a channel `x` (the samples at its sensor rate from `skip`
//! on): peak `max |x|`, RMS `√(Σx²/N)`, mean, min, max, final value
//! ([`crate::signal::metrics`]); `weighted_rms`, the ISO 2631-1:1997 eq. 1
//! RMS of the frequency-weighted record (W_k for z components, W_d for x and
//! y; [`crate::signal::iso2631::weight_fft`]); `vdv`, the vibration dose
//! value `(∫ a_w⁴ dt)^¼` of the same weighted record (ISO 2631-1 eq. 9)
//! [m/s^1.75]. Modes: natural frequency `|λ|/2π` [Hz] and damping ratio
//! `−Re λ/|λ|` of the mode chosen by description and band (NaN when none
//! matches). FRFs: `20 lg |H|` [dB] (the CLI's `emvib frf`), the largest
//! value over the grid or a band and its frequency, and values at given
//! frequencies evaluated there.

use super::spec::{Metric, SweepFile};
use super::table::CaseResult;
use super::{Case, Column, Plan};
use crate::error::{Error, Result};
use crate::linear::{frf, linearize, modal};
use crate::model::{self, Model};
use crate::sensor::{Channel, SensorSet};
use crate::signal::iso2631::{Weighting, vdv, weight_fft};
use crate::signal::metrics;
use crate::sim::{self, RunOptions};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// The case's overrides with the run's duration and step appended.
pub fn sets_with_run(f: &SweepFile, sets: &[String]) -> Vec<String> {
    let mut s = sets.to_vec();
    if let Some(r) = &f.run {
        if let Some(d) = r.duration {
            s.push(format!("scenario.duration={d:?}"));
        }
        if let Some(d) = r.dt {
            s.push(format!("scenario.dt={d:?}"));
        }
    }
    s
}

fn weighting_of(name: &str) -> Option<Weighting> {
    if name.ends_with(".z") {
        Some(Weighting::Wk)
    } else if name.ends_with(".x") || name.ends_with(".y") {
        Some(Weighting::Wd)
    } else {
        None
    }
}

/// The error for `name`, which is no channel: `{prefix} '{name}' is no sensor channel`.
fn no_channel(model: &Model, channels: &[Channel], prefix: &str, name: &str) -> Error {
    let all: Vec<String> = channels.iter().map(|c| c.name.clone()).collect();
    Error::input(
        &model.path,
        format!(
            "{prefix} '{name}' is no sensor channel{}",
            crate::model::overrides::suggest(name, &all, "sensors")
        ),
    )
}

/// Channel indices named by `names` (a channel or every channel of a sensor).
fn select(model: &Model, channels: &[Channel], names: &[String]) -> Result<Vec<usize>> {
    let mut v = Vec::new();
    for n in names {
        let hits: Vec<usize> = (0..channels.len())
            .filter(|&c| &channels[c].name == n || &channels[c].sensor == n)
            .collect();
        if hits.is_empty() {
            return Err(no_channel(model, channels, "[run] channels:", n));
        }
        for h in hits {
            if !v.contains(&h) {
                v.push(h);
            }
        }
    }
    Ok(v)
}

fn fmt_hz(f: f64) -> String {
    format!("{f}")
}

/// Metric columns of the sweep for this model; checks every name.
pub fn columns(f: &SweepFile, model: Arc<Model>) -> Result<Vec<Column>> {
    let w = crate::world::World::new(model.clone())?;
    let sensors = SensorSet::new(&w)?;
    let ch = &sensors.channels;
    let mut cols = Vec::new();
    let col = |n: String, u: &str| Column {
        name: n,
        unit: if u.is_empty() { None } else { Some(u.into()) },
    };
    if let Some(r) = &f.run {
        if !(r.skip >= 0.0) {
            return Err(Error::input(&model.path, "[run] skip must be ≥ 0 s"));
        }
        if r.skip >= model.desc.scenario.duration {
            return Err(Error::input(
                &model.path,
                format!(
                    "[run] skip = {} s is not below the duration {} s",
                    r.skip, model.desc.scenario.duration
                ),
            ));
        }
        if r.channels.is_empty() || r.metrics.is_empty() {
            return Err(Error::input(
                &model.path,
                "[run] channels and metrics must not be empty",
            ));
        }
        cols.push(col("run.sim_time_s".into(), "s"));
        cols.push(col("run.steps".into(), ""));
        for c in select(&model, ch, &r.channels)? {
            let c = &ch[c];
            for m in &r.metrics {
                let unit = match m {
                    Metric::Vdv | Metric::WeightedRms if weighting_of(&c.name).is_none() => {
                        return Err(Error::input(
                            &model.path,
                            format!(
                                "[run] metric '{}' of '{}': ISO 2631-1 weighting applies to x, y or z components only",
                                m.name(),
                                c.name
                            ),
                        ));
                    }
                    Metric::Vdv => {
                        if c.unit == "m/s²" {
                            "m/s^1.75".to_string()
                        } else {
                            format!("{}·s^0.25", c.unit)
                        }
                    }
                    _ => c.unit.to_string(),
                };
                cols.push(col(format!("{}.{}", c.name, m.name()), &unit));
            }
        }
    }
    if let Some(m) = &f.modal {
        if m.modes.is_empty() {
            return Err(Error::input(&model.path, "[modal] modes is empty"));
        }
        for s in &m.modes {
            if s.nth == Some(0) {
                return Err(Error::input(
                    &model.path,
                    format!("[modal] mode '{}': nth counts from 1", s.name),
                ));
            }
            cols.push(col(format!("mode.{}.frequency_hz", s.name), "Hz"));
            cols.push(col(format!("mode.{}.damping_ratio", s.name), ""));
        }
    }
    for r in &f.frf {
        let what = format!("[[frf]] '{}'", r.prefix());
        if !(r.fmin > 0.0 && r.fmax > r.fmin && r.points >= 2) {
            return Err(Error::input(
                &model.path,
                format!("{what}: need 0 < fmin < fmax and points ≥ 2"),
            ));
        }
        if !w.inputs.iter().any(|i| i.name == r.input) {
            let all: Vec<String> = w.inputs.iter().map(|i| i.name.clone()).collect();
            return Err(Error::input(
                &model.path,
                format!(
                    "{what}: input '{}' is not in [inputs]{}",
                    r.input,
                    crate::model::overrides::suggest(&r.input, &all, "inputs")
                ),
            ));
        }
        if r.outputs.is_empty() {
            return Err(Error::input(
                &model.path,
                format!("{what}: outputs is empty"),
            ));
        }
        if !r.peaks && r.at_hz.is_empty() {
            return Err(Error::input(
                &model.path,
                format!("{what}: nothing to report; set peaks = true or give at_hz"),
            ));
        }
        if let Some([a, b]) = r.peak_band_hz {
            if !(a < b) {
                return Err(Error::input(
                    &model.path,
                    format!("{what}: peak_band_hz needs low < high"),
                ));
            }
        }
        if r.at_hz.iter().any(|f| !(*f > 0.0 && f.is_finite())) {
            return Err(Error::input(
                &model.path,
                format!("{what}: at_hz values must be finite and > 0"),
            ));
        }
        for o in &r.outputs {
            if !ch.iter().any(|c| &c.name == o) {
                return Err(no_channel(&model, ch, &format!("{what}: output"), o));
            }
            let p = format!("frf.{}.{o}", r.prefix());
            if r.peaks {
                cols.push(col(format!("{p}.peak_db"), "dB"));
                cols.push(col(format!("{p}.peak_hz"), "Hz"));
            }
            for f in &r.at_hz {
                cols.push(col(format!("{p}.db_at_{}hz", fmt_hz(*f)), "dB"));
            }
        }
    }
    Ok(cols)
}

/// Evaluates one case. `None` when interrupted by `stop` (nothing recorded).
pub fn evaluate(plan: &Plan, case: &Case, stop: &Arc<AtomicBool>) -> Option<CaseResult> {
    let mut values = Vec::new();
    match evaluate_into(plan, case, stop, &mut values) {
        Ok(true) => Some(CaseResult::ok(case, values)),
        Ok(false) => None,
        Err(e) => {
            let mut r = CaseResult::failed(case, &e);
            r.values = values;
            Some(r)
        }
    }
}

fn evaluate_into(
    plan: &Plan,
    case: &Case,
    stop: &Arc<AtomicBool>,
    values: &mut Vec<(String, f64)>,
) -> Result<bool> {
    let f = &plan.file;
    let sets = sets_with_run(f, &case.sets);
    let model = Arc::new(model::load(&case.description, &sets)?);
    if let Some(r) = &f.run {
        let opts = RunOptions {
            rrd: plan
                .recordings
                .as_ref()
                .map(|d| d.join(format!("{}.rrd", case.name))),
            equilibrium: r.equilibrium,
            quiet: true,
            keep_channels: true,
            ..Default::default()
        };
        let s = sim::run(model.clone(), &opts, Some(stop.clone()))?;
        if s.interrupted {
            return Ok(false);
        }
        values.push(("run.sim_time_s".into(), s.sim_time));
        values.push(("run.steps".into(), s.steps as f64));
        if let Some(e) = s.failure {
            return Err(e);
        }
        let rec = s
            .recorded
            .ok_or_else(|| Error::simulation(s.sim_time, "run kept no channels"))?;
        for c in select(&model, &rec.channels, &r.channels)? {
            let ch = &rec.channels[c];
            let x: Vec<f64> = rec.t[c]
                .iter()
                .zip(&rec.v[c])
                .filter(|(t, _)| **t >= r.skip - 1e-12)
                .map(|(_, v)| *v)
                .collect();
            let bad = |e: crate::signal::SignalError| {
                Error::simulation(s.sim_time, format!("channel {}: {e}", ch.name))
            };
            let sum = metrics::summary(&x).map_err(bad)?;
            let weighted = if r
                .metrics
                .iter()
                .any(|m| matches!(m, Metric::WeightedRms | Metric::Vdv))
            {
                let wt = weighting_of(&ch.name).expect("validated");
                Some(weight_fft(&x, ch.rate_hz, wt).map_err(bad)?)
            } else {
                None
            };
            for m in &r.metrics {
                let v = match m {
                    Metric::Peak => sum.peak,
                    Metric::Rms => sum.rms,
                    Metric::Mean => sum.mean,
                    Metric::Min => x.iter().copied().fold(f64::INFINITY, f64::min),
                    Metric::Max => x.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                    Metric::Final => *x.last().expect("summary checked length"),
                    Metric::WeightedRms => {
                        let y = weighted.as_ref().expect("computed");
                        (y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64).sqrt()
                    }
                    Metric::Vdv => {
                        vdv(weighted.as_ref().expect("computed"), ch.rate_hz).map_err(bad)?
                    }
                };
                values.push((format!("{}.{}", ch.name, m.name()), v));
            }
        }
    }
    if let Some(m) = &f.modal {
        let (mut w, _, _) = sim::prepare(model.clone(), !m.no_equilibrium)?;
        let lm = linearize(&mut w, &[], &[])?;
        let res = modal::modal(&w, &lm);
        for s in &m.modes {
            let hit = res
                .modes
                .iter()
                .filter(|md| {
                    s.contains
                        .as_ref()
                        .map(|c| md.description.contains(c.as_str()))
                        .unwrap_or(true)
                        && s.f_min_hz.map(|f| md.frequency_hz >= f).unwrap_or(true)
                        && s.f_max_hz.map(|f| md.frequency_hz <= f).unwrap_or(true)
                })
                .nth(s.nth.unwrap_or(1) - 1);
            let (fr, z) = hit
                .map(|md| (md.frequency_hz, md.damping_ratio))
                .unwrap_or((f64::NAN, f64::NAN));
            values.push((format!("mode.{}.frequency_hz", s.name), fr));
            values.push((format!("mode.{}.damping_ratio", s.name), z));
        }
    }
    for r in &f.frf {
        let (mut w, _, _) = sim::prepare(model.clone(), !r.no_equilibrium)?;
        let lm = linearize(&mut w, std::slice::from_ref(&r.input), &r.outputs)?;
        let grid = frf::log_grid(r.fmin, r.fmax, r.points);
        let res = frf::frf_fast(&lm, &r.input, &grid);
        let at = if r.at_hz.is_empty() {
            None
        } else {
            Some(frf::frf_fast(&lm, &r.input, &r.at_hz))
        };
        for (o, name) in r.outputs.iter().enumerate() {
            let p = format!("frf.{}.{name}", r.prefix());
            if r.peaks {
                let db = res.db(o);
                let (lo, hi) = r
                    .peak_band_hz
                    .map(|[a, b]| (a, b))
                    .unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
                let mut best = (f64::NAN, f64::NEG_INFINITY);
                for (fq, d) in grid.iter().zip(&db) {
                    if *fq >= lo && *fq <= hi && *d > best.1 {
                        best = (*fq, *d);
                    }
                }
                if !best.0.is_finite() {
                    best = (f64::NAN, f64::NAN);
                }
                values.push((format!("{p}.peak_db"), best.1));
                values.push((format!("{p}.peak_hz"), best.0));
            }
            if let Some(a) = &at {
                let db = a.db(o);
                for (fq, d) in r.at_hz.iter().zip(db) {
                    values.push((format!("{p}.db_at_{}hz", fmt_hz(*fq)), d));
                }
            }
        }
    }
    Ok(true)
}

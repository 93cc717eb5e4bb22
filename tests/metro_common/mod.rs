//! Helpers shared by the metro tests: short runs that keep chosen sensor
//! channels in memory, and spectral peak measures.
#![allow(dead_code)]

use emvib::sensor::SensorSet;
use emvib::signal::psd::{Psd, WelchConfig, welch_psd};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

/// Path of a file in the repository.
pub fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// A recorded channel: sample rate [Hz] and samples (decimated as the sensor says).
pub struct Trace {
    pub fs: f64,
    pub x: Vec<f64>,
}

/// Runs `model` with `sets` for `duration` s from its prepared start and
/// returns the named channels (all when `channels` is empty).
pub fn run(model: &str, sets: &[&str], duration: f64, channels: &[&str]) -> HashMap<String, Trace> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let m = Arc::new(emvib::model::load(&repo(model), &sets).unwrap());
    let eq = m.desc.scenario.equilibrium;
    let (mut w, rep, _) = emvib::sim::prepare(m, eq).unwrap();
    if let Some(r) = rep {
        assert!(r.converged, "equilibrium: {r:?}");
    }
    let mut s = SensorSet::new(&w).unwrap();
    let keep: Vec<bool> = s
        .channels
        .iter()
        .map(|c| channels.is_empty() || channels.contains(&c.name.as_str()))
        .collect();
    let mut out: Vec<Vec<f64>> = vec![Vec::new(); s.channels.len()];
    let n = (duration / w.dt).round() as usize;
    s.sample(&w);
    for _ in 0..n {
        w.step().unwrap();
        s.sample(&w);
        s.decimate(|c, v| {
            if keep[c] {
                out[c].push(v)
            }
        });
    }
    let mut map = HashMap::new();
    for (c, x) in out.into_iter().enumerate() {
        if keep[c] {
            map.insert(
                s.channels[c].name.clone(),
                Trace {
                    fs: s.channels[c].rate_hz,
                    x,
                },
            );
        }
    }
    for c in channels {
        assert!(map.contains_key(*c), "no channel {c}");
    }
    map
}

/// Welch PSD of the samples after `skip_s`, Hann segments of `seg` samples, 50 % overlap.
pub fn psd(t: &Trace, skip_s: f64, seg: usize) -> Psd {
    let k0 = (skip_s * t.fs).round() as usize;
    welch_psd(
        &t.x[k0..],
        t.fs,
        &WelchConfig::hann(seg).with_overlap(seg / 2),
    )
    .unwrap()
}

/// Frequency of the largest density in [lo, hi] Hz.
pub fn peak_in(p: &Psd, lo: f64, hi: f64) -> (f64, f64) {
    let mut best = (0.0, -1.0);
    for (f, d) in p.freqs_hz.iter().zip(&p.density) {
        if *f >= lo && *f <= hi && *d > best.1 {
            best = (*f, *d);
        }
    }
    best
}

/// Line prominence at `f`: the largest density within ±`half_width` Hz of
/// `f` over the median density of the bins between `half_width` and
/// `band` Hz away from it on both sides.
pub fn prominence(p: &Psd, f: f64, half_width: f64, band: f64) -> f64 {
    let mut pk: f64 = 0.0;
    let mut bg = Vec::new();
    for (fi, d) in p.freqs_hz.iter().zip(&p.density) {
        let df = (fi - f).abs();
        if df <= half_width {
            pk = pk.max(*d);
        } else if df <= band {
            bg.push(*d);
        }
    }
    bg.sort_by(f64::total_cmp);
    pk / bg[bg.len() / 2]
}

/// Mean of the samples after `skip_s`.
pub fn mean_after(t: &Trace, skip_s: f64) -> f64 {
    let k0 = (skip_s * t.fs).round() as usize;
    let x = &t.x[k0..];
    x.iter().sum::<f64>() / x.len() as f64
}

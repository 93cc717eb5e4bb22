//! Post-run spectral analysis of sensor channels: Welch spectra and STFT
//! maps with order lines (`[analysis]` in the description), written as PNG
//! with `emvib run --plots DIR` and logged as images into the recording.
//!
//! - `[analysis.traces.NAME]`: a frequency trace from a channel,
//!   f(t) = `hz_per_unit` × channel(t) (e.g. a rotor speed in rad/s with
//!   1/2π); order lines are `order` × a trace
//!   ([`crate::signal::stft::harmonic_line`]).
//! - `[analysis.spectra.NAME]`: one-sided Welch PSD
//!   ([`crate::signal::psd::welch_psd`], Hann, 50 % overlap, segments of
//!   `segment_s`) of each listed channel from `start_s` on, overlaid on log
//!   axes, with vertical lines at the mean frequency of each order line.
//! - `[analysis.spectrograms.NAME]`: STFT PSD map
//!   ([`crate::signal::stft::stft`], Hann segments of `segment_s`, overlap
//!   fraction `overlap`) in dB re 1 (channel unit)²/Hz with its order lines
//!   ([`crate::record::plot::SpectrogramPlot`]).
//!
//! Files: `DIR/spectrum_NAME.png`, `DIR/stft_NAME.png` and the numbers
//! behind them, `DIR/spectrum_NAME.csv` (`channel,freq_hz,psd [unit²/Hz]`,
//! one row per channel and bin) and `DIR/stft_NAME.csv`
//! (`time_s,freq_hz,psd [unit²/Hz]`, one row per cell); recording entities
//! `analysis/spectrum/NAME`, `analysis/stft/NAME` (static images).

use crate::error::{Error, Result};
use crate::record::plot::{LinePlot, Series, SpectrogramPlot, squared_unit};
use crate::sensor::Channel;
use crate::signal::psd::{WelchConfig, welch_psd};
use crate::signal::stft::{FrequencyTrace, StftScaling, harmonic_line, stft};
use indexmap::IndexMap;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// `[analysis]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisDesc {
    /// Frequency traces for order lines (default: none).
    #[serde(default)]
    pub traces: IndexMap<String, TraceDesc>,
    /// Welch spectra (default: none).
    #[serde(default)]
    pub spectra: IndexMap<String, SpectrumDesc>,
    /// Spectrograms (default: none).
    #[serde(default)]
    pub spectrograms: IndexMap<String, SpectrogramDesc>,
}

/// A frequency trace from a channel.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TraceDesc {
    /// Channel name (e.g. `drive_1.speed_1`).
    pub channel: String,
    /// Frequency per channel unit [Hz per unit] (1/2π for rad/s).
    pub hz_per_unit: f64,
}

/// An order line.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineDesc {
    /// Name of a trace in `[analysis.traces]`.
    pub trace: String,
    /// Multiple of the trace frequency.
    pub order: f64,
    /// Legend label.
    pub label: String,
}

/// A Welch spectrum plot.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpectrumDesc {
    /// Channels overlaid (same rate).
    pub channels: Vec<String>,
    /// Analysis start [s] (default 0: skip nothing).
    #[serde(default)]
    pub start_s: Option<f64>,
    /// Welch segment length [s].
    pub segment_s: f64,
    /// Highest frequency shown [Hz] (default: Nyquist).
    #[serde(default)]
    pub f_max_hz: Option<f64>,
    /// Order lines (default: none).
    #[serde(default)]
    pub lines: Vec<LineDesc>,
}

/// A spectrogram plot.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpectrogramDesc {
    /// Channel.
    pub channel: String,
    /// Segment length [s].
    pub segment_s: f64,
    /// Overlap fraction of consecutive segments in [0, 1) (default 0.75).
    #[serde(default)]
    pub overlap: Option<f64>,
    /// Highest frequency shown [Hz] (default: Nyquist).
    #[serde(default)]
    pub f_max_hz: Option<f64>,
    /// Colour range below the map's maximum [dB] (default 60).
    #[serde(default)]
    pub range_db: Option<f64>,
    /// Order lines (default: none).
    #[serde(default)]
    pub lines: Vec<LineDesc>,
}

/// Collects the channels the analyses need during a run.
pub struct Collector {
    desc: AnalysisDesc,
    /// Channel index → slot in `data` (usize::MAX: not needed).
    slot: Vec<usize>,
    names: Vec<String>,
    rates: Vec<f64>,
    units: Vec<&'static str>,
    data: Vec<(Vec<f64>, Vec<f64>)>,
}

fn bad(origin: &Path, msg: String) -> Error {
    Error::input(origin, msg)
}

impl Collector {
    /// Resolves the channel names of `desc` against the run's channels.
    pub fn new(desc: &AnalysisDesc, channels: &[Channel], origin: &Path) -> Result<Self> {
        let mut slot = vec![usize::MAX; channels.len()];
        let mut names = Vec::new();
        let mut rates = Vec::new();
        let mut units = Vec::new();
        let mut need = |name: &str, what: &str| -> Result<()> {
            let c = channels
                .iter()
                .position(|c| c.name == name)
                .ok_or_else(|| {
                    let keys: Vec<String> = channels.iter().map(|c| c.name.clone()).collect();
                    bad(
                        origin,
                        format!(
                            "{what}: '{name}' is not a sensor channel{}",
                            crate::model::overrides::suggest(name, &keys, "")
                        ),
                    )
                })?;
            if slot[c] == usize::MAX {
                slot[c] = names.len();
                names.push(name.to_string());
                rates.push(channels[c].rate_hz);
                units.push(channels[c].unit);
            }
            Ok(())
        };
        for (n, t) in &desc.traces {
            need(&t.channel, &format!("analysis.traces.{n}"))?;
        }
        let check_lines = |lines: &[LineDesc], what: &str| -> Result<()> {
            for l in lines {
                if !desc.traces.contains_key(&l.trace) {
                    return Err(bad(
                        origin,
                        format!(
                            "{what}: line trace '{}' is not in [analysis.traces]",
                            l.trace
                        ),
                    ));
                }
            }
            Ok(())
        };
        for (n, s) in &desc.spectra {
            let what = format!("analysis.spectra.{n}");
            if s.channels.is_empty() {
                return Err(bad(origin, format!("{what}: give at least one channel")));
            }
            if !(s.segment_s > 0.0 && s.segment_s.is_finite()) {
                return Err(bad(origin, format!("{what}: segment_s must be > 0")));
            }
            for c in &s.channels {
                need(c, &what)?;
            }
            check_lines(&s.lines, &what)?;
        }
        for (n, s) in &desc.spectrograms {
            let what = format!("analysis.spectrograms.{n}");
            if !(s.segment_s > 0.0 && s.segment_s.is_finite()) {
                return Err(bad(origin, format!("{what}: segment_s must be > 0")));
            }
            if let Some(o) = s.overlap {
                if !(0.0..1.0).contains(&o) {
                    return Err(bad(origin, format!("{what}: overlap must lie in [0, 1)")));
                }
            }
            need(&s.channel, &what)?;
            check_lines(&s.lines, &what)?;
        }
        let n = names.len();
        Ok(Self {
            desc: desc.clone(),
            slot,
            names,
            rates,
            units,
            data: vec![(Vec::new(), Vec::new()); n],
        })
    }

    /// Records sample `v` of channel `c` at time `t`.
    pub fn push(&mut self, c: usize, t: f64, v: f64) {
        let s = self.slot[c];
        if s != usize::MAX {
            self.data[s].0.push(t);
            self.data[s].1.push(v);
        }
    }

    fn series(&self, name: &str) -> (&[f64], &[f64], f64) {
        let k = self.names.iter().position(|n| n == name).expect("resolved");
        (&self.data[k].0, &self.data[k].1, self.rates[k])
    }

    fn unit(&self, name: &str) -> &'static str {
        self.units[self.names.iter().position(|n| n == name).expect("resolved")]
    }

    fn traces(&self) -> Result<IndexMap<String, FrequencyTrace>> {
        let mut out = IndexMap::new();
        for (n, t) in &self.desc.traces {
            let (ts, xs, _) = self.series(&t.channel);
            let f: Vec<f64> = xs.iter().map(|x| x * t.hz_per_unit).collect();
            let tr = FrequencyTrace::new(ts.to_vec(), f)
                .map_err(|e| Error::simulation(0.0, format!("analysis.traces.{n}: {e}")))?;
            out.insert(n.clone(), tr);
        }
        Ok(out)
    }

    /// Computes every analysis, writes PNGs into `dir` (if given) and logs
    /// images into `rec` (if given). Returns the files written and one
    /// message per analysis that had to be skipped (record too short for
    /// its segment, …); only writing can fail.
    pub fn finish(&self, dir: Option<&Path>) -> Result<Finished> {
        let mut files = Vec::new();
        let mut skipped = Vec::new();
        let mut images = Vec::new();
        if let Some(d) = dir {
            std::fs::create_dir_all(d).map_err(|e| Error::output(d, e))?;
        }
        let traces = match self.traces() {
            Ok(t) => t,
            Err(e) => {
                return Ok(Finished {
                    files,
                    skipped: vec![e.to_string()],
                    images,
                });
            }
        };
        let fail = |what: String, e: &dyn std::fmt::Display| format!("{what}: {e}");
        let emit = |files: &mut Vec<PathBuf>,
                    images: &mut Vec<(String, crate::record::plot::Image)>,
                    img: crate::record::plot::Image,
                    file: String,
                    data: String,
                    entity: String|
         -> Result<()> {
            if let Some(d) = dir {
                let p = d.join(&file);
                img.write_png(&p).map_err(|e| Error::output(&p, e))?;
                files.push(p);
                let p = d.join(file.replace(".png", ".csv"));
                std::fs::write(&p, data).map_err(|e| Error::output(&p, e))?;
                files.push(p);
            }
            images.push((entity, img));
            Ok(())
        };
        for (name, s) in &self.desc.spectra {
            let what = format!("analysis.spectra.{name}");
            let img = (|| -> std::result::Result<(crate::record::plot::Image, String), String> {
                let mut units: Vec<String> = Vec::new();
                for c in &s.channels {
                    let u = squared_unit(self.unit(c));
                    if !units.contains(&u) {
                        units.push(u);
                    }
                }
                let mut data = format!("channel,freq_hz,psd [{}/Hz]\n", units.join(" | "));
                let mut plot = LinePlot::new(
                    format!("{name}: Welch PSD"),
                    "Frequency [Hz]",
                    format!("PSD [{}/Hz]", units.join(", ")),
                )
                .log_y();
                let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
                let mut f_top: f64 = 0.0;
                let mut t_range = (f64::INFINITY, f64::NEG_INFINITY);
                for c in &s.channels {
                    let (ts, xs, fs) = self.series(c);
                    let k0 = ts.partition_point(|&t| t < s.start_s.unwrap_or(0.0));
                    let seg = (s.segment_s * fs).round() as usize;
                    if xs.len() < k0 + seg || seg < 8 {
                        return Err(fail(
                            what,
                            &format!(
                                "channel {c}: {} samples after start_s, a segment needs {seg}; run longer or shorten segment_s",
                                xs.len().saturating_sub(k0)
                            ),
                        ));
                    }
                    let p = welch_psd(&xs[k0..], fs, &WelchConfig::hann(seg).with_overlap(seg / 2))
                        .map_err(|e| fail(what.clone(), &e))?;
                    let f_max = s.f_max_hz.unwrap_or(0.5 * fs);
                    f_top = f_top.max(f_max);
                    let keep: Vec<usize> = (1..p.freqs_hz.len())
                        .filter(|&i| p.freqs_hz[i] <= f_max && p.density[i] > 0.0)
                        .collect();
                    for &i in &keep {
                        lo = lo.min(p.density[i]);
                        hi = hi.max(p.density[i]);
                    }
                    t_range = (t_range.0.min(ts[k0]), t_range.1.max(ts[ts.len() - 1]));
                    for (f, d) in p.freqs_hz.iter().zip(&p.density) {
                        data.push_str(&format!("{c},{f:.6},{d:.6e}\n"));
                    }
                    plot.push(Series::new(
                        c.clone(),
                        keep.iter().map(|&i| p.freqs_hz[i]).collect(),
                        keep.iter().map(|&i| p.density[i]).collect(),
                    ));
                }
                if hi > 0.0 && lo.is_finite() {
                    for l in &s.lines {
                        // Mean line frequency over the analysed record.
                        let tr = &traces[&l.trace];
                        let n = 200;
                        let f = (0..n)
                            .map(|k| {
                                tr.at(
                                    t_range.0 + (t_range.1 - t_range.0) * k as f64 / (n - 1) as f64
                                )
                            })
                            .sum::<f64>()
                            / n as f64
                            * l.order;
                        if f > 0.0 && f < f_top {
                            plot.push(Series::new(
                                format!("{} ({f:.0} Hz)", l.label),
                                vec![f, f],
                                vec![lo, hi],
                            ));
                        }
                    }
                    plot = plot.x_range(0.0, f_top);
                }
                Ok((plot.render().map_err(|e| fail(what.clone(), &e))?, data))
            })();
            match img {
                Ok((img, data)) => emit(
                    &mut files,
                    &mut images,
                    img,
                    format!("spectrum_{name}.png"),
                    data,
                    format!("analysis/spectrum/{name}"),
                )?,
                Err(m) => skipped.push(m),
            }
        }
        for (name, s) in &self.desc.spectrograms {
            let what = format!("analysis.spectrograms.{name}");
            let img = (|| -> std::result::Result<(crate::record::plot::Image, String), String> {
                let (ts, xs, fs) = self.series(&s.channel);
                let seg = (s.segment_s * fs).round() as usize;
                let ov = ((s.overlap.unwrap_or(0.75) * seg as f64).round() as usize).min(seg - 1);
                if xs.len() < seg || seg < 8 {
                    return Err(fail(
                        what,
                        &format!("{} samples, a segment needs {seg}", xs.len()),
                    ));
                }
                let sp = stft(
                    xs,
                    fs,
                    ts[0],
                    &WelchConfig::hann(seg).with_overlap(ov),
                    StftScaling::Psd,
                )
                .map_err(|e| fail(what.clone(), &e))?;
                let sp = match s.f_max_hz {
                    Some(f) => sp.crop_freq(f),
                    None => sp,
                };
                let data = crate::record::plot::spectrogram_csv(
                    &sp,
                    &format!("psd [{}/Hz]", squared_unit(self.unit(&s.channel))),
                );
                let mut plot = SpectrogramPlot::from_spectrogram_in(
                    format!("{name}: {} STFT", s.channel),
                    &sp,
                    -300.0,
                    self.unit(&s.channel),
                )
                .map_err(|e| fail(what.clone(), &e))?;
                let top = plot
                    .values_db
                    .iter()
                    .fold(f64::NEG_INFINITY, |m, v| m.max(*v));
                plot = plot.db_range(top - s.range_db.unwrap_or(60.0), top);
                for l in &s.lines {
                    plot = plot.order_line(
                        l.label.clone(),
                        harmonic_line(&sp.times_s, &traces[&l.trace], l.order),
                    );
                }
                Ok((plot.render().map_err(|e| fail(what.clone(), &e))?, data))
            })();
            match img {
                Ok((img, data)) => emit(
                    &mut files,
                    &mut images,
                    img,
                    format!("stft_{name}.png"),
                    data,
                    format!("analysis/stft/{name}"),
                )?,
                Err(m) => skipped.push(m),
            }
        }
        Ok(Finished {
            files,
            skipped,
            images,
        })
    }
}

/// What [`Collector::finish`] produced.
pub struct Finished {
    /// Files written (PNG and CSV).
    pub files: Vec<PathBuf>,
    /// One message per analysis that had to be skipped.
    pub skipped: Vec<String>,
    /// (recording entity, image) of every analysis.
    pub images: Vec<(String, crate::record::plot::Image)>,
}

/// `[analysis]` as a run's sink: collects during the run, computes at the
/// end of a complete run (not after a failure or an interruption), writes
/// into the plots folder and publishes the images for the recording.
pub struct AnalysisSink {
    c: Collector,
    dir: Option<PathBuf>,
    quiet: bool,
}

impl AnalysisSink {
    pub fn new(
        desc: &AnalysisDesc,
        channels: &[Channel],
        origin: &Path,
        dir: Option<PathBuf>,
        quiet: bool,
    ) -> Result<Self> {
        Ok(AnalysisSink {
            c: Collector::new(desc, channels, origin)?,
            dir,
            quiet,
        })
    }
}

impl crate::record::sink::Sink for AnalysisSink {
    fn name(&self) -> &'static str {
        "analysis"
    }

    fn sample(&mut self, c: usize, t: f64, v: f64) -> Result<()> {
        self.c.push(c, t, v);
        Ok(())
    }

    fn finish(
        &mut self,
        end: &crate::record::sink::RunEnd,
        artifacts: &mut Vec<crate::record::sink::Artifact>,
    ) -> Result<Vec<PathBuf>> {
        if end.failure.is_some() || end.interrupted {
            return Ok(Vec::new());
        }
        let f = self.c.finish(self.dir.as_deref())?;
        for m in f.skipped {
            if !self.quiet {
                eprintln!("warning: analysis skipped: {m}");
            }
            artifacts.push(crate::record::sink::Artifact::Text {
                entity: "analysis/skipped".into(),
                text: m,
            });
        }
        for (entity, image) in f.images {
            artifacts.push(crate::record::sink::Artifact::Image { entity, image });
        }
        Ok(f.files)
    }
}

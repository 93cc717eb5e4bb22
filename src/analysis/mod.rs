//! Spectra and time–frequency maps of recorded channels with order lines:
//! `[analysis]` in the description, the one facility for both. Computed after
//! a run from the channels as recorded (at each channel's rate, after the
//! sensor's anti-alias filter, on the delay-compensated time axis), written
//! with `emvib run --plots DIR` as PNG plus the numbers behind each plot
//! (CSV), and logged into the recording as images.
//!
//! - `[analysis.traces.NAME]`: a frequency trace f(t) from a channel, either
//!   `hz_per_unit` × channel(t) (1/2π for a speed in rad/s, 1 for a
//!   frequency in Hz) or, with `pole_pairs = p`, the electrical frequency
//!   p n/60 of a mechanical speed n in rpm. `stepwise = true` marks a
//!   piecewise-constant trace (an inverter's switching frequency): lines
//!   that use it break where it steps.
//! - Order lines, `lines = [{ orders = { fs = 1, fc = [-3, 3] } }, …]`: each
//!   entry is a family of lines Σ cᵢ fᵢ(t) over the named traces; one trace
//!   may carry a list of multiples (one line per entry), the others a single
//!   multiple. Labels are built from the trace names (`fs-3fc`, `fs+3fc`,
//!   `6fc`, `2fs`, `12rotor`) unless a single line gives its own `label`.
//!   See [`lines`].
//! - `[analysis.spectra.NAME]`: one-sided Welch PSD
//!   ([`crate::signal::psd::welch_psd`], Hann, 50 % overlap, mean detrend,
//!   segments of `segment_s`) of each listed channel from `start_s` on,
//!   overlaid on a log axis, with a vertical line at the mean frequency of
//!   each order line over the analysed record.
//! - `[analysis.spectrograms.NAME]`: STFT map
//!   ([`crate::signal::stft::stft`], Hann segments of `segment_s`, mean
//!   detrend, overlap fraction `overlap`) with `scaling = "psd"` (dB re 1
//!   unit²/Hz) or `"amplitude"` (peak amplitude: a sine of amplitude A on a
//!   bin centre reads A; dB re 1 unit), shown over `range_db` below the
//!   map's maximum up to `f_max_hz`, with its order lines (parts below 0 Hz
//!   or above `f_max_hz` are not drawn).
//!
//! Files: `DIR/spectrum_NAME.png` and `DIR/spectrum_NAME.csv`
//! (`channel,freq_hz,psd [unit²/Hz]`, one row per channel and bin),
//! `DIR/stft_NAME.png` and `DIR/stft_NAME.csv` (`time_s,freq_hz,psd
//! [unit²/Hz]` or `amplitude [unit]`, one row per cell). Recording entities
//! `analysis/spectrum/NAME` and `analysis/stft/NAME` (static images). An
//! analysis whose record is too short for one segment is skipped with a
//! warning (also logged as text at `analysis/skipped`). After a failure or
//! an interruption the analyses cover the record up to that moment.

pub mod lines;
mod plan;
mod render;
mod sink;

pub use plan::{MapJob, Plan, SpectrumJob, TraceJob, plan};
pub use render::{Record, render_map, render_spectrum};
pub use sink::AnalysisSink;

use indexmap::IndexMap;
use serde::Deserialize;

/// `[analysis]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AnalysisDesc {
    /// Frequency traces for order lines (default: none).
    #[serde(default)]
    pub traces: IndexMap<String, TraceDesc>,
    /// Welch spectra (default: none).
    #[serde(default)]
    pub spectra: IndexMap<String, SpectrumDesc>,
    /// Time–frequency maps (default: none).
    #[serde(default)]
    pub spectrograms: IndexMap<String, SpectrogramDesc>,
}

/// A frequency trace from a channel (give `hz_per_unit` or `pole_pairs`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TraceDesc {
    /// Channel name (e.g. `drive_1.speed_1`, `motor_rl.speed_rpm`).
    pub channel: String,
    /// Frequency per channel unit [Hz per unit] (1/2π for rad/s, 1 for Hz).
    #[serde(default)]
    pub hz_per_unit: Option<f64>,
    /// Pole pairs p: the trace is p n/60 [Hz] of a speed channel n in rpm.
    #[serde(default)]
    pub pole_pairs: Option<u32>,
    /// Piecewise constant (a switching frequency): lines using it break
    /// where it steps (default false).
    #[serde(default)]
    pub stepwise: bool,
}

/// Multiples of one trace in a line family: one number or a list.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Multiples {
    One(f64),
    Many(Vec<f64>),
}

/// A family of order lines Σ cᵢ fᵢ(t).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LineDesc {
    /// Multiples by trace name, e.g. `{ fs = 1, fc = [-3, 3] }` (at most
    /// one list: one line per entry).
    pub orders: IndexMap<String, Multiples>,
    /// Legend label of a single line (default: built from the orders).
    #[serde(default)]
    pub label: Option<String>,
}

/// A Welch spectrum plot.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpectrumDesc {
    /// Channels overlaid (any rates).
    pub channels: Vec<String>,
    /// Plot title (default: `NAME: Welch PSD`).
    #[serde(default)]
    pub title: Option<String>,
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

/// What a map's cells hold.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Scaling {
    /// Power spectral density [unit²/Hz], shown in dB re 1 unit²/Hz.
    Psd,
    /// Peak amplitude [unit], shown in dB re 1 unit.
    Amplitude,
}

/// A time–frequency map.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpectrogramDesc {
    /// Channel.
    pub channel: String,
    /// Plot title (default: `NAME: CHANNEL STFT`).
    #[serde(default)]
    pub title: Option<String>,
    /// PSD or amplitude cells.
    pub scaling: Scaling,
    /// Segment length [s] (resolution 1/segment_s).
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

//! The sweep file (TOML): base description, parameters, cases and what to
//! evaluate per case.
//!
//! ```toml
//! [sweep]
//! name = "qc_stiffness"              # results/<name>/, recordings/<name>/<case>.rrd
//! base = "../quarter_car.toml"       # relative to this file
//! combine = "grid"                   # "grid" (every combination, default) or "zip"
//! max_cases = 100                    # refuse more cases than this (default 1000)
//! record = false                     # per-case .rrd recordings (default false)
//! seeds = { paths = ["scenario.seed"], base = 1 }   # case k gets seed base + k
//!
//! [[parameter]]
//! name = "k_susp"                    # column name
//! unit = "N/m"                       # column unit (optional)
//! paths = ["elements.suspension.stiffness"]   # --set paths given the value
//! values = [12e3, 16e3, 20e3]        # or range = { from, to, steps, log }
//!
//! [[parameter]]
//! name = "variant"
//! variants = ["../quarter_car.toml", "../quarter_car_soft.toml"]  # base per case
//!
//! [[case]]                           # explicit cases instead of parameters
//! name = "soft"
//! set = { "elements.suspension.stiffness" = 12e3 }
//!
//! [run]                              # a scenario run per case
//! duration = 0.5
//! skip = 0.1
//! channels = ["body_acc.z"]
//! metrics = ["peak", "rms", "weighted_rms", "vdv"]
//!
//! [modal]
//! modes = [{ name = "body", contains = "body vertical" }]
//!
//! [[frf]]
//! input = "road"
//! outputs = ["body_acc.z"]
//! fmin = 0.5
//! fmax = 30.0
//! points = 200
//! peaks = true
//! at_hz = [1.0, 10.0]
//! ```
//!
//! Every table denies unknown keys. Validation ([`crate::sweep::plan`])
//! happens before anything runs: paths exist, ranges are not empty, the case
//! count is within `max_cases`, every case's overrides load.

use crate::error::{Error, Result};
use indexmap::IndexMap;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Hard ceiling of `max_cases` (a sweep file may lower, not raise, it).
pub const CASE_LIMIT: usize = 100_000;
/// Default `max_cases`.
pub const DEFAULT_MAX_CASES: usize = 1000;

/// Top level of a sweep file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    pub sweep: SweepSection,
    /// Parameters combined into cases (default: none).
    #[serde(default)]
    pub parameter: Vec<ParameterDesc>,
    /// Explicit cases (default: none; used instead of `parameter`).
    #[serde(default)]
    pub case: Vec<CaseDesc>,
    /// A scenario run per case (default: none).
    #[serde(default)]
    pub run: Option<RunEval>,
    /// Modal analysis per case (default: none).
    #[serde(default)]
    pub modal: Option<ModalEval>,
    /// Frequency responses per case (default: none).
    #[serde(default)]
    pub frf: Vec<FrfEval>,
}

/// `[sweep]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSection {
    /// Names the results folder and the recordings folder.
    pub name: String,
    /// Base description, relative to the sweep file.
    pub base: String,
    /// `grid` (default): every combination of the parameters; `zip`: the
    /// k-th value of every parameter together (all of equal length).
    #[serde(default)]
    pub combine: Combine,
    /// Largest number of cases accepted (default 1000, at most 100000).
    #[serde(default)]
    pub max_cases: Option<usize>,
    /// Write `recordings/<name>/<case>.rrd` for each run (default false).
    #[serde(default)]
    pub record: bool,
    /// A seed per case (default: the description's seeds for every case).
    #[serde(default)]
    pub seeds: Option<SeedDesc>,
    /// `--set` overrides applied to every case before its own (default: none).
    #[serde(default)]
    pub set: IndexMap<String, toml::Value>,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Combine {
    #[default]
    Grid,
    Zip,
}

/// `seeds = { paths = [...], base = 1 }`: case k gets seed `base + k` at each path.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SeedDesc {
    pub paths: Vec<String>,
    #[serde(default)]
    pub base: u64,
}

/// `[[parameter]]`: one swept quantity.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterDesc {
    /// Column name in the results.
    pub name: String,
    /// Unit of the column (optional, for the table header).
    #[serde(default)]
    pub unit: Option<String>,
    /// `--set` paths that all get the value (default: none; then `variants`).
    #[serde(default)]
    pub paths: Vec<String>,
    /// Explicit values.
    #[serde(default)]
    pub values: Option<Vec<toml::Value>>,
    /// `{ from, to, steps, log }`: `steps` values from `from` to `to` inclusive,
    /// evenly spaced (geometrically with `log = true`).
    #[serde(default)]
    pub range: Option<RangeDesc>,
    /// Description files (relative to the sweep file) that replace the base
    /// per case: URDF or model variants.
    #[serde(default)]
    pub variants: Option<Vec<String>>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RangeDesc {
    pub from: f64,
    pub to: f64,
    pub steps: usize,
    #[serde(default)]
    pub log: bool,
}

/// `[[case]]`: one explicit case.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CaseDesc {
    /// Case name (default `case_<index>`).
    #[serde(default)]
    pub name: Option<String>,
    /// Description replacing the base, relative to the sweep file (default: the base).
    #[serde(default)]
    pub description: Option<String>,
    /// `--set` overrides of this case.
    #[serde(default)]
    pub set: IndexMap<String, toml::Value>,
}

/// Metrics of a channel over a run.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// `max |x|`.
    Peak,
    /// `√(mean x²)`.
    Rms,
    /// ISO 2631-1 weighted RMS (W_k for z components, W_d for x and y).
    WeightedRms,
    /// Vibration dose value of the weighted record (ISO 2631-1 eq. 9) [m/s^1.75].
    Vdv,
    Mean,
    Min,
    Max,
    /// Last sample.
    Final,
}

impl Metric {
    pub fn name(self) -> &'static str {
        match self {
            Metric::Peak => "peak",
            Metric::Rms => "rms",
            Metric::WeightedRms => "weighted_rms",
            Metric::Vdv => "vdv",
            Metric::Mean => "mean",
            Metric::Min => "min",
            Metric::Max => "max",
            Metric::Final => "final",
        }
    }
}

fn default_metrics() -> Vec<Metric> {
    vec![Metric::Peak, Metric::Rms]
}

/// `[run]`: the scenario per case.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RunEval {
    /// Simulated time [s] (default: the description's).
    #[serde(default)]
    pub duration: Option<f64>,
    /// Step [s] (default: the description's).
    #[serde(default)]
    pub dt: Option<f64>,
    /// Leave the first `skip` seconds out of the metrics (default 0).
    #[serde(default)]
    pub skip: f64,
    /// Channels or sensors (every channel of a sensor).
    pub channels: Vec<String>,
    /// Metrics per channel (default: peak, rms).
    #[serde(default = "default_metrics")]
    pub metrics: Vec<Metric>,
    /// Start from static equilibrium (default: the description's).
    #[serde(default)]
    pub equilibrium: Option<bool>,
}

/// `[modal]`: named modes per case.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModalEval {
    pub modes: Vec<ModeSelect>,
    /// Linearize at the URDF pose instead of static equilibrium (default false).
    #[serde(default)]
    pub no_equilibrium: bool,
}

/// A named mode: the `nth` (1-based, default 1) mode in ascending frequency
/// whose description contains `contains` (default: any) and whose natural
/// frequency lies in `[f_min_hz, f_max_hz]` (default: all).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModeSelect {
    pub name: String,
    #[serde(default)]
    pub contains: Option<String>,
    #[serde(default)]
    pub nth: Option<usize>,
    #[serde(default)]
    pub f_min_hz: Option<f64>,
    #[serde(default)]
    pub f_max_hz: Option<f64>,
}

/// `[[frf]]`: an FRF per case on a log grid, reduced to peaks and point values.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FrfEval {
    /// Column prefix (default: the input name).
    #[serde(default)]
    pub name: Option<String>,
    pub input: String,
    pub outputs: Vec<String>,
    pub fmin: f64,
    pub fmax: f64,
    pub points: usize,
    /// Largest |H| in dB and its frequency per output, over `peak_band_hz` (default: the grid).
    #[serde(default)]
    pub peaks: bool,
    #[serde(default)]
    pub peak_band_hz: Option<[f64; 2]>,
    /// |H| in dB at these frequencies (evaluated there, not interpolated).
    #[serde(default)]
    pub at_hz: Vec<f64>,
    #[serde(default)]
    pub no_equilibrium: bool,
}

impl FrfEval {
    pub fn prefix(&self) -> String {
        self.name.clone().unwrap_or_else(|| self.input.clone())
    }
}

/// Reads and parses a sweep file (unknown keys are errors naming the file).
pub fn read(path: &Path) -> Result<SweepFile> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::input(path, format!("cannot read sweep file: {e}")))?;
    toml::from_str(&text).map_err(|e| Error::input(path, e.to_string().trim_end().to_string()))
}

/// Path relative to the sweep file's folder.
pub fn relative(sweep_path: &Path, p: &str) -> PathBuf {
    sweep_path.parent().unwrap_or(Path::new(".")).join(p)
}

//! Road roughness excitation: one API ([`RoadSpec`] → [`Road`]) for ISO 8608
//! random roads, the four-wheel model of the EV paper, measured CSV profiles,
//! and deterministic test roads, usable by any vehicle layout.
//!
//! # Coordinates
//! `s` \[m\] is the distance travelled by the vehicle reference point, the
//! front axle (x = 0): `s ← s + u·dt` on each [`Road::advance`]. A wheel
//! ([`WheelSite`]) at longitudinal offset `x_m` (negative behind the front
//! axle) has its contact point at road distance `p = s + x_m`, so a wheel at
//! `x = −l` sees exactly the profile the front wheel saw `l` metres earlier
//! (time delay `l/u` at constant speed). A wheel with `y_m ≥ 0` runs on the
//! left track, `y_m < 0` on the right track.
//!
//! # ISO 8608 roughness and the filtered-noise spectrum
//! ISO 8608 classes A–H are defined by the geometric-mean displacement PSD
//! `G_d(n0)` at `n0 = 0.1` cycles/m (A 16e-6 … H 262144e-6 m³, factor 4 per
//! class) with the law `G_d(n) = G_d(n0) (n/n0)^(−w)`, waviness `w = 2`.
//! The filtered-white-noise method (EV paper eq. 14; Liu et al. 2024, eq. 18)
//! does not produce the pure power law but, with low cutoff `n_c`,
//!
//! `G_q(n) = G_q(n0) (n0/n)² · n²/(n² + n_c²) = G_q(n0) n0² / (n² + n_c²)`  [m³, one-sided]
//!
//! (flat below `n_c`, the ISO law above). Default `n_c = 0.011` cycles/m
//! (Liu et al., below eq. 18), configurable. Stationary variance
//! `σ² = π n0² G_q(n0) / (2 n_c)` (class B: σ = 9.56 mm).
//!
//! # Filtered white noise and the noise-intensity convention
//! EV paper eq. 14 prints `q̇ = −2π n_c u q + 2π n0 √G0 u w(t)`; the noise gain
//! has the wrong units there (m^1.5/s times w). Eq. 15's `C = 2π n0 √(G0 u)`
//! is the consistent form: with `w` in s^−½, `C w` is in m/s.
//!
//! Liu et al. eq. 18 prints the decay term as `−2π f0 y0` with `f0 = 0.011`
//! m⁻¹ a spatial frequency; dimensional consistency needs `−2π f0 v0 y0`,
//! as in eq. 14.
//!
//! For `q̇ = −a q + K w`, `a = 2π n_c u`, with `w` unit-intensity white noise
//! (two-sided PSD 1, `E[w(t)w(t+τ)] = δ(τ)`): the two-sided temporal PSD is
//! `S(f) = K²/(a² + (2πf)²)`, the one-sided one `2S(f)`, and the one-sided
//! spatial PSD (`f = u n`, `G(n) = u·G(f)`) is
//! `G(n) = 2 K² / (4π² u (n² + n_c²))`. Matching `G_q(n0) n0²/(n² + n_c²)`
//! gives **`K = π n0 √(2 G_q(n0) u) = C/√2`**. Equivalently: the printed gain
//! `C` is right only if `w` has two-sided PSD ½ (one-sided PSD 1,
//! `E[w(t)w(t+τ)] = ½ δ(τ)`); with unit two-sided noise it gives twice the
//! ISO PSD (+3.01 dB, RMS ×√2). Checked numerically (Welch, octave bands) in
//! this module's tests, with the Welch estimator calibrated on white noise.
//!
//! In distance, `dq = −α q ds + β dW(s)`, `α = 2π n_c` [1/m],
//! `β = π n0 √(2 G_q(n0))`, `W` a unit Wiener process in distance; a time step
//! of eq. 14 at speed u is the distance step `Δ = u·dt`. The exact
//! discretization (the OU transition law) is
//! `q ← e^{−αΔ} q + σ √(1 − e^{−2αΔ}) ξ`, `ξ ~ N(0, 1)`: stable and exact for
//! any step and speed, no Euler–Maruyama error.
//!
//! # `iso8608`: distance-domain generator (exact option)
//! Each track is an exact OU sequence on a fixed distance grid of spacing `h`
//! (`spacing_m`, default 0.01 m), started in its stationary law (no start-up
//! transient), extended ahead of the leading contact point as the vehicle
//! advances by `u·dt`, and kept in a ring buffer back to the rearmost contact
//! point (plus 1 m for rolling back). Every wheel reads its track at
//! `p = s + x` by linear interpolation, so every wheel on a track sees the
//! same continuous piecewise-linear profile `q(p)`: a rear wheel reproduces
//! the front profile delayed by exactly `l` in distance, for any speed
//! history, any time step and any number of axles; the road geometry for a
//! given seed does not depend on the time step or speed profile. Memory is
//! `(wheel spread + 1 m)/h` samples per track at any speed.
//! Grid effects: the profile's PSD is the OU PSD aliased at `1/h` times the
//! linear-interpolation factor `sinc⁴(n h)`; for n ≤ 4 cycles/m and
//! h = 0.01 m both are below 0.1 dB. The wheel input is in turn sampled
//! at the vehicle step `u·dt`, as any time-stepped input is.
//!
//! The 6×6 vehicle of Liu et al. (Fig. 25: one profile for both sides,
//! middle and rear axles delayed) is this road with
//! `left_right = "identical"` and three axles of wheel sites.
//!
//! Left/right: `identical` (one track), `independent` (two independent
//! tracks) or `{ correlation = ρ }`: `right = ρ·left + √(1−ρ²)·aux` with `aux`
//! an independent track of the same spectrum. The right track then has the
//! same PSD, the cross-PSD is `ρ G_q(n)`, so the correlation coefficient is
//! `ρ` and the magnitude-squared coherence is `ρ²` at every spatial
//! frequency (frequency-independent; measured roads lose coherence at short
//! wavelengths, which this option does not model). ρ ∈ [−1, 1].
//!
//! Optional `fade_in_m = F` multiplies the profile by the smoothstep
//! `r(p) = 3x² − 2x³`, `x = p/F` clipped to [0, 1], so all contact points
//! start on level ground (r = 0 for p ≤ 0) — a function of distance, so the
//! delay property is kept. Default 0 (no fade).
//!
//! # `paper_four_wheel`: EV paper eqs. 15–16 as published
//! Six states `[q1 q2 q3 q4 x1 x2]` driven by the simulated speed u(t),
//! wheelbase l and track B (taken from the four wheel sites), discretized
//! exactly over each step with u held. Approximations of that model (see
//! [`paper_four_wheel_matrices`]): the rear wheels are the front ones
//! through a first-order Padé delay (phase correct only for n ≲ 1/(2π l));
//! the right track is the left one through a second-order Padé delay of B/u
//! — an all-pass filter, so left and right are fully coherent, driven by one
//! noise source; constant-speed derivation used with time-varying u. Starts
//! at zero state.
//!
//! # `csv`, `flat`, `sine`, `bump`
//! - `csv`: measured profile, columns `distance_m,left_m,right_m` (header
//!   required, distances strictly increasing, malformed rows rejected with
//!   their line number), linear interpolation; a contact point outside the
//!   profile is an error. `start_distance_m` is the profile distance of the
//!   front axle at s = 0 (default: the rearmost contact point on the first
//!   row).
//! - `flat`: zero.
//! - `sine`: `q(p) = A sin(2π (p − p0)/λ)` for `p ≥ p0` (`start_m`, default 0),
//!   zero before; right track in phase (default) or in anti-phase (−q).
//! - `bump`: `q(p) = H/2 (1 − cos(2π (p − p0)/L))` for `p0 ≤ p ≤ p0 + L`, on
//!   both tracks (default) or one side.
//!
//! # Height rate
//! [`Road::height_rate`] [m/s] (for tyre damping) is `dq/dp · u` of the
//! interpolated or analytic profile at the contact point, with u the speed of
//! the last step (zero before the first step); for `paper_four_wheel` it is
//! the mean rate over the last step, `(q_k − q_{k−1})/dt`. A white-noise
//! driven profile has no pointwise derivative, so for random roads this rate
//! depends on the grid spacing (or step); it is the slope of the sampled
//! profile.
//!
//! # Determinism
//! Random roads draw from ChaCha8 seeded with `seed`; each track uses its own
//! stream of that seed (left, auxiliary right, four-wheel model: streams 1,
//! 2, 3), so the same seed gives the same bits.
//!
//! # Left out
//! Tyre enveloping and contact-patch filtering (the tyre model's job),
//! frequency-dependent left/right coherence, waviness w ≠ 2, non-Gaussian or
//! non-stationary roughness (potholes), lateral wander of the contact points.

mod csv_profile;
mod grid;
pub mod iso8608;
mod linalg;
mod paper;

#[cfg(test)]
mod test_support;
#[cfg(test)]
mod tests;

use std::path::Path;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use csv_profile::CsvProfile;
use grid::GridRoad;
pub use iso8608::{
    DEFAULT_CUTOFF_PER_M, ISO8608_N0_PER_M, RoadClass, filtered_noise_psd_m3,
    filtered_noise_variance_m2, iso8608_psd_m3, ou_exact_step,
};
use paper::PaperFourWheel;
pub use paper::paper_four_wheel_matrices;

/// Default grid spacing of the `iso8608` generator \[m\].
pub const DEFAULT_SPACING_M: f64 = 0.01;

/// ChaCha8 stream id of the four-wheel model's noise.
const STREAM_PAPER: u64 = 3;

/// Errors from building or advancing a road.
#[derive(Debug, thiserror::Error)]
pub enum RoadError {
    #[error("road parameter `{name}`: {reason}")]
    InvalidParameter { name: &'static str, reason: String },
    #[error("road wheel sites: {0}")]
    InvalidWheels(String),
    #[error("road CSV `{path}`: cannot read: {source}")]
    CsvIo {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("road CSV `{path}`, line {line}: {reason}")]
    CsvFormat {
        path: String,
        line: usize,
        reason: String,
    },
    #[error(
        "road CSV `{path}`: wheel `{wheel}` at profile distance {distance_m:.3} m is outside the profile \
         [{first_m:.3}, {last_m:.3}] m; extend the profile, change start_distance_m or shorten the run"
    )]
    OutsideProfile {
        path: String,
        wheel: String,
        distance_m: f64,
        first_m: f64,
        last_m: f64,
    },
    #[error(
        "road: wheel `{wheel}` rolled back to {distance_m:.3} m, behind the retained profile \
         (starts at {first_m:.3} m, 1 m behind the rearmost wheel's furthest point); \
         the generated road cannot be read that far back"
    )]
    ReversedTooFar {
        wheel: String,
        distance_m: f64,
        first_m: f64,
    },
    #[error("road advance: {0}")]
    InvalidStep(String),
}

/// Roughness level: an ISO 8608 class or an explicit `G_q(n0)`.
fn roughness(class: Option<RoadClass>, gq: Option<f64>) -> Result<f64, RoadError> {
    match (class, gq) {
        (Some(c), None) => Ok(c.gd_n0_m3()),
        (None, Some(g)) if g.is_finite() && g > 0.0 => Ok(g),
        (None, Some(g)) => Err(RoadError::InvalidParameter {
            name: "gq_n0_m3",
            reason: format!(
                "{g} must be a finite positive PSD at n0 = 0.1 cycles/m, in m³ (class B: 64e-6)"
            ),
        }),
        (Some(_), Some(_)) => Err(RoadError::InvalidParameter {
            name: "class",
            reason: "give either `class` or `gq_n0_m3`, not both".into(),
        }),
        (None, None) => Err(RoadError::InvalidParameter {
            name: "class",
            reason: "missing: give `class = \"A\"`…`\"H\"` (ISO 8608) or `gq_n0_m3`".into(),
        }),
    }
}

fn cutoff(nc: Option<f64>) -> Result<f64, RoadError> {
    let nc = nc.unwrap_or(DEFAULT_CUTOFF_PER_M);
    if nc.is_finite() && nc > 0.0 && nc < ISO8608_N0_PER_M {
        Ok(nc)
    } else {
        Err(RoadError::InvalidParameter {
            name: "cutoff_cycles_per_m",
            reason: format!(
                "{nc} must be in (0, 0.1) cycles/m; the filtered-noise method needs a low cutoff (default 0.011)"
            ),
        })
    }
}

fn positive(name: &'static str, v: f64, hint: &str) -> Result<f64, RoadError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(RoadError::InvalidParameter {
            name,
            reason: format!("{v} must be finite and > 0 ({hint})"),
        })
    }
}

fn finite(name: &'static str, v: f64) -> Result<f64, RoadError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(RoadError::InvalidParameter {
            name,
            reason: format!("{v} must be a finite number"),
        })
    }
}

/// Left/right relation of the two tracks of a random road.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LeftRight {
    /// Right track = left track (one noise source).
    Identical,
    /// Independent tracks of the same spectrum.
    Independent,
    /// `right = ρ·left + √(1−ρ²)·independent`, ρ ∈ [−1, 1]: correlation
    /// coefficient ρ, magnitude-squared coherence ρ² at all frequencies.
    Correlation(f64),
}

/// Right-track phase of the sine test road.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SinePhase {
    InPhase,
    AntiPhase,
}

/// Side(s) of the bump test road.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BumpSide {
    Both,
    Left,
    Right,
}

/// `type = "iso8608"`: distance-domain filtered-white-noise road.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Iso8608Spec {
    /// ISO 8608 class "A"…"H" (G_q(n0) = class geometric mean); or give `gq_n0_m3`.
    #[serde(default, rename = "class")]
    pub road_class: Option<RoadClass>,
    /// Explicit G_q(n0) at n0 = 0.1 cycles/m \[m³\], instead of `class`.
    #[serde(default)]
    pub gq_n0_m3: Option<f64>,
    /// Random seed (u64); same seed → same road.
    pub seed: u64,
    /// Left/right relation: "identical", "independent" or `{ correlation = ρ }`.
    pub left_right: LeftRight,
    /// Low cutoff n_c [cycles/m]; default 0.011.
    #[serde(default)]
    pub cutoff_cycles_per_m: Option<f64>,
    /// Grid spacing h \[m\]; default 0.01.
    #[serde(default)]
    pub spacing_m: Option<f64>,
    /// Fade-in distance \[m\] from level ground at s = 0; default 0 (none).
    #[serde(default)]
    pub fade_in_m: Option<f64>,
}

/// `type = "paper_four_wheel"`: EV paper eqs. 15–16 as published.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperFourWheelSpec {
    /// ISO 8608 class "A"…"H"; or give `gq_n0_m3`.
    #[serde(default, rename = "class")]
    pub road_class: Option<RoadClass>,
    /// Explicit G_q(n0) \[m³\], instead of `class`.
    #[serde(default)]
    pub gq_n0_m3: Option<f64>,
    /// Random seed (u64).
    pub seed: u64,
    /// Low cutoff n_c [cycles/m]; default 0.011.
    #[serde(default)]
    pub cutoff_cycles_per_m: Option<f64>,
}

/// `type = "csv"`: measured profile.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvSpec {
    /// File with columns `distance_m,left_m,right_m`; relative paths are
    /// resolved against the directory given to [`Road::new`].
    pub path: String,
    /// Profile distance of the front axle at s = 0 \[m\]; default: the value
    /// that puts the rearmost contact point on the first row.
    #[serde(default)]
    pub start_distance_m: Option<f64>,
}

/// `type = "sine"`: single-wavelength test road.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineSpec {
    /// Amplitude A \[m\].
    pub amplitude_m: f64,
    /// Wavelength λ \[m\] (excitation frequency u/λ).
    pub wavelength_m: f64,
    /// Start p0 \[m\] (flat before); default 0.
    #[serde(default)]
    pub start_m: Option<f64>,
    /// Right track "in_phase" (default) or "anti_phase".
    #[serde(default)]
    pub left_right: Option<SinePhase>,
}

/// `type = "bump"`: single (1 − cos) bump.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BumpSpec {
    /// Bump height H \[m\] (negative: a dip).
    pub height_m: f64,
    /// Bump length L along the road \[m\].
    pub length_m: f64,
    /// Distance of the bump start p0 \[m\].
    pub start_m: f64,
    /// "both" (default), "left" or "right".
    #[serde(default)]
    pub side: Option<BumpSide>,
}

/// Road description (TOML table tagged by `type`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RoadSpec {
    Iso8608(Iso8608Spec),
    PaperFourWheel(PaperFourWheelSpec),
    Csv(CsvSpec),
    /// Zero height everywhere (`type = "flat"`, no other keys).
    Flat {},
    Sine(SineSpec),
    Bump(BumpSpec),
}

/// A tyre contact point of the vehicle.
#[derive(Clone, Debug, PartialEq)]
pub struct WheelSite {
    pub name: String,
    /// Longitudinal position relative to the front axle \[m\], negative behind.
    pub x_m: f64,
    /// Lateral position \[m\], left positive (y ≥ 0 → left track).
    pub y_m: f64,
}

// One road per vehicle: the variant sizes do not matter, indirection would.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
enum Kind {
    Flat,
    Sine {
        a: f64,
        lambda: f64,
        p0: f64,
        anti: bool,
    },
    Bump {
        h: f64,
        len: f64,
        p0: f64,
        side: BumpSide,
    },
    Csv {
        profile: CsvProfile,
        start: f64,
    },
    Grid(GridRoad),
    Paper {
        model: PaperFourWheel,
        state_of_wheel: Vec<usize>,
        prev: [f64; 6],
    },
}

/// A road under a moving vehicle; see the module doc.
#[derive(Clone, Debug)]
pub struct Road {
    wheels: Vec<WheelSite>,
    left: Vec<bool>,
    x_min: f64,
    x_max: f64,
    kind: Kind,
    s: f64,
    /// Compensation term of the Kahan sum `s = Σ u·dt`.
    s_comp: f64,
    speed: f64,
    heights: Vec<f64>,
    rates: Vec<f64>,
}

impl Road {
    /// Builds the road for the given contact points; `base_dir_for_csv`
    /// resolves a relative CSV path.
    pub fn new(
        spec: &RoadSpec,
        wheels: &[WheelSite],
        base_dir_for_csv: &Path,
    ) -> Result<Road, RoadError> {
        if wheels.is_empty() {
            return Err(RoadError::InvalidWheels("no wheel sites given".into()));
        }
        for w in wheels {
            if !(w.x_m.is_finite() && w.y_m.is_finite()) {
                return Err(RoadError::InvalidWheels(format!(
                    "wheel `{}` has a non-finite position ({}, {})",
                    w.name, w.x_m, w.y_m
                )));
            }
        }
        for (i, w) in wheels.iter().enumerate() {
            if wheels[..i].iter().any(|o| o.name == w.name) {
                return Err(RoadError::InvalidWheels(format!(
                    "wheel name `{}` appears twice",
                    w.name
                )));
            }
        }
        let x_min = wheels.iter().map(|w| w.x_m).fold(f64::INFINITY, f64::min);
        let x_max = wheels
            .iter()
            .map(|w| w.x_m)
            .fold(f64::NEG_INFINITY, f64::max);
        let left: Vec<bool> = wheels.iter().map(|w| w.y_m >= 0.0).collect();
        let kind = match spec {
            RoadSpec::Flat {} => Kind::Flat,
            RoadSpec::Sine(s) => Kind::Sine {
                a: finite("amplitude_m", s.amplitude_m)?,
                lambda: positive("wavelength_m", s.wavelength_m, "the road wavelength in m")?,
                p0: finite("start_m", s.start_m.unwrap_or(0.0))?,
                anti: s.left_right == Some(SinePhase::AntiPhase),
            },
            RoadSpec::Bump(b) => Kind::Bump {
                h: finite("height_m", b.height_m)?,
                len: positive(
                    "length_m",
                    b.length_m,
                    "the bump length along the road in m",
                )?,
                p0: finite("start_m", b.start_m)?,
                side: b.side.unwrap_or(BumpSide::Both),
            },
            RoadSpec::Csv(c) => {
                let path = base_dir_for_csv.join(&c.path);
                let shown = path.display().to_string();
                let text = std::fs::read_to_string(&path).map_err(|source| RoadError::CsvIo {
                    path: shown.clone(),
                    source,
                })?;
                let profile = CsvProfile::parse(&text, &shown)?;
                let start = match c.start_distance_m {
                    Some(v) => finite("start_distance_m", v)?,
                    None => profile.first() - x_min,
                };
                Kind::Csv { profile, start }
            }
            RoadSpec::Iso8608(r) => {
                let g0 = roughness(r.road_class, r.gq_n0_m3)?;
                let nc = cutoff(r.cutoff_cycles_per_m)?;
                let h = positive(
                    "spacing_m",
                    r.spacing_m.unwrap_or(DEFAULT_SPACING_M),
                    "grid spacing in m, default 0.01",
                )?;
                if h > 0.5 {
                    return Err(RoadError::InvalidParameter {
                        name: "spacing_m",
                        reason: format!(
                            "{h} m is too coarse: the grid must resolve n up to 1 cycle/m (h ≤ 0.5 m)"
                        ),
                    });
                }
                let fade = r.fade_in_m.unwrap_or(0.0);
                if !(fade.is_finite() && fade >= 0.0) {
                    return Err(RoadError::InvalidParameter {
                        name: "fade_in_m",
                        reason: format!("{fade} must be finite and ≥ 0 (0 = no fade-in)"),
                    });
                }
                if let LeftRight::Correlation(rho) = r.left_right {
                    if !(rho.is_finite() && (-1.0..=1.0).contains(&rho)) {
                        return Err(RoadError::InvalidParameter {
                            name: "left_right.correlation",
                            reason: format!("{rho} must be in [-1, 1]"),
                        });
                    }
                }
                let sigma = filtered_noise_variance_m2(g0, ISO8608_N0_PER_M, nc).sqrt();
                Kind::Grid(GridRoad::new(
                    sigma,
                    nc,
                    h,
                    r.left_right,
                    r.seed,
                    fade,
                    x_min,
                    x_max,
                ))
            }
            RoadSpec::PaperFourWheel(r) => {
                let g0 = roughness(r.road_class, r.gq_n0_m3)?;
                let nc = cutoff(r.cutoff_cycles_per_m)?;
                let (state_of_wheel, l, b) = four_wheel_layout(wheels)?;
                let mut rng = ChaCha8Rng::seed_from_u64(r.seed);
                rng.set_stream(STREAM_PAPER);
                Kind::Paper {
                    model: PaperFourWheel::new(nc, ISO8608_N0_PER_M, g0, l, b, rng),
                    state_of_wheel,
                    prev: [0.0; 6],
                }
            }
        };
        let n = wheels.len();
        let mut road = Road {
            wheels: wheels.to_vec(),
            left,
            x_min,
            x_max,
            kind,
            s: 0.0,
            s_comp: 0.0,
            speed: 0.0,
            heights: vec![0.0; n],
            rates: vec![0.0; n],
        };
        road.check_range(0.0)?;
        road.evaluate(0.0);
        Ok(road)
    }

    /// Moves the vehicle by `speed_mps · dt_s` (speed held over the step),
    /// advancing generator states and buffers, and updates every wheel's
    /// height and height rate. Errors leave the road unchanged.
    pub fn advance(&mut self, dt_s: f64, speed_mps: f64) -> Result<(), RoadError> {
        if !(dt_s.is_finite() && dt_s >= 0.0) {
            return Err(RoadError::InvalidStep(format!(
                "dt {dt_s} s must be finite and ≥ 0"
            )));
        }
        if !speed_mps.is_finite() {
            return Err(RoadError::InvalidStep(format!(
                "speed {speed_mps} m/s must be finite"
            )));
        }
        // Compensated (Kahan) summation keeps s accurate over long runs of
        // small steps.
        let y = speed_mps * dt_s - self.s_comp;
        let s_new = self.s + y;
        let comp_new = (s_new - self.s) - y;
        self.check_range(s_new)?;
        match &mut self.kind {
            Kind::Grid(g) => {
                g.extend_to(s_new + self.x_max);
                g.trim_behind(s_new + self.x_min);
            }
            Kind::Paper { model, prev, .. } => {
                *prev = *model.state();
                model.step(dt_s, speed_mps);
            }
            _ => {}
        }
        self.s = s_new;
        self.s_comp = comp_new;
        self.speed = speed_mps;
        self.evaluate(dt_s);
        Ok(())
    }

    /// Errors if a contact point at front-axle distance `s` is off the road.
    fn check_range(&self, s: f64) -> Result<(), RoadError> {
        match &self.kind {
            Kind::Csv { profile, start } => {
                for w in &self.wheels {
                    let p = start + s + w.x_m;
                    if profile.eval(true, p).is_none() {
                        return Err(RoadError::OutsideProfile {
                            path: profile.path.clone(),
                            wheel: w.name.clone(),
                            distance_m: p,
                            first_m: profile.first(),
                            last_m: profile.last(),
                        });
                    }
                }
            }
            Kind::Grid(g) => {
                let p = s + self.x_min;
                if !g.covers(p) {
                    let w = self
                        .wheels
                        .iter()
                        .find(|w| w.x_m == self.x_min)
                        .expect("x_min is a wheel's x");
                    return Err(RoadError::ReversedTooFar {
                        wheel: w.name.clone(),
                        distance_m: p,
                        first_m: g.first_distance(),
                    });
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// Fills heights and rates at the current distance and speed.
    fn evaluate(&mut self, dt: f64) {
        let u = self.speed;
        for (i, w) in self.wheels.iter().enumerate() {
            let p = self.s + w.x_m;
            let left = self.left[i];
            let (q, dq) = match &self.kind {
                Kind::Flat => (0.0, 0.0),
                Kind::Sine {
                    a,
                    lambda,
                    p0,
                    anti,
                } => {
                    if p < *p0 {
                        (0.0, 0.0)
                    } else {
                        let k = 2.0 * std::f64::consts::PI / lambda;
                        let sign = if *anti && !left { -1.0 } else { 1.0 };
                        let (sn, cs) = (k * (p - p0)).sin_cos();
                        (sign * a * sn, sign * a * k * cs)
                    }
                }
                Kind::Bump { h, len, p0, side } => {
                    let on = match side {
                        BumpSide::Both => true,
                        BumpSide::Left => left,
                        BumpSide::Right => !left,
                    };
                    if on && p >= *p0 && p <= p0 + len {
                        let k = 2.0 * std::f64::consts::PI / len;
                        let (sn, cs) = (k * (p - p0)).sin_cos();
                        (0.5 * h * (1.0 - cs), 0.5 * h * k * sn)
                    } else {
                        (0.0, 0.0)
                    }
                }
                Kind::Csv { profile, start } => profile
                    .eval(left, start + p)
                    .expect("range checked before the step"),
                Kind::Grid(g) => g.eval(left, p),
                Kind::Paper {
                    model,
                    state_of_wheel,
                    prev,
                } => {
                    let k = state_of_wheel[i];
                    let q = model.state()[k];
                    if dt > 0.0 {
                        self.rates[i] = (q - prev[k]) / dt;
                    }
                    self.heights[i] = q;
                    continue;
                }
            };
            self.heights[i] = q;
            self.rates[i] = dq * u;
        }
    }

    /// Road height under wheel `wheel` (index into the sites given to
    /// [`Road::new`]) \[m\]. Panics if the index is out of range.
    pub fn height(&self, wheel: usize) -> f64 {
        self.heights[wheel]
    }

    /// Rate of the road height under wheel `wheel` [m/s] (see module doc).
    pub fn height_rate(&self, wheel: usize) -> f64 {
        self.rates[wheel]
    }

    /// All heights, in wheel-site order \[m\].
    pub fn heights(&self) -> &[f64] {
        &self.heights
    }

    /// All height rates, in wheel-site order [m/s].
    pub fn height_rates(&self) -> &[f64] {
        &self.rates
    }

    /// Distance travelled by the front axle \[m\].
    pub fn distance(&self) -> f64 {
        self.s
    }

    /// Index of the wheel site with this name.
    pub fn wheel_index(&self, name: &str) -> Option<usize> {
        self.wheels.iter().position(|w| w.name == name)
    }

    /// The wheel sites, in index order.
    pub fn wheels(&self) -> &[WheelSite] {
        &self.wheels
    }
}

/// Maps four wheel sites to the paper's states (LF, RF, LR, RR → q1..q4) and
/// returns (state index per wheel, wheelbase l, track B).
fn four_wheel_layout(wheels: &[WheelSite]) -> Result<(Vec<usize>, f64, f64), RoadError> {
    const TOL: f64 = 1e-6;
    let bad = |msg: String| {
        Err(RoadError::InvalidWheels(format!(
            "paper_four_wheel needs exactly four wheels on two axles, one left (y > 0) and one right (y < 0) \
             per axle, same track on both axles: {msg}"
        )))
    };
    if wheels.len() != 4 {
        return bad(format!("{} wheels given", wheels.len()));
    }
    let x_f = wheels
        .iter()
        .map(|w| w.x_m)
        .fold(f64::NEG_INFINITY, f64::max);
    let x_r = wheels.iter().map(|w| w.x_m).fold(f64::INFINITY, f64::min);
    let l = x_f - x_r;
    if l <= TOL {
        return bad("all wheels on one axle".into());
    }
    let mut map = vec![usize::MAX; 4];
    let mut y = [f64::NAN; 4];
    for (i, w) in wheels.iter().enumerate() {
        let front = if (w.x_m - x_f).abs() < TOL {
            true
        } else if (w.x_m - x_r).abs() < TOL {
            false
        } else {
            return bad(format!(
                "wheel `{}` at x = {} m is on neither axle",
                w.name, w.x_m
            ));
        };
        let k = match (front, w.y_m) {
            (true, yy) if yy > 0.0 => 0,
            (true, yy) if yy < 0.0 => 1,
            (false, yy) if yy > 0.0 => 2,
            (false, yy) if yy < 0.0 => 3,
            _ => return bad(format!("wheel `{}` has y = 0", w.name)),
        };
        if map.contains(&k) {
            return bad(format!("two wheels in the same corner (`{}`)", w.name));
        }
        map[i] = k;
        y[k] = w.y_m;
    }
    let b_front = y[0] - y[1];
    let b_rear = y[2] - y[3];
    if (b_front - b_rear).abs() > TOL {
        return bad(format!(
            "front track {b_front} m differs from rear track {b_rear} m"
        ));
    }
    Ok((map, l, b_front))
}

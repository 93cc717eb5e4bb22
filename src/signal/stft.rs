//! Short-time Fourier transform (spectrogram) and order lines.
//!
//! The record is cut into segments exactly as in [`super::psd`] (length
//! `nperseg`, hop `nperseg − noverlap`, per-segment detrend, periodic window).
//! Segment `m` starting at sample `s_m` is stamped with the time of its centre,
//! `t_m = t0 + (s_m + (N − 1)/2)/fs`. Each column holds, per one-sided bin,
//! either
//! - [`StftScaling::Psd`]: the single-segment density `c_k |X_k|²/(fs S2)`
//!   [units²/Hz] (its column sum times `Δf` is the segment mean square), or
//! - [`StftScaling::Amplitude`]: the peak amplitude `c_k |X_k| / S1` [units]
//!   (a sine of amplitude `A` on a bin centre reads `A`),
//!
//! with `c_k`, `S1`, `S2` as in [`super::psd`]. [`Spectrogram::to_db`] converts
//! to decibels: `10 log10(P/ref)` for densities, `20 log10(A/ref)` for
//! amplitudes, floored at a chosen level.
//!
//! Order lines: a line `f(t) = Σ_i c_i f_i(t) + f_0` (e.g. `h·f_c` for the
//! `h`-th harmonic of a rotation frequency `f_c`, or `f_s ± k f_c` for
//! sidebands of an electrical frequency `f_s`) is evaluated at each STFT time
//! from frequency traces `f_i(t)` by linear interpolation (held constant
//! outside the trace).

use super::psd::{SegmentFft, WelchConfig, one_sided_factor, rfft_freqs};
use super::{Result, SignalError, check_finite, check_finite_scalar, check_fs, check_same_len};

/// What a spectrogram cell holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StftScaling {
    /// One-sided power spectral density per segment [units²/Hz].
    Psd,
    /// Peak amplitude per segment [units].
    Amplitude,
}

/// Time–frequency map. Cell `(i, j)` (time `i`, frequency `j`) is at
/// `values[i * freqs_hz.len() + j]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrogram {
    /// Segment-centre times [s].
    pub times_s: Vec<f64>,
    /// Bin frequencies [Hz].
    pub freqs_hz: Vec<f64>,
    /// Row-major `[time][frequency]` values in linear units (see [`StftScaling`]).
    pub values: Vec<f64>,
    /// Meaning of `values`.
    pub scaling: StftScaling,
}

impl Spectrogram {
    /// Number of time columns.
    pub fn n_times(&self) -> usize {
        self.times_s.len()
    }

    /// Number of frequency rows.
    pub fn n_freqs(&self) -> usize {
        self.freqs_hz.len()
    }

    /// Value at time index `i`, frequency index `j` (None when out of range).
    pub fn get(&self, i: usize, j: usize) -> Option<f64> {
        if i < self.n_times() && j < self.n_freqs() {
            Some(self.values[i * self.n_freqs() + j])
        } else {
            None
        }
    }

    /// The column (spectrum) at time index `i`.
    pub fn column(&self, i: usize) -> Option<&[f64]> {
        let nf = self.n_freqs();
        (i < self.n_times()).then(|| &self.values[i * nf..(i + 1) * nf])
    }

    /// Values in dB relative to `reference` (10 log10 for densities, 20 log10
    /// for amplitudes), with every cell below `floor_db` set to `floor_db`.
    pub fn to_db(&self, reference: f64, floor_db: f64) -> Result<Vec<f64>> {
        if !(reference.is_finite() && reference > 0.0) {
            return Err(SignalError::InvalidParameter {
                name: "reference",
                reason: format!("dB reference must be finite and > 0, got {reference}"),
            });
        }
        check_finite_scalar("floor_db", floor_db)?;
        let mult = match self.scaling {
            StftScaling::Psd => 10.0,
            StftScaling::Amplitude => 20.0,
        };
        Ok(self
            .values
            .iter()
            .map(|&v| {
                let db = mult * (v / reference).log10();
                if db.is_nan() || db < floor_db {
                    floor_db
                } else {
                    db
                }
            })
            .collect())
    }

    /// Keeps only frequency rows with `f ≤ f_max_hz` (e.g. to plot a band).
    pub fn crop_freq(&self, f_max_hz: f64) -> Spectrogram {
        let nf = self.n_freqs();
        let keep = self.freqs_hz.iter().take_while(|&&f| f <= f_max_hz).count();
        let mut values = Vec::with_capacity(keep * self.n_times());
        for i in 0..self.n_times() {
            values.extend_from_slice(&self.values[i * nf..i * nf + keep]);
        }
        Spectrogram {
            times_s: self.times_s.clone(),
            freqs_hz: self.freqs_hz[..keep].to_vec(),
            values,
            scaling: self.scaling,
        }
    }
}

/// STFT of `x` sampled at `fs`, first sample at time `t0` [s].
pub fn stft(
    x: &[f64],
    fs: f64,
    t0: f64,
    cfg: &WelchConfig,
    scaling: StftScaling,
) -> Result<Spectrogram> {
    check_fs(fs)?;
    check_finite_scalar("t0", t0)?;
    cfg.validate(x.len())?;
    check_finite("x", x)?;
    let n = cfg.nperseg;
    let nf = n / 2 + 1;
    let mut eng = SegmentFft::new(cfg)?;
    let starts: Vec<usize> = cfg.segment_starts(x.len()).collect();
    let mut values = Vec::with_capacity(starts.len() * nf);
    let factors: Vec<f64> = (0..nf).map(|k| one_sided_factor(k, n)).collect();
    let (psd_scale, amp_scale) = (1.0 / (fs * eng.s2), 1.0 / eng.s1);
    for &s in &starts {
        let xk = eng.transform(&x[s..s + n]);
        match scaling {
            StftScaling::Psd => values.extend(
                xk.iter()
                    .zip(&factors)
                    .map(|(c, f)| c.norm_sqr() * f * psd_scale),
            ),
            StftScaling::Amplitude => values.extend(
                xk.iter()
                    .zip(&factors)
                    .map(|(c, f)| c.norm() * f * amp_scale),
            ),
        }
    }
    let times_s = starts
        .iter()
        .map(|&s| t0 + (s as f64 + (n as f64 - 1.0) / 2.0) / fs)
        .collect();
    Ok(Spectrogram {
        times_s,
        freqs_hz: rfft_freqs(n, fs),
        values,
        scaling,
    })
}

/// A frequency that varies in time, e.g. a shaft rotation frequency `f_c(t)`
/// or an electrical supply frequency `f_s(t)`.
#[derive(Clone, Debug, PartialEq)]
pub struct FrequencyTrace {
    t_s: Vec<f64>,
    f_hz: Vec<f64>,
}

impl FrequencyTrace {
    /// Trace from strictly increasing times [s] and frequencies [Hz].
    pub fn new(t_s: Vec<f64>, f_hz: Vec<f64>) -> Result<Self> {
        check_same_len("t_s", t_s.len(), "f_hz", f_hz.len())?;
        if t_s.is_empty() {
            return Err(SignalError::TooShort {
                name: "t_s",
                len: 0,
                needed: 1,
            });
        }
        check_finite("t_s", &t_s)?;
        check_finite("f_hz", &f_hz)?;
        if let Some(i) = t_s.windows(2).position(|w| w[1] <= w[0]) {
            return Err(SignalError::InvalidParameter {
                name: "t_s",
                reason: format!(
                    "times must be strictly increasing (index {} → {})",
                    i,
                    i + 1
                ),
            });
        }
        Ok(Self { t_s, f_hz })
    }

    /// Trace from an angular speed `ω(t)` [rad/s] times a multiplier
    /// (e.g. pole pairs for the electrical frequency): `f = m ω / 2π`.
    pub fn from_angular_speed(t_s: Vec<f64>, omega_rad_s: &[f64], multiplier: f64) -> Result<Self> {
        check_finite_scalar("multiplier", multiplier)?;
        let f = omega_rad_s
            .iter()
            .map(|w| multiplier * w / (2.0 * std::f64::consts::PI))
            .collect();
        Self::new(t_s, f)
    }

    /// Constant frequency `f_hz`.
    pub fn constant(f_hz: f64) -> Result<Self> {
        Self::new(vec![0.0], vec![f_hz])
    }

    /// Frequency at time `t` by linear interpolation, held constant outside
    /// (NaN for a NaN time).
    pub fn at(&self, t: f64) -> f64 {
        let n = self.t_s.len();
        if t.is_nan() {
            return f64::NAN;
        }
        if n == 1 || t <= self.t_s[0] {
            return self.f_hz[0];
        }
        if t >= self.t_s[n - 1] {
            return self.f_hz[n - 1];
        }
        // First index with t_s[i] > t.
        let i = self.t_s.partition_point(|&ti| ti <= t);
        let (t0, t1) = (self.t_s[i - 1], self.t_s[i]);
        let (f0, f1) = (self.f_hz[i - 1], self.f_hz[i]);
        f0 + (f1 - f0) * (t - t0) / (t1 - t0)
    }
}

/// Order line `f(t) = Σ c_i f_i(t) + offset_hz` at each of `times_s`,
/// returned as `(t, f)` pairs ready for overlay on a spectrogram.
pub fn order_line(
    times_s: &[f64],
    terms: &[(f64, &FrequencyTrace)],
    offset_hz: f64,
) -> Vec<(f64, f64)> {
    times_s
        .iter()
        .map(|&t| {
            let f = terms.iter().map(|(c, tr)| c * tr.at(t)).sum::<f64>() + offset_hz;
            (t, f)
        })
        .collect()
}

/// Harmonic `h·f(t)` of a single trace at each of `times_s`.
pub fn harmonic_line(times_s: &[f64], trace: &FrequencyTrace, h: f64) -> Vec<(f64, f64)> {
    order_line(times_s, &[(h, trace)], 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::psd::{Detrend, welch_psd};
    use crate::signal::test_util::{sine, white_noise};
    use crate::signal::window::WindowKind;
    use std::f64::consts::PI;

    #[test]
    fn times_are_segment_centres_and_columns_match_welch() {
        let fs = 500.0;
        let x = white_noise(5000, 1.0, 4);
        let cfg = WelchConfig::hann(256).with_overlap(192);
        let s = stft(&x, fs, 2.0, &cfg, StftScaling::Psd).unwrap();
        assert_eq!(s.n_times(), (5000 - 256) / 64 + 1);
        assert!((s.times_s[0] - (2.0 + 127.5 / fs)).abs() < 1e-12);
        assert!((s.times_s[1] - s.times_s[0] - 64.0 / fs).abs() < 1e-12);
        // The mean of the columns is the Welch PSD with the same segmenting.
        let p = welch_psd(&x, fs, &cfg).unwrap();
        for j in 0..s.n_freqs() {
            let m =
                (0..s.n_times()).map(|i| s.get(i, j).unwrap()).sum::<f64>() / s.n_times() as f64;
            assert!((m - p.density[j]).abs() < 1e-12 * p.density[j].max(1e-9));
        }
    }

    #[test]
    fn chirp_ridge_follows_instantaneous_frequency() {
        // Linear chirp f(t) = 50 + 20 t Hz for 10 s at 2 kHz.
        let fs = 2000.0;
        let n = 20_000;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                (2.0 * PI * (50.0 * t + 10.0 * t * t)).sin()
            })
            .collect();
        let cfg = WelchConfig {
            nperseg: 512,
            noverlap: 384,
            window: WindowKind::Hann,
            detrend: Detrend::None,
        };
        let s = stft(&x, fs, 0.0, &cfg, StftScaling::Amplitude).unwrap();
        let trace = FrequencyTrace::new(vec![0.0, 10.0], vec![50.0, 250.0]).unwrap();
        let line = harmonic_line(&s.times_s, &trace, 1.0);
        let df = fs / 512.0;
        for (i, &(t, f)) in line.iter().enumerate() {
            let col = s.column(i).unwrap();
            let jmax = (0..col.len())
                .max_by(|&a, &b| col[a].total_cmp(&col[b]))
                .unwrap();
            assert!(
                (s.freqs_hz[jmax] - f).abs() <= df,
                "t = {t}: ridge {} vs {f}",
                s.freqs_hz[jmax]
            );
            // The chirp moves 5 Hz within one segment, spreading the peak over
            // ~1.3 bins: the peak amplitude is between 0.5 and 1.
            assert!(col[jmax] > 0.5 && col[jmax] < 1.01, "{}", col[jmax]);
        }
    }

    #[test]
    fn amplitude_scaling_and_db() {
        let fs = 1024.0;
        let x = sine(4096, fs, 128.0, 2.0, 0.0);
        let cfg = WelchConfig::hann(256).with_detrend(Detrend::None);
        let s = stft(&x, fs, 0.0, &cfg, StftScaling::Amplitude).unwrap();
        let j = 32; // 128 Hz at Δf = 4 Hz
        for i in 0..s.n_times() {
            assert!((s.get(i, j).unwrap() - 2.0).abs() < 1e-9);
        }
        let db = s.to_db(1.0, -120.0).unwrap();
        assert!((db[j] - 20.0 * 2f64.log10()).abs() < 1e-9);
        assert!(db.iter().all(|&v| v >= -120.0));
        let c = s.crop_freq(100.0);
        assert_eq!(c.n_freqs(), 26);
        assert_eq!(c.values.len(), 26 * c.n_times());
        assert!(s.to_db(0.0, -100.0).is_err());
    }

    #[test]
    fn order_lines_combine_traces() {
        let fc = FrequencyTrace::new(vec![0.0, 1.0, 3.0], vec![10.0, 20.0, 20.0]).unwrap();
        let fsup = FrequencyTrace::constant(50.0).unwrap();
        let times = [-1.0, 0.5, 2.0, 5.0];
        let h3 = harmonic_line(&times, &fc, 3.0);
        assert_eq!(
            h3,
            vec![(-1.0, 30.0), (0.5, 45.0), (2.0, 60.0), (5.0, 60.0)]
        );
        // f_s − 2 f_c
        let sb = order_line(&times, &[(1.0, &fsup), (-2.0, &fc)], 0.0);
        assert_eq!(sb[1], (0.5, 50.0 - 30.0));
        let w = FrequencyTrace::from_angular_speed(
            vec![0.0, 1.0],
            &[2.0 * PI * 5.0, 2.0 * PI * 7.0],
            4.0,
        )
        .unwrap();
        assert!((w.at(0.5) - 24.0).abs() < 1e-12);
        assert!(w.at(f64::NAN).is_nan());
        assert!(FrequencyTrace::new(vec![0.0, 0.0], vec![1.0, 2.0]).is_err());
        assert!(FrequencyTrace::new(vec![0.0], vec![1.0, 2.0]).is_err());
    }

    #[test]
    fn bad_input_is_reported() {
        let x = vec![0.0; 10];
        assert!(stft(&x, 100.0, 0.0, &WelchConfig::hann(16), StftScaling::Psd).is_err());
        assert!(stft(&x, -1.0, 0.0, &WelchConfig::hann(8), StftScaling::Psd).is_err());
        assert!(stft(&x, 1.0, f64::NAN, &WelchConfig::hann(8), StftScaling::Psd).is_err());
    }
}

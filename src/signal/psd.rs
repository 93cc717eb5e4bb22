//! Welch spectral estimates: auto power spectral density, complex cross
//! spectral density, H1 frequency-response estimate with ordinary coherence,
//! and the peak-scaled amplitude spectrum.
//!
//! Method (Welch 1967, IEEE Trans. Audio Electroacoust. 15(2); scaling as in
//! Bendat & Piersol, *Random Data*, 4th ed., §11.5): the record is cut into
//! `K` segments of `N = nperseg` samples that start `N − noverlap` samples
//! apart (a trailing remainder shorter than `N` is ignored). Each segment is
//! detrended (none / mean / least-squares line), multiplied by a periodic
//! window `w` and transformed, `X_k = Σ_n w_n x_n e^{-2πi kn/N}`. With
//! `S1 = Σ w_n`, `S2 = Σ w_n²` and the segment average `⟨·⟩`:
//!
//! - **PSD** (one-sided density, units²/Hz):
//!   `G_xx(f_k) = c_k ⟨|X_k|²⟩ / (fs S2)`, `c_k = 2` for `0 < f_k < fs/2`,
//!   `c_k = 1` at DC and at Nyquist (even `N`). By Parseval,
//!   `Σ_k G_xx Δf` (`Δf = fs/N`) equals `⟨Σ_n w_n² x_n²⟩ / S2`, the
//!   window-weighted mean square of the detrended segments: for a stationary
//!   mean-detrended record its expectation is the variance, and for the
//!   rectangular window and one segment it is exactly the variance.
//!   A sine of amplitude `A` contributes `A²/2`; white noise of variance `σ²`
//!   has the flat density `2σ²/fs`.
//! - **Cross-PSD** (one-sided, complex, units_x·units_y/Hz):
//!   `G_xy(f_k) = c_k ⟨X_k* Y_k⟩ / (fs S2)`, so that `G_xy = H G_xx` for
//!   `y = h * x`.
//! - **H1 FRF**: `H1 = G_xy / G_xx` (unbiased by noise on the output).
//!   **Ordinary coherence**: `γ² = |G_xy|² / (G_xx G_yy)` ∈ [0, 1]; with a single
//!   segment it is identically 1 and carries no information.
//! - **Amplitude spectrum** (peak-scaled, units): `A(f_k) = c_k √⟨|X_k|²⟩ / S1`,
//!   which reads the amplitude `A` of a sine centred on bin `k` (use the
//!   flat-top window for amplitude accuracy between bins). Averaging is on
//!   power (RMS averaging), so phase drift between segments does not cancel.
//!
//! Left out: zero padding, median averaging, confidence intervals.

use super::window::{WindowKind, coherent_gain};
use super::{Result, SignalError, check_finite, check_fs, check_same_len};
use num_complex::Complex64;
use realfft::{RealFftPlanner, RealToComplex};
use serde::Deserialize;
use std::sync::Arc;

/// Per-segment trend removal before windowing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Detrend {
    /// Use the samples as they are.
    None,
    /// Subtract the segment mean.
    Mean,
    /// Subtract the least-squares straight line of the segment.
    Linear,
}

/// Segmenting and windowing parameters shared by Welch estimates and the STFT.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WelchConfig {
    /// Segment length `N` in samples (≥ 2); resolution `Δf = fs/N`.
    pub nperseg: usize,
    /// Samples shared by consecutive segments (`< nperseg`).
    pub noverlap: usize,
    /// Window shape (always used in its periodic form).
    pub window: WindowKind,
    /// Trend removal per segment.
    pub detrend: Detrend,
}

impl WelchConfig {
    /// Hann window, 50 % overlap, mean detrend: the usual Welch setting.
    pub fn hann(nperseg: usize) -> Self {
        Self {
            nperseg,
            noverlap: nperseg / 2,
            window: WindowKind::Hann,
            detrend: Detrend::Mean,
        }
    }

    /// Same segmenting with another window.
    pub fn with_window(mut self, window: WindowKind) -> Self {
        self.window = window;
        self
    }

    /// Same settings with another overlap (samples).
    pub fn with_overlap(mut self, noverlap: usize) -> Self {
        self.noverlap = noverlap;
        self
    }

    /// Same settings with another trend removal.
    pub fn with_detrend(mut self, detrend: Detrend) -> Self {
        self.detrend = detrend;
        self
    }

    /// Validates the configuration against a record of `len` samples.
    pub fn validate(&self, len: usize) -> Result<()> {
        if self.nperseg < 2 {
            return Err(SignalError::InvalidParameter {
                name: "nperseg",
                reason: format!("segment length must be ≥ 2 samples, got {}", self.nperseg),
            });
        }
        if self.noverlap >= self.nperseg {
            return Err(SignalError::InvalidParameter {
                name: "noverlap",
                reason: format!(
                    "overlap must be smaller than nperseg = {}, got {}",
                    self.nperseg, self.noverlap
                ),
            });
        }
        if len < self.nperseg {
            return Err(SignalError::TooShort {
                name: "x",
                len,
                needed: self.nperseg,
            });
        }
        Ok(())
    }

    /// Number of full segments in a record of `len` samples.
    pub fn n_segments(&self, len: usize) -> usize {
        if len < self.nperseg || self.nperseg <= self.noverlap {
            return 0;
        }
        (len - self.nperseg) / (self.nperseg - self.noverlap) + 1
    }

    /// First sample index of each segment.
    pub fn segment_starts(&self, len: usize) -> impl Iterator<Item = usize> + use<> {
        let step = self.nperseg.saturating_sub(self.noverlap).max(1);
        (0..self.n_segments(len)).map(move |i| i * step)
    }
}

/// Frequencies `k fs / N` of the one-sided bins `0..=N/2`.
pub fn rfft_freqs(nperseg: usize, fs: f64) -> Vec<f64> {
    (0..=nperseg / 2)
        .map(|k| k as f64 * fs / nperseg as f64)
        .collect()
}

/// One-sided doubling factor `c_k`.
pub(crate) fn one_sided_factor(k: usize, n: usize) -> f64 {
    if k == 0 || (n % 2 == 0 && k == n / 2) {
        1.0
    } else {
        2.0
    }
}

/// Removes the trend of `seg` in place.
pub(crate) fn detrend_in_place(seg: &mut [f64], detrend: Detrend) {
    let n = seg.len();
    if n == 0 {
        return;
    }
    match detrend {
        Detrend::None => {}
        Detrend::Mean => {
            let m = seg.iter().sum::<f64>() / n as f64;
            seg.iter_mut().for_each(|v| *v -= m);
        }
        Detrend::Linear => {
            let m = seg.iter().sum::<f64>() / n as f64;
            let c = (n as f64 - 1.0) / 2.0;
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for (i, &v) in seg.iter().enumerate() {
                let d = i as f64 - c;
                sxy += d * v;
                sxx += d * d;
            }
            let b = if sxx > 0.0 { sxy / sxx } else { 0.0 };
            for (i, v) in seg.iter_mut().enumerate() {
                *v -= m + b * (i as f64 - c);
            }
        }
    }
}

/// Detrend → window → real FFT of one segment, with reusable buffers.
pub(crate) struct SegmentFft {
    pub window: Vec<f64>,
    pub detrend: Detrend,
    r2c: Arc<dyn RealToComplex<f64>>,
    input: Vec<f64>,
    output: Vec<Complex64>,
    scratch: Vec<Complex64>,
    /// `Σ w`.
    pub s1: f64,
    /// `Σ w²`.
    pub s2: f64,
}

impl SegmentFft {
    pub fn new(cfg: &WelchConfig) -> Result<Self> {
        let window = cfg.window.periodic(cfg.nperseg)?;
        let mut planner = RealFftPlanner::<f64>::new();
        let r2c = planner.plan_fft_forward(cfg.nperseg);
        let input = r2c.make_input_vec();
        let output = r2c.make_output_vec();
        let scratch = r2c.make_scratch_vec();
        let s1 = window.iter().sum();
        let s2 = window.iter().map(|v| v * v).sum();
        Ok(Self {
            window,
            detrend: cfg.detrend,
            r2c,
            input,
            output,
            scratch,
            s1,
            s2,
        })
    }

    /// Transforms `seg` (length `nperseg`); returns bins `0..=N/2`.
    pub fn transform(&mut self, seg: &[f64]) -> &[Complex64] {
        self.input.copy_from_slice(seg);
        detrend_in_place(&mut self.input, self.detrend);
        for (v, w) in self.input.iter_mut().zip(&self.window) {
            *v *= w;
        }
        // Lengths match the plan by construction, so the FFT cannot fail.
        if self
            .r2c
            .process_with_scratch(&mut self.input, &mut self.output, &mut self.scratch)
            .is_err()
        {
            self.output
                .iter_mut()
                .for_each(|c| *c = Complex64::new(f64::NAN, 0.0));
        }
        &self.output
    }

    /// `Σ |X_k|²` over the segments of `x` (bins `0..=n/2`) and the number
    /// of segments.
    fn power_sum(&mut self, x: &[f64], cfg: &WelchConfig) -> (Vec<f64>, usize) {
        let n = cfg.nperseg;
        let mut acc = vec![0.0; n / 2 + 1];
        let mut k_seg = 0usize;
        for s in cfg.segment_starts(x.len()) {
            let xk = self.transform(&x[s..s + n]);
            for (a, c) in acc.iter_mut().zip(xk) {
                *a += c.norm_sqr();
            }
            k_seg += 1;
        }
        (acc, k_seg)
    }
}

/// One-sided power spectral density.
#[derive(Clone, Debug, PartialEq)]
pub struct Psd {
    /// Bin frequencies `k fs/N`, `k = 0..=N/2` [Hz].
    pub freqs_hz: Vec<f64>,
    /// Density `G_xx` [units²/Hz].
    pub density: Vec<f64>,
    /// Number of averaged segments `K`.
    pub n_segments: usize,
    /// Equivalent noise bandwidth of the window [Hz].
    pub enbw_hz: f64,
    /// Sampling rate of the analysed record [Hz].
    pub fs: f64,
}

impl Psd {
    /// Bin spacing `fs/N` [Hz] (0 for a single bin).
    pub fn df_hz(&self) -> f64 {
        if self.freqs_hz.len() < 2 {
            0.0
        } else {
            self.freqs_hz[1] - self.freqs_hz[0]
        }
    }

    /// `Σ G Δf`: the mean-square value the spectrum represents [units²].
    pub fn total_power(&self) -> f64 {
        self.density.iter().sum::<f64>() * self.df_hz()
    }
}

fn validate_common(x: &[f64], fs: f64, cfg: &WelchConfig) -> Result<()> {
    check_fs(fs)?;
    cfg.validate(x.len())?;
    check_finite("x", x)
}

/// Welch one-sided PSD of `x` sampled at `fs` [units²/Hz].
pub fn welch_psd(x: &[f64], fs: f64, cfg: &WelchConfig) -> Result<Psd> {
    validate_common(x, fs, cfg)?;
    let n = cfg.nperseg;
    let mut eng = SegmentFft::new(cfg)?;
    let (acc, k_seg) = eng.power_sum(x, cfg);
    let scale = 1.0 / (fs * eng.s2 * k_seg as f64);
    let density = acc
        .iter()
        .enumerate()
        .map(|(k, a)| a * scale * one_sided_factor(k, n))
        .collect();
    Ok(Psd {
        freqs_hz: rfft_freqs(n, fs),
        density,
        n_segments: k_seg,
        enbw_hz: fs * eng.s2 / (eng.s1 * eng.s1),
        fs,
    })
}

/// One-sided complex cross-spectral density.
#[derive(Clone, Debug, PartialEq)]
pub struct CrossPsd {
    /// Bin frequencies [Hz].
    pub freqs_hz: Vec<f64>,
    /// `G_xy = c_k ⟨X* Y⟩/(fs S2)` [units_x·units_y/Hz].
    pub density: Vec<Complex64>,
    /// Number of averaged segments.
    pub n_segments: usize,
}

/// Auto and cross spectra of a pair of records (one pass over the data).
#[derive(Clone, Debug, PartialEq)]
pub struct Frf {
    /// Bin frequencies [Hz].
    pub freqs_hz: Vec<f64>,
    /// H1 estimate `G_xy/G_xx` [units_y/units_x]; NaN where `G_xx = 0`.
    pub h1: Vec<Complex64>,
    /// Ordinary coherence `|G_xy|²/(G_xx G_yy)`; 0 where a denominator is 0.
    pub coherence: Vec<f64>,
    /// Input auto-PSD [units_x²/Hz].
    pub gxx: Vec<f64>,
    /// Output auto-PSD [units_y²/Hz].
    pub gyy: Vec<f64>,
    /// Cross-PSD [units_x·units_y/Hz].
    pub gxy: Vec<Complex64>,
    /// Number of averaged segments.
    pub n_segments: usize,
}

impl Frf {
    /// `|H1|` in dB (20 log10).
    pub fn magnitude_db(&self) -> Vec<f64> {
        self.h1.iter().map(|h| 20.0 * h.norm().log10()).collect()
    }

    /// Phase of H1 [rad], in (−π, π].
    pub fn phase_rad(&self) -> Vec<f64> {
        self.h1.iter().map(|h| h.arg()).collect()
    }
}

struct PairSpectra {
    gxx: Vec<f64>,
    gyy: Vec<f64>,
    gxy: Vec<Complex64>,
    k_seg: usize,
}

fn pair_spectra(x: &[f64], y: &[f64], fs: f64, cfg: &WelchConfig) -> Result<PairSpectra> {
    check_same_len("x", x.len(), "y", y.len())?;
    validate_common(x, fs, cfg)?;
    check_finite("y", y)?;
    let n = cfg.nperseg;
    let mut ex = SegmentFft::new(cfg)?;
    let mut ey = SegmentFft::new(cfg)?;
    let m = n / 2 + 1;
    let (mut gxx, mut gyy, mut gxy) = (
        vec![0.0; m],
        vec![0.0; m],
        vec![Complex64::new(0.0, 0.0); m],
    );
    let mut k_seg = 0usize;
    for s in cfg.segment_starts(x.len()) {
        let xk = ex.transform(&x[s..s + n]);
        let yk = ey.transform(&y[s..s + n]);
        for k in 0..m {
            gxx[k] += xk[k].norm_sqr();
            gyy[k] += yk[k].norm_sqr();
            gxy[k] += xk[k].conj() * yk[k];
        }
        k_seg += 1;
    }
    let scale = 1.0 / (fs * ex.s2 * k_seg as f64);
    for k in 0..m {
        let c = scale * one_sided_factor(k, n);
        gxx[k] *= c;
        gyy[k] *= c;
        gxy[k] *= c;
    }
    Ok(PairSpectra {
        gxx,
        gyy,
        gxy,
        k_seg,
    })
}

/// Welch cross-PSD `G_xy` of `x` (reference) and `y`.
pub fn cross_psd(x: &[f64], y: &[f64], fs: f64, cfg: &WelchConfig) -> Result<CrossPsd> {
    let p = pair_spectra(x, y, fs, cfg)?;
    Ok(CrossPsd {
        freqs_hz: rfft_freqs(cfg.nperseg, fs),
        density: p.gxy,
        n_segments: p.k_seg,
    })
}

/// H1 FRF estimate from input `x` to output `y` with ordinary coherence.
pub fn frf_h1(x: &[f64], y: &[f64], fs: f64, cfg: &WelchConfig) -> Result<Frf> {
    let p = pair_spectra(x, y, fs, cfg)?;
    let h1 = p
        .gxy
        .iter()
        .zip(&p.gxx)
        .map(|(gxy, &gxx)| {
            if gxx > 0.0 {
                gxy / gxx
            } else {
                Complex64::new(f64::NAN, f64::NAN)
            }
        })
        .collect();
    let coherence = p
        .gxy
        .iter()
        .zip(p.gxx.iter().zip(&p.gyy))
        .map(|(gxy, (&gxx, &gyy))| {
            let d = gxx * gyy;
            if d > 0.0 {
                (gxy.norm_sqr() / d).min(1.0)
            } else {
                0.0
            }
        })
        .collect();
    Ok(Frf {
        freqs_hz: rfft_freqs(cfg.nperseg, fs),
        h1,
        coherence,
        gxx: p.gxx,
        gyy: p.gyy,
        gxy: p.gxy,
        n_segments: p.k_seg,
    })
}

/// Peak-scaled amplitude spectrum.
#[derive(Clone, Debug, PartialEq)]
pub struct AmplitudeSpectrum {
    /// Bin frequencies [Hz].
    pub freqs_hz: Vec<f64>,
    /// Amplitude (peak, not RMS) of a sine at each bin [units].
    pub amplitude: Vec<f64>,
    /// Number of averaged segments.
    pub n_segments: usize,
}

/// RMS-averaged, peak-scaled amplitude spectrum `c_k √⟨|X_k|²⟩ / S1`.
/// For one FFT over the whole record use `nperseg = x.len()`.
pub fn amplitude_spectrum(x: &[f64], fs: f64, cfg: &WelchConfig) -> Result<AmplitudeSpectrum> {
    validate_common(x, fs, cfg)?;
    let n = cfg.nperseg;
    let mut eng = SegmentFft::new(cfg)?;
    if coherent_gain(&eng.window) <= 0.0 {
        return Err(SignalError::InvalidParameter {
            name: "window",
            reason: "window has zero coherent gain".into(),
        });
    }
    let (acc, k_seg) = eng.power_sum(x, cfg);
    let amplitude = acc
        .iter()
        .enumerate()
        .map(|(k, a)| one_sided_factor(k, n) * (a / k_seg as f64).sqrt() / eng.s1)
        .collect();
    Ok(AmplitudeSpectrum {
        freqs_hz: rfft_freqs(n, fs),
        amplitude,
        n_segments: k_seg,
    })
}

/// A spectral line and the background around it, from a one-sided amplitude
/// spectrum `amp` with bin width `df` [Hz]: (peak, background) with peak the
/// largest amplitude within ±2 bins of `f` (the Hann main lobe) and
/// background the median amplitude over `[f − spacing/2, f + spacing/2]`
/// without the ±4 bins around `f` (`spacing`: the distance to the next
/// candidate line, e.g. the fundamental of an order series). `None` when the
/// band leaves the spectrum or holds no background bin.
pub fn line_and_background(amp: &[f64], df: f64, f: f64, spacing: f64) -> Option<(f64, f64)> {
    let fb = f / df;
    let b = fb.round() as i64;
    let lo = (fb - 0.5 * spacing / df).ceil() as i64;
    let hi = (fb + 0.5 * spacing / df).floor() as i64;
    if b < 2 || lo < 0 || (hi.max(b + 2) as usize) >= amp.len() {
        return None;
    }
    let peak = (b - 2..=b + 2).map(|j| amp[j as usize]).fold(0.0, f64::max);
    let mut bg: Vec<f64> = (lo..=hi)
        .filter(|&j| j.abs_diff(b) > 4)
        .map(|j| amp[j as usize])
        .collect();
    if bg.is_empty() {
        return None;
    }
    bg.sort_by(f64::total_cmp);
    Some((peak, bg[bg.len() / 2]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::naive_dft;
    use crate::signal::test_util::{sine, white_noise};
    use std::f64::consts::PI;

    /// Welch PSD written out with the naive DFT, for comparison.
    fn naive_welch(x: &[f64], fs: f64, cfg: &WelchConfig) -> Vec<f64> {
        let n = cfg.nperseg;
        let w = cfg.window.periodic(n).unwrap();
        let s2: f64 = w.iter().map(|v| v * v).sum();
        let mut acc = vec![0.0; n / 2 + 1];
        let starts: Vec<usize> = cfg.segment_starts(x.len()).collect();
        for &s in &starts {
            let mut seg = x[s..s + n].to_vec();
            detrend_in_place(&mut seg, cfg.detrend);
            let seg: Vec<f64> = seg.iter().zip(&w).map(|(a, b)| a * b).collect();
            for (a, c) in acc.iter_mut().zip(naive_dft(&seg)) {
                *a += c.norm_sqr();
            }
        }
        acc.iter()
            .enumerate()
            .map(|(k, a)| a * one_sided_factor(k, n) / (fs * s2 * starts.len() as f64))
            .collect()
    }

    #[test]
    fn fast_welch_matches_naive_dft_reference() {
        let x = white_noise(1000, 1.3, 7);
        for (nperseg, nover, win, det) in [
            (64usize, 32usize, WindowKind::Hann, Detrend::Mean),
            (63, 10, WindowKind::Blackman, Detrend::Linear),
            (100, 0, WindowKind::FlatTop, Detrend::None),
        ] {
            let cfg = WelchConfig {
                nperseg,
                noverlap: nover,
                window: win,
                detrend: det,
            };
            let fast = welch_psd(&x, 250.0, &cfg).unwrap();
            let slow = naive_welch(&x, 250.0, &cfg);
            assert_eq!(fast.density.len(), slow.len());
            for (a, b) in fast.density.iter().zip(&slow) {
                assert!((a - b).abs() <= 1e-10 * b.abs().max(1e-3), "{a} vs {b}");
            }
        }
    }

    #[test]
    fn parseval_exact_for_rectangular_single_segment() {
        let x = white_noise(512, 2.0, 11);
        let mean = x.iter().sum::<f64>() / 512.0;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 512.0;
        let cfg = WelchConfig {
            nperseg: 512,
            noverlap: 0,
            window: WindowKind::Rectangular,
            detrend: Detrend::Mean,
        };
        let p = welch_psd(&x, 100.0, &cfg).unwrap();
        assert!(
            (p.total_power() - var).abs() < 1e-12 * var,
            "{} vs {var}",
            p.total_power()
        );
        // Odd length: no Nyquist bin.
        let cfg = WelchConfig {
            nperseg: 511,
            ..cfg
        };
        let x1 = &x[..511];
        let m = x1.iter().sum::<f64>() / 511.0;
        let v1 = x1.iter().map(|v| (v - m).powi(2)).sum::<f64>() / 511.0;
        let p = welch_psd(x1, 100.0, &cfg).unwrap();
        assert!((p.total_power() - v1).abs() < 1e-12 * v1);
    }

    #[test]
    fn sine_total_power_is_half_amplitude_squared() {
        let fs = 1000.0;
        let a = 3.0;
        // 37.3 Hz: not on a bin centre, Hann window, 50 % overlap.
        let x = sine(40_000, fs, 37.3, a, 0.4);
        for win in [
            WindowKind::Hann,
            WindowKind::Hamming,
            WindowKind::Blackman,
            WindowKind::FlatTop,
        ] {
            let p = welch_psd(&x, fs, &WelchConfig::hann(1024).with_window(win)).unwrap();
            let tp = p.total_power();
            assert!((tp / (a * a / 2.0) - 1.0).abs() < 2e-3, "{win:?}: {tp}");
        }
    }

    #[test]
    fn white_noise_density_is_two_sigma_squared_over_fs() {
        let fs = 2000.0;
        let sigma = 0.7;
        let x = white_noise(1 << 17, sigma, 3);
        let p = welch_psd(&x, fs, &WelchConfig::hann(256)).unwrap();
        let want = 2.0 * sigma * sigma / fs;
        let inner = &p.density[1..p.density.len() - 1];
        let mean = inner.iter().sum::<f64>() / inner.len() as f64;
        // ~1023 segments × 127 bins: the standard error of the mean is ~0.3 %.
        assert!(
            (mean / want - 1.0).abs() < 0.015,
            "mean density {mean} vs {want}"
        );
        // Per-bin scatter: relative std ≈ 1/sqrt(K_eff) with K_eff ≈ 0.95·K for
        // Hann at 50 % overlap (~3.2 %); every bin within 6 sigma.
        for g in inner {
            assert!((g / want - 1.0).abs() < 0.2, "{g} vs {want}");
        }
        // Parseval in the mean.
        let var = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
        assert!((p.total_power() / var - 1.0).abs() < 0.02);
    }

    /// Resonator `y[n] = x[n] − a1 y[n−1] − a2 y[n−2]` (poles r e^{±iθ}).
    fn resonator(x: &[f64], r: f64, theta: f64) -> (Vec<f64>, impl Fn(f64) -> Complex64) {
        let a1 = -2.0 * r * theta.cos();
        let a2 = r * r;
        let mut y = vec![0.0; x.len()];
        for n in 0..x.len() {
            let y1 = if n >= 1 { y[n - 1] } else { 0.0 };
            let y2 = if n >= 2 { y[n - 2] } else { 0.0 };
            y[n] = x[n] - a1 * y1 - a2 * y2;
        }
        let h = move |omega: f64| {
            let z1 = Complex64::from_polar(1.0, -omega);
            1.0 / (1.0 + a1 * z1 + a2 * z1 * z1)
        };
        (y, h)
    }

    #[test]
    fn h1_of_resonator_matches_exact_response() {
        let fs = 1000.0;
        let n = 1 << 16;
        let x = white_noise(n, 1.0, 21);
        // Resonance at 100 Hz, pole radius 0.95 (3 dB half-width ≈ 8 Hz).
        let (mut y, h) = resonator(&x, 0.95, 2.0 * PI * 100.0 / fs);
        // Output measurement noise, 1 % of the output RMS.
        let yrms = (y.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        let noise = white_noise(n, 0.01 * yrms, 22);
        y.iter_mut().zip(&noise).for_each(|(a, b)| *a += b);
        let frf = frf_h1(&x, &y, fs, &WelchConfig::hann(1024)).unwrap();
        let mut checked = 0;
        let mut worst_mag = 0.0f64;
        let mut worst_phase = 0.0f64;
        for k in 1..frf.freqs_hz.len() - 1 {
            if frf.coherence[k] > 0.99 {
                let exact = h(2.0 * PI * frf.freqs_hz[k] / fs);
                let ratio = frf.h1[k] / exact;
                worst_mag = worst_mag.max((ratio.norm() - 1.0).abs());
                worst_phase = worst_phase.max(ratio.arg().abs());
                checked += 1;
            }
        }
        // With 1 % output noise the coherence exceeds 0.99 where |H| is not
        // small, here from DC to beyond 250 Hz, including the resonance.
        // There the Hann main lobe (Δf = 0.98 Hz vs the 8 Hz half-width)
        // biases |H1| by < 1 % and the random error is ~0.5 % (K = 127).
        let resonance_band_coherent = (1..frf.freqs_hz.len())
            .filter(|&k| frf.freqs_hz[k] <= 250.0)
            .all(|k| frf.coherence[k] > 0.99);
        assert!(
            resonance_band_coherent && checked >= 256,
            "{checked} coherent bins"
        );
        assert!(worst_mag < 0.03, "worst |H1/H|−1 = {worst_mag}");
        assert!(worst_phase < 0.03, "worst phase error = {worst_phase}");
        // Peak at the resonance.
        let kmax = (0..frf.h1.len())
            .max_by(|&a, &b| frf.h1[a].norm().total_cmp(&frf.h1[b].norm()))
            .unwrap();
        assert!((frf.freqs_hz[kmax] - 100.0).abs() < 1.5);
    }

    #[test]
    fn coherence_of_independent_noises_is_small() {
        let x = white_noise(1 << 15, 1.0, 1);
        let y = white_noise(1 << 15, 1.0, 2);
        let frf = frf_h1(&x, &y, 100.0, &WelchConfig::hann(256)).unwrap();
        let mean = frf.coherence.iter().sum::<f64>() / frf.coherence.len() as f64;
        // E[γ²] ≈ 1/K_eff for independent signals (K = 255 segments).
        assert!(mean < 0.02, "{mean}");
        let cp = cross_psd(&x, &x, 100.0, &WelchConfig::hann(256)).unwrap();
        let p = welch_psd(&x, 100.0, &WelchConfig::hann(256)).unwrap();
        for (c, g) in cp.density.iter().zip(&p.density) {
            assert!((c.re - g).abs() < 1e-12 * g.max(1e-12) && c.im.abs() < 1e-12 * g.max(1e-12));
        }
    }

    #[test]
    fn line_and_background_finds_a_line_in_noise() {
        let (fs, n) = (1000.0, 4096);
        let x: Vec<f64> = white_noise(n, 0.1, 3)
            .iter()
            .enumerate()
            .map(|(i, v)| v + 2.0 * (2.0 * PI * 125.0 * i as f64 / fs).sin())
            .collect();
        let a = amplitude_spectrum(&x, fs, &WelchConfig::hann(n)).unwrap();
        let df = fs / n as f64;
        let (pk, bg) = line_and_background(&a.amplitude, df, 125.0, 50.0).unwrap();
        assert!((pk - 2.0).abs() < 0.1, "{pk}");
        assert!(bg < 0.05 * pk, "{bg}");
        let (pk2, bg2) = line_and_background(&a.amplitude, df, 300.0, 50.0).unwrap();
        assert!(pk2 < 5.0 * bg2, "no line at 300 Hz: {pk2} vs {bg2}");
        assert!(line_and_background(&a.amplitude, df, 499.0, 50.0).is_none());
        assert!(line_and_background(&a.amplitude, df, 0.1, 50.0).is_none());
    }

    #[test]
    fn amplitude_spectrum_reads_sine_amplitude() {
        let fs = 1024.0;
        // Bin-centred sine (f = 64 · fs/1024) with Hann, off-bin with flat-top.
        let x = sine(8192, fs, 64.0, 2.5, 0.3);
        let a = amplitude_spectrum(&x, fs, &WelchConfig::hann(1024)).unwrap();
        assert!((a.amplitude[64] - 2.5).abs() < 1e-9, "{}", a.amplitude[64]);
        let x = sine(8192, fs, 64.4, 2.5, 0.3);
        let cfg = WelchConfig::hann(1024).with_window(WindowKind::FlatTop);
        let a = amplitude_spectrum(&x, fs, &cfg).unwrap();
        let peak = a.amplitude.iter().cloned().fold(0.0, f64::max);
        // Flat-top scalloping loss is below 0.01 dB (~0.1 %).
        assert!((peak / 2.5 - 1.0).abs() < 2e-3, "{peak}");
    }

    #[test]
    fn bad_input_is_reported() {
        let x = vec![0.0; 100];
        assert!(matches!(
            welch_psd(&x, 10.0, &WelchConfig::hann(128)),
            Err(SignalError::TooShort { .. })
        ));
        assert!(welch_psd(&x, 0.0, &WelchConfig::hann(32)).is_err());
        assert!(welch_psd(&x, f64::NAN, &WelchConfig::hann(32)).is_err());
        assert!(welch_psd(&x, 10.0, &WelchConfig::hann(32).with_overlap(32)).is_err());
        assert!(welch_psd(&x, 10.0, &WelchConfig::hann(1)).is_err());
        let mut bad = x.clone();
        bad[5] = f64::NAN;
        assert_eq!(
            welch_psd(&bad, 10.0, &WelchConfig::hann(32)),
            Err(SignalError::NonFinite {
                name: "x",
                index: 5
            })
        );
        assert!(matches!(
            frf_h1(&x, &x[..50], 10.0, &WelchConfig::hann(32)),
            Err(SignalError::LengthMismatch { .. })
        ));
    }
}

//! Signal toolkit: windows, spectra, time–frequency maps, metrics, ride-comfort
//! weighting, decimation and fractional-octave bands.
//!
//! All routines work on uniformly sampled `f64` records in SI units; a
//! sampling rate `fs` is in Hz (samples per second) and a frequency axis is in
//! Hz unless a function says otherwise (band averaging also accepts spatial
//! frequency in cycles/m).
//!
//! Conventions shared by the submodules:
//! - **DFT**: `X_k = Σ_{n=0}^{N-1} x_n e^{-2πi kn/N}` (no normalisation), bin
//!   `k` at `f_k = k fs / N`. The fast paths use `realfft`/`rustfft`; a naive
//!   O(N²) DFT ([`naive_dft`]) is kept as the test reference.
//! - **One-sided spectra**: bins `0..=N/2`; power at `0 < f < fs/2` is doubled,
//!   DC and (for even `N`) the Nyquist bin are not.
//! - **Densities** are in units²/Hz and integrate (Σ G·Δf) to the mean-square
//!   value of the (detrended) signal; see [`psd`].
//! - Bad input (empty record, segment longer than the record, `fs ≤ 0`,
//!   non-finite samples, …) is reported as [`SignalError`]; nothing panics.
//!
//! Module map: [`window`] (tapers, coherent gain, ENBW), [`psd`] (Welch auto-
//! and cross-spectra, H1 FRF, coherence, amplitude spectrum), [`stft`]
//! (spectrogram, order lines), [`metrics`] (RMS, peak, crest, band RMS),
//! [`iso2631`] (ISO 2631-1 weightings W_k, W_d, W_f, W_c, W_e, W_j, weighted
//! RMS, VDV, MTVV), [`decimate`] (streaming and batch anti-alias decimation),
//! [`bands`] (octave and 1/3-octave bands, band averaging).

pub mod bands;
pub mod decimate;
pub mod iso2631;
pub mod metrics;
pub mod psd;
pub mod stft;
pub mod window;

use num_complex::Complex64;

/// Errors of the signal toolkit. Each message names the offending parameter
/// and what to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// A scalar parameter is out of its valid range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter { name: &'static str, reason: String },
    /// A record is shorter than the operation needs.
    #[error(
        "`{name}` has {len} samples but at least {needed} are needed; supply a longer record or shorten the segment"
    )]
    TooShort {
        name: &'static str,
        len: usize,
        needed: usize,
    },
    /// Two records that must be sample-aligned have different lengths.
    #[error("`{a}` has {a_len} samples but `{b}` has {b_len}; both must have the same length")]
    LengthMismatch {
        a: &'static str,
        a_len: usize,
        b: &'static str,
        b_len: usize,
    },
    /// A record contains NaN or ±∞.
    #[error("`{name}` contains a non-finite value at index {index}; remove or replace it")]
    NonFinite { name: &'static str, index: usize },
}

/// Shorthand for results of this module.
pub type Result<T> = std::result::Result<T, SignalError>;

/// Checks that `fs` is finite and positive.
pub(crate) fn check_fs(fs: f64) -> Result<()> {
    if fs.is_finite() && fs > 0.0 {
        Ok(())
    } else {
        Err(SignalError::InvalidParameter {
            name: "fs",
            reason: format!("sampling rate must be finite and > 0 Hz, got {fs}"),
        })
    }
}

/// Checks that every sample of `x` is finite.
pub(crate) fn check_finite(name: &'static str, x: &[f64]) -> Result<()> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SignalError::NonFinite { name, index }),
        None => Ok(()),
    }
}

/// Checks that `x` has at least `needed` samples.
pub(crate) fn check_len(name: &'static str, x: &[f64], needed: usize) -> Result<()> {
    if x.len() < needed {
        Err(SignalError::TooShort {
            name,
            len: x.len(),
            needed,
        })
    } else {
        Ok(())
    }
}

/// Checks that `a` and `b` have the same number of samples.
pub(crate) fn check_same_len(
    a: &'static str,
    a_len: usize,
    b: &'static str,
    b_len: usize,
) -> Result<()> {
    if a_len != b_len {
        Err(SignalError::LengthMismatch { a, a_len, b, b_len })
    } else {
        Ok(())
    }
}

/// Checks that a scalar is finite.
pub(crate) fn check_finite_scalar(name: &'static str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(SignalError::InvalidParameter {
            name,
            reason: format!("must be finite, got {v}"),
        })
    }
}

/// Naive O(N²) DFT `X_k = Σ x_n e^{-2πi kn/N}` for `k = 0..=N/2` (the
/// one-sided half). Reference for testing the FFT-based routines.
pub fn naive_dft(x: &[f64]) -> Vec<Complex64> {
    let n = x.len();
    (0..=n / 2)
        .map(|k| {
            let mut acc = Complex64::new(0.0, 0.0);
            for (j, &v) in x.iter().enumerate() {
                // Reduce k·j mod N exactly in integers before the float phase.
                let m = (k * j) % n;
                let ph = -2.0 * std::f64::consts::PI * (m as f64) / (n as f64);
                acc += Complex64::new(v * ph.cos(), v * ph.sin());
            }
            acc
        })
        .collect()
}

#[cfg(test)]
pub(crate) mod test_util {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    /// Gaussian white noise of standard deviation `sigma`, seeded.
    pub fn white_noise(n: usize, sigma: f64, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let z: f64 = StandardNormal.sample(&mut rng);
                sigma * z
            })
            .collect()
    }

    /// Welch PSD (Hann, `nperseg`) of [`white_noise`] sampled at `fs`.
    pub fn white_noise_psd(
        n: usize,
        sigma: f64,
        seed: u64,
        fs: f64,
        nperseg: usize,
    ) -> super::psd::Psd {
        let x = white_noise(n, sigma, seed);
        super::psd::welch_psd(&x, fs, &super::psd::WelchConfig::hann(nperseg)).unwrap()
    }

    /// `a sin(2π f t + phase)` sampled at `fs`.
    pub fn sine(n: usize, fs: f64, f: f64, a: f64, phase: f64) -> Vec<f64> {
        (0..n)
            .map(|i| a * (2.0 * std::f64::consts::PI * f * i as f64 / fs + phase).sin())
            .collect()
    }
}

#[cfg(test)]
mod timing {
    //! Timing helper for the performance notes; run with
    //! `cargo test --release --lib signal::timing -- --ignored --nocapture`.
    use super::psd::{WelchConfig, welch_psd};
    use super::stft::{StftScaling, stft};
    use super::test_util::white_noise;
    use std::time::Instant;

    #[test]
    #[ignore]
    fn print_timings() {
        let x = white_noise(1_000_000, 1.0, 1);
        let cfg = WelchConfig::hann(4096);
        let t = Instant::now();
        let p = welch_psd(&x, 50_000.0, &cfg).unwrap();
        let dt_welch = t.elapsed();
        let y = white_noise(600_000, 1.0, 2);
        let cfg = WelchConfig::hann(4096).with_overlap(3072);
        let t = Instant::now();
        let s = stft(&y, 50_000.0, 0.0, &cfg, StftScaling::Psd).unwrap();
        let dt_stft = t.elapsed();
        let t = Instant::now();
        let mut d = super::decimate::Decimator::new(50).unwrap();
        let mut out = Vec::new();
        d.push_slice(&y, &mut out);
        let dt_dec = t.elapsed();
        let t = Instant::now();
        let mut w =
            super::iso2631::WeightingFilter::new(super::iso2631::Weighting::Wk, 50_000.0).unwrap();
        let wy = w.filter(&y);
        let dt_w = t.elapsed();
        println!(
            "welch 1e6 samples, nperseg 4096, 50 % overlap ({} segments): {:.2} ms",
            p.n_segments,
            dt_welch.as_secs_f64() * 1e3
        );
        println!(
            "stft 12 s at 50 kHz, nperseg 4096, 75 % overlap ({} x {} cells): {:.2} ms",
            s.n_times(),
            s.n_freqs(),
            dt_stft.as_secs_f64() * 1e3
        );
        println!(
            "decimator 50 kHz -> 1 kHz ({} taps), 600k inputs: {:.2} ms",
            d.taps().len(),
            dt_dec.as_secs_f64() * 1e3
        );
        println!(
            "W_k IIR filter, 600k samples: {:.2} ms ({})",
            dt_w.as_secs_f64() * 1e3,
            wy.len()
        );
    }
}

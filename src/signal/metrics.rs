//! Scalar signal metrics.
//!
//! For a record `x_0 … x_{N−1}`:
//! - mean `x̄ = (1/N) Σ x_n`;
//! - RMS `√((1/N) Σ x_n²)` (about zero, the mean is *not* removed);
//! - standard deviation `√((1/N) Σ (x_n − x̄)²)` (population form, divisor `N`,
//!   so that `RMS² = x̄² + σ²`);
//! - peak `max |x_n|`; peak-to-peak `max x − min x`;
//! - crest factor `peak / RMS` (dimensionless; √2 for a sine).
//!
//! Band RMS from a one-sided PSD `G(f)` on bins `f_k = k Δf`:
//! `√(∫_{f_lo}^{f_hi} G df)`, where bin `k` carries the power `G_k Δf` spread
//! over `[f_k − Δf/2, f_k + Δf/2]` clipped to `[0, fs/2]`, and a bin partly
//! inside the band contributes in proportion to its overlap. With `f_lo = 0`,
//! `f_hi = fs/2` this is `√(Σ G Δf)`, the RMS the spectrum represents.

use super::psd::Psd;
use super::{Result, SignalError, check_finite, check_len, check_same_len};

/// Summary statistics of a record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Arithmetic mean [units].
    pub mean: f64,
    /// Root mean square [units].
    pub rms: f64,
    /// Population standard deviation [units].
    pub std_dev: f64,
    /// `max |x|` [units].
    pub peak: f64,
    /// `max x − min x` [units].
    pub peak_to_peak: f64,
    /// `peak / rms` (NaN when the RMS is 0).
    pub crest_factor: f64,
}

fn check(x: &[f64]) -> Result<()> {
    check_len("x", x, 1)?;
    check_finite("x", x)
}

/// Arithmetic mean.
pub fn mean(x: &[f64]) -> Result<f64> {
    check(x)?;
    Ok(x.iter().sum::<f64>() / x.len() as f64)
}

/// Root mean square (about zero).
pub fn rms(x: &[f64]) -> Result<f64> {
    check(x)?;
    Ok((x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt())
}

/// Population standard deviation (divisor `N`).
pub fn std_dev(x: &[f64]) -> Result<f64> {
    let m = mean(x)?;
    Ok((x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt())
}

/// Peak magnitude `max |x|`.
pub fn peak(x: &[f64]) -> Result<f64> {
    check(x)?;
    Ok(x.iter().fold(0.0f64, |a, v| a.max(v.abs())))
}

/// Peak-to-peak `max x − min x`.
pub fn peak_to_peak(x: &[f64]) -> Result<f64> {
    check(x)?;
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    Ok(hi - lo)
}

/// Crest factor `peak / RMS`; error when the RMS is zero.
pub fn crest_factor(x: &[f64]) -> Result<f64> {
    let r = rms(x)?;
    if r == 0.0 {
        return Err(SignalError::InvalidParameter {
            name: "x",
            reason: "crest factor undefined for an all-zero record".into(),
        });
    }
    Ok(peak(x)? / r)
}

/// All summary statistics in one pass-friendly call.
pub fn summary(x: &[f64]) -> Result<Summary> {
    let r = rms(x)?;
    let p = peak(x)?;
    Ok(Summary {
        mean: mean(x)?,
        rms: r,
        std_dev: std_dev(x)?,
        peak: p,
        peak_to_peak: peak_to_peak(x)?,
        crest_factor: if r > 0.0 { p / r } else { f64::NAN },
    })
}

/// `∫_{f_lo}^{f_hi} G df` of a one-sided density on uniformly spaced bins
/// [units²].
///
/// Bin `k` carries the power `G_k Δf`, spread uniformly over its interval
/// `[f_k − Δf/2, f_k + Δf/2]` clipped to `[0, f_upper]` (so the DC bin covers
/// `[0, Δf/2]` and, with `f_upper = fs/2`, the Nyquist bin of an even-length
/// segment covers `[f_N − Δf/2, f_N]`). Hence the integral over
/// `[0, f_upper]` is exactly `Σ G Δf`, and a band edge inside a bin takes the
/// overlapping share. `f_upper = None` leaves the last bin unclipped.
pub fn integrate_density(
    freqs_hz: &[f64],
    density: &[f64],
    f_lo: f64,
    f_hi: f64,
    f_upper: Option<f64>,
) -> Result<f64> {
    check_same_len("freqs_hz", freqs_hz.len(), "density", density.len())?;
    check_len("freqs_hz", freqs_hz, 2)?;
    check_finite("freqs_hz", freqs_hz)?;
    check_finite("density", density)?;
    if !(f_lo.is_finite() && f_hi.is_finite() && f_lo >= 0.0 && f_hi > f_lo) {
        return Err(SignalError::InvalidParameter {
            name: "f_lo/f_hi",
            reason: format!("need finite 0 ≤ f_lo < f_hi, got [{f_lo}, {f_hi}]"),
        });
    }
    let df = freqs_hz[1] - freqs_hz[0];
    if df.is_nan() || df <= 0.0 || freqs_hz[0] < 0.0 {
        return Err(SignalError::InvalidParameter {
            name: "freqs_hz",
            reason: "frequencies must be ≥ 0 and increasing".into(),
        });
    }
    let upper = f_upper.unwrap_or(f64::INFINITY);
    let mut p = 0.0;
    for (&f, &g) in freqs_hz.iter().zip(density) {
        let a = (f - df / 2.0).max(0.0);
        let b = (f + df / 2.0).min(upper);
        if b <= a {
            continue;
        }
        let ov = (b.min(f_hi) - a.max(f_lo)).max(0.0);
        p += g * df * ov / (b - a);
    }
    Ok(p)
}

/// Band power `∫_{f_lo}^{f_hi} G df` of a Welch PSD [units²]
/// (bins clipped at `fs/2`, see [`integrate_density`]).
pub fn band_power(psd: &Psd, f_lo: f64, f_hi: f64) -> Result<f64> {
    integrate_density(&psd.freqs_hz, &psd.density, f_lo, f_hi, Some(psd.fs / 2.0))
}

/// Band RMS `√(∫_{f_lo}^{f_hi} G df)` of a Welch PSD [units]. Over
/// `[0, fs/2]` it equals `√(Psd::total_power)`.
pub fn band_rms(psd: &Psd, f_lo: f64, f_hi: f64) -> Result<f64> {
    Ok(band_power(psd, f_lo, f_hi)?.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::psd::{WelchConfig, welch_psd};
    use crate::signal::test_util::sine;

    #[test]
    fn closed_form_statistics_of_sine_plus_offset() {
        // x = 1.5 + 2 sin(2π·5 t) over whole periods.
        let x: Vec<f64> = sine(1000, 1000.0, 5.0, 2.0, 0.0)
            .iter()
            .map(|v| v + 1.5)
            .collect();
        let s = summary(&x).unwrap();
        assert!((s.mean - 1.5).abs() < 1e-12);
        assert!((s.std_dev - 2.0 / 2f64.sqrt()).abs() < 1e-12);
        assert!((s.rms - (1.5f64 * 1.5 + 2.0).sqrt()).abs() < 1e-12);
        assert!((s.peak - 3.5).abs() < 1e-12);
        assert!((s.peak_to_peak - 4.0).abs() < 1e-12);
        let pure = sine(1000, 1000.0, 5.0, 2.0, 0.0);
        assert!((crest_factor(&pure).unwrap() - 2f64.sqrt()).abs() < 1e-12);
        assert!((peak(&[-3.0, 1.0]).unwrap() - 3.0).abs() < 1e-15);
    }

    #[test]
    fn band_rms_separates_two_tones() {
        let fs = 1000.0;
        let a: Vec<f64> = sine(50_000, fs, 20.0, 1.0, 0.0)
            .iter()
            .zip(sine(50_000, fs, 150.0, 0.5, 1.0))
            .map(|(u, v)| u + v)
            .collect();
        let p = welch_psd(&a, fs, &WelchConfig::hann(1000)).unwrap();
        let r1 = band_rms(&p, 10.0, 30.0).unwrap();
        let r2 = band_rms(&p, 100.0, 200.0).unwrap();
        let r_all = band_rms(&p, 0.0, 500.0).unwrap();
        assert!((r1 / (1.0 / 2f64.sqrt()) - 1.0).abs() < 1e-3, "{r1}");
        assert!((r2 / (0.5 / 2f64.sqrt()) - 1.0).abs() < 1e-3, "{r2}");
        assert!(
            (r_all / (1.25f64 / 2.0).sqrt() - 1.0).abs() < 1e-3,
            "{r_all}"
        );
    }

    #[test]
    fn band_power_partial_bins_integrate_flat_density() {
        // White-noise-like one-sided density 2 units²/Hz on 0..=100 Hz,
        // Δf = 1 Hz: the DC and Nyquist bins of a Welch estimate hold half.
        let f: Vec<f64> = (0..=100).map(|k| k as f64).collect();
        let mut g = vec![2.0; 101];
        g[0] = 1.0;
        g[100] = 1.0;
        let ip = |lo, hi| integrate_density(&f, &g, lo, hi, Some(100.0)).unwrap();
        assert!((ip(10.25, 20.75) - 2.0 * 10.5).abs() < 1e-12);
        assert!((ip(0.0, 100.0) - 200.0).abs() < 1e-12);
        assert!((ip(0.0, 0.25) - 0.5).abs() < 1e-12);
        assert!((ip(99.75, 1e6) - 0.5).abs() < 1e-12);
        let sum: f64 = g.iter().sum();
        assert!((ip(0.0, 1e6) - sum).abs() < 1e-12);
    }

    #[test]
    fn bad_input_is_reported() {
        assert!(rms(&[]).is_err());
        assert!(mean(&[1.0, f64::INFINITY]).is_err());
        assert!(crest_factor(&[0.0, 0.0]).is_err());
        let f = [0.0, 1.0, 2.0];
        assert!(integrate_density(&f, &[1.0, 1.0], 0.0, 1.0, None).is_err());
        assert!(integrate_density(&f, &[1.0; 3], 2.0, 1.0, None).is_err());
        assert!(integrate_density(&f, &[1.0; 3], -1.0, 1.0, None).is_err());
        assert!(integrate_density(&[1.0, 0.0], &[1.0; 2], 0.0, 1.0, None).is_err());
    }
}

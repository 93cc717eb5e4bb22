//! Test-only spectral estimation: Welch's averaged periodogram (Hann window,
//! 50 % overlap, per-segment mean removed, one-sided density) and ISO 8608
//! octave bands. Self-contained so the road tests do not depend on the
//! signal toolkit.

use realfft::RealFftPlanner;

/// One-sided PSD estimate of `x` sampled at `fs` samples per unit
/// (per metre for a distance record), segments of `nseg` samples.
/// Returns (frequencies, psd) for bins 1..nseg/2 (DC dropped).
/// Scaling: `P_k = 2 |X_k|² / (fs Σ w²)`, so `Σ P_k Δf ≈ variance`.
pub(crate) fn welch_psd(x: &[f64], fs: f64, nseg: usize) -> (Vec<f64>, Vec<f64>) {
    assert!(x.len() >= nseg, "record shorter than one segment");
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(nseg);
    let win: Vec<f64> = (0..nseg)
        .map(|i| {
            let s = (std::f64::consts::PI * i as f64 / nseg as f64).sin();
            s * s
        })
        .collect();
    let wss: f64 = win.iter().map(|w| w * w).sum();
    let mut acc = vec![0.0; nseg / 2 + 1];
    let mut buf = fft.make_input_vec();
    let mut spec = fft.make_output_vec();
    let step = nseg / 2;
    let mut count = 0usize;
    let mut start = 0;
    while start + nseg <= x.len() {
        let seg = &x[start..start + nseg];
        let mean = seg.iter().sum::<f64>() / nseg as f64;
        for i in 0..nseg {
            buf[i] = (seg[i] - mean) * win[i];
        }
        fft.process(&mut buf, &mut spec).expect("fft sizes match");
        for (a, c) in acc.iter_mut().zip(spec.iter()) {
            *a += c.norm_sqr();
        }
        count += 1;
        start += step;
    }
    let df = fs / nseg as f64;
    let scale = 2.0 / (fs * wss * count as f64);
    let n = nseg / 2;
    let freqs = (1..n).map(|k| k as f64 * df).collect();
    let psd = (1..n).map(|k| acc[k] * scale).collect();
    (freqs, psd)
}

/// Octave bands with centres 2^(k+½) cycles/m, k = −7..=1 (0.0110 … 2.83),
/// as (lower edge, upper edge, centre).
pub(crate) fn octave_bands() -> Vec<(f64, f64, f64)> {
    (-7..=1)
        .map(|k| (2f64.powi(k), 2f64.powi(k + 1), 2f64.powf(k as f64 + 0.5)))
        .collect()
}

/// Band-averaged ratio measured/theory in dB (both averaged over the same
/// bins), one entry per band: (centre, dB, number of bins).
pub(crate) fn band_errors_db(
    freqs: &[f64],
    psd: &[f64],
    theory: impl Fn(f64) -> f64,
) -> Vec<(f64, f64, usize)> {
    octave_bands()
        .into_iter()
        .map(|(lo, hi, c)| {
            let (mut m, mut t, mut n) = (0.0, 0.0, 0usize);
            for (f, p) in freqs.iter().zip(psd) {
                if *f >= lo && *f < hi {
                    m += p;
                    t += theory(*f);
                    n += 1;
                }
            }
            assert!(n > 0, "no bins in band {lo}..{hi}");
            (c, 10.0 * (m / t).log10(), n)
        })
        .collect()
}

pub(crate) fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

pub(crate) fn correlation(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    sxy / (sxx * syy).sqrt()
}

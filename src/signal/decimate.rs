//! Anti-alias decimation by an integer factor `M`, streaming and batch.
//!
//! **Filter**: linear-phase FIR low-pass, a Kaiser-windowed sinc (Kaiser 1974,
//! "Nonrecursive digital filter design using the I0-sinh window function";
//! design formulas in Oppenheim & Schafer, *Discrete-Time Signal Processing*,
//! 3rd ed., eqs. 7.62–7.63):
//!
//! `h[n] = (1/M) sinc((n − D)/M) · w_K[n]`, `n = 0..N−1`, `D = (N−1)/2`,
//! normalised to `Σ h = 1` (unit DC gain), with the Kaiser window
//! `w_K[n] = I0(β √(1 − ((n − D)/D)²)) / I0(β)`.
//!
//! **Specification** (output rate `fs/M`, output Nyquist `f_N = fs/(2M)`):
//! passband `0 … p·f_N` (`p` = `passband_fraction`, default 0.8) and stopband
//! from `(2 − p) f_N` (= `fs/M − p f_N`, the lowest input frequency that folds
//! into `0 … p f_N`) up to `fs/2`, with stopband gain ≤ −`A` dB (`A` =
//! `stopband_attenuation_db`, default 80). The cutoff of the sinc is the
//! middle of the transition band, `f_N`. Kaiser's estimates
//! `β = 0.1102 (A − 8.7)` and `N − 1 = (A − 7.95)/(2.285 Δω)`,
//! `Δω = 2π (1 − p)/M`, give the first length (rounded up to odd so that `D`
//! is a whole number of input samples); the design is then checked on a
//! dense frequency grid (zero-padded FFT of the taps) and lengthened until
//! both the stopband and the passband tolerance (`10^(−A/20)`, i.e. well under
//! 0.1 dB) hold.
//!
//! **Streaming evaluation**: inputs go into a ring buffer of the last `N`
//! samples; only every `M`-th output of the convolution is computed (on the
//! `M`-th, `2M`-th, … push), so the cost is `N` multiply–adds per output
//! (`N/M` per input) — the operation count of a polyphase decomposition.
//! The output returned by the push of input sample `i` (time `t_i`) estimates
//! the band-limited input at `t_i − D·dt`; [`Decimator::group_delay_s`] gives
//! `D·dt`. The initial state is all zeros, so the first `N` inputs carry a
//! start-up transient, unless [`Decimator::prime`] first fills the history
//! with a starting value.
//!
//! **Batch** ([`decimate`]): zero-phase (the delay is removed), output `k` is
//! at input index `kM`, and the record is extended by holding its first and
//! last values (DC is preserved up to the edges).
//!
//! Factor 1 is an exact pass-through with zero delay.

use super::{Result, SignalError, check_finite};
use realfft::RealFftPlanner;
use std::f64::consts::PI;

/// Default passband edge as a fraction of the output Nyquist frequency.
pub const DEFAULT_PASSBAND_FRACTION: f64 = 0.8;
/// Default minimum stopband attenuation [dB].
pub const DEFAULT_STOPBAND_ATTENUATION_DB: f64 = 80.0;

/// Largest accepted factor (the default design then has ~2·10⁵ taps);
/// larger ratios should be split into stages.
pub const MAX_FACTOR: usize = 10_000;

/// Modified Bessel function of the first kind, order 0 (power series).
fn bessel_i0(x: f64) -> f64 {
    let q = x * x / 4.0;
    let mut term = 1.0;
    let mut sum = 1.0;
    let mut k = 1.0;
    while term > 1e-17 * sum {
        term *= q / (k * k);
        sum += term;
        k += 1.0;
    }
    sum
}

fn sinc(x: f64) -> f64 {
    if x == 0.0 {
        1.0
    } else {
        (PI * x).sin() / (PI * x)
    }
}

/// Kaiser-windowed sinc with cutoff `fs/(2M)`, `n_taps` odd, unit DC gain.
fn design_taps(factor: usize, n_taps: usize, beta: f64) -> Vec<f64> {
    let d = (n_taps - 1) as f64 / 2.0;
    let i0b = bessel_i0(beta);
    let m = factor as f64;
    let mut h: Vec<f64> = (0..n_taps)
        .map(|n| {
            let u = (n as f64 - d) / d;
            let w = bessel_i0(beta * (1.0 - u * u).max(0.0).sqrt()) / i0b;
            sinc((n as f64 - d) / m) / m * w
        })
        .collect();
    let s: f64 = h.iter().sum();
    h.iter_mut().for_each(|v| *v /= s);
    h
}

/// Worst passband deviation `max | |H| − 1 |` and worst stopband gain
/// `max |H|` on a zero-padded FFT grid (≥ 16 points per 1/N).
pub(crate) fn check_response(h: &[f64], factor: usize, passband_fraction: f64) -> (f64, f64) {
    let len = (16 * h.len()).next_power_of_two().max(1024);
    let mut planner = RealFftPlanner::<f64>::new();
    let r2c = planner.plan_fft_forward(len);
    let mut buf = vec![0.0; len];
    buf[..h.len()].copy_from_slice(h);
    let mut out = r2c.make_output_vec();
    if r2c.process(&mut buf, &mut out).is_err() {
        return (f64::INFINITY, f64::INFINITY);
    }
    let f_n = 0.5 / factor as f64; // output Nyquist in cycles/input sample
    let f_pass = passband_fraction * f_n;
    let f_stop = (2.0 - passband_fraction) * f_n;
    let (mut dev, mut stop) = (0.0f64, 0.0f64);
    for (k, c) in out.iter().enumerate() {
        let f = k as f64 / len as f64;
        let mag = c.norm();
        if f <= f_pass {
            dev = dev.max((mag - 1.0).abs());
        } else if f >= f_stop {
            stop = stop.max(mag);
        }
    }
    (dev, stop)
}

/// Streaming anti-alias decimator (see module doc).
#[derive(Clone, Debug)]
pub struct Decimator {
    factor: usize,
    taps: Vec<f64>,
    /// Ring buffer, each sample stored twice (at `p` and `p + N`) so the last
    /// `N` samples are always contiguous.
    buf: Vec<f64>,
    pos: usize,
    phase: usize,
}

impl Decimator {
    /// Decimator by `factor` with the default design (passband 0.8 × output
    /// Nyquist, ≥ 80 dB alias rejection).
    pub fn new(factor: usize) -> Result<Self> {
        Self::with_design(
            factor,
            DEFAULT_PASSBAND_FRACTION,
            DEFAULT_STOPBAND_ATTENUATION_DB,
        )
    }

    /// Decimator with an explicit passband fraction `p ∈ (0, 1)` of the
    /// output Nyquist frequency and stopband attenuation `A ∈ [20, 200]` dB.
    pub fn with_design(
        factor: usize,
        passband_fraction: f64,
        stopband_attenuation_db: f64,
    ) -> Result<Self> {
        if factor == 0 || factor > MAX_FACTOR {
            return Err(SignalError::InvalidParameter {
                name: "factor",
                reason: format!(
                    "decimation factor must be in 1..={MAX_FACTOR}, got {factor}; decimate in stages for more"
                ),
            });
        }
        if !(passband_fraction > 0.0 && passband_fraction < 1.0) {
            return Err(SignalError::InvalidParameter {
                name: "passband_fraction",
                reason: format!(
                    "must be in (0, 1) of the output Nyquist frequency, got {passband_fraction}"
                ),
            });
        }
        if !(20.0..=200.0).contains(&stopband_attenuation_db) {
            return Err(SignalError::InvalidParameter {
                name: "stopband_attenuation_db",
                reason: format!("must be in [20, 200] dB, got {stopband_attenuation_db}"),
            });
        }
        if factor == 1 {
            return Ok(Self {
                factor,
                taps: vec![1.0],
                buf: vec![0.0; 2],
                pos: 0,
                phase: 0,
            });
        }
        let a = stopband_attenuation_db;
        let beta = if a > 50.0 {
            0.1102 * (a - 8.7)
        } else if a >= 21.0 {
            0.5842 * (a - 21.0).powf(0.4) + 0.07886 * (a - 21.0)
        } else {
            0.0
        };
        let dw = 2.0 * PI * (1.0 - passband_fraction) / factor as f64;
        let mut n_taps = ((a - 7.95) / (2.285 * dw)).ceil() as usize + 1;
        if n_taps % 2 == 0 {
            n_taps += 1;
        }
        let tol = 10f64.powf(-a / 20.0);
        let mut taps = design_taps(factor, n_taps, beta);
        // Lengthen (≈ 3 % per round) until the check on the dense grid passes.
        for _ in 0..40 {
            let (dev, stop) = check_response(&taps, factor, passband_fraction);
            if dev <= tol && stop <= tol {
                break;
            }
            n_taps += 2 * (n_taps / 64 + 1);
            taps = design_taps(factor, n_taps, beta);
        }
        let n = taps.len();
        Ok(Self {
            factor,
            taps,
            buf: vec![0.0; 2 * n],
            pos: 0,
            phase: 0,
        })
    }

    /// Decimation factor `M`.
    pub fn factor(&self) -> usize {
        self.factor
    }

    /// FIR taps (symmetric, unit DC gain); `[1.0]` for factor 1.
    pub fn taps(&self) -> &[f64] {
        &self.taps
    }

    /// Group delay `D = (N−1)/2` in input samples.
    pub fn group_delay_samples(&self) -> usize {
        (self.taps.len() - 1) / 2
    }

    /// Group delay `D · input_dt` [s].
    pub fn group_delay_s(&self, input_dt: f64) -> f64 {
        self.group_delay_samples() as f64 * input_dt
    }

    /// Clears the history (zeros) and the output phase.
    pub fn reset(&mut self) {
        self.buf.iter_mut().for_each(|v| *v = 0.0);
        self.pos = 0;
        self.phase = 0;
    }

    /// Fills the history with `x`, as if the input had been `x` forever (and
    /// restarts the output phase), so a record that starts from rest has no
    /// start-up transient.
    pub fn prime(&mut self, x: f64) {
        self.buf.iter_mut().for_each(|v| *v = x);
        self.phase = 0;
    }

    /// Like [`Self::prime`], and sets the output phase so that, counting the
    /// pushes after priming from 0 (push 0: the sample at t = 0), outputs
    /// come on the pushes `j ≡ D (mod M)`: each output then estimates the
    /// input at `(j − D) dt`, a multiple of `M dt` (the output grid from
    /// t = 0 on, once `j ≥ D`).
    pub fn prime_aligned(&mut self, x: f64) {
        self.buf.iter_mut().for_each(|v| *v = x);
        let m = self.factor;
        let d = self.group_delay_samples() % m;
        self.phase = (m - 1 - d) % m;
    }

    /// Sign ripple: the sum of the magnitudes of the negative taps. For an
    /// input within `[0, F]` every output is ≥ `−F · sign_ripple()` (and
    /// ≤ `F (1 + sign_ripple())`): the most a one-sided signal can overshoot
    /// through zero, reached only by inputs with content near the cut-off.
    /// 0 for factor 1.
    pub fn sign_ripple(&self) -> f64 {
        self.taps.iter().filter(|h| **h < 0.0).map(|h| -h).sum()
    }

    /// Step ripple: the largest overshoot of the step response beyond its
    /// final value, or its undershoot below zero before the step,
    /// `max(max_k s_k − 1, −min_k s_k)` with `s_k = Σ_{i≤k} h_i`. A signal
    /// stepping from `F` to 0 (a tyre lifting off) dips to `−F · step_ripple()`
    /// at most.
    pub fn step_ripple(&self) -> f64 {
        let mut s = 0.0;
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for h in &self.taps {
            s += h;
            lo = lo.min(s);
            hi = hi.max(s);
        }
        (hi - 1.0).max(-lo)
    }

    /// Feeds one input sample; returns an output on every `M`-th call.
    pub fn push(&mut self, x: f64) -> Option<f64> {
        if self.factor == 1 {
            return Some(x);
        }
        let n = self.taps.len();
        self.buf[self.pos] = x;
        self.buf[self.pos + n] = x;
        // Ring index without a division (this runs per channel per step).
        self.pos += 1;
        if self.pos == n {
            self.pos = 0;
        }
        self.phase += 1;
        if self.phase < self.factor {
            return None;
        }
        self.phase = 0;
        // Oldest → newest in buf[pos..pos+N]; h is symmetric, so the
        // convolution Σ h[j] x[i−j] is this (folded) dot product.
        Some(symmetric_dot(&self.buf[self.pos..self.pos + n], &self.taps))
    }

    /// Feeds a block and appends the outputs to `out`.
    pub fn push_slice(&mut self, x: &[f64], out: &mut Vec<f64>) {
        for &v in x {
            if let Some(y) = self.push(v) {
                out.push(y);
            }
        }
    }
}

/// `Σ_j h_j w_j` for taps symmetric about their centre (`h_j = h_{N−1−j}`,
/// N odd): the pairs are folded, `(w_j + w_{N−1−j}) h_j`, into four partial
/// sums (half the multiplications, and independent lanes the compiler can
/// vectorize). The streaming and the batch filter share it, so they round
/// alike.
fn symmetric_dot(w: &[f64], h: &[f64]) -> f64 {
    let n = h.len();
    debug_assert_eq!(w.len(), n);
    let half = n / 2;
    let (lo, hi) = (&w[..half], &w[n - half..]);
    let mut acc = [0.0f64; 4];
    let mut j = 0;
    while j + 4 <= half {
        for (l, a) in acc.iter_mut().enumerate() {
            *a += (lo[j + l] + hi[half - 1 - j - l]) * h[j + l];
        }
        j += 4;
    }
    while j < half {
        acc[0] += (lo[j] + hi[half - 1 - j]) * h[j];
        j += 1;
    }
    let mid = if n % 2 == 1 { w[half] * h[half] } else { 0.0 };
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + mid
}

/// Zero-phase batch decimation of a recorded array by `factor` with the
/// default design; output `k` corresponds to input index `k·factor`
/// (`⌈len/factor⌉` outputs).
pub fn decimate(x: &[f64], factor: usize) -> Result<Vec<f64>> {
    check_finite("x", x)?;
    if x.is_empty() {
        return Err(SignalError::TooShort {
            name: "x",
            len: 0,
            needed: 1,
        });
    }
    let d = Decimator::new(factor)?;
    if factor == 1 {
        return Ok(x.to_vec());
    }
    let h = d.taps();
    let half = d.group_delay_samples() as isize;
    let n = x.len() as isize;
    let (first, last) = (x[0], x[x.len() - 1]);
    let n_out = x.len().div_ceil(factor);
    let mut y = Vec::with_capacity(n_out);
    for k in 0..n_out {
        let c = (k * factor) as isize;
        let lo = c - half;
        let hi = c + half;
        let acc = if lo >= 0 && hi < n {
            symmetric_dot(&x[lo as usize..=hi as usize], h)
        } else {
            let mut acc = 0.0;
            for (j, &hj) in h.iter().enumerate() {
                let idx = lo + j as isize;
                let v = if idx < 0 {
                    first
                } else if idx >= n {
                    last
                } else {
                    x[idx as usize]
                };
                acc += hj * v;
            }
            acc
        };
        y.push(acc);
    }
    Ok(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The folded dot product equals the plain one (within rounding) for
    /// symmetric taps of every length parity of the folding loop.
    #[test]
    fn symmetric_dot_is_the_plain_dot_product() {
        for n in [1usize, 3, 5, 7, 9, 11, 17, 101] {
            let h: Vec<f64> = (0..n)
                .map(|j| {
                    let d = (j as f64 - (n - 1) as f64 / 2.0).abs();
                    1.0 / (1.0 + d * d)
                })
                .collect();
            let w: Vec<f64> = (0..n).map(|j| (j as f64 * 0.77).sin() + 0.1).collect();
            let plain: f64 = w.iter().zip(&h).map(|(a, b)| a * b).sum();
            let got = symmetric_dot(&w, &h);
            assert!(
                (got - plain).abs() <= 1e-14 * plain.abs().max(1.0),
                "n = {n}: {got} vs {plain}"
            );
        }
    }

    #[test]
    fn primed_decimator_has_no_start_up_transient() {
        let mut d = Decimator::new(2).unwrap();
        d.prime(3280.0);
        let mut n = 0;
        for _ in 0..500 {
            if let Some(y) = d.push(3280.0) {
                assert!((y - 3280.0).abs() < 1e-9, "{y}");
                n += 1;
            }
        }
        assert_eq!(n, 250);
        // Without priming the first outputs ramp up from zero.
        let mut d = Decimator::new(2).unwrap();
        let y0 = (0..2).filter_map(|_| d.push(3280.0)).next().unwrap();
        assert!(y0.abs() < 0.5 * 3280.0, "{y0}");
    }
    use crate::signal::test_util::{sine, white_noise};
    use num_complex::Complex64;

    /// Naive DTFT of the taps at `f` cycles/sample.
    fn dtft(h: &[f64], f: f64) -> f64 {
        let mut acc = Complex64::new(0.0, 0.0);
        for (n, &v) in h.iter().enumerate() {
            acc += Complex64::from_polar(v, -2.0 * PI * f * n as f64);
        }
        acc.norm()
    }

    #[test]
    fn design_meets_passband_and_alias_rejection() {
        for m in [2usize, 5, 20] {
            let d = Decimator::new(m).unwrap();
            let h = d.taps();
            assert_eq!(h.len() % 2, 1);
            for i in 0..h.len() {
                assert!((h[i] - h[h.len() - 1 - i]).abs() < 1e-15);
            }
            let f_n = 0.5 / m as f64;
            // Dense grid, independent of the FFT check used in the design.
            let n_grid = 3000;
            let mut worst_pass = 0.0f64;
            for i in 0..=n_grid / 4 {
                let f = 0.8 * f_n * i as f64 / (n_grid / 4) as f64;
                worst_pass = worst_pass.max((20.0 * dtft(h, f).log10()).abs());
            }
            let mut worst_stop = f64::NEG_INFINITY;
            for i in 0..=n_grid {
                let f = 1.2 * f_n + (0.5 - 1.2 * f_n) * i as f64 / n_grid as f64;
                worst_stop = worst_stop.max(20.0 * dtft(h, f).log10());
            }
            assert!(
                worst_pass < 0.1,
                "M = {m}: passband deviation {worst_pass} dB"
            );
            assert!(worst_stop <= -80.0, "M = {m}: stopband {worst_stop} dB");
        }
    }

    #[test]
    fn tone_above_output_nyquist_is_rejected() {
        // 20 kHz → 1 kHz; 3 kHz folds onto 0 Hz, 1.38 kHz onto 380 Hz.
        let fs = 20_000.0;
        for f in [3000.0, 1380.0, 620.0] {
            let x = sine(40_000, fs, f, 1.0, 0.3);
            let mut d = Decimator::new(20).unwrap();
            let mut y = Vec::new();
            d.push_slice(&x, &mut y);
            assert_eq!(y.len(), 2000);
            let settle = d.taps().len() / 20 + 1;
            let peak = y[settle..].iter().fold(0.0f64, |a, v| a.max(v.abs()));
            assert!(
                20.0 * peak.log10() <= -80.0,
                "{f} Hz leaks at {} dB",
                20.0 * peak.log10()
            );
        }
    }

    #[test]
    fn passband_tone_passes_with_correct_delay() {
        let fs = 20_000.0;
        let dt = 1.0 / fs;
        let mut d = Decimator::new(20).unwrap();
        let delay = d.group_delay_s(dt);
        assert!((delay - d.group_delay_samples() as f64 * dt).abs() < 1e-18);
        for f in [10.0, 150.0, 397.0] {
            d.reset();
            let a = 1.3;
            let mut worst = 0.0f64;
            let mut peak = 0.0f64;
            for i in 0..40_000 {
                let t = i as f64 * dt;
                if let Some(y) = d.push(a * (2.0 * PI * f * t).sin()) {
                    if i > d.taps().len() {
                        let want = a * (2.0 * PI * f * (t - delay)).sin();
                        worst = worst.max((y - want).abs());
                        peak = peak.max(y.abs());
                    }
                }
            }
            // Within 0.1 dB in amplitude and sample-exact in time: the error
            // of the delayed replica is bounded by the passband ripple.
            assert!(worst < a * 1e-3, "{f} Hz: max error {worst}");
            assert!((20.0 * (peak / a).log10()).abs() < 0.1);
        }
    }

    #[test]
    fn streaming_equals_full_convolution_subsampled() {
        let x = white_noise(3000, 1.0, 5);
        let m = 7;
        let mut d = Decimator::new(m).unwrap();
        let h = d.taps().to_vec();
        let mut y = Vec::new();
        d.push_slice(&x, &mut y);
        assert_eq!(y.len(), 3000 / m);
        for (k, &yk) in y.iter().enumerate() {
            let i = k * m + m - 1;
            let mut acc = 0.0;
            for (j, &hj) in h.iter().enumerate() {
                if i >= j {
                    acc += hj * x[i - j];
                }
            }
            assert!((yk - acc).abs() < 1e-12, "k = {k}");
        }
    }

    #[test]
    fn batch_decimate_is_zero_phase_and_keeps_dc() {
        let fs = 10_000.0;
        let m = 10;
        let f = 123.0;
        let x = sine(20_001, fs, f, 1.0, 0.2);
        let y = decimate(&x, m).unwrap();
        assert_eq!(y.len(), 2001);
        let guard = Decimator::new(m).unwrap().group_delay_samples() / m + 1;
        for (k, &yk) in y.iter().enumerate().take(y.len() - guard).skip(guard) {
            let want = (2.0 * PI * f * (k * m) as f64 / fs + 0.2).sin();
            assert!((yk - want).abs() < 1e-3, "k = {k}: {yk} vs {want}");
        }
        let c = vec![2.5; 1234];
        for v in decimate(&c, 4).unwrap() {
            assert!((v - 2.5).abs() < 1e-12);
        }
        assert_eq!(decimate(&x, 1).unwrap(), x);
    }

    #[test]
    fn factor_one_and_bad_input() {
        let mut d = Decimator::new(1).unwrap();
        assert_eq!(d.push(3.25), Some(3.25));
        assert_eq!(d.group_delay_s(1e-3), 0.0);
        assert!(Decimator::new(0).is_err());
        assert!(Decimator::new(MAX_FACTOR + 1).is_err());
        assert!(Decimator::with_design(4, 1.0, 80.0).is_err());
        assert!(Decimator::with_design(4, 0.8, 10.0).is_err());
        assert!(decimate(&[], 3).is_err());
        assert!(decimate(&[1.0, f64::NAN], 3).is_err());
    }
}

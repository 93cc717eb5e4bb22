//! Octave and fractional-octave bands, and averaging of a PSD into bands.
//!
//! Band centres follow IEC 61260-1:2014 §5.2–5.4 (eqs. 1–3), for a
//! bandwidth designator `b` (1 = octave, 3 = one-third octave) and octave
//! ratio `G` (base-10 `G = 10^{3/10} ≈ 1.9953`, the IEC/ANSI default; or
//! base-2 `G = 2`):
//!
//! - `b` odd: `f_m = f_r G^{x/b}`;  `b` even: `f_m = f_r G^{(2x+1)/(2b)}`,
//! - edges `f_1 = f_m G^{−1/(2b)}`, `f_2 = f_m G^{1/(2b)}` (adjacent bands
//!   touch),
//!
//! with integer band index `x` and reference `f_r` (1000 Hz in the standard;
//! any value may be chosen, e.g. `√2` cycles/m reproduces the octave centres
//! 0.0110 … 2.83 cycles/m of ISO 8608 road profiles with base 2). Only exact
//! centres are produced, not the rounded nominal labels (1.25, 31.5, …).
//!
//! Band averaging of a one-sided density `G(f)`: the band power
//! `P = ∫_{f_1}^{f_2} G df` is integrated with partial-bin weights (see
//! [`super::metrics::integrate_density`]) and the band-mean density is
//! `P/(f_2 − f_1)`. The routine is unit-agnostic: it works for temporal
//! (Hz) and spatial (cycles/m) frequency alike.

use super::metrics::integrate_density;
use super::psd::Psd;
use super::{Result, SignalError};

/// Octave ratio convention.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BandBase {
    /// `G = 2`.
    Two,
    /// `G = 10^{3/10}` (IEC 61260-1 preferred).
    Ten,
}

impl BandBase {
    /// Octave ratio `G`.
    pub fn ratio(self) -> f64 {
        match self {
            BandBase::Two => 2.0,
            BandBase::Ten => 10f64.powf(0.3),
        }
    }
}

/// One frequency band.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    /// Band index `x` (0 is the band at the reference frequency for odd `b`).
    pub index: i32,
    /// Lower edge `f_1`.
    pub lower: f64,
    /// Exact mid-band frequency `f_m`.
    pub centre: f64,
    /// Upper edge `f_2`.
    pub upper: f64,
}

impl Band {
    /// Bandwidth `f_2 − f_1`.
    pub fn width(&self) -> f64 {
        self.upper - self.lower
    }
}

/// A family of fractional-octave bands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandSpec {
    /// Bandwidth designator `b` (1 = octave, 3 = one-third octave, …).
    pub fraction: u32,
    /// Octave ratio convention.
    pub base: BandBase,
    /// Reference frequency `f_r` (1000 Hz in IEC 61260-1).
    pub reference: f64,
}

impl BandSpec {
    /// Octave bands referenced to 1000 Hz.
    pub fn octave(base: BandBase) -> Self {
        Self {
            fraction: 1,
            base,
            reference: 1000.0,
        }
    }

    /// One-third-octave bands referenced to 1000 Hz.
    pub fn third_octave(base: BandBase) -> Self {
        Self {
            fraction: 3,
            base,
            reference: 1000.0,
        }
    }

    fn validate(&self) -> Result<()> {
        if self.fraction == 0 {
            return Err(SignalError::InvalidParameter {
                name: "fraction",
                reason: "bandwidth designator b must be ≥ 1 (1 = octave, 3 = third octave)".into(),
            });
        }
        if !(self.reference.is_finite() && self.reference > 0.0) {
            return Err(SignalError::InvalidParameter {
                name: "reference",
                reason: format!(
                    "reference frequency must be finite and > 0, got {}",
                    self.reference
                ),
            });
        }
        Ok(())
    }

    fn exponent(&self, x: i32) -> f64 {
        let b = self.fraction as f64;
        if self.fraction % 2 == 1 {
            x as f64 / b
        } else {
            (2.0 * x as f64 + 1.0) / (2.0 * b)
        }
    }

    /// Band with index `x`.
    pub fn band(&self, x: i32) -> Band {
        let g = self.base.ratio();
        let fm = self.reference * g.powf(self.exponent(x));
        let half = g.powf(1.0 / (2.0 * self.fraction as f64));
        Band {
            index: x,
            lower: fm / half,
            centre: fm,
            upper: fm * half,
        }
    }

    /// All bands whose centre lies in `[f_min, f_max]`, ascending.
    pub fn bands_between(&self, f_min: f64, f_max: f64) -> Result<Vec<Band>> {
        self.validate()?;
        if !(f_min.is_finite() && f_max.is_finite() && f_min > 0.0 && f_max >= f_min) {
            return Err(SignalError::InvalidParameter {
                name: "f_min/f_max",
                reason: format!("need finite 0 < f_min ≤ f_max, got [{f_min}, {f_max}]"),
            });
        }
        let g = self.base.ratio();
        let b = self.fraction as f64;
        // Solve the exponent for x and scan a safe integer range around it.
        let x_of = |f: f64| {
            let e = (f / self.reference).ln() / g.ln() * b;
            if self.fraction % 2 == 1 { e } else { e - 0.5 }
        };
        let (x_lo, x_hi) = (
            x_of(f_min).floor() as i64 - 1,
            x_of(f_max).ceil() as i64 + 1,
        );
        if x_hi - x_lo > 100_000 {
            return Err(SignalError::InvalidParameter {
                name: "f_min/f_max",
                reason: "range spans more than 100000 bands".into(),
            });
        }
        let tol = 1e-12;
        Ok((x_lo..=x_hi)
            .map(|x| self.band(x as i32))
            .filter(|bd| bd.centre >= f_min * (1.0 - tol) && bd.centre <= f_max * (1.0 + tol))
            .collect())
    }
}

/// A band with its integrated power and mean density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandValue {
    /// The band.
    pub band: Band,
    /// `∫ G df` over the band [units²].
    pub power: f64,
    /// `power / width` [units²/Hz or units²/(cycles/m)].
    pub mean_density: f64,
    /// Number of spectral bins the band spans (`width / Δf`); below ~3 the
    /// band mean is coarse.
    pub bins: f64,
}

/// Averages a one-sided density into `bands` (see module doc). Every band
/// must lie inside the spectrum's span `[max(0, f_0 − Δf/2), f_upper]`
/// (`f_upper` defaults to the last bin + Δf/2).
pub fn band_average(
    freqs: &[f64],
    density: &[f64],
    bands: &[Band],
    f_upper: Option<f64>,
) -> Result<Vec<BandValue>> {
    if freqs.len() < 2 {
        return Err(SignalError::TooShort {
            name: "freqs",
            len: freqs.len(),
            needed: 2,
        });
    }
    let df = freqs[1] - freqs[0];
    let lo_span = (freqs[0] - df / 2.0).max(0.0);
    let hi_span = f_upper.unwrap_or(freqs[freqs.len() - 1] + df / 2.0);
    bands
        .iter()
        .map(|b| {
            if b.lower < lo_span - 1e-12 * lo_span.abs() || b.upper > hi_span * (1.0 + 1e-12) {
                return Err(SignalError::InvalidParameter {
                    name: "bands",
                    reason: format!(
                        "band {} [{}, {}] lies outside the spectrum span [{lo_span}, {hi_span}]; drop it or extend the spectrum",
                        b.index, b.lower, b.upper
                    ),
                });
            }
            let power = integrate_density(freqs, density, b.lower, b.upper, f_upper)?;
            Ok(BandValue { band: *b, power, mean_density: power / b.width(), bins: b.width() / df })
        })
        .collect()
}

/// [`band_average`] of a Welch PSD (span clipped at `fs/2`).
pub fn psd_band_average(psd: &Psd, bands: &[Band]) -> Result<Vec<BandValue>> {
    band_average(&psd.freqs_hz, &psd.density, bands, Some(psd.fs / 2.0))
}

/// Band-mean of a continuous density `g(f)` over `band`:
/// `(1/(f_2 − f_1)) ∫ g df` by composite Simpson on a logarithmic grid
/// (256 intervals), for comparing a target spectrum with [`band_average`].
pub fn band_mean_of(band: &Band, g: impl Fn(f64) -> f64) -> f64 {
    // ∫ g(f) df = ∫ g(e^u) e^u du.
    let (u0, u1) = (band.lower.ln(), band.upper.ln());
    let n = 256;
    let h = (u1 - u0) / n as f64;
    let mut s = 0.0;
    for i in 0..=n {
        let u = u0 + h * i as f64;
        let w = crate::math::simpson_weight(i, n);
        s += w * g(u.exp()) * u.exp();
    }
    s * h / 3.0 / band.width()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centres_and_edges_follow_iec_61260() {
        let t10 = BandSpec::third_octave(BandBase::Ten);
        assert!((t10.band(0).centre - 1000.0).abs() < 1e-9);
        assert!((t10.band(-30).centre - 1.0).abs() < 1e-12);
        assert!((t10.band(-20).centre - 10.0).abs() < 1e-11);
        // Base 10: 1/3-octave centres are 10^(x/10) × 1000 exactly.
        assert!((t10.band(-1).centre - 1000.0 * 10f64.powf(-0.1)).abs() < 1e-9);
        let t2 = BandSpec::third_octave(BandBase::Two);
        assert!((t2.band(-30).centre - 1000.0 / 1024.0).abs() < 1e-12);
        let o10 = BandSpec::octave(BandBase::Ten);
        assert!((o10.band(-3).centre - 1000.0 * 10f64.powf(-0.9)).abs() < 1e-9);
        for spec in [
            t10,
            t2,
            o10,
            BandSpec {
                fraction: 6,
                base: BandBase::Ten,
                reference: 1000.0,
            },
        ] {
            for x in -5..5 {
                let (a, b) = (spec.band(x), spec.band(x + 1));
                assert!((a.upper - b.lower).abs() < 1e-9 * a.upper);
                assert!(
                    (a.centre * a.centre - a.lower * a.upper).abs() < 1e-9 * a.centre * a.centre
                );
                let ratio = a.upper / a.lower;
                let want = spec.base.ratio().powf(1.0 / spec.fraction as f64);
                assert!((ratio - want).abs() < 1e-12);
            }
        }
        // Even b: centres sit half a band off the reference.
        let s6 = BandSpec {
            fraction: 6,
            base: BandBase::Two,
            reference: 1000.0,
        };
        assert!((s6.band(0).centre - 1000.0 * 2f64.powf(1.0 / 12.0)).abs() < 1e-9);
    }

    #[test]
    fn bands_between_selects_by_centre() {
        let t10 = BandSpec::third_octave(BandBase::Ten);
        let b = t10.bands_between(1.0, 80.0).unwrap();
        // 1, 1.25, …, 80 Hz: 20 bands.
        assert_eq!(b.len(), 20);
        assert!((b[0].centre - 1.0).abs() < 1e-12);
        assert!((b[19].centre - 1000.0 * 10f64.powf(-1.1)).abs() < 1e-9);
        // ISO 8608 octave centres 0.0110 … 2.83 cycles/m.
        let iso8608 = BandSpec {
            fraction: 1,
            base: BandBase::Two,
            reference: 2f64.sqrt(),
        };
        let c = iso8608.bands_between(0.01, 3.0).unwrap();
        assert_eq!(c.len(), 9);
        assert!((c[0].centre - 0.011_048_5).abs() < 1e-6);
        assert!((c[8].centre - 2.828_427).abs() < 1e-6);
        assert!(t10.bands_between(0.0, 1.0).is_err());
        assert!(
            BandSpec { fraction: 0, ..t10 }
                .bands_between(1.0, 2.0)
                .is_err()
        );
    }

    #[test]
    fn band_average_of_power_law_matches_closed_form() {
        // G(f) = c f^-2 sampled on a fine grid: band mean = c/(f1 f2).
        let df = 0.001;
        let freqs: Vec<f64> = (0..=100_000).map(|k| k as f64 * df).collect();
        let c = 3.0e-4;
        let dens: Vec<f64> = freqs
            .iter()
            .map(|&f| if f > 0.0 { c / (f * f) } else { 0.0 })
            .collect();
        let bands = BandSpec::octave(BandBase::Two)
            .bands_between(1.0, 50.0)
            .unwrap();
        let vals = band_average(&freqs, &dens, &bands, None).unwrap();
        for v in &vals {
            let want = c / (v.band.lower * v.band.upper);
            // Midpoint-rule error on a convex density ~ (Δf/f)²/24 per bin.
            assert!(
                (v.mean_density / want - 1.0).abs() < 1e-4,
                "{:?}: {} vs {want}",
                v.band,
                v.mean_density
            );
            assert!((band_mean_of(&v.band, |f| c / (f * f)) / want - 1.0).abs() < 1e-9);
            assert!((v.power - v.mean_density * v.band.width()).abs() < 1e-15);
        }
        // A band beyond the spectrum is refused.
        let far = BandSpec::octave(BandBase::Two)
            .bands_between(50.0, 200.0)
            .unwrap();
        assert!(band_average(&freqs, &dens, &far, None).is_err());
    }

    #[test]
    fn white_noise_psd_band_average_is_flat() {
        use crate::signal::test_util::white_noise_psd;
        let fs = 1000.0;
        let sigma = 0.5;
        let p = white_noise_psd(1 << 16, sigma, 77, fs, 1024);
        let bands = BandSpec::octave(BandBase::Ten)
            .bands_between(8.0, 250.0)
            .unwrap();
        let want = 2.0 * sigma * sigma / fs;
        for v in psd_band_average(&p, &bands).unwrap() {
            // ±1 dB band check (the estimate scatter here is ≲ 0.2 dB).
            let db = 10.0 * (v.mean_density / want).log10();
            assert!(db.abs() < 1.0, "{:?}: {db} dB", v.band);
        }
    }
}

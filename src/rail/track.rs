//! Track irregularity ("orbit spectrum") synthesis in the distance domain from
//! the German high-speed track spectra.
//!
//! ## Spectra (German high-speed track irregularity spectra, as reproduced
//! in Zhai, *Vehicle–Track Coupled Dynamics: Theory and Applications*,
//! Springer, 2020, chapter on excitation models, and widely used for metro
//! and EMU studies)
//!   vertical profile  S_v(Ω) = A_v Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))
//!   alignment         S_a(Ω) = A_a Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))
//!   cross-level       S_c(Ω) = (A_v / b²) Ω_c² Ω² / ((Ω² + Ω_r²)(Ω² + Ω_c²)(Ω² + Ω_s²))
//!   gauge             S_g(Ω) = A_g Ω_c² Ω² / ((Ω² + Ω_r²)(Ω² + Ω_c²)(Ω² + Ω_s²))
//! Ω spatial angular frequency [rad/m]; S_v, S_a, S_g in m²/(rad/m), S_c in
//! rad²/(rad/m) (cross-level as the angle Δz/(2b)); b = 0.75 m, half the
//! distance between the left and right rail centres, as in the published
//! formula.
//!
//! | coefficient | low interference | high interference |
//! |---|---|---|
//! | A_v [m·rad] | 4.032e-7 | 1.080e-6 |
//! | A_a [m·rad] | 2.119e-7 | 6.125e-7 |
//! | A_g [m·rad] | 5.32e-8  | 1.032e-7 |
//! | Ω_c [rad/m] | 0.8246 | 0.8246 |
//! | Ω_r [rad/m] | 0.0206 | 0.0206 |
//! | Ω_s [rad/m] | 0.4380 | 0.4380 |
//!
//! **Convention**: the spectra are taken as one-sided in Ω (rad/m), i.e. the
//! variance is σ² = ∫₀^∞ S(Ω) dΩ, which is how the trigonometric-series
//! inversion in the vehicle–track literature (Zhai 2020) uses them.
//! Vertical profile and alignment are those of the track centreline (mean of
//! the two rails); cross-level and gauge are differences between the rails.
//!
//! ## Synthesis (trigonometric series, spectral representation)
//! For each component the band [Ω_lo, Ω_hi] = [2π/λ_max, 2π/λ_min] is cut
//! into N equal bins of width ΔΩ; component k has the frequency
//! Ω_k = Ω_lo + (k + u_k) ΔΩ, u_k ~ U[0, 1) (jitter, so the sum does not
//! repeat with period 2π/ΔΩ), the phase φ_k ~ U[0, 2π) and the amplitude
//! a_k = √(2 ∫_bin S dΩ) (bin integral by composite Simpson, 16 panels), so
//!   x(s) = Σ_k a_k cos(Ω_k s + φ_k),   dx/ds = −Σ_k a_k Ω_k sin(Ω_k s + φ_k)
//! has exactly the spectrum's band variance. Random numbers: ChaCha8 seeded
//! from the user seed, one stream per component (vertical 0, alignment 1,
//! cross-level 2, gauge 3); same seed, same bits.
//!
//! ## Rails
//!   z_L = z_v + b c,  z_R = z_v − b c   (c cross-level angle, Δz_c = 2 b c,
//!                                        left rail higher for c > 0)
//!   y_L = y_a + g/2,  y_R = y_a − g/2   (g gauge widening > 0 moves the left
//!                                        rail left and the right rail right)
//! z up, y to the left; time rates follow from ẋ = v dx/ds.
//!
//! ## Left out
//! Wavelengths outside the synthesised band, discrete defects (joints,
//! welds, corrugation), correlation between components (they are generated
//! independent), non-Gaussian amplitude statistics, and rail roughness below
//! 1 m wavelength.

use crate::rail::{RailError, require_finite, require_positive};
use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;
use std::f64::consts::PI;

/// Published spectrum family.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackSpectrum {
    /// German high-speed spectrum, low interference (good track).
    GermanLowInterference,
    /// German high-speed spectrum, high interference (poorer track).
    GermanHighInterference,
}

/// Coefficients of the German spectra (see the file doc table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GermanSpectrum {
    /// A_v [m·rad].
    pub a_v: f64,
    /// A_a [m·rad].
    pub a_a: f64,
    /// A_g [m·rad].
    pub a_g: f64,
    /// Ω_c [rad/m].
    pub omega_c: f64,
    /// Ω_r [rad/m].
    pub omega_r: f64,
    /// Ω_s [rad/m].
    pub omega_s: f64,
    /// b [m] in the cross-level spectrum.
    pub b: f64,
}

/// Irregularity component index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Component {
    Vertical = 0,
    Alignment = 1,
    CrossLevel = 2,
    Gauge = 3,
}

impl TrackSpectrum {
    /// The published coefficients.
    pub fn coefficients(self) -> GermanSpectrum {
        let (a_v, a_a, a_g) = match self {
            TrackSpectrum::GermanLowInterference => (4.032e-7, 2.119e-7, 5.32e-8),
            TrackSpectrum::GermanHighInterference => (1.080e-6, 6.125e-7, 1.032e-7),
        };
        GermanSpectrum {
            a_v,
            a_a,
            a_g,
            omega_c: 0.8246,
            omega_r: 0.0206,
            omega_s: 0.4380,
            b: 0.75,
        }
    }
}

impl GermanSpectrum {
    /// One-sided PSD of a component at Ω [rad/m]: m²/(rad/m) (cross-level
    /// rad²/(rad/m)).
    pub fn psd(&self, c: Component, omega: f64) -> f64 {
        let w2 = omega * omega;
        let base = self.omega_c * self.omega_c
            / ((w2 + self.omega_r * self.omega_r) * (w2 + self.omega_c * self.omega_c));
        let diff = w2 / (w2 + self.omega_s * self.omega_s);
        match c {
            Component::Vertical => self.a_v * base,
            Component::Alignment => self.a_a * base,
            Component::CrossLevel => self.a_v / (self.b * self.b) * base * diff,
            Component::Gauge => self.a_g * base * diff,
        }
    }
}

/// Track irregularity generator settings.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// false: a perfect track (every sample is zero).
    pub enabled: bool,
    /// Spectrum family.
    pub spectrum: TrackSpectrum,
    /// Shortest synthesised wavelength [m] (e.g. 1).
    pub wavelength_min_m: f64,
    /// Longest synthesised wavelength [m] (e.g. 120).
    pub wavelength_max_m: f64,
    /// Number of cosines per component N (e.g. 1000).
    pub components: usize,
}

impl TrackSpec {
    /// German low-interference spectrum over 1–120 m with 1000 cosines per
    /// component (ΔΩ = 6.2e-3 rad/m).
    pub fn metro_default() -> Self {
        Self {
            enabled: true,
            spectrum: TrackSpectrum::GermanLowInterference,
            wavelength_min_m: 1.0,
            wavelength_max_m: 120.0,
            components: 1000,
        }
    }
}

/// Irregularity of the two rails (or its distance derivative).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RailIrregularity {
    /// Left rail vertical [m] (or [m/m]).
    pub z_left: f64,
    /// Right rail vertical.
    pub z_right: f64,
    /// Left rail lateral.
    pub y_left: f64,
    /// Right rail lateral.
    pub y_right: f64,
}

/// The four spectral components at one point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackComponents {
    /// Vertical profile of the centreline [m].
    pub vertical: f64,
    /// Alignment of the centreline [m].
    pub alignment: f64,
    /// Cross-level angle [rad].
    pub cross_level_rad: f64,
    /// Gauge deviation [m].
    pub gauge: f64,
}

impl TrackComponents {
    fn get(&self, c: usize) -> f64 {
        match c {
            0 => self.vertical,
            1 => self.alignment,
            2 => self.cross_level_rad,
            _ => self.gauge,
        }
    }

    fn set(&mut self, c: usize, x: f64) {
        match c {
            0 => self.vertical = x,
            1 => self.alignment = x,
            2 => self.cross_level_rad = x,
            _ => self.gauge = x,
        }
    }

    /// Component `c` (vertical, alignment, cross-level, gauge).
    pub fn component(&self, c: Component) -> f64 {
        self.get(c as usize)
    }

    /// Left/right rail values with half distance `b` between the rails.
    pub fn to_rails(&self, b: f64) -> RailIrregularity {
        RailIrregularity {
            z_left: self.vertical + b * self.cross_level_rad,
            z_right: self.vertical - b * self.cross_level_rad,
            y_left: self.alignment + 0.5 * self.gauge,
            y_right: self.alignment - 0.5 * self.gauge,
        }
    }
}

/// One cosine series.
#[derive(Clone, Debug, PartialEq)]
struct Series {
    omega: Vec<f64>,
    amplitude: Vec<f64>,
    phase: Vec<f64>,
}

/// Seeded, deterministic track irregularity.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackIrregularity {
    spec: TrackSpec,
    coefficients: GermanSpectrum,
    series: Vec<Series>, // empty when disabled
}

fn simpson<F: Fn(f64) -> f64>(f: F, a: f64, b: f64, panels: usize) -> f64 {
    let n = 2 * panels;
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        let x = a + h * i as f64;
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(x);
    }
    s * h / 3.0
}

impl TrackIrregularity {
    /// Validates the spec and draws the random phases and frequency jitter.
    pub fn new(spec: &TrackSpec, seed: u64) -> Result<Self, RailError> {
        let lmin = require_positive("wavelength_min_m", spec.wavelength_min_m)?;
        let lmax = require_positive("wavelength_max_m", spec.wavelength_max_m)?;
        if lmax <= lmin {
            return Err(RailError::Inconsistent(format!(
                "track: wavelength_max_m = {lmax} must exceed wavelength_min_m = {lmin}"
            )));
        }
        if spec.components == 0 || spec.components > 1_000_000 {
            return Err(RailError::Inconsistent(format!(
                "track: components = {} must lie in 1..=1000000",
                spec.components
            )));
        }
        let coefficients = spec.spectrum.coefficients();
        let mut series = Vec::new();
        if spec.enabled {
            let lo = 2.0 * PI / lmax;
            let hi = 2.0 * PI / lmin;
            let n = spec.components;
            let dw = (hi - lo) / n as f64;
            for (stream, comp) in [
                Component::Vertical,
                Component::Alignment,
                Component::CrossLevel,
                Component::Gauge,
            ]
            .into_iter()
            .enumerate()
            {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(stream as u64);
                let mut s = Series {
                    omega: Vec::with_capacity(n),
                    amplitude: Vec::with_capacity(n),
                    phase: Vec::with_capacity(n),
                };
                for k in 0..n {
                    let u: f64 = rng.random();
                    let ph: f64 = rng.random::<f64>() * 2.0 * PI;
                    let a = lo + k as f64 * dw;
                    let var = simpson(|w| coefficients.psd(comp, w), a, a + dw, 16);
                    s.omega.push(a + u * dw);
                    s.amplitude.push((2.0 * var).sqrt());
                    s.phase.push(ph);
                }
                series.push(s);
            }
        }
        Ok(Self {
            spec: spec.clone(),
            coefficients,
            series,
        })
    }

    /// The spec.
    pub fn spec(&self) -> &TrackSpec {
        &self.spec
    }

    /// The spectrum coefficients.
    pub fn spectrum(&self) -> GermanSpectrum {
        self.coefficients
    }

    /// Components and their distance derivatives at s [m] (exact sum).
    pub fn components_with_derivative(&self, s_m: f64) -> (TrackComponents, TrackComponents) {
        let mut x = TrackComponents::default();
        let mut dx = TrackComponents::default();
        for (c, ser) in self.series.iter().enumerate() {
            let (mut v, mut d) = (0.0, 0.0);
            for k in 0..ser.omega.len() {
                let (sn, cs) = (ser.omega[k] * s_m + ser.phase[k]).sin_cos();
                v += ser.amplitude[k] * cs;
                d -= ser.amplitude[k] * ser.omega[k] * sn;
            }
            x.set(c, v);
            dx.set(c, d);
        }
        (x, dx)
    }

    /// Components at s [m].
    pub fn components(&self, s_m: f64) -> TrackComponents {
        self.components_with_derivative(s_m).0
    }

    /// Rail irregularities at s [m].
    pub fn sample(&self, s_m: f64) -> RailIrregularity {
        self.components(s_m).to_rails(self.coefficients.b)
    }

    /// Rail irregularities and their distance derivatives d/ds at s [m]
    /// (time rates: multiply the derivative by the speed).
    pub fn sample_with_derivative(&self, s_m: f64) -> (RailIrregularity, RailIrregularity) {
        let (x, dx) = self.components_with_derivative(s_m);
        (
            x.to_rails(self.coefficients.b),
            dx.to_rails(self.coefficients.b),
        )
    }

    /// Distance derivatives d/ds of the rail irregularities at s [m] (time
    /// rates: ż = v dz/ds).
    pub fn sample_derivative(&self, s_m: f64) -> RailIrregularity {
        self.sample_with_derivative(s_m).1
    }

    /// Components and derivatives on the grid s_j = s₀ + j Δs, j < n, by
    /// phasor recursion (each cosine advanced by one complex rotation per
    /// step, re-anchored exactly every 256 steps). Equivalent to calling
    /// [`Self::components_with_derivative`] at every grid point.
    pub fn components_on_grid(
        &self,
        s0_m: f64,
        ds_m: f64,
        n: usize,
    ) -> (Vec<TrackComponents>, Vec<TrackComponents>) {
        const ANCHOR: usize = 256;
        let mut x = vec![TrackComponents::default(); n];
        let mut dx = vec![TrackComponents::default(); n];
        for (c, ser) in self.series.iter().enumerate() {
            let mut acc = vec![0.0; n];
            let mut dacc = vec![0.0; n];
            for k in 0..ser.omega.len() {
                let (w, a, ph) = (ser.omega[k], ser.amplitude[k], ser.phase[k]);
                let rot = Complex64::from_polar(1.0, w * ds_m);
                let mut j0 = 0;
                while j0 < n {
                    let mut z = Complex64::from_polar(a, w * (s0_m + j0 as f64 * ds_m) + ph);
                    let j1 = (j0 + ANCHOR).min(n);
                    for j in j0..j1 {
                        acc[j] += z.re;
                        dacc[j] -= w * z.im;
                        z *= rot;
                    }
                    j0 = j1;
                }
            }
            for j in 0..n {
                x[j].set(c, acc[j]);
                dx[j].set(c, dacc[j]);
            }
        }
        (x, dx)
    }

    /// Precomputes the irregularity on [s₀, s₀ + length] with step Δs for
    /// fast sampling by cubic Hermite interpolation (values and exact
    /// derivatives at the nodes). Outside the range the table falls back to
    /// the exact sum.
    pub fn tabulate(&self, s0_m: f64, length_m: f64, ds_m: f64) -> Result<TrackTable, RailError> {
        require_positive("length_m", length_m)?;
        require_positive("ds_m", ds_m)?;
        require_finite("s0_m", s0_m)?;
        let n = (length_m / ds_m).ceil() as usize + 1;
        if n > 50_000_000 {
            return Err(RailError::Inconsistent(format!(
                "track table: {n} nodes requested (length_m / ds_m too large, max 5e7)"
            )));
        }
        let (x, dx) = self.components_on_grid(s0_m, ds_m, n);
        Ok(TrackTable {
            source: self.clone(),
            s0: s0_m,
            ds: ds_m,
            x,
            dx,
        })
    }
}

/// Tabulated irregularity (fast sampling).
#[derive(Clone, Debug)]
pub struct TrackTable {
    source: TrackIrregularity,
    s0: f64,
    ds: f64,
    x: Vec<TrackComponents>,
    dx: Vec<TrackComponents>,
}

impl TrackTable {
    /// Components and derivatives at s [m].
    pub fn components_with_derivative(&self, s_m: f64) -> (TrackComponents, TrackComponents) {
        let u = (s_m - self.s0) / self.ds;
        let last = self.x.len() - 1;
        if !(u >= 0.0 && u <= last as f64) || last == 0 {
            return self.source.components_with_derivative(s_m);
        }
        let i = (u.floor() as usize).min(last - 1);
        let t = u - i as f64;
        let h = self.ds;
        let (t2, t3) = (t * t, t * t * t);
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        let d00 = (6.0 * t2 - 6.0 * t) / h;
        let d10 = 3.0 * t2 - 4.0 * t + 1.0;
        let d01 = (-6.0 * t2 + 6.0 * t) / h;
        let d11 = 3.0 * t2 - 2.0 * t;
        let mut x = TrackComponents::default();
        let mut dx = TrackComponents::default();
        for c in 0..4 {
            let (p0, p1) = (self.x[i].get(c), self.x[i + 1].get(c));
            let (m0, m1) = (self.dx[i].get(c), self.dx[i + 1].get(c));
            x.set(c, h00 * p0 + h10 * h * m0 + h01 * p1 + h11 * h * m1);
            dx.set(c, d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1);
        }
        (x, dx)
    }

    /// Rail irregularities and their distance derivatives at s [m].
    pub fn sample_with_derivative(&self, s_m: f64) -> (RailIrregularity, RailIrregularity) {
        let b = self.source.coefficients.b;
        let (x, dx) = self.components_with_derivative(s_m);
        (x.to_rails(b), dx.to_rails(b))
    }

    /// Rail irregularities at s [m].
    pub fn sample(&self, s_m: f64) -> RailIrregularity {
        self.sample_with_derivative(s_m).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use realfft::RealFftPlanner;

    /// The metro default spectrum with `n` cosines per component.
    fn with_components(n: usize) -> TrackSpec {
        TrackSpec {
            components: n,
            ..TrackSpec::metro_default()
        }
    }

    /// Published formula, written out independently of `GermanSpectrum::psd`.
    fn psd_reference(comp: usize, w: f64) -> f64 {
        let (av, aa, ag) = (4.032e-7, 2.119e-7, 5.32e-8);
        let (wc, wr, ws, b) = (0.8246_f64, 0.0206_f64, 0.4380_f64, 0.75_f64);
        let d1 = (w * w + wr * wr) * (w * w + wc * wc);
        match comp {
            0 => av * wc * wc / d1,
            1 => aa * wc * wc / d1,
            2 => av / (b * b) * wc * wc * w * w / (d1 * (w * w + ws * ws)),
            _ => ag * wc * wc * w * w / (d1 * (w * w + ws * ws)),
        }
    }

    /// One-sided Welch PSD [unit²/(rad/m)] with a Hann window, 50 % overlap.
    fn welch(x: &[f64], ds: f64, seg: usize) -> Vec<f64> {
        let mut planner = RealFftPlanner::<f64>::new();
        let fft = planner.plan_fft_forward(seg);
        let win: Vec<f64> = (0..seg)
            .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / seg as f64).cos())
            .collect();
        let u: f64 = win.iter().map(|w| w * w).sum();
        let mut psd = vec![0.0; seg / 2 + 1];
        let mut count = 0;
        let mut start = 0;
        let mut buf = fft.make_input_vec();
        let mut spec = fft.make_output_vec();
        while start + seg <= x.len() {
            for i in 0..seg {
                buf[i] = x[start + i] * win[i];
            }
            fft.process(&mut buf, &mut spec).unwrap();
            for (p, s) in psd.iter_mut().zip(spec.iter()) {
                *p += s.norm_sqr();
            }
            count += 1;
            start += seg / 2;
        }
        let norm = ds / (2.0 * PI * u * count as f64);
        for (j, p) in psd.iter_mut().enumerate() {
            *p *= norm * if j == 0 || j == seg / 2 { 1.0 } else { 2.0 };
        }
        psd
    }

    #[test]
    fn psd_matches_published_spectra_in_octave_bands() {
        let spec = TrackSpec::metro_default();
        let irr = TrackIrregularity::new(&spec, 2024).unwrap();
        let ds = 0.4; // Nyquist 7.85 rad/m above the 6.28 rad/m band edge
        let n = 32768; // 13.1 km
        let seg = 4096; // 1.64 km, ΔΩ = 3.8e-3 rad/m
        let (x, _) = irr.components_on_grid(0.0, ds, n);
        let lo = 2.0 * PI / spec.wavelength_max_m;
        let hi = 2.0 * PI / spec.wavelength_min_m;
        let dw = 2.0 * PI / (seg as f64 * ds);
        let mut worst: f64 = 0.0;
        for comp in 0..4 {
            let series: Vec<f64> = x.iter().map(|t| t.get(comp)).collect();
            let p = welch(&series, ds, seg);
            // Octave bands from Ω_lo upward, the last one clipped at Ω_hi.
            let mut band_lo = lo;
            while band_lo < hi * 0.999 {
                let band_hi = (2.0 * band_lo).min(hi);
                let measured: f64 = p
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| {
                        let w = *j as f64 * dw;
                        w >= band_lo && w < band_hi
                    })
                    .map(|(_, v)| v * dw)
                    .sum();
                let expected = simpson(|w| psd_reference(comp, w), band_lo, band_hi, 2000);
                let db = 10.0 * (measured / expected).log10();
                eprintln!("component {comp}: band {band_lo:.4}–{band_hi:.4} rad/m: {db:+.3} dB");
                worst = worst.max(db.abs());
                assert!(db.abs() < 1.0, "component {comp} band {band_lo}: {db} dB");
                band_lo = band_hi;
            }
        }
        eprintln!("worst octave-band deviation {worst:.3} dB");
    }

    #[test]
    fn deterministic_and_seed_dependent() {
        let spec = with_components(200);
        let a = TrackIrregularity::new(&spec, 7).unwrap();
        let b = TrackIrregularity::new(&spec, 7).unwrap();
        let c = TrackIrregularity::new(&spec, 8).unwrap();
        for s in [0.0, 13.7, 512.25, 4000.0] {
            let (ra, rb, rc) = (a.sample(s), b.sample(s), c.sample(s));
            assert_eq!(ra.z_left.to_bits(), rb.z_left.to_bits());
            assert_eq!(ra.y_right.to_bits(), rb.y_right.to_bits());
            assert_ne!(ra.z_left.to_bits(), rc.z_left.to_bits());
        }
    }

    #[test]
    fn grid_table_and_derivatives_agree_with_exact_sum() {
        let spec = with_components(300);
        let irr = TrackIrregularity::new(&spec, 11).unwrap();
        // Fast grid against the naive reference.
        let (x, dx) = irr.components_on_grid(10.0, 0.1, 3000);
        let mut err: f64 = 0.0;
        for j in (0..3000).step_by(37) {
            let (e, de) = irr.components_with_derivative(10.0 + 0.1 * j as f64);
            for c in 0..4 {
                err = err.max((x[j].get(c) - e.get(c)).abs() / 1e-3);
                err = err.max((dx[j].get(c) - de.get(c)).abs() / 1e-3);
            }
        }
        assert!(err < 1e-9, "grid error {err}");
        // Table (Hermite, Δs = 0.05 m) against the exact sum, off the nodes.
        let table = irr.tabulate(0.0, 500.0, 0.05).unwrap();
        let mut terr: f64 = 0.0;
        let mut sigma: f64 = 0.0;
        for i in 0..2000 {
            let s = 0.2371 + 0.2493 * i as f64;
            let (e, de) = irr.sample_with_derivative(s);
            let (t, dt) = table.sample_with_derivative(s);
            sigma = sigma.max(e.z_left.abs());
            terr = terr
                .max((e.z_left - t.z_left).abs())
                .max((e.y_right - t.y_right).abs())
                .max(0.05 * (de.z_left - dt.z_left).abs());
        }
        eprintln!("table max error {terr:.3e} m against max |z| {sigma:.3e} m");
        assert!(terr < 1e-4 * sigma);
        // Outside the table: exact fallback.
        let (e, _) = irr.sample_with_derivative(800.0);
        assert_eq!(table.sample(800.0), e);
        // Distance derivatives against central differences; they may differ
        // by at most the truncation bound h²/6 · Σ a_k Ω_k³ plus round-off.
        let h = 1e-4;
        for c in 0..4 {
            let ser = &irr.series[c];
            let bound: f64 = h * h / 6.0
                * ser
                    .omega
                    .iter()
                    .zip(&ser.amplitude)
                    .map(|(w, a)| a * w * w * w)
                    .sum::<f64>();
            for s in [123.4, 7.77, 999.9] {
                let (_, d) = irr.components_with_derivative(s);
                let fd = (irr.components(s + h).get(c) - irr.components(s - h).get(c)) / (2.0 * h);
                assert!(
                    (d.get(c) - fd).abs() < bound + 1e-12,
                    "component {c} at s = {s}: {} vs {fd} (bound {bound:.3e})",
                    d.get(c)
                );
            }
        }
    }

    #[test]
    fn rails_from_components_and_switch_off() {
        let c = TrackComponents {
            vertical: 1e-3,
            alignment: -2e-3,
            cross_level_rad: 4e-3,
            gauge: 6e-3,
        };
        let r = c.to_rails(0.75);
        assert!((r.z_left - (1e-3 + 3e-3)).abs() < 1e-15);
        assert!((r.z_right - (1e-3 - 3e-3)).abs() < 1e-15);
        assert!((r.y_left - (-2e-3 + 3e-3)).abs() < 1e-15);
        assert!((r.y_right - (-2e-3 - 3e-3)).abs() < 1e-15);
        // Cross-level Δz = z_L − z_R = 2 b c; gauge = y_L − y_R.
        assert!(((r.z_left - r.z_right) - 2.0 * 0.75 * 4e-3).abs() < 1e-15);
        let off = TrackIrregularity::new(
            &TrackSpec {
                enabled: false,
                ..TrackSpec::metro_default()
            },
            1,
        )
        .unwrap();
        assert_eq!(off.sample(17.0), RailIrregularity::default());
        let bad = TrackSpec {
            wavelength_min_m: 200.0,
            ..TrackSpec::metro_default()
        };
        assert!(TrackIrregularity::new(&bad, 1).is_err());
    }
}

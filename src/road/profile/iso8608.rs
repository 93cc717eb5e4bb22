//! ISO 8608 road classes and the distance-domain filtered-white-noise
//! generator (exact Ornstein–Uhlenbeck steps on a fixed distance grid).
//!
//! Formulas (see the module doc of [`crate::road::profile`] for the
//! derivation):
//! - target one-sided displacement PSD
//!   `G_q(n) = G_q(n0) (n0/n)² · n²/(n² + n_c²) = G_q(n0) n0² / (n² + n_c²)` \[m³\],
//! - distance-domain SDE `dq = −α q ds + β dW(s)`, `α = 2π n_c` [1/m],
//!   `β = π n0 √(2 G_q(n0))` [m^½], `W` a unit Wiener process in distance,
//! - stationary variance `σ² = β²/(2α) = π n0² G_q(n0) / (2 n_c)` \[m²\],
//! - exact step over `Δ`: `q ← e^{−αΔ} q + σ √(1 − e^{−2αΔ}) ξ`, `ξ ~ N(0, 1)`.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::Deserialize;

/// ISO 8608 reference spatial frequency n0 [cycles/m].
pub const ISO8608_N0_PER_M: f64 = 0.1;

/// Default low cutoff spatial frequency n_c [cycles/m] of the filtered-noise
/// method (Liu et al., Machines 2024, 12, 624, §4.2, below eq. 18: 0.011 m⁻¹).
pub const DEFAULT_CUTOFF_PER_M: f64 = 0.011;

/// ISO 8608:2016 road class, A (very good) to H (very poor).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
pub enum RoadClass {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
}

impl RoadClass {
    pub const ALL: [RoadClass; 8] = [
        RoadClass::A,
        RoadClass::B,
        RoadClass::C,
        RoadClass::D,
        RoadClass::E,
        RoadClass::F,
        RoadClass::G,
        RoadClass::H,
    ];

    fn index(self) -> i32 {
        self as i32
    }

    /// Geometric-mean displacement PSD G_d(n0) of the class at
    /// n0 = 0.1 cycles/m \[m³\]: 16·4^k × 10⁻⁶ m³ for A (k = 0) … H (k = 7),
    /// i.e. A 16e-6, B 64e-6, C 256e-6, D 1024e-6, E 4096e-6, F 16384e-6,
    /// G 65536e-6, H 262144e-6 (ISO 8608, Table 1, waviness w = 2).
    pub fn gd_n0_m3(self) -> f64 {
        16e-6 * 4f64.powi(self.index())
    }

    /// Class limits of G_d(n0) \[m³\]: (mean/2, mean·2); class A has no lower
    /// limit (0) and class H no upper limit (∞).
    pub fn bounds_m3(self) -> (f64, f64) {
        let m = self.gd_n0_m3();
        let lo = if self == RoadClass::A { 0.0 } else { 0.5 * m };
        let hi = if self == RoadClass::H {
            f64::INFINITY
        } else {
            2.0 * m
        };
        (lo, hi)
    }

    /// Class whose limits contain `gd_n0_m3` (lower limit inclusive).
    pub fn classify(gd_n0_m3: f64) -> Option<RoadClass> {
        if !(gd_n0_m3.is_finite() && gd_n0_m3 >= 0.0) {
            return None;
        }
        RoadClass::ALL.into_iter().find(|c| {
            let (lo, hi) = c.bounds_m3();
            gd_n0_m3 >= lo && gd_n0_m3 < hi
        })
    }
}

/// One-sided displacement PSD that the filtered-noise method produces \[m³\]
/// at spatial frequency `n` [cycles/m]:
/// `G_q(n) = G_q(n0) (n0/n)² · n²/(n² + n_c²)`.
pub fn filtered_noise_psd_m3(gq_n0_m3: f64, n0_per_m: f64, cutoff_per_m: f64, n_per_m: f64) -> f64 {
    gq_n0_m3 * n0_per_m * n0_per_m / (n_per_m * n_per_m + cutoff_per_m * cutoff_per_m)
}

/// Pure ISO 8608 power law `G_d(n) = G_d(n0) (n/n0)^(−w)` \[m³\], w = 2.
pub fn iso8608_psd_m3(gd_n0_m3: f64, n_per_m: f64) -> f64 {
    let r = ISO8608_N0_PER_M / n_per_m;
    gd_n0_m3 * r * r
}

/// Stationary variance of the filtered-noise profile \[m²\]:
/// `σ² = ∫₀^∞ G_q(n) dn = π n0² G_q(n0) / (2 n_c)`.
pub fn filtered_noise_variance_m2(gq_n0_m3: f64, n0_per_m: f64, cutoff_per_m: f64) -> f64 {
    std::f64::consts::PI * n0_per_m * n0_per_m * gq_n0_m3 / (2.0 * cutoff_per_m)
}

/// Exact Ornstein–Uhlenbeck step over a distance `ds` ≥ 0 \[m\] (or, with
/// `ds = u·dt`, over a time step at speed u: EV paper eq. 14 with the
/// consistent gain): `q e^{−2π n_c ds} + σ √(1 − e^{−4π n_c ds}) ξ`, where
/// `σ` is the stationary standard deviation and `xi` a standard normal
/// sample. Stable for any `ds`; `ds = 0` returns `q`.
pub fn ou_exact_step(q: f64, ds: f64, cutoff_per_m: f64, sigma_m: f64, xi: f64) -> f64 {
    let a = 2.0 * std::f64::consts::PI * cutoff_per_m * ds;
    let phi = (-a).exp();
    let innov = sigma_m * (-(-2.0 * a).exp_m1()).max(0.0).sqrt();
    phi * q + innov * xi
}

/// Fixed-spacing exact OU sequence generator (one road track).
#[derive(Clone, Debug)]
pub(crate) struct OuGrid {
    phi: f64,
    innov: f64,
    state: f64,
    rng: ChaCha8Rng,
}

impl OuGrid {
    /// Starts in the stationary distribution: the first sample is
    /// `σ ξ₀`, so the profile has no start-up transient.
    pub(crate) fn new(
        sigma_m: f64,
        cutoff_per_m: f64,
        spacing_m: f64,
        mut rng: ChaCha8Rng,
    ) -> Self {
        let a = 2.0 * std::f64::consts::PI * cutoff_per_m * spacing_m;
        let x0: f64 = rng.sample(StandardNormal);
        Self {
            phi: (-a).exp(),
            innov: sigma_m * (-(-2.0 * a).exp_m1()).sqrt(),
            state: sigma_m * x0,
            rng,
        }
    }

    /// Current sample, then advances by one grid spacing.
    pub(crate) fn next_sample(&mut self) -> f64 {
        let out = self.state;
        let xi: f64 = self.rng.sample(StandardNormal);
        self.state = self.phi * self.state + self.innov * xi;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_values_follow_iso8608_table() {
        let expected = [
            16.0, 64.0, 256.0, 1024.0, 4096.0, 16384.0, 65536.0, 262144.0,
        ];
        for (c, e) in RoadClass::ALL.iter().zip(expected) {
            assert!((c.gd_n0_m3() - e * 1e-6).abs() < 1e-18);
        }
        assert_eq!(RoadClass::classify(64e-6), Some(RoadClass::B));
        assert_eq!(RoadClass::classify(31.9e-6), Some(RoadClass::A));
        assert_eq!(RoadClass::classify(32e-6), Some(RoadClass::B));
        assert_eq!(RoadClass::classify(1.0), Some(RoadClass::H));
        assert_eq!(RoadClass::classify(-1.0), None);
    }

    #[test]
    fn filtered_spectrum_tends_to_iso_law_above_cutoff() {
        let g0 = RoadClass::C.gd_n0_m3();
        // At n0 the filtered spectrum is 1/(1 + (n_c/n0)²) of the ISO value.
        let r = filtered_noise_psd_m3(g0, 0.1, 0.011, 0.1) / iso8608_psd_m3(g0, 0.1);
        assert!((r - 1.0 / (1.0 + 0.0121)).abs() < 1e-12);
        let r = filtered_noise_psd_m3(g0, 0.1, 0.011, 2.83) / iso8608_psd_m3(g0, 2.83);
        assert!((r - 1.0).abs() < 2e-5);
    }

    #[test]
    fn variance_is_integral_of_spectrum() {
        // Composite Simpson in x = ln n over [1e-7, 1e5] cycles/m; the tails
        // outside carry < 1e-5 of the variance.
        let (g0, n0, nc) = (64e-6, 0.1, 0.011);
        let (a, b) = ((1e-7f64).ln(), (1e5f64).ln());
        let m = 20000;
        let hx = (b - a) / m as f64;
        let f = |x: f64| {
            let n = x.exp();
            filtered_noise_psd_m3(g0, n0, nc, n) * n
        };
        let mut acc = f(a) + f(b);
        for k in 1..m {
            acc += if k % 2 == 1 { 4.0 } else { 2.0 } * f(a + k as f64 * hx);
        }
        acc *= hx / 3.0;
        let v = filtered_noise_variance_m2(g0, n0, nc);
        assert!((acc - v).abs() < 2e-5 * v, "{acc} vs {v}");
    }

    #[test]
    fn exact_step_has_stationary_variance_for_any_step() {
        // One step from the stationary law stays stationary: Var = φ²σ² + σ²(1 − φ²).
        let (nc, sigma) = (0.011, 0.01);
        for &ds in &[0.0, 1e-6, 0.01, 10.0, 1e6] {
            let a = 2.0 * std::f64::consts::PI * nc * ds;
            let phi = (-a).exp();
            let innov = ou_exact_step(0.0, ds, nc, sigma, 1.0);
            let var = phi * phi * sigma * sigma + innov * innov;
            assert!((var - sigma * sigma).abs() < 1e-15, "ds {ds}");
            assert_eq!(ou_exact_step(0.3, 0.0, nc, sigma, 5.0), 0.3);
        }
    }
}

//! Four-wheel road input model of the EV paper, eqs. 15–16, as published
//! (Q = [q1 q2 q3 q4 x1 x2]ᵀ, q1..q4 = left front, right front, left rear,
//! right rear), discretized exactly over each step with the speed held.
//!
//! `Q̇ = A(u) Q + B0(u) w(t)` with, as printed,
//! ```text
//! A = [ −2πn_c u              0      0      0     0         0
//!       −2πn_c u − 12u/B      0      0      0     0         1
//!        2πn_c u + 2u/l       0    −2u/l    0     0         0
//!        2πn_c u + 12u/B     2u/l    0    −2u/l   0        −1
//!       −12u/B                0      0      0     0         1
//!        72u²/B²              0      0      0   −12u²/B²  −6u/B ]
//! B0 = [C  C  −C  −C  0  0]ᵀ,   C = 2π n0 √(G_q(n0) u)
//! ```
//! What this model is (worked out from A): `q2 = q1 + x1` with
//! `X1/Q1 = −(12u/B) s / (s² + 6u/B s + 12u²/B²)`, so
//! `Q2/Q1 = (s² − 6u/B s + 12u²/B²)/(s² + 6u/B s + 12u²/B²)`, the Padé(2,2)
//! approximant of `e^{−sB/u}`; `Q3/Q1 = Q4/Q2 = (2u/l − s)/(2u/l + s)`, the
//! Padé(1,1) approximant of `e^{−s l/u}`. All three are all-pass filters:
//! - every wheel has the same PSD as q1 (the single-track spectrum);
//! - the right track is the left one delayed by B/u (a longitudinal shift of
//!   one track width), so left and right are fully coherent (coherence 1 at
//!   every frequency), only phase-shifted; there is one noise source;
//! - the rear delay is exact only for `ω l/u ≪ 1`: the Padé(1,1) phase
//!   `−2 atan(ω l/(2u))` saturates at −π instead of growing like `−ω l/u`, so
//!   above about `n ≈ 1/(2π l)` (0.07 m⁻¹ for l = 2.3 m) the rear wheels no
//!   longer see the front profile (the right-left Padé(2,2) holds a little
//!   further, to about `n ≈ 1/B`);
//! - the derivation assumes constant u; with u(t) it is a frozen-coefficient
//!   model. Here u is held over each step (zero-order hold) and the linear
//!   SDE is integrated exactly over the step (Van Loan transition matrix and
//!   noise covariance, in equal substeps with `|λ|max·dt_sub ≤ 1` so the
//!   block exponential stays well scaled; exact substeps compose exactly),
//!   so there is no step-size error beyond the hold. (Φ, Q_d) are cached
//!   while (u, dt) repeat;
//! - q2 has no restoring term (eigenvalue 0): `q2 − q1 − x1` is an exact
//!   invariant, zero from the zero initial state. The model starts at Q = 0
//!   (a start-up transient over roughly `1/(2π n_c)` ≈ 14.5 m of travel).
//!
//! Noise intensity: with the printed gain C, `w` must have two-sided PSD ½
//! (one-sided PSD 1, `E[w(t)w(t+τ)] = ½ δ(τ)`) for q1 to have the ISO-type
//! spectrum `G_q(n0) n0²/(n² + n_c²)`; that is what is simulated (process
//! noise covariance rate `½ B0 B0ᵀ`). With unit two-sided noise the printed
//! gain would give twice that PSD (+3.01 dB).

// Index loops mirror the matrix formulas.
#![allow(clippy::needless_range_loop)]

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use super::linalg::{Mat6, psd_sqrt, van_loan6};
use rapier3d_f64::na::Vector6;

/// A 6×6 matrix as rows.
type Mat<const N: usize> = [[f64; N]; N];

/// A and B0 of the EV paper, eq. 15, exactly as printed, for speed `u_mps`,
/// low cutoff `nc` and reference `n0` [cycles/m], roughness `gq_n0_m3`
/// \[m³\], wheelbase `l_m` and track `b_m` \[m\].
pub fn paper_four_wheel_matrices(
    u_mps: f64,
    nc: f64,
    n0: f64,
    gq_n0_m3: f64,
    l_m: f64,
    b_m: f64,
) -> (Mat<6>, [f64; 6]) {
    use std::f64::consts::PI;
    let u = u_mps;
    let a11 = -2.0 * PI * nc * u;
    let mut a = [[0.0; 6]; 6];
    a[0][0] = a11;
    a[1][0] = a11 - 12.0 * u / b_m;
    a[1][5] = 1.0;
    a[2][0] = -a11 + 2.0 * u / l_m;
    a[2][2] = -2.0 * u / l_m;
    a[3][0] = -a11 + 12.0 * u / b_m;
    a[3][1] = 2.0 * u / l_m;
    a[3][3] = -2.0 * u / l_m;
    a[3][5] = -1.0;
    a[4][0] = -12.0 * u / b_m;
    a[4][5] = 1.0;
    a[5][0] = 72.0 * u * u / (b_m * b_m);
    a[5][4] = -12.0 * u * u / (b_m * b_m);
    a[5][5] = -6.0 * u / b_m;
    let c = 2.0 * PI * n0 * (gq_n0_m3 * u.max(0.0)).sqrt();
    (a, [c, c, -c, -c, 0.0, 0.0])
}

#[derive(Clone, Debug)]
pub(crate) struct PaperFourWheel {
    nc: f64,
    n0: f64,
    gq_n0: f64,
    l: f64,
    b: f64,
    state: [f64; 6],
    /// Cache of (u bits, dt bits) → (substeps, Φ, F) over one substep,
    /// with F Fᵀ = Q_d.
    cache: Option<(u64, u64, usize, Mat6, Mat6)>,
    rng: ChaCha8Rng,
}

impl PaperFourWheel {
    pub(crate) fn new(nc: f64, n0: f64, gq_n0: f64, l: f64, b: f64, rng: ChaCha8Rng) -> Self {
        Self {
            nc,
            n0,
            gq_n0,
            l,
            b,
            state: [0.0; 6],
            cache: None,
            rng,
        }
    }

    pub(crate) fn state(&self) -> &[f64; 6] {
        &self.state
    }

    /// Advances by `dt` \[s\] at speed `u` [m/s] (u < 0 is treated as 0: the
    /// time-domain model has no reverse).
    pub(crate) fn step(&mut self, dt: f64, u: f64) {
        let u = u.max(0.0);
        if dt == 0.0 || u == 0.0 {
            return; // A = 0, B0 = 0: nothing moves.
        }
        let key = (u.to_bits(), dt.to_bits());
        let fresh = !matches!(self.cache, Some((ku, kd, ..)) if (ku, kd) == key);
        if fresh {
            // Substeps keep |λ| dt_sub ≤ 1 (λ: poles 2πn_c u, 2u/l, √12 u/B),
            // so exp(−A dt_sub) in the Van Loan block stays well scaled; the
            // composition of exact substeps is exact.
            let lam = u
                * (2.0 * std::f64::consts::PI * self.nc)
                    .max(2.0 / self.l)
                    .max(12f64.sqrt() / self.b);
            let n_sub = ((lam * dt).ceil() as usize).max(1);
            let h = dt / n_sub as f64;
            let (a, b0) =
                paper_four_wheel_matrices(u, self.nc, self.n0, self.gq_n0, self.l, self.b);
            let a = Mat6::from_fn(|i, j| a[i][j]);
            let b0 = Vector6::from_column_slice(&b0);
            let (phi, qd) = van_loan6(&a, &(b0 * b0.transpose() * 0.5), h);
            self.cache = Some((key.0, key.1, n_sub, phi, psd_sqrt(&qd)));
        }
        let (_, _, n_sub, phi, f) = self.cache.as_ref().expect("cache set above");
        for _ in 0..*n_sub {
            let xi = Vector6::from_fn(|_, _| self.rng.sample(StandardNormal));
            let x = phi * Vector6::from_column_slice(&self.state) + f * xi;
            self.state.copy_from_slice(x.as_slice());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;
    use rand::SeedableRng;

    #[test]
    fn matrices_are_as_printed() {
        use std::f64::consts::PI;
        let (u, nc, n0, g0, l, b) = (12.0, 0.011, 0.1, 64e-6, 2.305, 1.398);
        let (a, b0) = paper_four_wheel_matrices(u, nc, n0, g0, l, b);
        let w = 2.0 * PI * nc * u;
        let expect = [
            [-w, 0.0, 0.0, 0.0, 0.0, 0.0],
            [-w - 12.0 * u / b, 0.0, 0.0, 0.0, 0.0, 1.0],
            [w + 2.0 * u / l, 0.0, -2.0 * u / l, 0.0, 0.0, 0.0],
            [w + 12.0 * u / b, 2.0 * u / l, 0.0, -2.0 * u / l, 0.0, -1.0],
            [-12.0 * u / b, 0.0, 0.0, 0.0, 0.0, 1.0],
            [
                72.0 * u * u / (b * b),
                0.0,
                0.0,
                0.0,
                -12.0 * u * u / (b * b),
                -6.0 * u / b,
            ],
        ];
        for i in 0..6 {
            for j in 0..6 {
                assert!((a[i][j] - expect[i][j]).abs() < 1e-12, "A[{i}][{j}]");
            }
        }
        let c = 2.0 * PI * n0 * (g0 * u).sqrt();
        assert_eq!(b0, [c, c, -c, -c, 0.0, 0.0]);
    }

    /// Transfer from the noise to each state, H(jω) = (jωI − A)⁻¹ B0, by
    /// complex Gaussian elimination.
    fn freq_response(a: &Mat<6>, b0: &[f64; 6], omega: f64) -> [Complex64; 6] {
        let mut m = [[Complex64::new(0.0, 0.0); 7]; 6];
        for i in 0..6 {
            for j in 0..6 {
                m[i][j] = Complex64::new(-a[i][j], if i == j { omega } else { 0.0 });
            }
            m[i][6] = Complex64::new(b0[i], 0.0);
        }
        for c in 0..6 {
            let p = (c..6)
                .max_by(|&x, &y| m[x][c].norm().total_cmp(&m[y][c].norm()))
                .unwrap();
            m.swap(c, p);
            for r in 0..6 {
                if r != c {
                    let f = m[r][c] / m[c][c];
                    for k in c..7 {
                        let v = m[c][k];
                        m[r][k] -= f * v;
                    }
                }
            }
        }
        let mut x = [Complex64::new(0.0, 0.0); 6];
        for i in 0..6 {
            x[i] = m[i][6] / m[i][i];
        }
        x
    }

    #[test]
    fn printed_filters_are_pade_delays() {
        // Q2/Q1 = Padé(2,2) of e^{-jωB/u}; Q3/Q1 = Q4/Q2 = Padé(1,1) of e^{-jωl/u}.
        let (u, l, b) = (15.0, 2.305, 1.398);
        let (a, b0) = paper_four_wheel_matrices(u, 0.011, 0.1, 64e-6, l, b);
        for &f in &[0.05, 0.5, 2.0, 8.0, 30.0] {
            let w = 2.0 * std::f64::consts::PI * f;
            let h = freq_response(&a, &b0, w);
            let s = Complex64::new(0.0, w);
            let t = b / u;
            let pade22 = (1.0 - s * t / 2.0 + s * s * t * t / 12.0)
                / (1.0 + s * t / 2.0 + s * s * t * t / 12.0);
            let tau = l / u;
            let pade11 = (1.0 - s * tau / 2.0) / (1.0 + s * tau / 2.0);
            assert!((h[1] / h[0] - pade22).norm() < 1e-9, "f {f}");
            assert!((h[2] / h[0] - pade11).norm() < 1e-9, "f {f}");
            assert!((h[3] / h[1] - pade11).norm() < 1e-9, "f {f}");
            // All-pass: same magnitude at every wheel.
            for k in 1..4 {
                assert!((h[k].norm() / h[0].norm() - 1.0).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn invariant_q2_equals_q1_plus_x1_holds_in_simulation() {
        let rng = ChaCha8Rng::seed_from_u64(5);
        let mut m = PaperFourWheel::new(0.011, 0.1, 256e-6, 2.305, 1.398, rng);
        let mut max_dev: f64 = 0.0;
        let mut max_q: f64 = 0.0;
        for k in 0..20000 {
            let u = 1.0 + 0.002 * k as f64; // accelerating: Φ recomputed each step
            m.step(1e-3, u);
            let s = m.state();
            max_dev = max_dev.max((s[1] - s[0] - s[4]).abs());
            max_q = max_q.max(s[0].abs());
        }
        assert!(max_q > 1e-3);
        eprintln!("invariant |q2 - q1 - x1| max {max_dev:e} m (max |q1| {max_q:e} m)");
        assert!(max_dev < 1e-9 * max_q, "invariant drift {max_dev}");
    }
}

//! Field building blocks: 2D polar solutions for the PM field and the armature
//! current sheet (slotless, outer rotor), the slot relative permeance and the
//! eccentricity permeance correction.
//!
//! Regions (scalar potential, `H = −∇φ`, iron with μ = ∞ at `r < r_s` and `r > R_r`):
//! air `r_s < r < R_m` (μ0) and magnets `R_m < r < R_r` (μ0 μ_r, `B = μ0 μ_r H + μ0 M`).
//!
//! **PM field** (Zhu, Howe & Chan, IEEE Trans. Magn. 38(1) 2002, the outer-rotor case,
//! radial magnetisation): `M_r(α_r) = Σ_n M_n cos(n p α_r)`, n odd,
//! `μ0 M_n = (4 B_r/(π n)) sin(n π α_p/2)`. Per order ν = n p the potential is
//! `φ_I = M_n R_m A [(x/ρ_s)^ν − (ρ_s/x)^ν] cos να_r` in air and
//! `φ_II = M_n R_m {B [(x/ρ_r)^ν − (ρ_r/x)^ν] + c [x − ρ_r (x/ρ_r)^ν]} cos να_r`
//! in the magnets, `x = r/R_m`, `ρ_s = r_s/R_m`, `ρ_r = R_r/R_m`, `c = 1/(μ_r(1 − ν²))`
//! (particular solution of `∇²φ = M_r/(μ_r r)`). A, B follow from continuity of φ
//! and of `B_r` at `R_m`. In air:
//! `B_r = −μ0 M_n A (ν/x)[(x/ρ_s)^ν + (ρ_s/x)^ν] cos να_r`,
//! `B_t =  μ0 M_n A (ν/x)[(x/ρ_s)^ν − (ρ_s/x)^ν] sin να_r` (zero on the iron at r_s).
//!
//! **Armature field**: the winding is a current sheet `K_z = −(1/r_s) dF/dα` on the
//! stator surface, F the MMF [A]. Per order ν: `φ_I(r_s) = F`, `φ_II(R_r) = 0`,
//! φ and `μ H_r` continuous at R_m. With `a = ρ_s^ν (1 − κ)/[(ρ_s^−ν + ρ_s^ν) + κ(ρ_s^−ν − ρ_s^ν)]`,
//! `κ = μ_r coth(ν ln ρ_r)`: `B_r(r_s) = μ0 ν (1 − 2a)/r_s · F` (→ μ0 F/δ for a thin gap)
//! and `B_t(r_s) = μ0 K_z` (Ampère, independent of the gap).
//!
//! **Slotting** (Zhu & Howe, IEEE Trans. Magn. 29(1) 1993, part III; Carter):
//! relative permeance of one slot opening b_o, a cosine dip
//! `λ = 1 − β − β cos(π x/w)` for `|x| < w`, 1 elsewhere (x arc length at r_s from
//! the slot centre), depth from the conformal map, `β = ½[1 − 1/√(1 + (b_o/(2δ))²)]`
//! (Freeman/Zhu–Howe, δ the effective gap), half-width `w = γδ/(2β)` chosen so
//! that the mean permeance equals Carter's `1/K_c = 1 − γδ/τ`,
//! `γ = (4/π)[h atan h − ln √(1 + h²)]`, `h = b_o/(2δ)`. (Zhu–Howe take
//! w = 0.8 b_o, which for b_o/δ = 0.62 carries only 0.38 of Carter's flux deficit;
//! both widths agree for b_o/δ ≈ 3.) Fourier series over the slot pitch τ = 2π r_s/Q_s:
//! `Λ_0 = 1 − 2βw/τ = 1/K_c`, `Λ_k = (2β/(π k)) sin(π u_k)/(u_k² − 1)`, `u_k = 2k w/τ`.
//!
//! **Eccentricity** (four-hub EV paper, eqs. 21–23): `1/(1 − ε cos x) =
//! Σ_k c_k cos(k x)`, `c_0 = 1/√(1−ε²)`, `c_k = 2 b^k/√(1−ε²)`, `b = ε/(1 + √(1−ε²))`
//! (= (1 − √(1−ε²))/ε); the paper keeps k ≤ 1.
//!
//! Left out: iron saturation and finite iron permeability, end effects (2D),
//! field inside the slots, tangential field from slotting (the relative permeance
//! is real), magnet eddy currents.

use std::f64::consts::PI;

/// Vacuum permeability μ0 [H/m] (CODATA 2018).
pub(crate) const MU0: f64 = 1.256_637_062_12e-6;

/// PM field of one harmonic at radius r in the air gap: returns
/// `(b_r, b_t)` with `B_r = b_r cos(ν α_r)`, `B_t = b_t sin(ν α_r)`, α_r measured
/// from the centre of a pole magnetised radially outward.
///
/// `n` odd harmonic number (ν = n p); radii r_s < r ≤ R_m < R_r.
#[allow(clippy::too_many_arguments)]
pub(crate) fn pm_harmonic_at(
    n: usize,
    pole_pairs: usize,
    remanence: f64,
    pole_arc_ratio: f64,
    mu_r: f64,
    r_s: f64,
    r_m: f64,
    r_r: f64,
    r: f64,
) -> (f64, f64) {
    let nn = n as f64;
    let nu = (n * pole_pairs) as f64;
    let mu0_m_n = 4.0 * remanence / (PI * nn) * (nn * PI * pole_arc_ratio / 2.0).sin();
    let rho_s = r_s / r_m;
    let rho_r = r_r / r_m;
    let c = 1.0 / (mu_r * (1.0 - nu * nu));
    let ps = rho_s.powf(nu); // ρ_s^ν < 1
    let pr = rho_r.powf(nu); // ρ_r^ν > 1
    let s_i = 1.0 / ps - ps;
    let d_i = nu * (1.0 / ps + ps);
    let s_ii = 1.0 / pr - pr;
    let d_ii = nu * (1.0 / pr + pr);
    let rho_r_1mnu = rho_r / pr;
    let r3 = c * (1.0 - rho_r_1mnu);
    let r4 = 1.0 - mu_r * c * (1.0 - nu * rho_r_1mnu);
    let det = s_i * mu_r * d_ii - s_ii * d_i;
    let a = (r3 * mu_r * d_ii + s_ii * r4) / det;
    let x = r / r_m;
    let up = (x / rho_s).powf(nu);
    let dn = (rho_s / x).powf(nu);
    (
        -mu0_m_n * a * (nu / x) * (up + dn),
        mu0_m_n * a * (nu / x) * (up - dn),
    )
}

/// Armature radial transfer at the stator surface: `B_r(r_s) = t · F` for an
/// MMF harmonic of order ν ≥ 1 [T/A].
pub(crate) fn armature_radial_transfer(nu: usize, mu_r: f64, r_s: f64, r_m: f64, r_r: f64) -> f64 {
    let nu = nu as f64;
    let rho_s = r_s / r_m;
    let rho_r = r_r / r_m;
    let q = rho_s.powf(nu);
    let p = 1.0 / q;
    let kappa = mu_r / (nu * rho_r.ln()).tanh();
    let a = q * (1.0 - kappa) / ((p + q) + kappa * (p - q));
    MU0 * nu * (1.0 - 2.0 * a) / r_s
}

/// Relative permeance of the slotted stator surface, real Fourier series
/// `λ(α) = Λ_0 + Σ_k Λ_k cos(k Q_s (α − α_slot))` with a slot centre at α_slot.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SlotPermeance {
    /// Carter-type depth of the flux dip β.
    pub beta: f64,
    /// Half-width w of the dip [m].
    pub width: f64,
    /// Coefficients Λ_0..Λ_K (index = k).
    pub coeffs: Vec<f64>,
}

impl SlotPermeance {
    /// Coefficients for slot opening `b_o`, slot pitch `tau` (arc at r_s) and effective gap `delta`.
    pub fn new(b_o: f64, tau: f64, delta: f64, harmonics: usize) -> Self {
        let beta = carter_beta(b_o, delta);
        let width = slot_dip_half_width(b_o, delta);
        let mut coeffs = Vec::with_capacity(harmonics + 1);
        coeffs.push(1.0 - 2.0 * beta * width / tau);
        for k in 1..=harmonics {
            let kf = k as f64;
            let u = 2.0 * kf * width / tau;
            let ratio = if (u - 1.0).abs() < 1e-7 {
                -PI / 2.0
            } else {
                (PI * u).sin() / (u * u - 1.0)
            };
            coeffs.push(2.0 * beta / (PI * kf) * ratio);
        }
        Self {
            beta,
            width,
            coeffs,
        }
    }

    /// The dip shape itself (not the series) at arc distance `x` from a slot centre.
    #[cfg(test)]
    pub fn shape(&self, x: f64, tau: f64) -> f64 {
        let xr = x - tau * (x / tau).round();
        if xr.abs() < self.width {
            1.0 - self.beta - self.beta * (PI * xr / self.width).cos()
        } else {
            1.0
        }
    }
}

/// Depth parameter β of the flux dip opposite a slot opening (conformal map).
pub(crate) fn carter_beta(b_o: f64, delta: f64) -> f64 {
    let h = b_o / (2.0 * delta);
    0.5 * (1.0 - 1.0 / (1.0 + h * h).sqrt())
}

/// Half-width w of the cosine dip that carries Carter's flux deficit γδ (2βw = γδ).
pub(crate) fn slot_dip_half_width(b_o: f64, delta: f64) -> f64 {
    let h = b_o / (2.0 * delta);
    let gamma = 4.0 / PI * (h * h.atan() - (1.0 + h * h).sqrt().ln());
    gamma * delta / (2.0 * carter_beta(b_o, delta))
}

/// Carter factor of the slotted surface (classical formula) for comparison with Λ_0.
pub(crate) fn carter_factor(b_o: f64, tau: f64, delta: f64) -> f64 {
    let h = b_o / (2.0 * delta);
    let gamma = 4.0 / PI * (h * h.atan() - (1.0 + h * h).sqrt().ln());
    tau / (tau - gamma * delta)
}

/// Coefficients c_0..c_K of `1/(1 − ε cos x) ≈ Σ_k c_k cos(k x)` (exact series
/// truncated after K). Requires |ε| < 1.
pub(crate) fn eccentricity_coeffs(eps: f64, orders: usize) -> Vec<f64> {
    let s = (1.0 - eps * eps).sqrt();
    let b = eps / (1.0 + s);
    let mut c = Vec::with_capacity(orders + 1);
    c.push(1.0 / s);
    let mut bk = 1.0;
    for _ in 1..=orders {
        bk *= b;
        c.push(2.0 * bk / s);
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One-dimensional magnetic circuit: flux density under a magnet of thickness h
    /// behind a gap g0 is `B_r h/μ_r / (g0 + h/μ_r)`; harmonic n of the pole-arc
    /// square wave carries `(4/(π n)) sin(n π α_p/2)`.
    #[test]
    fn pm_field_tends_to_the_1d_circuit_for_a_large_radius() {
        let (br, ap, mur, g0, h) = (1.2, 0.86, 1.05, 0.001, 0.004);
        let one_d = br * (h / mur) / (g0 + h / mur);
        for n in [1usize, 3, 5] {
            let square = 4.0 / (PI * n as f64) * (n as f64 * PI * ap / 2.0).sin();
            // p = 16 poles pairs on a 200 m radius: pole pitch ≫ gap, so the 2D field is 1D.
            let r_s = 200.0;
            let (b_r, b_t) = pm_harmonic_at(n, 16, br, ap, mur, r_s, r_s + g0, r_s + g0 + h, r_s);
            let expect = one_d * square;
            assert!(
                (b_r - expect).abs() < 1e-4 * expect.abs(),
                "n={n}: {b_r} vs {expect}"
            );
            assert!(
                b_t.abs() < 1e-12,
                "tangential PM field must vanish on the iron surface"
            );
        }
    }

    /// Finite-volume solution of the radial problem `(r(μφ' − μ0 M))' − μ ν² φ/r = 0`
    /// for the cos(να) component on `r_s ≤ r ≤ R_r` with φ(r_s) = `phi_s`,
    /// φ(R_r) = 0, μ = μ0 in air, μ0 μ_r in the magnets (r > R_m), M in the magnets.
    /// Returns (r, φ) on the nodes.
    #[allow(clippy::too_many_arguments)]
    fn radial_fv(
        nu: f64,
        mu_r: f64,
        m: f64,
        phi_s: f64,
        r_s: f64,
        r_m: f64,
        r_r: f64,
        n: usize,
    ) -> (Vec<f64>, Vec<f64>) {
        let h = (r_r - r_s) / n as f64;
        let r: Vec<f64> = (0..=n).map(|i| r_s + i as f64 * h).collect();
        let mu_at = |x: f64| if x > r_m { MU0 * mu_r } else { MU0 };
        let m_at = |x: f64| if x > r_m { m } else { 0.0 };
        // Tridiagonal system for interior nodes 1..n−1.
        let (mut a, mut b, mut c, mut d) = (
            vec![0.0; n + 1],
            vec![0.0; n + 1],
            vec![0.0; n + 1],
            vec![0.0; n + 1],
        );
        for i in 1..n {
            let (rp, rm) = (r[i] + h / 2.0, r[i] - h / 2.0);
            let (mp, mm) = (mu_at(rp), mu_at(rm));
            let mu_i = 0.5 * (mp + mm);
            a[i] = rm * mm / (h * h);
            c[i] = rp * mp / (h * h);
            b[i] = -(a[i] + c[i]) - mu_i * nu * nu / r[i];
            d[i] = MU0 * (rp * m_at(rp) - rm * m_at(rm)) / h;
        }
        // Dirichlet ends.
        d[1] -= a[1] * phi_s;
        let mut phi = vec![0.0; n + 1];
        phi[0] = phi_s;
        // Thomas algorithm.
        let (mut cp, mut dp) = (vec![0.0; n + 1], vec![0.0; n + 1]);
        cp[1] = c[1] / b[1];
        dp[1] = d[1] / b[1];
        for i in 2..n {
            let den = b[i] - a[i] * cp[i - 1];
            cp[i] = c[i] / den;
            dp[i] = (d[i] - a[i] * dp[i - 1]) / den;
        }
        phi[n - 1] = dp[n - 1];
        for i in (1..n - 1).rev() {
            phi[i] = dp[i] - cp[i] * phi[i + 1];
        }
        (r, phi)
    }

    #[test]
    fn polar_solutions_match_a_finite_volume_solution() {
        let (r_s, r_m, r_r, mu_r, br) = (0.1765, 0.1775, 0.1815, 1.05, 1.16928);
        let n_fv = 40_000; // node spacing 0.125 µm; the interface R_m falls on a node
        for n in [1usize, 3, 7] {
            let nu = (16 * n) as f64;
            let b_m = 4.0 * br / (PI * n as f64) * (n as f64 * PI * 0.86 / 2.0).sin();
            let (r, phi) = radial_fv(nu, mu_r, b_m / MU0, 0.0, r_s, r_m, r_r, n_fv);
            let h = r[1] - r[0];
            let br_fv = -MU0 * (-3.0 * phi[0] + 4.0 * phi[1] - phi[2]) / (2.0 * h);
            let (br_an, _) = pm_harmonic_at(n, 16, br, 0.86, mu_r, r_s, r_m, r_r, r_s);
            assert!(
                (br_fv - br_an).abs() < 1e-6 * br_an.abs(),
                "n={n}: FV {br_fv} vs {br_an}"
            );
            // Tangential component at mid-gap: B_t = μ0 ν φ/r (coefficient of sin να).
            let i_mid = n_fv / 10;
            let bt_fv = MU0 * nu * phi[i_mid] / r[i_mid];
            let (_, bt_an) = pm_harmonic_at(n, 16, br, 0.86, mu_r, r_s, r_m, r_r, r[i_mid]);
            assert!(
                (bt_fv - bt_an).abs() < 1e-6 * b_m.abs(),
                "n={n}: FV {bt_fv} vs {bt_an}"
            );
            assert!(bt_an.abs() > 1e-4);
        }
        for nu in [4usize, 16, 52, 200] {
            let (r, phi) = radial_fv(nu as f64, mu_r, 0.0, 1.0, r_s, r_m, r_r, n_fv);
            let h = r[1] - r[0];
            let br_fv = -MU0 * (-3.0 * phi[0] + 4.0 * phi[1] - phi[2]) / (2.0 * h);
            let t = armature_radial_transfer(nu, mu_r, r_s, r_m, r_r);
            assert!((br_fv - t).abs() < 1e-6 * t, "ν={nu}: FV {br_fv} vs {t}");
        }
    }

    #[test]
    fn armature_transfer_tends_to_mmf_over_gap() {
        let (g0, h, mur) = (0.001, 0.004, 1.05);
        let r_s = 100.0;
        let t = armature_radial_transfer(16, mur, r_s, r_s + g0, r_s + g0 + h);
        let expect = MU0 / (g0 + h / mur);
        assert!((t - expect).abs() < 1e-4 * expect, "{t} vs {expect}");
    }

    #[test]
    fn slot_series_reproduces_the_dip_shape_and_carter() {
        let (b_o, tau, delta) = (0.003, 2.0 * PI * 0.1765 / 36.0, 0.001 + 0.004 / 1.05);
        let sp = SlotPermeance::new(b_o, tau, delta, 400);
        // Independent Fourier coefficients of the shape by a fine midpoint rule.
        let n = 200_000;
        for k in 0..5usize {
            let mut acc = 0.0;
            for i in 0..n {
                let x = -tau / 2.0 + (i as f64 + 0.5) * tau / n as f64;
                acc += sp.shape(x, tau) * (2.0 * PI * k as f64 * x / tau).cos();
            }
            let num = acc / n as f64 * if k == 0 { 1.0 } else { 2.0 };
            assert!(
                (num - sp.coeffs[k]).abs() < 1e-8,
                "k={k}: {num} vs {}",
                sp.coeffs[k]
            );
        }
        // Series value at the slot centre and mid-tooth.
        let eval = |x: f64| {
            sp.coeffs
                .iter()
                .enumerate()
                .map(|(k, c)| c * (2.0 * PI * k as f64 * x / tau).cos())
                .sum::<f64>()
        };
        assert!((eval(0.0) - (1.0 - 2.0 * sp.beta)).abs() < 1e-4);
        assert!((eval(tau / 2.0) - 1.0).abs() < 1e-4);
        // Mean permeance equals 1/K_c of the classical Carter formula.
        let kc = carter_factor(b_o, tau, delta);
        assert!(
            (sp.coeffs[0] - 1.0 / kc).abs() < 1e-14,
            "{} vs {}",
            sp.coeffs[0],
            1.0 / kc
        );
        // For a wide opening the Carter width approaches the Zhu–Howe 0.8 b_o.
        let wide = slot_dip_half_width(6.0 * delta, delta);
        assert!(
            (wide / (6.0 * delta) - 0.8).abs() < 0.08,
            "{}",
            wide / (6.0 * delta)
        );
    }

    #[test]
    fn eccentricity_series_matches_paper_and_exact_function() {
        let eps = 0.3;
        let c = eccentricity_coeffs(eps, 1);
        let s = (1.0f64 - eps * eps).sqrt();
        // Eq. 22 as printed.
        assert!((c[0] - 1.0 / s).abs() < 1e-15);
        assert!((c[1] - 2.0 / s * (1.0 - s) / eps).abs() < 1e-15);
        let c = eccentricity_coeffs(eps, 60);
        for x in [0.0, 0.7, 2.0, PI] {
            let v: f64 = c
                .iter()
                .enumerate()
                .map(|(k, ck)| ck * (k as f64 * x).cos())
                .sum();
            assert!((v - 1.0 / (1.0 - eps * x.cos())).abs() < 1e-12);
        }
        let c0 = eccentricity_coeffs(0.0, 3);
        assert_eq!(c0, vec![1.0, 0.0, 0.0, 0.0]);
    }
}

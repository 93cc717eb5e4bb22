//! Small dense linear algebra used by the road generators: the matrix
//! exponential (Padé(6,6) with scaling and squaring, Higham, *Functions of
//! Matrices*, SIAM 2008, §10.3), Van Loan's exact discretization of a linear
//! stochastic differential equation (C. F. Van Loan, "Computing integrals
//! involving the matrix exponential", IEEE TAC 23(3), 1978) and a
//! rank-tolerant Cholesky factor of a positive semi-definite matrix.
//!
//! Fixed-size arrays (`[[f64; N]; N]`) keep everything on the stack; the
//! sizes used are 6 (road state) and 12 (Van Loan block matrix).

// Index loops mirror the textbook formulas of dense linear algebra.
#![allow(clippy::needless_range_loop)]

pub(crate) type Mat<const N: usize> = [[f64; N]; N];

pub(crate) fn identity<const N: usize>() -> Mat<N> {
    let mut m = [[0.0; N]; N];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

pub(crate) fn matmul<const N: usize>(a: &Mat<N>, b: &Mat<N>) -> Mat<N> {
    let mut c = [[0.0; N]; N];
    for i in 0..N {
        for k in 0..N {
            let aik = a[i][k];
            if aik == 0.0 {
                continue;
            }
            for j in 0..N {
                c[i][j] += aik * b[k][j];
            }
        }
    }
    c
}

pub(crate) fn matvec<const N: usize>(a: &Mat<N>, x: &[f64; N]) -> [f64; N] {
    let mut y = [0.0; N];
    for i in 0..N {
        let mut acc = 0.0;
        for j in 0..N {
            acc += a[i][j] * x[j];
        }
        y[i] = acc;
    }
    y
}

#[cfg(test)]
pub(crate) fn transpose<const N: usize>(a: &Mat<N>) -> Mat<N> {
    let mut t = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            t[j][i] = a[i][j];
        }
    }
    t
}

/// Maximum absolute column sum.
fn norm1<const N: usize>(a: &Mat<N>) -> f64 {
    (0..N)
        .map(|j| (0..N).map(|i| a[i][j].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Solves `D X = R` for `X` by Gaussian elimination with partial pivoting.
/// `D` is the Padé denominator, which is well conditioned after scaling.
fn solve<const N: usize>(mut d: Mat<N>, mut r: Mat<N>) -> Mat<N> {
    for col in 0..N {
        let mut piv = col;
        for row in col + 1..N {
            if d[row][col].abs() > d[piv][col].abs() {
                piv = row;
            }
        }
        d.swap(col, piv);
        r.swap(col, piv);
        let p = d[col][col];
        for row in col + 1..N {
            let f = d[row][col] / p;
            if f == 0.0 {
                continue;
            }
            for j in col..N {
                d[row][j] -= f * d[col][j];
            }
            for j in 0..N {
                r[row][j] -= f * r[col][j];
            }
        }
    }
    for col in (0..N).rev() {
        let p = d[col][col];
        for j in 0..N {
            r[col][j] /= p;
        }
        for row in 0..col {
            let f = d[row][col];
            if f == 0.0 {
                continue;
            }
            for j in 0..N {
                r[row][j] -= f * r[col][j];
            }
        }
    }
    r
}

/// `exp(a)` by the diagonal Padé(6,6) approximant with scaling and squaring:
/// the argument is scaled by `2^-s` so that its 1-norm is at most 1/2, where
/// the Padé(6,6) truncation error is below 1e-16 relative.
pub(crate) fn expm<const N: usize>(a: &Mat<N>) -> Mat<N> {
    let nrm = norm1(a);
    let mut s = 0i32;
    if nrm > 0.5 {
        s = (nrm / 0.5).log2().ceil() as i32;
    }
    let scale = 0.5f64.powi(s);
    let mut x = *a;
    for row in x.iter_mut() {
        for v in row.iter_mut() {
            *v *= scale;
        }
    }
    // Padé coefficients c_k = (2p-k)! p! / ((2p)! k! (p-k)!), p = 6.
    const P: usize = 6;
    let mut c = [0.0; P + 1];
    c[0] = 1.0;
    for k in 1..=P {
        c[k] = c[k - 1] * (P - k + 1) as f64 / (k as f64 * (2 * P - k + 1) as f64);
    }
    let mut num = identity::<N>();
    let mut den = identity::<N>();
    let mut pw = identity::<N>();
    for (k, &ck) in c.iter().enumerate().skip(1) {
        pw = matmul(&pw, &x);
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        for i in 0..N {
            for j in 0..N {
                num[i][j] += ck * pw[i][j];
                den[i][j] += sign * ck * pw[i][j];
            }
        }
    }
    let mut e = solve(den, num);
    for _ in 0..s {
        e = matmul(&e, &e);
    }
    e
}

/// Exact discretization of `dx = A x dt + dη`, `E[dη dηᵀ] = G dt`, over a step
/// `dt` with `A` and `G` constant over the step: returns `(Φ, Q_d)` with
/// `Φ = exp(A dt)` and `Q_d = ∫₀^dt exp(Aτ) G exp(Aᵀτ) dτ`, from
/// `exp([[−A, G], [0, Aᵀ]] dt) = [[·, F₁₂], [0, F₂₂]]`, `Φ = F₂₂ᵀ`,
/// `Q_d = Φ F₁₂` (Van Loan 1978, Theorem 1).
pub(crate) fn van_loan6(a: &Mat<6>, g: &Mat<6>, dt: f64) -> (Mat<6>, Mat<6>) {
    let mut m: Mat<12> = [[0.0; 12]; 12];
    for i in 0..6 {
        for j in 0..6 {
            m[i][j] = -a[i][j] * dt;
            m[i][j + 6] = g[i][j] * dt;
            m[i + 6][j + 6] = a[j][i] * dt;
        }
    }
    let f = expm(&m);
    let mut phi = [[0.0; 6]; 6];
    let mut f12 = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..6 {
            phi[i][j] = f[j + 6][i + 6];
            f12[i][j] = f[i][j + 6];
        }
    }
    let mut qd = matmul(&phi, &f12);
    // Symmetrize against rounding.
    for i in 0..6 {
        for j in 0..i {
            let v = 0.5 * (qd[i][j] + qd[j][i]);
            qd[i][j] = v;
            qd[j][i] = v;
        }
    }
    (phi, qd)
}

/// Lower-triangular `L` with `L Lᵀ = Q` for a symmetric positive
/// semi-definite `Q`. A pivot at or below `1e-13 × max diag(Q)` (a direction
/// that carries no variance, up to rounding) gives a zero column instead of a
/// square root of a rounding error, so rank-deficient covariances (such as
/// those of states bound by an exact invariant) factor without NaN.
pub(crate) fn psd_cholesky<const N: usize>(q: &Mat<N>) -> Mat<N> {
    let maxdiag = (0..N).map(|i| q[i][i].abs()).fold(0.0, f64::max);
    let tol = 1e-13 * maxdiag;
    let mut l = [[0.0; N]; N];
    for j in 0..N {
        let mut d = q[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if d <= tol {
            continue; // column stays zero
        }
        let ljj = d.sqrt();
        l[j][j] = ljj;
        for i in j + 1..N {
            let mut v = 0.5 * (q[i][j] + q[j][i]);
            for k in 0..j {
                v -= l[i][k] * l[j][k];
            }
            l[i][j] = v / ljj;
        }
    }
    l
}

/// Reference `exp(a)` by a plain Taylor series with scaling and squaring
/// (norm scaled below 1/8, series summed until the terms vanish), used to
/// test the Padé implementation.
#[cfg(test)]
pub(crate) fn expm_taylor_reference<const N: usize>(a: &Mat<N>) -> Mat<N> {
    let nrm = norm1(a);
    let s = if nrm > 0.125 {
        (nrm / 0.125).log2().ceil() as i32
    } else {
        0
    };
    let scale = 0.5f64.powi(s);
    let mut x = *a;
    for row in x.iter_mut() {
        for v in row.iter_mut() {
            *v *= scale;
        }
    }
    let mut sum = identity::<N>();
    let mut term = identity::<N>();
    for k in 1..40 {
        term = matmul(&term, &x);
        for row in term.iter_mut() {
            for v in row.iter_mut() {
                *v /= k as f64;
            }
        }
        for i in 0..N {
            for j in 0..N {
                sum[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..s {
        sum = matmul(&sum, &sum);
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    fn max_abs_diff<const N: usize>(a: &Mat<N>, b: &Mat<N>) -> f64 {
        let mut m: f64 = 0.0;
        for i in 0..N {
            for j in 0..N {
                m = m.max((a[i][j] - b[i][j]).abs());
            }
        }
        m
    }

    fn test_matrix() -> Mat<6> {
        // Non-normal, mixed scales, complex eigenvalues (a road-like system).
        let mut a = [[0.0; 6]; 6];
        let vals = [
            [-0.7, 0.0, 0.0, 0.0, 0.0, 0.0],
            [-9.3, 0.0, 0.0, 0.0, 0.0, 1.0],
            [8.2, 0.0, -8.6, 0.0, 0.0, 0.0],
            [9.3, 8.6, 0.0, -8.6, 0.0, -1.0],
            [-8.6, 0.0, 0.0, 0.0, 0.0, 1.0],
            [368.0, 0.0, 0.0, 0.0, -61.0, -12.9],
        ];
        for i in 0..6 {
            for j in 0..6 {
                a[i][j] = vals[i][j];
            }
        }
        a
    }

    #[test]
    fn expm_matches_taylor_reference() {
        let a = test_matrix();
        for &dt in &[1e-5, 1e-3, 0.05, 0.4] {
            let mut x = a;
            for row in x.iter_mut() {
                for v in row.iter_mut() {
                    *v *= dt;
                }
            }
            let p = expm(&x);
            let t = expm_taylor_reference(&x);
            let scale = t.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(
                max_abs_diff(&p, &t) <= 1e-12 * scale.max(1.0),
                "dt {dt}: diff {}",
                max_abs_diff(&p, &t)
            );
        }
    }

    #[test]
    fn expm_of_rotation_generator_is_rotation() {
        // exp([[0, -w], [w, 0]] t) = [[cos, -sin], [sin, cos]] (closed form).
        let w = 7.3;
        let t = 1.9;
        let a: Mat<2> = [[0.0, -w * t], [w * t, 0.0]];
        let e = expm(&a);
        let (s, c) = (w * t).sin_cos();
        let r: Mat<2> = [[c, -s], [s, c]];
        assert!(max_abs_diff(&e, &r) < 1e-13);
    }

    #[test]
    fn van_loan_matches_scalar_ou_closed_form() {
        // Diagonal A = -a_i, G = diag(g_i): Φ = e^{-a dt}, Qd = g (1 - e^{-2 a dt}) / (2 a).
        let av = [0.1, 1.0, 3.0, 10.0, 40.0, 0.01];
        let gv = [1.0, 2.0, 0.5, 3.0, 7.0, 0.2];
        let mut a = [[0.0; 6]; 6];
        let mut g = [[0.0; 6]; 6];
        for i in 0..6 {
            a[i][i] = -av[i];
            g[i][i] = gv[i];
        }
        for &dt in &[1e-4, 0.01, 0.3] {
            let (phi, qd) = van_loan6(&a, &g, dt);
            for i in 0..6 {
                let phi_ref = (-av[i] * dt).exp();
                let q_ref = gv[i] * -(-2.0 * av[i] * dt).exp_m1() / (2.0 * av[i]);
                assert!((phi[i][i] - phi_ref).abs() < 1e-14, "phi {i} {dt}");
                assert!(
                    (qd[i][i] - q_ref).abs() < 1e-12 * q_ref,
                    "qd {i} {dt}: {} vs {}",
                    qd[i][i],
                    q_ref
                );
            }
        }
    }

    #[test]
    fn van_loan_matches_quadrature_for_coupled_system() {
        // Q_d = ∫ e^{Aτ} G e^{Aᵀτ} dτ by composite Simpson with the Taylor
        // reference exponential (an independent route).
        let a = test_matrix();
        let mut b = [0.0; 6];
        b[0] = 1.3;
        b[1] = 1.3;
        b[2] = -1.3;
        b[3] = -1.3;
        let mut g = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                g[i][j] = 0.5 * b[i] * b[j];
            }
        }
        let dt = 0.02;
        let (phi, qd) = van_loan6(&a, &g, dt);
        let n = 200;
        let h = dt / n as f64;
        let mut acc = [[0.0; 6]; 6];
        for k in 0..=n {
            let w = if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let mut x = a;
            for row in x.iter_mut() {
                for v in row.iter_mut() {
                    *v *= k as f64 * h;
                }
            }
            let e = expm_taylor_reference(&x);
            let f = matmul(&matmul(&e, &g), &transpose(&e));
            for i in 0..6 {
                for j in 0..6 {
                    acc[i][j] += w * f[i][j] * h / 3.0;
                }
            }
        }
        let scale = acc.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(
            max_abs_diff(&qd, &acc) < 1e-9 * scale,
            "{}",
            max_abs_diff(&qd, &acc)
        );
        let mut x = a;
        for row in x.iter_mut() {
            for v in row.iter_mut() {
                *v *= dt;
            }
        }
        assert!(max_abs_diff(&phi, &expm_taylor_reference(&x)) < 1e-12);
    }

    #[test]
    fn psd_cholesky_reconstructs_rank_deficient_matrix() {
        // Q = V Vᵀ with V 6×4 (rank 4).
        let v = [
            [1.0, 0.2, 0.0, 0.3],
            [1.0, 0.2, 0.0, 0.3],
            [0.5, -1.0, 2.0, 0.0],
            [0.0, 0.0, 1.0, 1.0],
            [-0.4, 0.7, 0.1, 0.0],
            [0.3, 0.3, 0.3, 0.3],
        ];
        let mut q = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                q[i][j] = (0..4).map(|k| v[i][k] * v[j][k]).sum();
            }
        }
        let l = psd_cholesky(&q);
        let r = matmul(&l, &transpose(&l));
        assert!(l.iter().flatten().all(|x| x.is_finite()));
        assert!(max_abs_diff(&q, &r) < 1e-6, "{}", max_abs_diff(&q, &r));
    }
}

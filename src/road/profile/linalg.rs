//! Dense linear algebra of the road generators, on nalgebra: Van Loan's
//! exact discretization of a linear stochastic differential equation
//! (C. F. Van Loan, "Computing integrals involving the matrix exponential",
//! IEEE TAC 23(3), 1978) with nalgebra's matrix exponential (Padé
//! approximant with scaling and squaring, Higham 2005), and a square root of
//! a positive semi-definite covariance from nalgebra's symmetric eigen
//! decomposition.
//!
//! Against the hand-written Padé(6,6) exponential, LU solve and Cholesky
//! factor these replace, Φ and Q_d agree to 1e-12 relative (test
//! `van_loan_matches_the_former_implementation`); the noise factor is a
//! different square root of the same Q_d (`F Fᵀ = Q_d` to 1e-12 relative),
//! so a seeded `paper_four_wheel` road has the same statistics but other
//! sample values than before.

use rapier3d_f64::na::{Matrix6, SMatrix, SymmetricEigen};

/// A 6×6 matrix (road state).
pub(crate) type Mat6 = Matrix6<f64>;

/// Exact discretization of `dx = A x dt + dη`, `E[dη dηᵀ] = G dt`, over a step
/// `dt` with `A` and `G` constant over the step: returns `(Φ, Q_d)` with
/// `Φ = exp(A dt)` and `Q_d = ∫₀^dt exp(Aτ) G exp(Aᵀτ) dτ`, from
/// `exp([[−A, G], [0, Aᵀ]] dt) = [[·, F₁₂], [0, F₂₂]]`, `Φ = F₂₂ᵀ`,
/// `Q_d = Φ F₁₂` (Van Loan 1978, Theorem 1), symmetrized against rounding.
pub(crate) fn van_loan6(a: &Mat6, g: &Mat6, dt: f64) -> (Mat6, Mat6) {
    let mut m = SMatrix::<f64, 12, 12>::zeros();
    m.fixed_view_mut::<6, 6>(0, 0).copy_from(&(-a * dt));
    m.fixed_view_mut::<6, 6>(0, 6).copy_from(&(g * dt));
    m.fixed_view_mut::<6, 6>(6, 6)
        .copy_from(&(a.transpose() * dt));
    let f = m.exp();
    let phi: Mat6 = f.fixed_view::<6, 6>(6, 6).transpose();
    let qd = phi * f.fixed_view::<6, 6>(0, 6);
    (phi, (qd + qd.transpose()) * 0.5)
}

/// `F` with `F Fᵀ = Q` for a symmetric positive semi-definite `Q`:
/// `F = V √Λ` from `Q = V Λ Vᵀ`. Eigenvalues at or below `1e-13 × λ_max`
/// (directions that carry no variance, up to rounding) give zero columns, so
/// rank-deficient covariances (such as those of states bound by an exact
/// invariant) put no noise into their null space.
pub(crate) fn psd_sqrt(q: &Mat6) -> Mat6 {
    let e = SymmetricEigen::new((q + q.transpose()) * 0.5);
    let tol = 1e-13 * e.eigenvalues.max().max(0.0);
    let mut f = e.eigenvectors;
    for (j, &l) in e.eigenvalues.iter().enumerate() {
        let s = if l > tol { l.sqrt() } else { 0.0 };
        f.column_mut(j).scale_mut(s);
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d_f64::na::{Matrix2, Vector6};

    fn rel_diff<const R: usize, const C: usize>(
        a: &SMatrix<f64, R, C>,
        b: &SMatrix<f64, R, C>,
    ) -> f64 {
        (a - b).amax() / b.amax().max(f64::MIN_POSITIVE)
    }

    /// Non-normal, mixed scales, complex eigenvalues (a road-like system).
    fn test_matrix() -> Mat6 {
        Mat6::from_row_slice(&[
            -0.7, 0.0, 0.0, 0.0, 0.0, 0.0, //
            -9.3, 0.0, 0.0, 0.0, 0.0, 1.0, //
            8.2, 0.0, -8.6, 0.0, 0.0, 0.0, //
            9.3, 8.6, 0.0, -8.6, 0.0, -1.0, //
            -8.6, 0.0, 0.0, 0.0, 0.0, 1.0, //
            368.0, 0.0, 0.0, 0.0, -61.0, -12.9,
        ])
    }

    #[test]
    fn expm_of_a_diagonalizable_matrix_matches_its_eigen_decomposition() {
        // A = V D V⁻¹ with real eigenvalues of mixed sign and scale:
        // exp(A) = V exp(D) V⁻¹ (closed form).
        let v = Mat6::from_fn(|i, j| {
            if i == j {
                2.0
            } else {
                ((i * 7 + j * 3) % 5) as f64 * 0.3 - 0.5
            }
        });
        let vi = v.try_inverse().unwrap();
        for dt in [1e-3, 0.05, 0.4, 1.0] {
            let d = Vector6::new(-0.7, -3.0, 0.2, -12.0, 1.5, -40.0) * dt;
            let a = v * Mat6::from_diagonal(&d) * vi;
            let e = v * Mat6::from_diagonal(&d.map(f64::exp)) * vi;
            let r = rel_diff(&a.exp(), &e);
            assert!(r < 1e-12, "dt {dt}: {r:e}");
        }
        // exp([[0, -w], [w, 0]] t) = [[cos, -sin], [sin, cos]].
        let (w, t) = (7.3f64, 1.9);
        let (s, c) = (w * t).sin_cos();
        let r = Matrix2::new(0.0, -w * t, w * t, 0.0).exp() - Matrix2::new(c, -s, s, c);
        assert!(r.amax() < 1e-13, "{:e}", r.amax());
    }

    #[test]
    fn van_loan_matches_scalar_ou_closed_form() {
        // Diagonal A = -a_i, G = diag(g_i): Φ = e^{-a dt}, Qd = g (1 - e^{-2 a dt}) / (2 a).
        let av = [0.1, 1.0, 3.0, 10.0, 40.0, 0.01];
        let gv = [1.0, 2.0, 0.5, 3.0, 7.0, 0.2];
        let a = Mat6::from_diagonal(&Vector6::from_column_slice(&av).map(|x| -x));
        let g = Mat6::from_diagonal(&Vector6::from_column_slice(&gv));
        for &dt in &[1e-4, 0.01, 0.3] {
            let (phi, qd) = van_loan6(&a, &g, dt);
            for i in 0..6 {
                let phi_ref = (-av[i] * dt).exp();
                let q_ref = gv[i] * -(-2.0 * av[i] * dt).exp_m1() / (2.0 * av[i]);
                assert!((phi[(i, i)] - phi_ref).abs() < 1e-14, "phi {i} {dt}");
                assert!(
                    (qd[(i, i)] - q_ref).abs() < 1e-12 * q_ref,
                    "qd {i} {dt}: {} vs {}",
                    qd[(i, i)],
                    q_ref
                );
            }
        }
    }

    #[test]
    fn van_loan_matches_quadrature_for_coupled_system() {
        // Q_d = ∫ e^{Aτ} G e^{Aᵀτ} dτ by composite Simpson (an independent
        // route to the block-exponential identity).
        let a = test_matrix();
        let b = Vector6::new(1.3, 1.3, -1.3, -1.3, 0.0, 0.0);
        let g = b * b.transpose() * 0.5;
        let dt = 0.02;
        let (phi, qd) = van_loan6(&a, &g, dt);
        let n = 200;
        let h = dt / n as f64;
        let mut acc = Mat6::zeros();
        for k in 0..=n {
            let w = crate::math::simpson_weight(k, n);
            let e = (a * (k as f64 * h)).exp();
            acc += e * g * e.transpose() * (w * h / 3.0);
        }
        assert!(rel_diff(&qd, &acc) < 1e-9, "{:e}", rel_diff(&qd, &acc));
        assert!(rel_diff(&phi, &(a * dt).exp()) < 1e-14);
    }

    /// Φ and Q_d of the EV paper's road matrices (u = 20 m/s, G_q(n0) =
    /// 256e-6 m³, a step of 20 ms: |λ|max·dt = 0.99) as the former
    /// hand-written Padé(6,6) + LU implementation computed them.
    const FORMER_DT: f64 = 0.02;
    const FORMER_PHI: [f64; 36] = [
        9.727326382852445e-1,
        0e0,
        0e0,
        0e0,
        0e0,
        0e0,
        -1.3971344920384408e0,
        1e0,
        0e0,
        0e0,
        -2.7802804282437693e-1,
        8.134298876191728e-3,
        3.120182333751669e-1,
        0e0,
        7.067547344594389e-1,
        0e0,
        0e0,
        0e0,
        8.031572040767931e-1,
        2.9324526554057073e-1,
        0e0,
        7.067547344594389e-1,
        2.1001552932671375e-1,
        -4.685874040377052e-3,
        -1.3698671303237124e0,
        0e0,
        0e0,
        0e0,
        7.21971957175689e-1,
        8.134298876192148e-3,
        1.648092354434175e2,
        0e0,
        0e0,
        0e0,
        -1.997777051506357e1,
        2.3748877674232866e-2,
    ];
    const FORMER_QD: [f64; 36] = [
        1.966430068746814e-5,
        5.572395143288881e-7,
        -1.3565313542636307e-5,
        8.678525800092618e-7,
        -1.9107061173139103e-5,
        2.0027315031114082e-3,
        5.572395143288881e-7,
        3.2715030053876367e-6,
        -1.7088309938987241e-6,
        -3.205687721664264e-6,
        2.7142634910589537e-6,
        -3.291924956277328e-4,
        -1.3565313542636307e-5,
        -1.7088309938987241e-6,
        9.936144901014928e-6,
        6.832478603738304e-7,
        1.1856482548737418e-5,
        -1.2185751335739882e-3,
        8.678525800092618e-7,
        -3.205687721664264e-6,
        6.832478603738304e-7,
        3.2698708251860645e-6,
        -4.07354030167372e-6,
        4.6641586976131383e-4,
        -1.9107061173139103e-5,
        2.7142634910589537e-6,
        1.1856482548737418e-5,
        -4.07354030167372e-6,
        2.1821324664198124e-5,
        -2.331923998739151e-3,
        2.0027315031114082e-3,
        -3.291924956277328e-4,
        -1.2185751335739882e-3,
        4.6641586976131383e-4,
        -2.331923998739151e-3,
        2.506345071353572e-1,
    ];

    #[test]
    fn van_loan_matches_the_former_implementation() {
        let (a, b0) =
            super::super::paper::paper_four_wheel_matrices(20.0, 0.011, 0.1, 256e-6, 2.305, 1.398);
        let a = Mat6::from_fn(|i, j| a[i][j]);
        let b = Vector6::from_column_slice(&b0);
        let g = b * b.transpose() * 0.5;
        let (phi, qd) = van_loan6(&a, &g, FORMER_DT);
        let phi_old = Mat6::from_row_slice(&FORMER_PHI);
        let qd_old = Mat6::from_row_slice(&FORMER_QD);
        let (rp, rq) = (rel_diff(&phi, &phi_old), rel_diff(&qd, &qd_old));
        assert!(rp < 1e-12 && rq < 1e-12, "Φ {rp:e}, Q_d {rq:e}");
    }

    #[test]
    fn psd_sqrt_reconstructs_a_rank_deficient_matrix_without_noise_in_its_null_space() {
        // Q = V Vᵀ with V 6×4 (rank 4); rows 0 and 1 equal, so e0 − e1 is a
        // null direction.
        let v = SMatrix::<f64, 6, 4>::from_row_slice(&[
            1.0, 0.2, 0.0, 0.3, //
            1.0, 0.2, 0.0, 0.3, //
            0.5, -1.0, 2.0, 0.0, //
            0.0, 0.0, 1.0, 1.0, //
            -0.4, 0.7, 0.1, 0.0, //
            0.3, 0.3, 0.3, 0.3,
        ]);
        let q = v * v.transpose();
        let f = psd_sqrt(&q);
        assert!(f.iter().all(|x| x.is_finite()));
        let r = rel_diff(&(f * f.transpose()), &q);
        assert!(r < 1e-13, "{r:e}");
        // Two zero columns (rank 4) and no variance along e0 − e1.
        let zero_cols = (0..6).filter(|&j| f.column(j).amax() == 0.0).count();
        assert_eq!(zero_cols, 2);
        let null = (f.row(0) - f.row(1)).amax();
        assert!(null < 1e-14, "{null:e}");
    }
}

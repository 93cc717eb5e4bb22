//! Modal analysis: complex eigen-solution of the first-order system
//! (damping is non-proportional), natural frequency `|λ|/2π`, damping ratio
//! `−Re λ/|λ|`, damped frequency `Im λ/2π`, kinetic-energy share per body and
//! a generated description of the dominant motion. Eigenvalues with
//! `|λ| < 2π·0.01 Hz` are rigid-body (zero-frequency) modes, listed apart.
//! Eigen-solver: faer's general real eigendecomposition of the balanced
//! matrix D⁻¹ A D (Parlett & Reinsch, Numer. Math. 13, 1969, as LAPACK's
//! xGEBAL does before xGEEV: D diagonal with powers of two, so the scaling
//! is exact), eigenvectors mapped back by D. A state matrix mixes the
//! identity block with stiffness over mass (here up to 1e6–1e7 against 1),
//! and faer 0.24's Schur iteration did not terminate on such an unbalanced
//! six-by-six matrix (`tests/modal_balance.rs`) that the balanced form
//! solves in milliseconds.

use super::linearize::LinearModel;
use crate::world::World;
use num_complex::Complex64;
use serde::Serialize;

/// One mode.
#[derive(Clone, Debug, Serialize)]
pub struct Mode {
    pub index: usize,
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    pub damped_frequency_hz: f64,
    pub eigenvalue: [f64; 2],
    pub description: String,
    /// (body, share of kinetic energy), largest first, shares ≥ 0.1 %.
    pub energy_by_body: Vec<(String, f64)>,
    /// Displacement shape in the full DOF space (complex; largest entry 1).
    #[serde(skip)]
    pub shape: Vec<Complex64>,
}

/// Result of a modal analysis.
#[derive(Clone, Debug, Serialize)]
pub struct ModalResult {
    pub modes: Vec<Mode>,
    pub rigid_body_modes: Vec<Mode>,
}

const MOTION: [&str; 6] = [
    "longitudinal (x)",
    "lateral (y)",
    "vertical (z)",
    "roll (rotation about x)",
    "pitch (rotation about y)",
    "yaw (rotation about z)",
];

/// Diagonal balancing of `a` in place (Parlett–Reinsch with powers of two,
/// the diagonal left as it is): returns d with a ← D⁻¹ a D, D = diag(d), so
/// that each row and column of the off-diagonal part have comparable 1-norms.
pub(crate) fn balance(a: &mut faer::Mat<f64>) -> Vec<f64> {
    let n = a.nrows();
    let mut d = vec![1.0f64; n];
    // Each sweep scales row i by 1/f and column i by f where that lowers
    // the sum of the two norms by 5 % or more; a few sweeps converge.
    for _sweep in 0..100 {
        let mut changed = false;
        for i in 0..n {
            let (mut c, mut r) = (0.0f64, 0.0f64);
            for j in 0..n {
                if j != i {
                    c += a[(j, i)].abs();
                    r += a[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 || !(c + r).is_finite() {
                continue;
            }
            let s = c + r;
            let (mut cc, mut rr, mut f) = (c, r, 1.0f64);
            while cc < 0.5 * rr {
                cc *= 2.0;
                rr *= 0.5;
                f *= 2.0;
            }
            while cc >= 2.0 * rr {
                cc *= 0.5;
                rr *= 2.0;
                f *= 0.5;
            }
            if cc + rr < 0.95 * s {
                changed = true;
                d[i] *= f;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
    d
}

/// Eigenvalues and eigenvectors (unit 2-norm columns) of a real square
/// matrix: faer on the balanced matrix, vectors mapped back (file doc).
pub fn eigen(a: &rapier3d_f64::na::DMatrix<f64>) -> Option<(Vec<Complex64>, Vec<Vec<Complex64>>)> {
    let n = a.nrows();
    if a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let d = balance(&mut m);
    let e = m.eigen();
    // faer's kernels may return with dirty upper AVX halves, which would slow
    // the SSE code that runs next on this thread (a run's step check is
    // followed by the sensors and the next step).
    crate::math::clear_simd_upper_state();
    let e = e.ok()?;
    let s = e.S();
    let u = e.U();
    let vals: Vec<Complex64> = (0..n)
        .map(|i| {
            let c = s.column_vector()[i];
            Complex64::new(c.re, c.im)
        })
        .collect();
    let vecs: Vec<Vec<Complex64>> = (0..n)
        .map(|j| {
            let mut v: Vec<Complex64> = (0..n)
                .map(|i| {
                    let c = u[(i, j)];
                    Complex64::new(c.re, c.im) * d[i]
                })
                .collect();
            let norm = v.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
            if norm > 0.0 {
                for c in v.iter_mut() {
                    *c /= norm;
                }
            }
            v
        })
        .collect();
    Some((vals, vecs))
}

/// Modal analysis of a linear model of `w` (the world at the same state).
pub fn modal(w: &World, lm: &LinearModel) -> ModalResult {
    let r = lm.ncoords();
    let a = lm.a_matrix();
    let (vals, vecs) = eigen(&a).unwrap_or_default();
    let n = w.ndofs;
    let mut modes = Vec::new();
    let mut rigid = Vec::new();
    let two_pi = 2.0 * std::f64::consts::PI;
    // One of each conjugate pair: Im λ > 0, or real λ (kept once each).
    for (k, lam) in vals.iter().enumerate() {
        if lam.im < 0.0 {
            continue;
        }
        let z = &vecs[k][..r];
        // Full-space displacement shape.
        let mut q = vec![Complex64::new(0.0, 0.0); n];
        for i in 0..n {
            for (j, zj) in z.iter().enumerate() {
                q[i] += lm.t[(i, j)] * zj;
            }
        }
        let big = q.iter().fold(0.0f64, |m, c| m.max(c.norm()));
        if big > 0.0 {
            // Normalize so that the largest entry is real and 1.
            let pivot = q
                .iter()
                .copied()
                .max_by(|a, b| a.norm().total_cmp(&b.norm()))
                .unwrap();
            for c in q.iter_mut() {
                *c /= pivot;
            }
        }
        let (desc, energy) = describe(w, &q);
        let mag = lam.norm();
        let mode = Mode {
            index: 0,
            frequency_hz: mag / two_pi,
            damping_ratio: if mag > 0.0 { -lam.re / mag } else { 0.0 },
            damped_frequency_hz: lam.im / two_pi,
            eigenvalue: [lam.re, lam.im],
            description: desc,
            energy_by_body: energy,
            shape: q,
        };
        if mag < two_pi * 0.01 {
            rigid.push(mode);
        } else {
            modes.push(mode);
        }
    }
    modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    for (i, m) in modes.iter_mut().enumerate() {
        m.index = i + 1;
    }
    for (i, m) in rigid.iter_mut().enumerate() {
        m.index = i + 1;
    }
    ModalResult {
        modes,
        rigid_body_modes: rigid,
    }
}

/// Kinetic-energy share per body and a description of the dominant motion.
pub fn describe(w: &World, q: &[Complex64]) -> (String, Vec<(String, f64)>) {
    let mut per_body = Vec::new();
    let mut comps_of = Vec::new();
    for b in 0..w.dynamics.len() {
        let Some((off, j)) = w.body_jacobian(b) else {
            continue;
        };
        let body = &w.model.bodies[b];
        let rot = rapier3d_f64::glamx::DMat3::from_quat(w.body_states()[b].pose.rotation);
        let iw = rot * body.inertia * rot.transpose();
        let mut tw = [Complex64::new(0.0, 0.0); 6];
        for (rrow, t) in tw.iter_mut().enumerate() {
            for c in 0..j.ncols() {
                *t += j[(rrow, c)] * q[off + c];
            }
        }
        let mut comps = [0.0; 6];
        for a in 0..3 {
            comps[a] = body.mass * tw[a].norm_sqr();
            comps[3 + a] = iw.col(a)[a] * tw[3 + a].norm_sqr();
        }
        // Full rotational energy (with products of inertia).
        let mut rot_e = 0.0;
        for a in 0..3 {
            for c in 0..3 {
                rot_e += (tw[3 + a].conj() * tw[3 + c]).re * iw.col(c)[a];
            }
        }
        let e = comps[..3].iter().sum::<f64>() + rot_e.max(0.0);
        per_body.push((b, e));
        comps_of.push(comps);
    }
    let total: f64 = per_body.iter().map(|(_, e)| e).sum();
    if !(total > 0.0) {
        return ("(no motion)".into(), vec![]);
    }
    let mut order: Vec<usize> = (0..per_body.len()).collect();
    order.sort_by(|&a, &b| per_body[b].1.total_cmp(&per_body[a].1));
    let energy: Vec<(String, f64)> = order
        .iter()
        .map(|&i| {
            (
                w.model.bodies[per_body[i].0].name.clone(),
                per_body[i].1 / total,
            )
        })
        .filter(|(_, s)| *s >= 1e-3)
        .collect();
    let part = |i: usize| -> String {
        let comps = &comps_of[i];
        let best = (0..6)
            .max_by(|&a, &b| comps[a].total_cmp(&comps[b]))
            .unwrap_or(0);
        format!("{} {}", w.model.bodies[per_body[i].0].name, MOTION[best])
    };
    let first = order[0];
    let share0 = per_body[first].1 / total;
    let mut desc = part(first);
    if share0 < 0.6 && order.len() > 1 {
        desc = format!("{desc} + {}", part(order[1]));
    }
    (desc, energy)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d_f64::na::DMatrix;

    /// A badly scaled state matrix [[0, I], [−K/m, −C/m]] of a chain.
    fn chain(n: usize) -> DMatrix<f64> {
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            let (k, c, m) = (1e7 * (1.0 + i as f64), 50.0, 0.1 + 10.0 * i as f64);
            a[(n + i, i)] -= 2.0 * k / m;
            a[(n + i, n + i)] -= c / m;
            if i > 0 {
                a[(n + i, i - 1)] += k / m;
            }
            if i + 1 < n {
                a[(n + i, i + 1)] += k / m;
            }
        }
        a
    }

    #[test]
    fn balancing_is_an_exact_similarity_and_evens_the_norms() {
        let a = chain(6);
        let n = a.nrows();
        let mut m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
        let d = balance(&mut m);
        let (mut worst_before, mut worst_after) = (1.0f64, 1.0f64);
        for i in 0..n {
            // B = D⁻¹ A D entry by entry, exactly (powers of two).
            for j in 0..n {
                assert_eq!(m[(i, j)], a[(i, j)] * d[j] / d[i]);
            }
            assert!(d[i].log2().fract() == 0.0);
            let (mut c0, mut r0, mut c1, mut r1) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for j in 0..n {
                if j != i {
                    c0 += a[(j, i)].abs();
                    r0 += a[(i, j)].abs();
                    c1 += m[(j, i)].abs();
                    r1 += m[(i, j)].abs();
                }
            }
            worst_before = worst_before.max((c0 / r0).max(r0 / c0));
            worst_after = worst_after.max((c1 / r1).max(r1 / c1));
        }
        eprintln!("row/column norm ratio: {worst_before:.1e} before, {worst_after:.2} after");
        assert!(worst_before > 1e3);
        assert!(worst_after <= 4.0);
    }

    #[test]
    fn eigen_pairs_of_the_original_matrix() {
        let a = chain(6);
        let n = a.nrows();
        let (vals, vecs) = eigen(&a).expect("eigen");
        let ac = a.map(|x| Complex64::new(x, 0.0));
        let scale = a.abs().max();
        for (lam, v) in vals.iter().zip(&vecs) {
            let v = rapier3d_f64::na::DVector::from_vec(v.clone());
            assert!((v.norm() - 1.0).abs() < 1e-12);
            let r = &ac * &v - v.map(|c| c * lam);
            assert!(
                r.norm() < 1e-9 * scale,
                "residual {} for λ = {lam}",
                r.norm()
            );
        }
        assert_eq!(vals.len(), n);
        // Non-finite input is refused, not iterated on.
        let mut bad = a.clone();
        bad[(0, 0)] = f64::NAN;
        assert!(eigen(&bad).is_none());
    }
}

//! Loop-closure constraints in generalized coordinates.
//!
//! For a loop joint with frame F fixed on body 1 (F₁) and on body 2 (F₂), the
//! position error in F₁ axes is `e_lin = R_F₁ᵀ (p_F₂ − p_F₁)` and
//! `e_ang = θ = rotvec(R_F₁ᵀ R_F₂)`; the locked components must vanish. Their
//! Jacobian rows are the exact derivatives, also off the constraint manifold
//! (linearization differentiates `Gᵀλ`, so the geometric stiffness of the
//! constraint forces needs them): with `Δ = p_F₂ − p_F₁`,
//! `ė_lin = R_F₁ᵀ (v_F₂ − v_F₁ + Δ × ω₁)` and, since
//! `d(R_F₁ᵀR_F₂)/dt = [R_F₁ᵀ(ω₂ − ω₁)]× R_F₁ᵀR_F₂`,
//! `θ̇ = J_l⁻¹(θ) R_F₁ᵀ (ω₂ − ω₁)` with the inverse left Jacobian of SO(3)
//! `J_l⁻¹(θ) = I − ½[θ]× + (1/θ² − (1 + cos θ)/(2θ sin θ)) [θ]×²`. Point
//! velocities use `J_p = J_v − [p − c]× J_ω` of each body's frame origin.

use super::*;

impl World {
    /// Number of scalar loop constraints.
    pub fn n_constraints(&self) -> usize {
        self.loops
            .iter()
            .map(|l| l.locked.count_ones() as usize)
            .sum()
    }

    /// Loop position errors (locked components only), in loop order.
    pub fn constraint_errors(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.n_constraints());
        for l in &self.loops {
            let f1 = self.states[l.body1].pose * l.x_b1_j;
            let f2 = self.states[l.body2].pose * l.x_b2_j;
            let r1i = f1.rotation.inverse();
            let el = r1i * (f2.translation - f1.translation);
            let ea = rotation_vector(r1i * f2.rotation);
            let e = [el.x, el.y, el.z, ea.x, ea.y, ea.z];
            for (k, v) in e.iter().enumerate() {
                if l.locked & (1 << k) != 0 {
                    out.push(*v);
                }
            }
        }
        out
    }

    /// Constraint Jacobian G (n_constraints × ndofs) at the current state.
    pub fn constraint_jacobian(&self) -> DMatrix<f64> {
        let mut g = DMatrix::zeros(self.n_constraints(), self.ndofs);
        let mut row = 0;
        for l in &self.loops {
            let f1 = self.states[l.body1].pose * l.x_b1_j;
            let f2 = self.states[l.body2].pose * l.x_b2_j;
            let r1i = DMat3::from_quat(f1.rotation.inverse());
            let delta = f2.translation - f1.translation;
            let jli = jl_inv(rotation_vector(f1.rotation.inverse() * f2.rotation));
            // 6×ndofs Jacobian of each frame: [point velocity; angular velocity].
            let mut jrel = DMatrix::<f64>::zeros(6, self.ndofs);
            for (body, x_b_j, sign) in [(l.body2, l.x_b2_j, 1.0), (l.body1, l.x_b1_j, -1.0)] {
                let Some((off, j)) = self.body_jacobian(body) else {
                    continue;
                };
                let st = &self.states[body];
                let r = st.pose.rotation * x_b_j.translation; // frame origin − COM
                let n = j.ncols();
                for c in 0..n {
                    let v = DVec3::new(j[(0, c)], j[(1, c)], j[(2, c)]);
                    let w = DVec3::new(j[(3, c)], j[(4, c)], j[(5, c)]);
                    let mut vp = sign * (v + w.cross(r));
                    if sign < 0.0 {
                        // F₁'s axes turn with body 1: Δ × ω₁.
                        vp += delta.cross(w);
                    }
                    let (a, b) = (r1i * vp, jli * (r1i * w) * sign);
                    for k in 0..3 {
                        jrel[(k, off + c)] += a[k];
                        jrel[(3 + k, off + c)] += b[k];
                    }
                }
            }
            for k in 0..6 {
                if l.locked & (1 << k) != 0 {
                    g.row_mut(row).copy_from(&jrel.row(k));
                    row += 1;
                }
            }
        }
        g
    }

    /// Moves the positions onto the loop constraints (Gauss–Newton,
    /// minimum-norm corrections). Returns the final largest error.
    pub fn project_constraints(&mut self, tol: f64, max_iter: usize) -> f64 {
        let mut err = self
            .constraint_errors()
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        for _ in 0..max_iter {
            if err <= tol {
                break;
            }
            let g = self.constraint_jacobian();
            let e = DVector::from_vec(self.constraint_errors());
            let svd = g.clone().svd(true, true);
            let Ok(dq) = svd.solve(&(-e), 1e-12) else {
                break;
            };
            self.displace(dq.as_slice());
            err = self
                .constraint_errors()
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
        }
        err
    }
}

/// Inverse left Jacobian of SO(3) at rotation vector `t`:
/// `θ̇ = J_l⁻¹(θ) w` for `Ṙ = [w]× R`, `R = exp([θ]×)`.
pub fn jl_inv(t: DVec3) -> DMat3 {
    let th = t.length();
    let k = skew(t);
    let c = if th < 1e-4 {
        // Series of 1/θ² − (1 + cos θ)/(2θ sin θ) = 1/12 + θ²/720 + …
        1.0 / 12.0 + th * th / 720.0
    } else {
        1.0 / (th * th) - (1.0 + th.cos()) / (2.0 * th * th.sin())
    };
    DMat3::IDENTITY - k * 0.5 + k * k * c
}

/// Orthonormal basis of the null space of `g` (columns): the eigenvectors of
/// the projector `I − U Uᵀ` with eigenvalue 1, where U spans the row space of
/// `g` (thin SVD of `gᵀ`, singular values above `1e-10 σ_max`).
pub fn null_space(g: &DMatrix<f64>, n: usize) -> DMatrix<f64> {
    if g.nrows() == 0 {
        return DMatrix::identity(n, n);
    }
    let svd = g.transpose().svd(true, false);
    let u = svd.u.expect("u requested");
    let smax = svd
        .singular_values
        .iter()
        .fold(0.0f64, |m, v| m.max(*v))
        .max(1e-300);
    let mut p = DMatrix::<f64>::identity(n, n);
    for (k, s) in svd.singular_values.iter().enumerate() {
        if *s > 1e-10 * smax {
            let c = u.column(k);
            p -= c * c.transpose();
        }
    }
    let eig = p.symmetric_eigen();
    let cols: Vec<usize> = (0..n).filter(|&k| eig.eigenvalues[k] > 0.5).collect();
    let mut out = DMatrix::zeros(n, cols.len());
    for (c, &k) in cols.iter().enumerate() {
        out.set_column(c, &eig.eigenvectors.column(k));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jl_inv_maps_the_relative_angular_velocity_to_the_rotation_vector_rate() {
        // θ(t + h) from R(t + h) = exp([w h]×) R(t), by central differences.
        for t in [
            DVec3::new(0.3, -0.2, 0.5),
            DVec3::new(1e-6, 2e-6, -1e-6),
            DVec3::new(0.0, 2.5, 0.4),
        ] {
            let w = DVec3::new(0.7, 0.1, -0.4);
            let r = quat_from_rotation_vector(t);
            let h = 1e-6;
            let tp_ = rotation_vector(quat_from_rotation_vector(w * h) * r);
            let tm = rotation_vector(quat_from_rotation_vector(-w * h) * r);
            let fd = (tp_ - tm) / (2.0 * h);
            let an = jl_inv(t) * w;
            assert!((fd - an).length() < 1e-7, "{t}: {fd} vs {an}");
        }
    }
}

//! Linearization about the current positions at rest (`q̇ = 0`).
//!
//! Full-space matrices: `M = Σ Jᵢᵀ diag(mᵢ, Iᵢ) Jᵢ`; `K = −∂F/∂q` with
//! `F = Q(q) + G(q)ᵀλ₀` (λ₀ the static loop-constraint forces, so the
//! constraint geometric stiffness is included); `C = −∂Q/∂q̇`. With `T` a basis
//! of the coordinates kept free (null space of the loop constraints after
//! removing the DOFs of bodies whose motion is prescribed), the reduced model
//! is
//!
//! `M_z z̈ + C_z ż + K_z z = B₀ u + B₁ u̇ + B₂ ü`, `q = T z (+ e p)`,
//! `y = C_q z + C_v ż + C_a z̈ + D₀ u + D₁ u̇ + D₂ ü`.
//!
//! Inputs: a force or torque (`B₀ = Tᵀ ∂Q/∂u`), or a `signal` read by an
//! element (same form, e.g. the torque demand of an ideal hub motor; zero for
//! an element that only reads it in `advance`); road height under a tyre
//! (`B₀`, `B₁` from the tyre's dependence on road height and rate); prescribed
//! motion `p` of a free body along a direction `e` (`B₀ = −Tᵀ K e`,
//! `B₁ = −Tᵀ C e`, `B₂ = −Tᵀ M e`; the body's other five DOF are held, or,
//! with `others = "free"`, kept in `T` under the extra constraint row
//! `eᵀ q = 0`; its `fixed` bodies are held at their pose). Outputs:
//! any sensor channel, differentiated the same way. Element internal states
//! (relaxation, drive currents) are held at their current values.

use crate::error::{Error, Result};
use crate::math::DVec3;
use crate::sensor::SensorSet;
use crate::world::constraints::null_space;
use crate::world::{InputKind, World};
use rapier3d_f64::na::{DMatrix, DVector};

/// The physical quantity an input stands for in FRFs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum InputQuantity {
    /// Force [N] or torque [N m].
    Force,
    /// Road displacement [m].
    Displacement,
    /// Prescribed acceleration [m/s²] (FRFs per unit acceleration).
    Acceleration,
}

/// One input's columns.
#[derive(Clone, Debug)]
pub struct LinearInput {
    pub name: String,
    pub quantity: InputQuantity,
    pub b0: DVector<f64>,
    pub b1: DVector<f64>,
    pub b2: DVector<f64>,
    pub d0: DVector<f64>,
    pub d1: DVector<f64>,
    pub d2: DVector<f64>,
}

/// A linear model in reduced coordinates.
#[derive(Clone, Debug)]
pub struct LinearModel {
    /// Names of the reduced coordinates (the dominant full DOF of each basis column).
    pub coord_names: Vec<String>,
    /// Full DOF names.
    pub dof_names: Vec<String>,
    /// q = T z.
    pub t: DMatrix<f64>,
    pub m: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub k: DMatrix<f64>,
    pub inputs: Vec<LinearInput>,
    pub output_names: Vec<String>,
    pub cq: DMatrix<f64>,
    pub cv: DMatrix<f64>,
    pub ca: DMatrix<f64>,
    /// Largest static residual of the operating point [N or N m].
    pub static_residual: f64,
    /// Full-space mass matrix (for energy shares).
    pub m_full: DMatrix<f64>,
}

/// Finite-difference step for positions [m, rad] and velocities [m/s, rad/s].
const H: f64 = 1e-6;

/// Linearizes the world at its current positions (velocities are set to zero).
/// `inputs` and `outputs` name entries of `[inputs]` and sensor channels.
pub fn linearize(w: &mut World, inputs: &[String], outputs: &[String]) -> Result<LinearModel> {
    let n = w.ndofs;
    let model_path = w.model.path.clone();
    w.set_velocities(&vec![0.0; n]);
    let saved = w.save_state();
    let saved_inputs = (w.input_values.clone(), w.input_rates.clone());
    w.input_values.fill(0.0);
    w.input_rates.fill(0.0);
    w.update_excitation();
    w.refresh();

    let in_idx = resolve_inputs(w, inputs, &model_path)?;
    let sensors = SensorSet::new(w)?;
    let out_idx = resolve_outputs(&sensors, outputs, &model_path)?;

    // Mass matrix and static forces.
    let m_full = w.mass_matrix();
    let q0 = w.current_generalized_forces();
    let g0 = w.constraint_jacobian();
    let lambda0 = if g0.nrows() > 0 {
        let ggt = &g0 * g0.transpose();
        let rhs = -(&g0 * &q0);
        ggt.svd(true, true)
            .solve(&rhs, 1e-12)
            .unwrap_or_else(|_| DVector::zeros(g0.nrows()))
    } else {
        DVector::zeros(0)
    };
    let residual_vec = &q0 + g0.transpose() * &lambda0;
    let static_residual = residual_vec.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (k_full, c_full) = stiffness_and_damping(w, &saved, &lambda0);

    let (t, kept) = reduction_basis(w, &in_idx, &g0, &model_path)?;
    let r = t.ncols();
    let tt = t.transpose();
    let m = &tt * &m_full * &t;
    let k = &tt * &k_full * &t;
    let c = &tt * &c_full * &t;
    // Mass matrix must be positive definite on the free coordinates.
    if m.clone().cholesky().is_none() {
        return Err(Error::input(
            &model_path,
            "the mass matrix is singular: a massless link carries a free coordinate (give it an <inertial>)",
        ));
    }
    let dof_names = w.dof_names();
    let coord_names: Vec<String> = (0..r)
        .map(|j| {
            let col = t.column(j);
            let best = (0..n)
                .max_by(|&a, &b| col[a].abs().total_cmp(&col[b].abs()))
                .unwrap_or(0);
            if r == kept && g0.nrows() == 0 {
                dof_names[best].clone()
            } else {
                format!("~{}", dof_names[best])
            }
        })
        .collect();

    let probe = Probe {
        sensors: &sensors,
        out_idx: &out_idx,
    };
    let (cq_full, cv_full, ca_full) = output_jacobians(w, &saved, &probe);
    let full = FullMatrices {
        m: &m_full,
        c: &c_full,
        k: &k_full,
        cq: &cq_full,
        cv: &cv_full,
        ca: &ca_full,
    };
    let lin_inputs = linear_inputs(w, &in_idx, &tt, &full, &probe);
    w.restore_state(&saved);
    w.input_values = saved_inputs.0;
    w.input_rates = saved_inputs.1;
    w.update_excitation();
    w.refresh();

    Ok(LinearModel {
        coord_names,
        dof_names,
        cq: &cq_full * &t,
        cv: &cv_full * &t,
        ca: &ca_full * &t,
        t,
        m,
        c,
        k,
        inputs: lin_inputs,
        output_names: out_idx
            .iter()
            .map(|&k| sensors.channels[k].name.clone())
            .collect(),
        static_residual,
        m_full,
    })
}

/// Indices of the named inputs.
fn resolve_inputs(
    w: &World,
    inputs: &[String],
    model_path: &std::path::Path,
) -> Result<Vec<usize>> {
    inputs
        .iter()
        .map(|name| {
            w.inputs
                .iter()
                .position(|i| &i.name == name)
                .ok_or_else(|| {
                    let names: Vec<String> = w.inputs.iter().map(|i| i.name.clone()).collect();
                    Error::input(
                        model_path,
                        format!(
                            "--input {name}: no such entry in [inputs] (inputs: {})",
                            if names.is_empty() {
                                "none".into()
                            } else {
                                names.join(", ")
                            }
                        ),
                    )
                })
        })
        .collect()
}

/// Sensor channels of the named outputs (a sensor name gives all its channels).
fn resolve_outputs(
    sensors: &SensorSet,
    outputs: &[String],
    model_path: &std::path::Path,
) -> Result<Vec<usize>> {
    let mut out_idx = Vec::new();
    for name in outputs {
        let matches: Vec<usize> = sensors
            .channels
            .iter()
            .enumerate()
            .filter(|(_, c)| &c.name == name || &c.sensor == name)
            .map(|(k, _)| k)
            .collect();
        if matches.is_empty() {
            let names: Vec<String> = sensors.channels.iter().map(|c| c.name.clone()).collect();
            return Err(Error::input(
                model_path,
                format!(
                    "--output {name}: no sensor channel of that name{}",
                    crate::model::overrides::suggest(name, &names, "sensors")
                ),
            ));
        }
        out_idx.extend(matches);
    }
    Ok(out_idx)
}

/// K = −∂F/∂q with F(q) = Q(q) + G(q)ᵀ λ₀ and C = −∂Q/∂q̇, by central differences.
fn stiffness_and_damping(
    w: &mut World,
    saved: &crate::world::state::SavedState,
    lambda0: &DVector<f64>,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = w.ndofs;
    let f_at = |w: &mut World| -> DVector<f64> {
        let q = w.current_generalized_forces();
        if lambda0.is_empty() {
            q
        } else {
            q + w.constraint_jacobian().transpose() * lambda0
        }
    };
    let mut k_full = DMatrix::zeros(n, n);
    for i in 0..n {
        let mut d = vec![0.0; n];
        d[i] = H;
        w.displace(&d);
        let fp = f_at(w);
        w.restore_state(saved);
        d[i] = -H;
        w.displace(&d);
        let fm = f_at(w);
        w.restore_state(saved);
        k_full.set_column(i, &(-(fp - fm) / (2.0 * H)));
    }
    // C = −∂Q/∂q̇.
    let mut c_full = DMatrix::zeros(n, n);
    for i in 0..n {
        let mut v = vec![0.0; n];
        v[i] = H;
        w.set_velocities(&v);
        let qp = w.current_generalized_forces();
        v[i] = -H;
        w.set_velocities(&v);
        let qm = w.current_generalized_forces();
        c_full.set_column(i, &(-(qp - qm) / (2.0 * H)));
    }
    w.restore_state(saved);
    (k_full, c_full)
}

/// The basis `T` (q = T z) of the coordinates left free by the loop
/// constraints and the prescribed motions among the inputs, and the number of
/// coordinates kept before the constraints.
fn reduction_basis(
    w: &World,
    in_idx: &[usize],
    g0: &DMatrix<f64>,
    model_path: &std::path::Path,
) -> Result<(DMatrix<f64>, usize)> {
    let n = w.ndofs;
    // Held DOFs (bodies with prescribed motion among the chosen inputs).
    // A body prescribed along d with free other DOF keeps its coordinates,
    // bound by one more constraint row: d · (its centre-of-mass displacement) = 0.
    let mut held = vec![false; n];
    let mut along: Vec<(usize, DVec3)> = Vec::new();
    for &k in in_idx {
        // Bodies held still while this input is applied.
        for &b in &w.inputs[k].fixed {
            let off = w.body_dof(b).expect("fixed body is free");
            for h in &mut held[off..off + 6] {
                *h = true;
            }
            if let Some(l) = w.loops.iter().find(|l| l.body1 == b || l.body2 == b) {
                return Err(Error::input(
                    model_path,
                    format!(
                        "input '{}': a fixed body cannot be part of loop '{}'",
                        w.inputs[k].name, l.name
                    ),
                ));
            }
        }
        if let InputKind::Prescribed {
            body,
            direction,
            free,
        } = w.inputs[k].kind
        {
            let off = w.body_dof(body).expect("prescribed body is free");
            if free {
                along.push((off, direction));
            } else {
                for h in &mut held[off..off + 6] {
                    *h = true;
                }
            }
            for l in &w.loops {
                if l.body1 == body || l.body2 == body {
                    return Err(Error::input(
                        model_path,
                        format!(
                            "input '{}': a body with prescribed motion cannot be part of loop '{}'",
                            w.inputs[k].name, l.name
                        ),
                    ));
                }
            }
        }
    }
    let kept: Vec<usize> = (0..n).filter(|&i| !held[i]).collect();
    let mut g_kept = DMatrix::zeros(g0.nrows() + along.len(), kept.len());
    for (c, &i) in kept.iter().enumerate() {
        g_kept
            .view_mut((0, c), (g0.nrows(), 1))
            .copy_from(&g0.column(i));
        for (r, &(off, d)) in along.iter().enumerate() {
            if (off..off + 3).contains(&i) {
                g_kept[(g0.nrows() + r, c)] = d[i - off];
            }
        }
    }
    let nb = null_space(&g_kept, kept.len());
    let r = nb.ncols();
    let mut t = DMatrix::zeros(n, r);
    for (row, &i) in kept.iter().enumerate() {
        t.set_row(i, &nb.row(row));
    }
    Ok((t, kept.len()))
}

/// The chosen sensor channels at the world's state for accelerations `qdd`.
struct Probe<'a> {
    sensors: &'a SensorSet,
    out_idx: &'a [usize],
}

impl Probe<'_> {
    fn at(&self, w: &World, qdd: &[f64]) -> DVector<f64> {
        let all = self.sensors.probe(w, qdd);
        DVector::from_iterator(self.out_idx.len(), self.out_idx.iter().map(|&k| all[k]))
    }
}

/// Output Jacobians in full space: ∂y/∂q, ∂y/∂q̇, ∂y/∂q̈.
fn output_jacobians(
    w: &mut World,
    saved: &crate::world::state::SavedState,
    probe: &Probe,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let n = w.ndofs;
    let n_out = probe.out_idx.len();
    let zero = vec![0.0; n];
    let mut cq_full = DMatrix::zeros(n_out, n);
    let mut cv_full = DMatrix::zeros(n_out, n);
    let mut ca_full = DMatrix::zeros(n_out, n);
    if n_out > 0 {
        for i in 0..n {
            let mut d = vec![0.0; n];
            d[i] = H;
            w.displace(&d);
            let yp = probe.at(w, &zero);
            w.restore_state(saved);
            d[i] = -H;
            w.displace(&d);
            let ym = probe.at(w, &zero);
            w.restore_state(saved);
            cq_full.set_column(i, &((yp - ym) / (2.0 * H)));
            let mut v = vec![0.0; n];
            v[i] = H;
            w.set_velocities(&v);
            let yp = probe.at(w, &zero);
            v[i] = -H;
            w.set_velocities(&v);
            let ym = probe.at(w, &zero);
            cv_full.set_column(i, &((yp - ym) / (2.0 * H)));
            w.restore_state(saved);
            let mut a = vec![0.0; n];
            a[i] = 1.0;
            let yp = probe.at(w, &a);
            a[i] = -1.0;
            let ym = probe.at(w, &a);
            ca_full.set_column(i, &((yp - ym) / 2.0));
        }
    }
    (cq_full, cv_full, ca_full)
}

/// Full-space matrices the input matrices are formed from.
struct FullMatrices<'a> {
    m: &'a DMatrix<f64>,
    c: &'a DMatrix<f64>,
    k: &'a DMatrix<f64>,
    cq: &'a DMatrix<f64>,
    cv: &'a DMatrix<f64>,
    ca: &'a DMatrix<f64>,
}

/// Input matrices of the chosen inputs (`tt` = Tᵀ).
fn linear_inputs(
    w: &mut World,
    in_idx: &[usize],
    tt: &DMatrix<f64>,
    full: &FullMatrices,
    probe: &Probe,
) -> Vec<LinearInput> {
    let n = w.ndofs;
    let r = tt.nrows();
    let n_out = probe.out_idx.len();
    let zero = vec![0.0; n];
    let mut lin_inputs = Vec::new();
    for &k in in_idx {
        let spec = w.inputs[k].clone();
        let zr = DVector::zeros(r);
        let zo = DVector::zeros(n_out);
        let li = match spec.kind {
            InputKind::Force { .. } | InputKind::Road { .. } | InputKind::Signal => {
                let dq_du = |w: &mut World, rate: bool| -> (DVector<f64>, DVector<f64>) {
                    let set = |w: &mut World, v: f64| {
                        if rate {
                            w.input_rates[k] = v
                        } else {
                            w.input_values[k] = v
                        }
                        w.update_excitation();
                        w.refresh();
                    };
                    let h = if matches!(spec.kind, InputKind::Road { .. }) {
                        1e-6
                    } else {
                        1.0
                    };
                    set(w, h);
                    let qp = w.current_generalized_forces();
                    let yp = probe.at(w, &zero);
                    set(w, -h);
                    let qm = w.current_generalized_forces();
                    let ym = probe.at(w, &zero);
                    set(w, 0.0);
                    ((qp - qm) / (2.0 * h), (yp - ym) / (2.0 * h))
                };
                let (b0f, d0) = dq_du(w, false);
                let (b1f, d1) = dq_du(w, true);
                let quantity = if matches!(spec.kind, InputKind::Road { .. }) {
                    InputQuantity::Displacement
                } else {
                    InputQuantity::Force
                };
                LinearInput {
                    name: spec.name.clone(),
                    quantity,
                    b0: tt * b0f,
                    b1: tt * b1f,
                    b2: zr.clone(),
                    d0,
                    d1,
                    d2: zo.clone(),
                }
            }
            InputKind::Prescribed {
                body, direction, ..
            } => {
                let off = w.body_dof(body).expect("free body");
                let mut e = DVector::zeros(n);
                for a in 0..3 {
                    e[off + a] = direction[a];
                }
                LinearInput {
                    name: spec.name.clone(),
                    quantity: InputQuantity::Acceleration,
                    b0: -(tt * (full.k * &e)),
                    b1: -(tt * (full.c * &e)),
                    b2: -(tt * (full.m * &e)),
                    d0: full.cq * &e,
                    d1: full.cv * &e,
                    d2: full.ca * &e,
                }
            }
        };
        lin_inputs.push(li);
    }
    lin_inputs
}

impl LinearModel {
    /// Number of reduced coordinates.
    pub fn ncoords(&self) -> usize {
        self.m.nrows()
    }

    /// First-order system matrix `A = [0 I; −M⁻¹K −M⁻¹C]` of `x = [z; ż]`.
    pub fn a_matrix(&self) -> DMatrix<f64> {
        let r = self.ncoords();
        let chol = self
            .m
            .clone()
            .cholesky()
            .expect("mass matrix checked positive definite");
        let mk = chol.solve(&self.k);
        let mc = chol.solve(&self.c);
        let mut a = DMatrix::zeros(2 * r, 2 * r);
        for i in 0..r {
            a[(i, r + i)] = 1.0;
        }
        a.view_mut((r, 0), (r, r)).copy_from(&(-mk));
        a.view_mut((r, r), (r, r)).copy_from(&(-mc));
        a
    }
}

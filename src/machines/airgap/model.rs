//! Air-gap field as rotating spatial harmonics, Maxwell stress, UMF and torque in
//! closed form, with a numerical α-quadrature reference.
//!
//! Laws (four-hub EV paper, eqs. 21–29; fields from `super::field`), SI units:
//! - field at the stator surface r_s [T]: `B_r = λ (B_r,pm + B_r,a)`,
//!   `B_t = −(μ0/r_s)[∂F/∂α + (λ'/Λ_0) F]`, F the winding MMF [A];
//! - eccentric permeance: both components × ε_s(α) (eq. 22), ε_r(θ, α) = ε_s(θ + α)
//!   in the rotor frame (eq. 23);
//! - stress [Pa]: `p_r = (B_r² − B_t²) ε²/(2μ0)`, `p_t = B_r B_t ε²/μ0` (eqs. 24–27);
//! - stator force [N] `F_z = l r ∫(p_r sin α + p_t cos α) dα` (eq. 28),
//!   `F_x = l r ∫(p_r cos α − p_t sin α) dα`; stator torque [N·m] `l r² ∫ p_t dα`;
//!   rotor force and torque: minus the rotor-frame integrals of eq. 29 (the rotor
//!   surface has normal −e_r);
//! - closed form: `F_x + i F_z = (π l r/μ0) Σ_k E_k (G²)_{−1−k}`,
//!   `T_stator = (π l r²/μ0) Im Σ_k E_k (G²)_{−k}`, `G = B_r + i B_t`, `E = ε²`;
//! - flux linkage [Wb] `ψ_k = l r_s ∫ B_r ε W_k dα`.
//!
//! Left out here: everything listed in the parent module documentation (2D,
//! linear iron, no PM fringing/cogging, no saturation).

use std::f64::consts::PI;
use std::sync::OnceLock;
use std::time::Instant;

use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::AirgapError;
use super::field::{
    MU0, SlotPermeance, armature_radial_transfer, eccentricity_coeffs, pm_harmonic_at,
};
use super::geometry::{DerivedGeometry, MachineGeometry, gcd};
use super::winding::Winding;

/// Contact limit: `evaluate` refuses |e| ≥ this fraction of the mechanical gap δ0.
pub const CONTACT_GAP_FRACTION: f64 = 0.95;

/// Result of one air-gap evaluation. Axes of the motor plane: x horizontal,
/// z vertical (up); α is measured from +x towards +z, θ_m in the same sense.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirgapOutput {
    /// Horizontal UMF on the stator part [N].
    pub f_stator_x: f64,
    /// Vertical UMF on the stator part [N] (eq. 28).
    pub f_stator_z: f64,
    /// Horizontal UMF on the rotor part [N].
    pub f_rotor_x: f64,
    /// Vertical UMF on the rotor part [N] (minus the eq. 29 integral: the rotor
    /// surface faces the gap with normal −e_r).
    pub f_rotor_z: f64,
    /// Electromagnetic torque on the rotor, positive in the +θ_m sense [N·m].
    pub torque_rotor: f64,
    /// Electromagnetic torque on the stator (reaction) [N·m].
    pub torque_stator: f64,
    /// Air-gap flux linkage of phases a, b, c [Wb] (PM + armature reaction, no leakage).
    pub flux_linkage_abc: [f64; 3],
    /// Effective eccentricity ratio ε = e/δ.
    pub eccentricity_ratio: f64,
}

impl AirgapOutput {
    /// The output of stator force `f = F_x + i F_z` and stator torque
    /// `t_stator`, the rotor taking the reactions.
    fn from_stator(f: Complex64, t_stator: f64, psi: [f64; 3], eps: f64) -> Self {
        AirgapOutput {
            f_stator_x: f.re,
            f_stator_z: f.im,
            f_rotor_x: -f.re,
            f_rotor_z: -f.im,
            torque_rotor: -t_stator,
            torque_stator: t_stator,
            flux_linkage_abc: psi,
            eccentricity_ratio: eps,
        }
    }
}

/// Reference result of the α-quadrature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadratureOutput {
    /// Stator quantities from the stator-frame quadrature (eqs. 24, 25, 28), rotor
    /// quantities from the rotor-frame quadrature (eqs. 26, 27, 29).
    pub output: AirgapOutput,
    /// Scale `l r ∫|p_r| dα` [N] of the stator-frame radial stress.
    pub radial_stress_scale: f64,
    /// Number of quadrature points.
    pub points: usize,
}

/// Complex amplitude of one spatial order of the Maxwell stress (eqs. 24–27):
/// `p(α) = Σ_n c_n e^{i n α}` (two-sided, the real wave has amplitude 2|c_n|).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StressWave {
    /// Spatial order n.
    pub order: i64,
    /// c_n of the radial stress in the stator frame [Pa].
    pub radial_stator: Complex64,
    /// c_n of the tangential stress in the stator frame [Pa].
    pub tangential_stator: Complex64,
    /// c_n of the radial stress in the rotor frame (α_s = α_r + θ_m) [Pa].
    pub radial_rotor: Complex64,
    /// c_n of the tangential stress in the rotor frame [Pa].
    pub tangential_rotor: Complex64,
}

/// Timings of [`benchmark_closed_form_vs_quadrature`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirgapBenchmark {
    /// Calls timed per method.
    pub calls: usize,
    /// Quadrature points used by the reference.
    pub quadrature_points: usize,
    /// Closed form [s per call].
    pub closed_form_s: f64,
    /// The same closed form by the direct sums (`evaluate_naive`) [s per call].
    pub closed_form_direct_s: f64,
    /// Stator-frame quadrature (precomputed grids) [s per call].
    pub quadrature_stator_s: f64,
    /// Full reference (stator- and rotor-frame quadratures) [s per call].
    pub quadrature_full_s: f64,
    /// Largest force difference closed form vs reference, relative to `l r ∫|p_r| dα`.
    pub max_force_difference: f64,
}

/// Precomputed quadrature grids (built on first use of the reference).
#[derive(Debug)]
struct Grids {
    n: usize,
    lambda: Vec<f64>,
    /// −(μ0/(r_s Λ_0)) λ'(α).
    fringe: Vec<f64>,
    ar: [Vec<f64>; 3],
    at: [Vec<f64>; 3],
    w: [Vec<f64>; 3],
}

/// Analytic air-gap model of the outer-rotor PMSM.
#[derive(Debug)]
pub struct AirgapModel {
    geometry: MachineGeometry,
    derived: DerivedGeometry,
    winding: Winding,
    /// Spatial-order lattice step d: every field order is a multiple of d.
    d: usize,
    /// Half-width of the slotless spectrum (lattice units).
    m0: usize,
    /// Half-width of the slotted spectrum (lattice units).
    m: usize,
    /// Q_s/d.
    qs: usize,
    /// PM harmonics at r_s: (order ν, lattice index ν/d, B_r amplitude [T]).
    pm: Vec<(f64, usize, f64)>,
    /// Mechanical angle of the phase-a axis [rad].
    phase_a_axis: f64,
    slot: SlotPermeance,
    /// Two-sided slot permeance on the lattice, index j + K (orders j Q_s).
    lambda2: Vec<f64>,
    /// Two-sided coefficients of the fringing operator −(μ0/(r_s Λ_0)) ∂λ/∂α, index j + K.
    fringe2: Vec<Complex64>,
    /// Per phase, per ampere: radial and tangential slotless field, two-sided (index m + M).
    ar: [Vec<Complex64>; 3],
    at: [Vec<Complex64>; 3],
    /// Per phase: winding function, two-sided (index m + M).
    w: [Vec<Complex64>; 3],
    psi_pm: f64,
    grids: OnceLock<Grids>,
    /// Tables of the per-call closed form ([`AirgapModel::evaluate`]).
    fast: FastTables,
}

/// Machine tables of the per-call closed form, built once in
/// [`AirgapModel::new`]: everything in `evaluate` that does not depend on the
/// inputs. The field is linear in the currents and in the PM phasors
/// `c_k = ½ b_k e^{−iν_k(θ_m + α_a)}`, so the slotted spectrum
/// `G = B_r + i B_t` per ampere of each phase and the slotted pattern of each
/// PM harmonic are stored, and the flux linkage (linear in G's radial part)
/// becomes a small linear map of the inputs.
#[derive(Debug)]
struct FastTables {
    /// Per lattice index (m + M): slotted G per ampere of phases a, b, c [T/A].
    g_abc: Vec<[Complex64; 3]>,
    /// Eccentricity shifts of the flux linkage: `sh = kk/d` for the ε orders
    /// kk ≡ 0 (mod d), |kk| ≤ K; index sh + `psi_shift_max`.
    psi_shift_max: i64,
    /// Per shift, per phase: linkage sum `Σ_n B_r,n−sh conj(W_n)` per ampere of
    /// phase a, b, c.
    psi_i: Vec<[[Complex64; 3]; 3]>,
    /// Per shift, per phase, per PM harmonic: the same sum per unit PM phasor
    /// at +ν (first) and at −ν (second).
    psi_pm: Vec<[Vec<(Complex64, Complex64)>; 3]>,
}

thread_local! {
    /// Per-thread work space of [`AirgapModel::evaluate`] (reused: no heap
    /// allocation per call once it has grown to the machine's size).
    static SCRATCH: std::cell::RefCell<Vec<Complex64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// `(G²)_q = Σ_a G_a G_{q−a}` on a two-sided array of half-width `m`, each
/// pair (a, q − a) taken once.
fn conv_self(g: &[Complex64], m: i64, q: i64) -> Complex64 {
    let mut lo = (-m).max(q - m);
    let mut hi = m.min(q + m);
    let mut s = Complex64::new(0.0, 0.0);
    if lo > hi {
        return s;
    }
    while lo < hi {
        s += g[(lo + m) as usize] * g[(hi + m) as usize];
        lo += 1;
        hi -= 1;
    }
    s *= 2.0;
    if lo == hi {
        let x = g[(lo + m) as usize];
        s += x * x;
    }
    s
}

/// `(−i)^j`: the phase `e^{−ijπ/2}` of the eccentricity orders, exact.
fn minus_i_pow(j: usize) -> Complex64 {
    match j % 4 {
        0 => Complex64::new(1.0, 0.0),
        1 => Complex64::new(0.0, -1.0),
        2 => Complex64::new(-1.0, 0.0),
        _ => Complex64::new(0.0, 1.0),
    }
}

impl AirgapModel {
    /// Builds the model; validates the geometry and the winding.
    pub fn new(geometry: &MachineGeometry) -> Result<Self, AirgapError> {
        let derived = geometry.validate()?;
        let g = geometry;
        let winding =
            Winding::tooth_coil(g.slots, g.pole_pairs, g.turns_per_coil, g.parallel_paths)?;
        // Lattice step: gcd of p (PM orders (2k−1)p), Q_s (slot orders) and the winding orders.
        let mut gw = 0usize;
        for nu in 1..=g.armature_max_order {
            if winding.phasor_sum(0, nu).norm() > 1e-9 && winding.pitch_factor(nu) > 1e-12 {
                gw = gcd(gw, nu);
            }
        }
        let d = gcd(gcd(g.pole_pairs, g.slots), gw.max(1));
        let qs = g.slots / d;
        let v0 = ((2 * g.pm_harmonic_count - 1) * g.pole_pairs).max(g.armature_max_order);
        let m0 = v0 / d;
        let k_s = g.slot_permeance_harmonic_count;
        let m = m0 + k_s * qs;
        let size = 2 * m + 1;
        let (r_s, r_m, r_r) = (derived.r_s, derived.r_m, derived.r_r);
        let mu_r = g.magnet_relative_permeability;

        let pm = (0..g.pm_harmonic_count)
            .map(|k| {
                let n = 2 * k + 1;
                let nu = n * g.pole_pairs;
                let (b_r, _) = pm_harmonic_at(
                    n,
                    g.pole_pairs,
                    derived.remanence,
                    g.pole_arc_ratio,
                    mu_r,
                    r_s,
                    r_m,
                    r_r,
                    r_s,
                );
                (nu as f64, nu / d, b_r)
            })
            .collect();

        let s1 = winding.phasor_sum(0, g.pole_pairs);
        let phase_a_axis = -s1.arg() / g.pole_pairs as f64;

        let slot = SlotPermeance::new(
            g.slot_opening_m,
            derived.slot_pitch,
            derived.effective_gap,
            k_s,
        );
        let mut lambda2 = vec![0.0; 2 * k_s + 1];
        lambda2[k_s] = slot.coeffs[0];
        for k in 1..=k_s {
            // Slot centres at α = π/Q_s + 2π j/Q_s: cos(kQ_s(α − π/Q_s)) = (−1)^k cos(kQ_s α).
            let v = if k % 2 == 0 { 0.5 } else { -0.5 } * slot.coeffs[k];
            lambda2[k_s + k] = v;
            lambda2[k_s - k] = v;
        }

        // Fringing: B_t gains −(μ0/(r_s Λ_0)) λ'(α) F(α); λ' has coefficients i j Q_s L_j.
        let fringe2: Vec<Complex64> = (0..2 * k_s + 1)
            .map(|idx| {
                let j = idx as f64 - k_s as f64;
                Complex64::new(0.0, j * g.slots as f64)
                    * lambda2[idx]
                    * (-MU0 / (r_s * slot.coeffs[0]))
            })
            .collect();
        let opening = g.slot_opening_m / r_s;
        let zero = || vec![Complex64::new(0.0, 0.0); size];
        let mut ar = [zero(), zero(), zero()];
        let mut at = [zero(), zero(), zero()];
        let mut w = [zero(), zero(), zero()];
        for li in 1..=m0 {
            let nu = li * d;
            if nu > g.armature_max_order {
                break;
            }
            let tr = armature_radial_transfer(nu, mu_r, r_s, r_m, r_r);
            let tt = MU0 * nu as f64 / r_s;
            for ph in 0..3 {
                let c = winding.coefficient(ph, nu as i64, opening);
                let (ip, im) = (m + li, m - li);
                w[ph][ip] = c;
                w[ph][im] = c.conj();
                ar[ph][ip] = c * tr;
                ar[ph][im] = c.conj() * tr;
                // B_t = μ0 K, K = −(1/r_s) dF/dα → coefficient −i ν μ0/r_s · W_ν.
                at[ph][ip] = Complex64::new(0.0, -tt) * c;
                at[ph][im] = Complex64::new(0.0, tt) * c.conj();
            }
        }

        let mut model = Self {
            geometry: g.clone(),
            derived,
            winding,
            d,
            m0,
            m,
            qs,
            pm,
            phase_a_axis,
            slot,
            lambda2,
            fringe2,
            ar,
            at,
            w,
            psi_pm: 0.0,
            grids: OnceLock::new(),
            fast: FastTables {
                g_abc: Vec::new(),
                psi_shift_max: 0,
                psi_i: Vec::new(),
                psi_pm: Vec::new(),
            },
        };
        model.fast = model.build_fast_tables();
        model.psi_pm = model.compute_pm_flux_linkage();
        Ok(model)
    }

    /// Builds [`FastTables`] from the naive field spectrum (the tables are the
    /// field of unit inputs, so `evaluate` and `evaluate_naive` share one law).
    fn build_fast_tables(&self) -> FastTables {
        let (m, ks, qs) = (
            self.m as i64,
            self.geometry.slot_permeance_harmonic_count as i64,
            self.qs as i64,
        );
        let size = 2 * self.m + 1;
        let zero = Complex64::new(0.0, 0.0);
        let mut g_abc = vec![[zero; 3]; size];
        let mut br_abc = vec![[zero; 3]; size];
        for ph in 0..3 {
            let mut i = [0.0; 3];
            i[ph] = 1.0;
            let (br, bt) = self.field_spectrum_slotted(i, None);
            for idx in 0..size {
                g_abc[idx][ph] = br[idx] + Complex64::i() * bt[idx];
                br_abc[idx][ph] = br[idx];
            }
        }
        // Slotted radial pattern of a unit PM phasor at lattice index ±li.
        let pm_pattern = |li: i64, idx: i64| -> f64 {
            let off = idx - m - li;
            if off % qs == 0 {
                let j = off / qs;
                if j.abs() <= ks {
                    return self.lambda2[(j + ks) as usize];
                }
            }
            0.0
        };
        let k = self.geometry.eccentricity_permeance_orders as i64;
        let d = self.d as i64;
        let shmax = k / d;
        let mut psi_i = Vec::new();
        let mut psi_pm = Vec::new();
        for sh in -shmax..=shmax {
            let mut mi = [[zero; 3]; 3];
            let mut mp: [Vec<(Complex64, Complex64)>; 3] = [
                vec![(zero, zero); self.pm.len()],
                vec![(zero, zero); self.pm.len()],
                vec![(zero, zero); self.pm.len()],
            ];
            for (ph, (row, prow)) in mi.iter_mut().zip(mp.iter_mut()).enumerate() {
                for idx in 0..size as i64 {
                    let wc = self.w[ph][idx as usize].conj();
                    if wc == zero {
                        continue;
                    }
                    let src = idx - sh;
                    if !(0..=2 * m).contains(&src) {
                        continue;
                    }
                    for (q, v) in row.iter_mut().enumerate() {
                        *v += br_abc[src as usize][q] * wc;
                    }
                    for (kp, &(_, li, _)) in self.pm.iter().enumerate() {
                        let li = li as i64;
                        prow[kp].0 += pm_pattern(li, src) * wc;
                        prow[kp].1 += pm_pattern(-li, src) * wc;
                    }
                }
            }
            psi_i.push(mi);
            psi_pm.push(mp);
        }
        FastTables {
            g_abc,
            psi_shift_max: shmax,
            psi_i,
            psi_pm,
        }
    }

    /// Machine description the model was built from.
    pub fn geometry(&self) -> &MachineGeometry {
        &self.geometry
    }

    /// Derived radii and materials.
    pub fn derived(&self) -> &DerivedGeometry {
        &self.derived
    }

    /// Winding layout.
    pub fn winding(&self) -> &Winding {
        &self.winding
    }

    /// Amplitude of the fundamental of the PM flux linkage ψ_f [Wb] (amplitude-invariant
    /// dq value: `ψ_a = ψ_f cos θ_e + harmonics`), from the slotted PM field at r_s.
    pub fn pm_flux_linkage(&self) -> f64 {
        self.psi_pm
    }

    /// Lattice step d of the spatial orders present (4 = N_t for 36/32).
    pub fn order_step(&self) -> usize {
        self.d
    }

    /// Carter factor K_c of the slot openings (the mean slot permeance Λ_0 is 1/K_c).
    pub fn carter_factor(&self) -> f64 {
        super::field::carter_factor(
            self.geometry.slot_opening_m,
            self.derived.slot_pitch,
            self.derived.effective_gap,
        )
    }

    /// Slot permeance: Carter-type dip depth β and coefficients Λ_0..Λ_K.
    pub fn slot_permeance(&self) -> (f64, &[f64]) {
        (self.slot.beta, &self.slot.coeffs)
    }

    /// PM field harmonics at the stator surface: (order ν, B_r amplitude [T]);
    /// `B_r = Σ b_ν cos(ν(α − θ_m − α_a))` before slotting, B_t = 0 on the iron.
    pub fn pm_harmonics(&self) -> Vec<(f64, f64)> {
        self.pm.iter().map(|&(nu, _, b)| (nu, b)).collect()
    }

    /// Mechanical angle of the phase-a axis [rad] (0 for the 36/32 layout).
    #[cfg(test)]
    pub(super) fn phase_a_axis(&self) -> f64 {
        self.phase_a_axis
    }

    /// Number of α-quadrature points of the reference: the smallest grid on which
    /// the trapezoidal rule is exact for the integrands (bandwidth 2V + 2K + 1 for
    /// field orders ≤ V and K eccentricity orders), N = 2V + 2K + 2.
    pub fn quadrature_points(&self) -> usize {
        let v = self.m * self.d;
        let k = self.geometry.eccentricity_permeance_orders;
        2 * v + 2 * k + 2
    }

    fn compute_pm_flux_linkage(&self) -> f64 {
        let n = 64;
        let p = self.geometry.pole_pairs as f64;
        let mut acc = Complex64::new(0.0, 0.0);
        for k in 0..n {
            let th_e = 2.0 * PI * k as f64 / n as f64;
            let (br, _) = self.field_spectrum([0.0; 3], th_e / p);
            let psi = self.linkage(&br, 0);
            acc += psi * Complex64::from_polar(1.0, -th_e);
        }
        (acc * (2.0 / n as f64)).norm()
    }

    /// ψ of `phase` from a two-sided radial spectrum: l r_s ∫ B_r W dα = 2π l r_s Σ b_m conj(W_m).
    fn linkage(&self, br: &[Complex64], phase: usize) -> f64 {
        let s: Complex64 = br
            .iter()
            .zip(self.w[phase].iter())
            .map(|(b, w)| b * w.conj())
            .sum();
        2.0 * PI * self.geometry.stack_length_m * self.derived.r_s * s.re
    }

    fn check_inputs(&self, i_abc: [f64; 3], theta_m: f64, e_m: f64) -> Result<f64, AirgapError> {
        for (k, name) in ["i_a", "i_b", "i_c"].iter().enumerate() {
            if !i_abc[k].is_finite() {
                return Err(AirgapError::NonFiniteInput {
                    name,
                    value: i_abc[k],
                });
            }
        }
        if !theta_m.is_finite() {
            return Err(AirgapError::NonFiniteInput {
                name: "theta_m",
                value: theta_m,
            });
        }
        if !e_m.is_finite() {
            return Err(AirgapError::NonFiniteInput {
                name: "e_m",
                value: e_m,
            });
        }
        let d0 = self.geometry.air_gap_m;
        let limit = CONTACT_GAP_FRACTION * d0;
        let eps = e_m / self.derived.effective_gap;
        if e_m.abs() >= limit {
            return Err(AirgapError::RotorStatorContact {
                e_m,
                clearance_m: d0 - e_m.abs(),
                air_gap_m: d0,
                limit_m: limit,
                eps,
            });
        }
        Ok(eps)
    }

    /// Slotted two-sided spectra (B_r, B_t) at r_s, stator frame, no eccentricity.
    ///
    /// `B_r = λ (B_r,pm + B_r,a)`, `B_t = μ0 K − (μ0/(r_s Λ_0)) λ' F`.
    fn field_spectrum(&self, i_abc: [f64; 3], theta_m: f64) -> (Vec<Complex64>, Vec<Complex64>) {
        self.field_spectrum_slotted(i_abc, Some(theta_m))
    }

    /// [`Self::field_spectrum`], the PM field left out when `theta_m` is `None`.
    fn field_spectrum_slotted(
        &self,
        i_abc: [f64; 3],
        theta_m: Option<f64>,
    ) -> (Vec<Complex64>, Vec<Complex64>) {
        let (m, m0) = (self.m, self.m0);
        let size = 2 * m + 1;
        let zero = Complex64::new(0.0, 0.0);
        let mut sr = vec![zero; size];
        let mut bt = vec![zero; size];
        let mut mmf = vec![zero; size];
        // Armature (linear in the currents); orders |m| ≤ m0.
        for idx in (m - m0)..=(m + m0) {
            let mut r = zero;
            let mut t = zero;
            let mut f = zero;
            for (ph, &i) in i_abc.iter().enumerate() {
                r += self.ar[ph][idx] * i;
                t += self.at[ph][idx] * i;
                f += self.w[ph][idx] * i;
            }
            sr[idx] = r;
            bt[idx] = t;
            mmf[idx] = f;
        }
        // PM: ½ b_ν e^{−iν(θ + α_a)} at +ν and its conjugate at −ν.
        if let Some(theta_m) = theta_m {
            let shift = theta_m + self.phase_a_axis;
            for &(nu, li, b) in &self.pm {
                let c = Complex64::from_polar(0.5 * b, -nu * shift);
                sr[m + li] += c;
                sr[m - li] += c.conj();
            }
        }
        // Slotting of the radial field and fringing of the armature MMF.
        let ks = self.geometry.slot_permeance_harmonic_count as i64;
        let mut br = vec![zero; size];
        for src in (m - m0)..=(m + m0) {
            let (v, f) = (sr[src], mmf[src]);
            for (j, (&l, &fr)) in self.lambda2.iter().zip(self.fringe2.iter()).enumerate() {
                let dst = (src as i64 + (j as i64 - ks) * self.qs as i64) as usize;
                br[dst] += v * l;
                bt[dst] += f * fr;
            }
        }
        (br, bt)
    }

    /// Two-sided eccentricity coefficients ε_k (index k + K) and E = ε² (index k + 2K).
    fn eccentricity_spectra(&self, eps: f64) -> (Vec<Complex64>, Vec<Complex64>) {
        let k = self.geometry.eccentricity_permeance_orders;
        let c = eccentricity_coeffs(eps, k);
        let mut e1 = vec![Complex64::new(0.0, 0.0); 2 * k + 1];
        e1[k] = Complex64::new(c[0], 0.0);
        for (j, &cj) in c.iter().enumerate().skip(1) {
            // c_j cos(j(α − π/2)) = (c_j/2)(e^{−ijπ/2} e^{ijα} + e^{ijπ/2} e^{−ijα})
            let ph = Complex64::from_polar(0.5 * cj, -(j as f64) * PI / 2.0);
            e1[k + j] = ph;
            e1[k - j] = ph.conj();
        }
        let mut e2 = vec![Complex64::new(0.0, 0.0); 4 * k + 1];
        for (a, &x) in e1.iter().enumerate() {
            for (b, &y) in e1.iter().enumerate() {
                e2[a + b] += x * y;
            }
        }
        (e1, e2)
    }

    /// (X∗Y)_q on the lattice (two-sided arrays, index m + M).
    fn conv_at(&self, x: &[Complex64], y: &[Complex64], q: i64) -> Complex64 {
        let m = self.m as i64;
        let lo = (-m).max(q - m);
        let hi = m.min(q + m);
        let mut s = Complex64::new(0.0, 0.0);
        for a in lo..=hi {
            s += x[(a + m) as usize] * y[(q - a + m) as usize];
        }
        s
    }

    /// Closed-form evaluation (no quadrature): forces, torque and flux linkage from
    /// sums over pairs of spatial harmonics.
    ///
    /// `i_abc` instantaneous phase currents [A]; `theta_m` mechanical rotor angle
    /// [rad] (θ_m = 0: d axis on the phase-a axis); `e_m` eccentricity [m],
    /// `e = z_stator − z_rotor` (paper eq. 18), positive when the stator centre is
    /// above the rotor centre, i.e. the gap is smallest at the top (α = π/2, eq. 19).
    ///
    /// Same law as [`Self::evaluate_naive`] with the input-independent work
    /// moved to [`AirgapModel::new`]: `G = Σ_ph i_ph G_ph + Σ_k (c_k P_k + c̄_k P̄_k)`
    /// from per-ampere slotted spectra `G_ph` and the slotted unit patterns `P_k`
    /// of the PM harmonics; the phasors `c_k ∝ e^{−i(2k+1) p (θ_m + α_a)}` by the
    /// recurrence `c_{k+1} ∝ c_k z²`, `z = e^{−ip(θ_m + α_a)}` (one sin/cos per
    /// call); each `(G²)_q` once, over pairs (a, q − a) taken once; the flux
    /// linkage by the precomputed linear map of the inputs. No heap allocation
    /// per call (a per-thread work buffer).
    pub fn evaluate(
        &self,
        i_abc: [f64; 3],
        theta_m: f64,
        e_m: f64,
    ) -> Result<AirgapOutput, AirgapError> {
        let eps = self.check_inputs(i_abc, theta_m, e_m)?;
        let m = self.m as i64;
        let size = 2 * self.m + 1;
        let k = self.geometry.eccentricity_permeance_orders;
        let ki = k as i64;
        let d = self.d as i64;
        let ks = self.geometry.slot_permeance_harmonic_count as i64;
        let qs = self.qs as i64;
        let zero = Complex64::new(0.0, 0.0);
        let (i_a, i_b, i_c) = (i_abc[0], i_abc[1], i_abc[2]);
        SCRATCH.with_borrow_mut(|buf| {
            buf.clear();
            buf.resize(size + self.pm.len() + 2 * k + 1, zero);
            let (g, rest) = buf.split_at_mut(size);
            let (cpm, e1) = rest.split_at_mut(self.pm.len());
            // Armature: linear in the currents.
            for (gi, t) in g.iter_mut().zip(self.fast.g_abc.iter()) {
                *gi = t[0] * i_a + t[1] * i_b + t[2] * i_c;
            }
            // PM phasors c_k = ½ b_k e^{−iν_k shift}, ν_k = (2k + 1) p.
            let shift = theta_m + self.phase_a_axis;
            let z = Complex64::from_polar(1.0, -(self.geometry.pole_pairs as f64) * shift);
            let z2 = z * z;
            let mut zp = z;
            for (c, &(_, _, b)) in cpm.iter_mut().zip(self.pm.iter()) {
                *c = zp * (0.5 * b);
                zp *= z2;
            }
            // Slotted PM field: c_k λ_j at li + j Q_s/d, c̄_k λ_j at −li + j Q_s/d.
            for (c, &(_, li, _)) in cpm.iter().zip(self.pm.iter()) {
                let (cp, cn) = (*c, c.conj());
                let li = li as i64;
                for (j, &l) in self.lambda2.iter().enumerate() {
                    let off = (j as i64 - ks) * qs;
                    g[(m + li + off) as usize] += cp * l;
                    g[(m - li + off) as usize] += cn * l;
                }
            }
            // Eccentricity ε_s = Σ_j e1_j e^{ijα} (eq. 22 and its higher orders).
            let s = (1.0 - eps * eps).sqrt();
            let bq = eps / (1.0 + s);
            e1[k] = Complex64::new(1.0 / s, 0.0);
            let mut bk = 1.0;
            for j in 1..=k {
                bk *= bq;
                let ph = minus_i_pow(j) * (bk / s);
                e1[k + j] = ph;
                e1[k - j] = ph.conj();
            }
            // E = ε² at order kk: Σ_{a+b=kk} e1_a e1_b.
            let e2 = |kk: i64| -> Complex64 {
                let lo = (-ki).max(kk - ki);
                let hi = ki.min(kk + ki);
                let mut acc = zero;
                for a in lo..=hi {
                    acc += e1[(a + ki) as usize] * e1[(kk - a + ki) as usize];
                }
                acc
            };
            // F_x + i F_z = (π l r/μ0) Σ_kk E_kk (G²)_{(−1−kk)/d};
            // T_s = (π l r²/μ0) Im Σ_kk E_kk (G²)_{−kk/d}; each (G²)_q once.
            let mut fsum = zero;
            let mut tsum = zero;
            let q_lo = (-1 - 2 * ki).div_euclid(d);
            let q_hi = (2 * ki).div_euclid(d) + 1;
            for q in q_lo..=q_hi {
                let kf = -1 - q * d;
                let kt = -q * d;
                let need_f = kf.abs() <= 2 * ki;
                let need_t = kt.abs() <= 2 * ki;
                if !(need_f || need_t) {
                    continue;
                }
                let c = conv_self(g, m, q);
                if need_f {
                    fsum += e2(kf) * c;
                }
                if need_t {
                    tsum += e2(kt) * c;
                }
            }
            let l = self.geometry.stack_length_m;
            let r = self.derived.r_s;
            let f = fsum * (PI * l * r / MU0);
            let t_stator = tsum.im * PI * l * r * r / MU0;
            // Flux linkage: ψ_ph = 2π l r_s Re Σ_sh e1_{sh d} S_ph(sh).
            let mut psi = [0.0; 3];
            let shm = self.fast.psi_shift_max;
            for sh in -shm..=shm {
                let c = e1[(sh * d + ki) as usize];
                let si = (sh + shm) as usize;
                let mi = &self.fast.psi_i[si];
                let mp = &self.fast.psi_pm[si];
                for ph in 0..3 {
                    let mut acc = mi[ph][0] * i_a + mi[ph][1] * i_b + mi[ph][2] * i_c;
                    for (cp, &(a, b)) in cpm.iter().zip(mp[ph].iter()) {
                        acc += cp * a + cp.conj() * b;
                    }
                    psi[ph] += (c * acc).re;
                }
            }
            let psi = psi.map(|v| 2.0 * PI * l * r * v);
            Ok(AirgapOutput::from_stator(f, t_stator, psi, eps))
        })
    }

    /// Reference of [`Self::evaluate`]: the same closed form computed directly
    /// (field spectrum rebuilt from the currents and θ_m with one sin/cos per
    /// PM harmonic, slotting convolved per call, flux linkage summed over the
    /// spectrum). Kept as the oracle of the fast path.
    pub(crate) fn evaluate_naive(
        &self,
        i_abc: [f64; 3],
        theta_m: f64,
        e_m: f64,
    ) -> Result<AirgapOutput, AirgapError> {
        let eps = self.check_inputs(i_abc, theta_m, e_m)?;
        let (br, bt) = self.field_spectrum(i_abc, theta_m);
        let g: Vec<Complex64> = br
            .iter()
            .zip(bt.iter())
            .map(|(r, t)| r + Complex64::i() * t)
            .collect();
        let (e1, e2) = self.eccentricity_spectra(eps);
        let k = self.geometry.eccentricity_permeance_orders as i64;
        let d = self.d as i64;
        let l = self.geometry.stack_length_m;
        let r = self.derived.r_s;
        // F_x + i F_z = (l r/(2μ0)) 2π Σ_k E_k (G²)_{−1−k};  T_s = (l r²/(2μ0)) 2π Im Σ_k E_k (G²)_{−k}.
        let mut fsum = Complex64::new(0.0, 0.0);
        let mut tsum = Complex64::new(0.0, 0.0);
        for kk in -2 * k..=2 * k {
            let ek = e2[(kk + 2 * k) as usize];
            if (-1 - kk).rem_euclid(d) == 0 {
                fsum += ek * self.conv_at(&g, &g, (-1 - kk) / d);
            }
            if kk.rem_euclid(d) == 0 {
                tsum += ek * self.conv_at(&g, &g, -kk / d);
            }
        }
        let f = fsum * (PI * l * r / MU0);
        let t_stator = tsum.im * PI * l * r * r / MU0;
        // Flux linkage: (ε B_r) on the lattice, only ε orders that are multiples of d.
        let mut ebr = vec![Complex64::new(0.0, 0.0); br.len()];
        let m = self.m as i64;
        for kk in -k..=k {
            if kk.rem_euclid(d) != 0 {
                continue;
            }
            let c = e1[(kk + k) as usize];
            let sh = kk / d;
            for idx in 0..br.len() as i64 {
                let src = idx - sh;
                if (0..=2 * m).contains(&src) {
                    ebr[idx as usize] += c * br[src as usize];
                }
            }
        }
        let psi = [
            self.linkage(&ebr, 0),
            self.linkage(&ebr, 1),
            self.linkage(&ebr, 2),
        ];
        Ok(AirgapOutput::from_stator(f, t_stator, psi, eps))
    }

    /// Complex amplitude of the stress wave of spatial order `order` (eqs. 24–27)
    /// in the stator and in the rotor frame (`c_rotor = c_stator e^{i n θ_m}`).
    pub fn stress_wave(
        &self,
        i_abc: [f64; 3],
        theta_m: f64,
        e_m: f64,
        order: i64,
    ) -> Result<StressWave, AirgapError> {
        let eps = self.check_inputs(i_abc, theta_m, e_m)?;
        let (br, bt) = self.field_spectrum(i_abc, theta_m);
        let (_, e2) = self.eccentricity_spectra(eps);
        let k = self.geometry.eccentricity_permeance_orders as i64;
        let d = self.d as i64;
        let mut pr = Complex64::new(0.0, 0.0);
        let mut pt = Complex64::new(0.0, 0.0);
        for kk in -2 * k..=2 * k {
            let q = order - kk;
            if q.rem_euclid(d) != 0 {
                continue;
            }
            let ek = e2[(kk + 2 * k) as usize];
            let sr = (self.conv_at(&br, &br, q / d) - self.conv_at(&bt, &bt, q / d)) / (2.0 * MU0);
            let st = self.conv_at(&br, &bt, q / d) / MU0;
            pr += ek * sr;
            pt += ek * st;
        }
        let rot = Complex64::from_polar(1.0, order as f64 * theta_m);
        Ok(StressWave {
            order,
            radial_stator: pr,
            tangential_stator: pt,
            radial_rotor: pr * rot,
            tangential_rotor: pt * rot,
        })
    }

    fn grids(&self) -> &Grids {
        self.grids.get_or_init(|| {
            let n = self.quadrature_points();
            let synth = |x: &[Complex64], alpha: f64| -> f64 {
                let m = self.m;
                let z = Complex64::from_polar(1.0, self.d as f64 * alpha);
                let mut zp = Complex64::new(1.0, 0.0);
                let mut s = x[m].re;
                for li in 1..=m {
                    zp *= z;
                    s += 2.0 * (x[m + li] * zp).re;
                }
                s
            };
            let mut lambda = vec![0.0; n];
            let mut fringe = vec![0.0; n];
            let mut ar: [Vec<f64>; 3] = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
            let mut at: [Vec<f64>; 3] = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
            let mut w: [Vec<f64>; 3] = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
            for j in 0..n {
                let a = 2.0 * PI * j as f64 / n as f64;
                lambda[j] = self.lambda_at(a);
                fringe[j] = self.fringe_at(a);
                for ph in 0..3 {
                    ar[ph][j] = synth(&self.ar[ph], a);
                    at[ph][j] = synth(&self.at[ph], a);
                    w[ph][j] = synth(&self.w[ph], a);
                }
            }
            Grids {
                n,
                lambda,
                fringe,
                ar,
                at,
                w,
            }
        })
    }

    /// Slot relative permeance λ(α) from its truncated series.
    pub(super) fn lambda_at(&self, alpha: f64) -> f64 {
        let q = self.geometry.slots as f64;
        self.slot
            .coeffs
            .iter()
            .enumerate()
            .map(|(k, c)| c * (k as f64 * q * (alpha - PI / q)).cos())
            .sum()
    }

    /// Fringing factor −(μ0/(r_s Λ_0)) ∂λ/∂α [T/A] from the truncated series.
    fn fringe_at(&self, alpha: f64) -> f64 {
        let q = self.geometry.slots as f64;
        let d: f64 = self
            .slot
            .coeffs
            .iter()
            .enumerate()
            .map(|(k, c)| -c * k as f64 * q * (k as f64 * q * (alpha - PI / q)).sin())
            .sum();
        -MU0 / (self.derived.r_s * self.slot.coeffs[0]) * d
    }

    /// Eccentricity permeance correction ε_s(α) (eq. 22, or more orders).
    fn ecc_at(c: &[f64], alpha: f64) -> f64 {
        c.iter()
            .enumerate()
            .map(|(k, ck)| ck * (k as f64 * (alpha - PI / 2.0)).cos())
            .sum()
    }

    /// Stator-frame quadrature (eqs. 24, 25, 28): stator forces, torque, flux, scale.
    fn quadrature_stator(&self, i_abc: [f64; 3], theta_m: f64, eps: f64) -> (AirgapOutput, f64) {
        let gr = self.grids();
        let n = gr.n;
        let c = eccentricity_coeffs(eps, self.geometry.eccentricity_permeance_orders);
        let shift = theta_m + self.phase_a_axis;
        let (mut fx, mut fz, mut t, mut scale) = (0.0, 0.0, 0.0, 0.0);
        let mut psi = [0.0; 3];
        for j in 0..n {
            let a = 2.0 * PI * j as f64 / n as f64;
            let pm: f64 = self
                .pm
                .iter()
                .map(|&(nu, _, b)| b * (nu * (a - shift)).cos())
                .sum();
            let mut ba = 0.0;
            let mut b_t = 0.0;
            let mut f = 0.0;
            for (ph, &i) in i_abc.iter().enumerate() {
                ba += i * gr.ar[ph][j];
                b_t += i * gr.at[ph][j];
                f += i * gr.w[ph][j];
            }
            let b_r = gr.lambda[j] * (pm + ba);
            let b_t = b_t + gr.fringe[j] * f;
            let es = Self::ecc_at(&c, a);
            let e2 = es * es;
            let p_r = (b_r * b_r - b_t * b_t) / (2.0 * MU0) * e2; // eq. 24
            let p_t = b_r * b_t / MU0 * e2; // eq. 25
            let (s, co) = a.sin_cos();
            fz += p_r * s + p_t * co; // eq. 28
            fx += p_r * co - p_t * s;
            t += p_t;
            scale += p_r.abs();
            for (acc, w) in psi.iter_mut().zip(gr.w.iter()) {
                *acc += b_r * es * w[j];
            }
        }
        let l = self.geometry.stack_length_m;
        let r = self.derived.r_s;
        let da = 2.0 * PI / n as f64;
        let out = AirgapOutput {
            f_stator_x: l * r * da * fx,
            f_stator_z: l * r * da * fz,
            f_rotor_x: f64::NAN,
            f_rotor_z: f64::NAN,
            torque_rotor: f64::NAN,
            torque_stator: l * r * r * da * t,
            flux_linkage_abc: psi.map(|v| l * r * da * v),
            eccentricity_ratio: eps,
        };
        (out, l * r * da * scale)
    }

    /// Rotor-frame quadrature (eqs. 26, 27, 29): force and torque on the rotor.
    fn quadrature_rotor(&self, i_abc: [f64; 3], theta_m: f64, eps: f64) -> (f64, f64, f64) {
        let n = self.quadrature_points();
        let c = eccentricity_coeffs(eps, self.geometry.eccentricity_permeance_orders);
        let m = self.m;
        let mut coef_r = vec![Complex64::new(0.0, 0.0); m + 1];
        let mut coef_t = vec![Complex64::new(0.0, 0.0); m + 1];
        let mut coef_f = vec![Complex64::new(0.0, 0.0); m + 1];
        for li in 0..=m {
            for (ph, &i) in i_abc.iter().enumerate() {
                coef_r[li] += self.ar[ph][m + li] * i;
                coef_t[li] += self.at[ph][m + li] * i;
                coef_f[li] += self.w[ph][m + li] * i;
            }
        }
        let (mut fx, mut fz, mut t) = (0.0, 0.0, 0.0);
        for j in 0..n {
            let a_r = 2.0 * PI * j as f64 / n as f64;
            let beta = a_r + theta_m; // stator-frame angle of this rotor point
            // PM field is fixed in the rotor frame.
            let pm: f64 = self
                .pm
                .iter()
                .map(|&(nu, _, b)| b * (nu * (a_r - self.phase_a_axis)).cos())
                .sum();
            // Stator slotting and winding move at −θ_m relative to the rotor.
            let z = Complex64::from_polar(1.0, self.d as f64 * beta);
            let mut zp = Complex64::new(1.0, 0.0);
            let mut ba = coef_r[0].re;
            let mut b_t = coef_t[0].re;
            let mut f = coef_f[0].re;
            for li in 1..=self.m0 {
                zp *= z;
                ba += 2.0 * (coef_r[li] * zp).re;
                b_t += 2.0 * (coef_t[li] * zp).re;
                f += 2.0 * (coef_f[li] * zp).re;
            }
            let b_r = self.lambda_at(beta) * (pm + ba);
            let b_t = b_t + self.fringe_at(beta) * f;
            let er = Self::ecc_at(&c, beta); // eq. 23: ε_r(θ, α) = ε_s(θ + α)
            let e2 = er * er;
            let p_r = (b_r * b_r - b_t * b_t) / (2.0 * MU0) * e2; // eq. 26
            let p_t = b_r * b_t / MU0 * e2; // eq. 27
            let (s, co) = beta.sin_cos();
            fz += p_r * s + p_t * co; // eq. 29
            fx += p_r * co - p_t * s;
            t += p_t;
        }
        let l = self.geometry.stack_length_m;
        let r = self.derived.r_s;
        let da = 2.0 * PI / n as f64;
        // Force and torque on the rotor: its surface normal is −e_r.
        (-l * r * da * fx, -l * r * da * fz, -l * r * r * da * t)
    }

    /// Reference evaluation by trapezoidal quadrature over α (spectrally exact: the
    /// grid exceeds the integrand bandwidth). Stator quantities in the stator frame
    /// (eqs. 24, 25, 28), rotor quantities in the rotor frame (eqs. 26, 27, 29).
    pub fn evaluate_quadrature(
        &self,
        i_abc: [f64; 3],
        theta_m: f64,
        e_m: f64,
    ) -> Result<QuadratureOutput, AirgapError> {
        let eps = self.check_inputs(i_abc, theta_m, e_m)?;
        let (mut out, scale) = self.quadrature_stator(i_abc, theta_m, eps);
        let (fx, fz, t) = self.quadrature_rotor(i_abc, theta_m, eps);
        out.f_rotor_x = fx;
        out.f_rotor_z = fz;
        out.torque_rotor = t;
        Ok(QuadratureOutput {
            output: out,
            radial_stress_scale: scale,
            points: self.quadrature_points(),
        })
    }
}

/// Times the closed form against the quadrature reference on `calls` random
/// operating points (seeded ChaCha8; currents up to 130 A with 5th/7th harmonics,
/// |e| up to 0.9 δ0). For benchmarks; no assertion.
pub fn benchmark_closed_form_vs_quadrature(
    model: &AirgapModel,
    calls: usize,
    seed: u64,
) -> Result<AirgapBenchmark, AirgapError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let d0 = model.geometry().air_gap_m;
    let inputs: Vec<([f64; 3], f64, f64)> = (0..calls.max(1))
        .map(|_| {
            let th: f64 = rng.random_range(0.0..2.0 * PI);
            let the = th * model.geometry().pole_pairs as f64;
            let i1: f64 = rng.random_range(0.0..130.0);
            let i5: f64 = rng.random_range(0.0..5.0);
            let i7: f64 = rng.random_range(0.0..3.0);
            let abc = [0.0, 1.0, 2.0].map(|k: f64| {
                let s = 2.0 * PI * k / 3.0;
                -i1 * (the - s).sin() + i5 * (5.0 * the + s).cos() + i7 * (7.0 * the - s).cos()
            });
            let e = rng.random_range(-0.9..0.9) * d0;
            (abc, th, e)
        })
        .collect();
    let _ = model.grids();
    let t0 = Instant::now();
    let mut closed = Vec::with_capacity(inputs.len());
    for &(i, th, e) in &inputs {
        closed.push(model.evaluate(i, th, e)?);
    }
    let closed_s = t0.elapsed().as_secs_f64() / inputs.len() as f64;
    let t0 = Instant::now();
    let mut direct = Vec::with_capacity(inputs.len());
    for &(i, th, e) in &inputs {
        direct.push(model.evaluate_naive(i, th, e)?);
    }
    let direct_s = t0.elapsed().as_secs_f64() / inputs.len() as f64;
    let t0 = Instant::now();
    let mut stator = Vec::with_capacity(inputs.len());
    for &(i, th, e) in &inputs {
        let eps = model.check_inputs(i, th, e)?;
        stator.push(model.quadrature_stator(i, th, eps));
    }
    let stator_s = t0.elapsed().as_secs_f64() / inputs.len() as f64;
    let t0 = Instant::now();
    let mut full = Vec::with_capacity(inputs.len());
    for &(i, th, e) in &inputs {
        full.push(model.evaluate_quadrature(i, th, e)?);
    }
    let full_s = t0.elapsed().as_secs_f64() / inputs.len() as f64;
    let mut worst: f64 = 0.0;
    for (c, q) in closed.iter().zip(full.iter()) {
        let o = &q.output;
        let diff = [
            c.f_stator_x - o.f_stator_x,
            c.f_stator_z - o.f_stator_z,
            c.f_rotor_x - o.f_rotor_x,
            c.f_rotor_z - o.f_rotor_z,
        ]
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
        worst = worst.max(diff / q.radial_stress_scale);
    }
    Ok(AirgapBenchmark {
        calls: inputs.len(),
        quadrature_points: model.quadrature_points(),
        closed_form_s: closed_s,
        closed_form_direct_s: direct_s,
        quadrature_stator_s: stator_s,
        quadrature_full_s: full_s,
        max_force_difference: worst,
    })
}

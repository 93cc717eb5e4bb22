//! Analytic air-gap field, Maxwell stress, unbalanced magnetic force (UMF) and
//! electromagnetic torque of the outer-rotor surface-magnet hub PMSM.
//!
//! Source: "Analysis of longitudinal-vertical coupling vibration of four hub motors
//! driven electric vehicle under unsteady condition" (here: the four-hub EV paper),
//! § "UMFs model of the hub motor", eqs. 18–29, Figs. 3–4, Table 2; machine data
//! from Table 1 of the six-by-six IWM vehicle paper. Field solutions: Zhu, Howe &
//! Chan, IEEE Trans. Magn. 38(1), 2002 (2D polar PM field, outer rotor); Zhu & Howe,
//! IEEE Trans. Magn. 29(1), 1993, parts II–III (armature current sheet, slot
//! relative permeance); Carter factor. Details of each block in `field` and
//! `winding`.
//!
//! # Inputs, frames and signs
//! - Motor plane with axes x (horizontal) and z (vertical, up); the circumferential
//!   angle α is measured from +x towards +z (eq. 28 projects the radial stress on
//!   `sin α`), the mechanical rotor angle θ_m in the same sense. For a wheel whose
//!   axis points along +y (ISO 8855, vehicle left), +θ_m is a rotation about −y; the
//!   caller maps signs.
//! - θ_m = 0 puts the rotor d axis on the phase-a axis (α = 0, the centre of tooth 0);
//!   the electrical angle is θ_e = p θ_m. The d axis is the centre of a magnet
//!   magnetised radially outward (for the outer rotor its gap face is a south pole,
//!   the gap field there points outward, +e_r). Phase currents follow the
//!   amplitude-invariant Park convention of [`super::transforms`]:
//!   `i_a = i_d cos θ_e − i_q sin θ_e`, b and c lag by 120°.
//! - Eccentricity `e_m = z_stator − z_rotor` (eq. 18, z_i2 − z_i1 with i2 the stator,
//!   i1 the rotor + tyre): the vertical offset of the stator centre above the rotor
//!   centre, i.e. e > 0 when the rotor centre lies below the stator centre. With
//!   eq. 19, `δ_s(α) = δ − e cos(α − π/2)`, the gap is then smallest at the top
//!   (α = π/2), as it must be for an inner stator raised inside an outer rotor. The
//!   caller passes the total relative displacement (static bearing sag included,
//!   if it is to count); ε = e/δ with the effective gap δ = δ0 + h_m/μ_r.
//! - Contact: the mechanical clearance is δ0 (1 mm), far below δ (4.8 mm), so the
//!   rotor touches the stator at ε = δ0/δ ≈ 0.21 long before the permeance series
//!   of eq. 22 becomes singular at ε = 1. [`AirgapModel::evaluate`] therefore
//!   returns [`AirgapError::RotorStatorContact`] when |e| ≥ 0.95 δ0
//!   ([`CONTACT_GAP_FRACTION`]), reporting e, the clearance left δ0 − |e| and ε.
//!
//! # Field model (at the stator surface r = r_s)
//! 1. **PM field**: radially magnetised surface magnets, pole arc α_p, exact 2D
//!    solution in polar coordinates for the outer rotor (magnets between
//!    R_m = r_s + δ0 and R_r = R_m + h_m, iron of infinite permeability behind both):
//!    `B_r,pm = Σ_k b_ν cos(ν(α − θ_m))`, ν = (2k−1)p (16, 48, 80, … for p = 16),
//!    `b_ν ∝ sin((2k−1)πα_p/2)/(2k−1)` times the 2D gap/magnet attenuation. The PM
//!    tangential field vanishes on the iron surface r_s (it is non-zero inside the
//!    gap, see `field::pm_harmonic_at`). Chosen over the plain MMF-permeance model
//!    because it gives the correct 2D attenuation of the high orders across the
//!    4.8 mm magnetic gap and the tangential field consistently.
//! 2. **Armature reaction**: MMF `F(α, t) = Σ_k i_k(t) W_k(α)` of the double-layer
//!    tooth-coil winding, field of the equivalent current sheet
//!    `K_z = −(1/r_s) ∂F/∂α` by the same 2D solution: `B_r,a = Σ_ν T_r(ν) F_ν`
//!    (→ μ0 F/δ for a thin gap), `B_t = μ0 K_z` (Ampère; see 3. for slotting). 36/32 winding orders:
//!    ν = 4n, n ≢ 0 (mod 3): sub-harmonics 4, 8; working harmonic 16; super-harmonics
//!    20, 28, 32, 40, 44, 52, … (k_w = 0.0607, 0.1399, **0.9452**, 0.9452, 0.1399,
//!    0.0607, 0.0607, 0.1399, 0.9452, …, period 36 in ν). Under positive-sequence
//!    currents ν ≡ 4 (mod 12) turn forward, ν ≡ 8 (mod 12) backward; ν ≡ 0 (mod 12)
//!    cancel (they appear only with zero-sequence current).
//! 3. **Slotting**: `B_r = λ(α)(B_r,pm + B_r,a)`, λ the real relative permeance of
//!    the Q_s slot openings (orders k Q_s): a cosine flux dip per opening whose depth
//!    2β is the conformal-map value (Freeman, Zhu–Howe) and whose width carries
//!    Carter's flux deficit, so that the mean permeance is exactly 1/K_c (for the
//!    reference machine b_o/δ = 0.62, where Zhu–Howe's 0.8 b_o width would carry only
//!    0.38 of it). The tangential field at the stator surface is Ampère's law applied
//!    to the permeance-weighted MMF,
//!    `B_t = −(μ0/r_s)[∂F/∂α + (λ'/Λ_0) F]` = current sheet + fringing of the armature
//!    MMF at the tooth edges. Without the fringing term the stress at r_s, where the
//!    current sheet sits exactly in the permeance dips, misses the tooth-tip forces
//!    and gives 3.2 % less torque than `Σ i dψ/dθ`; with it the Maxwell torque equals
//!    the co-energy torque to first order in the slot permeance, independent of the
//!    2D transfer functions (measured: 0.05 % at rated current). The PM field is not
//!    given a fringing term, so the model has no cogging torque (for 36/32 it would
//!    lie at LCM(Q_s, 2p) f_r = 288 f_r = 18 f_c).
//! 4. **Eccentricity** (eqs. 19–23): the paper's correction multiplies the field by
//!    ε_s(α) (stator frame) or ε_r(θ, α) = ε_s(θ + α) (rotor frame); the stress by
//!    its square (eqs. 24–27). `eccentricity_permeance_orders = 1` keeps the two
//!    terms of eqs. 22–23; more orders follow the exact series of 1/(1 − ε cos x).
//!
//! # Stress, forces, torque
//! `p_r = (B_r² − B_t²) ε²/(2μ0)`, `p_t = B_r B_t ε²/μ0` (eqs. 24–27) act on the
//! stator surface (outward normal e_r). On the stator:
//! `F_z = l r ∫ (p_r sin α + p_t cos α) dα` (eq. 28),
//! `F_x = l r ∫ (p_r cos α − p_t sin α) dα`, `T_stator = l r² ∫ p_t dα`.
//! The rotor-frame integral of eq. 29, `l r ∫ (p_r sin(θ+α) + p_t cos(θ+α)) dα_r`
//! with the rotor-frame field, is the same integral after α_s = α_r + θ; the force
//! on the rotor is its negative (the rotor surface has normal −e_r), as is the
//! torque: `T_rotor = −l r² ∫ p_t dα`. At rated current and i_d = 0 the mean
//! `T_rotor` equals `1.5 p ψ_f i_q` (ψ_f from this field model; 451.04 vs 451.27 N·m, tested).
//! Because the same physical field is integrated, **the net force on the rotor is
//! the exact reaction of the force on the stator in any frame**; the quadrature
//! reference computes both independently (stator frame, rotor frame) and the tests
//! check `F_rotor = −F_stator` to round-off.
//!
//! **Closed form**: with `G = B_r + i B_t = Σ_ν g_ν e^{iνα}` (complex amplitudes per
//! spatial order, recomputed at each call from the currents and θ_m) and
//! `E = ε² = Σ_k E_k e^{ikα}`:
//! `F_x + i F_z = (π l r/μ0) Σ_k E_k (G²)_{−1−k}`, `T_stator = (π l r²/μ0) Im Σ_k E_k (G²)_{−k}`,
//! `(G²)_n = Σ_ν g_ν g_{n−ν}`: the α-integral becomes a sum over pairs of harmonics
//! whose orders add to −1−k (force) or −k (torque). With the two-term ε only
//! k = 0, ±1, ±2 exist and, all field orders being multiples of N_t = 4, only the
//! 0-order term survives: `F_z = 2π l r c_0 c_1 ⟨p_r⟩`, `F_x = −2π l r c_0 c_1 ⟨p_t⟩`,
//! `T_stator = 2π l r² (c_0² + c_1²/2) ⟨p_t⟩` (⟨·⟩ the spatial mean of the stress
//! without ε, c_0, c_1 of eq. 22). [`AirgapModel::evaluate_quadrature`] keeps the
//! trapezoidal α-quadrature as the reference.
//!
//! # Order algebra (which frequencies each quantity can contain)
//! Write each field component as `e^{i(να − 2π f t)}` in the stator frame (signed
//! ν, f; every real field carries the conjugate (−ν, −f) too), f_r = n/60,
//! f_c = p f_r, N_t = gcd(Q_s, p) = 4.
//! - PM: `ν = q p + j Q_s`, `f = q f_c`, q odd, j the slot-permeance order.
//! - Armature, for a current component at signed frequency f_h of sequence σ
//!   (σ = +1 positive, −1 negative; its conjugate has −f_h, −σ): `ν ≡ 4σ (mod 12)`,
//!   `ν ≡ 0 (mod 4)`, f = f_h; slotting shifts ν by j Q_s = 36 j ≡ 0 (mod 12).
//! - So every order is a multiple of 4 with a class ν mod 12: PM `4q`, armature `4σ`.
//!   A stress wave (product of two components) has order `m = ν_1 + ν_2`, frequency
//!   `f_1 + f_2`, and class the sum of the classes.
//!
//! 0-order wave (m = 0, class 0):
//! - PM×PM: `f = 18 k f_c` = k·LCM(2p, Q_s) f_r = 288 k f_r (slotting; cogging family).
//! - PM×armature: `q ≡ −σ (mod 3)`: `f = f_h + (6k − σ) f_c`.
//! - armature×armature: `σ_1 = −σ_2`: `f = f_h1 + f_h2`.
//!
//! N_t-order wave (m = −4, class 8; m = +4 is its conjugate): PM×armature
//! `q + σ ≡ 2 (mod 3)`; PM×PM `q_1 + q_2 = 2 − 18k`; armature×armature σ_1 = σ_2 = +1.
//!
//! Net force and torque: with the two-term ε (paper) **only the 0-order wave**
//! enters the UMF (weight c_0 c_1 ∝ ε, linear in ε for small ε) and the torque.
//! With K ≥ 2 eccentricity orders the m = −N_t wave adds at weight E_3 ∝ ε³ (and
//! m = +N_t at ε⁵); the torque gets the m = ±N_t waves at ε⁴.
//!
//! Consequences (sinusoidal currents f_c with σ = +1; dead-time harmonics 5f_c
//! σ = −1, 7f_c σ = +1; SVPWM sidebands f_s + k f_c with σ = +1 for k ≡ 1 (mod 3),
//! i.e. f_s − 2f_c, f_s + 4f_c, f_s − 8f_c, f_s + 10f_c, and σ = −1 for
//! k ≡ 2 (mod 3), i.e. f_s + 2f_c, f_s − 4f_c, f_s + 8f_c, f_s − 10f_c):
//!
//! | quantity | frequencies |
//! |---|---|
//! | UMF (stator = −rotor), 0-order, ∝ ε | 0, 6f_c, 12f_c, 18f_c…; f_s ± 3f_c, f_s ± 9f_c (from f_s + k f_c with the PM fundamental: f_s + (k ± 1) f_c ≡ 0 mod 3) |
//! | UMF, N_t-order (∝ ε³, only with K ≥ 2) | 2f_c, 4f_c, 8f_c, 10f_c…; f_s ± f_c, f_s ± 5f_c, f_s ± 7f_c, f_s ± 11f_c |
//! | torque (0-order tangential) | 0, 6f_c, 12f_c…; f_s ± 3f_c, f_s ± 9f_c; 2f_s ± 6k f_c from carrier pairs |
//! | flux linkage | f_c and the (2k−1)f_c, slot-modulated PM terms |
//!
//! This reproduces Table 2 of the paper row by row: current f_s ± 2f_c → 0-order
//! f_s ± 3f_c, N_t-order f_s ± f_c; f_s ± 4f_c → f_s ± 3f_c / f_s ± 5f_c; f_s ± 8f_c
//! → f_s ± 9f_c / f_s ± 7f_c; f_s ± 10f_c → f_s ± 9f_c / f_s ± 11f_c. The paper's
//! stator list of Fig. 4(b) (2f_c … 12f_c, f_s ± f_c, f_s ± 3f_c, f_s ± 9f_c) is the
//! union of the 0-order (6k f_c) and N_t-order (2f_c, 4f_c, 8f_c, 10f_c) families.
//! Note that 2f_c and 4f_c do *not* arise from the 0-order wave: the PM 3rd harmonic
//! (class 0) meets no armature order (classes 4, 8), so the paper's argument
//! "PM f_c, 3f_c, 5f_c × armature f_c, 5f_c, 7f_c gives 2f_c, 4f_c, …" holds for the
//! N_t-order wave only.
//!
//! **Stator vs rotor** (Fig. 4(b)–(c)): a stress wave (m, f) of the stator frame
//! is seen in the rotor frame at `f − m f_r`. The 0-order wave is frame-invariant
//! (f_s ± 3f_c, f_s ± 9f_c on both parts, as the paper notes). The m = −j N_t waves
//! at 2j f_c in the stator frame (PM² × slotting: orders 2jp − jQ_s) appear on the
//! rotor at `2j f_c + j N_t f_r = j Q_s f_r` (2p + N_t = Q_s here): Q_s f_r, 2Q_s f_r,
//! 3Q_s f_r — the rotor list of Fig. 4(c), "related to the number of stator slots".
//! Measured at rated current (tests): the N_t-order wave is strongest at 2f_c on
//! the stator and at Q_s f_r on the rotor; the 2N_t- and 3N_t-order waves carry
//! 2Q_s f_r and 3Q_s f_r on the rotor, their strongest rotor lines being 24 f_r and
//! 12 f_r (stator-frame −2f_c and 0). In general the rotor-frame lines of the
//! m = −j N_t wave sit at (96k + 36j) f_r, the stator-frame ones at (6k + 2j) f_c.
//! (The rotor-list entry f_s ± 9 f_r does not follow from these rules; the N_t-order
//! sidebands f_s ± f_c appear on the rotor at f_s ± 12 f_r.) These m ≠ 0 waves load
//! each part locally (ring modes: the stator's and rotor's own-frame frequencies
//! differ, see [`AirgapModel::stress_wave`]); a net force on a rigid part needs a
//! wave of order ±1 after the eccentricity weighting, which is frame-independent.
//! Hence this model returns `F_rotor = −F_stator` (Newton's third law for the field
//! in the gap), with identical spectra, rather than the different net-force spectra
//! the paper draws.
//!
//! # Left out
//! Saturation, finite iron permeability, end effects and skew (2D model), slot
//! leakage and the field inside the slots, fringing of the PM field at the tooth
//! edges (no cogging torque), magnet
//! eddy currents, damper effects of the rotor yoke, the eccentricity's own effect on
//! the 2D field beyond the permeance correction of eqs. 21–23, tilt/axial effects.

mod field;
mod geometry;
mod model;
mod winding;

pub use geometry::{DerivedGeometry, MachineGeometry};
pub use model::{
    AirgapBenchmark, AirgapModel, AirgapOutput, CONTACT_GAP_FRACTION, QuadratureOutput, StressWave,
    benchmark_closed_form_vs_quadrature,
};
pub use winding::{Coil, Winding};

/// Errors of the air-gap model.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AirgapError {
    /// A geometry or truncation parameter is out of range.
    #[error("air-gap geometry: `{param}` {msg}")]
    InvalidGeometry { param: &'static str, msg: String },
    /// The slot/pole combination admits no balanced tooth-coil winding.
    #[error("air-gap winding: {0}")]
    WindingInfeasible(String),
    /// An input of `evaluate` is NaN or infinite.
    #[error("air-gap input `{name}` is not finite ({value})")]
    NonFiniteInput { name: &'static str, value: f64 },
    /// The rotor is about to touch the stator.
    #[error(
        "rotor about to touch the stator: eccentricity e = {e_m:.4e} m leaves a clearance of {clearance_m:.4e} m \
         of the {air_gap_m:.4e} m air gap (limit |e| < {limit_m:.4e} m = 0.95 δ0; ε = e/δ = {eps:.4}); \
         check the bearing stiffness or add a contact element"
    )]
    RotorStatorContact {
        e_m: f64,
        clearance_m: f64,
        air_gap_m: f64,
        limit_m: f64,
        eps: f64,
    },
}

#[cfg(test)]
mod tests;

//! Magic Formula 5.2 — pure longitudinal slip force F_x0(κ, F_z).
//!
//! # Law (Pacejka, *Tyre and Vehicle Dynamics*, 2nd ed. 2006 / 3rd ed. 2012:
//! eqs. 4.E9–4.E18 for F_x0, with the nominal-load and friction scaling of
//! 4.E1–4.E2 and 4.E7–4.E8), γ = 0, no turn slip (ζ1 = 1), no
//! inflation-pressure terms:
//!
//! ```text
//! F'_z0 = λ_Fz0 F_z0                      F_z0 = FNOMIN            [N]
//! df_z  = (F_z − F'_z0) / F'_z0                                    [–]
//! F_x0  = D_x sin[C_x atan{B_x κ_x − E_x (B_x κ_x − atan(B_x κ_x))}] + S_Vx   [N]
//! κ_x   = κ + S_Hx
//! C_x   = p_Cx1 λ_Cx                                   (> 0)
//! D_x   = μ_x F_z ζ1
//! μ_x   = (p_Dx1 + p_Dx2 df_z) (1 − p_Dx3 γ²) λ*_μx    (γ = 0 here)
//! E_x   = (p_Ex1 + p_Ex2 df_z + p_Ex3 df_z²) {1 − p_Ex4 sgn(κ_x)} λ_Ex,  E_x ≤ 1
//! K_xκ  = F_z (p_Kx1 + p_Kx2 df_z) exp(p_Kx3 df_z) λ_Kxκ           [N per unit slip]
//! B_x   = K_xκ / (C_x D_x + ε_x)
//! S_Hx  = (p_Hx1 + p_Hx2 df_z) λ_Hx
//! S_Vx  = F_z (p_Vx1 + p_Vx2 df_z) λ_Vx λ'_μx ζ1                   [N]
//! λ*_μx = λ_μx                            (no speed dependence: λ_μV = 0)
//! λ'_μx = A_μ λ*_μx / (1 + (A_μ − 1) λ*_μx),  A_μ = 10   (eq. 4.E8)
//! ```
//!
//! sgn(0) = 0. ε_x = [`EPSILON_X`] only keeps B_x finite when D_x → 0. For
//! F_z ≤ 0 (wheel lifted off) the force is 0. The curve passes through
//! (κ = −S_Hx, S_Vx), its slope there is B_x C_x D_x = K_xκ·C_xD_x/(C_xD_x+ε_x),
//! and for C_x > 1 its extremes are S_Vx ± D_x.
//!
//! # Slip convention
//! κ = −V_sx / |V_x| with slip velocity V_sx = V_x − r_e Ω (V_x: longitudinal
//! speed of the wheel centre, r_e: effective rolling radius, Ω: wheel spin
//! rate, positive rolling forward). Driving (r_e Ω > V_x) gives κ > 0 and
//! F_x > 0; braking gives κ < 0 and F_x < 0. This is the ISO/Pacejka
//! convention. It is singular at V_x = 0; see [`super::relaxation`] for the
//! transient slip that the force element should feed into [`Mf52Longitudinal::fx`].
//!
//! # How eq. (9) of the four-hub-motor EV paper differs from this standard form
//! The paper ("Analysis of longitudinal-vertical coupling vibration of four hub
//! motors driven electric vehicle under unsteady condition", eq. 9) writes
//! F_x = D_x sin(C_x atan(B_x s_x − E_x(B_x s_x − atan(B_x s_x)))) + S_Vx with:
//! 1. **S_Vx = P_Vx1 + P_Vx2 df_z** — no F_z factor (nor λ_Vx λ'_μx ζ1), so its
//!    P_Vx would be a force in N, not a force per unit load as in the `.tir`
//!    coefficients; with the standard dimensionless PVX values it would be a
//!    negligible shift of order 10⁻⁵ N.
//! 2. **F_z0 is the static wheel load** of the vehicle ("wheel vertical load under
//!    … stationary condition"), which differs between axles (a ≠ b in its Table 1),
//!    instead of the tyre's nominal load F'_z0 = λ_Fz0 FNOMIN. The fitted load
//!    dependence (PDX2, PEX2/3, PKX2/3, PHX2, PVX2) therefore refers to another
//!    reference load in the paper than in a property file.
//! 3. **No scaling factors**: λ_Cx, λ_μx, λ_Ex, λ_Kxκ, λ_Hx, λ_Vx and λ_Fz0 are all
//!    absent (equivalently 1), and so is λ'_μx.
//! 4. μ_x = P_Dx1 + P_Dx2 df_z has no camber term and D_x = μ_x F_z no ζ1 (both
//!    neutral at γ = 0 without turn slip, as here); the E_x ≤ 1 limit is not stated.
//! 5. **Slip**: s = −v_sx/|u| with v_sx = u − r_w ω, where u is the vehicle speed and
//!    r_w = 0.29 m the wheel rolling radius from its Table 1 (not a load-dependent
//!    effective rolling radius r_e), s_x = s + S_Hx. The sign convention is the same
//!    as here (driving ⇒ s > 0); the paper does not say how s is formed at u = 0
//!    during its launch from rest.
//!
//! The sgn(s_x) in E_x, B_x = K_xκ/(C_x D_x + ε_x), C_x = P_Cx1 and
//! K_xκ = F_z (P_Kx1 + P_Kx2 df_z) e^{P_Kx3 df_z} are the same as the standard.
//! To reproduce the paper exactly, set all λ = 1, FNOMIN = the static wheel load
//! and PVX1 = PVX2 = 0 (then both S_Vx forms vanish).
//!
//! # Left out
//! Camber (p_Dx3 is read but γ = 0), combined slip (F_x reduction by α),
//! inflation pressure, turn slip, speed-dependent friction (λ_μV), rolling
//! resistance, and the validity limits KPUMIN/KPUMAX/FZMAX of the fit.

// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::tir::{LongitudinalCoefficients, ScalingCoefficients, Tir, TirError};

/// ε_x in B_x = K_xκ/(C_x D_x + ε_x), N. Small against any loaded C_x D_x.
pub const EPSILON_X: f64 = 1e-6;

/// A_μ of the digressive friction-scaling λ'_μx (Pacejka eq. 4.E8).
pub const A_MU: f64 = 10.0;

/// sgn with sgn(0) = 0 (f64::signum gives ±1 at ±0).
pub(crate) fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Slip velocity V_sx = V_x − r_e Ω, m/s.
pub fn slip_velocity(vx: f64, omega: f64, r_e: f64) -> f64 {
    vx - r_e * omega
}

/// Steady-state longitudinal slip κ = −V_sx/|V_x|; `None` at V_x = 0.
pub fn steady_slip(vx: f64, omega: f64, r_e: f64) -> Option<f64> {
    (vx != 0.0).then(|| -slip_velocity(vx, omega, r_e) / vx.abs())
}

/// Magic Formula 5.2 pure longitudinal slip model of one tyre.
#[derive(Debug, Clone, PartialEq)]
pub struct Mf52Longitudinal {
    fnomin: f64,
    unloaded_radius: f64,
    c: LongitudinalCoefficients,
    s: ScalingCoefficients,
    lmux_prime: f64,
}

/// Intermediate quantities of one evaluation (for tests and diagnostics).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mf52Parts {
    /// Wheel load F_z used, N.
    pub fz: f64,
    /// Normalised load change df_z.
    pub dfz: f64,
    /// Shifted slip κ_x = κ + S_Hx.
    pub kappa_x: f64,
    /// Stiffness factor B_x.
    pub b: f64,
    /// Shape factor C_x.
    pub c: f64,
    /// Peak factor D_x, N.
    pub d: f64,
    /// Curvature factor E_x (after the E_x ≤ 1 limit).
    pub e: f64,
    /// Horizontal shift S_Hx.
    pub shx: f64,
    /// Vertical shift S_Vx, N.
    pub svx: f64,
    /// Slip stiffness K_xκ, N.
    pub kxk: f64,
    /// Peak friction coefficient μ_x.
    pub mu_x: f64,
    /// Longitudinal force F_x0, N.
    pub fx: f64,
}

impl Mf52Parts {
    fn lifted_off(fz: f64) -> Self {
        Self {
            fz,
            dfz: 0.0,
            kappa_x: 0.0,
            b: 0.0,
            c: 0.0,
            d: 0.0,
            e: 0.0,
            shx: 0.0,
            svx: 0.0,
            kxk: 0.0,
            mu_x: 0.0,
            fx: 0.0,
        }
    }
}

impl Mf52Longitudinal {
    /// Builds the model from a typed `.tir` view; rejects parameter sets that
    /// give no usable curve (C_x ≤ 0, μ_x ≤ 0 or K_xκ ≤ 0 at the nominal load).
    pub fn from_tir(tir: &Tir) -> Result<Self, TirError> {
        tir.validate()?;
        let c = tir.longitudinal.clone();
        let s = tir.scaling.clone();
        const L: &str = "LONGITUDINAL_COEFFICIENTS";
        // Shape factor, friction and slip stiffness at the nominal load.
        for (v, key, what, why) in [
            (c.pcx1 * s.lcx, "PCX1", "shape factor C_x = PCX1·LCX", ""),
            (
                c.pdx1 * s.lmux,
                "PDX1",
                "friction at the nominal load μ_x = PDX1·LMUX",
                "",
            ),
            (
                c.pkx1 * s.lkx,
                "PKX1",
                "slip stiffness at the nominal load K_xκ/F_z = PKX1·LKX",
                " (driving slip must give a driving force)",
            ),
        ] {
            if !(v > 0.0) {
                return Err(tir.invalid(L, key, format!("{what} = {v} must be > 0{why}")));
            }
        }
        let lmux_star = s.lmux;
        let lmux_prime = A_MU * lmux_star / (1.0 + (A_MU - 1.0) * lmux_star);
        Ok(Self {
            fnomin: tir.vertical.fnomin,
            unloaded_radius: tir.dimension.unloaded_radius,
            c,
            s,
            lmux_prime,
        })
    }

    /// Scaled nominal load F'_z0 = λ_Fz0 FNOMIN, N.
    pub fn nominal_load(&self) -> f64 {
        self.fnomin * self.s.lfzo
    }

    /// FNOMIN as in the file (unscaled), N.
    pub fn fnomin(&self) -> f64 {
        self.fnomin
    }

    /// Unloaded radius R0, m.
    pub fn unloaded_radius(&self) -> f64 {
        self.unloaded_radius
    }

    /// Coefficients in use.
    pub fn coefficients(&self) -> &LongitudinalCoefficients {
        &self.c
    }

    /// Scaling factors in use.
    pub fn scaling(&self) -> &ScalingCoefficients {
        &self.s
    }

    /// Normalised load change df_z = (F_z − F'_z0)/F'_z0.
    pub fn dfz(&self, fz: f64) -> f64 {
        let fz0p = self.nominal_load();
        (fz - fz0p) / fz0p
    }

    /// Peak friction coefficient μ_x(F_z) (defined for any F_z; only
    /// meaningful for F_z > 0).
    pub fn peak_friction(&self, fz: f64) -> f64 {
        let dfz = self.dfz(fz);
        (self.c.pdx1 + self.c.pdx2 * dfz) * self.s.lmux
    }

    /// Slip stiffness K_xκ(F_z) = ∂F_x/∂κ at κ_x = 0 (up to ε_x), N; 0 for F_z ≤ 0.
    pub fn slip_stiffness(&self, fz: f64) -> f64 {
        if !(fz > 0.0) {
            return 0.0;
        }
        let dfz = self.dfz(fz);
        fz * (self.c.pkx1 + self.c.pkx2 * dfz) * (self.c.pkx3 * dfz).exp() * self.s.lkx
    }

    /// Horizontal shift S_Hx(F_z).
    pub fn horizontal_shift(&self, fz: f64) -> f64 {
        (self.c.phx1 + self.c.phx2 * self.dfz(fz)) * self.s.lhx
    }

    /// Vertical shift S_Vx(F_z), N; 0 for F_z ≤ 0.
    pub fn vertical_shift(&self, fz: f64) -> f64 {
        if !(fz > 0.0) {
            return 0.0;
        }
        fz * (self.c.pvx1 + self.c.pvx2 * self.dfz(fz)) * self.s.lvx * self.lmux_prime
    }

    /// F_x0 with all intermediate factors.
    pub fn fx_with_parts(&self, kappa: f64, fz: f64) -> Mf52Parts {
        if !(fz > 0.0) {
            return Mf52Parts::lifted_off(fz);
        }
        let c = &self.c;
        let s = &self.s;
        let dfz = self.dfz(fz);
        let shx = (c.phx1 + c.phx2 * dfz) * s.lhx;
        let kappa_x = kappa + shx;
        let cx = c.pcx1 * s.lcx;
        let mu_x = (c.pdx1 + c.pdx2 * dfz) * s.lmux;
        let dx = mu_x * fz;
        let ex =
            ((c.pex1 + c.pex2 * dfz + c.pex3 * dfz * dfz) * (1.0 - c.pex4 * sgn(kappa_x)) * s.lex)
                .min(1.0);
        let kxk = fz * (c.pkx1 + c.pkx2 * dfz) * (c.pkx3 * dfz).exp() * s.lkx;
        let bx = kxk / (cx * dx + EPSILON_X);
        let svx = fz * (c.pvx1 + c.pvx2 * dfz) * s.lvx * self.lmux_prime;
        let bk = bx * kappa_x;
        let fx = dx * (cx * (bk - ex * (bk - bk.atan())).atan()).sin() + svx;
        Mf52Parts {
            fz,
            dfz,
            kappa_x,
            b: bx,
            c: cx,
            d: dx,
            e: ex,
            shx,
            svx,
            kxk,
            mu_x,
            fx,
        }
    }

    /// Longitudinal force F_x0(κ, F_z), N (0 for F_z ≤ 0).
    pub fn fx(&self, kappa: f64, fz: f64) -> f64 {
        self.fx_with_parts(kappa, fz).fx
    }

    /// Analytic slope ∂F_x0/∂κ, N per unit slip (0 for F_z ≤ 0).
    ///
    /// At κ_x = 0 exactly, E_x is taken with sgn(0) = 0; the slope there does
    /// not depend on E_x.
    pub fn dfx_dkappa(&self, kappa: f64, fz: f64) -> f64 {
        let p = self.fx_with_parts(kappa, fz);
        if !(fz > 0.0) {
            return 0.0;
        }
        let x = p.b * p.kappa_x;
        let y = x - p.e * (x - x.atan());
        let dy = p.b * ((1.0 - p.e) + p.e / (1.0 + x * x));
        p.d * p.c * (p.c * y.atan()).cos() * dy / (1.0 + y * y)
    }

    /// Slip at which a brush model with the same slip stiffness and friction
    /// would slide in the whole contact patch, κ_sl = 3 D_x / K_xκ (Pacejka
    /// ch. 3, parabolic pressure); used as the deflection limit at low speed.
    /// `None` for F_z ≤ 0.
    pub fn full_sliding_slip(&self, fz: f64) -> Option<f64> {
        if !(fz > 0.0) {
            return None;
        }
        let k = self.slip_stiffness(fz);
        let d = self.peak_friction(fz) * fz;
        (k > 0.0 && d > 0.0).then(|| 3.0 * d / k)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::road::tyre::tir::{TirDimension, TirModel, TirVertical};
    use std::collections::BTreeMap;

    /// A parameter set that exercises every term: shifts, PEX4, and scaling
    /// factors ≠ 1. Coefficients of the Chrono sedan 245/40R18 PAC2002 file,
    /// with larger shifts so that they are visible.
    pub(crate) fn synthetic_tir() -> Tir {
        Tir {
            file: "synthetic".into(),
            model: TirModel::default(),
            dimension: TirDimension {
                unloaded_radius: 0.344,
                width: None,
                aspect_ratio: None,
                rim_radius: None,
            },
            vertical: TirVertical {
                fnomin: 4850.0,
                vertical_stiffness: None,
                vertical_damping: None,
            },
            longitudinal: LongitudinalCoefficients {
                pcx1: 1.6411,
                pdx1: 1.1739,
                pdx2: -0.16395,
                pdx3: 0.0,
                pex1: 0.46403,
                pex2: 0.25022,
                pex3: 0.067842,
                pex4: 0.12,
                pkx1: 22.303,
                pkx2: 0.48896,
                pkx3: 0.21253,
                phx1: 0.004,
                phx2: -0.002,
                pvx1: 0.02,
                pvx2: -0.01,
            },
            scaling: ScalingCoefficients {
                lfzo: 0.81,
                lcx: 1.05,
                lmux: 0.95,
                lex: 0.9,
                lkx: 1.1,
                lhx: 1.2,
                lvx: 0.8,
                lsgkp: 1.0,
            },
            relaxation: None,
            defaulted: vec![],
            key_lines: BTreeMap::new(),
        }
    }

    /// Independent transcription of eqs. 4.E9–4.E18 for the synthetic set.
    fn reference_fx(t: &Tir, kappa: f64, fz: f64) -> f64 {
        let (c, l) = (&t.longitudinal, &t.scaling);
        let fz0 = l.lfzo * t.vertical.fnomin;
        let df = fz / fz0 - 1.0;
        let lmp = 10.0 * l.lmux / (1.0 + 9.0 * l.lmux);
        let sh = l.lhx * (c.phx1 + df * c.phx2);
        let sv = l.lvx * lmp * fz * (c.pvx1 + df * c.pvx2);
        let k = kappa + sh;
        let cc = l.lcx * c.pcx1;
        let d = fz * l.lmux * (c.pdx1 + df * c.pdx2);
        let sign = if k > 0.0 {
            1.0
        } else if k < 0.0 {
            -1.0
        } else {
            0.0
        };
        let e = f64::min(
            1.0,
            l.lex * (c.pex1 + df * (c.pex2 + df * c.pex3)) * (1.0 - c.pex4 * sign),
        );
        let kx = l.lkx * fz * (c.pkx1 + df * c.pkx2) * (df * c.pkx3).exp();
        let b = kx / (cc * d + 1e-6);
        let x = b * k;
        d * (cc * (x - e * (x - x.atan())).atan()).sin() + sv
    }

    fn model() -> (Tir, Mf52Longitudinal) {
        let t = synthetic_tir();
        let m = Mf52Longitudinal::from_tir(&t).unwrap();
        (t, m)
    }

    #[test]
    fn matches_independent_transcription() {
        let (t, m) = model();
        for &fz in &[500.0, 2000.0, 3928.5, 6000.0, 9000.0] {
            for i in -100..=100 {
                let kappa = i as f64 * 0.01;
                let a = m.fx(kappa, fz);
                let b = reference_fx(&t, kappa, fz);
                assert!(
                    (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
                    "fz {fz} kappa {kappa}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn passes_through_minus_shx_with_value_svx() {
        let (t, m) = model();
        let (c, l) = (&t.longitudinal, &t.scaling);
        for &fz in &[1000.0, 3928.5, 7000.0] {
            let df = fz / (l.lfzo * t.vertical.fnomin) - 1.0;
            let sh = l.lhx * (c.phx1 + df * c.phx2);
            let sv = l.lvx * (10.0 * l.lmux / (1.0 + 9.0 * l.lmux)) * fz * (c.pvx1 + df * c.pvx2);
            let p = m.fx_with_parts(-sh, fz);
            assert_eq!(p.kappa_x, 0.0);
            assert!((p.shx - sh).abs() < 1e-15);
            assert!((p.fx - sv).abs() <= 1e-12 * sv.abs(), "{} vs {sv}", p.fx);
            assert!(sv.abs() > 1.0, "the test set must have a visible S_Vx");
        }
    }

    fn dense_extremes(m: &Mf52Longitudinal, fz: f64) -> (f64, f64) {
        let n = 200_000;
        let (mut max, mut min) = (f64::MIN, f64::MAX);
        for i in 0..=n {
            let kappa = -0.5 + i as f64 / n as f64;
            let f = m.fx(kappa, fz);
            max = max.max(f);
            min = min.min(f);
        }
        (max, min)
    }

    #[test]
    fn peak_equals_d_plus_svx() {
        let (t, m) = model();
        let l = &t.scaling;
        let c = &t.longitudinal;
        for &fz in &[3928.5, 2.0 * 3928.5] {
            let df = fz / (l.lfzo * t.vertical.fnomin) - 1.0;
            let mu = l.lmux * (c.pdx1 + df * c.pdx2);
            let d = mu * fz;
            let sv = m.vertical_shift(fz);
            let (max, min) = dense_extremes(&m, fz);
            assert!(
                (max - (d + sv)).abs() < 1e-7 * d,
                "fz {fz}: max {max} vs {}",
                d + sv
            );
            assert!(
                (min - (-d + sv)).abs() < 1e-7 * d,
                "fz {fz}: min {min} vs {}",
                -d + sv
            );
            assert!((m.peak_friction(fz) - mu).abs() < 1e-15);
        }
    }

    #[test]
    fn slope_at_minus_shx_equals_slip_stiffness() {
        let (t, m) = model();
        let (c, l) = (&t.longitudinal, &t.scaling);
        for &fz in &[1500.0, 3928.5, 2.0 * 3928.5] {
            let df = fz / (l.lfzo * t.vertical.fnomin) - 1.0;
            let k = l.lkx * fz * (c.pkx1 + df * c.pkx2) * (df * c.pkx3).exp();
            let k0 = -m.horizontal_shift(fz);
            let h = 1e-7;
            let fd = (m.fx(k0 + h, fz) - m.fx(k0 - h, fz)) / (2.0 * h);
            assert!((fd - k).abs() < 1e-7 * k, "fz {fz}: {fd} vs {k}");
            assert!((m.slip_stiffness(fz) - k).abs() < 1e-9 * k);
            assert!((m.dfx_dkappa(k0, fz) - k).abs() < 1e-9 * k);
        }
    }

    #[test]
    fn load_dependence_at_twice_nominal() {
        let (t, m) = model();
        let (c, l) = (&t.longitudinal, &t.scaling);
        let fz0p = l.lfzo * t.vertical.fnomin;
        let fz = 2.0 * fz0p; // df_z = 1
        assert!((m.dfz(fz) - 1.0).abs() < 1e-15);
        let k = fz * (c.pkx1 + c.pkx2) * c.pkx3.exp() * l.lkx;
        let mu = (c.pdx1 + c.pdx2) * l.lmux;
        assert!((m.slip_stiffness(fz) - k).abs() < 1e-9 * k);
        assert!((m.peak_friction(fz) - mu).abs() < 1e-14);
        // At the (scaled) nominal load df_z = 0: K = F'_z0 p_Kx1 λ, μ = p_Dx1 λ.
        let k0 = fz0p * c.pkx1 * l.lkx;
        assert!((m.slip_stiffness(fz0p) - k0).abs() < 1e-9 * k0);
        assert!((m.peak_friction(fz0p) - c.pdx1 * l.lmux).abs() < 1e-15);
        // Half load: df_z = −1/2.
        let fz = 0.5 * fz0p;
        let k = fz * (c.pkx1 - 0.5 * c.pkx2) * (-0.5 * c.pkx3).exp() * l.lkx;
        assert!((m.slip_stiffness(fz) - k).abs() < 1e-9 * k);
    }

    #[test]
    fn analytic_slope_matches_finite_difference() {
        let (_, m) = model();
        for &fz in &[2000.0, 5000.0] {
            for i in -40..=40 {
                let kappa = i as f64 * 0.0123 + 0.0011;
                let h = 1e-6;
                let fd = (m.fx(kappa + h, fz) - m.fx(kappa - h, fz)) / (2.0 * h);
                let an = m.dfx_dkappa(kappa, fz);
                assert!(
                    (fd - an).abs() < 1e-5 * (1.0 + an.abs()) + 1e-3,
                    "{kappa}: {fd} vs {an}"
                );
            }
        }
    }

    #[test]
    fn lift_off_sign_convention_and_clamp() {
        let (mut t, m) = model();
        assert_eq!(m.fx(0.1, 0.0), 0.0);
        assert_eq!(m.fx(0.1, -50.0), 0.0);
        assert_eq!(m.slip_stiffness(-1.0), 0.0);
        assert!(
            m.fx(0.05, 4000.0) > 0.0,
            "driving slip gives a driving force"
        );
        assert!(
            m.fx(-0.05, 4000.0) < 0.0,
            "braking slip gives a braking force"
        );
        // E_x ≤ 1.
        t.longitudinal.pex1 = 3.0;
        let m2 = Mf52Longitudinal::from_tir(&t).unwrap();
        assert_eq!(m2.fx_with_parts(0.1, 3928.5).e, 1.0);
        // Without shifts and PEX4 the curve is odd.
        t.longitudinal.pex1 = 0.4;
        t.longitudinal.pex4 = 0.0;
        t.longitudinal.phx1 = 0.0;
        t.longitudinal.phx2 = 0.0;
        t.longitudinal.pvx1 = 0.0;
        t.longitudinal.pvx2 = 0.0;
        let m3 = Mf52Longitudinal::from_tir(&t).unwrap();
        for i in 1..50 {
            let k = i as f64 * 0.02;
            assert_eq!(m3.fx(k, 3000.0), -m3.fx(-k, 3000.0));
        }
    }

    #[test]
    fn rejects_unusable_parameters() {
        let mut t = synthetic_tir();
        t.longitudinal.pkx1 = -1.0;
        let e = Mf52Longitudinal::from_tir(&t).unwrap_err();
        assert!(
            matches!(&e, TirError::InvalidValue { key, .. } if key == "PKX1"),
            "{e}"
        );
        let mut t = synthetic_tir();
        t.scaling.lcx = 0.0;
        assert!(Mf52Longitudinal::from_tir(&t).is_err());
        let mut t = synthetic_tir();
        t.longitudinal.pdx1 = 0.0;
        assert!(Mf52Longitudinal::from_tir(&t).is_err());
    }

    #[test]
    fn slip_helpers() {
        // Driving: wheel surface faster than the hub.
        assert_eq!(slip_velocity(10.0, 40.0, 0.3), -2.0);
        assert!((steady_slip(10.0, 40.0, 0.3).unwrap() - 0.2).abs() < 1e-15);
        assert!((steady_slip(-10.0, -40.0, 0.3).unwrap() + 0.2).abs() < 1e-15);
        assert_eq!(steady_slip(0.0, 1.0, 0.3), None);
    }
}

//! Transient longitudinal slip with a relaxation length, usable down to
//! standstill.
//!
//! The steady slip κ = −V_sx/|V_x| is singular at V_x = 0, so a force element
//! that must launch from rest or stand still feeds the Magic Formula with the
//! transient slip κ' of a first-order relaxation model instead.
//!
//! # Law
//! Deflection form of the single-contact-point transient model (Pacejka,
//! *Tyre and Vehicle Dynamics*, 2nd ed. 2006, ch. 7–8, "transient slip"): the
//! contact point is attached to the rim by a longitudinal carcass spring of
//! deflection u (m),
//!
//! ```text
//! du/dt + (v_r / σ_κ) u = −V_sx                  v_r = |V_x| + v_rest w(|V_x|)
//! κ'    = u / σ_κ − (k_Vlow(|V_x|) / K_xκ(F_z)) V_sx      (transient slip, –)
//! F_x   = F_x0(κ', F_z)                          (Magic Formula, [`super::mf52`])
//! ```
//!
//! with V_sx = V_x − r_e Ω (m/s), σ_κ the longitudinal relaxation length (m) and
//! the low-speed blend w(v) = ½ (1 + cos(π v / V_low)) for v < V_low, 0 above.
//! For |V_x| ≥ V_low the equation is exactly σ_κ dκ'/dt + |V_x| κ' = −V_sx
//! (constant σ_κ): steady state κ' = −V_sx/|V_x| and step-response time
//! constant σ_κ/|V_x|.
//!
//! Below V_low three terms keep the slip finite and the wheel quiet:
//! 1. **Low-speed damping** k_Vlow = k_Vlow0 w(|V_x|) (N·s/m), the artificial
//!    damping of Pacejka (2006) §8.6 (the same form is in Project Chrono's
//!    Pacejka 2002 tyre): in the linear range it adds the force
//!    −k_Vlow V_sx, a damper parallel to the carcass spring C_x = K_xκ/σ_κ, so a
//!    wheel at rest on its tyre does not ring. For a wheel of spin inertia I on
//!    rolling radius r_e at V_x = 0 the wheel-on-tyre mode has
//!    ω_n = r_e √(C_x/I) and damping ratio ζ = k_Vlow0 r_e / (2 √(C_x I));
//!    [`k_vlow0_for_damping_ratio`] inverts this.
//! 2. **Rest relaxation** v_rest w(|V_x|) (m/s): a small relaxation speed at
//!    standstill, so a deflection left over with zero slip velocity decays with
//!    time constant σ_κ/v_rest instead of being held forever, and the transient
//!    slip of a wheel spinning on the spot tends to −V_sx/v_rest rather than
//!    growing without bound. Between 0 and V_low the steady transient slip is
//!    −V_sx/v_r, a little below the kinematic −V_sx/|V_x|.
//! 3. **Sliding limit** (Pacejka 2006, low-speed treatment of the transient
//!    model): while |V_x| < V_low the deflection may not grow beyond
//!    σ_κ κ_sl, with κ_sl = 3 D_x/K_xκ the full-sliding slip of the brush model;
//!    beyond it the contact patch slides and the spring is not wound up further.
//!
//! σ_κ comes from the `.tir` file ([`RelaxationLength::from_tir`]):
//! MF-Tyre 5.2 `PTX1..3` (σ_κ = F_z (PTX1 + PTX2 df_z) exp(−PTX3 df_z)
//! (R0/FNOMIN) λ_σκ), or MF 6.1 `[STRUCTURAL] LONGITUDINAL_STIFFNESS`
//! (σ_κ = K_xκ/C_x, C_x = C_x0 (1 + PCFX1 df_z + PCFX2 df_z²)), or a constant given
//! by the caller. σ_κ is floored at [`SIGMA_MIN`].
//!
//! # Integration
//! [`TransientSlip::advance`] holds V_x, V_sx and F_z constant over the step and
//! applies the exact solution of the linear ODE,
//! u(t+dt) = u e^{−a dt} − V_sx (1 − e^{−a dt})/a with a = v_r/σ_κ
//! (→ u − V_sx dt as a → 0), so it is stable and exact for piecewise-constant
//! inputs at any dt. When F_z ≤ 0 (wheel lifted off) the deflection is reset to 0.
//!
//! # Left out
//! Slip-dependent (non-linear) relaxation length, tread/belt dynamics of the
//! rigid-ring (SWIFT) models, lateral and turn-slip transients.

// `!(x > 0.0)` is used on purpose: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::mf52::Mf52Longitudinal;
use super::tir::{Tir, TirError, TirRelaxation};

/// Lower bound on σ_κ, m (keeps u/σ_κ finite at vanishing load).
pub const SIGMA_MIN: f64 = 1e-4;

/// Error of the transient-slip model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RelaxationError {
    /// A parameter is out of range.
    #[error("invalid relaxation parameter {name} = {value}: {what}")]
    Parameter {
        name: &'static str,
        value: f64,
        what: &'static str,
    },
    /// An input to `advance` is not usable.
    #[error("invalid input to TransientSlip::advance: {name} = {value} ({what})")]
    Input {
        name: &'static str,
        value: f64,
        what: &'static str,
    },
    /// The `.tir` file has no relaxation data.
    #[error(
        "{file}: no longitudinal relaxation data (PTX1 in [LONGITUDINAL_COEFFICIENTS] or LONGITUDINAL_STIFFNESS in [STRUCTURAL]); give a constant relaxation length instead"
    )]
    NoData { file: String },
    /// The `.tir` file is not usable.
    #[error(transparent)]
    Tir(#[from] TirError),
}

/// Source of the longitudinal relaxation length σ_κ(F_z).
#[derive(Debug, Clone, PartialEq)]
pub enum RelaxationLength {
    /// MF-Tyre 5.2: σ_κ = F_z (PTX1 + PTX2 df_z) exp(−PTX3 df_z) (R0/FNOMIN) λ_σκ.
    Ptx {
        /// PTX1.
        ptx1: f64,
        /// PTX2.
        ptx2: f64,
        /// PTX3.
        ptx3: f64,
        /// LSGKP (λ_σκ).
        lsgkp: f64,
    },
    /// σ_κ = K_xκ(F_z) / C_x(F_z), C_x = c_x0 (1 + pcfx1 df_z + pcfx2 df_z²).
    Carcass {
        /// Longitudinal carcass stiffness at the nominal load, N/m.
        c_x0: f64,
        /// PCFX1.
        pcfx1: f64,
        /// PCFX2.
        pcfx2: f64,
        /// LSGKP (λ_σκ).
        lsgkp: f64,
    },
    /// A constant relaxation length, m.
    Constant {
        /// σ_κ, m.
        sigma: f64,
    },
}

impl RelaxationLength {
    /// The relaxation data of a `.tir` file (see the module doc).
    pub fn from_tir(tir: &Tir) -> Result<Self, RelaxationError> {
        tir.validate()?;
        let lsgkp = tir.scaling.lsgkp;
        match tir.relaxation {
            Some(TirRelaxation::Ptx { ptx1, ptx2, ptx3 }) => Ok(Self::Ptx {
                ptx1,
                ptx2,
                ptx3,
                lsgkp,
            }),
            Some(TirRelaxation::Carcass {
                longitudinal_stiffness,
                pcfx1,
                pcfx2,
            }) => Ok(Self::Carcass {
                c_x0: longitudinal_stiffness,
                pcfx1,
                pcfx2,
                lsgkp,
            }),
            None => Err(RelaxationError::NoData {
                file: tir.file.clone(),
            }),
        }
    }

    fn check(&self) -> Result<(), RelaxationError> {
        let bad = |name, value: f64, what| Err(RelaxationError::Parameter { name, value, what });
        match *self {
            Self::Ptx { ptx1, lsgkp, .. } => {
                if !(ptx1 > 0.0) {
                    return bad("PTX1", ptx1, "must be > 0");
                }
                if !(lsgkp > 0.0) {
                    return bad("LSGKP", lsgkp, "must be > 0");
                }
            }
            Self::Carcass { c_x0, lsgkp, .. } => {
                if !(c_x0 > 0.0 && c_x0.is_finite()) {
                    return bad("LONGITUDINAL_STIFFNESS", c_x0, "must be > 0 N/m");
                }
                if !(lsgkp > 0.0) {
                    return bad("LSGKP", lsgkp, "must be > 0");
                }
            }
            Self::Constant { sigma } => {
                if !(sigma >= SIGMA_MIN && sigma.is_finite()) {
                    return bad("sigma", sigma, "must be a finite length >= SIGMA_MIN in m");
                }
            }
        }
        Ok(())
    }

    /// σ_κ(F_z) in m, floored at [`SIGMA_MIN`].
    pub fn sigma(&self, mf: &Mf52Longitudinal, fz: f64) -> f64 {
        let dfz = mf.dfz(fz);
        let raw = match *self {
            Self::Ptx {
                ptx1,
                ptx2,
                ptx3,
                lsgkp,
            } => {
                fz * (ptx1 + ptx2 * dfz)
                    * (-ptx3 * dfz).exp()
                    * (mf.unloaded_radius() / mf.fnomin())
                    * lsgkp
            }
            Self::Carcass {
                c_x0,
                pcfx1,
                pcfx2,
                lsgkp,
            } => {
                let cx = c_x0 * (1.0 + pcfx1 * dfz + pcfx2 * dfz * dfz);
                if cx > 0.0 {
                    mf.slip_stiffness(fz) / cx * lsgkp
                } else {
                    SIGMA_MIN
                }
            }
            Self::Constant { sigma } => sigma,
        };
        if raw.is_nan() {
            SIGMA_MIN
        } else {
            raw.max(SIGMA_MIN)
        }
    }
}

/// Low-speed terms (all SI).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LowSpeed {
    /// V_low, m/s: below this speed the low-speed terms blend in. A property
    /// file's `[MODEL] VXLOW` ([`super::tir::TirModel::vxlow`]) can supply it;
    /// 1 m/s is the value found in common property files.
    pub v_low: f64,
    /// k_Vlow0, N·s/m: damping at standstill (see [`k_vlow0_for_damping_ratio`]).
    pub k_vlow0: f64,
    /// v_rest, m/s: relaxation speed at standstill; a deflection with zero slip
    /// velocity decays with time constant σ_κ/v_rest.
    pub v_rest: f64,
}

impl LowSpeed {
    fn check(&self) -> Result<(), RelaxationError> {
        let bad = |name, value: f64, what| Err(RelaxationError::Parameter { name, value, what });
        if !(self.v_low > 0.0 && self.v_low.is_finite()) {
            return bad("v_low", self.v_low, "must be a finite speed > 0 m/s");
        }
        if !(self.k_vlow0 >= 0.0 && self.k_vlow0.is_finite()) {
            return bad(
                "k_vlow0",
                self.k_vlow0,
                "must be a finite damping >= 0 N s/m",
            );
        }
        if !(self.v_rest >= 0.0 && self.v_rest.is_finite()) {
            return bad("v_rest", self.v_rest, "must be a finite speed >= 0 m/s");
        }
        Ok(())
    }

    /// Blend w(|V_x|) = ½(1 + cos(π |V_x|/V_low)) below V_low, 0 above.
    pub fn blend(&self, vx: f64) -> f64 {
        let v = vx.abs();
        if v < self.v_low {
            0.5 * (1.0 + (std::f64::consts::PI * v / self.v_low).cos())
        } else {
            0.0
        }
    }
}

/// k_Vlow0 that gives damping ratio `zeta` to the wheel-spin-on-tyre mode at
/// standstill: k = 2 ζ √(C_x I) / r_e, with carcass stiffness
/// C_x = K_xκ/σ_κ (N/m), wheel spin inertia I (kg·m²) and rolling radius r_e (m).
pub fn k_vlow0_for_damping_ratio(zeta: f64, wheel_inertia: f64, r_e: f64, c_x: f64) -> f64 {
    2.0 * zeta * (c_x * wheel_inertia).sqrt() / r_e
}

/// (1 − e^{−x})/x, continuous at 0.
fn phi1(x: f64) -> f64 {
    if x < 1e-8 {
        1.0 - 0.5 * x
    } else {
        -(-x).exp_m1() / x
    }
}

/// State of the transient longitudinal slip of one tyre.
#[derive(Debug, Clone, PartialEq)]
pub struct TransientSlip {
    mf: Mf52Longitudinal,
    length: RelaxationLength,
    low: LowSpeed,
    /// Carcass deflection u, m.
    u: f64,
    /// σ_κ at the last load, m.
    sigma: f64,
    /// Damping slip k_Vlow V_sx / K_xκ of the last step.
    damping_slip: f64,
    /// Load of the last step, N.
    fz: f64,
}

impl TransientSlip {
    /// A tyre at rest with zero deflection and no load.
    pub fn new(
        mf: Mf52Longitudinal,
        length: RelaxationLength,
        low: LowSpeed,
    ) -> Result<Self, RelaxationError> {
        length.check()?;
        low.check()?;
        let sigma = length.sigma(&mf, mf.nominal_load());
        Ok(Self {
            mf,
            length,
            low,
            u: 0.0,
            sigma,
            damping_slip: 0.0,
            fz: 0.0,
        })
    }

    /// Magic Formula used for the force.
    pub fn model(&self) -> &Mf52Longitudinal {
        &self.mf
    }

    /// Low-speed parameters.
    pub fn low_speed(&self) -> &LowSpeed {
        &self.low
    }

    /// Relaxation-length source.
    pub fn length(&self) -> &RelaxationLength {
        &self.length
    }

    /// Carcass deflection u, m.
    pub fn deflection(&self) -> f64 {
        self.u
    }

    /// Relaxation length σ_κ at the load of the last step, m.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Sets the deflection (e.g. an initial condition), m.
    pub fn set_deflection(&mut self, u: f64) {
        self.u = if u.is_finite() { u } else { 0.0 };
    }

    /// Advances the state by `dt` (s) with wheel-centre speed `vx` (m/s), slip
    /// velocity `vsx` = V_x − r_e Ω (m/s) and wheel load `fz` (N) held constant
    /// over the step.
    pub fn advance(&mut self, dt: f64, vx: f64, vsx: f64, fz: f64) -> Result<(), RelaxationError> {
        let bad = |name, value: f64, what| Err(RelaxationError::Input { name, value, what });
        if !(dt >= 0.0 && dt.is_finite()) {
            return bad("dt", dt, "must be finite and >= 0 s");
        }
        if !vx.is_finite() {
            return bad("vx", vx, "must be finite");
        }
        if !vsx.is_finite() {
            return bad("vsx", vsx, "must be finite");
        }
        if fz.is_nan() {
            return bad("fz", fz, "must not be NaN");
        }
        self.fz = fz;
        if !(fz > 0.0) {
            self.u = 0.0;
            self.damping_slip = 0.0;
            return Ok(());
        }
        let sigma = self.length.sigma(&self.mf, fz);
        let w = self.low.blend(vx);
        let v_r = vx.abs() + self.low.v_rest * w;
        let a = v_r / sigma;
        let u_old = self.u;
        let mut u = u_old * (-a * dt).exp() - vsx * dt * phi1(a * dt);
        if vx.abs() < self.low.v_low {
            if let Some(kappa_sl) = self.mf.full_sliding_slip(fz) {
                let u_lim = sigma * kappa_sl;
                if u.abs() > u_lim && u.abs() > u_old.abs() {
                    u = u.signum() * u_lim.max(u_old.abs());
                }
            }
        }
        self.u = u;
        self.sigma = sigma;
        let k = self.mf.slip_stiffness(fz);
        self.damping_slip = if k > 0.0 {
            self.low.k_vlow0 * w * vsx / k
        } else {
            0.0
        };
        Ok(())
    }

    /// Transient slip κ' = u/σ_κ − k_Vlow V_sx/K_xκ of the last step (0 when
    /// lifted off). Feed it to [`Mf52Longitudinal::fx`].
    pub fn kappa(&self) -> f64 {
        if !(self.fz > 0.0) {
            return 0.0;
        }
        self.u / self.sigma - self.damping_slip
    }

    /// Longitudinal force F_x0(κ', F_z) at the state of the last step, N.
    pub fn fx(&self) -> f64 {
        self.mf.fx(self.kappa(), self.fz)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road::tyre::mf52::tests::synthetic_tir;

    fn setup(k_vlow0: f64, v_rest: f64) -> (Mf52Longitudinal, TransientSlip) {
        let mf = Mf52Longitudinal::from_tir(&synthetic_tir()).unwrap();
        let st = TransientSlip::new(
            mf.clone(),
            RelaxationLength::Carcass {
                c_x0: 358_066.0,
                pcfx1: 0.0,
                pcfx2: 0.0,
                lsgkp: 1.0,
            },
            LowSpeed {
                v_low: 1.0,
                k_vlow0,
                v_rest,
            },
        )
        .unwrap();
        (mf, st)
    }

    const FZ: f64 = 3500.0;

    #[test]
    fn sigma_formulas() {
        let t = synthetic_tir();
        let mf = Mf52Longitudinal::from_tir(&t).unwrap();
        let fz = 5000.0;
        let df = fz / (t.scaling.lfzo * t.vertical.fnomin) - 1.0;
        let ptx = RelaxationLength::Ptx {
            ptx1: 2.3657,
            ptx2: 1.4112,
            ptx3: 0.56626,
            lsgkp: 0.9,
        };
        let expect = fz * (2.3657 + 1.4112 * df) * (-0.56626 * df).exp() * 0.344 / 4850.0 * 0.9;
        assert!((ptx.sigma(&mf, fz) - expect).abs() < 1e-14);
        let car = RelaxationLength::Carcass {
            c_x0: 3e5,
            pcfx1: 0.1,
            pcfx2: 0.02,
            lsgkp: 1.0,
        };
        let expect = mf.slip_stiffness(fz) / (3e5 * (1.0 + 0.1 * df + 0.02 * df * df));
        assert!((car.sigma(&mf, fz) - expect).abs() < 1e-14);
        assert_eq!(car.sigma(&mf, 0.0), SIGMA_MIN);
    }

    #[test]
    fn converges_to_steady_slip_at_speed() {
        let (_, mut st) = setup(4000.0, 0.05);
        let (vx, vsx) = (15.0, -0.6);
        for _ in 0..2000 {
            st.advance(1e-3, vx, vsx, FZ).unwrap();
        }
        let tau = st.sigma() / vx;
        assert!(2.0 / tau > 20.0, "ran for more than 20 time constants");
        assert!((st.kappa() - 0.04).abs() < 1e-12, "{}", st.kappa());
        // Braking, backwards driving.
        st.advance(10.0, -8.0, 0.4, FZ).unwrap();
        assert!((st.kappa() + 0.05).abs() < 1e-12, "{}", st.kappa());
    }

    #[test]
    fn step_response_time_constant_is_sigma_over_vx() {
        let (_, mut st) = setup(4000.0, 0.05);
        let (vx, vsx) = (10.0, -0.3);
        st.advance(0.0, vx, 0.0, FZ).unwrap();
        let sigma = st.sigma();
        let tau = sigma / vx;
        let kss = -vsx / vx;
        // One step of length tau.
        let mut one = st.clone();
        one.advance(tau, vx, vsx, FZ).unwrap();
        let expect = kss * (1.0 - (-1.0f64).exp());
        assert!(
            (one.kappa() - expect).abs() < 1e-14,
            "{} vs {expect}",
            one.kappa()
        );
        // Many small steps give the same point on the exponential.
        let mut many = st.clone();
        for _ in 0..1000 {
            many.advance(tau / 1000.0, vx, vsx, FZ).unwrap();
        }
        assert!((many.kappa() - expect).abs() < 1e-13);
        // 3 tau.
        let mut three = st.clone();
        three.advance(3.0 * tau, vx, vsx, FZ).unwrap();
        assert!((three.kappa() - kss * (1.0 - (-3.0f64).exp())).abs() < 1e-14);
        // Huge step is stable and lands on the steady state.
        let mut big = st.clone();
        big.advance(1e6, vx, vsx, FZ).unwrap();
        assert!((big.kappa() - kss).abs() < 1e-15);
    }

    #[test]
    fn standstill_zero_slip_velocity_force_decays() {
        let (mf, mut st) = setup(4000.0, 0.05);
        st.advance(0.0, 0.0, 0.0, FZ).unwrap();
        let sigma = st.sigma();
        st.set_deflection(0.01);
        st.advance(0.0, 0.0, 0.0, FZ).unwrap();
        let f0 = st.fx() - mf.vertical_shift(FZ);
        assert!(f0 > 100.0);
        let tau_rest = sigma / 0.05;
        st.advance(tau_rest, 0.0, 0.0, FZ).unwrap();
        assert!((st.deflection() - 0.01 * (-1.0f64).exp()).abs() < 1e-15);
        st.advance(30.0 * tau_rest, 0.0, 0.0, FZ).unwrap();
        assert!(st.deflection().abs() < 1e-14);
        // The force returns to the zero-slip value F_x0(0) (S_Vx shifted).
        assert!((st.fx() - mf.fx(0.0, FZ)).abs() < 1e-6, "{}", st.fx());
    }

    #[test]
    fn spin_up_from_rest_at_zero_speed_stays_finite() {
        let (mf, mut st) = setup(4000.0, 0.05);
        let r_e = 0.3;
        let d = mf.peak_friction(FZ) * FZ;
        let sv = mf.vertical_shift(FZ);
        let kappa_sl = mf.full_sliding_slip(FZ).unwrap();
        let dt = 1e-4;
        let f_zero = mf.fx(0.0, FZ);
        for i in 0..20_000 {
            // Wheel spins up at 50 rad/s² from rest while the hub stays put.
            let omega = 50.0 * i as f64 * dt;
            let vsx = -r_e * omega;
            st.advance(dt, 0.0, vsx, FZ).unwrap();
            let (k, f) = (st.kappa(), st.fx());
            assert!(k.is_finite() && f.is_finite());
            assert!(st.deflection() >= 0.0);
            assert!(st.deflection() <= st.sigma() * kappa_sl * (1.0 + 1e-12));
            assert!(f <= d + sv + 1e-9, "force above the friction limit: {f}");
            assert!(f >= f_zero - 1e-9, "force must not reverse: {f}");
        }
        // Spinning on the spot ends in sliding with a driving force, and the
        // spring part of the slip stays at the full-sliding limit.
        assert!(st.fx() > 0.3 * d, "{}", st.fx());
        assert!((st.deflection() - st.sigma() * kappa_sl).abs() < 1e-12);
    }

    /// Wheel of inertia I on the tyre at V_x = 0: I dΩ/dt = T − r_e F_x.
    fn ring(k_vlow0: f64, torque: f64, omega0: f64, t_end: f64) -> (Vec<f64>, f64) {
        let (_, mut st) = setup(k_vlow0, 0.05);
        let (inertia, r_e, dt) = (1.2, 0.3, 2e-5);
        let mut omega = omega0;
        st.advance(0.0, 0.0, 0.0, FZ).unwrap();
        let f_ref = st.fx();
        let mut omegas = Vec::new();
        let n = (t_end / dt) as usize;
        for _ in 0..n {
            let vsx = -r_e * omega;
            st.advance(dt, 0.0, vsx, FZ).unwrap();
            let fx = st.fx() - f_ref;
            omega += dt * (torque - r_e * fx) / inertia;
            omegas.push(omega);
        }
        (omegas, st.fx() - f_ref)
    }

    #[test]
    fn low_speed_damping_keeps_wheel_at_rest_quiet() {
        let c_x = 358_066.0;
        let k = k_vlow0_for_damping_ratio(0.7, 1.2, 0.3, c_x);
        // Kick the wheel: it comes to rest and the force returns to 0.
        let (om, f_end) = ring(k, 0.0, 2.0, 0.5);
        let tail = &om[om.len() - 1000..];
        assert!(tail.iter().all(|w| w.abs() < 1e-3), "{:?}", &tail[..3]);
        assert!(f_end.abs() < 5.0, "{f_end}");
        // Without the damping term the same kick still rings after 0.5 s.
        let (om0, _) = ring(0.0, 0.0, 2.0, 0.5);
        let tail0 = &om0[om0.len() - 5000..];
        let amp0 = tail0.iter().fold(0.0f64, |a, w| a.max(w.abs()));
        assert!(amp0 > 0.5, "undamped amplitude {amp0}");
    }

    #[test]
    fn rejects_bad_parameters_and_inputs() {
        let mf = Mf52Longitudinal::from_tir(&synthetic_tir()).unwrap();
        let ok_low = LowSpeed {
            v_low: 1.0,
            k_vlow0: 0.0,
            v_rest: 0.0,
        };
        let bad_low = LowSpeed {
            v_low: 0.0,
            ..ok_low
        };
        // A zero relaxation length, and a zero low-speed threshold.
        for (sigma, low) in [(0.0, ok_low), (0.2, bad_low)] {
            let r = TransientSlip::new(mf.clone(), RelaxationLength::Constant { sigma }, low);
            assert!(r.is_err(), "sigma {sigma}");
        }
        let mut st = TransientSlip::new(
            mf.clone(),
            RelaxationLength::Constant { sigma: 0.2 },
            ok_low,
        )
        .unwrap();
        assert!(st.advance(-1.0, 0.0, 0.0, FZ).is_err());
        assert!(st.advance(0.1, f64::NAN, 0.0, FZ).is_err());
        // Lift-off resets the deflection.
        st.advance(0.1, 5.0, -0.5, FZ).unwrap();
        assert!(st.kappa() > 0.0);
        st.advance(0.1, 5.0, -0.5, 0.0).unwrap();
        assert_eq!(st.kappa(), 0.0);
        assert_eq!(st.fx(), 0.0);
        assert!(matches!(
            RelaxationLength::from_tir(&synthetic_tir()),
            Err(RelaxationError::NoData { .. })
        ));
    }
}

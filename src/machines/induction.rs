//! Squirrel-cage induction machine (metro traction motor) in the stationary
//! αβ frame, flux-linkage state form.
//!
//! # Model
//! States are the stator and rotor flux-linkage space vectors `ψ_s`, `ψ_r`
//! \[Wb\] in the stationary frame (complex numbers `α + jβ`). With the
//! electrical rotor speed `ω_r = n_p ω_m` [rad/s]:
//!
//! ```text
//! dψ_s/dt = u_s − R_s i_s
//! dψ_r/dt = −R_r i_r + j ω_r ψ_r
//! i_s = (ψ_s − (L_m/L_r) ψ_r) / (σ L_s),   i_r = (ψ_r − (L_m/L_s) ψ_s) / (σ L_r)
//! L_s = L_m + L_σs,  L_r = L_m + L_σr,  σ = 1 − L_m² / (L_s L_r)
//! T_e = n_p (ψ_sα i_sβ − ψ_sβ i_sα)                                    (paper eq. 10)
//!     = n_p L_m / (σ L_s L_r) |ψ_s| |ψ_r| sin θ   (θ: angle from ψ_r to ψ_s)
//! J dω_m/dt = T_e − T_L                       (paper eq. 2 with ω_r = n_p ω_m)
//! ```
//! This is the dq model of Wang et al., "Influence of electrical part of
//! traction transmission on dynamic characteristics of railway vehicles based
//! on electromechanical coupling model" (eqs. 1, 2, 10) written in the
//! stationary frame (dq frame speed zero). The mechanics (eq. 2) is integrated
//! by the caller; [`crate::machines::dtc::DtcDrive::advance_standalone`] offers it
//! for standalone use.
//!
//! # Scaling (power-invariant Clarke)
//! Every αβ quantity here uses the **power-invariant** Clarke transform
//! ([`ClarkeScaling::PowerInvariant`], factor √(2/3)): a balanced set of peak
//! phase value `X` becomes a space vector of length `√(3/2) X = √3 X_rms`, the
//! instantaneous power is `p = u_α i_α + u_β i_β`, and the torque is eq. 10
//! exactly as printed, without a 3/2.
//!
//! Eq. 1 of the paper carries a 3/2. Its nomenclature calls `ψ_s`, `ψ_r` the
//! flux linkages "in three phase shafting", i.e. per-phase peak (amplitude-
//! invariant) magnitudes `|ψ|_ph = |ψ|_αβ / √(3/2)`. Then
//! `3/2 |ψ_s|_ph |ψ_r|_ph = |ψ_s|_αβ |ψ_r|_αβ`, so eq. 1 with its 3/2 (on
//! per-phase peak magnitudes) and eq. 10 without it (on power-invariant αβ
//! vectors) give the same torque; [`InductionMachine::torque_eq1`] evaluates
//! eq. 1 that way and the tests check that both agree. Neither equation is
//! changed, only the meaning of `|ψ|` in eq. 1 is fixed.
//!
//! The flux reference `Ψ* = 2.75 Wb` of Appendix II is a power-invariant αβ
//! magnitude of the **stator** flux (the DTC flux loop acts on the eq. 9
//! estimate, which is the stator flux). Check against the rated voltage: the
//! equivalent circuit at 1050 V, 60 Hz and rated load ([`rated_point`]) gives
//! `|ψ_s| = 2.730 Wb` in this scaling (peak per-phase 2.229 Wb; the no-load,
//! no-`R_s` estimate `√2·(1050/√3)/(2π·60)` is 2.274 Wb peak per phase,
//! 2.785 Wb power-invariant), i.e. within 0.7 % of 2.75 Wb. In the amplitude-
//! invariant scaling 2.75 Wb would be 23 % above the rated flux, which the
//! 1050 V supply could not sustain at 60 Hz. The rotor flux at the rated point
//! is 2.573 Wb.
//!
//! # Rated point (Appendix II data)
//! 1800 rpm is the synchronous speed at 60 Hz with `n_p = 2`. Solving the
//! per-phase equivalent circuit at 1050 V line, 60 Hz for a shaft power of
//! 190 kW gives slip 2.04 %, 1763.3 rpm, 1029.0 N·m, 123.8 A rms, power factor
//! 0.884 ([`rated_point`]).
//!
//! # Numerical method
//! For a voltage held constant over an interval (inverter switch state) the
//! linear system `x' = A x + B u` is integrated exactly by the matrix
//! exponential of the 2×2 complex `A`; for a sinusoidal voltage `U e^{jω_e t}`
//! the exact solution adds the particular solution `(jω_e − A)⁻¹ B U e^{jω_e t}`.
//! The time-averaged torque over an interval uses Simpson's rule on the start,
//! midpoint and end states (exact states at all three).
//!
//! # Left out
//! Magnetic saturation, iron loss, skin effect in the cage (`R_r` constant),
//! temperature, slot and space harmonics, zero-sequence current (star point
//! isolated), end-ring and stray-load effects.

use crate::machines::transforms::{ClarkeScaling, clarke, inverse_clarke};
use num_complex::Complex64;
use serde::Deserialize;
use std::f64::consts::PI;

type C = Complex64;

/// Errors of the induction machine model and its steady-state helpers.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImError {
    #[error("induction machine parameter `{param}`: {msg}")]
    InvalidParameter { param: &'static str, msg: String },
    #[error("induction machine operating point: {0}")]
    InfeasiblePoint(String),
}

fn bad(param: &'static str, msg: impl Into<String>) -> ImError {
    ImError::InvalidParameter {
        param,
        msg: msg.into(),
    }
}

fn positive(param: &'static str, v: f64) -> Result<(), ImError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(param, format!("must be finite and > 0, got {v}")))
    }
}

/// Equivalent-circuit parameters of the squirrel-cage machine (SI: Ω, H).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImParams {
    /// Pole pairs `n_p` [-].
    pub pole_pairs: u32,
    /// Stator resistance `R_s` \[Ω\].
    pub r_s: f64,
    /// Rotor resistance referred to the stator `R_r` \[Ω\].
    pub r_r: f64,
    /// Stator leakage inductance `L_σs` \[H\].
    pub l_sigma_s: f64,
    /// Rotor leakage inductance referred to the stator `L_σr` \[H\].
    pub l_sigma_r: f64,
    /// Magnetizing (mutual) inductance `L_m` \[H\].
    pub l_m: f64,
}

impl ImParams {
    /// The metro traction motor of Appendix II (190 kW, 1050 V, 60 Hz).
    pub fn metro_appendix_ii() -> Self {
        Self {
            pole_pairs: 2,
            r_s: 0.111,
            r_r: 0.099,
            l_sigma_s: 1.511e-3,
            l_sigma_r: 1.511e-3,
            l_m: 45.03e-3,
        }
    }

    /// Checks that every value is physical.
    pub fn validate(&self) -> Result<(), ImError> {
        if self.pole_pairs == 0 || self.pole_pairs > 64 {
            return Err(bad(
                "pole_pairs",
                format!("must be in 1..=64, got {}", self.pole_pairs),
            ));
        }
        positive("r_s", self.r_s)?;
        positive("r_r", self.r_r)?;
        positive("l_sigma_s", self.l_sigma_s)?;
        positive("l_sigma_r", self.l_sigma_r)?;
        positive("l_m", self.l_m)?;
        Ok(())
    }

    /// Stator self-inductance `L_s = L_m + L_σs` \[H\].
    pub fn l_s(&self) -> f64 {
        self.l_m + self.l_sigma_s
    }

    /// Rotor self-inductance `L_r = L_m + L_σr` \[H\].
    pub fn l_r(&self) -> f64 {
        self.l_m + self.l_sigma_r
    }

    /// Total leakage factor `σ = 1 − L_m²/(L_s L_r)` [-].
    pub fn sigma(&self) -> f64 {
        1.0 - self.l_m * self.l_m / (self.l_s() * self.l_r())
    }

    fn np(&self) -> f64 {
        f64::from(self.pole_pairs)
    }
}

/// Nameplate rating used to find the rated point and the torque envelope.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImRating {
    /// Rated line-to-line voltage, rms \[V\].
    pub line_voltage_rms: f64,
    /// Rated supply frequency \[Hz\].
    pub frequency_hz: f64,
    /// Rated shaft power \[W\].
    pub power: f64,
    /// Maximum mechanical speed \[rpm\].
    pub max_speed_rpm: f64,
}

impl ImRating {
    /// Appendix II: 1050 V, 60 Hz, 190 kW, 4160 rpm maximum.
    pub fn metro_appendix_ii() -> Self {
        Self {
            line_voltage_rms: 1050.0,
            frequency_hz: 60.0,
            power: 190e3,
            max_speed_rpm: 4160.0,
        }
    }

    pub fn validate(&self) -> Result<(), ImError> {
        positive("line_voltage_rms", self.line_voltage_rms)?;
        positive("frequency_hz", self.frequency_hz)?;
        positive("power", self.power)?;
        positive("max_speed_rpm", self.max_speed_rpm)?;
        Ok(())
    }
}

// ---------------------------------------------------------------------------
// Small complex 2×2 linear algebra.

#[derive(Clone, Copy, Debug)]
struct Mat2 {
    a: C,
    b: C,
    c: C,
    d: C,
}

impl Mat2 {
    fn identity() -> Self {
        let one = C::new(1.0, 0.0);
        let zero = C::new(0.0, 0.0);
        Self {
            a: one,
            b: zero,
            c: zero,
            d: one,
        }
    }

    fn scale(self, s: f64) -> Self {
        Self {
            a: self.a * s,
            b: self.b * s,
            c: self.c * s,
            d: self.d * s,
        }
    }

    fn sub(self, o: Self) -> Self {
        Self {
            a: self.a - o.a,
            b: self.b - o.b,
            c: self.c - o.c,
            d: self.d - o.d,
        }
    }

    fn mul_vec(&self, x: [C; 2]) -> [C; 2] {
        [self.a * x[0] + self.b * x[1], self.c * x[0] + self.d * x[1]]
    }

    fn det(&self) -> C {
        self.a * self.d - self.b * self.c
    }

    fn inverse(&self) -> Option<Self> {
        let det = self.det();
        if det.norm() == 0.0 || !det.is_finite() {
            return None;
        }
        let inv = 1.0 / det;
        Some(Self {
            a: self.d * inv,
            b: -self.b * inv,
            c: -self.c * inv,
            d: self.a * inv,
        })
    }

    /// Matrix exponential: with `m = tr/2`, `N = M − m I` satisfies `N² = δ² I`,
    /// so `e^M = e^m (cosh δ I + sinh δ / δ N)`.
    fn expm(&self) -> Self {
        let m = (self.a + self.d) * 0.5;
        let n = Self {
            a: self.a - m,
            b: self.b,
            c: self.c,
            d: self.d - m,
        };
        let delta2 = n.a * n.a + n.b * n.c;
        let delta = delta2.sqrt();
        let (ch, shc) = if delta.norm() < 1e-4 {
            (
                1.0 + delta2 / 2.0 + delta2 * delta2 / 24.0,
                1.0 + delta2 / 6.0 + delta2 * delta2 / 120.0,
            )
        } else {
            (delta.cosh(), delta.sinh() / delta)
        };
        let em = m.exp();
        Self {
            a: em * (ch + shc * n.a),
            b: em * shc * n.b,
            c: em * shc * n.c,
            d: em * (ch + shc * n.d),
        }
    }
}

fn to_c(v: [f64; 2]) -> C {
    C::new(v[0], v[1])
}

fn to_v(c: C) -> [f64; 2] {
    [c.re, c.im]
}

/// Exact zero-order-hold discretization over one interval `h`:
/// `x(h) = Φ x(0) + Γ u`.
#[derive(Clone, Copy, Debug)]
struct Discretization {
    phi: Mat2,
    gamma: [C; 2],
}

#[derive(Clone, Copy, Debug)]
struct CacheEntry {
    omega_m: f64,
    h: f64,
    half: Discretization,
}

#[derive(Clone, Copy, Debug)]
struct SineCacheEntry {
    omega_m: f64,
    omega_e: f64,
    p: [C; 2],
}

/// Induction machine: parameters, flux-linkage state and integrator caches.
#[derive(Clone, Debug)]
pub struct InductionMachine {
    params: ImParams,
    np: f64,
    sigma_ls: f64,
    sigma_lr: f64,
    /// L_m / L_r.
    kr: f64,
    /// L_m / L_s.
    ks: f64,
    psi_s: C,
    psi_r: C,
    /// Two most recent half-step discretizations (full period and a partial one).
    cache: [Option<CacheEntry>; 2],
    cache_next: usize,
    sine_cache: Option<SineCacheEntry>,
}

impl InductionMachine {
    /// Builds a machine at zero flux.
    pub fn new(params: &ImParams) -> Result<Self, ImError> {
        params.validate()?;
        let sigma = params.sigma();
        Ok(Self {
            params: params.clone(),
            np: params.np(),
            sigma_ls: sigma * params.l_s(),
            sigma_lr: sigma * params.l_r(),
            kr: params.l_m / params.l_r(),
            ks: params.l_m / params.l_s(),
            psi_s: C::new(0.0, 0.0),
            psi_r: C::new(0.0, 0.0),
            cache: [None; 2],
            cache_next: 0,
            sine_cache: None,
        })
    }

    pub fn params(&self) -> &ImParams {
        &self.params
    }

    /// Sets the flux-linkage state (power-invariant αβ, Wb).
    pub fn set_state(&mut self, psi_s: [f64; 2], psi_r: [f64; 2]) {
        self.psi_s = to_c(psi_s);
        self.psi_r = to_c(psi_r);
    }

    /// No-load magnetized state: stator flux `psi_s_mag` along α, rotor current zero.
    pub fn magnetize(&mut self, psi_s_mag: f64) {
        self.psi_s = C::new(psi_s_mag, 0.0);
        self.psi_r = self.psi_s * self.ks;
    }

    /// Stator flux linkage `ψ_s` (αβ, Wb).
    pub fn psi_s(&self) -> [f64; 2] {
        to_v(self.psi_s)
    }

    /// Rotor flux linkage `ψ_r` (αβ, Wb).
    pub fn psi_r(&self) -> [f64; 2] {
        to_v(self.psi_r)
    }

    fn i_s_c(&self) -> C {
        (self.psi_s - self.psi_r * self.kr) / self.sigma_ls
    }

    fn i_r_c(&self) -> C {
        (self.psi_r - self.psi_s * self.ks) / self.sigma_lr
    }

    /// Stator current `i_s` (αβ, A).
    pub fn stator_current(&self) -> [f64; 2] {
        to_v(self.i_s_c())
    }

    /// Rotor current referred to the stator `i_r` (αβ, A).
    pub fn rotor_current(&self) -> [f64; 2] {
        to_v(self.i_r_c())
    }

    /// Stator phase currents `i_a, i_b, i_c` \[A\] (inverse power-invariant Clarke).
    pub fn phase_currents(&self) -> [f64; 3] {
        inverse_clarke(self.stator_current(), ClarkeScaling::PowerInvariant)
    }

    fn torque_of(&self, psi_s: C, psi_r: C) -> f64 {
        let i_s = (psi_s - psi_r * self.kr) / self.sigma_ls;
        self.np * (psi_s.re * i_s.im - psi_s.im * i_s.re)
    }

    /// Electromagnetic torque by eq. 10, `T = n_p (ψ_sα i_sβ − ψ_sβ i_sα)` [N·m].
    pub fn torque(&self) -> f64 {
        self.torque_of(self.psi_s, self.psi_r)
    }

    /// Electromagnetic torque by eq. 1 as printed,
    /// `T = 3/2 n_p L_m/(σ L_s L_r) |ψ_s| |ψ_r| sin θ`, with `|ψ|` the per-phase
    /// peak (amplitude-invariant) magnitudes obtained by transforming the state
    /// to phase quantities and back with the amplitude-invariant Clarke.
    pub fn torque_eq1(&self) -> f64 {
        let amp = |v: C| {
            let abc = inverse_clarke(to_v(v), ClarkeScaling::PowerInvariant);
            to_c(clarke(abc, ClarkeScaling::AmplitudeInvariant))
        };
        let ps = amp(self.psi_s);
        let pr = amp(self.psi_r);
        let p = &self.params;
        // sin θ with θ measured from ψ_r to ψ_s.
        let cross = pr.re * ps.im - pr.im * ps.re;
        let sin_theta = if ps.norm() * pr.norm() > 0.0 {
            cross / (ps.norm() * pr.norm())
        } else {
            0.0
        };
        1.5 * self.np * p.l_m / (p.sigma() * p.l_s() * p.l_r()) * ps.norm() * pr.norm() * sin_theta
    }

    /// Time derivatives `(dψ_s/dt, dψ_r/dt)` for stator voltage `u` (αβ) and
    /// mechanical speed `omega_m` [rad/s]; a pure function of the arguments.
    pub fn derivative(
        &self,
        psi_s: [f64; 2],
        psi_r: [f64; 2],
        u: [f64; 2],
        omega_m: f64,
    ) -> ([f64; 2], [f64; 2]) {
        let ps = to_c(psi_s);
        let pr = to_c(psi_r);
        let i_s = (ps - pr * self.kr) / self.sigma_ls;
        let i_r = (pr - ps * self.ks) / self.sigma_lr;
        let dps = to_c(u) - i_s * self.params.r_s;
        let dpr = -i_r * self.params.r_r + C::new(0.0, self.np * omega_m) * pr;
        (to_v(dps), to_v(dpr))
    }

    fn system_matrix(&self, omega_m: f64) -> Mat2 {
        let p = &self.params;
        Mat2 {
            a: C::new(-p.r_s / self.sigma_ls, 0.0),
            b: C::new(p.r_s * self.kr / self.sigma_ls, 0.0),
            c: C::new(p.r_r * self.ks / self.sigma_lr, 0.0),
            d: C::new(-p.r_r / self.sigma_lr, self.np * omega_m),
        }
    }

    fn discretize(&self, omega_m: f64, h: f64) -> Discretization {
        let a = self.system_matrix(omega_m);
        let phi = a.scale(h).expm();
        // Γ = A⁻¹ (Φ − I) B with B = [1, 0]ᵀ; A is invertible since R_s R_r > 0.
        let ainv = a.inverse().expect("A is nonsingular for R_s, R_r > 0");
        let m = ainv.mul_vec(
            phi.sub(Mat2::identity())
                .mul_vec([C::new(1.0, 0.0), C::new(0.0, 0.0)]),
        );
        Discretization { phi, gamma: m }
    }

    fn half_step(&mut self, omega_m: f64, h: f64) -> Discretization {
        for c in self.cache.iter().flatten() {
            if c.omega_m == omega_m && c.h == h {
                return c.half;
            }
        }
        let half = self.discretize(omega_m, 0.5 * h);
        self.cache[self.cache_next] = Some(CacheEntry { omega_m, h, half });
        self.cache_next = 1 - self.cache_next;
        half
    }

    /// Advances the state exactly by `h` \[s\] under a constant stator voltage
    /// `u` (αβ, V) at constant mechanical speed `omega_m` [rad/s]; returns the
    /// time-averaged torque over the interval (Simpson's rule on exact states).
    pub fn advance_constant_voltage(&mut self, u: [f64; 2], omega_m: f64, h: f64) -> f64 {
        if h <= 0.0 {
            return self.torque();
        }
        let d = self.half_step(omega_m, h);
        let u = to_c(u);
        let t0 = self.torque();
        let step = |x: [C; 2]| {
            let y = d.phi.mul_vec(x);
            [y[0] + d.gamma[0] * u, y[1] + d.gamma[1] * u]
        };
        let xm = step([self.psi_s, self.psi_r]);
        let x1 = step(xm);
        let tm = self.torque_of(xm[0], xm[1]);
        self.psi_s = x1[0];
        self.psi_r = x1[1];
        let t1 = self.torque();
        (t0 + 4.0 * tm + t1) / 6.0
    }

    /// Advances the state exactly by `h` \[s\] under the sinusoidal voltage
    /// `u(t) = u0 e^{j ω_e t}` (`u0` αβ at the interval start, `omega_e` the
    /// electrical supply frequency [rad/s]) at constant mechanical speed;
    /// returns the time-averaged torque over the interval.
    pub fn advance_sinusoidal(&mut self, u0: [f64; 2], omega_e: f64, omega_m: f64, h: f64) -> f64 {
        if h <= 0.0 {
            return self.torque();
        }
        let d = self.half_step(omega_m, h);
        let p = match self.sine_cache {
            Some(c) if c.omega_m == omega_m && c.omega_e == omega_e => c.p,
            _ => {
                let a = self.system_matrix(omega_m);
                let m = Mat2::identity().scale(0.0);
                let jw = Mat2 {
                    a: C::new(0.0, omega_e),
                    d: C::new(0.0, omega_e),
                    ..m
                };
                // (jω_e I − A) is nonsingular: A's eigenvalues have negative real parts.
                let inv = jw.sub(a).inverse().expect("jω_e − A nonsingular");
                let p = inv.mul_vec([C::new(1.0, 0.0), C::new(0.0, 0.0)]);
                self.sine_cache = Some(SineCacheEntry {
                    omega_m,
                    omega_e,
                    p,
                });
                p
            }
        };
        let u0 = to_c(u0);
        let xp = |t: f64| {
            let e = u0 * C::from_polar(1.0, omega_e * t);
            [p[0] * e, p[1] * e]
        };
        let t0 = self.torque();
        let step = |x: [C; 2], t_from: f64, t_to: f64| {
            let a = xp(t_from);
            let b = xp(t_to);
            let y = d.phi.mul_vec([x[0] - a[0], x[1] - a[1]]);
            [y[0] + b[0], y[1] + b[1]]
        };
        let xm = step([self.psi_s, self.psi_r], 0.0, 0.5 * h);
        let x1 = step(xm, 0.5 * h, h);
        let tm = self.torque_of(xm[0], xm[1]);
        self.psi_s = x1[0];
        self.psi_r = x1[1];
        let t1 = self.torque();
        (t0 + 4.0 * tm + t1) / 6.0
    }
}

// ---------------------------------------------------------------------------
// Steady-state relations.

/// Steady state at a given stator-flux magnitude and torque, in the
/// synchronous frame with `ψ_s` on the real (d) axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StatorFluxSteadyState {
    /// Slip angular frequency `ω_e − n_p ω_m` [rad/s].
    pub omega_slip: f64,
    /// Stator (supply) angular frequency `ω_e` [rad/s].
    pub omega_e: f64,
    /// Stator voltage (d, q) \[V\], power-invariant.
    pub u_s: [f64; 2],
    /// Stator current (d, q) \[A\], power-invariant.
    pub i_s: [f64; 2],
    /// Rotor flux (d, q) \[Wb\], power-invariant.
    pub psi_r: [f64; 2],
}

impl StatorFluxSteadyState {
    /// Stator voltage magnitude \[V\] (power-invariant αβ = line-to-line rms).
    pub fn voltage(&self) -> f64 {
        to_c(self.u_s).norm()
    }
}

/// Pull-out (breakdown) torque at stator-flux magnitude `psi_s` \[Wb\]:
/// `T_bd = n_p (1 − σ) ψ_s² / (2 σ L_s)` [N·m].
pub fn breakdown_torque(params: &ImParams, psi_s: f64) -> f64 {
    let s = params.sigma();
    params.np() * (1.0 - s) * psi_s * psi_s / (2.0 * s * params.l_s())
}

/// Steady state with stator-flux magnitude `psi_s` \[Wb\], torque `torque`
/// [N·m] and mechanical speed `omega_m` [rad/s]. With `x = ω_sl σ L_r / R_r`,
/// `T = 2 T_bd x / (1 + x²)`; the stable root `|x| ≤ 1` is taken.
pub fn stator_flux_steady_state(
    params: &ImParams,
    psi_s: f64,
    torque: f64,
    omega_m: f64,
) -> Result<StatorFluxSteadyState, ImError> {
    params.validate()?;
    if !(psi_s.is_finite() && psi_s > 0.0) {
        return Err(ImError::InfeasiblePoint(format!(
            "stator flux must be > 0, got {psi_s}"
        )));
    }
    let tbd = breakdown_torque(params, psi_s);
    let q = torque / tbd;
    if !q.is_finite() || q.abs() > 1.0 {
        return Err(ImError::InfeasiblePoint(format!(
            "torque {torque} N·m exceeds the pull-out torque {tbd:.1} N·m at stator flux {psi_s} Wb"
        )));
    }
    let x = if q.abs() < 1e-12 {
        0.5 * q
    } else {
        (1.0 - (1.0 - q * q).sqrt()) / q
    };
    let sigma = params.sigma();
    let tau = sigma * params.l_r() / params.r_r;
    let omega_slip = x / tau;
    let omega_e = params.np() * omega_m + omega_slip;
    let ps = C::new(psi_s, 0.0);
    let pr = ps * (params.l_m / params.l_s()) / C::new(1.0, x);
    let i_s = (ps - pr * (params.l_m / params.l_r())) / (sigma * params.l_s());
    let u = i_s * params.r_s + C::new(0.0, omega_e) * ps;
    Ok(StatorFluxSteadyState {
        omega_slip,
        omega_e,
        u_s: to_v(u),
        i_s: to_v(i_s),
        psi_r: to_v(pr),
    })
}

/// One operating point of the per-phase T-equivalent circuit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquivalentCircuitPoint {
    /// Slip `s = 1 − n_p ω_m / ω_e` [-].
    pub slip: f64,
    /// Electromagnetic torque `3 n_p I_r² R_r / (s ω_e)` [N·m].
    pub torque: f64,
    /// Stator current, rms \[A\].
    pub stator_current_rms: f64,
    /// Rotor current referred to the stator, rms \[A\].
    pub rotor_current_rms: f64,
    /// Power factor `cos φ` [-].
    pub power_factor: f64,
    /// Stator flux linkage per phase, rms \[Wb\].
    pub stator_flux_rms: f64,
    /// Rotor flux linkage per phase, rms \[Wb\].
    pub rotor_flux_rms: f64,
    /// Mechanical speed [rad/s].
    pub omega_m: f64,
}

/// Per-phase T-equivalent circuit (textbook form, e.g. Fitzgerald & Kingsley,
/// *Electric Machinery*, ch. 6): `Z = R_s + jX_σs + jX_m ∥ (R_r/s + jX_σr)`,
/// three phases, rms phasors. Independent of the αβ model (no transform).
pub fn equivalent_circuit(
    params: &ImParams,
    phase_voltage_rms: f64,
    frequency_hz: f64,
    slip: f64,
) -> EquivalentCircuitPoint {
    let we = 2.0 * PI * frequency_hz;
    let zs = C::new(params.r_s, we * params.l_sigma_s);
    let ym = 1.0 / C::new(0.0, we * params.l_m);
    // Rotor admittance s / (R_r + j s X_σr) stays finite at s = 0.
    let yr = C::new(slip, 0.0) / C::new(params.r_r, slip * we * params.l_sigma_r);
    let z = zs + 1.0 / (ym + yr);
    let v = C::new(phase_voltage_rms, 0.0);
    let i = v / z;
    let e = v - i * zs;
    let ir = e * yr;
    let torque = if slip == 0.0 {
        0.0
    } else {
        3.0 * params.np() / we * ir.norm_sqr() * params.r_r / slip
    };
    let psi_s = (v - i * params.r_s) / C::new(0.0, we);
    let psi_r = e / C::new(0.0, we) - ir * params.l_sigma_r;
    EquivalentCircuitPoint {
        slip,
        torque,
        stator_current_rms: i.norm(),
        rotor_current_rms: ir.norm(),
        power_factor: (v * i.conj()).re / (v.norm() * i.norm()),
        stator_flux_rms: psi_s.norm(),
        rotor_flux_rms: psi_r.norm(),
        omega_m: we * (1.0 - slip) / params.np(),
    }
}

/// Rated operating point found from the equivalent circuit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RatedPoint {
    /// Equivalent-circuit solution at rated voltage, frequency and slip.
    pub circuit: EquivalentCircuitPoint,
    /// Rated torque [N·m].
    pub torque: f64,
    /// Rated mechanical speed [rad/s].
    pub omega_m: f64,
    /// Synchronous mechanical speed `2π f / n_p` [rad/s].
    pub omega_sync: f64,
    /// Stator flux magnitude, power-invariant αβ \[Wb\] (`√3 ×` rms per phase).
    pub stator_flux: f64,
    /// Rotor flux magnitude, power-invariant αβ \[Wb\].
    pub rotor_flux: f64,
}

/// Solves the equivalent circuit at rated voltage and frequency for the slip
/// at which the shaft power `T ω_m` equals the rated power (the smallest such
/// slip, on the stable branch).
pub fn rated_point(params: &ImParams, rating: &ImRating) -> Result<RatedPoint, ImError> {
    params.validate()?;
    rating.validate()?;
    let vph = rating.line_voltage_rms / 3f64.sqrt();
    let f = rating.frequency_hz;
    let power = |s: f64| {
        let p = equivalent_circuit(params, vph, f, s);
        p.torque * p.omega_m - rating.power
    };
    // Bracket on a logarithmic grid, then bisect.
    let mut lo = 0.0;
    let mut hi = None;
    let mut s = 1e-7;
    while s < 1.0 {
        if power(s) >= 0.0 {
            hi = Some(s);
            break;
        }
        lo = s;
        s *= 1.05;
    }
    let Some(mut hi) = hi else {
        return Err(ImError::InfeasiblePoint(format!(
            "rated power {} W exceeds the largest shaft power at {} V, {} Hz",
            rating.power, rating.line_voltage_rms, f
        )));
    };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if power(mid) >= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let circuit = equivalent_circuit(params, vph, f, hi);
    Ok(RatedPoint {
        circuit,
        torque: circuit.torque,
        omega_m: circuit.omega_m,
        omega_sync: 2.0 * PI * f / params.np(),
        stator_flux: circuit.stator_flux_rms * 3f64.sqrt(),
        rotor_flux: circuit.rotor_flux_rms * 3f64.sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn machine() -> InductionMachine {
        InductionMachine::new(&ImParams::metro_appendix_ii()).unwrap()
    }

    /// Reference integrator: classical RK4 on the same ODE with small steps.
    fn rk4(
        m: &InductionMachine,
        mut ps: [f64; 2],
        mut pr: [f64; 2],
        u: impl Fn(f64) -> [f64; 2],
        omega_m: f64,
        t_end: f64,
        n: usize,
    ) -> ([f64; 2], [f64; 2]) {
        let h = t_end / n as f64;
        let add = |a: [f64; 2], b: [f64; 2], k: f64| [a[0] + k * b[0], a[1] + k * b[1]];
        for i in 0..n {
            let t = i as f64 * h;
            let (k1s, k1r) = m.derivative(ps, pr, u(t), omega_m);
            let (k2s, k2r) = m.derivative(
                add(ps, k1s, h / 2.0),
                add(pr, k1r, h / 2.0),
                u(t + h / 2.0),
                omega_m,
            );
            let (k3s, k3r) = m.derivative(
                add(ps, k2s, h / 2.0),
                add(pr, k2r, h / 2.0),
                u(t + h / 2.0),
                omega_m,
            );
            let (k4s, k4r) = m.derivative(add(ps, k3s, h), add(pr, k3r, h), u(t + h), omega_m);
            for j in 0..2 {
                ps[j] += h / 6.0 * (k1s[j] + 2.0 * k2s[j] + 2.0 * k3s[j] + k4s[j]);
                pr[j] += h / 6.0 * (k1r[j] + 2.0 * k2r[j] + 2.0 * k3r[j] + k4r[j]);
            }
        }
        (ps, pr)
    }

    #[test]
    fn validation_names_the_parameter() {
        let mut p = ImParams::metro_appendix_ii();
        p.r_r = -1.0;
        let e = InductionMachine::new(&p).unwrap_err();
        assert!(e.to_string().contains("r_r"), "{e}");
        let mut p = ImParams::metro_appendix_ii();
        p.pole_pairs = 0;
        assert!(p.validate().unwrap_err().to_string().contains("pole_pairs"));
        let mut p = ImParams::metro_appendix_ii();
        p.l_m = f64::NAN;
        assert!(p.validate().unwrap_err().to_string().contains("l_m"));
        let mut r = ImRating::metro_appendix_ii();
        r.power = 0.0;
        assert!(r.validate().unwrap_err().to_string().contains("power"));
    }

    #[test]
    fn toml_rejects_unknown_keys() {
        let ok = "pole_pairs = 2\nr_s = 0.111\nr_r = 0.099\nl_sigma_s = 1.511e-3\n\
                  l_sigma_r = 1.511e-3\nl_m = 45.03e-3\n";
        let p: ImParams = toml::from_str(ok).unwrap();
        assert_eq!(p, ImParams::metro_appendix_ii());
        let bad = format!("{ok}l_m_mh = 45.03\n");
        assert!(toml::from_str::<ImParams>(&bad).is_err());
    }

    #[test]
    fn exact_step_matches_rk4_reference() {
        let mut m = machine();
        let ps0 = [1.9, -0.7];
        let pr0 = [1.6, -1.1];
        let u = [700.0, 400.0];
        let omega_m = 250.0;
        m.set_state(ps0, pr0);
        let h = 2e-3;
        m.advance_constant_voltage(u, omega_m, h);
        let (ps, pr) = rk4(&m, ps0, pr0, |_| u, omega_m, h, 4000);
        for j in 0..2 {
            assert!(
                (m.psi_s()[j] - ps[j]).abs() < 1e-10,
                "{:?} {:?}",
                m.psi_s(),
                ps
            );
            assert!((m.psi_r()[j] - pr[j]).abs() < 1e-10);
        }
    }

    #[test]
    fn sinusoidal_step_matches_rk4_reference() {
        let mut m = machine();
        let ps0 = [0.3, 0.2];
        let pr0 = [-0.1, 0.4];
        let u0 = [500.0, -300.0];
        let we = 377.0;
        let omega_m = 180.0;
        m.set_state(ps0, pr0);
        let h = 3e-3;
        m.advance_sinusoidal(u0, we, omega_m, h);
        let u = |t: f64| to_v(to_c(u0) * C::from_polar(1.0, we * t));
        let (ps, pr) = rk4(&m, ps0, pr0, u, omega_m, h, 6000);
        for j in 0..2 {
            assert!((m.psi_s()[j] - ps[j]).abs() < 1e-9);
            assert!((m.psi_r()[j] - pr[j]).abs() < 1e-9);
        }
    }

    #[test]
    fn simpson_average_torque_matches_fine_quadrature() {
        let mut m = machine();
        m.set_state([2.5, 0.4], [2.2, -0.3]);
        let mut fine = m.clone();
        let avg = m.advance_constant_voltage([1000.0, 500.0], 300.0, 25e-6);
        let n = 1000;
        let mut acc = 0.0;
        for _ in 0..n {
            acc += fine.advance_constant_voltage([1000.0, 500.0], 300.0, 25e-6 / n as f64);
        }
        acc /= n as f64;
        assert!((avg - acc).abs() < 1e-6 * acc.abs().max(1.0), "{avg} {acc}");
    }

    #[test]
    fn eq1_and_eq10_agree_in_power_invariant_scaling() {
        let mut m = machine();
        let cases = [
            ([2.75, 0.0], [2.5, -0.4]),
            ([-1.2, 2.1], [-0.9, 1.7]),
            ([0.5, -2.0], [0.9, -1.6]),
            ([1.0, 1.0], [1.2, 0.6]),
        ];
        for (ps, pr) in cases {
            m.set_state(ps, pr);
            let t10 = m.torque();
            let t1 = m.torque_eq1();
            assert!(
                (t10 - t1).abs() < 1e-9 * t10.abs().max(1.0),
                "{t10} vs {t1}"
            );
            assert!(t10.abs() > 1.0);
        }
        // With the same amplitude-invariant vectors, eq. 10 without 3/2 would
        // give 2/3 of the torque: the scalings cannot be mixed.
        m.set_state([2.75, 0.0], [2.5, -0.4]);
        let t = m.torque();
        let s = 1.0 / 1.5f64.sqrt();
        let ps = [2.75 * s, 0.0];
        let i = m.stator_current();
        let i_amp = [i[0] * s, i[1] * s];
        let t_wrong = m.np * (ps[0] * i_amp[1] - ps[1] * i_amp[0]);
        assert!((t_wrong / t - 2.0 / 3.0).abs() < 1e-12);
    }

    /// Power balance from phase quantities (no αβ scaling involved):
    /// `Σ u_k i_k − R_s Σ i_sk² − R_r Σ i_rk² = T ω_m` in sinusoidal steady state.
    #[test]
    fn torque_scaling_from_phase_power_balance() {
        let p = ImParams::metro_appendix_ii();
        let mut m = InductionMachine::new(&p).unwrap();
        let ss = stator_flux_steady_state(&p, 2.5, 800.0, 170.0).unwrap();
        // Start at the steady state (d axis along α at t = 0).
        let ps = [2.5, 0.0];
        m.set_state(ps, ss.psi_r);
        let omega_m = 170.0;
        let h = 1e-4;
        m.advance_sinusoidal(ss.u_s, ss.omega_e, omega_m, h);
        // Evaluate at t = h: voltage phasor rotated by ω_e h.
        let u = to_v(to_c(ss.u_s) * C::from_polar(1.0, ss.omega_e * h));
        let u_abc = inverse_clarke(u, ClarkeScaling::PowerInvariant);
        let i_abc = m.phase_currents();
        let ir_abc = inverse_clarke(m.rotor_current(), ClarkeScaling::PowerInvariant);
        let p_in: f64 = (0..3).map(|k| u_abc[k] * i_abc[k]).sum();
        let loss: f64 = (0..3)
            .map(|k| p.r_s * i_abc[k] * i_abc[k] + p.r_r * ir_abc[k] * ir_abc[k])
            .sum();
        let t = m.torque();
        assert!((t - 800.0).abs() < 1e-6 * 800.0, "steady torque {t}");
        let p_mech = p_in - loss;
        assert!(
            (p_mech - t * omega_m).abs() < 1e-6 * p_mech.abs(),
            "{p_mech} vs {}",
            t * omega_m
        );
    }

    #[test]
    fn rated_point_and_flux_reference_consistency() {
        let p = ImParams::metro_appendix_ii();
        let r = rated_point(&p, &ImRating::metro_appendix_ii()).unwrap();
        // Shaft power equals the rating.
        assert!((r.torque * r.omega_m - 190e3).abs() < 1e-3);
        // Rated speed lies below the synchronous 1800 rpm with a few % slip.
        assert!(r.circuit.slip > 0.005 && r.circuit.slip < 0.05);
        assert!((r.omega_sync - 1800.0 * PI / 30.0).abs() < 1e-9);
        // Ψ* = 2.75 Wb is the power-invariant stator flux at the rated point within 1 %.
        assert!(
            (r.stator_flux / 2.75 - 1.0).abs() < 0.01,
            "{}",
            r.stator_flux
        );
        // ... and not the amplitude-invariant one (23 % off).
        assert!((r.stator_flux / 1.5f64.sqrt() / 2.75 - 1.0).abs() > 0.15);
    }

    /// Sinusoidal supply at rated voltage and frequency, constant speed at
    /// rated slip, started from zero flux: the torque after the transient equals
    /// the per-phase equivalent-circuit torque within 1 %.
    #[test]
    fn rated_sinusoidal_supply_matches_equivalent_circuit() {
        let p = ImParams::metro_appendix_ii();
        let rating = ImRating::metro_appendix_ii();
        let r = rated_point(&p, &rating).unwrap();
        let mut m = InductionMachine::new(&p).unwrap();
        let we = 2.0 * PI * rating.frequency_hz;
        let vpk = 2f64.sqrt() * rating.line_voltage_rms / 3f64.sqrt();
        // Supply built from phase voltages through the power-invariant Clarke.
        let u_ab = |t: f64| {
            let th = we * t;
            clarke(
                [
                    vpk * th.cos(),
                    vpk * (th - 2.0 * PI / 3.0).cos(),
                    vpk * (th + 2.0 * PI / 3.0).cos(),
                ],
                ClarkeScaling::PowerInvariant,
            )
        };
        let h = 5e-4;
        let n = 2400; // 1.2 s: transients decay as e^{-33 t}
        let mut t_avg = 0.0;
        for k in 0..n {
            let avg = m.advance_sinusoidal(u_ab(k as f64 * h), we, r.omega_m, h);
            if k >= n - 200 {
                t_avg += avg / 200.0;
            }
        }
        let ec = r.circuit.torque;
        assert!((t_avg / ec - 1.0).abs() < 0.01, "sim {t_avg} vs EC {ec}");
        // Stator current rms from phase currents equals the circuit's.
        let i = m.stator_current();
        let i_rms = (i[0] * i[0] + i[1] * i[1]).sqrt() / 3f64.sqrt();
        assert!((i_rms / r.circuit.stator_current_rms - 1.0).abs() < 0.01);
    }

    #[test]
    fn stator_flux_steady_state_is_a_fixed_point() {
        let p = ImParams::metro_appendix_ii();
        let mut m = InductionMachine::new(&p).unwrap();
        let (psi, torque, omega_m) = (2.1, 700.0, 247.0);
        let ss = stator_flux_steady_state(&p, psi, torque, omega_m).unwrap();
        m.set_state([psi, 0.0], ss.psi_r);
        let h = 1e-3;
        let mut u = to_c(ss.u_s);
        for _ in 0..100 {
            m.advance_sinusoidal(to_v(u), ss.omega_e, omega_m, h);
            u *= C::from_polar(1.0, ss.omega_e * h);
        }
        let ps = to_c(m.psi_s());
        assert!((ps.norm() - psi).abs() < 1e-9);
        assert!((m.torque() - torque).abs() < 1e-6);
        // Pull-out torque refuses larger torque.
        let tbd = breakdown_torque(&p, psi);
        assert!(stator_flux_steady_state(&p, psi, 1.01 * tbd, omega_m).is_err());
        // At x = 1 the torque equals the pull-out torque.
        let at = stator_flux_steady_state(&p, psi, tbd, omega_m).unwrap();
        let tau = p.sigma() * p.l_r() / p.r_r;
        assert!((at.omega_slip * tau - 1.0).abs() < 1e-9);
    }
}

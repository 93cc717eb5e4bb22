//! The PMSM machine model of [`crate::machines::pmsm`] (dq model, SI units,
//! amplitude-invariant Clarke/Park): its parameters and their validation, the
//! voltage equations `L_d di_d/dt = u_d − R i_d + ω_e L_q i_q`,
//! `L_q di_q/dt = u_q − R i_q − ω_e (L_d i_d + ψ_f)` [V] and the torque
//! `T_e = 1.5 p (ψ_f i_q + (L_d − L_q) i_d i_q)` [N m] (Krause, Wasynczuk &
//! Sudhoff, PMSM chapter). Sources, motor data and what is left out: see the
//! drive module.

use serde::Deserialize;
use thiserror::Error;

use crate::machines::transforms::{ClarkeScaling, clarke, inverse_clarke, inverse_park, park};

/// Errors of the PMSM drive: a parameter or an input out of range.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum PmsmError {
    #[error("invalid PMSM drive parameter `{name}` = {value}: {hint}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        hint: &'static str,
    },
    #[error("invalid PMSM drive input `{name}` = {value}: {hint}")]
    InvalidInput {
        name: &'static str,
        value: f64,
        hint: &'static str,
    },
}

impl PmsmError {
    pub(crate) fn invalid(name: &'static str, value: f64, hint: &'static str) -> Self {
        PmsmError::InvalidParameter { name, value, hint }
    }

    /// `Ok` when `ok` holds, else [`Self::invalid`].
    pub(crate) fn check(
        ok: bool,
        name: &'static str,
        value: f64,
        hint: &'static str,
    ) -> Result<(), Self> {
        if ok {
            Ok(())
        } else {
            Err(Self::invalid(name, value, hint))
        }
    }
}

/// PMSM parameters (SI units).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PmsmParams {
    /// Pole pairs p.
    pub pole_pairs: u32,
    /// d-axis inductance L_d [H].
    pub l_d: f64,
    /// q-axis inductance L_q [H].
    pub l_q: f64,
    /// Stator phase resistance R [Ω].
    pub r_s: f64,
    /// Permanent-magnet flux linkage ψ_f [Wb] (amplitude-invariant dq).
    pub psi_f: f64,
    /// Offset θ_off in `θ_e = p θ_m + θ_off` [rad].
    pub theta_e_offset: f64,
}

impl PmsmParams {
    /// The 36-slot/32-pole outer-rotor IWM of the six-by-six paper (Table 1),
    /// with ψ_f from the rated point (57.7 A read as RMS).
    pub fn six_by_six_iwm() -> Self {
        Self {
            pole_pairs: 16,
            l_d: 0.970e-3,
            l_q: 0.970e-3,
            r_s: 0.0646,
            psi_f: 450.0 / (1.5 * 16.0 * 57.7 * std::f64::consts::SQRT_2),
            theta_e_offset: 0.0,
        }
    }

    pub fn validate(&self) -> Result<(), PmsmError> {
        if self.pole_pairs == 0 || self.pole_pairs > 1000 {
            return Err(PmsmError::invalid(
                "motor.pole_pairs",
                self.pole_pairs as f64,
                "number of pole pairs must be in 1..=1000",
            ));
        }
        for (name, v) in [("motor.l_d", self.l_d), ("motor.l_q", self.l_q)] {
            PmsmError::check(
                v.is_finite() && v > 0.0,
                name,
                v,
                "inductance must be finite and > 0 H",
            )?;
        }
        PmsmError::check(
            self.r_s.is_finite() && self.r_s > 0.0,
            "motor.r_s",
            self.r_s,
            "stator resistance must be finite and > 0 ohm",
        )?;
        PmsmError::check(
            self.psi_f.is_finite() && self.psi_f > 0.0,
            "motor.psi_f",
            self.psi_f,
            "PM flux linkage must be finite and > 0 Wb (i_d = 0 control needs magnets)",
        )?;
        if !self.theta_e_offset.is_finite() {
            return Err(PmsmError::invalid(
                "motor.theta_e_offset",
                self.theta_e_offset,
                "angle offset must be finite (rad)",
            ));
        }
        Ok(())
    }
}

/// Validated machine model; pure evaluation functions.
#[derive(Clone, Copy, Debug)]
pub struct PmsmMachine {
    p: PmsmParams,
}

impl PmsmMachine {
    pub fn new(params: &PmsmParams) -> Result<Self, PmsmError> {
        params.validate()?;
        Ok(Self { p: *params })
    }

    pub fn params(&self) -> &PmsmParams {
        &self.p
    }
    pub fn pole_pairs(&self) -> u32 {
        self.p.pole_pairs
    }
    pub fn l_d(&self) -> f64 {
        self.p.l_d
    }
    pub fn l_q(&self) -> f64 {
        self.p.l_q
    }
    pub fn r_s(&self) -> f64 {
        self.p.r_s
    }
    pub fn psi_f(&self) -> f64 {
        self.p.psi_f
    }
    /// True for `L_d = L_q` (surface magnets).
    pub fn is_isotropic(&self) -> bool {
        self.p.l_d == self.p.l_q
    }

    /// `θ_e = p θ_m + θ_off` [rad].
    pub fn electrical_angle(&self, theta_m: f64) -> f64 {
        self.p.pole_pairs as f64 * theta_m + self.p.theta_e_offset
    }

    /// Electromagnetic torque [N m] for dq currents [A].
    pub fn torque(&self, i_dq: [f64; 2]) -> f64 {
        1.5 * self.p.pole_pairs as f64
            * (self.p.psi_f * i_dq[1] + (self.p.l_d - self.p.l_q) * i_dq[0] * i_dq[1])
    }

    /// dq current derivatives [A/s] for voltages `u_dq` [V] at electrical speed `omega_e`.
    pub fn dq_derivative(&self, i_dq: [f64; 2], u_dq: [f64; 2], omega_e: f64) -> [f64; 2] {
        let p = &self.p;
        [
            (u_dq[0] - p.r_s * i_dq[0] + omega_e * p.l_q * i_dq[1]) / p.l_d,
            (u_dq[1] - p.r_s * i_dq[1] - omega_e * (p.l_d * i_dq[0] + p.psi_f)) / p.l_q,
        ]
    }

    /// Stationary-frame current derivatives [A/s] (independent formulation of
    /// the same machine, used by the fixed-step reference).
    pub fn ab_derivative(
        &self,
        i_ab: [f64; 2],
        u_ab: [f64; 2],
        theta_e: f64,
        omega_e: f64,
    ) -> [f64; 2] {
        let p = &self.p;
        let l0 = 0.5 * (p.l_d + p.l_q);
        let l2 = 0.5 * (p.l_d - p.l_q);
        let (s2, c2) = (2.0 * theta_e).sin_cos();
        let l = [[l0 + l2 * c2, l2 * s2], [l2 * s2, l0 - l2 * c2]];
        // ω dL/dθ i
        let dl = [
            [-2.0 * l2 * s2, 2.0 * l2 * c2],
            [2.0 * l2 * c2, 2.0 * l2 * s2],
        ];
        let (s1, c1) = theta_e.sin_cos();
        let rhs = [
            u_ab[0] - p.r_s * i_ab[0] - omega_e * (dl[0][0] * i_ab[0] + dl[0][1] * i_ab[1])
                + p.psi_f * omega_e * s1,
            u_ab[1]
                - p.r_s * i_ab[1]
                - omega_e * (dl[1][0] * i_ab[0] + dl[1][1] * i_ab[1])
                - p.psi_f * omega_e * c1,
        ];
        let det = l[0][0] * l[1][1] - l[0][1] * l[1][0];
        [
            (l[1][1] * rhs[0] - l[0][1] * rhs[1]) / det,
            (-l[1][0] * rhs[0] + l[0][0] * rhs[1]) / det,
        ]
    }

    /// Back-EMF vector `ψ_f ω_e [−sin θ, cos θ]` [V] (αβ).
    pub fn back_emf_ab(&self, theta_e: f64, omega_e: f64) -> [f64; 2] {
        let (s, c) = theta_e.sin_cos();
        [-self.p.psi_f * omega_e * s, self.p.psi_f * omega_e * c]
    }

    /// Steady-state dq voltage [V] holding constant currents `i_dq` at `omega_e`.
    pub fn steady_state_voltage(&self, i_dq: [f64; 2], omega_e: f64) -> [f64; 2] {
        let p = &self.p;
        [
            p.r_s * i_dq[0] - omega_e * p.l_q * i_dq[1],
            p.r_s * i_dq[1] + omega_e * (p.l_d * i_dq[0] + p.psi_f),
        ]
    }

    /// abc → αβ (amplitude-invariant).
    pub fn abc_to_ab(i_abc: [f64; 3]) -> [f64; 2] {
        clarke(i_abc, ClarkeScaling::AmplitudeInvariant)
    }
    /// αβ → abc (amplitude-invariant).
    pub fn ab_to_abc(i_ab: [f64; 2]) -> [f64; 3] {
        inverse_clarke(i_ab, ClarkeScaling::AmplitudeInvariant)
    }
    /// αβ → dq at `theta_e`.
    pub fn ab_to_dq(i_ab: [f64; 2], theta_e: f64) -> [f64; 2] {
        park(i_ab, theta_e)
    }
    /// dq → αβ at `theta_e`.
    pub fn dq_to_ab(i_dq: [f64; 2], theta_e: f64) -> [f64; 2] {
        inverse_park(i_dq, theta_e)
    }
}

//! Field-oriented current control of the PMSM (i_d = 0), as run on a DSP with
//! carrier-synchronous sampling and a one-period computation delay.
//!
//! # Laws
//! - **Current reference** (i_d = 0 control): `i_d* = 0`,
//!   `i_q* = T*/(1.5 p ψ_f)` [A], clamped to `|i_q*| ≤ √2 I_max,rms` (the overload
//!   current, 130 A RMS in Table 1 of the six-by-six IWM paper). For a surface
//!   machine (`L_d = L_q`) i_d = 0 *is* maximum torque per ampere, because
//!   `T = 1.5 p (ψ_f i_q + (L_d − L_q) i_d i_q)` does not depend on i_d. For
//!   `L_d ≠ L_q` the controller still uses i_d = 0 (then not MTPA).
//! - **Sampling**: once per carrier period, at the carrier peak (period boundary,
//!   centre of the zero vector 000) — *single-update* mode. There the ripple of
//!   symmetric PWM takes the same value at every peak and valley, so the sample
//!   is free of switching ripple; it differs from the period-mean current by a
//!   small offset that depends on the voltage vector (at the rated point the
//!   loop holds the sampled i_q at 81.61 A while its mean is 81.0 A, −0.7 %, as
//!   on a real drive; not compensated). The duty cycles and
//!   the next period length computed from the sample at `t_k` are loaded at
//!   `t_{k+1}` (one-period computation delay), so the mean voltage of a period
//!   lags its sample by `T_σ = T_k + T_{k+1}/2` (= 1.5 T_s at constant f_s).
//! - **PI current loops** in dq with decoupling feed-forward from the reference
//!   currents: `u_d = PI_d(i_d* − i_d) − ω_e L_q i_q*`,
//!   `u_q = PI_q(i_q* − i_q) + ω_e (L_d i_d* + ψ_f)` [V].
//! - **Gain design, technical (modulus) optimum** for the plant
//!   `1/(R + sL)` with the lag `1/(1 + s T_σ)`: cancel the plant pole with the
//!   PI zero (`T_i = L/R`) and set `k_p = L/(2 T_σ)`, `k_i = R/(2 T_σ)` [V/A, V/(A s)]
//!   (Föllinger, *Regelungstechnik*; Schröder, *Elektrische Antriebe — Regelung
//!   von Antriebssystemen*). With the lag approximation the open loop is
//!   `1/(2 T_σ s (1 + s T_σ))` (ζ = 1/√2, ω_n = 1/(√2 T_σ), f_bw = 0.075 f_s).
//!   With the true delay `e^{−s T_σ}` the closed loop is
//!   `1/(1 + 2 s T_σ e^{s T_σ})`; its −3 dB point solves `4x² − 4x sin x = 1`,
//!   `x = ω T_σ = 1.1243`, so **f_bw = 1.1243/(2π T_σ) = 0.119 f_s** at constant
//!   f_s (239 Hz at 2 kHz, 298 Hz at 2.5 kHz, 477 Hz at 4 kHz, 596 Hz at 5 kHz,
//!   746 Hz at 6.25 kHz), without resonance peak. The exactly discretised
//!   sampled loop (tested) gives 0.125 f_s. Gains are re-computed every period
//!   from the actual `T_σ` (gain scheduling with the variable f_s); at 5 kHz
//!   `k_p = 1.617 V/A`, `k_i = 107.7 V/(A s)`.
//! - **Delay compensation** (optional): the inverse Park transform uses the
//!   angle predicted for the middle of the application period,
//!   `θ_e + ω_e T_σ`.
//! - **Voltage limit**: `|u_dq| ≤ U_dc/√3` (SVPWM linear range), scaling the
//!   vector and keeping its angle; the PI integrators are frozen while the limit
//!   is active (conditional-integration anti-windup).
//!
//! # Left out
//! Field weakening (above the base speed the voltage limit caps the torque),
//! speed loop (the vehicle supplies the torque demand), dead-time compensation,
//! current-sensor noise, offset and filtering, encoder quantisation.

use serde::Deserialize;

use crate::machines::controllers::Pi;
use crate::machines::pmsm_machine::{PmsmError, PmsmParams};
use crate::machines::svpwm::{clamp_to_linear_range, duties_min_max, linear_range_limit};
use crate::machines::transforms::{ClarkeScaling, clarke, inverse_park, park};

/// How the current PI gains are chosen.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum CurrentPiDesign {
    /// Technical optimum from L, R and the actual delay T_σ (re-computed each period).
    TechnicalOptimum,
    /// Fixed gains for both axes: `kp` [V/A], `ki` [V/(A s)].
    Manual { kp: f64, ki: f64 },
}

/// Current-controller parameters.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FocParams {
    /// Current limit [A RMS]; `|i_q*| ≤ √2 ·` this.
    pub current_limit_rms: f64,
    /// PI gain design.
    pub current_pi: CurrentPiDesign,
    /// Advance the inverse-Park angle by `ω_e T_σ` (compensates the computation
    /// and PWM delay).
    pub delay_compensation: bool,
}

impl FocParams {
    pub fn validate(&self) -> Result<(), PmsmError> {
        PmsmError::check(
            self.current_limit_rms.is_finite() && self.current_limit_rms > 0.0,
            "control.current_limit_rms",
            self.current_limit_rms,
            "current limit must be finite and > 0 A (RMS)",
        )?;
        if let CurrentPiDesign::Manual { kp, ki } = self.current_pi {
            PmsmError::check(
                kp.is_finite() && kp > 0.0,
                "control.current_pi.manual.kp",
                kp,
                "proportional gain must be finite and > 0 V/A",
            )?;
            PmsmError::check(
                ki.is_finite() && ki >= 0.0,
                "control.current_pi.manual.ki",
                ki,
                "integral gain must be finite and >= 0 V/(A s)",
            )?;
        }
        Ok(())
    }
}

/// Technical-optimum PI gains `(k_p, k_i)` for plant `1/(R + sL)` with lag `T_σ`.
pub fn technical_optimum_gains(l: f64, r: f64, t_sigma: f64) -> (f64, f64) {
    (l / (2.0 * t_sigma), r / (2.0 * t_sigma))
}

/// −3 dB bandwidth [Hz] of the technical-optimum current loop at constant
/// switching period `t_s` (T_σ = 1.5 T_s, pure delay `e^{−s T_σ}`).
pub fn current_loop_bandwidth_hz(t_s: f64) -> f64 {
    const X_3DB: f64 = 1.124_334_112_484_634_4; // root of 4x² − 4x sin x = 1
    X_3DB / (std::f64::consts::TAU * 1.5 * t_s)
}

/// What the controller sees at a sampling instant.
#[derive(Clone, Copy, Debug)]
pub struct FocSample {
    /// Sampled phase currents [A].
    pub i_abc: [f64; 3],
    /// Electrical angle at the sample [rad].
    pub theta_e: f64,
    /// Electrical speed [rad/s].
    pub omega_e: f64,
    /// Torque demand [N m].
    pub torque_demand: f64,
    /// Time to the next sample (length of the running period) [s].
    pub sample_interval: f64,
    /// Time from the sample to the middle of the period in which the result is
    /// applied, `T_σ = T_k + T_{k+1}/2` [s].
    pub apply_delay: f64,
}

/// Controller output for one period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FocOutput {
    /// Current references (d, q) [A].
    pub i_dq_ref: [f64; 2],
    /// Measured currents (d, q) [A].
    pub i_dq_meas: [f64; 2],
    /// Voltage reference after the limit (d, q) [V].
    pub u_dq: [f64; 2],
    /// Voltage reference in αβ at the application angle [V].
    pub u_ab: [f64; 2],
    /// Duty cycles for the three legs.
    pub duties: [f64; 3],
    /// The voltage limit was active.
    pub voltage_limited: bool,
}

/// i_d = 0 field-oriented current controller.
#[derive(Clone, Debug)]
pub struct FocController {
    params: FocParams,
    motor: PmsmParams,
    u_dc: f64,
    pi_d: Pi,
    pi_q: Pi,
}

impl FocController {
    pub fn new(params: &FocParams, motor: &PmsmParams, u_dc: f64) -> Result<Self, PmsmError> {
        params.validate()?;
        motor.validate()?;
        PmsmError::check(
            u_dc.is_finite() && u_dc > 0.0,
            "inverter.u_dc",
            u_dc,
            "DC-link voltage must be finite and > 0 V",
        )?;
        let lim = linear_range_limit(u_dc);
        Ok(Self {
            params: *params,
            motor: *motor,
            u_dc,
            pi_d: Pi::new(0.0, 0.0, -lim, lim),
            pi_q: Pi::new(0.0, 0.0, -lim, lim),
        })
    }

    pub fn params(&self) -> &FocParams {
        &self.params
    }

    /// Peak current limit [A].
    pub fn current_limit_peak(&self) -> f64 {
        std::f64::consts::SQRT_2 * self.params.current_limit_rms
    }

    /// Current references (d, q) [A] for a torque demand [N m].
    pub fn current_reference(&self, torque_demand: f64) -> [f64; 2] {
        let k = 1.5 * self.motor.pole_pairs as f64 * self.motor.psi_f;
        let lim = self.current_limit_peak();
        let iq = if torque_demand.is_finite() {
            (torque_demand / k).clamp(-lim, lim)
        } else {
            0.0
        };
        [0.0, iq]
    }

    /// PI gains `([k_p,d, k_i,d], [k_p,q, k_i,q])` for delay `t_sigma`.
    pub fn gains(&self, t_sigma: f64) -> ([f64; 2], [f64; 2]) {
        match self.params.current_pi {
            CurrentPiDesign::TechnicalOptimum => {
                let (kpd, kid) = technical_optimum_gains(self.motor.l_d, self.motor.r_s, t_sigma);
                let (kpq, kiq) = technical_optimum_gains(self.motor.l_q, self.motor.r_s, t_sigma);
                ([kpd, kid], [kpq, kiq])
            }
            CurrentPiDesign::Manual { kp, ki } => ([kp, ki], [kp, ki]),
        }
    }

    fn decoupling(&self, i_ref: [f64; 2], omega_e: f64) -> [f64; 2] {
        let m = &self.motor;
        [
            -omega_e * m.l_q * i_ref[1],
            omega_e * (m.l_d * i_ref[0] + m.psi_f),
        ]
    }

    fn finish(
        &self,
        i_ref: [f64; 2],
        i_meas: [f64; 2],
        u_dq: [f64; 2],
        theta_apply: f64,
        limited: bool,
    ) -> FocOutput {
        let (u_ab, lim2) = clamp_to_linear_range(inverse_park(u_dq, theta_apply), self.u_dc);
        FocOutput {
            i_dq_ref: i_ref,
            i_dq_meas: i_meas,
            u_dq,
            u_ab,
            duties: duties_min_max(u_ab, self.u_dc),
            voltage_limited: limited || lim2,
        }
    }

    fn application_angle(&self, theta_e: f64, omega_e: f64, delay: f64) -> f64 {
        if self.params.delay_compensation {
            theta_e + omega_e * delay
        } else {
            theta_e
        }
    }

    /// Steady-state feed-forward output (no feedback, no state change): the
    /// voltage that holds the reference currents, `u = R i* + ω_e J ψ*`. Used to
    /// preload the very first PWM period.
    pub fn feedforward(
        &self,
        torque_demand: f64,
        theta_e: f64,
        omega_e: f64,
        delay: f64,
    ) -> FocOutput {
        let m = &self.motor;
        let i_ref = self.current_reference(torque_demand);
        let ff = self.decoupling(i_ref, omega_e);
        let u = [m.r_s * i_ref[0] + ff[0], m.r_s * i_ref[1] + ff[1]];
        let (u, limited) = limit_magnitude(u, linear_range_limit(self.u_dc));
        self.finish(
            i_ref,
            [0.0; 2],
            u,
            self.application_angle(theta_e, omega_e, delay),
            limited,
        )
    }

    /// One control cycle: sample, PI update, voltage limit, SVPWM duties.
    pub fn step(&mut self, s: &FocSample) -> FocOutput {
        let i_ab = clarke(s.i_abc, ClarkeScaling::AmplitudeInvariant);
        let i_dq = park(i_ab, s.theta_e);
        let i_ref = self.current_reference(s.torque_demand);
        let ([kpd, kid], [kpq, kiq]) = self.gains(s.apply_delay);
        self.pi_d.kp = kpd;
        self.pi_d.ki = kid;
        self.pi_q.kp = kpq;
        self.pi_q.ki = kiq;
        let (int_d, int_q) = (self.pi_d.integral(), self.pi_q.integral());
        let ud = self.pi_d.update(i_ref[0] - i_dq[0], s.sample_interval);
        let uq = self.pi_q.update(i_ref[1] - i_dq[1], s.sample_interval);
        let ff = self.decoupling(i_ref, s.omega_e);
        let (u, limited) = limit_magnitude([ud + ff[0], uq + ff[1]], linear_range_limit(self.u_dc));
        if limited {
            self.pi_d.set_integral(int_d);
            self.pi_q.set_integral(int_q);
        }
        let th = self.application_angle(s.theta_e, s.omega_e, s.apply_delay);
        self.finish(i_ref, i_dq, u, th, limited)
    }
}

fn limit_magnitude(u: [f64; 2], lim: f64) -> ([f64; 2], bool) {
    let m = u[0].hypot(u[1]);
    if m > lim {
        ([u[0] * lim / m, u[1] * lim / m], true)
    } else {
        (u, false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctrl() -> FocController {
        let p = FocParams {
            current_limit_rms: 130.0,
            current_pi: CurrentPiDesign::TechnicalOptimum,
            delay_compensation: true,
        };
        FocController::new(&p, &PmsmParams::six_by_six_iwm(), 600.0).unwrap()
    }

    #[test]
    fn reference_and_limit() {
        let c = ctrl();
        let m = PmsmParams::six_by_six_iwm();
        let i = c.current_reference(450.0);
        assert_eq!(i[0], 0.0);
        assert!((i[1] - 57.7 * 2f64.sqrt()).abs() < 1e-9);
        assert!((1.5 * 16.0 * m.psi_f * i[1] - 450.0).abs() < 1e-9);
        let big = c.current_reference(5000.0);
        assert!((big[1] - 130.0 * 2f64.sqrt()).abs() < 1e-12);
        assert!((c.current_reference(-5000.0)[1] + 130.0 * 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(c.current_reference(f64::NAN), [0.0, 0.0]);
    }

    #[test]
    fn technical_optimum_closed_loop_bandwidth() {
        // Discrete check independent of the formula: simulate the sampled loop
        // (plant 1/(R+sL) exactly discretised, one-period delay, ZOH) and find the
        // -3 dB point of the reference-to-current response.
        let (l, r) = (0.970e-3, 0.0646);
        let ts = 1.0 / 5000.0;
        let (kp, ki) = technical_optimum_gains(l, r, 1.5 * ts);
        let a = (-r * ts / l).exp();
        let b = (1.0 - a) / r;
        // z-domain: i[k+1] = a i[k] + b u[k-1]; PI: u[k] = kp e + ki ts Σe.
        let gain_at = |f: f64| {
            let z = num_complex::Complex64::from_polar(1.0, std::f64::consts::TAU * f * ts);
            let plant = b / (z - a) / z; // includes the one-period delay
            let pi = kp + ki * ts * z / (z - 1.0);
            let ol = plant * pi;
            (ol / (1.0 + ol)).norm()
        };
        let mut f3 = 0.0;
        let mut f = 1.0;
        while f < 2000.0 {
            if gain_at(f) < std::f64::consts::FRAC_1_SQRT_2 {
                f3 = f;
                break;
            }
            f += 1.0;
        }
        let predicted = current_loop_bandwidth_hz(ts);
        // Continuous-time pure-delay prediction vs. exact sampled loop: within 10 %.
        assert!(
            (f3 - predicted).abs() / predicted < 0.1,
            "f3 = {f3}, predicted = {predicted}"
        );
        // The first-order-lag design formula 1/(2π √2 T_σ) underestimates it.
        let lag_model = 1.0 / (std::f64::consts::TAU * std::f64::consts::SQRT_2 * 1.5 * ts);
        assert!(f3 > 1.4 * lag_model);
        // Stable: closed-loop peak gain modest.
        let peak = (1..2500).map(|k| gain_at(k as f64)).fold(0.0, f64::max);
        assert!(peak < 1.5, "peak = {peak}");
    }

    #[test]
    fn steady_state_feedforward_voltage() {
        let c = ctrl();
        let m = PmsmParams::six_by_six_iwm();
        let we = 16.0 * 750.0 / 60.0 * std::f64::consts::TAU;
        let o = c.feedforward(450.0, 0.0, we, 0.0);
        let iq = 57.7 * 2f64.sqrt();
        assert!((o.u_dq[0] + we * m.l_q * iq).abs() < 1e-9);
        assert!((o.u_dq[1] - (m.r_s * iq + we * m.psi_f)).abs() < 1e-9);
        assert!(!o.voltage_limited);
    }

    #[test]
    fn voltage_limit_freezes_integrators() {
        let mut c = ctrl();
        let s = FocSample {
            i_abc: [0.0; 3],
            theta_e: 0.0,
            omega_e: 16.0 * 2000.0 / 60.0 * std::f64::consts::TAU,
            torque_demand: 900.0,
            sample_interval: 1.6e-4,
            apply_delay: 2.4e-4,
        };
        for _ in 0..50 {
            let o = c.step(&s);
            assert!(o.voltage_limited);
            assert!((o.u_dq[0].hypot(o.u_dq[1]) - 600.0 / 3f64.sqrt()).abs() < 1e-9);
        }
        assert_eq!(c.pi_d.integral(), 0.0);
        assert_eq!(c.pi_q.integral(), 0.0);
    }
}

//! Space-vector PWM with a symmetric triangular carrier and the speed-scheduled
//! (variable) switching frequency of the four-hub-motor EV paper.
//!
//! # Laws
//! - **Carrier** (normalised, symmetric triangle) over one period `T_s = 1/f_s`:
//!   `c(τ) = |1 − 2τ/T_s|`, τ ∈ [0, T_s): 1 (peak) at both period boundaries,
//!   0 (valley) at mid-period. The command of leg x is on while `d_x > c(τ)`, i.e.
//!   on `τ ∈ ((1 − d_x) T_s/2, (1 + d_x) T_s/2)`: a pulse of width `d_x T_s`
//!   centred at mid-period; all legs are off at the carrier peak (zero vector 000)
//!   and on at the valley (111). The mean pole voltage over a period is
//!   `U_dc (d_x − 1/2)` [V].
//! - **SVPWM duty cycles, min–max zero-sequence injection** (production path):
//!   `v_x* = (inverse Clarke of u_αβ*)_x`, `v_0 = −(max v* + min v*)/2`,
//!   `d_x = 1/2 + (v_x* + v_0)/U_dc`. The **sector method** (dwell times
//!   `T_1 = √3 T_s |u|/U_dc · sin(π/3 − φ')`, `T_2 = √3 T_s |u|/U_dc · sin φ'`,
//!   zero-vector time split equally between 000 and 111) gives the same duties and
//!   is kept as the test reference (Holmes & Lipo 2003, space-vector chapter; van der Broeck,
//!   Skudelny & Stanke, IEEE Trans. Ind. Appl. 24(1), 1988).
//! - **Linear range**: the inscribed circle of the hexagon, `|u_αβ| ≤ U_dc/√3`
//!   (amplitude-invariant scaling, phase-peak volts); [`clamp_to_linear_range`]
//!   scales longer references onto it, keeping the angle.
//! - **Variable switching frequency**, eq. (17) of "Analysis of longitudinal-
//!   vertical coupling vibration of four hub motors driven electric vehicle under
//!   unsteady condition" (speed n in rpm):
//!   `f_s = 2000 Hz (n < 350), 2500 (350 ≤ n < 450), 4000 (450 ≤ n < 550),
//!   5000 (550 ≤ n < 664), 6250 Hz (n ≥ 664)`. The drive evaluates it with |n|
//!   (both directions of rotation) and changes f_s only at carrier period
//!   boundaries.
//!
//! # Left out
//! Overmodulation, discontinuous PWM variants, minimum-pulse suppression,
//! hysteresis on the frequency thresholds (the paper states none).

use serde::Deserialize;

use crate::machines::pmsm_machine::PmsmError;
use crate::machines::transforms::{ClarkeScaling, inverse_clarke};

const SQRT3: f64 = 1.732_050_807_568_877_2;

/// Radius of the SVPWM linear range, `U_dc/√3` [V] (phase peak, amplitude-invariant).
pub fn linear_range_limit(u_dc: f64) -> f64 {
    u_dc / SQRT3
}

/// Scales `u_ab` onto the linear-range circle if it is longer; returns the
/// (possibly scaled) vector and whether it was limited.
pub fn clamp_to_linear_range(u_ab: [f64; 2], u_dc: f64) -> ([f64; 2], bool) {
    let lim = linear_range_limit(u_dc);
    let mag = u_ab[0].hypot(u_ab[1]);
    if mag > lim {
        let k = lim / mag;
        ([u_ab[0] * k, u_ab[1] * k], true)
    } else {
        (u_ab, false)
    }
}

/// SVPWM duty cycles (upper-switch on-fraction per leg, in [0, 1]) by min–max
/// zero-sequence injection. References outside the linear range are clipped
/// per leg.
pub fn duties_min_max(u_ab: [f64; 2], u_dc: f64) -> [f64; 3] {
    let v = inverse_clarke(u_ab, ClarkeScaling::AmplitudeInvariant);
    let vmax = v[0].max(v[1]).max(v[2]);
    let vmin = v[0].min(v[1]).min(v[2]);
    let v0 = -0.5 * (vmax + vmin);
    let mut d = [0.0; 3];
    for k in 0..3 {
        d[k] = (0.5 + (v[k] + v0) / u_dc).clamp(0.0, 1.0);
    }
    d
}

/// SVPWM duty cycles by the sector (dwell-time) method; the reference for
/// [`duties_min_max`]. Valid in the linear range.
pub fn duties_sector(u_ab: [f64; 2], u_dc: f64) -> [f64; 3] {
    // Switching states of the active vectors V1..V6 at angles kπ/3.
    const STATES: [[f64; 3]; 6] = [
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 1.0, 1.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
    ];
    let mag = u_ab[0].hypot(u_ab[1]);
    let sixty = std::f64::consts::FRAC_PI_3;
    let phi = u_ab[1].atan2(u_ab[0]).rem_euclid(std::f64::consts::TAU);
    let k = ((phi / sixty).floor() as usize).min(5);
    let phi_rel = phi - k as f64 * sixty;
    let m = SQRT3 * mag / u_dc;
    let t1 = m * (sixty - phi_rel).sin();
    let t2 = m * phi_rel.sin();
    let t0 = 1.0 - t1 - t2;
    let (s1, s2) = (STATES[k], STATES[(k + 1) % 6]);
    let mut d = [0.0; 3];
    for x in 0..3 {
        d[x] = (t1 * s1[x] + t2 * s2[x] + 0.5 * t0).clamp(0.0, 1.0);
    }
    d
}

/// Normalised symmetric triangular carrier `c = |1 − 2τ/T|` ∈ [0, 1] at time
/// `tau` ∈ [0, period) into the period.
pub fn carrier(tau: f64, period: f64) -> f64 {
    (1.0 - 2.0 * tau / period).abs()
}

/// On-interval `(τ_on, τ_off)` of the command for duty `d` within a period,
/// relative to the period start: `((1 − d) T/2, (1 + d) T/2)`.
pub fn on_interval(duty: f64, period: f64) -> (f64, f64) {
    (0.5 * (1.0 - duty) * period, 0.5 * (1.0 + duty) * period)
}

/// One step of the switching-frequency schedule.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FrequencyStep {
    /// Speed [rpm] from which (inclusive) this frequency applies.
    pub from_rpm: f64,
    /// Switching (carrier) frequency [Hz].
    pub f_s_hz: f64,
}

/// Piecewise-constant switching frequency versus |speed|.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SwitchingFrequencySchedule {
    /// Frequency [Hz] below the first step.
    pub base_hz: f64,
    /// Steps in strictly increasing `from_rpm`.
    pub steps: Vec<FrequencyStep>,
}

impl SwitchingFrequencySchedule {
    /// Eq. (17) of the four-hub-motor EV paper.
    pub fn eq17() -> Self {
        let s = |from_rpm, f_s_hz| FrequencyStep { from_rpm, f_s_hz };
        Self {
            base_hz: 2000.0,
            steps: vec![
                s(350.0, 2500.0),
                s(450.0, 4000.0),
                s(550.0, 5000.0),
                s(664.0, 6250.0),
            ],
        }
    }

    /// Checks positivity and ordering.
    pub fn validate(&self) -> Result<(), PmsmError> {
        let ok_f = |f: f64| f.is_finite() && f > 0.0 && f <= 1.0e6;
        if !ok_f(self.base_hz) {
            return Err(PmsmError::invalid(
                "switching_schedule.base_hz",
                self.base_hz,
                "switching frequency must be finite, > 0 and <= 1 MHz",
            ));
        }
        let mut last = f64::NEG_INFINITY;
        for s in &self.steps {
            if !ok_f(s.f_s_hz) {
                return Err(PmsmError::invalid(
                    "switching_schedule.steps.f_s_hz",
                    s.f_s_hz,
                    "switching frequency must be finite, > 0 and <= 1 MHz",
                ));
            }
            PmsmError::check(
                s.from_rpm.is_finite() && s.from_rpm >= 0.0 && s.from_rpm > last,
                "switching_schedule.steps.from_rpm",
                s.from_rpm,
                "step speeds must be finite, >= 0 and strictly increasing",
            )?;
            last = s.from_rpm;
        }
        Ok(())
    }

    /// Switching frequency [Hz] at speed `speed_rpm` (its absolute value is used).
    pub fn frequency_hz(&self, speed_rpm: f64) -> f64 {
        let n = speed_rpm.abs();
        let mut f = self.base_hz;
        for s in &self.steps {
            if n >= s.from_rpm {
                f = s.f_s_hz;
            } else {
                break;
            }
        }
        f
    }

    /// Highest frequency in the schedule [Hz].
    pub fn max_frequency_hz(&self) -> f64 {
        self.steps
            .iter()
            .map(|s| s.f_s_hz)
            .fold(self.base_hz, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machines::transforms::clarke;

    #[test]
    fn min_max_equals_sector_method() {
        let u_dc = 600.0;
        let lim = linear_range_limit(u_dc);
        for k in 0..360 {
            for &r in &[0.0, 0.1, 0.5, 0.9, 1.0] {
                let ang = (k as f64 + 0.37).to_radians();
                let u = [r * lim * ang.cos(), r * lim * ang.sin()];
                let a = duties_min_max(u, u_dc);
                let b = duties_sector(u, u_dc);
                for x in 0..3 {
                    assert!((a[x] - b[x]).abs() < 1e-12, "k={k} r={r}: {a:?} vs {b:?}");
                    assert!((0.0..=1.0).contains(&a[x]));
                }
                // Mean pole voltages reproduce the reference vector.
                let poles = [
                    u_dc * (a[0] - 0.5),
                    u_dc * (a[1] - 0.5),
                    u_dc * (a[2] - 0.5),
                ];
                let back = clarke(poles, ClarkeScaling::AmplitudeInvariant);
                assert!((back[0] - u[0]).abs() < 1e-9 && (back[1] - u[1]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn linear_range_edge_touches_rails() {
        // On the circle the duty span is exactly 1 at the sector middles.
        let u_dc = 540.0;
        let lim = linear_range_limit(u_dc);
        let ang = std::f64::consts::FRAC_PI_6;
        let d = duties_min_max([lim * ang.cos(), lim * ang.sin()], u_dc);
        let span =
            d.iter().cloned().fold(f64::MIN, f64::max) - d.iter().cloned().fold(f64::MAX, f64::min);
        assert!((span - 1.0).abs() < 1e-12);
        let (c, lim_hit) = clamp_to_linear_range([1000.0, 0.0], u_dc);
        assert!(lim_hit && (c[0] - lim).abs() < 1e-12);
        let (c2, lim2) = clamp_to_linear_range([100.0, 50.0], u_dc);
        assert!(!lim2 && c2 == [100.0, 50.0]);
    }

    #[test]
    fn carrier_comparison_matches_on_interval() {
        let t = 2.0e-4;
        for &d in &[0.0, 0.2, 0.5, 0.93, 1.0] {
            let (on, off) = on_interval(d, t);
            assert!(((off - on) - d * t).abs() < 1e-18);
            assert!((0.5 * (on + off) - 0.5 * t).abs() < 1e-18);
            for k in 0..1000 {
                let tau = (k as f64 + 0.5) / 1000.0 * t;
                let cmd = d > carrier(tau, t);
                assert_eq!(cmd, tau > on && tau < off, "d={d} tau={tau}");
            }
        }
        assert_eq!(carrier(0.0, t), 1.0);
        assert_eq!(carrier(0.5 * t, t), 0.0);
    }

    #[test]
    fn eq17_schedule() {
        let s = SwitchingFrequencySchedule::eq17();
        s.validate().unwrap();
        let cases = [
            (0.0, 2000.0),
            (349.9, 2000.0),
            (350.0, 2500.0),
            (449.9, 2500.0),
            (450.0, 4000.0),
            (549.9, 4000.0),
            (550.0, 5000.0),
            (663.9, 5000.0),
            (664.0, 6250.0),
            (750.0, 6250.0),
            (-600.0, 5000.0),
        ];
        for (n, f) in cases {
            assert_eq!(s.frequency_hz(n), f, "n = {n}");
        }
        assert_eq!(s.max_frequency_hz(), 6250.0);
        let mut bad = s.clone();
        bad.steps[2].from_rpm = 100.0;
        assert!(bad.validate().is_err());
    }
}

//! Two-level three-phase voltage-source inverter with dead time and optional
//! device on-state drops.
//!
//! # Laws
//! Each leg x ∈ {a, b, c} has an upper and a lower switch (IGBT with
//! antiparallel diode). Pole voltages `v_x` [V] are measured from the DC-link
//! midpoint, so an ideal leg gives `v_x = ±U_dc/2`. The phase current `i_x` [A]
//! is positive out of the leg into the machine.
//!
//! - **Gate logic with dead time** (turn-on delay): a rising edge of the
//!   modulator command turns the lower switch off at once and the upper switch on
//!   `t_d` later; a falling edge does the reverse. Hence with the command `c(t)`:
//!   upper on ⇔ `c(t) ∧ c(t − t_d)`, lower on ⇔ `¬c(t) ∧ ¬c(t − t_d)`, otherwise
//!   both off ("dead").
//! - **Pole voltage during dead time** is set by the diode that carries the
//!   current (the textbook rule, e.g. Holmes & Lipo, *Pulse Width Modulation for
//!   Power Converters*, 2003, dead-time section): `v_x = −U_dc/2` for `i_x > 0` (lower diode),
//!   `+U_dc/2` for `i_x < 0` (upper diode). For `i_x = 0` both diodes block and the
//!   leg floats: its voltage is whatever the machine imposes, within the rails.
//! - **Device drops** (optional, off by default): constant on-state voltages of
//!   the switch `V_sw` [V] and the diode `V_f` [V]. Every leg state is then a
//!   current-sign-dependent pair `(v⁺, v⁻)`, the pole voltage for `i > 0` and for
//!   `i < 0`, with `v⁺ ≤ v⁻` (a drop always opposes the current):
//!
//!   | state | v⁺ (i > 0)          | v⁻ (i < 0)          |
//!   |-------|---------------------|---------------------|
//!   | upper | `U/2 − V_sw`        | `U/2 + V_f`         |
//!   | lower | `−U/2 − V_f`        | `−U/2 + V_sw`       |
//!   | dead  | `−U/2 − V_f`        | `U/2 + V_f`         |
//!
//!   At `i = 0` any voltage in `[v⁺, v⁻]` is possible (the current stays at zero
//!   while the machine demands a voltage in that window).
//! - **Star-connected machine with isolated neutral**: the neutral sits at the
//!   mean pole voltage, so `u_x = v_x − (v_a + v_b + v_c)/3`; the amplitude-
//!   invariant Clarke transform of the pole voltages equals that of the phase
//!   voltages (zero sequence drops out).
//!
//! # Left out
//! DC-link ripple (U_dc is stiff), switching transients (finite rise times,
//! tail currents, reverse recovery), current-dependent (resistive) device drops,
//! temperature effects, parasitic capacitances and common-mode currents.

use serde::Deserialize;

use crate::machines::pmsm_machine::PmsmError;
use crate::machines::transforms::{ClarkeScaling, clarke};

/// Constant on-state voltage drops of the inverter devices.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DeviceDrops {
    /// On-state voltage of a conducting switch (IGBT V_CE(sat)) [V], ≥ 0.
    pub v_switch: f64,
    /// Forward voltage of a conducting diode [V], ≥ 0.
    pub v_diode: f64,
}

/// Inverter parameters.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InverterParams {
    /// DC-link voltage U_dc [V], > 0 (stiff, no ripple).
    pub u_dc: f64,
    /// Dead time t_d [s] inserted at every command edge, ≥ 0.
    pub dead_time: f64,
    /// Optional constant device drops. Default: `None` (ideal devices).
    #[serde(default)]
    pub device_drops: Option<DeviceDrops>,
}

impl InverterParams {
    /// Checks ranges; `t_d` against the switching period is checked by the drive.
    pub fn validate(&self) -> Result<(), PmsmError> {
        PmsmError::check(
            self.u_dc.is_finite() && self.u_dc > 0.0,
            "inverter.u_dc",
            self.u_dc,
            "DC-link voltage must be finite and > 0 V",
        )?;
        PmsmError::check(
            self.dead_time.is_finite() && self.dead_time >= 0.0,
            "inverter.dead_time",
            self.dead_time,
            "dead time must be finite and >= 0 s (typ. 1e-6 .. 3e-6)",
        )?;
        if let Some(d) = self.device_drops {
            for (name, v) in [
                ("inverter.device_drops.v_switch", d.v_switch),
                ("inverter.device_drops.v_diode", d.v_diode),
            ] {
                PmsmError::check(
                    v.is_finite() && v >= 0.0 && v < 0.1 * self.u_dc,
                    name,
                    v,
                    "device drop must be finite, >= 0 V and below 10 % of u_dc",
                )?;
            }
        }
        Ok(())
    }
}

/// Which switch of a leg is gated on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GateState {
    /// Upper switch on.
    Upper,
    /// Lower switch on.
    Lower,
    /// Both off (dead time): the diodes decide.
    Dead,
}

/// Gate state from the modulator command now and `t_d` earlier (turn-on delay).
pub fn gate_state(command_now: bool, command_delayed: bool) -> GateState {
    match (command_now, command_delayed) {
        (true, true) => GateState::Upper,
        (false, false) => GateState::Lower,
        _ => GateState::Dead,
    }
}

/// Pole voltage of one leg as a function of the current sign: `v_pos` for
/// `i > 0`, `v_neg` for `i < 0`; `v_pos ≤ v_neg`. Equal values mean the voltage
/// does not depend on the current.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoleCharacteristic {
    pub v_pos: f64,
    pub v_neg: f64,
}

impl PoleCharacteristic {
    /// True when the pole voltage depends on the current sign.
    pub fn is_sign_dependent(&self) -> bool {
        self.v_pos != self.v_neg
    }

    /// Pole voltage for current direction `sign` (> 0, < 0; 0 gives the midpoint).
    pub fn voltage(&self, sign: f64) -> f64 {
        if sign > 0.0 {
            self.v_pos
        } else if sign < 0.0 {
            self.v_neg
        } else {
            0.5 * (self.v_pos + self.v_neg)
        }
    }
}

/// Validated inverter.
#[derive(Clone, Copy, Debug)]
pub struct Inverter {
    params: InverterParams,
}

impl Inverter {
    pub fn new(params: &InverterParams) -> Result<Self, PmsmError> {
        params.validate()?;
        Ok(Self { params: *params })
    }

    pub fn params(&self) -> &InverterParams {
        &self.params
    }

    pub fn u_dc(&self) -> f64 {
        self.params.u_dc
    }

    pub fn dead_time(&self) -> f64 {
        self.params.dead_time
    }

    /// Pole characteristic of a leg in gate state `g`.
    pub fn characteristic(&self, g: GateState) -> PoleCharacteristic {
        let h = 0.5 * self.params.u_dc;
        let (vs, vd) = match self.params.device_drops {
            Some(d) => (d.v_switch, d.v_diode),
            None => (0.0, 0.0),
        };
        match g {
            GateState::Upper => PoleCharacteristic {
                v_pos: h - vs,
                v_neg: h + vd,
            },
            GateState::Lower => PoleCharacteristic {
                v_pos: -h - vd,
                v_neg: -h + vs,
            },
            GateState::Dead => PoleCharacteristic {
                v_pos: -h - vd,
                v_neg: h + vd,
            },
        }
    }

    /// Pole voltage [V] for gate state `g` and phase current `i` [A] (`i = 0`
    /// returns the midpoint of the window; the switching engine resolves the
    /// zero-current case exactly).
    pub fn pole_voltage(&self, g: GateState, i: f64) -> f64 {
        self.characteristic(g).voltage(i)
    }
}

/// Phase-to-neutral voltages of a star-connected machine with isolated neutral.
pub fn phase_voltages(poles: [f64; 3]) -> [f64; 3] {
    let m = (poles[0] + poles[1] + poles[2]) / 3.0;
    [poles[0] - m, poles[1] - m, poles[2] - m]
}

/// Amplitude-invariant αβ phase-voltage vector from pole voltages.
pub fn phase_voltage_ab(poles: [f64; 3]) -> [f64; 2] {
    clarke(poles, ClarkeScaling::AmplitudeInvariant)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inv(drops: Option<DeviceDrops>) -> Inverter {
        Inverter::new(&InverterParams {
            u_dc: 600.0,
            dead_time: 2e-6,
            device_drops: drops,
        })
        .unwrap()
    }

    #[test]
    fn gate_logic_truth_table() {
        assert_eq!(gate_state(true, true), GateState::Upper);
        assert_eq!(gate_state(false, false), GateState::Lower);
        assert_eq!(gate_state(true, false), GateState::Dead);
        assert_eq!(gate_state(false, true), GateState::Dead);
    }

    #[test]
    fn dead_time_rule_and_drops() {
        let i = inv(None);
        assert_eq!(i.pole_voltage(GateState::Dead, 5.0), -300.0);
        assert_eq!(i.pole_voltage(GateState::Dead, -5.0), 300.0);
        assert_eq!(i.pole_voltage(GateState::Upper, -5.0), 300.0);
        assert_eq!(i.pole_voltage(GateState::Lower, 5.0), -300.0);
        assert!(!i.characteristic(GateState::Upper).is_sign_dependent());
        assert!(i.characteristic(GateState::Dead).is_sign_dependent());
        let d = inv(Some(DeviceDrops {
            v_switch: 1.5,
            v_diode: 1.0,
        }));
        // Upper switch conducting positive current: U/2 - V_sw; upper diode: U/2 + V_f.
        assert_eq!(d.pole_voltage(GateState::Upper, 1.0), 298.5);
        assert_eq!(d.pole_voltage(GateState::Upper, -1.0), 301.0);
        assert_eq!(d.pole_voltage(GateState::Lower, 1.0), -301.0);
        assert_eq!(d.pole_voltage(GateState::Lower, -1.0), -298.5);
        for g in [GateState::Upper, GateState::Lower, GateState::Dead] {
            let c = d.characteristic(g);
            assert!(c.v_pos <= c.v_neg);
        }
    }

    #[test]
    fn isolated_neutral_phase_voltages() {
        // Vector 100: (+U/2, -U/2, -U/2) -> phase a = 2U/3, b = c = -U/3.
        let u = phase_voltages([300.0, -300.0, -300.0]);
        assert!((u[0] - 400.0).abs() < 1e-12 && (u[1] + 200.0).abs() < 1e-12);
        // Amplitude-invariant length of an active vector is 2 U_dc / 3.
        let ab = phase_voltage_ab([300.0, -300.0, -300.0]);
        assert!((ab[0] - 400.0).abs() < 1e-12 && ab[1].abs() < 1e-12);
        // Common mode drops out.
        let ab2 = phase_voltage_ab([310.0, -290.0, -290.0]);
        assert!((ab2[0] - ab[0]).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_parameters() {
        for p in [
            InverterParams {
                u_dc: 0.0,
                dead_time: 1e-6,
                device_drops: None,
            },
            InverterParams {
                u_dc: 600.0,
                dead_time: -1e-6,
                device_drops: None,
            },
            InverterParams {
                u_dc: 600.0,
                dead_time: 1e-6,
                device_drops: Some(DeviceDrops {
                    v_switch: 100.0,
                    v_diode: 1.0,
                }),
            },
        ] {
            assert!(Inverter::new(&p).is_err());
        }
    }
}

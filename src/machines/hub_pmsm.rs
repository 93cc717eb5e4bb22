//! The inverter-fed PMSM behind a `hub_motor` element, and the shared
//! `[drive]` table of a description.
//!
//! # Drive ([`PmsmHub`])
//! [`crate::machines::pmsm::PmsmDrive`] (FOC with i_d = 0, PI by technical
//! optimum, carrier-peak sampling with one-period delay, SVPWM with the
//! variable switching frequency of the four-hub EV paper's eq. 17, dead time,
//! exact event-driven switching) behind [`HubDrive`]. Once per mechanical
//! step `[t, t + dt]` the element calls `advance(dt, θ_m(t), ω_m(t), T*)`:
//! the drive is driven by the simulated rotor angle and speed relative to the
//! stator (ω_m held over the step) and by the torque demand of the vehicle's
//! speed controller. It returns
//! - the torque the element applies: the step mean of the dq torque
//!   `T_e = 1.5 p (ψ_f i_q + (L_d − L_q) i_d i_q)` [N m], so the mechanical
//!   impulse `T dt` equals the drive's (energy-consistent with its voltage
//!   equations);
//! - the phase currents for the air-gap model ([`HubDrive::phase_currents`]):
//!   their step mean `(1/dt) ∫ i_abc dt` [A]. A boxcar mean over the step:
//!   it passes a line at f with gain `sinc(π f dt)` (0.90 at 10 kHz for
//!   dt = 25 µs) and keeps the PWM ripple above 1/(2 dt) from folding into the
//!   record at full size.
//!
//! Output channels (after the `hub_motor` ones): `i_a`, `i_b`, `i_c` (step
//! means [A]), `i_d`, `i_q` (end of step [A]), `i_q_ref` [A], `f_s` (switching
//! frequency of the running carrier period [Hz], 0 with ideal currents),
//! `f_c` (electrical frequency `p ω_m/2π` = p n/60 [Hz]), `torque_end` [N m].
//!
//! # Drive data ([`PmsmHubSpec`])
//! Either `preset = "six_by_six_iwm"` —
//! [`PmsmDriveConfig::six_by_six_iwm`]: the 36-slot/32-pole IWM of Table 1 of
//! the six-by-six IWM vehicle paper, ψ_f = 0.22978 Wb from 57.7 A read as RMS
//! at 450 N m, 600 V DC link, 2 µs dead time, 130 A RMS current limit,
//! technical-optimum PI gains with delay compensation, eq. 17 schedule; every
//! value and its reason is in [`crate::machines::pmsm`] — or a full `config`
//! table (the fields of [`PmsmDriveConfig`]). The ablations
//! `ideal_currents`, `no_dead_time` and `fixed_switching_frequency_hz` switch
//! on what they name on top of the preset or config.
//!
//! # Shared drive table ([`SharedDriveDesc`], `[drive]`)
//! The drive of every `hub_motor` element that gives no `drive` of its own:
//! `type` selects `"pmsm"` (the `pmsm` sub-table) or `"ideal_lag"` (the
//! `ideal_lag` sub-table); `umf` switches the unbalanced magnetic force of the
//! air-gap model on (`true`, the `airgap` sub-table, PMSM only) or off
//! (`false`: road excitation only, the paper's comparison case). Both drive
//! sub-tables may be present, so `--set drive.type=ideal_lag` switches a
//! description over without editing it.
//!
//! Left out: everything [`crate::machines::pmsm`] leaves out (saturation,
//! cogging, non-sinusoidal back-EMF, losses other than R, temperature).

use serde::Deserialize;

use crate::machines::hub_drive::{HubDrive, HubDriveError};
use crate::machines::pmsm::{DriveStep, PmsmDrive, PmsmDriveConfig};

/// Drive data of a `type = "pmsm"` hub drive (see the module doc).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PmsmHubSpec {
    /// Named drive data: `"six_by_six_iwm"`. Give this or `config`.
    #[serde(default)]
    pub preset: Option<String>,
    /// Full drive data (motor, inverter, control, switching schedule). Give
    /// this or `preset`.
    #[serde(default)]
    pub config: Option<PmsmDriveConfig>,
    /// Ablation: the machine follows the current reference exactly (ideal
    /// sinusoidal currents: no PWM, no dead time). Default `false`.
    #[serde(default)]
    pub ideal_currents: bool,
    /// Ablation: dead time forced to zero. Default `false`.
    #[serde(default)]
    pub no_dead_time: bool,
    /// Ablation: constant switching frequency [Hz] instead of the schedule.
    /// Default: none (the preset's or config's schedule).
    #[serde(default)]
    pub fixed_switching_frequency_hz: Option<f64>,
}

/// Names of the drive presets.
pub const PMSM_PRESETS: [&str; 1] = ["six_by_six_iwm"];

impl PmsmHubSpec {
    /// The drive configuration: preset or config, with the ablations applied.
    pub fn resolve(&self) -> Result<PmsmDriveConfig, HubDriveError> {
        let mut cfg = match (&self.preset, &self.config) {
            (Some(p), None) => match p.as_str() {
                "six_by_six_iwm" => PmsmDriveConfig::six_by_six_iwm(),
                other => {
                    return Err(HubDriveError::Invalid(format!(
                        "preset = '{other}' is unknown (known: {})",
                        PMSM_PRESETS.join(", ")
                    )));
                }
            },
            (None, Some(c)) => c.clone(),
            (Some(_), Some(_)) => {
                return Err(HubDriveError::Invalid(
                    "give either `preset` or `config`, not both".into(),
                ));
            }
            (None, None) => {
                return Err(HubDriveError::Invalid(format!(
                    "no drive data: give `preset` ({}) or a full `config` table",
                    PMSM_PRESETS.join(", ")
                )));
            }
        };
        cfg.ideal_currents |= self.ideal_currents;
        cfg.no_dead_time |= self.no_dead_time;
        if let Some(f) = self.fixed_switching_frequency_hz {
            match cfg.fixed_switching_frequency_hz {
                Some(g) if g != f => {
                    return Err(HubDriveError::Invalid(format!(
                        "fixed_switching_frequency_hz = {f} contradicts the config's {g}"
                    )));
                }
                _ => cfg.fixed_switching_frequency_hz = Some(f),
            }
        }
        cfg.validate()
            .map_err(|e| HubDriveError::Invalid(e.to_string()))?;
        Ok(cfg)
    }
}

/// The inverter-fed PMSM as a hub drive (see the module doc).
#[derive(Clone)]
pub struct PmsmHub {
    drive: PmsmDrive,
    last: Option<DriveStep>,
    /// Relative speed of the last step [rad/s].
    omega_m: f64,
    pole_pairs: f64,
}

impl PmsmHub {
    pub fn new(spec: &PmsmHubSpec) -> Result<Self, HubDriveError> {
        Self::from_config(&spec.resolve()?)
    }

    pub fn from_config(cfg: &PmsmDriveConfig) -> Result<Self, HubDriveError> {
        let drive = PmsmDrive::new(cfg).map_err(|e| HubDriveError::Invalid(e.to_string()))?;
        Ok(Self {
            pole_pairs: cfg.motor.pole_pairs as f64,
            drive,
            last: None,
            omega_m: 0.0,
        })
    }

    /// Result of the last step (None before the first).
    pub fn last_step(&self) -> Option<&DriveStep> {
        self.last.as_ref()
    }

    /// The drive itself.
    pub fn drive(&self) -> &PmsmDrive {
        &self.drive
    }
}

impl HubDrive for PmsmHub {
    fn type_name(&self) -> &'static str {
        "pmsm"
    }
    fn advance(&mut self, dt: f64, theta_m_start: f64, omega_m: f64, torque_demand: f64) {
        let s = self
            .drive
            .advance(dt, theta_m_start, omega_m, torque_demand);
        self.last = Some(s);
        if omega_m.is_finite() {
            self.omega_m = omega_m;
        }
    }
    fn torque(&self, _torque_demand: f64) -> f64 {
        self.last.map(|s| s.torque_mean).unwrap_or(0.0)
    }
    fn outputs(&self) -> Vec<String> {
        crate::force::output_names("i_a i_b i_c i_d i_q i_q_ref f_s f_c torque_end")
    }
    fn eval_outputs(&self, out: &mut Vec<f64>) {
        let f_c = self.pole_pairs * self.omega_m / std::f64::consts::TAU;
        match &self.last {
            Some(s) => out.extend([
                s.i_abc_mean[0],
                s.i_abc_mean[1],
                s.i_abc_mean[2],
                s.i_d,
                s.i_q,
                s.i_q_ref,
                s.f_s,
                f_c,
                s.torque_end,
            ]),
            None => out.extend([0.0; 9]),
        }
    }
    fn phase_currents(&self) -> Option<[f64; 3]> {
        Some(self.last.map(|s| s.i_abc_mean).unwrap_or([0.0; 3]))
    }
}

/// Which drive the shared `[drive]` table selects.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SharedDriveType {
    Pmsm,
    IdealLag,
}

/// Parameters of the ideal torque source with lag in the shared table.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct IdealLagSpec {
    /// Time constant τ [s] (≥ 0; 0 = no lag).
    pub tau_s: f64,
    /// Torque limit |T| ≤ T_max [N m] (default: none).
    #[serde(default)]
    pub max_torque_nm: Option<f64>,
}

/// `[drive]`: the drive shared by every `hub_motor` without a `drive` of its
/// own (see the module doc).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SharedDriveDesc {
    /// `"pmsm"` or `"ideal_lag"`: which sub-table drives the motors.
    #[serde(rename = "type")]
    pub kind: SharedDriveType,
    /// Unbalanced magnetic force from the air-gap model (`airgap` table);
    /// needs `type = "pmsm"`.
    pub umf: bool,
    /// PMSM drive data (required for `type = "pmsm"`).
    #[serde(default)]
    pub pmsm: Option<PmsmHubSpec>,
    /// Ideal-lag data (required for `type = "ideal_lag"`).
    #[serde(default)]
    pub ideal_lag: Option<IdealLagSpec>,
    /// Air-gap machine and coupling (required for `umf = true`).
    #[serde(default)]
    pub airgap: Option<crate::machines::hub_umf::UmfSpec>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machines::hub::HubDriveSpec;
    use std::f64::consts::TAU;

    #[test]
    fn preset_and_ablations_resolve() {
        let spec: PmsmHubSpec = toml::from_str("preset = \"six_by_six_iwm\"\n").unwrap();
        assert_eq!(spec.resolve().unwrap(), PmsmDriveConfig::six_by_six_iwm());
        let spec: PmsmHubSpec = toml::from_str(
            "preset = \"six_by_six_iwm\"\nno_dead_time = true\nfixed_switching_frequency_hz = 4000.0\n",
        )
        .unwrap();
        let c = spec.resolve().unwrap();
        assert!(c.no_dead_time && !c.ideal_currents);
        assert_eq!(c.fixed_switching_frequency_hz, Some(4000.0));
        let e = toml::from_str::<PmsmHubSpec>("preset = \"nope\"\n")
            .unwrap()
            .resolve()
            .unwrap_err()
            .to_string();
        assert!(e.contains("six_by_six_iwm"), "{e}");
        assert!(
            toml::from_str::<PmsmHubSpec>("")
                .unwrap()
                .resolve()
                .is_err()
        );
        assert!(toml::from_str::<PmsmHubSpec>("preset = \"six_by_six_iwm\"\ntypo = 1\n").is_err());
        // Inside the tagged drive spec.
        let d: HubDriveSpec =
            toml::from_str("type = \"pmsm\"\npreset = \"six_by_six_iwm\"\nideal_currents = true\n")
                .unwrap();
        let HubDriveSpec::Pmsm(p) = &d else {
            panic!("{d:?}")
        };
        assert!(p.ideal_currents);
        assert!(
            toml::from_str::<HubDriveSpec>("type = \"pmsm\"\npreset = \"x\"\nbad = 1\n").is_err()
        );
    }

    #[test]
    fn hub_drive_hands_out_step_mean_currents_and_torque() {
        let mut d = PmsmHub::from_config(&PmsmDriveConfig::six_by_six_iwm()).unwrap();
        assert_eq!(d.phase_currents(), Some([0.0; 3]));
        assert_eq!(d.torque(100.0), 0.0);
        let w = 300.0 * TAU / 60.0;
        let dt = 25e-6;
        let mut th = 0.0;
        let mut t_sum = 0.0;
        let n = 4000;
        for k in 0..n {
            d.advance(dt, th, w, 300.0);
            th += w * dt;
            if k >= n / 2 {
                t_sum += d.torque(300.0);
            }
        }
        // Mean torque follows the demand; the currents are the drive's step means.
        let t_mean = t_sum / (n / 2) as f64;
        assert!((t_mean / 300.0 - 1.0).abs() < 0.01, "{t_mean}");
        let s = *d.last_step().unwrap();
        assert_eq!(d.phase_currents(), Some(s.i_abc_mean));
        let mut out = Vec::new();
        d.eval_outputs(&mut out);
        assert_eq!(out.len(), d.outputs().len());
        // f_c = p n/60 = 16·300/60 = 80 Hz; f_s from eq. 17 below 350 rpm.
        assert!((out[7] - 80.0).abs() < 1e-9);
        assert_eq!(out[6], 2000.0);
    }

    #[test]
    fn shared_table_selects_the_drive_and_checks_umf() {
        let text = r#"
            type = "ideal_lag"
            umf = false
            ideal_lag = { tau_s = 0.001 }
            pmsm = { preset = "six_by_six_iwm" }
        "#;
        let d: SharedDriveDesc = toml::from_str(text).unwrap();
        let (spec, umf) = d.resolve().unwrap();
        assert!(matches!(spec, HubDriveSpec::IdealLag { tau_s, .. } if tau_s == 0.001));
        assert!(umf.is_none());
        let d: SharedDriveDesc =
            toml::from_str(&text.replace("umf = false", "umf = true")).unwrap();
        let e = d.resolve().unwrap_err().to_string();
        assert!(e.contains("drive.umf = false"), "{e}");
        let d: SharedDriveDesc =
            toml::from_str(&text.replace("\"ideal_lag\"", "\"pmsm\"")).unwrap();
        assert!(matches!(d.resolve().unwrap().0, HubDriveSpec::Pmsm(_)));
        let d: SharedDriveDesc = toml::from_str(
            &text
                .replace("\"ideal_lag\"", "\"pmsm\"")
                .replace("umf = false", "umf = true"),
        )
        .unwrap();
        assert!(d.resolve().unwrap_err().to_string().contains("airgap"));
    }
}

//! Hub-motor drive interface: what a `hub_motor` force element needs from the
//! electric drive behind it, and the ideal torque source with a first-order lag.
//!
//! # Interface ([`HubDrive`])
//! Once per mechanical step of the vehicle the element calls
//! [`HubDrive::advance`] with the step `dt` [s], the rotor's mechanical angle
//! relative to the stator at the step start `θ_m` [rad], the relative speed
//! `ω_m` [rad/s] (held over the step) and the torque demand `T*` [N m] of the
//! step. The drive advances its internal states (currents, PWM, lag) over
//! `[t, t + dt]`. [`HubDrive::torque`] then gives the air-gap torque the
//! element applies over that step, as a pure function of the drive state and
//! the present demand: a drive with internal dynamics returns its step-mean
//! torque (so the mechanical impulse `T dt` is the drive's), an ideal source
//! without dynamics returns the demand itself (so linearization sees a
//! torque-demand input). This is the call pattern of
//! [`crate::machines::pmsm::PmsmDrive::advance`]`(dt, θ_m, ω_m, T*) -> DriveStep`,
//! whose `torque_mean` is the torque to apply.
//!
//! The inverter-fed PMSM behind the same interface is
//! [`crate::machines::hub_pmsm::PmsmHub`] (`type = "pmsm"`); it also hands out
//! its phase currents ([`HubDrive::phase_currents`]) for the air-gap model.
//!
//! # Ideal torque source with first-order lag ([`IdealLag`])
//! `τ dT/dt = sat(T*) − T` [N m], `sat` the optional symmetric limit
//! `|T| ≤ T_max`. With `T*` held over the step the exact solution is
//! `T(t+dt) = T* + (T(t) − T*) e^{−dt/τ}` and its step mean
//! `T̄ = T* + (T(t) − T*) (τ/dt)(1 − e^{−dt/τ})`; the element applies `T̄`.
//! `τ = 0` is the ideal source `T = sat(T*)` without state.
//! The lag stands for the closed current loop of a field-oriented drive
//! (a few milliseconds). Left out: the speed dependence of the torque limit
//! (field weakening), losses, torque ripple (the PMSM drive has them).

use serde::Deserialize;

pub use crate::machines::hub_drive::{HubDrive, HubDriveError};

/// Drive behind a `hub_motor` element (`drive = { type = "…", … }`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum HubDriveSpec {
    /// Ideal torque source with a first-order lag.
    IdealLag {
        /// Time constant τ [s] (≥ 0; 0 = no lag).
        tau_s: f64,
        /// Torque limit |T| ≤ T_max [N m] (default: none).
        #[serde(default)]
        max_torque_nm: Option<f64>,
    },
    /// Inverter-fed PMSM with FOC, SVPWM and dead time
    /// ([`crate::machines::hub_pmsm`]).
    Pmsm(Box<crate::machines::hub_pmsm::PmsmHubSpec>),
}

/// Builds the drive of a spec.
pub fn build(spec: &HubDriveSpec) -> Result<Box<dyn HubDrive>, HubDriveError> {
    match spec {
        HubDriveSpec::IdealLag {
            tau_s,
            max_torque_nm,
        } => Ok(Box::new(IdealLag::new(*tau_s, *max_torque_nm)?)),
        HubDriveSpec::Pmsm(p) => Ok(Box::new(crate::machines::hub_pmsm::PmsmHub::new(p)?)),
    }
}

/// Ideal torque source with a first-order lag (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct IdealLag {
    tau: f64,
    max: f64,
    /// Torque at the end of the last step [N m].
    t_end: f64,
    /// Mean torque over the last step [N m].
    t_mean: f64,
}

impl IdealLag {
    pub fn new(tau_s: f64, max_torque_nm: Option<f64>) -> Result<Self, HubDriveError> {
        if !(tau_s >= 0.0 && tau_s.is_finite()) {
            return Err(HubDriveError::Parameter {
                name: "tau_s",
                value: tau_s,
                hint: "must be a finite time constant ≥ 0 s (0: no lag)",
            });
        }
        let max = match max_torque_nm {
            None => f64::INFINITY,
            Some(m) if m > 0.0 && m.is_finite() => m,
            Some(m) => {
                return Err(HubDriveError::Parameter {
                    name: "max_torque_nm",
                    value: m,
                    hint: "must be a finite torque > 0 N m (or leave it out for no limit)",
                });
            }
        };
        Ok(Self {
            tau: tau_s,
            max,
            t_end: 0.0,
            t_mean: 0.0,
        })
    }

    fn sat(&self, t: f64) -> f64 {
        if t.is_nan() {
            0.0
        } else {
            t.clamp(-self.max, self.max)
        }
    }

    /// Torque at the end of the last step [N m].
    pub fn torque_end(&self) -> f64 {
        self.t_end
    }
}

impl HubDrive for IdealLag {
    fn type_name(&self) -> &'static str {
        "ideal_lag"
    }
    fn advance(&mut self, dt: f64, _theta_m_start: f64, _omega_m: f64, torque_demand: f64) {
        let target = self.sat(torque_demand);
        if self.tau == 0.0 {
            self.t_end = target;
            self.t_mean = target;
            return;
        }
        if !(dt > 0.0 && dt.is_finite()) {
            return;
        }
        let x = dt / self.tau;
        let decay = (-x).exp();
        // (1 − e^{−x})/x, continuous at 0.
        let mean_factor = if x < 1e-8 {
            1.0 - 0.5 * x
        } else {
            -(-x).exp_m1() / x
        };
        let d0 = self.t_end - target;
        self.t_mean = target + d0 * mean_factor;
        self.t_end = target + d0 * decay;
    }
    fn torque(&self, torque_demand: f64) -> f64 {
        if self.tau == 0.0 {
            self.sat(torque_demand)
        } else {
            self.t_mean
        }
    }
    fn outputs(&self) -> Vec<String> {
        vec!["torque_end".into()]
    }
    fn eval_outputs(&self, out: &mut Vec<f64>) {
        out.push(self.t_end);
    }
}

/// The shared `[drive]` resolved for one motor.
impl crate::machines::hub_pmsm::SharedDriveDesc {
    /// The drive spec and the UMF spec (None when `umf = false`) for a motor.
    pub fn resolve(
        &self,
    ) -> Result<(HubDriveSpec, Option<crate::machines::hub_umf::UmfSpec>), HubDriveError> {
        let drive = match self.kind {
            crate::machines::hub_pmsm::SharedDriveType::Pmsm => match &self.pmsm {
                Some(p) => HubDriveSpec::Pmsm(Box::new(p.clone())),
                None => {
                    return Err(HubDriveError::Invalid(
                        "[drive] type = \"pmsm\" needs a [drive.pmsm] table (e.g. preset = \"six_by_six_iwm\")"
                            .into(),
                    ));
                }
            },
            crate::machines::hub_pmsm::SharedDriveType::IdealLag => match &self.ideal_lag {
                Some(l) => HubDriveSpec::IdealLag {
                    tau_s: l.tau_s,
                    max_torque_nm: l.max_torque_nm,
                },
                None => {
                    return Err(HubDriveError::Invalid(
                        "[drive] type = \"ideal_lag\" needs a [drive.ideal_lag] table (tau_s)"
                            .into(),
                    ));
                }
            },
        };
        let umf = if self.umf {
            if self.kind != crate::machines::hub_pmsm::SharedDriveType::Pmsm {
                return Err(HubDriveError::Invalid(
                    "[drive] umf = true needs phase currents, which the ideal_lag drive has not: set drive.umf = false or drive.type = \"pmsm\"".into(),
                ));
            }
            match &self.airgap {
                Some(a) => Some(a.clone()),
                None => {
                    return Err(HubDriveError::Invalid(
                        "[drive] umf = true needs a [drive.airgap] table (machine, eccentricity, centre)"
                            .into(),
                    ));
                }
            }
        } else {
            None
        };
        Ok((drive, umf))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lag_step_response_and_mean_are_exact() {
        let mut d = IdealLag::new(0.01, None).unwrap();
        let dt = 1e-3;
        let mut impulse = 0.0;
        for k in 1..=50 {
            d.advance(dt, 0.0, 0.0, 100.0);
            impulse += d.torque(100.0) * dt;
            let t = k as f64 * dt;
            let exact = 100.0 * (1.0 - (-t / 0.01f64).exp());
            assert!((d.torque_end() - exact).abs() < 1e-9, "{k}");
            // ∫ T dt = 100 (t − τ (1 − e^{−t/τ})).
            let exact_imp = 100.0 * (t - 0.01 * (1.0 - (-t / 0.01f64).exp()));
            assert!(
                (impulse - exact_imp).abs() < 1e-9,
                "{k}: {impulse} vs {exact_imp}"
            );
        }
    }

    #[test]
    fn ideal_source_follows_demand_and_limit() {
        let mut d = IdealLag::new(0.0, Some(50.0)).unwrap();
        assert_eq!(d.torque(20.0), 20.0);
        assert_eq!(d.torque(-80.0), -50.0);
        d.advance(1e-3, 0.0, 0.0, 70.0);
        assert_eq!(d.torque_end(), 50.0);
        let mut l = IdealLag::new(0.002, Some(50.0)).unwrap();
        for _ in 0..1000 {
            l.advance(1e-4, 0.0, 0.0, 400.0);
        }
        assert!((l.torque(400.0) - 50.0).abs() < 1e-9);
        assert!(IdealLag::new(-1.0, None).is_err());
        assert!(IdealLag::new(0.01, Some(0.0)).is_err());
        assert!(IdealLag::new(f64::NAN, None).is_err());
        let spec: HubDriveSpec = toml::from_str("type = \"ideal_lag\"\ntau_s = 0.005\n").unwrap();
        assert_eq!(
            spec,
            HubDriveSpec::IdealLag {
                tau_s: 0.005,
                max_torque_nm: None
            }
        );
        assert!(toml::from_str::<HubDriveSpec>("type = \"ideal_lag\"\ntau = 0.005\n").is_err());
    }
}

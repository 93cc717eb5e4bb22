//! Traction drive: one inverter under direct torque control feeding one or
//! two induction motors ([`crate::machines::dtc::DtcDrive`], Fig. 1 of the
//! reference metro paper: two motors per inverter per bogie), as a torque
//! pair between each rotor and its stator.
//!
//! ## Coupling to the multibody
//! Each step, [`ForceElement::advance`] reads every rotor's mechanical speed
//! relative to its stator (the rotor joint velocity q̇, what the machine
//! sees) at the start of the step, advances the drive over the step
//! ([`crate::machines::dtc::DtcDrive::advance_motors`]: the controller samples
//! every `sampling_period` inside the step, the machines are integrated
//! exactly between samples at that speed) and keeps each motor's step-mean
//! electromagnetic torque T_k. [`ForceElement::add_forces`] applies T_k a_k
//! to rotor k and −T_k a_k to its stator (a_k the rotor joint axis, the
//! motoring sense), so the reaction goes into the motor housing and its
//! hanger. The rotor inertia is the URDF rotor body's, not the drive
//! config's `rotor_inertia` (used only by the drive's standalone mode).
//!
//! ## Reference (the paper's speed control)
//! `speed_profile`: the target vehicle speed v*(t) of the active
//! `[railway]` operation becomes the expected rotor speed
//! ω* = v* (z_g/z_p)/r₀; the drive's PI speed loop compares it with the
//! actual (mean) rotor speed and sets the torque reference, limited to the
//! rating envelope ("if the expected value is larger, the output
//! electromagnetic torque is positive …; if equal, it is the load torque").
//! A `coast` segment follows the drive's `coasting` mode
//! ([`crate::machines::dtc::CoastingMode`]):
//! - `zero_torque_flux_held`: the inverter keeps switching with the flux at
//!   its reference and a zero torque reference. The three-level torque
//!   comparator alone would hold the mean torque about 15 N·m below the
//!   reference (it saws from `T* − ΔT` up to `T*`, see
//!   [`crate::machines::dtc`]); in traction the speed loop absorbs that bias,
//!   in coasting an integral torque trim does: the reference is
//!   `T*_c = −(1/τ_c) ∫ T̄ dt` with `T̄` the step-mean motor torque (the
//!   observer's estimate is exact in this model) and `τ_c = 50 ms`, so the
//!   mean torque settles at zero within about 0.2 s while the supply
//!   harmonics of the held flux remain.
//! - `pulse_blocking`: "power off", the inverter is blocked and the motors
//!   carry no torque; when the profile leaves the coast the drive restarts
//!   premagnetized at the current speed (a fresh [`DtcDrive`]).
//!
//! Why zero torque with the flux held is the default of the shipped car:
//! the rotor time constant `L_r/R_r = 46.54 mH / 0.099 Ω = 0.47 s` means a
//! blocked machine needs about 1.5 s (3 τ_r) to rebuild its flux before it
//! can make torque again, and an unmagnetized rotor at 2360 rpm must first
//! be caught (speed search) — so metro drives that coast for a few seconds
//! between traction and braking (as in the paper's run) keep the motors
//! magnetized at zero torque and block the pulses only for long coasts or
//! faults. The paper's coasting observations point the same way: the
//! 12 × rotor line "could not disappear quickly after the power was cut
//! off" (Fig. 6) and is weaker but present at the frame (Fig. 10), which a
//! blocked inverter cannot produce (with no stator current there is no
//! torque at all, the decaying rotor flux notwithstanding).
//! `torque`: a constant torque reference per motor (rigs and tests).
//!
//! Linearization holds the torque at its current value (the drive's
//! electrical states are not linearized).

use crate::error::{Error, Result as EResult};
use crate::force::build::{BuildCx, ElementKind, revolute};
use crate::force::*;
use crate::machines::dtc::{
    CoastingMode, DriveReference, DtcDrive, DtcDriveConfig, DtcError, ImDriveStep,
};
use crate::math::*;
use crate::model::Model;
use crate::operation::profile::{SpeedProfile, SpeedTarget};
use crate::rail::vehicle::{active_operation, rail_err, railway};
use serde::Deserialize;

/// One motor: rotor joint (parent = stator body).
#[derive(Clone, Copy, Debug)]
pub struct MotorSite {
    pub joint: usize,
    pub stator: usize,
    pub rotor: usize,
}

/// What the drive follows.
#[derive(Clone, Debug)]
pub enum Reference {
    /// Target vehicle speed → expected rotor speed.
    Speed {
        profile: SpeedProfile,
        /// Rotor speed per vehicle speed [rad/s per m/s] (z_g/z_p / r₀).
        rotor_per_vehicle: f64,
    },
    /// Constant torque per motor [N m].
    Torque(f64),
}

pub struct TractionDrive {
    name: String,
    group: Option<String>,
    cfg: DtcDriveConfig,
    drive: DtcDrive,
    motors: Vec<MotorSite>,
    reference: Reference,
    /// Step-mean torque per motor applied over the current step [N m].
    torque: [f64; 2],
    last: Option<ImDriveStep>,
    /// Inverter blocked (coast).
    off: bool,
    speed_ref: f64,
    /// Stator-flux angle of motor 1 at the previous step [rad] and the
    /// stator frequency estimated from it [Hz].
    psi_angle: Option<f64>,
    stator_hz: f64,
    /// Coasting with the flux held: integral torque trim [N m].
    coast_trim: f64,
}

/// Time constant of the coasting torque trim τ_c [s].
const COAST_TRIM_TAU_S: f64 = 0.05;

impl TractionDrive {
    pub fn new(
        name: String,
        group: Option<String>,
        cfg: DtcDriveConfig,
        motors: Vec<MotorSite>,
        reference: Reference,
    ) -> Result<Self, DtcError> {
        let drive = DtcDrive::new(&cfg)?;
        Ok(Self {
            name,
            group,
            cfg,
            drive,
            motors,
            reference,
            torque: [0.0; 2],
            last: None,
            off: false,
            speed_ref: 0.0,
            psi_angle: None,
            stator_hz: 0.0,
            coast_trim: 0.0,
        })
    }

    /// The drive (read-only).
    pub fn drive(&self) -> &DtcDrive {
        &self.drive
    }

    /// Result of the last step (None before the first step or while off).
    pub fn last_step(&self) -> Option<&ImDriveStep> {
        self.last.as_ref()
    }

    /// Torque applied to motor `k` over the current step [N m].
    pub fn motor_torque(&self, k: usize) -> f64 {
        self.torque[k]
    }

    fn rotor_speeds(&self, s: &StateView) -> [f64; 2] {
        let mut w = [0.0; 2];
        for (k, m) in self.motors.iter().enumerate() {
            w[k] = s.joints[m.joint].qd[0];
        }
        if self.motors.len() == 1 {
            w[1] = w[0];
        }
        w
    }
}

impl ForceElement for TractionDrive {
    crate::force::element_identity!();
    fn advance(&mut self, s: &StateView, dt: f64) {
        let w = self.rotor_speeds(s);
        let n = self.motors.len() as f64;
        let w_mean = w[..self.motors.len()].iter().sum::<f64>() / n;
        let reference = match &mut self.reference {
            Reference::Torque(t) => Some(DriveReference::Torque(*t)),
            Reference::Speed {
                profile,
                rotor_per_vehicle,
            } => match profile.update(s.t, w_mean / *rotor_per_vehicle) {
                SpeedTarget::Coast => match self.cfg.coasting {
                    CoastingMode::PulseBlocking => None,
                    CoastingMode::ZeroTorqueFluxHeld => {
                        let n = self.motors.len();
                        let t_mean = self.torque[..n].iter().sum::<f64>() / n as f64;
                        if t_mean.is_finite() {
                            self.coast_trim -= dt / COAST_TRIM_TAU_S * t_mean;
                        }
                        Some(DriveReference::Torque(self.coast_trim))
                    }
                },
                SpeedTarget::Track { speed_mps, .. } => {
                    self.coast_trim = 0.0;
                    Some(DriveReference::Speed(speed_mps * *rotor_per_vehicle))
                }
            },
        };
        let Some(reference) = reference else {
            self.off = true;
            self.torque = [0.0; 2];
            self.last = None;
            self.psi_angle = None;
            self.stator_hz = 0.0;
            return;
        };
        if self.off {
            // Restart after power off: premagnetized at the present speed.
            if let Ok(d) = DtcDrive::new(&self.cfg) {
                self.drive = d;
            }
            self.off = false;
        }
        self.speed_ref = match reference {
            DriveReference::Speed(v) => v,
            DriveReference::Torque(_) => 0.0,
        };
        match self.drive.advance_motors(dt, w, reference) {
            Ok(step) => {
                for k in 0..self.motors.len() {
                    self.torque[k] = step.motors[k].torque_avg;
                }
                let p = step.motors[0].psi_s;
                let ang = p[1].atan2(p[0]);
                if let Some(prev) = self.psi_angle {
                    let d = (ang - prev + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                        - std::f64::consts::PI;
                    self.stator_hz = d / (std::f64::consts::TAU * dt);
                }
                self.psi_angle = Some(ang);
                self.last = Some(step);
            }
            Err(_) => {
                // Non-finite inputs: let the world's force check name this element.
                self.torque = [f64::NAN; 2];
            }
        }
    }
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        for (k, m) in self.motors.iter().enumerate() {
            let t = self.torque[k];
            if t == 0.0 {
                continue;
            }
            let axis = s.joints[m.joint].frame_w.rotation * DVec3::X;
            out.add_torque(m.rotor, axis * t);
            out.add_torque(m.stator, -axis * t);
        }
    }
    fn outputs(&self) -> Vec<String> {
        let mut v = Vec::new();
        for k in 1..=self.motors.len() {
            for q in [
                "torque",
                "torque_end",
                "speed",
                "i_a",
                "i_b",
                "i_c",
                "flux_s",
                "flux_r",
            ] {
                v.push(format!("{q}_{k}"));
            }
        }
        for q in [
            "torque_ref",
            "torque_est",
            "flux_ref",
            "flux_est",
            "speed_ref",
            "switch_state",
            "commutations",
            "stator_frequency",
            "on",
        ] {
            v.push(q.to_string());
        }
        v
    }
    fn output_units(&self) -> Vec<&'static str> {
        let mut u = Vec::new();
        for _ in &self.motors {
            u.extend(["N·m", "N·m", "rad/s", "A", "A", "A", "Wb", "Wb"]);
        }
        u.extend(["N·m", "N·m", "Wb", "Wb", "rad/s", "1", "1", "Hz", "1"]);
        u
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        let w = self.rotor_speeds(s);
        for k in 0..self.motors.len() {
            match &self.last {
                Some(st) => {
                    let m = &st.motors[k];
                    out.extend([
                        m.torque_avg,
                        m.torque_end,
                        w[k],
                        m.i_abc[0],
                        m.i_abc[1],
                        m.i_abc[2],
                        m.psi_s[0].hypot(m.psi_s[1]),
                        m.psi_r[0].hypot(m.psi_r[1]),
                    ]);
                }
                None => out.extend([0.0, 0.0, w[k], 0.0, 0.0, 0.0, 0.0, 0.0]),
            }
        }
        match &self.last {
            Some(st) => out.extend([
                st.torque_reference,
                st.torque_estimate,
                st.flux_reference,
                st.flux_estimate,
                self.speed_ref,
                st.switch_state.map(|x| x.code() as f64).unwrap_or(-1.0),
                st.commutations as f64,
                self.stator_hz,
                1.0,
            ]),
            None => out.extend([0.0, 0.0, 0.0, 0.0, self.speed_ref, -1.0, 0.0, 0.0, 0.0]),
        }
    }
    fn bodies(&self) -> Vec<usize> {
        let mut v = Vec::new();
        for m in &self.motors {
            v.push(m.rotor);
            v.push(m.stator);
        }
        v
    }
}
/// Reference of a traction drive.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum DriveReferenceDesc {
    /// Expected rotor speed from the active `[railway]` operation: the target
    /// vehicle speed times gear ratio over nominal rolling radius; the drive's
    /// PI speed loop sets the torque; `coast` segments switch the inverter off.
    SpeedProfile,
    /// Constant torque reference per motor [N m].
    Torque { torque_nm: f64 },
}

/// `type = "traction_drive"`: one inverter with DTC feeding one or two motors.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TractionDriveDesc {
    /// Rotor joints (revolute, parent = stator/housing), one per motor (1 or
    /// 2; must match `railway.drive.motors_per_inverter`). The joint axis is
    /// the positive (motoring) sense.
    pub rotor_joints: Vec<String>,
    /// What the drive follows.
    pub reference: DriveReferenceDesc,
}

impl ElementKind for TractionDrive {
    const TYPE: &'static str = "traction_drive";
    type Desc = TractionDriveDesc;
    fn build(d: &TractionDriveDesc, cx: &mut BuildCx) -> EResult<Box<dyn ForceElement>> {
        Ok(Box::new(build_drive(
            cx.model,
            (cx.name(), cx.group()),
            d,
            cx.what(),
        )?))
    }
}

fn build_drive(
    model: &Model,
    (name, group): (&str, Option<String>),
    d: &TractionDriveDesc,
    what: &str,
) -> EResult<TractionDrive> {
    let r = railway(model, what)?;
    let cfg = r.drive.clone().ok_or_else(|| {
        Error::input(
            &model.path,
            format!("{what}: traction_drive elements need [railway.drive]"),
        )
    })?;
    if d.rotor_joints.len() != cfg.motors_per_inverter {
        return Err(Error::input(
            &model.path,
            format!(
                "{what}: {} rotor joints given but railway.drive.motors_per_inverter = {}",
                d.rotor_joints.len(),
                cfg.motors_per_inverter
            ),
        ));
    }
    let mut motors = Vec::new();
    for j in &d.rotor_joints {
        let (joint, _, stator, rotor) = revolute(model, j, what)?;
        motors.push(MotorSite {
            joint,
            stator,
            rotor,
        });
    }
    let reference = match &d.reference {
        DriveReferenceDesc::Torque { torque_nm } => {
            if !torque_nm.is_finite() {
                return Err(Error::input(
                    &model.path,
                    format!("{what}: reference.torque_nm must be finite"),
                ));
            }
            Reference::Torque(*torque_nm)
        }
        DriveReferenceDesc::SpeedProfile => {
            let spec = active_operation(model, r, what)?.ok_or_else(|| {
                Error::input(
                    &model.path,
                    format!(
                        "{what}: a speed_profile reference needs railway.operation naming an entry of [railway.operations]"
                    ),
                )
            })?;
            let profile = crate::operation::profile::SpeedProfile::new(spec)
                .map_err(|e| rail_err(model, what, e))?;
            let gm = r.gear_mesh.as_ref().ok_or_else(|| {
                Error::input(
                    &model.path,
                    format!("{what}: a speed_profile reference needs [railway.gear_mesh] for the gear ratio"),
                )
            })?;
            let ratio = gm.gear_teeth as f64 / gm.pinion_teeth as f64;
            let r0 = 0.5e-3
                * r.wheel_profile
                    .as_ref()
                    .map(|p| p.wheel_diameter_mm)
                    .ok_or_else(|| {
                        Error::input(
                            &model.path,
                            format!("{what}: a speed_profile reference needs [railway.wheel_profile] for the wheel radius"),
                        )
                    })?;
            if !(r0 > 0.0) {
                return Err(Error::input(
                    &model.path,
                    "railway.wheel_profile.wheel_diameter_mm must be > 0",
                ));
            }
            Reference::Speed {
                profile,
                rotor_per_vehicle: ratio / r0,
            }
        }
    };
    TractionDrive::new(name.to_string(), group, cfg, motors, reference)
        .map_err(|e| rail_err(model, what, e))
}

//! Unbalanced magnetic force (UMF) of a hub motor, coupled both ways: the
//! air-gap model ([`crate::machines::airgap`]) is evaluated with the drive's
//! phase currents, the simulated rotor angle and the rotor–stator
//! eccentricity of the simulated bodies, and its net force is applied to the
//! stator and (opposite) to the rotor. Part of the `hub_motor` element
//! ([`crate::machines::hub_motor`]), which owns the drive whose currents it needs.
//!
//! # Coupling over one mechanical step `[t, t + dt]` (four-hub EV paper, Fig. 5)
//! - currents `i_abc`: the drive's step mean over `[t, t + dt]`
//!   ([`crate::machines::hub::HubDrive::phase_currents`]);
//! - rotor angle `θ = θ_m(t) + ω_m dt/2 + θ_off/p` [rad]: the mechanical angle
//!   of the rotor relative to the stator at the middle of the step (θ_off the
//!   drive's electrical offset, so the air-gap model's d axis is the drive's);
//! - eccentricity `e = (p_s − p_r)·z_m − e_ref` [m] at t: eq. 18,
//!   `e = z_i2 − z_i1`, the stator centre minus the rotor centre along the
//!   motor plane's vertical axis (positive: rotor below the stator centre, the
//!   gap narrowest at the top), measured from a reference (below);
//! - UMF [N] = [`crate::machines::airgap::AirgapModel::evaluate`]`(i_abc, θ, e)`:
//!   the net force on the stator `(F_x, F_z)` of eq. 28 and its x
//!   counterpart, and on the rotor exactly the opposite. The air-gap model
//!   shows (two independent quadratures, stator and rotor frame) that the net
//!   rotor force of eq. 29 is minus the stator force: the same field
//!   integrated over the same circle, Newton's third law. The paper's different
//!   stator and rotor frequency lists (Fig. 4(b)–(c)) belong to the
//!   frame-dependent stress waves of orders ±N_t, ±2N_t, … (`stress_wave`),
//!   which load each part locally but give no net force on a rigid body.
//!   This element therefore applies equal and opposite net forces; a
//!   momentum-violating variant with different stator and rotor spectra is
//!   deliberately not offered.
//! - Both forces act at the motor centre `p_s`, so they form no couple. The
//!   air-gap torque is **not** applied from here: the element applies the
//!   drive's dq torque (the air-gap model's Maxwell torque is reported as the
//!   output `torque_maxwell`, a consistency check: equal to
//!   `1.5 p ψ_f i_q` within 0.05 % at rated current).
//!
//! # Motor plane
//! Spin axis `a` (the element's axis, fixed to the stator), vertical
//! `z_m` = the stator link's z axis (must be perpendicular to `a`), and
//! `x_m = z_m × a`, so that a rotation about +a turns x_m towards z_m: the
//! air-gap model's circumferential angle and rotor angle (from x_m towards
//! z_m) are then the hub motor's θ_m about +a. For an axle along +y
//! (ISO 8855, vehicle left) x_m points backwards (−x); outputs are given in
//! the stator link's axes (x forward, z up).
//!
//! # Eccentricity reference (`eccentricity`)
//! - `"from_start"`: `e_ref` = the eccentricity of the state at which the run
//!   starts (the static equilibrium, captured by
//!   [`crate::force::ForceElement::set_reference`]). The paper's `e_i` (eq. 18,
//!   Fig. 13) is measured from the equilibrium; so is this one. It leaves out
//!   the static sag of the rotor in the bearing (`W/k_r` ≈ 0.72 mm in the EV):
//!   with it, the magnetic negative stiffness (≈ 3.7–3.9 MN/m for the
//!   reference machine against the 4 MN/m bearing) would pull the rotor onto
//!   the stator before the car moves. Read it as a motor assembled concentric
//!   under its static load. Before the reference is fixed (during the static
//!   equilibrium solve) the UMF is zero, which is its value at the reference.
//! - `"total"`: `e_ref = 0`, the displacement from the concentric URDF pose
//!   (static sag included).
//!
//! # Contact
//! The air-gap model refuses `|e| ≥ 0.95 δ0` (δ0 = 1 mm). When the state of a
//! step reaches it, the element reports a failure and the run stops with the
//! model's message (eccentricity, clearance left, ε). States probed by the
//! equilibrium solver or the linearization beyond that limit get the force at
//! the limit.
//!
//! # Left out
//! Horizontal eccentricity (the paper assumes the eccentricity vertical; the
//! bearing's horizontal deflection does not enter the air gap), rotor tilt
//! and axial offset, the eccentricity's effect on the drive's inductances and
//! back-EMF, and everything the air-gap model leaves out.

use serde::Deserialize;

use crate::force::*;
use crate::machines::airgap::{AirgapModel, AirgapOutput, CONTACT_GAP_FRACTION, MachineGeometry};
use crate::math::*;

/// Air-gap machine of a UMF table: a preset name or a full geometry table.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum MachineSpec {
    /// `"four_hub_ev_36s32p"`: [`MachineGeometry::four_hub_ev_36s32p`].
    Preset(String),
    /// Every field of [`MachineGeometry`].
    Geometry(MachineGeometry),
}

/// Names of the machine presets.
pub const MACHINE_PRESETS: [&str; 1] = ["four_hub_ev_36s32p"];

impl MachineSpec {
    pub fn resolve(&self) -> Result<MachineGeometry, String> {
        match self {
            MachineSpec::Preset(p) => match p.as_str() {
                "four_hub_ev_36s32p" => Ok(MachineGeometry::four_hub_ev_36s32p()),
                other => Err(format!(
                    "machine = '{other}' is unknown (known: {}; or give the full geometry table)",
                    MACHINE_PRESETS.join(", ")
                )),
            },
            MachineSpec::Geometry(g) => Ok(g.clone()),
        }
    }
}

/// Where the eccentricity is measured from (see the module doc).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum EccentricityRef {
    /// From the run's start state (the static equilibrium).
    FromStart,
    /// From the concentric URDF pose.
    Total,
}

/// UMF table of a hub motor (`umf = { … }` on the element, or `[drive.airgap]`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct UmfSpec {
    /// Air-gap machine: `"four_hub_ev_36s32p"` or a full geometry table.
    pub machine: MachineSpec,
    /// `"from_start"` or `"total"`.
    pub eccentricity: EccentricityRef,
    /// Motor centre in the stator link's frame [m] (where the UMF acts).
    pub centre: [f64; 3],
}

/// The UMF part of a hub motor (see the module doc).
pub struct MotorUmf {
    pub model: AirgapModel,
    /// Motor centre in the stator body frame and the coincident rotor point in
    /// the rotor body frame (at the URDF pose).
    pub p_s: DVec3,
    pub p_r: DVec3,
    /// Motor-plane axes in the stator body frame.
    pub x_m: DVec3,
    pub z_m: DVec3,
    /// Stator link axes in the stator body frame (output components).
    pub rot_sl: DQuat,
    /// θ_off/p [rad]: the drive's d-axis offset as a mechanical angle.
    pub theta_offset: f64,
    pub reference: EccentricityRef,
    pub e_ref: Option<f64>,
    /// Inputs of the current step.
    pub currents: [f64; 3],
    pub theta_mid: f64,
    /// Eccentricity and air-gap output of the last step (what was applied).
    pub applied: Option<(f64, AirgapOutput)>,
    pub failure: Option<String>,
}

impl MotorUmf {
    /// UMF part with the given frames (stator body frame) and no step yet.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: AirgapModel,
        p_s: DVec3,
        p_r: DVec3,
        axis_s: DVec3,
        rot_sl: DQuat,
        theta_offset: f64,
        reference: EccentricityRef,
    ) -> Result<Self, String> {
        let z_m = rot_sl * DVec3::Z;
        if z_m.dot(axis_s).abs() > 1e-9 {
            return Err(
                "the stator link's z axis (the motor plane's vertical) must be perpendicular to the spin axis"
                    .into(),
            );
        }
        let x_m = z_m.cross(axis_s).normalize();
        Ok(Self {
            model,
            p_s,
            p_r,
            x_m,
            z_m,
            rot_sl,
            theta_offset,
            reference,
            e_ref: None,
            currents: [0.0; 3],
            theta_mid: 0.0,
            applied: None,
            failure: None,
        })
    }

    /// Stator centre minus rotor centre along z_m [m] (eq. 18), no reference.
    pub fn total_eccentricity(&self, s: &StateView, stator: usize, rotor: usize) -> f64 {
        let bs = &s.bodies[stator];
        let br = &s.bodies[rotor];
        let d = bs.point(self.p_s) - br.point(self.p_r);
        d.dot(bs.pose.rotation * self.z_m)
    }

    /// Eccentricity the UMF sees [m]; `None` while a `from_start` reference
    /// is not fixed yet.
    pub fn eccentricity(&self, s: &StateView, stator: usize, rotor: usize) -> Option<f64> {
        let e = self.total_eccentricity(s, stator, rotor);
        match self.reference {
            EccentricityRef::Total => Some(e),
            EccentricityRef::FromStart => self.e_ref.map(|r| e - r),
        }
    }

    pub fn set_reference(&mut self, s: &StateView, stator: usize, rotor: usize) {
        if self.reference == EccentricityRef::FromStart {
            self.e_ref = Some(self.total_eccentricity(s, stator, rotor));
        }
    }

    fn angle(&self) -> f64 {
        self.theta_mid + self.theta_offset
    }

    /// Air-gap output at eccentricity `e`, with `e` held inside the contact
    /// limit (for probed states; a run stops there, see [`Self::advance`]).
    fn evaluate_clamped(&self, e: f64) -> AirgapOutput {
        let lim = CONTACT_GAP_FRACTION * self.model.geometry().air_gap_m * (1.0 - 1e-9);
        let zero = AirgapOutput {
            f_stator_x: 0.0,
            f_stator_z: 0.0,
            f_rotor_x: 0.0,
            f_rotor_z: 0.0,
            torque_rotor: 0.0,
            torque_stator: 0.0,
            flux_linkage_abc: [0.0; 3],
            eccentricity_ratio: 0.0,
        };
        if !e.is_finite() {
            return zero;
        }
        self.model
            .evaluate(self.currents, self.angle(), e.clamp(-lim, lim))
            .unwrap_or(zero)
    }

    /// Air-gap output (and the eccentricity used) at state `s`; the stored
    /// result of the last step when `s` is that step's state.
    pub fn output(
        &self,
        s: &StateView,
        stator: usize,
        rotor: usize,
    ) -> Option<(f64, AirgapOutput)> {
        let e = self.eccentricity(s, stator, rotor)?;
        if let Some((e0, o)) = self.applied {
            if e0.to_bits() == e.to_bits() {
                return Some((e, o));
            }
        }
        Some((e, self.evaluate_clamped(e)))
    }

    /// Takes the step's currents and mid-step angle and evaluates the air gap
    /// at the step's state; a contact (or a non-finite input) becomes the
    /// element's failure.
    pub fn advance(
        &mut self,
        s: &StateView,
        stator: usize,
        rotor: usize,
        currents: [f64; 3],
        theta_mid: f64,
    ) {
        self.currents = currents;
        self.theta_mid = theta_mid;
        self.applied = None;
        let Some(e) = self.eccentricity(s, stator, rotor) else {
            return;
        };
        match self.model.evaluate(currents, self.angle(), e) {
            Ok(o) => self.applied = Some((e, o)),
            Err(err) => self.failure = Some(err.to_string()),
        }
    }

    /// World forces on the stator and the rotor [N] and their point of action.
    pub fn forces(
        &self,
        s: &StateView,
        stator: usize,
        rotor: usize,
    ) -> Option<(DVec3, DVec3, DVec3)> {
        let (_, o) = self.output(s, stator, rotor)?;
        let bs = &s.bodies[stator];
        let r = bs.pose.rotation;
        let f_s = r * (self.x_m * o.f_stator_x + self.z_m * o.f_stator_z);
        let f_r = r * (self.x_m * o.f_rotor_x + self.z_m * o.f_rotor_z);
        Some((f_s, f_r, bs.point(self.p_s)))
    }

    /// Output channel names.
    pub fn outputs() -> [&'static str; 7] {
        [
            "umf_stator_x",
            "umf_stator_z",
            "umf_rotor_x",
            "umf_rotor_z",
            "torque_maxwell",
            "ecc",
            "eps",
        ]
    }

    /// Output values: the air-gap result applied over the last step (forces
    /// in the stator link's axes [N], Maxwell torque on the rotor about +a
    /// [N m], the eccentricity of the step's start state [m], ε); before the
    /// first step, the result at `s`.
    pub fn eval_outputs(&self, s: &StateView, stator: usize, rotor: usize, out: &mut Vec<f64>) {
        match self.applied.or_else(|| self.output(s, stator, rotor)) {
            Some((e, o)) => {
                let inv = self.rot_sl.inverse();
                let fs = inv * (self.x_m * o.f_stator_x + self.z_m * o.f_stator_z);
                let fr = inv * (self.x_m * o.f_rotor_x + self.z_m * o.f_rotor_z);
                out.extend([
                    fs.x,
                    fs.z,
                    fr.x,
                    fr.z,
                    o.torque_rotor,
                    e,
                    o.eccentricity_ratio,
                ]);
            }
            None => out.extend([0.0; 7]),
        }
    }
}

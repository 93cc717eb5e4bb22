//! Hub motor: the electric drive's air-gap torque between stator and rotor.
//!
//! `T` [N m] from the drive ([`crate::machines::hub::HubDrive`]) acts on the
//! rotor about the spin axis `a` (fixed to the stator; positive drives the
//! rotor forward about `a`) and its reaction `−T a` on the stator, so the
//! drive torque of the EV paper's eq. 8 (`T_ei − F_xi r_w = I_i ω̇_i`) spins
//! the wheel and its reaction loads the wheel carrier and, through the
//! suspension, the body. The demand `T*` is the value of a named `signal`
//! input (written by the `[driver]` or a scenario excitation). Per step the
//! element hands the drive the rotor's mechanical angle relative to the
//! stator at the step start, `θ_m` (integrated from `ω_m`), and the relative
//! speed `ω_m = (ω_r − ω_s)·a` (held over the step).
//!
//! With an `umf` table (or `[drive] umf = true`) the element also applies the
//! unbalanced magnetic force of the air-gap model, evaluated with the drive's
//! phase currents, the rotor angle θ_m and the eccentricity of its two bodies
//! (two-way coupling, [`crate::machines::hub_umf`]); the drive must then have phase
//! currents (`type = "pmsm"`). The UMF lives here because it needs the
//! drive's currents and angle of the same step.
//!
//! Left out here (drive matters): torque ripple and losses of the ideal
//! source (the PMSM drive has the ripple).

use crate::error::Result;
use crate::force::build::{BuildCx, ElementKind};
use crate::force::*;
use crate::machines::hub::HubDrive;
use crate::machines::hub_umf::MotorUmf;
use crate::math::*;

pub struct HubMotor {
    pub name: String,
    pub group: Option<String>,
    pub stator: usize,
    pub rotor: usize,
    /// Spin axis in the stator body frame (unit).
    pub axis_s: DVec3,
    /// Index of the torque-demand input.
    pub demand: usize,
    pub drive: Box<dyn HubDrive>,
    /// Rotor angle relative to the stator [rad] (integrated).
    pub theta_m: f64,
    /// Unbalanced magnetic force (None: off).
    pub umf: Option<MotorUmf>,
}

impl HubMotor {
    fn axis(&self, s: &StateView) -> DVec3 {
        s.bodies[self.stator].pose.rotation * self.axis_s
    }
    /// Relative spin speed ω_m [rad/s].
    pub fn omega_m(&self, s: &StateView) -> f64 {
        (s.bodies[self.rotor].angvel - s.bodies[self.stator].angvel).dot(self.axis(s))
    }
    /// Torque on the rotor [N m] at the present state.
    pub fn torque(&self, s: &StateView) -> f64 {
        self.drive.torque(s.inputs[self.demand])
    }
}

impl ForceElement for HubMotor {
    crate::force::element_identity!(bodies: [stator, rotor]);
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        if let Some(u) = &self.umf {
            if let Some((f_s, f_r, p)) = u.forces(s, self.stator, self.rotor) {
                out.add_at_point(s, self.stator, p, f_s);
                out.add_at_point(s, self.rotor, p, f_r);
            }
        }
        let t = self.torque(s);
        if t == 0.0 {
            return;
        }
        let a = self.axis(s);
        out.add_torque(self.rotor, a * t);
        out.add_torque(self.stator, -a * t);
    }
    fn outputs(&self) -> Vec<String> {
        let mut v = crate::force::output_names("torque demand omega_m speed_rpm theta_m power");
        v.extend(self.drive.outputs());
        // A drive with phase currents always lists the UMF channels (zero
        // with the UMF off), so a recording keeps its layout across ablations.
        if self.umf.is_some() || self.drive.phase_currents().is_some() {
            v.extend(MotorUmf::outputs().iter().map(|s| s.to_string()));
        }
        v
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        let t = self.torque(s);
        let w = self.omega_m(s);
        out.extend([
            t,
            s.inputs[self.demand],
            w,
            w * 60.0 / std::f64::consts::TAU,
            self.theta_m,
            t * w,
        ]);
        self.drive.eval_outputs(out);
        if let Some(u) = &self.umf {
            u.eval_outputs(s, self.stator, self.rotor, out);
        } else if self.drive.phase_currents().is_some() {
            out.extend([0.0; 7]);
        }
    }
    fn advance(&mut self, s: &StateView, dt: f64) {
        let w = self.omega_m(s);
        self.drive
            .advance(dt, self.theta_m, w, s.inputs[self.demand]);
        let theta_mid = self.theta_m + 0.5 * w * dt;
        if w.is_finite() {
            self.theta_m += w * dt;
        }
        if let Some(u) = &mut self.umf {
            let i = self.drive.phase_currents().unwrap_or([0.0; 3]);
            u.advance(s, self.stator, self.rotor, i, theta_mid);
        }
    }
    fn save_internal(&self) -> Option<Snapshot> {
        let umf = self.umf.as_ref().map(|u| UmfState {
            e_ref: u.e_ref,
            currents: u.currents,
            theta_mid: u.theta_mid,
            applied: u.applied,
            failure: u.failure.clone(),
        });
        Some(Box::new(HubMotorState {
            drive: self.drive.snapshot(),
            theta_m: self.theta_m,
            umf,
        }))
    }
    fn restore_internal(&mut self, s: &Snapshot) {
        let st = s
            .downcast_ref::<HubMotorState>()
            .expect("a snapshot of this element");
        self.drive = st.drive.snapshot();
        self.theta_m = st.theta_m;
        if let (Some(u), Some(x)) = (&mut self.umf, &st.umf) {
            u.e_ref = x.e_ref;
            u.currents = x.currents;
            u.theta_mid = x.theta_mid;
            u.applied = x.applied;
            u.failure = x.failure.clone();
        }
    }
    fn set_reference(&mut self, s: &StateView) {
        if let Some(u) = &mut self.umf {
            u.set_reference(s, self.stator, self.rotor);
        }
    }
    fn failure(&self) -> Option<String> {
        self.umf.as_ref().and_then(|u| u.failure.clone())
    }
}

/// `type = "hub_motor"`: drive torque on the rotor about the axis, reaction on
/// the stator.
#[derive(Clone, Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HubMotorDesc {
    pub stator: String,
    pub rotor: String,
    /// Spin axis in the stator link frame (positive torque drives forward).
    pub axis: [f64; 3],
    /// `signal` input carrying the torque demand [N m].
    pub demand: String,
    /// The drive (`type = "ideal_lag"`, `"pmsm"`); default: the shared
    /// `[drive]` table.
    #[serde(default)]
    pub drive: Option<crate::machines::hub::HubDriveSpec>,
    /// Unbalanced magnetic force of the air gap
    /// ([`crate::machines::hub_umf::UmfSpec`]; needs a PMSM `drive`);
    /// default: none (with the shared `[drive]`: its `umf`/`airgap`).
    #[serde(default)]
    pub umf: Option<crate::machines::hub_umf::UmfSpec>,
}

impl ElementKind for HubMotor {
    const TYPE: &'static str = "hub_motor";
    type Desc = HubMotorDesc;
    fn build(d: &HubMotorDesc, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>> {
        let (ls, lr) = cx.two_links(
            ("stator", d.stator.as_str()),
            ("rotor", d.rotor.as_str()),
            "",
        )?;
        let a = cx.unit("axis", d.axis)?;
        let k = cx.signal_input("demand", &d.demand)?;
        // The element's own drive, or the shared [drive] table.
        let (spec, umf_spec) = match (&d.drive, &cx.model.desc.drive) {
            (Some(dr), _) => (dr.clone(), d.umf.clone()),
            (None, Some(shared)) => {
                if d.umf.is_some() {
                    return Err(cx.err(
                        "umf is given but the drive comes from [drive]: set [drive] umf and [drive.airgap] instead (or give this element its own drive)",
                    ));
                }
                shared
                    .resolve()
                    .map_err(|e| cx.err(format!("[drive]: {e}")))?
            }
            (None, None) => {
                return Err(cx.err(
                    "no drive: give `drive = { type = \"ideal_lag\", … }` or `{ type = \"pmsm\", … }`, or a shared [drive] table",
                ));
            }
        };
        let built =
            crate::machines::hub::build(&spec).map_err(|e| cx.err(format!("drive: {e}")))?;
        let axis_s = ls.x_body_link.rotation * a;
        let umf = match umf_spec {
            None => None,
            Some(u) => Some(build_umf(cx, &spec, &u, ls, lr, axis_s)?),
        };
        Ok(Box::new(HubMotor {
            name: cx.name().to_string(),
            group: cx.group(),
            stator: ls.body,
            rotor: lr.body,
            axis_s,
            demand: k,
            drive: built,
            theta_m: 0.0,
            umf,
        }))
    }
}

/// The UMF part of a hub motor: air-gap model, frames, consistency with the drive.
fn build_umf(
    cx: &BuildCx,
    drive: &crate::machines::hub::HubDriveSpec,
    u: &crate::machines::hub_umf::UmfSpec,
    ls: crate::model::LinkFrame,
    lr: crate::model::LinkFrame,
    axis_s: DVec3,
) -> Result<MotorUmf> {
    use crate::machines::hub::HubDriveSpec;
    let HubDriveSpec::Pmsm(p) = drive else {
        return Err(cx.err("umf needs the drive's phase currents: use a drive of type = \"pmsm\""));
    };
    let cfg = p.resolve().map_err(|e| cx.err(format!("drive: {e}")))?;
    let geom = u
        .machine
        .resolve()
        .map_err(|e| cx.err(format!("umf: {e}")))?;
    let ag = crate::machines::airgap::AirgapModel::new(&geom)
        .map_err(|e| cx.err(format!("umf: {e}")))?;
    // The drive and the field model must describe the same machine.
    if geom.pole_pairs != cfg.motor.pole_pairs as usize {
        return Err(cx.err(format!(
            "umf: the air-gap machine has {} pole pairs, the drive's motor {}",
            geom.pole_pairs, cfg.motor.pole_pairs
        )));
    }
    let psi = ag.pm_flux_linkage();
    if (psi / cfg.motor.psi_f - 1.0).abs() > 0.02 {
        return Err(cx.err(format!(
            "umf: the air-gap machine's PM flux linkage {psi:.5} Wb differs from the drive's psi_f = {:.5} Wb by more than 2 %: the UMF and the torque would belong to different machines",
            cfg.motor.psi_f
        )));
    }
    let p_s = cx.point(ls, u.centre);
    let x_s0 = cx.model.bodies[ls.body].x_world_body0;
    let x_r0 = cx.model.bodies[lr.body].x_world_body0;
    let p_r = tp(&x_r0.inverse(), tp(&x_s0, p_s));
    MotorUmf::new(
        ag,
        p_s,
        p_r,
        axis_s,
        ls.x_body_link.rotation,
        cfg.motor.theta_e_offset / cfg.motor.pole_pairs as f64,
        u.eccentricity,
    )
    .map_err(|e| cx.err(format!("umf: {e}")))
}

/// Internal state of a hub motor: its drive, the rotor angle and the UMF's
/// step state.
struct HubMotorState {
    drive: Box<dyn HubDrive>,
    theta_m: f64,
    umf: Option<UmfState>,
}

/// The step state of [`MotorUmf`] (its air-gap model is constant).
struct UmfState {
    e_ref: Option<f64>,
    currents: [f64; 3],
    theta_mid: f64,
    applied: Option<(f64, crate::machines::airgap::AirgapOutput)>,
    failure: Option<String>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machines::hub::IdealLag;

    #[test]
    fn torque_pair_on_rotor_and_stator_and_angle() {
        let mut m = HubMotor {
            name: "m".into(),
            group: None,
            stator: 1,
            rotor: 2,
            axis_s: DVec3::Y,
            demand: 0,
            drive: Box::new(IdealLag::new(0.0, None).unwrap()),
            theta_m: 0.0,
            umf: None,
        };
        let st = [
            BodyState::GROUND,
            BodyState {
                pose: Pose::from_rotation(DQuat::from_rotation_y(0.1)),
                linvel: DVec3::ZERO,
                angvel: DVec3::new(0.0, 1.0, 0.0),
            },
            BodyState {
                pose: Pose::IDENTITY,
                linvel: DVec3::ZERO,
                angvel: DVec3::new(0.0, 21.0, 0.0),
            },
        ];
        let inputs = [120.0];
        let s = StateView::new(0.0, &st, &[], &[], &inputs);
        let mut f = Forces::new(3);
        m.add_forces(&s, &mut f);
        assert!((f.tau[2] - DVec3::new(0.0, 120.0, 0.0)).length() < 1e-12);
        assert!((f.tau[1] + f.tau[2]).length() < 1e-12);
        assert!((m.omega_m(&s) - 20.0).abs() < 1e-12);
        m.advance(&s, 0.01);
        assert!((m.theta_m - 0.2).abs() < 1e-12);
        let mut out = Vec::new();
        m.eval_outputs(&s, &mut out);
        assert_eq!(out.len(), m.outputs().len());
        assert!((out[5] - 120.0 * 20.0).abs() < 1e-9);
    }
}

//! Torsional shaft coupling: a spring-damper on the twist between two shafts
//! that turn in revolute joints of different bodies (the traction motor
//! rotor in its stator and the pinion in its gearbox housing).
//!
//! ## Law
//! Absolute shaft angle about the common axis a: θᵢ = qᵢ + ρᵢ, with qᵢ the
//! (unwrapped) joint coordinate and ρᵢ = rotation vector of
//! R_parent,i R_parent,i,0ᵀ · aᵢ,₀ the small rotation of the joint's parent
//! (stator, housing) about the axis since the URDF pose. Twist
//! Δθ = θ₁ − θ₂, rate Δω = (ω₁ − ω₂) · a (child angular velocities, world).
//! Torque T = k Δθ + c Δω [N m]: −T a on shaft 1 (the driving rotor), +T a
//! on shaft 2. A gear-type coupling transmits torque only: radial and
//! angular misalignment between the frame-mounted motor and the axle-hung
//! gearbox (primary-suspension travel) is taken freely. Energy ½ k Δθ².
//!
//! The reference paper couples rotor and pinion rigidly ("constraining the
//! speed synchronization"); the spring-damper replaces that constraint with
//! the coupling's torsional stiffness, which puts the drive-line torsional
//! modes into the model.
//!
//! Left out: misalignment forces and moments of the coupling, backlash,
//! the coupling's own inertia (lumped into the two shafts).

use crate::error::{Error, Result};
use crate::force::build::{BuildCx, ElementKind, revolute};
use crate::force::*;
use crate::math::*;
use crate::model::Model;
use serde::Deserialize;

/// One shaft of the coupling.
#[derive(Clone, Copy, Debug)]
pub struct Shaft {
    pub joint: usize,
    pub parent: usize,
    pub child: usize,
    /// Parent body rotation at the URDF pose.
    pub parent_rot0: DQuat,
    /// Joint axis at the URDF pose (world, unit).
    pub axis0: DVec3,
}

pub struct ShaftCoupling {
    pub name: String,
    pub group: Option<String>,
    pub shafts: [Shaft; 2],
    /// [N m/rad]
    pub k: f64,
    /// [N m s/rad]
    pub c: f64,
}

impl ShaftCoupling {
    fn angle(&self, s: &StateView, sh: &Shaft) -> f64 {
        let rp = s.bodies[sh.parent].pose.rotation * sh.parent_rot0.inverse();
        s.joints[sh.joint].q[0] + rotation_vector(rp).dot(sh.axis0)
    }

    /// (twist [rad], twist rate [rad/s], torque [N m], axis).
    pub fn state(&self, s: &StateView) -> (f64, f64, f64, DVec3) {
        let [a, b] = &self.shafts;
        let axis = s.joints[a.joint].frame_w.rotation * DVec3::X;
        let tw = self.angle(s, a) - self.angle(s, b);
        let rate = (s.bodies[a.child].angvel - s.bodies[b.child].angvel).dot(axis);
        (tw, rate, self.k * tw + self.c * rate, axis)
    }
}

impl ForceElement for ShaftCoupling {
    crate::force::element_identity!();
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        let (_, _, t, axis) = self.state(s);
        out.add_torque(self.shafts[0].child, -axis * t);
        out.add_torque(self.shafts[1].child, axis * t);
    }
    fn potential_energy(&self, s: &StateView) -> f64 {
        let (tw, _, _, _) = self.state(s);
        0.5 * self.k * tw * tw
    }
    fn outputs(&self) -> Vec<String> {
        vec!["torque".into(), "twist".into(), "twist_rate".into()]
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        let (tw, rate, t, _) = self.state(s);
        out.extend([t, tw, rate]);
    }
    fn bodies(&self) -> Vec<usize> {
        vec![self.shafts[0].child, self.shafts[1].child]
    }
}

/// `type = "shaft_coupling"`: torsional spring-damper between two shafts.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftCouplingDesc {
    /// Revolute joint of the driving shaft (e.g. the rotor in its stator).
    pub joint1: String,
    /// Revolute joint of the driven shaft (e.g. the pinion in its housing);
    /// its axis must point the same way as `joint1`'s.
    pub joint2: String,
    /// Torsional stiffness [N m/rad].
    pub stiffness: f64,
    /// Torsional damping [N m s/rad].
    pub damping: f64,
}

impl ElementKind for ShaftCoupling {
    const TYPE: &'static str = "shaft_coupling";
    type Desc = ShaftCouplingDesc;
    fn build(d: &ShaftCouplingDesc, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>> {
        Ok(Box::new(build_coupling(
            cx.model,
            (cx.name(), cx.group()),
            d,
            cx.what(),
        )?))
    }
}

fn build_coupling(
    model: &Model,
    (name, group): (&str, Option<String>),
    d: &ShaftCouplingDesc,
    what: &str,
) -> Result<ShaftCoupling> {
    for (k, v) in [("stiffness", d.stiffness), ("damping", d.damping)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::input(
                &model.path,
                format!("{what}: {k} = {v} must be finite and ≥ 0"),
            ));
        }
    }
    let (j1, a1, p1, c1) = revolute(model, &d.joint1, what)?;
    let (j2, a2, p2, c2) = revolute(model, &d.joint2, what)?;
    if a1.dot(a2) < 0.9999 {
        return Err(Error::input(
            &model.path,
            format!(
                "{what}: the axes of '{}' and '{}' must point the same way (flip one joint axis)",
                d.joint1, d.joint2
            ),
        ));
    }
    Ok(ShaftCoupling {
        name: name.to_string(),
        group,
        shafts: [
            Shaft {
                joint: j1,
                parent: p1,
                child: c1,
                parent_rot0: model.bodies[p1].x_world_body0.rotation,
                axis0: a1,
            },
            Shaft {
                joint: j2,
                parent: p2,
                child: c2,
                parent_rot0: model.bodies[p2].x_world_body0.rotation,
                axis0: a2,
            },
        ],
        k: d.stiffness,
        c: d.damping,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torque_pair_from_twist_and_parent_rotation() {
        // Shaft 1 turns in body 1, shaft 2 in body 3; both axes +y.
        let sh = |joint, parent, child| Shaft {
            joint,
            parent,
            child,
            parent_rot0: DQuat::IDENTITY,
            axis0: DVec3::Y,
        };
        let c = ShaftCoupling {
            name: "c".into(),
            group: None,
            shafts: [sh(0, 1, 2), sh(1, 3, 4)],
            k: 1e6,
            c: 100.0,
        };
        let frame = Pose::from_rotation(DQuat::from_rotation_arc(DVec3::X, DVec3::Y));
        let mut bodies = [BodyState::GROUND; 5];
        // The second shaft's housing pitched by 1 mrad about y: shaft 2 is
        // 1 mrad further on, the twist is q₁ − q₂ − 1e-3.
        bodies[3].pose = Pose::from_rotation(DQuat::from_rotation_y(1e-3));
        bodies[2].angvel = DVec3::new(0.0, 2.0, 0.0);
        let joints = [
            JointState {
                q: [0.01, 0.0, 0.0],
                qd: [2.0, 0.0, 0.0],
                frame_w: frame,
            },
            JointState {
                q: [0.004, 0.0, 0.0],
                qd: [0.0, 0.0, 0.0],
                frame_w: frame,
            },
        ];
        let s = StateView::new(0.0, &bodies, &joints, &[], &[]);
        let (tw, rate, t, axis) = c.state(&s);
        assert!((tw - (0.01 - 0.004 - 1e-3)).abs() < 1e-12);
        assert!((rate - 2.0).abs() < 1e-12);
        assert!((t - (1e6 * tw + 100.0 * 2.0)).abs() < 1e-6);
        let mut f = Forces::new(5);
        c.add_forces(&s, &mut f);
        // Equal and opposite torques about the shaft axis.
        assert!((f.tau[2] + axis * t).length() < 1e-9 && (f.tau[4] - axis * t).length() < 1e-9);
        assert!((f.tau[2] + f.tau[4]).length() < 1e-12);
        assert!((c.potential_energy(&s) - 0.5 * 1e6 * tw * tw).abs() < 1e-9);
    }
}

//! Spring-damper on a 1-DOF joint coordinate.
//!
//! Generalized force `Q = Q₀ − k q − c q̇` (N for prismatic, N m for revolute),
//! with preload `Q₀` so that the URDF pose (q = 0) can be a static equilibrium.
//! rapier has no generalized-force API, so `Q` is applied as an
//! equal-and-opposite pair: for a revolute joint a torque `Q a` on the child
//! and `−Q a` on the parent; for a prismatic joint a force `Q a` on the child
//! and `−Q a` on the parent, both at the joint origin, so no other coordinate
//! feels it. Energy `½ k (q − Q₀/k)²` (zero for k = 0).

use super::build::{BuildCx, ElementKind};
use super::*;
use crate::error::Result;
use crate::model::urdf::JointKind;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointAxisKind {
    Linear,
    Angular,
}

pub struct JointSpring {
    pub name: String,
    pub group: Option<String>,
    pub joint: usize,
    pub kind: JointAxisKind,
    pub parent: usize,
    pub child: usize,
    pub k: f64,
    pub c: f64,
    pub preload: f64,
}

impl JointSpring {
    pub fn generalized_force(&self, s: &StateView) -> f64 {
        let j = &s.joints[self.joint];
        self.preload - self.k * j.q[0] - self.c * j.qd[0]
    }
}

/// Applies generalized force `q_force` on a 1-DOF joint as a wrench pair.
pub fn apply_joint_force(
    s: &StateView,
    out: &mut Forces,
    joint: usize,
    kind: JointAxisKind,
    parent: usize,
    child: usize,
    q_force: f64,
) {
    let j = &s.joints[joint];
    let axis = j.frame_w.rotation * DVec3::X;
    match kind {
        JointAxisKind::Angular => {
            out.add_torque(child, axis * q_force);
            out.add_torque(parent, -axis * q_force);
        }
        JointAxisKind::Linear => {
            // The child's joint frame origin: the parent-side origin moved by q along the axis.
            let p = j.frame_w.translation + axis * j.q[0];
            out.add_at_point(s, child, p, axis * q_force);
            out.add_at_point(s, parent, p, -axis * q_force);
        }
    }
}

impl ForceElement for JointSpring {
    crate::force::element_identity!(bodies: [parent, child]);
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        let q = self.generalized_force(s);
        apply_joint_force(s, out, self.joint, self.kind, self.parent, self.child, q);
    }
    fn potential_energy(&self, s: &StateView) -> f64 {
        let q = s.joints[self.joint].q[0];
        // V = ½ k q² − Q₀ q (so that −dV/dq = Q₀ − k q).
        0.5 * self.k * q * q - self.preload * q
    }
    fn outputs(&self) -> Vec<String> {
        vec!["force".into(), "q".into()]
    }
    fn output_units(&self) -> Vec<&'static str> {
        match self.kind {
            JointAxisKind::Linear => vec!["N", "m"],
            JointAxisKind::Angular => vec!["N·m", "rad"],
        }
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        out.extend([self.generalized_force(s), s.joints[self.joint].q[0]]);
    }
}

/// `type = "joint_spring"`: spring-damper on a 1-DOF joint coordinate q,
/// `Q = preload − stiffness·q − damping·q̇` (N or N m, +axis).
#[derive(Clone, Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpringDesc {
    pub joint: String,
    pub stiffness: f64,
    pub damping: f64,
    /// Generalized force at q = 0 (the URDF pose) [N or N m].
    pub preload: f64,
}

impl ElementKind for JointSpring {
    const TYPE: &'static str = "joint_spring";
    type Desc = JointSpringDesc;
    fn build(d: &JointSpringDesc, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>> {
        cx.nonneg_each([("stiffness", d.stiffness), ("damping", d.damping)])?;
        cx.finite("preload", d.preload)?;
        let j = cx.joint(&d.joint)?;
        let mj = &cx.model.joints[j];
        let kind = match mj.kind {
            JointKind::Prismatic => JointAxisKind::Linear,
            JointKind::Revolute | JointKind::Continuous => JointAxisKind::Angular,
            k => {
                return Err(cx.err(format!(
                    "joint '{}' is {}, a joint_spring needs a 1-DOF joint",
                    d.joint,
                    k.name()
                )));
            }
        };
        Ok(Box::new(JointSpring {
            name: cx.name().to_string(),
            group: cx.group(),
            joint: j,
            kind,
            parent: mj.parent_body,
            child: mj.child_body,
            k: d.stiffness,
            c: d.damping,
            preload: d.preload,
        }))
    }
}

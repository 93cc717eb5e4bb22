//! Linear 6-DOF bushing between two link frames (ADAMS BUSHING form).
//!
//! The bushing frame F is fixed to body 1 and, where it coincides at the URDF
//! pose, to body 2. In F₁'s axes: translation `d = R₁ᵀ (p₂ − p₁)`, velocity
//! `ḋ = R₁ᵀ (v₂ − v₁)`, rotation vector `θ` of `R₁ᵀ R₂`, relative angular
//! velocity `ω = R₁ᵀ (ω₂ − ω₁)`. Force on body 2 `F = F₀ − (K d + C ḋ)` at p₂
//! (F₀ a preload in F₁'s axes, zero by default),
//! torque `T = −(K_r θ + C_r ω)` (both rotated to the world); body 1 gets
//! the opposite force at the same point and the opposite torque.
//! Energy `½ dᵀK d − F₀·d + ½ θᵀK_r θ`. Small-deflection law: angles are rotation-vector
//! components, exact for rotation about one bushing axis.

use super::build::{BuildCx, ElementKind};
use super::*;
use crate::error::Result;

pub struct Bushing {
    pub name: String,
    pub group: Option<String>,
    pub body1: usize,
    pub body2: usize,
    /// Bushing frame in body 1 and body 2.
    pub x_b1_f: Pose,
    pub x_b2_f: Pose,
    pub k: DVec3,
    pub c: DVec3,
    pub kr: DVec3,
    pub cr: DVec3,
    /// Preload force on body 2 at zero deflection, F₁ axes [N].
    pub f0: DVec3,
}

impl Bushing {
    /// (d, ḋ, θ, ω) in F₁ axes, and the two frames in the world.
    fn deflection(&self, s: &StateView) -> (DVec3, DVec3, DVec3, DVec3, Pose, Pose) {
        let b1 = &s.bodies[self.body1];
        let b2 = &s.bodies[self.body2];
        let f1 = b1.pose * self.x_b1_f;
        let f2 = b2.pose * self.x_b2_f;
        let r1i = f1.rotation.inverse();
        let d = r1i * (f2.translation - f1.translation);
        let v1 = b1.point_velocity(self.x_b1_f.translation);
        let v2 = b2.point_velocity(self.x_b2_f.translation);
        let dd = r1i * (v2 - v1);
        let th = rotation_vector(r1i * f2.rotation);
        let w = r1i * (b2.angvel - b1.angvel);
        (d, dd, th, w, f1, f2)
    }
}

impl ForceElement for Bushing {
    crate::force::element_identity!(bodies: [body1, body2]);
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        let (d, dd, th, w, f1, f2) = self.deflection(s);
        let f_local = self.f0 - (self.k * d + self.c * dd);
        let t_local = -(self.kr * th + self.cr * w);
        let f = f1.rotation * f_local;
        let t = f1.rotation * t_local;
        out.add_at_point(s, self.body2, f2.translation, f);
        out.add_at_point(s, self.body1, f2.translation, -f);
        out.add_torque(self.body2, t);
        out.add_torque(self.body1, -t);
    }
    fn potential_energy(&self, s: &StateView) -> f64 {
        let (d, _, th, _, _, _) = self.deflection(s);
        0.5 * (self.k * d * d).element_sum() - self.f0.dot(d)
            + 0.5 * (self.kr * th * th).element_sum()
    }
    fn outputs(&self) -> Vec<String> {
        crate::force::output_names("fx fy fz tx ty tz dx dy dz")
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        let (d, dd, th, w, _, _) = self.deflection(s);
        let f = self.f0 - (self.k * d + self.c * dd);
        let t = -(self.kr * th + self.cr * w);
        out.extend([f.x, f.y, f.z, t.x, t.y, t.z, d.x, d.y, d.z]);
    }
}

/// `type = "bushing"`: 6-DOF linear bushing between two link frames.
#[derive(Clone, Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BushingDesc {
    pub link1: String,
    pub link2: String,
    /// Bushing frame origin in `link1`'s frame [m]; at the URDF pose the
    /// frame is attached to `link2` where it coincides (no preload).
    pub origin: [f64; 3],
    /// Bushing frame orientation in `link1`'s frame, roll–pitch–yaw [rad]
    /// (default: `[0, 0, 0]`).
    #[serde(default)]
    pub rpy: Option<[f64; 3]>,
    /// Translational stiffness along the bushing axes [N/m].
    pub stiffness: [f64; 3],
    /// [N s/m]
    pub damping: [f64; 3],
    /// Rotational stiffness about the bushing axes [N m/rad].
    pub rot_stiffness: [f64; 3],
    /// [N m s/rad]
    pub rot_damping: [f64; 3],
    /// Force on `link2` at the URDF pose, in bushing axes [N], so that
    /// a loaded URDF pose is a static equilibrium (default: `[0, 0, 0]`).
    #[serde(default)]
    pub preload: Option<[f64; 3]>,
}

impl ElementKind for Bushing {
    const TYPE: &'static str = "bushing";
    type Desc = BushingDesc;
    fn build(d: &BushingDesc, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>> {
        for x in d.preload.unwrap_or([0.0; 3]) {
            cx.finite("preload", x)?;
        }
        for (k, v) in [
            ("stiffness", d.stiffness),
            ("damping", d.damping),
            ("rot_stiffness", d.rot_stiffness),
            ("rot_damping", d.rot_damping),
        ] {
            for x in v {
                cx.nonneg(k, x)?;
            }
        }
        let (l1, l2) =
            cx.two_links(("link1", d.link1.as_str()), ("link2", d.link2.as_str()), "")?;
        let m = cx.model;
        let x_l1_f = pose_from_xyz_rpy(d.origin, d.rpy.unwrap_or([0.0; 3]));
        let x_b1_f = l1.x_body_link * x_l1_f;
        let x_w_f = m.bodies[l1.body].x_world_body0 * x_b1_f;
        let x_b2_f = m.bodies[l2.body].x_world_body0.inverse() * x_w_f;
        Ok(Box::new(Bushing {
            name: cx.name().to_string(),
            group: cx.group(),
            body1: l1.body,
            body2: l2.body,
            x_b1_f,
            x_b2_f,
            k: DVec3::from_array(d.stiffness),
            c: DVec3::from_array(d.damping),
            kr: DVec3::from_array(d.rot_stiffness),
            cr: DVec3::from_array(d.rot_damping),
            f0: DVec3::from_array(d.preload.unwrap_or([0.0; 3])),
        }))
    }
}

//! Linear point-to-point spring-damper.
//!
//! With `d = p₂ − p₁`, `L = |d|`, `u = d/L`, `L̇ = u·(v₂ − v₁)`:
//! tension `T = k (L − L₀) + c L̇` [N]; force `+T u` on body 1 at p₁ and
//! `−T u` on body 2 at p₂. Energy `½ k (L − L₀)²` [J].
//! Degenerates (L → 0) to no force: keep the attachment points apart.

use super::build::{BuildCx, ElementKind};
use super::*;
use crate::error::Result;

pub struct SpringDamper {
    pub name: String,
    pub group: Option<String>,
    pub a: BodyPoint,
    pub b: BodyPoint,
    /// [N/m]
    pub k: f64,
    /// [N s/m]
    pub c: f64,
    /// Free length [m].
    pub l0: f64,
}

impl SpringDamper {
    /// Length, its rate and the unit vector from point 1 to point 2.
    pub fn kinematics(&self, s: &StateView) -> (f64, f64, DVec3) {
        let d = self.b.world(s) - self.a.world(s);
        let l = d.length();
        if l < 1e-12 {
            return (l, 0.0, DVec3::ZERO);
        }
        let u = d / l;
        let ld = u.dot(self.b.velocity(s) - self.a.velocity(s));
        (l, ld, u)
    }

    pub fn tension(&self, s: &StateView) -> f64 {
        let (l, ld, _) = self.kinematics(s);
        self.k * (l - self.l0) + self.c * ld
    }
}

impl ForceElement for SpringDamper {
    crate::force::element_identity!(bodies: [a.body, b.body]);
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        let (l, ld, u) = self.kinematics(s);
        let t = self.k * (l - self.l0) + self.c * ld;
        let pa = self.a.world(s);
        let pb = self.b.world(s);
        out.add_at_point(s, self.a.body, pa, u * t);
        out.add_at_point(s, self.b.body, pb, -u * t);
    }
    fn potential_energy(&self, s: &StateView) -> f64 {
        let (l, _, _) = self.kinematics(s);
        0.5 * self.k * (l - self.l0).powi(2)
    }
    fn outputs(&self) -> Vec<String> {
        vec!["tension".into(), "length".into(), "deflection".into()]
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        let (l, ld, _) = self.kinematics(s);
        out.extend([self.k * (l - self.l0) + self.c * ld, l, l - self.l0]);
    }
}

/// `type = "spring_damper"`: linear spring-damper along the line between two points.
#[derive(Clone, Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringDamperDesc {
    pub link1: String,
    /// Point in `link1`'s frame [m].
    pub point1: [f64; 3],
    pub link2: String,
    pub point2: [f64; 3],
    /// [N/m]
    pub stiffness: f64,
    /// [N s/m]
    pub damping: f64,
    /// Unstretched length [m]; give this or `preload`.
    #[serde(default)]
    pub free_length: Option<f64>,
    /// Tension [N] at the URDF pose (negative = compression); give this or `free_length`.
    #[serde(default)]
    pub preload: Option<f64>,
}

impl ElementKind for SpringDamper {
    const TYPE: &'static str = "spring_damper";
    type Desc = SpringDamperDesc;
    fn build(d: &SpringDamperDesc, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>> {
        cx.nonneg_each([("stiffness", d.stiffness), ("damping", d.damping)])?;
        let l1 = cx.link(&d.link1)?;
        let l2 = cx.link(&d.link2)?;
        let a = cx.body_point(l1, d.point1);
        let b = cx.body_point(l2, d.point2);
        let len0 = (urdf_point(cx, b) - urdf_point(cx, a)).length();
        let l0 = match (d.free_length, d.preload) {
            (Some(l0), None) => cx.nonneg("free_length", l0)?,
            (None, Some(p)) => {
                cx.finite("preload", p)?;
                if d.stiffness <= 0.0 && p != 0.0 {
                    return Err(cx.err("a preload needs stiffness > 0"));
                }
                if d.stiffness > 0.0 {
                    len0 - p / d.stiffness
                } else {
                    len0
                }
            }
            _ => return Err(cx.err("give exactly one of free_length or preload")),
        };
        if len0 < 1e-9 {
            return Err(
                cx.err("point1 and point2 coincide at the URDF pose; the spring has no direction")
            );
        }
        Ok(Box::new(SpringDamper {
            name: cx.name().to_string(),
            group: cx.group(),
            a,
            b,
            k: d.stiffness,
            c: d.damping,
            l0,
        }))
    }
}

/// World position of a body point at the URDF pose.
fn urdf_point(cx: &BuildCx, p: BodyPoint) -> DVec3 {
    tp(&cx.model.bodies[p.body].x_world_body0, p.p_b)
}

//! Vertical point-contact tyre with lift-off.
//!
//! Deflection `δ = h + R − z_c` (road height h under the wheel centre, unloaded
//! radius R, wheel-centre height z_c), rate `δ̇ = ḣ − ż_c`; vertical force
//! `F_z = max(0, k δ + c δ̇)` for δ > 0, else 0 (no pull), acting upward on the
//! wheel along the vertical through the wheel centre. Energy `½ k δ²` in
//! contact. Road slope and the contact patch are not modelled.

use crate::error::Result;
use crate::force::build::{BuildCx, ElementKind};
use crate::force::*;
use crate::math::*;

pub struct PointTyre {
    pub name: String,
    pub group: Option<String>,
    pub wheel: BodyPoint,
    pub radius: f64,
    pub k: f64,
    pub c: f64,
    /// Excitation slot carrying the road height under this tyre.
    pub slot: usize,
}

impl PointTyre {
    /// (δ, δ̇, F_z).
    pub fn contact(&self, s: &StateView) -> (f64, f64, f64) {
        let c = self.wheel.world(s);
        let v = self.wheel.velocity(s);
        let ex = s.excitation[self.slot];
        let d = ex.z + self.radius - c.z;
        let dd = ex.zd - v.z;
        let fz = if d > 0.0 {
            (self.k * d + self.c * dd).max(0.0)
        } else {
            0.0
        };
        (d, dd, fz)
    }
}

impl ForceElement for PointTyre {
    crate::force::element_identity!(bodies: [wheel.body]);
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        let (_, _, fz) = self.contact(s);
        let c = self.wheel.world(s);
        out.add_at_point(s, self.wheel.body, c, DVec3::new(0.0, 0.0, fz));
    }
    fn potential_energy(&self, s: &StateView) -> f64 {
        let (d, _, _) = self.contact(s);
        if d > 0.0 { 0.5 * self.k * d * d } else { 0.0 }
    }
    fn outputs(&self) -> Vec<String> {
        vec!["fz".into(), "deflection".into(), "road_z".into()]
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        let (d, _, fz) = self.contact(s);
        out.extend([fz, d, s.excitation[self.slot].z]);
    }
    fn excitation_slot(&self) -> Option<usize> {
        Some(self.slot)
    }
}

/// `type = "point_tyre"`: vertical point-contact tyre, `F_z = max(0, k·δ + c·δ̇)`
/// with `δ = road height + radius − wheel-centre height` (lift-off: no pull).
#[derive(Clone, Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointTyreDesc {
    pub wheel: String,
    /// Wheel centre in the wheel link frame [m].
    pub centre: [f64; 3],
    /// Unloaded radius [m].
    pub radius: f64,
    /// [N/m]
    pub stiffness: f64,
    /// [N s/m]
    pub damping: f64,
}

impl ElementKind for PointTyre {
    const TYPE: &'static str = "point_tyre";
    type Desc = PointTyreDesc;
    fn build(d: &PointTyreDesc, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>> {
        cx.nonneg_each([("stiffness", d.stiffness), ("damping", d.damping)])?;
        if !(d.radius > 0.0 && d.radius.is_finite()) {
            return Err(cx.err("radius must be > 0"));
        }
        let lw = cx.moving_link(&d.wheel, "wheel")?;
        let slot = cx.road_slot();
        Ok(Box::new(PointTyre {
            name: cx.name().to_string(),
            group: cx.group(),
            wheel: cx.body_point(lw, d.centre),
            radius: d.radius,
            k: d.stiffness,
            c: d.damping,
            slot,
        }))
    }
}

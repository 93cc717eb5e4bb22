//! Vertical point-contact tyre with lift-off.
//!
//! Deflection `δ = h + R − z_c` (road height h under the wheel centre, unloaded
//! radius R, wheel-centre height z_c), rate `δ̇ = ḣ − ż_c`; vertical force
//! `F_z = max(0, k δ + c δ̇)` for δ > 0, else 0 (no pull), acting upward on the
//! wheel along the vertical through the wheel centre. Energy `½ k δ²` in
//! contact. Road slope and the contact patch are not modelled.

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
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        "point_tyre"
    }
    fn group(&self) -> Option<&str> {
        self.group.as_deref()
    }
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
    fn bodies(&self) -> Vec<usize> {
        vec![self.wheel.body]
    }
    fn excitation_slot(&self) -> Option<usize> {
        Some(self.slot)
    }
}

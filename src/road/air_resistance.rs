//! Air resistance (and optional rolling resistance) on the vehicle body.
//!
//! EV paper eq. 1: `F_a = C_D A u²/21.15` [N] with `u` in km/h, which is
//! `½ ρ C_D A v²` with `ρ = 25.92/21.15 ≈ 1.2255 kg/m³` and `v` in m/s
//! ([`crate::operation::resistance`]); optional rolling resistance
//! `f_r m g` (zero at rest). `v` is the forward (world x) velocity of the
//! application point; the force `−R(v) x̂` acts at that point (the body's
//! centre of pressure; at the centre of mass it also gives the pitch moment
//! `F_a h` about a pitch axis `h` below it, which eq. 3 of the paper leaves
//! out). Left out: wind, lift, side force, the speed dependence of f_r.

use crate::error::Result;
use crate::force::build::{BuildCx, ElementKind};
use crate::force::*;
use crate::math::*;
use crate::operation::resistance::{RoadLoad, RoadLoadSpec};

pub struct AirResistance {
    pub name: String,
    pub group: Option<String>,
    pub at: BodyPoint,
    pub load: RoadLoad,
}

impl AirResistance {
    /// (forward speed [m/s], resistance along −x [N]).
    pub fn resistance(&self, s: &StateView) -> (f64, f64) {
        let v = self.at.velocity(s).x;
        (v, self.load.force_n(v))
    }
}

impl ForceElement for AirResistance {
    crate::force::element_identity!(bodies: [at.body]);
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        let (_, r) = self.resistance(s);
        if r != 0.0 {
            let p = self.at.world(s);
            out.add_at_point(s, self.at.body, p, DVec3::new(-r, 0.0, 0.0));
        }
    }
    fn outputs(&self) -> Vec<String> {
        vec!["force".into(), "speed_kmh".into()]
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        let (v, r) = self.resistance(s);
        out.extend([r, v * 3.6]);
    }
}

/// `type = "air_resistance"`: air (and optional rolling) resistance on a link.
#[derive(Clone, Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirResistanceDesc {
    pub link: String,
    /// Point of action in the link frame [m].
    pub point: [f64; 3],
    pub drag_coefficient: f64,
    pub frontal_area_m2: f64,
    /// [kg/m³] (default 25.92/21.15 ≈ 1.2255, the EV paper's eq. 1).
    #[serde(default)]
    pub air_density_kg_per_m3: Option<f64>,
    /// Rolling resistance coefficient f_r (default 0: none).
    #[serde(default)]
    pub rolling_coefficient: Option<f64>,
    /// Mass of the rolling resistance f_r m g [kg] (default: the model's total mass).
    #[serde(default)]
    pub rolling_mass_kg: Option<f64>,
}

impl AirResistanceDesc {
    /// The road-load law of this description on `model` (errors as `what: …`).
    pub fn road_load(&self, model: &crate::model::Model, what: &str) -> Result<RoadLoad> {
        let spec = RoadLoadSpec {
            drag_coefficient: self.drag_coefficient,
            frontal_area_m2: self.frontal_area_m2,
            air_density_kg_per_m3: self.air_density_kg_per_m3,
            rolling_coefficient: self.rolling_coefficient,
        };
        let mass = self.rolling_mass_kg.unwrap_or(model.total_mass());
        RoadLoad::new(&spec, mass, model.gravity.length())
            .map_err(|e| crate::error::Error::input(&model.path, format!("{what}: {e}")))
    }
}

impl ElementKind for AirResistance {
    const TYPE: &'static str = "air_resistance";
    type Desc = AirResistanceDesc;
    fn build(d: &AirResistanceDesc, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>> {
        let lf = cx.moving_link(&d.link, "link")?;
        Ok(Box::new(AirResistance {
            name: cx.name().to_string(),
            group: cx.group(),
            at: cx.body_point(lf, d.point),
            load: d.road_load(cx.model, cx.what())?,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::operation::resistance::{RoadLoadSpec, air_drag_paper_n};

    #[test]
    fn drag_is_the_paper_formula() {
        let spec = RoadLoadSpec {
            drag_coefficient: 0.32,
            frontal_area_m2: 2.1,
            air_density_kg_per_m3: None,
            rolling_coefficient: None,
        };
        let e = AirResistance {
            name: "a".into(),
            group: None,
            at: BodyPoint {
                body: 1,
                p_b: DVec3::new(0.0, 0.0, 0.5),
            },
            load: RoadLoad::new(&spec, 1343.0, 9.81).unwrap(),
        };
        let st = [
            BodyState::GROUND,
            BodyState {
                pose: Pose::IDENTITY,
                linvel: DVec3::new(65.0 / 3.6, 0.0, 0.0),
                angvel: DVec3::ZERO,
            },
        ];
        let s = StateView::new(0.0, &st, &[], &[], &[]);
        let mut f = Forces::new(2);
        e.add_forces(&s, &mut f);
        let fa = air_drag_paper_n(0.32, 2.1, 65.0);
        assert!((f.f[1].x + fa).abs() < 1e-9 * fa, "{} vs {fa}", f.f[1].x);
        // Applied 0.5 m above the centre of mass: pitch moment −0.5 F_a about y.
        assert!((f.tau[1].y + 0.5 * fa).abs() < 1e-9 * fa);
    }
}

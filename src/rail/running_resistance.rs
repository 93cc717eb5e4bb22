//! Running resistance of the simulated car as a longitudinal force on the
//! car body: [`crate::rail::ResistanceSpec::car_resistance_force_n`] at the
//! car body's speed along the track, along world x at the given point.
//!
//! Scaling to one car (see [`crate::rail::resistance`]): the reference
//! paper's train formula W_v (Appendix I, 4M2T) is split per car — the
//! mass-proportional terms with the simulated car's own mass and
//! coefficients (motor car 35 t: 1.65 + 0.0247 v), the aerodynamic term
//! (0.028 + 0.0078 (N − 1)) v² equally over the N = 6 cars — and the 49 N/t
//! starting resistance of the car's mass fades linearly into it by
//! `starting_fade_speed_kmh`. The neighbouring cars' coupler forces are not
//! modelled: the motor car runs alone with its own share.
//!
//! Speed: v = ẋ of the point (+ V_rig on a rolling rig). Left out: grade,
//! curve and tunnel resistance.

use crate::error::Result;
use crate::force::build::{BuildCx, ElementKind};
use crate::force::*;
use crate::math::*;
use crate::rail::ResistanceSpec;
use crate::rail::vehicle::{rail_err, railway, rig_speed};
use serde::Deserialize;

pub struct RunningResistance {
    pub name: String,
    pub group: Option<String>,
    pub at: BodyPoint,
    pub spec: ResistanceSpec,
    /// Rolling-rig speed [m/s].
    pub rig_speed: f64,
}

impl RunningResistance {
    /// (speed [m/s], force along x [N]).
    pub fn force(&self, s: &StateView) -> (f64, f64) {
        let v = self.at.velocity(s).x + self.rig_speed;
        (v, self.spec.car_resistance_force_n(v))
    }
}

impl ForceElement for RunningResistance {
    crate::force::element_identity!(bodies: [at.body]);
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        let (_, f) = self.force(s);
        let p = self.at.world(s);
        out.add_at_point(s, self.at.body, p, DVec3::new(f, 0.0, 0.0));
    }
    fn outputs(&self) -> Vec<String> {
        vec!["force".into(), "speed".into()]
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        let (v, f) = self.force(s);
        out.extend([f, v]);
    }
}
/// `type = "running_resistance"`: `[railway.resistance]` on the car body.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunningResistanceDesc {
    /// Car-body link.
    pub link: String,
    /// Point of application in the link frame [m].
    pub point: [f64; 3],
}

impl ElementKind for RunningResistance {
    const TYPE: &'static str = "running_resistance";
    type Desc = RunningResistanceDesc;
    fn build(d: &RunningResistanceDesc, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>> {
        let (model, what) = (cx.model, cx.what());
        let r = railway(model, what)?;
        let spec = r
            .resistance
            .clone()
            .ok_or_else(|| cx.err("running_resistance needs [railway.resistance]"))?;
        spec.validate().map_err(|e| rail_err(model, what, e))?;
        let lf = cx.moving_link(&d.link, "car body")?;
        Ok(Box::new(RunningResistance {
            name: cx.name().to_string(),
            group: cx.group(),
            at: cx.body_point(lf, d.point),
            spec,
            rig_speed: rig_speed(r),
        }))
    }
}

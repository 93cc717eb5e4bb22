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

use crate::force::*;
use crate::math::*;
use crate::rail::ResistanceSpec;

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
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        "running_resistance"
    }
    fn group(&self) -> Option<&str> {
        self.group.as_deref()
    }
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
    fn bodies(&self) -> Vec<usize> {
        vec![self.at.body]
    }
}

//! Force or torque driven by a named input: `F = u · n` [N] at a point, or
//! `T = u · n` [N m], with `u` the input's current value and `n` a unit
//! world direction; or a motor torque pair `±u · n` on rotor and stator with
//! `n` fixed in the stator's frame. Used by FRF/linearization inputs and
//! scenario excitation.

use super::*;

pub struct InputForce {
    pub name: String,
    pub input: usize,
    pub at: BodyPoint,
    pub direction: DVec3,
    pub torque: bool,
    /// For a motor torque: the stator body (reaction) and the axis in its frame.
    pub reaction: Option<(usize, DVec3)>,
}

impl ForceElement for InputForce {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        if self.torque {
            "input_torque"
        } else {
            "input_force"
        }
    }
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        let u = s.inputs[self.input];
        if u == 0.0 {
            return;
        }
        if let Some((stator, axis_b)) = self.reaction {
            let n = s.bodies[stator].pose.rotation * axis_b;
            out.add_torque(self.at.body, n * u);
            out.add_torque(stator, -n * u);
        } else if self.torque {
            out.add_torque(self.at.body, self.direction * u);
        } else {
            let p = self.at.world(s);
            out.add_at_point(s, self.at.body, p, self.direction * u);
        }
    }
    fn bodies(&self) -> Vec<usize> {
        match self.reaction {
            Some((stator, _)) => vec![self.at.body, stator],
            None => vec![self.at.body],
        }
    }
}

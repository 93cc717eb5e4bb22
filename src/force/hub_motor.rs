//! Hub motor: the electric drive's air-gap torque between stator and rotor.
//!
//! `T` [N m] from the drive ([`crate::drive::hub::HubDrive`]) acts on the
//! rotor about the spin axis `a` (fixed to the stator; positive drives the
//! rotor forward about `a`) and its reaction `−T a` on the stator, so the
//! drive torque of the EV paper's eq. 8 (`T_ei − F_xi r_w = I_i ω̇_i`) spins
//! the wheel and its reaction loads the wheel carrier and, through the
//! suspension, the body. The demand `T*` is the value of a named `signal`
//! input (written by the `[driver]` or a scenario excitation). Per step the
//! element hands the drive the rotor's mechanical angle relative to the
//! stator at the step start, `θ_m` (integrated from `ω_m`), and the relative
//! speed `ω_m = (ω_r − ω_s)·a` (held over the step).
//!
//! Left out here (drive matters): torque ripple, losses and electromagnetic
//! forces other than the torque (unbalanced magnetic pull belongs to an
//! air-gap element).

use super::*;
use crate::drive::hub::HubDrive;

pub struct HubMotor {
    pub name: String,
    pub group: Option<String>,
    pub stator: usize,
    pub rotor: usize,
    /// Spin axis in the stator body frame (unit).
    pub axis_s: DVec3,
    /// Index of the torque-demand input.
    pub demand: usize,
    pub drive: Box<dyn HubDrive>,
    /// Rotor angle relative to the stator [rad] (integrated).
    pub theta_m: f64,
}

impl HubMotor {
    fn axis(&self, s: &StateView) -> DVec3 {
        s.bodies[self.stator].pose.rotation * self.axis_s
    }
    /// Relative spin speed ω_m [rad/s].
    pub fn omega_m(&self, s: &StateView) -> f64 {
        (s.bodies[self.rotor].angvel - s.bodies[self.stator].angvel).dot(self.axis(s))
    }
    /// Torque on the rotor [N m] at the present state.
    pub fn torque(&self, s: &StateView) -> f64 {
        self.drive.torque(s.inputs[self.demand])
    }
}

impl ForceElement for HubMotor {
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        "hub_motor"
    }
    fn group(&self) -> Option<&str> {
        self.group.as_deref()
    }
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        let t = self.torque(s);
        if t == 0.0 {
            return;
        }
        let a = self.axis(s);
        out.add_torque(self.rotor, a * t);
        out.add_torque(self.stator, -a * t);
    }
    fn outputs(&self) -> Vec<String> {
        let mut v: Vec<String> = [
            "torque",
            "demand",
            "omega_m",
            "speed_rpm",
            "theta_m",
            "power",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        v.extend(self.drive.outputs());
        v
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        let t = self.torque(s);
        let w = self.omega_m(s);
        out.extend([
            t,
            s.inputs[self.demand],
            w,
            w * 60.0 / std::f64::consts::TAU,
            self.theta_m,
            t * w,
        ]);
        self.drive.eval_outputs(out);
    }
    fn advance(&mut self, s: &StateView, dt: f64) {
        let w = self.omega_m(s);
        self.drive
            .advance(dt, self.theta_m, w, s.inputs[self.demand]);
        if w.is_finite() {
            self.theta_m += w * dt;
        }
    }
    fn bodies(&self) -> Vec<usize> {
        vec![self.stator, self.rotor]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drive::hub::IdealLag;

    #[test]
    fn torque_pair_on_rotor_and_stator_and_angle() {
        let mut m = HubMotor {
            name: "m".into(),
            group: None,
            stator: 1,
            rotor: 2,
            axis_s: DVec3::Y,
            demand: 0,
            drive: Box::new(IdealLag::new(0.0, None).unwrap()),
            theta_m: 0.0,
        };
        let st = [
            BodyState::GROUND,
            BodyState {
                pose: Pose::from_rotation(DQuat::from_rotation_y(0.1)),
                linvel: DVec3::ZERO,
                angvel: DVec3::new(0.0, 1.0, 0.0),
            },
            BodyState {
                pose: Pose::IDENTITY,
                linvel: DVec3::ZERO,
                angvel: DVec3::new(0.0, 21.0, 0.0),
            },
        ];
        let inputs = [120.0];
        let s = StateView {
            t: 0.0,
            bodies: &st,
            joints: &[],
            excitation: &[],
            inputs: &inputs,
        };
        let mut f = Forces::new(3);
        m.add_forces(&s, &mut f);
        assert!((f.tau[2] - DVec3::new(0.0, 120.0, 0.0)).length() < 1e-12);
        assert!((f.tau[1] + f.tau[2]).length() < 1e-12);
        assert!((m.omega_m(&s) - 20.0).abs() < 1e-12);
        m.advance(&s, 0.01);
        assert!((m.theta_m - 0.2).abs() < 1e-12);
        let mut out = Vec::new();
        m.eval_outputs(&s, &mut out);
        assert_eq!(out.len(), m.outputs().len());
        assert!((out[5] - 120.0 * 20.0).abs() < 1e-9);
    }
}

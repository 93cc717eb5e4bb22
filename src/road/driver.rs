//! The longitudinal driver of a vehicle model (`[driver]`): once per step,
//! before the force elements advance, it reads the vehicle speed and writes
//! wheel torque demands into `signal` inputs.
//!
//! Per step at time t: measured speed `v` = world-x velocity of the centre of
//! mass of `speed_link`'s body; [`crate::operation::profile::Driver`] gives
//! the target `v*(t)` and the force demand
//! `F = m a* + R(v*) + k_p e + k_i ∫e dt` (clamped), `e = v* − v`; each of
//! the `n` torque inputs receives `T* = F r / n` [N m] (equal split, r =
//! `wheel_radius_m`); an optional input receives `v*` [m/s] (the measured speed
//! while coasting). The demands are
//! held over the step; the hub motors (`hub_motor` elements) read them in
//! their `advance`. `R` is the road load of the `air_resistance` element
//! named by `road_load_from` (none if not given). In coast the demand is 0.
//!
//! Left out: traction control, torque vectoring, driver delay.

use crate::force::BodyState;
use crate::operation::profile::{
    Driver, LongitudinalDemand, SpeedController, SpeedProfile, SpeedTarget,
};

/// The driver of a world (see the module doc).
pub struct VehicleDriver {
    pub driver: Driver,
    /// Body whose x velocity is measured.
    pub speed_body: usize,
    /// Inputs receiving the wheel torque demands.
    pub torque_inputs: Vec<usize>,
    /// Input receiving the target speed.
    pub target_input: Option<usize>,
    pub wheel_radius: f64,
    /// Demand of the last update.
    pub last: Option<LongitudinalDemand>,
}

impl VehicleDriver {
    pub fn new(
        profile: SpeedProfile,
        controller: SpeedController,
        speed_body: usize,
        torque_inputs: Vec<usize>,
        target_input: Option<usize>,
        wheel_radius: f64,
    ) -> Self {
        VehicleDriver {
            driver: Driver {
                profile,
                controller,
            },
            speed_body,
            torque_inputs,
            target_input,
            wheel_radius,
            last: None,
        }
    }

    /// Updates the demands for the step `[t, t + dt]` from the body states.
    pub fn update(&mut self, t: f64, dt: f64, states: &[BodyState], inputs: &mut [f64]) {
        let v = states[self.speed_body].linvel.x;
        let d = self.driver.update(t, dt, v);
        let n = self.torque_inputs.len().max(1) as f64;
        let torque = d.force_n * self.wheel_radius / n;
        for &k in &self.torque_inputs {
            inputs[k] = torque;
        }
        if let Some(k) = self.target_input {
            inputs[k] = match d.target {
                SpeedTarget::Track { speed_mps, .. } => speed_mps,
                SpeedTarget::Coast => v,
            };
        }
        self.last = Some(d);
    }
}

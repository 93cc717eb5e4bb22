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

use crate::error::{Error, Result};
use crate::force::{BodyState, Controller};
use crate::math::*;
use crate::model::Model;
use crate::operation::profile::{
    Driver, LongitudinalDemand, SpeedController, SpeedProfile, SpeedTarget,
};
use crate::road::air_resistance::AirResistance;
use crate::road::magic_formula::MagicFormulaTyre;
use crate::world::World;
use serde::Deserialize;

/// `[driver]`: target speed profile + PI speed controller with feed-forward
/// ([`crate::operation::profile`]).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriverDesc {
    /// Link whose forward (world x) velocity is the measured vehicle speed.
    pub speed_link: String,
    /// Target speed profile (`launch`, `constant`, `sequence`).
    pub profile: crate::operation::profile::SpeedProfileSpec,
    /// PI gains and force limits.
    pub controller: crate::operation::profile::SpeedControllerSpec,
    /// Translational mass of the feed-forward `m a*` [kg] (vehicle mass plus
    /// the rotating inertia as Σ I/r²).
    pub mass_kg: f64,
    /// Name of an `air_resistance` element whose road load enters the
    /// feed-forward (default: none, the integrator takes it up).
    #[serde(default)]
    pub road_load_from: Option<String>,
    /// Radius converting the force demand into wheel torque, T = F r / n [m].
    pub wheel_radius_m: f64,
    /// `signal` inputs receiving the torque demand of each driven wheel [N m]
    /// (the force demand is split equally).
    pub torque_inputs: Vec<String>,
    /// `signal` input receiving the target speed [m/s] (default: none).
    #[serde(default)]
    pub target_speed_input: Option<String>,
}

/// The driver of a world (see the module doc).
#[derive(Clone)]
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

impl Controller for VehicleDriver {
    fn name(&self) -> &str {
        "driver"
    }
    fn update(&mut self, t: f64, dt: f64, states: &[BodyState], inputs: &mut [f64]) {
        VehicleDriver::update(self, t, dt, states, inputs);
    }
    fn save_internal(&self) -> crate::force::Snapshot {
        crate::force::snapshot(self)
    }
    fn restore_internal(&mut self, s: &crate::force::Snapshot) {
        crate::force::restore(self, s)
    }
}

/// The `[driver]` of a model, if it has one (registered in
/// [`crate::force::registry::CONTROLLERS`]).
pub fn build(model: &Model) -> Result<Option<Box<dyn Controller>>> {
    use crate::force::build::{Bound, check, signal_input};
    let Some(dd) = &model.desc.driver else {
        return Ok(None);
    };
    let what = "[driver]";
    let bad = |msg: String| Error::input(&model.path, format!("{what}: {msg}"));
    let lf = model.resolve_link(&dd.speed_link, &format!("{what} speed_link"))?;
    if lf.body == 0 {
        return Err(bad("speed_link cannot be the ground".into()));
    }
    let profile = SpeedProfile::new(&dd.profile).map_err(|e| bad(e.to_string()))?;
    let load = match &dd.road_load_from {
        None => crate::operation::resistance::RoadLoad::none(),
        Some(n) => match model
            .desc
            .elements
            .get(n)
            .and_then(|e| e.get::<AirResistance>())
        {
            Some(e) => e.road_load(model, what)?,
            None => {
                return Err(bad(format!(
                    "road_load_from = '{n}' must name an air_resistance element"
                )));
            }
        },
    };
    let mass = check(model, what, "mass_kg", dd.mass_kg, Bound::Positive)?;
    let controller =
        SpeedController::new(&dd.controller, mass, load).map_err(|e| bad(e.to_string()))?;
    let r = check(
        model,
        what,
        "wheel_radius_m",
        dd.wheel_radius_m,
        Bound::Positive,
    )?;
    if dd.torque_inputs.is_empty() {
        return Err(bad(
            "torque_inputs is empty: name at least one signal input".into(),
        ));
    }
    let torque_inputs = dd
        .torque_inputs
        .iter()
        .map(|n| signal_input(model, what, "torque_inputs", n))
        .collect::<Result<Vec<_>>>()?;
    let target = match &dd.target_speed_input {
        Some(n) => Some(signal_input(model, what, "target_speed_input", n)?),
        None => None,
    };
    Ok(Some(Box::new(VehicleDriver::new(
        profile,
        controller,
        lf.body,
        torque_inputs,
        target,
        r,
    ))))
}

/// Rolling start of a road vehicle (registered in
/// [`crate::force::registry::START_HOOKS`]): when the `[driver]` profile
/// starts at a speed V > 0, every body moves at V along world x and every
/// `magic_formula` tyre's wheel spins at V / r_e about its axle (r_e: the
/// tyre's `rolling_radius`), so the tyres start without slip. No-op without
/// a driver or at V = 0.
pub fn rolling_start(w: &mut World) -> Result<()> {
    let model = w.model.clone();
    let Some(dd) = &model.desc.driver else {
        return Ok(());
    };
    let v0 = SpeedProfile::new(&dd.profile)
        .map_err(|e| Error::input(&model.path, format!("[driver]: {e}")))?
        .initial_speed_mps();
    if v0 == 0.0 {
        return Ok(());
    }
    let mut spin: Vec<Option<(DVec3, DVec3)>> = vec![None; model.bodies.len()];
    for (name, e) in &model.desc.elements {
        let Some(d) = e.get::<MagicFormulaTyre>() else {
            continue;
        };
        let what = format!("elements.{name}");
        let (body, axle, c) = w.wheel_axis(&d.wheel, d.axle, d.centre, &what)?;
        spin[body] = Some((axle * (v0 / d.rolling_radius), c));
    }
    w.set_rolling_velocities(v0, &spin)
}

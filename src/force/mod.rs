//! Force elements: one small interface, one element per file.
//!
//! An element reads the current state through a [`StateView`] and *adds*
//! wrenches to [`Forces`]; evaluation has no side effects, so linearization can
//! probe it at perturbed states. Elements with internal dynamics (tyre
//! relaxation, drive currents) advance them in [`ForceElement::advance`],
//! called once per step before evaluation. Stored energy is reported where it
//! exists so energy balances can be checked.
//!
//! Forces are world-frame vectors applied at a body's centre of mass with a
//! torque about it; [`Forces::add_at_point`] converts a force at a point.

pub mod build;
pub mod bushing;
pub mod input_force;
pub mod joint_spring;
pub mod registry;
pub mod spring_damper;

use crate::math::*;

/// Kinematic state of one body (frame at the centre of mass).
#[derive(Clone, Copy, Debug)]
pub struct BodyState {
    pub pose: Pose,
    /// Velocity of the centre of mass [m/s, world].
    pub linvel: DVec3,
    /// Angular velocity [rad/s, world].
    pub angvel: DVec3,
}

impl BodyState {
    pub const GROUND: BodyState = BodyState {
        pose: Pose::IDENTITY,
        linvel: DVec3::ZERO,
        angvel: DVec3::ZERO,
    };

    /// World position of a point given in the body frame.
    pub fn point(&self, p_b: DVec3) -> DVec3 {
        tp(&self.pose, p_b)
    }

    /// World velocity of a point given in the body frame.
    pub fn point_velocity(&self, p_b: DVec3) -> DVec3 {
        self.linvel + self.angvel.cross(self.pose.rotation * p_b)
    }
}

/// State of a multibody joint.
#[derive(Clone, Copy, Debug)]
pub struct JointState {
    /// Coordinates (1 used for revolute/prismatic; 3 for planar x, y, θ and
    /// spherical rotation components).
    pub q: [f64; 3],
    pub qd: [f64; 3],
    /// Joint frame attached to the parent body, in the world.
    pub frame_w: Pose,
}

/// External excitation seen by an element slot: a value and its rate
/// (e.g. road height [m] and its time derivative [m/s] under a tyre).
#[derive(Clone, Copy, Debug, Default)]
pub struct Excitation {
    pub z: f64,
    pub zd: f64,
}

/// Everything an element may read.
pub struct StateView<'a> {
    pub t: f64,
    pub bodies: &'a [BodyState],
    pub joints: &'a [JointState],
    /// Per-slot excitation (road under each tyre, …).
    pub excitation: &'a [Excitation],
    /// Named input values (see `[inputs]`), e.g. an applied force [N].
    pub inputs: &'a [f64],
}

impl<'a> StateView<'a> {
    /// A view of the given state parts.
    pub(crate) fn new(
        t: f64,
        bodies: &'a [BodyState],
        joints: &'a [JointState],
        excitation: &'a [Excitation],
        inputs: &'a [f64],
    ) -> Self {
        StateView {
            t,
            bodies,
            joints,
            excitation,
            inputs,
        }
    }
}

/// Accumulated wrenches per body (world axes, about the centre of mass).
#[derive(Clone, Debug)]
pub struct Forces {
    pub f: Vec<DVec3>,
    pub tau: Vec<DVec3>,
}

impl Forces {
    pub fn new(n_bodies: usize) -> Self {
        Forces {
            f: vec![DVec3::ZERO; n_bodies],
            tau: vec![DVec3::ZERO; n_bodies],
        }
    }

    pub fn clear(&mut self) {
        self.f.fill(DVec3::ZERO);
        self.tau.fill(DVec3::ZERO);
    }

    /// Adds force `f` [N, world] acting at world point `p_w` on `body`.
    pub fn add_at_point(&mut self, s: &StateView, body: usize, p_w: DVec3, f: DVec3) {
        let c = s.bodies[body].pose.translation;
        self.f[body] += f;
        self.tau[body] += (p_w - c).cross(f);
    }

    /// Adds a pure torque [N m, world].
    pub fn add_torque(&mut self, body: usize, tau: DVec3) {
        self.tau[body] += tau;
    }
}

/// The force-element interface.
pub trait ForceElement: Send + Sync {
    fn name(&self) -> &str;
    fn type_name(&self) -> &'static str;
    /// Group for `[switches]`.
    fn group(&self) -> Option<&str> {
        None
    }
    /// Adds (never overwrites) this element's forces for the current state.
    fn add_forces(&self, s: &StateView, out: &mut Forces);
    /// Stored energy [J]; zero for non-conservative elements.
    fn potential_energy(&self, _s: &StateView) -> f64 {
        0.0
    }
    /// Names of the output channels (for sensors and recordings).
    fn outputs(&self) -> Vec<String> {
        Vec::new()
    }
    /// Units of the output channels, in the order of [`Self::outputs`]
    /// (SI, `1` for dimensionless); an element whose output names do not
    /// say their unit by the convention of [`crate::sensor::unit_by_name`]
    /// declares them here. Empty: by that convention.
    fn output_units(&self) -> Vec<&'static str> {
        Vec::new()
    }
    /// Values of the output channels, in the order of [`Self::outputs`].
    fn eval_outputs(&self, _s: &StateView, _out: &mut Vec<f64>) {}
    /// Advances internal states over one step `dt` from the current state.
    fn advance(&mut self, _s: &StateView, _dt: f64) {}
    /// Bodies this element acts on (for diagnostics).
    fn bodies(&self) -> Vec<usize>;
    /// Excitation slots this element reads (e.g. the tyre's road slot).
    fn excitation_slot(&self) -> Option<usize> {
        None
    }
    /// Called once when the run's reference state is fixed (after the static
    /// equilibrium, before initial offsets; see [`crate::sim::prepare`]):
    /// elements that measure from the start state capture it here.
    fn set_reference(&mut self, _s: &StateView) {}
    /// Snapshot of the internal state (drive currents and PWM events, tyre
    /// relaxation, contact anchors, …), saved with the world
    /// ([`crate::world::World::save_full_state`]); `None` for an element
    /// without internal state.
    fn save_internal(&self) -> Option<Snapshot> {
        None
    }
    /// Restores a snapshot taken by [`Self::save_internal`] of this element.
    fn restore_internal(&mut self, _s: &Snapshot) {}
    /// A condition that must stop the simulation (e.g. rotor–stator contact),
    /// found by the last [`Self::advance`]; the step fails with this message.
    fn failure(&self) -> Option<String> {
        None
    }
}

/// The `name`, `type_name` (the kind's [`build::ElementKind::TYPE`]) and
/// `group` methods of an element with `name` and `group` fields; with
/// `bodies: [a, b.body, …]` also `bodies` from those fields.
macro_rules! element_identity {
    () => {
        fn name(&self) -> &str {
            &self.name
        }
        fn type_name(&self) -> &'static str {
            <Self as $crate::force::build::ElementKind>::TYPE
        }
        fn group(&self) -> Option<&str> {
            self.group.as_deref()
        }
    };
    (bodies: [$($($field:ident).+),+]) => {
        $crate::force::element_identity!();
        fn bodies(&self) -> Vec<usize> {
            vec![$(self.$($field).+),+]
        }
    };
}
pub(crate) use element_identity;

/// Output channel names, given separated by spaces, as owned strings (for
/// [`ForceElement::outputs`]).
pub(crate) fn output_names(names: &str) -> Vec<String> {
    names.split_whitespace().map(str::to_string).collect()
}

/// A controller: once per step, before the elements advance, it reads the
/// body states and writes named inputs (a driver's torque demands). Built
/// from its description section through [`registry::CONTROLLERS`].
pub trait Controller: Send + Sync {
    fn name(&self) -> &str;
    /// Writes the inputs of the step `[t, t + dt]`.
    fn update(&mut self, t: f64, dt: f64, bodies: &[BodyState], inputs: &mut [f64]);
    /// Snapshot of the internal state (profile position, integrators).
    fn save_internal(&self) -> Snapshot;
    /// Restores a snapshot taken by [`Self::save_internal`].
    fn restore_internal(&mut self, s: &Snapshot);
}

/// An opaque snapshot of an element's or a controller's internal state.
pub type Snapshot = Box<dyn std::any::Any + Send + Sync>;

/// The snapshot of a cloneable state, and its restore.
pub fn snapshot<T: Clone + Send + Sync + 'static>(x: &T) -> Snapshot {
    Box::new(x.clone())
}

/// Restores `x` from a [`snapshot`] of the same type.
pub fn restore<T: Clone + 'static>(x: &mut T, s: &Snapshot) {
    *x = s
        .downcast_ref::<T>()
        .expect("a snapshot of this element")
        .clone();
}

/// A point fixed on a body, in the body frame.
#[derive(Clone, Copy, Debug)]
pub struct BodyPoint {
    pub body: usize,
    pub p_b: DVec3,
}

impl BodyPoint {
    pub fn world(&self, s: &StateView) -> DVec3 {
        s.bodies[self.body].point(self.p_b)
    }
    pub fn velocity(&self, s: &StateView) -> DVec3 {
        s.bodies[self.body].point_velocity(self.p_b)
    }
}

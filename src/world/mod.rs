//! The mutable world: rapier sets built from a [`Model`], element instances,
//! excitation and inputs, stepping, and a generalized-coordinate view of the
//! state used by equilibrium and linearization.
//!
//! Per step: controllers (a driver, …) write their inputs → element
//! internal states advance → elements evaluate from the
//! current state → wrenches are applied to the rapier bodies → rapier steps
//! (symplectic Euler) → the state view is refreshed.
//!
//! rapier settings that would falsify vibration results are turned off here:
//! no sleeping (`can_sleep(false)`), zero default multibody joint damping
//! (rapier puts 0.1 on every free angular DOF), zero linear/angular body
//! damping, no colliders (so no contacts and nothing for CCD to do), explicit
//! forces only (no implicit joint springs, which add numerical damping).
//!
//! Generalized coordinates: the DOFs are grouped in blocks — one per rapier
//! multibody (its generalized velocity vector, a free root first) and one
//! 6-DOF block per free rigid body (COM linear velocity, angular velocity, both
//! in world axes). A position perturbation is a tangent displacement in the
//! same layout (rapier's `apply_displacements`; for free bodies translation
//! plus a world-frame rotation vector).

mod assemble;
pub mod constraints;
pub mod equilibrium;
mod rolling;
mod snapshot;
pub mod state;

use crate::error::{Error, Result};
use crate::force::{
    BodyState, Controller, Excitation, ForceElement, Forces, JointState, StateView,
};
use crate::math::*;
use crate::model::Model;
use rapier3d_f64::na::{DMatrix, DVector};
use rapier3d_f64::prelude::*;
use std::sync::Arc;

pub use assemble::{InputKind, InputSpec, LoopInfo};
pub use snapshot::FullState;

/// How a body's motion is represented.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyDyn {
    /// Ground or welded: does not move.
    Static,
    /// A free rigid body: its own 6-DOF block.
    Free { block: usize },
    /// A link of a multibody.
    Link { block: usize, link: usize },
}

/// A block of generalized coordinates.
#[derive(Clone, Copy, Debug)]
pub enum BlockKind {
    Multibody(MultibodyIndex),
    Free(usize),
}

#[derive(Clone, Copy, Debug)]
pub struct Block {
    pub kind: BlockKind,
    pub offset: usize,
    pub ndofs: usize,
}

/// The simulated world.
pub struct World {
    pub model: Arc<Model>,
    pub phys: PhysicsWorld,
    pub handles: Vec<RigidBodyHandle>,
    pub dynamics: Vec<BodyDyn>,
    pub blocks: Vec<Block>,
    pub ndofs: usize,
    /// Per model joint: (block, link id in the multibody, DOF offset in the block).
    pub joint_dofs: Vec<(usize, usize, usize)>,
    pub elements: Vec<Box<dyn ForceElement>>,
    pub enabled: Vec<bool>,
    pub inputs: Vec<InputSpec>,
    pub input_values: Vec<f64>,
    pub input_rates: Vec<f64>,
    /// Excitation slots (one per tyre); `road` fills them each step.
    pub excitation: Vec<Excitation>,
    pub road: assemble::RoadState,
    pub road_enabled: bool,
    /// Controllers writing inputs before each step (a `[driver]`, …).
    pub controllers: Vec<Box<dyn Controller>>,
    pub loops: Vec<LoopInfo>,
    /// Free bodies whose centre of mass is driven along a direction by a
    /// prescribed-motion input with free other DOF: (input, body, direction,
    /// base position of the centre of mass along it).
    pub prescribed_free: Vec<(usize, usize, DVec3, f64)>,
    /// Free bodies currently driven kinematically by a prescribed-motion
    /// input: (input index, body, direction, base pose).
    pub prescribed: Vec<(usize, usize, DVec3, Pose)>,
    pub t: f64,
    pub dt: f64,
    pub(crate) states: Vec<BodyState>,
    pub(crate) jstates: Vec<JointState>,
    pub(crate) forces: Forces,
}

impl World {
    /// Assembles the rapier world for a model at its URDF pose.
    pub fn new(model: Arc<Model>) -> Result<World> {
        assemble::assemble(model)
    }

    /// Current simulation time [s].
    pub fn time(&self) -> f64 {
        self.t
    }

    /// State of every body (index 0 is the ground).
    pub fn body_states(&self) -> &[BodyState] {
        &self.states
    }

    /// State of every multibody joint.
    pub fn joint_states(&self) -> &[JointState] {
        &self.jstates
    }

    /// A view for evaluating elements at the current state.
    pub fn view(&self) -> StateView<'_> {
        StateView {
            t: self.t,
            bodies: &self.states,
            joints: &self.jstates,
            excitation: &self.excitation,
            inputs: &self.input_values,
        }
    }

    /// The elements (mutable) and their switches, beside a view of the
    /// current state.
    fn elements_and_view(&mut self) -> (&mut [Box<dyn ForceElement>], &[bool], StateView<'_>) {
        let s = StateView::new(
            self.t,
            &self.states,
            &self.jstates,
            &self.excitation,
            &self.input_values,
        );
        (&mut self.elements, &self.enabled, s)
    }

    /// Recomputes body and joint states from rapier.
    pub fn refresh(&mut self) {
        let bodies = &self.phys.bodies;
        let mbs = &self.phys.multibody_joints;
        for (b, d) in self.dynamics.iter().enumerate() {
            let rb = &bodies[self.handles[b]];
            self.states[b] = match *d {
                BodyDyn::Static => BodyState {
                    pose: *rb.position(),
                    linvel: DVec3::ZERO,
                    angvel: DVec3::ZERO,
                },
                BodyDyn::Free { .. } => BodyState {
                    pose: *rb.position(),
                    linvel: rb.linvel(),
                    angvel: rb.angvel(),
                },
                BodyDyn::Link { block, link } => {
                    let BlockKind::Multibody(mi) = self.blocks[block].kind else {
                        unreachable!()
                    };
                    let mb = mbs.get_multibody(mi).expect("multibody exists");
                    // Twist J v, column by column (as nalgebra's product,
                    // without allocating its result); J is 6 × ndofs,
                    // column-major.
                    let j = mb.body_jacobian(link).as_slice();
                    let v = mb.generalized_velocity();
                    let mut tw = [0.0; 6];
                    for (jc, &vc) in j.chunks_exact(6).zip(v.iter()) {
                        for (t, &jrc) in tw.iter_mut().zip(jc) {
                            *t += jrc * vc;
                        }
                    }
                    BodyState {
                        pose: *rb.position(),
                        linvel: DVec3::new(tw[0], tw[1], tw[2]),
                        angvel: DVec3::new(tw[3], tw[4], tw[5]),
                    }
                }
            };
        }
        for (k, mj) in self.model.joints.iter().enumerate() {
            let (block, link, off) = self.joint_dofs[k];
            let BlockKind::Multibody(mi) = self.blocks[block].kind else {
                unreachable!()
            };
            let mb = mbs.get_multibody(mi).expect("multibody exists");
            let l = mb.link(link).expect("link exists");
            let c = l.joint().coords();
            let v = mb.generalized_velocity();
            let (q, qd) = match mj.kind {
                crate::model::urdf::JointKind::Prismatic => ([c[0], 0.0, 0.0], [v[off], 0.0, 0.0]),
                crate::model::urdf::JointKind::Planar => {
                    ([c[0], c[1], c[5]], [v[off], v[off + 1], v[off + 2]])
                }
                crate::model::urdf::JointKind::Spherical => {
                    ([c[3], c[4], c[5]], [v[off], v[off + 1], v[off + 2]])
                }
                _ => ([c[3], 0.0, 0.0], [v[off], 0.0, 0.0]),
            };
            let parent = self.states[mj.parent_body].pose;
            self.jstates[k] = JointState {
                q,
                qd,
                frame_w: parent * mj.x_parent_joint,
            };
        }
    }

    /// Evaluates all enabled elements into `out` (cleared first).
    pub fn eval_forces(&self, out: &mut Forces) {
        out.clear();
        let s = self.view();
        for (e, on) in self.elements.iter().zip(&self.enabled) {
            if *on {
                e.add_forces(&s, out);
            }
        }
    }

    /// Fixes the reference state of every element at the current state
    /// ([`ForceElement::set_reference`]); [`crate::sim::prepare`] calls it
    /// after the static equilibrium.
    pub fn set_reference_state(&mut self) {
        let (elements, _, s) = self.elements_and_view();
        for e in elements.iter_mut() {
            e.set_reference(&s);
        }
    }

    /// Updates the excitation slots from the road and road-type inputs.
    pub fn update_excitation(&mut self) {
        assemble::update_excitation(self);
    }

    /// One fixed step of length `dt`: [`Self::step_before_physics`],
    /// rapier's step, [`Self::step_after_physics`].
    pub fn step(&mut self) -> Result<()> {
        // Whatever ran on this thread before (an eigen-solver's AVX kernels)
        // must not leave the step's SSE code paying for dirty upper
        // register halves (see the function's doc).
        crate::math::clear_simd_upper_state();
        self.step_before_physics()?;
        self.phys.step();
        self.step_after_physics()
    }

    /// First stage of [`Self::step`]: controllers, element internal states,
    /// element forces, applied to the rapier bodies (everything of the step
    /// that is not rapier's own).
    pub fn step_before_physics(&mut self) -> Result<()> {
        let dt = self.dt;
        // Controllers set the inputs of the step from the current state.
        for c in &mut self.controllers {
            c.update(self.t, dt, &self.states, &mut self.input_values);
        }
        // Internal states of elements advance over [t, t + dt] from the current state.
        {
            let (elements, enabled, s) = self.elements_and_view();
            for (e, on) in elements.iter_mut().zip(enabled) {
                if *on {
                    e.advance(&s, dt);
                }
            }
        }
        // An element may refuse to go on (rotor–stator contact, …).
        for (e, on) in self.elements.iter().zip(&self.enabled) {
            if let (true, Some(msg)) = (*on, e.failure()) {
                return Err(Error::simulation(
                    self.t,
                    format!("element '{}' ({}): {msg}", e.name(), e.type_name()),
                ));
            }
        }
        // Elements → wrenches.
        let mut forces = std::mem::replace(&mut self.forces, Forces::new(0));
        self.eval_forces(&mut forces);
        // rapier silently zeroes non-finite multibody accelerations, so a
        // blow-up must be caught here, before the forces are applied.
        let bad = (0..forces.f.len()).find(|&b| {
            self.dynamics[b] != BodyDyn::Static
                && !(forces.f[b].is_finite() && forces.tau[b].is_finite())
        });
        if let Some(b) = bad {
            self.forces = forces;
            return Err(self.force_failure(b));
        }
        // Bodies prescribed along d with free other DOF: the constraint
        // reaction cancels the force along d, and the velocity along d is
        // the one that lands the centre of mass on base + d·p(t + dt) at the
        // end of the step (symplectic Euler moves it by dt·v_new).
        for &(k, b, d, base) in &self.prescribed_free {
            let along = d * forces.f[b].dot(d);
            forces.f[b] -= along;
            let s = &self.states[b];
            // Body frames sit at the centres of mass.
            let now = s.pose.translation.dot(d);
            let v = s.linvel + d * ((base + self.input_values[k] - now) / dt - s.linvel.dot(d));
            self.phys.bodies[self.handles[b]].set_linvel(v, true);
        }
        self.apply_forces(&forces);
        self.forces = forces;
        // Prescribed bodies move to base + d·p(t + dt), p = the input's value.
        for &(k, b, d, base) in &self.prescribed {
            let target =
                Pose::from_parts(base.translation + d * self.input_values[k], base.rotation);
            self.phys.bodies[self.handles[b]].set_next_kinematic_position(target);
        }
        Ok(())
    }

    /// Last stage of [`Self::step`], after rapier's step: time, road,
    /// excitation, state view, finiteness check.
    pub fn step_after_physics(&mut self) -> Result<()> {
        let dt = self.dt;
        self.t += dt;
        let v = self.road_speed();
        self.road
            .advance(dt, v)
            .map_err(|e| Error::simulation(self.t, format!("road: {e}")))?;
        self.update_excitation();
        self.refresh();
        self.check_finite()
    }

    /// Speed at which the road passes [m/s]: the rolling-road speed, or the
    /// forward (x) velocity of the road's vehicle link.
    pub fn road_speed(&self) -> f64 {
        match (self.road.speed, self.road.vehicle_body) {
            (Some(v), _) => v,
            (None, Some(b)) => self.states[b].linvel.x,
            _ => 0.0,
        }
    }

    /// Applies a wrench set to the rapier bodies (replacing their forces).
    ///
    /// Through `RigidBodySet::set_user_force_and_torque` (in the patched
    /// rapier, `vendor/`): a force set every step does not enter a body in
    /// rapier's modified set, which would redo the island and joint-layout
    /// bookkeeping at the next step. emvib's bodies never sleep.
    pub fn apply_forces(&mut self, forces: &Forces) {
        for (b, d) in self.dynamics.iter().enumerate() {
            if *d == BodyDyn::Static {
                continue;
            }
            self.phys
                .bodies
                .set_user_force_and_torque(self.handles[b], forces.f[b], forces.tau[b]);
        }
    }

    /// Names the element whose force on `body` is not finite.
    fn force_failure(&self, body: usize) -> Error {
        let s = self.view();
        let mut culprit = String::from("an element");
        for (e, on) in self.elements.iter().zip(&self.enabled) {
            if !*on {
                continue;
            }
            let mut f = Forces::new(self.states.len());
            e.add_forces(&s, &mut f);
            if !(f.f[body].is_finite() && f.tau[body].is_finite()) {
                culprit = format!("element '{}' ({})", e.name(), e.type_name());
                break;
            }
        }
        Error::simulation(
            self.t,
            format!(
                "non-finite state of body '{}' (first affected): {culprit} produced a non-finite force; reduce dt or check the element's parameters",
                self.model.bodies[body].name
            ),
        )
    }

    fn check_finite(&self) -> Result<()> {
        for (b, s) in self.states.iter().enumerate() {
            let ok = s.pose.translation.is_finite()
                && s.pose.rotation.is_finite()
                && s.linvel.is_finite()
                && s.angvel.is_finite();
            if !ok {
                return Err(Error::simulation(
                    self.t,
                    format!(
                        "non-finite state of body '{}' (first affected); reduce dt or check the element parameters acting on it",
                        self.model.bodies[b].name
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Drives the free body of prescribed-motion input `k` from now on: its
    /// position becomes `base + d·u` with `u` the input's value (set it to
    /// the displacement at the end of each step), its velocity follows from
    /// the positions. With held other DOF the body is kinematic; with free
    /// ones only its centre of mass along `d` is driven (see `step`). The
    /// input's `fixed` bodies become kinematic at their current pose. For
    /// time-domain checks of FRFs.
    pub fn activate_prescribed(&mut self, k: usize) -> Result<()> {
        let InputKind::Prescribed {
            body,
            direction,
            free,
        } = self.inputs[k].kind
        else {
            return Err(Error::input(
                &self.model.path,
                format!("input '{}' is not a prescribed motion", self.inputs[k].name),
            ));
        };
        // Fixed bodies: kinematic at their current pose (zero direction).
        for b in self.inputs[k].fixed.clone() {
            let h = self.handles[b];
            let base = *self.phys.bodies[h].position();
            self.phys.bodies[h].set_body_type(RigidBodyType::KinematicPositionBased, true);
            self.phys.bodies[h].set_linvel(DVec3::ZERO, true);
            self.phys.bodies[h].set_angvel(DVec3::ZERO, true);
            self.prescribed.push((k, b, DVec3::ZERO, base));
        }
        if free {
            let base = self.states[body].pose.translation.dot(direction);
            self.prescribed_free.push((k, body, direction, base));
            return Ok(());
        }
        let h = self.handles[body];
        let base = *self.phys.bodies[h].position();
        self.phys.bodies[h].set_body_type(RigidBodyType::KinematicPositionBased, true);
        self.prescribed.push((k, body, direction, base));
        Ok(())
    }

    /// Total kinetic energy [J].
    pub fn kinetic_energy(&self) -> f64 {
        let mut e = 0.0;
        for (b, s) in self.states.iter().enumerate() {
            let body = &self.model.bodies[b];
            if body.mass <= 0.0 {
                continue;
            }
            let r = DMat3::from_quat(s.pose.rotation);
            let i_w = r * body.inertia * r.transpose();
            e += 0.5 * body.mass * s.linvel.length_squared() + 0.5 * s.angvel.dot(i_w * s.angvel);
        }
        e
    }

    /// Potential energy of gravity and of all enabled elements [J].
    pub fn potential_energy(&self) -> f64 {
        let g = self.model.gravity;
        let mut e = 0.0;
        for (b, s) in self.states.iter().enumerate() {
            e -= self.model.bodies[b].mass * g.dot(s.pose.translation);
        }
        let v = self.view();
        for (el, on) in self.elements.iter().zip(&self.enabled) {
            if *on {
                e += el.potential_energy(&v);
            }
        }
        e
    }

    /// Index of a body's first generalized coordinate and its 6×n Jacobian
    /// (COM linear velocity; angular velocity) w.r.t. its block's velocities.
    pub fn body_jacobian(&self, b: usize) -> Option<(usize, DMatrix<f64>)> {
        match self.dynamics[b] {
            BodyDyn::Static => None,
            BodyDyn::Free { block } => Some((self.blocks[block].offset, DMatrix::identity(6, 6))),
            BodyDyn::Link { block, link } => {
                let BlockKind::Multibody(mi) = self.blocks[block].kind else {
                    unreachable!()
                };
                let mb = self
                    .phys
                    .multibody_joints
                    .get_multibody(mi)
                    .expect("multibody");
                let j = mb.body_jacobian(link);
                Some((
                    self.blocks[block].offset,
                    DMatrix::from_column_slice(6, j.ncols(), j.as_slice()),
                ))
            }
        }
    }

    /// Generalized mass matrix `M = Σ Jᵢᵀ diag(mᵢ, Iᵢ) Jᵢ` at the current configuration.
    pub fn mass_matrix(&self) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(self.ndofs, self.ndofs);
        for b in 0..self.dynamics.len() {
            let Some((off, j)) = self.body_jacobian(b) else {
                continue;
            };
            let body = &self.model.bodies[b];
            let r = DMat3::from_quat(self.states[b].pose.rotation);
            let i_w = r * body.inertia * r.transpose();
            let mut mi = DMatrix::zeros(6, 6);
            for a in 0..3 {
                mi[(a, a)] = body.mass;
                for c in 0..3 {
                    mi[(3 + a, 3 + c)] = i_w.col(c)[a];
                }
            }
            let n = j.ncols();
            let blk = j.transpose() * mi * &j;
            let mut view = m.view_mut((off, off), (n, n));
            view += blk;
        }
        m
    }

    /// Generalized forces of a wrench set plus gravity: `Q = Σ Jᵢᵀ [fᵢ + mᵢ g; τᵢ]`.
    pub fn generalized_forces(&self, forces: &Forces) -> DVector<f64> {
        let mut q = DVector::zeros(self.ndofs);
        let g = self.model.gravity;
        for b in 0..self.dynamics.len() {
            let Some((off, j)) = self.body_jacobian(b) else {
                continue;
            };
            let f = forces.f[b] + g * self.model.bodies[b].mass;
            let t = forces.tau[b];
            let w = DVector::from_column_slice(&[f.x, f.y, f.z, t.x, t.y, t.z]);
            let n = j.ncols();
            let qg = j.transpose() * w;
            let mut view = q.rows_mut(off, n);
            view += qg;
        }
        q
    }

    /// Names of the generalized coordinates, e.g. `body.x`, `fl_susp.q`.
    pub fn dof_names(&self) -> Vec<String> {
        state::dof_names(self)
    }
}

//! Model → rapier: bodies, multibody joints, loop closures, element instances,
//! inputs and excitation slots.

use super::*;
use crate::force::BodyPoint;
use crate::force::bushing::Bushing;
use crate::force::input_force::InputForce;
use crate::force::joint_spring::{JointAxisKind, JointSpring};
use crate::force::spring_damper::SpringDamper;
use crate::model::BodyParent;
use crate::model::description::{ElementDesc, InputDesc, LoopKind};
use crate::model::urdf::JointKind;
use crate::road::point_tyre::PointTyre;
use crate::road::three_axis_tyre::ThreeAxisTyre;

/// What a named input drives.
#[derive(Clone, Debug)]
pub enum InputKind {
    /// An applied force or torque (element index of its [`InputForce`]).
    Force { element: usize },
    /// Road height added under a tyre's excitation slot.
    Road { slot: usize },
    /// Prescribed motion of a free body along a world direction; `free`:
    /// the body's other five DOF are free (else held).
    Prescribed {
        body: usize,
        direction: DVec3,
        free: bool,
    },
    /// A value read by elements (e.g. a hub motor's torque demand).
    Signal,
}

/// A named input.
#[derive(Clone, Debug)]
pub struct InputSpec {
    pub name: String,
    pub kind: InputKind,
    /// Free bodies held at their current pose while this input drives the
    /// model (a prescribed motion's `fixed` links; empty otherwise).
    pub fixed: Vec<usize>,
}

/// A loop-closing joint.
#[derive(Clone, Debug)]
pub struct LoopInfo {
    pub name: String,
    pub body1: usize,
    pub body2: usize,
    /// Joint frame in body 1 and body 2 (x axis = joint axis).
    pub x_b1_j: Pose,
    pub x_b2_j: Pose,
    /// Locked axes bits (rapier's JointAxesMask layout: lin x,y,z, ang x,y,z).
    pub locked: u8,
}

/// Road state: fills tyre excitation slots (one wheel site per tyre, in slot order).
pub struct RoadState {
    pub road: Option<crate::road::profile::Road>,
    /// Constant passing speed [m/s] (rolling road), if given.
    pub speed: Option<f64>,
    /// Body whose x velocity advances the road, if given.
    pub vehicle_body: Option<usize>,
}

impl RoadState {
    /// Advances the road by one step at the given speed.
    pub fn advance(&mut self, dt: f64, speed: f64) -> std::result::Result<(), String> {
        match &mut self.road {
            Some(r) => r.advance(dt, speed).map_err(|e| e.to_string()),
            None => Ok(()),
        }
    }
    /// Height and rate under tyre slot `slot`.
    pub fn height(&self, slot: usize) -> (f64, f64) {
        match &self.road {
            Some(r) => (r.height(slot), r.height_rate(slot)),
            None => (0.0, 0.0),
        }
    }
}

pub(super) fn update_excitation(w: &mut World) {
    for (slot, ex) in w.excitation.iter_mut().enumerate() {
        let (z, zd) = if w.road_enabled {
            w.road.height(slot)
        } else {
            (0.0, 0.0)
        };
        *ex = Excitation { z, zd };
    }
    for (k, inp) in w.inputs.iter().enumerate() {
        if let InputKind::Road { slot } = inp.kind {
            w.excitation[slot].z += w.input_values[k];
            w.excitation[slot].zd += w.input_rates[k];
        }
    }
}

fn locked_mask(kind: JointKind) -> JointAxesMask {
    match kind {
        JointKind::Revolute | JointKind::Continuous => JointAxesMask::LOCKED_REVOLUTE_AXES,
        JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
        JointKind::Planar => JointAxesMask::LIN_Z | JointAxesMask::ANG_X | JointAxesMask::ANG_Y,
        JointKind::Spherical => JointAxesMask::LOCKED_SPHERICAL_AXES,
        JointKind::Fixed | JointKind::Floating => unreachable!("not a multibody joint"),
    }
}

pub(super) fn assemble(model: Arc<Model>) -> Result<World> {
    let d = &model.desc;
    let s = &d.scenario;
    let mut phys = PhysicsWorld::new();
    phys.gravity = model.gravity;
    phys.integration_parameters.dt = s.dt;
    // One substep unless the description asks for more: each substep redoes the
    // multibody mass matrix, and explicit element forces are held over the step anyway.
    phys.integration_parameters.num_solver_iterations = s.substeps.unwrap_or(1);
    phys.integration_parameters.num_internal_pgs_iterations = s.pgs_iterations.unwrap_or(1);
    // rapier caps body speed (400 m/s by default) and per-step rotation for
    // game stability; both would clip physics, so they are lifted.
    phys.integration_parameters.normalized_max_linear_velocity = f64::MAX;

    // Bodies.
    let mut handles = Vec::with_capacity(model.bodies.len());
    for body in &model.bodies {
        let builder = match body.parent {
            BodyParent::Ground | BodyParent::Welded => RigidBodyBuilder::fixed(),
            BodyParent::Free | BodyParent::Joint(_) => RigidBodyBuilder::dynamic(),
        };
        let mut builder = builder
            .pose(body.x_world_body0)
            .can_sleep(false)
            .linear_damping(0.0)
            .angular_damping(0.0)
            .ccd_enabled(false)
            .allow_fast_rotation(true)
            .gyroscopic_forces_enabled(true);
        if body.mass > 0.0 {
            builder = builder.additional_mass_properties(MassProperties::with_inertia_matrix(
                DVec3::ZERO,
                body.mass,
                body.inertia,
            ));
        }
        handles.push(phys.bodies.insert(builder));
    }

    // Multibody joints (parents first: model joints are in breadth-first order).
    for j in &model.joints {
        let gj = GenericJointBuilder::new(locked_mask(j.kind))
            .local_frame1(j.x_parent_joint)
            .local_frame2(j.x_child_joint)
            .contacts_enabled(false)
            .build();
        phys.multibody_joints
            .insert(handles[j.parent_body], handles[j.child_body], gj, true)
            .ok_or_else(|| {
                Error::input(
                    &model.urdf.path,
                    format!("joint '{}': rapier refused the multibody joint", j.name),
                )
            })?;
    }
    // Settle root types, zero rapier's default joint damping.
    let mb_indices: Vec<MultibodyIndex> = {
        let mut v = Vec::new();
        for (b, _) in model.bodies.iter().enumerate() {
            if let Some(id) = phys.multibody_joints.rigid_body_link(handles[b]) {
                if !v.contains(&id.multibody) {
                    v.push(id.multibody);
                }
            }
        }
        v
    };
    for &mi in &mb_indices {
        let mb = phys
            .multibody_joints
            .get_multibody_mut(mi)
            .expect("multibody");
        mb.forward_kinematics(&phys.bodies, true);
        mb.damping_mut().fill(0.0);
        mb.update_rigid_bodies(&mut phys.bodies, true);
    }

    // DOF blocks.
    let mut blocks = Vec::new();
    let mut offset = 0;
    for &mi in &mb_indices {
        let mb = phys.multibody_joints.get_multibody(mi).expect("multibody");
        let n = mb.ndofs();
        if n > 0 {
            blocks.push(Block {
                kind: BlockKind::Multibody(mi),
                offset,
                ndofs: n,
            });
            offset += n;
        }
    }
    let mut dynamics = vec![BodyDyn::Static; model.bodies.len()];
    for (b, body) in model.bodies.iter().enumerate() {
        if let Some(id) = phys.multibody_joints.rigid_body_link(handles[b]) {
            let id = *id;
            if let Some(block) = blocks
                .iter()
                .position(|bl| matches!(bl.kind, BlockKind::Multibody(m) if m == id.multibody))
            {
                let mb = phys
                    .multibody_joints
                    .get_multibody(id.multibody)
                    .expect("multibody");
                let is_static_root = id.id == 0 && !phys.bodies[handles[b]].is_dynamic();
                let _ = mb;
                if !is_static_root {
                    dynamics[b] = BodyDyn::Link { block, link: id.id };
                }
            }
        } else if body.parent == BodyParent::Free {
            blocks.push(Block {
                kind: BlockKind::Free(b),
                offset,
                ndofs: 6,
            });
            dynamics[b] = BodyDyn::Free {
                block: blocks.len() - 1,
            };
            offset += 6;
        }
    }
    let ndofs = offset;
    let mut joint_dofs = Vec::with_capacity(model.joints.len());
    for j in &model.joints {
        let id = *phys
            .multibody_joints
            .rigid_body_link(handles[j.child_body])
            .expect("jointed body is a link");
        let block = blocks
            .iter()
            .position(|bl| matches!(bl.kind, BlockKind::Multibody(m) if m == id.multibody))
            .expect("block");
        let mb = phys
            .multibody_joints
            .get_multibody(id.multibody)
            .expect("multibody");
        let off = mb.link(id.id).expect("link").assembly_id();
        joint_dofs.push((block, id.id, off));
    }

    // Loop closures as impulse joints.
    let mut loops = Vec::new();
    for (name, l) in &d.loops {
        let what = format!("loops.{name}");
        let lf1 = model.resolve_link(&l.link1, &what)?;
        let lf2 = model.resolve_link(&l.link2, &what)?;
        if lf1.body == lf2.body {
            return Err(Error::input(
                &model.path,
                format!("{what}: link1 and link2 are on the same rigid body"),
            ));
        }
        let needs_axis = matches!(
            l.kind,
            LoopKind::Revolute | LoopKind::Prismatic | LoopKind::Universal
        );
        let axis_l = match (l.axis, needs_axis) {
            (Some(a), _) => {
                let a = DVec3::from_array(a);
                if !(a.length() > 1e-9) {
                    return Err(Error::input(
                        &model.path,
                        format!("{what}: axis must be non-zero"),
                    ));
                }
                a.normalize()
            }
            (None, true) => {
                return Err(Error::input(
                    &model.path,
                    format!("{what}: kind {:?} needs `axis`", l.kind),
                ));
            }
            (None, false) => DVec3::X,
        };
        // Joint frame in link1's frame: x along the axis (for universal, y along axis2).
        let rot_l = match l.kind {
            LoopKind::Universal => {
                let a2 = l.axis2.map(DVec3::from_array).ok_or_else(|| {
                    Error::input(&model.path, format!("{what}: kind universal needs `axis2`"))
                })?;
                let a2 = (a2 - axis_l * axis_l.dot(a2)).normalize();
                if !a2.is_finite() {
                    return Err(Error::input(
                        &model.path,
                        format!("{what}: axis2 must not be parallel to axis"),
                    ));
                }
                DQuat::from_mat3(&DMat3::from_cols(axis_l, a2, axis_l.cross(a2)))
            }
            _ => quat_x_to(axis_l),
        };
        let x_l1_j = Pose::from_parts(DVec3::from_array(l.anchor), rot_l);
        let x_b1_j = lf1.x_body_link * x_l1_j;
        let x_w_j = model.bodies[lf1.body].x_world_body0 * x_b1_j;
        let x_b2_j = model.bodies[lf2.body].x_world_body0.inverse() * x_w_j;
        let locked = match l.kind {
            LoopKind::Spherical => JointAxesMask::LOCKED_SPHERICAL_AXES,
            LoopKind::Revolute => JointAxesMask::LOCKED_REVOLUTE_AXES,
            LoopKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
            LoopKind::Fixed => JointAxesMask::LOCKED_FIXED_AXES,
            LoopKind::Universal => JointAxesMask::LOCKED_SPHERICAL_AXES | JointAxesMask::ANG_Z,
        };
        let gj = GenericJointBuilder::new(locked)
            .local_frame1(x_b1_j)
            .local_frame2(x_b2_j)
            .contacts_enabled(false)
            .build();
        phys.impulse_joints
            .insert(handles[lf1.body], handles[lf2.body], gj, true);
        loops.push(LoopInfo {
            name: name.clone(),
            body1: lf1.body,
            body2: lf2.body,
            x_b1_j,
            x_b2_j,
            locked: locked.bits(),
        });
    }

    // Elements.
    let mut elements: Vec<Box<dyn ForceElement>> = Vec::new();
    let mut n_slots = 0;
    let mut tyre_slots: Vec<(String, usize)> = Vec::new();
    let urdf_pose_views = UrdfPose::new(&model);
    let mut rail = crate::rail::vehicle::RailBuild::new();
    for (name, e) in &d.elements {
        let what = format!("elements.{name}");
        let finite = |v: f64, key: &str, nonneg: bool| -> Result<()> {
            if !v.is_finite() || (nonneg && v < 0.0) {
                Err(Error::input(
                    &model.path,
                    format!(
                        "{what}: {key} = {v} must be finite{}",
                        if nonneg { " and ≥ 0" } else { "" }
                    ),
                ))
            } else {
                Ok(())
            }
        };
        match e {
            ElementDesc::SpringDamper {
                link1,
                point1,
                link2,
                point2,
                stiffness,
                damping,
                free_length,
                preload,
                group,
            } => {
                finite(*stiffness, "stiffness", true)?;
                finite(*damping, "damping", true)?;
                let l1 = model.resolve_link(link1, &what)?;
                let l2 = model.resolve_link(link2, &what)?;
                let a = BodyPoint {
                    body: l1.body,
                    p_b: model.point_in_body(l1, *point1),
                };
                let b = BodyPoint {
                    body: l2.body,
                    p_b: model.point_in_body(l2, *point2),
                };
                let len0 =
                    (urdf_pose_views.point(&model, b) - urdf_pose_views.point(&model, a)).length();
                let l0 = match (free_length, preload) {
                    (Some(l0), None) => {
                        finite(*l0, "free_length", true)?;
                        *l0
                    }
                    (None, Some(p)) => {
                        finite(*p, "preload", false)?;
                        if *stiffness <= 0.0 && *p != 0.0 {
                            return Err(Error::input(
                                &model.path,
                                format!("{what}: a preload needs stiffness > 0"),
                            ));
                        }
                        if *stiffness > 0.0 {
                            len0 - p / stiffness
                        } else {
                            len0
                        }
                    }
                    _ => {
                        return Err(Error::input(
                            &model.path,
                            format!("{what}: give exactly one of free_length or preload"),
                        ));
                    }
                };
                if len0 < 1e-9 {
                    return Err(Error::input(
                        &model.path,
                        format!(
                            "{what}: point1 and point2 coincide at the URDF pose; the spring has no direction"
                        ),
                    ));
                }
                elements.push(Box::new(SpringDamper {
                    name: name.clone(),
                    group: group.clone(),
                    a,
                    b,
                    k: *stiffness,
                    c: *damping,
                    l0,
                }));
            }
            ElementDesc::JointSpring {
                joint,
                stiffness,
                damping,
                preload,
                group,
            } => {
                finite(*stiffness, "stiffness", true)?;
                finite(*damping, "damping", true)?;
                finite(*preload, "preload", false)?;
                let j = model.resolve_joint(joint, &what)?;
                let mj = &model.joints[j];
                let kind = match mj.kind {
                    JointKind::Prismatic => JointAxisKind::Linear,
                    JointKind::Revolute | JointKind::Continuous => JointAxisKind::Angular,
                    k => {
                        return Err(Error::input(
                            &model.path,
                            format!(
                                "{what}: joint '{joint}' is {}, a joint_spring needs a 1-DOF joint",
                                k.name()
                            ),
                        ));
                    }
                };
                elements.push(Box::new(JointSpring {
                    name: name.clone(),
                    group: group.clone(),
                    joint: j,
                    kind,
                    parent: mj.parent_body,
                    child: mj.child_body,
                    k: *stiffness,
                    c: *damping,
                    preload: *preload,
                }));
            }
            ElementDesc::Bushing {
                link1,
                link2,
                origin,
                rpy,
                stiffness,
                damping,
                rot_stiffness,
                rot_damping,
                preload,
                group,
            } => {
                for x in preload.unwrap_or([0.0; 3]) {
                    finite(x, "preload", false)?;
                }
                for (k, v) in [
                    ("stiffness", stiffness),
                    ("damping", damping),
                    ("rot_stiffness", rot_stiffness),
                    ("rot_damping", rot_damping),
                ] {
                    for x in v {
                        finite(*x, k, true)?;
                    }
                }
                let l1 = model.resolve_link(link1, &what)?;
                let l2 = model.resolve_link(link2, &what)?;
                if l1.body == l2.body {
                    return Err(Error::input(
                        &model.path,
                        format!("{what}: link1 and link2 are on the same rigid body"),
                    ));
                }
                let x_l1_f = pose_from_xyz_rpy(*origin, rpy.unwrap_or([0.0; 3]));
                let x_b1_f = l1.x_body_link * x_l1_f;
                let x_w_f = model.bodies[l1.body].x_world_body0 * x_b1_f;
                let x_b2_f = model.bodies[l2.body].x_world_body0.inverse() * x_w_f;
                elements.push(Box::new(Bushing {
                    name: name.clone(),
                    group: group.clone(),
                    body1: l1.body,
                    body2: l2.body,
                    x_b1_f,
                    x_b2_f,
                    k: DVec3::from_array(*stiffness),
                    c: DVec3::from_array(*damping),
                    kr: DVec3::from_array(*rot_stiffness),
                    cr: DVec3::from_array(*rot_damping),
                    f0: DVec3::from_array(preload.unwrap_or([0.0; 3])),
                }));
            }
            ElementDesc::PointTyre {
                wheel,
                centre,
                radius,
                stiffness,
                damping,
                group,
            } => {
                finite(*stiffness, "stiffness", true)?;
                finite(*damping, "damping", true)?;
                if !(*radius > 0.0 && radius.is_finite()) {
                    return Err(Error::input(
                        &model.path,
                        format!("{what}: radius must be > 0"),
                    ));
                }
                let lw = model.resolve_link(wheel, &what)?;
                if lw.body == 0 {
                    return Err(Error::input(
                        &model.path,
                        format!("{what}: the wheel cannot be the ground"),
                    ));
                }
                let slot = n_slots;
                n_slots += 1;
                tyre_slots.push((name.clone(), slot));
                elements.push(Box::new(PointTyre {
                    name: name.clone(),
                    group: group.clone(),
                    wheel: BodyPoint {
                        body: lw.body,
                        p_b: model.point_in_body(lw, *centre),
                    },
                    radius: *radius,
                    k: *stiffness,
                    c: *damping,
                    slot,
                }));
            }
            ElementDesc::ThreeAxisTyre {
                rim,
                centre,
                axis,
                radius,
                radial_stiffness,
                lateral_stiffness,
                circumferential_stiffness,
                radial_damping,
                lateral_damping,
                circumferential_damping,
                lift_off,
                friction,
                group,
            } => {
                if let Some(mu) = friction {
                    finite(*mu, "friction", true)?;
                }
                for (key, v) in [
                    ("radial_stiffness", radial_stiffness),
                    ("lateral_stiffness", lateral_stiffness),
                    ("circumferential_stiffness", circumferential_stiffness),
                    ("radial_damping", radial_damping),
                    ("lateral_damping", lateral_damping),
                    ("circumferential_damping", circumferential_damping),
                ] {
                    finite(*v, key, true)?;
                }
                if !(*radius > 0.0 && radius.is_finite()) {
                    return Err(Error::input(
                        &model.path,
                        format!("{what}: radius must be > 0"),
                    ));
                }
                let lr = model.resolve_link(rim, &what)?;
                if lr.body == 0 {
                    return Err(Error::input(
                        &model.path,
                        format!("{what}: the rim cannot be the ground"),
                    ));
                }
                let a_l = DVec3::from_array(*axis);
                if !(a_l.length() > 1e-9 && a_l.is_finite()) {
                    return Err(Error::input(
                        &model.path,
                        format!("{what}: axis must be a non-zero vector"),
                    ));
                }
                let centre_b = model.point_in_body(lr, *centre);
                let axis_b = lr.x_body_link.rotation * a_l.normalize();
                let x0 = model.bodies[lr.body].x_world_body0;
                let a_w = x0.rotation * axis_b;
                if a_w.z.abs() > 0.999 {
                    return Err(Error::input(
                        &model.path,
                        format!(
                            "{what}: the spin axis is vertical at the URDF pose; a tyre needs a wheel standing on the road"
                        ),
                    ));
                }
                let p0 =
                    crate::road::three_axis_tyre::lowest_point(tp(&x0, centre_b), a_w, *radius);
                let slot = n_slots;
                n_slots += 1;
                tyre_slots.push((name.clone(), slot));
                elements.push(Box::new(ThreeAxisTyre {
                    name: name.clone(),
                    group: group.clone(),
                    rim: lr.body,
                    centre_b,
                    axis_b,
                    radius: *radius,
                    material_b: tp(&x0.inverse(), p0),
                    anchor: [p0.x, p0.y],
                    friction: *friction,
                    k: DVec3::new(
                        *circumferential_stiffness,
                        *lateral_stiffness,
                        *radial_stiffness,
                    ),
                    c: DVec3::new(*circumferential_damping, *lateral_damping, *radial_damping),
                    lift_off: *lift_off,
                    slot,
                }));
            }
            ElementDesc::MagicFormula { .. } => {
                let slot = n_slots;
                n_slots += 1;
                tyre_slots.push((name.clone(), slot));
                elements.push(Box::new(build_magic_formula(&model, name, e, slot)?));
            }
            ElementDesc::Bearing { .. } => {
                elements.push(Box::new(build_bearing(&model, name, e)?));
            }
            ElementDesc::HubMotor { .. } => {
                elements.push(Box::new(build_hub_motor(&model, name, e)?));
            }
            ElementDesc::AirResistance { .. } => {
                elements.push(Box::new(build_air_resistance(&model, name, e)?));
            }
            e @ (ElementDesc::WheelRail(_)
            | ElementDesc::GearMesh(_)
            | ElementDesc::ShaftCoupling(_)
            | ElementDesc::TractionDrive(_)
            | ElementDesc::RunningResistance(_)) => {
                elements.push(crate::rail::vehicle::build_element(
                    &model, name, e, &mut rail,
                )?);
            }
        }
    }
    // URDF joint damping as explicit joint dampers.
    for (k, j) in model.joints.iter().enumerate() {
        if j.damping > 0.0 {
            let kind = match j.kind {
                JointKind::Prismatic => JointAxisKind::Linear,
                JointKind::Revolute | JointKind::Continuous => JointAxisKind::Angular,
                _ => continue,
            };
            elements.push(Box::new(JointSpring {
                name: format!("{}.urdf_damping", j.name),
                group: Some("urdf_damping".into()),
                joint: k,
                kind,
                parent: j.parent_body,
                child: j.child_body,
                k: 0.0,
                c: j.damping,
                preload: 0.0,
            }));
        }
    }

    // Inputs.
    let mut inputs = Vec::new();
    for (name, inp) in &d.inputs {
        let what = format!("inputs.{name}");
        let k = inputs.len();
        let dir = |v: &[f64; 3]| -> Result<DVec3> {
            let a = DVec3::from_array(*v);
            if a.length() > 1e-12 && a.is_finite() {
                Ok(a.normalize())
            } else {
                Err(Error::input(
                    &model.path,
                    format!("{what}: direction must be a non-zero vector"),
                ))
            }
        };
        let mut fixed = Vec::new();
        let kind = match inp {
            InputDesc::Force {
                link,
                point,
                direction,
            } => {
                let lf = model.resolve_link(link, &what)?;
                elements.push(Box::new(InputForce {
                    name: format!("input.{name}"),
                    input: k,
                    at: BodyPoint {
                        body: lf.body,
                        p_b: model.point_in_body(lf, *point),
                    },
                    direction: dir(direction)?,
                    torque: false,
                    reaction: None,
                }));
                InputKind::Force {
                    element: elements.len() - 1,
                }
            }
            InputDesc::Torque { link, direction } => {
                let lf = model.resolve_link(link, &what)?;
                elements.push(Box::new(InputForce {
                    name: format!("input.{name}"),
                    input: k,
                    at: BodyPoint {
                        body: lf.body,
                        p_b: DVec3::ZERO,
                    },
                    direction: dir(direction)?,
                    torque: true,
                    reaction: None,
                }));
                InputKind::Force {
                    element: elements.len() - 1,
                }
            }
            InputDesc::MotorTorque {
                rotor,
                stator,
                axis,
            } => {
                let lr = model.resolve_link(rotor, &what)?;
                let ls = model.resolve_link(stator, &what)?;
                if lr.body == ls.body {
                    return Err(Error::input(
                        &model.path,
                        format!("{what}: rotor and stator are on the same rigid body"),
                    ));
                }
                let n_l = dir(axis)?;
                elements.push(Box::new(InputForce {
                    name: format!("input.{name}"),
                    input: k,
                    at: BodyPoint {
                        body: lr.body,
                        p_b: DVec3::ZERO,
                    },
                    direction: n_l,
                    torque: true,
                    reaction: Some((ls.body, ls.x_body_link.rotation * n_l)),
                }));
                InputKind::Force {
                    element: elements.len() - 1,
                }
            }
            InputDesc::Road { tyre } => {
                let slot = tyre_slots
                    .iter()
                    .find(|(n, _)| n == tyre)
                    .map(|(_, s)| *s)
                    .ok_or_else(|| {
                        let names: Vec<String> =
                            tyre_slots.iter().map(|(n, _)| n.clone()).collect();
                        Error::input(
                            &model.path,
                            format!(
                                "{what}: '{tyre}' is not a tyre element{}",
                                crate::model::overrides::suggest(tyre, &names, "elements")
                            ),
                        )
                    })?;
                InputKind::Road { slot }
            }
            InputDesc::PrescribedMotion {
                link,
                direction,
                others,
                fixed: fixed_links,
            } => {
                let lf = model.resolve_link(link, &what)?;
                if model.bodies[lf.body].parent != BodyParent::Free {
                    return Err(Error::input(
                        &model.path,
                        format!(
                            "{what}: prescribed motion needs a free body (a link below a floating joint); '{link}' is not one"
                        ),
                    ));
                }
                for l in fixed_links {
                    let lfx = model.resolve_link(l, &format!("{what}.fixed"))?;
                    if model.bodies[lfx.body].parent != BodyParent::Free || lfx.body == lf.body {
                        return Err(Error::input(
                            &model.path,
                            format!(
                                "{what}.fixed: '{l}' must be a free body (a link below a floating joint) other than the driven link '{link}'"
                            ),
                        ));
                    }
                    fixed.push(lfx.body);
                }
                InputKind::Prescribed {
                    body: lf.body,
                    direction: dir(direction)?,
                    free: *others == crate::model::description::PrescribedOthers::Free,
                }
            }
            InputDesc::Signal {} => InputKind::Signal,
        };
        inputs.push(InputSpec {
            name: name.clone(),
            kind,
            fixed,
        });
    }

    // Road: one wheel site per tyre, x relative to the foremost tyre.
    let road = match &d.road {
        None => RoadState {
            road: None,
            speed: None,
            vehicle_body: None,
        },
        Some(rd) => {
            let mut sites: Vec<crate::road::profile::WheelSite> = Vec::new();
            for e in &elements {
                if let Some(slot) = e.excitation_slot() {
                    let b = e.bodies()[0];
                    let p = model.bodies[b].x_world_body0.translation;
                    debug_assert_eq!(slot, sites.len());
                    sites.push(crate::road::profile::WheelSite {
                        name: e.name().to_string(),
                        x_m: p.x,
                        y_m: p.y,
                    });
                }
            }
            let x_front = sites
                .iter()
                .map(|s| s.x_m)
                .fold(f64::NEG_INFINITY, f64::max);
            for s in &mut sites {
                s.x_m -= x_front;
            }
            let dir = model.path.parent().unwrap_or(std::path::Path::new("."));
            let r = crate::road::profile::Road::new(&rd.profile, &sites, dir)
                .map_err(|e| Error::input(&model.path, format!("[road]: {e}")))?;
            let (speed, vehicle_body) = match (rd.speed_kmh, &rd.vehicle_link) {
                (Some(v), None) => {
                    if !(v >= 0.0 && v.is_finite()) {
                        return Err(Error::input(&model.path, "[road] speed_kmh must be ≥ 0"));
                    }
                    (Some(v / 3.6), None)
                }
                (None, Some(l)) => (
                    None,
                    Some(model.resolve_link(l, "[road] vehicle_link")?.body),
                ),
                _ => {
                    return Err(Error::input(
                        &model.path,
                        "[road]: give exactly one of speed_kmh (rolling road) or vehicle_link (the road follows that link's forward speed)",
                    ));
                }
            };
            RoadState {
                road: Some(r),
                speed,
                vehicle_body,
            }
        }
    };

    // Switches.
    let mut road_enabled = true;
    let mut enabled = vec![true; elements.len()];
    for (key, on) in &d.switches {
        let mut hit = false;
        if key == "road" {
            road_enabled = *on;
            hit = true;
        }
        if key == "track" {
            // Read by the wheel–rail elements when they are built.
            hit = true;
        }
        for (e, en) in elements.iter().zip(enabled.iter_mut()) {
            if e.type_name() == key || e.group() == Some(key.as_str()) || e.name() == key {
                *en = *on;
                hit = true;
            }
        }
        if !hit {
            let mut known: Vec<String> = vec!["road".into(), "track".into()];
            for e in &elements {
                known.push(e.type_name().into());
                if let Some(g) = e.group() {
                    known.push(g.into());
                }
            }
            known.sort();
            known.dedup();
            return Err(Error::input(
                &model.path,
                format!(
                    "switches.{key}: no element type, group or family of that name (known: {})",
                    known.join(", ")
                ),
            ));
        }
    }

    let driver = match &d.driver {
        Some(dd) => Some(build_driver(&model, dd)?),
        None => None,
    };

    let nb = model.bodies.len();
    let nj = model.joints.len();
    let n_inputs = inputs.len();
    let mut w = World {
        model: model.clone(),
        phys,
        handles,
        dynamics,
        blocks,
        ndofs,
        joint_dofs,
        elements,
        enabled,
        inputs,
        input_values: vec![0.0; n_inputs],
        input_rates: vec![0.0; n_inputs],
        excitation: vec![Excitation::default(); n_slots],
        road,
        road_enabled,
        driver,
        loops,
        prescribed: Vec::new(),
        prescribed_free: Vec::new(),
        t: 0.0,
        dt: s.dt,
        states: vec![BodyState::GROUND; nb],
        jstates: vec![
            JointState {
                q: [0.0; 3],
                qd: [0.0; 3],
                frame_w: Pose::IDENTITY
            };
            nj
        ],
        forces: Forces::new(nb),
    };
    w.update_excitation();
    w.refresh();
    Ok(w)
}

use super::elements_ev::{
    build_air_resistance, build_bearing, build_driver, build_hub_motor, build_magic_formula,
};

/// Body poses at the URDF pose, for element set-up.
struct UrdfPose;

impl UrdfPose {
    fn new(_m: &Model) -> Self {
        UrdfPose
    }
    fn point(&self, m: &Model, p: BodyPoint) -> DVec3 {
        tp(&m.bodies[p.body].x_world_body0, p.p_b)
    }
}

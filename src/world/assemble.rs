//! Model → rapier: bodies, multibody joints, loop closures, element instances,
//! inputs and excitation slots.

use super::*;
use crate::force::BodyPoint;
use crate::force::build::BuildCx;
use crate::force::input_force::InputForce;
use crate::force::joint_spring::{JointAxisKind, JointSpring};
use crate::force::registry;
use crate::model::BodyParent;
use crate::model::description::{InputDesc, LoopKind};
use crate::model::urdf::JointKind;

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
    let s = &model.desc.scenario;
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
    // No colliders, so continuous collision detection has nothing to sweep;
    // 0 switches it off world-wide (rapier otherwise tests every dynamic body
    // for fast motion after each solve). The trajectory does not change.
    phys.integration_parameters.max_ccd_substeps = 0;

    let handles = insert_bodies(&model, &mut phys)?;
    let dofs = dof_layout(&model, &mut phys, &handles);
    let loops = insert_loops(&model, &mut phys, &handles)?;
    constraint_solves_by_inverse(&loops, &mut phys, &handles);
    let (mut elements, n_slots) = build_elements(&model)?;
    add_urdf_damping(&model, &mut elements);
    let inputs = build_inputs(&model, &mut elements)?;
    let road = build_road(&model, &elements)?;
    let (enabled, road_enabled) = switches(&model, &elements)?;
    let mut controllers = Vec::new();
    for build in registry::CONTROLLERS {
        controllers.extend(build(&model)?);
    }

    let DofLayout {
        dynamics,
        blocks,
        ndofs,
        joint_dofs,
    } = dofs;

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
        controllers,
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

/// Rigid bodies and multibody joints; the handles in body order.
fn insert_bodies(model: &Model, phys: &mut PhysicsWorld) -> Result<Vec<RigidBodyHandle>> {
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
    Ok(handles)
}

/// Generalized coordinates: body dynamics, DOF blocks, joint DOFs.
struct DofLayout {
    dynamics: Vec<BodyDyn>,
    blocks: Vec<Block>,
    ndofs: usize,
    joint_dofs: Vec<(usize, usize, usize)>,
}

/// Settles the multibodies (root types, no default damping) and lays out their DOFs.
fn dof_layout(model: &Model, phys: &mut PhysicsWorld, handles: &[RigidBodyHandle]) -> DofLayout {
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
    DofLayout {
        dynamics,
        blocks,
        ndofs,
        joint_dofs,
    }
}

/// Loop closures as impulse joints.
fn insert_loops(
    model: &Model,
    phys: &mut PhysicsWorld,
    handles: &[RigidBodyHandle],
) -> Result<Vec<LoopInfo>> {
    // Loop closures as impulse joints.
    let d = &model.desc;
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
    Ok(loops)
}

/// Multibodies that carry loop-closure rows form the explicit inverse of their
/// mass matrix once per step: each row's `M⁻¹ Jᵀ` is then a matrix–vector
/// product instead of a substitution (the six-by-six's body multibody has 42
/// rows on one 12-DoF matrix). The same solution up to rounding
/// (`Multibody::set_constraint_solves_by_inverse`, vendor/README.md).
fn constraint_solves_by_inverse(
    loops: &[LoopInfo],
    phys: &mut PhysicsWorld,
    handles: &[RigidBodyHandle],
) {
    for l in loops {
        for b in [l.body1, l.body2] {
            if let Some(id) = phys.multibody_joints.rigid_body_link(handles[b]).copied() {
                if let Some(mb) = phys.multibody_joints.get_multibody_mut(id.multibody) {
                    mb.set_constraint_solves_by_inverse(true);
                }
            }
        }
    }
}

/// Every `[elements.NAME]` through its registered kind; the number of road slots.
fn build_elements(model: &Model) -> Result<(Vec<Box<dyn ForceElement>>, usize)> {
    let mut cx = BuildCx::new(model);
    let mut elements = Vec::with_capacity(model.desc.elements.len());
    for (name, e) in &model.desc.elements {
        cx.begin(name, e.group());
        elements.push(e.build(&mut cx)?);
    }
    Ok((elements, cx.n_slots()))
}

/// URDF joint damping as explicit joint dampers.
fn add_urdf_damping(model: &Model, elements: &mut Vec<Box<dyn ForceElement>>) {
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
}

/// Adds the force (or torque) element of input `k` acting at `at` along
/// `direction`; the input's kind.
fn push_input_force(
    elements: &mut Vec<Box<dyn ForceElement>>,
    name: &str,
    k: usize,
    at: BodyPoint,
    direction: DVec3,
    torque: bool,
) -> InputKind {
    elements.push(Box::new(InputForce {
        name: format!("input.{name}"),
        input: k,
        at,
        direction,
        torque,
        reaction: None,
    }));
    InputKind::Force {
        element: elements.len() - 1,
    }
}

/// Named inputs; force-type inputs add their element.
fn build_inputs(
    model: &Model,
    elements: &mut Vec<Box<dyn ForceElement>>,
) -> Result<Vec<InputSpec>> {
    // Tyres by name, for road inputs.
    let tyre_slots: Vec<(String, usize)> = elements
        .iter()
        .filter_map(|e| e.excitation_slot().map(|s| (e.name().to_string(), s)))
        .collect();
    let mut inputs = Vec::new();
    for (name, inp) in &model.desc.inputs {
        let what = format!("inputs.{name}");
        let k = inputs.len();
        let dir = |v: &[f64; 3]| input_direction(model, &what, v);
        let mut fixed = Vec::new();
        let kind = match inp {
            InputDesc::Force {
                link,
                point,
                direction,
            } => {
                let lf = model.resolve_link(link, &what)?;
                let at = BodyPoint {
                    body: lf.body,
                    p_b: model.point_in_body(lf, *point),
                };
                push_input_force(elements, name, k, at, dir(direction)?, false)
            }
            InputDesc::Torque { link, direction } => {
                let lf = model.resolve_link(link, &what)?;
                let at = BodyPoint {
                    body: lf.body,
                    p_b: DVec3::ZERO,
                };
                push_input_force(elements, name, k, at, dir(direction)?, true)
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
            InputDesc::Road { tyre } => InputKind::Road {
                slot: road_slot(model, &what, tyre, &tyre_slots)?,
            },
            InputDesc::PrescribedMotion {
                link,
                direction,
                others,
                fixed: fixed_links,
            } => {
                let body = prescribed_body(model, &what, link, fixed_links, &mut fixed)?;
                InputKind::Prescribed {
                    body,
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
    Ok(inputs)
}

/// The unit direction of input `what`; an error for a zero or non-finite vector.
fn input_direction(model: &Model, what: &str, v: &[f64; 3]) -> Result<DVec3> {
    let a = DVec3::from_array(*v);
    if a.length() > 1e-12 && a.is_finite() {
        Ok(a.normalize())
    } else {
        Err(Error::input(
            &model.path,
            format!("{what}: direction must be a non-zero vector"),
        ))
    }
}

/// Excitation slot of the tyre element named `tyre` (`tyre_slots`: name and slot of each tyre).
fn road_slot(
    model: &Model,
    what: &str,
    tyre: &str,
    tyre_slots: &[(String, usize)],
) -> Result<usize> {
    tyre_slots
        .iter()
        .find(|(n, _)| n == tyre)
        .map(|(_, s)| *s)
        .ok_or_else(|| {
            let names: Vec<String> = tyre_slots.iter().map(|(n, _)| n.clone()).collect();
            Error::input(
                &model.path,
                format!(
                    "{what}: '{tyre}' is not a tyre element{}",
                    crate::model::overrides::suggest(tyre, &names, "elements")
                ),
            )
        })
}

/// The free body driven by a prescribed motion of `link`; the free bodies
/// of `fixed_links` are appended to `fixed`.
fn prescribed_body(
    model: &Model,
    what: &str,
    link: &str,
    fixed_links: &[String],
    fixed: &mut Vec<usize>,
) -> Result<usize> {
    let lf = model.resolve_link(link, what)?;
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
    Ok(lf.body)
}

/// The road: one wheel site per tyre, x relative to the foremost tyre.
fn build_road(model: &Model, elements: &[Box<dyn ForceElement>]) -> Result<RoadState> {
    match &model.desc.road {
        None => Ok(RoadState {
            road: None,
            speed: None,
            vehicle_body: None,
        }),
        Some(rd) => {
            let mut sites: Vec<crate::road::profile::WheelSite> = Vec::new();
            for e in elements {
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
            Ok(RoadState {
                road: Some(r),
                speed,
                vehicle_body,
            })
        }
    }
}

/// `[switches]`: which elements are on, and whether the road is.
fn switches(model: &Model, elements: &[Box<dyn ForceElement>]) -> Result<(Vec<bool>, bool)> {
    let mut road_enabled = true;
    let mut enabled = vec![true; elements.len()];
    for (key, on) in &model.desc.switches {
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
            for e in elements {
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
    Ok((enabled, road_enabled))
}

//! Railway vehicles on the multibody core: the `[railway]` description
//! section, the rail force elements' descriptions and their assembly, and the
//! rolling start.
//!
//! ## What lives where
//! - `[railway]` ([`RailwayDesc`]) holds the laws shared by all rail elements
//!   of a model: the wheel–rail contact law ([`crate::rail::ContactSpec`]),
//!   the linearised wheel/rail geometry ([`crate::rail::WheelRailProfileSpec`]),
//!   the track irregularity ([`crate::rail::TrackSpec`], seeded by
//!   `scenario.seed`), the traction gear mesh ([`crate::drivetrain::GearMeshSpec`]),
//!   the drive ([`crate::machines::dtc::DtcDriveConfig`]), named speed profiles
//!   ([`crate::operation::profile::SpeedProfileSpec`]) with the active one
//!   selected by `operation`, and the running resistance
//!   ([`crate::rail::ResistanceSpec`]).
//! - Elements (`[elements.NAME] type = …`): `wheel_rail`
//!   ([`crate::rail::wheel_rail`]), `gear_mesh` ([`crate::drivetrain::gear_mesh_element`]),
//!   `shaft_coupling` ([`crate::drivetrain::shaft_coupling`]), `traction_drive`
//!   ([`crate::machines::traction_drive`]) and `running_resistance`
//!   ([`crate::rail::running_resistance`]).
//! - Switches: `switches.track = false` runs on a perfect track (the
//!   irregularity is not sampled); element groups (`traction`, …) switch
//!   elements as everywhere else.
//! - Rolling start ([`rolling`]): after the static equilibrium every body gets
//!   the forward speed of `initial_speed_kmh` (or the active profile's
//!   initial speed) and every wheel, pinion and rotor the spin that rolls
//!   without slip.
//!
//! ## Track frame
//! The track is straight along world x (running direction +x), y to the left,
//! rail tops at z = 0 plus the irregularity; the distance along the track is
//! the world x coordinate of the wheel (plus `rig_speed · t` on a rolling rig,
//! where the rails move backwards under a vehicle that stays in place).

pub mod rolling;

use crate::drivetrain::GearMeshSpec;
use crate::error::{Error, Result};
use crate::force::ForceElement;
use crate::machines::dtc::DtcDriveConfig;
use crate::math::*;
use crate::model::Model;
use crate::model::urdf::JointKind;
use crate::operation::profile::SpeedProfileSpec;
use crate::rail::track::TrackTable;
use crate::rail::{
    ContactSpec, ResistanceSpec, TrackIrregularity, TrackSpec, WheelRailProfileSpec,
};
use indexmap::IndexMap;
use serde::Deserialize;
use std::sync::Arc;

/// `[railway]`: laws shared by the rail elements of a model.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RailwayDesc {
    /// Wheel–rail contact law (Hertz normal force, Kalker creep, saturation;
    /// default: none, needed by `wheel_rail` elements).
    #[serde(default)]
    pub contact: Option<ContactSpec>,
    /// Linearised wheel/rail geometry (rolling radius, conicity, flange;
    /// default: none, needed by `wheel_rail` elements and speed-controlled
    /// drives).
    #[serde(default)]
    pub wheel_profile: Option<WheelRailProfileSpec>,
    /// Track irregularity ("orbit spectrum"), seeded by `scenario.seed`
    /// (default: none, a perfect track).
    #[serde(default)]
    pub track: Option<TrackSpec>,
    /// Length over which the irregularity fades in ahead of the foremost
    /// wheel's start position [m] (default 10; the track behind it is
    /// perfect, so the run starts from the static equilibrium).
    #[serde(default)]
    pub track_fade_in_m: Option<f64>,
    /// Node spacing of the tabulated irregularity [m] (default 0.05: 20 nodes
    /// per 1 m wavelength; cubic Hermite error below 1e-4 of the amplitude).
    #[serde(default)]
    pub track_table_step_m: Option<f64>,
    /// Rolling rig: the rails move backwards at this speed under a vehicle
    /// that stays in place [km/h] (default: none, the vehicle runs along the
    /// track).
    #[serde(default)]
    pub rig_speed_kmh: Option<f64>,
    /// Forward speed of the rolling start [km/h] (default: the initial speed
    /// of the active operation, else 0).
    #[serde(default)]
    pub initial_speed_kmh: Option<f64>,
    /// Gear mesh law of every `gear_mesh` element (default: none; needed by
    /// `gear_mesh` elements and speed-controlled drives).
    #[serde(default)]
    pub gear_mesh: Option<GearMeshSpec>,
    /// Inverter, DTC and motors of every `traction_drive` element (default:
    /// none; needed by `traction_drive` elements).
    #[serde(default)]
    pub drive: Option<DtcDriveConfig>,
    /// Name of the active entry of `operations` (default: none; needed by
    /// speed-controlled drives).
    #[serde(default)]
    pub operation: Option<String>,
    /// Named speed profiles (default: none).
    #[serde(default)]
    pub operations: IndexMap<String, SpeedProfileSpec>,
    /// Running resistance of the simulated car (default: none; needed by
    /// `running_resistance` elements).
    #[serde(default)]
    pub resistance: Option<ResistanceSpec>,
}

/// Side of a wheel on the track.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// y > 0 (left in the running direction).
    Left,
    /// y < 0.
    Right,
}

/// `type = "wheel_rail"`: one wheel on its rail.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelRailDesc {
    /// Wheel link.
    pub wheel: String,
    /// Centre of the nominal rolling circle in the wheel link frame [m]
    /// (on the axle axis, at the lateral position of the nominal contact).
    pub centre: [f64; 3],
    /// Axle direction in the wheel link frame (forward rolling is positive
    /// rotation about it; default `[0, 1, 0]`).
    #[serde(default)]
    pub axle: Option<[f64; 3]>,
    /// Which rail.
    pub side: Side,
    /// Group for `[switches]` (default: none).
    #[serde(default)]
    pub group: Option<String>,
}

/// `type = "gear_mesh"`: pinion–gear mesh of `[railway.gear_mesh]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearMeshDesc {
    /// Revolute joint of the pinion in the gearbox housing (its parent body is
    /// the housing; its axis is the pinion's positive sense).
    pub pinion_joint: String,
    /// Revolute joint between the gear (wheelset) and the housing, either
    /// way round (housing on the axle, or gear in the housing).
    pub gear_joint: String,
    /// Helix hand: +1 (axial force on the gear along the pinion axis when
    /// driving), −1, or 0 for spur gears.
    pub helix_sign: f64,
    #[serde(default)]
    pub group: Option<String>,
}

/// `type = "shaft_coupling"`: torsional spring-damper between two shafts.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftCouplingDesc {
    /// Revolute joint of the driving shaft (e.g. the rotor in its stator).
    pub joint1: String,
    /// Revolute joint of the driven shaft (e.g. the pinion in its housing);
    /// its axis must point the same way as `joint1`'s.
    pub joint2: String,
    /// Torsional stiffness [N m/rad].
    pub stiffness: f64,
    /// Torsional damping [N m s/rad].
    pub damping: f64,
    #[serde(default)]
    pub group: Option<String>,
}

/// Reference of a traction drive.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum DriveReferenceDesc {
    /// Expected rotor speed from the active `[railway]` operation: the target
    /// vehicle speed times gear ratio over nominal rolling radius; the drive's
    /// PI speed loop sets the torque; `coast` segments switch the inverter off.
    SpeedProfile,
    /// Constant torque reference per motor [N m].
    Torque { torque_nm: f64 },
}

/// `type = "traction_drive"`: one inverter with DTC feeding one or two motors.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TractionDriveDesc {
    /// Rotor joints (revolute, parent = stator/housing), one per motor (1 or
    /// 2; must match `railway.drive.motors_per_inverter`). The joint axis is
    /// the positive (motoring) sense.
    pub rotor_joints: Vec<String>,
    /// What the drive follows.
    pub reference: DriveReferenceDesc,
    #[serde(default)]
    pub group: Option<String>,
}

/// `type = "running_resistance"`: `[railway.resistance]` on the car body.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunningResistanceDesc {
    /// Car-body link.
    pub link: String,
    /// Point of application in the link frame [m].
    pub point: [f64; 3],
    #[serde(default)]
    pub group: Option<String>,
}

/// State shared while the rail elements of one model are built.
pub(crate) struct RailBuild {
    table: Option<Arc<TrackTable>>,
    track_start: Option<f64>,
}

impl RailBuild {
    pub(crate) fn new() -> Self {
        RailBuild {
            table: None,
            track_start: None,
        }
    }
}

/// Track distance of the foremost wheel at the URDF pose [m].
fn track_start(model: &Model, ctx: &mut RailBuild) -> Result<f64> {
    if let Some(s) = ctx.track_start {
        return Ok(s);
    }
    let mut s0 = f64::NEG_INFINITY;
    for (name, e) in &model.desc.elements {
        if let crate::model::description::ElementDesc::WheelRail(d) = e {
            let lf = model.resolve_link(&d.wheel, &format!("elements.{name}"))?;
            let c = world_point(model, lf.body, model.point_in_body(lf, d.centre));
            s0 = s0.max(c.x);
        }
    }
    ctx.track_start = Some(s0);
    Ok(s0)
}

pub(crate) fn railway<'a>(model: &'a Model, what: &str) -> Result<&'a RailwayDesc> {
    model.desc.railway.as_ref().ok_or_else(|| {
        Error::input(
            &model.path,
            format!("{what}: rail elements need a [railway] section"),
        )
    })
}

fn rail_err(model: &Model, what: &str, e: impl std::fmt::Display) -> Error {
    Error::input(&model.path, format!("{what}: {e}"))
}

/// Rig speed [m/s] (0 when the vehicle runs along the track).
pub(crate) fn rig_speed(r: &RailwayDesc) -> f64 {
    r.rig_speed_kmh.unwrap_or(0.0) / 3.6
}

/// Largest speed any operation of the description reaches [m/s].
fn max_speed(r: &RailwayDesc) -> f64 {
    let mut v: f64 = r
        .initial_speed_kmh
        .unwrap_or(0.0)
        .max(r.rig_speed_kmh.unwrap_or(0.0));
    for p in r.operations.values() {
        use crate::operation::profile::{SegmentSpec, SpeedProfileSpec as S};
        match p {
            S::Launch { target_kmh, .. } => v = v.max(*target_kmh),
            S::Constant { speed_kmh } => v = v.max(*speed_kmh),
            S::Sequence {
                initial_kmh,
                segments,
            } => {
                v = v.max(*initial_kmh);
                for s in segments {
                    match s {
                        SegmentSpec::Accelerate { target_kmh, .. } => v = v.max(*target_kmh),
                        SegmentSpec::Cruise {
                            speed_kmh: Some(s), ..
                        } => v = v.max(*s),
                        _ => {}
                    }
                }
            }
        }
    }
    v / 3.6
}

/// The active speed profile, if any.
pub(crate) fn active_operation<'a>(
    model: &Model,
    r: &'a RailwayDesc,
    what: &str,
) -> Result<Option<&'a SpeedProfileSpec>> {
    match &r.operation {
        None => Ok(None),
        Some(name) => r.operations.get(name).map(Some).ok_or_else(|| {
            let keys: Vec<String> = r.operations.keys().cloned().collect();
            Error::input(
                &model.path,
                format!(
                    "{what}: railway.operation = '{name}' is not an entry of [railway.operations]{}",
                    crate::model::overrides::suggest(name, &keys, "railway.operations")
                ),
            )
        }),
    }
}

/// Initial forward speed of the rolling start [m/s].
pub(crate) fn initial_speed(model: &Model, r: &RailwayDesc) -> Result<f64> {
    if let Some(v) = r.initial_speed_kmh {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::input(
                &model.path,
                format!("railway.initial_speed_kmh = {v} must be finite and ≥ 0"),
            ));
        }
        return Ok(v / 3.6);
    }
    match active_operation(model, r, "railway.operation")? {
        Some(p) => {
            let prof = crate::operation::profile::SpeedProfile::new(p)
                .map_err(|e| rail_err(model, "railway.operations", e))?;
            Ok(prof.initial_speed_mps())
        }
        None => Ok(0.0),
    }
}

/// A revolute joint's axis (unit, world, URDF pose), parent and child bodies.
fn revolute(model: &Model, name: &str, what: &str) -> Result<(usize, DVec3, usize, usize)> {
    let j = model.resolve_joint(name, what)?;
    let mj = &model.joints[j];
    if !matches!(mj.kind, JointKind::Revolute | JointKind::Continuous) {
        return Err(Error::input(
            &model.path,
            format!(
                "{what}: joint '{name}' is {}, a revolute or continuous joint is needed",
                mj.kind.name()
            ),
        ));
    }
    let x = model.bodies[mj.parent_body].x_world_body0 * mj.x_parent_joint;
    Ok((j, x.rotation * DVec3::X, mj.parent_body, mj.child_body))
}

fn world_point(model: &Model, body: usize, p_b: DVec3) -> DVec3 {
    tp(&model.bodies[body].x_world_body0, p_b)
}

/// Builds one rail element.
pub(crate) fn build_element(
    model: &Model,
    name: &str,
    e: &crate::model::description::ElementDesc,
    ctx: &mut RailBuild,
) -> Result<Box<dyn ForceElement>> {
    use crate::model::description::ElementDesc as E;
    let what = format!("elements.{name}");
    let el: Box<dyn ForceElement> = match e {
        E::WheelRail(d) => Box::new(build_wheel_rail(model, name, d, ctx, &what)?),
        E::GearMesh(d) => Box::new(build_gear_mesh(model, name, d, &what)?),
        E::ShaftCoupling(d) => Box::new(build_coupling(model, name, d, &what)?),
        E::TractionDrive(d) => Box::new(build_drive(model, name, d, &what)?),
        E::RunningResistance(d) => {
            let r = railway(model, &what)?;
            let spec = r.resistance.clone().ok_or_else(|| {
                Error::input(
                    &model.path,
                    format!("{what}: running_resistance needs [railway.resistance]"),
                )
            })?;
            spec.validate().map_err(|e| rail_err(model, &what, e))?;
            let lf = model.resolve_link(&d.link, &what)?;
            if lf.body == 0 {
                return Err(Error::input(
                    &model.path,
                    format!("{what}: the car body cannot be the ground"),
                ));
            }
            Box::new(crate::rail::running_resistance::RunningResistance {
                name: name.to_string(),
                group: d.group.clone(),
                at: crate::force::BodyPoint {
                    body: lf.body,
                    p_b: model.point_in_body(lf, d.point),
                },
                spec,
                rig_speed: rig_speed(r),
            })
        }
        other => {
            return Err(Error::input(
                &model.path,
                format!("{what}: '{}' is not a rail element", other.type_name()),
            ));
        }
    };
    Ok(el)
}

fn track_table(model: &Model, r: &RailwayDesc, ctx: &mut RailBuild) -> Result<Arc<TrackTable>> {
    if let Some(t) = &ctx.table {
        return Ok(t.clone());
    }
    let what = "railway.track";
    let spec = r
        .track
        .as_ref()
        .expect("caller checked the track is present");
    let irr = TrackIrregularity::new(spec, model.desc.scenario.seed)
        .map_err(|e| rail_err(model, what, e))?;
    let ds = r.track_table_step_m.unwrap_or(0.05);
    if !(ds.is_finite() && ds > 0.0 && ds <= 0.25 * spec.wavelength_min_m) {
        return Err(Error::input(
            &model.path,
            format!(
                "railway.track_table_step_m = {ds} must be > 0 and at most a quarter of track.wavelength_min_m"
            ),
        ));
    }
    // Cover every body's start position and the distance the fastest
    // operation can travel in the scenario, with margins (the table falls
    // back to the exact sum outside).
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for b in model.bodies.iter().skip(1) {
        lo = lo.min(b.x_world_body0.translation.x);
        hi = hi.max(b.x_world_body0.translation.x);
    }
    if !lo.is_finite() {
        (lo, hi) = (0.0, 0.0);
    }
    let travel = (max_speed(r) + 5.0) * model.desc.scenario.duration;
    let s0 = lo - 20.0;
    let len = (hi - lo) + travel + 40.0;
    let t = Arc::new(
        irr.tabulate(s0, len, ds)
            .map_err(|e| rail_err(model, what, e))?,
    );
    ctx.table = Some(t.clone());
    Ok(t)
}

fn build_wheel_rail(
    model: &Model,
    name: &str,
    d: &WheelRailDesc,
    ctx: &mut RailBuild,
    what: &str,
) -> Result<crate::rail::wheel_rail::WheelRail> {
    let r = railway(model, what)?;
    let lf = model.resolve_link(&d.wheel, what)?;
    if lf.body == 0 {
        return Err(Error::input(
            &model.path,
            format!("{what}: the wheel cannot be the ground"),
        ));
    }
    let axle_l = DVec3::from_array(d.axle.unwrap_or([0.0, 1.0, 0.0]));
    if !(axle_l.length() > 1e-9 && axle_l.is_finite()) {
        return Err(Error::input(
            &model.path,
            format!("{what}: axle must be a non-zero vector"),
        ));
    }
    let axle_b = lf.x_body_link.rotation * axle_l.normalize();
    let track_on = model.desc.switches.get("track").copied().unwrap_or(true);
    let table = if track_on && r.track.as_ref().is_some_and(|t| t.enabled) {
        Some(track_table(model, r, ctx)?)
    } else {
        None
    };
    let need = |what_key: &str| {
        Error::input(
            &model.path,
            format!("{what}: wheel_rail elements need [railway.{what_key}]"),
        )
    };
    let contact = r.contact.as_ref().ok_or_else(|| need("contact"))?;
    let profile = r
        .wheel_profile
        .as_ref()
        .ok_or_else(|| need("wheel_profile"))?;
    let body = &model.bodies[lf.body];
    let fade = r.track_fade_in_m.unwrap_or(10.0);
    if !(fade.is_finite() && fade > 0.0) {
        return Err(Error::input(
            &model.path,
            format!("railway.track_fade_in_m = {fade} must be > 0"),
        ));
    }
    let start = track_start(model, ctx)?;
    crate::rail::wheel_rail::WheelRail::new(crate::rail::wheel_rail::WheelRailSetup {
        name: name.to_string(),
        group: d.group.clone(),
        body: lf.body,
        centre_b: model.point_in_body(lf, d.centre),
        axle_b,
        left: d.side == Side::Left,
        contact,
        profile,
        track: table,
        track_start: start,
        track_fade: fade,
        rig_speed: rig_speed(r),
        mass: body.mass,
        inertia_b: body.inertia,
        dt: model.desc.scenario.dt,
    })
    .map_err(|e| rail_err(model, what, e))
}

fn build_gear_mesh(
    model: &Model,
    name: &str,
    d: &GearMeshDesc,
    what: &str,
) -> Result<crate::drivetrain::gear_mesh_element::GearMeshElement> {
    let r = railway(model, what)?;
    let spec = r.gear_mesh.as_ref().ok_or_else(|| {
        Error::input(
            &model.path,
            format!("{what}: gear_mesh elements need [railway.gear_mesh]"),
        )
    })?;
    let law = crate::drivetrain::GearMesh::new(spec).map_err(|e| rail_err(model, what, e))?;
    let (pj, a_p, housing, pinion) = revolute(model, &d.pinion_joint, what)?;
    let (gj, a_g, gp, gc) = revolute(model, &d.gear_joint, what)?;
    let (gear, gear_is_parent) = if gc == housing {
        (gp, true)
    } else if gp == housing {
        (gc, false)
    } else {
        return Err(Error::input(
            &model.path,
            format!(
                "{what}: gear_joint '{}' must connect the gear to the pinion's housing '{}'",
                d.gear_joint, model.bodies[housing].name
            ),
        ));
    };
    if a_p.dot(a_g).abs() < 0.9999 {
        return Err(Error::input(
            &model.path,
            format!("{what}: pinion and gear axes must be parallel"),
        ));
    }
    if ![-1.0, 0.0, 1.0].contains(&d.helix_sign) {
        return Err(Error::input(
            &model.path,
            format!("{what}: helix_sign = {} must be -1, 0 or 1", d.helix_sign),
        ));
    }
    let mj = &model.joints;
    let pc = world_point(model, mj[pj].parent_body, mj[pj].x_parent_joint.translation);
    let gc_w = world_point(model, mj[gj].parent_body, mj[gj].x_parent_joint.translation);
    let mut ec = gc_w - pc;
    ec -= a_p * a_p.dot(ec);
    let dist = ec.length();
    let a = law.geometry().centre_distance;
    if (dist - a).abs() > 1e-3 {
        return Err(Error::input(
            &model.path,
            format!(
                "{what}: the pinion axis is {dist:.4} m from the gear axis, the gear pair needs the centre distance {a:.4} m; move the pinion joint"
            ),
        ));
    }
    let r_h = model.bodies[housing].x_world_body0.rotation.inverse();
    // θ_g in the driven sense −a_p: gear rotation relative to the housing.
    let drive_dir = -a_p;
    let gear_sign = if gear_is_parent {
        -a_g.dot(drive_dir)
    } else {
        a_g.dot(drive_dir)
    };
    Ok(crate::drivetrain::gear_mesh_element::GearMeshElement {
        name: name.to_string(),
        group: d.group.clone(),
        law,
        pinion_joint: pj,
        gear_joint: gj,
        housing,
        pinion,
        gear,
        gear_sign: gear_sign.signum(),
        layout: crate::drivetrain::MeshLayout {
            centre_direction: (r_h * (ec / dist)).to_array(),
            axis: (r_h * a_p).to_array(),
            pinion_sense: 1.0,
            helix_sign: d.helix_sign,
        },
        load: None,
    })
}

fn build_coupling(
    model: &Model,
    name: &str,
    d: &ShaftCouplingDesc,
    what: &str,
) -> Result<crate::drivetrain::shaft_coupling::ShaftCoupling> {
    for (k, v) in [("stiffness", d.stiffness), ("damping", d.damping)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::input(
                &model.path,
                format!("{what}: {k} = {v} must be finite and ≥ 0"),
            ));
        }
    }
    let (j1, a1, p1, c1) = revolute(model, &d.joint1, what)?;
    let (j2, a2, p2, c2) = revolute(model, &d.joint2, what)?;
    if a1.dot(a2) < 0.9999 {
        return Err(Error::input(
            &model.path,
            format!(
                "{what}: the axes of '{}' and '{}' must point the same way (flip one joint axis)",
                d.joint1, d.joint2
            ),
        ));
    }
    Ok(crate::drivetrain::shaft_coupling::ShaftCoupling {
        name: name.to_string(),
        group: d.group.clone(),
        shafts: [
            crate::drivetrain::shaft_coupling::Shaft {
                joint: j1,
                parent: p1,
                child: c1,
                parent_rot0: model.bodies[p1].x_world_body0.rotation,
                axis0: a1,
            },
            crate::drivetrain::shaft_coupling::Shaft {
                joint: j2,
                parent: p2,
                child: c2,
                parent_rot0: model.bodies[p2].x_world_body0.rotation,
                axis0: a2,
            },
        ],
        k: d.stiffness,
        c: d.damping,
    })
}

fn build_drive(
    model: &Model,
    name: &str,
    d: &TractionDriveDesc,
    what: &str,
) -> Result<crate::machines::traction_drive::TractionDrive> {
    use crate::machines::traction_drive::{MotorSite, Reference, TractionDrive};
    let r = railway(model, what)?;
    let cfg = r.drive.clone().ok_or_else(|| {
        Error::input(
            &model.path,
            format!("{what}: traction_drive elements need [railway.drive]"),
        )
    })?;
    if d.rotor_joints.len() != cfg.motors_per_inverter {
        return Err(Error::input(
            &model.path,
            format!(
                "{what}: {} rotor joints given but railway.drive.motors_per_inverter = {}",
                d.rotor_joints.len(),
                cfg.motors_per_inverter
            ),
        ));
    }
    let mut motors = Vec::new();
    for j in &d.rotor_joints {
        let (joint, _, stator, rotor) = revolute(model, j, what)?;
        motors.push(MotorSite {
            joint,
            stator,
            rotor,
        });
    }
    let reference = match &d.reference {
        DriveReferenceDesc::Torque { torque_nm } => {
            if !torque_nm.is_finite() {
                return Err(Error::input(
                    &model.path,
                    format!("{what}: reference.torque_nm must be finite"),
                ));
            }
            Reference::Torque(*torque_nm)
        }
        DriveReferenceDesc::SpeedProfile => {
            let spec = active_operation(model, r, what)?.ok_or_else(|| {
                Error::input(
                    &model.path,
                    format!(
                        "{what}: a speed_profile reference needs railway.operation naming an entry of [railway.operations]"
                    ),
                )
            })?;
            let profile = crate::operation::profile::SpeedProfile::new(spec)
                .map_err(|e| rail_err(model, what, e))?;
            let gm = r.gear_mesh.as_ref().ok_or_else(|| {
                Error::input(
                    &model.path,
                    format!("{what}: a speed_profile reference needs [railway.gear_mesh] for the gear ratio"),
                )
            })?;
            let ratio = gm.gear_teeth as f64 / gm.pinion_teeth as f64;
            let r0 = 0.5e-3
                * r.wheel_profile
                    .as_ref()
                    .map(|p| p.wheel_diameter_mm)
                    .ok_or_else(|| {
                        Error::input(
                            &model.path,
                            format!("{what}: a speed_profile reference needs [railway.wheel_profile] for the wheel radius"),
                        )
                    })?;
            if !(r0 > 0.0) {
                return Err(Error::input(
                    &model.path,
                    "railway.wheel_profile.wheel_diameter_mm must be > 0",
                ));
            }
            Reference::Speed {
                profile,
                rotor_per_vehicle: ratio / r0,
            }
        }
    };
    TractionDrive::new(name.to_string(), d.group.clone(), cfg, motors, reference)
        .map_err(|e| rail_err(model, what, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// After the static equilibrium and the rolling start every wheel of the
    /// metro car rolls without lateral creep and with only the longitudinal
    /// creepage of its residual lateral offset, the drive line turns at the
    /// gear ratio and every body moves at the initial speed.
    #[test]
    fn rolling_start_rolls_without_slip() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/metro_car.toml");
        let m = Arc::new(crate::model::load(&path, &["switches.track=false".into()]).unwrap());
        let (w, eq, _) = crate::sim::prepare(m.clone(), true).unwrap();
        assert!(eq.unwrap().converged);
        let v = 59.6 / 3.6;
        let s = w.view();
        let mut out = Vec::new();
        for e in w.elements.iter().filter(|e| e.type_name() == "wheel_rail") {
            out.clear();
            e.eval_outputs(&s, &mut out);
            // Outputs: creep_x [4], creep_y [5], lateral_offset [9]. The only
            // longitudinal creepage left is the rolling-radius change λ Δy / r₀
            // of the (µm) offset at which the rest spring holds the wheel.
            let (cx, cy, dy) = (out[4], out[5], out[9]);
            assert!(dy.abs() < 1e-4, "{}: offset {dy}", e.name());
            // (creepages are divided by √(V² + v_ε²), v_ε = 0.5 m/s.)
            let vd = (v * v + 0.25f64).sqrt();
            let expect = 0.15 * dy.abs() / 0.423 * v / vd;
            assert!((cx.abs() - expect).abs() < 1e-9, "{}: {out:?}", e.name());
            assert!(cy.abs() < 1e-9, "{}: {out:?}", e.name());
        }
        for b in 1..m.bodies.len() {
            assert!((w.body_states()[b].linvel.x - v).abs() < 1e-9);
        }
        let rotor = m.resolve_joint("rotor_1_bearing", "test").unwrap();
        let ratio = 101.0 / 16.0;
        assert!((w.joint_states()[rotor].qd[0] - ratio * v / 0.423).abs() < 1e-6);
    }

    #[test]
    fn element_tables_parse_with_their_tag() {
        let t = r#"
[a]
type = "wheel_rail"
wheel = "w"
centre = [0.0, 0.7465, 0.0]
side = "left"
[b]
type = "traction_drive"
rotor_joints = ["r1", "r2"]
reference = { type = "torque", torque_nm = 600.0 }
"#;
        let m: IndexMap<String, crate::model::description::ElementDesc> =
            toml::from_str(t).unwrap();
        assert_eq!(m["a"].type_name(), "wheel_rail");
        assert_eq!(m["b"].type_name(), "traction_drive");
        // Unknown keys are rejected inside the newtype variants.
        let bad = t.replace("side = \"left\"", "side = \"left\"\nsidee = 1");
        let e = toml::from_str::<IndexMap<String, crate::model::description::ElementDesc>>(&bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains("sidee"), "{e}");
    }
}

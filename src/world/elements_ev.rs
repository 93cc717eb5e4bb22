//! Assembly of the electric-vehicle elements (Magic Formula tyre, rotor
//! bearing, hub motor, air resistance) and of the `[driver]`: description →
//! validated element instances.

use super::*;
use crate::force::BodyPoint;
use crate::machines::bearing::Bearing;
use crate::machines::hub_motor::HubMotor;
use crate::model::description::{DriverDesc, ElementDesc, InputDesc};
use crate::operation::profile::{SpeedController, SpeedProfile};
use crate::operation::resistance::{RoadLoad, RoadLoadSpec};
use crate::road::air_resistance::AirResistance;
use crate::road::driver::VehicleDriver;
use crate::road::magic_formula::MagicFormulaTyre;
use crate::road::tyre::{Mf52Longitudinal, RelaxationLength, Tir, TransientSlip};

fn bad(model: &Model, what: &str, msg: impl std::fmt::Display) -> Error {
    Error::input(&model.path, format!("{what}: {msg}"))
}

fn check(model: &Model, what: &str, key: &str, v: f64, positive: bool) -> Result<f64> {
    let ok = v.is_finite() && if positive { v > 0.0 } else { v >= 0.0 };
    if ok {
        Ok(v)
    } else {
        Err(bad(
            model,
            what,
            format!(
                "{key} = {v} must be finite and {}",
                if positive { "> 0" } else { "≥ 0" }
            ),
        ))
    }
}

fn unit(model: &Model, what: &str, key: &str, v: [f64; 3]) -> Result<DVec3> {
    let a = DVec3::from_array(v);
    if a.is_finite() && a.length() > 1e-12 {
        Ok(a.normalize())
    } else {
        Err(bad(model, what, format!("{key} must be a non-zero vector")))
    }
}

/// Index of a `signal` input named `name`.
fn signal_input(model: &Model, what: &str, key: &str, name: &str) -> Result<usize> {
    let d = &model.desc;
    match d.inputs.get_index_of(name) {
        Some(k) => match d.inputs[k] {
            InputDesc::Signal {} => Ok(k),
            _ => Err(bad(
                model,
                what,
                format!("{key} = '{name}' must be an input of type = \"signal\""),
            )),
        },
        None => {
            let names: Vec<String> = d.inputs.keys().cloned().collect();
            Err(bad(
                model,
                what,
                format!(
                    "{key} = '{name}': no such entry in [inputs] (add `[inputs.{name}] type = \"signal\"`){}",
                    crate::model::overrides::suggest(name, &names, "inputs")
                ),
            ))
        }
    }
}

pub(super) fn build_magic_formula(
    model: &Model,
    name: &str,
    e: &ElementDesc,
    slot: usize,
) -> Result<MagicFormulaTyre> {
    let ElementDesc::MagicFormula {
        wheel,
        centre,
        axle,
        tir,
        rolling_radius,
        unloaded_radius,
        vertical_stiffness,
        vertical_damping,
        low_speed,
        group,
    } = e
    else {
        unreachable!("called for magic_formula elements")
    };
    let what = format!("elements.{name}");
    let lw = model.resolve_link(wheel, &what)?;
    if lw.body == 0 {
        return Err(bad(model, &what, "the wheel cannot be the ground"));
    }
    let dir = model.path.parent().unwrap_or(std::path::Path::new("."));
    let path = dir.join(tir);
    let t = Tir::read(&path).map_err(|err| bad(model, &what, format!("tir = '{tir}': {err}")))?;
    let mf = Mf52Longitudinal::from_tir(&t)
        .map_err(|err| bad(model, &what, format!("tir = '{tir}': {err}")))?;
    let len = RelaxationLength::from_tir(&t)
        .map_err(|err| bad(model, &what, format!("tir = '{tir}': {err}")))?;
    let slip = TransientSlip::new(mf, len, *low_speed)
        .map_err(|err| bad(model, &what, format!("low_speed: {err}")))?;
    let r_e = check(model, &what, "rolling_radius", *rolling_radius, true)?;
    let r0 = check(
        model,
        &what,
        "unloaded_radius",
        unloaded_radius.unwrap_or(t.dimension.unloaded_radius),
        true,
    )?;
    let kz = match vertical_stiffness.or(t.vertical.vertical_stiffness) {
        Some(k) => check(model, &what, "vertical_stiffness", k, true)?,
        None => {
            return Err(bad(
                model,
                &what,
                format!(
                    "'{tir}' has no [VERTICAL] VERTICAL_STIFFNESS: give vertical_stiffness [N/m]"
                ),
            ));
        }
    };
    let cz = check(
        model,
        &what,
        "vertical_damping",
        vertical_damping
            .or(t.vertical.vertical_damping)
            .unwrap_or(0.0),
        false,
    )?;
    let a = unit(model, &what, "axle", axle.unwrap_or([0.0, 1.0, 0.0]))?;
    Ok(MagicFormulaTyre {
        name: name.to_string(),
        group: group.clone(),
        wheel: BodyPoint {
            body: lw.body,
            p_b: model.point_in_body(lw, *centre),
        },
        axle_b: lw.x_body_link.rotation * a,
        unloaded_radius: r0,
        rolling_radius: r_e,
        kz,
        cz,
        slot,
        slip,
    })
}

pub(super) fn build_bearing(model: &Model, name: &str, e: &ElementDesc) -> Result<Bearing> {
    let ElementDesc::Bearing {
        stator,
        rotor,
        origin,
        axis,
        radial_stiffness,
        radial_damping,
        axial_stiffness,
        axial_damping,
        tilt_stiffness,
        tilt_damping,
        group,
    } = e
    else {
        unreachable!("called for bearing elements")
    };
    let what = format!("elements.{name}");
    let ls = model.resolve_link(stator, &what)?;
    let lr = model.resolve_link(rotor, &what)?;
    if ls.body == lr.body {
        return Err(bad(
            model,
            &what,
            "stator and rotor are on the same rigid body (make the rotor a separate body: a floating or continuous joint)",
        ));
    }
    let mut k = [0.0; 6];
    for (i, (key, v)) in [
        ("radial_stiffness", radial_stiffness),
        ("radial_damping", radial_damping),
        ("axial_stiffness", axial_stiffness),
        ("axial_damping", axial_damping),
        ("tilt_stiffness", tilt_stiffness),
        ("tilt_damping", tilt_damping),
    ]
    .iter()
    .enumerate()
    {
        k[i] = check(model, &what, key, **v, false)?;
    }
    let a_l = unit(model, &what, "axis", *axis)?;
    let p_s = model.point_in_body(ls, *origin);
    let x_s0 = model.bodies[ls.body].x_world_body0;
    let x_r0 = model.bodies[lr.body].x_world_body0;
    let p_w = tp(&x_s0, p_s);
    let p_r = tp(&x_r0.inverse(), p_w);
    let a_s = ls.x_body_link.rotation * a_l;
    let a_r = x_r0.rotation.inverse() * (x_s0.rotation * a_s);
    Ok(Bearing {
        name: name.to_string(),
        group: group.clone(),
        stator: ls.body,
        rotor: lr.body,
        p_s,
        p_r,
        a_s,
        a_r,
        rot_sl: ls.x_body_link.rotation,
        kr: k[0],
        cr: k[1],
        ka: k[2],
        ca: k[3],
        kt: k[4],
        ct: k[5],
        ez0: None,
    })
}

pub(super) fn build_hub_motor(model: &Model, name: &str, e: &ElementDesc) -> Result<HubMotor> {
    let ElementDesc::HubMotor {
        stator,
        rotor,
        axis,
        demand,
        drive,
        umf,
        group,
    } = e
    else {
        unreachable!("called for hub_motor elements")
    };
    let what = format!("elements.{name}");
    let ls = model.resolve_link(stator, &what)?;
    let lr = model.resolve_link(rotor, &what)?;
    if ls.body == lr.body {
        return Err(bad(
            model,
            &what,
            "stator and rotor are on the same rigid body",
        ));
    }
    let a = unit(model, &what, "axis", *axis)?;
    let k = signal_input(model, &what, "demand", demand)?;
    // The element's own drive, or the shared [drive] table.
    let (spec, umf_spec) = match (drive, &model.desc.drive) {
        (Some(d), _) => (d.clone(), umf.clone()),
        (None, Some(shared)) => {
            if umf.is_some() {
                return Err(bad(
                    model,
                    &what,
                    "umf is given but the drive comes from [drive]: set [drive] umf and [drive.airgap] instead (or give this element its own drive)",
                ));
            }
            shared
                .resolve()
                .map_err(|err| bad(model, &what, format!("[drive]: {err}")))?
        }
        (None, None) => {
            return Err(bad(
                model,
                &what,
                "no drive: give `drive = { type = \"ideal_lag\", … }` or `{ type = \"pmsm\", … }`, or a shared [drive] table",
            ));
        }
    };
    let built = crate::machines::hub::build(&spec)
        .map_err(|err| bad(model, &what, format!("drive: {err}")))?;
    let axis_s = ls.x_body_link.rotation * a;
    let umf = match umf_spec {
        None => None,
        Some(u) => Some(build_umf(model, &what, &spec, &u, ls, lr, axis_s)?),
    };
    Ok(HubMotor {
        name: name.to_string(),
        group: group.clone(),
        stator: ls.body,
        rotor: lr.body,
        axis_s,
        demand: k,
        drive: built,
        theta_m: 0.0,
        umf,
    })
}

/// The UMF part of a hub motor: air-gap model, frames, consistency with the drive.
fn build_umf(
    model: &Model,
    what: &str,
    drive: &crate::machines::hub::HubDriveSpec,
    u: &crate::machines::hub_umf::UmfSpec,
    ls: crate::model::LinkFrame,
    lr: crate::model::LinkFrame,
    axis_s: DVec3,
) -> Result<crate::machines::hub_umf::MotorUmf> {
    use crate::machines::hub::HubDriveSpec;
    let HubDriveSpec::Pmsm(p) = drive else {
        return Err(bad(
            model,
            what,
            "umf needs the drive's phase currents: use a drive of type = \"pmsm\"",
        ));
    };
    let cfg = p
        .resolve()
        .map_err(|err| bad(model, what, format!("drive: {err}")))?;
    let geom = u
        .machine
        .resolve()
        .map_err(|err| bad(model, what, format!("umf: {err}")))?;
    let ag = crate::machines::airgap::AirgapModel::new(&geom)
        .map_err(|err| bad(model, what, format!("umf: {err}")))?;
    // The drive and the field model must describe the same machine.
    if geom.pole_pairs != cfg.motor.pole_pairs as usize {
        return Err(bad(
            model,
            what,
            format!(
                "umf: the air-gap machine has {} pole pairs, the drive's motor {}",
                geom.pole_pairs, cfg.motor.pole_pairs
            ),
        ));
    }
    let psi = ag.pm_flux_linkage();
    if (psi / cfg.motor.psi_f - 1.0).abs() > 0.02 {
        return Err(bad(
            model,
            what,
            format!(
                "umf: the air-gap machine's PM flux linkage {psi:.5} Wb differs from the drive's psi_f = {:.5} Wb by more than 2 %: the UMF and the torque would belong to different machines",
                cfg.motor.psi_f
            ),
        ));
    }
    let p_s = model.point_in_body(ls, u.centre);
    let x_s0 = model.bodies[ls.body].x_world_body0;
    let x_r0 = model.bodies[lr.body].x_world_body0;
    let p_r = tp(&x_r0.inverse(), tp(&x_s0, p_s));
    crate::machines::hub_umf::MotorUmf::new(
        ag,
        p_s,
        p_r,
        axis_s,
        ls.x_body_link.rotation,
        cfg.motor.theta_e_offset / cfg.motor.pole_pairs as f64,
        u.eccentricity,
    )
    .map_err(|err| bad(model, what, format!("umf: {err}")))
}

fn road_load(model: &Model, what: &str, e: &ElementDesc) -> Result<RoadLoad> {
    let ElementDesc::AirResistance {
        drag_coefficient,
        frontal_area_m2,
        air_density_kg_per_m3,
        rolling_coefficient,
        rolling_mass_kg,
        ..
    } = e
    else {
        unreachable!("called for air_resistance elements")
    };
    let spec = RoadLoadSpec {
        drag_coefficient: *drag_coefficient,
        frontal_area_m2: *frontal_area_m2,
        air_density_kg_per_m3: *air_density_kg_per_m3,
        rolling_coefficient: *rolling_coefficient,
    };
    let mass = rolling_mass_kg.unwrap_or(model.total_mass());
    RoadLoad::new(&spec, mass, model.gravity.length()).map_err(|err| bad(model, what, err))
}

pub(super) fn build_air_resistance(
    model: &Model,
    name: &str,
    e: &ElementDesc,
) -> Result<AirResistance> {
    let ElementDesc::AirResistance {
        link, point, group, ..
    } = e
    else {
        unreachable!("called for air_resistance elements")
    };
    let what = format!("elements.{name}");
    let lf = model.resolve_link(link, &what)?;
    if lf.body == 0 {
        return Err(bad(model, &what, "the link cannot be the ground"));
    }
    Ok(AirResistance {
        name: name.to_string(),
        group: group.clone(),
        at: BodyPoint {
            body: lf.body,
            p_b: model.point_in_body(lf, *point),
        },
        load: road_load(model, &what, e)?,
    })
}

pub(super) fn build_driver(model: &Model, dd: &DriverDesc) -> Result<VehicleDriver> {
    let what = "[driver]";
    let lf = model.resolve_link(&dd.speed_link, &format!("{what} speed_link"))?;
    if lf.body == 0 {
        return Err(bad(model, what, "speed_link cannot be the ground"));
    }
    let profile = SpeedProfile::new(&dd.profile).map_err(|e| bad(model, what, e))?;
    let load = match &dd.road_load_from {
        None => RoadLoad::none(),
        Some(n) => match model.desc.elements.get(n) {
            Some(e @ ElementDesc::AirResistance { .. }) => road_load(model, what, e)?,
            _ => {
                return Err(bad(
                    model,
                    what,
                    format!("road_load_from = '{n}' must name an air_resistance element"),
                ));
            }
        },
    };
    let mass = check(model, what, "mass_kg", dd.mass_kg, true)?;
    let controller =
        SpeedController::new(&dd.controller, mass, load).map_err(|e| bad(model, what, e))?;
    let r = check(model, what, "wheel_radius_m", dd.wheel_radius_m, true)?;
    if dd.torque_inputs.is_empty() {
        return Err(bad(
            model,
            what,
            "torque_inputs is empty: name at least one signal input",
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
    Ok(VehicleDriver::new(
        profile,
        controller,
        lf.body,
        torque_inputs,
        target,
        r,
    ))
}

//! Rolling start: generalized velocities for a vehicle that already runs at
//! speed V along the track (or stands on a rolling rig whose rails move at
//! V_rig; then V = 0) with every wheel rolling without slip.
//!
//! Target twist of every moving body: centre-of-mass velocity V x̂ plus the
//! spin's contribution, angular velocity
//! - wheels (bodies of `wheel_rail` elements): (V + V_rig)/r₀ about their
//!   axle (forward rolling);
//! - pinions (`gear_mesh`): z_g/z_p times the gear's spin relative to the
//!   housing, about the pinion axis (the housing itself does not spin);
//! - shafts joined by a `shaft_coupling`: the other shaft's spin about the
//!   coupling axis;
//! - every other body: zero.
//!
//! The joint velocities follow from these twists in
//! [`World::set_rolling_velocities`].

use super::*;
use crate::drivetrain::gear_mesh_element::GearMeshElement;
use crate::drivetrain::shaft_coupling::ShaftCoupling;
use crate::force::build::revolute;
use crate::rail::wheel_rail::WheelRail;
use crate::world::World;

/// Sets the rolling-start velocities of a railway model (no-op without a
/// `[railway]` section or at zero speed).
pub fn apply(w: &mut World) -> Result<()> {
    let model = w.model.clone();
    let Some(r) = &model.desc.railway else {
        return Ok(());
    };
    let v_rig = rig_speed(r);
    // On a rolling rig the vehicle stands; only the rails move.
    let v0 = if v_rig > 0.0 {
        0.0
    } else {
        initial_speed(&model, r)?
    };
    if v0 == 0.0 && v_rig == 0.0 {
        return Ok(());
    }
    let nb = model.bodies.len();
    // (angular velocity, a point on the spin axis) per body.
    let mut spin: Vec<Option<(DVec3, DVec3)>> = vec![None; nb];
    let Some(profile) = &r.wheel_profile else {
        return Ok(());
    };
    let r0 = 0.5e-3 * profile.wheel_diameter_mm;
    for (name, e) in &model.desc.elements {
        if let Some(d) = e.get::<WheelRail>() {
            let what = format!("elements.{name}");
            let (body, axle, c) = w.wheel_axis(&d.wheel, d.axle, d.centre, &what)?;
            spin[body] = Some((axle * ((v0 + v_rig) / r0), c));
        }
    }
    // Gears drive pinions, couplings pass spins on; repeat until settled.
    for _ in 0..4 {
        for (name, e) in &model.desc.elements {
            let what = format!("elements.{name}");
            if let Some(d) = e.get::<GearMeshElement>() {
                let Some(gm) = &r.gear_mesh else { continue };
                let ratio = gm.gear_teeth as f64 / gm.pinion_teeth as f64;
                let (pj, _, housing, pinion) = revolute(&model, &d.pinion_joint, &what)?;
                let fp = w.joint_states()[pj].frame_w;
                let a_p = fp.rotation * DVec3::X;
                let (_, _, gp, gc) = revolute(&model, &d.gear_joint, &what)?;
                let gear = if gc == housing { gp } else { gc };
                if spin[pinion].is_some() {
                    continue;
                }
                if let Some((wg, _)) = spin[gear] {
                    let theta_g = wg.dot(-a_p);
                    spin[pinion] = Some((a_p * (ratio * theta_g), fp.translation));
                }
            } else if let Some(d) = e.get::<ShaftCoupling>() {
                let (j1, _, _, c1) = revolute(&model, &d.joint1, &what)?;
                let (j2, _, _, c2) = revolute(&model, &d.joint2, &what)?;
                let a1 = w.joint_states()[j1].frame_w.rotation * DVec3::X;
                let origin = |j: usize| w.joint_states()[j].frame_w.translation;
                match (spin[c1], spin[c2]) {
                    (Some((w1, _)), None) => spin[c2] = Some((a1 * w1.dot(a1), origin(j2))),
                    (None, Some((w2, _))) => spin[c1] = Some((a1 * w2.dot(a1), origin(j1))),
                    _ => {}
                }
            }
        }
    }
    w.set_rolling_velocities(v0, &spin)
}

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
//! For a free body the twist is its velocity; for a multibody the joint
//! velocities solve `J q̇ = twist` for all its links in the least-squares
//! sense (exact when the targets are kinematically consistent, which the
//! residual check confirms).

use super::*;
use crate::model::description::ElementDesc;
use crate::world::{BlockKind, BodyDyn, World};
use rapier3d_f64::na::{DMatrix, DVector};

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
        if let ElementDesc::WheelRail(d) = e {
            let what = format!("elements.{name}");
            let lf = model.resolve_link(&d.wheel, &what)?;
            let x0 = w.body_states()[lf.body].pose;
            let axle_l = DVec3::from_array(d.axle.unwrap_or([0.0, 1.0, 0.0])).normalize();
            let axle = x0.rotation * (lf.x_body_link.rotation * axle_l);
            let c = tp(&x0, model.point_in_body(lf, d.centre));
            spin[lf.body] = Some((axle * ((v0 + v_rig) / r0), c));
        }
    }
    // Gears drive pinions, couplings pass spins on; repeat until settled.
    for _ in 0..4 {
        for (name, e) in &model.desc.elements {
            let what = format!("elements.{name}");
            match e {
                ElementDesc::GearMesh(d) => {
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
                }
                ElementDesc::ShaftCoupling(d) => {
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
                _ => {}
            }
        }
    }
    let v_lin = DVec3::new(v0, 0.0, 0.0);
    let states = w.body_states().to_vec();
    let twist = |b: usize| -> [f64; 6] {
        let com = states[b].pose.translation;
        let (om, v) = match spin[b] {
            Some((om, p)) => (om, v_lin + om.cross(com - p)),
            None => (DVec3::ZERO, v_lin),
        };
        [v.x, v.y, v.z, om.x, om.y, om.z]
    };
    let mut vel = vec![0.0; w.ndofs];
    for (bi, bl) in w.blocks.iter().enumerate() {
        match bl.kind {
            BlockKind::Free(b) => {
                vel[bl.offset..bl.offset + 6].copy_from_slice(&twist(b));
            }
            BlockKind::Multibody(_) => {
                let members: Vec<usize> = (0..nb)
                    .filter(
                        |&b| matches!(w.dynamics[b], BodyDyn::Link { block, .. } if block == bi),
                    )
                    .collect();
                let n = bl.ndofs;
                let mut a = DMatrix::zeros(6 * members.len(), n);
                let mut t = DVector::zeros(6 * members.len());
                for (k, &b) in members.iter().enumerate() {
                    let Some((_, j)) = w.body_jacobian(b) else {
                        continue;
                    };
                    a.view_mut((6 * k, 0), (6, n)).copy_from(&j);
                    let tw = twist(b);
                    for i in 0..6 {
                        t[6 * k + i] = tw[i];
                    }
                }
                let x = a
                    .clone()
                    .svd(true, true)
                    .solve(&t, 1e-12)
                    .map_err(|e| Error::simulation(0.0, format!("rolling start: {e}")))?;
                let res = (&a * &x - &t).amax();
                if res > 1e-6 * (1.0 + t.amax()) {
                    let names: Vec<&str> = members
                        .iter()
                        .map(|&b| model.bodies[b].name.as_str())
                        .collect();
                    return Err(Error::input(
                        &model.path,
                        format!(
                            "rolling start: the spins of [{}] are not consistent with their joints (residual {res:.3e}); a spinning wheel, pinion or rotor needs a revolute joint about its axle",
                            names.join(", ")
                        ),
                    ));
                }
                vel[bl.offset..bl.offset + n].copy_from_slice(x.as_slice());
            }
        }
    }
    w.set_velocities(&vel);
    Ok(())
}

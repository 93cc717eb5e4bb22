//! Linear rotor bearing between a stator and a spinning rotor: radial, axial
//! and tilt stiffness and damping; the spin about the axis is free.
//!
//! # Law
//! Bearing centre `p_s` fixed to the stator and `p_r` fixed to the rotor
//! (coincident at the URDF pose: concentric), axis `a_s` fixed to the stator
//! and `a_r` fixed to the rotor (parallel at the URDF pose). With
//! `d = p_r − p_s` split along `a_s` into axial `d_a = (d·a_s) a_s` and radial
//! `d_r = d − d_a`, relative velocity `v = v_r(p_r) − v_s(p_r)` split the same
//! way, the tilt vector `θ = θ n̂` (angle between `a_s` and `a_r`, about
//! `n̂ = a_s × a_r / |a_s × a_r|`) and the relative angular velocity
//! `ω = ω_r − ω_s` without its component along `a_s`:
//!
//! `F_r = −(k_r d_r + c_r v_r) − (k_a d_a + c_a v_a)` on the rotor at `p_r` [N],
//! `T_r = −(k_t θ + c_t ω_⊥)` on the rotor [N m],
//!
//! and the opposite force (at the same point `p_r`) and torque on the stator,
//! so momentum and angular momentum are conserved. Energy
//! `½ k_r |d_r|² + ½ k_a d_a² + ½ k_t θ²`. The law uses only the two axes and
//! the two centres, never the rotor's spin angle, so the rotor spins freely
//! and without limit. Isotropic radial stiffness (EV paper Table 1: k_i2 =
//! 4000 kN/m, the bearing stiffness of eqs. 6–7).
//!
//! # Eccentricity
//! The motor eccentricity of the EV paper's eq. 18 is `e = z_i2 − z_i1`
//! (stator minus rotor). The outputs give `e = p_s − p_r` in the stator link's
//! axes (`ex`, `ey`, `ez`; `ey` axial for a y-axis bearing), its radial size
//! `e_radial`, the tilt angle, the force on the rotor in the same axes, and
//! `ez_dyn`: `ez` minus its value at the first step of the run. The paper
//! measures its displacements from the static equilibrium, so its `e_i` is
//! `ez_dyn` of a run that starts in equilibrium; `ez` itself includes the
//! static sag of the rotor under the stator's load (`W/k_r`).
//!
//! # Left out
//! Bearing non-linearity (Hertz contact, clearance), speed-dependent
//! stiffness, friction torque about the axis, moment coupling of a bearing
//! pair beyond the lumped tilt stiffness.

use crate::error::Result;
use crate::force::build::{BuildCx, ElementKind};
use crate::force::*;
use crate::math::*;

/// Rotor bearing (see the module doc).
pub struct Bearing {
    pub name: String,
    pub group: Option<String>,
    pub stator: usize,
    pub rotor: usize,
    /// Bearing centre in the stator and rotor body frames.
    pub p_s: DVec3,
    pub p_r: DVec3,
    /// Axis (unit) in the stator and rotor body frames.
    pub a_s: DVec3,
    pub a_r: DVec3,
    /// Stator link axes in the stator body frame (output components).
    pub rot_sl: DQuat,
    pub kr: f64,
    pub cr: f64,
    pub ka: f64,
    pub ca: f64,
    pub kt: f64,
    pub ct: f64,
    /// `ez` at the first step of the run.
    pub ez0: Option<f64>,
}

/// Deflections and wrench of the bearing at one state.
#[derive(Clone, Copy, Debug)]
pub struct BearingState {
    /// Rotor centre relative to the stator centre [m, world].
    pub d: DVec3,
    pub d_radial: DVec3,
    pub d_axial: DVec3,
    /// Tilt vector [rad, world].
    pub tilt: DVec3,
    /// Force and torque on the rotor [N, N m, world]; point of action.
    pub force: DVec3,
    pub torque: DVec3,
    pub point: DVec3,
    /// Stator link axes in the world.
    pub rot_wl: DQuat,
}

impl Bearing {
    /// Bearing state at `s`.
    pub fn state(&self, s: &StateView) -> BearingState {
        let bs = &s.bodies[self.stator];
        let br = &s.bodies[self.rotor];
        let ps = bs.point(self.p_s);
        let pr = br.point(self.p_r);
        let a_s = bs.pose.rotation * self.a_s;
        let a_r = br.pose.rotation * self.a_r;
        let d = pr - ps;
        let d_axial = a_s * d.dot(a_s);
        let d_radial = d - d_axial;
        // Velocity of the rotor's and the stator's material points at p_r.
        let v_r = br.point_velocity(self.p_r);
        let v_s = bs.linvel + bs.angvel.cross(pr - bs.pose.translation);
        let v = v_r - v_s;
        let v_axial = a_s * v.dot(a_s);
        let v_radial = v - v_axial;
        let n = a_s.cross(a_r);
        let sin = n.length();
        let cos = a_s.dot(a_r);
        let angle = sin.atan2(cos);
        let tilt = if sin > 1e-300 { n * (angle / sin) } else { n };
        let w = br.angvel - bs.angvel;
        let w_perp = w - a_s * w.dot(a_s);
        let force =
            -(d_radial * self.kr + v_radial * self.cr) - (d_axial * self.ka + v_axial * self.ca);
        let torque = -(tilt * self.kt + w_perp * self.ct);
        BearingState {
            d,
            d_radial,
            d_axial,
            tilt,
            force,
            torque,
            point: pr,
            rot_wl: bs.pose.rotation * self.rot_sl,
        }
    }
}

impl ForceElement for Bearing {
    crate::force::element_identity!(bodies: [stator, rotor]);
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        let b = self.state(s);
        out.add_at_point(s, self.rotor, b.point, b.force);
        out.add_at_point(s, self.stator, b.point, -b.force);
        out.add_torque(self.rotor, b.torque);
        out.add_torque(self.stator, -b.torque);
    }
    fn potential_energy(&self, s: &StateView) -> f64 {
        let b = self.state(s);
        0.5 * (self.kr * b.d_radial.length_squared()
            + self.ka * b.d_axial.length_squared()
            + self.kt * b.tilt.length_squared())
    }
    fn outputs(&self) -> Vec<String> {
        crate::force::output_names("ex ey ez e_radial tilt fx fy fz ez_dyn")
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        let b = self.state(s);
        let inv = b.rot_wl.inverse();
        let e = inv * (-b.d);
        let f = inv * b.force;
        out.extend([
            e.x,
            e.y,
            e.z,
            b.d_radial.length(),
            b.tilt.length(),
            f.x,
            f.y,
            f.z,
            e.z - self.ez0.unwrap_or(e.z),
        ]);
    }
    fn save_internal(&self) -> Option<Snapshot> {
        Some(snapshot(&self.ez0))
    }
    fn restore_internal(&mut self, s: &Snapshot) {
        restore(&mut self.ez0, s)
    }
    fn advance(&mut self, s: &StateView, _dt: f64) {
        if self.ez0.is_none() {
            let b = self.state(s);
            self.ez0 = Some((b.rot_wl.inverse() * (-b.d)).z);
        }
    }
}

/// `type = "bearing"`: rotor bearing, radial, axial and tilt spring-dampers
/// between a stator and a rotor, spin free.
#[derive(Clone, Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingDesc {
    pub stator: String,
    pub rotor: String,
    /// Bearing centre in the stator link frame [m] (concentric at the URDF pose).
    pub origin: [f64; 3],
    /// Spin axis in the stator link frame.
    pub axis: [f64; 3],
    /// [N/m], [N s/m]
    pub radial_stiffness: f64,
    pub radial_damping: f64,
    /// [N/m], [N s/m]
    pub axial_stiffness: f64,
    pub axial_damping: f64,
    /// [N m/rad], [N m s/rad]
    pub tilt_stiffness: f64,
    pub tilt_damping: f64,
}

impl ElementKind for Bearing {
    const TYPE: &'static str = "bearing";
    type Desc = BearingDesc;
    fn build(d: &BearingDesc, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>> {
        let (ls, lr) = cx.two_links(
            ("stator", d.stator.as_str()),
            ("rotor", d.rotor.as_str()),
            " (make the rotor a separate body: a floating or continuous joint)",
        )?;
        let mut k = [0.0; 6];
        for (i, (key, v)) in [
            ("radial_stiffness", d.radial_stiffness),
            ("radial_damping", d.radial_damping),
            ("axial_stiffness", d.axial_stiffness),
            ("axial_damping", d.axial_damping),
            ("tilt_stiffness", d.tilt_stiffness),
            ("tilt_damping", d.tilt_damping),
        ]
        .into_iter()
        .enumerate()
        {
            k[i] = cx.nonneg(key, v)?;
        }
        let a_l = cx.unit("axis", d.axis)?;
        let p_s = cx.point(ls, d.origin);
        let x_s0 = cx.model.bodies[ls.body].x_world_body0;
        let x_r0 = cx.model.bodies[lr.body].x_world_body0;
        let p_w = tp(&x_s0, p_s);
        let p_r = tp(&x_r0.inverse(), p_w);
        let a_s = ls.x_body_link.rotation * a_l;
        let a_r = x_r0.rotation.inverse() * (x_s0.rotation * a_s);
        Ok(Box::new(Bearing {
            name: cx.name().to_string(),
            group: cx.group(),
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
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bearing() -> Bearing {
        Bearing {
            name: "b".into(),
            group: None,
            stator: 1,
            rotor: 2,
            p_s: DVec3::ZERO,
            p_r: DVec3::ZERO,
            a_s: DVec3::Y,
            a_r: DVec3::Y,
            rot_sl: DQuat::IDENTITY,
            kr: 4e6,
            cr: 10.0,
            ka: 2e6,
            ca: 5.0,
            kt: 1.4e4,
            ct: 1.0,
            ez0: None,
        }
    }

    fn states(rotor: BodyState) -> [BodyState; 3] {
        [BodyState::GROUND, BodyState::GROUND, rotor]
    }

    fn eval(b: &Bearing, st: &[BodyState]) -> Forces {
        let s = StateView::new(0.0, st, &[], &[], &[]);
        let mut f = Forces::new(3);
        b.add_forces(&s, &mut f);
        f
    }

    #[test]
    fn radial_axial_tilt_and_free_spin() {
        let b = bearing();
        // Radial offset of the rotor by 1 mm down and spinning fast: radial force only.
        let r = BodyState {
            pose: Pose::from_parts(DVec3::new(0.0, 0.0, -1e-3), DQuat::from_rotation_y(123.4)),
            linvel: DVec3::ZERO,
            angvel: DVec3::new(0.0, 250.0, 0.0),
        };
        let f = eval(&b, &states(r));
        assert!(
            (f.f[2] - DVec3::new(0.0, 0.0, 4000.0)).length() < 1e-6,
            "{:?}",
            f.f[2]
        );
        assert!(f.tau[2].length() < 1e-9, "spin is free: {:?}", f.tau[2]);
        assert!((f.f[1] + f.f[2]).length() < 1e-12);
        // Axial offset: axial stiffness.
        let r = BodyState {
            pose: Pose::from_translation(DVec3::new(0.0, 2e-4, 0.0)),
            linvel: DVec3::ZERO,
            angvel: DVec3::ZERO,
        };
        let f = eval(&b, &states(r));
        assert!((f.f[2].y + 400.0).abs() < 1e-9);
        // Tilt about x by 0.01 rad: restoring torque k_t θ, exact angle.
        let r = BodyState {
            pose: Pose::from_rotation(DQuat::from_rotation_x(0.01)),
            linvel: DVec3::ZERO,
            angvel: DVec3::ZERO,
        };
        let f = eval(&b, &states(r));
        assert!((f.tau[2].x + 1.4e4 * 0.01).abs() < 1e-9, "{:?}", f.tau[2]);
        assert!((f.tau[1] + f.tau[2]).length() < 1e-12);
    }

    #[test]
    fn outputs_give_eccentricity_stator_minus_rotor() {
        let mut b = bearing();
        let r = BodyState {
            pose: Pose::from_translation(DVec3::new(0.0, 0.0, 7e-4)),
            linvel: DVec3::ZERO,
            angvel: DVec3::ZERO,
        };
        let st = states(r);
        let s = StateView::new(0.0, &st, &[], &[], &[]);
        b.advance(&s, 1e-3);
        let mut out = Vec::new();
        b.eval_outputs(&s, &mut out);
        let names = b.outputs();
        let get = |n: &str| out[names.iter().position(|x| x == n).unwrap()];
        assert!((get("ez") + 7e-4).abs() < 1e-15);
        assert!((get("fz") + 4e6 * 7e-4).abs() < 1e-9);
        assert_eq!(get("ez_dyn"), 0.0);
        assert!((b.potential_energy(&s) - 0.5 * 4e6 * 49e-8).abs() < 1e-9);
    }
}

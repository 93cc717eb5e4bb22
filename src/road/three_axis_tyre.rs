//! Three-direction linear tyre: a spring-damper from the rim to the road,
//! with vertical lift-off.
//!
//! Wheel centre `c`, spin axis `a` (unit, world) and unloaded radius R of the
//! rim body; the contact point is the lowest point of the wheel circle,
//! `p = c − R û` with `û = (ẑ − (ẑ·a) a)/|ẑ − (ẑ·a) a|` (the in-plane
//! direction closest to vertical: a cambered wheel touches off the centre
//! line), so wheel spin does not move it. Its material velocity is
//! `v = v_c + ω × (p − c)` (the contact-patch slip velocity). The horizontal
//! springs act on the rim's material point `m` that was the contact point at
//! the URDF pose, against a ground anchor `(a_x, a_y)` where it stood then.
//! With the road height `h` and rate `ḣ` of the tyre's excitation slot:
//!
//! - vertical (radial) deflection `δ_z = h − p_z` [m] (road surface at z = h),
//!   `F_z = max(0, k_z δ_z + c_z (ḣ − v_z))` while `δ_z > 0`, else 0;
//! - longitudinal (circumferential) `F_x = −k_x (m_x − a_x) − c_x v_x` and
//!   lateral `F_y = −k_y (m_y − a_y) − c_y v_y`, world axes, while `δ_z > 0`,
//!   else 0 (no contact, no grip);
//!
//! all acting on the rim at `p`.
//!
//! Contact history (advanced once per step, before evaluation): while the
//! tyre is off the road (`δ_z ≤ 0` with lift-off), the material point and the
//! anchor follow the current contact point `p`, so a touchdown starts with
//! undeflected horizontal springs (a re-contact at the old anchor would put
//! the stored spring energy back in at once). With a friction coefficient μ
//! the horizontal spring force is limited to `μ F_z`: beyond it the anchor
//! slides along the deflection until `|K_h d| = μ F_z` (elastic–Coulomb
//! contact; the damping part is not limited). In contact without sliding the
//! law is stateless, so linearization sees the full horizontal stiffness.
//!
//! For small wheel rotations φ about the axle
//! the material point moves by `−R φ` along x: a wheel that rolls (hub
//! moving x = R φ) leaves the circumferential spring undeflected, a wheel held
//! against rotation loads it; the vertical law does not depend on φ (a
//! material contact point would rise by `R φ²/2` and give the spin a negative
//! stiffness `−F_z R`). Energy `½ (k_x d_x² + k_y d_y² + k_z δ_z²)` in
//! contact. With `lift_off = false` the vertical law is the bilateral
//! `F_z = k_z δ_z + c_z δ̇_z` and the horizontal springs act at every height.
//!
//! This is the equivalent 3-DOF tyre spring-damper of Liu et al., "Integrated
//! dynamic modeling and simulation of wheeled vehicle with outer-rotor
//! in-wheel motors and key units", Machines 12 (2024) 624, §3.1.3, Fig. 5 and
//! Table 4 (radial, lateral and circumferential stiffness and damping).
//!
//! Left out: slip dynamics of a rolling tyre (the anchor stands still: a
//! standing vehicle on a rig or a rolling road with vertical excitation; the
//! horizontal springs are valid for small displacements and rotations
//! between touchdowns), the contact patch and enveloping, road slope, the radial
//! direction of a cambered wheel (the radial stiffness acts vertically;
//! cos 5° = 0.996), and toe/heading dependence of the horizontal directions
//! (world axes).

use crate::error::Result;
use crate::force::build::{BuildCx, ElementKind};
use crate::force::*;
use crate::math::*;

pub struct ThreeAxisTyre {
    pub name: String,
    pub group: Option<String>,
    pub rim: usize,
    /// Wheel centre in the rim body frame [m].
    pub centre_b: DVec3,
    /// Unit spin axis in the rim body frame.
    pub axis_b: DVec3,
    /// Unloaded radius [m].
    pub radius: f64,
    /// Material point carrying the horizontal springs, in the rim body frame
    /// [m] (state: reset at touchdown).
    pub material_b: DVec3,
    /// Ground anchor (world x, y) of the horizontal springs [m] (state: reset
    /// at touchdown, moved by sliding).
    pub anchor: [f64; 2],
    /// Friction coefficient limiting the horizontal spring force (none: no limit).
    pub friction: Option<f64>,
    /// Stiffness along world x, y, z [N/m].
    pub k: DVec3,
    /// Damping along world x, y, z [N s/m].
    pub c: DVec3,
    pub lift_off: bool,
    /// Excitation slot carrying the road height under this tyre.
    pub slot: usize,
}

/// Deflections and force of one evaluation.
#[derive(Clone, Copy, Debug)]
pub struct TyreContact {
    /// Contact point (lowest point of the wheel) [m, world].
    pub p: DVec3,
    /// Horizontal displacement from the anchor and vertical deflection `δ_z` [m].
    pub d: DVec3,
    /// Force on the rim at `p` [N, world].
    pub f: DVec3,
    /// Whether the tyre touches the road (`δ_z > 0`, or always without lift-off).
    pub in_contact: bool,
}

/// Lowest point of a wheel circle (centre `c`, unit spin axis `a`, radius `r`).
pub fn lowest_point(c: DVec3, a: DVec3, r: f64) -> DVec3 {
    let u = DVec3::Z - a * a.z;
    let n = u.length();
    // A wheel lying flat (axis vertical) has no lowest point; use the centre height.
    if n < 1e-9 { c } else { c - u * (r / n) }
}

impl ThreeAxisTyre {
    /// Contact state at the current state.
    pub fn contact(&self, s: &StateView) -> TyreContact {
        let b = &s.bodies[self.rim];
        let c = b.point(self.centre_b);
        let a = b.pose.rotation * self.axis_b;
        let p = lowest_point(c, a, self.radius);
        let v = b.linvel + b.angvel.cross(p - b.pose.translation);
        let m = b.point(self.material_b);
        let ex = s.excitation[self.slot];
        let d = DVec3::new(m.x - self.anchor[0], m.y - self.anchor[1], ex.z - p.z);
        let dz_rate = ex.zd - v.z;
        let in_contact = !self.lift_off || d.z > 0.0;
        if !in_contact {
            return TyreContact {
                p,
                d,
                f: DVec3::ZERO,
                in_contact,
            };
        }
        let mut fz = self.k.z * d.z + self.c.z * dz_rate;
        if self.lift_off {
            fz = fz.max(0.0);
        }
        let f = DVec3::new(
            -self.k.x * d.x - self.c.x * v.x,
            -self.k.y * d.y - self.c.y * v.y,
            fz,
        );
        TyreContact {
            p,
            d,
            f,
            in_contact,
        }
    }
}

impl ThreeAxisTyre {
    /// Updates the contact history from the current state: follow the contact
    /// point while off the road; slide the anchor beyond the friction limit.
    pub fn update_contact(&mut self, s: &StateView) {
        let c = self.contact(s);
        let b = &s.bodies[self.rim];
        if !c.in_contact {
            self.material_b = tp(&b.pose.inverse(), c.p);
            self.anchor = [c.p.x, c.p.y];
            return;
        }
        if let Some(mu) = self.friction {
            let fs = DVec3::new(self.k.x * c.d.x, self.k.y * c.d.y, 0.0).length();
            let limit = mu * c.f.z;
            if fs > limit && fs > 0.0 {
                let m = b.point(self.material_b);
                let scale = limit / fs;
                self.anchor = [m.x - c.d.x * scale, m.y - c.d.y * scale];
            }
        }
    }
}

impl ForceElement for ThreeAxisTyre {
    crate::force::element_identity!(bodies: [rim]);
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        let c = self.contact(s);
        if c.in_contact {
            out.add_at_point(s, self.rim, c.p, c.f);
        }
    }
    fn potential_energy(&self, s: &StateView) -> f64 {
        let c = self.contact(s);
        if c.in_contact {
            0.5 * (self.k * c.d * c.d).element_sum()
        } else {
            0.0
        }
    }
    fn outputs(&self) -> Vec<String> {
        crate::force::output_names("fx fy fz dx dy dz road_z")
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        let c = self.contact(s);
        out.extend([
            c.f.x,
            c.f.y,
            c.f.z,
            c.d.x,
            c.d.y,
            c.d.z,
            s.excitation[self.slot].z,
        ]);
    }
    fn advance(&mut self, s: &StateView, _dt: f64) {
        self.update_contact(s);
    }
    fn save_internal(&self) -> Option<Snapshot> {
        Some(snapshot(&(self.material_b, self.anchor)))
    }
    fn restore_internal(&mut self, s: &Snapshot) {
        let mut x = (self.material_b, self.anchor);
        restore(&mut x, s);
        (self.material_b, self.anchor) = x;
    }
    fn excitation_slot(&self) -> Option<usize> {
        Some(self.slot)
    }
}

/// `type = "three_axis_tyre"`: three-direction linear tyre from the rim to the
/// road: vertical at the lowest point of the wheel from the road height of its
/// slot (lift-off optional), longitudinal and lateral from the rim's URDF-pose
/// contact point to a ground anchor.
#[derive(Clone, Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThreeAxisTyreDesc {
    pub rim: String,
    /// Wheel centre in the rim link frame [m].
    pub centre: [f64; 3],
    /// Spin axis in the rim link frame.
    pub axis: [f64; 3],
    /// Unloaded radius [m].
    pub radius: f64,
    /// Vertical (radial) stiffness [N/m].
    pub radial_stiffness: f64,
    /// Lateral (world y) stiffness [N/m].
    pub lateral_stiffness: f64,
    /// Longitudinal (circumferential, world x) stiffness [N/m].
    pub circumferential_stiffness: f64,
    /// [N s/m]
    pub radial_damping: f64,
    pub lateral_damping: f64,
    pub circumferential_damping: f64,
    /// `true`: no pull and no horizontal grip while the point is above the road.
    pub lift_off: bool,
    /// Friction coefficient μ limiting the horizontal force to μ F_z (the
    /// anchor slides beyond it); default: no limit.
    #[serde(default)]
    pub friction: Option<f64>,
}

impl ElementKind for ThreeAxisTyre {
    const TYPE: &'static str = "three_axis_tyre";
    type Desc = ThreeAxisTyreDesc;
    fn build(d: &ThreeAxisTyreDesc, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>> {
        if let Some(mu) = d.friction {
            cx.nonneg("friction", mu)?;
        }
        cx.nonneg_each([
            ("radial_stiffness", d.radial_stiffness),
            ("lateral_stiffness", d.lateral_stiffness),
            ("circumferential_stiffness", d.circumferential_stiffness),
            ("radial_damping", d.radial_damping),
            ("lateral_damping", d.lateral_damping),
            ("circumferential_damping", d.circumferential_damping),
        ])?;
        if !(d.radius > 0.0 && d.radius.is_finite()) {
            return Err(cx.err("radius must be > 0"));
        }
        let lr = cx.moving_link(&d.rim, "rim")?;
        let a_l = DVec3::from_array(d.axis);
        if !(a_l.length() > 1e-9 && a_l.is_finite()) {
            return Err(cx.err("axis must be a non-zero vector"));
        }
        let centre_b = cx.point(lr, d.centre);
        let axis_b = lr.x_body_link.rotation * a_l.normalize();
        let x0 = cx.model.bodies[lr.body].x_world_body0;
        let a_w = x0.rotation * axis_b;
        if a_w.z.abs() > 0.999 {
            return Err(cx.err(
                "the spin axis is vertical at the URDF pose; a tyre needs a wheel standing on the road",
            ));
        }
        let p0 = lowest_point(tp(&x0, centre_b), a_w, d.radius);
        let slot = cx.road_slot();
        Ok(Box::new(ThreeAxisTyre {
            name: cx.name().to_string(),
            group: cx.group(),
            rim: lr.body,
            centre_b,
            axis_b,
            radius: d.radius,
            material_b: tp(&x0.inverse(), p0),
            anchor: [p0.x, p0.y],
            friction: d.friction,
            k: DVec3::new(
                d.circumferential_stiffness,
                d.lateral_stiffness,
                d.radial_stiffness,
            ),
            c: DVec3::new(
                d.circumferential_damping,
                d.lateral_damping,
                d.radial_damping,
            ),
            lift_off: d.lift_off,
            slot,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wheel of radius 0.5 with spin axis y, centre at the body origin.
    fn tyre(lift_off: bool) -> ThreeAxisTyre {
        ThreeAxisTyre {
            name: "t".into(),
            group: None,
            rim: 1,
            centre_b: DVec3::ZERO,
            axis_b: DVec3::Y,
            radius: 0.5,
            material_b: DVec3::new(0.0, 0.0, -0.5),
            anchor: [0.0, 0.0],
            friction: None,
            k: DVec3::new(1.0e6, 2.5e5, 1.0e6),
            c: DVec3::new(200.0, 200.0, 200.0),
            lift_off,
            slot: 0,
        }
    }

    fn states(z: f64, rot: DQuat, v: DVec3, w: DVec3) -> Vec<BodyState> {
        vec![
            BodyState::GROUND,
            BodyState {
                pose: Pose::from_parts(DVec3::new(0.01, -0.02, z), rot),
                linvel: v,
                angvel: w,
            },
        ]
    }

    fn eval(t: &ThreeAxisTyre, b: &[BodyState], h: f64, hd: f64) -> Forces {
        let ex = [Excitation { z: h, zd: hd }];
        let s = StateView::new(0.0, b, &[], &ex, &[]);
        let mut f = Forces::new(2);
        t.add_forces(&s, &mut f);
        f
    }

    #[test]
    fn linear_law_in_contact() {
        // Contact point 2 mm below the road, moving (0.1, 0.2, −0.3) m/s.
        let t = tyre(true);
        let v = DVec3::new(0.1, 0.2, -0.3);
        let b = states(0.498, DQuat::IDENTITY, v, DVec3::ZERO);
        let f = eval(&t, &b, 0.0, 0.05);
        let fx = -1.0e6 * 0.01 - 200.0 * 0.1;
        let fy = -2.5e5 * -0.02 - 200.0 * 0.2;
        let fz = 1.0e6 * 0.002 + 200.0 * (0.05 + 0.3);
        assert!((f.f[1] - DVec3::new(fx, fy, fz)).length() < 1e-9);
        // Moment about the centre of mass: r × F with r = (0, 0, −0.5).
        let tau = DVec3::new(0.0, 0.0, -0.5).cross(DVec3::new(fx, fy, fz));
        assert!((f.tau[1] - tau).length() < 1e-9);
    }

    #[test]
    fn lift_off_releases_all_directions() {
        let t = tyre(true);
        let b = states(
            0.501,
            DQuat::IDENTITY,
            DVec3::new(0.1, 0.0, 0.0),
            DVec3::ZERO,
        );
        let f = eval(&t, &b, 0.0, 0.0);
        assert_eq!(f.f[1], DVec3::ZERO);
        // In contact but pulling away fast: vertical force clamped at zero,
        // horizontal springs still act.
        let b = states(
            0.4999,
            DQuat::IDENTITY,
            DVec3::new(0.0, 0.0, 10.0),
            DVec3::ZERO,
        );
        let f = eval(&t, &b, 0.0, 0.0);
        assert_eq!(f.f[1].z, 0.0);
        assert!((f.f[1].x + 1.0e6 * 0.01).abs() < 1e-9);
        // Without lift-off the law is bilateral.
        let t = tyre(false);
        let b = states(0.501, DQuat::IDENTITY, DVec3::ZERO, DVec3::ZERO);
        let f = eval(&t, &b, 0.0, 0.0);
        assert!((f.f[1].z - 1.0e6 * -0.001).abs() < 1e-9);
    }

    #[test]
    fn spin_moves_the_material_point_not_the_contact() {
        // Rotation φ about the axle: the vertical force and its point stay,
        // the circumferential spring sees the material point at −R sin φ and
        // the damper the slip velocity −R ω.
        let t = tyre(true);
        let phi = 0.02;
        let b = states(
            0.499,
            DQuat::from_rotation_y(phi),
            DVec3::ZERO,
            DVec3::new(0.0, 2.0, 0.0),
        );
        let f = eval(&t, &b, 0.0, 0.0);
        let fx = -1.0e6 * (0.01 - 0.5 * phi.sin()) - 200.0 * (-0.5 * 2.0);
        assert!((f.f[1].x - fx).abs() < 1e-6, "{} vs {fx}", f.f[1].x);
        assert!((f.f[1].z - 1.0e6 * 0.001).abs() < 1e-9);
        // Torque about the centre from F at (0.01, −0.02, −0.001) relative… at r = (0, 0, −0.5).
        let r = DVec3::new(0.0, 0.0, -0.5);
        assert!((f.tau[1] - r.cross(f.f[1])).length() < 1e-9);
    }

    fn view<'a>(b: &'a [BodyState], ex: &'a [Excitation]) -> StateView<'a> {
        StateView::new(0.0, b, &[], ex, &[])
    }

    #[test]
    fn touchdown_starts_undeflected_and_friction_limits_the_grip() {
        let mut t = tyre(true);
        let ex = [Excitation { z: 0.0, zd: 0.0 }];
        // Airborne 5 mm above the road, displaced 1 cm and turned 0.1 rad.
        let b = states(0.505, DQuat::from_rotation_y(0.1), DVec3::ZERO, DVec3::ZERO);
        t.update_contact(&view(&b, &ex));
        assert_eq!(t.anchor, [0.01, -0.02]);
        // Touchdown at the same place: no horizontal force.
        let b = states(0.499, DQuat::from_rotation_y(0.1), DVec3::ZERO, DVec3::ZERO);
        let f = eval(&t, &b, 0.0, 0.0);
        assert!(
            f.f[1].x.abs() < 1e-9 && f.f[1].y.abs() < 1e-9,
            "{:?}",
            f.f[1]
        );
        assert!((f.f[1].z - 1.0e3).abs() < 1e-6);
        // Moving 2 mm forward in contact with μ = 0.8: spring force 2 kN
        // exceeds μ F_z = 800 N, the anchor slides to leave 0.8 mm.
        t.friction = Some(0.8);
        let b = vec![
            BodyState::GROUND,
            BodyState {
                pose: Pose::from_parts(
                    DVec3::new(0.012, -0.02, 0.499),
                    DQuat::from_rotation_y(0.1),
                ),
                linvel: DVec3::ZERO,
                angvel: DVec3::ZERO,
            },
        ];
        t.update_contact(&view(&b, &ex));
        let f = eval(&t, &b, 0.0, 0.0);
        assert!((f.f[1].x + 800.0).abs() < 1e-6, "{:?}", f.f[1]);
        // Without friction the anchor stays.
        t.friction = None;
        t.anchor = [0.01, -0.02];
        t.update_contact(&view(&b, &ex));
        assert_eq!(t.anchor, [0.01, -0.02]);
    }

    #[test]
    fn cambered_wheel_touches_at_the_lowest_point() {
        // Axis tilted by γ about x: lowest point offset by R sin γ sideways and
        // R cos γ below the centre.
        let g: f64 = 5f64.to_radians();
        let a = DQuat::from_rotation_x(-g) * DVec3::Y;
        let p = lowest_point(DVec3::new(0.0, 0.0, 1.0), a, 0.55);
        let want = DVec3::new(0.0, -0.55 * g.sin(), 1.0 - 0.55 * g.cos());
        assert!((p - want).length() < 1e-12, "{p} vs {want}");
    }
}

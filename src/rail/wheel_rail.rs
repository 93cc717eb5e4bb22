//! Wheel–rail contact: one wheel of a wheelset on its rail, with the
//! linearised (equivalent-cone) geometry of [`crate::rail::profile`], the
//! Hertz + Kalker + Shen–Hedrick–Elkins law of [`crate::rail::contact`] and
//! the track irregularity of [`crate::rail::track`].
//!
//! ## Geometry (per wheel; left s = +1 at y = +b, right s = −1)
//! With the wheel body's current pose: axle direction a (unit, world), the
//! nominal rolling-circle centre C, the downward unit vector in the wheel
//! plane d = (−ẑ + a_z a)/|·|, and the rail at the track distance
//! x_s = C_x (+ V_rig t on a rolling rig) at lateral position
//! y_r = s b + y_irr,s and height z_r = z_irr,s:
//! - lateral offset of the wheel on its rail Δy = C_y − y_r [m];
//! - rolling radius r = r₀ + s λ Δy (equivalent conicity λ; Wickens 2003,
//!   ch. 2: r_L = r₀ + λy, r_R = r₀ − λy);
//! - contact point on the wheel P = C − Δy a + r d (under the rail);
//! - contact normal n = cos δ₀ (−d) − s sin δ₀ a: the cone normal, tilted by
//!   the nominal contact angle δ₀ towards the track centre and fixed in the
//!   wheelset, so the wheelset roll φ = λ y / b that the two Hertz springs
//!   produce tilts the normals and gives the gravitational stiffness
//!   −2 N cos δ₀ sin φ ≈ −W λ y / b;
//! - the irregular track begins at the foremost wheel's start position
//!   s₀ and fades in over a length L_f, z_irr, y_irr → w z_irr, w y_irr
//!   with w = ½(1 − cos(π (s − s₀)/L_f)) on [s₀, s₀ + L_f] (0 before, 1
//!   after): the run starts from the static equilibrium on perfect track
//!   and enters the irregular track smoothly;
//! - normal approach δ = (z_r − P_z) n_z [m], rate
//!   δ̇ = (z_r' ṡ − v_g,z) n_z with ṡ the wheel's speed along the rails and
//!   v_g the velocity of the (non-spinning) contact point.
//!
//! ## Forces
//! [`crate::rail::WheelRailContact::contact_forces`] with the rigid-motion
//! creepages of [`crate::rail::ContactKinematics::from_rigid_motion`]:
//! the rail material is at rest (on a rolling rig it moves at −V_rig x̂
//! from the first step on),
//! slip = velocity of the wheel material point at P. The normal force, the
//! tangential creep forces and the spin moment act on the wheel at P
//! (the rail receives the opposite). Flange contact: the linear flange spring
//! of [`crate::rail::profile`], per wheel: F_y = −k_f (Δy − c) on the left
//! wheel when Δy > c, F_y = −k_f (Δy + c) on the right wheel when Δy < −c,
//! at P.
//!
//! ## Before the first step
//! A vehicle at rest on equivalent cones has only the weak gravitational
//! stiffness W λ / b laterally (17 kN/m per metro wheelset), and the small
//! left/right load differences of an asymmetric bogie (the gearbox sits on
//! one side) tilt the summed normal forces enough to push a resting
//! wheelset onto its flange. Running, the lateral creep forces centre it.
//! So that the static equilibrium and the rolling start describe the
//! running vehicle, each wheel is held at its rail by a lateral spring of
//! 1e7 N/m (F_y = −k Δy) until the first step; from then on only contact,
//! creep and flange forces act. The linear analysis at rest (which has no
//! creep) sees this spring in place of the rolling creep forces. On a
//! rolling rig the rails also start moving with the first step.
//!
//! ## Creep law choice
//! Kalker's linear theory with Shen–Hedrick–Elkins saturation (the law of
//! [`crate::rail::contact`]); FASTSIM and Polach are not used: for the
//! small creepages of straight-track running below adhesion the three agree
//! to within the uncertainty of the friction coefficient, and the closed form
//! costs a few hundred floating-point operations per wheel and step.
//!
//! ## Explicit-integration limit at low speed
//! Below saturation the creep force is a damper on the slip velocity with
//! coefficient C = f₁₁/V (f₂₂/V laterally). An explicit step dt on a body of
//! effective mass m_e at the contact (1/m_e = 1/m + (r × u)ᵀ I⁻¹ (r × u) for
//! the slip direction u, r from the centre of mass to P) is stable for
//! C dt / m_e < 2. The element therefore limits the coefficient to
//! C dt / m_e ≤ 0.5 by scaling the slip it passes to the law (longitudinal
//! by κ_x, lateral and spin by κ_y, κ = min(1, 0.5 m_e /(C dt))). With the
//! metro defaults (m_e ≈ 200 kg for a wheel half, f₁₁ ≈ 7.8e6 N at 43 kN,
//! dt = 1e-4 s) κ = 1 above ≈ 8 m/s: the law is exact there, and below it
//! the adhesion is softened (larger slip for the same force) as the
//! creep regularisation of the law already does near standstill. The factors
//! are an output (`kappa_x`, `kappa_y`). m_e uses the wheel body alone, which
//! is a lower bound when other bodies are jointed to it.
//!
//! ## Left out
//! Non-linear profile pairs and two-point contact (the equivalent cone
//! stands for them), contact-angle variation (Wickens' ε = 0), rail
//! flexibility and the track's own dynamics (the rails are rigid; the
//! optional Hunt–Crossley factor of the law gives contact damping),
//! the slope of the irregular rail in the contact frame (below 1e-2 rad),
//! curves.

use crate::error::{Error, Result as EResult};
use crate::force::build::{BuildCx, ElementKind};
use crate::force::*;
use crate::math::*;
use crate::model::Model;
use crate::rail::track::TrackIrregularity;
use crate::rail::track::TrackTable;
use crate::rail::vehicle::{RailwayDesc, max_speed, rail_err, railway, rig_speed, world_point};
use crate::rail::{
    ContactForces, ContactFrame, ContactKinematics, ContactSpec, RailError, WheelRailContact,
    WheelRailProfile, WheelRailProfileSpec,
};
use serde::Deserialize;
use std::sync::Arc;

/// Everything needed to build a [`WheelRail`].
pub struct WheelRailSetup<'a> {
    pub name: String,
    pub group: Option<String>,
    pub body: usize,
    /// Nominal rolling-circle centre in the body frame [m].
    pub centre_b: DVec3,
    /// Axle direction (unit) in the body frame.
    pub axle_b: DVec3,
    pub left: bool,
    pub contact: &'a ContactSpec,
    pub profile: &'a WheelRailProfileSpec,
    /// Rail irregularity table (None: perfect track).
    pub track: Option<Arc<TrackTable>>,
    /// Start of the irregular track and length of its fade-in [m].
    pub track_start: f64,
    pub track_fade: f64,
    /// Rolling-rig speed [m/s] (0: the vehicle runs along the track).
    pub rig_speed: f64,
    /// Mass [kg] and inertia about the centre of mass in body axes [kg m²]
    /// of the wheel body, for the explicit-integration limit.
    pub mass: f64,
    pub inertia_b: DMat3,
    /// Step [s].
    pub dt: f64,
}

/// One wheel on its rail.
pub struct WheelRail {
    name: String,
    group: Option<String>,
    body: usize,
    centre_b: DVec3,
    axle_b: DVec3,
    side: f64,
    law: WheelRailContact,
    r0: f64,
    lambda: f64,
    b: f64,
    cos_d0: f64,
    sin_d0: f64,
    clearance: f64,
    k_flange: f64,
    track: Option<Arc<TrackTable>>,
    track_start: f64,
    track_fade: f64,
    rig_speed: f64,
    /// Set by the first step: before it (static equilibrium, rolling start,
    /// step check) the rig's rails stand and the wheel is held laterally at
    /// its rail (see the file doc).
    running: bool,
    mass: f64,
    inertia_b: DMat3,
    dt: f64,
}

/// Cosine fade-in w(u) = ½(1 − cos πu) on [0, 1] and dw/du.
fn fade_in(u: f64) -> (f64, f64) {
    if u >= 1.0 {
        (1.0, 0.0)
    } else if u <= 0.0 {
        (0.0, 0.0)
    } else {
        let a = std::f64::consts::PI * u;
        (0.5 * (1.0 - a.cos()), 0.5 * std::f64::consts::PI * a.sin())
    }
}

/// Lateral stiffness holding a wheel at its rail before the first step [N/m].
const REST_LATERAL_STIFFNESS: f64 = 1.0e7;

/// Largest creep damping per step relative to the effective mass.
const CREEP_STEP_LIMIT: f64 = 0.5;

/// One evaluation.
#[derive(Clone, Copy, Debug, Default)]
pub struct WheelRailEval {
    /// Contact point on the wheel [m, world].
    pub point: DVec3,
    /// Force on the wheel (contact + flange) [N, world].
    pub force: DVec3,
    /// Spin moment on the wheel [N m, world].
    pub moment: DVec3,
    pub contact: ContactForces,
    /// Normal approach [m].
    pub penetration: f64,
    /// Lateral offset of the wheel on its rail Δy [m].
    pub lateral_offset: f64,
    /// Rolling radius [m].
    pub rolling_radius: f64,
    /// Lateral flange force [N].
    pub flange: f64,
    /// Rail height and lateral irregularity under the wheel [m].
    pub rail_z: f64,
    pub rail_y: f64,
    /// Creep-damping limit factors (1: exact law).
    pub kappa_x: f64,
    pub kappa_y: f64,
}

impl WheelRail {
    /// Validates the laws.
    pub fn new(s: WheelRailSetup) -> Result<Self, RailError> {
        let law = WheelRailContact::new(s.contact)?;
        let prof = WheelRailProfile::new(s.profile)?;
        if !(s.dt > 0.0 && s.mass > 0.0) {
            return Err(RailError::Inconsistent(
                "wheel_rail: the wheel body needs a mass and the scenario a step > 0".into(),
            ));
        }
        let d0 = s.profile.nominal_contact_angle_rad;
        Ok(Self {
            name: s.name,
            group: s.group,
            body: s.body,
            centre_b: s.centre_b,
            axle_b: s.axle_b.normalize(),
            side: if s.left { 1.0 } else { -1.0 },
            law,
            r0: prof.nominal_rolling_radius(),
            lambda: s.profile.equivalent_conicity,
            b: s.profile.contact_half_distance_m,
            cos_d0: d0.cos(),
            sin_d0: d0.sin(),
            clearance: s.profile.flangeway_clearance_m,
            k_flange: s.profile.flange_stiffness_n_per_m,
            track: s.track,
            track_start: s.track_start,
            track_fade: s.track_fade,
            rig_speed: s.rig_speed,
            running: false,
            mass: s.mass,
            inertia_b: s.inertia_b,
            dt: s.dt,
        })
    }

    /// Nominal rolling radius r₀ [m].
    pub fn nominal_radius(&self) -> f64 {
        self.r0
    }

    /// The wheel body.
    pub fn body(&self) -> usize {
        self.body
    }

    /// Axle direction in the body frame.
    pub fn axle_in_body(&self) -> DVec3 {
        self.axle_b
    }

    fn m_eff(&self, st: &BodyState, r: DVec3, u: DVec3) -> f64 {
        let rot = DMat3::from_quat(st.pose.rotation);
        let i_w = rot * self.inertia_b * rot.transpose();
        let w = r.cross(u);
        let inv = 1.0 / self.mass + w.dot(i_w.inverse() * w);
        1.0 / inv
    }

    /// Contact evaluation at the current state (pure).
    pub fn evaluate(&self, s: &StateView) -> WheelRailEval {
        let st = &s.bodies[self.body];
        let a = st.pose.rotation * self.axle_b;
        let c = st.point(self.centre_b);
        let v_c = st.point_velocity(self.centre_b);
        let dist = c.x + self.rig_speed * s.t;
        let (zr, yr, dzr) = match &self.track {
            Some(t) if dist > self.track_start => {
                let (x, dx) = t.sample_with_derivative(dist);
                let (z, y, dz) = if self.side > 0.0 {
                    (x.z_left, x.y_left, dx.z_left)
                } else {
                    (x.z_right, x.y_right, dx.z_right)
                };
                let (w, dw) = fade_in((dist - self.track_start) / self.track_fade);
                (w * z, w * y, w * dz + dw / self.track_fade * z)
            }
            _ => (0.0, 0.0, 0.0),
        };
        let y_rail = self.side * self.b + yr;
        let dy = c.y - y_rail;
        let r = self.r0 + self.side * self.lambda * dy;
        let down = (DVec3::new(0.0, 0.0, -1.0) + a * a.z).normalize();
        let rc = -a * dy + down * r;
        let p = c + rc;
        let n = -down * self.cos_d0 - a * (self.side * self.sin_d0);
        let pen = (zr - p.z) * n.z;
        let omega = st.angvel;
        let spin = a * omega.dot(a);
        let v_geo = v_c + (omega - spin).cross(rc);
        let v_rig = if self.running { self.rig_speed } else { 0.0 };
        let v_rail = DVec3::new(-v_rig, 0.0, 0.0);
        let s_dot = v_c.x - v_rail.x;
        let pen_rate = (dzr * s_dot - v_geo.z) * n.z;
        let rolling = a.cross(DVec3::Z);
        let frame = match ContactFrame::new(rolling.to_array(), n.to_array()) {
            Ok(f) => f,
            Err(_) => {
                // Axle vertical: no rolling direction; no contact.
                return WheelRailEval {
                    point: p,
                    kappa_x: 1.0,
                    kappa_y: 1.0,
                    ..Default::default()
                };
            }
        };
        let mut kin = ContactKinematics::from_rigid_motion(
            &frame,
            pen,
            pen_rate,
            v_c.to_array(),
            omega.to_array(),
            rc.to_array(),
            v_rail.to_array(),
            [0.0; 3],
        );
        // Explicit-integration limit of the creep damping (file doc).
        let (mut kx, mut ky) = (1.0, 1.0);
        let n_el = self.law.hertz().normal_force(pen);
        if n_el > 0.0 {
            let (f11, f22, _, _) = self.law.creep_coefficients(n_el);
            let ve = self.law.spec().creep_regularisation_speed_m_s;
            let vd = (kin.rolling_speed_m_s.powi(2) + ve * ve).sqrt();
            let r_com = p - st.pose.translation;
            let tx = DVec3::from_array(frame.t_x);
            let ty = DVec3::from_array(frame.t_y);
            let cx = f11 / vd;
            let cy = f22 / vd;
            kx = (CREEP_STEP_LIMIT * self.m_eff(st, r_com, tx) / (cx * self.dt)).min(1.0);
            ky = (CREEP_STEP_LIMIT * self.m_eff(st, r_com, ty) / (cy * self.dt)).min(1.0);
            kin.slip_x_m_s *= kx;
            kin.slip_y_m_s *= ky;
            kin.spin_rad_s *= ky;
        }
        let cf = self.law.contact_forces(&kin);
        let (f, m) = cf.to_common(&frame);
        let mut force = DVec3::from_array(f);
        let flange = if self.side > 0.0 && dy > self.clearance {
            -self.k_flange * (dy - self.clearance)
        } else if self.side < 0.0 && dy < -self.clearance {
            -self.k_flange * (dy + self.clearance)
        } else {
            0.0
        };
        force.y += flange;
        if !self.running {
            force.y -= REST_LATERAL_STIFFNESS * dy;
        }
        WheelRailEval {
            point: p,
            force,
            moment: DVec3::from_array(m),
            contact: cf,
            penetration: pen,
            lateral_offset: dy,
            rolling_radius: r,
            flange,
            rail_z: zr,
            rail_y: yr,
            kappa_x: kx,
            kappa_y: ky,
        }
    }
}

impl ForceElement for WheelRail {
    crate::force::element_identity!(bodies: [body]);
    fn advance(&mut self, _s: &StateView, _dt: f64) {
        self.running = true;
    }
    fn save_internal(&self) -> Option<Snapshot> {
        Some(snapshot(&self.running))
    }
    fn restore_internal(&mut self, s: &Snapshot) {
        restore(&mut self.running, s)
    }
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        let e = self.evaluate(s);
        if e.force != DVec3::ZERO || e.moment != DVec3::ZERO {
            out.add_at_point(s, self.body, e.point, e.force);
            out.add_torque(self.body, e.moment);
        }
    }
    fn potential_energy(&self, s: &StateView) -> f64 {
        let e = self.evaluate(s);
        // ∫ C_H δ^{3/2} dδ = (2/5) N δ; flange spring ½ k (Δy ∓ c)².
        let hertz = if e.penetration > 0.0 {
            0.4 * self.law.hertz().normal_force(e.penetration) * e.penetration
        } else {
            0.0
        };
        hertz + 0.5 * e.flange * e.flange / self.k_flange.max(f64::MIN_POSITIVE)
    }
    fn outputs(&self) -> Vec<String> {
        crate::force::output_names(
            "normal longitudinal lateral spin_moment creep_x creep_y creep_spin saturation penetration lateral_offset rolling_radius flange rail_z rail_y kappa_x kappa_y",
        )
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        let e = self.evaluate(s);
        let c = &e.contact;
        out.extend([
            c.normal_n,
            c.longitudinal_n,
            c.lateral_n,
            c.spin_moment_nm,
            c.creepages.longitudinal,
            c.creepages.lateral,
            c.creepages.spin_per_m,
            c.saturation_factor,
            e.penetration,
            e.lateral_offset,
            e.rolling_radius,
            e.flange,
            e.rail_z,
            e.rail_y,
            e.kappa_x,
            e.kappa_y,
        ]);
    }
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
}

impl ElementKind for WheelRail {
    const TYPE: &'static str = "wheel_rail";
    type Desc = WheelRailDesc;
    fn build(d: &WheelRailDesc, cx: &mut BuildCx) -> crate::error::Result<Box<dyn ForceElement>> {
        let (model, name, what) = (cx.model, cx.name().to_string(), cx.what().to_string());
        let group = cx.group();
        let ctx = cx.shared::<RailBuild>();
        Ok(Box::new(build_wheel_rail(
            model,
            (&name, group),
            d,
            ctx,
            &what,
        )?))
    }
}

/// State shared while the wheel–rail elements of one model are built.
#[derive(Default)]
struct RailBuild {
    table: Option<Arc<TrackTable>>,
    track_start: Option<f64>,
}

/// Track distance of the foremost wheel at the URDF pose [m].
fn track_start(model: &Model, ctx: &mut RailBuild) -> EResult<f64> {
    if let Some(s) = ctx.track_start {
        return Ok(s);
    }
    let mut s0 = f64::NEG_INFINITY;
    for (name, e) in &model.desc.elements {
        if let Some(d) = e.get::<WheelRail>() {
            let lf = model.resolve_link(&d.wheel, &format!("elements.{name}"))?;
            let c = world_point(model, lf.body, model.point_in_body(lf, d.centre));
            s0 = s0.max(c.x);
        }
    }
    ctx.track_start = Some(s0);
    Ok(s0)
}

fn track_table(model: &Model, r: &RailwayDesc, ctx: &mut RailBuild) -> EResult<Arc<TrackTable>> {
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
    (name, group): (&str, Option<String>),
    d: &WheelRailDesc,
    ctx: &mut RailBuild,
    what: &str,
) -> EResult<WheelRail> {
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
    WheelRail::new(WheelRailSetup {
        name: name.to_string(),
        group,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rail::{HertzContact, HertzSpec};

    fn wheel(left: bool) -> WheelRail {
        let mut contact = ContactSpec::metro_default();
        contact.hertz.contact_angle_rad = 0.15f64.atan();
        let profile = WheelRailProfileSpec::metro_default();
        WheelRail::new(WheelRailSetup {
            name: "w".into(),
            group: None,
            body: 1,
            centre_b: DVec3::ZERO,
            axle_b: DVec3::Y,
            left,
            contact: &contact,
            profile: &profile,
            track: None,
            track_start: 0.0,
            track_fade: 10.0,
            rig_speed: 0.0,
            mass: 700.0,
            inertia_b: DMat3::from_diagonal(DVec3::new(40.0, 50.0, 40.0)),
            dt: 1e-4,
        })
        .unwrap()
    }

    fn view(b: &[BodyState]) -> StateView<'_> {
        StateView::new(0.0, b, &[], &[], &[])
    }

    /// Left wheel (centre of mass on its rolling circle, y = b) at height
    /// r₀ − δ_v, moving at `v` and spinning at `omega`.
    fn state(dz: f64, v: f64, omega: f64) -> [BodyState; 2] {
        [
            BodyState::GROUND,
            BodyState {
                pose: Pose::from_translation(DVec3::new(0.0, 0.7465, 0.423 - dz)),
                linvel: DVec3::new(v, 0.0, 0.0),
                angvel: DVec3::new(0.0, omega, 0.0),
            },
        ]
    }

    #[test]
    fn hertz_normal_force_along_the_tilted_cone_normal() {
        let d0 = 0.15f64.atan();
        let h = HertzContact::new(&HertzSpec {
            contact_angle_rad: d0,
            ..HertzSpec::metro_default()
        })
        .unwrap();
        for left in [true, false] {
            let w = wheel(left);
            let dv = 1e-4;
            let mut b = state(dv, 0.0, 0.0);
            if !left {
                b[1].pose.translation.y = -0.7465;
            }
            let e = w.evaluate(&view(&b));
            // δ = δ_v cos δ₀ and N = C_H δ^{3/2} along n, tilted towards the track centre.
            assert!((e.penetration - dv * d0.cos()).abs() < 1e-15);
            let n = h.normal_force(dv * d0.cos());
            assert!((e.contact.normal_n / n - 1.0).abs() < 1e-12);
            assert!((e.force.z - n * d0.cos()).abs() < 1e-6 * n);
            let inward = if left { -1.0 } else { 1.0 };
            assert!((e.force.y - inward * n * d0.sin()).abs() < 1e-6 * n);
            // The contact point is r₀ below the centre, under the rail.
            assert!((e.point.z - (0.423 - dv - 0.423)).abs() < 1e-12);
        }
    }

    #[test]
    fn pure_rolling_has_no_creep_and_braking_slip_pulls_back() {
        let w = wheel(true);
        let v = 16.5;
        let b = state(1e-4, v, v / 0.423);
        let e = w.evaluate(&view(&b));
        assert!(e.contact.creepages.longitudinal.abs() < 1e-12);
        assert!(e.contact.creepages.lateral.abs() < 1e-12);
        assert!(e.contact.longitudinal_n.abs() < 1e-6);
        // The cone's spin creepage −sin δ₀ / r₀ (left wheel) remains, and with
        // it the spin-coupled lateral force towards the cone apex (outwards).
        let phi = e.contact.creepages.spin_per_m;
        let vd = (v * v + 0.25f64).sqrt();
        assert!((phi + v / vd * 0.15f64.atan().sin() / 0.423).abs() < 1e-9);
        assert!(e.contact.lateral_n > 0.0);
        assert_eq!((e.kappa_x, e.kappa_y), (1.0, 1.0));
        // Wheel turning slower than rolling (braking): the rail pushes it backwards.
        let b = state(1e-4, v, 0.99 * v / 0.423);
        let e = w.evaluate(&view(&b));
        assert!(e.contact.creepages.longitudinal > 0.0 && e.force.x < 0.0);
        // Lateral offset to the left: larger rolling radius on the left wheel.
        let mut b = state(1e-4, v, v / 0.423);
        b[1].pose.translation.y += 2e-3;
        let e = w.evaluate(&view(&b));
        assert!((e.rolling_radius - (0.423 + 0.15 * 2e-3)).abs() < 1e-12);
    }

    #[test]
    fn creep_damping_is_limited_at_standstill_only() {
        let w = wheel(true);
        // At rest the creep damping would exceed the explicit-step limit.
        let e = w.evaluate(&view(&state(6e-5, 0.0, 0.0)));
        assert!(e.kappa_x < 1.0 && e.kappa_y < 1.0);
        // Flange contact beyond the 9 mm clearance pushes the left wheel back.
        let mut b = state(6e-5, 0.0, 0.0);
        b[1].pose.translation.y += 0.010;
        let e = w.evaluate(&view(&b));
        assert!((e.flange + 3.0e7 * 0.001).abs() < 1e-6);
    }
}

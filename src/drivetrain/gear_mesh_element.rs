//! Traction gear mesh between a pinion and a gear carried in one gearbox
//! housing: the lumped mesh law of [`crate::drivetrain::gear_mesh`] (time-varying
//! mesh stiffness at the mesh frequency z_p θ̇_p/2π, static transmission
//! error, damping, efficiency) applied to the multibody bodies.
//!
//! ## Coordinates
//! Both angles are taken relative to the housing, from the joint
//! coordinates (unwrapped, so the mesh phase follows the pinion for any
//! number of turns): θ_p = q_p (pinion joint, positive about its axis a_p),
//! θ_g = rotation of the gear relative to the housing about −a_p (the driven
//! sense of an external pair), from the gear joint coordinate with the sign
//! its axis and direction (housing on the axle, or gear in the housing)
//! require. The mesh deflection δ = r_bp θ_p − r_bg θ_g − e(θ_p) is zero at
//! the URDF pose apart from the transmission error. The mesh phase origin
//! is put in the middle of the double-pair zone (θ_p is offset by
//! φ₀ = ½ (ε_α − 1) · 2π/z_p and θ_g by φ₀ r_bp/r_bg, which leaves δ
//! unchanged), so that the URDF pose and the static equilibrium near it do
//! not sit on a step of the rectangular stiffness wave.
//!
//! ## Forces
//! [`crate::drivetrain::GearMesh::wrench_3d`] in the housing frame (layout: unit
//! vector from the pinion centre to the gear centre, pinion axis), rotated
//! to the world: the tooth force (line of action plus helical axial part) on
//! the pinion at its centre with its moment, the opposite force on the gear
//! at its centre with its moment, and the efficiency-loss reaction torque on
//! the housing. The pinion and gear bearing reactions are the joints'
//! constraint forces, so the mesh excitation reaches the housing, the axle
//! and the axle boxes through the multibody.
//!
//! ## Transmitted load
//! With a loaded transmission error (a positive
//! `transmission_error_reference_force_n`) the error is scaled by the quasi-static tooth force F̄ the mesh
//! transmits: the element low-passes k̄ (r_bp θ_p − r_bg θ_g) at every step
//! (first order, τ_L = 20 ms: 12 mesh periods at 629 Hz, so F̄ follows the
//! traction load and the speed loop but not the mesh or drive-harmonic
//! vibration), starting from the value at the run's reference state (after
//! the static equilibrium, [`crate::force::ForceElement::set_reference`]).
//! Linearization about that state (step check, `emvib modal`, `emvib frf`)
//! sees F̄ frozen there, as the filter holds it over the mesh vibration; an
//! instantaneous F̄ would add a spurious stiffness k̄ e s_L'(F̄) of up to
//! k̄ e/F_ref ≈ 19 % of the mesh stiffness. Only the static equilibrium
//! itself, before a reference exists, uses the instantaneous value. F̄ is
//! saved and restored with the world's snapshots. Output `load` is F̄ [N].
//!
//! Left out: what [`crate::drivetrain::gear_mesh`] leaves out (tooth friction,
//! load-dependent contact ratio, profile and lead modifications); bearing compliance (the
//! joints are rigid).

use crate::drivetrain::{GearMesh, MeshForce, MeshLayout, MeshState};
use crate::error::{Error, Result};
use crate::force::build::{BuildCx, ElementKind, revolute};
use crate::force::*;
use crate::math::*;
use crate::model::Model;
use crate::rail::vehicle::{rail_err, railway, world_point};
use serde::Deserialize;

pub struct GearMeshElement {
    pub name: String,
    pub group: Option<String>,
    pub law: GearMesh,
    pub pinion_joint: usize,
    pub gear_joint: usize,
    pub housing: usize,
    pub pinion: usize,
    pub gear: usize,
    /// θ_g = gear_sign · q_gear_joint.
    pub gear_sign: f64,
    /// Layout in the housing body frame.
    pub layout: MeshLayout,
    /// Low-passed quasi-static tooth force F̄ [N] (None before the first step).
    pub load: Option<f64>,
}

/// Time constant τ_L of the transmitted-load filter [s].
pub const MESH_LOAD_FILTER_TAU_S: f64 = 0.02;

impl GearMeshElement {
    /// Pinion and gear phase offsets (φ₀, φ₀ r_bp/r_bg) [rad].
    fn phase_offsets(&self) -> (f64, f64) {
        let g = self.law.geometry();
        let zp = self.law.spec().pinion_teeth as f64;
        let phi0 = 0.5 * (g.contact_ratio - 1.0) * std::f64::consts::TAU / zp;
        (phi0, phi0 * g.base_radius_pinion / g.base_radius_gear)
    }
}

impl GearMeshElement {
    /// Mesh state from the joint coordinates.
    pub fn mesh_state(&self, s: &StateView) -> MeshState {
        let jp = &s.joints[self.pinion_joint];
        let jg = &s.joints[self.gear_joint];
        let (op, og) = self.phase_offsets();
        MeshState {
            pinion_angle_rad: jp.q[0] + op,
            gear_angle_rad: self.gear_sign * jg.q[0] + og,
            pinion_speed_rad_s: jp.qd[0],
            gear_speed_rad_s: self.gear_sign * jg.qd[0],
        }
    }

    /// Transmitted quasi-static tooth force F̄ [N] (see the file doc).
    pub fn transmitted_load(&self, s: &StateView) -> f64 {
        self.load
            .unwrap_or_else(|| self.law.quasi_static_force(&self.mesh_state(s)))
    }

    /// Mesh force at the current state.
    pub fn mesh_force(&self, s: &StateView) -> MeshForce {
        self.law
            .mesh_force_at_load(&self.mesh_state(s), self.transmitted_load(s))
    }
}

fn v3(a: [f64; 3]) -> DVec3 {
    DVec3::from_array(a)
}

impl ForceElement for GearMeshElement {
    crate::force::element_identity!(bodies: [pinion, gear, housing]);
    fn advance(&mut self, s: &StateView, dt: f64) {
        let f = self.law.quasi_static_force(&self.mesh_state(s));
        if !f.is_finite() {
            return;
        }
        self.load = Some(match self.load {
            None => f,
            Some(l) => l + (dt / MESH_LOAD_FILTER_TAU_S).min(1.0) * (f - l),
        });
    }
    fn set_reference(&mut self, s: &StateView) {
        // The operating point's load: linearization (step check, modal, FRF)
        // probes the mesh with this F̄ frozen, as the 20 ms filter holds it
        // over the mesh vibration, and the run's filter starts from it.
        let f = self.law.quasi_static_force(&self.mesh_state(s));
        self.load = f.is_finite().then_some(f);
    }
    fn save_internal(&self) -> Option<Snapshot> {
        Some(snapshot(&self.load))
    }
    fn restore_internal(&mut self, s: &Snapshot) {
        restore(&mut self.load, s)
    }
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        let f = self.mesh_force(s);
        if f.force_n == 0.0 && f.housing_torque_nm == 0.0 {
            return;
        }
        let w = self.law.wrench_3d(&f, &self.layout);
        let rot = s.bodies[self.housing].pose.rotation;
        let pc = s.joints[self.pinion_joint].frame_w.translation;
        let gc = s.joints[self.gear_joint].frame_w.translation;
        out.add_at_point(s, self.pinion, pc, rot * v3(w.force_on_pinion));
        out.add_torque(self.pinion, rot * v3(w.torque_on_pinion));
        out.add_at_point(s, self.gear, gc, rot * v3(w.force_on_gear));
        out.add_torque(self.gear, rot * v3(w.torque_on_gear));
        out.add_torque(self.housing, rot * v3(w.torque_on_housing));
    }
    fn potential_energy(&self, s: &StateView) -> f64 {
        let f = self.mesh_force(s);
        if !f.in_contact {
            return 0.0;
        }
        // ½ k δ_b² with the current stiffness (it varies with the pinion
        // angle, so this is not a strict potential).
        let h = 0.5e-6 * self.law.spec().backlash_um;
        let db = f.deflection_m - h * f.deflection_m.signum();
        0.5 * f.stiffness_n_per_m * db * db
    }
    fn outputs(&self) -> Vec<String> {
        crate::force::output_names(
            "force deflection transmission_error stiffness mesh_phase pinion_torque gear_torque efficiency mesh_frequency load",
        )
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        let f = self.mesh_force(s);
        let zp = self.law.spec().pinion_teeth as f64;
        let fm = zp * s.joints[self.pinion_joint].qd[0] / std::f64::consts::TAU;
        out.extend([
            f.force_n,
            f.deflection_m,
            f.transmission_error_m,
            f.stiffness_n_per_m,
            f.mesh_phase,
            f.pinion_torque_nm,
            f.gear_torque_nm,
            f.efficiency_factor,
            fm,
            self.transmitted_load(s),
        ]);
    }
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
}

impl ElementKind for GearMeshElement {
    const TYPE: &'static str = "gear_mesh";
    type Desc = GearMeshDesc;
    fn build(d: &GearMeshDesc, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>> {
        Ok(Box::new(build_gear_mesh(
            cx.model,
            (cx.name(), cx.group()),
            d,
            cx.what(),
        )?))
    }
}

fn build_gear_mesh(
    model: &Model,
    (name, group): (&str, Option<String>),
    d: &GearMeshDesc,
    what: &str,
) -> Result<GearMeshElement> {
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
    Ok(GearMeshElement {
        name: name.to_string(),
        group,
        law,
        pinion_joint: pj,
        gear_joint: gj,
        housing,
        pinion,
        gear,
        gear_sign: gear_sign.signum(),
        load: None,
        layout: crate::drivetrain::MeshLayout {
            centre_direction: (r_h * (ec / dist)).to_array(),
            axis: (r_h * a_p).to_array(),
            pinion_sense: 1.0,
            helix_sign: d.helix_sign,
        },
    })
}

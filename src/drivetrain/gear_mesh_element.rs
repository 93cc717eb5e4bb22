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
//! vibration), starting from the value at the first step; before the first
//! step (static equilibrium, linearization) the instantaneous value is used.
//! Output `load` is F̄ [N].
//!
//! Left out: what [`crate::drivetrain::gear_mesh`] leaves out (tooth friction,
//! load-dependent contact ratio, helical phasing); bearing compliance (the
//! joints are rigid).

use crate::drivetrain::{GearMesh, MeshForce, MeshLayout, MeshState};
use crate::force::*;
use crate::math::*;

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
    fn name(&self) -> &str {
        &self.name
    }
    fn type_name(&self) -> &'static str {
        "gear_mesh"
    }
    fn group(&self) -> Option<&str> {
        self.group.as_deref()
    }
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
        [
            "force",
            "deflection",
            "transmission_error",
            "stiffness",
            "mesh_phase",
            "pinion_torque",
            "gear_torque",
            "efficiency",
            "mesh_frequency",
            "load",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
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
    fn bodies(&self) -> Vec<usize> {
        vec![self.pinion, self.gear, self.housing]
    }
}

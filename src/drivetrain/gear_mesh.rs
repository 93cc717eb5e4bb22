//! Traction gear mesh between the motor pinion and the axle gear: lumped
//! mesh spring along the line of action with time-varying stiffness, mesh
//! damping, static transmission error, optional backlash, and a torque-loss
//! efficiency model.
//!
//! ## Geometry (involute helical gears, standard basic rack, no profile
//! shift; ISO 21771 / e.g. Niemann & Winter, *Maschinenelemente* II)
//!   m_t = m_n / cos β,  tan α_t = tan α_n / cos β,
//!   r = z m_t / 2,  r_b = r cos α_t,  r_a = r + m_n,  a = r_p + r_g,
//!   ε_α = [√(r_ap² − r_bp²) + √(r_ag² − r_bg²) − a sin α_t] / (π m_t cos α_t)
//!   tan β_b = tan β cos α_t.
//! The ratio is r_bg/r_bp = z_g/z_p (101/16 = 6.3125; the reference metro
//! paper states 6.31).
//!
//! ## Mesh law (torsional lumped model along the transverse line of action,
//! e.g. Kahraman & Singh 1990, J. Sound Vib. 142(1); the reference paper's
//! eq. 7 is its rigid-tooth, constant-stiffness special case)
//!   δ = r_bp θ_p − r_bg θ_g − e(θ_p)
//!   F = k_m(θ_p) δ_b + c (r_bp ω_p − r_bg ω_g − e'(θ_p) ω_p)   (in contact)
//! θ_g is measured in the driven sense (an external pair turns the gear
//! opposite to the pinion). With backlash 2h the deflection is
//! δ_b = δ − h (δ > h), δ + h (δ < −h), and the teeth are apart with F = 0
//! for |δ| ≤ h. The mesh phase is driven by the pinion angle, not by time:
//! p = frac(z_p θ_p / 2π), so the mesh frequency is f_m = z_p ω_p / 2π.
//!
//! **Stiffness**: a contact-ratio rectangular wave, k_m = k_d (double pair)
//! for p < ε_α − 1, k_s (single pair) otherwise, with mean
//! k̄ = k_s [1 + (ε_α − 1)(k_d/k_s − 1)]; or its Fourier series truncated at
//! H harmonics (smooth excitation; harmonic h has amplitude
//! 2(k_d − k_s)|sin(π h (ε_α − 1))| / (π h)).
//! **Helical face averaging** (`helical_face_averaging`): in a helical pair
//! the contact lines are inclined across the face, so the transverse slices
//! of the face width b mesh with a phase that advances by the overlap ratio
//! ε_β = b sin|β| / (π m_n) mesh periods from one face to the other (slice
//! model; the time-varying contact length of Maatar & Velex, J. Mech. Des.
//! 118(4), 1996, whose Fourier coefficients carry the same
//! sin(π h ε_β)/(π h ε_β) factor). The mesh stiffness is the face average of
//! the slices' rectangular waves,
//!   k_m(p) = [K(p + ε_β/2) − K(p − ε_β/2)] / ε_β,  K(x) = ∫₀^x k_rect,
//! (continuous, piecewise linear in p), and harmonic h of the truncated
//! series is multiplied by sinc(h ε_β). For the metro gear ε_β = 0.961: the
//! first two harmonics fall to 4 % of the spur-type wave's, as expected of a
//! helical pair with an overlap ratio near 1. Off, every slice is in phase
//! (the spur-type wave of the transverse section, for any β).
//! **Damping**: c = 2 ζ √(k̄ m_e), m_e = 1/(r_bp²/J_p + r_bg²/J_g).
//! **Transmission error**: e(θ_p) = s_L Σ_h e_h cos(h z_p θ_p + φ_h), with
//! the load factor s_L = 1 (`transmission_error_reference_force_n = 0`: a
//! load-independent geometric error, the same excitation with or without
//! torque) or s_L = |F̄|/F_ref (F_ref > 0: e_h is the *loaded* static
//! transmission error measured at the tooth force F_ref, and F̄ the
//! quasi-static force the mesh transmits). The loaded form follows the
//! usual reading of the static transmission error under load (Welbourn
//! 1979; Özgüven & Houser, J. Sound Vib. 121(3), 1988; Smith, *Gear Noise
//! and Vibration*, 2003, ch. 2–3): for ground gears with profile and lead
//! modification the mesh-frequency error is the deflection pattern of the
//! teeth under load, which grows in proportion to the load, while the
//! manufacturing (no-load) error of grade 5–6 gears is a fraction of it; a
//! mesh that transmits no torque then excites nothing but its own
//! stiffness fluctuation times a vanishing deflection. Together with the
//! stiffness wave (whose force fluctuation (k_m − k̄) δ is itself ∝ load)
//! the whole mesh excitation is proportional to the transmitted load.
//! **Efficiency** (torque loss on the gear side): the gear receives
//! T_g = η_eff r_bg F, the pinion −r_bp F, with η_eff = η^{tanh(P/P₀)},
//! P = F r_bp ω_p the mesh power: η when the pinion drives (traction), 1/η
//! when the gear drives (electric braking, the pinion then receives η times
//! the lossless torque), smooth through P = 0 on the scale P₀. The lost
//! torque (1 − η_eff) r_bg F acts on the gearbox housing about the gear axis
//! in the driven sense, so the angular momentum of pinion + gear + housing
//! is balanced.
//!
//! ## Forces on the bodies ([`GearMesh::wrench_3d`])
//! With e_c the unit vector from the pinion centre to the gear centre, a the
//! common axis direction and s_p = ±1 the pinion's positive sense about a,
//! the transverse tooth force on the gear is F n with
//! n = cos α_t (s_p a × e_c) + sin α_t e_c, plus the helical axial component
//! ±F tan β_b a; it acts at the pitch point (on the line of action, so the
//! moment about each axis is exactly ±r_b F). The pinion receives the
//! opposite force. These forces load the pinion and gear bearings and carry
//! the mesh excitation into the gearbox housing, the motor and the axle box;
//! the multibody assembler applies them to the pinion and gear (axle) bodies
//! and the housing torque to the gearbox.
//!
//! ## Parameter values ([`GearMeshSpec::metro_default`]; chosen where the
//! reference paper is silent)
//! - z_p = 16, z_g = 101 (given); m_n = 6 mm, α_n = 20°, β = 15°, face width
//!   70 mm: a plausible metro traction gear (centre distance 363 mm, pinion
//!   pitch diameter 99 mm, 290 N/mm tooth load at the 1 kN m rated motor
//!   torque); gives ε_α = 1.596.
//! - k̄ and k_d/k_s from ISO 6336-1 (2006) §9: single-pair stiffness
//!   c' ≈ 14 N/(mm µm), mesh stiffness c_γα = c'(0.75 ε_α + 0.25), per mm of
//!   face width; so k_s = 14·70 N/µm = 9.8e8 N/m, k̄ = 1.42e9 N/m and
//!   k_d/k_s = 1 + 0.75 = 1.75 for each transverse slice, with the face
//!   average on (ε_β = 0.961): the helical pair's stiffness then fluctuates
//!   by 4 % of the spur-type k_d − k_s. The spur-type wave of every slice in
//!   phase (averaging off) over-states the fluctuation of this pair about
//!   25-fold; at part load (the bogie rig at 300 N m) its second harmonic,
//!   near the pinion's mesh resonance, then outweighs the scaled-down loaded
//!   error's fundamental at the axle boxes.
//! - ζ = 0.05, inside the 0.03–0.17 range usually quoted for mesh damping.
//! - J_p = 0.012 kg m² (solid steel pinion Ø99 × 70 mm plus its shaft),
//!   J_g = 5 kg m² (webbed steel gear Ø630 × 70 mm): only the bodies that
//!   carry the mesh spring enter m_e.
//! - e: one harmonic of 3 µm (ground gears of ISO 1328 grade 5–6 have a few
//!   µm of transmission error), read as the loaded static transmission error
//!   at the rated tooth force F_ref = 1029 N m / 46.502 mm = 22 128 N (the
//!   metro motor's rated torque over the pinion base radius), as in the
//!   shipped metro models; no backlash. The load-independent reading
//!   (F_ref = 0) is an ablation: in the metro car at cruise it gives a
//!   mesh-frequency force amplitude (626 N) above the mean tooth force
//!   (542 N), so the no-backlash mesh would pull on its teeth; see
//!   `models/metro_car.md`, "Mesh excitation and load".
//! - η = 0.98 (Appendix I of the reference paper), P₀ = 100 W.
//!
//! ## Left out
//! Tooth friction forces along the tooth surface, load-dependent contact
//! ratio and stiffness, profile/lead modifications (other than through the
//! loaded error), a no-load (manufacturing) error beside the loaded one,
//! bearing and shaft compliance
//! (these belong to the multibody model), lubricant squeeze, temperature.

use crate::rail::contact::cross;
use crate::rail::{
    RailError, require_finite, require_non_negative, require_positive, require_range,
};
use num_complex::Complex64;
use serde::Deserialize;
use std::f64::consts::PI;

/// Gear-pair and mesh-law parameters.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearMeshSpec {
    /// Pinion teeth z_p.
    pub pinion_teeth: u32,
    /// Gear teeth z_g.
    pub gear_teeth: u32,
    /// Normal module m_n [mm].
    pub normal_module_mm: f64,
    /// Normal pressure angle α_n [deg].
    pub normal_pressure_angle_deg: f64,
    /// Helix angle β [deg] (0 for spur gears).
    pub helix_angle_deg: f64,
    /// Face width [mm] (documentation of the stiffness choice).
    pub face_width_mm: f64,
    /// Mean mesh stiffness k̄ [N/m] along the transverse line of action.
    pub mean_mesh_stiffness_n_per_m: f64,
    /// Double-pair to single-pair stiffness ratio k_d/k_s [-] (1: constant
    /// stiffness).
    pub double_to_single_stiffness_ratio: f64,
    /// 0: exact rectangular wave; H > 0: Fourier series truncated at H.
    pub stiffness_harmonics: usize,
    /// Average the transverse stiffness wave over the face width along the
    /// inclined contact lines of a helical pair (overlap ratio
    /// ε_β = b sin|β| / (π m_n)); false: the spur-type wave of every
    /// transverse slice in phase (no effect for β = 0).
    pub helical_face_averaging: bool,
    /// Mesh damping ratio ζ [-].
    pub mesh_damping_ratio: f64,
    /// Pinion (with its shaft) polar inertia [kg m²], for the damping.
    pub pinion_inertia_kg_m2: f64,
    /// Gear polar inertia [kg m²], for the damping.
    pub gear_inertia_kg_m2: f64,
    /// Static transmission error amplitude of harmonic h = 1, 2, … [µm].
    pub transmission_error_um: Vec<f64>,
    /// Phase of each transmission-error harmonic [deg].
    pub transmission_error_phase_deg: Vec<f64>,
    /// Tooth force F_ref [N] at which `transmission_error_um` is the loaded
    /// static transmission error (the error then scales with |F̄|/F_ref);
    /// 0: the error is load-independent.
    pub transmission_error_reference_force_n: f64,
    /// Total backlash 2h along the line of action [µm] (0: none).
    pub backlash_um: f64,
    /// Mesh efficiency η ∈ (0, 1].
    pub efficiency: f64,
    /// Power scale P₀ of the smooth traction/braking switch of the loss [W].
    pub efficiency_power_scale_w: f64,
}

/// ISO 6336-1 mesh stiffness estimate: returns (single-pair stiffness k_s,
/// mean mesh stiffness k̄) [N/m] for face width [mm] and transverse contact
/// ratio ε_α, from c' = 14 N/(mm µm) and c_γα = c'(0.75 ε_α + 0.25).
pub fn iso6336_mesh_stiffness(face_width_mm: f64, contact_ratio: f64) -> (f64, f64) {
    // c' = 14 N/(mm·µm) = 14e6 N/m per mm of face width.
    let ks = 14.0e6 * face_width_mm;
    (ks, ks * (0.75 * contact_ratio + 0.25))
}

/// Overlap ratio ε_β = b sin|β| / (π m_n) of a helical pair (face width b,
/// normal module m_n [m], helix angle β [rad]): the advance, in transverse
/// base pitches, of the contact pattern from one face to the other.
pub fn overlap_ratio(face_width_m: f64, normal_module_m: f64, helix_angle_rad: f64) -> f64 {
    face_width_m * helix_angle_rad.sin().abs() / (PI * normal_module_m)
}

/// Factor sinc(h ε_β) = sin(π h ε_β)/(π h ε_β) by which averaging over a
/// window of ε_β mesh periods scales harmonic h of a periodic wave (1 for
/// ε_β = 0).
pub fn face_average_factor(h: f64, averaging_width: f64) -> f64 {
    let x = PI * h * averaging_width;
    if x.abs() < 1e-12 { 1.0 } else { x.sin() / x }
}

/// Derived gear geometry [m, rad].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GearGeometry {
    /// Reference (pitch) radii.
    pub pitch_radius_pinion: f64,
    pub pitch_radius_gear: f64,
    /// Base radii.
    pub base_radius_pinion: f64,
    pub base_radius_gear: f64,
    /// Tip radii.
    pub tip_radius_pinion: f64,
    pub tip_radius_gear: f64,
    /// Centre distance.
    pub centre_distance: f64,
    /// Transverse pressure angle.
    pub transverse_pressure_angle: f64,
    /// Base helix angle.
    pub base_helix_angle: f64,
    /// Transverse contact ratio ε_α.
    pub contact_ratio: f64,
    /// Gear ratio z_g / z_p.
    pub ratio: f64,
}

impl GearGeometry {
    /// Geometry of a standard (unshifted, h_a = m_n) helical pair.
    pub fn new(
        pinion_teeth: u32,
        gear_teeth: u32,
        normal_module_m: f64,
        normal_pressure_angle_rad: f64,
        helix_angle_rad: f64,
    ) -> Self {
        let beta = helix_angle_rad;
        let mt = normal_module_m / beta.cos();
        let at = (normal_pressure_angle_rad.tan() / beta.cos()).atan();
        let rp = pinion_teeth as f64 * mt / 2.0;
        let rg = gear_teeth as f64 * mt / 2.0;
        let (rbp, rbg) = (rp * at.cos(), rg * at.cos());
        let (rap, rag) = (rp + normal_module_m, rg + normal_module_m);
        let a = rp + rg;
        let path = (rap * rap - rbp * rbp).sqrt() + (rag * rag - rbg * rbg).sqrt() - a * at.sin();
        let contact_ratio = path / (PI * mt * at.cos());
        Self {
            pitch_radius_pinion: rp,
            pitch_radius_gear: rg,
            base_radius_pinion: rbp,
            base_radius_gear: rbg,
            tip_radius_pinion: rap,
            tip_radius_gear: rag,
            centre_distance: a,
            transverse_pressure_angle: at,
            base_helix_angle: (beta.tan() * at.cos()).atan(),
            contact_ratio,
            ratio: gear_teeth as f64 / pinion_teeth as f64,
        }
    }
}

impl GearMeshSpec {
    /// Metro traction gear default; every value is justified in the file doc.
    pub fn metro_default() -> Self {
        let g = GearGeometry::new(16, 101, 6e-3, 20f64.to_radians(), 15f64.to_radians());
        let (_ks, kmean) = iso6336_mesh_stiffness(70.0, g.contact_ratio);
        Self {
            pinion_teeth: 16,
            gear_teeth: 101,
            normal_module_mm: 6.0,
            normal_pressure_angle_deg: 20.0,
            helix_angle_deg: 15.0,
            face_width_mm: 70.0,
            mean_mesh_stiffness_n_per_m: kmean,
            double_to_single_stiffness_ratio: 1.75,
            stiffness_harmonics: 0,
            helical_face_averaging: true,
            mesh_damping_ratio: 0.05,
            pinion_inertia_kg_m2: 0.012,
            gear_inertia_kg_m2: 5.0,
            transmission_error_um: vec![3.0],
            transmission_error_phase_deg: vec![0.0],
            // Rated tooth force: 1029 N m rated motor torque / r_bp 46.502 mm.
            transmission_error_reference_force_n: 22_127.8,
            backlash_um: 0.0,
            efficiency: 0.98,
            efficiency_power_scale_w: 100.0,
        }
    }
}

/// Angles [rad] and speeds [rad/s] of pinion and gear (gear in the driven
/// sense).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeshState {
    pub pinion_angle_rad: f64,
    pub gear_angle_rad: f64,
    pub pinion_speed_rad_s: f64,
    pub gear_speed_rad_s: f64,
}

/// Mesh force result.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeshForce {
    /// Mesh deflection δ = r_bp θ_p − r_bg θ_g − e [m] (before backlash).
    pub deflection_m: f64,
    /// Static transmission error e [m].
    pub transmission_error_m: f64,
    /// Mesh stiffness k_m at this phase [N/m].
    pub stiffness_n_per_m: f64,
    /// Mesh phase p ∈ [0, 1) [mesh cycles].
    pub mesh_phase: f64,
    /// Force along the line of action, positive driving the gear [N].
    pub force_n: f64,
    /// Torque on the pinion about its axis, θ_p sense [N m] (= −r_bp F).
    pub pinion_torque_nm: f64,
    /// Torque on the gear about its axis, θ_g sense [N m] (= η_eff r_bg F).
    pub gear_torque_nm: f64,
    /// Loss reaction on the housing about the gear axis, θ_g sense [N m].
    pub housing_torque_nm: f64,
    /// Efficiency factor η_eff applied.
    pub efficiency_factor: f64,
    /// Teeth in contact (false inside the backlash).
    pub in_contact: bool,
}

/// Spatial layout of the pair in a body-fixed (gearbox) frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshLayout {
    /// Unit vector from the pinion centre to the gear centre (⟂ axis).
    pub centre_direction: [f64; 3],
    /// Unit vector of the (parallel) axes.
    pub axis: [f64; 3],
    /// +1: θ_p positive about +axis; −1: about −axis.
    pub pinion_sense: f64,
    /// Helix hand of the gear: +1 axial force on the gear along +axis when
    /// F > 0, −1 along −axis (0 for spur).
    pub helix_sign: f64,
}

/// Forces and torques of the mesh on the bodies, in the layout frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeshWrench3d {
    /// Force on the pinion [N] (apply at the pinion centre with the torque).
    pub force_on_pinion: [f64; 3],
    /// Torque on the pinion about its centre [N m].
    pub torque_on_pinion: [f64; 3],
    /// Force on the gear [N].
    pub force_on_gear: [f64; 3],
    /// Torque on the gear about its centre [N m].
    pub torque_on_gear: [f64; 3],
    /// Loss reaction torque on the housing [N m].
    pub torque_on_housing: [f64; 3],
    /// Pitch point relative to the pinion centre [m].
    pub pitch_point_from_pinion: [f64; 3],
}

/// Gear mesh law with derived constants.
#[derive(Clone, Debug, PartialEq)]
pub struct GearMesh {
    spec: GearMeshSpec,
    geometry: GearGeometry,
    k_single: f64,
    k_double: f64,
    /// Face-averaging width ε_β [mesh periods] (0: no averaging).
    averaging_width: f64,
    damping: f64,
    te: Vec<(f64, f64)>, // (amplitude [m], phase [rad])
    half_backlash: f64,
}

impl GearMesh {
    /// Validates the spec and derives geometry, stiffness levels, damping.
    pub fn new(spec: &GearMeshSpec) -> Result<Self, RailError> {
        if spec.pinion_teeth < 8 || spec.gear_teeth < 8 {
            return Err(RailError::Inconsistent(format!(
                "gear mesh: pinion_teeth = {} and gear_teeth = {} must both be >= 8",
                spec.pinion_teeth, spec.gear_teeth
            )));
        }
        let mn = require_positive("normal_module_mm", spec.normal_module_mm)? * 1e-3;
        let an = require_range(
            "normal_pressure_angle_deg",
            spec.normal_pressure_angle_deg,
            10.0,
            35.0,
            "pressure angle must lie in [10, 35] deg",
        )?;
        let beta = require_range(
            "helix_angle_deg",
            spec.helix_angle_deg,
            -45.0,
            45.0,
            "helix angle must lie within ±45 deg",
        )?;
        require_positive("face_width_mm", spec.face_width_mm)?;
        let kmean = require_positive(
            "mean_mesh_stiffness_n_per_m",
            spec.mean_mesh_stiffness_n_per_m,
        )?;
        let ratio = require_range(
            "double_to_single_stiffness_ratio",
            spec.double_to_single_stiffness_ratio,
            1.0,
            4.0,
            "double- to single-pair stiffness ratio must lie in [1, 4]",
        )?;
        if spec.stiffness_harmonics > 1000 {
            return Err(RailError::Inconsistent(format!(
                "gear mesh: stiffness_harmonics = {} must be <= 1000",
                spec.stiffness_harmonics
            )));
        }
        let zeta = require_non_negative("mesh_damping_ratio", spec.mesh_damping_ratio)?;
        let jp = require_positive("pinion_inertia_kg_m2", spec.pinion_inertia_kg_m2)?;
        let jg = require_positive("gear_inertia_kg_m2", spec.gear_inertia_kg_m2)?;
        if spec.transmission_error_um.len() != spec.transmission_error_phase_deg.len() {
            return Err(RailError::Inconsistent(format!(
                "gear mesh: transmission_error_um has {} entries but transmission_error_phase_deg \
                 has {}; give one phase per harmonic",
                spec.transmission_error_um.len(),
                spec.transmission_error_phase_deg.len()
            )));
        }
        let mut te = Vec::new();
        for (&a, &p) in spec
            .transmission_error_um
            .iter()
            .zip(&spec.transmission_error_phase_deg)
        {
            require_non_negative("transmission_error_um", a)?;
            require_finite("transmission_error_phase_deg", p)?;
            te.push((a * 1e-6, p.to_radians()));
        }
        require_non_negative(
            "transmission_error_reference_force_n",
            spec.transmission_error_reference_force_n,
        )?;
        let backlash = require_non_negative("backlash_um", spec.backlash_um)? * 1e-6;
        require_range(
            "efficiency",
            spec.efficiency,
            0.5,
            1.0,
            "mesh efficiency must lie in [0.5, 1]",
        )?;
        require_positive("efficiency_power_scale_w", spec.efficiency_power_scale_w)?;
        let geometry = GearGeometry::new(
            spec.pinion_teeth,
            spec.gear_teeth,
            mn,
            an.to_radians(),
            beta.to_radians(),
        );
        if !(geometry.contact_ratio > 1.0 && geometry.contact_ratio < 2.0) {
            return Err(RailError::Inconsistent(format!(
                "gear mesh: transverse contact ratio {:.3} outside (1, 2); the rectangular \
                 stiffness wave needs 1 < ε_α < 2 (check teeth, module, pressure angle)",
                geometry.contact_ratio
            )));
        }
        let w = geometry.contact_ratio - 1.0;
        let k_single = kmean / (1.0 + w * (ratio - 1.0));
        let k_double = ratio * k_single;
        let rbp = geometry.base_radius_pinion;
        let rbg = geometry.base_radius_gear;
        let me = 1.0 / (rbp * rbp / jp + rbg * rbg / jg);
        let damping = 2.0 * zeta * (kmean * me).sqrt();
        let averaging_width = if spec.helical_face_averaging {
            overlap_ratio(spec.face_width_mm * 1e-3, mn, beta.to_radians())
        } else {
            0.0
        };
        Ok(Self {
            spec: spec.clone(),
            geometry,
            k_single,
            k_double,
            averaging_width,
            damping,
            te,
            half_backlash: 0.5 * backlash,
        })
    }

    /// Derived geometry.
    pub fn geometry(&self) -> GearGeometry {
        self.geometry
    }

    /// Single- and double-pair stiffness (k_s, k_d) [N/m].
    pub fn stiffness_levels(&self) -> (f64, f64) {
        (self.k_single, self.k_double)
    }

    /// Mesh damping coefficient c [N s/m].
    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// The spec.
    pub fn spec(&self) -> &GearMeshSpec {
        &self.spec
    }

    /// Mesh phase p ∈ [0, 1) for pinion angle θ_p.
    pub fn mesh_phase(&self, pinion_angle_rad: f64) -> f64 {
        let p = self.spec.pinion_teeth as f64 * pinion_angle_rad / (2.0 * PI);
        p - p.floor()
    }

    /// Face-averaging width ε_β [mesh periods]: the overlap ratio when
    /// `helical_face_averaging` is on, else 0.
    pub fn averaging_width(&self) -> f64 {
        self.averaging_width
    }

    /// ∫₀^x k_rect(q) dq of the transverse rectangular wave [N/m · mesh
    /// periods], for any real x (the wave's antiderivative).
    fn rectangular_integral(&self, x: f64) -> f64 {
        let w = self.geometry.contact_ratio - 1.0;
        let n = x.floor();
        let q = x - n;
        n * self.spec.mean_mesh_stiffness_n_per_m
            + self.k_double * q.min(w)
            + self.k_single * (q - w).max(0.0)
    }

    /// Mesh stiffness at pinion angle θ_p [N/m].
    pub fn stiffness(&self, pinion_angle_rad: f64) -> f64 {
        let p = self.mesh_phase(pinion_angle_rad);
        let w = self.geometry.contact_ratio - 1.0;
        let eb = self.averaging_width;
        let h_max = self.spec.stiffness_harmonics;
        if h_max == 0 {
            if eb > 0.0 {
                // Face average over the window p ± ε_β/2.
                return (self.rectangular_integral(p + 0.5 * eb)
                    - self.rectangular_integral(p - 0.5 * eb))
                    / eb;
            }
            return if p < w { self.k_double } else { self.k_single };
        }
        let dk = self.k_double - self.k_single;
        let mut k = self.spec.mean_mesh_stiffness_n_per_m;
        for h in 1..=h_max {
            let hf = h as f64;
            // c_h = Δk (1 − e^{−i2πhw}) / (i 2π h); term 2 Re(c_h e^{i2πhp}),
            // times sinc(h ε_β) for the face average.
            let ch = Complex64::new(dk * face_average_factor(hf, eb), 0.0)
                * (Complex64::new(1.0, 0.0) - Complex64::from_polar(1.0, -2.0 * PI * hf * w))
                / Complex64::new(0.0, 2.0 * PI * hf);
            k += 2.0 * (ch * Complex64::from_polar(1.0, 2.0 * PI * hf * p)).re;
        }
        k
    }

    /// Static transmission error e and de/dθ_p at pinion angle θ_p.
    pub fn transmission_error(&self, pinion_angle_rad: f64) -> (f64, f64) {
        let zp = self.spec.pinion_teeth as f64;
        let (mut e, mut de) = (0.0, 0.0);
        for (i, &(a, ph)) in self.te.iter().enumerate() {
            let h = (i + 1) as f64;
            let (s, c) = (h * zp * pinion_angle_rad + ph).sin_cos();
            e += a * c;
            de -= a * h * zp * s;
        }
        (e, de)
    }

    /// Load factor s_L of the transmission error for the transmitted
    /// quasi-static tooth force F̄ [N] (1 for a load-independent error).
    pub fn transmission_error_load_factor(&self, transmitted_force_n: f64) -> f64 {
        let f_ref = self.spec.transmission_error_reference_force_n;
        if f_ref > 0.0 {
            transmitted_force_n.abs() / f_ref
        } else {
            1.0
        }
    }

    /// Quasi-static tooth force k̄ (r_bp θ_p − r_bg θ_g) [N]: the force the
    /// mesh transmits without the transmission error and stiffness wave.
    pub fn quasi_static_force(&self, s: &MeshState) -> f64 {
        let g = &self.geometry;
        self.spec.mean_mesh_stiffness_n_per_m
            * (g.base_radius_pinion * s.pinion_angle_rad - g.base_radius_gear * s.gear_angle_rad)
    }

    /// Mesh force and torques for the given state (pure function), with a
    /// load-dependent transmission error evaluated at the state's own
    /// quasi-static force ([`Self::quasi_static_force`]).
    pub fn mesh_force(&self, s: &MeshState) -> MeshForce {
        self.mesh_force_at_load(s, self.quasi_static_force(s))
    }

    /// Mesh force and torques with the transmission error scaled for the
    /// transmitted quasi-static tooth force F̄ [N] (see the file doc).
    pub fn mesh_force_at_load(&self, s: &MeshState, transmitted_force_n: f64) -> MeshForce {
        let g = &self.geometry;
        let (e0, de0) = self.transmission_error(s.pinion_angle_rad);
        let sl = self.transmission_error_load_factor(transmitted_force_n);
        let (e, de) = (sl * e0, sl * de0);
        let delta =
            g.base_radius_pinion * s.pinion_angle_rad - g.base_radius_gear * s.gear_angle_rad - e;
        let delta_rate = g.base_radius_pinion * s.pinion_speed_rad_s
            - g.base_radius_gear * s.gear_speed_rad_s
            - de * s.pinion_speed_rad_s;
        let k = self.stiffness(s.pinion_angle_rad);
        let h = self.half_backlash;
        let (db, contact) = if delta > h {
            (delta - h, true)
        } else if delta < -h {
            (delta + h, true)
        } else {
            (0.0, h == 0.0)
        };
        let force = if contact {
            k * db + self.damping * delta_rate
        } else {
            0.0
        };
        let power = force * g.base_radius_pinion * s.pinion_speed_rad_s;
        let eta_eff = self
            .spec
            .efficiency
            .powf((power / self.spec.efficiency_power_scale_w).tanh());
        let lossless_gear = g.base_radius_gear * force;
        MeshForce {
            deflection_m: delta,
            transmission_error_m: e,
            stiffness_n_per_m: k,
            mesh_phase: self.mesh_phase(s.pinion_angle_rad),
            force_n: force,
            pinion_torque_nm: -g.base_radius_pinion * force,
            gear_torque_nm: eta_eff * lossless_gear,
            housing_torque_nm: (1.0 - eta_eff) * lossless_gear,
            efficiency_factor: eta_eff,
            in_contact: contact,
        }
    }

    /// Spatial forces and torques of a mesh result on pinion, gear and
    /// housing (see the file doc).
    pub fn wrench_3d(&self, f: &MeshForce, layout: &MeshLayout) -> MeshWrench3d {
        let g = &self.geometry;
        let ec = layout.centre_direction;
        let ax = layout.axis;
        let sp = layout.pinion_sense;
        let at = g.transverse_pressure_angle;
        let t = cross(ax, ec).map(|v| sp * v);
        let n: [f64; 3] = std::array::from_fn(|i| at.cos() * t[i] + at.sin() * ec[i]);
        let axial = f.force_n * g.base_helix_angle.tan() * layout.helix_sign;
        let fg: [f64; 3] = std::array::from_fn(|i| f.force_n * n[i] + axial * ax[i]);
        let fp = fg.map(|v| -v);
        let rp: [f64; 3] = ec.map(|v| g.pitch_radius_pinion * v);
        let rg: [f64; 3] = ec.map(|v| -g.pitch_radius_gear * v);
        let tp = cross(rp, fp);
        let mut tg = cross(rg, fg);
        // Driven sense of the gear is −s_p a; apply the torque loss about it.
        let loss = f.housing_torque_nm;
        for i in 0..3 {
            tg[i] -= loss * (-sp * ax[i]);
        }
        MeshWrench3d {
            force_on_pinion: fp,
            torque_on_pinion: tp,
            force_on_gear: fg,
            torque_on_gear: tg,
            torque_on_housing: ax.map(|v| loss * (-sp * v)),
            pitch_point_from_pinion: rp,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use realfft::RealFftPlanner;

    /// The mesh state of `x = [θ_p, θ_g, ω_p, ω_g]`.
    fn mesh_state(x: [f64; 4]) -> MeshState {
        MeshState {
            pinion_angle_rad: x[0],
            gear_angle_rad: x[1],
            pinion_speed_rad_s: x[2],
            gear_speed_rad_s: x[3],
        }
    }

    /// One classical Runge–Kutta step of `ẋ = rhs(x)`.
    fn rk4(x: &mut [f64; 4], dt: f64, rhs: impl Fn([f64; 4]) -> [f64; 4]) {
        let k1 = rhs(*x);
        let k2 = rhs(std::array::from_fn(|j| x[j] + 0.5 * dt * k1[j]));
        let k3 = rhs(std::array::from_fn(|j| x[j] + 0.5 * dt * k2[j]));
        let k4 = rhs(std::array::from_fn(|j| x[j] + dt * k3[j]));
        for j in 0..4 {
            x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }

    fn ideal_spec() -> GearMeshSpec {
        GearMeshSpec {
            double_to_single_stiffness_ratio: 1.0,
            helical_face_averaging: false,
            mesh_damping_ratio: 0.0,
            transmission_error_um: vec![],
            transmission_error_phase_deg: vec![],
            efficiency: 1.0,
            ..GearMeshSpec::metro_default()
        }
    }

    #[test]
    fn geometry_by_hand() {
        let m = GearMesh::new(&GearMeshSpec::metro_default()).unwrap();
        let g = m.geometry();
        // Hand evaluation (m_n = 6 mm, α_n = 20°, β = 15°): m_t = 6.2117 mm,
        // α_t = 20.647°, r_p = 49.693 mm, r_bp = 46.502 mm, r_g = 313.689 mm,
        // r_bg = 293.541 mm, a = 363.382 mm; path of contact
        // √(55.693² − 46.502²) + √(319.689² − 293.541²) − 363.382 sin α_t
        // = 30.649 + 126.629 − 128.069 = 29.209 mm over the transverse base
        // pitch π m_t cos α_t = 18.261 mm: ε_α = 1.596.
        assert!((g.pitch_radius_pinion * 1e3 - 49.693).abs() < 1e-3);
        assert!((g.base_radius_pinion * 1e3 - 46.502).abs() < 1e-3);
        assert!((g.base_radius_gear * 1e3 - 293.541).abs() < 1e-3);
        assert!((g.centre_distance * 1e3 - 363.382).abs() < 1e-3);
        assert!((g.transverse_pressure_angle.to_degrees() - 20.647).abs() < 1e-3);
        assert!(
            (g.contact_ratio - 1.596).abs() < 1e-3,
            "ε_α = {}",
            g.contact_ratio
        );
        // Base-radius ratio equals the tooth ratio exactly.
        assert!((g.base_radius_gear / g.base_radius_pinion - 101.0 / 16.0).abs() < 1e-12);
        assert!((g.ratio - 6.3125).abs() < 1e-15);
        // a cos α_t = r_bp + r_bg.
        assert!(
            (g.centre_distance * g.transverse_pressure_angle.cos()
                - g.base_radius_pinion
                - g.base_radius_gear)
                .abs()
                < 1e-12
        );
        // ISO stiffness: 14 N/(mm µm) × 70 mm = 9.8e8 N/m single pair.
        let (ks, km) = iso6336_mesh_stiffness(70.0, g.contact_ratio);
        assert!((ks - 9.8e8).abs() < 1.0);
        assert!((km - 9.8e8 * (0.75 * g.contact_ratio + 0.25)).abs() < 1.0);
        eprintln!(
            "ε_α = {:.4}, k̄ = {:.4e} N/m, k_s = {:.4e}, k_d = {:.4e}, c = {:.4e} N s/m",
            g.contact_ratio,
            m.spec().mean_mesh_stiffness_n_per_m,
            m.stiffness_levels().0,
            m.stiffness_levels().1,
            m.damping()
        );
    }

    #[test]
    fn stiffness_wave_mean_and_harmonics() {
        let m = GearMesh::new(&GearMeshSpec::metro_default()).unwrap();
        let (ks, kd) = m.stiffness_levels();
        assert!((kd / ks - 1.75).abs() < 1e-12);
        let w = m.geometry().contact_ratio - 1.0;
        // Mean over one mesh period (one pinion tooth: 2π/16) equals k̄.
        let n = 200_000;
        let pitch = 2.0 * PI / 16.0;
        let mean: f64 = (0..n)
            .map(|i| m.stiffness((i as f64 + 0.5) / n as f64 * pitch))
            .sum::<f64>()
            / n as f64;
        let kmean = m.spec().mean_mesh_stiffness_n_per_m;
        assert!((mean / kmean - 1.0).abs() < 1e-4, "mean {mean} vs {kmean}");
        // First harmonic of the wave: 2(k_d − k_s) sin(π w)/π.
        let (mut c1, mut s1) = (0.0, 0.0);
        for i in 0..n {
            let p = (i as f64 + 0.5) / n as f64;
            let k = m.stiffness(p * pitch);
            c1 += 2.0 * k * (2.0 * PI * p).cos() / n as f64;
            s1 += 2.0 * k * (2.0 * PI * p).sin() / n as f64;
        }
        let amp = c1.hypot(s1);
        // Face average over ε_β = b sin β/(π m_n) = 70 sin 15°/(6π) = 0.96115
        // mesh periods scales it by sinc(ε_β) = sin(π ε_β)/(π ε_β) = 0.0404.
        let eb = m.averaging_width();
        assert!((eb - 0.961154).abs() < 1e-6, "ε_β = {eb}");
        let sinc = (PI * eb).sin() / (PI * eb);
        let expect = 2.0 * (kd - ks) * (PI * w).sin() / PI * sinc;
        assert!(
            (amp / expect - 1.0).abs() < 1e-3,
            "first harmonic {amp} vs {expect}"
        );
        // Truncated Fourier series: same mean, same first harmonic.
        let mh = GearMesh::new(&GearMeshSpec {
            stiffness_harmonics: 1,
            ..GearMeshSpec::metro_default()
        })
        .unwrap();
        let mut maxdev: f64 = 0.0;
        for i in 0..1000 {
            let p = i as f64 / 1000.0;
            let lin = kmean + c1 * (2.0 * PI * p).cos() + s1 * (2.0 * PI * p).sin();
            maxdev = maxdev.max((mh.stiffness(p * pitch) - lin).abs());
        }
        assert!(
            maxdev < 1e-3 * kmean,
            "truncated series deviates by {maxdev}"
        );
    }

    #[test]
    fn face_average_matches_a_slice_sum_and_its_fourier_series() {
        let spur_type = GearMesh::new(&GearMeshSpec {
            helical_face_averaging: false,
            ..GearMeshSpec::metro_default()
        })
        .unwrap();
        let averaged = GearMesh::new(&GearMeshSpec::metro_default()).unwrap();
        let eb = averaged.averaging_width();
        let pitch = 2.0 * PI / 16.0;
        let kmean = averaged.spec().mean_mesh_stiffness_n_per_m;
        // Reference: the face cut into n slices, each a spur-type wave
        // shifted by its share of ε_β (the slice model of a helical pair).
        let n = 4000;
        let mut worst: f64 = 0.0;
        for i in 0..500 {
            let p = i as f64 / 500.0;
            let slices: f64 = (0..n)
                .map(|j| {
                    let s = ((j as f64 + 0.5) / n as f64 - 0.5) * eb;
                    spur_type.stiffness((p + s) * pitch)
                })
                .sum::<f64>()
                / n as f64;
            worst = worst.max((averaged.stiffness(p * pitch) - slices).abs());
        }
        assert!(worst < 1e-3 * kmean, "slice sum deviates by {worst}");
        // The averaged wave is continuous: its Fourier series with the
        // sinc(h ε_β) factors converges to it uniformly.
        let series = GearMesh::new(&GearMeshSpec {
            stiffness_harmonics: 400,
            ..GearMeshSpec::metro_default()
        })
        .unwrap();
        let mut worst_series: f64 = 0.0;
        let (mut kmin, mut kmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..500 {
            let th = (i as f64 + 0.25) / 500.0 * pitch;
            let k = averaged.stiffness(th);
            worst_series = worst_series.max((series.stiffness(th) - k).abs());
            kmin = kmin.min(k);
            kmax = kmax.max(k);
        }
        assert!(
            worst_series < 1e-3 * kmean,
            "series deviates by {worst_series}"
        );
        // Peak-to-peak: 4 % of the spur-type k_d − k_s (ε_β near 1).
        let (ks, kd) = averaged.stiffness_levels();
        eprintln!(
            "ε_β = {eb:.5}: averaged stiffness {kmin:.4e}..{kmax:.4e} N/m (spur-type {ks:.4e}..{kd:.4e})"
        );
        assert!(kmax - kmin < 0.1 * (kd - ks));
        // A spur pair (β = 0) has nothing to average.
        let spur = GearMesh::new(&GearMeshSpec {
            helix_angle_deg: 0.0,
            ..GearMeshSpec::metro_default()
        })
        .unwrap();
        assert_eq!(spur.averaging_width(), 0.0);
        let (ks0, kd0) = spur.stiffness_levels();
        assert_eq!(spur.stiffness(0.0), kd0);
        assert_eq!(spur.stiffness(0.9 * pitch), ks0);
    }

    /// Two rigid inertias through the mesh: pinion J_p driven by torque T_p,
    /// gear J_g with load T_L = c_L ω_g. Returns (t, F, gear mesh torque,
    /// pinion speed) samples.
    fn simulate(
        mesh: &GearMesh,
        tp: f64,
        wp0: f64,
        cl: f64,
        dt: f64,
        steps: usize,
    ) -> Vec<(f64, f64, f64, f64)> {
        let g = mesh.geometry();
        let (jp, jg) = (
            mesh.spec().pinion_inertia_kg_m2,
            mesh.spec().gear_inertia_kg_m2,
        );
        let f0 = tp / g.base_radius_pinion;
        let delta0 = f0 / mesh.spec().mean_mesh_stiffness_n_per_m;
        let mut x = [0.0, -delta0 / g.base_radius_gear, wp0, wp0 / g.ratio];
        let rhs = |x: [f64; 4]| {
            let f = mesh.mesh_force(&mesh_state(x));
            [
                x[2],
                x[3],
                (tp + f.pinion_torque_nm) / jp,
                (f.gear_torque_nm - cl * x[3]) / jg,
            ]
        };
        let mut out = Vec::with_capacity(steps);
        for i in 0..steps {
            rk4(&mut x, dt, rhs);
            let f = mesh.mesh_force(&mesh_state(x));
            out.push(((i + 1) as f64 * dt, f.force_n, f.gear_torque_nm, x[2]));
        }
        out
    }

    fn peak_frequency(x: &[f64], dt: f64) -> f64 {
        let n = x.len();
        let mean = x.iter().sum::<f64>() / n as f64;
        let mut planner = RealFftPlanner::<f64>::new();
        let fft = planner.plan_fft_forward(n);
        let mut buf: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(i, v)| (v - mean) * (0.5 - 0.5 * (2.0 * PI * i as f64 / n as f64).cos()))
            .collect();
        let mut spec = fft.make_output_vec();
        fft.process(&mut buf, &mut spec).unwrap();
        let (jmax, _) = spec
            .iter()
            .enumerate()
            .skip(1)
            .max_by(|a, b| a.1.norm_sqr().total_cmp(&b.1.norm_sqr()))
            .unwrap();
        jmax as f64 / (n as f64 * dt)
    }

    #[test]
    fn mesh_force_spectrum_peaks_at_mesh_frequency_and_follows_speed() {
        let mesh = GearMesh::new(&GearMeshSpec::metro_default()).unwrap();
        let g = mesh.geometry();
        let tp = 1000.0;
        let delta0 = tp / g.base_radius_pinion / mesh.spec().mean_mesh_stiffness_n_per_m;
        let mut peaks = Vec::new();
        for wp in [250.0, 150.0] {
            // Imposed constant speed (rigid drive and load): the mesh force is
            // the excitation itself.
            let dt = 2e-5;
            let f: Vec<f64> = (0..25_000)
                .map(|i| {
                    let t = i as f64 * dt;
                    mesh.mesh_force(&mesh_state([
                        wp * t,
                        wp * t / g.ratio - delta0 / g.base_radius_gear,
                        wp,
                        wp / g.ratio,
                    ]))
                    .force_n
                })
                .collect();
            let fm = 16.0 * wp / (2.0 * PI);
            let fpk = peak_frequency(&f, dt);
            let bin = 1.0 / (f.len() as f64 * dt);
            eprintln!("imposed ω_p = {wp} rad/s: mesh {fm:.2} Hz, force peak {fpk:.2} Hz");
            assert!((fpk - fm).abs() <= bin, "peak {fpk} Hz vs mesh {fm} Hz");
            peaks.push(fpk);
        }
        assert!((peaks[0] / peaks[1] - 250.0 / 150.0).abs() < 0.01);

        // Free inertias (pinion driven by a constant torque, gear loaded by a
        // viscous brake): every spectral line is a mesh harmonic; the
        // dominant one is the harmonic nearest the pinion mesh resonance
        // √(k̄/m_e)/2π, because at low frequency the light pinion transmits
        // the load nearly unchanged and only near resonance is the force
        // fluctuation amplified.
        let dt = 2e-6;
        for wp in [200.0, 150.0] {
            let cl = 0.98 * g.ratio * tp / (wp / g.ratio);
            let run = simulate(&mesh, tp, wp, cl, dt, 150_000);
            let tail = &run[50_000..]; // 0.2 s
            let f: Vec<f64> = tail.iter().map(|r| r.1).collect();
            let wmean = tail.iter().map(|r| r.3).sum::<f64>() / tail.len() as f64;
            let fm = 16.0 * wmean / (2.0 * PI);
            let fpk = peak_frequency(&f, dt);
            let bin = 1.0 / (tail.len() as f64 * dt);
            let h = (fpk / fm).round();
            eprintln!(
                "free ω_p = {wmean:.2} rad/s: mesh {fm:.1} Hz, force peak {fpk:.1} Hz = {h} × f_m"
            );
            assert!(h >= 1.0 && (fpk - h * fm).abs() <= bin + 1e-9);
        }
    }

    #[test]
    fn mean_torque_is_ratio_times_efficiency_times_pinion_torque() {
        let mesh = GearMesh::new(&GearMeshSpec::metro_default()).unwrap();
        let g = mesh.geometry();
        let (tp, wp) = (1000.0, 250.0);
        let cl = 0.98 * g.ratio * tp / (wp / g.ratio);
        let run = simulate(&mesh, tp, wp, cl, 2e-6, 150_000);
        let tail = &run[50_000..];
        let tg = tail.iter().map(|r| r.2).sum::<f64>() / tail.len() as f64;
        let expect = 0.98 * 6.3125 * tp;
        eprintln!("mean gear torque {tg:.3} N m, η·i·T_p = {expect:.3} N m");
        assert!((tg / expect - 1.0).abs() < 1e-3);
        // Braking: the gear drives, the pinion receives η times the lossless.
        let f = mesh.mesh_force(&MeshState {
            pinion_angle_rad: 0.0,
            gear_angle_rad: 1e-5, // gear ahead → F < 0
            pinion_speed_rad_s: 200.0,
            gear_speed_rad_s: 200.0 / g.ratio,
        });
        assert!(f.force_n < 0.0);
        let ratio_out = f.pinion_torque_nm / f.gear_torque_nm;
        assert!((ratio_out * 6.3125 + 0.98).abs() < 1e-9, "{ratio_out}");
    }

    #[test]
    fn undamped_constant_stiffness_conserves_energy() {
        let mesh = GearMesh::new(&ideal_spec()).unwrap();
        let g = mesh.geometry();
        let (jp, jg) = (0.012, 5.0);
        let k = mesh.spec().mean_mesh_stiffness_n_per_m;
        let mut x = [1e-3, 0.0, 100.0, 0.0]; // deflected, pinion spinning, gear at rest
        let energy = |x: [f64; 4]| {
            let d = g.base_radius_pinion * x[0] - g.base_radius_gear * x[1];
            0.5 * jp * x[2] * x[2] + 0.5 * jg * x[3] * x[3] + 0.5 * k * d * d
        };
        let rhs = |x: [f64; 4]| {
            let f = mesh.mesh_force(&mesh_state(x));
            [x[2], x[3], f.pinion_torque_nm / jp, f.gear_torque_nm / jg]
        };
        let e0 = energy(x);
        let dt = 1e-6;
        let mut worst: f64 = 0.0;
        for _ in 0..20_000 {
            rk4(&mut x, dt, rhs);
            worst = worst.max((energy(x) / e0 - 1.0).abs());
        }
        eprintln!("relative energy drift over 20 ms: {worst:.2e}");
        assert!(worst < 1e-8);
        // With a stiffness fluctuation the same test must not be trivially
        // conservative: parametric excitation changes the energy.
        let mesh2 = GearMesh::new(&GearMeshSpec {
            double_to_single_stiffness_ratio: 1.75,
            ..ideal_spec()
        })
        .unwrap();
        let f1 = mesh2.stiffness(0.0);
        let f2 = mesh2.stiffness(0.9 * 2.0 * PI / 16.0);
        assert!(f1 > f2);
    }

    #[test]
    fn backlash_dead_zone_and_wrench_balance() {
        let mesh = GearMesh::new(&GearMeshSpec {
            backlash_um: 100.0,
            transmission_error_um: vec![],
            transmission_error_phase_deg: vec![],
            ..GearMeshSpec::metro_default()
        })
        .unwrap();
        let g = mesh.geometry();
        let st = |d: f64| MeshState {
            pinion_angle_rad: 0.0,
            gear_angle_rad: -d / g.base_radius_gear,
            pinion_speed_rad_s: 0.0,
            gear_speed_rad_s: 0.0,
        };
        assert_eq!(mesh.mesh_force(&st(40e-6)).force_n, 0.0);
        assert!(!mesh.mesh_force(&st(-40e-6)).in_contact);
        let f = mesh.mesh_force(&st(60e-6));
        assert!((f.force_n - mesh.stiffness(0.0) * 10e-6).abs() < 1e-6 * f.force_n);
        assert!(mesh.mesh_force(&st(-60e-6)).force_n < 0.0);

        // 3D balance for a lossless mesh: forces sum to zero, total moment
        // about the pinion centre (pinion torque + gear torque + gear force
        // moment arm a e_c) vanishes, axis torques are ∓ r_b F.
        let lossless = GearMesh::new(&GearMeshSpec {
            efficiency: 1.0,
            ..GearMeshSpec::metro_default()
        })
        .unwrap();
        let f = lossless.mesh_force(&mesh_state([
            0.3,
            0.3 / g.ratio - 2e-5,
            100.0,
            100.0 / g.ratio,
        ]));
        let layout = MeshLayout {
            centre_direction: [0.6, 0.0, -0.8],
            axis: [0.0, 1.0, 0.0],
            pinion_sense: -1.0,
            helix_sign: 1.0,
        };
        let w = lossless.wrench_3d(&f, &layout);
        let a = g.centre_distance;
        let arm = cross(layout.centre_direction.map(|v| a * v), w.force_on_gear);
        for (i, arm_i) in arm.iter().enumerate() {
            assert!((w.force_on_pinion[i] + w.force_on_gear[i]).abs() < 1e-9);
            let m = w.torque_on_pinion[i] + w.torque_on_gear[i] + arm_i;
            assert!(m.abs() < 1e-9 * f.force_n.abs(), "moment {i}: {m}");
        }
        let tp_axis: f64 = (0..3).map(|i| w.torque_on_pinion[i] * layout.axis[i]).sum();
        let tg_axis: f64 = (0..3).map(|i| w.torque_on_gear[i] * layout.axis[i]).sum();
        // θ_p sense is s_p·axis, θ_g sense −s_p·axis.
        assert!((-tp_axis - f.pinion_torque_nm).abs() < 1e-9 * f.force_n.abs());
        assert!((tg_axis - f.gear_torque_nm).abs() < 1e-9 * f.force_n.abs());
        // With losses the housing torque closes the balance.
        let fl = mesh.mesh_force(&mesh_state([
            0.3,
            0.3 / g.ratio - 2e-4,
            100.0,
            100.0 / g.ratio,
        ]));
        let wl = mesh.wrench_3d(&fl, &layout);
        let arm = cross(layout.centre_direction.map(|v| a * v), wl.force_on_gear);
        for (i, arm_i) in arm.iter().enumerate() {
            let m = wl.torque_on_pinion[i] + wl.torque_on_gear[i] + wl.torque_on_housing[i] + arm_i;
            assert!(m.abs() < 1e-9 * fl.force_n.abs(), "lossy moment {i}: {m}");
        }
        assert!(fl.housing_torque_nm > 0.0);
    }

    #[test]
    fn bad_spec_is_rejected() {
        let mut s = GearMeshSpec::metro_default();
        s.transmission_error_phase_deg = vec![];
        assert!(GearMesh::new(&s).is_err());
        let mut s = GearMeshSpec::metro_default();
        s.mean_mesh_stiffness_n_per_m = -1.0;
        crate::error::assert_err_contains(GearMesh::new(&s), "mean_mesh_stiffness_n_per_m");
    }
}

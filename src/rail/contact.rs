//! Wheel–rail contact force law: Hertzian normal force, Kalker linear creep
//! forces, Shen–Hedrick–Elkins saturation.
//!
//! ## Frames and signs
//! The contact frame ([`ContactFrame`]) has `t_x` along the rolling direction
//! (≈ track x), `t_y` lateral in the tangent plane (≈ track y, to the left)
//! and `n = t_x × t_y` the contact normal pointing from the rail into the
//! wheel (≈ up, tilted by the contact angle). All forces returned are those
//! acting **on the wheel** at the contact point; the rail receives the
//! opposite.
//!
//! ## Creepages (Kalker's definition, wheel relative to rail)
//!   ξ_x = s_x / V,  ξ_y = s_y / V,  φ = ω_n / V  [-, -, 1/m]
//! where s = (v_wheel material point at contact) − (v_rail material point) is
//! the rigid slip velocity, ω_n = (ω_wheel − ω_rail)·n the relative spin and
//! V the rolling speed, V = ½(|v_c,rail·t_x| + |v_c,wheel·t_x|) with
//! v_c,· the speeds of the contact point relative to each body's material
//! (Kalker 1990).
//!
//! **Low-speed regularisation**: the division uses
//! V_ε = √(V² + v_ε²) instead of V, with v_ε
//! [`ContactSpec::creep_regularisation_speed_m_s`]. At standstill the creep
//! force becomes a viscous law F = −f₁₁ s / v_ε (no division by zero, no
//! static friction); for V ≫ v_ε the relative error is v_ε²/(2V²) (0.05 % at
//! 16 m/s for v_ε = 0.5 m/s). The implied creep time constant of a body of
//! mass m is τ ≈ m V_ε / f₁₁ (≈ 1.5e3 kg · 0.5 m/s / 7.8e6 N ≈ 0.1 ms at rest),
//! which an explicit integrator must resolve.
//!
//! ## Normal force
//! N = C_H δ^{3/2} (1 + χ δ̇), N ≥ 0 ([`crate::rail::hertz`]; the optional
//! Hunt & Crossley (1975, J. Appl. Mech. 42) factor χ gives contact damping
//! without the force jump of a linear dashpot at first contact; χ = 0 is pure
//! Hertz). δ ≤ 0 or N ≤ 0 means lift-off: every force is zero. The ellipse
//! semi-axes follow from the elastic part C_H δ^{3/2}.
//!
//! ## Kalker's linear theory (Kalker 1967/1990, see [`crate::rail::kalker`])
//!   F_x = −f₁₁ ξ_x,  F_y = −f₂₂ ξ_y − f₂₃ φ,  M_z = f₂₃ ξ_y − f₃₃ φ
//!   f₁₁ = G a b C₁₁,  f₂₂ = G a b C₂₂,  f₂₃ = G (ab)^{3/2} C₂₃,
//!   f₃₃ = G (ab)² C₃₃,  G = E / (2(1+ν))
//! with a (along t_x) and b (along t_y) the current Hertz semi-axes.
//!
//! ## Saturation (Shen, Hedrick & Elkins 1983, "A comparison of alternative
//! creep force models for rail vehicle dynamic analysis", Proc. 8th IAVSD
//! Symposium, Cambridge MA)
//!   F_R = √(F_x² + F_y²),  β = F_R / (μN)
//!   F_R' = μN (β − β²/3 + β³/27)  for β < 3,   F_R' = μN  for β ≥ 3
//!   ε = F_R'/F_R = 1 − β/3 + β²/27 (β < 3), 1/β (β ≥ 3)
//!   F_x' = ε F_x,  F_y' = ε F_y,  M_z' = ε M_z
//! (the cubic is Johnson & Vermeulen's; scaling the spin moment by the same ε
//! is the common practice in multibody codes and is an assumption here —
//! the original paper treats the forces only).
//!
//! ## Left out
//! Falling friction at large slip, temperature and contamination effects
//! (Polach's model would add them), non-Hertzian and multiple contact patches,
//! flange-contact geometry (the linearised flange spring is in
//! [`crate::rail::profile`]), rail flexibility.

use crate::rail::hertz::{HertzContact, HertzSpec};
use crate::rail::kalker::KalkerCoefficients;
use crate::rail::{RailError, require_non_negative, require_positive, require_range};
use serde::Deserialize;

/// Creep-force saturation law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Saturation {
    /// Kalker's linear law without limit (for linearisation and tests).
    Linear,
    /// Shen–Hedrick–Elkins cubic saturation to μN.
    ShenHedrickElkins,
}

/// Parameters of the wheel–rail contact law.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Contact geometry and steel constants.
    pub hertz: HertzSpec,
    /// Coulomb friction (adhesion limit) coefficient μ [-].
    pub friction_coefficient: f64,
    /// Creep-force saturation law.
    pub saturation: Saturation,
    /// Low-speed regularisation speed v_ε of the creepage definition [m/s]
    /// (see the file doc).
    pub creep_regularisation_speed_m_s: f64,
    /// Hunt–Crossley damping factor χ [s/m]; 0 gives pure Hertz.
    pub hunt_crossley_damping_s_per_m: f64,
}

impl ContactSpec {
    /// Metro default: [`HertzSpec::metro_default`]; μ = 0.35, mid-range of
    /// the 0.3–0.4 adhesion of dry clean rail; Shen–Hedrick–Elkins
    /// saturation; v_ε = 0.5 m/s (0.05 % creepage error at 60 km/h); no
    /// Hunt–Crossley damping.
    pub fn metro_default() -> Self {
        Self {
            hertz: HertzSpec::metro_default(),
            friction_coefficient: 0.35,
            saturation: Saturation::ShenHedrickElkins,
            creep_regularisation_speed_m_s: 0.5,
            hunt_crossley_damping_s_per_m: 0.0,
        }
    }
}

/// Orthonormal contact frame, expressed in the track (or any common) frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactFrame {
    /// Rolling direction.
    pub t_x: [f64; 3],
    /// Lateral tangent, `n × t_x`.
    pub t_y: [f64; 3],
    /// Normal from rail into wheel.
    pub n: [f64; 3],
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

impl ContactFrame {
    /// Frame from a normal `n` (rail into wheel) and an approximate rolling
    /// direction; `rolling` is projected onto the tangent plane.
    pub fn new(rolling: [f64; 3], n: [f64; 3]) -> Result<Self, RailError> {
        let nn = dot(n, n).sqrt();
        if !(nn.is_finite() && nn > 1e-12) {
            return Err(RailError::Inconsistent(
                "contact frame: normal vector has zero or non-finite length".into(),
            ));
        }
        let n = scale(n, 1.0 / nn);
        let t = sub(rolling, scale(n, dot(rolling, n)));
        let tn = dot(t, t).sqrt();
        if !(tn.is_finite() && tn > 1e-9) {
            return Err(RailError::Inconsistent(
                "contact frame: rolling direction is parallel to the normal".into(),
            ));
        }
        let t_x = scale(t, 1.0 / tn);
        Ok(Self {
            t_x,
            t_y: cross(n, t_x),
            n,
        })
    }

    /// Frame of a wheelset wheel on tangent track: wheelset yaw ψ [rad]
    /// (about +z), contact angle δ [rad] (positive: normal tilted towards the
    /// track centre, the tread/flange sense), `left` selects the wheel.
    pub fn wheelset_wheel(yaw_rad: f64, contact_angle_rad: f64, left: bool) -> Self {
        let (sy, cy) = yaw_rad.sin_cos();
        let (sd, cd) = contact_angle_rad.sin_cos();
        let side = if left { -1.0 } else { 1.0 };
        // Normal in wheelset axes (0, side·sin δ, cos δ), rotated by the yaw.
        let n = [-sy * side * sd, cy * side * sd, cd];
        let t_x = [cy, sy, 0.0];
        Self {
            t_x,
            t_y: cross(n, t_x),
            n,
        }
    }

    /// Vector with components (x, y, n) in this frame, expressed in the
    /// common frame.
    pub fn to_common(&self, local: [f64; 3]) -> [f64; 3] {
        add(
            add(scale(self.t_x, local[0]), scale(self.t_y, local[1])),
            scale(self.n, local[2]),
        )
    }
}

/// Relative kinematics at one contact point, in contact-frame components.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactKinematics {
    /// Elastic approach δ along n [m] (> 0 overlap).
    pub penetration_m: f64,
    /// dδ/dt [m/s] (> 0 closing).
    pub penetration_rate_m_s: f64,
    /// Rolling speed V ≥ 0 [m/s] (Kalker's mean rolling velocity).
    pub rolling_speed_m_s: f64,
    /// Rigid slip velocity of the wheel relative to the rail along t_x [m/s].
    pub slip_x_m_s: f64,
    /// Rigid slip velocity along t_y [m/s].
    pub slip_y_m_s: f64,
    /// Relative spin (ω_wheel − ω_rail)·n [rad/s].
    pub spin_rad_s: f64,
}

impl ContactKinematics {
    /// Kinematics from rigid-body motion in a common frame.
    ///
    /// `v_centre`, `omega` are the wheel (wheelset) centre velocity and
    /// angular velocity, `r_contact` the contact point relative to the wheel
    /// centre, `v_rail`, `omega_rail` the velocity of the rail material point
    /// at the contact and the rail angular velocity (zero on a rigid track;
    /// the irregularity rate v·dz/ds on a rough one).
    #[allow(clippy::too_many_arguments)]
    pub fn from_rigid_motion(
        frame: &ContactFrame,
        penetration_m: f64,
        penetration_rate_m_s: f64,
        v_centre: [f64; 3],
        omega: [f64; 3],
        r_contact: [f64; 3],
        v_rail: [f64; 3],
        omega_rail: [f64; 3],
    ) -> Self {
        let v_rot = cross(omega, r_contact);
        let slip = sub(add(v_centre, v_rot), v_rail);
        let v_transport = sub(v_centre, v_rail);
        Self {
            penetration_m,
            penetration_rate_m_s,
            rolling_speed_m_s: 0.5
                * (dot(v_transport, frame.t_x).abs() + dot(v_rot, frame.t_x).abs()),
            slip_x_m_s: dot(slip, frame.t_x),
            slip_y_m_s: dot(slip, frame.t_y),
            spin_rad_s: dot(sub(omega, omega_rail), frame.n),
        }
    }
}

/// Creepages (ξ_x, ξ_y, φ).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Creepages {
    /// Longitudinal creepage [-].
    pub longitudinal: f64,
    /// Lateral creepage [-].
    pub lateral: f64,
    /// Spin creepage [1/m].
    pub spin_per_m: f64,
}

/// Contact forces on the wheel, contact-frame components.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForces {
    /// Normal force along n [N] (≥ 0).
    pub normal_n: f64,
    /// Tangential force along t_x [N].
    pub longitudinal_n: f64,
    /// Tangential force along t_y [N].
    pub lateral_n: f64,
    /// Spin moment about n [N m].
    pub spin_moment_nm: f64,
    /// Contact ellipse semi-axis along t_x [m].
    pub semi_axis_x_m: f64,
    /// Contact ellipse semi-axis along t_y [m].
    pub semi_axis_y_m: f64,
    /// Creepages used.
    pub creepages: Creepages,
    /// Saturation factor ε ∈ (0, 1] applied to the linear forces.
    pub saturation_factor: f64,
}

impl ContactForces {
    /// Force and moment on the wheel at the contact point in the common frame.
    pub fn to_common(&self, frame: &ContactFrame) -> ([f64; 3], [f64; 3]) {
        (
            frame.to_common([self.longitudinal_n, self.lateral_n, self.normal_n]),
            scale(frame.n, self.spin_moment_nm),
        )
    }
}

/// Wheel–rail contact law with precomputed Hertz and Kalker constants.
#[derive(Clone, Debug, PartialEq)]
pub struct WheelRailContact {
    spec: ContactSpec,
    hertz: HertzContact,
    kalker: KalkerCoefficients,
    shear_modulus: f64,
}

impl WheelRailContact {
    /// Validates the spec and precomputes the contact constants.
    pub fn new(spec: &ContactSpec) -> Result<Self, RailError> {
        let hertz = HertzContact::new(&spec.hertz)?;
        require_range(
            "friction_coefficient",
            spec.friction_coefficient,
            0.0,
            2.0,
            "friction coefficient must lie in [0, 2]",
        )?;
        require_positive(
            "creep_regularisation_speed_m_s",
            spec.creep_regularisation_speed_m_s,
        )?;
        require_non_negative(
            "hunt_crossley_damping_s_per_m",
            spec.hunt_crossley_damping_s_per_m,
        )?;
        let kalker = KalkerCoefficients::new(hertz.kalker_ratio(), spec.hertz.poisson_ratio)?;
        let shear_modulus = spec.hertz.youngs_modulus_pa / (2.0 * (1.0 + spec.hertz.poisson_ratio));
        Ok(Self {
            spec: spec.clone(),
            hertz,
            kalker,
            shear_modulus,
        })
    }

    /// The Hertz part.
    pub fn hertz(&self) -> &HertzContact {
        &self.hertz
    }

    /// Kalker coefficients at this contact's a/b.
    pub fn kalker(&self) -> KalkerCoefficients {
        self.kalker
    }

    /// The spec this law was built from.
    pub fn spec(&self) -> &ContactSpec {
        &self.spec
    }

    /// Regularised creepages of the kinematics (see the file doc).
    pub fn creepages(&self, k: &ContactKinematics) -> Creepages {
        let v = k.rolling_speed_m_s;
        let ve = self.spec.creep_regularisation_speed_m_s;
        let vd = (v * v + ve * ve).sqrt();
        Creepages {
            longitudinal: k.slip_x_m_s / vd,
            lateral: k.slip_y_m_s / vd,
            spin_per_m: k.spin_rad_s / vd,
        }
    }

    /// Kalker creep coefficients (f₁₁, f₂₂, f₂₃, f₃₃) [N, N, N m, N m²] at
    /// normal force N.
    pub fn creep_coefficients(&self, normal_n: f64) -> (f64, f64, f64, f64) {
        let (a, b) = self.hertz.semi_axes(normal_n);
        let ab = a * b;
        let g = self.shear_modulus;
        (
            g * ab * self.kalker.c11,
            g * ab * self.kalker.c22,
            g * ab.powf(1.5) * self.kalker.c23,
            g * ab * ab * self.kalker.c33,
        )
    }

    /// Contact forces on the wheel for the given relative kinematics.
    pub fn contact_forces(&self, k: &ContactKinematics) -> ContactForces {
        let elastic = self.hertz.normal_force(k.penetration_m);
        if elastic <= 0.0 {
            return ContactForces {
                saturation_factor: 1.0,
                ..ContactForces::default()
            };
        }
        let normal =
            elastic * (1.0 + self.spec.hunt_crossley_damping_s_per_m * k.penetration_rate_m_s);
        if normal <= 0.0 {
            return ContactForces {
                saturation_factor: 1.0,
                ..ContactForces::default()
            };
        }
        let (a, b) = self.hertz.semi_axes(elastic);
        let cr = self.creepages(k);
        let (f11, f22, f23, f33) = self.creep_coefficients(elastic);
        let fx = -f11 * cr.longitudinal;
        let fy = -f22 * cr.lateral - f23 * cr.spin_per_m;
        let mz = f23 * cr.lateral - f33 * cr.spin_per_m;
        let eps = match self.spec.saturation {
            Saturation::Linear => 1.0,
            Saturation::ShenHedrickElkins => {
                let limit = self.spec.friction_coefficient * normal;
                let fr = fx.hypot(fy);
                if limit <= 0.0 {
                    0.0
                } else {
                    let beta = fr / limit;
                    if beta < 3.0 {
                        1.0 - beta / 3.0 + beta * beta / 27.0
                    } else {
                        1.0 / beta
                    }
                }
            }
        };
        ContactForces {
            normal_n: normal,
            longitudinal_n: eps * fx,
            lateral_n: eps * fy,
            spin_moment_nm: eps * mz,
            semi_axis_x_m: a,
            semi_axis_y_m: b,
            creepages: cr,
            saturation_factor: eps,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The law and the Hertz penetration at normal load `n` [N].
    fn loaded(sat: Saturation, n: f64) -> (WheelRailContact, f64) {
        let c = law(sat);
        let delta = c.hertz().penetration(n);
        (c, delta)
    }

    fn law(sat: Saturation) -> WheelRailContact {
        let mut s = ContactSpec::metro_default();
        s.saturation = sat;
        WheelRailContact::new(&s).unwrap()
    }

    fn kin(delta: f64, v: f64, sx: f64, sy: f64, spin: f64) -> ContactKinematics {
        ContactKinematics {
            penetration_m: delta,
            penetration_rate_m_s: 0.0,
            rolling_speed_m_s: v,
            slip_x_m_s: sx,
            slip_y_m_s: sy,
            spin_rad_s: spin,
        }
    }

    #[test]
    fn linear_regime_equals_kalker_by_hand() {
        let n_static = 42.9e3;
        let (c, delta) = loaded(Saturation::ShenHedrickElkins, n_static);
        let v = 16.0;
        let xi = 1e-5; // far below saturation
        let f = c.contact_forces(&kin(delta, v, xi * v, 0.0, 0.0));
        // By hand: G = 210e9/(2·1.3), f11 = G a b C11 with a, b from Hertz.
        let g = 210e9 / 2.6;
        let (a, b) = c.hertz().semi_axes(n_static);
        let f11 = g * a * b * c.kalker().c11;
        let ve: f64 = 0.5;
        let xi_eff = xi * v / (v * v + ve * ve).sqrt();
        eprintln!(
            "N = {:.1} N, a = {:.2} mm, b = {:.2} mm, a/b = {:.3}, C11 = {:.3}, f11 = {:.3e} N, Fx = {:.2} N",
            f.normal_n,
            a * 1e3,
            b * 1e3,
            a / b,
            c.kalker().c11,
            f11,
            f.longitudinal_n
        );
        assert!((f.normal_n / n_static - 1.0).abs() < 1e-12);
        let lin = -f11 * xi_eff;
        // SHE: ε = 1 − β/3 + …, β ~ 1e-5·f11/(μN) ≈ 0.006 → within 0.3 %.
        assert!((f.longitudinal_n / lin - 1.0).abs() < 3e-3);
        let fl = law(Saturation::Linear).contact_forces(&kin(delta, v, xi * v, 0.0, 0.0));
        assert!((fl.longitudinal_n / lin - 1.0).abs() < 1e-12);
        assert!(f.lateral_n.abs() < 1e-12 && f.spin_moment_nm.abs() < 1e-12);
    }

    #[test]
    fn spin_coupling_signs() {
        // Pure spin φ < 0 (left wheel of a conical wheelset, φ = −sin δ / r):
        // lateral force F_y = −f23 φ > 0, i.e. towards the cone apex.
        let (c, delta) = loaded(Saturation::Linear, 40e3);
        let v = 10.0;
        let f = c.contact_forces(&kin(delta, v, 0.0, 0.0, -0.05 * v));
        assert!(f.lateral_n > 0.0);
        assert!(f.spin_moment_nm > 0.0);
        // Lateral creepage couples into the spin moment with f23 > 0.
        let f = c.contact_forces(&kin(delta, v, 0.0, 1e-3 * v, 0.0));
        assert!(f.lateral_n < 0.0 && f.spin_moment_nm > 0.0);
    }

    #[test]
    fn saturation_reaches_mu_n_and_is_monotonic() {
        let n = 50e3;
        let (c, delta) = loaded(Saturation::ShenHedrickElkins, n);
        let v = 10.0;
        let mu_n = 0.35 * n;
        let mut prev = 0.0;
        for i in 1..400 {
            let xi = i as f64 * 5e-5;
            let f = c.contact_forces(&kin(delta, v, -xi * v, 0.5 * xi * v, 0.0));
            let ft = f.longitudinal_n.hypot(f.lateral_n);
            assert!(ft >= prev - 1e-9, "not monotonic at ξ = {xi}");
            assert!(ft <= mu_n * (1.0 + 1e-12), "exceeds μN at ξ = {xi}");
            // Dissipative: force opposes slip.
            assert!(f.longitudinal_n * (-xi) + f.lateral_n * (0.5 * xi) <= 0.0);
            prev = ft;
        }
        let f = c.contact_forces(&kin(delta, v, 0.5 * v, 0.0, 0.0));
        assert!((f.longitudinal_n.abs() / mu_n - 1.0).abs() < 1e-12);
        // β = 3 exactly gives μN (continuity of the cubic).
        let (f11, ..) = c.creep_coefficients(n);
        let ve: f64 = 0.5;
        let vd = (v * v + ve * ve).sqrt();
        let xi3 = 3.0 * mu_n / f11;
        let f = c.contact_forces(&kin(delta, v, xi3 * vd, 0.0, 0.0));
        assert!((f.longitudinal_n.abs() / mu_n - 1.0).abs() < 1e-9);
    }

    #[test]
    fn lift_off_and_standstill() {
        let c = law(Saturation::ShenHedrickElkins);
        let f = c.contact_forces(&kin(-1e-5, 10.0, 1.0, 1.0, 1.0));
        assert_eq!(f.normal_n, 0.0);
        assert_eq!(f.longitudinal_n, 0.0);
        assert_eq!(f.lateral_n, 0.0);
        // Standstill: finite, zero for zero slip, viscous-like for small slip.
        let delta = c.hertz().penetration(40e3);
        let f = c.contact_forces(&kin(delta, 0.0, 0.0, 0.0, 0.0));
        assert!(f.longitudinal_n == 0.0 && f.lateral_n == 0.0 && f.normal_n > 0.0);
        let f = c.contact_forces(&kin(delta, 0.0, 1e-6, 0.0, 0.0));
        assert!(f.longitudinal_n.is_finite() && f.longitudinal_n < 0.0);
        // Hunt–Crossley: fast separation cannot pull.
        let mut s = ContactSpec::metro_default();
        s.hunt_crossley_damping_s_per_m = 0.5;
        let c = WheelRailContact::new(&s).unwrap();
        let mut k = kin(delta, 10.0, 0.0, 0.0, 0.0);
        k.penetration_rate_m_s = -3.0;
        assert_eq!(c.contact_forces(&k).normal_n, 0.0);
        k.penetration_rate_m_s = 0.1;
        assert!((c.contact_forces(&k).normal_n / 40e3 - 1.05).abs() < 1e-9);
    }

    #[test]
    fn rigid_motion_creepages() {
        // Pure rolling: no slip, V equals the forward speed; spin from the
        // contact angle φ = −Ω sin δ / V = −sin δ / r on the left wheel.
        let r = 0.423;
        let v = 15.0;
        let dl = 0.05;
        let rolling = |f: &ContactFrame| {
            ContactKinematics::from_rigid_motion(
                f,
                1e-4,
                0.0,
                [v, 0.0, 0.0],
                [0.0, v / r, 0.0],
                [0.0, 0.0, -r],
                [0.0; 3],
                [0.0; 3],
            )
        };
        let fr = ContactFrame::wheelset_wheel(0.0, dl, true);
        let k = rolling(&fr);
        assert!(k.slip_x_m_s.abs() < 1e-9 && k.slip_y_m_s.abs() < 1e-12);
        assert!((k.rolling_speed_m_s - v).abs() < 1e-9);
        assert!((k.spin_rad_s / v + dl.sin() / r).abs() < 1e-12);
        // Right wheel: opposite sign.
        let frr = ContactFrame::wheelset_wheel(0.0, dl, false);
        let kr = rolling(&frr);
        assert!((kr.spin_rad_s / v - dl.sin() / r).abs() < 1e-12);
        // Yawed wheelset running straight: lateral slip −V sin ψ along t_y.
        let psi = 2e-3;
        let fy = ContactFrame::wheelset_wheel(psi, 0.0, true);
        let k = ContactKinematics::from_rigid_motion(
            &fy,
            1e-4,
            0.0,
            [v, 0.0, 0.0],
            [-(v / r) * psi.sin(), (v / r) * psi.cos(), 0.0], // axle yawed with the wheelset
            [0.0, 0.0, -r],
            [0.0; 3],
            [0.0; 3],
        );
        assert!((k.slip_y_m_s / v + psi.sin()).abs() < 1e-9);
        // Frame is orthonormal and right-handed.
        for f in [fr, frr, fy] {
            let c = cross(f.t_x, f.t_y);
            for (ci, ni) in c.iter().zip(f.n) {
                assert!((ci - ni).abs() < 1e-12);
            }
            assert!((dot(f.t_x, f.n)).abs() < 1e-12);
        }
        assert!(ContactFrame::new([0.0, 0.0, 1.0], [0.0, 0.0, 1.0]).is_err());
        // Common-frame force: a pure normal force on a tilted left contact
        // points up and towards the track centre (−y).
        let c = law(Saturation::ShenHedrickElkins);
        let d = c.hertz().penetration(40e3);
        let f = c.contact_forces(&kin(d, 10.0, 0.0, 0.0, 0.0));
        let (fc, mc) = f.to_common(&fr);
        assert!((fc[2] - 40e3 * dl.cos()).abs() < 1e-6 && (fc[1] + 40e3 * dl.sin()).abs() < 1e-6);
        assert_eq!(mc, [0.0; 3]);
        let g = ContactFrame::new([1.0, 0.2, 0.0], [0.0, -dl.sin(), dl.cos()]).unwrap();
        for i in 0..3 {
            assert!((g.n[i] - fr.n[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_spec_is_rejected() {
        let mut s = ContactSpec::metro_default();
        s.friction_coefficient = -0.1;
        crate::error::assert_err_contains(WheelRailContact::new(&s), "friction_coefficient");
        let mut s = ContactSpec::metro_default();
        s.creep_regularisation_speed_m_s = 0.0;
        assert!(WheelRailContact::new(&s).is_err());
    }
}

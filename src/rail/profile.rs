//! Linearised wheel/rail contact geometry for vehicle dynamics, and the
//! Klingel kinematic-oscillation check.
//!
//! ## Laws (wheelset lateral displacement y relative to the track centreline,
//! y > 0 to the left; Wickens, *Fundamentals of Rail Vehicle Dynamics*, 2003,
//! ch. 2; Garg & Dukkipati, *Dynamics of Railway Vehicle Systems*, 1984, ch. 3)
//! - rolling radii r_L = r₀ + λ y, r_R = r₀ − λ y (λ: equivalent conicity);
//! - contact angles δ_L = δ₀ + ε y / b, δ_R = δ₀ − ε y / b (δ₀: nominal
//!   contact angle, ε: Wickens' contact-angle parameter; both magnitudes,
//!   positive with the normal tilted towards the track centre);
//! - wheelset roll angle φ = λ y / b (left side up for y > 0; the
//!   equivalent-cone, knife-edge-rail result, (r_L − r_R)/(2b));
//! - lateral contact position: on the rail the contact stays at the rail's
//!   nominal point (track y = ±b plus the rail's own irregularity); on the
//!   wheel it moves by −y relative to the nominal rolling circle (wheelset
//!   y = ±b − y), the equivalent-cone/knife-edge-rail picture;
//! - flange contact: a linear lateral spring k_f beyond the flangeway
//!   clearance c: F = −k_f (y − y_rail,L − c) when y − y_rail,L > c (left
//!   flange on the left rail), F = −k_f (y − y_rail,R + c) when
//!   y − y_rail,R < −c; zero inside the clearance (the lateral-rail-stiffness
//!   flange model of the linear vehicle-dynamics literature, e.g.
//!   Garg & Dukkipati 1984).
//! - Klingel (1883): a free conical wheelset rolling without slip,
//!   ẏ = V ψ, ψ̇ = −V λ y /(b r₀), follows y(s) = y₀ cos(2π s / L_K) with
//!   L_K = 2π √(r₀ b / λ).
//!
//! ## Parameter values (metro default, [`WheelRailProfileSpec::metro_default`])
//! - r₀ = 0.423 m (wheel diameter 846 mm, Appendix I of the reference
//!   metro paper).
//! - b = 0.7465 m: half of the 1493 mm distance between the nominal rolling
//!   circles of a standard-gauge (1435 mm) wheelset.
//! - λ = 0.15: equivalent conicity of a worn LM/S1002-type metro wheel on
//!   60 kg/m rail inclined 1:40, evaluated at the 3 mm amplitude of
//!   EN 15302 / UIC 519. Chosen, not measured: new S1002 or LM profiles on
//!   1:40-inclined 60 kg/m rail give roughly 0.05–0.2 depending on gauge and
//!   back-to-back distance, and wear in metro service drives it towards the
//!   upper part of that range; 0.15 sits there and gives a kinematic
//!   (Klingel) wavelength of 9.1 m.
//! - δ₀ = atan λ, ε = 0: the equivalent cone on a knife-edge rail. Measured
//!   contact-angle functions of a specific profile pair should replace these.
//! - c = 9 mm: (1435 − 1353 − 2·32)/2 mm, i.e. standard gauge, 1353 mm wheel
//!   back-to-back distance and 32 mm flange thickness of metro wheelsets.
//! - k_f = 3.0e7 N/m: chosen within the 1e7–7e7 N/m range of lateral rail
//!   stiffness used for flange-contact springs in the vehicle dynamics
//!   literature (no single source).
//!
//! ## Left out
//! Non-linear contact geometry (real profile pairs, two-point contact, flange
//! contact angle ~ 70°), the effect of gauge variation on the rolling radii,
//! the gravitational stiffness (which the multibody model obtains from the
//! tilted contact normals), and wheelset roll rate in the creepages.

use crate::rail::contact::ContactKinematics;
use crate::rail::{RailError, require_non_negative, require_positive, require_range};
use serde::Deserialize;
use std::f64::consts::PI;

/// Klingel's kinematic wavelength L_K = 2π √(r₀ b / λ) [m] of a free conical
/// wheelset: r₀ nominal rolling radius [m], b half distance between the
/// contact points [m], λ equivalent conicity [-]. Returns +∞ for λ ≤ 0
/// (no restoring geometry).
pub fn klingel_wavelength(r0: f64, b: f64, lambda: f64) -> f64 {
    if lambda > 0.0 {
        2.0 * PI * (r0 * b / lambda).sqrt()
    } else {
        f64::INFINITY
    }
}

/// Linearised wheel/rail geometry parameters.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelRailProfileSpec {
    /// Nominal wheel diameter at the rolling circle [mm].
    pub wheel_diameter_mm: f64,
    /// Half the distance between the nominal contact points b [m].
    pub contact_half_distance_m: f64,
    /// Equivalent conicity λ [-].
    pub equivalent_conicity: f64,
    /// Nominal contact angle δ₀ [rad].
    pub nominal_contact_angle_rad: f64,
    /// Wickens' contact-angle parameter ε [-] (0 for an equivalent cone).
    pub contact_angle_parameter: f64,
    /// Flangeway clearance c per side [m].
    pub flangeway_clearance_m: f64,
    /// Flange contact (lateral rail) stiffness k_f [N/m].
    pub flange_stiffness_n_per_m: f64,
}

impl WheelRailProfileSpec {
    /// Metro default; every value is justified in the file doc.
    pub fn metro_default() -> Self {
        let lambda: f64 = 0.15;
        Self {
            wheel_diameter_mm: 846.0,
            contact_half_distance_m: 0.7465,
            equivalent_conicity: lambda,
            nominal_contact_angle_rad: lambda.atan(),
            contact_angle_parameter: 0.0,
            flangeway_clearance_m: 0.009,
            flange_stiffness_n_per_m: 3.0e7,
        }
    }
}

/// Lateral contact positions [m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPositions {
    /// Left/right contact point lateral coordinate on the rail, track frame
    /// (relative to the rail's own irregular position).
    pub on_rail_left: f64,
    pub on_rail_right: f64,
    /// Left/right contact point lateral coordinate in the wheelset frame.
    pub on_wheel_left: f64,
    pub on_wheel_right: f64,
}

/// Linearised wheel/rail geometry.
#[derive(Clone, Debug, PartialEq)]
pub struct WheelRailProfile {
    spec: WheelRailProfileSpec,
    r0: f64,
}

impl WheelRailProfile {
    /// Validates the parameters.
    pub fn new(spec: &WheelRailProfileSpec) -> Result<Self, RailError> {
        let d = require_positive("wheel_diameter_mm", spec.wheel_diameter_mm)?;
        require_range(
            "contact_half_distance_m",
            spec.contact_half_distance_m,
            0.3,
            1.2,
            "half distance between contact points must lie in [0.3, 1.2] m",
        )?;
        require_range(
            "equivalent_conicity",
            spec.equivalent_conicity,
            0.0,
            1.0,
            "equivalent conicity must lie in [0, 1]",
        )?;
        require_range(
            "nominal_contact_angle_rad",
            spec.nominal_contact_angle_rad,
            -0.5,
            0.5,
            "nominal tread contact angle must lie within ±0.5 rad",
        )?;
        require_range(
            "contact_angle_parameter",
            spec.contact_angle_parameter,
            -1000.0,
            1000.0,
            "contact-angle parameter must be finite (|ε| ≤ 1000)",
        )?;
        require_non_negative("flangeway_clearance_m", spec.flangeway_clearance_m)?;
        require_non_negative("flange_stiffness_n_per_m", spec.flange_stiffness_n_per_m)?;
        Ok(Self {
            spec: spec.clone(),
            r0: 0.5e-3 * d,
        })
    }

    /// The parameters.
    pub fn spec(&self) -> &WheelRailProfileSpec {
        &self.spec
    }

    /// Nominal rolling radius r₀ [m].
    pub fn nominal_rolling_radius(&self) -> f64 {
        self.r0
    }

    /// Half distance b between the contact points [m].
    pub fn contact_half_distance(&self) -> f64 {
        self.spec.contact_half_distance_m
    }

    /// Rolling radii (r_L, r_R) [m] at lateral displacement `y_m`.
    pub fn rolling_radii(&self, y_m: f64) -> (f64, f64) {
        let d = self.spec.equivalent_conicity * y_m;
        (self.r0 + d, self.r0 - d)
    }

    /// Contact angles (δ_L, δ_R) [rad] at lateral displacement `y_m`.
    pub fn contact_angles(&self, y_m: f64) -> (f64, f64) {
        let d = self.spec.contact_angle_parameter * y_m / self.spec.contact_half_distance_m;
        let d0 = self.spec.nominal_contact_angle_rad;
        (d0 + d, d0 - d)
    }

    /// Wheelset roll angle φ = λ y / b [rad] (rotation about +x).
    pub fn wheelset_roll(&self, y_m: f64) -> f64 {
        self.spec.equivalent_conicity * y_m / self.spec.contact_half_distance_m
    }

    /// Lateral contact positions at lateral displacement `y_m`.
    pub fn contact_positions(&self, y_m: f64) -> ContactPositions {
        let b = self.spec.contact_half_distance_m;
        ContactPositions {
            on_rail_left: b,
            on_rail_right: -b,
            on_wheel_left: b - y_m,
            on_wheel_right: -b - y_m,
        }
    }

    /// Lateral flange force on the wheelset [N] for wheelset lateral position
    /// `y_m` and the rails' lateral positions (irregularity) `y_rail_left_m`,
    /// `y_rail_right_m` (all track frame, y to the left).
    pub fn flange_force(&self, y_m: f64, y_rail_left_m: f64, y_rail_right_m: f64) -> f64 {
        let c = self.spec.flangeway_clearance_m;
        let k = self.spec.flange_stiffness_n_per_m;
        let to_left = y_m - y_rail_left_m;
        let to_right = y_m - y_rail_right_m;
        let mut f = 0.0;
        if to_left > c {
            f -= k * (to_left - c);
        }
        if to_right < -c {
            f -= k * (to_right + c);
        }
        f
    }

    /// Klingel wavelength of this geometry [m].
    pub fn klingel_wavelength(&self) -> f64 {
        klingel_wavelength(
            self.r0,
            self.spec.contact_half_distance_m,
            self.spec.equivalent_conicity,
        )
    }

    /// Linearised contact kinematics of a wheelset on tangent track, left
    /// and right wheel, for [`crate::rail::WheelRailContact::contact_forces`]:
    /// forward speed V [m/s], lateral displacement y [m] (relative to the
    /// track centreline), yaw ψ [rad], their rates, the axle angular speed Ω
    /// [rad/s] (forward rolling positive) and the two elastic approaches δ.
    ///
    /// Slip velocities (Wickens 2003, ch. 2; wheel relative to rail):
    ///   s_x,L = V − b ψ̇ − Ω r_L,  s_x,R = V + b ψ̇ − Ω r_R,
    ///   s_y = ẏ − V ψ (both wheels),
    ///   ω_n,L = ψ̇ − Ω sin δ_L,  ω_n,R = ψ̇ + Ω sin δ_R.
    #[allow(clippy::too_many_arguments)]
    pub fn linear_contact_kinematics(
        &self,
        speed_m_s: f64,
        y_m: f64,
        yaw_rad: f64,
        y_rate_m_s: f64,
        yaw_rate_rad_s: f64,
        axle_speed_rad_s: f64,
        penetration_left_m: f64,
        penetration_right_m: f64,
    ) -> [ContactKinematics; 2] {
        let b = self.spec.contact_half_distance_m;
        let (rl, rr) = self.rolling_radii(y_m);
        let (dl, dr) = self.contact_angles(y_m);
        let sy = y_rate_m_s - speed_m_s * yaw_rad;
        let left = ContactKinematics {
            penetration_m: penetration_left_m,
            penetration_rate_m_s: 0.0,
            rolling_speed_m_s: 0.5 * (speed_m_s.abs() + (axle_speed_rad_s * rl).abs()),
            slip_x_m_s: speed_m_s - b * yaw_rate_rad_s - axle_speed_rad_s * rl,
            slip_y_m_s: sy,
            spin_rad_s: yaw_rate_rad_s - axle_speed_rad_s * dl.sin(),
        };
        let right = ContactKinematics {
            penetration_m: penetration_right_m,
            penetration_rate_m_s: 0.0,
            rolling_speed_m_s: 0.5 * (speed_m_s.abs() + (axle_speed_rad_s * rr).abs()),
            slip_x_m_s: speed_m_s + b * yaw_rate_rad_s - axle_speed_rad_s * rr,
            slip_y_m_s: sy,
            spin_rad_s: yaw_rate_rad_s + axle_speed_rad_s * dr.sin(),
        };
        [left, right]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile() -> WheelRailProfile {
        WheelRailProfile::new(&WheelRailProfileSpec::metro_default()).unwrap()
    }

    #[test]
    fn klingel_formula_by_hand() {
        // 2π √(0.423 · 0.7465 / 0.15) = 2π · 1.45087… = 9.11616… m.
        let l = klingel_wavelength(0.423, 0.7465, 0.15);
        let hand = 2.0 * PI * (0.423_f64 * 0.7465 / 0.15).sqrt();
        assert!((l - hand).abs() < 1e-12);
        assert!((l - 9.116).abs() < 1e-3, "L_K = {l}");
        assert_eq!(klingel_wavelength(0.423, 0.7465, 0.0), f64::INFINITY);
        assert!((profile().klingel_wavelength() - l).abs() < 1e-12);
    }

    /// Integrates ẏ = Vψ, ψ̇ = −Vλy/(b r₀) (RK4) and measures the wavelength
    /// from the zero crossings of y(s); checks the motion is creep-free.
    #[test]
    fn free_wheelset_kinematic_oscillation() {
        let p = profile();
        let (r0, b, lambda) = (p.nominal_rolling_radius(), 0.7465, 0.15);
        let v = 12.0;
        let dt = 1e-4;
        let rhs = |y: f64, psi: f64| (v * psi, -v * lambda * y / (b * r0));
        let (mut y, mut psi) = (3e-3, 0.0);
        let mut t = 0.0;
        let mut crossings = Vec::new();
        let mut max_slip: f64 = 0.0;
        while crossings.len() < 9 {
            let (k1y, k1p) = rhs(y, psi);
            let (k2y, k2p) = rhs(y + 0.5 * dt * k1y, psi + 0.5 * dt * k1p);
            let (k3y, k3p) = rhs(y + 0.5 * dt * k2y, psi + 0.5 * dt * k2p);
            let (k4y, k4p) = rhs(y + dt * k3y, psi + dt * k3p);
            let yn = y + dt / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
            let pn = psi + dt / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
            if y > 0.0 && yn <= 0.0 || y < 0.0 && yn >= 0.0 {
                // Linear interpolation of the crossing time.
                crossings.push(t + dt * y / (y - yn));
            }
            y = yn;
            psi = pn;
            t += dt;
            // Along the kinematic path the rigid slips vanish.
            let (ydot, psidot) = rhs(y, psi);
            let k = p.linear_contact_kinematics(v, y, psi, ydot, psidot, v / r0, 1e-4, 1e-4);
            max_slip = max_slip
                .max(k[0].slip_x_m_s.abs())
                .max(k[1].slip_x_m_s.abs())
                .max(k[0].slip_y_m_s.abs());
        }
        // Eight half periods between the first and ninth crossing.
        let period = (crossings[8] - crossings[0]) / 4.0;
        let wavelength = v * period;
        let expect = klingel_wavelength(r0, b, lambda);
        eprintln!(
            "Klingel: integrated {wavelength:.6} m, formula {expect:.6} m, max slip {max_slip:.2e} m/s"
        );
        assert!((wavelength / expect - 1.0).abs() < 1e-6);
        assert!(max_slip < 1e-12);
    }

    #[test]
    fn linear_geometry_and_flange_spring() {
        let p = profile();
        let (rl, rr) = p.rolling_radii(2e-3);
        assert!((rl - (0.423 + 0.15 * 2e-3)).abs() < 1e-15);
        assert!((rr - (0.423 - 0.15 * 2e-3)).abs() < 1e-15);
        assert!((p.wheelset_roll(2e-3) - (rl - rr) / (2.0 * 0.7465)).abs() < 1e-15);
        let cp = p.contact_positions(2e-3);
        assert!((cp.on_wheel_left - (0.7465 - 2e-3)).abs() < 1e-15);
        assert_eq!(cp.on_rail_left, 0.7465);
        // Inside the clearance no force; beyond it the spring pushes back.
        assert_eq!(p.flange_force(8e-3, 0.0, 0.0), 0.0);
        assert!((p.flange_force(10e-3, 0.0, 0.0) + 3.0e7 * 1e-3).abs() < 1e-6);
        assert!((p.flange_force(-11e-3, 0.0, 0.0) - 3.0e7 * 2e-3).abs() < 1e-6);
        // Rail moved left by 2 mm: flange contact starts 2 mm later.
        assert_eq!(p.flange_force(10.5e-3, 2e-3, 2e-3), 0.0);
        let mut s = WheelRailProfileSpec::metro_default();
        s.equivalent_conicity = -0.1;
        crate::error::assert_err_contains(WheelRailProfile::new(&s), "equivalent_conicity");
    }
}

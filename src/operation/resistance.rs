//! Longitudinal driving resistances as small pure functions.
//!
//! - Air resistance, EV paper eq. 1: `F_a = C_D A u² / 21.15` \[N\] with `u` in
//!   km/h and `A` in m². In SI, `F_a = ½ ρ C_D A v²` with `v` in m/s.
//!   Equivalence: `u = 3.6 v`, so `C_D A (3.6 v)²/21.15 = ½ ρ C_D A v²` with
//!   `ρ = 2·3.6²/21.15 = 25.92/21.15 ≈ 1.2255 kg/m³` (dry air near sea level
//!   at about 15 °C; ISA: 1.225). [`PAPER_AIR_DENSITY_KG_PER_M3`] is that
//!   value and the default of [`RoadLoadSpec::air_density_kg_per_m3`].
//! - Rolling resistance `F_r = f_r m g` \[N\] (constant coefficient, optional:
//!   default `f_r = 0`).
//! - Grade resistance `F_g = m g sin θ` \[N\].
//!
//! Signs: the functions of speed return the resistance *opposing* the
//! motion as a force along +x of the motion sign: positive for forward
//! motion, negative when reversing, zero at rest (the static rolling
//! resistance is not a driving force). Left out: wind, speed-dependent
//! rolling coefficient, tyre slip losses, drivetrain losses.

use serde::Deserialize;

/// Air density implied by the 21.15 of EV paper eq. 1 [kg/m³] (= 25.92/21.15).
pub const PAPER_AIR_DENSITY_KG_PER_M3: f64 = 25.92 / 21.15;

/// Standard gravity [m/s²].
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;

/// EV paper eq. 1: `C_D A u|u| / 21.15` \[N\], `u` in km/h.
pub fn air_drag_paper_n(drag_coefficient: f64, frontal_area_m2: f64, speed_kmh: f64) -> f64 {
    drag_coefficient * frontal_area_m2 * speed_kmh * speed_kmh.abs() / 21.15
}

/// `½ ρ C_D A v|v|` \[N\], `v` in m/s.
pub fn air_drag_n(
    air_density_kg_per_m3: f64,
    drag_coefficient: f64,
    frontal_area_m2: f64,
    speed_mps: f64,
) -> f64 {
    0.5 * air_density_kg_per_m3 * drag_coefficient * frontal_area_m2 * speed_mps * speed_mps.abs()
}

/// `f_r m g` \[N\] (magnitude).
pub fn rolling_resistance_n(rolling_coefficient: f64, mass_kg: f64, gravity_mps2: f64) -> f64 {
    rolling_coefficient * mass_kg * gravity_mps2
}

/// `m g sin θ` \[N\], θ the road grade angle (uphill positive).
pub fn grade_resistance_n(mass_kg: f64, gravity_mps2: f64, grade_rad: f64) -> f64 {
    mass_kg * gravity_mps2 * grade_rad.sin()
}

/// Road-load parameters (TOML).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadLoadSpec {
    /// Aerodynamic drag coefficient C_D [-].
    pub drag_coefficient: f64,
    /// Frontal area A \[m²\].
    pub frontal_area_m2: f64,
    /// Air density ρ [kg/m³]; default 25.92/21.15 ≈ 1.2255 (EV paper eq. 1).
    #[serde(default)]
    pub air_density_kg_per_m3: Option<f64>,
    /// Rolling resistance coefficient f_r [-]; default 0 (off).
    #[serde(default)]
    pub rolling_coefficient: Option<f64>,
}

#[derive(Debug, thiserror::Error)]
pub enum ResistanceError {
    #[error("road load parameter `{name}`: {value} must be finite and ≥ 0")]
    InvalidParameter { name: &'static str, value: f64 },
}

/// Validated road load of one vehicle.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadLoad {
    pub drag_coefficient: f64,
    pub frontal_area_m2: f64,
    pub air_density_kg_per_m3: f64,
    pub rolling_coefficient: f64,
    pub mass_kg: f64,
    pub gravity_mps2: f64,
}

impl RoadLoad {
    pub fn new(
        spec: &RoadLoadSpec,
        mass_kg: f64,
        gravity_mps2: f64,
    ) -> Result<Self, ResistanceError> {
        let check = |name: &'static str, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(value)
            } else {
                Err(ResistanceError::InvalidParameter { name, value })
            }
        };
        Ok(Self {
            drag_coefficient: check("drag_coefficient", spec.drag_coefficient)?,
            frontal_area_m2: check("frontal_area_m2", spec.frontal_area_m2)?,
            air_density_kg_per_m3: check(
                "air_density_kg_per_m3",
                spec.air_density_kg_per_m3
                    .unwrap_or(PAPER_AIR_DENSITY_KG_PER_M3),
            )?,
            rolling_coefficient: check(
                "rolling_coefficient",
                spec.rolling_coefficient.unwrap_or(0.0),
            )?,
            mass_kg: check("mass_kg", mass_kg)?,
            gravity_mps2: check("gravity_mps2", gravity_mps2)?,
        })
    }

    /// No resistance at all (e.g. for tests or a rig).
    pub fn none() -> Self {
        Self {
            drag_coefficient: 0.0,
            frontal_area_m2: 0.0,
            air_density_kg_per_m3: PAPER_AIR_DENSITY_KG_PER_M3,
            rolling_coefficient: 0.0,
            mass_kg: 0.0,
            gravity_mps2: STANDARD_GRAVITY_MPS2,
        }
    }

    /// Total resistance at speed `v` \[N\]: `½ρC_D A v|v| + sign(v) f_r m g`
    /// (positive opposes forward motion; zero at rest).
    pub fn force_n(&self, speed_mps: f64) -> f64 {
        let roll = rolling_resistance_n(self.rolling_coefficient, self.mass_kg, self.gravity_mps2);
        let sign = if speed_mps > 0.0 {
            1.0
        } else if speed_mps < 0.0 {
            -1.0
        } else {
            0.0
        };
        air_drag_n(
            self.air_density_kg_per_m3,
            self.drag_coefficient,
            self.frontal_area_m2,
            speed_mps,
        ) + sign * roll
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_formula_equals_si_form_with_implied_density() {
        for &v in &[0.0, 1.0, 18.0555, 30.0, -12.0] {
            let paper = air_drag_paper_n(0.32, 2.1, 3.6 * v);
            let si = air_drag_n(PAPER_AIR_DENSITY_KG_PER_M3, 0.32, 2.1, v);
            assert!(
                (paper - si).abs() <= 1e-12 * paper.abs().max(1.0),
                "{v}: {paper} vs {si}"
            );
        }
        // Hand value: C_D 0.3, A 2 m², 100 km/h → 0.3·2·100²/21.15 = 283.688 N.
        assert!((air_drag_paper_n(0.3, 2.0, 100.0) - 6000.0 / 21.15).abs() < 1e-12);
        assert!((PAPER_AIR_DENSITY_KG_PER_M3 - 1.22553).abs() < 1e-5);
    }

    #[test]
    fn rolling_and_grade() {
        assert!((rolling_resistance_n(0.015, 1343.0, 9.81) - 0.015 * 1343.0 * 9.81).abs() < 1e-12);
        assert!(
            (grade_resistance_n(1000.0, 9.81, (0.1f64).atan()) - 9810.0 * 0.1 / (1.01f64).sqrt())
                .abs()
                < 1e-9
        );
    }

    #[test]
    fn road_load_opposes_motion_and_parses() {
        let spec: RoadLoadSpec = toml::from_str(
            "drag_coefficient = 0.3\nfrontal_area_m2 = 2.2\nrolling_coefficient = 0.012\n",
        )
        .unwrap();
        let rl = RoadLoad::new(&spec, 1343.0, STANDARD_GRAVITY_MPS2).unwrap();
        let roll = 0.012 * 1343.0 * STANDARD_GRAVITY_MPS2;
        let drag = 0.5 * PAPER_AIR_DENSITY_KG_PER_M3 * 0.3 * 2.2 * 100.0;
        assert!((rl.force_n(10.0) - (drag + roll)).abs() < 1e-9);
        assert!((rl.force_n(-10.0) + (drag + roll)).abs() < 1e-9);
        assert_eq!(rl.force_n(0.0), 0.0);
        assert!(
            toml::from_str::<RoadLoadSpec>(
                "drag_coefficient = 0.3\nfrontal_area_m2 = 2.2\ncd = 1\n"
            )
            .is_err()
        );
        let bad = RoadLoadSpec {
            drag_coefficient: -0.3,
            frontal_area_m2: 2.0,
            air_density_kg_per_m3: None,
            rolling_coefficient: None,
        };
        assert!(matches!(
            RoadLoad::new(&bad, 1000.0, 9.81),
            Err(ResistanceError::InvalidParameter {
                name: "drag_coefficient",
                ..
            })
        ));
    }
}

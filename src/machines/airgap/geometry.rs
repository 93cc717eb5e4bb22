//! Machine description of the outer-rotor surface-magnet PMSM for the air-gap
//! model: dimensions, magnet, winding and the series truncations.
//!
//! Radii (outer rotor, stator inside):
//! ```text
//!  r_si = D_si/2 ─ stator yoke ─ teeth ─ r_s (stator surface, slot openings b_o)
//!  r_s  ─ mechanical gap δ0 ─ R_m = r_s + δ0 (magnet inner surface)
//!  R_m  ─ magnets h_m ─ R_r = R_m + h_m (rotor back-iron inner surface)
//!  R_r  ─ rotor back iron ─ D_ro/2 (rotor outer surface)
//! ```
//! The effective (magnetic) air gap is `δ = δ0 + h_m/μ_r` (four-hub EV paper,
//! eq. 20 text). Remanence follows the linear reversible law
//! `B_r(T) = B_r(20 °C)·(1 + α_Br (T − 20 °C))`.

use serde::{Deserialize, Serialize};

use super::AirgapError;

/// Outer-rotor PMSM description read by [`super::AirgapModel::new`].
///
/// Every field is required (no defaults). [`MachineGeometry::four_hub_ev_36s32p`]
/// gives the documented reference machine.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MachineGeometry {
    /// Number of stator slots Q_s (= teeth = coils of the double-layer tooth-coil winding).
    pub slots: usize,
    /// Number of rotor pole pairs p.
    pub pole_pairs: usize,
    /// Stator outer radius r_s [m]: the slotted stator surface facing the air gap.
    pub stator_outer_radius_m: f64,
    /// Mechanical air gap δ0 between the stator surface and the magnet surface [m].
    pub air_gap_m: f64,
    /// Radial magnet thickness h_m [m].
    pub magnet_thickness_m: f64,
    /// Axial stack length l [m].
    pub stack_length_m: f64,
    /// Pole-arc coefficient α_p: magnet arc / pole pitch, in (0, 1].
    pub pole_arc_ratio: f64,
    /// Magnet remanence at 20 °C [T].
    pub remanence_20degc_t: f64,
    /// Reversible temperature coefficient of the remanence α_Br [1/K] (negative for NdFeB).
    pub remanence_temp_coeff_per_k: f64,
    /// Magnet temperature at which the model is evaluated [°C].
    pub magnet_temperature_degc: f64,
    /// Recoil relative permeability of the magnets μ_r.
    pub magnet_relative_permeability: f64,
    /// Turns per tooth coil.
    pub turns_per_coil: usize,
    /// Parallel paths per phase a (must divide the number of unit machines gcd(Q_s, p)).
    pub parallel_paths: usize,
    /// Slot-opening width b_o at the stator surface [m].
    pub slot_opening_m: f64,
    /// Rotor outer diameter [m]: only checked (the rotor back iron must fit).
    pub rotor_outer_diameter_m: f64,
    /// Stator inner diameter [m]: only checked (teeth and stator yoke must fit).
    pub stator_inner_diameter_m: f64,
    /// Number of odd PM field harmonics kept: ν = (2k−1)p, k = 1..count.
    pub pm_harmonic_count: usize,
    /// Highest spatial order kept in the winding MMF (and winding function).
    pub armature_max_order: usize,
    /// Number of slot-permeance harmonics kept: orders k·Q_s, k = 1..count.
    pub slot_permeance_harmonic_count: usize,
    /// Number of eccentricity-permeance orders kept beyond the mean: 1 reproduces
    /// the two-term series of the four-hub EV paper (eqs. 22–23); more terms follow
    /// the exact series of 1/(1 − ε cos x).
    pub eccentricity_permeance_orders: usize,
}

/// Derived radii and material values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DerivedGeometry {
    /// Stator surface radius r_s [m].
    pub r_s: f64,
    /// Magnet inner (gap-facing) surface radius R_m = r_s + δ0 [m].
    pub r_m: f64,
    /// Rotor back-iron inner radius R_r = R_m + h_m [m].
    pub r_r: f64,
    /// Effective air gap δ = δ0 + h_m/μ_r [m].
    pub effective_gap: f64,
    /// Remanence at the magnet temperature [T].
    pub remanence: f64,
    /// Rotor back-iron radial thickness D_ro/2 − R_r [m].
    pub rotor_back_iron: f64,
    /// Radial depth left for teeth and stator yoke r_s − D_si/2 [m].
    pub stator_depth: f64,
    /// Slot pitch at the stator surface 2π r_s/Q_s [m].
    pub slot_pitch: f64,
}

impl MachineGeometry {
    /// Reference outer-rotor hub motor: 36 slots, 32 poles (Table 1 of the
    /// six-by-six IWM vehicle paper), sized so that the model's PM flux linkage
    /// matches the drive's ψ_f = 0.2299 Wb.
    ///
    /// Values from Table 1: Q_s = 36, 2p = 32, δ0 = 1 mm, α_p = 0.86, 14 turns,
    /// N40EH magnets, rotor OD 384 mm, stator ID 298 mm.
    /// Chosen where the source is silent (reasons in the module documentation):
    /// - r_s = 176.5 mm: the Table-1 electric loading 26.2 A/mm equals
    ///   m·N_s·I/(π D) with D = 2 r_s = 353 mm for N_s = 168 and I = 57.7 A;
    /// - h_m = 4.0 mm, leaving a 10.5 mm rotor back iron up to 192 mm and 27.5 mm
    ///   of stator depth (teeth ≈ 18.5 mm + yoke ≈ 9 mm) down to 149 mm;
    /// - l = 57.5 mm from ψ_f (a = 1 parallel path: the Table-1 current density
    ///   7.36 A/mm² is 57.7 A over 13 × 0.88 mm strands, and R = 0.0646 Ω fits one path);
    /// - B_r = 1.26 T at 20 °C, α_Br = −0.12 %/K, magnets at 80 °C (1.169 T), μ_r = 1.05;
    /// - b_o = 3 mm slot opening (semi-closed slot passing 0.88 mm strands);
    /// - truncations: 10 PM harmonics (ν ≤ 19p = 304), MMF orders ≤ 304,
    ///   6 slot harmonics (≤ 216), two-term eccentricity series (paper eq. 22).
    pub fn four_hub_ev_36s32p() -> Self {
        Self {
            slots: 36,
            pole_pairs: 16,
            stator_outer_radius_m: 0.1765,
            air_gap_m: 0.001,
            magnet_thickness_m: 0.004,
            stack_length_m: 0.0575,
            pole_arc_ratio: 0.86,
            remanence_20degc_t: 1.26,
            remanence_temp_coeff_per_k: -0.0012,
            magnet_temperature_degc: 80.0,
            magnet_relative_permeability: 1.05,
            turns_per_coil: 14,
            parallel_paths: 1,
            slot_opening_m: 0.003,
            rotor_outer_diameter_m: 0.384,
            stator_inner_diameter_m: 0.298,
            pm_harmonic_count: 10,
            armature_max_order: 304,
            slot_permeance_harmonic_count: 6,
            eccentricity_permeance_orders: 1,
        }
    }

    /// Validates every field and returns the derived radii and materials.
    pub fn validate(&self) -> Result<DerivedGeometry, AirgapError> {
        self.validate_counts()?;
        self.validate_positive()?;
        let remanence = self.validate_magnet()?;
        self.validate_winding()?;
        let (r_s, r_m, r_r, rotor_back_iron, stator_depth) = self.validate_radii()?;
        let (slot_pitch, effective_gap) = self.validate_slot_opening(r_s)?;
        self.validate_truncations(r_s, r_m, r_r)?;
        Ok(DerivedGeometry {
            r_s,
            r_m,
            r_r,
            effective_gap,
            remanence,
            rotor_back_iron,
            stator_depth,
            slot_pitch,
        })
    }

    /// Checks the slot and pole-pair counts.
    fn validate_counts(&self) -> Result<(), AirgapError> {
        if self.slots < 3 || self.slots % 3 != 0 {
            return bad(
                "slots",
                format!(
                    "must be a positive multiple of 3 (three-phase winding), got {}",
                    self.slots
                ),
            );
        }
        if self.pole_pairs == 0 {
            return bad("pole_pairs", "must be at least 1".into());
        }
        if 2 * self.pole_pairs == self.slots {
            return bad(
                "pole_pairs",
                format!(
                    "2p = Q_s = {} gives no usable tooth-coil winding; change slots or pole_pairs",
                    self.slots
                ),
            );
        }
        Ok(())
    }

    /// Checks the dimensions and material values that must be finite and positive.
    fn validate_positive(&self) -> Result<(), AirgapError> {
        positive("stator_outer_radius_m", self.stator_outer_radius_m)?;
        positive("air_gap_m", self.air_gap_m)?;
        positive("magnet_thickness_m", self.magnet_thickness_m)?;
        positive("stack_length_m", self.stack_length_m)?;
        positive("remanence_20degc_t", self.remanence_20degc_t)?;
        positive(
            "magnet_relative_permeability",
            self.magnet_relative_permeability,
        )?;
        positive("slot_opening_m", self.slot_opening_m)?;
        positive("rotor_outer_diameter_m", self.rotor_outer_diameter_m)?;
        positive("stator_inner_diameter_m", self.stator_inner_diameter_m)?;
        Ok(())
    }

    /// Checks the magnet arc and temperature data; returns the remanence at the magnet temperature.
    fn validate_magnet(&self) -> Result<f64, AirgapError> {
        if !(self.pole_arc_ratio.is_finite()
            && self.pole_arc_ratio > 0.0
            && self.pole_arc_ratio <= 1.0)
        {
            return bad(
                "pole_arc_ratio",
                format!("must lie in (0, 1], got {}", self.pole_arc_ratio),
            );
        }
        if !self.remanence_temp_coeff_per_k.is_finite()
            || self.remanence_temp_coeff_per_k.abs() > 0.01
        {
            return bad(
                "remanence_temp_coeff_per_k",
                format!(
                    "must be finite with |α| ≤ 0.01 1/K (NdFeB ≈ −0.0012), got {}",
                    self.remanence_temp_coeff_per_k
                ),
            );
        }
        if !self.magnet_temperature_degc.is_finite()
            || !(-60.0..=250.0).contains(&self.magnet_temperature_degc)
        {
            return bad(
                "magnet_temperature_degc",
                format!(
                    "must lie in [−60, 250] °C, got {}",
                    self.magnet_temperature_degc
                ),
            );
        }
        let remanence = self.remanence_20degc_t
            * (1.0 + self.remanence_temp_coeff_per_k * (self.magnet_temperature_degc - 20.0));
        if remanence <= 0.0 {
            return bad(
                "magnet_temperature_degc",
                format!(
                    "remanence at {} °C would be {remanence} T ≤ 0",
                    self.magnet_temperature_degc
                ),
            );
        }
        Ok(remanence)
    }

    /// Checks the turns per coil and the parallel paths.
    fn validate_winding(&self) -> Result<(), AirgapError> {
        if self.turns_per_coil == 0 {
            return bad("turns_per_coil", "must be at least 1".into());
        }
        let n_t = gcd(self.slots, self.pole_pairs);
        if self.parallel_paths == 0 || n_t % self.parallel_paths != 0 {
            return bad(
                "parallel_paths",
                format!(
                    "must divide the number of unit machines gcd(Q_s, p) = {n_t} so that the paths are identical, got {}",
                    self.parallel_paths
                ),
            );
        }
        Ok(())
    }

    /// Checks that rotor back iron and stator depth are left; returns
    /// (r_s, R_m, R_r, rotor back iron, stator depth).
    fn validate_radii(&self) -> Result<(f64, f64, f64, f64, f64), AirgapError> {
        let r_s = self.stator_outer_radius_m;
        let r_m = r_s + self.air_gap_m;
        let r_r = r_m + self.magnet_thickness_m;
        let rotor_back_iron = 0.5 * self.rotor_outer_diameter_m - r_r;
        if rotor_back_iron <= 0.0 {
            return bad(
                "rotor_outer_diameter_m",
                format!(
                    "rotor outer radius {} m leaves no back iron behind the magnets (R_m + h_m = {r_r} m); \
                     reduce stator_outer_radius_m or magnet_thickness_m",
                    0.5 * self.rotor_outer_diameter_m
                ),
            );
        }
        let stator_depth = r_s - 0.5 * self.stator_inner_diameter_m;
        if stator_depth <= 0.0 {
            return bad(
                "stator_inner_diameter_m",
                format!(
                    "stator inner radius {} m is not inside the stator surface radius {r_s} m",
                    0.5 * self.stator_inner_diameter_m
                ),
            );
        }
        Ok((r_s, r_m, r_r, rotor_back_iron, stator_depth))
    }

    /// Checks the slot opening against the slot pitch; returns (slot pitch, effective gap).
    fn validate_slot_opening(&self, r_s: f64) -> Result<(f64, f64), AirgapError> {
        let slot_pitch = 2.0 * std::f64::consts::PI * r_s / self.slots as f64;
        let effective_gap =
            self.air_gap_m + self.magnet_thickness_m / self.magnet_relative_permeability;
        let dip = super::field::slot_dip_half_width(self.slot_opening_m, effective_gap);
        if 2.0 * dip >= slot_pitch {
            return bad(
                "slot_opening_m",
                format!(
                    "the flux dip of the opening (2w = {} m) must stay below the slot pitch {slot_pitch} m \
                     (single-slot permeance model); reduce slot_opening_m",
                    2.0 * dip
                ),
            );
        }
        Ok((slot_pitch, effective_gap))
    }

    /// Checks the series truncations (and that their highest order stays representable).
    fn validate_truncations(&self, r_s: f64, r_m: f64, r_r: f64) -> Result<(), AirgapError> {
        if self.pm_harmonic_count == 0 || self.pm_harmonic_count > 200 {
            return bad(
                "pm_harmonic_count",
                format!("must lie in 1..=200, got {}", self.pm_harmonic_count),
            );
        }
        if self.armature_max_order < self.pole_pairs || self.armature_max_order > 20_000 {
            return bad(
                "armature_max_order",
                format!(
                    "must lie in p..=20000 (p = {}) so the working harmonic is kept, got {}",
                    self.pole_pairs, self.armature_max_order
                ),
            );
        }
        if self.slot_permeance_harmonic_count > 200 {
            return bad(
                "slot_permeance_harmonic_count",
                format!(
                    "must be at most 200, got {}",
                    self.slot_permeance_harmonic_count
                ),
            );
        }
        if self.eccentricity_permeance_orders == 0 || self.eccentricity_permeance_orders > 32 {
            return bad(
                "eccentricity_permeance_orders",
                format!(
                    "must lie in 1..=32 (1 = paper eqs. 22–23), got {}",
                    self.eccentricity_permeance_orders
                ),
            );
        }
        // Powers (R_r/R_m)^ν of the polar solution must stay representable.
        let nu_max = ((2 * self.pm_harmonic_count - 1) * self.pole_pairs)
            .max(self.armature_max_order) as f64;
        if nu_max * (r_r / r_m).ln() > 600.0 || nu_max * (r_m / r_s).ln() > 600.0 {
            return bad(
                "pm_harmonic_count",
                format!(
                    "highest spatial order {nu_max} overflows the polar field solution; keep fewer harmonics"
                ),
            );
        }
        Ok(())
    }
}

/// An invalid-geometry error for `param`.
fn bad<T>(param: &'static str, msg: String) -> Result<T, AirgapError> {
    Err(AirgapError::InvalidGeometry { param, msg })
}

/// Checks that `param`'s value `v` is a finite positive number.
fn positive(param: &'static str, v: f64) -> Result<(), AirgapError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(AirgapError::InvalidGeometry {
            param,
            msg: format!("must be a finite positive number, got {v}"),
        })
    }
}

/// Greatest common divisor.
pub(crate) fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_fits_the_table_1_diameters() {
        let g = MachineGeometry::four_hub_ev_36s32p();
        let d = g.validate().unwrap();
        assert!((d.r_r - 0.1815).abs() < 1e-12);
        assert!((d.rotor_back_iron - 0.0105).abs() < 1e-12);
        assert!((d.stator_depth - 0.0275).abs() < 1e-12);
        assert!((d.effective_gap - (0.001 + 0.004 / 1.05)).abs() < 1e-15);
        // 1.26 T · (1 − 0.0012 · 60 K)
        assert!((d.remanence - 1.16928).abs() < 1e-12);
    }

    #[test]
    fn toml_round_trip_and_unknown_key() {
        let g = MachineGeometry::four_hub_ev_36s32p();
        let text = toml::to_string(&g).unwrap();
        let back: MachineGeometry = toml::from_str(&text).unwrap();
        assert_eq!(back, g);
        let with_extra = format!("{text}\nbogus_key = 1\n");
        let err = toml::from_str::<MachineGeometry>(&with_extra)
            .unwrap_err()
            .to_string();
        assert!(err.contains("bogus_key"), "{err}");
        let missing = text
            .lines()
            .filter(|l| !l.starts_with("air_gap_m"))
            .collect::<Vec<_>>()
            .join("\n");
        assert!(toml::from_str::<MachineGeometry>(&missing).is_err());
    }

    #[test]
    fn bad_values_name_the_parameter() {
        let mut g = MachineGeometry::four_hub_ev_36s32p();
        g.magnet_thickness_m = 0.02;
        match g.validate() {
            Err(AirgapError::InvalidGeometry { param, .. }) => {
                assert_eq!(param, "rotor_outer_diameter_m")
            }
            other => panic!("{other:?}"),
        }
        let mut g = MachineGeometry::four_hub_ev_36s32p();
        g.air_gap_m = f64::NAN;
        match g.validate() {
            Err(AirgapError::InvalidGeometry { param, .. }) => assert_eq!(param, "air_gap_m"),
            other => panic!("{other:?}"),
        }
        let mut g = MachineGeometry::four_hub_ev_36s32p();
        g.parallel_paths = 3;
        match g.validate() {
            Err(AirgapError::InvalidGeometry { param, .. }) => assert_eq!(param, "parallel_paths"),
            other => panic!("{other:?}"),
        }
        let mut g = MachineGeometry::four_hub_ev_36s32p();
        g.slot_opening_m = 0.02;
        match g.validate() {
            Err(AirgapError::InvalidGeometry { param, .. }) => assert_eq!(param, "slot_opening_m"),
            other => panic!("{other:?}"),
        }
    }
}

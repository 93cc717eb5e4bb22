//! Double-layer tooth-coil (concentrated) winding: layout by the star of slots,
//! winding functions and winding factors.
//!
//! Coil j is wound on tooth j, centred at `α_j = 2π j/Q_s` and spanning one slot
//! pitch (slot centre to slot centre). Its EMF phasor angle is `p α_j`; it joins
//! the phase whose 60° belt contains that angle (A+ 0°, C− 60°, B+ 120°, A− 180°,
//! C+ 240°, B− 300°), so that phase b lags a by 120° and c lags b by 120°; if a
//! phasor lies on a belt boundary (e.g. 12/10) the belts are turned by half the
//! phasor spacing and the phase-a axis moves accordingly.
//! For 36 slots / 32 poles this gives, per unit machine of 9 teeth
//! (4 unit machines, N_t = gcd(36, 16) = 4):
//! `A+ A− B− B+ B− C− C+ C− A−` on teeth 0..8, i.e. each phase is a group of three
//! adjacent teeth with polarities (−, +, −), the phase-a group centred on tooth 0.
//! The coils of a phase are connected as `a` identical parallel paths of
//! `(Q_s/3)/a` coils in series.
//!
//! Winding function of phase k (turns seen by the radial field, mean removed):
//! `W_k(α) = (N_c/a) Σ_{j∈k} s_j n(α − α_j)`, n = 1 on the tooth span; each slot
//! current is spread uniformly over the slot opening b_o (current sheet of
//! Zhu–Howe), so the two-sided coefficient of order ν ≠ 0 is
//! `W_ν = (N_c/a) sin(ν π/Q_s)/(π ν) · sinc(ν b_o/(2 r_s)) · Σ_j s_j e^{−iνα_j}`.
//! MMF `F(α) = Σ_k i_k W_k(α)`; flux linkage `ψ_k = l r_s ∫ B_r W_k dα`.
//!
//! Winding factor `k_w(ν) = k_p k_d`, pitch factor `k_p = |sin(ν π/Q_s)|`,
//! distribution factor `k_d = |Σ_j s_j e^{−iνα_j}|/(Q_s/3)`.

use num_complex::Complex64;
use std::f64::consts::PI;

use super::AirgapError;

/// One coil (tooth) of the layout.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coil {
    /// Tooth index j (tooth centre at 2π j/Q_s).
    pub tooth: usize,
    /// Phase 0 = a, 1 = b, 2 = c.
    pub phase: usize,
    /// Winding sense ±1.
    pub sign: f64,
}

/// Tooth-coil winding layout.
#[derive(Clone, Debug, PartialEq)]
pub struct Winding {
    /// Number of slots Q_s.
    pub slots: usize,
    /// Pole pairs p.
    pub pole_pairs: usize,
    /// Coils in tooth order.
    pub coils: Vec<Coil>,
    /// Turns per coil N_c.
    pub turns_per_coil: usize,
    /// Parallel paths a.
    pub parallel_paths: usize,
}

impl Winding {
    /// Builds the layout by the star of slots; errors if the slot/pole
    /// combination gives no balanced three-phase tooth-coil winding.
    pub fn tooth_coil(
        slots: usize,
        pole_pairs: usize,
        turns_per_coil: usize,
        parallel_paths: usize,
    ) -> Result<Self, AirgapError> {
        // Belts centred on 0° first; if a phasor falls on a belt boundary (e.g. 12/10),
        // rotate the belts by half the phasor spacing 2π gcd(Q_s, p)/Q_s.
        let sector = PI / 3.0;
        let spacing = 2.0 * PI * super::geometry::gcd(slots, pole_pairs) as f64 / slots as f64;
        let assign = |offset: f64| -> Option<Vec<Coil>> {
            let mut coils = Vec::with_capacity(slots);
            for j in 0..slots {
                let phi = ((pole_pairs * j) % slots) as f64 * 2.0 * PI / slots as f64;
                let pos = (phi - offset).rem_euclid(2.0 * PI) / sector;
                let belt = pos.round();
                if (pos - belt).abs() > 0.5 - 1e-9 {
                    return None;
                }
                let (phase, sign) = match (belt as usize) % 6 {
                    0 => (0, 1.0),
                    1 => (2, -1.0),
                    2 => (1, 1.0),
                    3 => (0, -1.0),
                    4 => (2, 1.0),
                    _ => (1, -1.0),
                };
                coils.push(Coil {
                    tooth: j,
                    phase,
                    sign,
                });
            }
            Some(coils)
        };
        let coils = assign(0.0)
            .or_else(|| assign(0.5 * spacing))
            .ok_or_else(|| {
                AirgapError::WindingInfeasible(format!(
                    "coils lie on phase-belt boundaries for Q_s = {slots}, p = {pole_pairs}; \
                 choose another slot/pole combination"
                ))
            })?;
        let w = Self {
            slots,
            pole_pairs,
            coils,
            turns_per_coil,
            parallel_paths,
        };
        for k in 0..3 {
            let n = w.coils.iter().filter(|c| c.phase == k).count();
            if n * 3 != slots {
                return Err(AirgapError::WindingInfeasible(format!(
                    "phase {k} gets {n} of {slots} coils for p = {pole_pairs}; choose another slot/pole combination"
                )));
            }
        }
        let s = [
            w.phasor_sum(0, pole_pairs),
            w.phasor_sum(1, pole_pairs),
            w.phasor_sum(2, pole_pairs),
        ];
        let kd = s[0].norm() / (slots / 3) as f64;
        if kd * w.pitch_factor(pole_pairs) < 0.5 {
            return Err(AirgapError::WindingInfeasible(format!(
                "fundamental winding factor {:.3} < 0.5 for Q_s = {slots}, p = {pole_pairs}; choose another slot/pole combination",
                kd * w.pitch_factor(pole_pairs)
            )));
        }
        let rot = Complex64::from_polar(1.0, -2.0 * PI / 3.0);
        if (s[1] - s[0] * rot).norm() > 1e-9 * s[0].norm()
            || (s[2] - s[1] * rot).norm() > 1e-9 * s[0].norm()
        {
            return Err(AirgapError::WindingInfeasible(format!(
                "phases are not balanced for Q_s = {slots}, p = {pole_pairs}; choose another slot/pole combination"
            )));
        }
        Ok(w)
    }

    /// Tooth centre angle α_j [rad].
    pub fn tooth_angle(&self, j: usize) -> f64 {
        2.0 * PI * j as f64 / self.slots as f64
    }

    /// `Σ_{j∈phase} s_j e^{−iνα_j}` (EMF phasor sum of order ν).
    pub fn phasor_sum(&self, phase: usize, nu: usize) -> Complex64 {
        self.coils
            .iter()
            .filter(|c| c.phase == phase)
            .map(|c| c.sign * Complex64::from_polar(1.0, -(nu as f64) * self.tooth_angle(c.tooth)))
            .sum()
    }

    /// Pitch factor |sin(ν π/Q_s)| of a tooth coil.
    pub fn pitch_factor(&self, nu: usize) -> f64 {
        (nu as f64 * PI / self.slots as f64).sin().abs()
    }

    /// Distribution factor of order ν.
    pub fn distribution_factor(&self, nu: usize) -> f64 {
        self.phasor_sum(0, nu).norm() / (self.slots / 3) as f64
    }

    /// Winding factor k_w(ν) = k_p k_d.
    pub fn winding_factor(&self, nu: usize) -> f64 {
        self.pitch_factor(nu) * self.distribution_factor(nu)
    }

    /// Series turns per phase N_s = (Q_s/3)/a · N_c.
    pub fn series_turns(&self) -> f64 {
        (self.slots / 3) as f64 / self.parallel_paths as f64 * self.turns_per_coil as f64
    }

    /// Two-sided winding-function coefficient W_ν of `phase` for ν ≠ 0 (ν signed),
    /// with slot currents spread over the opening angle `opening_rad`.
    pub fn coefficient(&self, phase: usize, nu: i64, opening_rad: f64) -> Complex64 {
        if nu == 0 {
            return Complex64::new(0.0, 0.0);
        }
        let nuf = nu as f64;
        let sum: Complex64 = self
            .coils
            .iter()
            .filter(|c| c.phase == phase)
            .map(|c| c.sign * Complex64::from_polar(1.0, -nuf * self.tooth_angle(c.tooth)))
            .sum();
        let x = nuf * opening_rad / 2.0;
        let sinc = if x.abs() < 1e-12 { 1.0 } else { x.sin() / x };
        let amp = self.turns_per_coil as f64 / self.parallel_paths as f64
            * (nuf * PI / self.slots as f64).sin()
            / (PI * nuf)
            * sinc;
        sum * amp
    }

    /// Direction of the MMF wave of order ν > 0 under balanced positive-sequence
    /// currents: +1 forward (with the rotor), −1 backward, 0 absent.
    pub fn rotation(&self, nu: usize) -> i32 {
        let wa = self.phasor_sum(0, nu);
        let wb = self.phasor_sum(1, nu);
        if wa.norm() < 1e-9 {
            return 0;
        }
        // W_b,ν = W_a,ν e^{∓i2π/3}: forward wave if phase b's winding is shifted by −120° in e^{−iνα}.
        let r = wb / wa;
        if (r - Complex64::from_polar(1.0, -2.0 * PI / 3.0)).norm() < 1e-9 {
            1
        } else if (r - Complex64::from_polar(1.0, 2.0 * PI / 3.0)).norm() < 1e-9 {
            -1
        } else {
            0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w3632() -> Winding {
        Winding::tooth_coil(36, 16, 14, 1).unwrap()
    }

    #[test]
    fn layout_of_the_36_slot_32_pole_winding() {
        let w = w3632();
        let names = ["A", "B", "C"];
        let unit: Vec<String> = w.coils[..9]
            .iter()
            .map(|c| format!("{}{}", names[c.phase], if c.sign > 0.0 { "+" } else { "-" }))
            .collect();
        assert_eq!(unit.join(" "), "A+ A- B- B+ B- C- C+ C- A-");
        for u in 1..4 {
            for j in 0..9 {
                assert_eq!(w.coils[9 * u + j].phase, w.coils[j].phase);
                assert_eq!(w.coils[9 * u + j].sign, w.coils[j].sign);
            }
        }
        assert_eq!(w.series_turns(), 168.0);
    }

    #[test]
    fn winding_factors_match_the_closed_forms() {
        let w = w3632();
        // k_w(ν) = |sin(ν·5°)| · |1 − 2 cos(ν·10°)|/3 for ν ≡ 0 (mod 4), 0 otherwise.
        for nu in 1..200usize {
            let nf = nu as f64;
            let expect = if nu % 4 == 0 {
                (nf * PI / 36.0).sin().abs() * (1.0 - 2.0 * (nf * PI / 18.0).cos()).abs() / 3.0
            } else {
                0.0
            };
            assert!((w.winding_factor(nu) - expect).abs() < 1e-12, "ν={nu}");
        }
        let k1 = (80.0f64.to_radians()).sin() * (1.0 + 2.0 * 20.0f64.to_radians().cos()) / 3.0;
        assert!((w.winding_factor(16) - k1).abs() < 1e-12);
        assert!((k1 - 0.945_214).abs() < 1e-6);
    }

    #[test]
    fn sub_and_super_harmonics_and_their_direction() {
        let w = w3632();
        // Present orders (k_w > 0) and their rotation: ν = 4n, n ≢ 0 (mod 3);
        // n ≡ 1 (mod 3) forward, n ≡ 2 (mod 3) backward; multiples of 12 absent.
        for nu in 1..400usize {
            let r = w.rotation(nu);
            let expect = if nu % 4 != 0 || nu % 12 == 0 {
                0
            } else if (nu / 4) % 3 == 1 {
                1
            } else {
                -1
            };
            assert_eq!(r, expect, "ν={nu}");
        }
        assert_eq!(w.rotation(16), 1);
        assert_eq!(w.rotation(4), 1);
        assert_eq!(w.rotation(8), -1);
        assert_eq!(w.rotation(20), -1);
    }

    #[test]
    fn coefficients_synthesise_the_turn_function() {
        let w = w3632();
        // Phase-a turn function (sharp edges, b_o → 0) at the centre of tooth 0:
        // +N_c on tooth 0, minus the mean (−4 N_c/36 over 12 coils with signs +,−,−).
        let mut v = 0.0;
        for nu in 1..20_000i64 {
            let c = w.coefficient(0, nu, 0.0);
            v += 2.0 * c.re;
        }
        let expect = 14.0 - (-4.0 * 14.0 / 36.0);
        assert!((v - expect).abs() < 0.05, "{v} vs {expect}");
    }

    #[test]
    fn other_combinations_known_factor_and_rejection() {
        // 12 slots / 10 poles: k_w1 = sin 75° · sin 75° = 0.9330 (textbook value).
        let w = Winding::tooth_coil(12, 5, 10, 1).unwrap();
        let expect = 75.0f64.to_radians().sin().powi(2);
        assert!(
            (w.winding_factor(5) - expect).abs() < 1e-12,
            "{}",
            w.winding_factor(5)
        );
        // 2p = Q_s puts every coil into one phase.
        assert!(matches!(
            Winding::tooth_coil(12, 6, 10, 1),
            Err(AirgapError::WindingInfeasible(_))
        ));
    }
}

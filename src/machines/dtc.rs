//! Direct torque control (Takahashi) of the metro traction induction motor
//! fed by a two-level voltage-source inverter from a 1500 V DC link.
//!
//! Source: Wang et al., "Influence of electrical part of traction transmission
//! on dynamic characteristics of railway vehicles based on electromechanical
//! coupling model" — Fig. 1 (one inverter per bogie, two motors), Fig. 3 (DTC
//! block diagram), eqs. 9–10, Appendices I–II; the switching table is the
//! classical one of Takahashi & Noguchi (IEEE Trans. IA 22(5), 1986).
//! All αβ quantities use the power-invariant Clarke scaling (see
//! [`crate::machines::induction`] for why this makes eqs. 1 and 10 and
//! `Ψ* = 2.75 Wb` consistent).
//!
//! # Controller (one sample every `T_s`)
//! - **Inverter voltage** from the DC link and the switch states, as a real
//!   controller computes it: `u_αβ = √(2/3) V_dc (S_a + a S_b + a² S_c)`,
//!   `a = e^{j2π/3}`; active vectors have length `√(2/3) V_dc` (1224.7 V).
//! - **Flux observer** (voltage model, eq. 9) integrated by the trapezoidal
//!   rule over the past period with the voltage that was applied and the two
//!   current samples: `ψ̂_k = ψ̂_{k−1} + T_s (u_{k−1} − R_s (i_{k−1} + i_k)/2)`.
//! - **Torque estimate** (eq. 10): `T̂ = n_p (ψ̂_α i_β − ψ̂_β i_α)`.
//! - **Flux comparator**, two-level, band `±ΔΨ`: increase below `Ψ* − ΔΨ`,
//!   decrease above `Ψ* + ΔΨ`, hold inside.
//! - **Torque comparator**, three-level, band `ΔT`: with `e = T* − T̂`,
//!   +1 when `e > ΔT`, −1 when `e < −ΔT`; from +1 it drops to 0 once `e ≤ 0`,
//!   from −1 it rises to 0 once `e ≥ 0` (zero vectors between). In motoring
//!   the torque thus saws between `T* − ΔT` and `T*` plus the overshoot of
//!   one sampling period.
//! - **Sector** `N = 1..6`: sector `N` spans `(N−1)·60° ± 30°` of the estimated
//!   stator-flux angle, centred on the `N`-th active vector by angle.
//! - **Switching table** (Takahashi): in sector `k` with vectors `V_k` by angle,
//!   flux up/torque up → `V_{k+1}`, flux down/torque up → `V_{k+2}`, flux up/
//!   torque down → `V_{k−1}`, flux down/torque down → `V_{k−2}`, torque hold →
//!   the zero vector (`U0` or `U7`, whichever needs fewer commutations).
//! - **Bit order**: the paper's codes `U_n` are read as `(S_a S_b S_c)` with
//!   phase a the leftmost (most significant) bit: `U4 = 100` is phase a on the
//!   positive rail, along +α. By angle: `U4 (0°), U6 (60°), U2 (120°),
//!   U3 (180°), U1 (240°), U5 (300°)`.
//! - The vector chosen at sample `k` is applied at once for `[t_k, t_k + T_s)`
//!   (no computation delay).
//!
//! # Field weakening and torque envelope
//! The voltage limit is `V_lim = k_V V_dc/√2` (`k_V` =
//! `voltage_limit_fraction`, 1.0 in the preset): `V_dc/√2 = 1060.7 V` is the
//! circle inscribed in the power-invariant voltage hexagon, the largest
//! voltage a circular flux trajectory gets in the linear range (on average a
//! hysteresis DTC can reach 4.9 % more, up to the six-step fundamental
//! `√(3/2)·2/π·V_dc = 1169.5 V`). The base speed `ω_b` is the mechanical speed
//! at which the steady state with rated flux and rated torque needs exactly
//! `V_lim` (1782 rpm for the preset). Above it the stator-flux reference is
//! `Ψ*(ω_m) = Ψ*_rated · ω_b / |ω_m|`.
//!
//! Torque limit (the rating envelope): `T_lim = min(T_rated, P_rated/|ω_m|,
//! k_bd T_bd(Ψ*(ω_m)))` with `T_rated`, `P_rated` from the rated point (1029 N·m
//! at 1763.3 rpm, 190 kW), constant torque below 1763 rpm, constant power
//! above, and `k_bd` (`breakdown_torque_fraction`, 0.9 in the preset) of the
//! stator-flux pull-out torque `T_bd = n_p (1−σ) Ψ²/(2σL_s)`, which falls as
//! `1/ω²` and takes over above ≈ 3750 rpm.
//!
//! # Speed loop
//! As the paper describes: expected minus actual rotor speed → PI → torque
//! reference, clamped to `±T_lim` ([`Pi`] with its anti-windup), run at every
//! controller sample. Alternatively the caller gives a torque reference.
//!
//! # Two motors per inverter (Fig. 1)
//! With `motors_per_inverter = 2` the two stators are in parallel on the same
//! inverter voltage. The controller measures the mean of the two stator
//! currents; the eq. 9 observer with the mean current gives exactly the mean
//! of the two stator fluxes (the model is linear), and eq. 10 with the mean
//! flux and mean current gives the mean torque per motor when both motors run
//! alike. The torque reference is per motor; the speed loop and the flux and
//! torque envelopes use the mean of the two rotor speeds. Each machine has its
//! own rotor speed and produces its own torque.
//!
//! # Ablations
//! [`SupplyMode::IdealSinusoidal`] feeds the same machine(s) with a purely
//! sinusoidal voltage at the steady-state frequency and amplitude that give
//! the commanded stator flux and torque at the present speed
//! ([`stator_flux_steady_state`]), phase continuous; [`SupplyMode::IdealTorque`]
//! returns the (limited) torque reference as the motor torque.
//!
//! # Harmonic torques (eqs. 3–5)
//! The stepped inverter voltage carries 5th/7th and 11th/13th time harmonics,
//! which interact with the fundamental air-gap flux to give 6th and 12th
//! electrical-order torque ripple. Under DTC the switching pattern repeats
//! every 60° of flux rotation, so the ripple is periodic at `6 f_1` and its
//! multiples (`f_1` the stator frequency) on top of a broadband part from the
//! hysteresis switching. Measured with the preset (`T_s = 25 µs`, 3.3 s
//! records, see the spectrum test):
//! - 2360 rpm, 600 N·m (field weakening, `Ψ* = 2.06 Wb`, `f_1 = 79.9 Hz`):
//!   6th order 3.4 N·m at 479 Hz (133× the local background), 12th 0.94 N·m
//!   at 959 Hz (42×), 18th 1.5 N·m; zero vectors in 5 % of the periods,
//!   average switching frequency 2.6 kHz. At 2360 rpm the paper's 473 Hz
//!   (12 × the 39.3 Hz mechanical rotation frequency) is 6 × the electrical
//!   rotor frequency, so it falls next to the 6th electrical order
//!   (`6 f_1` exceeds it by six times the slip frequency).
//! - 900 rpm, 500 N·m (constant flux, `f_1 = 30.5 Hz`): 6th 0.62 N·m (12×),
//!   12th 1.5 N·m (35×), buried under broadband switching ripple of several
//!   N·m per line near 7–10 kHz; zero vectors in 13 % of the periods,
//!   switching frequency 9.2 kHz.
//!
//! Near the voltage limit the zero vectors almost vanish and the fundamental
//! reaches ≈ 88 % of the six-step value, but with the ±0.01 Wb band the flux
//! path stays circular, so the 5th/7th voltage harmonics stay below 2 % of
//! the fundamental; a real six-step (hexagonal flux path) would need a band
//! of ≈ 13 % of `Ψ*`.
//!
//! # Hexagonal flux path in field weakening (`flux_path`)
//! What a metro traction drive does near its voltage limit. A 1500 V metro
//! inverter (3.3 or 6.5 kV IGBTs) is thermally limited to a device switching
//! frequency of a few hundred Hz to about 1 kHz, so above the base speed it
//! leaves pulse-width modulation for synchronous low-pulse-number patterns
//! and finally the single-pulse (six-step) mode, in which the stator flux
//! runs on a hexagon and the voltage carries the harmonics `u_k = u_1/|k|`,
//! `k = −5, 7, −11, 13, …`. Sources: Depenbrock, "Direct self-control (DSC)
//! of inverter-fed induction machine", IEEE Trans. PE 3(4), 1988 (the
//! hexagonal flux trajectory as the controlled quantity, developed for
//! traction and used in German locomotive and metro drives); Holtz &
//! Beyer / Holtz, "Pulsewidth modulation for electronic power conversion",
//! Proc. IEEE 82(8), 1994 (synchronous optimal modulation at low pulse
//! numbers, reaching six-step at the voltage limit); the metro paper's own
//! reference 13 (synchronous SVPWM overmodulation vs SHE-PWM for metro
//! drives). The circular Takahashi DTC of the paper switches at 2.6 kHz on
//! average at 2360 rpm (tested), beyond what such an inverter does.
//!
//! `hexagonal_in_field_weakening` runs DSC above the base speed: with the
//! unit normals `n_m` at `30° + m·60°` of the hexagon sides (vertices on the
//! active vectors, as in six-step) the flux measure is the apothem
//! `h = max_m ψ̂·n_m` on side `m` ([`hexagon_side`]); the vector parallel to
//! the side is applied while `h` is inside `a* ± ΔΨ` (ΔΨ at least one
//! sample's flux travel `T_s √(2/3) V_dc`: a corner is passed by up to that
//! much between samples, and a narrower band chatters between the raising
//! and lowering vectors, which move the flux along the side at half speed
//! and left the flux slower than the rotor), the one 60° before
//! (after) it when `h` is below (above) the band, and the torque comparator
//! inserts zero vectors (two-level, as in DSC: the active vector in the
//! sense of rotation or a zero vector; [`hexagon_table`]). The apothem reference `a* = Ψ*(ω)/1.0530` gives the
//! hexagon the fundamental flux `Ψ*(ω)` of the circular field-weakening
//! law ([`HEX_FUNDAMENTAL_PER_APOTHEM`]), so the torque envelope and the
//! operating point are the circular drive's; the hexagon needs about 89 %
//! active time at 2360 rpm, the rest are zero vectors (torque control).
//! Below the base speed the path stays circular.
//!
//! **Harmonic torque of the hexagonal path.** For the hexagon traversed at
//! constant speed the stator-flux harmonics are `ψ_k = ψ_1/(|k| k)`
//! (`u_k = u_1/|k|`, `ψ_k = u_k/(jkω_1)`). The torque (eq. 1,
//! `T = n_p k_r/(σL_s) Im(ψ_s* ψ_r)`, `k_r = L_m/L_r`) with a smooth rotor
//! flux (the rotor short-circuits the harmonics) then pulsates at `6 f_1`
//! with amplitude
//! `T_6 = n_p k_r |ψ_1||ψ_r|/(σL_s) · √((1/25 + 1/49)² cos²δ + (1/25 − 1/49)² sin²δ)`,
//! `δ` the load angle between stator and rotor flux — the 5th and 7th
//! harmonic currents acting with the fundamental flux (eqs. 4–5), about
//! 0.06 × `n_p k_r ψ²/(σL_s)`: ≈ 160 N·m at 2360 rpm (`Ψ* = 2.08 Wb`) whatever
//! the load, against 0.3–3.4 N·m with the circular path (tested in
//! `tests/metro_mechanisms.rs`). The 11th and 13th give `12 f_1`.
//!
//! **Which line is the paper's 473 Hz.** With `n_p = 2` the rotor turns at
//! `f_r = (f_1 − f_slip)/2`, so `6 f_1 = 12 f_r + 6 f_slip`: the 6th
//! electrical order is the paper's "12 × rotor", up by six slip frequencies
//! (0.3 Hz at 30 N·m, 6 Hz at 600 N·m); `12 f_1` (from the 11th/13th
//! currents, the paper's attribution) lies at 24 × rotor ≈ 945 Hz.
//!
//! # Band versus sampling period
//! In one period an active vector moves the flux by up to
//! `T_s √(2/3) V_dc = 0.031 Wb` and the torque by tens of N·m, more than the
//! bands of Appendix II (±0.01 Wb, ±10 N·m). The sampled estimates therefore
//! stay within band plus one period's change (tested), not within the band:
//! at 25 µs the torque ripple is about −65/+30 N·m. The classical comparator
//! also biases the mean torque: in motoring it saws from `T* − ΔT` (minus one
//! period's fall) up to `T*`, so the mean lies ≈ 14–19 N·m below `T*` at the
//! tested points. The speed loop absorbs this bias.
//!
//! # Left out
//! Inverter dead time, device voltage drops and switching transients; DC-link
//! dynamics (the link is a stiff source); current-sensor noise, offsets and
//! delays; computation delay; observer drift compensation and `R_s` mismatch
//! (the observer uses the machine's `R_s`); start-up magnetization (the first
//! `advance` places the machine(s) and the observer at the no-load magnetized
//! state for the flux reference at that speed, as after a premagnetization).

use crate::machines::controllers::Pi;
use crate::machines::induction::{
    ImError, ImParams, ImRating, InductionMachine, RatedPoint, breakdown_torque, rated_point,
    stator_flux_steady_state,
};
use crate::machines::transforms::{ClarkeScaling, clarke};
use num_complex::Complex64;
use serde::Deserialize;
use std::f64::consts::PI;

type C = Complex64;

/// Errors of the DTC drive.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DtcError {
    #[error("DTC drive parameter `{param}`: {msg}")]
    InvalidParameter { param: &'static str, msg: String },
    #[error("DTC drive input `{what}`: {msg}")]
    InvalidInput { what: &'static str, msg: String },
    #[error(transparent)]
    Machine(#[from] ImError),
}

fn bad(param: &'static str, msg: impl Into<String>) -> DtcError {
    DtcError::InvalidParameter {
        param,
        msg: msg.into(),
    }
}

// ---------------------------------------------------------------------------
// Inverter switch states and voltage vectors.

/// Inverter switch state, paper code `U_n` with `n = 4 S_a + 2 S_b + S_c`
/// (`S = 1`: phase on the positive rail).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SwitchState(u8);

impl SwitchState {
    pub const U0: Self = Self(0);
    pub const U1: Self = Self(1);
    pub const U2: Self = Self(2);
    pub const U3: Self = Self(3);
    pub const U4: Self = Self(4);
    pub const U5: Self = Self(5);
    pub const U6: Self = Self(6);
    pub const U7: Self = Self(7);

    /// State from the paper's index `n` (0..=7).
    pub fn from_code(code: u8) -> Option<Self> {
        (code < 8).then_some(Self(code))
    }

    /// State from the phase switches `[S_a, S_b, S_c]`.
    pub fn from_phases(s: [bool; 3]) -> Self {
        Self((u8::from(s[0]) << 2) | (u8::from(s[1]) << 1) | u8::from(s[2]))
    }

    /// The paper's index `n` of `U_n`.
    pub fn code(self) -> u8 {
        self.0
    }

    /// `[S_a, S_b, S_c]`.
    pub fn phases(self) -> [bool; 3] {
        [self.0 & 4 != 0, self.0 & 2 != 0, self.0 & 1 != 0]
    }

    /// `U0` or `U7`.
    pub fn is_zero(self) -> bool {
        self.0 == 0 || self.0 == 7
    }

    /// Number of phase legs that change between `self` and `other`.
    pub fn commutations_to(self, other: Self) -> u32 {
        (self.0 ^ other.0).count_ones()
    }
}

/// Active vectors ordered by angle: `U4 (0°), U6 (60°), U2 (120°), U3 (180°),
/// U1 (240°), U5 (300°)`.
pub const VECTORS_BY_ANGLE: [SwitchState; 6] = [
    SwitchState::U4,
    SwitchState::U6,
    SwitchState::U2,
    SwitchState::U3,
    SwitchState::U1,
    SwitchState::U5,
];

/// Phase-to-star-point voltages of a star-connected balanced load \[V\]:
/// `u_a = V_dc (2 S_a − S_b − S_c)/3` and cyclic.
pub fn phase_voltages(s: SwitchState, v_dc: f64) -> [f64; 3] {
    let [a, b, c] = s.phases().map(f64::from);
    [
        v_dc * (2.0 * a - b - c) / 3.0,
        v_dc * (2.0 * b - a - c) / 3.0,
        v_dc * (2.0 * c - a - b) / 3.0,
    ]
}

/// Stator voltage space vector (power-invariant αβ) \[V\] for switch state `s`.
pub fn inverter_voltage(s: SwitchState, v_dc: f64) -> [f64; 2] {
    clarke(phase_voltages(s, v_dc), ClarkeScaling::PowerInvariant)
}

/// Flux sector index `0..=5` (the paper's sector `N = index + 1`): sector
/// `k` spans `k·60° ± 30°` of the angle of `psi` (αβ).
pub fn sector(psi: [f64; 2]) -> usize {
    let ang = psi[1].atan2(psi[0]); // (−π, π]
    let x = (ang + PI / 6.0).rem_euclid(2.0 * PI);
    ((x / (PI / 3.0)).floor() as usize).min(5)
}

/// Output of the two-level flux comparator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FluxCommand {
    Increase,
    Decrease,
}

/// Output of the three-level torque comparator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TorqueCommand {
    Increase,
    Hold,
    Decrease,
}

/// Two-level hysteresis (Schmitt trigger) on the flux magnitude, band `±band`.
#[derive(Clone, Debug)]
pub struct FluxHysteresis {
    pub band: f64,
    state: FluxCommand,
}

impl FluxHysteresis {
    pub fn new(band: f64) -> Self {
        Self {
            band,
            state: FluxCommand::Increase,
        }
    }

    pub fn state(&self) -> FluxCommand {
        self.state
    }

    pub fn update(&mut self, reference: f64, estimate: f64) -> FluxCommand {
        let e = reference - estimate;
        if e > self.band {
            self.state = FluxCommand::Increase;
        } else if e < -self.band {
            self.state = FluxCommand::Decrease;
        }
        self.state
    }
}

/// Three-level hysteresis on the torque error, band `band` (see module doc).
#[derive(Clone, Debug)]
pub struct TorqueHysteresis {
    pub band: f64,
    state: TorqueCommand,
}

impl TorqueHysteresis {
    pub fn new(band: f64) -> Self {
        Self {
            band,
            state: TorqueCommand::Hold,
        }
    }

    pub fn state(&self) -> TorqueCommand {
        self.state
    }

    pub fn update(&mut self, reference: f64, estimate: f64) -> TorqueCommand {
        let e = reference - estimate;
        self.state = if e > self.band {
            TorqueCommand::Increase
        } else if e < -self.band {
            TorqueCommand::Decrease
        } else {
            match self.state {
                TorqueCommand::Increase if e <= 0.0 => TorqueCommand::Hold,
                TorqueCommand::Decrease if e >= 0.0 => TorqueCommand::Hold,
                s => s,
            }
        };
        self.state
    }
}

/// Classical DTC switching table. `previous` picks the zero vector (`U0`
/// or `U7`) that needs fewer commutations.
pub fn switching_table(
    sector: usize,
    flux: FluxCommand,
    torque: TorqueCommand,
    previous: SwitchState,
) -> SwitchState {
    let k = sector % 6;
    let step = match (flux, torque) {
        (FluxCommand::Increase, TorqueCommand::Increase) => 1,
        (FluxCommand::Decrease, TorqueCommand::Increase) => 2,
        (FluxCommand::Increase, TorqueCommand::Decrease) => 5,
        (FluxCommand::Decrease, TorqueCommand::Decrease) => 4,
        (_, TorqueCommand::Hold) => {
            return if previous.commutations_to(SwitchState::U0)
                <= previous.commutations_to(SwitchState::U7)
            {
                SwitchState::U0
            } else {
                SwitchState::U7
            };
        }
    };
    VECTORS_BY_ANGLE[(k + step) % 6]
}

/// Ratio of the fundamental flux to the apothem of a hexagonal flux path
/// whose vertices lie on the active vectors (six-step):
/// `ψ₁ = (9/π²) R = 9/(π² cos 30°) · a = 1.0530 a` (`R` circumradius, `a`
/// apothem; the hexagon's fundamental from its sides traversed at constant
/// speed, see the module doc).
pub const HEX_FUNDAMENTAL_PER_APOTHEM: f64 = 1.053_018_7;

/// Side of the hexagonal flux path and its apothem measure: `(m, h)` with
/// `h = max_m ψ·n_m`, `n_m` the unit normal at `30° + m·60°` of the side
/// between the vertices at `m·60°` and `(m+1)·60°`.
pub fn hexagon_side(psi: [f64; 2]) -> (usize, f64) {
    let mut best = (0, f64::NEG_INFINITY);
    for m in 0..6 {
        let a = PI / 6.0 + m as f64 * PI / 3.0;
        let h = psi[0] * a.cos() + psi[1] * a.sin();
        if h > best.1 {
            best = (m, h);
        }
    }
    best
}

/// Switching rule of the hexagonal flux path (Depenbrock's direct self
/// control): on side `m` the vector parallel to the side moves the flux
/// along it (apothem unchanged), the one 60° before it raises the apothem,
/// the one 60° after it lowers it; the sense follows the torque command
/// (increase: counter-clockwise, decrease: clockwise), hold gives the zero
/// vector with the fewer commutations. `flux` is `Some(Increase/Decrease)`
/// outside the apothem band and `None` inside it.
pub fn hexagon_table(
    side: usize,
    flux: Option<FluxCommand>,
    torque: TorqueCommand,
    previous: SwitchState,
) -> SwitchState {
    let m = side % 6;
    let step = match (torque, flux) {
        (TorqueCommand::Hold, _) => {
            return switching_table(0, FluxCommand::Increase, TorqueCommand::Hold, previous);
        }
        (TorqueCommand::Increase, None) => 2,
        (TorqueCommand::Increase, Some(FluxCommand::Increase)) => 1,
        (TorqueCommand::Increase, Some(FluxCommand::Decrease)) => 3,
        (TorqueCommand::Decrease, None) => 5,
        (TorqueCommand::Decrease, Some(FluxCommand::Increase)) => 0,
        (TorqueCommand::Decrease, Some(FluxCommand::Decrease)) => 4,
    };
    VECTORS_BY_ANGLE[(m + step) % 6]
}

/// Voltage-model stator-flux observer (eq. 9), trapezoidal in the current.
#[derive(Clone, Debug)]
pub struct VoltageModelObserver {
    r_s: f64,
    psi: [f64; 2],
    i_prev: [f64; 2],
    primed: bool,
}

impl VoltageModelObserver {
    pub fn new(r_s: f64) -> Self {
        Self {
            r_s,
            psi: [0.0; 2],
            i_prev: [0.0; 2],
            primed: false,
        }
    }

    /// Sets the flux estimate; the next [`Self::update`] only stores the current.
    pub fn reset(&mut self, psi: [f64; 2]) {
        self.psi = psi;
        self.primed = false;
    }

    /// Flux estimate `ψ̂` (αβ, Wb).
    pub fn psi(&self) -> [f64; 2] {
        self.psi
    }

    /// Integrates eq. 9 over the past period of length `ts` during which
    /// `u_applied` was applied, with the new current sample `i`.
    pub fn update(&mut self, u_applied: [f64; 2], i: [f64; 2], ts: f64) -> [f64; 2] {
        if self.primed {
            for j in 0..2 {
                self.psi[j] += ts * (u_applied[j] - self.r_s * 0.5 * (self.i_prev[j] + i[j]));
            }
        }
        self.i_prev = i;
        self.primed = true;
        self.psi
    }

    /// Torque estimate by eq. 10 with current `i`.
    pub fn torque(&self, i: [f64; 2], pole_pairs: f64) -> f64 {
        pole_pairs * (self.psi[0] * i[1] - self.psi[1] * i[0])
    }
}

// ---------------------------------------------------------------------------
// Drive configuration and facade.

/// What feeds the motor(s).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SupplyMode {
    /// Two-level inverter under DTC (non-sinusoidal supply).
    Inverter,
    /// Sinusoidal voltage at the steady-state frequency and amplitude for the
    /// commanded flux and torque (ablation: no supply harmonics).
    IdealSinusoidal,
    /// Motor torque equals the limited torque reference (no electrics).
    IdealTorque,
}

/// Stator-flux path above the base speed (field weakening).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FluxPath {
    /// Circular path of the Takahashi DTC at every speed (the paper's
    /// Fig. 3 controller).
    Circular,
    /// Hexagonal path above the base speed (direct self control,
    /// Depenbrock 1988): the six-step voltage shape of a traction inverter
    /// at its voltage limit; circular below the base speed.
    HexagonalInFieldWeakening,
}

/// What the drive does in a `coast` segment of the speed profile.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CoastingMode {
    /// The inverter keeps switching with zero torque and the flux held at
    /// its reference (ready for traction or braking at once).
    ZeroTorqueFluxHeld,
    /// Pulses blocked: no stator current, no torque.
    PulseBlocking,
}

/// Reference given to the drive at each step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DriveReference {
    /// Expected mechanical rotor speed [rad/s]; the PI speed loop sets the torque.
    Speed(f64),
    /// Torque per motor [N·m] (limited to the envelope).
    Torque(f64),
}

/// Configuration of one inverter with its DTC and one or two motors.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DtcDriveConfig {
    /// Motor equivalent-circuit parameters (both motors alike).
    pub motor: ImParams,
    /// Motor rating (rated point, envelope).
    pub rating: ImRating,
    /// Motors fed in parallel by this inverter: 1 or 2 (Fig. 1: 2 per bogie).
    pub motors_per_inverter: usize,
    /// DC-link voltage `V_dc` \[V\].
    pub dc_link_voltage: f64,
    /// Controller sampling period `T_s` \[s\].
    pub sampling_period: f64,
    /// Rated stator-flux reference `Ψ*` \[Wb\], power-invariant αβ magnitude.
    pub flux_reference: f64,
    /// Flux hysteresis half-band `ΔΨ` \[Wb\].
    pub flux_band: f64,
    /// Torque hysteresis band `ΔT` [N·m].
    pub torque_band: f64,
    /// Voltage limit for field weakening as a fraction of `V_dc/√2` [-], in (0, 2/√3].
    pub voltage_limit_fraction: f64,
    /// Fraction of the stator-flux pull-out torque allowed by the envelope [-], in (0, 1].
    pub breakdown_torque_fraction: f64,
    /// Speed PI proportional gain [N·m·s/rad].
    pub speed_kp: f64,
    /// Speed PI integral gain [N·m/rad].
    pub speed_ki: f64,
    /// Rotor inertia `J` [kg·m²], used only by [`DtcDrive::advance_standalone`].
    pub rotor_inertia: f64,
    /// Supply: inverter with DTC, or an ablation.
    pub supply: SupplyMode,
    /// Flux path in field weakening (`circular` or
    /// `hexagonal_in_field_weakening`).
    pub flux_path: FluxPath,
    /// Coasting (`zero_torque_flux_held` or `pulse_blocking`), used by the
    /// traction-drive element in `coast` segments.
    pub coasting: CoastingMode,
}

impl DtcDriveConfig {
    /// Appendices I–II: 1500 V link, `Ψ* = 2.75 Wb`, `ΔΨ = ±0.01 Wb`,
    /// `ΔT = ±10 N·m`, `J = 6 kg·m²`, one motor per inverter. Chosen where the
    /// paper is silent: `T_s = 25 µs`; `V_lim = V_dc/√2`; 90 % of pull-out;
    /// speed PI for a critically damped loop at 20 rad/s on `J`
    /// (`k_p = 2·20·J`, `k_i = 20²·J`).
    pub fn metro_appendix_ii() -> Self {
        let j = 6.0;
        let wn = 20.0;
        Self {
            motor: ImParams::metro_appendix_ii(),
            rating: ImRating::metro_appendix_ii(),
            motors_per_inverter: 1,
            dc_link_voltage: 1500.0,
            sampling_period: 25e-6,
            flux_reference: 2.75,
            flux_band: 0.01,
            torque_band: 10.0,
            voltage_limit_fraction: 1.0,
            breakdown_torque_fraction: 0.9,
            speed_kp: 2.0 * wn * j,
            speed_ki: wn * wn * j,
            rotor_inertia: j,
            supply: SupplyMode::Inverter,
            flux_path: FluxPath::Circular,
            coasting: CoastingMode::PulseBlocking,
        }
    }

    fn validate(&self) -> Result<(), DtcError> {
        self.motor.validate()?;
        self.rating.validate()?;
        let pos = |p: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(p, format!("must be finite and > 0, got {v}")))
            }
        };
        let nonneg = |p: &'static str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(bad(p, format!("must be finite and >= 0, got {v}")))
            }
        };
        if !(1..=2).contains(&self.motors_per_inverter) {
            return Err(bad(
                "motors_per_inverter",
                format!("must be 1 or 2, got {}", self.motors_per_inverter),
            ));
        }
        pos("dc_link_voltage", self.dc_link_voltage)?;
        pos("sampling_period", self.sampling_period)?;
        if self.sampling_period > 1e-3 {
            return Err(bad(
                "sampling_period",
                format!(
                    "{} s is too long for hysteresis DTC; use at most 1e-3 s (typically 25e-6 to 50e-6)",
                    self.sampling_period
                ),
            ));
        }
        pos("flux_reference", self.flux_reference)?;
        nonneg("flux_band", self.flux_band)?;
        if self.flux_band >= 0.5 * self.flux_reference {
            return Err(bad(
                "flux_band",
                format!(
                    "{} Wb must be below half the flux reference {} Wb",
                    self.flux_band, self.flux_reference
                ),
            ));
        }
        nonneg("torque_band", self.torque_band)?;
        pos("voltage_limit_fraction", self.voltage_limit_fraction)?;
        if self.voltage_limit_fraction > 2.0 / 3f64.sqrt() {
            return Err(bad(
                "voltage_limit_fraction",
                format!(
                    "{} exceeds the hexagon vertex 2/√3 = 1.1547",
                    self.voltage_limit_fraction
                ),
            ));
        }
        pos("breakdown_torque_fraction", self.breakdown_torque_fraction)?;
        if self.breakdown_torque_fraction > 1.0 {
            return Err(bad(
                "breakdown_torque_fraction",
                format!("must be <= 1, got {}", self.breakdown_torque_fraction),
            ));
        }
        nonneg("speed_kp", self.speed_kp)?;
        nonneg("speed_ki", self.speed_ki)?;
        pos("rotor_inertia", self.rotor_inertia)?;
        Ok(())
    }
}

/// One motor's result over a mechanical step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImMotorStep {
    /// Mechanical rotor speed used over the step (end value in standalone mode) [rad/s].
    pub omega_m: f64,
    /// Electromagnetic torque averaged over the step [N·m].
    pub torque_avg: f64,
    /// Electromagnetic torque at the end of the step [N·m].
    pub torque_end: f64,
    /// Stator current at the end (αβ, power-invariant) \[A\].
    pub i_s: [f64; 2],
    /// Stator phase currents at the end \[A\].
    pub i_abc: [f64; 3],
    /// Stator flux at the end (αβ) \[Wb\].
    pub psi_s: [f64; 2],
    /// Rotor flux at the end (αβ) \[Wb\].
    pub psi_r: [f64; 2],
}

/// Result of [`DtcDrive::advance`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImDriveStep {
    /// Per motor; only the first `n_motors` entries are meaningful.
    pub motors: [ImMotorStep; 2],
    pub n_motors: usize,
    /// Drive time at the end of the step \[s\].
    pub time: f64,
    /// Torque reference per motor at the last controller sample [N·m].
    pub torque_reference: f64,
    /// Torque estimate (eq. 10) at the last sample [N·m] (ablations: mean machine torque).
    pub torque_estimate: f64,
    /// Stator-flux reference at the last sample \[Wb\].
    pub flux_reference: f64,
    /// Stator-flux magnitude estimate at the last sample \[Wb\].
    pub flux_estimate: f64,
    /// Switch state at the end of the step (`None` for the ablations).
    pub switch_state: Option<SwitchState>,
    /// Phase-leg commutations during the step.
    pub commutations: u32,
}

impl ImDriveStep {
    /// The meaningful per-motor entries.
    pub fn motors(&self) -> &[ImMotorStep] {
        &self.motors[..self.n_motors]
    }
}

/// One inverter with DTC (or an ablation supply) feeding one or two motors.
#[derive(Clone, Debug)]
pub struct DtcDrive {
    cfg: DtcDriveConfig,
    machines: Vec<InductionMachine>,
    rated: RatedPoint,
    base_speed: f64,
    voltage_limit: f64,
    /// Apothem half-band of the hexagonal flux path \[Wb\]: `ΔΨ`, but at
    /// least one sample's flux travel `T_s √(2/3) V_dc` (a corner is passed
    /// by up to that much between samples, and a narrower band chatters
    /// between the raising and lowering vectors, half the tangential speed
    /// each).
    hex_flux_band: f64,
    np: f64,
    observer: VoltageModelObserver,
    flux_cmp: FluxHysteresis,
    torque_cmp: TorqueHysteresis,
    speed_pi: Pi,
    switch: SwitchState,
    u_applied: [f64; 2],
    // Ideal sinusoidal supply: phasor (ψ_s-aligned frame), frequency, angle.
    u_phasor: [f64; 2],
    omega_e: f64,
    theta_e: f64,
    to_sample: f64,
    time: f64,
    initialized: bool,
    torque_ref: f64,
    torque_est: f64,
    flux_ref: f64,
    flux_est: f64,
    commutations_total: u64,
    omega_standalone: [f64; 2],
}

const EPS: f64 = 1e-9;

impl DtcDrive {
    pub fn new(cfg: &DtcDriveConfig) -> Result<Self, DtcError> {
        cfg.validate()?;
        let rated = rated_point(&cfg.motor, &cfg.rating)?;
        let np = f64::from(cfg.motor.pole_pairs);
        let voltage_limit = cfg.voltage_limit_fraction * cfg.dc_link_voltage / 2f64.sqrt();
        let t_bd = breakdown_torque(&cfg.motor, cfg.flux_reference);
        if rated.torque > cfg.breakdown_torque_fraction * t_bd {
            return Err(bad(
                "flux_reference",
                format!(
                    "rated torque {:.1} N·m exceeds {} of the pull-out torque {:.1} N·m at {} Wb; raise the flux reference",
                    rated.torque, cfg.breakdown_torque_fraction, t_bd, cfg.flux_reference
                ),
            ));
        }
        let omega_max = cfg.rating.max_speed_rpm * PI / 30.0;
        let volt = |w: f64| -> Result<f64, DtcError> {
            Ok(
                stator_flux_steady_state(&cfg.motor, cfg.flux_reference, rated.torque, w)?
                    .voltage(),
            )
        };
        if volt(0.0)? >= voltage_limit {
            return Err(bad(
                "dc_link_voltage",
                format!(
                    "voltage limit {voltage_limit:.1} V cannot drive rated torque at standstill; raise dc_link_voltage or voltage_limit_fraction"
                ),
            ));
        }
        let base_speed = if volt(omega_max)? <= voltage_limit {
            omega_max
        } else {
            let (mut lo, mut hi) = (0.0, omega_max);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if volt(mid)? < voltage_limit {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        let machines = (0..cfg.motors_per_inverter)
            .map(|_| InductionMachine::new(&cfg.motor))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            cfg: cfg.clone(),
            machines,
            rated,
            base_speed,
            voltage_limit,
            hex_flux_band: cfg
                .flux_band
                .max(cfg.sampling_period * (2.0f64 / 3.0).sqrt() * cfg.dc_link_voltage),
            np,
            observer: VoltageModelObserver::new(cfg.motor.r_s),
            flux_cmp: FluxHysteresis::new(cfg.flux_band),
            torque_cmp: TorqueHysteresis::new(cfg.torque_band),
            speed_pi: Pi::new(cfg.speed_kp, cfg.speed_ki, -rated.torque, rated.torque),
            switch: SwitchState::U0,
            u_applied: [0.0; 2],
            u_phasor: [0.0; 2],
            omega_e: 0.0,
            theta_e: 0.0,
            to_sample: 0.0,
            time: 0.0,
            initialized: false,
            torque_ref: 0.0,
            torque_est: 0.0,
            flux_ref: cfg.flux_reference,
            flux_est: 0.0,
            commutations_total: 0,
            omega_standalone: [0.0; 2],
        })
    }

    pub fn config(&self) -> &DtcDriveConfig {
        &self.cfg
    }

    /// Rated point from the equivalent circuit.
    pub fn rated_point(&self) -> &RatedPoint {
        &self.rated
    }

    /// Base speed (start of field weakening) [rad/s, mechanical].
    pub fn base_speed(&self) -> f64 {
        self.base_speed
    }

    /// Voltage limit `V_lim` used for field weakening \[V\] (power-invariant αβ).
    pub fn voltage_limit(&self) -> f64 {
        self.voltage_limit
    }

    /// Drive time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Machines (read-only), one or two.
    pub fn machines(&self) -> &[InductionMachine] {
        &self.machines
    }

    /// Phase-leg commutations since construction.
    pub fn commutations_total(&self) -> u64 {
        self.commutations_total
    }

    /// Average device switching frequency since construction \[Hz\]: leg
    /// commutations per leg per second divided by two (one on and one off
    /// per switching period).
    pub fn average_switching_frequency(&self) -> f64 {
        if self.time > 0.0 {
            self.commutations_total as f64 / (3.0 * 2.0 * self.time)
        } else {
            0.0
        }
    }

    /// Stator-flux reference at mechanical speed `omega_m` \[Wb\].
    pub fn flux_reference_at(&self, omega_m: f64) -> f64 {
        let w = omega_m.abs();
        if w <= self.base_speed {
            self.cfg.flux_reference
        } else {
            self.cfg.flux_reference * self.base_speed / w
        }
    }

    /// Torque limit of the rating envelope at `omega_m` [N·m] (≥ 0).
    pub fn torque_limit(&self, omega_m: f64) -> f64 {
        let w = omega_m.abs();
        let p = self.cfg.rating.power;
        let t_cp = if w > 0.0 { p / w } else { f64::INFINITY };
        let t_bd = self.cfg.breakdown_torque_fraction
            * breakdown_torque(&self.cfg.motor, self.flux_reference_at(w));
        self.rated.torque.min(t_cp).min(t_bd)
    }

    /// Sets the rotor speed(s) integrated by [`Self::advance_standalone`] [rad/s].
    pub fn set_rotor_speed(&mut self, omega_m: f64) {
        self.omega_standalone = [omega_m; 2];
    }

    /// Advances by one mechanical step `dt` \[s\] at rotor speed `omega_m`
    /// [rad/s] (both motors when two are fed), possibly over several
    /// controller periods.
    pub fn advance(
        &mut self,
        dt: f64,
        omega_m: f64,
        reference: DriveReference,
    ) -> Result<ImDriveStep, DtcError> {
        self.advance_motors(dt, [omega_m; 2], reference)
    }

    /// As [`Self::advance`] with one rotor speed per motor (the second is
    /// ignored for a single-motor drive).
    pub fn advance_motors(
        &mut self,
        dt: f64,
        omega_m: [f64; 2],
        reference: DriveReference,
    ) -> Result<ImDriveStep, DtcError> {
        self.check_inputs(dt, &omega_m, reference)?;
        Ok(self.run(dt, omega_m, reference, None))
    }

    /// Standalone mechanics (eq. 2, `J dω_m/dt = T_e − T_L` per motor): the
    /// drive integrates the rotor speed itself, once per controller period,
    /// with load torque `load_torque` [N·m] on each motor.
    pub fn advance_standalone(
        &mut self,
        dt: f64,
        load_torque: f64,
        reference: DriveReference,
    ) -> Result<ImDriveStep, DtcError> {
        if !load_torque.is_finite() {
            return Err(DtcError::InvalidInput {
                what: "load_torque",
                msg: format!("must be finite, got {load_torque}"),
            });
        }
        let w = self.omega_standalone;
        self.check_inputs(dt, &w, reference)?;
        Ok(self.run(dt, w, reference, Some(load_torque)))
    }

    fn check_inputs(
        &self,
        dt: f64,
        omega_m: &[f64; 2],
        reference: DriveReference,
    ) -> Result<(), DtcError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(DtcError::InvalidInput {
                what: "dt",
                msg: format!("must be finite and > 0, got {dt}"),
            });
        }
        if omega_m.iter().any(|w| !w.is_finite()) {
            return Err(DtcError::InvalidInput {
                what: "omega_m",
                msg: format!("must be finite, got {omega_m:?}"),
            });
        }
        let r = match reference {
            DriveReference::Speed(v) | DriveReference::Torque(v) => v,
        };
        if !r.is_finite() {
            return Err(DtcError::InvalidInput {
                what: "reference",
                msg: format!("must be finite, got {r}"),
            });
        }
        Ok(())
    }

    fn n(&self) -> usize {
        self.machines.len()
    }

    fn mean_speed(&self, omega: &[f64; 2]) -> f64 {
        omega[..self.n()].iter().sum::<f64>() / self.n() as f64
    }

    fn mean_current(&self) -> [f64; 2] {
        let n = self.n() as f64;
        let mut i = [0.0; 2];
        for m in &self.machines {
            let im = m.stator_current();
            i[0] += im[0] / n;
            i[1] += im[1] / n;
        }
        i
    }

    fn initialize(&mut self, omega: &[f64; 2]) {
        let psi = self.flux_reference_at(self.mean_speed(omega));
        for m in &mut self.machines {
            m.magnetize(psi);
        }
        self.observer.reset(self.machines[0].psi_s());
        self.theta_e = 0.0;
        self.to_sample = 0.0;
        self.initialized = true;
    }

    /// One controller sample at the present time.
    fn sample(&mut self, omega: &[f64; 2], reference: DriveReference) -> u32 {
        let ts = self.cfg.sampling_period;
        let w = self.mean_speed(omega);
        let i = self.mean_current();
        let t_lim = self.torque_limit(w);
        self.torque_ref = match reference {
            DriveReference::Speed(w_ref) => {
                self.speed_pi.min = -t_lim;
                self.speed_pi.max = t_lim;
                self.speed_pi.update(w_ref - w, ts)
            }
            DriveReference::Torque(t) => t.clamp(-t_lim, t_lim),
        };
        self.flux_ref = self.flux_reference_at(w);
        match self.cfg.supply {
            SupplyMode::Inverter => {
                let psi = self.observer.update(self.u_applied, i, ts);
                self.torque_est = self.observer.torque(i, self.np);
                self.flux_est = psi[0].hypot(psi[1]);
                let hexagonal = self.cfg.flux_path == FluxPath::HexagonalInFieldWeakening
                    && w.abs() > self.base_speed;
                let next = if hexagonal {
                    // Apothem reference for the fundamental flux Ψ*(ω).
                    let (side, h) = hexagon_side(psi);
                    let a_ref = self.flux_ref / HEX_FUNDAMENTAL_PER_APOTHEM;
                    let band = self.hex_flux_band;
                    let fc = if h < a_ref - band {
                        Some(FluxCommand::Increase)
                    } else if h > a_ref + band {
                        Some(FluxCommand::Decrease)
                    } else {
                        None
                    };
                    // Two-level torque control as in direct self control:
                    // the active vector in the sense of rotation or a zero
                    // vector (reversing the flux would fight the hexagon's
                    // own 6 f1 ripple, which exceeds the band).
                    let tc = match (
                        self.torque_cmp.update(self.torque_ref, self.torque_est),
                        w > 0.0,
                    ) {
                        (TorqueCommand::Decrease, true) | (TorqueCommand::Increase, false) => {
                            TorqueCommand::Hold
                        }
                        (c, _) => c,
                    };
                    hexagon_table(side, fc, tc, self.switch)
                } else {
                    let fc = self.flux_cmp.update(self.flux_ref, self.flux_est);
                    let tc = self.torque_cmp.update(self.torque_ref, self.torque_est);
                    switching_table(sector(psi), fc, tc, self.switch)
                };
                let c = self.switch.commutations_to(next);
                self.switch = next;
                self.u_applied = inverter_voltage(next, self.cfg.dc_link_voltage);
                c
            }
            SupplyMode::IdealSinusoidal => {
                let t_max = 0.999 * breakdown_torque(&self.cfg.motor, self.flux_ref);
                let t = self.torque_ref.clamp(-t_max, t_max);
                // Feasible by construction (|t| < T_bd, flux > 0).
                if let Ok(ss) = stator_flux_steady_state(&self.cfg.motor, self.flux_ref, t, w) {
                    self.u_phasor = ss.u_s;
                    self.omega_e = ss.omega_e;
                }
                self.record_machine_estimates();
                0
            }
            SupplyMode::IdealTorque => {
                self.torque_est = self.torque_ref;
                self.flux_est = self.flux_ref;
                0
            }
        }
    }

    fn record_machine_estimates(&mut self) {
        let n = self.n() as f64;
        let mut t = 0.0;
        let mut psi = [0.0; 2];
        for m in &self.machines {
            t += m.torque() / n;
            let p = m.psi_s();
            psi[0] += p[0] / n;
            psi[1] += p[1] / n;
        }
        self.torque_est = t;
        self.flux_est = psi[0].hypot(psi[1]);
    }

    /// Integrates all machines over `h` at speeds `omega`; returns the
    /// per-motor mean torques over `h`.
    fn integrate(&mut self, h: f64, omega: &[f64; 2]) -> [f64; 2] {
        let mut out = [0.0; 2];
        match self.cfg.supply {
            SupplyMode::Inverter => {
                let u = self.u_applied;
                for (k, m) in self.machines.iter_mut().enumerate() {
                    out[k] = m.advance_constant_voltage(u, omega[k], h);
                }
            }
            SupplyMode::IdealSinusoidal => {
                let u0 =
                    C::new(self.u_phasor[0], self.u_phasor[1]) * C::from_polar(1.0, self.theta_e);
                for (k, m) in self.machines.iter_mut().enumerate() {
                    out[k] = m.advance_sinusoidal([u0.re, u0.im], self.omega_e, omega[k], h);
                }
                self.theta_e = (self.theta_e + self.omega_e * h).rem_euclid(2.0 * PI);
            }
            SupplyMode::IdealTorque => {
                out = [self.torque_ref; 2];
            }
        }
        out
    }

    fn run(
        &mut self,
        dt: f64,
        mut omega: [f64; 2],
        reference: DriveReference,
        load: Option<f64>,
    ) -> ImDriveStep {
        if self.n() == 1 {
            omega[1] = omega[0];
        }
        if !self.initialized {
            self.initialize(&omega);
        }
        let ts = self.cfg.sampling_period;
        let tol = EPS * ts;
        let mut rem = dt;
        let mut torque_int = [0.0; 2];
        let mut commutations = 0u32;
        loop {
            if rem <= tol {
                break;
            }
            if self.to_sample <= tol {
                commutations += self.sample(&omega, reference);
                self.to_sample = ts;
            }
            let h = if (self.to_sample - rem).abs() <= tol {
                self.to_sample
            } else {
                self.to_sample.min(rem)
            };
            let avg = self.integrate(h, &omega);
            for k in 0..2 {
                torque_int[k] += avg[k] * h;
            }
            if let Some(tl) = load {
                for (k, w) in omega.iter_mut().enumerate().take(self.n()) {
                    *w += h * (avg[k] - tl) / self.cfg.rotor_inertia;
                }
                if self.n() == 1 {
                    omega[1] = omega[0];
                }
            }
            rem -= h;
            self.to_sample -= h;
            self.time += h;
        }
        if load.is_some() {
            self.omega_standalone = omega;
        }
        self.commutations_total += u64::from(commutations);
        let ideal_torque = self.cfg.supply == SupplyMode::IdealTorque;
        let mut motors = [ImMotorStep::default(); 2];
        for (k, m) in self.machines.iter().enumerate() {
            motors[k] = ImMotorStep {
                omega_m: omega[k],
                torque_avg: torque_int[k] / dt,
                torque_end: if ideal_torque {
                    self.torque_ref
                } else {
                    m.torque()
                },
                i_s: m.stator_current(),
                i_abc: m.phase_currents(),
                psi_s: m.psi_s(),
                psi_r: m.psi_r(),
            };
        }
        ImDriveStep {
            motors,
            n_motors: self.n(),
            time: self.time,
            torque_reference: self.torque_ref,
            torque_estimate: self.torque_est,
            flux_reference: self.flux_ref,
            flux_estimate: self.flux_est,
            switch_state: (self.cfg.supply == SupplyMode::Inverter).then_some(self.switch),
            commutations,
        }
    }
}

/// Benchmark helper: 1 s of one DTC drive (preset, one motor) at 2360 rpm,
/// 190 kW constant-power torque reference (limited by the envelope), in
/// mechanical steps of 100 µs (Appendix I). Returns the mean torque [N·m].
pub fn benchmark_dtc_one_second_2360rpm() -> f64 {
    let cfg = DtcDriveConfig::metro_appendix_ii();
    let mut drive = DtcDrive::new(&cfg).expect("preset is valid");
    let w = 2360.0 * PI / 30.0;
    let t_ref = cfg.rating.power / w;
    let dt = 1e-4;
    let n = 10_000;
    let mut acc = 0.0;
    for _ in 0..n {
        let s = drive
            .advance(dt, w, DriveReference::Torque(t_ref))
            .expect("valid inputs");
        acc += s.motors[0].torque_avg;
    }
    acc / n as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rpm(n: f64) -> f64 {
        n * PI / 30.0
    }

    /// Samples of one constant-speed run, one entry per controller period.
    struct Run {
        /// True torque averaged over each period (motor 0) [N·m].
        torque_avg: Vec<f64>,
        /// Torque and flux estimates at each sample.
        t_est: Vec<f64>,
        psi_est: Vec<f64>,
        /// Largest |true − estimated| at the samples.
        psi_obs_err: f64,
        t_obs_err: f64,
        /// Stator frequency from the unwrapped stator-flux angle \[Hz\].
        f1: f64,
        zero_fraction: f64,
        switching_frequency: f64,
        max_psi_s: f64,
        max_psi_r: f64,
        max_i_s: f64,
        max_i_r: f64,
        flux_ref: f64,
        torque_ref: f64,
    }

    fn norm(v: [f64; 2]) -> f64 {
        v[0].hypot(v[1])
    }

    fn run_constant_speed(
        cfg: &DtcDriveConfig,
        speed_rpm: f64,
        t_ref: f64,
        settle: usize,
        n: usize,
    ) -> Run {
        let mut d = DtcDrive::new(cfg).unwrap();
        let w = rpm(speed_rpm);
        let ts = cfg.sampling_period;
        let mut r = Run {
            torque_avg: Vec::with_capacity(n),
            t_est: Vec::with_capacity(n),
            psi_est: Vec::with_capacity(n),
            psi_obs_err: 0.0,
            t_obs_err: 0.0,
            f1: 0.0,
            zero_fraction: 0.0,
            switching_frequency: 0.0,
            max_psi_s: 0.0,
            max_psi_r: 0.0,
            max_i_s: 0.0,
            max_i_r: 0.0,
            flux_ref: 0.0,
            torque_ref: 0.0,
        };
        let mut prev: Option<([f64; 2], f64)> = None;
        let mut angle = 0.0;
        let mut unwrapped = 0.0;
        let mut zeros = 0usize;
        let mut comm = 0u64;
        for k in 0..settle + n {
            // dt = T_s: one controller sample at the start of every step.
            let s = d.advance(ts, w, DriveReference::Torque(t_ref)).unwrap();
            let m = &d.machines()[0];
            if k >= settle {
                // Estimates belong to the sample at the step start, i.e. to the
                // true state at the end of the previous step.
                if let Some((psi_prev, t_prev)) = prev {
                    let pe = d.observer.psi();
                    r.psi_obs_err = r
                        .psi_obs_err
                        .max((pe[0] - psi_prev[0]).hypot(pe[1] - psi_prev[1]));
                    r.t_obs_err = r.t_obs_err.max((s.torque_estimate - t_prev).abs());
                }
                r.torque_avg.push(s.motors[0].torque_avg);
                r.t_est.push(s.torque_estimate);
                r.psi_est.push(s.flux_estimate);
                if s.switch_state.is_some_and(|x| x.is_zero()) {
                    zeros += 1;
                }
                comm += u64::from(s.commutations);
                let a = s.motors[0].psi_s[1].atan2(s.motors[0].psi_s[0]);
                if k > settle {
                    unwrapped += (a - angle + PI).rem_euclid(2.0 * PI) - PI;
                }
                angle = a;
                r.max_psi_s = r.max_psi_s.max(norm(m.psi_s()));
                r.max_psi_r = r.max_psi_r.max(norm(m.psi_r()));
                r.max_i_s = r.max_i_s.max(norm(m.stator_current()));
                r.max_i_r = r.max_i_r.max(norm(m.rotor_current()));
                r.flux_ref = s.flux_reference;
                r.torque_ref = s.torque_reference;
            }
            prev = Some((s.motors[0].psi_s, s.motors[0].torque_end));
        }
        r.f1 = unwrapped / (2.0 * PI * (n - 1) as f64 * ts);
        r.zero_fraction = zeros as f64 / n as f64;
        r.switching_frequency = comm as f64 / (6.0 * n as f64 * ts);
        r
    }

    /// Largest change of the flux-magnitude estimate and of the torque in one
    /// sampling period, from the machine equations:
    /// `|Δψ̂| ≤ T_s (U + R_s I_s)` with `U = √(2/3) V_dc` (eq. 9, trapezoid), and
    /// `|dT/dt| ≤ n_p [ |dψ_s/dt| |i_s| + |ψ_s| |di_s/dt| ]` with
    /// `|dψ_s/dt| ≤ U + R_s I_s`,
    /// `|di_s/dt| ≤ (U + R_s I_s + (L_m/L_r)(R_r I_r + ω_r Ψ_r)) / (σ L_s)`,
    /// every magnitude taken at its largest over the run.
    fn one_period_bounds(cfg: &DtcDriveConfig, r: &Run, omega_m: f64) -> (f64, f64) {
        let p = &cfg.motor;
        let ts = cfg.sampling_period;
        let u = (2.0f64 / 3.0).sqrt() * cfg.dc_link_voltage;
        let np = f64::from(p.pole_pairs);
        let dpsi = u + p.r_s * r.max_i_s;
        let di = (dpsi + p.l_m / p.l_r() * (p.r_r * r.max_i_r + np * omega_m.abs() * r.max_psi_r))
            / (p.sigma() * p.l_s());
        let dtdt = np * (dpsi * r.max_i_s + r.max_psi_s * di);
        (ts * dpsi, ts * dtdt)
    }

    fn check_bands(speed_rpm: f64, t_ref: f64) -> Run {
        let cfg = DtcDriveConfig::metro_appendix_ii();
        let r = run_constant_speed(&cfg, speed_rpm, t_ref, 8000, 16000);
        let (dpsi, dt) = one_period_bounds(&cfg, &r, rpm(speed_rpm));
        let (psi_lo, psi_hi) = r
            .psi_est
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let (t_lo, t_hi) = r
            .t_est
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let mean = r.torque_avg.iter().sum::<f64>() / r.torque_avg.len() as f64;
        eprintln!(
            "{speed_rpm} rpm, T* {t_ref}: flux ref {:.4} Wb, est in [{psi_lo:.4}, {psi_hi:.4}], \
             bound ±{:.4}; torque est in [{t_lo:.1}, {t_hi:.1}], bound ±{:.1}; mean {mean:.2}; \
             observer err {:.1e} Wb / {:.1e} N·m; f1 {:.2} Hz; f_sw {:.0} Hz; zero vectors {:.3}",
            r.flux_ref,
            cfg.flux_band + dpsi,
            cfg.torque_band + dt,
            r.psi_obs_err,
            r.t_obs_err,
            r.f1,
            r.switching_frequency,
            r.zero_fraction
        );
        assert_eq!(r.torque_ref, t_ref);
        assert!(psi_lo >= r.flux_ref - cfg.flux_band - dpsi, "{psi_lo}");
        assert!(psi_hi <= r.flux_ref + cfg.flux_band + dpsi, "{psi_hi}");
        assert!(t_lo >= t_ref - cfg.torque_band - dt, "{t_lo}");
        assert!(t_hi <= t_ref + cfg.torque_band + dt, "{t_hi}");
        // The classical comparator leaves zero vectors once e ≤ 0, so the
        // sampled torque never exceeds T* by more than one period's rise and
        // never falls below T* − ΔT by more than one period's fall: the mean
        // lies in [T* − ΔT − δT, T* + δT].
        assert!(
            mean >= t_ref - cfg.torque_band - dt && mean <= t_ref + dt,
            "{mean}"
        );
        // Observer (eq. 9, trapezoid) against the true stator flux: the only
        // error is the trapezoid rule on R_s i over T_s.
        assert!(r.psi_obs_err < 1e-4, "{}", r.psi_obs_err);
        assert!(r.t_obs_err < 0.05, "{}", r.t_obs_err);
        r
    }

    #[test]
    fn steady_state_bands_below_base_speed() {
        let r = check_bands(900.0, 500.0);
        assert_eq!(r.flux_ref, 2.75);
    }

    /// Regenerative braking and reverse running use the same table and bands.
    #[test]
    fn steady_state_bands_braking_and_reverse() {
        check_bands(1500.0, -500.0);
        check_bands(-900.0, -500.0);
    }

    #[test]
    fn steady_state_bands_in_field_weakening() {
        let r = check_bands(2360.0, 600.0);
        assert!(r.flux_ref < 2.75);
    }

    /// Hann-windowed one-sided amplitude spectrum (4|X_k|/N) of `x` minus
    /// its mean: the signal toolkit's, one segment over the whole record.
    fn amplitude_spectrum(x: &[f64]) -> Vec<f64> {
        use crate::signal::psd::{WelchConfig, amplitude_spectrum};
        amplitude_spectrum(x, 1.0, &WelchConfig::hann(x.len()))
            .expect("valid record")
            .amplitude
    }

    /// Detection criterion for electrical order `h` at stator frequency `f1`
    /// ([`crate::signal::psd::line_and_background`] with the order spacing
    /// f1): returns (peak, background).
    fn order_line(amp: &[f64], df: f64, f1: f64, h: f64) -> (f64, f64) {
        crate::signal::psd::line_and_background(amp, df, h * f1, f1).expect("order in band")
    }

    #[test]
    fn amplitude_spectrum_matches_naive_dft() {
        let n = 240;
        let x: Vec<f64> = (0..n)
            .map(|i| 3.0 + 2.0 * (2.0 * PI * 12.0 * i as f64 / n as f64 + 0.3).cos())
            .collect();
        let amp = amplitude_spectrum(&x);
        // Naive DFT reference at every bin.
        for (k, &a) in amp.iter().enumerate() {
            let mut acc = C::new(0.0, 0.0);
            for (i, &v) in x.iter().enumerate() {
                let w = 0.5 - 0.5 * (2.0 * PI * i as f64 / n as f64).cos();
                acc += (v - 3.0) * w * C::from_polar(1.0, -2.0 * PI * (k * i) as f64 / n as f64);
            }
            assert!((a - 4.0 * acc.norm() / n as f64).abs() < 1e-9);
        }
        // A bin-centred sinusoid reads its amplitude.
        assert!((amp[12] - 2.0).abs() < 1e-9);
    }

    /// Torque spectrum at constant speed: 6th and 12th electrical orders.
    /// Record: 2^17 periods (3.3 s, 0.31 Hz bins) after 0.2 s settling, torque
    /// averaged over each period. Detected when peak ≥ 10 × background (20 dB)
    /// and peak ≥ 0.1 N·m (see [`order_line`]). The sinusoidal-supply ablation
    /// at the same point has no line above 1e-3 N·m at either order.
    #[test]
    fn torque_spectrum_has_6th_and_12th_orders() {
        let n = 1 << 17;
        for (speed, t_ref) in [(2360.0, 600.0), (900.0, 500.0)] {
            let cfg = DtcDriveConfig::metro_appendix_ii();
            let r = run_constant_speed(&cfg, speed, t_ref, 8000, n);
            let amp = amplitude_spectrum(&r.torque_avg);
            let df = 1.0 / (n as f64 * cfg.sampling_period);
            let mut report = String::new();
            for h in [1.0, 5.0, 6.0, 7.0, 12.0, 18.0] {
                let (pk, bg) = order_line(&amp, df, r.f1, h);
                report += &format!(" h{h}: {pk:.3} N·m ({:.1}x)", pk / bg);
                if h == 6.0 || h == 12.0 {
                    assert!(
                        pk >= 10.0 * bg && pk >= 0.1,
                        "{speed} rpm order {h}: {pk} vs {bg}"
                    );
                }
            }
            eprintln!(
                "{speed} rpm, T* {t_ref}: f1 {:.3} Hz, 6 f1 = {:.1} Hz, 12 f1 = {:.1} Hz;{report}",
                r.f1,
                6.0 * r.f1,
                12.0 * r.f1
            );
            // Ablation: sinusoidal supply, same point.
            let mut ideal = cfg.clone();
            ideal.supply = SupplyMode::IdealSinusoidal;
            let ri = run_constant_speed(&ideal, speed, t_ref, 16000, 1 << 14);
            let amp_i = amplitude_spectrum(&ri.torque_avg);
            let dfi = 1.0 / ((1 << 14) as f64 * cfg.sampling_period);
            for h in [6.0, 12.0] {
                let (pk, _) = order_line(&amp_i, dfi, ri.f1, h);
                assert!(pk < 1e-3, "ideal supply order {h}: {pk}");
            }
        }
    }

    #[test]
    fn switch_states_follow_the_paper_bit_order() {
        let vdc = 1500.0;
        let u = (2.0f64 / 3.0).sqrt() * vdc;
        // U4 = 100: phase a on the positive rail, vector along +α.
        assert_eq!(SwitchState::U4.phases(), [true, false, false]);
        assert_eq!(
            SwitchState::from_phases([false, true, true]),
            SwitchState::U3
        );
        let v4 = inverter_voltage(SwitchState::U4, vdc);
        assert!((v4[0] - u).abs() < 1e-9 && v4[1].abs() < 1e-9);
        for (k, s) in VECTORS_BY_ANGLE.iter().enumerate() {
            let v = inverter_voltage(*s, vdc);
            let ang = (k as f64) * PI / 3.0;
            assert!((v[0] - u * ang.cos()).abs() < 1e-9 && (v[1] - u * ang.sin()).abs() < 1e-9);
            // Neighbours by angle differ in one leg.
            assert_eq!(s.commutations_to(VECTORS_BY_ANGLE[(k + 1) % 6]), 1);
            // Phase voltages to the star point sum to zero.
            let ph = phase_voltages(*s, vdc);
            assert!((ph[0] + ph[1] + ph[2]).abs() < 1e-9);
        }
        for z in [SwitchState::U0, SwitchState::U7] {
            assert!(z.is_zero());
            assert_eq!(inverter_voltage(z, vdc), [0.0, 0.0]);
        }
        assert!(SwitchState::from_code(8).is_none());
        assert_eq!(SwitchState::from_code(5), Some(SwitchState::U5));
    }

    #[test]
    fn sectors_are_sixty_degrees_centred_on_the_vectors() {
        for k in 0..6 {
            for off_deg in [-29.9, 0.0, 29.9] {
                let a = (k as f64 * 60.0 + off_deg).to_radians();
                assert_eq!(sector([a.cos(), a.sin()]), k, "k {k} off {off_deg}");
            }
        }
    }

    /// For every sector and flux angle within ±25° of the sector centre, the
    /// chosen vector moves the flux magnitude (radial component) and the flux
    /// angle (tangential component, i.e. torque) in the commanded directions.
    #[test]
    fn switching_table_moves_flux_and_torque_as_commanded() {
        use FluxCommand as F;
        use TorqueCommand as T;
        for k in 0..6 {
            for off_deg in [-25.0, 0.0, 25.0] {
                let a = (k as f64 * 60.0 + off_deg).to_radians();
                let psi = [a.cos(), a.sin()];
                for (f, t) in [
                    (F::Increase, T::Increase),
                    (F::Decrease, T::Increase),
                    (F::Increase, T::Decrease),
                    (F::Decrease, T::Decrease),
                ] {
                    let v =
                        inverter_voltage(switching_table(sector(psi), f, t, SwitchState::U0), 1.0);
                    let radial = v[0] * psi[0] + v[1] * psi[1];
                    let tangential = psi[0] * v[1] - psi[1] * v[0];
                    assert_eq!(radial > 0.0, f == F::Increase, "k {k} {f:?} {t:?}");
                    assert_eq!(tangential > 0.0, t == T::Increase, "k {k} {f:?} {t:?}");
                }
                // Hold: the zero vector with the fewer commutations.
                assert_eq!(
                    switching_table(k, F::Increase, T::Hold, SwitchState::U6),
                    SwitchState::U7
                );
                assert_eq!(
                    switching_table(k, F::Decrease, T::Hold, SwitchState::U4),
                    SwitchState::U0
                );
            }
        }
    }

    #[test]
    fn hysteresis_comparators() {
        let mut f = FluxHysteresis::new(0.01);
        assert_eq!(f.update(2.75, 2.70), FluxCommand::Increase);
        assert_eq!(f.update(2.75, 2.755), FluxCommand::Increase); // inside: hold
        assert_eq!(f.update(2.75, 2.761), FluxCommand::Decrease);
        assert_eq!(f.update(2.75, 2.745), FluxCommand::Decrease);
        assert_eq!(f.update(2.75, 2.739), FluxCommand::Increase);
        let mut t = TorqueHysteresis::new(10.0);
        assert_eq!(t.update(500.0, 500.0), TorqueCommand::Hold);
        assert_eq!(t.update(500.0, 489.0), TorqueCommand::Increase);
        assert_eq!(t.update(500.0, 495.0), TorqueCommand::Increase);
        assert_eq!(t.update(500.0, 500.5), TorqueCommand::Hold);
        assert_eq!(t.update(500.0, 505.0), TorqueCommand::Hold);
        assert_eq!(t.update(500.0, 511.0), TorqueCommand::Decrease);
        assert_eq!(t.update(500.0, 501.0), TorqueCommand::Decrease);
        assert_eq!(t.update(500.0, 499.0), TorqueCommand::Hold);
    }

    #[test]
    fn observer_integrates_eq9_by_the_trapezoid_rule() {
        let mut o = VoltageModelObserver::new(0.1);
        o.reset([1.0, 0.0]);
        // First update only stores the current.
        assert_eq!(o.update([100.0, 0.0], [10.0, 0.0], 1e-3), [1.0, 0.0]);
        let psi = o.update([100.0, 50.0], [20.0, 4.0], 1e-3);
        assert!((psi[0] - (1.0 + 1e-3 * (100.0 - 0.1 * 15.0))).abs() < 1e-12);
        assert!((psi[1] - 1e-3 * (50.0 - 0.1 * 2.0)).abs() < 1e-12);
        assert!((o.torque([0.0, 3.0], 2.0) - 2.0 * psi[0] * 3.0).abs() < 1e-12);
    }

    #[test]
    fn field_weakening_and_torque_envelope() {
        let cfg = DtcDriveConfig::metro_appendix_ii();
        let d = DtcDrive::new(&cfg).unwrap();
        let rated = *d.rated_point();
        let wb = d.base_speed();
        // Base speed: rated flux and rated torque need exactly the voltage limit.
        let ss = stator_flux_steady_state(&cfg.motor, 2.75, rated.torque, wb).unwrap();
        assert!((ss.voltage() / d.voltage_limit() - 1.0).abs() < 1e-9);
        assert!((d.voltage_limit() - 1500.0 / 2f64.sqrt()).abs() < 1e-9);
        eprintln!(
            "base speed {:.1} rpm, V_lim {:.1} V, rated {:.1} rpm {:.1} N·m",
            wb * 30.0 / PI,
            d.voltage_limit(),
            rated.omega_m * 30.0 / PI,
            rated.torque
        );
        assert_eq!(d.flux_reference_at(0.5 * wb), 2.75);
        assert!((d.flux_reference_at(-2.0 * wb) - 1.375).abs() < 1e-12);
        // Constant torque, then constant power, then the pull-out limit.
        assert_eq!(d.torque_limit(rpm(1000.0)), rated.torque);
        let w = rpm(2500.0);
        assert!((d.torque_limit(w) * w - 190e3).abs() < 1e-6);
        let wmax = rpm(4160.0);
        let tbd = breakdown_torque(&cfg.motor, d.flux_reference_at(wmax));
        assert!((d.torque_limit(wmax) - 0.9 * tbd).abs() < 1e-9);
        assert!(d.torque_limit(wmax) < 190e3 / wmax);
        // Above base speed the steady-state voltage at the envelope stays near V_lim.
        for n in [2000.0, 2360.0, 3000.0, 3600.0] {
            let w = rpm(n);
            let ss =
                stator_flux_steady_state(&cfg.motor, d.flux_reference_at(w), d.torque_limit(w), w)
                    .unwrap();
            assert!(
                (ss.voltage() / d.voltage_limit() - 1.0).abs() < 0.03,
                "{n}: {}",
                ss.voltage()
            );
        }
    }

    /// Standalone mechanics with the speed loop: the rotor accelerates at the
    /// envelope torque, settles at the expected speed, and then the mean
    /// electromagnetic torque equals the load (eq. 2: mean T_e − T_L =
    /// J Δω/Δt, which the test checks to 1e-6 relative, and Δω → 0).
    #[test]
    fn speed_loop_accelerates_within_envelope_and_holds_load() {
        let cfg = DtcDriveConfig::metro_appendix_ii();
        let mut d = DtcDrive::new(&cfg).unwrap();
        let target = rpm(1000.0);
        let load = 300.0;
        let dt = 1e-4;
        let mut max_t = 0.0f64;
        let mut t_at_half = 0.0;
        for k in 0..15_000 {
            let s = d
                .advance_standalone(dt, load, DriveReference::Speed(target))
                .unwrap();
            max_t = max_t.max(s.torque_reference);
            if k == 2000 {
                t_at_half = s.motors[0].torque_avg;
            }
        }
        // While accelerating (0.2 s, far from the target) the PI saturates at the limit.
        assert!(max_t <= d.torque_limit(0.0) + 1e-9);
        assert!(
            (t_at_half - d.rated_point().torque).abs() < 60.0,
            "{t_at_half}"
        );
        let w0 = d.omega_standalone[0];
        let t0 = d.time();
        let mut acc = 0.0;
        let n = 5000;
        for _ in 0..n {
            acc += d
                .advance_standalone(dt, load, DriveReference::Speed(target))
                .unwrap()
                .motors[0]
                .torque_avg;
        }
        let mean = acc / n as f64;
        let w1 = d.omega_standalone[0];
        let identity = load + cfg.rotor_inertia * (w1 - w0) / (d.time() - t0);
        assert!(
            (mean - identity).abs() < 1e-6 * load,
            "{mean} vs {identity}"
        );
        assert!((w1 - target).abs() < 0.002 * target, "{w1}");
        assert!((mean - load).abs() < 0.01 * load, "{mean}");
        eprintln!(
            "speed loop: mean torque {mean:.3} N·m at {:.2} rpm",
            w1 * 30.0 / PI
        );
    }

    /// Two motors on one inverter (Fig. 1), the second 0.1 % faster (e.g. a
    /// worn wheel). The eq. 9 observer on the mean current equals the mean of
    /// the two stator fluxes; the faster motor gives less torque, and the
    /// torque difference matches the steady state at the measured stator
    /// frequency and mean stator flux within 10 % (flux ripple ±1.5 % enters
    /// the torque squared).
    #[test]
    fn two_motors_in_parallel() {
        let mut cfg = DtcDriveConfig::metro_appendix_ii();
        cfg.motors_per_inverter = 2;
        let mut d = DtcDrive::new(&cfg).unwrap();
        let ts = cfg.sampling_period;
        let w = rpm(900.0);
        let ws = [w, 1.001 * w];
        let (settle, n) = (8000, 40000);
        let mut acc = [0.0; 2];
        let mut err = 0.0f64;
        let mut prev = [[0.0; 2]; 2];
        let mut angle = 0.0;
        let mut unwrapped = 0.0;
        let mut psi_mean = 0.0;
        for k in 0..settle + n {
            let s = d
                .advance_motors(ts, ws, DriveReference::Torque(500.0))
                .unwrap();
            assert_eq!(s.motors().len(), 2);
            let a = s.motors[0].psi_s[1].atan2(s.motors[0].psi_s[0]);
            if k > settle {
                let pe = d.observer.psi();
                let m = [
                    0.5 * (prev[0][0] + prev[1][0]),
                    0.5 * (prev[0][1] + prev[1][1]),
                ];
                err = err.max((pe[0] - m[0]).hypot(pe[1] - m[1]));
                for (a, m) in acc.iter_mut().zip(s.motors.iter()) {
                    *a += m.torque_avg / n as f64;
                }
                unwrapped += (a - angle + PI).rem_euclid(2.0 * PI) - PI;
                psi_mean += norm(s.motors[0].psi_s) / n as f64;
            }
            angle = a;
            prev = [s.motors[0].psi_s, s.motors[1].psi_s];
        }
        let we = unwrapped / ((n - 1) as f64 * ts);
        let p = &cfg.motor;
        let tau = p.sigma() * p.l_r() / p.r_r;
        let tbd = breakdown_torque(p, psi_mean);
        let t_ss = |wm: f64| {
            let x = (we - 2.0 * wm) * tau;
            2.0 * tbd * x / (1.0 + x * x)
        };
        let pred = t_ss(ws[0]) - t_ss(ws[1]);
        eprintln!(
            "two motors: T = {acc:?}, mean {:.2}, difference {:.2} vs steady state {pred:.2}, observer err {err:.1e}",
            0.5 * (acc[0] + acc[1]),
            acc[0] - acc[1]
        );
        assert!(err < 1e-4);
        assert!(acc[0] > acc[1]);
        assert!(((acc[0] - acc[1]) / pred - 1.0).abs() < 0.1);
        let mean = 0.5 * (acc[0] + acc[1]);
        assert!(mean < 500.0 + 100.0 && mean > 500.0 - 110.0);
    }

    #[test]
    fn ablations_give_the_reference_torque() {
        let mut cfg = DtcDriveConfig::metro_appendix_ii();
        cfg.supply = SupplyMode::IdealSinusoidal;
        let r = run_constant_speed(&cfg, 2360.0, 600.0, 16000, 4000);
        let mean = r.torque_avg.iter().sum::<f64>() / r.torque_avg.len() as f64;
        assert!((mean - 600.0).abs() < 0.6, "{mean}");
        let (lo, hi) = r
            .torque_avg
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(hi - lo < 0.1, "sinusoidal supply ripple {}", hi - lo);
        cfg.supply = SupplyMode::IdealTorque;
        let mut d = DtcDrive::new(&cfg).unwrap();
        let s = d
            .advance(1e-4, rpm(2360.0), DriveReference::Torque(600.0))
            .unwrap();
        assert_eq!(s.motors[0].torque_avg, 600.0);
        assert!(s.switch_state.is_none());
        // Above the envelope the reference is limited.
        let s = d
            .advance(1e-4, rpm(2360.0), DriveReference::Torque(5000.0))
            .unwrap();
        assert!((s.motors[0].torque_avg - 190e3 / rpm(2360.0)).abs() < 1e-9);
    }

    /// The controller samples on a fixed T_s grid whatever the mechanical step:
    /// 100 µs steps and 37 µs steps give the same trajectory.
    #[test]
    fn results_do_not_depend_on_the_mechanical_step() {
        let cfg = DtcDriveConfig::metro_appendix_ii();
        let mut a = DtcDrive::new(&cfg).unwrap();
        let mut b = DtcDrive::new(&cfg).unwrap();
        let w = rpm(1500.0);
        let r = DriveReference::Torque(700.0);
        let t_end = 0.0185;
        let mut ia = 0.0;
        while a.time() < t_end - 1e-12 {
            let s = a.advance(1e-4, w, r).unwrap();
            ia += s.motors[0].torque_avg * 1e-4;
        }
        let mut ib = 0.0;
        let mut steps = 0;
        while b.time() < t_end - 1e-12 {
            let h = (37e-6f64).min(t_end - b.time());
            let s = b.advance(h, w, r).unwrap();
            ib += s.motors[0].torque_avg * h;
            steps += 1;
        }
        assert!(steps > 400);
        let pa = a.machines()[0].psi_s();
        let pb = b.machines()[0].psi_s();
        assert!((pa[0] - pb[0]).abs() < 1e-9 && (pa[1] - pb[1]).abs() < 1e-9);
        assert!((ia - ib).abs() < 1e-9 * ia.abs());
        assert_eq!(a.commutations_total(), b.commutations_total());
    }

    #[test]
    fn bad_input_is_rejected_with_the_parameter_name() {
        let base = DtcDriveConfig::metro_appendix_ii();
        type Edit = Box<dyn Fn(&mut DtcDriveConfig)>;
        let cases: Vec<(&str, Edit)> = vec![
            (
                "motors_per_inverter",
                Box::new(|c| c.motors_per_inverter = 3),
            ),
            ("dc_link_voltage", Box::new(|c| c.dc_link_voltage = -1.0)),
            ("dc_link_voltage", Box::new(|c| c.dc_link_voltage = 30.0)),
            ("sampling_period", Box::new(|c| c.sampling_period = 0.01)),
            ("flux_band", Box::new(|c| c.flux_band = 2.0)),
            ("torque_band", Box::new(|c| c.torque_band = f64::NAN)),
            (
                "voltage_limit_fraction",
                Box::new(|c| c.voltage_limit_fraction = 1.2),
            ),
            (
                "breakdown_torque_fraction",
                Box::new(|c| c.breakdown_torque_fraction = 1.5),
            ),
            ("flux_reference", Box::new(|c| c.flux_reference = 1.0)),
            ("rotor_inertia", Box::new(|c| c.rotor_inertia = 0.0)),
            ("r_s", Box::new(|c| c.motor.r_s = 0.0)),
        ];
        for (name, f) in cases {
            let mut c = base.clone();
            f(&mut c);
            let e = DtcDrive::new(&c).unwrap_err().to_string();
            assert!(e.contains(name), "{name}: {e}");
        }
        let mut d = DtcDrive::new(&base).unwrap();
        let e = d
            .advance(0.0, 1.0, DriveReference::Torque(1.0))
            .unwrap_err();
        assert!(e.to_string().contains("dt"));
        let e = d
            .advance(1e-4, f64::NAN, DriveReference::Torque(1.0))
            .unwrap_err();
        assert!(e.to_string().contains("omega_m"));
        let e = d
            .advance(1e-4, 1.0, DriveReference::Speed(f64::INFINITY))
            .unwrap_err();
        assert!(e.to_string().contains("reference"));
        let e = d
            .advance_standalone(1e-4, f64::NAN, DriveReference::Speed(1.0))
            .unwrap_err();
        assert!(e.to_string().contains("load_torque"));
    }

    #[test]
    fn config_reads_from_toml() {
        let text = r#"
            motors_per_inverter = 2
            dc_link_voltage = 1500.0
            sampling_period = 25e-6
            flux_reference = 2.75
            flux_band = 0.01
            torque_band = 10.0
            voltage_limit_fraction = 1.0
            breakdown_torque_fraction = 0.9
            speed_kp = 240.0
            speed_ki = 2400.0
            rotor_inertia = 6.0
            supply = "inverter"
            flux_path = "circular"
            coasting = "pulse_blocking"
            [motor]
            pole_pairs = 2
            r_s = 0.111
            r_r = 0.099
            l_sigma_s = 1.511e-3
            l_sigma_r = 1.511e-3
            l_m = 45.03e-3
            [rating]
            line_voltage_rms = 1050.0
            frequency_hz = 60.0
            power = 190e3
            max_speed_rpm = 4160.0
        "#;
        let c: DtcDriveConfig = toml::from_str(text).unwrap();
        let mut expect = DtcDriveConfig::metro_appendix_ii();
        expect.motors_per_inverter = 2;
        assert_eq!(c, expect);
        let bad = text.replace("torque_band", "torque_band_nm");
        assert!(toml::from_str::<DtcDriveConfig>(&bad).is_err());
        let bad = text.replace("\"inverter\"", "\"svpwm\"");
        assert!(toml::from_str::<DtcDriveConfig>(&bad).is_err());
    }

    /// Release-mode timing of the benchmark helper (run with `--ignored`).
    #[test]
    #[ignore]
    fn time_benchmark_helper() {
        let t = std::time::Instant::now();
        let mean = benchmark_dtc_one_second_2360rpm();
        eprintln!(
            "1 s of DTC at 2360 rpm: {:?}, mean torque {mean:.1} N·m",
            t.elapsed()
        );
    }
}

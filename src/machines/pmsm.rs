//! Permanent-magnet synchronous machine (dq model) and the complete inverter-fed
//! PMSM drive ([`PmsmDrive`]): FOC + SVPWM + dead time + exact switching.
//!
//! # Laws (SI units; amplitude-invariant Clarke/Park, θ_e = 0 puts d on phase a)
//! - Electrical angle and speed from the mechanical rotor angle θ_m [rad] and
//!   speed ω_m [rad/s] supplied by the vehicle: `θ_e = p θ_m + θ_off`, `ω_e = p ω_m`.
//! - Voltage equations (Krause, Wasynczuk & Sudhoff, *Analysis of Electric
//!   Machinery and Drive Systems*, 3rd ed., PMSM chapter):
//!   `L_d di_d/dt = u_d − R i_d + ω_e L_q i_q`,
//!   `L_q di_q/dt = u_q − R i_q − ω_e (L_d i_d + ψ_f)` [V].
//! - Torque: `T_e = 1.5 p (ψ_f i_q + (L_d − L_q) i_d i_q)` [N m].
//! - Stationary frame (used by the fixed-step reference):
//!   `ψ_αβ = L(θ) i_αβ + ψ_f [cos θ, sin θ]`,
//!   `L(θ) = L_0 I + L_2 [[cos 2θ, sin 2θ], [sin 2θ, −cos 2θ]]`,
//!   `L_0 = (L_d + L_q)/2`, `L_2 = (L_d − L_q)/2`, `u = R i + dψ/dt`.
//!
//! # Motor data (six-by-six IWM paper, Table 1)
//! Outer-rotor surface PMSM, 36 slots, 32 poles (p = 16), `L_d = L_q = 0.970 mH`,
//! `R = 0.0646 Ω`, 380 V (line, RMS), 450 N m / 750 rpm / 57.7 A rated,
//! 900 N m / 130 A overload. The flux linkage is not given; it follows from the
//! rated point with i_d = 0. **57.7 A is read as RMS**:
//! `ψ_f = T/(1.5 p î) = 450/(1.5·16·57.7·√2) = 0.22978 Wb`. At 750 rpm
//! (`ω_e = 1256.6 rad/s`, f_c = 200 Hz) the no-load back-EMF is
//! `ω_e ψ_f = 288.7 V` phase peak = 353.6 V line RMS, and at rated current
//! `u_d = −ω_e L i_q = −99.5 V`, `u_q = R i_q + ω_e ψ_f = 294.0 V`,
//! `|u| = 310.4 V` phase peak = **380.1 V line RMS — the rated voltage**. Read as a
//! peak value (î = 57.7 A) the same torque needs `ψ_f = 0.32496 Wb`, whose
//! back-EMF alone at 750 rpm is 408.4 V phase peak = 500.1 V line RMS, far above
//! the 380 V rating; so the RMS reading is the consistent one. The overload
//! current 130 A RMS (183.8 A peak) gives 1014 N m in this linear model against
//! 900 N m in the table (the difference is magnetic saturation, not modelled).
//!
//! # Inverter choices (not given in the sources)
//! - **DC link `U_dc = 600 V`.** The SVPWM linear limit is `U_dc/√3`. A 540 V
//!   link (rectified 380 V grid) gives 311.8 V: only 0.4 % above the 310.4 V needed
//!   at the rated point, and the dead-time voltage loss (≈ (4/π) U_dc t_d f_s =
//!   8.6 V at 6.25 kHz, 2 µs) makes the rated point unreachable (318.5 V needed).
//!   600 V gives 346.4 V: rated speed is reachable with i_d = 0 at rated torque
//!   with 319.4 V needed including the dead-time loss, **a margin of 27 V
//!   (7.8 %)**; rated torque holds up to ≈ 816 rpm, full overload current up to
//!   ≈ 670 rpm. 600 V is a common battery voltage for heavy vehicles (1200 V
//!   IGBT class).
//! - **Dead time `t_d = 2 µs`**, typical for 1200 V IGBT modules of this current
//!   class (1–3 µs).
//! - No device drops by default.
//!
//! # Drive ([`PmsmDrive`])
//! [`PmsmDrive::advance`] advances by one mechanical step `dt` of the vehicle
//! (any length: several carrier periods or a fraction of one); the drive keeps
//! its own carrier time, PWM periods and switching events across calls. At every
//! carrier period boundary (carrier peak) it loads the duties and period length
//! computed one period earlier, samples the currents and runs the FOC
//! ([`crate::machines::foc`]); f_s follows eq. (17) (or a fixed value) and changes
//! only there. Between boundaries the circuit is solved exactly
//! ([`crate::machines::switching`]). The returned torque is the time average over
//! `dt`, so the mechanical impulse `T dt` is exact. The very first period is
//! preloaded with the steady-state feed-forward voltage of the first torque
//! demand (no feedback yet).
//!
//! # Phase-current spectrum (rated torque, see the tests)
//! f_c = p n/60; dead time adds (6k ± 1) f_c (5 f_c: 0.34 A at 300 rpm, 0.43 A at
//! 600 rpm, ten times weaker without dead time); SVPWM adds k₁ f_s ± k₂ f_c
//! (f_s ± 2 f_c ≈ 1.0/1.4 A, f_s ± 4 f_c ≈ 0.7/1.0 A, 2 f_s ± f_c ≈ 4.2/1.7 A at
//! 300/600 rpm). Regular (carrier-synchronous) sampling of the reference, as on a
//! DSP, also gives f_s ± f_c (0.6/0.35 A) and weak even baseband lines
//! (2 f_c, 4 f_c ≤ 0.25 A): the double-Fourier factor `sin((q + n)π/2)`,
//! `q = m + n f_c/f_s`, does not vanish for even `m + n`. The paper's measured
//! current shows f_s ± f_c, its (naturally sampled) simulation does not.
//!
//! # Left out
//! Magnetic saturation and cross-saturation, cogging and slot harmonics,
//! non-sinusoidal back-EMF, iron and mechanical losses, temperature dependence
//! of R and ψ_f, zero-sequence current paths (isolated neutral), eccentricity
//! effects on the inductances (the air-gap model takes currents and angle from
//! here). ω_m is taken constant over each mechanical step.

use serde::Deserialize;

use crate::machines::foc::{CurrentPiDesign, FocController, FocParams, FocSample};
use crate::machines::inverter::{Inverter, InverterParams, phase_voltages};
use crate::machines::svpwm::SwitchingFrequencySchedule;
use crate::machines::switching::{
    ElectricalState, Engine, Integrals, IntegratorKind, Kinematics, PwmPeriod, PwmTimeline,
    SwitchingStats,
};
use crate::machines::transforms::{ClarkeScaling, inverse_clarke, inverse_park, park};

pub use crate::machines::pmsm_machine::{PmsmError, PmsmMachine, PmsmParams};

fn default_false() -> bool {
    false
}

/// Complete drive configuration (TOML-readable).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PmsmDriveConfig {
    pub motor: PmsmParams,
    pub inverter: InverterParams,
    pub control: FocParams,
    /// Switching frequency versus speed (eq. 17: [`SwitchingFrequencySchedule::eq17`]).
    pub switching_schedule: SwitchingFrequencySchedule,
    /// Ablation: the machine follows the current reference exactly (i_d = 0,
    /// i_q = i_q*), no PWM, no dead time. Default `false`.
    #[serde(default = "default_false")]
    pub ideal_currents: bool,
    /// Ablation: dead time forced to zero. Default `false`.
    #[serde(default = "default_false")]
    pub no_dead_time: bool,
    /// Ablation: constant switching frequency [Hz] instead of the schedule.
    /// Default: none (schedule active).
    #[serde(default)]
    pub fixed_switching_frequency_hz: Option<f64>,
}

impl PmsmDriveConfig {
    /// Table 1 IWM, 600 V DC link, 2 µs dead time, 130 A RMS limit, technical-
    /// optimum PI gains with delay compensation, eq. (17) switching frequency.
    pub fn six_by_six_iwm() -> Self {
        Self {
            motor: PmsmParams::six_by_six_iwm(),
            inverter: InverterParams {
                u_dc: 600.0,
                dead_time: 2.0e-6,
                device_drops: None,
            },
            control: FocParams {
                current_limit_rms: 130.0,
                current_pi: CurrentPiDesign::TechnicalOptimum,
                delay_compensation: true,
            },
            switching_schedule: SwitchingFrequencySchedule::eq17(),
            ideal_currents: false,
            no_dead_time: false,
            fixed_switching_frequency_hz: None,
        }
    }

    pub fn validate(&self) -> Result<(), PmsmError> {
        self.motor.validate()?;
        self.inverter.validate()?;
        self.control.validate()?;
        self.switching_schedule.validate()?;
        let f_max = match self.fixed_switching_frequency_hz {
            Some(f) => {
                PmsmError::check(
                    f.is_finite() && f > 0.0 && f <= 1.0e6,
                    "fixed_switching_frequency_hz",
                    f,
                    "fixed switching frequency must be finite, > 0 and <= 1 MHz",
                )?;
                f
            }
            None => self.switching_schedule.max_frequency_hz(),
        };
        if !self.no_dead_time && self.inverter.dead_time * f_max > 0.1 {
            return Err(PmsmError::invalid(
                "inverter.dead_time",
                self.inverter.dead_time,
                "dead time must be below 10 % of the shortest switching period",
            ));
        }
        Ok(())
    }
}

/// Result of one mechanical step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveStep {
    /// Electromagnetic torque averaged over the step [N m].
    pub torque_mean: f64,
    /// Electromagnetic torque at the end of the step [N m].
    pub torque_end: f64,
    /// Phase currents at the end of the step [A].
    pub i_abc: [f64; 3],
    /// Phase currents averaged over the step [A].
    pub i_abc_mean: [f64; 3],
    /// d-axis current at the end of the step [A].
    pub i_d: f64,
    /// q-axis current at the end of the step [A].
    pub i_q: f64,
    /// q-axis current reference of the running period [A].
    pub i_q_ref: f64,
    /// Pole voltages (to DC-link midpoint) at the end of the step [V]; in the
    /// ideal-current mode the sinusoidal phase voltages.
    pub u_pole: [f64; 3],
    /// Pole voltages averaged over the step [V].
    pub u_pole_mean: [f64; 3],
    /// Switching frequency of the running carrier period [Hz] (0 in ideal mode).
    pub f_s: f64,
    /// Electrical angle at the end of the step [rad].
    pub theta_e_end: f64,
}

#[derive(Clone)]
struct PwmState {
    timeline: PwmTimeline,
    cur_fs: f64,
    shadow_fs: f64,
    shadow_period: f64,
    shadow_duties: [f64; 3],
    i_q_ref: f64,
    events: Vec<f64>,
}

/// Inverter-fed PMSM with FOC, advanced by the vehicle's mechanical steps.
#[derive(Clone)]
pub struct PmsmDrive {
    machine: PmsmMachine,
    inverter: Inverter,
    foc: FocController,
    schedule: SwitchingFrequencySchedule,
    fixed_fs: Option<f64>,
    ideal: bool,
    integrator: IntegratorKind,
    t: f64,
    pwm: Option<PwmState>,
    elec: ElectricalState,
    stats: SwitchingStats,
    last: Option<DriveStep>,
}

/// Sub-picosecond remainders are not integrated.
const TIME_EPS: f64 = 1e-12;

impl PmsmDrive {
    /// Event-driven drive.
    pub fn new(params: &PmsmDriveConfig) -> Result<Self, PmsmError> {
        Self::with_integrator(params, IntegratorKind::EventDriven)
    }

    /// Drive with a chosen integrator (the fixed-step reference is for tests and
    /// benchmarks).
    pub fn with_integrator(
        params: &PmsmDriveConfig,
        integrator: IntegratorKind,
    ) -> Result<Self, PmsmError> {
        params.validate()?;
        if let IntegratorKind::FixedStepReference { step } = integrator {
            PmsmError::check(
                step.is_finite() && step > 0.0 && step <= 1e-5,
                "integrator.step",
                step,
                "reference step must be finite, > 0 and <= 1e-5 s",
            )?;
        }
        let mut inv_p = params.inverter;
        if params.no_dead_time {
            inv_p.dead_time = 0.0;
        }
        Ok(Self {
            machine: PmsmMachine::new(&params.motor)?,
            inverter: Inverter::new(&inv_p)?,
            foc: FocController::new(&params.control, &params.motor, inv_p.u_dc)?,
            schedule: params.switching_schedule.clone(),
            fixed_fs: params.fixed_switching_frequency_hz,
            ideal: params.ideal_currents,
            integrator,
            t: 0.0,
            pwm: None,
            elec: ElectricalState::default(),
            stats: SwitchingStats::default(),
            last: None,
        })
    }

    pub fn machine(&self) -> &PmsmMachine {
        &self.machine
    }

    /// Drive time [s] (sum of the steps advanced).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Present phase currents [A] (the air-gap model's input with θ_e).
    pub fn phase_currents(&self) -> [f64; 3] {
        self.elec.i_abc()
    }

    /// Event counters of the switching engine.
    pub fn stats(&self) -> SwitchingStats {
        self.stats
    }

    /// Switching frequency [Hz] the drive selects at mechanical speed `omega_m` [rad/s].
    pub fn switching_frequency_hz(&self, omega_m: f64) -> f64 {
        match self.fixed_fs {
            Some(f) => f,
            None => self
                .schedule
                .frequency_hz(omega_m * 60.0 / std::f64::consts::TAU),
        }
    }

    /// Advances by `dt` [s] with rotor angle `theta_m_start` [rad] at the step
    /// start and constant speed `omega_m` [rad/s]; `torque_demand` [N m] enters at
    /// the next current sample. Invalid input (dt ≤ 0 or non-finite values)
    /// leaves the state unchanged and returns the last result (zeros before the
    /// first step); use [`PmsmDrive::try_advance`] to see the error.
    pub fn advance(
        &mut self,
        dt: f64,
        theta_m_start: f64,
        omega_m: f64,
        torque_demand: f64,
    ) -> DriveStep {
        match self.try_advance(dt, theta_m_start, omega_m, torque_demand) {
            Ok(s) => s,
            Err(_) => self.last.unwrap_or(DriveStep {
                torque_mean: 0.0,
                torque_end: 0.0,
                i_abc: [0.0; 3],
                i_abc_mean: [0.0; 3],
                i_d: 0.0,
                i_q: 0.0,
                i_q_ref: 0.0,
                u_pole: [0.0; 3],
                u_pole_mean: [0.0; 3],
                f_s: 0.0,
                theta_e_end: 0.0,
            }),
        }
    }

    /// [`PmsmDrive::advance`] with input checking.
    pub fn try_advance(
        &mut self,
        dt: f64,
        theta_m_start: f64,
        omega_m: f64,
        torque_demand: f64,
    ) -> Result<DriveStep, PmsmError> {
        let bad = |name: &'static str, value: f64, hint: &'static str| PmsmError::InvalidInput {
            name,
            value,
            hint,
        };
        if !(dt.is_finite() && dt > 0.0) {
            return Err(bad("dt", dt, "step must be finite and > 0 s"));
        }
        for (name, value, hint) in [
            ("theta_m_start", theta_m_start, "rotor angle must be finite"),
            ("omega_m", omega_m, "rotor speed must be finite"),
            (
                "torque_demand",
                torque_demand,
                "torque demand must be finite",
            ),
        ] {
            if !value.is_finite() {
                return Err(bad(name, value, hint));
            }
        }
        let kin = Kinematics {
            t_ref: self.t,
            theta_ref: self.machine.electrical_angle(theta_m_start),
            omega_e: self.machine.pole_pairs() as f64 * omega_m,
        };
        let step = if self.ideal {
            self.ideal_step(dt, &kin, torque_demand)
        } else {
            self.switching_step(dt, &kin, omega_m, torque_demand)
        };
        self.last = Some(step);
        Ok(step)
    }

    fn ideal_step(&mut self, dt: f64, kin: &Kinematics, torque_demand: f64) -> DriveStep {
        let i_dq = self.foc.current_reference(torque_demand);
        let t1 = self.t + dt;
        let th0 = kin.theta(self.t);
        let th1 = kin.theta(t1);
        let torque = self.machine.torque(i_dq);
        let u_dq = self.machine.steady_state_voltage(i_dq, kin.omega_e);
        // Mean of a vector rotating from th0 by Δ: x e^{jθ0} (e^{jΔ} − 1)/(jΔ).
        let delta = th1 - th0;
        let (re, im) = if delta.abs() < 1e-6 {
            (1.0 - delta * delta / 6.0, delta / 2.0)
        } else {
            (delta.sin() / delta, (1.0 - delta.cos()) / delta)
        };
        let rot_mean = |v: [f64; 2]| {
            let a = inverse_park(v, th0);
            [re * a[0] - im * a[1], im * a[0] + re * a[1]]
        };
        let i_ab_end = inverse_park(i_dq, th1);
        self.elec.i_ab = i_ab_end;
        self.t = t1;
        DriveStep {
            torque_mean: torque,
            torque_end: torque,
            i_abc: inverse_clarke(i_ab_end, ClarkeScaling::AmplitudeInvariant),
            i_abc_mean: inverse_clarke(rot_mean(i_dq), ClarkeScaling::AmplitudeInvariant),
            i_d: i_dq[0],
            i_q: i_dq[1],
            i_q_ref: i_dq[1],
            u_pole: inverse_clarke(inverse_park(u_dq, th1), ClarkeScaling::AmplitudeInvariant),
            u_pole_mean: inverse_clarke(rot_mean(u_dq), ClarkeScaling::AmplitudeInvariant),
            f_s: 0.0,
            theta_e_end: th1,
        }
    }

    fn sample(&mut self, kin: &Kinematics, omega_m: f64, torque_demand: f64) {
        let next_fs = self.switching_frequency_hz(omega_m);
        let next_period = 1.0 / next_fs;
        let t = self.t;
        let pwm = self.pwm.as_mut().expect("PWM state exists after start");
        let cur = pwm.timeline.cur.period;
        let out = self.foc.step(&FocSample {
            i_abc: self.elec.i_abc(),
            theta_e: kin.theta(t),
            omega_e: kin.omega_e,
            torque_demand,
            sample_interval: cur,
            apply_delay: cur + 0.5 * next_period,
        });
        pwm.shadow_fs = next_fs;
        pwm.shadow_period = next_period;
        pwm.shadow_duties = out.duties;
        pwm.i_q_ref = out.i_dq_ref[1];
    }

    fn switching_step(
        &mut self,
        dt: f64,
        kin: &Kinematics,
        omega_m: f64,
        torque_demand: f64,
    ) -> DriveStep {
        let t1 = self.t + dt;
        if self.pwm.is_none() {
            let t0 = self.t;
            let fs = self.switching_frequency_hz(omega_m);
            let period = 1.0 / fs;
            let ff = self
                .foc
                .feedforward(torque_demand, kin.theta(t0), kin.omega_e, 0.5 * period);
            let first = PwmPeriod {
                t_start: t0,
                period,
                duties: ff.duties,
            };
            let mut events = Vec::new();
            let timeline = PwmTimeline::start(first, self.inverter.dead_time());
            timeline.events(&mut events);
            self.pwm = Some(PwmState {
                timeline,
                cur_fs: fs,
                shadow_fs: fs,
                shadow_period: period,
                shadow_duties: ff.duties,
                i_q_ref: ff.i_dq_ref[1],
                events,
            });
            self.sample(kin, omega_m, torque_demand);
        }
        let mut acc = Integrals::default();
        loop {
            let pwm = self.pwm.as_mut().expect("PWM state exists after start");
            let cur_end = pwm.timeline.cur.t_end();
            if self.t >= cur_end - TIME_EPS {
                let next = PwmPeriod {
                    t_start: cur_end,
                    period: pwm.shadow_period,
                    duties: pwm.shadow_duties,
                };
                pwm.timeline.roll(next);
                pwm.cur_fs = pwm.shadow_fs;
                pwm.timeline.events(&mut pwm.events);
                self.t = cur_end;
                self.sample(kin, omega_m, torque_demand);
                continue;
            }
            if self.t >= t1 - TIME_EPS {
                break;
            }
            let seg_end = cur_end.min(t1);
            let engine = Engine {
                m: &self.machine,
                inv: &self.inverter,
            };
            match self.integrator {
                IntegratorKind::EventDriven => {
                    let mut t = self.t;
                    let start = pwm.events.partition_point(|&e| e <= t);
                    let mut k = start;
                    while t < seg_end {
                        let b = if k < pwm.events.len() && pwm.events[k] < seg_end {
                            pwm.events[k]
                        } else {
                            seg_end
                        };
                        k += 1;
                        if b - t <= 0.0 {
                            continue;
                        }
                        let mid = 0.5 * (t + b);
                        let chars = [0, 1, 2]
                            .map(|x| self.inverter.characteristic(pwm.timeline.gate(x, mid)));
                        engine.constant_gates(
                            &chars,
                            &mut self.elec,
                            t,
                            b,
                            kin,
                            &mut acc,
                            &mut self.stats,
                        );
                        t = b;
                    }
                }
                IntegratorKind::FixedStepReference { step } => {
                    engine.fixed_step(
                        &pwm.timeline,
                        &mut self.elec,
                        self.t,
                        seg_end,
                        kin,
                        &mut acc,
                        step,
                    );
                }
            }
            self.t = seg_end;
        }
        self.t = t1;
        let pwm = self.pwm.as_ref().expect("PWM state exists after start");
        let th1 = kin.theta(t1);
        let i_dq = park(self.elec.i_ab, th1);
        let torque_end = self.machine.torque(i_dq);
        let d = acc.duration;
        let mean = |v: f64, fallback: f64| if d > 0.0 { v / d } else { fallback };
        let i_abc = self.elec.i_abc();
        let poles = self.elec.last_poles;
        DriveStep {
            torque_mean: mean(acc.torque, torque_end),
            torque_end,
            i_abc,
            i_abc_mean: [0, 1, 2].map(|x| mean(acc.i_abc[x], i_abc[x])),
            i_d: i_dq[0],
            i_q: i_dq[1],
            i_q_ref: pwm.i_q_ref,
            u_pole: poles,
            u_pole_mean: [0, 1, 2].map(|x| mean(acc.v_pole[x], poles[x])),
            f_s: pwm.cur_fs,
            theta_e_end: th1,
        }
    }
}

/// Phase-to-neutral voltages from a [`DriveStep`]'s pole voltages.
pub fn step_phase_voltages(step: &DriveStep) -> [f64; 3] {
    phase_voltages(step.u_pole)
}

/// Summary of a constant-speed run (benchmark helper).
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantSpeedRun {
    /// Phase currents at the end of every mechanical step [A].
    pub i_abc: Vec<[f64; 3]>,
    /// Step-mean torque of every step [N m].
    pub torque: Vec<f64>,
    /// Engine counters at the end.
    pub stats: SwitchingStats,
}

/// Simulates `duration` [s] at constant `speed_rpm` and `torque_demand` [N m] in
/// mechanical steps of `dt` [s].
pub fn simulate_constant_speed(
    config: &PmsmDriveConfig,
    integrator: IntegratorKind,
    speed_rpm: f64,
    torque_demand: f64,
    duration: f64,
    dt: f64,
) -> Result<ConstantSpeedRun, PmsmError> {
    let mut drive = PmsmDrive::with_integrator(config, integrator)?;
    let omega = speed_rpm * std::f64::consts::TAU / 60.0;
    let n = (duration / dt).round() as usize;
    let mut run = ConstantSpeedRun {
        i_abc: Vec::with_capacity(n),
        torque: Vec::with_capacity(n),
        stats: SwitchingStats::default(),
    };
    for k in 0..n {
        let s = drive.try_advance(dt, omega * k as f64 * dt, omega, torque_demand)?;
        run.i_abc.push(s.i_abc);
        run.torque.push(s.torque_mean);
    }
    run.stats = drive.stats();
    Ok(run)
}

/// Benchmark helper: 0.1 s at 600 rpm and rated torque (450 N m) on the Table 1
/// drive, mechanical step 50 µs, with the given integrator (use
/// `IntegratorKind::FixedStepReference { step: 0.2e-6 }` for the reference).
pub fn benchmark_600rpm(integrator: IntegratorKind) -> ConstantSpeedRun {
    simulate_constant_speed(
        &PmsmDriveConfig::six_by_six_iwm(),
        integrator,
        600.0,
        450.0,
        0.1,
        50e-6,
    )
    .expect("built-in configuration is valid")
}

#[cfg(test)]
mod tests {
    use super::*;
    use rustfft::num_complex::Complex64 as C64;
    use std::f64::consts::{PI, SQRT_2, TAU};

    const RPM: f64 = TAU / 60.0;

    fn rms(v: impl Iterator<Item = f64>) -> f64 {
        let (mut s, mut n) = (0.0, 0usize);
        for x in v {
            s += x * x;
            n += 1;
        }
        (s / n as f64).sqrt()
    }

    /// Advances `drive` over `n` steps of `dt` with speed `speed_rpm(k)`.
    fn run(
        drive: &mut PmsmDrive,
        n: usize,
        dt: f64,
        torque: f64,
        speed_rpm: impl Fn(usize) -> f64,
        theta_m: &mut f64,
    ) -> Vec<DriveStep> {
        let mut out = Vec::with_capacity(n);
        for k in 0..n {
            let w = speed_rpm(k) * RPM;
            out.push(drive.advance(dt, *theta_m, w, torque));
            *theta_m += w * dt;
        }
        out
    }

    fn amplitude_spectrum(x: &[f64]) -> Vec<f64> {
        let n = x.len();
        let mut planner = rustfft::FftPlanner::<f64>::new();
        let fft = planner.plan_fft_forward(n);
        let mut buf: Vec<C64> = x.iter().map(|&v| C64::new(v, 0.0)).collect();
        fft.process(&mut buf);
        (0..n / 2)
            .map(|k| buf[k].norm() * if k == 0 { 1.0 } else { 2.0 } / n as f64)
            .collect()
    }

    #[test]
    fn flux_linkage_and_rated_voltage_from_table_1() {
        let m = PmsmParams::six_by_six_iwm();
        let i_pk = 57.7 * SQRT_2;
        assert!((m.psi_f - 0.229_779).abs() < 1e-6);
        let we = 16.0 * 750.0 * RPM;
        // RMS reading: rated-point voltage equals the 380 V rating.
        let ud = -we * m.l_q * i_pk;
        let uq = m.r_s * i_pk + we * m.psi_f;
        let line_rms = ud.hypot(uq) * (1.5f64).sqrt();
        assert!(
            (line_rms - 380.0).abs() / 380.0 < 0.005,
            "line RMS {line_rms}"
        );
        // Peak reading: the back-EMF alone would exceed the rating by 30 %.
        let psi_peak = 450.0 / (1.5 * 16.0 * 57.7);
        let emf_line_rms = we * psi_peak * (1.5f64).sqrt();
        assert!(emf_line_rms > 1.3 * 380.0, "{emf_line_rms}");
    }

    #[test]
    fn dc_link_choice_reaches_rated_point() {
        let cfg = PmsmDriveConfig::six_by_six_iwm();
        let m = cfg.motor;
        let we = 16.0 * 750.0 * RPM;
        let i_pk = 57.7 * SQRT_2;
        let fs = cfg.switching_schedule.frequency_hz(750.0);
        let need = |u_dc: f64| {
            let dead = 4.0 / PI * cfg.inverter.dead_time * fs * u_dc;
            (we * m.l_q * i_pk).hypot(m.r_s * i_pk + we * m.psi_f + dead)
        };
        let margin = |u_dc: f64| u_dc / 3f64.sqrt() - need(u_dc);
        assert!(margin(cfg.inverter.u_dc) > 0.05 * cfg.inverter.u_dc / 3f64.sqrt());
        assert!(margin(540.0) < 0.0, "540 V would not reach the rated point");
    }

    #[test]
    fn dq_and_stationary_models_agree() {
        for &lq in &[0.970e-3, 1.5e-3] {
            let mut p = PmsmParams::six_by_six_iwm();
            p.l_q = lq;
            let m = PmsmMachine::new(&p).unwrap();
            let (th, we) = (0.77, 1100.0);
            let i_ab = [35.0, -60.0];
            let u_ab = [120.0, 250.0];
            // d/dt park(i_ab, θ) = park(di_ab/dt, θ) + ω ∂park/∂θ i_ab.
            let dab = m.ab_derivative(i_ab, u_ab, th, we);
            let (s, c) = th.sin_cos();
            let rot = [-s * i_ab[0] + c * i_ab[1], -c * i_ab[0] - s * i_ab[1]];
            let pd = park(dab, th);
            let lhs = [pd[0] + we * rot[0], pd[1] + we * rot[1]];
            let rhs = m.dq_derivative(park(i_ab, th), park(u_ab, th), we);
            assert!((lhs[0] - rhs[0]).abs() < 1e-6 * rhs[0].abs().max(1.0));
            assert!((lhs[1] - rhs[1]).abs() < 1e-6 * rhs[1].abs().max(1.0));
        }
        let m = PmsmMachine::new(&PmsmParams::six_by_six_iwm()).unwrap();
        assert!((m.torque([0.0, 57.7 * SQRT_2]) - 450.0).abs() < 1e-9);
        assert!((m.electrical_angle(0.1) - 1.6).abs() < 1e-12);
    }

    #[test]
    fn config_reads_from_toml_and_validates() {
        let text = r#"
            no_dead_time = false
            [motor]
            pole_pairs = 16
            l_d = 0.970e-3
            l_q = 0.970e-3
            r_s = 0.0646
            psi_f = 0.2298
            theta_e_offset = 0.0
            [inverter]
            u_dc = 600.0
            dead_time = 2.0e-6
            device_drops = { v_switch = 1.5, v_diode = 1.2 }
            [control]
            current_limit_rms = 130.0
            current_pi = "technical_optimum"
            delay_compensation = true
            [switching_schedule]
            base_hz = 2000.0
            steps = [ { from_rpm = 350.0, f_s_hz = 2500.0 }, { from_rpm = 450.0, f_s_hz = 4000.0 },
                      { from_rpm = 550.0, f_s_hz = 5000.0 }, { from_rpm = 664.0, f_s_hz = 6250.0 } ]
        "#;
        let cfg: PmsmDriveConfig = toml::from_str(text).unwrap();
        assert_eq!(cfg.switching_schedule, SwitchingFrequencySchedule::eq17());
        assert!(!cfg.ideal_currents && cfg.fixed_switching_frequency_hz.is_none());
        PmsmDrive::new(&cfg).unwrap();
        let manual: PmsmDriveConfig = toml::from_str(&text.replace(
            "\"technical_optimum\"",
            "{ manual = { kp = 1.5, ki = 100.0 } }",
        ))
        .unwrap();
        assert_eq!(
            manual.control.current_pi,
            CurrentPiDesign::Manual { kp: 1.5, ki: 100.0 }
        );
        let unknown = text.replace("u_dc = 600.0", "u_dc = 600.0\n            u_dc_typo = 1.0");
        assert!(toml::from_str::<PmsmDriveConfig>(&unknown).is_err());
        // Validation names the parameter.
        let mut bad = PmsmDriveConfig::six_by_six_iwm();
        bad.motor.r_s = -1.0;
        let e = PmsmDrive::new(&bad).err().unwrap().to_string();
        assert!(e.contains("motor.r_s"), "{e}");
        let mut bad = PmsmDriveConfig::six_by_six_iwm();
        bad.inverter.dead_time = 50e-6;
        assert!(
            PmsmDrive::new(&bad)
                .err()
                .unwrap()
                .to_string()
                .contains("dead_time")
        );
        let mut bad = PmsmDriveConfig::six_by_six_iwm();
        bad.fixed_switching_frequency_hz = Some(0.0);
        assert!(PmsmDrive::new(&bad).is_err());
        assert!(
            PmsmDrive::with_integrator(
                &PmsmDriveConfig::six_by_six_iwm(),
                IntegratorKind::FixedStepReference { step: -1.0 }
            )
            .is_err()
        );
    }

    #[test]
    fn invalid_inputs_do_not_panic() {
        let mut d = PmsmDrive::new(&PmsmDriveConfig::six_by_six_iwm()).unwrap();
        assert!(d.try_advance(0.0, 0.0, 10.0, 100.0).is_err());
        assert!(d.try_advance(1e-4, f64::NAN, 10.0, 100.0).is_err());
        assert!(d.try_advance(1e-4, 0.0, f64::INFINITY, 100.0).is_err());
        assert!(d.try_advance(1e-4, 0.0, 10.0, f64::NAN).is_err());
        let s = d.advance(-1.0, 0.0, 10.0, 100.0);
        assert_eq!(s.torque_mean, 0.0);
        assert_eq!(d.time(), 0.0);
        let ok = d.advance(1e-4, 0.0, 10.0, 100.0);
        let again = d.advance(f64::NAN, 0.0, 10.0, 100.0);
        assert_eq!(ok, again);
    }

    /// Event-driven vs fixed-step reference (step `h`) over the same inputs
    /// (`None`: the 6×6 IWM drive): (phase-current RMS difference / RMS
    /// current, torque RMS difference / mean torque, f_s sequence, engine
    /// counters).
    fn compare_cfg(
        cfg: Option<&PmsmDriveConfig>,
        torque: f64,
        n: usize,
        dt: f64,
        speed: impl Fn(usize) -> f64 + Copy,
        h: f64,
    ) -> (f64, f64, Vec<f64>, SwitchingStats) {
        let cfg = cfg.cloned().unwrap_or_else(PmsmDriveConfig::six_by_six_iwm);
        let mut ev = PmsmDrive::new(&cfg).unwrap();
        let mut rf =
            PmsmDrive::with_integrator(&cfg, IntegratorKind::FixedStepReference { step: h })
                .unwrap();
        let (mut t1, mut t2) = (0.3, 0.3);
        let a = run(&mut ev, n, dt, torque, speed, &mut t1);
        let b = run(&mut rf, n, dt, torque, speed, &mut t2);
        let diff = rms(a
            .iter()
            .zip(&b)
            .flat_map(|(x, y)| (0..3).map(move |k| x.i_abc[k] - y.i_abc[k])));
        let size = rms(b.iter().flat_map(|y| y.i_abc.into_iter()));
        let tdiff = rms(a.iter().zip(&b).map(|(x, y)| x.torque_mean - y.torque_mean));
        let tmean = b.iter().map(|y| y.torque_mean).sum::<f64>() / n as f64;
        let fs: Vec<f64> = a.iter().map(|s| s.f_s).collect();
        (diff / size, tdiff / tmean.abs().max(1.0), fs, ev.stats())
    }

    #[test]
    fn event_driven_matches_fixed_step_reference() {
        let dt = 20e-6;
        // 300 rpm/2 kHz, 600 rpm/5 kHz, 750 rpm/6.25 kHz, and a ramp through the
        // 550 rpm threshold (4 -> 5 kHz); 0.2 µs reference.
        let ramp = |k: usize| 530.0 + 40.0 * k as f64 / 400.0;
        type Case<'a> = (&'a str, f64, usize, &'a dyn Fn(usize) -> f64);
        let cases: [Case; 4] = [
            ("300 rpm, 450 N m", 450.0, 500, &|_| 300.0),
            ("600 rpm, 200 N m", 200.0, 300, &|_| 600.0),
            ("750 rpm, 450 N m", 450.0, 300, &|_| 750.0),
            ("530->570 rpm, 300 N m", 300.0, 400, &ramp),
        ];
        let mut openings = 0;
        for (name, torque, n, speed) in cases {
            let (ei, et, fs, stats) = compare_cfg(None, torque, n, dt, speed, 0.2e-6);
            println!(
                "{name}: current RMS diff / RMS = {:.4} %, torque RMS diff / mean = {:.4} %, {stats:?}",
                100.0 * ei,
                100.0 * et
            );
            assert!(ei < 0.01, "{name}: {ei}");
            if name.starts_with("530") {
                assert_eq!(fs[0], 4000.0);
                assert_eq!(*fs.last().unwrap(), 5000.0);
            }
            openings += stats.leg_openings;
        }
        // The zero-current clamp in the dead time was exercised.
        assert!(openings > 0);
    }

    #[test]
    fn event_driven_matches_reference_salient_and_device_drops() {
        // Salient machine (L_q = 1.6 L_d; the open-leg dynamics then use RK4)
        // and device drops (every leg sign-dependent: zero crossings matter in
        // every state).
        let mut salient = PmsmDriveConfig::six_by_six_iwm();
        salient.motor.l_q = 1.6 * salient.motor.l_d;
        let mut drops = PmsmDriveConfig::six_by_six_iwm();
        drops.inverter.device_drops = Some(crate::machines::inverter::DeviceDrops {
            v_switch: 1.8,
            v_diode: 1.4,
        });
        for (name, cfg, torque) in [
            ("salient", &salient, 200.0),
            ("device drops", &drops, 100.0),
        ] {
            let (ei, et, _, stats) = compare_cfg(Some(cfg), torque, 300, 20e-6, |_| 600.0, 0.2e-6);
            println!(
                "{name}, 600 rpm, {torque} N m: current {:.4} %, torque {:.4} %, {stats:?}",
                100.0 * ei,
                100.0 * et
            );
            assert!(ei < 0.01, "{name}: {ei}");
            assert!(
                stats.zero_crossings > 0,
                "{name}: zero crossings must occur"
            );
        }
    }

    #[test]
    fn low_current_reference_converges_to_event_driven() {
        // At 15 N m (2.7 A) the 0.2 µs reference's own edge quantisation
        // (±0.1 µs per edge, ≈ 0.08 A RMS) is a visible fraction of the current;
        // refining the reference step must close the gap to the exact solution.
        let (e_coarse, _, _, _) = compare_cfg(None, 15.0, 500, 20e-6, |_| 300.0, 0.2e-6);
        let (e_fine, _, _, _) = compare_cfg(None, 15.0, 500, 20e-6, |_| 300.0, 0.05e-6);
        println!(
            "300 rpm, 15 N m: 0.2 us reference {:.3} %, 0.05 us reference {:.3} %",
            100.0 * e_coarse,
            100.0 * e_fine
        );
        assert!(e_fine < 0.01, "{e_fine}");
        assert!(e_fine < 0.5 * e_coarse, "{e_fine} vs {e_coarse}");
    }

    #[test]
    fn mechanical_step_size_does_not_change_the_result() {
        let cfg = PmsmDriveConfig::six_by_six_iwm();
        let mut a = PmsmDrive::new(&cfg).unwrap();
        let mut b = PmsmDrive::new(&cfg).unwrap();
        let w = 600.0 * RPM;
        let (mut ta, mut tb) = (0.0, 0.0);
        for _ in 0..10 {
            let mut impulse = 0.0;
            for _ in 0..20 {
                impulse += 50e-6 * a.advance(50e-6, ta, w, 450.0).torque_mean;
                ta += w * 50e-6;
            }
            let sb = b.advance(1e-3, tb, w, 450.0);
            tb += w * 1e-3;
            let ia = a.phase_currents();
            for k in 0..3 {
                assert!(
                    (ia[k] - sb.i_abc[k]).abs() < 1e-6,
                    "{ia:?} vs {:?}",
                    sb.i_abc
                );
            }
            assert!((impulse - 1e-3 * sb.torque_mean).abs() < 1e-9 * 450.0);
        }
    }

    #[test]
    fn rated_point_steady_state() {
        let mut d = PmsmDrive::new(&PmsmDriveConfig::six_by_six_iwm()).unwrap();
        let mut th = 0.0;
        let dt = 10e-6;
        let _ = run(&mut d, 6000, dt, 450.0, |_| 750.0, &mut th);
        let w = run(&mut d, 2000, dt, 450.0, |_| 750.0, &mut th); // 4 electrical periods
        let t_mean = w.iter().map(|s| s.torque_mean).sum::<f64>() / w.len() as f64;
        let iq_mean = w.iter().map(|s| s.i_q).sum::<f64>() / w.len() as f64;
        let id_mean = w.iter().map(|s| s.i_d).sum::<f64>() / w.len() as f64;
        let ripple = rms(w.iter().map(|s| s.torque_mean - t_mean));
        println!(
            "750 rpm: T = {t_mean:.3} N m (ripple RMS {ripple:.2}), i_q = {iq_mean:.3} A, i_d = {id_mean:.3} A, f_s = {}",
            w[0].f_s
        );
        assert_eq!(w[0].f_s, 6250.0);
        assert!((t_mean - 450.0).abs() < 4.5, "{t_mean}");
        assert!(
            (iq_mean - 57.7 * SQRT_2).abs() < 0.01 * 57.7 * SQRT_2,
            "{iq_mean}"
        );
        assert!(id_mean.abs() < 1.0);
        assert!((w[0].i_q_ref - 57.7 * SQRT_2).abs() < 1e-9);
    }

    struct SpectrumCase {
        amp: Vec<f64>,
        df: f64,
        floor: f64,
        fundamental: f64,
    }

    impl SpectrumCase {
        fn at(&self, f: f64) -> f64 {
            let k = (f / self.df).round() as usize;
            self.amp[k]
        }
        /// Detection criterion: the bin is more than 20 dB above the median floor
        /// of 0 < f < 3 f_s *and* above −80 dB re the fundamental. The second
        /// term matters because the simulation has no noise: after settling the
        /// median floor sits near 1e-7 A, where the leakage of the start-up
        /// transient (decaying with L/R = 15 ms) would otherwise count as a line.
        fn present(&self, f: f64) -> bool {
            self.at(f) > (10.0 * self.floor).max(1e-4 * self.fundamental)
        }
    }

    fn current_spectrum(rpm: f64, dead_time: bool, open_loop: bool) -> (SpectrumCase, f64, f64) {
        let mut cfg = PmsmDriveConfig::six_by_six_iwm();
        cfg.no_dead_time = !dead_time;
        if open_loop {
            // Feed-forward only: the voltage reference is a clean rotating vector.
            cfg.control.current_pi = CurrentPiDesign::Manual { kp: 1e-9, ki: 0.0 };
        }
        let mut d = PmsmDrive::new(&cfg).unwrap();
        let dt = 10e-6;
        let mut th = 0.0;
        // Settle 0.25 s (the PI zero cancels the plant pole, so the integrators
        // converge with L/R = 15 ms), then a 0.1 s window: an integer number of
        // periods of f_c and f_s, so every line falls on a 10 Hz bin.
        let _ = run(&mut d, 25000, dt, 450.0, |_| rpm, &mut th);
        let w = run(&mut d, 10000, dt, 450.0, |_| rpm, &mut th);
        let ia: Vec<f64> = w.iter().map(|s| s.i_abc[0]).collect();
        let amp = amplitude_spectrum(&ia);
        let df = 1.0 / (ia.len() as f64 * dt);
        let fs = w[0].f_s;
        let nb = (3.0 * fs / df) as usize;
        let mut sorted: Vec<f64> = amp[1..nb].to_vec();
        sorted.sort_by(|p, q| p.total_cmp(q));
        let floor = sorted[sorted.len() / 2];
        let fc = 16.0 * rpm / 60.0;
        let fundamental = amp[(fc / df).round() as usize];
        (
            SpectrumCase {
                amp,
                df,
                floor,
                fundamental,
            },
            fs,
            fc,
        )
    }

    #[test]
    fn phase_current_spectrum_orders() {
        for rpm in [300.0, 600.0] {
            let (sp, fs, fc) = current_spectrum(rpm, true, false);
            let (nd, _, _) = current_spectrum(rpm, false, false);
            let fund = sp.at(fc);
            println!(
                "{rpm} rpm: f_c = {fc} Hz, f_s = {fs} Hz, floor {:.2e} A, fundamental {fund:.3} A",
                sp.floor
            );
            let show = |label: &str, f: f64| {
                println!(
                    "  {label:>12} {f:7.0} Hz: {:.4} A ({:+.1} dB re floor); no dead time {:.4} A",
                    sp.at(f),
                    20.0 * (sp.at(f) / sp.floor).log10(),
                    nd.at(f)
                )
            };
            for (label, f) in [
                ("f_c", fc),
                ("5 f_c", 5.0 * fc),
                ("7 f_c", 7.0 * fc),
                ("11 f_c", 11.0 * fc),
                ("2 f_c", 2.0 * fc),
                ("3 f_c", 3.0 * fc),
                ("4 f_c", 4.0 * fc),
                ("f_s - 4 f_c", fs - 4.0 * fc),
                ("f_s - 2 f_c", fs - 2.0 * fc),
                ("f_s - f_c", fs - fc),
                ("f_s", fs),
                ("f_s + f_c", fs + fc),
                ("f_s + 2 f_c", fs + 2.0 * fc),
                ("f_s + 4 f_c", fs + 4.0 * fc),
                ("2 f_s - f_c", 2.0 * fs - fc),
                ("2 f_s + f_c", 2.0 * fs + fc),
            ] {
                show(label, f);
            }
            // Expected orders are present (> 20 dB above the median floor).
            for f in [
                fc,
                5.0 * fc,
                7.0 * fc,
                fs - 2.0 * fc,
                fs + 2.0 * fc,
                fs - 4.0 * fc,
                fs + 4.0 * fc,
            ] {
                assert!(sp.present(f), "{rpm} rpm: {f} Hz missing");
            }
            // The 5th and 7th come from the dead time: >= 10 dB weaker without it.
            for h in [5.0, 7.0] {
                assert!(sp.at(h * fc) > 3.16 * nd.at(h * fc), "{rpm} rpm: {h} f_c");
            }
            // First carrier group: f_s ± 2 f_c above the regular-sampling lines f_s ± f_c.
            assert!(sp.at(fs - fc) < sp.at(fs - 2.0 * fc) && sp.at(fs + fc) < sp.at(fs + 2.0 * fc));
            // Nothing large elsewhere: (a) baseband orders other than 6k ± 1 below 1 %
            // of the fundamental; (b) bins off the lattice k1 f_s + k2 f_c not detected.
            for h in [2.0, 3.0, 4.0, 6.0, 8.0, 9.0, 10.0] {
                assert!(
                    sp.at(h * fc) < 0.01 * fund,
                    "{rpm} rpm: {h} f_c = {}",
                    sp.at(h * fc)
                );
            }
            let lattice = {
                let g = gcd(fs.round() as u64, fc.round() as u64) as f64;
                move |f: f64| (f / g - (f / g).round()).abs() < 1e-9
            };
            let mut worst: (f64, f64) = (0.0, 0.0);
            for k in 1..sp.amp.len() {
                let f = k as f64 * sp.df;
                if !lattice(f) && sp.amp[k] > worst.1 {
                    worst = (f, sp.amp[k]);
                }
            }
            println!(
                "  largest off-lattice bin: {:.0} Hz, {:.2e} A",
                worst.0, worst.1
            );
            assert!(
                !sp.present(worst.0),
                "{rpm} rpm: off-lattice line at {} Hz",
                worst.0
            );
        }
    }

    #[test]
    fn open_loop_svpwm_has_no_carrier_line_in_the_phase_current() {
        // With a clean rotating reference, the carrier harmonic f_s (n = 0) of the
        // leg voltages is identical in all legs (zero sequence) and cancels in the
        // isolated-neutral phase currents.
        let (sp, fs, fc) = current_spectrum(600.0, false, true);
        println!(
            "open loop, 600 rpm: f_s {:.2e} A, f_s - 2 f_c {:.3} A, f_s - f_c {:.3} A",
            sp.at(fs),
            sp.at(fs - 2.0 * fc),
            sp.at(fs - fc)
        );
        assert!(sp.at(fs) < 1e-3 * sp.at(fs - 2.0 * fc));
        assert!(sp.present(fs - fc), "regular-sampling sideband f_s - f_c");
    }

    fn gcd(a: u64, b: u64) -> u64 {
        if b == 0 { a } else { gcd(b, a % b) }
    }

    #[test]
    fn switching_frequency_changes_only_at_period_boundaries() {
        let mut d = PmsmDrive::new(&PmsmDriveConfig::six_by_six_iwm()).unwrap();
        let dt = 10e-6;
        let n = 10000;
        let speed = |k: usize| 300.0 + 400.0 * k as f64 / n as f64; // 300 -> 700 rpm in 0.1 s
        let mut th = 0.0;
        let mut periods: Vec<PwmPeriod> = Vec::new();
        for k in 0..n {
            let w = speed(k) * RPM;
            let s = d.advance(dt, th, w, 300.0);
            th += w * dt;
            let cur = d.pwm.as_ref().unwrap().timeline.cur;
            assert!((s.f_s - 1.0 / cur.period).abs() < 1e-9);
            if periods.last().is_none_or(|p| p.t_start != cur.t_start) {
                periods.push(cur);
            }
        }
        let allowed = [2000.0, 2500.0, 4000.0, 5000.0, 6250.0];
        let mut changes = Vec::new();
        for w in periods.windows(2) {
            assert_eq!(w[1].t_start, w[0].t_end(), "periods must be contiguous");
            let (f0, f1) = (1.0 / w[0].period, 1.0 / w[1].period);
            assert!(allowed.iter().any(|&a| (a - f1).abs() < 1e-6));
            if (f0 - f1).abs() > 1e-6 {
                assert!(f1 > f0);
                changes.push((w[1].t_start, f1));
            }
        }
        assert_eq!(changes.len(), 4, "{changes:?}");
        // Each change happens within two periods after the speed crossed its threshold.
        for ((t, f), thr) in changes.iter().zip([350.0, 450.0, 550.0, 664.0]) {
            let t_cross = (thr - 300.0) / 400.0 * n as f64 * dt;
            assert!(
                *t >= t_cross && *t <= t_cross + 2.0 / 2000.0 + dt,
                "f {f} at {t}, crossing {t_cross}"
            );
        }
    }

    #[test]
    fn ablation_switches() {
        // Ideal sinusoidal currents.
        let mut cfg = PmsmDriveConfig::six_by_six_iwm();
        cfg.ideal_currents = true;
        let mut d = PmsmDrive::new(&cfg).unwrap();
        let w = 600.0 * RPM;
        let s = d.advance(1e-3, 0.2, w, 450.0);
        assert!((s.torque_mean - 450.0).abs() < 1e-9 && s.f_s == 0.0);
        assert!((s.i_q - 57.7 * SQRT_2).abs() < 1e-9 && s.i_d == 0.0);
        let th1 = 16.0 * (0.2 + w * 1e-3);
        assert!((s.i_abc[0] + 57.7 * SQRT_2 * th1.sin()).abs() < 1e-9);
        // Mean over the step against direct quadrature of -î sin θ.
        let th0 = 16.0 * 0.2;
        let nq = 100000;
        let num = (0..nq)
            .map(|k| -(57.7 * SQRT_2) * (th0 + (th1 - th0) * (k as f64 + 0.5) / nq as f64).sin())
            .sum::<f64>()
            / nq as f64;
        assert!((s.i_abc_mean[0] - num).abs() < 1e-6);
        // Over-limit demand is clamped at the overload current.
        let s2 = d.advance(1e-3, 0.2, w, 5000.0);
        assert!((s2.i_q - 130.0 * SQRT_2).abs() < 1e-9);
        // Fixed switching frequency.
        let mut cfg = PmsmDriveConfig::six_by_six_iwm();
        cfg.fixed_switching_frequency_hz = Some(5000.0);
        let mut d = PmsmDrive::new(&cfg).unwrap();
        assert_eq!(d.advance(1e-3, 0.0, 300.0 * RPM, 100.0).f_s, 5000.0);
        let mut d = PmsmDrive::new(&PmsmDriveConfig::six_by_six_iwm()).unwrap();
        assert_eq!(d.advance(1e-3, 0.0, 300.0 * RPM, 100.0).f_s, 2000.0);
        // No dead time: no dead-time events at all.
        let mut cfg = PmsmDriveConfig::six_by_six_iwm();
        cfg.no_dead_time = true;
        let mut d = PmsmDrive::new(&cfg).unwrap();
        let mut th = 0.0;
        let _ = run(&mut d, 1000, 10e-6, 15.0, |_| 300.0, &mut th);
        assert_eq!(d.stats().zero_crossings, 0);
        assert_eq!(d.stats().leg_openings, 0);
    }

    #[test]
    fn standstill_zero_torque_stays_at_zero_current() {
        let mut d = PmsmDrive::new(&PmsmDriveConfig::six_by_six_iwm()).unwrap();
        for _ in 0..100 {
            let s = d.advance(1e-4, 0.0, 0.0, 0.0);
            assert!(s.i_abc.iter().all(|i| i.abs() < 1e-9), "{:?}", s.i_abc);
            assert!(s.torque_mean.abs() < 1e-9);
        }
        // Torque at standstill builds the current.
        let mut th = 0.0;
        let w = run(&mut d, 500, 10e-6, 450.0, |_| 0.0, &mut th);
        let last = w.last().unwrap();
        assert!((last.i_q - 57.7 * SQRT_2).abs() < 3.0, "{}", last.i_q);
    }

    #[test]
    fn benchmark_helper_runs() {
        let r = simulate_constant_speed(
            &PmsmDriveConfig::six_by_six_iwm(),
            IntegratorKind::EventDriven,
            600.0,
            450.0,
            2e-3,
            50e-6,
        )
        .unwrap();
        assert_eq!(r.torque.len(), 40);
        assert!(r.stats.sub_intervals > 0);
    }
}

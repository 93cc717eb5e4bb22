//! Target speed profiles and the longitudinal driver.
//!
//! A [`SpeedProfile`] gives the target speed `v*(t)` [m/s] and acceleration
//! `a*(t)` [m/s²], or "coast" (no drive force), from a list of segments run
//! one after another:
//! - `accelerate`: `v* = v₀ + a (t − t₀)` up to `target_kmh`, `a* = a`
//!   (the EV paper's run: 0 → 65 km/h at 1.5 m/s², then hold);
//! - `cruise`: `v*` constant for `duration_s` (the previous target, or
//!   `speed_kmh`);
//! - `coast`: no drive force for `duration_s`; the vehicle slows by its
//!   resistances;
//! - `brake`: `v* = v₀ − d (t − t₀)` down to `target_kmh` (default 0: to
//!   rest), `a* = −d`.
//!
//! After the last segment the final target speed is held (or coasting goes
//! on, if the last segment coasts). A ramp that follows a coast starts from
//! the measured speed at that moment and runs towards its target at the given
//! rate in whichever direction is needed; every other start speed is known
//! when the profile is built and checked (an `accelerate` must speed up, a
//! `brake` slow down). Shorthands: `launch` (from rest to `target_kmh` at
//! `accel_mps2`, then hold) and `constant` (`speed_kmh` forever).
//!
//! [`SpeedController`]: force demand
//! `F = m a* + R(v*) + k_p e + k_i ∫e dt`, `e = v* − v` \[N\], clamped to
//! `[−max_brake_force_n, max_drive_force_n]`, using
//! [`crate::machines::controllers::Pi`] (integration stops while saturated).
//! `m` is the vehicle's translational mass — include the rotating inertia as
//! `Σ I/r²` if the plant has it — and `R` the road load
//! ([`crate::operation::resistance::RoadLoad`]). In coast the demand is 0 and
//! the integrator is frozen. The caller converts `F` into wheel or motor
//! torques. [`SpeedControllerSpec::critically_damped`] gives gains for a
//! double closed-loop pole at `−1/τ` on the point-mass error dynamics
//! `m ë + k_p ė + k_i e = 0`: `k_p = 2m/τ`, `k_i = m/τ²`.
//!
//! Left out: driver reaction delay, gear shifting, traction limits (the tyre
//! model limits what the wheels transmit).

use serde::Deserialize;

use crate::machines::controllers::Pi;
use crate::operation::resistance::RoadLoad;

const KMH: f64 = 1.0 / 3.6;

#[derive(Debug, thiserror::Error)]
pub enum ProfileError {
    #[error("speed profile `{name}`: {reason}")]
    InvalidParameter { name: String, reason: String },
}

fn bad(name: impl Into<String>, reason: impl Into<String>) -> ProfileError {
    ProfileError::InvalidParameter {
        name: name.into(),
        reason: reason.into(),
    }
}

/// One segment of a speed sequence (TOML table tagged by `type`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum SegmentSpec {
    /// Speed up to `target_kmh` at `accel_mps2` (> 0).
    Accelerate { target_kmh: f64, accel_mps2: f64 },
    /// Hold for `duration_s`; `speed_kmh` defaults to the previous target
    /// (required after a coast).
    Cruise {
        duration_s: f64,
        #[serde(default)]
        speed_kmh: Option<f64>,
    },
    /// No drive force for `duration_s`.
    Coast { duration_s: f64 },
    /// Slow down at `decel_mps2` (> 0) to `target_kmh` (default 0: to rest).
    Brake {
        decel_mps2: f64,
        #[serde(default)]
        target_kmh: Option<f64>,
    },
}

/// Speed profile (TOML table tagged by `type`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum SpeedProfileSpec {
    /// From rest to `target_kmh` at `accel_mps2`, then hold.
    Launch { target_kmh: f64, accel_mps2: f64 },
    /// `speed_kmh` from t = 0 on.
    Constant { speed_kmh: f64 },
    /// Start at `initial_kmh`, then run `segments` in order.
    Sequence {
        initial_kmh: f64,
        segments: Vec<SegmentSpec>,
    },
}

#[derive(Clone, Debug, PartialEq)]
enum Seg {
    /// Ramp to `v_end` at rate magnitude `rate`.
    Ramp {
        v_end: f64,
        rate: f64,
    },
    /// Hold `v` (None: the previous target) for `duration`.
    Hold {
        v: Option<f64>,
        duration: f64,
    },
    Coast {
        duration: f64,
    },
}

/// Target of the driver at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpeedTarget {
    /// Track `speed_mps` with feed-forward acceleration `accel_mps2`.
    Track { speed_mps: f64, accel_mps2: f64 },
    /// No drive force.
    Coast,
}

/// Executes a speed profile; see the module doc.
#[derive(Clone, Debug)]
pub struct SpeedProfile {
    initial: f64,
    segs: Vec<Seg>,
    idx: usize,
    t0: f64,
    /// Target speed at the start of the current segment (None after a coast
    /// until latched from the measured speed).
    v0: Option<f64>,
}

fn check_speed(name: &str, v_kmh: f64) -> Result<f64, ProfileError> {
    if v_kmh.is_finite() && v_kmh >= 0.0 {
        Ok(v_kmh * KMH)
    } else {
        Err(bad(name, format!("{v_kmh} must be finite and ≥ 0 km/h")))
    }
}

/// A ramp segment to `target_kmh` at `rate` = (key, value [m/s²]): checks
/// it and that it ends above (`rising`) or below the speed before it, when
/// that is known; pushes it and returns its end speed [m/s].
fn ramp(
    segs: &mut Vec<Seg>,
    known: Option<f64>,
    n: &dyn Fn(&str) -> String,
    target_kmh: f64,
    (rate_key, rate): (&str, f64),
    rising: bool,
) -> Result<f64, ProfileError> {
    let v = check_speed(&n("target_kmh"), target_kmh)?;
    let rate = check_pos(&n(rate_key), rate, "m/s²")?;
    if let Some(v0) = known {
        if (rising && v <= v0) || (!rising && v >= v0) {
            let (shown, how) = if rising {
                (target_kmh, "does not exceed")
            } else {
                (v / KMH, "is not below")
            };
            return Err(bad(
                n("target_kmh"),
                format!("{shown} km/h {how} the speed before it ({} km/h)", v0 / KMH),
            ));
        }
    }
    segs.push(Seg::Ramp { v_end: v, rate });
    Ok(v)
}

fn check_pos(name: &str, v: f64, unit: &str) -> Result<f64, ProfileError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(bad(name, format!("{v} must be finite and > 0 {unit}")))
    }
}

impl SpeedProfile {
    pub fn new(spec: &SpeedProfileSpec) -> Result<Self, ProfileError> {
        let (initial, segs) = match spec {
            SpeedProfileSpec::Launch {
                target_kmh,
                accel_mps2,
            } => {
                let v = check_speed("target_kmh", *target_kmh)?;
                let a = check_pos("accel_mps2", *accel_mps2, "m/s²")?;
                (0.0, vec![Seg::Ramp { v_end: v, rate: a }])
            }
            SpeedProfileSpec::Constant { speed_kmh } => {
                (check_speed("speed_kmh", *speed_kmh)?, vec![])
            }
            SpeedProfileSpec::Sequence {
                initial_kmh,
                segments,
            } => {
                let v_init = check_speed("initial_kmh", *initial_kmh)?;
                if segments.is_empty() {
                    return Err(bad(
                        "segments",
                        "empty; give at least one segment (or use type = \"constant\")",
                    ));
                }
                let mut known = Some(v_init);
                let mut segs = Vec::new();
                for (i, s) in segments.iter().enumerate() {
                    let n = |field: &str| format!("segments[{i}].{field}");
                    match s {
                        SegmentSpec::Accelerate {
                            target_kmh,
                            accel_mps2,
                        } => {
                            let rate = ("accel_mps2", *accel_mps2);
                            known = Some(ramp(&mut segs, known, &n, *target_kmh, rate, true)?);
                        }
                        SegmentSpec::Brake {
                            decel_mps2,
                            target_kmh,
                        } => {
                            let rate = ("decel_mps2", *decel_mps2);
                            let target = target_kmh.unwrap_or(0.0);
                            known = Some(ramp(&mut segs, known, &n, target, rate, false)?);
                        }
                        SegmentSpec::Cruise {
                            duration_s,
                            speed_kmh,
                        } => {
                            let dur = check_pos(&n("duration_s"), *duration_s, "s")?;
                            let v = match speed_kmh {
                                Some(s) => Some(check_speed(&n("speed_kmh"), *s)?),
                                None if known.is_none() => {
                                    return Err(bad(
                                        n("speed_kmh"),
                                        "required after a coast segment (the speed reached is not known in advance)",
                                    ));
                                }
                                None => None,
                            };
                            if let Some(v) = v {
                                known = Some(v);
                            }
                            segs.push(Seg::Hold { v, duration: dur });
                        }
                        SegmentSpec::Coast { duration_s } => {
                            let dur = check_pos(&n("duration_s"), *duration_s, "s")?;
                            segs.push(Seg::Coast { duration: dur });
                            known = None;
                        }
                    }
                }
                (v_init, segs)
            }
        };
        Ok(Self {
            initial,
            segs,
            idx: 0,
            t0: 0.0,
            v0: Some(initial),
        })
    }

    /// Speed at t = 0 [m/s] (to initialize the vehicle).
    pub fn initial_speed_mps(&self) -> f64 {
        self.initial
    }

    /// Target at time `t_s` (non-decreasing between calls, starting at 0);
    /// `measured_speed_mps` is used only to start a ramp or hold after a
    /// coast.
    pub fn update(&mut self, t_s: f64, measured_speed_mps: f64) -> SpeedTarget {
        loop {
            let v0 = match self.v0 {
                Some(v) => v,
                None => {
                    // Start of a segment after a coast: latch the measured speed.
                    let v = measured_speed_mps.max(0.0);
                    if self.idx < self.segs.len() {
                        self.v0 = Some(v);
                    }
                    v
                }
            };
            let Some(seg) = self.segs.get(self.idx) else {
                // After the last segment.
                return match self.segs.last() {
                    Some(Seg::Coast { .. }) => SpeedTarget::Coast,
                    _ => SpeedTarget::Track {
                        speed_mps: v0,
                        accel_mps2: 0.0,
                    },
                };
            };
            let tau = t_s - self.t0;
            match *seg {
                Seg::Ramp { v_end, rate } => {
                    let a = if v_end >= v0 { rate } else { -rate };
                    let dur = (v_end - v0) / a;
                    if tau < dur {
                        return SpeedTarget::Track {
                            speed_mps: v0 + a * tau,
                            accel_mps2: a,
                        };
                    }
                    self.next(dur, Some(v_end));
                }
                Seg::Hold { v, duration } => {
                    let v = v.unwrap_or(v0);
                    if tau < duration {
                        return SpeedTarget::Track {
                            speed_mps: v,
                            accel_mps2: 0.0,
                        };
                    }
                    self.next(duration, Some(v));
                }
                Seg::Coast { duration } => {
                    if tau < duration {
                        return SpeedTarget::Coast;
                    }
                    self.next(duration, None);
                }
            }
        }
    }

    fn next(&mut self, duration: f64, v_end: Option<f64>) {
        self.t0 += duration;
        self.idx += 1;
        self.v0 = v_end;
    }
}

/// Speed controller gains and limits (TOML).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedControllerSpec {
    /// Proportional gain [N/(m/s)].
    pub kp_n_s_per_m: f64,
    /// Integral gain [N/m] (N per (m/s)·s).
    pub ki_n_per_m: f64,
    /// Largest drive force \[N\] (> 0).
    pub max_drive_force_n: f64,
    /// Largest braking force \[N\] (> 0), applied as a negative demand.
    pub max_brake_force_n: f64,
}

impl SpeedControllerSpec {
    /// Gains for a critically damped speed loop with time constant `tau_s`
    /// on a point mass `mass_kg`: `k_p = 2m/τ`, `k_i = m/τ²`.
    pub fn critically_damped(
        mass_kg: f64,
        tau_s: f64,
        max_drive_force_n: f64,
        max_brake_force_n: f64,
    ) -> Self {
        Self {
            kp_n_s_per_m: 2.0 * mass_kg / tau_s,
            ki_n_per_m: mass_kg / (tau_s * tau_s),
            max_drive_force_n,
            max_brake_force_n,
        }
    }
}

/// PI speed controller with feed-forward; see the module doc.
#[derive(Clone, Debug)]
pub struct SpeedController {
    pi: Pi,
    mass_kg: f64,
    road_load: RoadLoad,
    max_drive: f64,
    max_brake: f64,
}

impl SpeedController {
    pub fn new(
        spec: &SpeedControllerSpec,
        mass_kg: f64,
        road_load: RoadLoad,
    ) -> Result<Self, ProfileError> {
        let nonneg = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err(bad(name, format!("{v} must be finite and ≥ 0")))
            }
        };
        let kp = nonneg("kp_n_s_per_m", spec.kp_n_s_per_m)?;
        let ki = nonneg("ki_n_per_m", spec.ki_n_per_m)?;
        let max_drive = check_pos("max_drive_force_n", spec.max_drive_force_n, "N")?;
        let max_brake = check_pos("max_brake_force_n", spec.max_brake_force_n, "N")?;
        let mass_kg = check_pos("mass_kg", mass_kg, "kg")?;
        Ok(Self {
            pi: Pi::new(kp, ki, -max_brake, max_drive),
            mass_kg,
            road_load,
            max_drive,
            max_brake,
        })
    }

    /// Feed-forward force `m a* + R(v*)` \[N\] (pure).
    pub fn feed_forward_n(&self, speed_mps: f64, accel_mps2: f64) -> f64 {
        self.mass_kg * accel_mps2 + self.road_load.force_n(speed_mps)
    }

    /// Total longitudinal force demand \[N\] for the target and measured speed,
    /// advancing the integrator by `dt_s`.
    pub fn update(&mut self, target: SpeedTarget, measured_speed_mps: f64, dt_s: f64) -> f64 {
        match target {
            SpeedTarget::Coast => 0.0,
            SpeedTarget::Track {
                speed_mps,
                accel_mps2,
            } => {
                let ff = self.feed_forward_n(speed_mps, accel_mps2);
                // The PI clamp leaves room for the feed-forward, so the total
                // respects the limits and the anti-windup sees the saturation.
                self.pi.min = -self.max_brake - ff;
                self.pi.max = self.max_drive - ff;
                if self.pi.min > self.pi.max {
                    // Feed-forward alone exceeds a limit.
                    return ff.clamp(-self.max_brake, self.max_drive);
                }
                let fb = self.pi.update(speed_mps - measured_speed_mps, dt_s);
                (ff + fb).clamp(-self.max_brake, self.max_drive)
            }
        }
    }
}

/// Result of one driver update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LongitudinalDemand {
    /// Total longitudinal force demand \[N\] (negative: braking).
    pub force_n: f64,
    pub target: SpeedTarget,
}

/// Speed profile plus speed controller.
#[derive(Clone, Debug)]
pub struct Driver {
    pub profile: SpeedProfile,
    pub controller: SpeedController,
}

impl Driver {
    /// Target at `t_s` and the force demand for the step `dt_s`.
    pub fn update(&mut self, t_s: f64, dt_s: f64, measured_speed_mps: f64) -> LongitudinalDemand {
        let target = self.profile.update(t_s, measured_speed_mps);
        let force_n = self.controller.update(target, measured_speed_mps, dt_s);
        LongitudinalDemand { force_n, target }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::operation::resistance::{RoadLoadSpec, STANDARD_GRAVITY_MPS2};

    fn track(t: SpeedTarget) -> (f64, f64) {
        match t {
            SpeedTarget::Track {
                speed_mps,
                accel_mps2,
            } => (speed_mps, accel_mps2),
            SpeedTarget::Coast => panic!("unexpected coast"),
        }
    }

    #[test]
    fn launch_ramps_then_holds() {
        let mut p = SpeedProfile::new(&SpeedProfileSpec::Launch {
            target_kmh: 65.0,
            accel_mps2: 1.5,
        })
        .unwrap();
        assert_eq!(p.initial_speed_mps(), 0.0);
        let (v, a) = track(p.update(5.0, 0.0));
        assert!((v - 7.5).abs() < 1e-12 && a == 1.5);
        let t_end = 65.0 / 3.6 / 1.5; // 12.037 s
        let (v, a) = track(p.update(t_end - 1e-6, 0.0));
        assert!((v - 65.0 / 3.6).abs() < 2e-6 && a == 1.5);
        let (v, a) = track(p.update(t_end + 1e-6, 0.0));
        assert!((v - 65.0 / 3.6).abs() < 1e-12 && a == 0.0);
        let (v, _) = track(p.update(100.0, 0.0));
        assert!((v - 65.0 / 3.6).abs() < 1e-12);
    }

    #[test]
    fn sequence_accelerate_cruise_coast_brake() {
        let spec: SpeedProfileSpec = toml::from_str(
            r#"
            type = "sequence"
            initial_kmh = 36
            segments = [
              { type = "accelerate", target_kmh = 72, accel_mps2 = 2.0 },
              { type = "cruise", duration_s = 3.0 },
              { type = "coast", duration_s = 2.0 },
              { type = "accelerate", target_kmh = 72, accel_mps2 = 1.0 },
              { type = "brake", decel_mps2 = 4.0 },
            ]
            "#,
        )
        .unwrap();
        let mut p = SpeedProfile::new(&spec).unwrap();
        assert!((p.initial_speed_mps() - 10.0).abs() < 1e-12);
        // 10 → 20 m/s at 2 m/s²: 5 s.
        let (v, a) = track(p.update(2.5, 0.0));
        assert!((v - 15.0).abs() < 1e-12 && a == 2.0);
        let (v, a) = track(p.update(6.0, 0.0));
        assert!((v - 20.0).abs() < 1e-12 && a == 0.0);
        assert_eq!(p.update(8.5, 19.0), SpeedTarget::Coast);
        // Coast ends at 10 s; measured 18 m/s is latched: ramp 18 → 20 at 1 m/s².
        let (v, a) = track(p.update(10.5, 18.0));
        assert!((v - 18.5).abs() < 1e-12 && a == 1.0, "{v}");
        // Ramp ends at 12 s; brake 20 → 0 at 4 m/s²: 5 s, to 17 s.
        let (v, a) = track(p.update(13.0, 0.0));
        assert!((v - 16.0).abs() < 1e-12 && a == -4.0);
        let (v, a) = track(p.update(30.0, 0.0));
        assert!(v == 0.0 && a == 0.0);
    }

    #[test]
    fn ramp_after_coast_goes_down_if_needed() {
        let spec = SpeedProfileSpec::Sequence {
            initial_kmh: 72.0,
            segments: vec![
                SegmentSpec::Coast { duration_s: 1.0 },
                SegmentSpec::Accelerate {
                    target_kmh: 36.0,
                    accel_mps2: 2.0,
                },
            ],
        };
        let mut p = SpeedProfile::new(&spec).unwrap();
        assert_eq!(p.update(0.5, 20.0), SpeedTarget::Coast);
        let (v, a) = track(p.update(2.0, 19.0)); // latched 19 at t = 2 (coast ended at 1)
        assert!((v - 17.0).abs() < 1e-12 && a == -2.0, "{v}");
        // Final coast continues forever.
        let spec = SpeedProfileSpec::Sequence {
            initial_kmh: 50.0,
            segments: vec![SegmentSpec::Coast { duration_s: 1.0 }],
        };
        let mut p = SpeedProfile::new(&spec).unwrap();
        assert_eq!(p.update(100.0, 3.0), SpeedTarget::Coast);
    }

    #[test]
    fn bad_profiles_are_rejected() {
        let seq = |segments: Vec<SegmentSpec>| {
            SpeedProfile::new(&SpeedProfileSpec::Sequence {
                initial_kmh: 50.0,
                segments,
            })
        };
        let name = |r: Result<SpeedProfile, ProfileError>| match r {
            Err(ProfileError::InvalidParameter { name, .. }) => name,
            Ok(_) => panic!("accepted"),
        };
        assert_eq!(name(seq(vec![])), "segments");
        assert_eq!(
            name(seq(vec![SegmentSpec::Accelerate {
                target_kmh: 40.0,
                accel_mps2: 1.0
            }])),
            "segments[0].target_kmh"
        );
        assert_eq!(
            name(seq(vec![SegmentSpec::Accelerate {
                target_kmh: 60.0,
                accel_mps2: 0.0
            }])),
            "segments[0].accel_mps2"
        );
        assert_eq!(
            name(seq(vec![SegmentSpec::Brake {
                decel_mps2: 3.0,
                target_kmh: Some(60.0)
            }])),
            "segments[0].target_kmh"
        );
        assert_eq!(
            name(seq(vec![
                SegmentSpec::Coast { duration_s: 1.0 },
                SegmentSpec::Cruise {
                    duration_s: 1.0,
                    speed_kmh: None
                }
            ])),
            "segments[1].speed_kmh"
        );
        assert_eq!(
            name(seq(vec![SegmentSpec::Coast { duration_s: -1.0 }])),
            "segments[0].duration_s"
        );
        assert_eq!(
            name(SpeedProfile::new(&SpeedProfileSpec::Launch {
                target_kmh: f64::NAN,
                accel_mps2: 1.0
            })),
            "target_kmh"
        );
        assert!(
            toml::from_str::<SpeedProfileSpec>(
                "type = \"launch\"\ntarget_kmh = 65\naccel_mps2 = 1.5\nspeed = 1\n"
            )
            .is_err()
        );
        assert!(
            toml::from_str::<SpeedProfileSpec>(
                "type = \"launch\"\ntarget_kmh = 65\naccel_mps2 = 1.5\n"
            )
            .is_ok()
        );
    }

    /// Point mass `m v̇ = F − R(v) − d` integrated with small steps.
    fn simulate(
        ctrl: &mut SpeedController,
        profile: &mut SpeedProfile,
        rl: &RoadLoad,
        m: f64,
        d: f64,
        t_end: f64,
    ) -> Vec<(f64, f64, f64)> {
        let dt = 1e-3;
        let mut v = profile.initial_speed_mps();
        let mut out = Vec::new();
        let mut t = 0.0;
        while t < t_end {
            let target = profile.update(t, v);
            let f = ctrl.update(target, v, dt);
            let vs = match target {
                SpeedTarget::Track { speed_mps, .. } => speed_mps,
                SpeedTarget::Coast => f64::NAN,
            };
            out.push((t, v, vs));
            v += dt * (f - rl.force_n(v) - d) / m;
            t += dt;
        }
        out
    }

    #[test]
    fn feed_forward_tracks_launch_and_pi_rejects_disturbance_as_designed() {
        let m = 1343.0;
        let rl = RoadLoad::new(
            &RoadLoadSpec {
                drag_coefficient: 0.3,
                frontal_area_m2: 2.2,
                air_density_kg_per_m3: None,
                rolling_coefficient: Some(0.012),
            },
            m,
            STANDARD_GRAVITY_MPS2,
        )
        .unwrap();
        let tau = 0.5;
        let spec = SpeedControllerSpec::critically_damped(m, tau, 1e5, 1e5);
        // No disturbance: feed-forward alone tracks; error only from the
        // explicit plant integration (O(dt)).
        let mut ctrl = SpeedController::new(&spec, m, rl.clone()).unwrap();
        let mut prof = SpeedProfile::new(&SpeedProfileSpec::Launch {
            target_kmh: 65.0,
            accel_mps2: 1.5,
        })
        .unwrap();
        let out = simulate(&mut ctrl, &mut prof, &rl, m, 0.0, 20.0);
        let max_err = out
            .iter()
            .map(|(_, v, vs)| (v - vs).abs())
            .fold(0.0, f64::max);
        assert!(max_err < 5e-3, "{max_err}");
        // Unmodelled constant resistance d from t = 0 at constant speed:
        // with z = ∫e: m z̈ + kp ż + ki z = d, so for kp = 2m/τ, ki = m/τ²
        // e(t) = ż = (d/m) t e^{−t/τ}, peak (d/m) τ/e at t = τ.
        let d = 500.0;
        let mut ctrl = SpeedController::new(&spec, m, rl.clone()).unwrap();
        let mut prof = SpeedProfile::new(&SpeedProfileSpec::Constant { speed_kmh: 50.0 }).unwrap();
        let out = simulate(&mut ctrl, &mut prof, &rl, m, d, 10.0);
        let (t_pk, e_pk) = out
            .iter()
            .map(|(t, v, vs)| (*t, vs - v))
            .fold((0.0, 0.0), |acc, x| if x.1 > acc.1 { x } else { acc });
        let e_theory = d / m * tau / std::f64::consts::E;
        eprintln!(
            "disturbance peak error {e_pk:.5} m/s at {t_pk:.3} s; theory {e_theory:.5} m/s at {tau} s"
        );
        assert!((e_pk / e_theory - 1.0).abs() < 0.02, "{e_pk} vs {e_theory}");
        assert!((t_pk - tau).abs() < 0.02);
        let e_end = out.last().map(|(_, v, vs)| vs - v).unwrap();
        assert!(e_end.abs() < 1e-3 * e_theory);
    }

    #[test]
    fn coast_gives_zero_force_and_limits_hold() {
        let m = 1000.0;
        let spec = SpeedControllerSpec {
            kp_n_s_per_m: 5000.0,
            ki_n_per_m: 100.0,
            max_drive_force_n: 3000.0,
            max_brake_force_n: 8000.0,
        };
        let mut c = SpeedController::new(&spec, m, RoadLoad::none()).unwrap();
        assert_eq!(c.update(SpeedTarget::Coast, 10.0, 1e-3), 0.0);
        let f = c.update(
            SpeedTarget::Track {
                speed_mps: 30.0,
                accel_mps2: 2.0,
            },
            10.0,
            1e-3,
        );
        assert_eq!(f, 3000.0);
        let f = c.update(
            SpeedTarget::Track {
                speed_mps: 0.0,
                accel_mps2: -9.0,
            },
            10.0,
            1e-3,
        );
        assert_eq!(f, -8000.0);
        // Feed-forward only at zero error.
        let mut c = SpeedController::new(&spec, m, RoadLoad::none()).unwrap();
        let f = c.update(
            SpeedTarget::Track {
                speed_mps: 10.0,
                accel_mps2: 1.5,
            },
            10.0,
            1e-3,
        );
        assert!((f - 1500.0).abs() < 1e-9);
        let bad = SpeedControllerSpec {
            max_drive_force_n: 0.0,
            ..spec
        };
        assert!(SpeedController::new(&bad, m, RoadLoad::none()).is_err());
        // Driver wiring.
        let mut drv = Driver {
            profile: SpeedProfile::new(&SpeedProfileSpec::Launch {
                target_kmh: 36.0,
                accel_mps2: 1.0,
            })
            .unwrap(),
            controller: SpeedController::new(&spec, m, RoadLoad::none()).unwrap(),
        };
        let d = drv.update(1.0, 1e-3, 1.0);
        assert_eq!(
            d.target,
            SpeedTarget::Track {
                speed_mps: 1.0,
                accel_mps2: 1.0
            }
        );
        assert!((d.force_n - 1000.0).abs() < 1e-9);
    }
}

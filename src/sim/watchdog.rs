//! Blow-up watchdog of a run.
//!
//! The step check of [`crate::sim::prepare`] sees the start state only; a
//! stiffness that appears later (a tyre landing, a contact closing) can make
//! the fixed step unstable, and an unstable explicit integration grows
//! geometrically without ever producing a non-finite number for a while.
//! Every [`WINDOW`] steps the watchdog compares each moving body's
//! centre-of-mass velocity with the one a window earlier and stops the run
//! when
//!
//! - the mean acceleration over the window, `|Δv| / (WINDOW·dt)`, exceeds
//!   [`MAX_ACCELERATION`] (1000 g: far above any vehicle vibration, which
//!   stays below about 100 g even at a motor bearing), or
//! - a body's speed exceeds [`MAX_SPEED`] (1 km/s) or its angular speed
//!   [`MAX_ANGULAR_SPEED`] (10⁵ rad/s, ≈ 1 million rpm).
//!
//! The failure names the time, the body and the element exerting the largest
//! force on it, and suggests a smaller dt; the run's outputs are closed as
//! after any simulation failure. The cost is one pass over the bodies every
//! [`WINDOW`] steps.
//!
//! A watchdog made [`Watchdog::with_step_check`] also repeats the start-up
//! step check ([`crate::sim::step_limit`], the linear modes at the current
//! state) during the run, so that a stiffness reached later (a contact
//! closing, a tyre landing) is seen: first after [`RECHECK_MIN_STEPS`] steps,
//! then as often as keeps its wall time at most [`RECHECK_SHARE`] of the
//! stepping's (measured as the run goes). The check saves and restores the
//! state, so the trajectory is the same with or without it. A step found
//! above the limit is reported once ([`Watchdog::step_warning`]) and named in
//! a blow-up's message; the run goes on, because a stiff instant (a bump
//! stop touched) need not make it diverge, and a divergence is what stops it.

use crate::error::{Error, Result};
use crate::force::Forces;
use crate::math::DVec3;
use crate::world::World;

/// Steps between two checks.
pub const WINDOW: u64 = 32;
/// Largest mean acceleration of a body over a window [m/s²] (1000 g).
pub const MAX_ACCELERATION: f64 = 1000.0 * 9.806_65;
/// Largest speed of a body's centre of mass [m/s].
pub const MAX_SPEED: f64 = 1000.0;
/// Largest angular speed of a body [rad/s].
pub const MAX_ANGULAR_SPEED: f64 = 1e5;
/// Steps before the first repeated step check.
pub const RECHECK_MIN_STEPS: u64 = 1000;
/// Largest share of the stepping's wall time spent on repeated step checks.
pub const RECHECK_SHARE: f64 = 0.01;

/// State of the repeated step check.
struct Recheck {
    /// Steps until the next check.
    countdown: u64,
    /// Wall clock at the end of the last check (or the start).
    since: std::time::Instant,
    /// Steps since then.
    steps: u64,
}

/// The watchdog's memory: velocities at the last check.
pub struct Watchdog {
    prev: Vec<DVec3>,
    t_prev: f64,
    since: u64,
    recheck: Option<Recheck>,
    /// Set by the first repeated step check that found dt above the
    /// stability limit: what it found, at what time.
    pub step_warning: Option<String>,
    /// Repeated step checks done.
    pub rechecks: u64,
}

impl Watchdog {
    /// Starts watching from the current state of `w` (blow-up check only).
    pub fn new(w: &World) -> Watchdog {
        Watchdog {
            prev: w.body_states().iter().map(|s| s.linvel).collect(),
            t_prev: w.t,
            since: 0,
            recheck: None,
            step_warning: None,
            rechecks: 0,
        }
    }

    /// Also repeats the step check during the run (see the module); for a
    /// run whose start was checked (`limit` is `Some`).
    pub fn with_step_check(mut self, limit: Option<&crate::sim::StepLimit>) -> Watchdog {
        if limit.is_some() {
            self.recheck = Some(Recheck {
                countdown: RECHECK_MIN_STEPS,
                since: std::time::Instant::now(),
                steps: 0,
            });
        }
        self
    }

    /// Call after every step; checks every [`WINDOW`] steps.
    #[inline]
    pub fn after_step(&mut self, w: &mut World) -> Result<()> {
        if let Some(r) = self.recheck.as_mut() {
            r.steps += 1;
            r.countdown -= 1;
            if r.countdown == 0 {
                self.repeat_step_check(w);
            }
        }
        self.since += 1;
        if self.since < WINDOW {
            return Ok(());
        }
        self.since = 0;
        self.check(w)
    }

    /// The repeated step check now (the run calls it on its schedule), and
    /// the time of the next one; sets [`Watchdog::step_warning`] the first
    /// time it finds dt above the limit. The state is left as it was.
    pub fn repeat_step_check(&mut self, w: &mut World) {
        if self.recheck.is_none() {
            self.recheck = Some(Recheck {
                countdown: RECHECK_MIN_STEPS,
                since: std::time::Instant::now(),
                steps: 0,
            });
        }
        let Some(r) = self.recheck.as_mut() else {
            return;
        };
        let start = std::time::Instant::now();
        let per_step = (start - r.since).as_secs_f64() / r.steps.max(1) as f64;
        let saved = w.save_state();
        let l = crate::sim::step_limit(w);
        w.restore_state(&saved);
        let cost = start.elapsed().as_secs_f64();
        self.rechecks += 1;
        let every = (cost / (RECHECK_SHARE * per_step.max(1e-9))).ceil();
        r.countdown = if every.is_finite() {
            (every as u64).clamp(RECHECK_MIN_STEPS, 1 << 40)
        } else {
            1 << 40
        };
        r.since = std::time::Instant::now();
        r.steps = 0;
        if let Ok(l) = l {
            if w.dt >= l.dt_max && self.step_warning.is_none() {
                self.step_warning = Some(format!(
                    "the step check repeated at t = {:.6} s found dt = {:.3e} s above the stability limit {:.3e} s of a mode at {:.1} Hz (ζ = {:.3}) that the start did not have (a contact or tyre closing); the run may diverge: reduce dt below {:.2e} s",
                    w.t,
                    w.dt,
                    l.dt_max,
                    l.frequency_hz,
                    l.damping_ratio,
                    0.1 * l.dt_max
                ));
            }
        }
    }

    fn check(&mut self, w: &World) -> Result<()> {
        let span = (w.t - self.t_prev).max(f64::MIN_POSITIVE);
        let states = w.body_states();
        let mut trip: Option<(usize, String)> = None;
        for (b, s) in states.iter().enumerate().skip(1) {
            let a = (s.linvel - self.prev[b]).length() / span;
            let v = s.linvel.length();
            let om = s.angvel.length();
            let why = if a > MAX_ACCELERATION {
                Some(format!(
                    "its mean acceleration over the last {WINDOW} steps is {a:.3e} m/s² (bound {MAX_ACCELERATION:.0} m/s², 1000 g)"
                ))
            } else if v > MAX_SPEED {
                Some(format!("its speed is {v:.3e} m/s (bound {MAX_SPEED} m/s)"))
            } else if om > MAX_ANGULAR_SPEED {
                Some(format!(
                    "its angular speed is {om:.3e} rad/s (bound {MAX_ANGULAR_SPEED:e} rad/s)"
                ))
            } else {
                None
            };
            if let Some(why) = why {
                trip = Some((b, why));
                break;
            }
        }
        for (p, s) in self.prev.iter_mut().zip(states) {
            *p = s.linvel;
        }
        self.t_prev = w.t;
        match trip {
            None => Ok(()),
            Some((b, why)) => Err(Error::simulation(
                w.t,
                format!(
                    "the run blew up: body '{}': {why}{}; the step dt = {:.3e} s is likely unstable for a stiffness reached after the start (a contact or tyre closing): reduce dt or check that element's parameters{}",
                    w.model.bodies[b].name,
                    largest_element(w, b)
                        .map(|e| format!("; the largest force on it comes from {e}"))
                        .unwrap_or_default(),
                    w.dt,
                    self.step_warning
                        .as_ref()
                        .map(|m| format!(" ({m})"))
                        .unwrap_or_default()
                ),
            )),
        }
    }
}

/// The enabled element (among those `pick` accepts) whose forces score
/// highest by `score` (NaN counts as infinite; `positive`: only scores > 0
/// count), as (score, element index).
fn strongest_element(
    w: &World,
    pick: impl Fn(&dyn crate::force::ForceElement) -> bool,
    score: impl Fn(&Forces) -> f64,
    positive: bool,
) -> Option<(f64, usize)> {
    let s = w.view();
    let n = w.body_states().len();
    let mut best: Option<(f64, usize)> = None;
    for (k, (e, on)) in w.elements.iter().zip(&w.enabled).enumerate() {
        if !*on || !pick(e.as_ref()) {
            continue;
        }
        let mut f = Forces::new(n);
        e.add_forces(&s, &mut f);
        let m = score(&f);
        let m = if m.is_nan() { f64::INFINITY } else { m };
        if (!positive || m > 0.0) && best.is_none_or(|(bm, _)| m > bm) {
            best = Some((m, k));
        }
    }
    best
}

/// The enabled element exerting the largest force on body `b`, as
/// "element 'name' (type, |F| = … N)".
pub fn largest_element(w: &World, b: usize) -> Option<String> {
    let best = strongest_element(w, |e| e.bodies().contains(&b), |f| f.f[b].length(), false);
    best.map(|(m, k)| describe(w, k, format!("|F| = {m:.3e} N")))
}

/// "element 'name' (type, `what`)" of element `k`.
fn describe(w: &World, k: usize, what: String) -> String {
    let e = &w.elements[k];
    format!("element '{}' ({}, {what})", e.name(), e.type_name())
}

/// The enabled element with the largest generalized force on the DOF named
/// `dof` at the current state (for an equilibrium that was not found).
pub fn largest_element_on_dof(w: &World, dof: &str) -> Option<String> {
    let i = w.dof_names().iter().position(|d| d == dof)?;
    let score = |f: &Forces| {
        let q = w.generalized_forces(f);
        q.get(i).map(|v| v.abs()).unwrap_or(0.0)
    };
    let best = strongest_element(w, |_| true, score, true);
    best.map(|(m, k)| describe(w, k, format!("{m:.3e} N or N m on that coordinate")))
}

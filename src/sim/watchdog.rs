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

/// The watchdog's memory: velocities at the last check.
pub struct Watchdog {
    prev: Vec<DVec3>,
    t_prev: f64,
    since: u64,
}

impl Watchdog {
    /// Starts watching from the current state of `w`.
    pub fn new(w: &World) -> Watchdog {
        Watchdog {
            prev: w.body_states().iter().map(|s| s.linvel).collect(),
            t_prev: w.t,
            since: 0,
        }
    }

    /// Call after every step; checks every [`WINDOW`] steps.
    #[inline]
    pub fn after_step(&mut self, w: &World) -> Result<()> {
        self.since += 1;
        if self.since < WINDOW {
            return Ok(());
        }
        self.since = 0;
        self.check(w)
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
                    "the run blew up: body '{}': {why}{}; the step dt = {:.3e} s is likely unstable for a stiffness reached after the start (a contact or tyre closing), which the start-up step check cannot see: reduce dt or check that element's parameters",
                    w.model.bodies[b].name,
                    largest_element(w, b)
                        .map(|e| format!("; the largest force on it comes from {e}"))
                        .unwrap_or_default(),
                    w.dt
                ),
            )),
        }
    }
}

/// The enabled element exerting the largest force on body `b`, as
/// "element 'name' (type, |F| = … N)".
pub fn largest_element(w: &World, b: usize) -> Option<String> {
    let s = w.view();
    let n = w.body_states().len();
    let mut best: Option<(f64, usize)> = None;
    for (k, (e, on)) in w.elements.iter().zip(&w.enabled).enumerate() {
        if !*on || !e.bodies().contains(&b) {
            continue;
        }
        let mut f = Forces::new(n);
        e.add_forces(&s, &mut f);
        let m = f.f[b].length();
        let m = if m.is_nan() { f64::INFINITY } else { m };
        if best.is_none_or(|(bm, _)| m > bm) {
            best = Some((m, k));
        }
    }
    best.map(|(m, k)| {
        let e = &w.elements[k];
        format!(
            "element '{}' ({}, |F| = {m:.3e} N)",
            e.name(),
            e.type_name()
        )
    })
}

/// The enabled element with the largest generalized force on the DOF named
/// `dof` at the current state (for an equilibrium that was not found).
pub fn largest_element_on_dof(w: &World, dof: &str) -> Option<String> {
    let i = w.dof_names().iter().position(|d| d == dof)?;
    let s = w.view();
    let n = w.body_states().len();
    let mut best: Option<(f64, usize)> = None;
    for (k, (e, on)) in w.elements.iter().zip(&w.enabled).enumerate() {
        if !*on {
            continue;
        }
        let mut f = Forces::new(n);
        e.add_forces(&s, &mut f);
        let q = w.generalized_forces(&f);
        let m = q.get(i).map(|v| v.abs()).unwrap_or(0.0);
        let m = if m.is_nan() { f64::INFINITY } else { m };
        if m > 0.0 && best.is_none_or(|(bm, _)| m > bm) {
            best = Some((m, k));
        }
    }
    best.map(|(m, k)| {
        let e = &w.elements[k];
        format!(
            "element '{}' ({}, {m:.3e} N or N m on that coordinate)",
            e.name(),
            e.type_name()
        )
    })
}

//! Exact, event-driven switching simulation of the inverter-fed PMSM, and the
//! brute-force fixed-step reference it is tested against.
//!
//! # Method
//! Within a carrier period the gate signals change only at the command edges
//! `t_on = t_k + (1 − d_x) T_s/2`, `t_off = t_k + (1 + d_x) T_s/2` and at the
//! same instants delayed by the dead time `t_d` (turn-on delay, see
//! [`crate::machines::inverter`]). Between two consecutive such events every leg has
//! a fixed *pole characteristic* `(v⁺, v⁻)`; the pole voltages are constant as long
//! as no sign-dependent leg (dead time, or any leg with device drops) sees its
//! current reach zero. The machine is linear between events:
//!
//! `L_d di_d/dt = u_d − R i_d + ω_e L_q i_q`,
//! `L_q di_q/dt = u_q − R i_q − ω_e (L_d i_d + ψ_f)`,
//!
//! with ω_e constant over a mechanical step and θ_e = θ_0 + ω_e τ. Constant
//! stationary-frame voltages `u_αβ` appear in dq as `u_dq(τ) = Re(F e^{jω_e τ})`,
//! so the exact solution of `ẋ = A x + f_0 + Re(F e^{jωτ})` is used:
//! `x(τ) = x_p(τ) + e^{Aτ} (x(0) − x_p(0))`, `x_p = −A⁻¹ f_0 + Re((jωI − A)⁻¹ F e^{jωτ})`,
//! with the 2×2 exponential in closed form (`A = μI + N`, `N² = qI`:
//! `e^{Aτ} = e^{μτ} (C(τ) I + S(τ) N)`, C, S = cos/sin, cosh/sinh or series).
//! Torque, mean currents and mean pole voltages over each sub-interval come from
//! 5-point Gauss–Legendre quadrature of the exact solution (relative error
//! ≪ 1e-9 for sub-intervals ≤ T_s/2).
//!
//! **Zero-current events.** When the current of a sign-dependent leg reaches
//! zero (found by bisection on the exact solution to 1e-14 s), the leg's
//! conducting device changes. The pole voltage that would hold `i_x = 0`,
//! `v* = −a/b` from `di_x/dt = a + b v_x`, decides: `v* ∈ [v⁺, v⁻]` → the leg
//! *opens* (both devices block, `i_x ≡ 0`: the "zero-current clamp"); otherwise
//! the current continues through zero in the other device. With one leg open
//! the two others carry `±s`, `i_αβ = s m_x` (`m_x ⟂` the phase-x axis), and
//! `ℓ ds/dt + (R + ω_e ℓ') s = m_x·u − ψ_f ω_e m_x·e'(θ)` — solved exactly for
//! `L_d = L_q` and by RK4 with ≤ 50 ns steps (Hermite-interpolated) otherwise.
//! The leg re-closes when its gate turns on, or when `v*` leaves the window.
//! If two legs open (all currents zero) the state persists while the phase
//! back-EMFs `e_x` admit a common offset c with `v⁺_x ≤ e_x + c ≤ v⁻_x` for all
//! legs (diode-bridge blocking condition).
//!
//! **Reference** ([`IntegratorKind::FixedStepReference`]): classical RK4 of the
//! *stationary-frame* model `L(θ) di/dt = u − R i − ω L'(θ) i − ψ_f ω e'(θ)`
//! with a tiny fixed step; at every step the gates are evaluated by comparing
//! the duty with the triangular carrier (at the step midpoint, with the
//! `t − t_d` history for the dead time) and the dead-time voltage from the
//! current sign at the step start. Zero-current clamping appears there as
//! chattering around zero.
//!
//! # Left out
//! See [`crate::machines::inverter`] (device physics) and [`crate::machines::pmsm`]
//! (machine): the engine is exact for the piecewise-linear circuit model only.

use num_complex::Complex64;

use crate::machines::inverter::{
    GateState, Inverter, PoleCharacteristic, gate_state, phase_voltage_ab,
};
use crate::machines::pmsm_machine::PmsmMachine;
use crate::machines::svpwm::{carrier, on_interval};
use crate::machines::transforms::{ClarkeScaling, inverse_clarke, park};

const SQRT3_2: f64 = 0.866_025_403_784_438_6;
/// Unit vectors of the phase axes in αβ (amplitude-invariant: `i_x = n_x · i_αβ`).
const N_AXIS: [[f64; 2]; 3] = [[1.0, 0.0], [-0.5, SQRT3_2], [-0.5, -SQRT3_2]];
/// Unit vectors perpendicular to the phase axes (`m_x = n_x` rotated by +90°).
const M_AXIS: [[f64; 2]; 3] = [[0.0, 1.0], [-SQRT3_2, -0.5], [SQRT3_2, -0.5]];
/// Currents below this magnitude [A] at a sub-interval start count as zero.
const I_ZERO: f64 = 1e-10;
/// Time tolerance of event location [s].
const T_TOL: f64 = 1e-14;
/// Spacing of crossing checks inside long sub-intervals [s].
const CHECK_SPACING: f64 = 2.0e-5;

/// Number of event check points over a span `h` (spacing [`CHECK_SPACING`], at most 16).
fn check_points(h: f64) -> usize {
    ((h / CHECK_SPACING) as usize + 1).min(16)
}

/// Bisects `[lo, hi]` (`bad(hi)` holds) down to [`T_TOL`]; returns the upper end.
fn bisect(mut lo: f64, mut hi: f64, bad: impl Fn(f64) -> bool) -> f64 {
    while hi - lo > T_TOL {
        let mid = 0.5 * (lo + hi);
        if bad(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
        if mid == lo && mid == hi {
            break;
        }
    }
    hi
}

/// The first time in `(0, h]` where `bad` holds: checked at
/// [`check_points`] points, then bisected (`None`: nowhere).
fn first_event(h: f64, bad: impl Fn(f64) -> bool) -> Option<f64> {
    let n = check_points(h);
    let mut prev = 0.0;
    for k in 1..=n {
        let tk = h * k as f64 / n as f64;
        if bad(tk) {
            return Some(bisect(prev, tk, &bad).max(f64::MIN_POSITIVE));
        }
        prev = tk;
    }
    None
}
/// Node spacing of the RK4 open-leg solver for salient machines [s].
const OPEN_RK4_STEP: f64 = 5.0e-8;
/// Most RK4 nodes per open-leg call.
const OPEN_RK4_MAX_NODES: usize = 4096;
/// Most conduction-mode changes inside one constant-gate sub-interval.
const MAX_MODE_CHANGES: usize = 64;

/// Gauss–Legendre nodes and weights on [−1, 1].
const GL5: [(f64, f64); 5] = [
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.0, 0.568_888_888_888_888_9),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// How the electrical state is integrated between controller samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IntegratorKind {
    /// Exact solution between switching events (production).
    EventDriven,
    /// Brute-force reference: RK4 with fixed step `step` [s] (e.g. 0.2e-6) and
    /// gate logic evaluated by carrier comparison at every step.
    FixedStepReference { step: f64 },
}

/// One carrier period: start time, length and the duty cycles it applies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PwmPeriod {
    /// Start [s] (carrier peak).
    pub t_start: f64,
    /// Length T_s [s].
    pub period: f64,
    /// Upper-switch duty cycles of legs a, b, c.
    pub duties: [f64; 3],
}

impl PwmPeriod {
    pub fn t_end(&self) -> f64 {
        self.t_start + self.period
    }

    /// Absolute on-interval of the command of leg `x`.
    pub fn on_times(&self, x: usize) -> (f64, f64) {
        let (a, b) = on_interval(self.duties[x], self.period);
        (self.t_start + a, self.t_start + b)
    }

    /// Command of leg `x` at time `t` from the analytic edge times.
    pub fn command(&self, x: usize, t: f64) -> bool {
        let (on, off) = self.on_times(x);
        t >= on && t < off
    }

    /// Command of leg `x` at time `t` by carrier comparison `d_x > c(τ)`.
    pub fn command_by_carrier(&self, x: usize, t: f64) -> bool {
        self.duties[x] > carrier(t - self.t_start, self.period)
    }
}

/// The running and the previous carrier period (the previous one is needed for
/// the dead-time history `t − t_d`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PwmTimeline {
    pub prev: PwmPeriod,
    pub cur: PwmPeriod,
    pub dead_time: f64,
}

impl PwmTimeline {
    /// Starts with `first`; before it all commands are off (lower switches on).
    pub fn start(first: PwmPeriod, dead_time: f64) -> Self {
        Self {
            prev: PwmPeriod {
                t_start: first.t_start - first.period,
                period: first.period,
                duties: [0.0; 3],
            },
            cur: first,
            dead_time,
        }
    }

    /// Makes `next` the running period.
    pub fn roll(&mut self, next: PwmPeriod) {
        self.prev = self.cur;
        self.cur = next;
    }

    fn command_at(&self, x: usize, t: f64, by_carrier: bool) -> bool {
        let p = if t >= self.cur.t_start {
            &self.cur
        } else if t >= self.prev.t_start {
            &self.prev
        } else {
            return false;
        };
        if by_carrier {
            p.command_by_carrier(x, t)
        } else {
            p.command(x, t)
        }
    }

    /// Gate state of leg `x` at `t` from the analytic edges.
    pub fn gate(&self, x: usize, t: f64) -> GateState {
        gate_state(
            self.command_at(x, t, false),
            self.command_at(x, t - self.dead_time, false),
        )
    }

    /// Gate state of leg `x` at `t` by carrier comparison.
    pub fn gate_by_carrier(&self, x: usize, t: f64) -> GateState {
        gate_state(
            self.command_at(x, t, true),
            self.command_at(x, t - self.dead_time, true),
        )
    }

    /// Sorted gate-event candidates strictly inside the running period
    /// (command edges and edges + t_d of this and the previous period).
    pub fn events(&self, out: &mut Vec<f64>) {
        out.clear();
        let (a, b) = (self.cur.t_start, self.cur.t_end());
        let td = self.dead_time;
        let mut push = |t: f64| {
            if t > a && t < b {
                out.push(t);
            }
        };
        for x in 0..3 {
            let (on, off) = self.cur.on_times(x);
            push(on);
            push(off);
            if td > 0.0 {
                push(on + td);
                push(off + td);
                let (pon, poff) = self.prev.on_times(x);
                push(pon + td);
                push(poff + td);
                push(a + td);
            }
        }
        out.sort_by(|p, q| p.total_cmp(q));
        out.dedup();
    }
}

/// Electrical angle as a function of time: `θ(t) = θ_ref + ω_e (t − t_ref)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics {
    pub t_ref: f64,
    pub theta_ref: f64,
    pub omega_e: f64,
}

impl Kinematics {
    pub fn theta(&self, t: f64) -> f64 {
        self.theta_ref + self.omega_e * (t - self.t_ref)
    }
}

/// Conduction mode of the legs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Conduction {
    /// Every leg conducts.
    Free,
    /// Leg x is open (both devices blocking, i_x = 0).
    OneOpen(usize),
    /// All currents are zero.
    AllZero,
}

/// Electrical state carried across sub-intervals and calls.
#[derive(Clone, Copy, Debug)]
pub struct ElectricalState {
    /// Stator current vector (amplitude-invariant αβ) [A].
    pub i_ab: [f64; 2],
    pub(crate) conduction: Conduction,
    /// Conduction direction of each leg (±1), used for sign-dependent legs.
    pub(crate) sign: [f64; 3],
    /// Pole voltages of the last sub-interval [V].
    pub last_poles: [f64; 3],
}

impl Default for ElectricalState {
    fn default() -> Self {
        Self {
            i_ab: [0.0; 2],
            conduction: Conduction::Free,
            sign: [0.0; 3],
            last_poles: [0.0; 3],
        }
    }
}

impl ElectricalState {
    pub fn i_abc(&self) -> [f64; 3] {
        inverse_clarke(self.i_ab, ClarkeScaling::AmplitudeInvariant)
    }
}

/// Time integrals accumulated over a mechanical step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Integrals {
    pub duration: f64,
    /// ∫ T_e dt [N m s].
    pub torque: f64,
    /// ∫ i_abc dt [A s].
    pub i_abc: [f64; 3],
    /// ∫ v_pole dt [V s].
    pub v_pole: [f64; 3],
}

/// Counters of the event-driven engine (diagnostics).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SwitchingStats {
    /// Exactly integrated sub-intervals.
    pub sub_intervals: u64,
    /// Zero crossings of a sign-dependent leg current.
    pub zero_crossings: u64,
    /// Times a leg opened (zero-current clamp).
    pub leg_openings: u64,
    /// Times all currents were clamped to zero.
    pub all_zero_entries: u64,
    /// Sub-intervals where the mode-change guard ended event handling.
    pub guard_trips: u64,
}

fn phase_current(i_ab: [f64; 2], x: usize) -> f64 {
    N_AXIS[x][0] * i_ab[0] + N_AXIS[x][1] * i_ab[1]
}

fn gl5(h: f64, mut f: impl FnMut(f64, f64)) {
    for (x, w) in GL5 {
        f(0.5 * h * (1.0 + x), 0.5 * h * w);
    }
}

/// Exact solution of the dq model for constant αβ voltage over a sub-interval.
struct FreeSeg {
    mu: f64,
    q: f64,
    n: [[f64; 2]; 2],
    a0: [f64; 2],
    xp: [Complex64; 2],
    omega: f64,
    /// `e^{jθ₀}`: the rotation of the dq frame at the interval's start.
    e0: Complex64,
    c0: [f64; 2],
}

impl FreeSeg {
    fn new(m: &PmsmMachine, i_ab0: [f64; 2], u_ab: [f64; 2], theta0: f64, omega: f64) -> Self {
        let (ld, lq, r, psi) = (m.l_d(), m.l_q(), m.r_s(), m.psi_f());
        let a = [[-r / ld, omega * lq / ld], [-omega * ld / lq, -r / lq]];
        let mu = 0.5 * (a[0][0] + a[1][1]);
        let n = [[a[0][0] - mu, a[0][1]], [a[1][0], a[1][1] - mu]];
        let q = n[0][0] * n[0][0] + n[0][1] * n[1][0];
        // Constant part: A a0 = -f0, f0 = [0, -ω ψ_f / L_q].
        let f0 = [0.0, -omega * psi / lq];
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let a0 = [
            -(a[1][1] * f0[0] - a[0][1] * f0[1]) / det,
            -(-a[1][0] * f0[0] + a[0][0] * f0[1]) / det,
        ];
        // Rotating part: (jωI - A) X = F.
        let e0 = Complex64::from_polar(1.0, theta0);
        let f = [
            Complex64::new(u_ab[0], -u_ab[1]) * e0 / ld,
            Complex64::new(u_ab[1], u_ab[0]) * e0 / lq,
        ];
        let jw = Complex64::new(0.0, omega);
        let b00 = jw - a[0][0];
        let b01 = Complex64::from(-a[0][1]);
        let b10 = Complex64::from(-a[1][0]);
        let b11 = jw - a[1][1];
        let bdet = b00 * b11 - b01 * b10;
        let xp = [
            (b11 * f[0] - b01 * f[1]) / bdet,
            (b00 * f[1] - b10 * f[0]) / bdet,
        ];
        let i_dq0 = park(i_ab0, theta0);
        let xp0 = [a0[0] + xp[0].re, a0[1] + xp[1].re];
        Self {
            mu,
            q,
            n,
            a0,
            xp,
            omega,
            e0,
            c0: [i_dq0[0] - xp0[0], i_dq0[1] - xp0[1]],
        }
    }

    #[cfg(test)]
    fn eval_dq(&self, tau: f64) -> [f64; 2] {
        self.eval_dq_rot(tau).0
    }

    /// The dq currents at `τ` and the frame's rotation over the interval, `e^{jωτ}`.
    fn eval_dq_rot(&self, tau: f64) -> ([f64; 2], Complex64) {
        let rot = Complex64::from_polar(1.0, self.omega * tau);
        let qt2 = self.q * tau * tau;
        let (c, s) = if qt2.abs() < 1e-8 {
            (
                1.0 + qt2 / 2.0 + qt2 * qt2 / 24.0,
                tau * (1.0 + qt2 / 6.0 + qt2 * qt2 / 120.0),
            )
        } else if self.q > 0.0 {
            let r = self.q.sqrt();
            ((r * tau).cosh(), (r * tau).sinh() / r)
        } else {
            let r = (-self.q).sqrt();
            let (sn, cs) = (r * tau).sin_cos();
            (cs, sn / r)
        };
        let g = (self.mu * tau).exp();
        let nc = [
            self.n[0][0] * self.c0[0] + self.n[0][1] * self.c0[1],
            self.n[1][0] * self.c0[0] + self.n[1][1] * self.c0[1],
        ];
        (
            [
                self.a0[0] + (self.xp[0] * rot).re + g * (c * self.c0[0] + s * nc[0]),
                self.a0[1] + (self.xp[1] * rot).re + g * (c * self.c0[1] + s * nc[1]),
            ],
            rot,
        )
    }

    /// dq and αβ currents at `τ`; the αβ frame angle `θ₀ + ωτ` is applied as the rotation
    /// `e^{jθ₀} e^{jωτ}`, reusing the `e^{jωτ}` of the dq solution (one sin/cos per call).
    fn eval(&self, tau: f64) -> ([f64; 2], [f64; 2]) {
        let (dq, rot) = self.eval_dq_rot(tau);
        let ab = self.e0 * rot * Complex64::new(dq[0], dq[1]);
        (dq, [ab.re, ab.im])
    }
}

/// Solution `s(τ)` of the one-open-leg dynamics (`i_αβ = s m_x`).
enum OpenSeg {
    /// `L_d = L_q`: `s = W0/R + Re(Y e^{jωτ}) + e^{−Rτ/L} (s0 − s_p(0))`.
    Exact {
        w0_r: f64,
        y: Complex64,
        omega: f64,
        decay: f64,
        c0: f64,
    },
    /// Salient: RK4 nodes with derivatives, Hermite interpolation.
    Nodes { h: f64, s: Vec<f64>, ds: Vec<f64> },
}

impl OpenSeg {
    fn eval(&self, tau: f64) -> f64 {
        match self {
            OpenSeg::Exact {
                w0_r,
                y,
                omega,
                decay,
                c0,
            } => {
                let yp = (y * Complex64::from_polar(1.0, omega * tau)).re;
                w0_r + yp + (-decay * tau).exp() * c0
            }
            OpenSeg::Nodes { h, s, ds } => {
                let last = s.len() - 1;
                let k = ((tau / h).floor() as usize).min(last.saturating_sub(1));
                if last == 0 {
                    return s[0];
                }
                let u = (tau - k as f64 * h) / h;
                let (p0, p1, m0, m1) = (s[k], s[k + 1], ds[k] * h, ds[k + 1] * h);
                let u2 = u * u;
                let u3 = u2 * u;
                (2.0 * u3 - 3.0 * u2 + 1.0) * p0
                    + (u3 - 2.0 * u2 + u) * m0
                    + (-2.0 * u3 + 3.0 * u2) * p1
                    + (u3 - u2) * m1
            }
        }
    }

    fn span(&self, h_req: f64) -> f64 {
        match self {
            OpenSeg::Exact { .. } => h_req,
            OpenSeg::Nodes { h, s, .. } => (h * (s.len() - 1) as f64).min(h_req),
        }
    }
}

/// The engine: machine, inverter and per-sub-interval conduction logic.
pub(crate) struct Engine<'a> {
    pub m: &'a PmsmMachine,
    pub inv: &'a Inverter,
}

impl Engine<'_> {
    fn poles(&self, chars: &[PoleCharacteristic; 3], st: &ElectricalState) -> [f64; 3] {
        [
            chars[0].voltage(st.sign[0]),
            chars[1].voltage(st.sign[1]),
            chars[2].voltage(st.sign[2]),
        ]
    }

    /// Pole voltage of leg x that holds di_x/dt = 0 (others at their voltages).
    fn implied_voltage(
        &self,
        x: usize,
        i_ab: [f64; 2],
        poles: [f64; 3],
        theta: f64,
        omega: f64,
    ) -> f64 {
        let mut p = poles;
        p[x] = 0.0;
        let d0 = self
            .m
            .ab_derivative(i_ab, phase_voltage_ab(p), theta, omega);
        p[x] = 1.0;
        let d1 = self
            .m
            .ab_derivative(i_ab, phase_voltage_ab(p), theta, omega);
        let a = phase_current(d0, x);
        let b = phase_current(d1, x) - a;
        -a / b
    }

    /// Feasible common offset range `[lo, hi]` of the all-zero state; empty if lo > hi.
    fn zero_window(
        &self,
        chars: &[PoleCharacteristic; 3],
        theta: f64,
        omega: f64,
    ) -> (f64, f64, usize, usize) {
        let e = inverse_clarke(
            self.m.back_emf_ab(theta, omega),
            ClarkeScaling::AmplitudeInvariant,
        );
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let (mut b_arg, mut a_arg) = (0, 0);
        for x in 0..3 {
            let l = chars[x].v_pos - e[x];
            let h = chars[x].v_neg - e[x];
            if l > lo {
                lo = l;
                b_arg = x;
            }
            if h < hi {
                hi = h;
                a_arg = x;
            }
        }
        (lo, hi, a_arg, b_arg)
    }

    /// Brings the conduction mode in line with the characteristics at the start
    /// of a sub-interval.
    fn normalize(
        &self,
        chars: &[PoleCharacteristic; 3],
        st: &mut ElectricalState,
        theta: f64,
        omega: f64,
        stats: &mut SwitchingStats,
    ) {
        for _ in 0..4 {
            match st.conduction {
                Conduction::Free => {
                    let any_dep = chars.iter().any(|c| c.is_sign_dependent());
                    if !any_dep {
                        return;
                    }
                    if st.i_ab[0].hypot(st.i_ab[1]) <= I_ZERO {
                        st.i_ab = [0.0; 2];
                        st.conduction = Conduction::AllZero;
                        stats.all_zero_entries += 1;
                        continue;
                    }
                    for x in 0..3 {
                        if !chars[x].is_sign_dependent() {
                            continue;
                        }
                        let ix = phase_current(st.i_ab, x);
                        if ix.abs() > I_ZERO {
                            st.sign[x] = ix.signum();
                        } else {
                            self.resolve_zero(x, chars, st, theta, omega, stats);
                            break;
                        }
                    }
                    return;
                }
                Conduction::OneOpen(x) => {
                    let c = chars[x];
                    if !c.is_sign_dependent() {
                        st.conduction = Conduction::Free;
                        return;
                    }
                    let mx = M_AXIS[x];
                    let s = mx[0] * st.i_ab[0] + mx[1] * st.i_ab[1];
                    st.i_ab = [s * mx[0], s * mx[1]];
                    let v = self.implied_voltage(x, st.i_ab, self.poles(chars, st), theta, omega);
                    if v < c.v_pos {
                        st.sign[x] = 1.0;
                        st.conduction = Conduction::Free;
                    } else if v > c.v_neg {
                        st.sign[x] = -1.0;
                        st.conduction = Conduction::Free;
                    }
                    return;
                }
                Conduction::AllZero => {
                    st.i_ab = [0.0; 2];
                    let (lo, hi, a, b) = self.zero_window(chars, theta, omega);
                    if lo <= hi {
                        return;
                    }
                    // Blocking lost: current flows out of leg b's lower path into
                    // leg a's upper path; the third leg stays open if it can.
                    st.sign[a] = -1.0;
                    st.sign[b] = 1.0;
                    let c = 3 - a - b;
                    if chars[c].is_sign_dependent() {
                        st.conduction = Conduction::OneOpen(c);
                        stats.leg_openings += 1;
                        continue;
                    }
                    st.conduction = Conduction::Free;
                    return;
                }
            }
        }
    }

    /// Leg x has (just) reached zero current: open it or pass through zero.
    fn resolve_zero(
        &self,
        x: usize,
        chars: &[PoleCharacteristic; 3],
        st: &mut ElectricalState,
        theta: f64,
        omega: f64,
        stats: &mut SwitchingStats,
    ) {
        match st.conduction {
            Conduction::Free => {
                let mx = M_AXIS[x];
                let s = mx[0] * st.i_ab[0] + mx[1] * st.i_ab[1];
                st.i_ab = [s * mx[0], s * mx[1]];
                let c = chars[x];
                let v = self.implied_voltage(x, st.i_ab, self.poles(chars, st), theta, omega);
                if v < c.v_pos {
                    st.sign[x] = 1.0;
                } else if v > c.v_neg {
                    st.sign[x] = -1.0;
                } else {
                    st.conduction = Conduction::OneOpen(x);
                    stats.leg_openings += 1;
                }
            }
            Conduction::OneOpen(_) => {
                st.i_ab = [0.0; 2];
                st.conduction = Conduction::AllZero;
                stats.all_zero_entries += 1;
                self.normalize(chars, st, theta, omega, stats);
            }
            Conduction::AllZero => {}
        }
    }

    /// Integrates `[t_a, t_b]` with constant gates.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn constant_gates(
        &self,
        chars: &[PoleCharacteristic; 3],
        st: &mut ElectricalState,
        t_a: f64,
        t_b: f64,
        kin: &Kinematics,
        acc: &mut Integrals,
        stats: &mut SwitchingStats,
    ) {
        let omega = kin.omega_e;
        let mut t = t_a;
        let mut changes = 0;
        while t_b - t > 0.0 {
            let theta = kin.theta(t);
            let h = t_b - t;
            let handle_events = changes < MAX_MODE_CHANGES;
            if handle_events {
                self.normalize(chars, st, theta, omega, stats);
            } else if changes == MAX_MODE_CHANGES {
                stats.guard_trips += 1;
                st.conduction = Conduction::Free;
            }
            stats.sub_intervals += 1;
            let tau = match st.conduction {
                Conduction::Free => {
                    self.free_interval(chars, st, theta, omega, h, acc, handle_events, stats)
                }
                Conduction::OneOpen(x) => self.open_interval(x, chars, st, theta, omega, h, acc),
                Conduction::AllZero => self.zero_interval(chars, st, theta, omega, h, acc),
            };
            changes += 1;
            if tau >= h {
                break;
            }
            t += tau;
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn free_interval(
        &self,
        chars: &[PoleCharacteristic; 3],
        st: &mut ElectricalState,
        theta: f64,
        omega: f64,
        h: f64,
        acc: &mut Integrals,
        handle_events: bool,
        stats: &mut SwitchingStats,
    ) -> f64 {
        let poles = self.poles(chars, st);
        let seg = FreeSeg::new(self.m, st.i_ab, phase_voltage_ab(poles), theta, omega);
        let mut tau_end = h;
        let mut crossing: Option<usize> = None;
        let mut dep = [0usize; 3];
        let mut n_dep = 0;
        if handle_events {
            for (x, c) in chars.iter().enumerate() {
                if c.is_sign_dependent() {
                    dep[n_dep] = x;
                    n_dep += 1;
                }
            }
        }
        let dep = &dep[..n_dep];
        if !dep.is_empty() {
            let n = check_points(h);
            let mut prev = 0.0;
            'outer: for k in 1..=n {
                let tk = h * k as f64 / n as f64;
                let (_, ab) = seg.eval(tk);
                let mut best: Option<(f64, usize)> = None;
                for &x in dep {
                    if st.sign[x] * phase_current(ab, x) <= 0.0 {
                        // Bisection on the exact solution.
                        let hi = bisect(prev, tk, |mid| {
                            st.sign[x] * phase_current(seg.eval(mid).1, x) <= 0.0
                        });
                        if best.is_none_or(|(tb, _)| hi < tb) {
                            best = Some((hi, x));
                        }
                    }
                }
                if let Some((tb, x)) = best {
                    tau_end = tb.max(f64::MIN_POSITIVE).min(h);
                    crossing = Some(x);
                    break 'outer;
                }
                prev = tk;
            }
        }
        let p = 1.5 * self.m.pole_pairs() as f64;
        let (psi, dl) = (self.m.psi_f(), self.m.l_d() - self.m.l_q());
        gl5(tau_end, |tau, w| {
            let (dq, ab) = seg.eval(tau);
            acc.torque += w * p * (psi * dq[1] + dl * dq[0] * dq[1]);
            let abc = inverse_clarke(ab, ClarkeScaling::AmplitudeInvariant);
            for x in 0..3 {
                acc.i_abc[x] += w * abc[x];
                acc.v_pole[x] += w * poles[x];
            }
        });
        acc.duration += tau_end;
        st.i_ab = seg.eval(tau_end).1;
        st.last_poles = poles;
        if let Some(x) = crossing {
            stats.zero_crossings += 1;
            self.resolve_zero(x, chars, st, theta + omega * tau_end, omega, stats);
        }
        tau_end
    }

    #[allow(clippy::too_many_arguments)]
    fn open_interval(
        &self,
        x: usize,
        chars: &[PoleCharacteristic; 3],
        st: &mut ElectricalState,
        theta: f64,
        omega: f64,
        h: f64,
        acc: &mut Integrals,
    ) -> f64 {
        let m = self.m;
        let mx = M_AXIS[x];
        let s0 = mx[0] * st.i_ab[0] + mx[1] * st.i_ab[1];
        let mut poles = self.poles(chars, st);
        poles[x] = 0.0;
        let u_free = phase_voltage_ab(poles);
        let w0 = mx[0] * u_free[0] + mx[1] * u_free[1];
        let seg = if m.is_isotropic() {
            let (l, r) = (m.l_d(), m.r_s());
            // w(τ) = W0 − ψ_f ω m·e'(θ) = W0 + Re(G e^{jωτ}).
            let g = -m.psi_f()
                * omega
                * Complex64::new(mx[1], mx[0])
                * Complex64::from_polar(1.0, theta);
            let y = g / Complex64::new(r, omega * l);
            OpenSeg::Exact {
                w0_r: w0 / r,
                y,
                omega,
                decay: r / l,
                c0: s0 - w0 / r - y.re,
            }
        } else {
            let nodes = ((h / OPEN_RK4_STEP).ceil() as usize).clamp(1, OPEN_RK4_MAX_NODES);
            let hn = (h / nodes as f64).min(OPEN_RK4_STEP);
            let deriv = |tau: f64, s: f64| {
                let th = theta + omega * tau;
                let i_ab = [s * mx[0], s * mx[1]];
                // ds/dt = m · di/dt with the leg-x component of u chosen so that
                // n_x · di/dt = 0 (the open leg): solve via the implied voltage.
                let mut p = poles;
                p[x] = self.implied_voltage(x, i_ab, poles, th, omega);
                let d = m.ab_derivative(i_ab, phase_voltage_ab(p), th, omega);
                mx[0] * d[0] + mx[1] * d[1]
            };
            let mut s = vec![s0];
            let mut ds = vec![deriv(0.0, s0)];
            let mut cur = s0;
            for k in 0..nodes {
                let t0 = k as f64 * hn;
                let k1 = ds[k];
                let k2 = deriv(t0 + 0.5 * hn, cur + 0.5 * hn * k1);
                let k3 = deriv(t0 + 0.5 * hn, cur + 0.5 * hn * k2);
                let k4 = deriv(t0 + hn, cur + hn * k3);
                cur += hn / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
                s.push(cur);
                ds.push(deriv(t0 + hn, cur));
            }
            OpenSeg::Nodes { h: hn, s, ds }
        };
        let span = seg.span(h);
        let c = chars[x];
        let others_dep = (0..3).any(|y| y != x && chars[y].is_sign_dependent());
        let ref_sign = if s0 != 0.0 {
            s0.signum()
        } else {
            seg.eval(span.min(1e-9)).signum()
        };
        let window = |tau: f64| {
            let s = seg.eval(tau);
            let v =
                self.implied_voltage(x, [s * mx[0], s * mx[1]], poles, theta + omega * tau, omega);
            (v - c.v_pos).min(c.v_neg - v)
        };
        let s_cross = |tau: f64| others_dep && ref_sign != 0.0 && ref_sign * seg.eval(tau) <= 0.0;
        let (tau_end, event) = match first_event(span, |tau| s_cross(tau) || window(tau) < 0.0) {
            Some(tau) => (tau, true),
            None => (span, false),
        };
        let p = 1.5 * m.pole_pairs() as f64;
        let (psi, dl) = (m.psi_f(), m.l_d() - m.l_q());
        gl5(tau_end, |tau, w| {
            let s = seg.eval(tau);
            let th = theta + omega * tau;
            let ab = [s * mx[0], s * mx[1]];
            let dq = park(ab, th);
            acc.torque += w * p * (psi * dq[1] + dl * dq[0] * dq[1]);
            let abc = inverse_clarke(ab, ClarkeScaling::AmplitudeInvariant);
            let vx = self.implied_voltage(x, ab, poles, th, omega);
            for y in 0..3 {
                acc.i_abc[y] += w * abc[y];
                acc.v_pole[y] += w * if y == x { vx } else { poles[y] };
            }
        });
        acc.duration += tau_end;
        let s_end = seg.eval(tau_end);
        st.i_ab = [s_end * mx[0], s_end * mx[1]];
        let th_end = theta + omega * tau_end;
        poles[x] = self.implied_voltage(x, st.i_ab, poles, th_end, omega);
        st.last_poles = poles;
        if event && s_cross(tau_end) {
            st.i_ab = [0.0; 2];
            st.conduction = Conduction::AllZero;
        }
        // A window exit is handled by `normalize` at the next sub-interval.
        tau_end
    }

    fn zero_interval(
        &self,
        chars: &[PoleCharacteristic; 3],
        st: &mut ElectricalState,
        theta: f64,
        omega: f64,
        h: f64,
        acc: &mut Integrals,
    ) -> f64 {
        st.i_ab = [0.0; 2];
        let infeasible = |tau: f64| {
            let (lo, hi, _, _) = self.zero_window(chars, theta + omega * tau, omega);
            lo > hi
        };
        let tau_end = first_event(h, infeasible).unwrap_or(h);
        let poles_at = |tau: f64| {
            let th = theta + omega * tau;
            let (lo, hi, _, _) = self.zero_window(chars, th, omega);
            let c = 0.5 * (lo + hi.max(lo));
            let e = inverse_clarke(
                self.m.back_emf_ab(th, omega),
                ClarkeScaling::AmplitudeInvariant,
            );
            let p: [f64; 3] =
                std::array::from_fn(|x| (e[x] + c).clamp(chars[x].v_pos, chars[x].v_neg));
            p
        };
        gl5(tau_end, |tau, w| {
            for (a, v) in acc.v_pole.iter_mut().zip(poles_at(tau)) {
                *a += w * v;
            }
        });
        acc.duration += tau_end;
        st.last_poles = poles_at(tau_end);
        tau_end
    }

    /// Brute-force reference over `[t_a, t_b]` (inside one carrier period):
    /// RK4 in αβ with uniform steps ≤ `step`, gates by carrier comparison.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn fixed_step(
        &self,
        tl: &PwmTimeline,
        st: &mut ElectricalState,
        t_a: f64,
        t_b: f64,
        kin: &Kinematics,
        acc: &mut Integrals,
        step: f64,
    ) {
        let span = t_b - t_a;
        if span <= 0.0 {
            return;
        }
        let n = (span / step).ceil().max(1.0) as usize;
        let dt = span / n as f64;
        let omega = kin.omega_e;
        let m = self.m;
        let p = 1.5 * m.pole_pairs() as f64;
        let (psi, dl) = (m.psi_f(), m.l_d() - m.l_q());
        let torque = |i_ab: [f64; 2], th: f64| {
            let dq = park(i_ab, th);
            p * (psi * dq[1] + dl * dq[0] * dq[1])
        };
        let mut i = st.i_ab;
        for k in 0..n {
            let t = t_a + k as f64 * dt;
            let tm = t + 0.5 * dt;
            let poles: [f64; 3] = std::array::from_fn(|x| {
                self.inv
                    .pole_voltage(tl.gate_by_carrier(x, tm), phase_current(i, x))
            });
            let u = phase_voltage_ab(poles);
            let th0 = kin.theta(t);
            let f = |tt: f64, y: [f64; 2]| m.ab_derivative(y, u, kin.theta(tt), omega);
            let k1 = f(t, i);
            let k2 = f(tm, [i[0] + 0.5 * dt * k1[0], i[1] + 0.5 * dt * k1[1]]);
            let k3 = f(tm, [i[0] + 0.5 * dt * k2[0], i[1] + 0.5 * dt * k2[1]]);
            let k4 = f(t + dt, [i[0] + dt * k3[0], i[1] + dt * k3[1]]);
            let i_new = [
                i[0] + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
                i[1] + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            ];
            // Trapezoidal accumulation of the step integrals.
            let th1 = kin.theta(t + dt);
            acc.torque += 0.5 * dt * (torque(i, th0) + torque(i_new, th1));
            let a0 = inverse_clarke(i, ClarkeScaling::AmplitudeInvariant);
            let a1 = inverse_clarke(i_new, ClarkeScaling::AmplitudeInvariant);
            for x in 0..3 {
                acc.i_abc[x] += 0.5 * dt * (a0[x] + a1[x]);
            }
            for (a, v) in acc.v_pole.iter_mut().zip(poles) {
                *a += dt * v;
            }
            i = i_new;
            st.last_poles = poles;
        }
        acc.duration += span;
        st.i_ab = i;
        st.conduction = Conduction::Free;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machines::inverter::InverterParams;
    use crate::machines::pmsm::PmsmParams;
    use crate::machines::transforms::inverse_park;

    fn machine(lq_scale: f64) -> PmsmMachine {
        let mut p = PmsmParams::six_by_six_iwm();
        p.l_q *= lq_scale;
        PmsmMachine::new(&p).unwrap()
    }

    fn rk4_dq(
        m: &PmsmMachine,
        i_dq0: [f64; 2],
        u_ab: [f64; 2],
        th0: f64,
        w: f64,
        h: f64,
    ) -> [f64; 2] {
        let n = 20000;
        let dt = h / n as f64;
        let f = |tau: f64, y: [f64; 2]| m.dq_derivative(y, park(u_ab, th0 + w * tau), w);
        let mut y = i_dq0;
        for k in 0..n {
            let t = k as f64 * dt;
            let k1 = f(t, y);
            let k2 = f(
                t + dt / 2.0,
                [y[0] + dt / 2.0 * k1[0], y[1] + dt / 2.0 * k1[1]],
            );
            let k3 = f(
                t + dt / 2.0,
                [y[0] + dt / 2.0 * k2[0], y[1] + dt / 2.0 * k2[1]],
            );
            let k4 = f(t + dt, [y[0] + dt * k3[0], y[1] + dt * k3[1]]);
            y[0] += dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]);
            y[1] += dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]);
        }
        y
    }

    /// Exact Fourier coefficients ∫ v(t) e^{-jωt} dt of the three pole voltages over
    /// a run of PWM periods; the gate state of each sub-interval and the current
    /// sign (from `current(x, t)`) are taken at its midpoint.
    fn pole_fourier(
        inv: &Inverter,
        periods: &[PwmPeriod],
        dead_time: f64,
        current: impl Fn(usize, f64) -> f64,
        omega: f64,
    ) -> [Complex64; 3] {
        let mut tl = PwmTimeline::start(periods[0], dead_time);
        let mut out = [Complex64::new(0.0, 0.0); 3];
        let mut ev = Vec::new();
        for (k, p) in periods.iter().enumerate() {
            if k > 0 {
                tl.roll(*p);
            }
            tl.events(&mut ev);
            let mut b = vec![p.t_start];
            b.extend(ev.iter().copied());
            b.push(p.t_end());
            for w in b.windows(2) {
                let mid = 0.5 * (w[0] + w[1]);
                for (x, o) in out.iter_mut().enumerate() {
                    let v = inv.pole_voltage(tl.gate(x, mid), current(x, mid));
                    // ∫_a^b e^{-jωt} dt = (e^{-jωa} − e^{-jωb}) / (jω)
                    let e = (Complex64::from_polar(1.0, -omega * w[0])
                        - Complex64::from_polar(1.0, -omega * w[1]))
                        / Complex64::new(0.0, omega);
                    *o += v * e;
                }
            }
        }
        out
    }

    /// Bessel function of the first kind, J_n(x) = (1/2π) ∫ cos(nτ − x sin τ) dτ
    /// (trapezoid over a full period: spectrally accurate).
    fn bessel_j(n: i32, x: f64) -> f64 {
        let m = 256;
        (0..m)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / m as f64;
                (n as f64 * t - x * t.sin()).cos()
            })
            .sum::<f64>()
            / m as f64
    }

    #[test]
    fn regular_sampled_pwm_matches_double_fourier_series() {
        // Sine-triangle PWM with the reference sampled at the pulse centres
        // (symmetric regular sampling, as the drive does with its delay
        // compensation). Closed form for the pole voltage (levels ±U/2) at
        // f = m f_s + n f_o, q = m + n f_o/f_s (Holmes & Lipo 2003, regular sampling; derived
        // by the Poisson sum of the pulse train):
        //   V_mn = (2 U / (π q)) |J_n(q π M / 2) sin((q + n) π / 2)|.
        let inv = Inverter::new(&InverterParams {
            u_dc: 600.0,
            dead_time: 0.0,
            device_drops: None,
        })
        .unwrap();
        let (fs, fo, mi) = (5000.0, 160.0, 0.8);
        let ts = 1.0 / fs;
        let n_per = 500; // 0.1 s: integer number of both periods
        let periods: Vec<PwmPeriod> = (0..n_per)
            .map(|k| {
                let tc = (k as f64 + 0.5) * ts;
                let d = [0, 1, 2].map(|x| {
                    0.5 * (1.0
                        + mi * (std::f64::consts::TAU * fo * tc
                            - x as f64 * std::f64::consts::TAU / 3.0)
                            .cos())
                });
                PwmPeriod {
                    t_start: k as f64 * ts,
                    period: ts,
                    duties: d,
                }
            })
            .collect();
        let tw = n_per as f64 * ts;
        let mut checked = 0;
        for (m, n) in [
            (0, 1),
            (0, 2),
            (0, 3),
            (1, -1),
            (1, 1),
            (1, -2),
            (1, 2),
            (1, 3),
            (2, -1),
            (2, 1),
            (2, 2),
            (3, -2),
        ] {
            let q = m as f64 + n as f64 * fo / fs;
            let f = q * fs;
            let c = pole_fourier(&inv, &periods, 0.0, |_, _| 1.0, std::f64::consts::TAU * f);
            let measured = 2.0 * c[0].norm() / tw;
            let theory = (2.0 * 600.0 / (std::f64::consts::PI * q))
                * (bessel_j(n, q * std::f64::consts::PI * mi / 2.0)
                    * ((q + n as f64) * std::f64::consts::FRAC_PI_2).sin())
                .abs();
            println!(
                "m={m} n={n:>2} f={f:7.1} Hz: measured {measured:.6} V, closed form {theory:.6} V"
            );
            assert!(
                (measured - theory).abs() < 1e-6 * 600.0,
                "m={m} n={n}: {measured} vs {theory}"
            );
            checked += 1;
        }
        assert_eq!(checked, 12);
    }

    #[test]
    fn dead_time_fundamental_voltage_error() {
        // Textbook dead-time error: per carrier period the pole loses U_dc t_d
        // volt-seconds against the sign of the current (the delayed turn-on
        // edge), a square wave of height U_dc t_d f_s in antiphase with i_x.
        // Its fundamental: ΔU_1 = (4/π) t_d f_s U_dc = (4/π)(2 t_d f_s)(U_dc/2),
        // at the angle of the current + π. Also for the phase voltages of the
        // isolated-neutral machine (the triplen part of the square waves is
        // zero sequence).
        let (u_dc, td, fs, fo) = (600.0, 2e-6, 5000.0, 50.0);
        let inv = Inverter::new(&InverterParams {
            u_dc,
            dead_time: td,
            device_drops: None,
        })
        .unwrap();
        let ts = 1.0 / fs;
        let n_per = 100; // one fundamental period
        let w = std::f64::consts::TAU * fo;
        let periods: Vec<PwmPeriod> = (0..n_per)
            .map(|k| {
                let tc = (k as f64 + 0.5) * ts;
                let th = w * tc;
                let u = [200.0 * th.cos(), 200.0 * th.sin()];
                PwmPeriod {
                    t_start: k as f64 * ts,
                    period: ts,
                    duties: crate::machines::svpwm::duties_min_max(u, u_dc),
                }
            })
            .collect();
        let phi = 0.4;
        let current =
            |x: usize, t: f64| 50.0 * (w * t - phi - x as f64 * std::f64::consts::TAU / 3.0).cos();
        let with_dt = pole_fourier(&inv, &periods, td, current, w);
        let without = pole_fourier(&inv, &periods, 0.0, current, w);
        let tw = n_per as f64 * ts;
        let expected = 4.0 / std::f64::consts::PI * td * fs * u_dc;
        let mut phase_err = [Complex64::new(0.0, 0.0); 3];
        for (x, pe) in phase_err.iter_mut().enumerate() {
            let err = 2.0 * (with_dt[x] - without[x]) / tw; // phasor of the error fundamental
            let cur_angle = -phi - x as f64 * std::f64::consts::TAU / 3.0;
            let rel = err / Complex64::from_polar(expected, cur_angle + std::f64::consts::PI);
            println!(
                "leg {x}: |dU1| = {:.4} V (expected {expected:.4} V), angle error {:.3} deg",
                err.norm(),
                rel.arg().to_degrees()
            );
            assert!(
                (rel.norm() - 1.0).abs() < 0.01,
                "leg {x}: ratio {}",
                rel.norm()
            );
            assert!(rel.arg().abs() < 1f64.to_radians());
            *pe = err;
        }
        let mean = (phase_err[0] + phase_err[1] + phase_err[2]) / 3.0;
        for pe in &phase_err {
            let ph = pe - mean;
            assert!((ph.norm() - pe.norm()).abs() / expected < 0.01);
        }
    }

    #[test]
    fn exact_segment_matches_fine_rk4() {
        // Isotropic and salient machines, several speeds incl. standstill.
        for &ls in &[1.0, 1.6] {
            let m = machine(ls);
            for &w in &[0.0, 500.0, 1256.6, -900.0] {
                let i0 = [12.0, -30.0];
                let u = [400.0, -150.0];
                let th0 = 0.4;
                let h = 2.5e-4;
                let seg = FreeSeg::new(&m, inverse_park(i0, th0), u, th0, w);
                let ex = seg.eval_dq(h);
                let rk = rk4_dq(&m, i0, u, th0, w, h);
                let err = (ex[0] - rk[0]).hypot(ex[1] - rk[1]);
                assert!(err < 1e-9, "ls={ls} w={w}: {ex:?} vs {rk:?}");
                let start = seg.eval_dq(0.0);
                assert!((start[0] - i0[0]).abs() < 1e-12 && (start[1] - i0[1]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn timeline_events_cover_all_gate_changes() {
        let first = PwmPeriod {
            t_start: 0.0,
            period: 2e-4,
            duties: [0.3, 0.99, 0.0],
        };
        let mut tl = PwmTimeline::start(first, 3e-6);
        tl.roll(PwmPeriod {
            t_start: 2e-4,
            period: 1.6e-4,
            duties: [0.7, 0.01, 1.0],
        });
        let mut ev = Vec::new();
        tl.events(&mut ev);
        let (a, b) = (tl.cur.t_start, tl.cur.t_end());
        let mut bounds = vec![a];
        bounds.extend(ev.iter().copied());
        bounds.push(b);
        // Inside each sub-interval the gate (analytic and by carrier) is constant.
        for w in bounds.windows(2) {
            for x in 0..3 {
                let g0 = tl.gate(x, 0.5 * (w[0] + w[1]));
                for k in 1..50 {
                    let t = w[0] + (w[1] - w[0]) * k as f64 / 50.0;
                    assert_eq!(tl.gate(x, t), g0);
                    assert_eq!(tl.gate_by_carrier(x, t), g0);
                }
            }
        }
        // Leg b: previous d=0.99 -> off edge at 2e-4 - 1e-6, lower turns on 3 us
        // later, i.e. 2 us into this period: dead at the start of the period.
        assert_eq!(tl.gate(1, a + 1e-6), GateState::Dead);
        assert_eq!(tl.gate(1, a + 2.5e-6), GateState::Lower);
        // Leg c: d = 1 -> on from the start, upper after t_d.
        assert_eq!(tl.gate(2, a + 1e-6), GateState::Dead);
        assert_eq!(tl.gate(2, a + 4e-6), GateState::Upper);
    }

    #[test]
    fn zero_current_clamp_holds_and_releases() {
        // All currents zero, standstill, all legs dead: diode bridge blocks.
        let m = machine(1.0);
        let inv = Inverter::new(&InverterParams {
            u_dc: 600.0,
            dead_time: 2e-6,
            device_drops: None,
        })
        .unwrap();
        let eng = Engine { m: &m, inv: &inv };
        let dead = [inv.characteristic(GateState::Dead); 3];
        let mut st = ElectricalState::default();
        let kin = Kinematics {
            t_ref: 0.0,
            theta_ref: 0.0,
            omega_e: 0.0,
        };
        let mut acc = Integrals::default();
        let mut stats = SwitchingStats::default();
        eng.constant_gates(&dead, &mut st, 0.0, 2e-6, &kin, &mut acc, &mut stats);
        assert_eq!(st.i_ab, [0.0, 0.0]);
        assert_eq!(st.conduction, Conduction::AllZero);
        // Line EMF above U_dc (e.g. 4x rated speed): the bridge conducts.
        let kin_fast = Kinematics {
            t_ref: 0.0,
            theta_ref: 0.3,
            omega_e: 4.0 * 1256.6,
        };
        let mut st2 = ElectricalState::default();
        eng.constant_gates(&dead, &mut st2, 0.0, 50e-6, &kin_fast, &mut acc, &mut stats);
        assert!(st2.i_ab[0].hypot(st2.i_ab[1]) > 1.0, "{:?}", st2.i_ab);
        // A positive current in a dead leg is driven to zero by its lower diode
        // (u_a = -200 V with b upper, c lower) and clamps there: the voltage that
        // holds i_a = 0 is (v_b + v_c)/2 = 0 V, inside the rails.
        let chars = [
            inv.characteristic(GateState::Dead),
            inv.characteristic(GateState::Upper),
            inv.characteristic(GateState::Lower),
        ];
        let mut st3 = ElectricalState {
            i_ab: [0.3, 0.0],
            ..Default::default()
        };
        eng.constant_gates(&chars, &mut st3, 0.0, 5e-6, &kin, &mut acc, &mut stats);
        assert!(phase_current(st3.i_ab, 0).abs() < 1e-12, "{:?}", st3.i_ab);
        assert_eq!(st3.conduction, Conduction::OneOpen(0));
        // Hand calculation (ω = 0, R i negligible): before the crossing the phase
        // voltages are (-200, 400, -200) V, so i_a reaches zero at
        // t* = 0.3 A · L / 200 V = 1.455 µs with i_b(t*) = -0.15 + 400 t*/L; then
        // b and c carry the loop current driven by v_b - v_c = 600 V over 2L.
        let l = m.l_d();
        let t_star = 0.3 * l / 200.0;
        let ib = -0.15 + 400.0 * t_star / l + 600.0 / (2.0 * l) * (5e-6 - t_star);
        assert!(
            (phase_current(st3.i_ab, 1) - ib).abs() < 2e-3,
            "{} vs {ib}",
            phase_current(st3.i_ab, 1)
        );
    }
}

//! Magic Formula tyre: vertical spring-damper with lift-off plus MF 5.2 pure
//! longitudinal slip with transient (relaxation) slip, on a wheel body.
//!
//! # Contact kinematics
//! Wheel centre `c` (a point of the wheel body), spin axis `a` (unit, body
//! fixed), heading `h = (a × ẑ)/|a × ẑ|` (forward, horizontal). The contact
//! point `p` is on the road directly below the centre, `p = (c_x, c_y, q)`,
//! with road height `q` and rate `q̇` from the element's excitation slot.
//! - Vertical: deflection `δ = q + R₀ − c_z`, rate `δ̇ = q̇ − ċ_z`;
//!   `F_z = max(0, k_z δ + c_z δ̇)` for `δ > 0`, else 0 (lift-off, no pull).
//!   The wheel load of the EV paper's eqs. 10–13, `F_zi = static load −
//!   k_i1 (z_i1 − q_i)`, is this law about the static equilibrium (with
//!   `c_z = 0`); here it follows from the actual deflection.
//! - Longitudinal: wheel-centre speed `V_x = ċ·h`, spin `Ω = ω·a` (the wheel
//!   body's absolute angular velocity about its axle, positive rolling
//!   forward), slip velocity `V_sx = V_x − r_e Ω` with the effective rolling
//!   radius `r_e` (EV paper: `r_w`, eq. 9).
//!
//! # Longitudinal force
//! The carcass deflection `u` of [`crate::road::tyre::relaxation::TransientSlip`]
//! advances once per step with `(V_x, V_sx, F_z)` held; the transient slip is
//! `κ' = u/σ_κ(F_z) − k_Vlow w(V_x) V_sx / K_xκ(F_z)` (the relaxation module's
//! law, evaluated at the present state so that it is a pure function for
//! linearization), and
//!
//! `F_x = F_x0(κ' − w(V_x) S_Hx(F_z), F_z) − w(V_x) S_Vx(F_z)`
//!
//! with `F_x0` the MF 5.2 pure-slip law ([`crate::road::tyre::mf52`]) and
//! `w(v) = ½(1 + cos(π|v|/V_low))` below `V_low`, 0 above (the relaxation
//! module's low-speed blend). Above `V_low` this is exactly `F_x0(κ', F_z)`.
//! **Low-speed shift fade** (this element's addition): at standstill the MF
//! shifts would give a force `F_x0(0) ≈ K_xκ S_Hx` (−160 N per tyre with the
//! shipped 205/60R15 file) at zero slip and zero deflection, which pushes a
//! parked car; fading `S_Hx` and `S_Vx` out below `V_low` makes `F_x = 0` at
//! `κ' = 0` and rest, so a standing car is in equilibrium. The other
//! low-speed terms (low-speed damping, rest relaxation, sliding limit) are
//! those of the relaxation module. `F_x + F_z` act at the contact point,
//! so `F_x` gives the wheel torque `−r F_x` (EV paper eq. 8, with the loaded
//! radius `r = c_z − q`) and, through the wheel suspension, the pitch
//! moment on the body.
//!
//! # Left out
//! Road slope and camber (the contact normal is vertical), contact-patch
//! enveloping, lateral force, rolling-resistance moment, the loaded-radius
//! dependence of `r_e`, the carcass spring's potential energy (only the
//! vertical spring's `½ k_z δ²` is reported).

use crate::error::Result;
use crate::force::build::{BuildCx, ElementKind};
use crate::force::*;
use crate::math::*;
use crate::road::tyre::{Mf52Longitudinal, RelaxationLength, Tir, TransientSlip};

/// Magic Formula tyre element (see the module doc).
pub struct MagicFormulaTyre {
    pub name: String,
    pub group: Option<String>,
    /// Wheel centre on the wheel body.
    pub wheel: BodyPoint,
    /// Spin axis in the wheel body frame (unit).
    pub axle_b: DVec3,
    /// Unloaded radius R₀ [m].
    pub unloaded_radius: f64,
    /// Effective rolling radius r_e [m].
    pub rolling_radius: f64,
    /// Vertical stiffness [N/m] and damping [N s/m].
    pub kz: f64,
    pub cz: f64,
    /// Excitation slot carrying the road under this tyre.
    pub slot: usize,
    /// Transient-slip state (carcass deflection).
    pub slip: TransientSlip,
}

/// Contact kinematics and loads at one state.
#[derive(Clone, Copy, Debug)]
pub struct Contact {
    /// Wheel centre [m, world].
    pub centre: DVec3,
    /// Contact point on the road [m, world].
    pub point: DVec3,
    /// Forward unit vector in the road plane.
    pub heading: DVec3,
    /// Vertical deflection δ [m] and its rate [m/s].
    pub deflection: f64,
    pub deflection_rate: f64,
    /// Wheel load F_z [N] (≥ 0).
    pub fz: f64,
    /// Wheel-centre speed along the heading [m/s].
    pub vx: f64,
    /// Spin rate about the axle [rad/s].
    pub omega: f64,
    /// Slip velocity V_x − r_e Ω [m/s].
    pub vsx: f64,
}

impl MagicFormulaTyre {
    /// Contact kinematics at the state `s`.
    pub fn contact(&self, s: &StateView) -> Contact {
        let b = &s.bodies[self.wheel.body];
        let c = b.point(self.wheel.p_b);
        let v = b.point_velocity(self.wheel.p_b);
        let axle = b.pose.rotation * self.axle_b;
        let h = axle.cross(DVec3::Z);
        let heading = if h.length_squared() > 1e-18 {
            h.normalize()
        } else {
            DVec3::X
        };
        let ex = s.excitation[self.slot];
        let deflection = ex.z + self.unloaded_radius - c.z;
        let deflection_rate = ex.zd - v.z;
        let fz = if deflection > 0.0 {
            (self.kz * deflection + self.cz * deflection_rate).max(0.0)
        } else {
            0.0
        };
        let vx = v.dot(heading);
        let omega = b.angvel.dot(axle);
        Contact {
            centre: c,
            point: DVec3::new(c.x, c.y, ex.z),
            heading,
            deflection,
            deflection_rate,
            fz,
            vx,
            omega,
            vsx: vx - self.rolling_radius * omega,
        }
    }

    /// Transient slip κ' at the contact state (0 when lifted off).
    pub fn transient_slip(&self, c: &Contact) -> f64 {
        if !(c.fz > 0.0) {
            return 0.0;
        }
        let mf = self.slip.model();
        let sigma = self.slip.length().sigma(mf, c.fz);
        let w = self.slip.low_speed().blend(c.vx);
        let k = mf.slip_stiffness(c.fz);
        let damping = if k > 0.0 {
            self.slip.low_speed().k_vlow0 * w * c.vsx / k
        } else {
            0.0
        };
        self.slip.deflection() / sigma - damping
    }

    /// Longitudinal force F_x [N] at the contact state (see the module doc).
    pub fn force_x(&self, c: &Contact) -> f64 {
        if !(c.fz > 0.0) {
            return 0.0;
        }
        let mf = self.slip.model();
        let w = self.slip.low_speed().blend(c.vx);
        let kappa = self.transient_slip(c);
        mf.fx(kappa - w * mf.horizontal_shift(c.fz), c.fz) - w * mf.vertical_shift(c.fz)
    }

    /// Kinematic slip −V_sx / max(|V_x|, V_low) (the transient slip's
    /// steady-state value above V_low; bounded at standstill).
    pub fn kinematic_slip(&self, c: &Contact) -> f64 {
        -c.vsx / c.vx.abs().max(self.slip.low_speed().v_low)
    }
}

impl ForceElement for MagicFormulaTyre {
    crate::force::element_identity!(bodies: [wheel.body]);
    fn add_forces(&self, s: &StateView, out: &mut Forces) {
        let c = self.contact(s);
        if !(c.fz > 0.0) {
            return;
        }
        let fx = self.force_x(&c);
        out.add_at_point(
            s,
            self.wheel.body,
            c.point,
            c.heading * fx + DVec3::Z * c.fz,
        );
    }
    fn potential_energy(&self, s: &StateView) -> f64 {
        let c = self.contact(s);
        if c.deflection > 0.0 {
            0.5 * self.kz * c.deflection * c.deflection
        } else {
            0.0
        }
    }
    fn outputs(&self) -> Vec<String> {
        crate::force::output_names(
            "fx fz kappa slip vx omega wheel_speed deflection road_z carcass_u",
        )
    }
    fn eval_outputs(&self, s: &StateView, out: &mut Vec<f64>) {
        let c = self.contact(s);
        out.extend([
            self.force_x(&c),
            c.fz,
            self.transient_slip(&c),
            self.kinematic_slip(&c),
            c.vx,
            c.omega,
            self.rolling_radius * c.omega,
            c.deflection,
            s.excitation[self.slot].z,
            self.slip.deflection(),
        ]);
    }
    fn save_internal(&self) -> Option<Snapshot> {
        Some(snapshot(&self.slip))
    }
    fn restore_internal(&mut self, s: &Snapshot) {
        restore(&mut self.slip, s)
    }
    fn advance(&mut self, s: &StateView, dt: f64) {
        let c = self.contact(s);
        // Non-finite inputs leave the state unchanged; the world reports the
        // non-finite body state itself.
        let _ = self.slip.advance(dt, c.vx, c.vsx, c.fz);
    }
    fn excitation_slot(&self) -> Option<usize> {
        Some(self.slot)
    }
}

/// `type = "magic_formula"`: Magic Formula 5.2 tyre (pure longitudinal slip,
/// transient slip) with a vertical spring-damper and lift-off, on a wheel
/// (rotor) body.
#[derive(Clone, Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MagicFormulaDesc {
    pub wheel: String,
    /// Wheel centre in the wheel link frame [m].
    pub centre: [f64; 3],
    /// Spin axis in the wheel link frame (default `[0, 1, 0]`).
    #[serde(default)]
    pub axle: Option<[f64; 3]>,
    /// `.tir` property file, relative to this description.
    pub tir: String,
    /// Effective rolling radius r_e of the slip [m].
    pub rolling_radius: f64,
    /// Unloaded radius R₀ [m] (default: the file's UNLOADED_RADIUS).
    #[serde(default)]
    pub unloaded_radius: Option<f64>,
    /// Vertical stiffness [N/m] (default: the file's VERTICAL_STIFFNESS,
    /// required when the file has none).
    #[serde(default)]
    pub vertical_stiffness: Option<f64>,
    /// Vertical damping [N s/m] (default: the file's VERTICAL_DAMPING, else 0).
    #[serde(default)]
    pub vertical_damping: Option<f64>,
    /// Low-speed terms of the transient slip (`v_low`, `k_vlow0`, `v_rest`).
    pub low_speed: crate::road::tyre::LowSpeed,
}

impl ElementKind for MagicFormulaTyre {
    const TYPE: &'static str = "magic_formula";
    type Desc = MagicFormulaDesc;
    fn files(d: &MagicFormulaDesc) -> Vec<String> {
        vec![d.tir.clone()]
    }
    fn build(d: &MagicFormulaDesc, cx: &mut BuildCx) -> Result<Box<dyn ForceElement>> {
        let lw = cx.moving_link(&d.wheel, "wheel")?;
        let dir = cx.model.path.parent().unwrap_or(std::path::Path::new("."));
        let tir = &d.tir;
        let t = Tir::read(&dir.join(tir)).map_err(|e| cx.err(format!("tir = '{tir}': {e}")))?;
        let mf =
            Mf52Longitudinal::from_tir(&t).map_err(|e| cx.err(format!("tir = '{tir}': {e}")))?;
        let len =
            RelaxationLength::from_tir(&t).map_err(|e| cx.err(format!("tir = '{tir}': {e}")))?;
        let slip = TransientSlip::new(mf, len, d.low_speed)
            .map_err(|e| cx.err(format!("low_speed: {e}")))?;
        let r_e = cx.positive("rolling_radius", d.rolling_radius)?;
        let r0 = cx.positive(
            "unloaded_radius",
            d.unloaded_radius.unwrap_or(t.dimension.unloaded_radius),
        )?;
        let kz = match d.vertical_stiffness.or(t.vertical.vertical_stiffness) {
            Some(k) => cx.positive("vertical_stiffness", k)?,
            None => {
                return Err(cx.err(format!(
                    "'{tir}' has no [VERTICAL] VERTICAL_STIFFNESS: give vertical_stiffness [N/m]"
                )));
            }
        };
        let cz = cx.nonneg(
            "vertical_damping",
            d.vertical_damping
                .or(t.vertical.vertical_damping)
                .unwrap_or(0.0),
        )?;
        let a = cx.unit("axle", d.axle.unwrap_or([0.0, 1.0, 0.0]))?;
        let slot = cx.road_slot();
        Ok(Box::new(MagicFormulaTyre {
            name: cx.name().to_string(),
            group: cx.group(),
            wheel: cx.body_point(lw, d.centre),
            axle_b: lw.x_body_link.rotation * a,
            unloaded_radius: r0,
            rolling_radius: r_e,
            kz,
            cz,
            slot,
            slip,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road::tyre::{LowSpeed, Mf52Longitudinal, RelaxationLength, Tir, write_tir};

    const R0: f64 = 0.3057;
    const RE: f64 = 0.29;
    const KZ: f64 = 210_000.0;

    fn shipped() -> Tir {
        let p = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("models/tyres/passenger_205_60R15.tir");
        Tir::read(&p).unwrap()
    }

    fn low() -> LowSpeed {
        LowSpeed {
            v_low: 1.0,
            k_vlow0: 3100.0,
            v_rest: 0.05,
        }
    }

    fn tyre_from(tir: &Tir) -> MagicFormulaTyre {
        let mf = Mf52Longitudinal::from_tir(tir).unwrap();
        let len = RelaxationLength::from_tir(tir).unwrap();
        MagicFormulaTyre {
            name: "t".into(),
            group: None,
            wheel: BodyPoint {
                body: 1,
                p_b: DVec3::ZERO,
            },
            axle_b: DVec3::Y,
            unloaded_radius: R0,
            rolling_radius: RE,
            kz: KZ,
            cz: 0.0,
            slot: 0,
            slip: TransientSlip::new(mf, len, low()).unwrap(),
        }
    }

    /// Wheel body at height z moving forward at vx, spinning at omega about +y.
    fn wheel_state(z: f64, vx: f64, omega: f64) -> [BodyState; 2] {
        [
            BodyState::GROUND,
            BodyState {
                pose: Pose::from_translation(DVec3::new(0.0, 0.7, z)),
                linvel: DVec3::new(vx, 0.0, 0.0),
                angvel: DVec3::new(0.0, omega, 0.0),
            },
        ]
    }

    fn view<'a>(b: &'a [BodyState], ex: &'a [Excitation]) -> StateView<'a> {
        StateView::new(0.0, b, &[], ex, &[])
    }

    /// Steady force for an imposed slip κ at speed vx and load fz.
    fn steady_fx(t: &mut MagicFormulaTyre, kappa: f64, fz: f64) -> (f64, Contact) {
        let vx = 15.0;
        // κ = −V_sx/V_x ⇒ Ω = V_x (1 + κ)/r_e.
        let b = wheel_state(R0 - fz / KZ, vx, vx * (1.0 + kappa) / RE);
        let ex = [Excitation::default()];
        let s = view(&b, &ex);
        // Many relaxation times σ/V_x (10–23 ms): e^{−80} at the largest.
        for _ in 0..1800 {
            t.advance(&s, 1e-3);
        }
        let c = t.contact(&s);
        (t.force_x(&c), c)
    }

    #[test]
    fn steady_state_force_equals_the_magic_formula() {
        let tir = shipped();
        let mf = Mf52Longitudinal::from_tir(&tir).unwrap();
        let mut t = tyre_from(&tir);
        for &fz in &[2000.0, 3300.0, 6000.0] {
            for &k in &[-0.3, -0.05, -0.01, 0.0, 0.004, 0.02, 0.1, 0.5] {
                let (fx, c) = steady_fx(&mut t, k, fz);
                // F_z follows from the deflection.
                assert!((c.fz - fz).abs() < 1e-6 * fz, "{}", c.fz);
                let expect = mf.fx(k, fz);
                assert!(
                    (fx - expect).abs() < 1e-6 * mf.peak_friction(fz) * fz,
                    "fz {fz} κ {k}: element {fx} vs mf52 {expect}"
                );
            }
        }
    }

    #[test]
    fn element_reproduces_characteristic_points() {
        let tir = shipped();
        let mf = Mf52Longitudinal::from_tir(&tir).unwrap();
        let mut t = tyre_from(&tir);
        for &fz in &[2500.0, 4000.0, 5500.0] {
            let shx = mf.horizontal_shift(fz);
            let (f0, _) = steady_fx(&mut t, -shx, fz);
            assert!(
                (f0 - mf.vertical_shift(fz)).abs() < 1e-6,
                "F(−S_Hx) = S_Vx: {f0}"
            );
            // Slope at κ = −S_Hx is K_xκ (central difference of element forces).
            let h = 1e-5;
            let (fp, _) = steady_fx(&mut t, -shx + h, fz);
            let (fm, _) = steady_fx(&mut t, -shx - h, fz);
            let slope = (fp - fm) / (2.0 * h);
            let k = mf.slip_stiffness(fz);
            assert!((slope / k - 1.0).abs() < 1e-4, "slope {slope} vs K {k}");
            // Peak ≈ μ_x F_z (+ S_Vx) on the driving side.
            let peak = (0..125)
                .map(|i| steady_fx(&mut t, 0.05 + 0.002 * i as f64, fz).0)
                .fold(f64::NEG_INFINITY, f64::max);
            let d = mf.peak_friction(fz) * fz + mf.vertical_shift(fz);
            assert!((peak / d - 1.0).abs() < 1e-3, "peak {peak} vs μF_z {d}");
            // Load dependence through df_z: μ_x = PDX1 + PDX2 df_z with the
            // file's PDX1 = 1.210, PDX2 = −0.037, F_z0 = 4000 N (written out
            // here, not taken from mf52).
            let mu_hand = 1.210 - 0.037 * (fz - 4000.0) / 4000.0;
            let mu_elem = (peak - mf.vertical_shift(fz)) / fz;
            assert!(
                (mu_elem / mu_hand - 1.0).abs() < 1e-3,
                "{mu_elem} vs {mu_hand}"
            );
        }
    }

    #[test]
    fn tir_round_trip_gives_the_same_element() {
        let tir = shipped();
        let back = Tir::parse(&write_tir(&tir).unwrap(), "rt").unwrap();
        let mut a = tyre_from(&tir);
        let mut b = tyre_from(&back);
        for &k in &[-0.2, 0.01, 0.15] {
            assert_eq!(
                steady_fx(&mut a, k, 3500.0).0,
                steady_fx(&mut b, k, 3500.0).0
            );
        }
    }

    #[test]
    fn standstill_gives_no_force_and_lift_off_no_pull() {
        let mut t = tyre_from(&shipped());
        let b = wheel_state(R0 - 3300.0 / KZ, 0.0, 0.0);
        let ex = [Excitation::default()];
        let s = view(&b, &ex);
        for _ in 0..1000 {
            t.advance(&s, 1e-3);
        }
        let c = t.contact(&s);
        assert!((c.fz - 3300.0).abs() < 1e-6);
        assert!(t.force_x(&c).abs() < 1e-9, "{}", t.force_x(&c));
        let mut f = Forces::new(2);
        t.add_forces(&s, &mut f);
        assert!((f.f[1].z - 3300.0).abs() < 1e-6 && f.f[1].x.abs() < 1e-9);
        // Lifted off: no force at all, state reset.
        let b = wheel_state(R0 + 0.01, 5.0, 30.0);
        let s = view(&b, &ex);
        t.advance(&s, 1e-3);
        let mut f = Forces::new(2);
        t.add_forces(&s, &mut f);
        assert_eq!(f.f[1], DVec3::ZERO);
        assert_eq!(t.slip.deflection(), 0.0);
    }

    /// Quarter vehicle launched from rest: body mass m on the wheel hub,
    /// wheel inertia I, torque ramped to T; explicit integration at dt.
    #[test]
    fn launch_from_rest_is_smooth_and_slip_is_bounded() {
        let mut t = tyre_from(&shipped());
        let (m, inertia, fz) = (335.0, 1.2, 3300.0);
        let z = R0 - fz / KZ;
        let dt = 5e-4;
        let (mut x, mut v, mut om) = (0.0, 0.0, 0.0);
        let ex = [Excitation::default()];
        let mut kmax: f64 = 0.0;
        let torque = |time: f64| 150.0 * (time / 0.2).min(1.0);
        for i in 0..8000 {
            let time = i as f64 * dt;
            let mut b = wheel_state(z, v, om);
            b[1].pose.translation.x = x;
            let s = view(&b, &ex);
            t.advance(&s, dt);
            let c = t.contact(&s);
            let fx = t.force_x(&c);
            let k = t.transient_slip(&c);
            assert!(fx.is_finite() && k.is_finite());
            assert!(
                fx >= -1e-6,
                "no reverse force while driving: {fx} at {time}"
            );
            kmax = kmax.max(k.abs());
            // Wheel: I dΩ/dt = T − r F_x (loaded radius), vehicle: m dv/dt = F_x.
            om += dt * (torque(time) - (z) * fx) / inertia;
            v += dt * fx / m;
            x += dt * v;
        }
        // Steady: F_x ≈ m a with a = T/(r (m + I/r²)); the slip settles on the
        // MF value for that force and stays small.
        let a_exp = 150.0 / (z * (m + inertia / (z * z)));
        let b = wheel_state(z, v, om);
        let s = view(&b, &ex);
        let c = t.contact(&s);
        let fx = t.force_x(&c);
        assert!(
            (fx / (m * a_exp) - 1.0).abs() < 0.02,
            "{fx} vs {}",
            m * a_exp
        );
        let mf = t.slip.model().clone();
        // Steady driving slip for that force (κ + S_Hx small: linear range).
        let k_lin = fx / mf.slip_stiffness(fz) - mf.horizontal_shift(fz);
        assert!((t.kinematic_slip(&c) - k_lin).abs() < 0.1 * k_lin.abs() + 2e-4);
        assert!(kmax < 0.05, "transient slip peaked at {kmax}");
        // 4 s at a_exp after the 0.2 s torque ramp (which loses 0.1 s).
        assert!((v - 3.9 * a_exp).abs() < 0.02 * v, "{v} vs {}", 3.9 * a_exp);
    }
}

//! Order algebra of the inverter-fed hub PMSM and its air gap: which
//! frequencies each electromagnetic quantity can contain at constant speed.
//!
//! Derivation: the spatial and time harmonics of the air-gap field and the
//! "Order algebra" section of [`crate::machines::airgap`] (each field component
//! `e^{i(να − 2π f t)}` of class ν mod 12; PM: ν = q p + j Q_s, f = q f_c, q
//! odd; armature: ν ≡ 4σ (mod 12) for a current component of sequence σ).
//! Here it is closed with the spectrum of the drive's currents
//! ([`crate::machines::pmsm`]): every phase-current component sits at
//! `f = M f_s + K f_c` (f_c = p n/60, f_s the switching frequency, M ≥ 0 the
//! carrier multiple, K an integer: baseband (6k ± 1) f_c from the dead time,
//! carrier sidebands from SVPWM, the even extras of regular sampling), and the
//! three phases of a symmetric drive are the same waveform shifted by a third
//! of the electrical period, so the component has sequence σ = +1 for
//! K ≡ 1 and σ = −1 for K ≡ 2 (mod 3) (K ≡ 0 would be zero sequence, which
//! the isolated neutral suppresses). Then, signed frequencies in the
//! `e^{−i2πft}` convention of the stress waves:
//!
//! | quantity | lines `M f_s + K f_c` with |
//! |---|---|
//! | phase current | K ≢ 0 (mod 3) |
//! | stress wave of order −4j (N_t = 4), stator frame | K ≡ 2j (mod 3) |
//! | net UMF (stator = −rotor) with the two-term ε of eq. 22, and torque | K ≡ 0 (mod 3) (the 0-order wave, j = 0) |
//!
//! (PM×armature: K = q + n with q + σ ≡ 2j, σ ≡ n (mod 3); PM×PM and
//! armature×armature obey the same class sum.) The strong lines of the net
//! UMF and the torque are those from naturally-sampled current lines
//! (M + K odd in the current, M + K even after the PM fundamental): 6k f_c,
//! f_s ± 3 f_c, f_s ± 9 f_c, 2 f_s + 6k f_c, and f_s itself from the
//! regular-sampling lines f_s ± f_c of the current. With more eccentricity
//! orders (`eccentricity_permeance_orders ≥ 2`) the N_t-order wave adds
//! K ≡ 2 lines to the net UMF at weight ε³.
//!
//! Frames: a wave of order m seen in the stator frame at f appears in the
//! rotor frame at `f − m f_r` (f_r = n/60); the 0-order wave is the same in
//! both, the order −4j wave's `2j f_c` line moves to `2j f_c + 4j f_r`
//! (= j Q_s f_r for 36/32).

/// Quantity whose line rule is asked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// A phase current.
    PhaseCurrent,
    /// Net UMF on stator or rotor with the two-term eccentricity series.
    NetUmf,
    /// Electromagnetic torque (dq or Maxwell).
    Torque,
    /// Stress wave of spatial order `order` (a multiple of 4) in the stator frame.
    StressWave { order: i64 },
}

/// Whether a line `M f_s + K f_c` of sideband index `k` (= K) is allowed.
pub fn allowed(q: Quantity, k: i64) -> bool {
    match q {
        Quantity::PhaseCurrent => k.rem_euclid(3) != 0,
        Quantity::NetUmf | Quantity::Torque => k.rem_euclid(3) == 0,
        Quantity::StressWave { order } => {
            order.rem_euclid(4) == 0 && k.rem_euclid(3) == (-order / 4 * 2).rem_euclid(3)
        }
    }
}

/// `f = M f_s + K f_c` with M the nearest (signed) multiple of `f_s` and K an
/// integer, if `f` lies within `tol` [Hz] of such a line and
/// `|K| f_c < f_s/2` (the sideband groups do not overlap); `f_s = 0` means
/// baseband only (M = 0).
pub fn decompose(f: f64, f_s: f64, f_c: f64, tol: f64) -> Option<(i64, i64)> {
    let m = if f_s > 0.0 { (f / f_s).round() } else { 0.0 };
    let rest = f - m * f_s;
    let k = (rest / f_c).round();
    if (rest - k * f_c).abs() <= tol && (f_s == 0.0 || (k * f_c).abs() < 0.5 * f_s) {
        Some((m as i64, k as i64))
    } else {
        None
    }
}

/// Frequency in the rotor frame of a stress wave of spatial order `order` seen
/// at `f_stator` in the stator frame; `f_r` the rotation frequency n/60.
pub fn rotor_frame_frequency(f_stator: f64, order: i64, f_r: f64) -> f64 {
    f_stator - order as f64 * f_r
}

#[cfg(test)]
mod tests {
    //! The drive's currents through the air-gap model at constant speed:
    //! spectra of current, net UMF, torque and the frame-resolved stress waves
    //! against the rules above and the paper's lists (four-hub EV paper,
    //! Figs. 2(b), 4, 8, 16, Table 2).
    use super::*;
    use crate::machines::airgap::{AirgapModel, MachineGeometry};
    use crate::machines::pmsm::{PmsmDrive, PmsmDriveConfig};
    use num_complex::Complex64;
    use std::f64::consts::TAU;

    /// Signed spectrum (e^{−i2πft} convention) with a periodic Hann window,
    /// amplitude-corrected: (f [Hz], |C_f|).
    fn signed_spectrum(x: &[Complex64], fs: f64) -> Vec<(f64, f64)> {
        windowed_signed_spectrum(x, fs, true)
    }

    /// The same with a Hann (`hann`) or a rectangular window (for records of
    /// a whole number of periods).
    fn windowed_signed_spectrum(x: &[Complex64], fs: f64, hann: bool) -> Vec<(f64, f64)> {
        let n = x.len();
        let w: Vec<f64> = (0..n)
            .map(|k| {
                if hann {
                    0.5 - 0.5 * (TAU * k as f64 / n as f64).cos()
                } else {
                    1.0
                }
            })
            .collect();
        let sw: f64 = w.iter().sum();
        let buf: Vec<Complex64> = x.iter().zip(&w).map(|(v, w)| v * w).collect();
        crate::machines::signed_fft(buf)
            .into_iter()
            .map(|(kk, c)| (-(kk as f64) * fs / n as f64, c.norm() / sw))
            .collect()
    }

    /// One-sided amplitude spectrum of a real signal (Hann): (f, amplitude).
    fn spectrum(x: &[f64], fs: f64) -> Vec<(f64, f64)> {
        windowed_spectrum(x, fs, true)
    }

    fn windowed_spectrum(x: &[f64], fs: f64, hann: bool) -> Vec<(f64, f64)> {
        let c: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        let s = windowed_signed_spectrum(&c, fs, hann);
        let n = x.len();
        (0..=n / 2)
            .map(|k| {
                let a = s[k].1 * if k == 0 { 1.0 } else { 2.0 };
                (k as f64 * fs / n as f64, a)
            })
            .collect()
    }

    struct Record {
        f_c: f64,
        f_r: f64,
        f_s: f64,
        rate: f64,
        i_a: Vec<f64>,
        f_stator_z: Vec<f64>,
        f_stator_x: Vec<f64>,
        torque_dq: Vec<f64>,
        torque_maxwell: Vec<f64>,
        /// Stress waves of orders 0, −4, −8, −12: (stator frame, rotor frame).
        waves: Vec<(i64, Vec<Complex64>, Vec<Complex64>)>,
        max_reaction_error: f64,
    }

    /// The drive at constant speed and torque, each mechanical step's mean
    /// currents through the air gap at a constant eccentricity; records an
    /// integer number of periods after a settling time.
    fn record(rpm: f64, torque: f64, e_m: f64, settle: f64, length: f64) -> Record {
        let cfg = PmsmDriveConfig::six_by_six_iwm();
        let mut drive = PmsmDrive::new(&cfg).unwrap();
        let ag = AirgapModel::new(&MachineGeometry::four_hub_ev_36s32p()).unwrap();
        let dt = 25e-6;
        let w = rpm * TAU / 60.0;
        let n_settle = (settle / dt).round() as usize;
        let n = (length / dt).round() as usize;
        let orders = [0i64, -4, -8, -12];
        let mut r = Record {
            f_c: 16.0 * rpm / 60.0,
            f_r: rpm / 60.0,
            f_s: drive.switching_frequency_hz(w),
            rate: 1.0 / dt,
            i_a: Vec::with_capacity(n),
            f_stator_z: Vec::with_capacity(n),
            f_stator_x: Vec::with_capacity(n),
            torque_dq: Vec::with_capacity(n),
            torque_maxwell: Vec::with_capacity(n),
            waves: orders
                .iter()
                .map(|&o| (o, Vec::new(), Vec::new()))
                .collect(),
            max_reaction_error: 0.0,
        };
        for k in 0..n_settle + n {
            let th0 = w * k as f64 * dt;
            let s = drive.advance(dt, th0, w, torque);
            if k < n_settle {
                continue;
            }
            let th = th0 + 0.5 * w * dt;
            let o = ag.evaluate(s.i_abc_mean, th, e_m).unwrap();
            r.i_a.push(s.i_abc_mean[0]);
            r.f_stator_z.push(o.f_stator_z);
            r.f_stator_x.push(o.f_stator_x);
            r.torque_dq.push(s.torque_mean);
            r.torque_maxwell.push(o.torque_rotor);
            let scale = o.f_stator_z.abs().max(1.0);
            r.max_reaction_error = r
                .max_reaction_error
                .max((o.f_rotor_z + o.f_stator_z).abs() / scale)
                .max((o.f_rotor_x + o.f_stator_x).abs() / scale);
            for (order, st, ro) in r.waves.iter_mut() {
                let sw = ag.stress_wave(s.i_abc_mean, th, e_m, *order).unwrap();
                st.push(sw.radial_stator);
                ro.push(sw.radial_rotor);
            }
        }
        r
    }

    /// Lines a rule allows, folded into the band of a record sampled at
    /// `rate` (one-sided: [0, rate/2]; signed: (−rate/2, rate/2]; folding keeps
    /// K mod 3, `rate` being a whole multiple of f_s): baseband harmonics
    /// `K f_c` up to the Nyquist frequency and the near sidebands `M f_s + K f_c`, |K| ≤ 12,
    /// of every carrier multiple up to the sampling rate.
    fn allowed_lines(
        f_s: f64,
        f_c: f64,
        rate: f64,
        ok: impl Fn(i64) -> bool,
        signed: bool,
    ) -> Vec<f64> {
        let mut v = Vec::new();
        let m_max = (rate / f_s).ceil() as i64 + 1;
        let k_base = (0.5 * rate / f_c).floor() as i64;
        for m in -m_max..=m_max {
            let k_max = if m == 0 { k_base } else { 12 };
            for k in -k_max..=k_max {
                if !ok(k) {
                    continue;
                }
                let f = m as f64 * f_s + k as f64 * f_c;
                let mut g = f - (f / rate).round() * rate;
                if !signed {
                    g = g.abs();
                }
                if g != 0.0 {
                    v.push(g);
                }
            }
        }
        v
    }

    /// Largest amplitude more than `guard` [Hz] away from DC and from every
    /// allowed line: what a rule does not explain; (f, amplitude).
    fn others(spec: &[(f64, f64)], lines: &[f64], guard: f64) -> (f64, f64) {
        spec.iter()
            .filter(|(f, _)| f.abs() > guard && lines.iter().all(|l| (f - l).abs() > guard))
            .fold((0.0, 0.0), |a, v| if v.1 > a.1 { *v } else { a })
    }

    /// Amplitude of a line: the largest bin within `tol` of `f`.
    fn at(spec: &[(f64, f64)], f: f64, tol: f64) -> f64 {
        spec.iter()
            .filter(|(g, _)| (g - f).abs() <= tol)
            .map(|v| v.1)
            .fold(0.0, f64::max)
    }

    fn db(a: f64, b: f64) -> f64 {
        20.0 * (a / b).log10()
    }

    /// "Large": within 12 dB (a factor 4) of the strongest line the paper lists.
    const LARGE_DB: f64 = -12.0;

    /// One quantity against its rule and the paper's list: every listed line
    /// is present (above what the rule does not explain… or at least above
    /// the record's noise), and nothing the rule does not explain is large.
    fn check_lines(
        name: &str,
        spec: &[(f64, f64)],
        lines: &[f64],
        listed: &[(i64, i64)],
        f_s: f64,
        f_c: f64,
        bin: f64,
    ) {
        let other = others(spec, lines, 1.5 * bin);
        let mut amps = Vec::new();
        for &(m, k) in listed {
            let a = at(spec, m as f64 * f_s + k as f64 * f_c, bin);
            amps.push(a);
            println!("    {name}: {m} f_s {k:+} f_c = {a:.3e}");
        }
        let strongest = amps.iter().cloned().fold(0.0, f64::max);
        let mut sorted: Vec<f64> = spec.iter().map(|v| v.1).collect();
        sorted.sort_by(|a, b| a.total_cmp(b));
        let noise = sorted[sorted.len() / 2];
        println!(
            "    {name}: strongest listed {strongest:.3e}, strongest unexplained {:.3e} at {} Hz ({:+.1} dB), median bin {noise:.3e}",
            other.1,
            other.0,
            db(other.1, strongest)
        );
        for (&(m, k), &a) in listed.iter().zip(&amps) {
            assert!(
                a > 100.0 * noise,
                "{name}: {m} f_s {k:+} f_c = {a:e} is not a line (median bin {noise:e})"
            );
        }
        assert!(
            db(other.1, strongest) < LARGE_DB,
            "{name}: an unexplained line ({:e} at {} Hz) is within {} dB of the strongest listed one ({strongest:e})",
            other.1,
            other.0,
            -LARGE_DB
        );
    }

    fn check_speed(rpm: f64) {
        // Rated torque, a constant eccentricity of 0.1 mm (ε = 0.021).
        let r = record(rpm, 450.0, 1e-4, 0.1, 0.1);
        let (f_c, f_s, f_r) = (r.f_c, r.f_s, r.f_r);
        let bin = r.rate / r.i_a.len() as f64;
        println!("{rpm} rpm: f_c = {f_c} Hz, f_s = {f_s} Hz, f_r = {f_r} Hz");
        assert!(
            r.max_reaction_error < 1e-12,
            "rotor force is minus the stator force: {:e}",
            r.max_reaction_error
        );
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;

        // Phase current: K ≢ 0 (mod 3); the paper's lines (Figs. 2(b), 8).
        let si = spectrum(&r.i_a, r.rate);
        let cur = allowed_lines(
            f_s,
            f_c,
            r.rate,
            |k| allowed(Quantity::PhaseCurrent, k),
            false,
        );
        check_lines(
            "current",
            &si,
            &cur,
            &[(0, 1), (0, 5), (0, 7), (1, -2), (1, 2), (1, -4), (1, 4)],
            f_s,
            f_c,
            bin,
        );

        // Net UMF and torque: K ≡ 0 (mod 3); the paper's Fig. 4 (its 0-order
        // part) and Fig. 16.
        let umf = allowed_lines(f_s, f_c, r.rate, |k| allowed(Quantity::NetUmf, k), false);
        let umf_list = [(0, 6), (0, 12), (1, -3), (1, 3), (1, -9), (1, 9)];
        let torque_list = [(0, 6), (0, 12), (1, -3), (1, 3), (1, -9), (1, 9), (2, 0)];
        for (name, x, list) in [
            ("UMF F_z", &r.f_stator_z, &umf_list[..]),
            ("UMF F_x", &r.f_stator_x, &umf_list[..]),
            ("torque (dq)", &r.torque_dq, &torque_list[..]),
            ("torque (Maxwell)", &r.torque_maxwell, &torque_list[..]),
        ] {
            println!("  {name}: mean {:.4e}", mean(x));
            let sp = spectrum(x, r.rate);
            check_lines(name, &sp, &umf, list, f_s, f_c, bin);
            // The N_t-order lines of the paper's stator list (2f_c, 4f_c, 8f_c,
            // 10f_c, f_s ± f_c) are not 0-order: here they come only from the
            // drive's asymmetry (see the synchronous-PWM test below).
            for (m, k) in [(0, 2), (0, 4), (0, 8), (0, 10), (1, -1), (1, 1)] {
                let a = at(&sp, m as f64 * f_s + k as f64 * f_c, bin);
                println!("      not 0-order: {m} f_s {k:+} f_c = {a:.3e}");
            }
        }
        // Maxwell torque = 1.5 p ψ i_q: means within 2 % (law level:
        // airgap::tests::maxwell_torque_equals_dq_torque_at_rated_current).
        let (tm, tq) = (mean(&r.torque_maxwell), mean(&r.torque_dq));
        println!("  mean torque: Maxwell {tm:.3} N m, dq {tq:.3} N m");
        assert!((tm / tq - 1.0).abs() < 0.02, "{tm} vs {tq}");

        // Stress waves by frame (paper Fig. 4(b)–(c)).
        let wave = |o: i64| r.waves.iter().find(|w| w.0 == o).unwrap();
        for (order, st, ro) in &r.waves {
            let ss = signed_spectrum(st, r.rate);
            let sr = signed_spectrum(ro, r.rate);
            let top = ss
                .iter()
                .cloned()
                .fold((0.0, 0.0), |a, v| if v.1 > a.1 { v } else { a });
            // The rotor frame is the stator frame moved by −order·f_r, bin by bin.
            let shift = (-(*order) as f64 * f_r / bin).round() as i64;
            let n = ss.len() as i64;
            let idx = |f: f64| ((-f / bin).round() as i64).rem_euclid(n) as usize;
            let mut worst: f64 = 0.0;
            for &(f, a) in &ss {
                let b = sr[idx(f + shift as f64 * bin)].1;
                worst = worst.max((a - b).abs() / top.1);
            }
            println!(
                "  order {order}: stator frame strongest {:.3e} Pa at {} Hz",
                top.1, top.0
            );
            assert!(
                worst < 1e-9,
                "order {order}: rotor frame ≠ stator frame moved by {} Hz ({worst:e})",
                -(*order) as f64 * f_r
            );
        }
        let amp = |v: &[Complex64], f: f64| at(&signed_spectrum(v, r.rate), f, bin);
        let top = |v: &[Complex64]| {
            signed_spectrum(v, r.rate)
                .into_iter()
                .fold((0.0, 0.0), |a, v| if v.1 > a.1 { v } else { a })
        };
        // Paper's stator list, N_t-order part: 2f_c, 4f_c, 8f_c, 10f_c (order
        // −4: K = 2, −4, 8, −10), f_s − f_c and −(f_s + f_c) (K = −1).
        let w4 = wave(-4);
        let (top_s, top_r) = (top(&w4.1), top(&w4.2));
        for f in [
            2.0 * f_c,
            -4.0 * f_c,
            8.0 * f_c,
            -10.0 * f_c,
            f_s - f_c,
            -(f_s + f_c),
        ] {
            let a = amp(&w4.1, f);
            println!(
                "    order -4, stator frame, {f:+.0} Hz: {a:.3e} Pa ({:+.1} dB re its strongest)",
                db(a, top_s.1)
            );
            assert!(db(a, top_s.1) > -60.0, "order −4 stator line {f} Hz: {a:e}");
        }
        // The 0-order part (6 f_c, 12 f_c, f_s ± 3f_c, f_s ± 9 f_c) is the same in both frames.
        let w0 = wave(0);
        for f in [
            6.0 * f_c,
            12.0 * f_c,
            f_s - 3.0 * f_c,
            f_s + 3.0 * f_c,
            f_s - 9.0 * f_c,
            f_s + 9.0 * f_c,
        ] {
            let a_s = amp(&w0.1, f).max(amp(&w0.1, -f));
            let a_r = amp(&w0.2, f).max(amp(&w0.2, -f));
            assert!(
                a_s > 0.0 && (a_s - a_r).abs() <= 1e-9 * a_s,
                "0-order line {f} Hz: {a_s:e} vs {a_r:e}"
            );
        }
        // Paper's rotor list: j Q_s f_r (36, 72, 108 f_r) from the order −4j waves.
        for (j, o) in [(1.0, -4), (2.0, -8), (3.0, -12)] {
            let wv = wave(o);
            let maxr = top(&wv.2).1;
            let a = amp(&wv.2, j * 36.0 * f_r);
            println!(
                "    order {o}, rotor frame, {} f_r = {} Hz: {a:.3e} Pa ({:+.1} dB re its strongest)",
                36.0 * j,
                j * 36.0 * f_r,
                db(a, maxr)
            );
            assert!(
                db(a, maxr) > -30.0,
                "rotor line {j} Q_s f_r: {a:e} vs {maxr:e}"
            );
        }
        // The N_t-order wave is strongest at 2 f_c on the stator and at Q_s f_r
        // on the rotor (law level: airgap::tests::stress_waves_differ_between_stator_and_rotor_frames).
        println!(
            "    order -4 strongest: stator {} Hz, rotor {} Hz",
            top_s.0, top_r.0
        );
        assert!(
            (top_s.0 - 2.0 * f_c).abs() <= 0.5 * bin && (top_r.0 - 36.0 * f_r).abs() <= 0.5 * bin
        );
    }

    #[test]
    fn orders_at_300_rpm_follow_the_field_algebra_and_the_paper_lists() {
        check_speed(300.0);
    }

    #[test]
    fn orders_at_600_rpm_follow_the_field_algebra_and_the_paper_lists() {
        check_speed(600.0);
    }

    #[test]
    fn rules_are_exact_for_symmetric_synchronous_pwm() {
        // f_s/f_c = 24, a multiple of 3: the three phases' pulse patterns are
        // the same pattern shifted by a third of the electrical period (8
        // carrier periods), so every line's K mod 3 is unambiguous
        // (f = (24 M + K) f_c) and the rules hold exactly. At 300 rpm
        // (f_s/f_c = 25) and 600 rpm (125/4) they hold only for the near
        // lines: synchronous PWM with a ratio that is not a multiple of 3 gives
        // the phases different patterns (Holmes & Lipo, Pulse Width Modulation
        // for Power Converters, 2003, ch. 3), which adds lines such as 3 f_c
        // to the current.
        let rpm = 312.5; // f_c = 83.33 Hz, f_s = 2000 Hz
        let r = record(rpm, 450.0, 1e-4, 0.4, 0.24);
        let (f_c, f_s) = (r.f_c, r.f_s);
        assert_eq!(f_s, 2000.0);
        let bin = r.rate / r.i_a.len() as f64;
        // Class of a bin: its harmonic number of f_c, None off the f_c grid.
        let class = |f: f64| {
            let h = f / f_c;
            ((h - h.round()).abs() * f_c < 0.5 * bin).then(|| h.round() as i64)
        };
        // Forbidden and off-grid lines against the record's RMS: after 0.4 s
        // the start transient has decayed to round-off (after 0.2 s it is
        // still at about −110 dB).
        let check = |name: &str, spec: &[(f64, f64)], rms: f64, ok: &dyn Fn(i64) -> bool| {
            let (mut good, mut bad, mut off) = (0.0f64, 0.0f64, 0.0f64);
            for &(f, a) in spec.iter().filter(|v| v.0 != 0.0) {
                match class(f) {
                    Some(h) if ok(h) => good = good.max(a),
                    Some(_) => bad = bad.max(a),
                    None => off = off.max(a),
                }
            }
            println!(
                "  {name}: RMS {rms:.3e}, strongest allowed AC line {:.1} dB re RMS, strongest forbidden {:.1} dB, off the f_c grid {:.1} dB",
                db(good, rms),
                db(bad, rms),
                db(off, rms)
            );
            assert!(db(bad, rms) < -160.0 && db(off, rms) < -150.0, "{name}");
        };
        let rms = |x: &[f64]| (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
        let crms =
            |x: &[Complex64]| (x.iter().map(|v| v.norm_sqr()).sum::<f64>() / x.len() as f64).sqrt();
        // A whole number of periods (20 of f_c): rectangular window.
        let sp = |x: &[f64]| windowed_spectrum(x, r.rate, false);
        check("current", &sp(&r.i_a), rms(&r.i_a), &|h| {
            allowed(Quantity::PhaseCurrent, h)
        });
        check("UMF F_z", &sp(&r.f_stator_z), rms(&r.f_stator_z), &|h| {
            allowed(Quantity::NetUmf, h)
        });
        check("UMF F_x", &sp(&r.f_stator_x), rms(&r.f_stator_x), &|h| {
            allowed(Quantity::NetUmf, h)
        });
        check("torque (dq)", &sp(&r.torque_dq), rms(&r.torque_dq), &|h| {
            allowed(Quantity::Torque, h)
        });
        check(
            "torque (Maxwell)",
            &sp(&r.torque_maxwell),
            rms(&r.torque_maxwell),
            &|h| allowed(Quantity::Torque, h),
        );
        for (order, st, _) in &r.waves {
            let o = *order;
            check(
                &format!("stress wave order {o}"),
                &windowed_signed_spectrum(st, r.rate, false),
                crms(st),
                &|h| allowed(Quantity::StressWave { order: o }, h),
            );
        }
    }

    #[test]
    fn rules_and_decomposition() {
        assert!(allowed(Quantity::PhaseCurrent, 1) && allowed(Quantity::PhaseCurrent, -2));
        assert!(!allowed(Quantity::PhaseCurrent, 3));
        assert!(allowed(Quantity::NetUmf, -9) && !allowed(Quantity::NetUmf, 2));
        assert!(allowed(Quantity::StressWave { order: -4 }, 2));
        assert!(allowed(Quantity::StressWave { order: -4 }, -4));
        assert!(allowed(Quantity::StressWave { order: -8 }, 4));
        assert!(allowed(Quantity::StressWave { order: -12 }, 0));
        assert!(allowed(Quantity::StressWave { order: 0 }, 6));
        assert_eq!(
            decompose(5000.0 + 3.0 * 160.0, 5000.0, 160.0, 1.0),
            Some((1, 3))
        );
        assert_eq!(
            decompose(-(5000.0 + 160.0), 5000.0, 160.0, 1.0),
            Some((-1, -1))
        );
        assert_eq!(decompose(6.0 * 80.0, 2000.0, 80.0, 1.0), Some((0, 6)));
        assert_eq!(decompose(85.0, 2000.0, 80.0, 1.0), None);
        assert_eq!(rotor_frame_frequency(2.0 * 80.0, -4, 5.0), 180.0);
    }
}

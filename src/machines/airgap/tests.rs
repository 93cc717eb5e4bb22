//! Physics tests of the air-gap model: flux linkage, torque, UMF symmetry and
//! linearity, closed form vs quadrature, Newton's third law, contact error, and
//! the frequency content (FFT with `rustfft`) against the order rules.

use std::f64::consts::PI;

use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::FftPlanner;

use super::*;

/// Drive flux linkage: 450 N·m at 57.7 A RMS, i_d = 0: ψ_f = T/(1.5 p i_q).
const PSI_DRIVE: f64 = 0.2299;
const I_RATED_PEAK: f64 = 57.7 * std::f64::consts::SQRT_2;

fn reference() -> MachineGeometry {
    MachineGeometry::four_hub_ev_36s32p()
}

fn model_with_orders(k: usize) -> AirgapModel {
    let mut g = reference();
    g.eccentricity_permeance_orders = k;
    AirgapModel::new(&g).unwrap()
}

/// A balanced current component: harmonic `h` of θ_e, amplitude, phase, sequence ±1.
#[derive(Clone, Copy)]
struct Harm {
    h: f64,
    amp: f64,
    phase: f64,
    seq: f64,
}

/// Phase currents at electrical angle θ_e: fundamental from (i_d, i_q) plus harmonics;
/// positive sequence `cos(hθ_e − 2πk/3)`, negative `cos(hθ_e + 2πk/3)`.
fn currents(theta_e: f64, i_d: f64, i_q: f64, harms: &[Harm]) -> [f64; 3] {
    [0.0, 1.0, 2.0].map(|k: f64| {
        let s = 2.0 * PI * k / 3.0;
        let mut i = i_d * (theta_e - s).cos() - i_q * (theta_e - s).sin();
        for h in harms {
            i += h.amp * (h.h * theta_e + h.phase - h.seq * s).cos();
        }
        i
    })
}

/// Random 5th, 7th and 3rd current harmonics (amplitudes up to 8, 5 and 2 A).
fn random_harmonics(rng: &mut ChaCha8Rng) -> [Harm; 3] {
    [
        Harm {
            h: 5.0,
            amp: rng.random_range(0.0..8.0),
            phase: rng.random_range(0.0..6.0),
            seq: -1.0,
        },
        Harm {
            h: 7.0,
            amp: rng.random_range(0.0..5.0),
            phase: rng.random_range(0.0..6.0),
            seq: 1.0,
        },
        Harm {
            h: 3.0,
            amp: rng.random_range(0.0..2.0),
            phase: 0.0,
            seq: 0.0,
        },
    ]
}

/// Phase currents at `theta_e` with random i_d ∈ [−60, 0) A, i_q ∈ [−130, 130) A.
fn random_currents(rng: &mut ChaCha8Rng, theta_e: f64, harms: &[Harm]) -> [f64; 3] {
    currents(
        theta_e,
        rng.random_range(-60.0..0.0),
        rng.random_range(-130.0..130.0),
        harms,
    )
}

/// Dead-time-like 5th (negative sequence) and 7th (positive sequence) harmonics.
fn dead_time_harmonics() -> Vec<Harm> {
    vec![
        Harm {
            h: 5.0,
            amp: 3.0,
            phase: 0.4,
            seq: -1.0,
        },
        Harm {
            h: 7.0,
            amp: 2.0,
            phase: -1.1,
            seq: 1.0,
        },
    ]
}

/// One-sided amplitude spectrum of a real signal sampled over one revolution
/// (bin k = k·f_r).
fn amplitude_spectrum(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut buf: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    (0..=n / 2)
        .map(|k| buf[k].norm() * if k == 0 { 1.0 } else { 2.0 } / n as f64)
        .collect()
}

/// Spectrum of a complex signal c(t) = Σ_f C_f e^{−i2πft}: returns (signed f in
/// units of f_r, |C_f|).
fn signed_spectrum(x: &[Complex64]) -> Vec<(i64, f64)> {
    let n = x.len();
    crate::machines::signed_fft(x.to_vec())
        .into_iter()
        .map(|(kk, c)| {
            // X_k = Σ x_n e^{−i2πkn/N} picks e^{+i2πkn/N}: frequency f = −k (mod N) in
            // the e^{−i2πft} convention.
            let f = -kk;
            (f, c.norm() / n as f64)
        })
        .collect()
}

/// Bins whose amplitude exceeds `rel` times the largest non-DC amplitude.
fn peaks(spec: &[f64], rel: f64) -> Vec<usize> {
    let max = spec.iter().skip(1).cloned().fold(0.0, f64::max);
    (1..spec.len()).filter(|&k| spec[k] > rel * max).collect()
}

#[test]
fn pm_flux_linkage_matches_the_drive_and_a_coil_span_integration() {
    let m = AirgapModel::new(&reference()).unwrap();
    let psi = m.pm_flux_linkage();
    println!(
        "ψ_f(model) = {psi:.5} Wb, drive ψ_f = {PSI_DRIVE} Wb, ratio {:.4}",
        psi / PSI_DRIVE
    );
    assert!((psi / PSI_DRIVE - 1.0).abs() < 0.03, "ψ_f = {psi}");

    // Independent route: flux through each coil of the pointwise slotted PM field,
    // weighted by the coil's turn function (1 on the tooth, linear ramps across the
    // slot openings where the slot current is spread), Simpson rule piecewise.
    let g = reference();
    let d = g.validate().unwrap();
    let w = m.winding();
    let pm = m.pm_harmonics();
    let half = PI / g.slots as f64;
    let op = g.slot_opening_m / d.r_s;
    let n_e = 32;
    let simpson = |f: &dyn Fn(f64) -> f64, a: f64, b: f64| {
        let np = 200;
        let h = (b - a) / np as f64;
        let mut s = f(a) + f(b);
        for k in 1..np {
            s += f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * h / 3.0
    };
    let mut acc = Complex64::new(0.0, 0.0);
    for s in 0..n_e {
        let th_e = 2.0 * PI * s as f64 / n_e as f64;
        let th = th_e / g.pole_pairs as f64;
        let field = |a: f64| -> f64 {
            let b: f64 = pm
                .iter()
                .map(|&(nu, b)| b * (nu * (a - th - m.phase_a_axis())).cos())
                .sum();
            m.lambda_at(a) * b
        };
        let mut psi_a = 0.0;
        for c in w.coils.iter().filter(|c| c.phase == 0) {
            let (lo, hi) = (w.tooth_angle(c.tooth) - half, w.tooth_angle(c.tooth) + half);
            let up = |a: f64| field(a) * (a - (lo - op / 2.0)) / op;
            let down = |a: f64| field(a) * ((hi + op / 2.0) - a) / op;
            let flux = simpson(&up, lo - op / 2.0, lo + op / 2.0)
                + simpson(&field, lo + op / 2.0, hi - op / 2.0)
                + simpson(&down, hi - op / 2.0, hi + op / 2.0);
            psi_a += c.sign * g.turns_per_coil as f64 * flux * g.stack_length_m * d.r_s;
        }
        acc += psi_a * Complex64::from_polar(1.0, -th_e);
    }
    let psi_span = (acc * (2.0 / n_e as f64)).norm();
    println!("ψ_f(coil-span integration) = {psi_span:.6} Wb");
    assert!((psi_span / psi - 1.0).abs() < 1e-6, "{psi_span} vs {psi}");
}

#[test]
fn maxwell_torque_equals_dq_torque_at_rated_current() {
    let m = AirgapModel::new(&reference()).unwrap();
    let p = reference().pole_pairs as f64;
    let psi = m.pm_flux_linkage();
    let n = 72;
    let mut t_mean = 0.0;
    let mut t_q = 0.0;
    for k in 0..n {
        let th_e = 2.0 * PI * k as f64 / n as f64;
        let i = currents(th_e, 0.0, I_RATED_PEAK, &[]);
        let o = m.evaluate(i, th_e / p, 0.0).unwrap();
        t_mean += o.torque_rotor / n as f64;
        assert!((o.torque_stator + o.torque_rotor).abs() < 1e-9 * o.torque_rotor.abs());
        if k % 12 == 0 {
            t_q += m
                .evaluate_quadrature(i, th_e / p, 0.0)
                .unwrap()
                .output
                .torque_rotor
                / 6.0;
        }
    }
    let t_dq = 1.5 * p * psi * I_RATED_PEAK;
    println!("Maxwell torque (mean) {t_mean:.3} N·m, 1.5 p ψ i_q = {t_dq:.3} N·m, drive 450 N·m");
    assert!((t_mean / t_dq - 1.0).abs() < 0.02, "{t_mean} vs {t_dq}");
    // The rotor-frame quadrature torque (6 samples, ripple at 6 f_c averages out).
    assert!((t_q / t_dq - 1.0).abs() < 0.02, "{t_q} vs {t_dq}");
}

#[test]
fn no_net_umf_without_eccentricity() {
    let m = model_with_orders(3);
    let p = reference().pole_pairs as f64;
    for (k, th_e) in [0.0, 0.37, 1.9, 4.4].iter().enumerate() {
        let i = currents(*th_e, -10.0 * k as f64, I_RATED_PEAK, &[]);
        let q = m.evaluate_quadrature(i, th_e / p, 0.0).unwrap();
        let o = q.output;
        let s = q.radial_stress_scale;
        for f in [o.f_stator_x, o.f_stator_z, o.f_rotor_x, o.f_rotor_z] {
            assert!(f.abs() < 1e-9 * s, "net force {f} N vs scale {s} N");
        }
        let c = m.evaluate(i, th_e / p, 0.0).unwrap();
        for f in [c.f_stator_x, c.f_stator_z, c.f_rotor_x, c.f_rotor_z] {
            assert!(f.abs() < 1e-9 * s);
        }
    }
}

#[test]
fn umf_is_linear_in_small_eccentricity() {
    // Two-term series (eq. 22): F ∝ c_0 c_1 = 2(1 − √(1−ε²))/(ε(1 − ε²)) exactly, so
    // F(2ε)/F(ε) is that ratio and tends to 2 (1 − √(1−ε²) written as ε²/(1 + √(1−ε²))
    // to avoid cancellation).
    let i = currents(0.8, 0.0, I_RATED_PEAK, &dead_time_harmonics());
    let th = 0.8 / 16.0;
    let m1 = model_with_orders(1);
    let delta = m1.derived().effective_gap;
    let c0c1 = |e: f64| 2.0 * e / ((1.0 + (1.0 - e * e).sqrt()) * (1.0 - e * e));
    for eps in [0.05, 1e-2, 1e-3, 1e-4] {
        let f1 = m1.evaluate(i, th, eps * delta).unwrap();
        let f2 = m1.evaluate(i, th, 2.0 * eps * delta).unwrap();
        let rz = f2.f_stator_z / f1.f_stator_z;
        let rx = f2.f_stator_x / f1.f_stator_x;
        let expect = c0c1(2.0 * eps) / c0c1(eps);
        println!(
            "two-term ε = {eps:e}: F_z(2ε)/F_z(ε) = {rz:.10} (eq. 22: {expect:.10}), F_x ratio {rx:.10}"
        );
        assert!((rz - expect).abs() < 1e-9 && (rx - expect).abs() < 1e-9);
        assert!(
            f1.f_stator_z > 0.0,
            "stator is pulled towards the narrow gap at the top"
        );
    }
    let r = m1.evaluate(i, th, 2e-4 * delta).unwrap().f_stator_z
        / m1.evaluate(i, th, 1e-4 * delta).unwrap().f_stator_z;
    assert!((r - 2.0).abs() < 1e-7);
    // Exact series (K = 3): deviation from 2 shrinks as ε² (ratio of deviations ≈ 100 per decade).
    let m3 = model_with_orders(3);
    let dev = |eps: f64| {
        let f1 = m3.evaluate(i, th, eps * delta).unwrap().f_stator_z;
        let f2 = m3.evaluate(i, th, 2.0 * eps * delta).unwrap().f_stator_z;
        f2 / f1 - 2.0
    };
    let (d2, d3) = (dev(1e-2), dev(1e-3));
    println!("K = 3: F(2ε)/F(ε) − 2 = {d2:.3e} at ε = 1e-2, {d3:.3e} at ε = 1e-3");
    assert!((d2 / d3 / 100.0 - 1.0).abs() < 0.05);
    assert!(d3.abs() < 1e-4);
}

#[test]
fn closed_form_matches_quadrature() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for k_e in [1usize, 3] {
        let m = model_with_orders(k_e);
        let d0 = reference().air_gap_m;
        for _ in 0..4 {
            let th: f64 = rng.random_range(0.0..2.0 * PI);
            let harms = random_harmonics(&mut rng);
            let i = random_currents(&mut rng, 16.0 * th, &harms);
            let e = rng.random_range(-0.9..0.9) * d0;
            let c = m.evaluate(i, th, e).unwrap();
            let q = m.evaluate_quadrature(i, th, e).unwrap();
            let s = q.radial_stress_scale;
            let o = q.output;
            let r = reference().stator_outer_radius_m;
            let pairs = [
                (c.f_stator_x, o.f_stator_x, s),
                (c.f_stator_z, o.f_stator_z, s),
                (c.f_rotor_x, o.f_rotor_x, s),
                (c.f_rotor_z, o.f_rotor_z, s),
                (c.torque_stator, o.torque_stator, s * r),
                (c.torque_rotor, o.torque_rotor, s * r),
            ];
            for (a, b, scale) in pairs {
                assert!(
                    (a - b).abs() < 1e-9 * scale,
                    "K={k_e}: {a} vs {b} (scale {scale})"
                );
            }
            let psi_scale = m.pm_flux_linkage();
            for ph in 0..3 {
                assert!((c.flux_linkage_abc[ph] - o.flux_linkage_abc[ph]).abs() < 1e-9 * psi_scale);
            }
        }
    }
}

#[test]
fn rotor_force_is_the_reaction_of_the_stator_force() {
    // Stator forces from the stator-frame quadrature (eq. 28), rotor forces from
    // the rotor-frame quadrature (eq. 29 with rotor-frame fields): independent
    // integrals of the same field.
    let m = model_with_orders(2);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..3 {
        let th: f64 = rng.random_range(0.0..2.0 * PI);
        let i = currents(16.0 * th, 0.0, 80.0, &dead_time_harmonics());
        let e = rng.random_range(-0.9..0.9) * 1e-3;
        let q = m.evaluate_quadrature(i, th, e).unwrap();
        let (o, s) = (q.output, q.radial_stress_scale);
        assert!((o.f_rotor_z + o.f_stator_z).abs() < 1e-9 * s);
        assert!((o.f_rotor_x + o.f_stator_x).abs() < 1e-9 * s);
        assert!((o.torque_rotor + o.torque_stator).abs() < 1e-9 * s * 0.1765);
        assert!(
            o.f_stator_z.abs() > 1e-3 * s,
            "eccentric case must carry a real force"
        );
    }
}

#[test]
fn contact_gives_an_error_not_nan() {
    let m = AirgapModel::new(&reference()).unwrap();
    let delta = m.derived().effective_gap;
    let i = [10.0, -5.0, -5.0];
    // ε → 1 and beyond contact: error with the clearance.
    for e in [0.99 * delta, -0.999 * delta, 1.5 * delta, 0.95e-3, -0.96e-3] {
        match m.evaluate(i, 0.1, e) {
            Err(AirgapError::RotorStatorContact {
                clearance_m, e_m, ..
            }) => {
                assert_eq!(e_m, e);
                assert!((clearance_m - (1e-3 - e.abs())).abs() < 1e-15);
            }
            other => panic!("e = {e}: {other:?}"),
        }
        assert!(m.evaluate_quadrature(i, 0.1, e).is_err());
        assert!(m.stress_wave(i, 0.1, e, 0).is_err());
    }
    let msg = m.evaluate(i, 0.1, 0.99 * delta).unwrap_err().to_string();
    assert!(msg.contains("touch") && msg.contains("clearance"), "{msg}");
    // Just inside the limit: finite.
    let o = m.evaluate(i, 0.1, 0.949e-3).unwrap();
    assert!(o.f_stator_z.is_finite() && o.eccentricity_ratio < 0.95);
    assert!(matches!(
        m.evaluate([f64::NAN, 0.0, 0.0], 0.1, 0.0),
        Err(AirgapError::NonFiniteInput { .. })
    ));
    assert!(matches!(
        m.evaluate(i, f64::INFINITY, 0.0),
        Err(AirgapError::NonFiniteInput { .. })
    ));
    assert!(matches!(
        m.evaluate(i, 0.0, f64::NAN),
        Err(AirgapError::NonFiniteInput { .. })
    ));
}

/// Samples the closed form over one revolution at constant speed (bin k = k f_r).
fn revolution(
    m: &AirgapModel,
    n: usize,
    e: f64,
    current: impl Fn(f64) -> [f64; 3],
) -> Vec<AirgapOutput> {
    (0..n)
        .map(|k| {
            let th = 2.0 * PI * k as f64 / n as f64;
            m.evaluate(current(th), th, e).unwrap()
        })
        .collect()
}

#[test]
fn umf_and_torque_spectra_follow_the_0_order_rule() {
    // Two-term eccentricity (paper): net UMF and torque only from the 0-order wave,
    // i.e. multiples of 6 f_c = 96 f_r for sinusoidal currents with 5th/7th harmonics.
    let m = model_with_orders(1);
    let n = 2048;
    let harms = dead_time_harmonics();
    let out = revolution(&m, n, 0.2e-3, |th| {
        currents(16.0 * th, 0.0, I_RATED_PEAK, &harms)
    });
    let fz: Vec<f64> = out.iter().map(|o| o.f_stator_z).collect();
    let fzr: Vec<f64> = out.iter().map(|o| o.f_rotor_z).collect();
    let fx: Vec<f64> = out.iter().map(|o| o.f_stator_x).collect();
    let tq: Vec<f64> = out.iter().map(|o| o.torque_rotor).collect();
    for (name, x) in [
        ("F_z stator", &fz),
        ("F_z rotor", &fzr),
        ("F_x stator", &fx),
        ("torque", &tq),
    ] {
        let s = amplitude_spectrum(x);
        let pk = peaks(&s, 1e-9);
        let list: Vec<String> = pk
            .iter()
            .map(|&k| format!("{}f_c ({:.3e})", k / 16, s[k]))
            .collect();
        println!("{name}: mean {:.4e}, peaks {}", s[0], list.join(", "));
        for &k in &pk {
            assert_eq!(
                k % 96,
                0,
                "{name}: line at {k} f_r is not a multiple of 6 f_c"
            );
        }
        assert!(
            pk.contains(&96),
            "{name}: 6 f_c must be present with 5th/7th current harmonics"
        );
    }
    // Stator and rotor UMF are action and reaction: identical spectra.
    for (a, b) in fz.iter().zip(fzr.iter()) {
        assert_eq!(*a, -*b);
    }
}

#[test]
fn n_t_order_umf_appears_with_more_eccentricity_orders() {
    // With the exact eccentricity series the N_t-order wave (m = −4) adds net
    // force at even multiples of f_c (2f_c, 4f_c, …), scaling as ε³.
    let m = model_with_orders(3);
    let n = 1024;
    let harms = dead_time_harmonics();
    let amp_2fc = |e: f64| {
        let out = revolution(&m, n, e, |th| {
            currents(16.0 * th, 0.0, I_RATED_PEAK, &harms)
        });
        let fz: Vec<f64> = out.iter().map(|o| o.f_stator_z).collect();
        let s = amplitude_spectrum(&fz);
        let pk = peaks(&s, 1e-9);
        for &k in &pk {
            assert_eq!(k % 32, 0, "line at {k} f_r is not an even multiple of f_c");
        }
        (s[32], s[64], s[96], pk)
    };
    let (a1, b1, c1, pk) = amp_2fc(0.9e-3);
    let (a2, _, c2, _) = amp_2fc(0.45e-3);
    println!(
        "K = 3, e = 0.9 mm: 2f_c {a1:.3e} N, 4f_c {b1:.3e} N, 6f_c {c1:.3e} N; lines at {:?} f_c",
        pk.iter().map(|k| k / 16).collect::<Vec<_>>()
    );
    println!(
        "2f_c ratio for e halved: {:.3} (ε³ → 8); 6f_c ratio {:.3} (ε → 2)",
        a1 / a2,
        c1 / c2
    );
    assert!(a1 > 1e-6 * c1 && b1 > 0.0);
    assert!((a1 / a2 - 8.0).abs() < 0.5, "2 f_c must scale with ε³");
    assert!((c1 / c2 - 2.0).abs() < 0.1, "6 f_c must scale with ε");
}

#[test]
fn table_2_sideband_rules() {
    // Single SVPWM sideband current f_s + k f_c (f_s = 200 f_r) with the paper's sequence:
    // σ = +1 for k ≡ 1 (mod 3), −1 for k ≡ 2 (mod 3).
    // Table 2: 0-order UMF at f_s + (k ± 1) f_c ≡ 0 (mod 3), N_t-order at the other sign.
    let n = 2048;
    let fs = 200i64;
    let m1 = model_with_orders(1);
    let m3 = model_with_orders(3);
    let rows = [
        (2i64, 3i64, 1i64),
        (-2, -3, -1),
        (4, 3, 5),
        (-4, -3, -5),
        (8, 9, 7),
        (-8, -9, -7),
        (10, 9, 11),
        (-10, -9, -11),
    ];
    for (k, zero, nt) in rows {
        let seq = if k.rem_euclid(3) == 1 { 1.0 } else { -1.0 };
        let fh = (fs + 16 * k) as f64;
        let cur = |th: f64| {
            [0.0, 1.0, 2.0].map(|j: f64| 5.0 * (fh * th - seq * 2.0 * PI * j / 3.0).cos())
        };
        let s1 = amplitude_spectrum(
            &revolution(&m1, n, 0.5e-3, cur)
                .iter()
                .map(|o| o.f_stator_z)
                .collect::<Vec<_>>(),
        );
        let s3 = amplitude_spectrum(
            &revolution(&m3, n, 0.5e-3, cur)
                .iter()
                .map(|o| o.f_stator_z)
                .collect::<Vec<_>>(),
        );
        let b0 = (fs + 16 * zero) as usize;
        let bt = (fs + 16 * nt) as usize;
        let max1 = s1.iter().skip(1).cloned().fold(0.0, f64::max);
        println!(
            "current f_s{:+}f_c: 0-order f_s{:+}f_c {:.3e} N; N_t-order f_s{:+}f_c {:.3e} N (two-term ε) / {:.3e} N (K = 3)",
            k, zero, s1[b0], nt, s1[bt], s3[bt]
        );
        assert!(s1[b0] > 1e-3 * max1, "0-order line f_s{zero:+}f_c missing");
        assert!(
            s1[bt] < 1e-9 * max1,
            "N_t-order line must vanish with the two-term series"
        );
        assert!(
            s3[bt] > 1e-7 * s3[b0],
            "N_t-order line f_s{nt:+}f_c missing with K = 3"
        );
        // Every line is |f_s + 3j f_c| (PM×armature 0-order with any PM harmonic, a
        // negative frequency folded to its magnitude) or 18j f_c = 288j f_r (PM×PM).
        for pk in peaks(&s1, 1e-9) {
            let pk = pk as i64;
            assert!(
                (pk - fs) % 48 == 0 || (pk + fs) % 48 == 0 || pk % 288 == 0,
                "line at {pk} f_r breaks the 0-order rule"
            );
        }
    }
}

#[test]
fn stress_waves_differ_between_stator_and_rotor_frames() {
    // Stress wave of order m = −j N_t: in the stator frame at (6k + 2j) f_c, in the
    // rotor frame at f − m f_r, i.e. j Q_s f_r for the slotting term (Fig. 4(c)).
    let m = model_with_orders(1);
    let n = 2048;
    let harms = dead_time_harmonics();
    for (j, stator_res, rotor_res) in [(1i64, 32i64, 36i64), (2, 64, 72), (3, 0, 12)] {
        let order = -4 * j;
        let mut cs = Vec::with_capacity(n);
        let mut cr = Vec::with_capacity(n);
        for k in 0..n {
            let th = 2.0 * PI * k as f64 / n as f64;
            let w = m
                .stress_wave(
                    currents(16.0 * th, 0.0, I_RATED_PEAK, &harms),
                    th,
                    0.0,
                    order,
                )
                .unwrap();
            cs.push(w.radial_stator);
            cr.push(w.radial_rotor);
        }
        let ss = signed_spectrum(&cs);
        let sr = signed_spectrum(&cr);
        let max_s = ss.iter().map(|v| v.1).fold(0.0, f64::max);
        let max_r = sr.iter().map(|v| v.1).fold(0.0, f64::max);
        let sig_s: Vec<&(i64, f64)> = ss.iter().filter(|v| v.1 > 1e-9 * max_s).collect();
        let sig_r: Vec<&(i64, f64)> = sr.iter().filter(|v| v.1 > 1e-9 * max_r).collect();
        let top_s = ss
            .iter()
            .cloned()
            .fold((0, 0.0), |a, v| if v.1 > a.1 { v } else { a });
        let top_r = sr
            .iter()
            .cloned()
            .fold((0, 0.0), |a, v| if v.1 > a.1 { v } else { a });
        println!(
            "order {order}: stator-frame strongest {} f_r ({:.3e} Pa), rotor-frame strongest {} f_r ({:.3e} Pa); \
             rotor-frame lines {:?}",
            top_s.0,
            top_s.1,
            top_r.0,
            top_r.1,
            sig_r.iter().take(8).map(|v| v.0).collect::<Vec<_>>()
        );
        for v in &sig_s {
            assert_eq!(
                v.0.rem_euclid(96),
                stator_res,
                "order {order}: stator-frame line {} f_r",
                v.0
            );
        }
        for v in &sig_r {
            assert_eq!(
                v.0.rem_euclid(96),
                rotor_res,
                "order {order}: rotor-frame line {} f_r",
                v.0
            );
        }
        // The slot-passing line j·Q_s f_r is present on the rotor, the 2j f_c line on the stator.
        let at = |s: &[(i64, f64)], f: i64| s.iter().find(|v| v.0 == f).map(|v| v.1).unwrap_or(0.0);
        assert!(
            at(&sr, 36 * j) > 1e-6 * max_r,
            "order {order}: no j Q_s f_r line on the rotor"
        );
        assert!(
            at(&ss, 32 * j) > 1e-6 * max_s,
            "order {order}: no 2j f_c line on the stator"
        );
        if j == 1 {
            assert_eq!(
                top_r.0, 36,
                "Q_s f_r dominates the N_t-order wave on the rotor"
            );
            assert_eq!(
                top_s.0, 32,
                "2 f_c dominates the N_t-order wave on the stator"
            );
        }
    }
    // The 0-order wave is the same in both frames.
    let w = m
        .stress_wave(currents(0.3, 0.0, 50.0, &[]), 0.3 / 16.0, 0.1e-3, 0)
        .unwrap();
    assert_eq!(w.radial_stator, w.radial_rotor);
}

#[test]
fn benchmark_function_runs() {
    let m = AirgapModel::new(&reference()).unwrap();
    let b = benchmark_closed_form_vs_quadrature(&m, 2, 3).unwrap();
    assert_eq!(b.calls, 2);
    assert!(b.max_force_difference < 1e-9);
    assert!(b.closed_form_s > 0.0 && b.quadrature_full_s > 0.0);
}

#[test]
fn a_12_slot_10_pole_machine_is_consistent_too() {
    // Other layout (belts turned, phase-a axis off α = 0, spatial orders of step 1):
    // torque equals 1.5 p ψ i_q, no UMF without eccentricity, closed form = quadrature.
    let g = MachineGeometry {
        slots: 12,
        pole_pairs: 5,
        stator_outer_radius_m: 0.05,
        air_gap_m: 0.0008,
        magnet_thickness_m: 0.003,
        stack_length_m: 0.05,
        pole_arc_ratio: 0.8,
        remanence_20degc_t: 1.2,
        remanence_temp_coeff_per_k: -0.0012,
        magnet_temperature_degc: 20.0,
        magnet_relative_permeability: 1.05,
        turns_per_coil: 20,
        parallel_paths: 1,
        slot_opening_m: 0.002,
        rotor_outer_diameter_m: 0.12,
        stator_inner_diameter_m: 0.05,
        pm_harmonic_count: 8,
        armature_max_order: 150,
        slot_permeance_harmonic_count: 5,
        eccentricity_permeance_orders: 2,
    };
    let m = AirgapModel::new(&g).unwrap();
    assert_eq!(m.order_step(), 1);
    let p = 5.0;
    let n = 60;
    let mut t = 0.0;
    for k in 0..n {
        let th_e = 2.0 * PI * k as f64 / n as f64;
        t += m
            .evaluate(currents(th_e, 0.0, 20.0, &[]), th_e / p, 0.0)
            .unwrap()
            .torque_rotor
            / n as f64;
    }
    let t_dq = 1.5 * p * m.pm_flux_linkage() * 20.0;
    println!(
        "12/10: axis {:.4} rad, T {t:.4} N·m vs 1.5 p ψ i_q {t_dq:.4} N·m",
        m.phase_a_axis()
    );
    assert!((t / t_dq - 1.0).abs() < 0.02);
    let i = currents(0.4, -3.0, 20.0, &dead_time_harmonics());
    let q0 = m.evaluate_quadrature(i, 0.08, 0.0).unwrap();
    assert!(q0.output.f_stator_z.abs() < 1e-9 * q0.radial_stress_scale);
    assert!(q0.output.f_stator_x.abs() < 1e-9 * q0.radial_stress_scale);
    let c = m.evaluate(i, 0.08, 0.3e-3).unwrap();
    let q = m.evaluate_quadrature(i, 0.08, 0.3e-3).unwrap();
    for (a, b) in [
        (c.f_stator_z, q.output.f_stator_z),
        (c.f_rotor_x, q.output.f_rotor_x),
    ] {
        assert!((a - b).abs() < 1e-9 * q.radial_stress_scale, "{a} vs {b}");
    }
    assert!((c.torque_rotor - q.output.torque_rotor).abs() < 1e-9 * q.radial_stress_scale * 0.05);
}

/// Largest difference of `evaluate` (tables, phasor recurrence, pairs taken
/// once) from `evaluate_naive` (the direct sums) over operating points, relative
/// to the scale of each quantity: forces to `l r ∫|p_r| dα`, torques to that
/// times r_s, flux linkages to ψ_f. Also relative to the value itself where it
/// is not small against its scale.
fn fast_vs_naive(m: &AirgapModel, seed: u64, points: usize) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let g = m.geometry().clone();
    let d0 = g.air_gap_m;
    let p = g.pole_pairs as f64;
    let r = m.derived().r_s;
    let psi_scale = m.pm_flux_linkage();
    let mut worst: f64 = 0.0;
    for n in 0..points {
        // Angles: one revolution, and a long run's accumulated angle.
        let th: f64 = if n % 4 == 3 {
            rng.random_range(300.0..500.0)
        } else {
            rng.random_range(-2.0 * PI..2.0 * PI)
        };
        let harms = random_harmonics(&mut rng);
        let i = if n % 5 == 4 {
            [0.0; 3]
        } else {
            random_currents(&mut rng, p * th, &harms)
        };
        let e = match n % 6 {
            0 => 0.0,
            1 => 1e-4 * d0,
            2 => -0.9 * d0,
            _ => rng.random_range(-0.9..0.9) * d0,
        };
        let fast = m.evaluate(i, th, e).unwrap();
        let naive = m.evaluate_naive(i, th, e).unwrap();
        let s = m.evaluate_quadrature(i, th, e).unwrap().radial_stress_scale;
        let groups = [
            (fast.f_stator_x, naive.f_stator_x, s),
            (fast.f_stator_z, naive.f_stator_z, s),
            (fast.f_rotor_x, naive.f_rotor_x, s),
            (fast.f_rotor_z, naive.f_rotor_z, s),
            (fast.torque_stator, naive.torque_stator, s * r),
            (fast.torque_rotor, naive.torque_rotor, s * r),
            (
                fast.flux_linkage_abc[0],
                naive.flux_linkage_abc[0],
                psi_scale,
            ),
            (
                fast.flux_linkage_abc[1],
                naive.flux_linkage_abc[1],
                psi_scale,
            ),
            (
                fast.flux_linkage_abc[2],
                naive.flux_linkage_abc[2],
                psi_scale,
            ),
            (fast.eccentricity_ratio, naive.eccentricity_ratio, 1.0),
        ];
        for (a, b, scale) in groups {
            assert!(a.is_finite() && b.is_finite());
            worst = worst.max((a - b).abs() / scale);
            if b.abs() > 1e-3 * scale {
                worst = worst.max((a - b).abs() / b.abs() * 1e-3);
            }
        }
    }
    worst
}

#[test]
fn fast_closed_form_equals_the_direct_sums() {
    // The reference machine with the paper's two-term ε and with more ε orders
    // (K ≥ d brings shifted flux-linkage terms and more (G²)_q orders).
    for k_e in [1usize, 2, 3, 5, 8] {
        let m = model_with_orders(k_e);
        let worst = fast_vs_naive(&m, 40 + k_e as u64, 24);
        println!("K = {k_e}: largest fast − naive difference {worst:.2e}");
        assert!(worst < 1e-10, "K = {k_e}: {worst:e}");
    }
    // Another slot/pole layout: lattice step 1, phase-a axis off α = 0.
    let mut g = reference();
    g.slots = 12;
    g.pole_pairs = 5;
    g.stator_outer_radius_m = 0.05;
    g.air_gap_m = 0.0008;
    g.magnet_thickness_m = 0.003;
    g.slot_opening_m = 0.002;
    g.rotor_outer_diameter_m = 0.12;
    g.stator_inner_diameter_m = 0.05;
    g.pm_harmonic_count = 8;
    g.armature_max_order = 150;
    g.slot_permeance_harmonic_count = 5;
    g.eccentricity_permeance_orders = 2;
    let m = AirgapModel::new(&g).unwrap();
    assert_eq!(m.order_step(), 1);
    let worst = fast_vs_naive(&m, 99, 24);
    println!("12/10, K = 2: largest fast − naive difference {worst:.2e}");
    assert!(worst < 1e-10, "12/10: {worst:e}");
}

#[test]
fn fast_closed_form_sees_each_input() {
    // The comparison above must be able to fail: changing any input changes the
    // fast result by far more than the tolerance.
    let m = model_with_orders(1);
    let i = currents(0.7, -10.0, 90.0, &dead_time_harmonics());
    let base = m.evaluate(i, 0.7 / 16.0, 0.2e-3).unwrap();
    let moved = [
        m.evaluate([i[0] + 1.0, i[1], i[2]], 0.7 / 16.0, 0.2e-3)
            .unwrap(),
        m.evaluate(i, 0.7 / 16.0 + 1e-3, 0.2e-3).unwrap(),
        m.evaluate(i, 0.7 / 16.0, 0.25e-3).unwrap(),
    ];
    for o in moved {
        let df = (o.f_stator_z - base.f_stator_z).abs() / base.f_stator_z.abs();
        let dpsi = (0..3)
            .map(|k| (o.flux_linkage_abc[k] - base.flux_linkage_abc[k]).abs())
            .fold(0.0f64, f64::max)
            / m.pm_flux_linkage();
        assert!(df > 1e-6 || dpsi > 1e-6, "{df:e} {dpsi:e}");
    }
}

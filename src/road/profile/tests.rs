//! Tests of the road API against closed-form spectra, variances, delays and
//! profile values.

use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use super::test_support::{band_errors_db, correlation, rms, welch_psd};
use super::*;

fn site(name: &str, x: f64, y: f64) -> WheelSite {
    WheelSite {
        name: name.into(),
        x_m: x,
        y_m: y,
    }
}

fn four_wheels(l: f64, b: f64) -> Vec<WheelSite> {
    vec![
        site("lf", 0.0, b / 2.0),
        site("rf", 0.0, -b / 2.0),
        site("lr", -l, b / 2.0),
        site("rr", -l, -b / 2.0),
    ]
}

fn iso(class: RoadClass, seed: u64, lr: LeftRight) -> RoadSpec {
    RoadSpec::Iso8608(Iso8608Spec {
        road_class: Some(class),
        gq_n0_m3: None,
        seed,
        left_right: lr,
        cutoff_cycles_per_m: None,
        spacing_m: None,
        fade_in_m: None,
    })
}

fn no_dir() -> &'static Path {
    Path::new(".")
}

/// An ISO 8608 road of `class` (see [`iso`]) under `wheels`.
fn iso_road(class: RoadClass, seed: u64, lr: LeftRight, wheels: &[WheelSite]) -> Road {
    Road::new(&iso(class, seed, lr), wheels, no_dir()).unwrap()
}

/// Records the heights of the given wheels over `steps` steps at constant speed.
fn record(road: &mut Road, wheels: &[usize], steps: usize, dt: f64, u: f64) -> Vec<Vec<f64>> {
    let mut out = vec![Vec::with_capacity(steps); wheels.len()];
    for _ in 0..steps {
        road.advance(dt, u).unwrap();
        for (o, &w) in out.iter_mut().zip(wheels) {
            o.push(road.height(w));
        }
    }
    out
}

fn assert_bands_within(label: &str, x: &[f64], ds: f64, g0: f64, nc: f64, tol_db: f64) {
    let (f, p) = welch_psd(x, 1.0 / ds, 65536);
    let theory = |n: f64| filtered_noise_psd_m3(g0, 0.1, nc, n);
    let bands = band_errors_db(&f, &p, theory);
    let line: Vec<String> = bands
        .iter()
        .map(|(c, db, _)| format!("{c:.4}:{db:+.2}"))
        .collect();
    eprintln!("{label} band errors [cycles/m: dB] {}", line.join(" "));
    for (c, db, n) in bands {
        assert!(
            db.abs() < tol_db,
            "{label}: band {c:.4} cycles/m ({n} bins) off by {db:+.2} dB"
        );
    }
}

#[test]
fn welch_is_calibrated_on_white_noise() {
    // White noise of variance σ² at spacing h has one-sided PSD 2σ²h.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (sigma, h) = (0.3, 0.02);
    let x: Vec<f64> = (0..1 << 20)
        .map(|_| sigma * rng.sample::<f64, _>(StandardNormal))
        .collect();
    let (_, p) = welch_psd(&x, 1.0 / h, 4096);
    let mean = p.iter().sum::<f64>() / p.len() as f64;
    let expect = 2.0 * sigma * sigma * h;
    assert!((mean / expect - 1.0).abs() < 0.01, "{mean} vs {expect}");
}

#[test]
fn iso_road_psd_matches_filtered_spectrum_in_octave_bands() {
    // Class B, 80 km at 20 m/s, dt = 1 ms (Δs = 0.02 m = 2 grid cells).
    let mut road = iso_road(
        RoadClass::B,
        42,
        LeftRight::Identical,
        &four_wheels(2.305, 1.398),
    );
    let (u, dt) = (20.0, 1e-3);
    let x = record(&mut road, &[0], 4_000_000, dt, u).remove(0);
    assert_bands_within("iso8608 B front-left", &x, u * dt, 64e-6, 0.011, 1.0);
}

/// Exact time-domain OU step of eq. 14 with noise gain `k` and
/// unit-intensity (two-sided PSD 1) white noise w:
/// q ← e^{−a dt} q + √(k² (1 − e^{−2a dt}) / (2a)) ξ.
fn eq14_record(k_gain: f64, u: f64, dt: f64, steps: usize, seed: u64) -> Vec<f64> {
    let a = 2.0 * std::f64::consts::PI * 0.011 * u;
    let phi = (-a * dt).exp();
    let sd = (k_gain * k_gain * -(-2.0 * a * dt).exp_m1() / (2.0 * a)).sqrt();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut q = 0.0;
    (0..steps)
        .map(|_| {
            q = phi * q + sd * rng.sample::<f64, _>(StandardNormal);
            q
        })
        .collect()
}

#[test]
fn noise_convention_printed_gain_needs_half_intensity_noise() {
    // With unit two-sided white noise, the printed gain C = 2π n0 √(G0 u)
    // gives +3.01 dB; C/√2 gives the ISO-type spectrum.
    use std::f64::consts::PI;
    let (g0, u, dt): (f64, f64, f64) = (256e-6, 20.0, 5e-3); // Δs = 0.1 m
    let c = 2.0 * PI * 0.1 * (g0 * u).sqrt();
    let theory = |n: f64| filtered_noise_psd_m3(g0, 0.1, 0.011, n);
    let mean_db = |x: &[f64]| {
        let (f, p) = welch_psd(x, 1.0 / (u * dt), 16384);
        let b = band_errors_db(&f, &p, theory);
        // Bands 0.044 … 0.707 cycles/m: many bins, negligible aliasing.
        let sel: Vec<f64> = b[2..7].iter().map(|(_, db, _)| *db).collect();
        sel.iter().sum::<f64>() / sel.len() as f64
    };
    let printed = mean_db(&eq14_record(c, u, dt, 400_000, 1));
    let halved = mean_db(&eq14_record(c / 2f64.sqrt(), u, dt, 400_000, 1));
    eprintln!("printed gain: {printed:+.3} dB, gain/sqrt2: {halved:+.3} dB");
    assert!(
        (printed - 10.0 * 2f64.log10()).abs() < 0.3,
        "printed gain {printed:+.3} dB"
    );
    assert!(halved.abs() < 0.3, "C/sqrt2 {halved:+.3} dB");
}

#[test]
fn paper_model_wheels_have_the_filtered_spectrum() {
    let spec = RoadSpec::PaperFourWheel(PaperFourWheelSpec {
        road_class: Some(RoadClass::C),
        gq_n0_m3: None,
        seed: 9,
        cutoff_cycles_per_m: None,
    });
    let mut road = Road::new(&spec, &four_wheels(2.305, 1.398), no_dir()).unwrap();
    let (u, dt) = (20.0, 1e-3);
    let rec = record(&mut road, &[0, 1, 2, 3], 4_000_000, dt, u);
    for (name, x) in ["q1 (LF)", "q2 (RF)", "q3 (LR)", "q4 (RR)"]
        .iter()
        .zip(&rec)
    {
        // Skip the start-up transient from Q = 0 (≈ 14.5 m time constant).
        assert_bands_within(
            &format!("paper {name}"),
            &x[10_000..],
            u * dt,
            256e-6,
            0.011,
            1.0,
        );
    }
}

#[test]
fn rear_wheel_reproduces_front_profile_delayed_at_constant_speed() {
    // l = 2.5 m, u = 10 m/s, dt = 1 ms: delay l/u = 0.25 s = 250 steps.
    let mut road = iso_road(
        RoadClass::C,
        3,
        LeftRight::Independent,
        &four_wheels(2.5, 1.5),
    );
    let rec = record(&mut road, &[0, 1, 2, 3], 5000, 1e-3, 10.0);
    let mut max_err: f64 = 0.0;
    for k in 250..5000 {
        max_err = max_err.max((rec[2][k] - rec[0][k - 250]).abs());
        max_err = max_err.max((rec[3][k] - rec[1][k - 250]).abs());
    }
    eprintln!("constant-speed delay: max |rear(t) - front(t - l/u)| = {max_err:e} m");
    assert!(max_err < 1e-11, "{max_err}");
    // Left and right differ (independent tracks).
    assert!(
        rec[0]
            .iter()
            .zip(&rec[1])
            .any(|(a, b)| (a - b).abs() > 1e-3)
    );
}

#[test]
fn six_wheel_profile_is_a_function_of_distance_for_any_speed_history() {
    // Reference: same seed and layout at Δs = h, so the front wheel reads
    // the grid nodes. Test road: accelerating, odd dt; every wheel must read
    // the linear interpolation of those nodes at its contact distance.
    let wheels = vec![
        site("l1", 0.0, 1.0),
        site("r1", 0.0, -1.0),
        site("l2", -1.45, 1.0),
        site("r2", -1.45, -1.0),
        site("l3", -2.9, 1.0),
        site("r3", -2.9, -1.0),
    ];
    let spec = iso(RoadClass::D, 77, LeftRight::Correlation(0.5));
    let mut reference = Road::new(&spec, &wheels, no_dir()).unwrap();
    let h = DEFAULT_SPACING_M;
    let nodes = record(&mut reference, &[0, 1], 20_000, 1e-3, h / 1e-3);
    let node = |side: usize, p: f64| {
        let x = p / h;
        let i = x.floor();
        let k = i as usize - 1; // record[k] is node k + 1
        nodes[side][k] + (x - i) * (nodes[side][k + 1] - nodes[side][k])
    };
    let mut road = Road::new(&spec, &wheels, no_dir()).unwrap();
    let dt = 7.3e-4;
    let mut t = 0.0;
    let mut max_err: f64 = 0.0;
    let mut checked = 0;
    while road.distance() < 150.0 {
        let u = 2.0 + 3.0 * t; // 2 m/s + 3 m/s²
        road.advance(dt, u).unwrap();
        t += dt;
        for (i, w) in wheels.iter().enumerate() {
            let p = road.distance() + w.x_m;
            if p > 2.0 * h {
                let side = if w.y_m >= 0.0 { 0 } else { 1 };
                max_err = max_err.max((road.height(i) - node(side, p)).abs());
                checked += 1;
            }
        }
    }
    eprintln!(
        "variable-speed 6-wheel: max |height - profile(s + x)| = {max_err:e} m over {checked} reads"
    );
    assert!(checked > 10_000);
    assert!(max_err < 1e-10, "{max_err}");
}

#[test]
fn same_seed_gives_identical_bits_and_other_seeds_differ() {
    let wheels = four_wheels(2.305, 1.398);
    let run = |seed: u64| {
        let mut road = iso_road(RoadClass::C, seed, LeftRight::Correlation(0.3), &wheels);
        let mut out = Vec::new();
        for k in 0..20_000 {
            road.advance(1e-3, 5.0 + 1e-3 * k as f64).unwrap();
            out.extend(
                road.heights()
                    .iter()
                    .chain(road.height_rates())
                    .map(|v| v.to_bits()),
            );
        }
        out
    };
    let a = run(1);
    assert_eq!(a, run(1));
    let b = run(2);
    let same = a.iter().zip(&b).filter(|(x, y)| x == y).count();
    assert!(same < a.len() / 1000, "{same} of {} equal", a.len());
    // Paper model too.
    let paper = |seed: u64| {
        let spec = RoadSpec::PaperFourWheel(PaperFourWheelSpec {
            road_class: Some(RoadClass::B),
            gq_n0_m3: None,
            seed,
            cutoff_cycles_per_m: None,
        });
        let mut road = Road::new(&spec, &wheels, no_dir()).unwrap();
        let mut out = Vec::new();
        for k in 0..2000 {
            road.advance(1e-3, 1.0 + 0.01 * k as f64).unwrap();
            out.extend(road.heights().iter().map(|v| v.to_bits()));
        }
        out
    };
    assert_eq!(paper(4), paper(4));
    assert_ne!(paper(4), paper(5));
}

#[test]
fn rms_of_different_seeds_matches_theory() {
    // Relative std of the variance estimate of an OU record of length L is
    // √(2/(α L)), α = 2π n_c; L = 100 km → 1.7 % (RMS 0.85 %).
    let sigma = filtered_noise_variance_m2(64e-6, 0.1, 0.011).sqrt();
    let mut rms_v = Vec::new();
    for seed in [101, 202] {
        let spec = RoadSpec::Iso8608(Iso8608Spec {
            road_class: Some(RoadClass::B),
            gq_n0_m3: None,
            seed,
            left_right: LeftRight::Identical,
            cutoff_cycles_per_m: None,
            spacing_m: Some(0.1),
            fade_in_m: None,
        });
        let mut road = Road::new(&spec, &[site("w", 0.0, 0.0)], no_dir()).unwrap();
        let x = record(&mut road, &[0], 1_000_000, 0.01, 10.0).remove(0);
        rms_v.push(rms(&x));
    }
    eprintln!(
        "rms seeds 101, 202: {:.5} {:.5} m, theory {sigma:.5} m",
        rms_v[0], rms_v[1]
    );
    for r in &rms_v {
        assert!((r / sigma - 1.0).abs() < 0.04, "rms {r} vs {sigma}");
    }
    assert!((rms_v[0] / rms_v[1] - 1.0).abs() < 0.05);
}

fn left_right_record(lr: LeftRight, seed: u64) -> (Vec<f64>, Vec<f64>) {
    // n_c = 0.05 cycles/m shortens the correlation length 1/α (α = 2π n_c)
    // to 3.2 m, so 50 km hold ~15700 correlation lengths.
    let spec = RoadSpec::Iso8608(Iso8608Spec {
        road_class: Some(RoadClass::C),
        gq_n0_m3: None,
        seed,
        left_right: lr,
        cutoff_cycles_per_m: Some(0.05),
        spacing_m: Some(0.1),
        fade_in_m: None,
    });
    let mut road = Road::new(
        &spec,
        &[site("l", 0.0, 0.8), site("r", 0.0, -0.8)],
        no_dir(),
    )
    .unwrap();
    let mut rec = record(&mut road, &[0, 1], 500_000, 0.01, 10.0);
    let r = rec.pop().unwrap();
    (rec.pop().unwrap(), r)
}

#[test]
fn left_right_options_give_stated_correlation() {
    // Std of the sample correlation of OU records of length L with
    // correlation exp(−α|Δs|): ≈ (1 − ρ²)/√(α L) = 0.0080 (ρ = 0) and
    // 0.0051 (ρ = 0.6) for α L = 15700; tolerances are 5σ.
    let (l, r) = left_right_record(LeftRight::Correlation(0.6), 8);
    let rho = correlation(&l, &r);
    let var_ratio = (rms(&r) / rms(&l)).powi(2);
    eprintln!("correlation 0.6: measured {rho:.4}, var ratio right/left {var_ratio:.4}");
    assert!((rho - 0.6).abs() < 0.026, "{rho}");
    assert!((var_ratio - 1.0).abs() < 0.06, "{var_ratio}");
    let (l, r) = left_right_record(LeftRight::Independent, 9);
    let rho0 = correlation(&l, &r);
    let var_ratio = (rms(&r) / rms(&l)).powi(2);
    eprintln!("independent: measured correlation {rho0:.4}, var ratio {var_ratio:.4}");
    assert!(rho0.abs() < 0.04, "{rho0}");
    assert!((var_ratio - 1.0).abs() < 0.08, "{var_ratio}");
    let (l, r) = left_right_record(LeftRight::Identical, 8);
    assert_eq!(l, r);
    let (l, r) = left_right_record(LeftRight::Correlation(1.0), 8);
    assert_eq!(l, r);
}

#[test]
fn height_rate_is_profile_slope_times_speed() {
    // Within one grid cell the profile is linear, so over a step that stays
    // in one cell the finite difference of the height equals slope·u.
    let wheels = four_wheels(2.0, 1.4);
    let mut road = iso_road(RoadClass::E, 5, LeftRight::Independent, &wheels);
    let (u, dt, h) = (13.0, 1e-4, DEFAULT_SPACING_M); // Δs = 1.3 mm in 10 mm cells
    let mut checked = 0;
    for _ in 0..2000 {
        let s0 = road.distance();
        let prev = road.heights().to_vec();
        road.advance(dt, u).unwrap();
        for (i, w) in wheels.iter().enumerate() {
            let (p0, p1) = (s0 + w.x_m, road.distance() + w.x_m);
            if (p0 / h).floor() != (p1 / h).floor() {
                continue;
            }
            let fd = (road.height(i) - prev[i]) / dt;
            let rate = road.height_rate(i);
            assert!(
                (fd - rate).abs() <= 1e-6 * rate.abs() + 1e-9,
                "{fd} vs {rate}"
            );
            checked += 1;
        }
    }
    assert!(checked > 6000, "{checked}");
}

#[test]
fn low_speed_memory_is_bounded_and_reverse_within_margin_is_consistent() {
    let wheels = four_wheels(3.0, 1.5);
    let mut road = iso_road(RoadClass::C, 1, LeftRight::Identical, &wheels);
    for _ in 0..200_000 {
        road.advance(1e-5, 0.01).unwrap();
    }
    // 4 m span (3 m wheelbase + 1 m margin) at 10 mm: ~400 nodes.
    if let Kind::Grid(g) = &road.kind {
        assert!(g.len() < 420, "{}", g.len());
    } else {
        unreachable!()
    }
    // Move forward 2 m, remember, roll back 0.5 m and forward again.
    for _ in 0..2000 {
        road.advance(1e-3, 1.0).unwrap();
    }
    let here = road.heights().to_vec();
    for _ in 0..500 {
        road.advance(1e-3, -1.0).unwrap();
    }
    for _ in 0..500 {
        road.advance(1e-3, 1.0).unwrap();
    }
    for (a, b) in here.iter().zip(road.heights()) {
        assert!((a - b).abs() < 1e-12);
    }
    // Rolling back further than the margin is an error, state unchanged.
    let s = road.distance();
    let err = road.advance(1.0, -1.5).unwrap_err();
    assert!(matches!(err, RoadError::ReversedTooFar { .. }), "{err}");
    assert_eq!(road.distance(), s);
}

#[test]
fn fade_in_starts_level_and_keeps_the_delay() {
    let spec = RoadSpec::Iso8608(Iso8608Spec {
        road_class: Some(RoadClass::D),
        gq_n0_m3: None,
        seed: 2,
        left_right: LeftRight::Identical,
        cutoff_cycles_per_m: None,
        spacing_m: None,
        fade_in_m: Some(20.0),
    });
    let mut road = Road::new(&spec, &four_wheels(2.0, 1.4), no_dir()).unwrap();
    assert!(road.heights().iter().all(|&h| h == 0.0));
    let rec = record(&mut road, &[0, 2], 6000, 1e-3, 10.0);
    // Rear (2 m behind) is still level for the first 0.2 s.
    assert!(rec[1][..199].iter().all(|&h| h == 0.0));
    for k in 200..6000 {
        assert!((rec[1][k] - rec[0][k - 200]).abs() < 1e-11);
    }
    assert!(rec[0][5999].abs() > 0.0);
}

#[test]
fn deterministic_roads_follow_their_formulas() {
    use std::f64::consts::PI;
    let wheels = four_wheels(2.0, 1.4);
    assert!(Road::new(&RoadSpec::Flat {}, &wheels, no_dir()).is_ok());
    let mut flat = Road::new(&RoadSpec::Flat {}, &wheels, no_dir()).unwrap();
    flat.advance(0.1, 10.0).unwrap();
    assert!(
        flat.heights()
            .iter()
            .chain(flat.height_rates())
            .all(|&v| v == 0.0)
    );

    let spec = RoadSpec::Sine(SineSpec {
        amplitude_m: 0.01,
        wavelength_m: 4.0,
        start_m: None,
        left_right: Some(SinePhase::AntiPhase),
    });
    let mut road = Road::new(&spec, &wheels, no_dir()).unwrap();
    assert!(road.heights().iter().all(|&h| h == 0.0));
    road.advance(0.35, 10.0).unwrap(); // s = 3.5 m
    let s: f64 = 3.5;
    let k = 2.0 * PI / 4.0;
    assert!((road.height(0) - 0.01 * (k * s).sin()).abs() < 1e-15);
    assert!((road.height(1) + 0.01 * (k * s).sin()).abs() < 1e-15);
    assert!((road.height(2) - 0.01 * (k * (s - 2.0)).sin()).abs() < 1e-15);
    assert!((road.height_rate(0) - 0.01 * k * (k * s).cos() * 10.0).abs() < 1e-13);

    let spec = RoadSpec::Bump(BumpSpec {
        height_m: 0.05,
        length_m: 0.5,
        start_m: 1.0,
        side: Some(BumpSide::Left),
    });
    let mut road = Road::new(&spec, &wheels, no_dir()).unwrap();
    road.advance(1.25 / 5.0, 5.0).unwrap(); // front at bump crest
    assert!((road.height(0) - 0.05).abs() < 1e-15);
    assert_eq!(road.height(1), 0.0); // right side: no bump
    assert!(road.height_rate(0).abs() < 1e-12);
    road.advance(0.4, 5.0).unwrap(); // s = 3.25: rear-left on the crest
    assert!((road.height(2) - 0.05).abs() < 1e-15);
    assert_eq!(road.height(0), 0.0);
}

fn write_temp(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("emvib_road_test_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn csv_road_interpolates_and_stops_at_the_end() {
    let path = write_temp(
        "profile.csv",
        "distance_m,left_m,right_m\n0,0,0\n2,0.02,-0.02\n10,0.02,0.06\n",
    );
    let dir = path.parent().unwrap();
    let spec = RoadSpec::Csv(CsvSpec {
        path: "profile.csv".into(),
        start_distance_m: None,
    });
    let wheels = four_wheels(2.0, 1.4);
    let mut road = Road::new(&spec, &wheels, dir).unwrap();
    // Default start: rear wheels on the first row, front at 2 m.
    assert!((road.height(0) - 0.02).abs() < 1e-15 && road.height(2) == 0.0);
    road.advance(0.1, 10.0).unwrap(); // s = 1 m: front at profile 3 m, rear at 1 m
    assert!((road.height(0) - 0.02).abs() < 1e-15);
    assert!((road.height(1) - (-0.02 + 0.08 / 8.0)).abs() < 1e-15);
    assert!((road.height(2) - 0.01).abs() < 1e-15);
    assert!((road.height_rate(2) - 0.01 * 10.0).abs() < 1e-13);
    assert!((road.height_rate(1) - 0.01 * 10.0).abs() < 1e-13);
    // Front reaches 10 m at s = 8; beyond: error, state unchanged.
    road.advance(0.7, 10.0).unwrap();
    let err = road.advance(0.01, 10.0).unwrap_err();
    assert!(
        matches!(err, RoadError::OutsideProfile { ref wheel, .. } if wheel == "lf"),
        "{err}"
    );
    assert!((road.distance() - 8.0).abs() < 1e-12);
    // Missing header through the public API, with the line number.
    write_temp("bad.csv", "0,0,0\n1,0,0\n");
    let spec = RoadSpec::Csv(CsvSpec {
        path: "bad.csv".into(),
        start_distance_m: None,
    });
    let err = Road::new(&spec, &wheels, dir).unwrap_err();
    assert!(matches!(err, RoadError::CsvFormat { line: 1, .. }), "{err}");
    // Explicit start that puts the rear wheels before the first row.
    let spec = RoadSpec::Csv(CsvSpec {
        path: "profile.csv".into(),
        start_distance_m: Some(1.0),
    });
    assert!(matches!(
        Road::new(&spec, &wheels, dir),
        Err(RoadError::OutsideProfile { .. })
    ));
    let spec = RoadSpec::Csv(CsvSpec {
        path: "missing.csv".into(),
        start_distance_m: None,
    });
    assert!(matches!(
        Road::new(&spec, &wheels, dir),
        Err(RoadError::CsvIo { .. })
    ));
}

#[test]
fn specs_parse_from_toml_and_reject_bad_input() {
    let parse = |s: &str| toml::from_str::<RoadSpec>(s);
    let r =
        parse("type = \"iso8608\"\nclass = \"B\"\nseed = 7\nleft_right = { correlation = 0.8 }\n")
            .unwrap();
    assert_eq!(
        r,
        RoadSpec::Iso8608(Iso8608Spec {
            road_class: Some(RoadClass::B),
            gq_n0_m3: None,
            seed: 7,
            left_right: LeftRight::Correlation(0.8),
            cutoff_cycles_per_m: None,
            spacing_m: None,
            fade_in_m: None,
        })
    );
    let r = parse("type = \"iso8608\"\ngq_n0_m3 = 1e-4\nseed = 1\nleft_right = \"independent\"\ncutoff_cycles_per_m = 0.02\nspacing_m = 0.005\n").unwrap();
    assert!(matches!(
        r,
        RoadSpec::Iso8608(Iso8608Spec {
            left_right: LeftRight::Independent,
            ..
        })
    ));
    assert!(matches!(
        parse("type = \"paper_four_wheel\"\nclass = \"C\"\nseed = 3\n").unwrap(),
        RoadSpec::PaperFourWheel(_)
    ));
    assert!(matches!(
        parse("type = \"csv\"\npath = \"a.csv\"\n").unwrap(),
        RoadSpec::Csv(_)
    ));
    assert_eq!(parse("type = \"flat\"\n").unwrap(), RoadSpec::Flat {});
    assert!(matches!(
        parse(
            "type = \"sine\"\namplitude_m = 0.01\nwavelength_m = 5\nleft_right = \"anti_phase\"\n"
        )
        .unwrap(),
        RoadSpec::Sine(_)
    ));
    assert!(matches!(
        parse("type = \"bump\"\nheight_m = 0.05\nlength_m = 0.5\nstart_m = 3\nside = \"left\"\n")
            .unwrap(),
        RoadSpec::Bump(_)
    ));
    // Unknown keys, unknown types, bad class.
    assert!(
        parse(
            "type = \"iso8608\"\nclass = \"B\"\nseed = 7\nleft_right = \"identical\"\nspeed = 3\n"
        )
        .is_err()
    );
    assert!(parse("type = \"flat\"\nextra = 1\n").is_err());
    assert!(parse("type = \"gravel\"\n").is_err());
    assert!(
        parse("type = \"iso8608\"\nclass = \"Z\"\nseed = 7\nleft_right = \"identical\"\n").is_err()
    );
    assert!(parse("type = \"iso8608\"\nclass = \"B\"\nleft_right = \"identical\"\n").is_err()); // no seed

    let w = four_wheels(2.0, 1.4);
    let build = |s: &str| Road::new(&parse(s).unwrap(), &w, no_dir());
    let base = "type = \"iso8608\"\nseed = 1\nleft_right = \"identical\"\n";
    for (extra, name) in [
        ("", "class"),
        ("class = \"B\"\ngq_n0_m3 = 1e-4\n", "class"),
        ("gq_n0_m3 = -1e-4\n", "gq_n0_m3"),
        (
            "class = \"B\"\ncutoff_cycles_per_m = 0\n",
            "cutoff_cycles_per_m",
        ),
        ("class = \"B\"\nspacing_m = 0\n", "spacing_m"),
        ("class = \"B\"\nspacing_m = 2\n", "spacing_m"),
        ("class = \"B\"\nfade_in_m = -1\n", "fade_in_m"),
    ] {
        match build(&format!("{base}{extra}")) {
            Err(RoadError::InvalidParameter { name: n, .. }) => assert_eq!(n, name, "{extra}"),
            other => panic!("{extra}: {other:?}"),
        }
    }
    let bad_rho =
        "type = \"iso8608\"\nseed = 1\nclass = \"B\"\nleft_right = { correlation = 1.5 }\n";
    assert!(matches!(
        build(bad_rho),
        Err(RoadError::InvalidParameter {
            name: "left_right.correlation",
            ..
        })
    ));
    assert!(matches!(
        Road::new(
            &RoadSpec::Sine(SineSpec {
                amplitude_m: 0.01,
                wavelength_m: 0.0,
                start_m: None,
                left_right: None
            }),
            &w,
            no_dir()
        ),
        Err(RoadError::InvalidParameter {
            name: "wavelength_m",
            ..
        })
    ));
}

#[test]
fn wheel_layout_is_validated() {
    let paper = RoadSpec::PaperFourWheel(PaperFourWheelSpec {
        road_class: Some(RoadClass::B),
        gq_n0_m3: None,
        seed: 1,
        cutoff_cycles_per_m: None,
    });
    assert!(Road::new(&paper, &four_wheels(2.3, 1.4), no_dir()).is_ok());
    let six = vec![
        site("a", 0.0, 1.0),
        site("b", 0.0, -1.0),
        site("c", -1.0, 1.0),
        site("d", -1.0, -1.0),
        site("e", -2.0, 1.0),
        site("f", -2.0, -1.0),
    ];
    assert!(matches!(
        Road::new(&paper, &six, no_dir()),
        Err(RoadError::InvalidWheels(_))
    ));
    let mut skew = four_wheels(2.3, 1.4);
    skew[3].y_m = -0.6;
    assert!(matches!(
        Road::new(&paper, &skew, no_dir()),
        Err(RoadError::InvalidWheels(_))
    ));
    let mut twice = four_wheels(2.3, 1.4);
    twice[1].y_m = 0.7;
    assert!(matches!(
        Road::new(&paper, &twice, no_dir()),
        Err(RoadError::InvalidWheels(_))
    ));
    assert!(matches!(
        Road::new(&RoadSpec::Flat {}, &[], no_dir()),
        Err(RoadError::InvalidWheels(_))
    ));
    let dup = vec![site("a", 0.0, 1.0), site("a", 0.0, -1.0)];
    assert!(matches!(
        Road::new(&RoadSpec::Flat {}, &dup, no_dir()),
        Err(RoadError::InvalidWheels(_))
    ));
    let nan = vec![site("a", f64::NAN, 1.0)];
    assert!(matches!(
        Road::new(&RoadSpec::Flat {}, &nan, no_dir()),
        Err(RoadError::InvalidWheels(_))
    ));
    // Wheel lookup and bad steps.
    let mut road = Road::new(&paper, &four_wheels(2.3, 1.4), no_dir()).unwrap();
    assert_eq!(road.wheel_index("lr"), Some(2));
    assert!(matches!(
        road.advance(-1e-3, 1.0),
        Err(RoadError::InvalidStep(_))
    ));
    assert!(matches!(
        road.advance(1e-3, f64::NAN),
        Err(RoadError::InvalidStep(_))
    ));
    // Negative speed: the time-domain model holds still.
    road.advance(1e-3, 5.0).unwrap();
    let h = road.heights().to_vec();
    road.advance(1e-3, -1.0).unwrap();
    assert_eq!(h, road.heights());
}

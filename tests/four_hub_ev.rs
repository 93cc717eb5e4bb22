//! The four-hub-motor EV with ideal torque sources (models/four_hub_ev_ideal.toml,
//! the mechanics of models/four_hub_ev.toml without drive electrics and UMF)
//! reduces to the EV paper's equations: static wheel loads are eqs. 10–13, the standstill vertical modes
//! equal an 11-DOF M, C, K written out by hand for the same geometry, a
//! launch on a flat road follows the 1.5 m/s² profile with small slip and the
//! squat of eqs. 1 and 3 plus the terms the 3D model adds, and the random road
//! is reproducible per seed and statistically equal across seeds.

mod common;
use common::*;
use emvib::linear::{linearize, modal};
use emvib::world::World;
use rapier3d_f64::na::DMatrix;
use std::sync::Arc;

// Table 1 of the EV paper and the model's documented choices.
const G: f64 = 9.81;
const M5: f64 = 1103.0;
const MS: f64 = 20.0; // stator + shaft (m_i2)
const MR: f64 = 40.0; // rotor + tyre (m_i1)
const IXX: f64 = 620.0; // about the roll axis through the pivot
const IYY: f64 = 1480.0; // about the pitch axis through the pivot
const A: f64 = 1.158;
const B: f64 = 1.147;
const TRACK: f64 = 1.398;
const HS: f64 = 0.488;
const HG: f64 = 0.52;
const RW: f64 = 0.29;
const K1: f64 = 210e3;
const K2: f64 = 4000e3;
const K3: [f64; 4] = [20e3, 20e3, 24e3, 24e3];
const C3: [f64; 4] = [4000.0, 4000.0, 4200.0, 4200.0];
// Chosen (URDF/TOML): stator and rotor inertias, tyre low-speed damping.
const IS_X: f64 = 0.08;
const IS_Y: f64 = 0.14;
const IR_D: f64 = 0.75;
const IR_S: f64 = 1.2;
const K_VLOW0: f64 = 3100.0;
const CORNERS: [&str; 4] = ["fl", "fr", "rl", "rr"];

fn xs() -> [f64; 4] {
    [A, A, -B, -B]
}
fn ys() -> [f64; 4] {
    [TRACK / 2.0, -TRACK / 2.0, TRACK / 2.0, -TRACK / 2.0]
}

fn model(sets: &[&str]) -> Arc<emvib::model::Model> {
    let s: Vec<String> = sets.iter().map(|x| x.to_string()).collect();
    Arc::new(emvib::model::load(&repo("models/four_hub_ev_ideal.toml"), &s).unwrap())
}

fn element(w: &World, name: &str) -> usize {
    w.elements.iter().position(|e| e.name() == name).unwrap()
}

fn output(w: &World, e: usize, name: &str) -> f64 {
    let names = w.elements[e].outputs();
    let k = names.iter().position(|n| n == name).unwrap();
    let mut v = Vec::new();
    w.elements[e].eval_outputs(&w.view(), &mut v);
    v[k]
}

/// Static suspension force of corner i (body weight share) [N] at the
/// equilibrium pitch β: the body's centre of mass is h_s β and the suspension
/// lines h_w β ahead of their design positions.
fn static_susp(i: usize, beta: f64) -> f64 {
    let l = A + B;
    let shift = (HS - (RW - (HG - HS))) * beta;
    if i < 2 {
        M5 * G * (B + shift) / (2.0 * l)
    } else {
        M5 * G * (A - shift) / (2.0 * l)
    }
}

#[test]
fn static_wheel_loads_are_eqs_10_to_13() {
    let m = model(&[]);
    let (w, _, _) = emvib::sim::prepare(m.clone(), true).unwrap();
    // The single unloaded radius leaves a small static pitch (front and rear
    // static deflections differ by 0.12 mm).
    let beta = w.joint_states()[m.resolve_joint("pitch", "test").unwrap()].q[0];
    assert!(beta.abs() < 1e-4, "{beta}");
    for (i, c) in CORNERS.iter().enumerate() {
        let fz = output(&w, element(&w, &format!("tyre_{c}")), "fz");
        // Eqs. 10–13 at rest: F_zi = m5 g b/2l (front) or a/2l (rear) + (m_i1 + m_i2) g.
        let expect = static_susp(i, beta) + (MS + MR) * G;
        let paper = static_susp(i, 0.0) + (MS + MR) * G;
        println!(
            "{c}: F_z {fz:.4} N, eqs. 10–13 {paper:.4} N (at the equilibrium pitch {expect:.4} N)"
        );
        assert!((fz - expect).abs() < 1e-3, "{c}: F_z {fz} vs {expect}");
        // Bearing carries the stator and its share of the body: e = −W/k_i2.
        let ez = output(&w, element(&w, &format!("bearing_{c}")), "ez");
        let w_b = static_susp(i, beta) + MS * G;
        assert!(
            (ez + w_b / K2).abs() < 1e-9,
            "{c}: ez {ez} vs {}",
            -w_b / K2
        );
    }
}

/// Eigenvalues (Im ≥ 0) of M q̈ + C q̇ + K q = 0.
fn eigs(m: &DMatrix<f64>, c: &DMatrix<f64>, k: &DMatrix<f64>) -> Vec<(f64, f64)> {
    let n = m.nrows();
    let mi = m.clone().try_inverse().unwrap();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
    }
    a.view_mut((n, 0), (n, n)).copy_from(&(-(&mi * k)));
    a.view_mut((n, n), (n, n)).copy_from(&(-(&mi * c)));
    let (vals, _) = modal::eigen(&a).unwrap();
    let mut v: Vec<(f64, f64)> = vals
        .iter()
        .filter(|l| l.im >= 0.0)
        .map(|l| (l.re, l.im))
        .collect();
    v.sort_by(|p, q| p.0.hypot(p.1).total_cmp(&q.0.hypot(q.1)));
    v
}

/// Adds `k·(Σ g_j q_j)²/2` to a symmetric matrix (g sparse: (index, coefficient)).
fn add_quad(mat: &mut DMatrix<f64>, g: &[(usize, f64)], k: f64) {
    for &(i, gi) in g {
        for &(j, gj) in g {
            mat[(i, j)] += k * gi * gj;
        }
    }
}

/// The paper's eqs. 2–7 as printed, coordinates (z5, φ, β, z_i2 ×4, z_i1 ×4);
/// `roll_gravity`: keep eq. 2's −m5 g h_s φ.
fn paper_mck(roll_gravity: bool) -> [DMatrix<f64>; 3] {
    let n = 11;
    let (mut m, mut c, mut k) = (
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, n),
    );
    m[(0, 0)] = M5;
    m[(1, 1)] = IXX;
    m[(2, 2)] = IYY;
    let (x, y) = (xs(), ys());
    for i in 0..4 {
        let (zs, zr) = (3 + i, 7 + i);
        m[(zs, zs)] = MS;
        m[(zr, zr)] = MR;
        // Suspension on z_i3 − z_i2, z_i3 = z5 + y_i φ − x_i β (eq. 4).
        let g = [(0, 1.0), (1, y[i]), (2, -x[i]), (zs, -1.0)];
        add_quad(&mut k, &g, K3[i]);
        add_quad(&mut c, &g, C3[i]);
        add_quad(&mut k, &[(zs, 1.0), (zr, -1.0)], K2);
        add_quad(&mut k, &[(zr, 1.0)], K1);
    }
    if roll_gravity {
        k[(1, 1)] -= M5 * G * HS;
    }
    [m, c, k]
}

/// The same vertical dynamics written for the 3D geometry, coordinates
/// (z, φ, β, q_i ×4, z_ri ×4): z the pivot height (h_g − h_s above the road),
/// q_i the suspension travel along the body z axis, z_ri the rotor heights.
/// With x and the wheel spin held, the stators (at h_w above the pivot) and
/// the rotors (tied to them radially, axially, in tilt and by the parking
/// lock) swing with the body, which adds (m_i1 + m_i2) h_w² and the stator and
/// rotor inertias to roll and pitch; gravity with the wheel loads entering at
/// the wheel centres gives −m5 g (h_s − h_w) in roll and in pitch; the tyre's
/// low-speed damping k_Vlow0 acts on the slip velocity (h_w − r_e) β̇ at the
/// contact point (lever h_w − r_l).
fn model_mck() -> [DMatrix<f64>; 3] {
    let n = 11;
    let (mut m, mut c, mut k) = (
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, n),
    );
    let hw = RW - (HG - HS);
    let (x, y) = (xs(), ys());
    m[(0, 0)] = M5;
    m[(1, 1)] = IXX + 4.0 * ((MS + MR) * hw * hw + IS_X + IR_D);
    m[(2, 2)] = IYY + 4.0 * ((MS + MR) * hw * hw + IS_Y + IR_S);
    for i in 0..4 {
        let (q, zr) = (3 + i, 7 + i);
        // Stator height z + y_i φ − x_i β + q_i.
        let zs = [(0, 1.0), (1, y[i]), (2, -x[i]), (q, 1.0)];
        add_quad(&mut m, &zs, MS);
        m[(zr, zr)] += MR;
        add_quad(&mut k, &[(q, 1.0)], K3[i]);
        add_quad(&mut c, &[(q, 1.0)], C3[i]);
        let mut b = zs.to_vec();
        for e in b.iter_mut() {
            e.1 = -e.1;
        }
        b.push((zr, 1.0));
        add_quad(&mut k, &b, K2);
        add_quad(&mut k, &[(zr, 1.0)], K1);
        c[(2, 2)] += K_VLOW0 * (hw - RW) * (hw - RW);
    }
    let kg = -M5 * G * (HS - hw);
    k[(1, 1)] += kg;
    k[(2, 2)] += kg;
    [m, c, k]
}

fn fz(l: (f64, f64)) -> (f64, f64) {
    let mag = l.0.hypot(l.1);
    (mag / std::f64::consts::TAU, -l.0 / mag)
}

fn nearest(l: (f64, f64), set: &[(f64, f64)]) -> (usize, f64) {
    let mag = l.0.hypot(l.1);
    set.iter()
        .enumerate()
        .map(|(k, s)| (k, (s.0 - l.0).hypot(s.1 - l.1) / mag))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap()
}

#[test]
fn standstill_vertical_modes_equal_the_hand_written_11_dof_model() {
    let m = model(&["switches.standstill_hold=true"]);
    let (mut w, _, _) = emvib::sim::prepare(m, true).unwrap();
    let lm = linearize(&mut w, &[], &[]).unwrap();
    let res = modal::modal(&w, &lm);
    assert!(res.rigid_body_modes.is_empty(), "x and spin are held");
    let all: Vec<(f64, f64)> = res
        .modes
        .iter()
        .map(|md| (md.eigenvalue[0], md.eigenvalue[1]))
        .collect();
    let [mh, ch, kh] = model_mck();
    let hand = eigs(&mh, &ch, &kh);
    assert_eq!(hand.len(), 11);
    let [pm, pc, pk] = paper_mck(true);
    let paper = eigs(&pm, &pc, &pk);
    let [qm, qc, qk] = paper_mck(false);
    let paper0 = eigs(&qm, &qc, &qk);
    println!(
        "{:>4} {:>9} {:>6} | {:>9} {:>6} {:>8} | paper eqs. 2–7: with −m5 g h_s φ  {:>9} {:>6} {:>7} | without {:>9} {:>6} {:>7}",
        "", "hand f", "zeta", "3D f", "zeta", "|dλ|/|λ|", "f", "zeta", "df", "f", "zeta", "df"
    );
    let mut used = Vec::new();
    for (i, l) in hand.iter().enumerate() {
        let (k, err) = nearest(*l, &all);
        assert!(!used.contains(&k), "two hand modes matched mode {k}");
        used.push(k);
        let (f, z) = fz(*l);
        let (f3, z3) = fz(all[k]);
        let (kp, _) = nearest(*l, &paper);
        let (kq, _) = nearest(*l, &paper0);
        let (fp, zp) = fz(paper[kp]);
        let (fq, zq) = fz(paper0[kq]);
        println!(
            "{:>4} {f:9.4} {z:6.3} | {f3:9.4} {z3:6.3} {err:8.1e} | {:>36} {fp:9.4} {zp:6.3} {:+6.2}% | {fq:>15.4} {zq:6.3} {:+6.2}%",
            i + 1,
            "",
            100.0 * (fp / f - 1.0),
            100.0 * (fq / f - 1.0)
        );
        assert!(
            err < 5e-3,
            "hand mode {} ({f:.4} Hz): nearest model eigenvalue differs by {:.3} %",
            i + 1,
            100.0 * err
        );
    }
}

/// Steady pitch angle at acceleration `acc` with drag `fa` at the centre of
/// mass, from the paper's eqs. 1, 3 and 5–7 in steady state (`paper`) or with
/// the terms the 3D model adds (see the model's TOML header).
fn steady_pitch(acc: f64, fa: f64, paper: bool) -> f64 {
    let hw = RW - (HG - HS);
    let (x, _) = (xs(), ys());
    // Each corner's suspension, bearing and tyre in series.
    let ke: Vec<f64> = (0..4)
        .map(|i| 1.0 / (1.0 / K3[i] + 1.0 / K2 + 1.0 / K1))
        .collect();
    let sk: f64 = ke.iter().sum();
    let skx: f64 = (0..4).map(|i| ke[i] * x[i]).sum();
    let skxx: f64 = (0..4).map(|i| ke[i] * x[i] * x[i]).sum();
    // The car keeps its height balance: pitch stiffness about the load centre.
    let k_beta = skxx - skx * skx / sk;
    if paper {
        // Eq. 3 in steady state: the suspensions carry −m5 ẍ h_s.
        return -M5 * acc * HS / k_beta;
    }
    let m = M5 + 4.0 * (MS + MR);
    let fx_total = m * acc + fa;
    let moment = (hw - RW) * fx_total // drive reaction torque on the stators, F_x at the road
        - 4.0 * (MS + MR) * acc * hw // unsprung inertia at the wheel centres
        - 4.0 * IR_S * acc / RW // wheel spin-up torque reacted by the stators
        - M5 * acc * HS // eq. 3's squat moment
        - fa * HS; // drag at the centre of mass
    moment / (k_beta - M5 * G * (HS - hw))
}

#[test]
fn launch_follows_the_profile_with_small_slip_and_the_expected_squat() {
    let m = model(&["switches.road=false"]);
    let (mut w, _, _) = emvib::sim::prepare(m.clone(), true).unwrap();
    let body = m.link("body").unwrap().body;
    let pitch = m.resolve_joint("pitch", "test").unwrap();
    let tyres: Vec<usize> = CORNERS
        .iter()
        .map(|c| element(&w, &format!("tyre_{c}")))
        .collect();
    let air = element(&w, "air");
    let beta0 = w.joint_states()[pitch].q[0];
    let (acc, v_end) = (1.5, 65.0 / 3.6);
    let (mut worst_v, mut worst_kappa, mut worst_slip): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let (mut beta_sum, mut hand_sum, mut paper_sum, mut n) = (0.0, 0.0, 0.0, 0);
    let steps = (14.0 / w.dt).round() as usize;
    for _ in 0..steps {
        w.step().unwrap();
        let t = w.time();
        let v = w.body_states()[body].linvel.x;
        if t >= 1.0 {
            let target = (acc * t).min(v_end);
            worst_v = worst_v.max((v - target).abs() * 3.6);
        }
        for &e in &tyres {
            worst_kappa = worst_kappa.max(output(&w, e, "kappa").abs());
            if v > 1.0 {
                worst_slip = worst_slip.max(output(&w, e, "slip").abs());
            }
        }
        if (5.0..10.0).contains(&t) {
            let fa = output(&w, air, "force");
            beta_sum += w.joint_states()[pitch].q[0] - beta0;
            hand_sum += steady_pitch(acc, fa, false);
            paper_sum += steady_pitch(acc, fa, true);
            n += 1;
        }
    }
    let v = w.body_states()[body].linvel.x;
    let (beta, hand, paper) = (
        beta_sum / n as f64,
        hand_sum / n as f64,
        paper_sum / n as f64,
    );
    println!(
        "speed error after 1 s ≤ {worst_v:.3} km/h, end speed {:.3} km/h; transient slip ≤ {worst_kappa:.4}, kinematic slip ≤ {worst_slip:.4}",
        v * 3.6
    );
    println!(
        "mean pitch change 5–10 s: model {beta:.5e} rad, hand (3D terms) {hand:.5e} rad ({:+.2} %), paper eqs. 1 & 3 {paper:.5e} rad (model/paper = {:.3})",
        100.0 * (beta / hand - 1.0),
        beta / paper
    );
    assert!(worst_v < 0.5, "speed error {worst_v} km/h");
    assert!((v * 3.6 - 65.0).abs() < 0.5);
    assert!(worst_kappa < 0.05 && worst_slip < 0.05);
    // Squat: nose up (β < 0 is nose up), of the size eqs. 1 and 3 give plus the
    // documented 3D terms.
    assert!(beta < 0.0 && paper < 0.0);
    assert!((beta / hand - 1.0).abs() < 0.01, "{beta} vs {hand}");
    assert!((beta / paper - 1.0).abs() < 0.35, "{beta} vs paper {paper}");
}

/// Body vertical acceleration of a constant-speed run on the default road.
fn body_acc_run(seed: u64, speed_kmh: f64, duration: f64) -> Vec<f64> {
    let seed_set = format!("road.profile.seed={seed}");
    let m = model(&[seed_set.as_str()]);
    let mut desc = m.desc.clone();
    let v = speed_kmh / 3.6;
    desc.driver.as_mut().unwrap().profile =
        emvib::operation::profile::SpeedProfileSpec::Constant { speed_kmh };
    let mut init = emvib::model::description::InitialDesc {
        joint_positions: Default::default(),
        joint_velocities: Default::default(),
        linear_velocities: Default::default(),
        angular_velocities: Default::default(),
    };
    init.joint_velocities.insert("x_slide".into(), v);
    for c in CORNERS {
        init.linear_velocities
            .insert(format!("rotor_{c}"), [v, 0.0, 0.0]);
        init.angular_velocities
            .insert(format!("rotor_{c}"), [0.0, v / RW, 0.0]);
    }
    desc.scenario.initial = Some(init);
    let m = Arc::new(emvib::model::build(desc, &m.path).unwrap());
    let (mut w, _, _) = emvib::sim::prepare(m.clone(), true).unwrap();
    let body = m.link("body").unwrap();
    let com = m.point_in_body(body, [0.0, 0.0, HS]);
    let mut prev = w.body_states()[body.body].point_velocity(com).z;
    let steps = (duration / w.dt).round() as usize;
    let mut acc = Vec::with_capacity(steps);
    for _ in 0..steps {
        w.step().unwrap();
        let vz = w.body_states()[body.body].point_velocity(com).z;
        acc.push((vz - prev) / w.dt);
        prev = vz;
    }
    acc
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

#[test]
fn same_seed_same_bits_other_seeds_same_statistics() {
    let a = body_acc_run(7, 60.0, 0.5);
    let b = body_acc_run(7, 60.0, 0.5);
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    let c = body_acc_run(8, 60.0, 0.5);
    assert!(
        a.iter().zip(&c).any(|(x, y)| x != y),
        "another seed, another road"
    );
    // Body acceleration RMS over 6 s (skipping the first 0.5 s) for four seeds.
    let skip = 1000;
    let r: Vec<f64> = (11..15)
        .map(|s| rms(&body_acc_run(s, 60.0, 6.5)[skip..]))
        .collect();
    let mean = r.iter().sum::<f64>() / r.len() as f64;
    println!("body acceleration RMS by seed: {r:?} (mean {mean:.4} m/s²)");
    // A 6 s record of a band of ~1–10 Hz: the RMS scatters by ~10 % between seeds.
    for x in &r {
        assert!((x / mean - 1.0).abs() < 0.25, "{x} vs mean {mean}");
    }
    assert!(mean > 0.05 && mean < 2.0, "{mean}");
}

#[test]
fn torque_demand_is_a_linear_input_of_an_ideal_source() {
    // τ = 0: the motor applies the demand itself, so linearization sees it.
    let m = model(&["drive.ideal_lag.tau_s=0.0"]);
    let (mut w, _, _) = emvib::sim::prepare(m, true).unwrap();
    let lm = linearize(&mut w, &["torque_fl".into()], &[]).unwrap();
    let b = &lm.inputs[0].b0;
    assert!(b.norm() > 0.5, "{}", b.norm());
    // With a lag the torque is a state, held by the linearization.
    let m = model(&[]);
    let (mut w, _, _) = emvib::sim::prepare(m, true).unwrap();
    let lm = linearize(&mut w, &["torque_fl".into()], &[]).unwrap();
    assert_eq!(lm.inputs[0].b0.norm(), 0.0);
}

#[test]
fn tyre_rig_command_prints_the_magic_formula_curves() {
    let run = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_emvib"))
            .args(args)
            .output()
            .unwrap();
        (
            out.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&out.stdout).to_string(),
            String::from_utf8_lossy(&out.stderr).to_string(),
        )
    };
    let tir = repo("models/tyres/passenger_205_60R15.tir");
    let tir = tir.to_str().unwrap();
    let (code, out, _) = run(&[
        "tyre",
        tir,
        "--fz",
        "3300",
        "--slip",
        "-0.2..0.2",
        "--points",
        "5",
        "--json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let t = emvib::road::tyre::Tir::read(std::path::Path::new(tir)).unwrap();
    let mf = emvib::road::tyre::Mf52Longitudinal::from_tir(&t).unwrap();
    let fx = v["curves"][0]["fx_n"].as_array().unwrap();
    for (i, k) in [-0.2, -0.1, 0.0, 0.1, 0.2].iter().enumerate() {
        assert!((fx[i].as_f64().unwrap() - mf.fx(*k, 3300.0)).abs() < 1e-9);
    }
    let (code, _, err) = run(&["tyre", tir, "--fz", "3300", "--slip", "0.2..-0.2"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--slip"), "{err}");
}

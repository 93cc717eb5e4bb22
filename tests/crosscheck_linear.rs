//! The linear model derived from the simulated world equals closed-form and
//! hand-built references: quarter-car eigenvalues and transmissibility, the
//! six-by-six paper's 1/6 model matrices, the fast FRF against the direct
//! one, a free decay started on a complex mode, and a closed kinematic loop
//! against its equivalent tree.

mod common;
use common::*;
use emvib::linear::{frf, linearize, modal};
use num_complex::Complex64;
use rapier3d_f64::na::DMatrix;
use std::sync::Arc;

const MS: f64 = 250.0;
const MU: f64 = 35.0;
const KS: f64 = 16.0e3;
const CS: f64 = 1.0e3;
const KT: f64 = 160.0e3;

fn world(model: &str, sets: &[&str]) -> emvib::world::World {
    let s: Vec<String> = sets.iter().map(|x| x.to_string()).collect();
    let m = Arc::new(emvib::model::load(&repo(model), &s).unwrap());
    emvib::sim::prepare(m, true).unwrap().0
}

/// Roots of a real polynomial (coefficients highest first) by Durand–Kerner
/// with Newton polishing.
fn poly_roots(c: &[f64]) -> Vec<Complex64> {
    let n = c.len() - 1;
    let a: Vec<Complex64> = c.iter().map(|x| Complex64::new(x / c[0], 0.0)).collect();
    let eval = |z: Complex64| a.iter().fold(Complex64::new(0.0, 0.0), |s, k| s * z + k);
    let deriv = |z: Complex64| {
        let mut s = Complex64::new(0.0, 0.0);
        for (i, k) in a.iter().enumerate().take(n) {
            s = s * z + k * (n - i) as f64;
        }
        s
    };
    let scale = a
        .iter()
        .skip(1)
        .fold(0.0f64, |m, k| m.max(k.norm().powf(1.0 / n as f64)))
        * 2.0;
    let mut z: Vec<Complex64> = (0..n)
        .map(|k| {
            Complex64::from_polar(
                scale,
                0.4 + 2.0 * std::f64::consts::PI * k as f64 / n as f64,
            )
        })
        .collect();
    for _ in 0..2000 {
        for i in 0..n {
            let mut den = Complex64::new(1.0, 0.0);
            for j in 0..n {
                if i != j {
                    den *= z[i] - z[j];
                }
            }
            let step = eval(z[i]) / den;
            z[i] -= step;
        }
    }
    for zi in z.iter_mut() {
        for _ in 0..5 {
            *zi -= eval(*zi) / deriv(*zi);
        }
    }
    z
}

fn sort_c(v: &mut [Complex64]) {
    v.sort_by(|a, b| a.norm().total_cmp(&b.norm()).then(a.im.total_cmp(&b.im)));
}

#[test]
fn quarter_car_eigenvalues_match_characteristic_polynomial() {
    let mut w = world("models/quarter_car.toml", &[]);
    let lm = linearize(&mut w, &[], &[]).unwrap();
    let (mut ev, _) = modal::eigen(&lm.a_matrix()).unwrap();
    // det(M s² + C s + K) for the quarter car, expanded by hand.
    let c = [
        MS * MU,
        CS * (MS + MU),
        MS * (KS + KT) + MU * KS,
        CS * KT,
        KS * KT,
    ];
    let mut roots = poly_roots(&c);
    sort_c(&mut ev);
    sort_c(&mut roots);
    for (a, b) in ev.iter().zip(&roots) {
        let rel = (a - b).norm() / b.norm();
        println!("{a:.9} vs {b:.9}: {rel:.2e}");
        assert!(rel < 1e-6, "eigenvalue {a} vs {b}");
    }
}

#[test]
fn quarter_car_transmissibility_matches_closed_form() {
    let mut w = world("models/quarter_car.toml", &[]);
    let lm = linearize(
        &mut w,
        &["road".into()],
        &["body_z".into(), "body_acc.z".into()],
    )
    .unwrap();
    let freqs = frf::log_grid(0.1, 100.0, 400);
    let fast = frf::frf_fast(&lm, "road", &freqs);
    let direct = frf::frf_direct(&lm, "road", &freqs);
    let mut worst: f64 = 0.0;
    let mut worst_fd: f64 = 0.0;
    for (i, f) in freqs.iter().enumerate() {
        let wv = 2.0 * std::f64::consts::PI * f;
        let jw = Complex64::new(0.0, wv);
        let a = -wv * wv * MS + jw * CS + KS;
        let b = -wv * wv * MU + jw * CS + KS + KT;
        let cpl = jw * CS + KS;
        let t = KT * cpl / (a * b - cpl * cpl);
        let db = 20.0 * t.norm().log10();
        for (o, scale) in [(0, 1.0), (1, wv * wv)] {
            let h = fast.h[o][i];
            worst = worst.max((20.0 * (h.norm() / scale).log10() - db).abs());
            worst_fd = worst_fd.max((fast.h[o][i] - direct.h[o][i]).norm() / direct.h[o][i].norm());
        }
    }
    println!("worst |T| error {worst:.2e} dB; fast vs direct FRF {worst_fd:.2e}");
    assert!(worst < 0.01, "transmissibility error {worst} dB");
    assert!(worst_fd < 1e-8);
}

#[test]
fn one_sixth_model_equals_hand_built_matrices() {
    let mut w = world("models/one_sixth.toml", &[]);
    let lm = linearize(&mut w, &[], &[]).unwrap();
    // x = [x_w, x_ms, x_c] (paper Fig. 10b, bottom to top); published m, k, c.
    let (mw, mms, mc) = (115.506 + 32.476, 46.636, 3505.61 / 6.0);
    let (kw, km, kc) = (1.0e6, 1.0e8, 85.0e3);
    let (cw, cm, cc) = (200.0, 100.0, 1.0e3);
    let m = DMatrix::from_row_slice(3, 3, &[mw, 0.0, 0.0, 0.0, mms, 0.0, 0.0, 0.0, mc]);
    let k = DMatrix::from_row_slice(3, 3, &[kw + km, -km, 0.0, -km, km + kc, -kc, 0.0, -kc, kc]);
    let c = DMatrix::from_row_slice(3, 3, &[cw + cm, -cm, 0.0, -cm, cm + cc, -cc, 0.0, -cc, cc]);
    // Dense first-order matrix and nalgebra's (independent) eigenvalues.
    let minv = m.clone().try_inverse().unwrap();
    let mut a = DMatrix::zeros(6, 6);
    for i in 0..3 {
        a[(i, 3 + i)] = 1.0;
    }
    a.view_mut((3, 0), (3, 3)).copy_from(&(-(&minv * &k)));
    a.view_mut((3, 3), (3, 3)).copy_from(&(-(&minv * &c)));
    let mut hand: Vec<Complex64> = a.complex_eigenvalues().iter().copied().collect();
    let (mut ev, _) = modal::eigen(&lm.a_matrix()).unwrap();
    sort_c(&mut hand);
    sort_c(&mut ev);
    for (x, y) in ev.iter().zip(&hand) {
        let rel = (x - y).norm() / y.norm();
        println!("model {x:.6} vs hand {y:.6}: {rel:.1e}");
        assert!(rel < 1e-6);
    }
    let res = modal::modal(&w, &lm);
    let f: Vec<f64> = res.modes.iter().map(|m| m.frequency_hz).collect();
    println!("1/6 model natural frequencies: {f:?} Hz (paper: 1.4725, 5.9839, 267.4109)");
}

#[test]
fn free_decay_from_a_complex_mode_has_its_frequency_and_damping() {
    let mut w = world("models/one_sixth.toml", &[]);
    let lm = linearize(&mut w, &[], &[]).unwrap();
    let res = modal::modal(&w, &lm);
    let mode = &res.modes[0];
    assert!(mode.damping_ratio < 0.1);
    // x(t) = Re(φ e^{λt}) with φ scaled to 5 mm: start at Re φ, velocity Re(λ φ).
    let lam = Complex64::new(mode.eigenvalue[0], mode.eigenvalue[1]);
    let scale = 0.005;
    let dq: Vec<f64> = mode.shape.iter().map(|c| scale * c.re).collect();
    let v: Vec<f64> = mode.shape.iter().map(|c| scale * (lam * c).re).collect();
    let eq = w.save_state();
    let z_eq = w.joint_states()[2].q[0];
    w.displace(&dq);
    w.set_velocities(&v);
    let (mut t, mut x) = (vec![], vec![]);
    for _ in 0..(6.0 / w.dt) as usize {
        w.step().unwrap();
        t.push(w.t);
        x.push(w.joint_states()[2].q[0] - z_eq);
    }
    let _ = eq;
    let cr = up_crossings(&t, &x);
    let n = cr.len() - 1;
    let fd = n as f64 / (cr[n] - cr[0]);
    // Decay: ratio of successive peak envelopes over the record.
    let mut peaks = vec![];
    for i in 1..x.len() - 1 {
        if x[i] > x[i - 1] && x[i] >= x[i + 1] && x[i] > 0.0 {
            peaks.push((t[i], x[i]));
        }
    }
    let (t0, a0) = peaks[0];
    let (t1, a1) = peaks[peaks.len() - 1];
    let sigma = (a0 / a1).ln() / (t1 - t0);
    let zeta = sigma / (sigma * sigma + (2.0 * std::f64::consts::PI * fd).powi(2)).sqrt();
    println!(
        "mode 1: f_d {:.5} Hz (linear {:.5}), ζ {:.5} (linear {:.5})",
        fd, mode.damped_frequency_hz, zeta, mode.damping_ratio
    );
    assert!((fd - mode.damped_frequency_hz).abs() / mode.damped_frequency_hz < 0.005);
    assert!((zeta - mode.damping_ratio).abs() / mode.damping_ratio < 0.05);
}

/// Parallelogram four-bar: two arms from the world, a coupler pinned to arm 1
/// and closed on arm 2 by a revolute loop joint (redundant in 3D: rank 2 of 5),
/// a torsional spring on arm 1, gravity. The coupler translates on a circle,
/// so the loop is equivalent to one rigid link with the same inertia about the
/// pivot and the same gravity moment.
fn four_bar_pair() -> (emvib::world::World, emvib::world::World) {
    let (l, h) = (1.0, 0.5);
    let (m1, i1, mc, ic) = (2.0, 0.2, 10.0, 0.5);
    let arm = |n: &str| {
        format!(
            r#"<link name="{n}"><inertial><origin xyz="{}" /><mass value="{m1}"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="{i1}" iyz="0" izz="{i1}"/></inertial></link>"#,
            format_args!("{} 0 0", l / 2.0)
        )
    };
    let urdf = format!(
        r#"<robot name="fourbar"><link name="world"/>{}{}
<link name="coupler"><inertial><origin xyz="0 0 {}"/><mass value="{mc}"/><inertia ixx="{ic}" ixy="0" ixz="0" iyy="{ic}" iyz="0" izz="0.05"/></inertial></link>
{}{}{}</robot>"#,
        arm("arm1"),
        arm("arm2"),
        -h / 2.0,
        joint("a1", "revolute", "world", "arm1", "0 0 0", "0 0 0", "0 1 0"),
        joint(
            "a2",
            "revolute",
            "world",
            "arm2",
            &format!("0 0 {}", -h),
            "0 0 0",
            "0 1 0"
        ),
        joint(
            "c",
            "revolute",
            "arm1",
            "coupler",
            &format!("{l} 0 0"),
            "0 0 0",
            "0 1 0"
        ),
    );
    let common_toml = |urdf: &str| {
        format!(
            "[model]\nname = \"fb\"\nurdf = \"{urdf}\"\nroot = \"fixed\"\ngravity = [0.0, 0.0, -9.81]\n[elements.spring]\ntype = \"joint_spring\"\njoint = \"a1\"\nstiffness = 800.0\ndamping = 2.0\npreload = 0.0\n{}",
            scenario(1.0, 1e-4, 1000.0, true)
        )
    };
    let loop_toml = format!(
        "{}\n[loops.close]\nlink1 = \"coupler\"\nlink2 = \"arm2\"\nanchor = [0.0, 0.0, {}]\nkind = \"revolute\"\naxis = [0.0, 1.0, 0.0]\n",
        common_toml("model.urdf"),
        -h
    );
    let p = write_model("fourbar", &urdf, &loop_toml);
    // Equivalent tree: one link about the pivot with inertia I = 2(i1 + m1 l²/4) + mc l²
    // and first moment m r = 2 m1 l/2 + mc l along x.
    let mass = 2.0 * m1 + mc;
    let first = 2.0 * m1 * l / 2.0 + mc * l;
    let r = first / mass;
    let ip = 2.0 * (i1 + m1 * l * l / 4.0) + mc * l * l;
    let icom = ip - mass * r * r;
    let urdf2 = format!(
        r#"<robot name="eq"><link name="world"/><link name="arm1"><inertial><origin xyz="{r} 0 0"/><mass value="{mass}"/><inertia ixx="{icom}" ixy="0" ixz="0" iyy="{icom}" iyz="0" izz="{}"/></inertial></link>{}</robot>"#,
        2.0 * icom,
        joint("a1", "revolute", "world", "arm1", "0 0 0", "0 0 0", "0 1 0")
    );
    let p2 = write_model("fourbar_tree", &urdf2, &common_toml("model.urdf"));
    let w1 = emvib::sim::prepare(Arc::new(emvib::model::load(&p, &[]).unwrap()), true)
        .unwrap()
        .0;
    let w2 = emvib::sim::prepare(Arc::new(emvib::model::load(&p2, &[]).unwrap()), true)
        .unwrap()
        .0;
    (w1, w2)
}

#[test]
fn closed_loop_modes_equal_equivalent_tree() {
    let (mut wl, mut wt) = four_bar_pair();
    assert_eq!(wl.n_constraints(), 5);
    let ll = linearize(&mut wl, &[], &[]).unwrap();
    let lt = linearize(&mut wt, &[], &[]).unwrap();
    assert_eq!(
        ll.ncoords(),
        1,
        "the redundant planar loop leaves one coordinate"
    );
    let ml = modal::modal(&wl, &ll);
    let mt = modal::modal(&wt, &lt);
    let (a, b) = (&ml.modes[0], &mt.modes[0]);
    println!(
        "loop: {:.6} Hz ζ {:.6} (θ0 = {:.5}); tree: {:.6} Hz ζ {:.6} (θ0 = {:.5})",
        a.frequency_hz,
        a.damping_ratio,
        wl.joint_states()[0].q[0],
        b.frequency_hz,
        b.damping_ratio,
        wt.joint_states()[0].q[0]
    );
    assert_eq!(ml.modes.len(), 1);
    assert!(
        (wl.joint_states()[0].q[0] - wt.joint_states()[0].q[0]).abs() < 1e-8,
        "same static angle"
    );
    assert!((a.frequency_hz - b.frequency_hz).abs() / b.frequency_hz < 1e-6);
    assert!((a.damping_ratio - b.damping_ratio).abs() / b.damping_ratio < 1e-6);
}

/// `emvib linearize` writes an (A, B, C, D) whose transfer function equals the
/// direct FRF (half-car rig: force input, and prescribed motion entering as
/// acceleration with its integrator states).
#[test]
fn exported_state_space_reproduces_the_frf() {
    let d = tmpdir("abcd");
    let out = d.join("abcd.json");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_emvib"))
        .args([
            "linearize",
            repo("models/half_car_rig.toml").to_str().unwrap(),
            "--input",
            "body_force,rear_rotor_z",
            "--output",
            "body_front_acc.z,rear_stator_acc.z",
            "--out",
            out.to_str().unwrap(),
        ])
        .status()
        .unwrap();
    assert!(status.success());
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let mat = |k: &str| -> DMatrix<f64> {
        let rows = j[k].as_array().unwrap();
        let r = rows.len();
        let c = rows
            .first()
            .map(|x| x.as_array().unwrap().len())
            .unwrap_or(0);
        DMatrix::from_fn(r, c, |i, k2| rows[i][k2].as_f64().unwrap())
    };
    let (a, b, c, dd) = (mat("a"), mat("b"), mat("c"), mat("d"));
    assert_eq!(j["input_quantities"][1], "acceleration");
    let mut w = world("models/half_car_rig.toml", &[]);
    let lm = linearize(
        &mut w,
        &["body_force".into(), "rear_rotor_z".into()],
        &["body_front_acc.z".into(), "rear_stator_acc.z".into()],
    )
    .unwrap();
    for (k, name) in ["body_force", "rear_rotor_z"].iter().enumerate() {
        let f = [0.5, 3.0, 12.0, 40.0, 90.0];
        let direct = frf::frf_direct(&lm, name, &f);
        for (i, fi) in f.iter().enumerate() {
            let jw = Complex64::new(0.0, 2.0 * std::f64::consts::PI * fi);
            let n = a.nrows();
            let m = DMatrix::from_fn(
                n,
                n,
                |r, s| if r == s { jw } else { Complex64::new(0.0, 0.0) } - a[(r, s)],
            );
            let bcol = DMatrix::from_fn(n, 1, |r, _| Complex64::new(b[(r, k)], 0.0));
            let x = m.lu().solve(&bcol).unwrap();
            for o in 0..2 {
                let mut h = Complex64::new(dd[(o, k)], 0.0);
                for r in 0..n {
                    h += c[(o, r)] * x[(r, 0)];
                }
                let rel = (h - direct.h[o][i]).norm() / direct.h[o][i].norm();
                assert!(
                    rel < 1e-6,
                    "{name} → output {o} at {fi} Hz: {h} vs {}",
                    direct.h[o][i]
                );
            }
        }
    }
}

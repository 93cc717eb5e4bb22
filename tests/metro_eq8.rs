//! The drive line's torsional equations derived from the model (linearized rotor–coupling–pinion–mesh–gear–axle-torsion rig, pinion condensed, rotor referred to the axle) reproduce the paper's eq. 8 matrices, [k −k₂; −k₁ 2k₂] with k = k₁(1 + J₁/J) (same for damping), which are symmetric only for k₁ = k₂ (c₁ = c₂).

mod common;

use emvib::linear::linearize;
use rapier3d_f64::na::{DMatrix, Matrix2, Matrix3};
use std::sync::Arc;

const KC: f64 = 1.0e6; // coupling [N m/rad]
const CC: f64 = 100.0; // coupling [N m s/rad]
const J_WHEEL: f64 = 48.0; // each wheel half about the axle [kg m²] (J₁ = J₂ as eq. 8 assumes)

fn urdf(a: f64) -> String {
    let l = |n: &str, m: f64, iy: f64| {
        let it = iy.max(10.0);
        format!(
            r#"<link name="{n}"><inertial><origin xyz="0 0 0"/><mass value="{m}"/><inertia ixx="{it}" ixy="0" ixz="0" iyy="{iy}" iyz="0" izz="{it}"/></inertial></link>"#
        )
    };
    let j = |n: &str, p: &str, c: &str, xyz: &str, axis: &str| {
        format!(
            r#"<joint name="{n}" type="continuous"><parent link="{p}"/><child link="{c}"/><origin xyz="{xyz}"/><axis xyz="{axis}"/></joint>"#
        )
    };
    format!(
        "<robot name=\"driveline\"><link name=\"world\"/>{}{}{}{}{}{}{}{}</robot>",
        l("rotor", 200.0, 6.04),
        j(
            "rotor_bearing",
            "world",
            "rotor",
            &format!("{a} 0.5 0.423"),
            "0 -1 0"
        ),
        // A light pinion, so that condensing it leaves the mass matrix diagonal.
        l("pinion", 5.0, 1e-7),
        j(
            "pinion_bearing",
            "world",
            "pinion",
            &format!("{a} 0.5 0.423"),
            "0 -1 0"
        ),
        l("wheel_l", 780.0, J_WHEEL),
        j("gear_bearing", "world", "wheel_l", "0 0.5 0.423", "0 1 0"),
        l("wheel_r", 630.0, J_WHEEL),
        j("axle", "wheel_l", "wheel_r", "0 -1.2465 0", "0 1 0"),
    )
}

fn toml(k2: f64, c2: f64) -> String {
    format!(
        r#"[model]
name = "driveline"
urdf = "model.urdf"
root = "fixed"
gravity = [0.0, 0.0, 0.0]

[railway.gear_mesh]
pinion_teeth = 16
gear_teeth = 101
normal_module_mm = 6.0
normal_pressure_angle_deg = 20.0
helix_angle_deg = 15.0
face_width_mm = 70.0
mean_mesh_stiffness_n_per_m = 1.42e9
double_to_single_stiffness_ratio = 1.0
stiffness_harmonics = 0
helical_face_averaging = true
mesh_damping_ratio = 0.05
pinion_inertia_kg_m2 = 1.0e-7
gear_inertia_kg_m2 = 48.0
transmission_error_um = []
transmission_error_phase_deg = []
transmission_error_reference_force_n = 0.0
backlash_um = 0.0
efficiency = 0.98
efficiency_power_scale_w = 100.0

[elements.coupling]
type = "shaft_coupling"
joint1 = "rotor_bearing"
joint2 = "pinion_bearing"
stiffness = {KC}
damping = {CC}

[elements.mesh]
type = "gear_mesh"
pinion_joint = "pinion_bearing"
gear_joint = "gear_bearing"
helix_sign = 1.0

[elements.axle]
type = "joint_spring"
joint = "axle"
stiffness = {k2}
damping = {c2}
preload = 0.0

[scenario]
duration = 1.0
dt = 1.0e-5
output_rate_hz = 1000.0
display_rate_hz = 10.0
equilibrium = false
seed = 1
"#
    )
}

/// Drive-line matrices of the linearized rig in the paper's coordinates.
struct Derived {
    /// Chain stiffness/damping/mass in (θ_m = φ_rotor/N, φ₁, φ₂).
    k3: Matrix3<f64>,
    c3: Matrix3<f64>,
    m3: Matrix3<f64>,
    /// Eq. 8 form in (θ₁ = θ_m − φ₁, θ₂ = φ₁ − φ₂), rows times J₁, J₂.
    k8: Matrix2<f64>,
    c8: Matrix2<f64>,
}

fn derive(k2: f64, c2: f64) -> (Derived, f64, f64) {
    let gm = emvib::drivetrain::GearMesh::new(&emvib::drivetrain::GearMeshSpec {
        double_to_single_stiffness_ratio: 1.0,
        transmission_error_um: vec![],
        transmission_error_phase_deg: vec![],
        ..emvib::drivetrain::GearMeshSpec::metro_default()
    })
    .unwrap();
    let g = gm.geometry();
    let path = common::write_model("metro_eq8", &urdf(g.centre_distance), &toml(k2, c2));
    let model = Arc::new(emvib::model::load(&path, &[]).unwrap());
    // Only linearized (no step check: the light pinion makes one mode very fast).
    let mut w = emvib::world::World::new(model.clone()).unwrap();
    let lm = linearize(&mut w, &[], &[]).unwrap();
    assert_eq!(w.ndofs, 4);
    // Full-space matrices (no loops: q = T z with T a permutation).
    let t = &lm.t;
    let kf = t * &lm.k * t.transpose();
    let cf = t * &lm.c * t.transpose();
    let mf = t * &lm.m * t.transpose();
    let dof = |n: &str| w.joint_dof(model.resolve_joint(n, "test").unwrap());
    let (ir, ip, i1, i12) = (
        dof("rotor_bearing"),
        dof("pinion_bearing"),
        dof("gear_bearing"),
        dof("axle"),
    );
    // q = P x, x = (φ_r, φ_p, φ₁, φ₂) absolute angles in the driving sense.
    let mut p = DMatrix::zeros(4, 4);
    p[(ir, 0)] = 1.0;
    p[(ip, 1)] = 1.0;
    p[(i1, 2)] = 1.0;
    p[(i12, 2)] = -1.0;
    p[(i12, 3)] = 1.0;
    let kx = p.transpose() * &kf * &p;
    let cx = p.transpose() * &cf * &p;
    let mx = p.transpose() * &mf * &p;
    // Static (Guyan) condensation of the pinion, rotor referred to the axle
    // (φ_r = N θ_m): x = G y, y = (θ_m, φ₁, φ₂).
    let n = g.base_radius_gear / g.base_radius_pinion;
    let kpp = kx[(1, 1)];
    let mut gmat = DMatrix::zeros(4, 3);
    gmat[(0, 0)] = n;
    gmat[(2, 1)] = 1.0;
    gmat[(3, 2)] = 1.0;
    gmat[(1, 0)] = -kx[(1, 0)] * n / kpp;
    gmat[(1, 1)] = -kx[(1, 2)] / kpp;
    gmat[(1, 2)] = -kx[(1, 3)] / kpp;
    let to3 = |a: DMatrix<f64>| Matrix3::from_fn(|i, j| a[(i, j)]);
    let k3 = to3(gmat.transpose() * &kx * &gmat);
    let c3 = to3(gmat.transpose() * &cx * &gmat);
    let m3 = to3(gmat.transpose() * &mx * &gmat);
    // θ = S y, y = S_r θ (+ rigid rotation, which neither K nor C loads).
    let s = rapier3d_f64::na::Matrix2x3::new(1.0, -1.0, 0.0, 0.0, 1.0, -1.0);
    let sr = rapier3d_f64::na::Matrix3x2::new(1.0, 1.0, 0.0, 1.0, 0.0, 0.0);
    let minv = m3.try_inverse().unwrap();
    let jd = Matrix2::new(m3[(1, 1)], 0.0, 0.0, m3[(2, 2)]);
    let k8 = jd * (s * minv * k3 * sr);
    let c8 = jd * (s * minv * c3 * sr);
    // By hand from the element laws: k₁ = coupling and mesh in series,
    // referred to the axle; the mesh torsional stiffness about the gear is
    // k̄ r_bg².
    let k1_hand = 1.0 / (1.0 / (KC * n * n) + 1.0 / (1.42e9 * g.base_radius_gear.powi(2)));
    (Derived { k3, c3, m3, k8, c8 }, k1_hand, n)
}

#[test]
fn drive_line_matrices_match_eq8() {
    let (k2, c2) = (5.7e6, 230.0);
    let (d, k1, n) = derive(k2, c2);
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
    // Chain: [k₁ −k₁ 0; −k₁ k₁+k₂ −k₂; 0 −k₂ k₂].
    let kc = Matrix3::new(k1, -k1, 0.0, -k1, k1 + k2, -k2, 0.0, -k2, k2);
    for i in 0..3 {
        for j in 0..3 {
            let e = (d.k3[(i, j)] - kc[(i, j)]).abs() / k1.max(k2);
            assert!(e < 1e-4, "K[{i}{j}] {} vs {}", d.k3[(i, j)], kc[(i, j)]);
        }
    }
    // Masses: J = N² J_rotor (+ the light pinion), J₁ = J₂ = the wheel halves.
    let (jm, j1, j2) = (d.m3[(0, 0)], d.m3[(1, 1)], d.m3[(2, 2)]);
    assert!(rel(jm, n * n * 6.04) < 1e-3 && rel(j1, J_WHEEL) < 1e-3 && rel(j2, J_WHEEL) < 1e-9);
    assert!(d.m3[(0, 1)].abs() < 1e-3 * jm);
    // Eq. 8: K = [k −k₂; −k₁ 2k₂], k = k₁ (1 + J₁/J); C likewise with
    // c₁ the condensed coupling/mesh damping and c₂ the axle's.
    let k = k1 * (1.0 + j1 / jm);
    let k8 = Matrix2::new(k, -k2, -k1, 2.0 * k2);
    let c1 = d.c3[(0, 0)];
    let c8 = Matrix2::new(c1 * (1.0 + j1 / jm), -c2, -c1, 2.0 * c2);
    let rows = |m: &Matrix2<f64>| {
        format!(
            "[[{:.6e}, {:.6e}], [{:.6e}, {:.6e}]]",
            m[(0, 0)],
            m[(0, 1)],
            m[(1, 0)],
            m[(1, 1)]
        )
    };
    eprintln!(
        "k1 = {k1:.4e} N m/rad (model {:.4e}), k2 = {k2:.3e}, J = {jm:.2}, J1 = {j1:.2} kg m2\nK8 model {}\nK8 eq. 8 {}\nC8 model {}\nC8 eq. 8 {}",
        d.k3[(0, 0)],
        rows(&d.k8),
        rows(&k8),
        rows(&d.c8),
        rows(&c8)
    );
    for i in 0..2 {
        for j in 0..2 {
            assert!((d.k8[(i, j)] - k8[(i, j)]).abs() < 1e-4 * k, "K8[{i}{j}]");
            assert!(
                (d.c8[(i, j)] - c8[(i, j)]).abs() < 1e-4 * c8[(0, 0)].abs(),
                "C8[{i}{j}]"
            );
        }
    }
    // k₁ ≠ k₂: eq. 8 is not symmetric (off-diagonals −k₂ and −k₁).
    let asym = (d.k8[(0, 1)] - d.k8[(1, 0)]).abs() / k;
    assert!((asym - (k1 - k2).abs() / k).abs() < 1e-4);
    assert!(asym > 0.05);
    // k₂ = k₁ and c₂ = c₁: symmetric.
    let (e, _, _) = derive(d.k3[(0, 0)], c1);
    let asym_k = (e.k8[(0, 1)] - e.k8[(1, 0)]).abs() / e.k8[(0, 0)];
    let asym_c = (e.c8[(0, 1)] - e.c8[(1, 0)]).abs() / e.c8[(0, 0)];
    eprintln!("asymmetry: k1 != k2 {asym:.3}; k1 = k2 {asym_k:.1e}, c1 = c2 {asym_c:.1e}");
    assert!(asym_k < 1e-6 && asym_c < 1e-6);
}

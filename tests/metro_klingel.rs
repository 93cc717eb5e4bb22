//! A free wheelset on straight track with an initial lateral offset follows Klingel's kinematic oscillation, wavelength 2π√(r₀ b/λ), within 5 % (multibody, wheel_rail contact element, quasi-static creep at low speed); exactly, it follows 2π√(r₀ b (1 + κ)/λ) with κ = λ r₀/b + λ tan δ₀, the wheelset roll rate's share of the lateral creepage that Klingel's formula leaves out.

mod common;

use emvib::world::BodyDyn;
use std::sync::Arc;

/// Link frame at rail level under the axle centre; centre of mass on the
/// axle, which the URDF lowers by `dz` (the static Hertz approach) so that
/// the equilibrium solve starts in contact.
fn urdf(dz: f64) -> String {
    format!(
        r#"<robot name="wheelset">
  <link name="ws"><inertial><origin xyz="0 0 {z}" rpy="0 0 0"/><mass value="1400"/>
    <inertia ixx="800" ixy="0" ixz="0" iyy="100" iyz="0" izz="800"/></inertial></link>
</robot>"#,
        z = 0.423 - dz
    )
}

/// Rigid wheelset (one body, two wheel_rail elements) rolling at
/// `speed_kmh` on cones of conicity `lambda` (contact angle atan λ).
fn toml(speed_kmh: f64, lambda: f64) -> String {
    let d0 = lambda.atan();
    format!(
        r#"[model]
name = "wheelset"
urdf = "model.urdf"
root = "floating"
gravity = [0.0, 0.0, -9.81]

[railway]
initial_speed_kmh = {speed_kmh}

[railway.contact]
friction_coefficient = 0.35
saturation = "shen_hedrick_elkins"
creep_regularisation_speed_m_s = 0.5
hunt_crossley_damping_s_per_m = 1.5

[railway.contact.hertz]
wheel_rolling_radius_m = 0.423
contact_angle_rad = {d0}
wheel_transverse_curvature_per_m = 0.0
rail_crown_radius_m = 0.3
youngs_modulus_pa = 210e9
poisson_ratio = 0.3

[railway.wheel_profile]
wheel_diameter_mm = 846.0
contact_half_distance_m = 0.7465
equivalent_conicity = {lambda}
nominal_contact_angle_rad = {d0}
contact_angle_parameter = 0.0
flangeway_clearance_m = 0.009
flange_stiffness_n_per_m = 3.0e7

[railway.track]
enabled = false
spectrum = "german_low_interference"
wavelength_min_m = 1.0
wavelength_max_m = 120.0
components = 10

[elements.left]
type = "wheel_rail"
wheel = "ws"
centre = [0.0, 0.7465, 0.423]
side = "left"

[elements.right]
type = "wheel_rail"
wheel = "ws"
centre = [0.0, -0.7465, 0.423]
side = "right"

[scenario]
duration = 5.0
dt = 1.0e-4
output_rate_hz = 100.0
display_rate_hz = 10.0
equilibrium = true
seed = 1
"#
    )
}

/// Wavelength [m] of the free wheelset's lateral oscillation at 18 km/h
/// for conicity `lambda`, from the zero crossings of y against the distance
/// run (initial offset 2 mm with the matching roll λ y₀/b).
fn simulated_wavelength(lambda: f64) -> f64 {
    let v_kmh = 18.0;
    let v = v_kmh / 3.6;
    let d0 = lambda.atan();
    let hertz = emvib::rail::HertzContact::new(&emvib::rail::HertzSpec {
        contact_angle_rad: d0,
        ..emvib::rail::HertzSpec::metro_default()
    })
    .unwrap();
    let dz = hertz.penetration(0.5 * 1400.0 * 9.81 / d0.cos()) / d0.cos();
    let toml = toml(v_kmh, lambda).replace("0.423]", &format!("{}]", 0.423 - dz));
    let path = common::write_model("metro_klingel", &urdf(dz), &toml);
    let model = Arc::new(emvib::model::load(&path, &[]).unwrap());
    let (mut w, eq, _) = emvib::sim::prepare(model, true).unwrap();
    assert!(eq.unwrap().converged);
    let b = 1;
    assert!(matches!(w.dynamics[b], BodyDyn::Free { .. }));
    let (r0, bb) = (0.423, 0.7465);
    let y0 = 2e-3;
    let off = w.body_dof(b).unwrap();
    let mut dq = vec![0.0; w.ndofs];
    dq[off + 1] = y0;
    dq[off + 3] = lambda * y0 / bb;
    w.displace(&dq);
    let expect = emvib::rail::klingel_wavelength(r0, bb, lambda);
    // Run about 2.6 wavelengths.
    let n = (2.6 * expect / v / w.dt) as usize;
    let (mut xs, mut ys) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut amp: f64 = 0.0;
    for _ in 0..n {
        w.step().unwrap();
        let p = w.body_states()[b].pose.translation;
        xs.push(p.x);
        ys.push(p.y);
        amp = amp.max(p.y.abs());
    }
    let up = common::up_crossings(&xs, &ys);
    let neg: Vec<f64> = ys.iter().map(|y| -y).collect();
    let down = common::up_crossings(&xs, &neg);
    let mut cross: Vec<f64> = up.iter().chain(&down).copied().collect();
    cross.sort_by(f64::total_cmp);
    assert!(cross.len() >= 4, "only {} zero crossings", cross.len());
    // Use an even number of half periods (whole periods).
    let m = if cross.len() % 2 == 1 {
        cross.len()
    } else {
        cross.len() - 1
    };
    let wavelength = 2.0 * (cross[m - 1] - cross[0]) / (m - 1) as f64;
    // The motion stays a small oscillation (no flange contact).
    assert!(amp < 9e-3, "peak |y| {amp}");
    wavelength
}

#[test]
fn free_wheelset_kinematic_wavelength() {
    let (r0, b) = (0.423, 0.7465);
    for lambda in [0.05, 0.15] {
        let sim = simulated_wavelength(lambda);
        let klingel = emvib::rail::klingel_wavelength(r0, b, lambda);
        let kappa = lambda * r0 / b + lambda * lambda.atan().tan();
        let with_roll = klingel * (1.0 + kappa).sqrt();
        eprintln!(
            "conicity {lambda}: simulated {sim:.3} m; Klingel {klingel:.3} m ({:+.2} %); with the roll-rate creepage {with_roll:.3} m ({:+.2} %)",
            100.0 * (sim / klingel - 1.0),
            100.0 * (sim / with_roll - 1.0)
        );
        assert!((sim / with_roll - 1.0).abs() < 5e-3);
        if lambda < 0.1 {
            assert!((sim / klingel - 1.0).abs() < 0.05);
        }
    }
}

//! The six-by-six in-wheel-motor vehicle (Liu et al. 2024): the closed
//! MacPherson loop follows the camber/toe curve solved by hand from the hard
//! points (statically and in a road run, where the rapier loop joints keep
//! the gap below 1e-6 m); the three joint layouts share one linear model;
//! the prescribed-rotor transmissibility agrees with a time-domain H1
//! estimate; road-run statistics are deterministic for a seed and grow with
//! speed and road class.

mod common;
use common::*;
use emvib::math::*;
use emvib::world::World;
use std::sync::Arc;

fn load(model: &str, sets: &[&str]) -> Arc<emvib::model::Model> {
    let s: Vec<String> = sets.iter().map(|x| x.to_string()).collect();
    Arc::new(emvib::model::load(&repo(model), &s).unwrap())
}

/// Hard points of the front-left corner, written out from the geometry in
/// models/six_by_six.md (independent of the URDF generator).
struct Corner {
    p: DVec3,
    b0: DVec3,
    d0: DVec3,
    t: DVec3,
    w0: DVec3,
    a0: DVec3,
}

fn front_left() -> Corner {
    let (caster, kpi, camber) = (3f64.to_radians(), 7f64.to_radians(), 5f64.to_radians());
    let b0 = DVec3::new(1.5, 0.80, 0.25);
    let d0 = DVec3::new(-caster.tan(), -kpi.tan(), 1.0).normalize();
    Corner {
        p: DVec3::new(1.5, 0.35, 0.25),
        b0,
        d0,
        t: b0 + 0.80 * d0,
        w0: DVec3::new(1.5, 0.95, 0.55 * camber.cos()),
        a0: DVec3::new(0.0, camber.cos(), -camber.sin()),
    }
}

/// The MacPherson loop solved by hand for arm angle θ (body frame): the
/// ball joint turns about the pivot axis x; the strut axis runs from the
/// ball joint to the top mount; the top mount locks the strut's rotation
/// about its own axis, so the knuckle turns by the smallest rotation taking
/// the design axis onto the new one (its rotation vector is ⊥ the axis).
/// Returns the wheel centre and the spin axis.
fn hand(c: &Corner, theta: f64) -> (DVec3, DVec3) {
    let b = c.p + DQuat::from_rotation_x(theta) * (c.b0 - c.p);
    let d1 = (c.t - b).normalize();
    let r = DQuat::from_rotation_arc(c.d0, d1);
    (b + r * (c.w0 - c.b0), r * c.a0)
}

/// Camber (top outward positive) and toe-in of a left wheel from its spin axis.
fn camber_toe(a: DVec3) -> (f64, f64) {
    ((-a.z).asin(), a.x.atan2(a.y))
}

/// Wheel centre and spin axis of the front-left stator in the body frame.
fn measured(w: &World) -> (DVec3, DVec3) {
    let m = &w.model;
    let lf = m.link("fl_stator").unwrap();
    let st = w.body_states();
    let x_w = st[lf.body].pose * lf.x_body_link;
    let lb = m.link("body").unwrap();
    let inv = (st[lb.body].pose * lb.x_body_link).inverse();
    (
        tp(&inv, x_w.translation),
        inv.rotation * (x_w.rotation * DVec3::Y),
    )
}

fn arm_joint(w: &World) -> usize {
    w.model.resolve_joint("fl_arm_pivot", "test").unwrap()
}

/// Moves the arm to θ and closes the loops with the arm held (Gauss–Newton,
/// minimum-norm steps on the other coordinates).
fn pose_at(w: &mut World, theta: f64) {
    let j = arm_joint(w);
    let k = w.joint_dof(j);
    let mut dq = vec![0.0; w.ndofs];
    dq[k] = theta - w.joint_states()[j].q[0];
    w.displace(&dq);
    for _ in 0..30 {
        let e = w.constraint_errors();
        if e.iter().all(|v| v.abs() < 1e-13) {
            break;
        }
        let mut g = w.constraint_jacobian();
        g.column_mut(k).fill(0.0);
        let rhs = -rapier3d_f64::na::DVector::from_vec(e);
        let step = g.svd(true, true).solve(&rhs, 1e-12).unwrap();
        w.displace(step.as_slice());
    }
}

#[test]
fn macpherson_kinematics_follow_the_hard_points() {
    // Body welded: only the suspension moves.
    let m = load("models/six_by_six.toml", &["model.root=fixed"]);
    let mut w = World::new(m).unwrap();
    let c = front_left();
    let (w_design, _) = hand(&c, 0.0);
    let mut worst_p: f64 = 0.0;
    let mut worst_a: f64 = 0.0;
    println!("  travel [mm]  camber [deg]  toe-in [deg]  strut length change [mm]");
    for i in -6..=6 {
        let theta = 0.025 * i as f64;
        pose_at(&mut w, theta);
        let e = w
            .constraint_errors()
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(e < 1e-12, "loop not closed at θ = {theta}: {e}");
        let (wc, a) = measured(&w);
        let (wh, ah) = hand(&c, theta);
        worst_p = worst_p.max((wc - wh).length());
        worst_a = worst_a.max((a - ah).length());
        let (cam, toe) = camber_toe(ah);
        let b = c.p + DQuat::from_rotation_x(theta) * (c.b0 - c.p);
        println!(
            "  {:+9.2}  {:+10.4}  {:+10.4}  {:+10.2}",
            1e3 * (wh.z - w_design.z),
            cam.to_degrees(),
            toe.to_degrees(),
            1e3 * ((c.t - b).length() - 0.80)
        );
    }
    println!(
        "largest deviation from the hand solution: centre {worst_p:.2e} m, spin axis {worst_a:.2e}"
    );
    assert!(worst_p < 1e-9 && worst_a < 1e-9);
    // The design pose has the published angles.
    let (cam, _) = camber_toe(c.a0);
    assert!((cam.to_degrees() - 5.0).abs() < 1e-12);
}

#[test]
fn road_run_keeps_the_loops_closed_on_the_hand_curve() {
    // 10 s on the class C road at 30 m/s (the Table 9 scenario).
    let m = load("models/six_by_six_road_c30.toml", &[]);
    let (mut w, _, _) = emvib::sim::prepare(m, true).unwrap();
    let c = front_left();
    let j = arm_joint(&w);
    let (mut gap_lin, mut gap_ang, mut dev, mut dev_a): (f64, f64, f64, f64) = (0.0, 0.0, 0.0, 0.0);
    let (mut zmin, mut zmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let n = (w.model.desc.scenario.duration / w.dt).round() as usize;
    for _ in 0..n {
        w.step().unwrap();
        let e = w.constraint_errors();
        let mut k = 0;
        for l in &w.loops {
            for bit in 0..6 {
                if l.locked & (1 << bit) != 0 {
                    if bit < 3 {
                        gap_lin = gap_lin.max(e[k].abs());
                    } else {
                        gap_ang = gap_ang.max(e[k].abs());
                    }
                    k += 1;
                }
            }
        }
        let theta = w.joint_states()[j].q[0];
        let (wc, a) = measured(&w);
        let (wh, ah) = hand(&c, theta);
        dev = dev.max((wc - wh).length());
        dev_a = dev_a.max((a - ah).length());
        zmin = zmin.min(wh.z);
        zmax = zmax.max(wh.z);
    }
    println!(
        "{:.1} s: largest loop gap {gap_lin:.2e} m, {gap_ang:.2e} rad; wheel travel range {:.1} mm; largest deviation from the hand curve {dev:.2e} m (centre), {dev_a:.2e} (spin axis)",
        w.t,
        1e3 * (zmax - zmin)
    );
    assert!(zmax - zmin > 0.01, "the road must move the suspension");
    assert!(gap_lin < 1e-6, "loop gap {gap_lin} m");
    assert!(gap_ang < 1e-5, "loop gap {gap_ang} rad");
    assert!(dev < 2e-6, "deviation from the hand curve {dev} m");
    assert!(
        dev_a < 1e-5,
        "spin-axis deviation from the hand curve {dev_a}"
    );
}

#[test]
fn joint_layouts_share_the_linear_model() {
    let modes = |model: &str| -> Vec<f64> {
        let (mut w, _, _) = emvib::sim::prepare(load(model, &[]), true).unwrap();
        let lm = emvib::linear::linearize(&mut w, &[], &[]).unwrap();
        assert_eq!(lm.ncoords(), 84, "{model}");
        emvib::linear::modal::modal(&w, &lm)
            .modes
            .iter()
            .map(|m| m.frequency_hz)
            .collect()
    };
    let a = modes("models/six_by_six.toml");
    for other in [
        "models/six_by_six_tree.toml",
        "models/six_by_six_maximal.toml",
    ] {
        let b = modes(other);
        assert_eq!(a.len(), b.len());
        let worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs() / x)
            .fold(0.0f64, f64::max);
        println!(
            "{other}: {} modes, largest relative frequency difference {worst:.1e}",
            b.len()
        );
        assert!(worst < 1e-6);
    }
}

#[test]
fn rotor_transmissibility_matches_time_domain_h1() {
    // 10 µm RMS rotor displacement: the multisine has the same displacement
    // on every line from 1 to 100 Hz, so the high lines shake the knuckle
    // hard (20 g RMS at 1 mm RMS) while the body answers the low lines with
    // accelerations 30–60 dB smaller; intermodulation from the suspension's
    // geometric nonlinearity then lands on those lines (up to 4 dB at 1 mm,
    // 1 dB at 0.1 mm, 0.4 dB at 10 µm RMS; models/six_by_six.md). Sine
    // dwells at millimetre amplitudes are in
    // examples/six_by_six_transmissibility.rs. dt = 1e-4 s, the model's step.
    let m = load("models/six_by_six.toml", &[]);
    let outs: Vec<String> = [
        "acc_rr.z",
        "acc_rf.z",
        "acc_lr.z",
        "acc_lf.z",
        "acc_centroid.z",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    // Both kinds of input: the rotor's other five DOF held, and free. With
    // the rotor free, its tilt couples the lightly damped rim modes (roll
    // 20.5 Hz, ζ = 0.024) into the body; there the integrator's first-order
    // damping error is 1.07 dB at dt = 1e-4 s and 0.52 dB at 5e-5 s
    // (measured; a road input shows the same at the 50 Hz rim modes: 1.89 and
    // 0.99 dB), so the free case runs at 5e-5 s.
    let fine = load("models/six_by_six.toml", &["scenario.dt=5e-5"]);
    for (input, m) in [("rr_rotor_z", m.clone()), ("rr_rotor_z_free", fine)] {
        let r = emvib::linear::verify::verify_at(m, input, &outs, 1.0, 100.0, 8.0, 5, Some(1e-5))
            .unwrap();
        for (o, (d, f, n)) in r.outputs.iter().zip(&r.worst) {
            println!(
                "{input} → {o}: largest |ΔdB| {d:.3} at {f:.2} Hz over {n} coherent frequencies"
            );
            assert!(*n > 200, "too few coherent frequencies ({n})");
            assert!(*d < 1.0, "{o}: {d} dB at {f} Hz");
        }
    }
}

#[test]
fn prescribed_rotor_decouples_its_rim_and_tyre() {
    // With the rotor's motion prescribed, the rim hangs between the rotor and
    // the ground: nothing in that branch reaches the body, so anchoring the
    // tyre harder ("that tyre fixed to the ground") changes nothing. The
    // branch's damping does not move the static pose, so the comparison is
    // exact.
    let frf = |sets: &[&str]| {
        let (mut w, _, _) =
            emvib::sim::prepare(load("models/six_by_six.toml", sets), true).unwrap();
        let outs = vec!["acc_centroid.z".to_string(), "acc_rr.z".to_string()];
        let lm = emvib::linear::linearize(&mut w, &["rr_rotor_z".to_string()], &outs).unwrap();
        emvib::linear::frf::frf_fast(
            &lm,
            "rr_rotor_z",
            &emvib::linear::frf::log_grid(0.1, 100.0, 60),
        )
    };
    let a = frf(&[]);
    let b = frf(&[
        "elements.rr_tyre.radial_damping=2e5",
        "elements.rr_tyre.lateral_damping=2e5",
        "elements.rr_tyre.circumferential_damping=2e5",
        "elements.rr_mr1.damping=[8e4, 4e4, 8e4]",
        "elements.rr_mr2.damping=[8e4, 4e4, 8e4]",
    ]);
    let mut worst: f64 = 0.0;
    for o in 0..2 {
        for (x, y) in a.h[o].iter().zip(&b.h[o]) {
            worst = worst.max((x - y).norm() / x.norm());
        }
    }
    println!("largest relative FRF change with the rim branch damped 1000×: {worst:.1e}");
    assert!(worst < 1e-7);
}

#[test]
fn road_statistics_are_deterministic_and_grow_with_speed_and_class() {
    let pts = [
        "acc_rr.z",
        "acc_rf.z",
        "acc_lr.z",
        "acc_lf.z",
        "acc_centroid.z",
    ];
    let chans: Vec<String> = pts.iter().map(|s| s.to_string()).collect();
    let run = |model: &str, sets: &[&str]| {
        emvib::sim::ride::ride(load(model, sets), &chans, 0.0, true).unwrap()
    };
    let a = run(
        "models/six_by_six_road_c30.toml",
        &["scenario.duration=1.0"],
    );
    let b = run(
        "models/six_by_six_road_c30.toml",
        &["scenario.duration=1.0"],
    );
    let c = run(
        "models/six_by_six_road_c30.toml",
        &["scenario.duration=1.0", "road.profile.seed=2"],
    );
    for ((x, y), z) in a.channels.iter().zip(&b.channels).zip(&c.channels) {
        assert_eq!(x.rms.to_bits(), y.rms.to_bits(), "{}", x.name);
        assert_eq!(x.peak.to_bits(), y.peak.to_bits(), "{}", x.name);
        assert_ne!(x.rms, z.rms, "another seed gives another road");
    }
    let d = "scenario.duration=3.0";
    let c10 = run("models/six_by_six_road_c10.toml", &[d]);
    let c30 = run("models/six_by_six_road_c30.toml", &[d]);
    let e10 = run("models/six_by_six_road_e10.toml", &[d]);
    for k in 0..pts.len() {
        let (x, y, z) = (&c10.channels[k], &c30.channels[k], &e10.channels[k]);
        println!(
            "{:<16} RMS C10 {:.3} C30 {:.3} E10 {:.3}; peak {:.3} {:.3} {:.3} m/s²",
            x.name, x.rms, y.rms, z.rms, x.peak, y.peak, z.peak
        );
        assert!(y.rms > x.rms && z.rms > x.rms, "{}", x.name);
        assert!(y.peak > x.peak && z.peak > x.peak, "{}", x.name);
        // The class step (4× the roughness amplitude) outweighs the speed step.
        assert!(z.rms / x.rms > y.rms / x.rms, "{}", x.name);
    }
    // The body centre of mass moves least of the five points.
    for r in [&c10, &c30, &e10] {
        let cen = r.channels[4].rms;
        assert!(r.channels[..4].iter().all(|c| c.rms > cen));
    }
}

#[test]
fn paper_input_holds_the_rim() {
    // The paper's transmissibility input (§4.1.2, `*_rotor_z_tyre_fixed`):
    // the rotor centre driven vertically, its other five DOF free, and the
    // excited rim held ("the corresponding tire fixed to the ground"): the
    // rim's six DOF leave the linear model.
    let lin = |input: &str| {
        let (mut w, _, _) = emvib::sim::prepare(load("models/six_by_six.toml", &[]), true).unwrap();
        let outs = vec!["acc_rf.z".to_string()];
        emvib::linear::linearize(&mut w, &[input.to_string()], &outs).unwrap()
    };
    let free = lin("fr_rotor_z_free");
    let fixed = lin("fr_rotor_z_tyre_fixed");
    assert_eq!(fixed.ncoords() + 6, free.ncoords());
}

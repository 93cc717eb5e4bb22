//! URDF conventions: joint origin rpy, axis in the joint frame and rotated,
//! offset inertial frames give hand-computed world positions and the
//! hand-computed mass matrix of a small chain.

mod common;
use common::*;
use std::sync::Arc;

type V = [f64; 3];
type M3 = [[f64; 3]; 3];

fn mm(a: &M3, b: &M3) -> M3 {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                r[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    r
}
fn mv(a: &M3, v: V) -> V {
    [0, 1, 2].map(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}
fn tr(a: &M3) -> M3 {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = a[j][i];
        }
    }
    r
}
fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: V) -> V {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}
/// R = Rz(y) Ry(p) Rx(r), written out.
fn rpy(r: f64, p: f64, y: f64) -> M3 {
    let rx = [
        [1.0, 0.0, 0.0],
        [0.0, r.cos(), -r.sin()],
        [0.0, r.sin(), r.cos()],
    ];
    let ry = [
        [p.cos(), 0.0, p.sin()],
        [0.0, 1.0, 0.0],
        [-p.sin(), 0.0, p.cos()],
    ];
    let rz = [
        [y.cos(), -y.sin(), 0.0],
        [y.sin(), y.cos(), 0.0],
        [0.0, 0.0, 1.0],
    ];
    mm(&rz, &mm(&ry, &rx))
}

struct Hand {
    c1: V,
    c2: V,
    o1: V,
    a1: V,
    a2: V,
    i1: M3,
    i2: M3,
}

fn hand() -> Hand {
    // Link 1 frame = joint 1 frame.
    let r1 = rpy(0.2, 0.4, -0.6);
    let o1 = [0.1, -0.3, 1.0];
    let c1 = add(o1, mv(&r1, [0.2, 0.1, -0.05]));
    let a1 = mv(&r1, norm([0.3, 1.0, 0.2]));
    let r2 = mm(&r1, &rpy(-0.3, 0.1, 0.7));
    let o2 = add(o1, mv(&r1, [0.5, 0.2, -0.1]));
    let c2 = add(o2, mv(&r2, [0.05, -0.1, 0.2]));
    let a2 = mv(&r2, norm([1.0, -0.5, 0.3]));
    let ri1 = mm(&r1, &rpy(0.3, -0.2, 0.5));
    let i1_local = [
        [0.05, 0.004, -0.002],
        [0.004, 0.08, 0.003],
        [-0.002, 0.003, 0.1],
    ];
    let i1 = mm(&ri1, &mm(&i1_local, &tr(&ri1)));
    let ri2 = mm(&r2, &rpy(-0.4, 0.1, 0.2));
    let i2_local = [[0.02, 0.0, 0.0], [0.0, 0.03, 0.0], [0.0, 0.0, 0.04]];
    let i2 = mm(&ri2, &mm(&i2_local, &tr(&ri2)));
    Hand {
        c1,
        c2,
        o1,
        a1,
        a2,
        i1,
        i2,
    }
}

/// The shipped reference model, at its URDF pose.
fn world() -> emvib::world::World {
    let model = Arc::new(emvib::model::load(&repo("models/rotated_chain.toml"), &[]).unwrap());
    emvib::world::World::new(model).unwrap()
}

#[test]
fn world_positions_of_centres_of_mass() {
    let w = world();
    let h = hand();
    let s = w.body_states();
    for (b, c) in [(1, h.c1), (2, h.c2)] {
        let p = s[b].pose.translation;
        let e = ((p.x - c[0]).powi(2) + (p.y - c[1]).powi(2) + (p.z - c[2]).powi(2)).sqrt();
        println!("body {b}: {p:?} vs {c:?} (error {e:.1e})");
        assert!(e < 1e-12);
    }
}

#[test]
fn moved_joints_give_hand_computed_positions() {
    let mut w = world();
    let h = hand();
    let (th, d) = (0.7, 0.15);
    w.displace(&[th, d]);
    // Rodrigues rotation about a1 through o1.
    let rot = |v: V| -> V {
        let k = h.a1;
        let c = th.cos();
        let s = th.sin();
        let kxv = cross(k, v);
        let kdv = dot(k, v);
        [0, 1, 2].map(|i| v[i] * c + kxv[i] * s + k[i] * kdv * (1.0 - c))
    };
    let c1 = add(h.o1, rot(sub(h.c1, h.o1)));
    let c2 = add(
        h.o1,
        rot(sub(
            add(h.c2, [h.a2[0] * d, h.a2[1] * d, h.a2[2] * d]),
            h.o1,
        )),
    );
    for (b, c) in [(1, c1), (2, c2)] {
        let p = w.body_states()[b].pose.translation;
        let e = ((p.x - c[0]).powi(2) + (p.y - c[1]).powi(2) + (p.z - c[2]).powi(2)).sqrt();
        assert!(e < 1e-12, "body {b} off by {e}");
    }
    // Joint coordinates read back.
    assert!((w.joint_states()[0].q[0] - th).abs() < 1e-12);
    assert!((w.joint_states()[1].q[0] - d).abs() < 1e-12);
}

#[test]
fn mass_matrix_equals_hand_computed() {
    let w = world();
    let h = hand();
    let m = w.mass_matrix();
    let (m1, m2) = (3.0, 2.0);
    let v11 = cross(h.a1, sub(h.c1, h.o1));
    let v21 = cross(h.a1, sub(h.c2, h.o1));
    let m11 = m1 * dot(v11, v11)
        + dot(h.a1, mv(&h.i1, h.a1))
        + m2 * dot(v21, v21)
        + dot(h.a1, mv(&h.i2, h.a1));
    let m12 = m2 * dot(v21, h.a2);
    let m22 = m2;
    println!("M = {m}; hand: [{m11}, {m12}; {m12}, {m22}]");
    assert!((m[(0, 0)] - m11).abs() < 1e-12 * m11);
    assert!((m[(0, 1)] - m12).abs() < 1e-12 && (m[(1, 0)] - m12).abs() < 1e-12);
    assert!((m[(1, 1)] - m22).abs() < 1e-12);
}

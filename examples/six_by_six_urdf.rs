//! Writes the URDF of the six-by-six in-wheel-motor vehicle from its hard
//! points (documented in `models/six_by_six.md`):
//!
//! Coordinates: x forward, y left, z up, origin on the ground under the body
//! centre of mass (the middle axle); the body link frame is the world frame
//! at the URDF pose. Per corner (left side; the right side mirrors y):
//! wheel centre `W = (x_a, 0.95, R cos γ)` with R = 0.55 m and camber γ = 5°
//! (top of the wheel outward), so that the lowest point of the cambered wheel
//! `C = W − R (0, sin γ, cos γ)` touches the ground; lower ball joint
//! `B = (x_a, 0.80, 0.25)`; lower control arm pivot `P = (x_a, 0.35, 0.25)`
//! with its revolute axis along x; strut (= kingpin) axis `d ∝ (−tan 3°,
//! −tan 7°, 1)` (caster 3°: top rearward; kingpin inclination 7°: top
//! inboard); top mount `T = B + 0.80 d`; lower spring seat `S = B + 0.35 d`.
//!
//! Three variants of the same mechanism (same links, hard points and
//! inertias; the constraint manifold and so the linear model are the same):
//!
//! - default (`urdf/six_by_six.urdf`): the arm pivot (revolute, body → arm)
//!   and the strut slide (prismatic, knuckle → upper strut) are multibody
//!   joints; the knuckle is a free body and each corner's loop is closed by
//!   two loop joints in the description, the ball joint (spherical, arm ↔
//!   knuckle) and the top mount (universal, body ↔ upper strut). Small
//!   multibodies: the body with its six arms (12 DOF) and six knuckles with
//!   their upper struts (7 DOF each).
//! - `--tree` (`urdf/six_by_six_tree.urdf`): also the ball joint is a
//!   multibody joint; one multibody of 36 DOF (body → arm → knuckle → upper
//!   strut per corner), closed only at the top mounts.
//! - `--maximal` (`urdf/six_by_six_maximal.urdf`): every suspension part is a
//!   free body (`floating` joints); all four joints of each corner are loop
//!   joints (maximal coordinates).
//!
//! ```sh
//! cargo run --example six_by_six_urdf > urdf/six_by_six.urdf
//! cargo run --example six_by_six_urdf -- --tree > urdf/six_by_six_tree.urdf
//! cargo run --example six_by_six_urdf -- --maximal > urdf/six_by_six_maximal.urdf
//! ```

use std::fmt::Write;

type V = [f64; 3];

fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn mul(a: V, s: f64) -> V {
    [a[0] * s, a[1] * s, a[2] * s]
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
fn unit(a: V) -> V {
    mul(a, 1.0 / dot(a, a).sqrt())
}

/// Rotation matrix as columns.
type M = [V; 3];

/// `Mᵀ v` (coordinates of world vector v in the frame M).
fn mt_v(m: &M, v: V) -> V {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

/// `Aᵀ B` (frame B relative to frame A), as columns.
fn rel(a: &M, b: &M) -> M {
    [mt_v(a, b[0]), mt_v(a, b[1]), mt_v(a, b[2])]
}

/// URDF rpy of a rotation matrix `R = Rz(yaw) Ry(pitch) Rx(roll)` given by columns.
fn rpy(m: &M) -> V {
    // Row r, column c: m[c][r].
    let r = |row: usize, col: usize| m[col][row];
    let pitch = (-r(2, 0)).clamp(-1.0, 1.0).asin();
    let roll = r(2, 1).atan2(r(2, 2));
    let yaw = r(1, 0).atan2(r(0, 0));
    [roll, pitch, yaw]
}

fn f(v: V) -> String {
    format!("{:.9} {:.9} {:.9}", v[0], v[1], v[2])
}

struct Corner {
    name: &'static str,
    x: f64,
    /// +1 left, −1 right.
    side: f64,
}

const R_TYRE: f64 = 0.55;
const CAMBER_DEG: f64 = 5.0;
const CASTER_DEG: f64 = 3.0;
const KPI_DEG: f64 = 7.0;
const Y_WHEEL: f64 = 0.95;
const Y_BALL: f64 = 0.80;
const Z_BALL: f64 = 0.25;
const Y_PIVOT: f64 = 0.35;
const STRUT_LEN: f64 = 0.80;

fn inertial(out: &mut String, com: V, mass: f64, i: V) {
    let _ = writeln!(
        out,
        "    <inertial><origin xyz=\"{}\"/><mass value=\"{mass}\"/>\n      <inertia ixx=\"{}\" ixy=\"0\" ixz=\"0\" iyy=\"{}\" iyz=\"0\" izz=\"{}\"/></inertial>",
        f(com),
        i[0],
        i[1],
        i[2]
    );
}

fn main() {
    let maximal = std::env::args().any(|a| a == "--maximal");
    let tree = std::env::args().any(|a| a == "--tree");
    let variant = if maximal {
        "maximal"
    } else if tree {
        "tree"
    } else {
        "default"
    };
    let corners = [
        Corner {
            name: "fl",
            x: 1.5,
            side: 1.0,
        },
        Corner {
            name: "fr",
            x: 1.5,
            side: -1.0,
        },
        Corner {
            name: "ml",
            x: 0.0,
            side: 1.0,
        },
        Corner {
            name: "mr",
            x: 0.0,
            side: -1.0,
        },
        Corner {
            name: "rl",
            x: -1.5,
            side: 1.0,
        },
        Corner {
            name: "rr",
            x: -1.5,
            side: -1.0,
        },
    ];
    let g = CAMBER_DEG.to_radians();
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<!-- Six-by-six special wheeled vehicle with MacPherson struts and outer-rotor\n     in-wheel motors (Liu et al., Machines 2024, 12, 624). Generated by\n     the example six_by_six_urdf{}; hard points, masses and\n     inertias are documented in models/six_by_six.md. Body link frame = world\n     frame at the URDF pose (x forward, y left, z up, origin on the ground\n     under the body centre of mass). {} -->",
        if variant == "default" {
            String::new()
        } else {
            format!(" with the {variant} option")
        },
        match variant {
            "maximal" =>
                "Maximal coordinates: every suspension part is a free body; the joints are [loops] in models/six_by_six_maximal.toml.",
            "tree" =>
                "One multibody: arm pivot, ball joint and strut slide are multibody joints; the top mounts are universal loop joints in models/six_by_six_tree.toml.",
            _ =>
                "Arm pivot and strut slide are multibody joints; ball joints and top mounts are loop joints in models/six_by_six.toml.",
        }
    );
    let _ = writeln!(
        s,
        "<robot name=\"six_by_six{}\">",
        if variant == "default" {
            String::new()
        } else {
            format!("_{variant}")
        }
    );
    // Car body: 3505.61 kg (Table 2); uniform box 5.2 × 2.4 × 1.2 m, centre of mass 1.0 m above ground.
    let (lb, wb, hb, mb) = (5.2f64, 2.4f64, 1.2f64, 3505.61f64);
    let _ = writeln!(
        s,
        "  <!-- Car body, 3505.61 kg (Table 2); inertia of a uniform 5.2 x 2.4 x 1.2 m box. -->"
    );
    let _ = writeln!(s, "  <link name=\"body\">");
    inertial(
        &mut s,
        [0.0, 0.0, 1.0],
        mb,
        [
            round3(mb / 12.0 * (wb * wb + hb * hb)),
            round3(mb / 12.0 * (lb * lb + hb * hb)),
            round3(mb / 12.0 * (lb * lb + wb * wb)),
        ],
    );
    let _ = writeln!(
        s,
        "    <visual><origin xyz=\"0 0 1.0\"/><geometry><box size=\"{lb} {wb} {hb}\"/></geometry>\n      <material name=\"body\"><color rgba=\"0.45 0.5 0.35 1\"/></material></visual>\n  </link>"
    );
    let (tc, tk) = (CASTER_DEG.to_radians().tan(), KPI_DEG.to_radians().tan());
    for c in &corners {
        let n = c.name;
        let sd = c.side;
        let w = [c.x, sd * Y_WHEEL, R_TYRE * g.cos()];
        let b = [c.x, sd * Y_BALL, Z_BALL];
        let p = [c.x, sd * Y_PIVOT, Z_BALL];
        let d = unit([-tc, -sd * tk, 1.0]);
        let t = add(b, mul(d, STRUT_LEN));
        // Knuckle frame: z along the strut axis, x forward (⊥ d), y = z × x.
        let xk = unit(sub([1.0, 0.0, 0.0], mul(d, d[0])));
        let yk = cross(d, xk);
        let mk: M = [xk, yk, d];
        // Wheel frame: x forward, y the spin axis pointing left, z the wheel's "up" (camber).
        let mw: M = [
            [1.0, 0.0, 0.0],
            [0.0, g.cos(), -sd * g.sin()],
            [0.0, sd * g.sin(), g.cos()],
        ];
        let contact = sub(w, mul(mw[2], R_TYRE));
        let _ = writeln!(
            s,
            "  <!-- Corner {n}: W = ({}), B = ({}), P = ({}), T = ({}), strut axis d = ({}), contact C = ({}). -->",
            f(w),
            f(b),
            f(p),
            f(t),
            f(d),
            f(contact)
        );
        // Lower control arm: 68.206 kg (Table 2), A-arm 0.45 (y) x 0.40 (x) x 0.08 (z), COM midway P–B.
        let _ = writeln!(s, "  <link name=\"{n}_arm\">");
        let ma = 68.206f64;
        let (ax, ay, az) = (0.40f64, 0.45f64, 0.08f64);
        inertial(
            &mut s,
            mul(sub(b, p), 0.5),
            ma,
            [
                round3(ma / 12.0 * (ay * ay + az * az)),
                round3(ma / 12.0 * (ax * ax + az * az)),
                round3(ma / 12.0 * (ax * ax + ay * ay)),
            ],
        );
        let _ = writeln!(
            s,
            "    <visual><origin xyz=\"{}\"/><geometry><box size=\"{ax} {ay} {az}\"/></geometry></visual>\n  </link>",
            f(mul(sub(b, p), 0.5))
        );
        // Knuckle = strut lower part (lower damper tube + lower spring seat +
        // half the spring), 22.436 kg of the 34.436 kg strut (Table 2).
        let _ = writeln!(s, "  <link name=\"{n}_knuckle\">");
        inertial(&mut s, [0.0, 0.0, 0.25], 22.436, [0.47, 0.47, 0.03]);
        let _ = writeln!(
            s,
            "    <visual><origin xyz=\"0 0 0.25\"/><geometry><cylinder radius=\"0.05\" length=\"0.5\"/></geometry></visual>\n  </link>"
        );
        // Stator unit 46.636 kg (Table 2): ring r 0.10–0.17 m, 0.12 m long; y = spin axis.
        let _ = writeln!(s, "  <link name=\"{n}_stator\">");
        inertial(&mut s, [0.0; 3], 46.636, [0.51, 0.907, 0.51]);
        let _ = writeln!(
            s,
            "    <visual><origin rpy=\"1.5707963267948966 0 0\"/><geometry><cylinder radius=\"0.17\" length=\"0.12\"/></geometry>\n      <material name=\"stator\"><color rgba=\"0.3 0.5 0.8 1\"/></material></visual>\n  </link>"
        );
        // Upper strut (piston rod, top mount, upper seat, half the spring): 12 kg.
        let _ = writeln!(s, "  <link name=\"{n}_strut_upper\">");
        inertial(&mut s, [0.0, 0.0, -0.15], 12.0, [0.16, 0.16, 0.03]);
        let _ = writeln!(
            s,
            "    <visual><origin xyz=\"0 0 -0.2\"/><geometry><cylinder radius=\"0.025\" length=\"0.4\"/></geometry></visual>\n  </link>"
        );
        // Top mount frame on the body (massless; z along the strut axis).
        let _ = writeln!(s, "  <link name=\"{n}_top\"/>");
        // Rotor 32.476 kg (Table 2): drum r 0.17–0.192 m, 0.12 m long.
        let _ = writeln!(s, "  <link name=\"{n}_rotor\">");
        inertial(&mut s, [0.0; 3], 32.476, [0.573, 1.07, 0.573]);
        let _ = writeln!(
            s,
            "    <visual><origin rpy=\"1.5707963267948966 0 0\"/><geometry><cylinder radius=\"0.192\" length=\"0.13\"/></geometry>\n      <material name=\"rotor\"><color rgba=\"0.8 0.5 0.2 1\"/></material></visual>\n  </link>"
        );
        // Rim, tyre and gear-train parts 115.506 kg (Table 2).
        let _ = writeln!(s, "  <link name=\"{n}_rim\">");
        inertial(&mut s, [0.0; 3], 115.506, [10.5, 17.9, 10.5]);
        let _ = writeln!(
            s,
            "    <visual><origin rpy=\"1.5707963267948966 0 0\"/><geometry><cylinder radius=\"{R_TYRE}\" length=\"0.4\"/></geometry>\n      <material name=\"tyre\"><color rgba=\"0.15 0.15 0.15 1\"/></material></visual>\n  </link>"
        );
        // Joints.
        let lim = "<limit lower=\"-1\" upper=\"1\" effort=\"1e9\" velocity=\"100\"/>";
        let kind = |k: &str| if maximal { "floating" } else { k }.to_string();
        let _ = writeln!(
            s,
            "  <joint name=\"{n}_arm_pivot\" type=\"{}\"><parent link=\"body\"/><child link=\"{n}_arm\"/>\n    <origin xyz=\"{}\"/><axis xyz=\"1 0 0\"/>{lim}</joint>",
            kind("revolute"),
            f(p)
        );
        let _ = writeln!(
            s,
            "  <joint name=\"{n}_ball\" type=\"{}\"><parent link=\"{n}_arm\"/><child link=\"{n}_knuckle\"/>\n    <origin xyz=\"{}\" rpy=\"{}\"/></joint>",
            if tree {
                "spherical".to_string()
            } else {
                "floating".to_string()
            },
            f(sub(b, p)),
            f(rpy(&mk))
        );
        let _ = writeln!(
            s,
            "  <joint name=\"{n}_stator_mount\" type=\"fixed\"><parent link=\"{n}_knuckle\"/><child link=\"{n}_stator\"/>\n    <origin xyz=\"{}\" rpy=\"{}\"/></joint>",
            f(mt_v(&mk, sub(w, b))),
            f(rpy(&rel(&mk, &mw)))
        );
        let _ = writeln!(
            s,
            "  <joint name=\"{n}_strut\" type=\"{}\"><parent link=\"{n}_knuckle\"/><child link=\"{n}_strut_upper\"/>\n    <origin xyz=\"0 0 {STRUT_LEN}\"/><axis xyz=\"0 0 1\"/>{lim}</joint>",
            kind("prismatic")
        );
        let _ = writeln!(
            s,
            "  <joint name=\"{n}_top_frame\" type=\"fixed\"><parent link=\"body\"/><child link=\"{n}_top\"/>\n    <origin xyz=\"{}\" rpy=\"{}\"/></joint>",
            f(t),
            f(rpy(&mk))
        );
        let _ = writeln!(
            s,
            "  <joint name=\"{n}_hub\" type=\"floating\"><parent link=\"{n}_stator\"/><child link=\"{n}_rotor\"/>\n    <origin xyz=\"0 0 0\"/></joint>"
        );
        let _ = writeln!(
            s,
            "  <joint name=\"{n}_wheel\" type=\"floating\"><parent link=\"{n}_rotor\"/><child link=\"{n}_rim\"/>\n    <origin xyz=\"0 0 0\"/></joint>"
        );
    }
    let _ = writeln!(s, "</robot>");
    print!("{s}");
}

fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

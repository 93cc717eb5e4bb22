//! The six-by-six vehicle's body modes read on the axes of the paper's
//! Table 5 (Liu et al., Machines 2024, 12, 624, §4.1.1).
//!
//! ```sh
//! cargo run --example six_by_six_table5 [-- MODEL.toml]
//! ```
//!
//! For each mode below 6 Hz of the linear model (`emvib modal`) it prints
//! the car body's motion (kinetic-energy shares of its six rigid-body
//! components; for roll and pitch the height of the rotation axis,
//! `z_axis = z_com + v_y/ω_x` and `z_com − v_x/ω_y`), and which springs hold
//! the mode. The latter comes from the damping: every spring group here has
//! its damper in parallel with a fixed time constant `τ_g = c_g/k_g` (strut
//! 1 N s/mm over 85 N/mm, tyre 0.2 N s/mm over 1000, 250 and 1000 N/mm, …),
//! so with the group's damping matrix `C_g` (linearized with the damping of
//! every other group set to zero) the mode's damping splits as
//! `ζ_g = Re(zᴴ C_g z) / (2 ω zᴴ M z)`, and `s_g = ζ_g / (π f τ_g)` is the
//! share of the mode's strain energy in that group (first order in the
//! damping; the remainder is stiffness without damping: gravity and preload
//! geometry).
//!
//! Table 5 is then read on Y-up axes (ADAMS/View's default gravity is −Y,
//! and its "translation along Y" at 1.47 Hz is the 1/6 model's bounce):
//! reading A takes X as the longitudinal axis (Z lateral), reading B takes
//! Z as longitudinal (X lateral); the two swap pitch and roll. Each paper
//! row is set beside the emvib mode of the same motion class.

use emvib::linear::linearize;
use emvib::linear::modal;
use num_complex::Complex64;
use rapier3d_f64::na::{DMatrix, DVector};
use std::path::Path;
use std::sync::Arc;

const CORNERS: [&str; 6] = ["fl", "fr", "ml", "mr", "rl", "rr"];

/// Damping groups: name, time constant c/k [s] of its collocated springs, and
/// the overrides that zero its damping.
struct Group {
    name: &'static str,
    tau: f64,
    zero: fn(&str) -> Vec<String>,
}

fn groups() -> Vec<Group> {
    vec![
        Group {
            name: "strut (spring+damper)",
            tau: 1.0e3 / 85.0e3,
            zero: |c| vec![format!("elements.{c}_damper.damping=0")],
        },
        Group {
            name: "tyre radial",
            tau: 200.0 / 1.0e6,
            zero: |c| vec![format!("elements.{c}_tyre.radial_damping=0")],
        },
        Group {
            name: "tyre lateral",
            tau: 200.0 / 2.5e5,
            zero: |c| vec![format!("elements.{c}_tyre.lateral_damping=0")],
        },
        Group {
            name: "tyre circumferential",
            tau: 200.0 / 1.0e6,
            zero: |c| vec![format!("elements.{c}_tyre.circumferential_damping=0")],
        },
        Group {
            name: "brake (spin)",
            tau: 10.0 / 1.0e5,
            zero: |c| vec![format!("elements.{c}_brake.rot_damping=[0, 0, 0]")],
        },
        Group {
            name: "rim bushings",
            tau: 1.6e-4,
            zero: |c| {
                ["mr1", "mr2"]
                    .iter()
                    .flat_map(|b| {
                        [
                            format!("elements.{c}_{b}.damping=[0, 0, 0]"),
                            format!("elements.{c}_{b}.rot_damping=[0, 0, 0]"),
                        ]
                    })
                    .collect()
            },
        },
        Group {
            name: "bearing unit",
            tau: 1.0e-6,
            zero: |c| {
                vec![
                    format!("elements.{c}_bearing.damping=[0, 0, 0]"),
                    format!("elements.{c}_bearing.rot_damping=[0, 0, 0]"),
                ]
            },
        },
    ]
}

/// Linear model of `path` with `sets` (equilibrium, no inputs or outputs).
fn linear(path: &Path, sets: &[String]) -> (emvib::world::World, linearize::LinearModel) {
    let m = Arc::new(emvib::model::load(path, sets).expect("model loads"));
    let (mut w, _, _) = emvib::sim::prepare(m, true).expect("equilibrium");
    let lm = linearize::linearize(&mut w, &[], &[]).expect("linearizes");
    (w, lm)
}

/// One low mode with the car body's motion and its strain-energy split.
struct Low {
    f: f64,
    zeta: f64,
    body_share: f64,
    /// Body kinetic-energy shares: x, y, z, roll, pitch, yaw.
    comp: [f64; 6],
    roll_axis_z: f64,
    pitch_axis_z: f64,
    zeta_g: Vec<f64>,
    s_g: Vec<f64>,
    class: &'static str,
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "models/six_by_six.toml".into());
    let path = Path::new(&path);
    let (w, lm) = linear(path, &[]);
    let r = lm.ncoords();
    let gs = groups();
    // Damping matrix of each group alone, in the base model's coordinates
    // (both bases span the same null space; T is orthonormal).
    let mut c_g: Vec<DMatrix<f64>> = Vec::new();
    for (k, _) in gs.iter().enumerate() {
        let sets: Vec<String> = gs
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != k)
            .flat_map(|(_, g)| CORNERS.iter().flat_map(move |c| (g.zero)(c)))
            .collect();
        let (_, lg) = linear(path, &sets);
        let p = lm.t.transpose() * &lg.t;
        c_g.push(&p * &lg.c * p.transpose());
    }
    let sum: DMatrix<f64> = c_g.iter().fold(DMatrix::zeros(r, r), |a, c| a + c);
    let lin_err = (&sum - &lm.c).abs().max() / lm.c.abs().max();
    println!(
        "{} coordinates; damping matrix = sum of the group matrices within {lin_err:.1e} (relative)",
        r
    );

    let a = lm.a_matrix();
    let (vals, vecs) = modal::eigen(&a).expect("eigen");
    let body = w.model.link("body").expect("car body link").body;
    let (off, jb) = w.body_jacobian(body).expect("body moves");
    let bd = &w.model.bodies[body];
    let pose = w.body_states()[body].pose;
    let rot = rapier3d_f64::glamx::DMat3::from_quat(pose.rotation);
    let i_w = rot * bd.inertia * rot.transpose();
    let z_com = pose.translation.z;
    let two_pi = std::f64::consts::TAU;
    let mut lows: Vec<Low> = Vec::new();
    for (k, lam) in vals.iter().enumerate() {
        let f = lam.norm() / two_pi;
        if lam.im <= 0.0 || !(0.01..6.0).contains(&f) {
            continue;
        }
        let z: DVector<Complex64> = DVector::from_iterator(r, vecs[k][..r].iter().copied());
        let q: DVector<Complex64> = lm.t.map(|x| Complex64::new(x, 0.0)) * &z;
        // Kinetic energy per body from the full mass matrix blocks.
        let mfull = lm.m_full.map(|x| Complex64::new(x, 0.0));
        let total = (q.adjoint() * &mfull * &q)[(0, 0)].re;
        let nb = jb.ncols();
        let qb = q.rows(off, nb);
        let tw = jb.map(|x| Complex64::new(x, 0.0)) * qb;
        let mut comp = [0.0; 6];
        for ax in 0..3 {
            comp[ax] = bd.mass * tw[ax].norm_sqr();
            comp[3 + ax] = i_w.col(ax)[ax] * tw[3 + ax].norm_sqr();
        }
        let eb: f64 = comp.iter().sum();
        for c in comp.iter_mut() {
            *c /= eb;
        }
        let roll_axis_z = z_com + (tw[1] / tw[3]).re;
        let pitch_axis_z = z_com - (tw[0] / tw[4]).re;
        let mz = (z.adjoint() * lm.m.map(|x| Complex64::new(x, 0.0)) * &z)[(0, 0)].re;
        let omega = lam.norm();
        let zeta_g: Vec<f64> = c_g
            .iter()
            .map(|c| {
                (z.adjoint() * c.map(|x| Complex64::new(x, 0.0)) * &z)[(0, 0)].re
                    / (2.0 * omega * mz)
            })
            .collect();
        let s_g: Vec<f64> = zeta_g
            .iter()
            .zip(&gs)
            .map(|(zg, g)| zg / (std::f64::consts::PI * f * g.tau))
            .collect();
        // Motion class: bounce, roll (with sway), pitch (with surge), yaw.
        let roll = comp[1] + comp[3];
        let pitch = comp[0] + comp[4];
        let class = [
            ("bounce", comp[2]),
            ("roll", roll),
            ("pitch", pitch),
            ("yaw", comp[5]),
        ]
        .iter()
        .copied()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap()
        .0;
        lows.push(Low {
            f,
            zeta: -lam.re / omega,
            body_share: eb / total,
            comp,
            roll_axis_z,
            pitch_axis_z,
            zeta_g,
            s_g,
            class,
        });
    }
    lows.sort_by(|a, b| a.f.total_cmp(&b.f));

    println!("\nModes below 6 Hz: car body motion (shares of its kinetic energy)");
    println!(
        "{:>8} {:>7} {:>6}  {:>5} {:>5} {:>5} {:>5} {:>5} {:>5}  {:>9} {:>9}  class",
        "f [Hz]", "zeta", "body", "x", "y", "z", "roll", "pitch", "yaw", "roll ax z", "pitch ax z"
    );
    for l in &lows {
        println!(
            "{:>8.3} {:>7.4} {:>5.0}%  {:>4.0}% {:>4.0}% {:>4.0}% {:>4.0}% {:>4.0}% {:>4.0}%  {:>8.2}m {:>9.2}m  {}",
            l.f,
            l.zeta,
            100.0 * l.body_share,
            100.0 * l.comp[0],
            100.0 * l.comp[1],
            100.0 * l.comp[2],
            100.0 * l.comp[3],
            100.0 * l.comp[4],
            100.0 * l.comp[5],
            l.roll_axis_z,
            l.pitch_axis_z,
            l.class
        );
    }
    println!("\nWhich springs hold them: strain-energy share s_g = ζ_g / (π f τ_g) per group");
    print!("{:>8}", "f [Hz]");
    for g in &gs {
        print!(" {:>12}", g.name.split(' ').next().unwrap_or(g.name));
    }
    println!(" {:>10} {:>8} {:>8}", "undamped", "Σζ_g", "ζ");
    for l in &lows {
        print!("{:>8.3}", l.f);
        for s in &l.s_g {
            print!(" {:>11.1}%", 100.0 * s);
        }
        let rest = 1.0 - l.s_g.iter().sum::<f64>();
        println!(
            " {:>9.1}% {:>8.4} {:>8.4}",
            100.0 * rest,
            l.zeta_g.iter().sum::<f64>(),
            l.zeta
        );
    }
    println!(
        "(groups: {})",
        gs.iter()
            .map(|g| format!("{} τ = {:.2e} s", g.name, g.tau))
            .collect::<Vec<_>>()
            .join("; ")
    );

    // A mode is a "car body" mode when the strut holds most of its strain
    // energy, a "whole vehicle" mode when the tyres do.
    let on_strut = |l: &Low| l.s_g[0] > l.s_g[1] + l.s_g[2] + l.s_g[3];
    // Table 5: (row, paper's words, ζ, f [Hz], reading A motion, reading B motion, body?).
    let table: [(usize, &str, f64, f64, &str, &str, bool); 6] = [
        (
            1,
            "car body rotates around Z",
            0.025,
            0.94,
            "pitch",
            "roll",
            true,
        ),
        (
            2,
            "car body rotates around X",
            0.027,
            1.14,
            "roll",
            "pitch",
            true,
        ),
        (
            3,
            "car body translation along Y",
            0.038,
            1.47,
            "bounce",
            "bounce",
            true,
        ),
        (
            4,
            "whole vehicle rotates around Y",
            0.004,
            2.26,
            "yaw",
            "yaw",
            false,
        ),
        (
            5,
            "whole vehicle rotates around Z",
            0.002,
            2.58,
            "pitch",
            "roll",
            false,
        ),
        (
            6,
            "whole vehicle rotates around X",
            0.016,
            4.30,
            "roll",
            "pitch",
            false,
        ),
    ];
    for (reading, title) in [
        (0, "A: Y up, X longitudinal, Z lateral"),
        (1, "B: Y up, Z longitudinal, X lateral"),
    ] {
        println!("\nTable 5 read as {title}");
        println!(
            "{:>3} {:<32} {:<20} {:>6} {:>6} | {:>8} {:>7} {:>8}",
            "row", "paper", "as", "ζ", "f [Hz]", "emvib f", "ζ", "Δf"
        );
        for (row, words, zp, fp, a, b, is_body) in table {
            let motion = if reading == 0 { a } else { b };
            let label = format!(
                "{} {motion}",
                if is_body { "body" } else { "whole-vehicle" }
            );
            let m = lows
                .iter()
                .filter(|l| l.class == motion && on_strut(l) == is_body)
                .min_by(|x, y| (x.f - fp).abs().total_cmp(&(y.f - fp).abs()));
            match m {
                Some(l) => println!(
                    "{row:>3} {words:<32} {label:<20} {zp:>6.3} {fp:>6.2} | {:>8.3} {:>7.4} {:>+7.1}%",
                    l.f,
                    l.zeta,
                    100.0 * (l.f / fp - 1.0)
                ),
                None => println!(
                    "{row:>3} {words:<32} {label:<20} {zp:>6.3} {fp:>6.2} | {:>8} {:>7} {:>8}",
                    "—", "", ""
                ),
            }
        }
    }
}

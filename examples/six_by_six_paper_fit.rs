//! Fits the six-by-six car body's unpublished mass properties and axle
//! layout to the paper's Table 5 (Liu et al., Machines 2024, 12, 624,
//! §4.1.1) on reading A of `models/six_by_six.md` (ADAMS Y up, X
//! longitudinal), within physical bounds fixed before the fit.
//!
//! ```sh
//! cargo run --release --example six_by_six_paper_fit            # fit and report
//! cargo run --release --example six_by_six_paper_fit -- --write # also write the variant's URDF
//! ```
//!
//! Fitted values and their bounds (set from the vehicle's hull and wheels,
//! not from the result):
//!
//! - principal inertias I_xx, I_yy, I_zz of the 3505.61 kg body: from half
//!   of the uniform 5.2 × 2.4 × 1.2 m hull box's (at least half the mass
//!   spread through the hull, the rest as close to the centre of mass as it
//!   may be) to the thin-walled hull shell's (all of it in the skin: no body
//!   of that mass inside that hull has more);
//! - centre-of-mass height h ∈ [0.7, 1.3] m: the middle half of the hull
//!   (0.4–1.6 m above the ground);
//! - axle position a (axles at x = ±a, 0) ∈ [1.2, 2.05] m: adjacent wheels
//!   of radius 0.55 m clear by at least 0.1 m, and the outer wheels stay
//!   under the 5.2 m hull.
//!
//! Targets: rows 1, 2, 4, 5, 6 of Table 5 (body pitch 0.94, body roll 1.14,
//! yaw 2.26, whole-vehicle pitch 2.58, whole-vehicle roll 4.30 Hz). Row 3
//! (bounce 1.47 Hz) is set by the mass on the suspension and tyre springs,
//! which the five values do not touch; the fit reports it. The paper's
//! damping ratios are a check the fit does not use. Objective: the sum of
//! squared log frequency ratios, Nelder–Mead on box-mapped coordinates. The
//! fit is declared failed if a fitted frequency stays more than 2 % off or a
//! value ends at its bound (it would need a value outside it).
//!
//! Modes are classed by the car body's kinetic-energy shares (bounce; roll
//! with sway; pitch with surge; yaw); of each class below 6 Hz the lowest is
//! the body mode and the next the whole-vehicle mode (the strain-energy
//! split of `six_by_six_table5` tells them apart the same way on the
//! shipped model).

#[path = "shared/six_by_six_geometry.rs"]
mod geometry;

use emvib::linear::{linearize, modal};
use geometry::{BODY_MASS, BodyParams, HULL};
use num_complex::Complex64;
use rapier3d_f64::na::DVector;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Table 5 on reading A: (row, motion class, rank in class, f [Hz], ζ).
const TABLE5: [(usize, &str, usize, f64, f64); 6] = [
    (1, "pitch", 0, 0.94, 0.025),
    (2, "roll", 0, 1.14, 0.027),
    (3, "bounce", 0, 1.47, 0.038),
    (4, "yaw", 0, 2.26, 0.004),
    (5, "pitch", 1, 2.58, 0.002),
    (6, "roll", 1, 4.30, 0.016),
];
/// Rows the fit targets (not bounce).
const FITTED: [usize; 5] = [0, 1, 3, 4, 5];

/// Uniform box inertias (x, y, z) of mass m.
fn box_inertia(m: f64, d: [f64; 3]) -> [f64; 3] {
    let [l, w, h] = d;
    [
        m / 12.0 * (w * w + h * h),
        m / 12.0 * (l * l + h * h),
        m / 12.0 * (l * l + w * w),
    ]
}

/// Thin-walled box shell (uniform areal density over its six faces) of mass m.
fn shell_inertia(m: f64, d: [f64; 3]) -> [f64; 3] {
    let area = 2.0 * (d[0] * d[1] + d[0] * d[2] + d[1] * d[2]);
    let sigma = m / area;
    let mut out = [0.0; 3];
    for (axis, o) in out.iter_mut().enumerate() {
        // The two dimensions across the axis.
        let (u, v) = (d[(axis + 1) % 3], d[(axis + 2) % 3]);
        let along = d[axis];
        // Faces normal to the axis (u × v plates at ±along/2): own inertia only.
        let m_end = sigma * u * v;
        let ends = 2.0 * m_end * (u * u + v * v) / 12.0;
        // Faces normal to u (along × v plates at ±u/2).
        let m_u = sigma * along * v;
        let faces_u = 2.0 * (m_u * v * v / 12.0 + m_u * u * u / 4.0);
        // Faces normal to v (along × u plates at ±v/2).
        let m_v = sigma * along * u;
        let faces_v = 2.0 * (m_v * u * u / 12.0 + m_v * v * v / 4.0);
        *o = ends + faces_u + faces_v;
    }
    out
}

/// Bounds (lo, hi) of (I_xx, I_yy, I_zz, h, a).
fn bounds() -> [(f64, f64); 5] {
    let b = box_inertia(BODY_MASS, HULL);
    let s = shell_inertia(BODY_MASS, HULL);
    [
        (0.5 * b[0], s[0]),
        (0.5 * b[1], s[1]),
        (0.5 * b[2], s[2]),
        (0.7, 1.3),
        (1.2, 2.05),
    ]
}

fn params(x: &[f64; 5], note: &'static str) -> BodyParams {
    BodyParams {
        inertia: [x[0], x[1], x[2]],
        com_height: x[3],
        axle_x: x[4],
        note,
    }
}

/// One classed low mode: (f [Hz], ζ, class).
type Mode = (f64, f64, &'static str);

/// Modes below 6 Hz of the six-by-six with body parameters `p` (URDF and a
/// variant description written to `dir`).
fn low_modes(dir: &Path, p: &BodyParams) -> Result<Vec<Mode>, String> {
    let toml = geometry::write_variant(
        dir,
        "six_by_six_fit_trial",
        Path::new("models/six_by_six.toml"),
        p,
    )
    .map_err(|e| e.to_string())?;
    let m = Arc::new(emvib::model::load(&toml, &[]).map_err(|e| e.to_string())?);
    let (mut w, _, _) = emvib::sim::prepare(m, true).map_err(|e| e.to_string())?;
    let lm = linearize::linearize(&mut w, &[], &[]).map_err(|e| e.to_string())?;
    let r = lm.ncoords();
    let (vals, vecs) = modal::eigen(&lm.a_matrix()).ok_or("eigen failed")?;
    let body = w.model.link("body").ok_or("no body link")?.body;
    let (off, jb) = w.body_jacobian(body).ok_or("body does not move")?;
    let bd = &w.model.bodies[body];
    let pose = w.body_states()[body].pose;
    let rot = rapier3d_f64::glamx::DMat3::from_quat(pose.rotation);
    let i_w = rot * bd.inertia * rot.transpose();
    let mut out = Vec::new();
    for (k, lam) in vals.iter().enumerate() {
        let f = lam.norm() / std::f64::consts::TAU;
        if lam.im <= 0.0 || !(0.01..6.0).contains(&f) {
            continue;
        }
        let z: DVector<Complex64> = DVector::from_iterator(r, vecs[k][..r].iter().copied());
        let q: DVector<Complex64> = lm.t.map(|x| Complex64::new(x, 0.0)) * &z;
        let qb = q.rows(off, jb.ncols());
        let tw = jb.map(|x| Complex64::new(x, 0.0)) * qb;
        let mut comp = [0.0; 6];
        for ax in 0..3 {
            comp[ax] = bd.mass * tw[ax].norm_sqr();
            comp[3 + ax] = i_w.col(ax)[ax] * tw[3 + ax].norm_sqr();
        }
        let class = [
            ("bounce", comp[2]),
            ("roll", comp[1] + comp[3]),
            ("pitch", comp[0] + comp[4]),
            ("yaw", comp[5]),
        ]
        .into_iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|c| c.0)
        .unwrap_or("bounce");
        out.push((f, -lam.re / lam.norm(), class));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// The Table 5 rows' modes (None where the class has too few modes).
fn rows(modes: &[Mode]) -> Vec<Option<Mode>> {
    TABLE5
        .iter()
        .map(|&(_, class, rank, _, _)| modes.iter().filter(|m| m.2 == class).nth(rank).copied())
        .collect()
}

fn cost(modes: &[Mode]) -> f64 {
    let r = rows(modes);
    FITTED
        .iter()
        .map(|&i| match r[i] {
            Some(m) => (m.0 / TABLE5[i].3).ln().powi(2),
            None => 1.0,
        })
        .sum()
}

/// Box-mapped coordinates: x = lo + (hi − lo) sin²(u).
fn to_x(u: &[f64; 5], b: &[(f64, f64); 5]) -> [f64; 5] {
    std::array::from_fn(|i| b[i].0 + (b[i].1 - b[i].0) * u[i].sin().powi(2))
}
fn to_u(x: &[f64; 5], b: &[(f64, f64); 5]) -> [f64; 5] {
    std::array::from_fn(|i| {
        ((x[i] - b[i].0) / (b[i].1 - b[i].0))
            .clamp(0.0, 1.0)
            .sqrt()
            .asin()
    })
}

/// Nelder–Mead minimisation of `fun` from `u0` (step `h`), `iters` iterations.
fn nelder_mead(
    fun: &mut dyn FnMut(&[f64; 5]) -> f64,
    u0: [f64; 5],
    h: f64,
    iters: usize,
) -> ([f64; 5], f64) {
    let mut simplex: Vec<([f64; 5], f64)> = Vec::new();
    simplex.push((u0, fun(&u0)));
    for i in 0..5 {
        let mut u = u0;
        u[i] += h;
        simplex.push((u, fun(&u)));
    }
    for _ in 0..iters {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        if simplex[5].1 - simplex[0].1 < 1e-12 {
            break;
        }
        let c: [f64; 5] =
            std::array::from_fn(|j| simplex[..5].iter().map(|s| s.0[j]).sum::<f64>() / 5.0);
        let at =
            |t: f64| -> [f64; 5] { std::array::from_fn(|j| c[j] + t * (simplex[5].0[j] - c[j])) };
        let xr = at(-1.0);
        let fr = fun(&xr);
        if fr < simplex[0].1 {
            let xe = at(-2.0);
            let fe = fun(&xe);
            simplex[5] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[4].1 {
            simplex[5] = (xr, fr);
        } else {
            let xc = if fr < simplex[5].1 { at(-0.5) } else { at(0.5) };
            let fc = fun(&xc);
            if fc < simplex[5].1.min(fr) {
                simplex[5] = (xc, fc);
            } else {
                let best = simplex[0].0;
                for s in simplex.iter_mut().skip(1) {
                    let u: [f64; 5] = std::array::from_fn(|j| best[j] + 0.5 * (s.0[j] - best[j]));
                    *s = (u, fun(&u));
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex[0]
}

fn report(label: &str, modes: &[Mode]) {
    println!("\n{label}");
    println!(
        "{:>3} {:<8} {:>8} {:>7} | {:>8} {:>7} {:>7}",
        "row", "motion", "paper f", "ζ", "emvib f", "ζ", "Δf"
    );
    for ((row, class, rank, fp, zp), m) in TABLE5.iter().zip(rows(modes)) {
        let what = format!(
            "{}{class}",
            if *rank == 0 && *row != 4 { "body " } else { "" }
        );
        match m {
            Some((f, z, _)) => println!(
                "{row:>3} {what:<12} {fp:>6.2} {zp:>7.3} | {f:>8.3} {z:>7.4} {:>+6.1}%",
                100.0 * (f / fp - 1.0)
            ),
            None => println!("{row:>3} {what:<12} {fp:>6.2} {zp:>7.3} | {:>8}", "—"),
        }
    }
}

fn main() {
    let write = std::env::args().any(|a| a == "--write");
    let dir = std::env::temp_dir().join(format!("emvib_six_by_six_fit_{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!("cannot create {}: {e}", dir.display());
        std::process::exit(1);
    }
    let b = bounds();
    let names = [
        "I_xx [kg m²]",
        "I_yy [kg m²]",
        "I_zz [kg m²]",
        "h [m]",
        "a [m]",
    ];
    let d = BodyParams::default_model();
    let x0 = [
        d.inertia[0],
        d.inertia[1],
        d.inertia[2],
        d.com_height,
        d.axle_x,
    ];
    println!("Bounds (fixed before the fit) and the shipped model's values:");
    for i in 0..5 {
        println!(
            "  {:<13} [{:>9.3}, {:>9.3}]   shipped {:>9.3}",
            names[i], b[i].0, b[i].1, x0[i]
        );
    }
    let shipped = match low_modes(&dir, &d) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("shipped model: {e}");
            std::process::exit(1);
        }
    };
    report("Shipped model (reading A):", &shipped);
    let mut evals = 0usize;
    let mut fun = |u: &[f64; 5]| -> f64 {
        evals += 1;
        let x = to_x(u, &b);
        match low_modes(&dir, &params(&x, "trial")) {
            Ok(m) => cost(&m),
            Err(_) => 10.0,
        }
    };
    // Several starts: the shipped values, the middle of the box, and two
    // valid bodies towards opposite corners (a local minimum is not the
    // answer; an invalid body, I_a + I_b < I_c, costs 10).
    let starts: [[f64; 5]; 4] = [
        to_u(&x0, &b),
        [std::f64::consts::FRAC_PI_4; 5],
        [0.5, 1.0, 0.5, 1.0, 0.5],
        [1.0, 0.5, 0.5, 0.5, 1.0],
    ];
    let mut best = ([0.0; 5], f64::INFINITY);
    for (k, u0) in starts.iter().enumerate() {
        let (u, c) = nelder_mead(&mut fun, *u0, 0.15, 400);
        let x = to_x(&u, &b);
        println!(
            "start {k}: cost {c:.3e} at [{:.1}, {:.1}, {:.1}, {:.3}, {:.3}]",
            x[0], x[1], x[2], x[3], x[4]
        );
        if c < best.1 {
            best = (u, c);
        }
    }
    let (u, c) = best;
    let x = to_x(&u, &b);
    println!("\nNelder–Mead: {evals} model evaluations, best cost Σ ln²(f/f_paper) = {c:.3e}");
    let mut at_bound = Vec::new();
    for i in 0..5 {
        let s = (x[i] - b[i].0) / (b[i].1 - b[i].0);
        let flag = if !(0.005..=0.995).contains(&s) {
            at_bound.push(names[i]);
            "  AT BOUND"
        } else {
            ""
        };
        println!(
            "  {:<13} {:>9.3}  ({:>5.1} % of the range){flag}",
            names[i],
            x[i],
            100.0 * s
        );
    }
    let fitted = match low_modes(&dir, &params(&x, "fitted")) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("fitted model: {e}");
            std::process::exit(1);
        }
    };
    report("Fitted (reading A):", &fitted);
    // Sensitivities d ln f / d ln x at the fitted point (±2 %, one-sided
    // where the other side is not a valid body): which rows the five values
    // can move at all.
    println!("\nSensitivity d ln f / d ln x at the fitted point (±2 %):");
    print!("{:>3} {:<8}", "row", "motion");
    for n in names {
        print!(" {:>13}", n.split(' ').next().unwrap_or(n));
    }
    println!();
    let mut sens = vec![[f64::NAN; 5]; TABLE5.len()];
    let base_rows = rows(&fitted);
    for i in 0..5 {
        let (mut xp, mut xm) = (x, x);
        xp[i] *= 1.02;
        xm[i] /= 1.02;
        let rp = low_modes(&dir, &params(&xp, "trial"))
            .ok()
            .map(|m| rows(&m));
        let rm = low_modes(&dir, &params(&xm, "trial"))
            .ok()
            .map(|m| rows(&m));
        let (hi, lo, steps) = match (rp, rm) {
            (Some(p), Some(m)) => (p, m, 2.0),
            (Some(p), None) => (p, base_rows.clone(), 1.0),
            (None, Some(m)) => (base_rows.clone(), m, 1.0),
            (None, None) => continue,
        };
        for row in 0..TABLE5.len() {
            if let (Some(a), Some(bm)) = (hi[row], lo[row]) {
                sens[row][i] = (a.0 / bm.0).ln() / (steps * 1.02f64.ln());
            }
        }
    }
    for (row, sr) in sens.iter().enumerate() {
        print!("{:>3} {:<8}", TABLE5[row].0, TABLE5[row].1);
        for v in sr {
            print!(" {v:>13.3}");
        }
        println!();
    }
    // A rigid body's principal inertias obey I_a + I_b ≥ I_c.
    println!(
        "inertia triangle margins at the fit: I_xx + I_yy − I_zz = {:.0}, I_yy + I_zz − I_xx = {:.0}, I_zz + I_xx − I_yy = {:.0} kg m²",
        x[0] + x[1] - x[2],
        x[1] + x[2] - x[0],
        x[2] + x[0] - x[1]
    );
    let r = rows(&fitted);
    let worst = FITTED
        .iter()
        .map(|&i| r[i].map(|m| (m.0 / TABLE5[i].3 - 1.0).abs()).unwrap_or(1.0))
        .fold(0.0, f64::max);
    let ok = worst <= 0.02 && at_bound.is_empty();
    println!(
        "\nFit {}: worst fitted row {:.1} % off{}",
        if ok { "succeeded" } else { "FAILED" },
        100.0 * worst,
        if at_bound.is_empty() {
            String::new()
        } else {
            format!("; at a bound: {}", at_bound.join(", "))
        }
    );
    println!(
        "x = [{:.1}, {:.1}, {:.1}, {:.4}, {:.4}]",
        x[0], x[1], x[2], x[3], x[4]
    );
    if write {
        let rounded = [
            x[0].round(),
            x[1].round(),
            x[2].round(),
            (x[3] * 1e3).round() / 1e3,
            (x[4] * 1e3).round() / 1e3,
        ];
        let text = geometry::urdf(
            false,
            false,
            &params(
                &rounded,
                "FITTED to Table 5 by the example six_by_six_paper_fit (inertias, centre-of-mass height, axle position; see models/six_by_six_paper_fit.toml), not published data",
            ),
        );
        let out = PathBuf::from("urdf/six_by_six_paper_fit.urdf");
        match std::fs::write(&out, text) {
            Ok(()) => println!("wrote {} with {:?}", out.display(), rounded),
            Err(e) => {
                eprintln!("cannot write {}: {e}", out.display());
                std::process::exit(1);
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    if !ok {
        std::process::exit(1);
    }
}

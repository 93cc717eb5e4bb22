//! Searches the unpublished values of the six-by-six paper's 1/6 model
//! (Liu et al., Machines 2024, 12, 624, §3.2 and §4.1.1): the bearing
//! stiffness k_m and the leverage ratio i (eq. 12, wheel rate i² k_c), and
//! shows that with Table 4's tyre stiffness no (k_m, i) reproduces
//! f2 = 5.9839 Hz, then solves for (k_w, k_m, i) together.
//!
//! ```sh
//! cargo run --example one_sixth_fit
//! ```
//!
//! Undamped natural frequencies of the chain ground –k_w– m1 –k_m– m2 –k_c– m3
//! (m1 = m_w + m_mr, m2 = m_ms, m3 = m_c; the paper's eqs. 7–11) are the
//! roots of the cubic det(K − λM), bracketed on a log grid and bisected.

const M1: f64 = 115.506 + 32.476;
const M2: f64 = 46.636;
const M3: f64 = 3505.61 / 6.0;
const K_SPRING: f64 = 85.0e3;
const PAPER: [f64; 3] = [1.4725, 5.9839, 267.4109];

fn det(l: f64, kw: f64, km: f64, kc: f64) -> f64 {
    let a = kw + km - l * M1;
    let b = km + kc - l * M2;
    let c = kc - l * M3;
    a * (b * c - kc * kc) - km * km * c
}

/// Undamped natural frequencies [Hz], ascending.
fn freqs(kw: f64, km: f64, kc: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let grid: Vec<f64> = (-400..2400).map(|e| 10f64.powf(e as f64 / 200.0)).collect();
    for w in grid.windows(2) {
        let (mut lo, mut hi) = (w[0], w[1]);
        if det(lo, kw, km, kc) * det(hi, kw, km, kc) > 0.0 {
            continue;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if det(lo, kw, km, kc) * det(mid, kw, km, kc) <= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        out.push((0.5 * (lo + hi)).sqrt() / std::f64::consts::TAU);
    }
    out
}

fn main() {
    let f = freqs(1.0e6, 1.0e8, K_SPRING);
    println!("published k_w = 1000 N/mm, k_c = 85 N/mm, k_m = 1e8 N/m (i = 1): {f:.4?} Hz");
    // Scan (k_m, i) with the published tyre stiffness.
    let mut best = (f64::INFINITY, 0.0, 0.0, vec![]);
    let mut f2_min = f64::INFINITY;
    for a in 0..=60 {
        let km = 10f64.powf(6.0 + 0.05 * a as f64);
        for b in 0..=70 {
            let i = 0.3 + 0.01 * b as f64;
            let f = freqs(1.0e6, km, i * i * K_SPRING);
            if f.len() < 3 {
                continue;
            }
            f2_min = f2_min.min(f[1]);
            let e: f64 = (0..3).map(|k| (f[k] / PAPER[k]).ln().powi(2)).sum();
            if e < best.0 {
                best = (e, km, i, f);
            }
        }
    }
    println!(
        "with k_w = 1000 N/mm: best k_m = {:.3e} N/m, i = {:.2} gives {:.4?} Hz; the smallest f2 over k_m ∈ [1e6, 1e9], i ∈ [0.3, 1] is {f2_min:.3} Hz",
        best.1, best.2, best.3
    );
    // Newton in log space on (k_w, k_m, k_c).
    let resid = |x: &[f64; 3]| -> [f64; 3] {
        let f = freqs(x[0].exp(), x[1].exp(), x[2].exp());
        [
            (f[0] / PAPER[0]).ln(),
            (f[1] / PAPER[1]).ln(),
            (f[2] / PAPER[2]).ln(),
        ]
    };
    let mut x = [3.0e5f64.ln(), 1.0e8f64.ln(), (0.72 * K_SPRING).ln()];
    for _ in 0..30 {
        let r = resid(&x);
        let mut j = [[0.0; 3]; 3];
        for c in 0..3 {
            let mut xp = x;
            xp[c] += 1e-6;
            let rp = resid(&xp);
            for k in 0..3 {
                j[k][c] = (rp[k] - r[k]) / 1e-6;
            }
        }
        let dx = solve3(j, [-r[0], -r[1], -r[2]]);
        for k in 0..3 {
            x[k] += dx[k];
        }
        if dx.iter().all(|v| v.abs() < 1e-13) {
            break;
        }
    }
    let (kw, km, kc) = (x[0].exp(), x[1].exp(), x[2].exp());
    println!(
        "fit: k_w = {kw:.6e} N/m, k_m = {km:.6e} N/m, k_c = {kc:.6e} N/m (i = {:.6}) → {:.4?} Hz (paper {PAPER:?})",
        (kc / K_SPRING).sqrt(),
        freqs(kw, km, kc)
    );
    println!(
        "round values k_w = 200 N/mm, k_m = 1e8 N/m, i = 0.9 → {:.4?} Hz",
        freqs(2.0e5, 1.0e8, 0.81 * K_SPRING)
    );
}

/// Gaussian elimination with partial pivoting.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> [f64; 3] {
    for c in 0..3 {
        let p = (c..3)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        a.swap(c, p);
        b.swap(c, p);
        for r in 0..3 {
            if r != c {
                let f = a[r][c] / a[c][c];
                let pivot = a[c];
                for (x, p) in a[r].iter_mut().zip(pivot) {
                    *x -= f * p;
                }
                b[r] -= f * b[c];
            }
        }
    }
    [b[0] / a[0][0], b[1] / a[1][1], b[2] / a[2][2]]
}

//! Steady-state tyre test rig: F_x(κ) sweeps at fixed wheel loads.
//!
//! Data behind `emvib tyre NAME.tir --fz N[,N...] --slip FROM..TO [--points K]`:
//! for each load F_z the pure-slip Magic Formula curve F_x0(κ) of
//! [`super::mf52`] on a linear grid of K points from FROM to TO (both included),
//! plus its characteristic values:
//! - the largest and the smallest F_x on the swept range with the slip where
//!   each occurs, refined between grid points by golden-section search (an
//!   extreme on the range boundary is reported at the boundary);
//! - the slope at the origin ∂F_x/∂κ at κ = 0 (analytic derivative) and the
//!   slip stiffness K_xκ (the slope at κ = −S_Hx), with S_Hx and S_Vx.
//!
//! Only the steady-state pure-slip law is swept; no transient, no combined slip.

use super::mf52::Mf52Longitudinal;

/// Grid size used when `--points` is not given.
pub const DEFAULT_POINTS: usize = 201;

/// Error in a rig request.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RigError {
    /// No loads were given.
    #[error("--fz: give at least one wheel load in N, e.g. --fz 3000,4000")]
    NoLoads,
    /// A load is not a positive finite number.
    #[error("--fz: wheel load `{0}` must be a finite number > 0 N")]
    BadLoad(String),
    /// The slip range is malformed.
    #[error("--slip: `{0}` must be FROM..TO with finite FROM < TO, e.g. -0.3..0.3")]
    BadRange(String),
    /// Too few points.
    #[error("--points: {0} is too few; use at least 2")]
    TooFewPoints(usize),
}

/// A validated rig request.
#[derive(Debug, Clone, PartialEq)]
pub struct RigSpec {
    /// Wheel loads, N.
    pub fz: Vec<f64>,
    /// First slip of the grid.
    pub kappa_from: f64,
    /// Last slip of the grid.
    pub kappa_to: f64,
    /// Number of grid points (≥ 2).
    pub points: usize,
}

impl RigSpec {
    /// Validates numeric arguments.
    pub fn new(
        fz: Vec<f64>,
        kappa_from: f64,
        kappa_to: f64,
        points: usize,
    ) -> Result<Self, RigError> {
        if fz.is_empty() {
            return Err(RigError::NoLoads);
        }
        if let Some(bad) = fz.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
            return Err(RigError::BadLoad(bad.to_string()));
        }
        if !(kappa_from.is_finite() && kappa_to.is_finite() && kappa_from < kappa_to) {
            return Err(RigError::BadRange(format!("{kappa_from}..{kappa_to}")));
        }
        if points < 2 {
            return Err(RigError::TooFewPoints(points));
        }
        Ok(Self {
            fz,
            kappa_from,
            kappa_to,
            points,
        })
    }

    /// Parses the CLI strings: `fz` like `3000,4000.5`, `slip` like `-0.3..0.3`,
    /// `points` defaulting to [`DEFAULT_POINTS`].
    pub fn parse(fz: &str, slip: &str, points: Option<usize>) -> Result<Self, RigError> {
        let mut loads = Vec::new();
        for part in fz.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            match part.parse::<f64>() {
                Ok(v) if v.is_finite() && v > 0.0 => loads.push(v),
                _ => return Err(RigError::BadLoad(part.to_string())),
            }
        }
        let (a, b) = slip
            .split_once("..")
            .ok_or_else(|| RigError::BadRange(slip.to_string()))?;
        let from: f64 = a
            .trim()
            .parse()
            .map_err(|_| RigError::BadRange(slip.to_string()))?;
        let to: f64 = b
            .trim()
            .parse()
            .map_err(|_| RigError::BadRange(slip.to_string()))?;
        if !(from.is_finite() && to.is_finite() && from < to) {
            return Err(RigError::BadRange(slip.to_string()));
        }
        Self::new(loads, from, to, points.unwrap_or(DEFAULT_POINTS))
    }

    /// The slip grid: `points` values evenly spaced from `kappa_from` to `kappa_to`.
    pub fn grid(&self) -> Vec<f64> {
        let n = self.points - 1;
        (0..=n)
            .map(|i| {
                if i == n {
                    self.kappa_to
                } else {
                    self.kappa_from + (self.kappa_to - self.kappa_from) * (i as f64 / n as f64)
                }
            })
            .collect()
    }
}

/// One extreme of a curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extreme {
    /// Slip where it occurs.
    pub kappa: f64,
    /// Force there, N.
    pub fx: f64,
}

/// The swept curve and its characteristic values at one load.
#[derive(Debug, Clone, PartialEq)]
pub struct RigCurve {
    /// Wheel load F_z, N.
    pub fz: f64,
    /// Slip grid.
    pub kappa: Vec<f64>,
    /// F_x0 on the grid, N.
    pub fx: Vec<f64>,
    /// Largest F_x on the range (the driving peak if the range covers it).
    pub peak: Extreme,
    /// Smallest F_x on the range (the braking peak if the range covers it).
    pub trough: Extreme,
    /// ∂F_x/∂κ at κ = 0, N per unit slip.
    pub slope_at_origin: f64,
    /// Slip stiffness K_xκ (slope at κ = −S_Hx), N per unit slip.
    pub slip_stiffness: f64,
    /// Peak friction coefficient μ_x.
    pub mu_x: f64,
    /// Horizontal shift S_Hx.
    pub shx: f64,
    /// Vertical shift S_Vx, N.
    pub svx: f64,
}

/// Golden-section search for the maximum of `f` on `[a, b]`.
fn golden_max(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..200 {
        if (b - a).abs() <= 1e-13 * (1.0 + a.abs().max(b.abs())) {
            break;
        }
        if fc >= fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    let x = 0.5 * (a + b);
    (x, f(x))
}

fn refine(f: &impl Fn(f64) -> f64, grid: &[f64], values: &[f64], i: usize) -> Extreme {
    let lo = grid[i.saturating_sub(1)];
    let hi = grid[(i + 1).min(grid.len() - 1)];
    let (k, v) = golden_max(f, lo, hi);
    if v >= values[i] {
        Extreme { kappa: k, fx: v }
    } else {
        Extreme {
            kappa: grid[i],
            fx: values[i],
        }
    }
}

/// Sweeps F_x0(κ) for each load of `spec`.
pub fn sweep(model: &Mf52Longitudinal, spec: &RigSpec) -> Vec<RigCurve> {
    let grid = spec.grid();
    spec.fz
        .iter()
        .map(|&fz| {
            let fx: Vec<f64> = grid.iter().map(|&k| model.fx(k, fz)).collect();
            let (imax, imin) = fx.iter().enumerate().fold((0, 0), |(imax, imin), (i, v)| {
                (
                    if *v > fx[imax] { i } else { imax },
                    if *v < fx[imin] { i } else { imin },
                )
            });
            let up = |k: f64| model.fx(k, fz);
            let down = |k: f64| -model.fx(k, fz);
            let peak = refine(&up, &grid, &fx, imax);
            let neg: Vec<f64> = fx.iter().map(|v| -v).collect();
            let t = refine(&down, &grid, &neg, imin);
            RigCurve {
                fz,
                kappa: grid.clone(),
                fx,
                peak,
                trough: Extreme {
                    kappa: t.kappa,
                    fx: -t.fx,
                },
                slope_at_origin: model.dfx_dkappa(0.0, fz),
                slip_stiffness: model.slip_stiffness(fz),
                mu_x: model.peak_friction(fz),
                shx: model.horizontal_shift(fz),
                svx: model.vertical_shift(fz),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road::tyre::mf52::tests::synthetic_tir;

    #[test]
    fn parses_cli_arguments() {
        let s = RigSpec::parse("3000, 4000.5", "-0.3..0.3", Some(7)).unwrap();
        assert_eq!(s.fz, vec![3000.0, 4000.5]);
        assert_eq!((s.kappa_from, s.kappa_to, s.points), (-0.3, 0.3, 7));
        let g = s.grid();
        assert_eq!(g.len(), 7);
        assert_eq!(g[0], -0.3);
        assert_eq!(g[6], 0.3);
        assert!((g[1] - (-0.2)).abs() < 1e-15);
        assert_eq!(
            RigSpec::parse("3000", "0..1", None).unwrap().points,
            DEFAULT_POINTS
        );
        assert_eq!(RigSpec::parse("", "0..1", None), Err(RigError::NoLoads));
        assert!(matches!(
            RigSpec::parse("-5", "0..1", None),
            Err(RigError::BadLoad(_))
        ));
        for range in ["1..0", "0.1", "a..1"] {
            assert!(
                matches!(
                    RigSpec::parse("1000", range, None),
                    Err(RigError::BadRange(_))
                ),
                "{range}"
            );
        }
        assert_eq!(
            RigSpec::parse("1000", "0..1", Some(1)),
            Err(RigError::TooFewPoints(1))
        );
    }

    #[test]
    fn sweep_values_match_closed_forms() {
        let t = synthetic_tir();
        let m = Mf52Longitudinal::from_tir(&t).unwrap();
        let spec = RigSpec::new(vec![2500.0, 6000.0], -0.6, 0.6, 61).unwrap();
        let curves = sweep(&m, &spec);
        assert_eq!(curves.len(), 2);
        for c in &curves {
            assert_eq!(c.kappa.len(), 61);
            for (k, f) in c.kappa.iter().zip(&c.fx) {
                assert_eq!(*f, m.fx(*k, c.fz));
            }
            // Extremes of D sin(·) + S_V are S_V ± D (C_x > 1, both on the range).
            let d = c.mu_x * c.fz;
            assert!((c.peak.fx - (d + c.svx)).abs() < 1e-9 * d, "{:?}", c.peak);
            assert!(
                (c.trough.fx - (-d + c.svx)).abs() < 1e-9 * d,
                "{:?}",
                c.trough
            );
            assert!(c.peak.kappa > 0.0 && c.trough.kappa < 0.0);
            // The peak slip is a stationary point.
            assert!(m.dfx_dkappa(c.peak.kappa, c.fz).abs() < 1e-3 * c.slip_stiffness);
            // Slope at the origin from a central difference.
            let h = 1e-7;
            let fd = (m.fx(h, c.fz) - m.fx(-h, c.fz)) / (2.0 * h);
            assert!((c.slope_at_origin - fd).abs() < 1e-6 * fd);
            assert_eq!(c.slip_stiffness, m.slip_stiffness(c.fz));
        }
    }

    #[test]
    fn extreme_on_boundary_when_range_excludes_peak() {
        let m = Mf52Longitudinal::from_tir(&synthetic_tir()).unwrap();
        let spec = RigSpec::new(vec![4000.0], 0.0, 0.02, 11).unwrap();
        let c = &sweep(&m, &spec)[0];
        assert!((c.peak.kappa - 0.02).abs() < 1e-9);
        assert!((c.peak.fx - m.fx(0.02, 4000.0)).abs() < 1e-9);
        assert!(c.trough.kappa.abs() < 1e-9);
    }
}

//! `emvib tyre`: the steady-state tyre test rig on a `.tir` file — F_x(κ)
//! curves at fixed wheel loads from [`crate::road::tyre::rig`], i.e. the Magic
//! Formula the `magic_formula` element uses (above its low-speed blend the
//! element's steady-state force is exactly this curve).

use crate::error::{Error, Result};
use crate::record::plot::LinePlot;
use crate::road::tyre::{Mf52Longitudinal, RigCurve, RigSpec, Tir, rig};
use std::path::{Path, PathBuf};

/// Options of `emvib tyre`.
pub struct TyreArgs<'a> {
    pub tir: &'a Path,
    pub fz: &'a str,
    pub slip: &'a str,
    pub points: Option<usize>,
    pub json: bool,
    pub csv: Option<&'a Path>,
    pub plot: Option<&'a Path>,
    /// Print the point-by-point table also when writing a file.
    pub table: bool,
}

/// Runs the rig and prints or writes the curves.
pub fn run(a: &TyreArgs) -> Result<u8> {
    let tir = Tir::read(a.tir).map_err(|e| Error::input(a.tir, e.to_string()))?;
    let mf = Mf52Longitudinal::from_tir(&tir).map_err(|e| Error::input(a.tir, e.to_string()))?;
    let spec = RigSpec::parse(a.fz, a.slip, a.points)
        .map_err(|e| Error::input("--fz/--slip/--points", e.to_string()))?;
    crate::cli::checks::tyre_spec(&spec, mf.nominal_load())?;
    crate::cli::checks::outputs_of(&[a.tir], &[(a.csv, "--csv"), (a.plot, "--plot")])?;
    let curves = rig::sweep(&mf, &spec);
    if let Some(p) = a.csv {
        crate::cli::write_file(p, &csv_text(a.tir, &curves))?;
    }
    if let Some(p) = a.plot {
        write_plot(p, a.tir, &curves)?;
    }
    if a.json {
        println!("{}", json_text(a.tir, &mf, &curves));
    } else {
        print_table(
            a.tir,
            &mf,
            &curves,
            a.table || (a.csv.is_none() && a.plot.is_none()),
        );
        for p in [a.csv, a.plot].into_iter().flatten() {
            println!("wrote {}", p.display());
        }
    }
    Ok(0)
}

/// F_x(κ) at every load, PNG or (by extension) SVG.
fn write_plot(p: &Path, tir: &Path, curves: &[RigCurve]) -> Result<()> {
    let name = tir
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let mut lp = LinePlot::new(
        format!("Steady-state F_{{x}}(κ), {name}"),
        "Longitudinal slip κ [-]",
        "F_{x} [N]",
    );
    for c in curves {
        lp = lp.series(
            format!("F_{{z}} = {:.0} N", c.fz),
            c.kappa.clone(),
            c.fx.clone(),
        );
    }
    super::checks::write_plot(p, &lp)
}

fn print_table(path: &Path, mf: &Mf52Longitudinal, curves: &[RigCurve], points: bool) {
    println!(
        "{}: MF 5.2 pure longitudinal slip, F_z0 = {} N (nominal load)",
        path.display(),
        mf.nominal_load()
    );
    for c in curves {
        println!(
            "F_z = {:.1} N: mu_x = {:.4}, K_xk = {:.1} N, slope at 0 = {:.1} N, S_Hx = {:.5}, S_Vx = {:.3} N",
            c.fz, c.mu_x, c.slip_stiffness, c.slope_at_origin, c.shx, c.svx
        );
        println!(
            "    peak {:.2} N at kappa = {:.5}; trough {:.2} N at kappa = {:.5}",
            c.peak.fx, c.peak.kappa, c.trough.fx, c.trough.kappa
        );
    }
    if !points {
        return;
    }
    let mut head = format!("{:>10}", "kappa");
    for c in curves {
        head.push_str(&format!(" {:>14}", format!("Fx@{:.0}N", c.fz)));
    }
    println!("{head}");
    if let Some(first) = curves.first() {
        for (i, k) in first.kappa.iter().enumerate() {
            let mut row = format!("{k:>10.5}");
            for c in curves {
                row.push_str(&format!(" {:>14.3}", c.fx[i]));
            }
            println!("{row}");
        }
    }
}

fn csv_text(path: &Path, curves: &[RigCurve]) -> String {
    let mut s = format!(
        "# emvib {} tyre rig\n# tir {}\nkappa",
        env!("CARGO_PKG_VERSION"),
        path.display()
    );
    for c in curves {
        s.push_str(&format!(",fx_at_fz_{}_n", c.fz));
    }
    s.push('\n');
    if let Some(first) = curves.first() {
        for (i, k) in first.kappa.iter().enumerate() {
            s.push_str(&format!("{k:.9e}"));
            for c in curves {
                s.push_str(&format!(",{:.9e}", c.fx[i]));
            }
            s.push('\n');
        }
    }
    s
}

fn json_text(path: &Path, mf: &Mf52Longitudinal, curves: &[RigCurve]) -> String {
    let cs: Vec<serde_json::Value> = curves
        .iter()
        .map(|c| {
            serde_json::json!({
                "fz_n": c.fz,
                "kappa": c.kappa,
                "fx_n": c.fx,
                "peak": {"kappa": c.peak.kappa, "fx_n": c.peak.fx},
                "trough": {"kappa": c.trough.kappa, "fx_n": c.trough.fx},
                "slope_at_origin_n": c.slope_at_origin,
                "slip_stiffness_n": c.slip_stiffness,
                "mu_x": c.mu_x,
                "shx": c.shx,
                "svx_n": c.svx,
            })
        })
        .collect();
    let v = serde_json::json!({
        "tir": path.display().to_string(),
        "nominal_load_n": mf.nominal_load(),
        "curves": cs,
    });
    serde_json::to_string_pretty(&v).expect("serializable")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_and_json_carry_the_rig_curves() {
        let p = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("models/tyres/passenger_205_60R15.tir");
        let tir = Tir::read(&p).unwrap();
        let mf = Mf52Longitudinal::from_tir(&tir).unwrap();
        let spec = RigSpec::parse("3000,4000", "-0.2..0.2", Some(5)).unwrap();
        let curves = rig::sweep(&mf, &spec);
        let csv = csv_text(&p, &curves);
        let rows: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).collect();
        assert_eq!(rows[0], "kappa,fx_at_fz_3000_n,fx_at_fz_4000_n");
        assert_eq!(rows.len(), 6);
        let last: Vec<f64> = rows[5].split(',').map(|x| x.parse().unwrap()).collect();
        assert!((last[0] - 0.2).abs() < 1e-12);
        assert!((last[2] - mf.fx(0.2, 4000.0)).abs() < 1e-6);
        let v: serde_json::Value = serde_json::from_str(&json_text(&p, &mf, &curves)).unwrap();
        assert_eq!(v["curves"][1]["fz_n"], 4000.0);
        assert_eq!(v["curves"][0]["fx_n"].as_array().unwrap().len(), 5);
    }
}

/// Steady-state tyre rig: F_x(κ) curves of a .tir file at fixed wheel loads.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  emvib tyre models/tyres/passenger_205_60R15.tir --fz 3000,4000 --slip -0.3..0.3 --points 61
  emvib tyre models/tyres/passenger_205_60R15.tir --fz 4000 --slip -1..1 --plot recordings/fx.svg
  emvib tyre models/tyres/passenger_205_60R15.tir --fz 4000 --slip 0..0.2 --csv recordings/fx.csv --table

With --plot or --csv the point-by-point table is printed only with --table.")]
pub struct TyreCmd {
    /// Tyre property file (.tir).
    pub tir: PathBuf,
    /// Wheel loads [N], comma separated, e.g. 3000,4000.
    #[arg(long, allow_hyphen_values = true, value_name = "N[,N…]")]
    pub fz: String,
    /// Longitudinal slip range κ [1] FROM..TO, e.g. -0.3..0.3.
    #[arg(long, allow_hyphen_values = true, value_name = "FROM..TO")]
    pub slip: String,
    /// Number of slip points (default 201).
    #[arg(long)]
    pub points: Option<usize>,
    /// Print JSON (forces [N], slip [1]) instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also write the curves as CSV (κ [1], F_x [N] per load).
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Plot F_x(κ) [N] to this file (.png or .svg).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Print the point-by-point table also with --plot or --csv.
    #[arg(long)]
    pub table: bool,
}

impl TyreCmd {
    pub fn exec(self) -> Result<u8> {
        let TyreCmd {
            tir,
            fz,
            slip,
            points,
            json,
            csv,
            plot,
            table,
        } = self;
        run(&TyreArgs {
            tir: &tir,
            fz: &fz,
            slip: &slip,
            points,
            json,
            csv: csv.as_deref(),
            plot: plot.as_deref(),
            table,
        })
    }
}

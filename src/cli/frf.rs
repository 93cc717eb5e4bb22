//! Output of `emvib frf`: table, CSV, JSON, plot and time-domain verification.

use crate::error::Result;
use crate::linear::frf::Frf;
use crate::linear::{InputQuantity, LinearModel};
use crate::model::Model;
use crate::record::plot::{LinePlot, Panel};
use crate::world::World;
use std::path::{Path, PathBuf};

use super::{ModelArgs, load};
use crate::linear::{frf, linearize};
use crate::sim;

pub fn report(
    model: &Model,
    _w: &mut World,
    _lm: &LinearModel,
    res: &Frf,
    csv: Option<&Path>,
    json: bool,
    plot: Option<&Path>,
    verify: bool,
    verify_rms: Option<f64>,
) -> Result<u8> {
    if let Some(p) = csv {
        let mut s = String::new();
        for l in model.provenance.lines() {
            s.push_str(&format!("# {l}\n"));
        }
        s.push_str("frequency_hz");
        for o in &res.outputs {
            s.push_str(&format!(",{o}.db,{o}.phase_deg"));
        }
        s.push('\n');
        let dbs: Vec<Vec<f64>> = (0..res.outputs.len()).map(|o| res.db(o)).collect();
        let phs: Vec<Vec<f64>> = (0..res.outputs.len()).map(|o| res.phase_deg(o)).collect();
        for (i, f) in res.freqs_hz.iter().enumerate() {
            s.push_str(&format!("{f:.6e}"));
            for o in 0..res.outputs.len() {
                s.push_str(&format!(",{:.6},{:.4}", dbs[o][i], phs[o][i]));
            }
            s.push('\n');
        }
        crate::cli::write_file(p, &s)?;
    }
    if json {
        let outs: Vec<serde_json::Value> = (0..res.outputs.len())
            .map(|o| {
                serde_json::json!({
                    "name": res.outputs[o],
                    "magnitude_db": res.db(o),
                    "phase_deg": res.phase_deg(o),
                })
            })
            .collect();
        let v = serde_json::json!({
            "input": res.input,
            "input_quantity": res.quantity,
            "frequencies_hz": res.freqs_hz,
            "outputs": outs,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&v).expect("serializable")
        );
    } else {
        summary(res);
    }
    let mut code = 0;
    let mut ver = None;
    if verify {
        let (f_lo, f_hi) = (
            res.freqs_hz[0].max(1.0),
            res.freqs_hz[res.freqs_hz.len() - 1],
        );
        let r = crate::linear::verify::verify_at(
            std::sync::Arc::new(model.clone()),
            &res.input,
            &res.outputs,
            f_lo,
            f_hi,
            20.0,
            model.desc.scenario.seed,
            verify_rms,
        )?;
        println!(
            "time-domain check: {:.1} s simulated, H1 at {} Hz sampling, compared where coherence > 0.95 over {f_lo:.2}-{f_hi:.2} Hz:",
            r.simulated_s, r.fs_hz
        );
        for (o, (d, f, n)) in r.outputs.iter().zip(&r.worst) {
            let verdict = if *n > 0 && *d <= 1.0 { "ok" } else { "DIFFERS" };
            println!(
                "  {o:<28} largest difference {d:.3} dB at {f:.2} Hz over {n} frequencies: {verdict}"
            );
            if verdict != "ok" {
                code = 1;
            }
        }
        ver = Some(r);
    }
    if let Some(p) = plot {
        let unit = match res.quantity {
            InputQuantity::Force => "per N",
            InputQuantity::Displacement => "per m of road",
            InputQuantity::Acceleration => "per unit input acceleration",
        };
        let mut lp = LinePlot::new(
            format!("{}: FRF from '{}'", model.name, res.input),
            "Frequency [Hz]",
            format!("|H| [dB, {unit}]"),
        )
        .log_x();
        let mut phase = Panel::phase_deg();
        for (o, name) in res.outputs.iter().enumerate() {
            lp = lp.series(name.clone(), res.freqs_hz.clone(), res.db(o));
            phase = phase.series(name.clone(), res.freqs_hz.clone(), res.phase_deg(o));
        }
        lp = lp.panel(phase);
        if let Some(r) = &ver {
            let (f0, f1) = (res.freqs_hz[0], res.freqs_hz[res.freqs_hz.len() - 1]);
            for (o, name) in r.outputs.iter().enumerate() {
                let (f, d): (Vec<f64>, Vec<f64>) = r
                    .freqs_hz
                    .iter()
                    .zip(&r.h1_db[o])
                    .zip(&r.coherence[o])
                    .filter(|((f, _), c)| **c > 0.95 && **f >= f0 && **f <= f1)
                    .map(|((f, d), _)| (*f, *d))
                    .unzip();
                lp = lp.series(format!("{name} (time-domain H1)"), f, d);
            }
        }
        super::checks::write_plot(p, &lp)?;
        if !json {
            println!("wrote {}", p.display());
        }
    }
    Ok(code)
}

fn summary(res: &Frf) {
    println!(
        "FRF from '{}' ({:?}) at {} frequencies {:.3}–{:.3} Hz:",
        res.input,
        res.quantity,
        res.freqs_hz.len(),
        res.freqs_hz[0],
        res.freqs_hz[res.freqs_hz.len() - 1]
    );
    for (o, name) in res.outputs.iter().enumerate() {
        let db = res.db(o);
        let (imax, vmax) =
            db.iter().enumerate().fold(
                (0, f64::NEG_INFINITY),
                |a, (i, v)| if *v > a.1 { (i, *v) } else { a },
            );
        println!(
            "  {name:<28} peak {vmax:8.2} dB at {:.3} Hz; {:8.2} dB at {:.3} Hz; {:8.2} dB at {:.3} Hz",
            res.freqs_hz[imax],
            db[0],
            res.freqs_hz[0],
            db[db.len() - 1],
            res.freqs_hz[db.len() - 1]
        );
    }
}

/// Frequency response / transmissibility from one input to sensor outputs.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  emvib frf models/quarter_car.toml --input road --output body_acc.z --plot recordings/qc_frf.svg
  emvib frf models/quarter_car.toml --input road --output body_acc.z,travel --fmin 0.5 --fmax 50 --points 200 --csv recordings/qc_frf.csv
  emvib frf models/quarter_car.toml --input road --output body_acc.z --verify

Magnitudes in dB (20 lg of output unit per input unit), phase in degrees.")]
pub struct FrfCmd {
    #[command(flatten)]
    pub m: ModelArgs,
    /// Input name (an entry of [inputs]).
    #[arg(long)]
    pub input: String,
    /// Output channels, comma separated.
    #[arg(long, value_delimiter = ',', required = true)]
    pub output: Vec<String>,
    /// Lowest frequency of the log grid [Hz].
    #[arg(
        long,
        allow_negative_numbers = true,
        default_value_t = 0.1,
        value_name = "HZ"
    )]
    pub fmin: f64,
    /// Highest frequency of the log grid [Hz].
    #[arg(
        long,
        allow_negative_numbers = true,
        default_value_t = 100.0,
        value_name = "HZ"
    )]
    pub fmax: f64,
    /// Number of frequencies of the log grid.
    #[arg(long, default_value_t = 400)]
    pub points: usize,
    /// Also write the FRF as CSV (frequency [Hz], magnitude [dB], phase [deg] per output).
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Print JSON instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Plot file (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Also estimate H1 from a time-domain run and report the largest dB difference.
    #[arg(long)]
    pub verify: bool,
    /// RMS level of the --verify excitation (N, N m or m; default: 0.1 % of the
    /// weight for forces, 1 mm for road and prescribed motion).
    #[arg(long)]
    pub verify_rms: Option<f64>,
    /// Linearize at the URDF pose instead of static equilibrium.
    #[arg(long)]
    pub no_equilibrium: bool,
}

impl FrfCmd {
    pub fn exec(self) -> Result<u8> {
        let FrfCmd {
            m,
            input,
            output,
            fmin,
            fmax,
            points,
            csv,
            json,
            plot,
            verify,
            verify_rms,
            no_equilibrium,
        } = self;
        {
            super::checks::frf_args(fmin, fmax, points)?;
            let model = load(&m, &[])?;
            super::checks::outputs(
                &model,
                &[(csv.as_deref(), "--csv"), (plot.as_deref(), "--plot")],
            )?;
            let (mut w, _, _) = sim::prepare(model.clone(), !no_equilibrium)?;
            let lm = linearize(&mut w, std::slice::from_ref(&input), &output)?;
            let freqs = frf::log_grid(fmin, fmax, points);
            let res = frf::frf_fast(&lm, &input, &freqs);
            report(
                &model,
                &mut w,
                &lm,
                &res,
                csv.as_deref(),
                json,
                plot.as_deref(),
                verify,
                verify_rms,
            )
        }
    }
}

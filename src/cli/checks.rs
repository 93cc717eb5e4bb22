//! Checks of command-line values and outputs shared by the subcommands:
//! flags finite and in range, sizes against [`crate::model::validate`]'s
//! limits (lifted by the global `--allow-large`), outputs claimed against the
//! model's inputs ([`crate::record::output`]), and the exit of an
//! interrupted run.

use crate::error::{Error, Result};
use crate::model::Model;
use crate::model::validate;
use crate::record::output::{OutputSet, plot_format};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

static ALLOW_LARGE: AtomicBool = AtomicBool::new(false);

/// Sets the global `--allow-large`.
pub fn set_allow_large(on: bool) {
    ALLOW_LARGE.store(on, Ordering::Relaxed);
}

/// Whether `--allow-large` was given.
pub fn allow_large() -> bool {
    ALLOW_LARGE.load(Ordering::Relaxed)
}

/// `--duration` and `--dt` checked and turned into `--set` overrides.
pub fn run_flags(duration: Option<f64>, dt: Option<f64>) -> Result<Vec<String>> {
    let mut extra = Vec::new();
    if let Some(d) = duration {
        validate::positive("--duration", d)?;
        // `{:?}` writes every finite f64 as a TOML float, short and exact:
        // 0.2, 12.0, 1e300 (`{}` would write 1e300 as a 301-digit integer),
        // as the Python package spells the same override.
        extra.push(format!("scenario.duration={d:?}"));
    }
    if let Some(d) = dt {
        validate::positive("--dt", d)?;
        extra.push(format!("scenario.dt={d:?}"));
    }
    Ok(extra)
}

/// Steps and samples of the model's run against the limits.
pub fn run_size(model: &Model) -> Result<()> {
    validate::run_size(model, allow_large())
}

/// `--fmin`, `--fmax`, `--points` of `frf`.
pub fn frf_args(fmin: f64, fmax: f64, points: usize) -> Result<()> {
    validate::positive("--fmin", fmin)?;
    validate::positive("--fmax", fmax)?;
    if !(fmax > fmin && points >= 2) {
        return Err(Error::input(
            "--fmin/--fmax/--points",
            "need 0 < fmin < fmax and points ≥ 2",
        ));
    }
    validate::points("--points", points, allow_large())
}

/// Claims the outputs of a command on `model` (`None`: not asked for);
/// plot paths must end in `.png` or `.svg`.
pub fn outputs(model: &Model, paths: &[(Option<&Path>, &str)]) -> Result<()> {
    claim(OutputSet::for_model(model), paths)
}

/// The same for a command reading the given files.
pub fn outputs_of(inputs: &[&Path], paths: &[(Option<&Path>, &str)]) -> Result<()> {
    claim(OutputSet::new(inputs), paths)
}

fn claim(mut set: OutputSet, paths: &[(Option<&Path>, &str)]) -> Result<()> {
    for (p, what) in paths {
        if let Some(p) = p {
            if what.starts_with("--plot") {
                plot_format(p, what)?;
            }
            set.claim(p, what)?;
        }
    }
    Ok(())
}

/// Wheel loads and slip range of `tyre`: finite, loads in (0, 10·F_z0],
/// slips within ±10, points within the limit.
pub fn tyre_spec(spec: &crate::road::tyre::RigSpec, nominal_load: f64) -> Result<()> {
    let fz_max = 10.0 * nominal_load;
    for &fz in &spec.fz {
        if !(fz.is_finite() && fz > 0.0 && fz <= fz_max) {
            return Err(Error::input(
                "--fz",
                format!(
                    "{fz:e} N: wheel loads must be finite, > 0 and at most 10 × the nominal load F_z0 = {nominal_load} N ({fz_max} N), where the fit means something"
                ),
            ));
        }
    }
    for k in [spec.kappa_from, spec.kappa_to] {
        if !(k.is_finite() && k.abs() <= 10.0) {
            return Err(Error::input(
                "--slip",
                format!("{k}: slips must be finite and within ±10"),
            ));
        }
    }
    validate::points("--points", spec.points, allow_large())
}

/// Reports an interrupted run on stderr (also with `--quiet`); its exit code.
pub fn interrupted(s: &crate::sim::RunSummary) -> u8 {
    eprintln!(
        "emvib: interrupted by {} at t = {:.6} s after {} steps; the outputs hold everything up to then",
        crate::sim::interrupt::received().unwrap_or("a signal"),
        s.sim_time,
        s.steps
    );
    crate::sim::interrupt::EXIT_INTERRUPTED
}

/// What `run` checks beyond loading: the start state (equilibrium when the
/// scenario asks for it, the step against the stiffest mode) and the
/// scenario's excitation input. `check` calls it so that it refuses what
/// `run` refuses.
pub fn like_run(model: &std::sync::Arc<Model>) -> Result<Option<crate::sim::StepLimit>> {
    let (w, _, limit) = crate::sim::prepare(model.clone(), model.desc.scenario.equilibrium)?;
    if let Some(ex) = &model.desc.scenario.excitation {
        let Some(i) = w.inputs.iter().find(|i| i.name == ex.input) else {
            return Err(Error::input(
                &model.path,
                format!(
                    "scenario.excitation.input = '{}': no such entry in [inputs]",
                    ex.input
                ),
            ));
        };
        if matches!(i.kind, crate::world::InputKind::Prescribed { .. }) {
            return Err(Error::input(
                &model.path,
                "scenario.excitation: prescribed-motion inputs are driven by `emvib frf --verify`, not by a run",
            ));
        }
    }
    Ok(limit)
}

/// Writes a line plot to `p` as SVG or PNG by its extension (any other is
/// refused), through a locked partial file renamed when complete.
pub fn write_plot(p: &Path, lp: &crate::record::plot::LinePlot) -> Result<()> {
    let is_svg = plot_format(p, "--plot")? == "svg";
    crate::record::output::write_with(p, |tmp| {
        if is_svg {
            lp.write_svg(tmp)
        } else {
            lp.write_png(tmp)
        }
        .map_err(|e| e.to_string())
    })
}

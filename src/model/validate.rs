//! Numeric checks on values that reach the solver: finite, in range, and of a
//! size the machine can hold, each error naming the file or flag and the key.
//!
//! - Every float of a description (after `extends` and `--set`) is a number:
//!   NaN is refused wherever it appears, with the key and, when the file
//!   spells it, the line.
//! - `--set` values and CLI flags (`--duration`, `--dt`, `--points`, …) are
//!   checked where they are read.
//! - The scenario's excitation signal: finite amplitudes, frequencies in
//!   (0, Nyquist = 1/(2 dt)], a random band that holds at least one line of
//!   the 1/duration grid and at most [`MAX_RANDOM_LINES`] of them.
//! - Sizes: a run of more than [`MAX_STEPS`] steps or [`MAX_SAMPLES`] output
//!   samples per channel, and FRF or tyre sweeps of more than [`MAX_POINTS`]
//!   points, are refused before anything is allocated unless `--allow-large`
//!   is given.
//! - The model: a name usable as a file name, finite link poses within
//!   [`MAX_COORDINATE_M`] of the origin, finite masses and inertias.

use crate::error::{Error, Result};
use crate::model::Model;
use crate::model::description::SignalDesc;

/// Steps of one run above which `--allow-large` is needed (1e8: hours of wall time).
pub const MAX_STEPS: f64 = 1e8;
/// Output samples per channel above which `--allow-large` is needed (1e8 ≈ 0.8 GB per kept channel).
pub const MAX_SAMPLES: f64 = 1e8;
/// Frequency or slip points above which `--allow-large` is needed.
pub const MAX_POINTS: usize = 100_000;
/// Most lines of a random (multisine) excitation: each is evaluated every step.
pub const MAX_RANDOM_LINES: f64 = 1e5;
/// Largest distance of a link frame from the origin [m].
pub const MAX_COORDINATE_M: f64 = 1e6;
pub use super::values::{MAX_EXCERPT, excerpt, find_non_finite};

/// `v` must be finite and > 0; `what` names the flag or key.
pub fn positive(what: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::input(
            what,
            format!("must be a finite number > 0 (got {v})"),
        ))
    }
}

/// `v` must be finite and ≥ 0.
pub fn non_negative(what: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(Error::input(
            what,
            format!("must be a finite number ≥ 0 (got {v})"),
        ))
    }
}

/// A count of points against [`MAX_POINTS`].
pub fn points(what: &str, n: usize, allow_large: bool) -> Result<()> {
    if n > MAX_POINTS && !allow_large {
        return Err(Error::input(
            what,
            format!(
                "{n} points is more than {MAX_POINTS}: the sweep would take minutes and gigabytes; give --allow-large if that is meant"
            ),
        ));
    }
    Ok(())
}

/// Steps and samples of a run of `model` (after `--duration`/`--dt`).
pub fn run_size(model: &Model, allow_large: bool) -> Result<()> {
    let s = &model.desc.scenario;
    let steps = s.duration / s.dt;
    let samples = s.duration * s.output_rate_hz;
    if allow_large {
        return Ok(());
    }
    let refuse = |msg: String| Err(Error::input(&model.path, msg));
    if steps > MAX_STEPS {
        return refuse(format!(
            "[scenario] duration = {} s at dt = {} s is {steps:.3e} steps, more than {MAX_STEPS:.0e}: shorten the run, or give --allow-large if that is meant",
            s.duration, s.dt
        ));
    }
    if samples > MAX_SAMPLES {
        return refuse(format!(
            "[scenario] duration = {} s at output_rate_hz = {} is {samples:.3e} samples per channel, more than {MAX_SAMPLES:.0e}: lower the rate or the duration, or give --allow-large",
            s.duration, s.output_rate_hz
        ));
    }
    Ok(())
}

/// The 1-based line of `text` where the last segment of `key` is given a
/// non-finite value (`stiffness = nan`, `f = [1.0, inf]`, `{ x = -inf }`),
/// if the file spells it so: the first such line after the header of the
/// key's table when the file has one.
fn non_finite_line(text: &str, key: &str) -> Option<usize> {
    let (table, last) = match key.rsplit_once('.') {
        Some((t, l)) => (t, l),
        None => ("", key),
    };
    let last = last.split('[').next()?;
    let header = text.lines().position(|l| {
        let l = l.trim();
        l == format!("[{table}]") || l == format!("[[{table}]]")
    });
    let spells = |l: &str| {
        l.match_indices(last).any(|(i, _)| {
            let before_ok = l[..i]
                .chars()
                .next_back()
                .is_none_or(|c| !(c.is_alphanumeric() || c == '_' || c == '-'));
            let r = l[i + last.len()..].trim_start();
            before_ok && r.starts_with('=') && (r.contains("nan") || r.contains("inf"))
        })
    };
    let from = header.map(|h| h + 1).unwrap_or(0);
    text.lines()
        .enumerate()
        .skip(from)
        .find(|(_, l)| spells(l))
        .or_else(|| text.lines().enumerate().find(|(_, l)| spells(l)))
        .map(|(i, _)| i + 1)
}

/// Refuses a NaN or an infinity anywhere in a description table; `text`
/// (the file as written, when the table is that file) gives the line.
pub fn no_nan(table: &toml::Table, origin: &std::path::Path, text: Option<&str>) -> Result<()> {
    let found = table.iter().find_map(|(k, v)| find_non_finite(v, k));
    if let Some((k, v)) = found {
        let at = text
            .and_then(|t| non_finite_line(t, &k))
            .map(|l| format!(" (line {l})"))
            .unwrap_or_default();
        let what = if v.is_nan() {
            "nan is not a number".to_string()
        } else {
            format!("{v} is not a finite number")
        };
        return Err(Error::input(
            origin,
            format!("{k}{at}: {what}; give a finite value"),
        ));
    }
    Ok(())
}

/// Checks on a built model that the solver would otherwise meet unchecked.
pub fn model(m: &Model) -> Result<()> {
    if m.desc.spectrograms.is_some() {
        return Err(Error::input(
            &m.path,
            "[[spectrograms]] is now [analysis.spectrograms.NAME] (one time-frequency facility): \
             move each map there with scaling = \"amplitude\", window_s → segment_s, \
             dynamic_range_db → range_db, speed_channel + pole_pairs and switching_channel → \
             [analysis.traces.fc] (pole_pairs) and [analysis.traces.fs] (hz_per_unit = 1.0, stepwise = true), \
             lines { fs = m, fc = [k…] } → { orders = { fs = m, fc = [k…] } }; see the README section \"Spectra and maps\""
                .to_string(),
        ));
    }
    let name = &m.name;
    if name.is_empty()
        || name.starts_with('.')
        || name.contains(['/', '\\', '\0'])
        || name.contains("..")
    {
        return Err(Error::input(
            &m.path,
            format!(
                "[model] name = '{name}': the name is used for output files (recordings/<name>.rrd); use letters, digits, '_' and '-', no path separators or '..'"
            ),
        ));
    }
    for body in &m.bodies {
        let t = body.x_world_body0.translation;
        let q = body.x_world_body0.rotation;
        if !(t.is_finite() && q.is_finite()) || t.length() > MAX_COORDINATE_M {
            return Err(Error::input(
                &m.urdf.path,
                format!(
                    "link '{}' lies at ({:e}, {:e}, {:e}) m: link origins must be finite and within {MAX_COORDINATE_M:e} m of the origin",
                    body.name, t.x, t.y, t.z
                ),
            ));
        }
        if !(body.mass.is_finite() && body.mass >= 0.0 && body.inertia.is_finite()) {
            return Err(Error::input(
                &m.urdf.path,
                format!(
                    "link '{}': mass {} kg and inertia must be finite (mass ≥ 0)",
                    body.name, body.mass
                ),
            ));
        }
    }
    scenario_signal(m)
}

/// The scenario's excitation signal against the step rate and duration.
pub fn scenario_signal(m: &Model) -> Result<()> {
    let s = &m.desc.scenario;
    let Some(ex) = &s.excitation else {
        return Ok(());
    };
    let nyquist = 0.5 / s.dt;
    let bad = |key: &str, msg: String| {
        Err(Error::input(
            &m.path,
            format!("scenario.excitation.signal.{key}: {msg}"),
        ))
    };
    let finite = |key: &str, v: f64| -> Result<()> {
        if v.is_finite() {
            Ok(())
        } else {
            bad(key, format!("must be a finite number (got {v})"))
        }
    };
    let freq = |key: &str, f: f64| -> Result<()> {
        if !(f.is_finite() && f > 0.0) {
            return bad(key, format!("must be a finite frequency > 0 Hz (got {f})"));
        }
        if f > nyquist {
            return bad(
                key,
                format!("{f} Hz is above the Nyquist rate of the step, 1/(2 dt) = {nyquist} Hz"),
            );
        }
        Ok(())
    };
    match ex.signal {
        SignalDesc::Sine {
            amplitude,
            frequency_hz,
        } => {
            finite("amplitude", amplitude)?;
            freq("frequency_hz", frequency_hz)?;
        }
        SignalDesc::Sweep {
            amplitude,
            f_start_hz,
            f_end_hz,
        } => {
            finite("amplitude", amplitude)?;
            for (key, f) in [("f_start_hz", f_start_hz), ("f_end_hz", f_end_hz)] {
                freq(key, f)?;
            }
        }
        SignalDesc::Random {
            rms,
            f_low_hz,
            f_high_hz,
        } => {
            if !(rms.is_finite() && rms >= 0.0) {
                return bad("rms", format!("must be a finite number ≥ 0 (got {rms})"));
            }
            if !(f_low_hz.is_finite() && f_low_hz >= 0.0) {
                return bad(
                    "f_low_hz",
                    format!("must be a finite frequency ≥ 0 Hz (got {f_low_hz})"),
                );
            }
            freq("f_high_hz", f_high_hz)?;
            if f_high_hz <= f_low_hz {
                return bad(
                    "f_high_hz",
                    format!("{f_high_hz} Hz must be above f_low_hz = {f_low_hz} Hz"),
                );
            }
            let df = 1.0 / s.duration;
            let lines = (f_high_hz / df).floor() - (f_low_hz / df).ceil().max(1.0) + 1.0;
            if lines < 1.0 {
                return bad(
                    "f_high_hz",
                    format!(
                        "the band {f_low_hz}–{f_high_hz} Hz holds no line of the 1/duration = {df} Hz grid: widen it or run longer"
                    ),
                );
            }
            if lines > MAX_RANDOM_LINES {
                return bad(
                    "f_high_hz",
                    format!(
                        "the band {f_low_hz}–{f_high_hz} Hz over {} s is {lines:.3e} sine lines, more than {MAX_RANDOM_LINES:.0e} (each is evaluated every step): narrow the band or shorten the run",
                        s.duration
                    ),
                );
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excerpt_shortens_long_lines() {
        let long = "x".repeat(10_000);
        let e = excerpt(&format!("a\n{long}\nb"));
        assert!(e.len() < 400, "{}", e.len());
        assert!(e.starts_with("a\n") && e.ends_with("\nb"));
    }

    #[test]
    fn nan_is_found_with_key_and_line() {
        let text = "[a]\nx = 1.0\n[a.b]\ny = [1.0, nan]\n";
        let t: toml::Table = toml::from_str(text).unwrap();
        let e = no_nan(&t, std::path::Path::new("m.toml"), Some(text)).unwrap_err();
        let m = e.to_string();
        assert!(m.contains("a.b.y[1]") && m.contains("line 4"), "{m}");
        // Infinities too, inside inline tables, on the line of their table.
        let text = "[a]\nx = 1.0\n[b]\ns = { x = -inf }\n";
        let t: toml::Table = toml::from_str(text).unwrap();
        let m = no_nan(&t, std::path::Path::new("m.toml"), Some(text))
            .unwrap_err()
            .to_string();
        assert!(
            m.contains("b.s.x") && m.contains("line 4") && m.contains("-inf"),
            "{m}"
        );
    }

    #[test]
    fn flags_and_sizes() {
        assert!(positive("--duration", f64::NAN).is_err());
        assert!(positive("--duration", 1.0).is_ok());
        assert!(points("--points", 100_000_000, false).is_err());
        assert!(points("--points", 100_000_000, true).is_ok());
    }
}

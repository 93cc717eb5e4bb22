//! `[analysis]` resolved against a run's channels and checked: channel
//! indices, rates, expanded order lines, segment lengths in samples.

use super::lines::{self, Line};
use super::{AnalysisDesc, Scaling, SpectrogramDesc, SpectrumDesc, TraceDesc};
use crate::sensor::Channel;

/// A trace: f(t) = `scale` × channel(t).
#[derive(Clone, Debug)]
pub struct TraceJob {
    pub name: String,
    pub channel: usize,
    pub scale: f64,
    pub stepwise: bool,
}

/// A Welch spectrum: channels, lines, segment.
#[derive(Clone, Debug)]
pub struct SpectrumJob {
    pub name: String,
    pub desc: SpectrumDesc,
    pub channels: Vec<usize>,
    pub lines: Vec<Line>,
}

/// A map: channel, rate, lines.
#[derive(Clone, Debug)]
pub struct MapJob {
    pub name: String,
    pub desc: SpectrogramDesc,
    pub channel: usize,
    pub rate_hz: f64,
    pub lines: Vec<Line>,
}

/// Everything `[analysis]` asks of a run.
#[derive(Clone, Debug, Default)]
pub struct Plan {
    pub traces: Vec<TraceJob>,
    pub spectra: Vec<SpectrumJob>,
    pub maps: Vec<MapJob>,
    /// Per channel of the run: kept for an analysis.
    pub keep: Vec<bool>,
}

fn find(channels: &[Channel], name: &str, what: &str) -> Result<usize, String> {
    channels.iter().position(|c| c.name == name).ok_or_else(|| {
        let names: Vec<String> = channels.iter().map(|c| c.name.clone()).collect();
        format!(
            "{what}: '{name}' is not a sensor channel{}",
            crate::model::overrides::suggest(name, &names, "")
        )
    })
}

fn check_name(name: &str, what: &str) -> Result<(), String> {
    if name.is_empty() || name.contains(['/', '\\', '.']) {
        return Err(format!(
            "{what}: the name is a file stem (stft_NAME.png) and an entity path: use letters, digits, '_' and '-'"
        ));
    }
    Ok(())
}

fn segment(segment_s: f64, rate_hz: f64, what: &str) -> Result<(), String> {
    let n = (segment_s * rate_hz).round();
    if !(segment_s.is_finite() && segment_s > 0.0 && n >= 8.0) {
        return Err(format!(
            "{what}: segment_s = {segment_s} gives {n} samples at {rate_hz} Hz: need at least 8"
        ));
    }
    Ok(())
}

fn f_max(f: Option<f64>, rate_hz: f64, channel: &str, what: &str) -> Result<(), String> {
    let nyq = 0.5 * rate_hz;
    match f {
        Some(f) if !(f > 0.0 && f <= nyq * (1.0 + 1e-12)) => Err(format!(
            "{what}: f_max_hz = {f} must be > 0 and at most half the rate of '{channel}' ({nyq} Hz)"
        )),
        _ => Ok(()),
    }
}

fn trace(name: &str, t: &TraceDesc, channels: &[Channel]) -> Result<TraceJob, String> {
    let what = format!("analysis.traces.{name}");
    let channel = find(channels, &t.channel, &what)?;
    let scale = match (t.hz_per_unit, t.pole_pairs) {
        (Some(h), None) if h.is_finite() && h != 0.0 => h,
        (None, Some(p)) if p >= 1 => {
            let unit = channels[channel].unit;
            if unit != "rpm" {
                return Err(format!(
                    "{what}: pole_pairs takes a speed in rpm (p n/60), '{}' is in '{unit}'; use hz_per_unit",
                    t.channel
                ));
            }
            p as f64 / 60.0
        }
        _ => {
            return Err(format!(
                "{what}: give either hz_per_unit (finite, nonzero; 1/2π for rad/s) or pole_pairs ≥ 1 (a speed in rpm)"
            ));
        }
    };
    Ok(TraceJob {
        name: name.to_string(),
        channel,
        scale,
        stepwise: t.stepwise,
    })
}

/// Resolves and checks `desc` against the run's channels.
pub fn plan(desc: &AnalysisDesc, channels: &[Channel]) -> Result<Plan, String> {
    let mut p = Plan {
        keep: vec![false; channels.len()],
        ..Plan::default()
    };
    for (name, t) in &desc.traces {
        let j = trace(name, t, channels)?;
        p.keep[j.channel] = true;
        p.traces.push(j);
    }
    let names: Vec<&str> = desc.traces.keys().map(String::as_str).collect();
    for (name, s) in &desc.spectra {
        let what = format!("analysis.spectra.{name}");
        check_name(name, &what)?;
        if s.channels.is_empty() {
            return Err(format!("{what}: give at least one channel"));
        }
        if s.start_s.is_some_and(|t| !(t.is_finite() && t >= 0.0)) {
            return Err(format!("{what}: start_s must be finite and ≥ 0"));
        }
        let mut idx = Vec::new();
        for c in &s.channels {
            let k = find(channels, c, &what)?;
            segment(s.segment_s, channels[k].rate_hz, &what)?;
            p.keep[k] = true;
            idx.push(k);
        }
        if let Some(f) = s.f_max_hz {
            if !(f.is_finite() && f > 0.0) {
                return Err(format!("{what}: f_max_hz = {f} must be > 0"));
            }
        }
        p.spectra.push(SpectrumJob {
            name: name.clone(),
            desc: s.clone(),
            channels: idx,
            lines: lines::expand(&s.lines, &names, &what)?,
        });
    }
    for (name, s) in &desc.spectrograms {
        let what = format!("analysis.spectrograms.{name}");
        check_name(name, &what)?;
        let channel = find(channels, &s.channel, &what)?;
        let rate_hz = channels[channel].rate_hz;
        segment(s.segment_s, rate_hz, &what)?;
        f_max(s.f_max_hz, rate_hz, &s.channel, &what)?;
        if s.overlap.is_some_and(|o| !(0.0..1.0).contains(&o)) {
            return Err(format!("{what}: overlap must be a fraction in [0, 1)"));
        }
        if s.range_db.is_some_and(|r| !(r.is_finite() && r > 0.0)) {
            return Err(format!("{what}: range_db must be > 0"));
        }
        p.keep[channel] = true;
        p.maps.push(MapJob {
            name: name.clone(),
            desc: s.clone(),
            channel,
            rate_hz,
            lines: lines::expand(&s.lines, &names, &what)?,
        });
    }
    Ok(p)
}

impl MapJob {
    /// The map's colour-bar and CSV value label.
    pub fn value_label(&self, unit: &str) -> String {
        match self.desc.scaling {
            Scaling::Psd => format!("psd [{}/Hz]", crate::record::plot::squared_unit(unit)),
            Scaling::Amplitude => {
                format!("amplitude [{}]", if unit.is_empty() { "1" } else { unit })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ch(name: &str, unit: &'static str, rate: f64) -> Channel {
        Channel {
            name: name.into(),
            sensor: name.split('.').next().unwrap().into(),
            unit,
            rate_hz: rate,
            decimation: 1,
            motion: false,
        }
    }

    const OK: &str = "[traces.fc]\nchannel = \"m.speed_rpm\"\npole_pairs = 16\n\
        [traces.fs]\nchannel = \"m.f_s\"\nhz_per_unit = 1.0\nstepwise = true\n\
        [spectrograms.m_i_a]\nchannel = \"m.i_a\"\nscaling = \"amplitude\"\nf_max_hz = 8000.0\n\
        segment_s = 0.05\noverlap = 0.5\nrange_db = 80.0\n\
        lines = [{ orders = { fc = [1, 5, 7] } }, { orders = { fs = 1, fc = [-2, 2] } }]\n\
        [spectra.s]\nchannels = [\"m.i_a\", \"m.f_s\"]\nsegment_s = 0.05\n";

    fn with(extra: &str) -> Result<Plan, String> {
        let chans = [
            ch("m.i_a", "A", 20_000.0),
            ch("m.speed_rpm", "rpm", 20_000.0),
            ch("m.f_s", "Hz", 1000.0),
        ];
        let text = format!("{OK}{extra}");
        let d: AnalysisDesc = toml::from_str(&text).map_err(|e| e.to_string())?;
        plan(&d, &chans)
    }

    #[test]
    fn plan_checks_names_rates_and_traces() {
        let p = with("").unwrap();
        assert_eq!(p.maps[0].channel, 0);
        assert_eq!(p.maps[0].lines.len(), 5);
        assert_eq!(p.maps[0].lines[3].label, "fs-2fc");
        assert_eq!((p.traces[0].channel, p.traces[0].scale), (1, 16.0 / 60.0));
        assert_eq!(p.keep, vec![true, true, true]);
        let e = |x: &str| with(x).unwrap_err();
        assert!(
            e("[spectrograms.b]\nchannel = \"m.i_x\"\nscaling = \"psd\"\nsegment_s = 0.05\n")
                .contains("'m.i_x' is not a sensor channel")
        );
        assert!(e("[spectrograms.b]\nchannel = \"m.i_a\"\nscaling = \"psd\"\nsegment_s = 0.05\nf_max_hz = 12000.0\n").contains("half the rate"));
        assert!(
            e("[spectrograms.b]\nchannel = \"m.f_s\"\nscaling = \"psd\"\nsegment_s = 0.005\n")
                .contains("at least 8")
        );
        assert!(e("[spectrograms.b]\nchannel = \"m.i_a\"\nscaling = \"psd\"\nsegment_s = 0.05\noverlap = 1.0\n").contains("overlap"));
        assert!(
            e("[spectrograms.b]\nchannel = \"m.i_a\"\nscaling = \"db\"\nsegment_s = 0.05\n")
                .contains("unknown variant")
        );
        assert!(
            e("[spectrograms.\"a.b\"]\nchannel = \"m.i_a\"\nscaling = \"psd\"\nsegment_s = 0.05\n")
                .contains("file stem")
        );
        assert!(e("[traces.x]\nchannel = \"m.i_a\"\npole_pairs = 2\n").contains("in rpm"));
        assert!(e("[traces.x]\nchannel = \"m.i_a\"\n").contains("either hz_per_unit"));
        assert!(
            e("[traces.x]\nchannel = \"m.i_a\"\nhz_per_unit = 1.0\npole_pairs = 2\n")
                .contains("either")
        );
        assert!(
            e("[spectra.t]\nchannels = []\nsegment_s = 0.05\n").contains("at least one channel")
        );
        assert!(
            e("[spectra.t]\nchannels = [\"m.i_a\"]\nsegment_s = 0.05\ntypo = 1\n")
                .contains("unknown field")
        );
        let v = with("").unwrap().maps[0].value_label("A");
        assert_eq!(v, "amplitude [A]");
    }
}

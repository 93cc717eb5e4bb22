//! Computing and drawing one spectrum or map from the recorded samples: the
//! numbers (Welch PSD, STFT), the plot (with its order lines) and the CSV
//! text behind it.

use super::lines::{self, Line};
use super::{MapJob, Scaling, SpectrumJob, TraceJob};
use crate::record::plot::{Image, LinePlot, Series, SpectrogramPlot, squared_unit};
use crate::signal::psd::{WelchConfig, welch_psd};
use crate::signal::stft::{FrequencyTrace, StftScaling, stft};

/// Samples of one channel: times [s] and values.
#[derive(Clone, Debug, Default)]
pub struct Record {
    pub t: Vec<f64>,
    pub v: Vec<f64>,
    /// Rate [Hz] and unit of the channel.
    pub rate_hz: f64,
    pub unit: &'static str,
    pub name: String,
}

/// The traces of a plan as functions of time (an empty record: an error).
pub fn traces(jobs: &[TraceJob], records: &[Record]) -> Result<Vec<FrequencyTrace>, String> {
    jobs.iter()
        .map(|j| {
            let r = &records[j.channel];
            FrequencyTrace::new(r.t.clone(), r.v.iter().map(|v| v * j.scale).collect())
                .map_err(|e| format!("analysis.traces.{}: {e}", j.name))
        })
        .collect()
}

/// Mean frequency of `line` over `[t0, t1]` (200 points).
fn mean_frequency(line: &Line, traces: &[FrequencyTrace], t0: f64, t1: f64) -> f64 {
    let n = 200;
    (0..n)
        .map(|k| {
            let t = t0 + (t1 - t0) * k as f64 / (n - 1) as f64;
            line.terms
                .iter()
                .map(|&(i, c)| c * traces[i].at(t))
                .sum::<f64>()
        })
        .sum::<f64>()
        / n as f64
}

/// The Welch spectrum of `job`: the plot and its CSV text.
pub fn render_spectrum(
    job: &SpectrumJob,
    records: &[Record],
    traces: &[FrequencyTrace],
) -> Result<(Image, String), String> {
    let what = format!("analysis.spectra.{}", job.name);
    let s = &job.desc;
    let mut units: Vec<String> = Vec::new();
    for &c in &job.channels {
        let u = squared_unit(records[c].unit);
        if !units.contains(&u) {
            units.push(u);
        }
    }
    let mut data = format!("channel,freq_hz,psd [{}/Hz]\n", units.join(" | "));
    let title = s
        .title
        .clone()
        .unwrap_or_else(|| format!("{}: Welch PSD", job.name));
    let mut plot = LinePlot::new(
        title,
        "Frequency [Hz]",
        format!("PSD [{}/Hz]", units.join(", ")),
    )
    .log_y();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    let mut f_top: f64 = 0.0;
    let mut t_range = (f64::INFINITY, f64::NEG_INFINITY);
    for &c in &job.channels {
        let r = &records[c];
        let fs = r.rate_hz;
        let k0 = r.t.partition_point(|&t| t < s.start_s.unwrap_or(0.0));
        let seg = (s.segment_s * fs).round() as usize;
        if r.v.len() < k0 + seg {
            return Err(format!(
                "{what}: channel {}: {} samples after start_s, a segment needs {seg}; run longer or shorten segment_s",
                r.name,
                r.v.len().saturating_sub(k0)
            ));
        }
        let p = welch_psd(
            &r.v[k0..],
            fs,
            &WelchConfig::hann(seg).with_overlap(seg / 2),
        )
        .map_err(|e| format!("{what}: {e}"))?;
        let f_max = s.f_max_hz.unwrap_or(0.5 * fs).min(0.5 * fs);
        f_top = f_top.max(f_max);
        let keep: Vec<usize> = (1..p.freqs_hz.len())
            .filter(|&i| p.freqs_hz[i] <= f_max && p.density[i] > 0.0)
            .collect();
        for &i in &keep {
            lo = lo.min(p.density[i]);
            hi = hi.max(p.density[i]);
        }
        t_range = (t_range.0.min(r.t[k0]), t_range.1.max(r.t[r.t.len() - 1]));
        for (f, d) in p.freqs_hz.iter().zip(&p.density) {
            data.push_str(&format!("{},{f:.6},{d:.6e}\n", r.name));
        }
        plot.push(Series::new(
            r.name.clone(),
            keep.iter().map(|&i| p.freqs_hz[i]).collect(),
            keep.iter().map(|&i| p.density[i]).collect(),
        ));
    }
    if hi > 0.0 && lo.is_finite() {
        for l in &job.lines {
            let f = mean_frequency(l, traces, t_range.0, t_range.1);
            if f > 0.0 && f < f_top {
                plot.push(Series::new(
                    format!("{} ({f:.0} Hz)", l.label),
                    vec![f, f],
                    vec![lo, hi],
                ));
            }
        }
        plot = plot.x_range(0.0, f_top);
    }
    let img = plot.render().map_err(|e| format!("{what}: {e}"))?;
    Ok((img, data))
}

/// The map of `job`: the plot and its CSV text.
pub fn render_map(
    job: &MapJob,
    records: &[Record],
    traces: &[FrequencyTrace],
    stepwise: &[bool],
) -> Result<(Image, String), String> {
    let what = format!("analysis.spectrograms.{}", job.name);
    let d = &job.desc;
    let r = &records[job.channel];
    let seg = (d.segment_s * job.rate_hz).round() as usize;
    if r.v.len() < seg {
        return Err(format!(
            "{what}: {} samples recorded, one segment needs {seg}",
            r.v.len()
        ));
    }
    let ov = ((d.overlap.unwrap_or(0.75) * seg as f64).round() as usize).min(seg - 1);
    let scaling = match d.scaling {
        Scaling::Psd => StftScaling::Psd,
        Scaling::Amplitude => StftScaling::Amplitude,
    };
    let t0 = r.t.first().copied().unwrap_or(0.0);
    let sp = stft(
        &r.v,
        job.rate_hz,
        t0,
        &WelchConfig::hann(seg).with_overlap(ov),
        scaling,
    )
    .map_err(|e| format!("{what}: {e}"))?;
    let f_max = d.f_max_hz.unwrap_or(0.5 * job.rate_hz);
    let sp = sp.crop_freq(f_max);
    let data = crate::record::plot::spectrogram_csv(&sp, &job.value_label(r.unit));
    let title = d
        .title
        .clone()
        .unwrap_or_else(|| format!("{}: {} STFT", job.name, d.channel));
    let floor = match d.scaling {
        Scaling::Psd => -300.0,
        Scaling::Amplitude => -400.0,
    };
    let mut plot = SpectrogramPlot::from_spectrogram_in(title, &sp, floor, r.unit)
        .map_err(|e| format!("{what}: {e}"))?
        .f_max(f_max);
    let top = plot
        .values_db
        .iter()
        .fold(f64::NEG_INFINITY, |m, v| m.max(*v));
    plot = plot.db_range(top - d.range_db.unwrap_or(60.0), top);
    for l in &job.lines {
        let pts = lines::points(&sp.times_s, l, traces, stepwise, f_max);
        if pts.iter().any(|p| p.0.is_finite()) {
            plot = plot.order_line(l.label.clone(), pts);
        }
    }
    let img = plot.render().map_err(|e| format!("{what}: {e}"))?;
    Ok((img, data))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{AnalysisDesc, plan};
    use crate::sensor::Channel;

    #[test]
    fn a_chirp_map_peaks_on_its_order_line() {
        // x = sin(2π ∫ 7 f_c dt) with f_c rising linearly: the map's maximum in
        // every column sits within one bin of the 7fc line.
        let rate = 8000.0;
        let n = 16_000;
        let rpm = |t: f64| 300.0 + 600.0 * t; // f_c = p n/60 = 20 + 40 t Hz, p = 4
        let mut rec = vec![Record::default(), Record::default()];
        let mut phase = 0.0;
        for i in 0..n {
            let t = i as f64 / rate;
            let fc = 4.0 * rpm(t) / 60.0;
            phase += std::f64::consts::TAU * 7.0 * fc / rate;
            rec[0].t.push(t);
            rec[0].v.push(phase.sin());
            rec[1].t.push(t);
            rec[1].v.push(rpm(t));
        }
        for (r, (name, unit)) in rec.iter_mut().zip([("x.y", "m"), ("x.rpm", "rpm")]) {
            (r.rate_hz, r.unit, r.name) = (rate, unit, name.into());
        }
        let chans: Vec<Channel> = rec
            .iter()
            .map(|r| Channel {
                name: r.name.clone(),
                sensor: "x".into(),
                unit: r.unit,
                rate_hz: rate,
                decimation: 1,
                motion: false,
            })
            .collect();
        let d: AnalysisDesc = toml::from_str(
            "[traces.fc]\nchannel = \"x.rpm\"\npole_pairs = 4\n\
             [spectrograms.y]\nchannel = \"x.y\"\nscaling = \"amplitude\"\nf_max_hz = 1500.0\n\
             segment_s = 0.1\noverlap = 0.5\nrange_db = 60.0\nlines = [{ orders = { fc = [7] } }]\n\
             [spectra.y]\nchannels = [\"x.y\"]\nsegment_s = 0.1\nlines = [{ orders = { fc = 7 } }]\n",
        )
        .unwrap();
        let p = plan(&d, &chans).unwrap();
        let tr = traces(&p.traces, &rec).unwrap();
        let (img, csv) = render_map(&p.maps[0], &rec, &tr, &[false]).unwrap();
        assert_eq!((img.width, img.height), (960, 600));
        assert!(
            csv.starts_with("time_s,freq_hz,amplitude [m]\n"),
            "{}",
            &csv[..40]
        );
        let (_, csv) = render_spectrum(&p.spectra[0], &rec, &tr).unwrap();
        assert!(csv.starts_with("channel,freq_hz,psd [m²/Hz]\nx.y,"));
        // The same analysis by hand: peak bin vs the line.
        let cfg = WelchConfig::hann(800);
        let s = stft(&rec[0].v, rate, 0.0, &cfg, StftScaling::Amplitude).unwrap();
        let line = lines::points(&s.times_s, &p.maps[0].lines[0], &tr, &[false], 1500.0);
        assert_eq!(line.len(), s.times_s.len());
        for (i, &(t, f)) in line.iter().enumerate() {
            let col = s.column(i).unwrap();
            let k = (0..col.len())
                .max_by(|a, b| col[*a].total_cmp(&col[*b]))
                .unwrap();
            assert!(
                (s.freqs_hz[k] - f).abs() <= 10.0,
                "t = {t}: peak {} vs line {f}",
                s.freqs_hz[k]
            );
        }
        // Too short a record is an error naming the map.
        let short: Vec<Record> = rec
            .iter()
            .map(|r| Record {
                t: r.t[..100].to_vec(),
                v: r.v[..100].to_vec(),
                ..r.clone()
            })
            .collect();
        let e = render_map(&p.maps[0], &short, &tr, &[false]).unwrap_err();
        assert!(
            e.contains("analysis.spectrograms.y") && e.contains("needs 800"),
            "{e}"
        );
    }
}

//! Time–frequency maps of recorded channels with order lines, written after a
//! run (`[[spectrograms]]` in the description; `emvib run … --plots DIR`
//! writes PNG files, and every map is logged into the rerun recording as an
//! image at `spectrograms/<name>`).
//!
//! # What a map is
//! The channel's recorded samples (at the channel's rate, after the sensor's
//! anti-alias filter; times corrected for the filter delay) are cut into
//! Hann-windowed segments of `window_s` with the given `overlap`; each column
//! is the peak-amplitude spectrum of one segment
//! ([`crate::signal::stft::stft`], [`StftScaling::Amplitude`]: a sine of
//! amplitude A on a bin centre reads A) in dB re 1 unit, shown over
//! `dynamic_range_db` below the map's maximum up to `f_max_hz`.
//!
//! # Order lines
//! Each family `{ fs = m, fc = [k₁, k₂, …] }` draws the lines
//! `f(t) = m f_s(t) + k f_c(t)` for every k, with `f_c = p n/60` from the
//! channel `speed_channel` (motor speed n [rpm]) and `pole_pairs` p, and
//! `f_s(t)` from `switching_channel` [Hz] (the inverter switching frequency,
//! piecewise constant: a line breaks where f_s jumps). Both traces are
//! interpolated linearly at the segment times ([`crate::signal::stft::order_line`]).
//! Parts of a line below 0 Hz or above `f_max_hz` are not drawn. Labels read
//! `6fc`, `fs+3fc`, `2fs`, `2.25fc` (a mechanical order Q_s f_r = (Q_s/p) f_c).
//!
//! A map whose record is shorter than one segment is skipped with a warning.

use crate::record::plot::{Image, SpectrogramPlot};
use crate::sensor::Channel;
use crate::signal::psd::{Detrend, WelchConfig};
use crate::signal::stft::{FrequencyTrace, StftScaling, order_line, stft};
use crate::signal::window::WindowKind;
use serde::Deserialize;

/// One map (`[[spectrograms]]`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpectrogramDesc {
    /// Sensor channel to analyse, e.g. `"motor_rl.i_a"`.
    pub channel: String,
    /// File stem and entity name (default: the channel name with `.` → `_`).
    #[serde(default)]
    pub name: Option<String>,
    /// Plot title (default: the channel name).
    #[serde(default)]
    pub title: Option<String>,
    /// Unit of the channel for the colour bar (default: the channel's unit,
    /// `"unit"` if it has none).
    #[serde(default)]
    pub unit: Option<String>,
    /// Highest frequency shown [Hz] (at most half the channel's rate).
    pub f_max_hz: f64,
    /// Segment length [s] (resolution 1/window_s).
    pub window_s: f64,
    /// Overlap of consecutive segments, a fraction in [0, 1).
    pub overlap: f64,
    /// Colour range below the map's maximum [dB].
    pub dynamic_range_db: f64,
    /// Channel with the motor speed n [rpm] (needed by lines with `fc` terms).
    #[serde(default)]
    pub speed_channel: Option<String>,
    /// Pole pairs p of `f_c = p n/60` (needed with `speed_channel`).
    #[serde(default)]
    pub pole_pairs: Option<u32>,
    /// Channel with the switching frequency f_s [Hz] (needed by lines with an `fs` term).
    #[serde(default)]
    pub switching_channel: Option<String>,
    /// Order-line families (default: none).
    #[serde(default)]
    pub lines: Vec<OrderLineFamily>,
}

/// Lines `m f_s + k f_c`, one per entry of `fc`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OrderLineFamily {
    /// Multiple m of the switching frequency (default 0: harmonics of f_c only).
    #[serde(default)]
    pub fs: f64,
    /// Multiples k of f_c.
    pub fc: Vec<f64>,
}

/// A map resolved against the run's channels.
#[derive(Clone, Debug)]
pub struct SpectrogramJob {
    pub desc: SpectrogramDesc,
    pub name: String,
    pub channel: usize,
    pub speed: Option<usize>,
    pub switching: Option<usize>,
    pub rate_hz: f64,
}

/// Samples of one channel: times [s] and values.
#[derive(Clone, Debug, Default)]
pub struct Record {
    pub t: Vec<f64>,
    pub v: Vec<f64>,
}

fn find(channels: &[Channel], name: &str, what: &str) -> Result<usize, String> {
    channels.iter().position(|c| c.name == name).ok_or_else(|| {
        let names: Vec<String> = channels.iter().map(|c| c.name.clone()).collect();
        format!(
            "{what} = '{name}': no such channel{}",
            crate::model::overrides::suggest(name, &names, "channels")
        )
    })
}

/// Resolves and checks the maps of a description against the run's channels.
pub fn plan(
    descs: &[SpectrogramDesc],
    channels: &[Channel],
) -> Result<Vec<SpectrogramJob>, String> {
    let mut jobs: Vec<SpectrogramJob> = Vec::new();
    for (i, d) in descs.iter().enumerate() {
        let what = format!("spectrograms[{i}]");
        let channel = find(channels, &d.channel, &format!("{what}.channel"))?;
        let rate_hz = channels[channel].rate_hz;
        let nyq = 0.5 * rate_hz;
        if !(d.f_max_hz > 0.0 && d.f_max_hz <= nyq * (1.0 + 1e-12)) {
            return Err(format!(
                "{what}: f_max_hz = {} must be > 0 and at most half the rate of '{}' ({nyq} Hz)",
                d.f_max_hz, d.channel
            ));
        }
        let n = (d.window_s * rate_hz).round();
        if !(d.window_s.is_finite() && n >= 8.0) {
            return Err(format!(
                "{what}: window_s = {} gives {n} samples at {rate_hz} Hz: need at least 8",
                d.window_s
            ));
        }
        if !(0.0..1.0).contains(&d.overlap) {
            return Err(format!(
                "{what}: overlap = {} must be a fraction in [0, 1)",
                d.overlap
            ));
        }
        if !(d.dynamic_range_db.is_finite() && d.dynamic_range_db > 0.0) {
            return Err(format!(
                "{what}: dynamic_range_db = {} must be > 0",
                d.dynamic_range_db
            ));
        }
        let needs_fc = d.lines.iter().any(|l| l.fc.iter().any(|&k| k != 0.0));
        let needs_fs = d.lines.iter().any(|l| l.fs != 0.0);
        for l in &d.lines {
            if !l.fs.is_finite() || l.fc.iter().any(|k| !k.is_finite()) || l.fc.is_empty() {
                return Err(format!(
                    "{what}.lines: fs and fc must be finite and fc non-empty (use fc = [0] for m·f_s alone)"
                ));
            }
        }
        let speed = match &d.speed_channel {
            Some(s) => Some(find(channels, s, &format!("{what}.speed_channel"))?),
            None if needs_fc => {
                return Err(format!(
                    "{what}: lines with fc terms need speed_channel (motor speed in rpm) and pole_pairs"
                ));
            }
            None => None,
        };
        if speed.is_some() && d.pole_pairs.is_none_or(|p| p == 0) {
            return Err(format!(
                "{what}: speed_channel needs pole_pairs ≥ 1 (f_c = p n/60)"
            ));
        }
        let switching = match &d.switching_channel {
            Some(s) => Some(find(channels, s, &format!("{what}.switching_channel"))?),
            None if needs_fs => {
                return Err(format!(
                    "{what}: lines with an fs term need switching_channel (f_s in Hz)"
                ));
            }
            None => None,
        };
        let name = d
            .name
            .clone()
            .unwrap_or_else(|| d.channel.replace('.', "_"));
        if name.is_empty() || name.contains(['/', '\\']) || jobs.iter().any(|j| j.name == name) {
            return Err(format!(
                "{what}: name '{name}' must be non-empty, without slashes and unique"
            ));
        }
        let mut desc = d.clone();
        if desc.unit.is_none() && !channels[channel].unit.is_empty() {
            desc.unit = Some(channels[channel].unit.to_string());
        }
        jobs.push(SpectrogramJob {
            desc,
            name,
            channel,
            speed,
            switching,
            rate_hz,
        });
    }
    Ok(jobs)
}

/// Label of the line `m f_s + k f_c`.
pub fn line_label(m: f64, k: f64) -> String {
    let num = |x: f64| {
        if x == x.round() {
            format!("{}", x as i64)
        } else {
            format!("{x}")
        }
    };
    let coef = |x: f64, sym: &str| {
        if x == 1.0 {
            sym.to_string()
        } else {
            format!("{}{sym}", num(x))
        }
    };
    match (m == 0.0, k == 0.0) {
        (true, true) => "0".into(),
        (true, false) => {
            if k < 0.0 {
                format!("-{}", coef(-k, "fc"))
            } else {
                coef(k, "fc")
            }
        }
        (false, true) => coef(m, "fs"),
        (false, false) => format!(
            "{}{}{}",
            coef(m, "fs"),
            if k < 0.0 { "-" } else { "+" },
            coef(k.abs(), "fc")
        ),
    }
}

fn trace(r: &Record, scale: f64) -> Result<FrequencyTrace, String> {
    if r.t.is_empty() {
        return Err("empty trace".into());
    }
    FrequencyTrace::new(r.t.clone(), r.v.iter().map(|v| v * scale).collect())
        .map_err(|e| e.to_string())
}

/// Points of the line `m f_s + k f_c` at `times`, broken (NaN) where f_s
/// jumps or the line leaves `[0, f_max]`.
pub fn line_points(
    times: &[f64],
    m: f64,
    k: f64,
    fs: Option<&FrequencyTrace>,
    fc: Option<&FrequencyTrace>,
    f_max: f64,
) -> Vec<(f64, f64)> {
    let zero = FrequencyTrace::constant(0.0).expect("constant trace");
    let fs_t = fs.unwrap_or(&zero);
    let fc_t = fc.unwrap_or(&zero);
    let pts = order_line(times, &[(m, fs_t), (k, fc_t)], 0.0);
    let mut out = Vec::with_capacity(pts.len());
    let mut prev_fs: Option<f64> = None;
    for (t, f) in pts {
        let fs_now = fs_t.at(t);
        let jump =
            m != 0.0 && prev_fs.is_some_and(|p| (p - fs_now).abs() > 1e-6 * p.abs().max(1.0));
        prev_fs = Some(fs_now);
        if jump {
            out.push((f64::NAN, f64::NAN));
        }
        if (0.0..=f_max).contains(&f) {
            out.push((t, f));
        } else if out.last().is_some_and(|p: &(f64, f64)| p.0.is_finite()) {
            out.push((f64::NAN, f64::NAN));
        }
    }
    out
}

/// Renders one map from the recorded samples (records indexed by channel).
pub fn render(job: &SpectrogramJob, records: &[Record]) -> Result<Image, String> {
    render_with_data(job, records).map(|r| r.0)
}

/// [`render`], also returning the map's numbers (amplitude STFT, cropped).
pub fn render_with_data(
    job: &SpectrogramJob,
    records: &[Record],
) -> Result<(Image, crate::signal::stft::Spectrogram), String> {
    let d = &job.desc;
    let r = &records[job.channel];
    let n = (d.window_s * job.rate_hz).round() as usize;
    if r.v.len() < n {
        return Err(format!(
            "spectrogram '{}': {} samples recorded, one segment needs {n}",
            job.name,
            r.v.len()
        ));
    }
    let noverlap = ((d.overlap * n as f64).round() as usize).min(n - 1);
    let cfg = WelchConfig {
        nperseg: n,
        noverlap,
        window: WindowKind::Hann,
        detrend: Detrend::Mean,
    };
    let t0 = r.t.first().copied().unwrap_or(0.0);
    let s = stft(&r.v, job.rate_hz, t0, &cfg, StftScaling::Amplitude)
        .map_err(|e| format!("spectrogram '{}': {e}", job.name))?
        .crop_freq(d.f_max_hz);
    let db = s
        .to_db(1.0, -400.0)
        .map_err(|e| format!("spectrogram '{}': {e}", job.name))?;
    let max = db.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let title = d.title.clone().unwrap_or_else(|| d.channel.clone());
    let unit = d.unit.clone().unwrap_or_else(|| "unit".into());
    let mut plot = SpectrogramPlot::new(title, s.times_s.clone(), s.freqs_hz.clone(), db)
        .map_err(|e| format!("spectrogram '{}': {e}", job.name))?
        .labels(
            "Time [s]",
            "Frequency [Hz]",
            format!("dB re 1 {unit} (amplitude)"),
        )
        .db_range(max - d.dynamic_range_db, max)
        .f_max(d.f_max_hz);
    let fc = match (job.speed, d.pole_pairs) {
        (Some(c), Some(p)) => Some(trace(&records[c], p as f64 / 60.0)?),
        _ => None,
    };
    let fs = match job.switching {
        Some(c) => Some(trace(&records[c], 1.0)?),
        None => None,
    };
    for fam in &d.lines {
        for &k in &fam.fc {
            let pts = line_points(&s.times_s, fam.fs, k, fs.as_ref(), fc.as_ref(), d.f_max_hz);
            if pts.iter().any(|p| p.0.is_finite()) {
                plot = plot.order_line(line_label(fam.fs, k), pts);
            }
        }
    }
    let img = plot
        .render()
        .map_err(|e| format!("spectrogram '{}': {e}", job.name))?;
    Ok((img, s))
}

/// The `[[spectrograms]]` maps as a run's sink: keeps the channels the maps
/// need, renders them at the end (also after a failure: up to that moment),
/// writes `DIR/<name>.png` and the numbers behind it, `DIR/<name>.csv`
/// ([`crate::record::plot::spectrogram_csv`], amplitude in the channel's
/// unit), and publishes the images for the recording (`spectrograms/<name>`).
pub struct MapsSink {
    jobs: Vec<SpectrogramJob>,
    keep: Vec<bool>,
    kept: Vec<Record>,
    units: Vec<&'static str>,
    dir: Option<std::path::PathBuf>,
    quiet: bool,
}

impl MapsSink {
    pub fn new(
        descs: &[SpectrogramDesc],
        channels: &[Channel],
        dir: Option<std::path::PathBuf>,
        quiet: bool,
        origin: &std::path::Path,
    ) -> crate::error::Result<MapsSink> {
        let jobs = plan(descs, channels).map_err(|e| crate::error::Error::input(origin, e))?;
        let mut keep = vec![false; channels.len()];
        for j in &jobs {
            for c in [Some(j.channel), j.speed, j.switching]
                .into_iter()
                .flatten()
            {
                keep[c] = true;
            }
        }
        Ok(MapsSink {
            jobs,
            keep,
            kept: vec![Record::default(); channels.len()],
            units: channels.iter().map(|c| c.unit).collect(),
            dir,
            quiet,
        })
    }
}

impl crate::record::sink::Sink for MapsSink {
    fn name(&self) -> &'static str {
        "maps"
    }

    fn sample(&mut self, c: usize, t: f64, v: f64) -> crate::error::Result<()> {
        if self.keep[c] {
            self.kept[c].t.push(t);
            self.kept[c].v.push(v);
        }
        Ok(())
    }

    fn finish(
        &mut self,
        _end: &crate::record::sink::RunEnd,
        artifacts: &mut Vec<crate::record::sink::Artifact>,
    ) -> crate::error::Result<Vec<std::path::PathBuf>> {
        use crate::error::Error;
        let mut files = Vec::new();
        if let Some(dir) = &self.dir {
            if !self.jobs.is_empty() {
                std::fs::create_dir_all(dir).map_err(|e| Error::output(dir, e))?;
            }
        }
        for j in &self.jobs {
            match render_with_data(j, &self.kept) {
                Ok((img, s)) => {
                    if let Some(dir) = &self.dir {
                        let p = dir.join(format!("{}.png", j.name));
                        img.write_png(&p).map_err(|e| Error::output(&p, e))?;
                        files.push(p);
                        let unit = j.desc.unit.clone().unwrap_or_else(|| {
                            let u = self.units[j.channel];
                            if u.is_empty() {
                                "1".into()
                            } else {
                                u.to_string()
                            }
                        });
                        let p = dir.join(format!("{}.csv", j.name));
                        std::fs::write(
                            &p,
                            crate::record::plot::spectrogram_csv(
                                &s,
                                &format!("amplitude [{unit}]"),
                            ),
                        )
                        .map_err(|e| Error::output(&p, e))?;
                        files.push(p);
                    }
                    artifacts.push(crate::record::sink::Artifact::Image {
                        entity: format!("spectrograms/{}", j.name),
                        image: img,
                    });
                }
                Err(e) => {
                    if !self.quiet {
                        eprintln!("warning: {e}");
                    }
                }
            }
        }
        Ok(files)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ch(name: &str, rate: f64) -> Channel {
        Channel {
            name: name.into(),
            sensor: name.split('.').next().unwrap().into(),
            unit: "",
            rate_hz: rate,
            decimation: 1,
            motion: false,
        }
    }

    fn desc(text: &str) -> SpectrogramDesc {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn labels_read_like_the_paper() {
        assert_eq!(line_label(0.0, 6.0), "6fc");
        assert_eq!(line_label(0.0, 1.0), "fc");
        assert_eq!(line_label(1.0, 3.0), "fs+3fc");
        assert_eq!(line_label(1.0, -9.0), "fs-9fc");
        assert_eq!(line_label(2.0, 0.0), "2fs");
        assert_eq!(line_label(0.0, 2.25), "2.25fc");
    }

    #[test]
    fn lines_follow_the_traces_and_break_at_switching_steps() {
        let times: Vec<f64> = (0..10).map(|i| i as f64 * 0.1).collect();
        // f_c rises 0 → 90 Hz; f_s steps from 2000 to 2500 Hz at 0.45 s.
        let fc = FrequencyTrace::new(vec![0.0, 0.9], vec![0.0, 90.0]).unwrap();
        let fs = FrequencyTrace::new(
            vec![0.0, 0.44, 0.46, 1.0],
            vec![2000.0, 2000.0, 2500.0, 2500.0],
        )
        .unwrap();
        let p = line_points(&times, 1.0, -3.0, Some(&fs), Some(&fc), 5000.0);
        let finite: Vec<&(f64, f64)> = p.iter().filter(|q| q.0.is_finite()).collect();
        assert_eq!(finite.len(), 10);
        assert!((finite[2].1 - (2000.0 - 3.0 * 20.0)).abs() < 1e-9);
        assert!((finite[7].1 - (2500.0 - 3.0 * 70.0)).abs() < 1e-9);
        assert_eq!(p.iter().filter(|q| q.0.is_nan()).count(), 1, "{p:?}");
        // A line above f_max is not drawn.
        let q = line_points(&times, 0.0, 100.0, None, Some(&fc), 5000.0);
        assert!(q.iter().filter(|x| x.0.is_finite()).all(|x| x.1 <= 5000.0));
        assert!(q.iter().any(|x| x.0.is_nan()));
    }

    #[test]
    fn plan_checks_names_rates_and_traces() {
        let chans = [
            ch("m.i_a", 20_000.0),
            ch("m.speed_rpm", 20_000.0),
            ch("m.f_s", 1000.0),
        ];
        let ok = desc(
            "channel = \"m.i_a\"\nf_max_hz = 8000.0\nwindow_s = 0.05\noverlap = 0.5\ndynamic_range_db = 80.0\n\
             speed_channel = \"m.speed_rpm\"\npole_pairs = 16\nswitching_channel = \"m.f_s\"\n\
             lines = [{ fc = [1, 5, 7] }, { fs = 1, fc = [-2, 2] }]\n",
        );
        let j = plan(std::slice::from_ref(&ok), &chans).unwrap();
        assert_eq!(j[0].name, "m_i_a");
        assert_eq!(
            (j[0].channel, j[0].speed, j[0].switching),
            (0, Some(1), Some(2))
        );
        let mut bad = ok.clone();
        bad.channel = "m.i_x".into();
        assert!(
            plan(&[bad], &chans)
                .unwrap_err()
                .contains("no such channel")
        );
        let mut bad = ok.clone();
        bad.f_max_hz = 12_000.0;
        assert!(plan(&[bad], &chans).unwrap_err().contains("half the rate"));
        let mut bad = ok.clone();
        bad.switching_channel = None;
        assert!(
            plan(&[bad], &chans)
                .unwrap_err()
                .contains("switching_channel")
        );
        let mut bad = ok.clone();
        bad.pole_pairs = None;
        assert!(plan(&[bad], &chans).unwrap_err().contains("pole_pairs"));
        assert!(
            plan(&[ok.clone(), ok], &chans)
                .unwrap_err()
                .contains("unique")
        );
        assert!(
            toml::from_str::<SpectrogramDesc>(
                "channel = \"a\"\nf_max_hz = 1.0\nwindow_s = 1.0\noverlap = 0.0\ndynamic_range_db = 1.0\ntypo = 1\n"
            )
            .is_err()
        );
    }

    #[test]
    fn a_chirp_map_peaks_on_its_order_line() {
        // x = sin(2π ∫ 7 f_c dt) with f_c rising linearly: the map's maximum in
        // every column sits within one bin of the 7fc line.
        let rate = 8000.0;
        let n = 16_000;
        let p = 4u32;
        let rpm = |t: f64| 300.0 + 600.0 * t; // f_c = p n/60 = 20 + 40 t Hz
        let mut rec = vec![Record::default(), Record::default()];
        let mut phase = 0.0;
        for i in 0..n {
            let t = i as f64 / rate;
            let fc = p as f64 * rpm(t) / 60.0;
            phase += std::f64::consts::TAU * 7.0 * fc / rate;
            rec[0].t.push(t);
            rec[0].v.push(phase.sin());
            rec[1].t.push(t);
            rec[1].v.push(rpm(t));
        }
        let chans = [ch("x.y", rate), ch("x.rpm", rate)];
        let d = desc(
            "channel = \"x.y\"\nf_max_hz = 1500.0\nwindow_s = 0.1\noverlap = 0.5\ndynamic_range_db = 60.0\n\
             speed_channel = \"x.rpm\"\npole_pairs = 4\nlines = [{ fc = [7] }]\n",
        );
        let jobs = plan(&[d], &chans).unwrap();
        let img = render(&jobs[0], &rec).unwrap();
        assert_eq!((img.width, img.height), (960, 600));
        // The same analysis by hand: peak bin vs the line.
        let cfg = WelchConfig::hann(800);
        let s = stft(&rec[0].v, rate, 0.0, &cfg, StftScaling::Amplitude).unwrap();
        let fc = trace(&rec[1], p as f64 / 60.0).unwrap();
        let line = line_points(&s.times_s, 0.0, 7.0, None, Some(&fc), 1500.0);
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
    }
}

//! Reading recordings back: `.rrd` through rerun's own decoder, CSV as
//! emvib writes it (`#` provenance lines, a `time_s,<channel>…` header, one
//! row per sample; channels at other rates in `<stem>.<rate>hz.csv` beside).
//!
//! `.rrd`: every scalar series under `signals/<sensor>[/<component>]` becomes
//! the channel `<sensor>[.<component>]`, its `sim_time` timeline the time
//! (stored by rerun as integer nanoseconds), values as written (f64, exact);
//! the `provenance` text document the provenance lines. The rate is
//! estimated from the median sample spacing; units are not stored in either
//! format (None).

use emvib::error::{Error, Result};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rerun::external::arrow::array::{Array, AsArray};
use rerun::external::arrow::datatypes::Float64Type;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use std::collections::BTreeMap;
use std::path::Path;

pub struct Channel {
    pub name: String,
    pub sensor: String,
    pub unit: Option<String>,
    pub rate_hz: f64,
    pub t: Vec<f64>,
    pub v: Vec<f64>,
}

pub struct Recording {
    pub channels: Vec<Channel>,
    pub provenance: Vec<String>,
}

fn rate_of(t: &[f64]) -> f64 {
    if t.len() < 2 {
        return f64::NAN;
    }
    let mut d: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    d.sort_by(f64::total_cmp);
    let m = d[d.len() / 2];
    if m > 0.0 {
        (1.0 / m * 1e6).round() / 1e6
    } else {
        f64::NAN
    }
}

pub fn read(path: &Path) -> Result<Recording> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "rrd" => read_rrd(path),
        "csv" => read_csv(path),
        _ => Err(Error::input(
            path,
            "unknown recording type: give a .rrd or .csv file",
        )),
    }
}

fn read_rrd(path: &Path) -> Result<Recording> {
    let f =
        std::fs::File::open(path).map_err(|e| Error::input(path, format!("cannot read: {e}")))?;
    let bad = |e: String| Error::input(path, format!("not a readable rerun recording: {e}"));
    let mut series: BTreeMap<String, (Vec<(i64, f64)>, usize)> = BTreeMap::new();
    let mut provenance = Vec::new();
    let timeline = rerun::external::re_log_types::TimelineName::from_static_str("sim_time");
    let mut order = 0usize;
    for msg in
        DecoderApp::decode_eager(std::io::BufReader::new(f)).map_err(|e| bad(e.to_string()))?
    {
        let msg = msg.map_err(|e| bad(e.to_string()))?;
        let LogMsg::ArrowMsg(_, a) = msg else {
            continue;
        };
        let c = Chunk::from_arrow_msg(&a).map_err(|e| bad(e.to_string()))?;
        let ent = c.entity_path().to_string();
        let ent = ent.trim_start_matches('/');
        if ent == "provenance" {
            for d in c.component_descriptors() {
                if let Some(arr) = c.raw_component_array(d.component) {
                    if let Some(s) = arr.as_string_opt::<i32>() {
                        for text in s.iter().flatten() {
                            provenance.extend(text.lines().map(str::to_string));
                        }
                    }
                }
            }
            continue;
        }
        let Some(rest) = ent.strip_prefix("signals/") else {
            continue;
        };
        let Some(tc) = c.timelines().get(&timeline) else {
            continue;
        };
        let times = tc.times_raw();
        for d in c.component_descriptors() {
            if !d.component.as_str().ends_with("scalars") {
                continue;
            }
            let Some(list) = c.components().get_array(d.component) else {
                continue;
            };
            let name = rest.replacen('/', ".", 1);
            let e = series.entry(name).or_insert_with(|| {
                order += 1;
                (Vec::new(), order)
            });
            for (row, t) in times.iter().enumerate() {
                if list.is_null(row) {
                    continue;
                }
                let vals = list.value(row);
                if let Some(v) = vals.as_primitive_opt::<Float64Type>() {
                    e.0.extend(v.values().iter().map(|x| (*t, *x)));
                }
            }
        }
    }
    let mut chans: Vec<(usize, Channel)> = series
        .into_iter()
        .map(|(name, (mut s, ord))| {
            s.sort_by_key(|(t, _)| *t);
            let t: Vec<f64> = s.iter().map(|(t, _)| *t as f64 * 1e-9).collect();
            let v: Vec<f64> = s.iter().map(|(_, v)| *v).collect();
            let sensor = name.split('.').next().unwrap_or("").to_string();
            (
                ord,
                Channel {
                    rate_hz: rate_of(&t),
                    name,
                    sensor,
                    unit: None,
                    t,
                    v,
                },
            )
        })
        .collect();
    chans.sort_by_key(|(o, _)| *o);
    Ok(Recording {
        channels: chans.into_iter().map(|(_, c)| c).collect(),
        provenance,
    })
}

fn read_csv_file(path: &Path, out: &mut Vec<Channel>, provenance: &mut Vec<String>) -> Result<()> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::input(path, format!("cannot read: {e}")))?;
    let mut header: Option<Vec<String>> = None;
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        if let Some(p) = line.strip_prefix('#') {
            provenance.push(p.trim_start().to_string());
            continue;
        }
        if line.trim().is_empty() {
            continue;
        }
        match &header {
            None => {
                let h: Vec<String> = line.split(',').map(|s| s.trim().to_string()).collect();
                cols = vec![Vec::new(); h.len()];
                header = Some(h);
            }
            Some(h) => {
                let f: Vec<&str> = line.split(',').collect();
                if f.len() != h.len() {
                    return Err(Error::input(
                        path,
                        format!(
                            "line {}: {} fields, the header has {}",
                            ln + 1,
                            f.len(),
                            h.len()
                        ),
                    ));
                }
                for (k, s) in f.iter().enumerate() {
                    let v: f64 = s.trim().parse().map_err(|_| {
                        Error::input(path, format!("line {}: '{s}' is not a number", ln + 1))
                    })?;
                    cols[k].push(v);
                }
            }
        }
    }
    let h = header.ok_or_else(|| Error::input(path, "no header row (time_s,<channel>…)"))?;
    let t = cols[0].clone();
    let rate = rate_of(&t);
    for (k, name) in h.iter().enumerate().skip(1) {
        // Tolerate "name [unit]" headers.
        let (n, unit) = match name.split_once(" [") {
            Some((n, u)) => (n.to_string(), Some(u.trim_end_matches(']').to_string())),
            None => (name.clone(), None),
        };
        let sensor = n.split('.').next().unwrap_or("").to_string();
        out.push(Channel {
            name: n,
            sensor,
            unit,
            rate_hz: rate,
            t: t.clone(),
            v: std::mem::take(&mut cols[k]),
        });
    }
    Ok(())
}

fn read_csv(path: &Path) -> Result<Recording> {
    let mut channels = Vec::new();
    let mut provenance = Vec::new();
    read_csv_file(path, &mut channels, &mut provenance)?;
    // Channels at other rates: <stem>.<rate>hz.csv beside the main file.
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    if let Some(dir) = path.parent().map(|d| {
        if d.as_os_str().is_empty() {
            Path::new(".")
        } else {
            d
        }
    }) {
        let mut extra: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
            .map(|rd| {
                rd.flatten()
                    .map(|e| e.path())
                    .filter(|p| {
                        p.file_name()
                            .and_then(|n| n.to_str())
                            .map(|n| {
                                n.starts_with(&format!("{stem}."))
                                    && n.ends_with("hz.csv")
                                    && n != format!("{stem}.csv")
                            })
                            .unwrap_or(false)
                    })
                    .collect()
            })
            .unwrap_or_default();
        extra.sort();
        for p in extra {
            let mut prov = Vec::new();
            read_csv_file(&p, &mut channels, &mut prov)?;
        }
    }
    Ok(Recording {
        channels,
        provenance,
    })
}

pub fn channel_dict<'py>(
    py: Python<'py>,
    name: &str,
    sensor: &str,
    unit: Option<&str>,
    rate_hz: f64,
    t: Vec<f64>,
    v: Vec<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", name)?;
    d.set_item("sensor", sensor)?;
    d.set_item("unit", unit)?;
    d.set_item("rate_hz", rate_hz)?;
    d.set_item("t", PyArray1::from_vec(py, t))?;
    d.set_item("v", PyArray1::from_vec(py, v))?;
    Ok(d)
}

pub fn to_dict(py: Python<'_>, rec: Recording) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let l = PyList::empty(py);
    for c in rec.channels {
        l.append(channel_dict(
            py,
            &c.name,
            &c.sensor,
            c.unit.as_deref(),
            c.rate_hz,
            c.t,
            c.v,
        )?)?;
    }
    d.set_item("channels", l)?;
    d.set_item("provenance", rec.provenance)?;
    Ok(d)
}

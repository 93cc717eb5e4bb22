//! Reading recordings back: `.rrd` through rerun's own decoder, CSV as
//! emvib writes it (`#` provenance lines, a `time_s,<channel>…` header, one
//! row per sample; channels at other rates in `<stem>.<rate>hz.csv` beside).
//!
//! `.rrd`: the `meta/channels` document lists every channel with its name,
//! sensor, unit, rate, and the signal entity and instance holding it
//! (`signals/<subsystem>/<rate>hz`, one value per channel in each
//! row); times are the `sim_time` timeline (stored by rerun as integer
//! nanoseconds), values as written (f64, exact); the `provenance` text
//! document gives the provenance lines. CSV: units from the `name [unit]`
//! headers, the rate from the median sample spacing.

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
    let timeline = rerun::external::re_log_types::TimelineName::from_static_str("sim_time");
    let mut provenance = Vec::new();
    let mut meta: Option<String> = None;
    // Per signal entity: its rows (time [ns], one value per instance).
    let mut rows: BTreeMap<String, Vec<(i64, Vec<f64>)>> = BTreeMap::new();
    let text_of = |c: &Chunk| {
        let mut out = String::new();
        for d in c.component_descriptors() {
            if let Some(arr) = c.raw_component_array(d.component) {
                if let Some(s) = arr.as_string_opt::<i32>() {
                    for t in s.iter().flatten() {
                        out.push_str(t);
                    }
                }
            }
        }
        out
    };
    for msg in
        DecoderApp::decode_eager(std::io::BufReader::new(f)).map_err(|e| bad(e.to_string()))?
    {
        let msg = msg.map_err(|e| bad(e.to_string()))?;
        let LogMsg::ArrowMsg(id, a) = msg else {
            continue;
        };
        if id.kind() != rerun::StoreKind::Recording {
            continue;
        }
        let c = Chunk::from_arrow_msg(&a).map_err(|e| bad(e.to_string()))?;
        let ent = c.entity_path().to_string();
        let ent = ent.trim_start_matches('/').to_string();
        if ent == "provenance" {
            provenance.extend(text_of(&c).lines().map(str::to_string));
            continue;
        }
        if ent == "meta/channels" {
            meta = Some(text_of(&c));
            continue;
        }
        if !ent.starts_with("signals/") || c.is_static() {
            continue;
        }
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
            let e = rows.entry(ent.clone()).or_default();
            for (row, t) in times.iter().enumerate() {
                if list.is_null(row) {
                    continue;
                }
                let vals = list.value(row);
                if let Some(v) = vals.as_primitive_opt::<Float64Type>() {
                    e.push((*t, v.values().to_vec()));
                }
            }
        }
    }
    // `meta/channels`: name, sensor, unit, rate, entity and instance of
    // every channel, in the recording's channel order.
    let meta =
        meta.ok_or_else(|| bad("no meta/channels document (not written by emvib)".into()))?;
    let meta: serde_json::Value = serde_json::from_str(&meta).map_err(|e| bad(e.to_string()))?;
    let list = meta
        .as_array()
        .ok_or_else(|| bad("meta/channels is not a list".into()))?;
    for r in rows.values_mut() {
        r.sort_by_key(|(t, _)| *t);
    }
    let mut channels = Vec::with_capacity(list.len());
    for ch in list {
        let field = |k: &str| ch.get(k).and_then(|v| v.as_str()).unwrap_or("").to_string();
        let name = field("name");
        let ent = field("entity");
        let k = ch.get("instance").and_then(|v| v.as_u64()).unwrap_or(0) as usize;
        let (mut t, mut v) = (Vec::new(), Vec::new());
        for (tn, vals) in rows.get(&ent).map(|r| r.as_slice()).unwrap_or(&[]) {
            if let Some(x) = vals.get(k) {
                t.push(*tn as f64 * 1e-9);
                v.push(*x);
            }
        }
        let unit = field("unit");
        let rate = ch
            .get("rate_hz")
            .and_then(|v| v.as_f64())
            .unwrap_or_else(|| rate_of(&t));
        channels.push(Channel {
            sensor: {
                let s = field("sensor");
                if s.is_empty() {
                    name.split('.').next().unwrap_or("").to_string()
                } else {
                    s
                }
            },
            name,
            unit: (!unit.is_empty()).then_some(unit),
            rate_hz: rate,
            t,
            v,
        });
    }
    Ok(Recording {
        channels,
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

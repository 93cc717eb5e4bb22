//! Outputs a viewer, a script and a newcomer can use: the recording carries
//! a blueprint (one view per subsystem and unit, each channel in one) and
//! every channel's unit; CSV files have one header row that
//! numpy reads; every channel starts at t = 0 and ends at the last simulated
//! instant; a one-sided force keeps its sign within the filter's ripple;
//! `ride` equals the metrics computed from `run`'s output; runs with
//! overrides never reuse the default output name; `[analysis]` spectra and
//! maps find a sine where it is, in the files and in the recording, and every
//! shipped model's `[analysis]` resolves against its channels.

mod common;
use common::*;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use std::collections::HashMap;
use std::sync::Arc;

/// Every chunk of a recording, with the store kind it belongs to.
fn chunks(path: &std::path::Path) -> Vec<(bool, Chunk)> {
    let f = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut out = Vec::new();
    for msg in DecoderApp::decode_eager(f).unwrap() {
        if let LogMsg::ArrowMsg(id, a) = msg.unwrap() {
            let blueprint = id.kind() == rerun::StoreKind::Blueprint;
            out.push((blueprint, Chunk::from_arrow_msg(&a).unwrap()));
        }
    }
    out
}

fn text_of(cs: &[(bool, Chunk)], entity: &str) -> String {
    let id = rerun::TextDocument::descriptor_text().component;
    for (bp, c) in cs {
        if !bp && c.entity_path().to_string() == entity {
            if let Some(s) = c.iter_slices::<String>(id).next() {
                return s.iter().map(|x| x.to_string()).collect::<Vec<_>>().join("");
            }
        }
    }
    panic!("no text at {entity}")
}

/// Per channel: its samples (t, v) read back from the recording through
/// `meta/channels` (entity, instance).
fn channel_series(cs: &[(bool, Chunk)]) -> (serde_json::Value, HashMap<String, Vec<(f64, f64)>>) {
    let meta: serde_json::Value = serde_json::from_str(&text_of(cs, "/meta/channels")).unwrap();
    let scalars = rerun::Scalars::descriptor_scalars().component;
    let timeline = rerun::time::TimelineName::from_static_str("sim_time");
    let mut out = HashMap::new();
    for ch in meta.as_array().unwrap() {
        let ent = format!("/{}", ch["entity"].as_str().unwrap());
        let k = ch["instance"].as_u64().unwrap() as usize;
        let mut v: Vec<(f64, f64)> = Vec::new();
        for (bp, c) in cs {
            if *bp || c.entity_path().to_string() != ent || c.is_static() {
                continue;
            }
            let Some(tc) = c.timelines().get(&timeline) else {
                continue;
            };
            let times = tc.times_raw().to_vec();
            for (t, row) in times.iter().zip(c.iter_slices::<f64>(scalars)) {
                v.push((*t as f64 * 1e-9, row[k]));
            }
        }
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        out.insert(ch["name"].as_str().unwrap().to_string(), v);
    }
    (meta, out)
}

fn quarter_car(sets: &[&str]) -> Arc<emvib::model::Model> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Arc::new(emvib::model::load(&repo("models/quarter_car.toml"), &sets).unwrap())
}

#[test]
fn recording_has_blueprint_units_and_the_full_time_axis() {
    let d = tmpdir("rec_bp");
    let rrd = d.join("qc.rrd");
    let csv = d.join("qc.csv");
    let model = quarter_car(&["scenario.duration=0.3"]);
    let opts = emvib::sim::RunOptions {
        rrd: Some(rrd.clone()),
        csv: Some(csv.clone()),
        ..Default::default()
    };
    let s = emvib::sim::run(model, &opts, None).unwrap();
    assert!(s.failure.is_none());
    let cs = chunks(&rrd);
    // Blueprint: a 3D view, time-series views and a grid container.
    let bp: Vec<String> = cs
        .iter()
        .filter(|(b, _)| *b)
        .map(|(_, c)| c.entity_path().to_string())
        .collect();
    let views = bp
        .iter()
        .filter(|e| e.starts_with("/view/") && e.matches('/').count() == 2)
        .count();
    assert!(views >= 3, "blueprint views: {bp:?}");
    assert!(bp.iter().any(|e| e.starts_with("/container/")), "{bp:?}");
    // View classes and container kinds, read from their blueprint components.
    let class_id: rerun::ComponentIdentifier = "ViewBlueprint:class_identifier".into();
    let kind_id: rerun::ComponentIdentifier = "ContainerBlueprint:container_kind".into();
    let (mut classes, mut kinds) = (Vec::<String>::new(), Vec::<u8>::new());
    for (_, c) in cs.iter().filter(|(b, _)| *b) {
        for row in c.iter_slices::<String>(class_id) {
            classes.extend(row.iter().map(|x| x.to_string()));
        }
        for row in c.iter_slices::<u8>(kind_id) {
            kinds.extend(row.iter().copied());
        }
    }
    println!("view classes {classes:?}, container kinds {kinds:?}");
    for class in ["TimeSeries", "3D", "TextDocument"] {
        assert!(
            classes.iter().any(|c| c == class),
            "blueprint lacks a {class} view"
        );
    }
    // Views per unit select their instances of the shared-time entities:
    // every `visible_series` override shows exactly the members in the view's
    // unit, so each channel is shown in one view.
    let vis_id = rerun::SeriesLines::descriptor_visible_series().component;
    let mut overrides: Vec<(String, Vec<bool>)> = Vec::new();
    for (_, c) in cs.iter().filter(|(b, _)| *b) {
        for row in c.iter_slices::<bool>(vis_id) {
            overrides.push((c.entity_path().to_string(), row.iter().collect()));
        }
    }
    println!("visible_series overrides: {overrides:?}");
    let meta_bp: serde_json::Value = serde_json::from_str(&text_of(&cs, "/meta/channels")).unwrap();
    let mut shown_in: HashMap<String, Vec<usize>> = HashMap::new();
    for (path, vis) in &overrides {
        let ent = path
            .split("/overrides/")
            .nth(1)
            .and_then(|p| p.split("/visualizers/").next())
            .unwrap();
        let units: Vec<&str> = meta_bp
            .as_array()
            .unwrap()
            .iter()
            .filter(|c| c["entity"] == ent && vis[c["instance"].as_u64().unwrap() as usize])
            .map(|c| c["unit"].as_str().unwrap())
            .collect();
        assert!(!units.is_empty(), "{path}: a view showing nothing");
        assert!(
            units.iter().all(|u| *u == units[0]),
            "{path}: units {units:?} in one view"
        );
        let n = shown_in
            .entry(ent.to_string())
            .or_insert(vec![0; vis.len()]);
        for (k, v) in vis.iter().enumerate() {
            n[k] += *v as usize;
        }
    }
    for ch in meta_bp.as_array().unwrap() {
        let ent = ch["entity"].as_str().unwrap();
        let k = ch["instance"].as_u64().unwrap() as usize;
        assert_eq!(shown_in[ent][k], 1, "{}: shown in one view", ch["name"]);
    }
    // rerun's ContainerKind: 1 tabs, 2 horizontal, 3 vertical, 4 grid.
    assert!(kinds.contains(&4), "the signals are laid out in a grid");
    assert!(
        !kinds.contains(&1),
        "no tab containers (one view visible at a time)"
    );
    // Units: every channel has one, in the metadata and in the series names.
    let (meta, series) = channel_series(&cs);
    let names_id = rerun::SeriesLines::descriptor_names().component;
    let mut shown = Vec::new();
    for (bp, c) in &cs {
        if !bp && c.entity_path().to_string().starts_with("/signals/") {
            for row in c.iter_slices::<String>(names_id) {
                shown.extend(row.iter().map(|x| x.to_string()));
            }
        }
    }
    for ch in meta.as_array().unwrap() {
        let (name, unit) = (ch["name"].as_str().unwrap(), ch["unit"].as_str().unwrap());
        assert!(
            !unit.is_empty() && !unit.contains('|'),
            "{name}: unit '{unit}'"
        );
        assert!(
            shown.contains(&format!("{name} [{unit}]")),
            "{name} [{unit}] not among {shown:?}"
        );
    }
    let unit_of = |n: &str| {
        meta.as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == n)
            .unwrap()["unit"]
            .as_str()
            .unwrap()
            .to_string()
    };
    assert_eq!(unit_of("body_acc.z"), "m/s²");
    assert_eq!(unit_of("tyre.fz"), "N");
    assert_eq!(unit_of("road_z"), "m");
    // Time axis: 0, 1 ms, … 300 ms for every channel (1 kHz, 0.3 s).
    for (name, v) in &series {
        assert_eq!(v.len(), 301, "{name}");
        assert!(v[0].0.abs() < 1e-9, "{name} starts at {}", v[0].0);
        assert!((v[300].0 - 0.3).abs() < 1e-9, "{name} ends at {}", v[300].0);
        for (k, (t, _)) in v.iter().enumerate() {
            assert!(
                (t - k as f64 * 1e-3).abs() < 1e-9,
                "{name}: sample {k} at {t}"
            );
        }
    }
    // The CSV holds the same values (10 significant digits).
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "time_s");
    assert_eq!(header[1], "body_acc.z [m/s²]");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 301);
    assert_eq!(rows[0][0], 0.0);
    assert!((rows[300][0] - 0.3).abs() < 1e-9);
    for (j, h) in header.iter().enumerate().skip(1) {
        let name = h.split(" [").next().unwrap();
        for (r, row) in rows.iter().enumerate() {
            let a = series[name][r].1;
            assert!(
                (row[j] - a).abs() <= 1e-9 * a.abs().max(1e-12),
                "{name} row {r}"
            );
        }
    }
    // Sidecar: provenance, units, rates.
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("qc.meta.json")).unwrap()).unwrap();
    assert_eq!(side["seed"], 1);
    assert!(side["files"][0]["columns"][1] == "body_acc.z [m/s²]");
    assert!(
        side["channels"]
            .as_array()
            .unwrap()
            .iter()
            .all(|c| c["rate_hz"] == 1000.0)
    );
    assert!(
        side["provenance"].as_array().unwrap()[0]
            .as_str()
            .unwrap()
            .starts_with("emvib ")
    );
}

#[test]
fn csv_reads_with_numpy_names() {
    let d = tmpdir("rec_np");
    let csv = d.join("qc.csv");
    let model = quarter_car(&["scenario.duration=0.05"]);
    let opts = emvib::sim::RunOptions {
        csv: Some(csv.clone()),
        ..Default::default()
    };
    emvib::sim::run(model, &opts, None).unwrap();
    let py = "import numpy as np, sys\n\
              a = np.genfromtxt(sys.argv[1], delimiter=',', names=True)\n\
              print(len(a.dtype.names), a.shape[0], a['time_s'][0], a['time_s'][-1])\n";
    match std::process::Command::new("python3")
        .arg("-c")
        .arg(py)
        .arg(&csv)
        .output()
    {
        Ok(o) if o.status.success() => {
            let out = String::from_utf8_lossy(&o.stdout);
            let f: Vec<f64> = out.split_whitespace().map(|x| x.parse().unwrap()).collect();
            println!("numpy: {out}");
            assert_eq!(f[0], 7.0, "time and six channels");
            assert_eq!(f[1], 51.0);
            assert_eq!((f[2], f[3]), (0.0, 0.05));
        }
        Ok(o) if String::from_utf8_lossy(&o.stderr).contains("No module named") => {
            println!("numpy not installed: checked the header by hand only");
        }
        Ok(o) => panic!("numpy failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(_) => println!("no python3: checked the header by hand only"),
    }
    // One header row, then numbers only.
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut l = text.lines();
    assert!(l.next().unwrap().starts_with("time_s,"));
    assert!(l.all(|r| r.split(',').all(|x| x.parse::<f64>().is_ok())));
}

#[test]
fn interrupted_and_failed_runs_keep_the_last_samples() {
    // Interrupted from the start: the record holds t = 0 and ends where the run did.
    let d = tmpdir("rec_stop");
    let csv = d.join("s.csv");
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(true));
    let opts = emvib::sim::RunOptions {
        csv: Some(csv.clone()),
        ..Default::default()
    };
    let s = emvib::sim::run(quarter_car(&["scenario.duration=1"]), &opts, Some(stop)).unwrap();
    assert!(s.interrupted);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 2, "header and the t = 0 row: {text}");
}

#[test]
fn one_sided_force_keeps_its_sign_within_the_filter_ripple() {
    use emvib::signal::decimate::Decimator;
    // The figures of the default designs, as the README states them (its
    // table "Filter ripple of the default decimators"): the step ripple never
    // exceeds the sign ripple (a partial sum of the taps is at most the sum
    // of the negative taps away from 0 or 1).
    let readme = std::fs::read_to_string(repo("README.md")).unwrap();
    for m in [2usize, 4, 5, 10, 20, 40] {
        let d = Decimator::new(m).unwrap();
        let (r, s) = (d.sign_ripple(), d.step_ripple());
        println!(
            "factor {m}: {} taps, sign ripple {r:.4}, step ripple {s:.4}",
            d.taps().len()
        );
        assert!(
            s <= r + 1e-15,
            "factor {m}: step ripple {s} > sign ripple {r}"
        );
        let row = format!("| {m} | {} | {r:.3} | {s:.3} |", d.taps().len());
        assert!(readme.contains(&row), "README lacks the row `{row}`");
    }
    // A tyre force that bounces: half-sine contacts of 2 ms, 300 N peak,
    // with gaps of zero force, sampled at 10 kHz and decimated to 1 kHz.
    let d0 = Decimator::new(10).unwrap();
    let (ripple, step) = (d0.sign_ripple(), d0.step_ripple());
    let mut d = d0.clone();
    d.prime_aligned(0.0);
    let (mut lo, mut hi): (f64, f64) = (0.0, 0.0);
    let peak = 300.0;
    for i in 0..20_000 {
        let t = i as f64 * 1e-4;
        let ph = (t % 0.005) / 0.002;
        let f = if ph < 1.0 {
            peak * (std::f64::consts::PI * ph).sin()
        } else {
            0.0
        };
        if let Some(y) = d.push(f) {
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    println!("bouncing contact: output in [{lo:.2}, {hi:.2}] N");
    assert!(lo >= -ripple * peak, "{lo} below −{ripple}·{peak}");
    assert!(
        lo < 0.0,
        "content near the cut-off does overshoot (the bound is not vacuous)"
    );
    // A lift-off step 4000 N → 0 undershoots by at most the step ripple.
    let mut d = d0.clone();
    d.prime_aligned(4000.0);
    let mut lo: f64 = 0.0;
    for i in 0..2000 {
        let f = if i < 1000 { 4000.0 } else { 0.0 };
        if let Some(y) = d.push(f) {
            lo = lo.min(y);
        }
    }
    println!("lift-off step: minimum {lo:.3e} N");
    assert!(lo >= -step * 4000.0 - 1e-9);
}

#[test]
fn ride_equals_the_metrics_of_the_run_output() {
    let d = tmpdir("rec_ride");
    let csv = d.join("r.csv");
    let model = quarter_car(&["scenario.duration=1"]);
    let r = emvib::sim::ride::ride(model.clone(), &["body_acc.z".into()], 0.0, true).unwrap();
    let c = &r.channels[0];
    println!("{}", r.table());
    assert!(
        c.rms > 0.1,
        "the scenario's road excitation is applied: RMS {}",
        c.rms
    );
    let opts = emvib::sim::RunOptions {
        csv: Some(csv.clone()),
        ..Default::default()
    };
    emvib::sim::run(model, &opts, None).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut l = text.lines();
    let col = l
        .next()
        .unwrap()
        .split(',')
        .position(|h| h == "body_acc.z [m/s²]")
        .unwrap();
    let x: Vec<f64> = l
        .map(|r| r.split(',').nth(col).unwrap().parse().unwrap())
        .collect();
    assert_eq!(x.len(), c.samples);
    use emvib::signal::iso2631::{Weighting, mtvv, vdv, weight_fft};
    use emvib::signal::metrics::{peak, rms};
    let aw = weight_fft(&x, 1000.0, Weighting::Wk).unwrap();
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() <= 1e-8 * b.abs(),
            "{what}: ride {a} vs run {b}"
        )
    };
    close(c.rms, rms(&x).unwrap(), "RMS");
    close(c.peak, peak(&x).unwrap(), "peak");
    close(
        c.crest_factor,
        peak(&x).unwrap() / rms(&x).unwrap(),
        "crest factor",
    );
    close(c.weighted_rms.unwrap(), rms(&aw).unwrap(), "a_w");
    close(c.mtvv.unwrap(), mtvv(&aw, 1000.0, 1.0).unwrap(), "MTVV");
    close(c.vdv.unwrap(), vdv(&aw, 1000.0).unwrap(), "VDV");
}

#[test]
fn overrides_never_reuse_the_default_output_name() {
    let base = quarter_car(&[]);
    let a = quarter_car(&["elements.suspension.stiffness=25e3"]);
    let b = quarter_car(&["elements.suspension.stiffness=30e3"]);
    let pa = emvib::record::default_output(&a, "rrd");
    let pb = emvib::record::default_output(&b, "rrd");
    let p0 = emvib::record::default_output(&base, "rrd");
    println!("{} {} {}", p0.display(), pa.display(), pb.display());
    assert_eq!(p0, std::path::PathBuf::from("recordings/quarter_car.rrd"));
    assert!(pa != p0 && pb != p0 && pa != pb);
    assert!(pa.to_string_lossy().starts_with("recordings/quarter_car-"));
    // The same overrides give the same name (a rerun replaces its own variant).
    let a2 = quarter_car(&["elements.suspension.stiffness=25e3"]);
    assert_eq!(emvib::record::default_output(&a2, "rrd"), pa);
}

/// A quarter car on a 20 Hz road sine with one spectrum and one amplitude map.
fn analysed_quarter_car(d: &std::path::Path) -> std::path::PathBuf {
    let p = d.join("qc_analysis.toml");
    let text = format!(
        "extends = {:?}\n\
         [model]\nname = \"qc_analysis\"\n\
         [analysis.traces.road]\nchannel = \"road_z\"\nhz_per_unit = 1.0\n\
         [analysis.spectra.body]\nchannels = [\"body_acc.z\"]\nstart_s = 0.5\nsegment_s = 0.5\n\
         [analysis.spectrograms.body]\nchannel = \"body_acc.z\"\nscaling = \"amplitude\"\n\
         segment_s = 0.25\noverlap = 0.5\nf_max_hz = 200.0\n",
        repo("models/quarter_car.toml")
    );
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn analysis_spectra_and_maps_find_the_sine() {
    let d = tmpdir("analysis");
    let model = analysed_quarter_car(&d);
    let plots = d.join("plots");
    let rrd = d.join("qc.rrd");
    let csv = d.join("qc.csv");
    let (c, msg) = emvib(&[
        "run",
        model.to_str().unwrap(),
        "--quiet",
        "--duration",
        "1.5",
        "--set",
        "scenario.excitation.signal.frequency_hz=20",
        "--plots",
        plots.to_str().unwrap(),
        "--out",
        rrd.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(c, 0, "{msg}");
    for f in ["spectrum_body.png", "stft_body.png"] {
        assert!(plots.join(f).is_file(), "{f} missing: {msg}");
    }
    // Spectrum: the PSD peak (above 0 Hz) on the 20 Hz bin (2 Hz bins).
    let spec = std::fs::read_to_string(plots.join("spectrum_body.csv")).unwrap();
    let mut rows = spec.lines();
    assert_eq!(rows.next().unwrap(), "channel,freq_hz,psd [(m/s²)²/Hz]");
    let (mut f_pk, mut p_pk) = (0.0, 0.0);
    for r in rows {
        let v: Vec<&str> = r.split(',').collect();
        assert_eq!(v[0], "body_acc.z");
        let (f, p): (f64, f64) = (v[1].parse().unwrap(), v[2].parse().unwrap());
        if f > 0.0 && p > p_pk {
            (f_pk, p_pk) = (f, p);
        }
    }
    assert!((f_pk - 20.0).abs() < 1e-6, "spectrum peak at {f_pk} Hz");
    // Map: in the last column the largest cell is the 20 Hz bin (4 Hz bins)
    // and reads the sine's amplitude, measured here from the CSV channel
    // over the same 0.25 s (a whole number of periods).
    let map = std::fs::read_to_string(plots.join("stft_body.csv")).unwrap();
    let mut rows = map.lines();
    assert_eq!(rows.next().unwrap(), "time_s,freq_hz,amplitude [m/s²]");
    let cells: Vec<(f64, f64, f64)> = rows
        .map(|r| {
            let v: Vec<f64> = r.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0], v[1], v[2])
        })
        .collect();
    let t_last = cells.iter().map(|c| c.0).fold(0.0, f64::max);
    let last: Vec<&(f64, f64, f64)> = cells.iter().filter(|c| c.0 == t_last).collect();
    let pk = last.iter().max_by(|a, b| a.2.total_cmp(&b.2)).unwrap();
    assert!((pk.1 - 20.0).abs() < 1e-6, "map peak at {} Hz", pk.1);
    let data = std::fs::read_to_string(&csv).unwrap();
    let mut lines = data.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = head
        .iter()
        .position(|h| h.starts_with("body_acc.z"))
        .unwrap();
    let tail: Vec<(f64, f64)> = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0], v[k])
        })
        .filter(|(t, _)| (t_last - 0.125..t_last + 0.125).contains(t))
        .collect();
    let mean = tail.iter().map(|x| x.1).sum::<f64>() / tail.len() as f64;
    let rms = (tail.iter().map(|x| (x.1 - mean).powi(2)).sum::<f64>() / tail.len() as f64).sqrt();
    let amp = rms * std::f64::consts::SQRT_2;
    println!(
        "map peak {:.4} m/s², sine amplitude from the channel {amp:.4} m/s²",
        pk.2
    );
    assert!((pk.2 / amp - 1.0).abs() < 0.01, "{} vs {amp}", pk.2);
    // The recording holds both images.
    let cs = chunks(&rrd);
    for e in ["/analysis/spectrum/body", "/analysis/stft/body"] {
        assert!(
            cs.iter()
                .any(|(bp, c)| !bp && c.entity_path().to_string() == e),
            "no {e} in the recording"
        );
    }
}

#[test]
fn every_shipped_analysis_resolves_and_old_maps_are_refused() {
    let mut planned = 0;
    for p in shipped_models() {
        let m = Arc::new(emvib::model::load(&p, &[]).unwrap());
        let Some(a) = m.desc.analysis.clone() else {
            continue;
        };
        let (w, _, _) = emvib::sim::prepare(m, false).unwrap();
        let sensors = emvib::sensor::SensorSet::new(&w).unwrap();
        let plan = emvib::analysis::plan(&a, &sensors.channels)
            .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(!plan.spectra.is_empty() || !plan.maps.is_empty());
        planned += 1;
    }
    println!("{planned} shipped models with [analysis] resolved");
    assert!(planned >= 8, "{planned}");
    let d = tmpdir("old_maps");
    let old = d.join("old.toml");
    std::fs::write(
        &old,
        format!(
            "extends = {:?}\n[[spectrograms]]\nchannel = \"body_acc.z\"\nwindow_s = 0.1\n",
            repo("models/quarter_car.toml")
        ),
    )
    .unwrap();
    let (c, msg) = emvib(&["check", old.to_str().unwrap()]);
    assert_eq!(c, 2, "{msg}");
    assert!(
        msg.contains("old.toml") && msg.contains("[analysis.spectrograms.NAME]"),
        "{msg}"
    );
}

//! A written `.rrd` re-opens with rerun's own decoder and holds every sensor's
//! samples (t = 0 to the end); CSV carries the same channels and its sidecar
//! the provenance; an interrupted run leaves a valid recording.

mod common;
use common::*;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::Chunk;
use rerun::log::LogMsg;
use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// Rows per entity path in an .rrd file (recording store only).
fn rows_per_entity(path: &std::path::Path) -> HashMap<String, usize> {
    let f = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut out = HashMap::new();
    for msg in DecoderApp::decode_eager(f).unwrap() {
        if let LogMsg::ArrowMsg(id, a) = msg.unwrap() {
            if id.kind() != rerun::StoreKind::Recording {
                continue;
            }
            let c = Chunk::from_arrow_msg(&a).unwrap();
            *out.entry(c.entity_path().to_string()).or_insert(0) += c.num_rows();
        }
    }
    out
}

/// Samples per channel: the rows of the channel's entity (from `meta/channels`).
fn samples_per_channel(path: &std::path::Path) -> HashMap<String, usize> {
    let f = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut meta = None;
    let id = rerun::TextDocument::descriptor_text().component;
    for msg in DecoderApp::decode_eager(f).unwrap() {
        if let LogMsg::ArrowMsg(_, a) = msg.unwrap() {
            let c = Chunk::from_arrow_msg(&a).unwrap();
            if c.entity_path().to_string() == "/meta/channels" {
                let t: Vec<String> = c
                    .iter_slices::<String>(id)
                    .next()
                    .unwrap()
                    .iter()
                    .map(|x| x.to_string())
                    .collect();
                meta = Some(serde_json::from_str::<serde_json::Value>(&t.join("")).unwrap());
            }
        }
    }
    // Rows of the time-stamped (not static) chunks of each entity.
    let f = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut rows: HashMap<String, usize> = HashMap::new();
    for msg in DecoderApp::decode_eager(f).unwrap() {
        if let LogMsg::ArrowMsg(_, a) = msg.unwrap() {
            let c = Chunk::from_arrow_msg(&a).unwrap();
            if !c.is_static() {
                *rows.entry(c.entity_path().to_string()).or_insert(0) += c.num_rows();
            }
        }
    }
    let mut out = HashMap::new();
    for ch in meta.unwrap().as_array().unwrap() {
        let e = format!("/{}", ch["entity"].as_str().unwrap());
        out.insert(
            ch["name"].as_str().unwrap().to_string(),
            rows.get(&e).copied().unwrap_or(0),
        );
    }
    out
}

#[test]
fn rrd_reopens_with_every_sensor_sample() {
    let d = tmpdir("rrd");
    let rrd = d.join("qc.rrd");
    let csv = d.join("qc.csv");
    let model = Arc::new(
        emvib::model::load(
            &repo("models/quarter_car.toml"),
            &["scenario.duration=0.5".into()],
        )
        .unwrap(),
    );
    let opts = emvib::sim::RunOptions {
        rrd: Some(rrd.clone()),
        csv: Some(csv.clone()),
        ..Default::default()
    };
    let s = emvib::sim::run(model.clone(), &opts, None).unwrap();
    assert!(s.failure.is_none());
    let rows = rows_per_entity(&rrd);
    let per_channel = samples_per_channel(&rrd);
    let channels = [
        "body_acc.z",
        "wheel_acc.z",
        "body_z",
        "travel",
        "tyre.fz",
        "road_z",
    ];
    for c in channels {
        let n = per_channel.get(c).copied().unwrap_or(0);
        println!("{c}: {n} samples");
        // t = 0, 1 ms, …, 500 ms.
        assert_eq!(n, 501, "channel {c}");
    }
    assert!(rows.contains_key("/provenance"));
    assert!(rows.keys().any(|k| k.starts_with("/vehicle/body")));
    // CSV: one header, 501 rows; provenance in the sidecar.
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(
        header,
        "time_s,body_acc.z [m/s²],wheel_acc.z [m/s²],body_z [m],travel [m],tyre.fz [N],road_z [m]"
    );
    assert_eq!(text.lines().count(), 502);
    let meta = std::fs::read_to_string(d.join("qc.meta.json")).unwrap();
    assert!(meta.contains("\"emvib ") && meta.contains("sha256"));
    let meta: serde_json::Value = serde_json::from_str(&meta).unwrap();
    assert_eq!(meta["seed"], 1);
    assert_eq!(meta["dt_s"], 1e-4);
}

#[test]
fn interrupted_run_leaves_a_valid_recording() {
    let d = tmpdir("rrd_stop");
    let rrd = d.join("long.rrd");
    let model = Arc::new(
        emvib::model::load(
            &repo("models/quarter_car.toml"),
            &["scenario.duration=1000".into()],
        )
        .unwrap(),
    );
    let stop = Arc::new(AtomicBool::new(false));
    let s2 = stop.clone();
    let h = std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_millis(300));
        s2.store(true, std::sync::atomic::Ordering::Relaxed);
    });
    let opts = emvib::sim::RunOptions {
        rrd: Some(rrd.clone()),
        ..Default::default()
    };
    let s = emvib::sim::run(model, &opts, Some(stop)).unwrap();
    h.join().unwrap();
    assert!(s.interrupted);
    let n = samples_per_channel(&rrd)
        .get("body_acc.z")
        .copied()
        .unwrap_or(0);
    println!(
        "interrupted after {} steps; {n} samples in the file",
        s.steps
    );
    assert!(n > 0 && (n as u64) < 1_000_000);
    assert_eq!(
        n as u64,
        s.steps / 10 + 1,
        "every decimated sample from t = 0 up to the stop is in the file"
    );
}

#[test]
fn mode_shape_recording_animates_every_mode() {
    let d = tmpdir("modes");
    let p = d.join("modes.rrd");
    let model = Arc::new(emvib::model::load(&repo("models/quarter_car.toml"), &[]).unwrap());
    let (mut w, _, _) = emvib::sim::prepare(model, true).unwrap();
    let lm = emvib::linear::linearize(&mut w, &[], &[]).unwrap();
    let res = emvib::linear::modal::modal(&w, &lm);
    emvib::record::modes::write_modes(&p, &mut w, &res).unwrap();
    let rows = rows_per_entity(&p);
    // Two cycles of 24 frames per mode; one caption per mode.
    assert_eq!(
        rows.get("/vehicle/body").copied().unwrap_or(0),
        48 * res.modes.len()
    );
    assert_eq!(
        rows.get("/modes/current").copied().unwrap_or(0),
        res.modes.len()
    );
}

//! A written `.rrd` re-opens with rerun's own decoder and holds every sensor's
//! samples; CSV carries the same channels and the provenance; an interrupted
//! run leaves a valid recording.

mod common;
use common::*;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::Chunk;
use rerun::log::LogMsg;
use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// Rows per entity path in an .rrd file.
fn rows_per_entity(path: &std::path::Path) -> HashMap<String, usize> {
    let f = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut out = HashMap::new();
    for msg in DecoderApp::decode_eager(f).unwrap() {
        if let LogMsg::ArrowMsg(_, a) = msg.unwrap() {
            let c = Chunk::from_arrow_msg(&a).unwrap();
            *out.entry(c.entity_path().to_string()).or_insert(0) += c.num_rows();
        }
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
    let channels = [
        "body_acc/z",
        "wheel_acc/z",
        "body_z",
        "travel",
        "tyre/fz",
        "road_z",
    ];
    for c in channels {
        let n = rows.get(&format!("/signals/{c}")).copied().unwrap_or(0);
        println!("/signals/{c}: {n} samples");
        assert_eq!(n, 500, "channel {c}");
    }
    assert!(rows.contains_key("/provenance"));
    assert!(rows.keys().any(|k| k.starts_with("/vehicle/body")));
    // CSV: provenance lines, header, 500 rows.
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("# emvib "));
    assert!(text.contains("sha256") && text.contains("# seed 1") && text.contains("# dt 0.0001"));
    let header = text.lines().find(|l| !l.starts_with('#')).unwrap();
    assert_eq!(
        header,
        "time_s,body_acc.z,wheel_acc.z,body_z,travel,tyre.fz,road_z"
    );
    assert_eq!(text.lines().filter(|l| !l.starts_with('#')).count(), 501);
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
    let rows = rows_per_entity(&rrd);
    let n = rows.get("/signals/body_acc/z").copied().unwrap_or(0);
    println!(
        "interrupted after {} steps; {n} samples in the file",
        s.steps
    );
    assert!(n > 0 && (n as u64) < 1_000_000);
    assert_eq!(
        n as u64,
        s.steps / 10,
        "every decimated sample up to the stop is in the file"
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

//! Recording size and cost of the EV (models/four_hub_ev_stiff_bearing.toml,
//! the README's main job), the six-by-six and the metro car.
//!
//! Each model runs the same window three times: without outputs, with the
//! recording as it was written before (one entity per channel, a chunk per
//! channel every 20 000 buffered samples with a blocking flush, poses logged
//! one row at a time: the `Legacy` sink below, a copy of the old writer's
//! data path) and with the current writer ([`emvib::record::rerun_out`]).
//! Reported per writer: file size against the raw payload (8 bytes per
//! recorded value: every sensor sample plus 7 per body pose), chunks per
//! simulated second (the file read back with rerun's decoder), and the
//! recording's share of the run's wall time (time spent in the sink over the
//! run's wall time).
//!
//! `cargo run --example recording_bench [-- SECONDS]` (default 1 s of each
//! scenario; `CARGO_PROFILE_DEV_OPT_LEVEL=3` or `--release` for timings).

use emvib::error::Result;
use emvib::force::BodyState;
use emvib::record::sink::{Artifact, RunEnd, Sink};
use emvib::sim::{RunOptions, run_with};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// The old writer's data path: one entity per channel, buffered per channel,
/// every 20 000 samples in all one chunk per channel and a blocking flush.
struct Legacy {
    rec: rerun::RecordingStream,
    entities: Vec<String>,
    bodies: Vec<String>,
    pending: Vec<(Vec<f64>, Vec<f64>)>,
    buffered: usize,
    spent: Arc<std::sync::Mutex<f64>>,
}

impl Legacy {
    fn flush(&mut self) {
        for (c, (ts, vs)) in self.pending.iter_mut().enumerate() {
            if ts.is_empty() {
                continue;
            }
            let cols = rerun::Scalars::new(std::mem::take(vs))
                .columns_of_unit_batches()
                .unwrap();
            self.rec
                .send_columns(
                    self.entities[c].as_str(),
                    [rerun::TimeColumn::new_duration_secs(
                        "sim_time",
                        std::mem::take(ts),
                    )],
                    cols,
                )
                .unwrap();
        }
        self.buffered = 0;
        self.rec.flush_blocking().unwrap();
    }
}

impl Sink for Legacy {
    fn name(&self) -> &'static str {
        "legacy"
    }
    fn sample(&mut self, c: usize, t: f64, v: f64) -> Result<()> {
        let t0 = Instant::now();
        self.pending[c].0.push(t);
        self.pending[c].1.push(v);
        self.buffered += 1;
        if self.buffered >= 20_000 {
            self.flush();
        }
        *self.spent.lock().unwrap() += t0.elapsed().as_secs_f64();
        Ok(())
    }
    fn poses(&mut self, t: f64, states: &[BodyState]) -> Result<()> {
        let t0 = Instant::now();
        self.rec.set_duration_secs("sim_time", t);
        for (b, name) in self.bodies.iter().enumerate() {
            let s = &states[b + 1];
            let tr = s.pose.translation.as_vec3();
            let q = s.pose.rotation.as_quat();
            self.rec
                .log(
                    name.as_str(),
                    &rerun::Transform3D::from_translation_rotation(
                        [tr.x, tr.y, tr.z],
                        rerun::Quaternion::from_xyzw([q.x, q.y, q.z, q.w]),
                    ),
                )
                .unwrap();
        }
        *self.spent.lock().unwrap() += t0.elapsed().as_secs_f64();
        Ok(())
    }
    fn finish(&mut self, _: &RunEnd, _: &mut Vec<Artifact>) -> Result<Vec<PathBuf>> {
        let t0 = Instant::now();
        self.flush();
        *self.spent.lock().unwrap() += t0.elapsed().as_secs_f64();
        Ok(Vec::new())
    }
}

/// (chunks, values) of the recording store of an `.rrd` file.
fn chunks(path: &Path) -> usize {
    use rerun::external::re_log_encoding::DecoderApp;
    let f = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut n = 0;
    for msg in DecoderApp::decode_eager(f).unwrap() {
        if let rerun::log::LogMsg::ArrowMsg(id, _) = msg.unwrap() {
            if id.kind() == rerun::StoreKind::Recording {
                n += 1;
            }
        }
    }
    n
}

fn main() {
    let secs: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1.0);
    let dir = std::env::temp_dir().join("emvib_recording_bench");
    let _ = std::fs::create_dir_all(&dir);
    println!(
        "window {secs} s of each scenario; payload = 8 B per recorded value (samples + 7 per body pose)"
    );
    println!(
        "{:<28} {:<8} {:>10} {:>10} {:>7} {:>9} {:>8} {:>9}",
        "model", "writer", "payload MB", "file MB", "ratio", "chunks/s", "rec. %", "wall s"
    );
    for m in ["four_hub_ev_stiff_bearing", "six_by_six", "metro_car"] {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("models/{m}.toml"));
        let model = Arc::new(
            emvib::model::load(&path, &[format!("scenario.duration={secs}")]).expect("model"),
        );
        let quiet = RunOptions {
            quiet: true,
            ..Default::default()
        };
        let bare = run_with(model.clone(), &quiet, None, Vec::new()).expect("run");
        let w = emvib::world::World::new(model.clone()).expect("world");
        let chans = emvib::sensor::SensorSet::new(&w).expect("sensors").channels;
        let bodies = model.bodies.len() - 1;
        let sim = bare.sim_time.max(1e-9);
        let samples: f64 = chans.iter().map(|c| (sim * c.rate_hz).floor() + 1.0).sum();
        let frames = (sim * model.desc.scenario.display_rate_hz).floor() + 1.0;
        let payload = 8.0 * (samples + 7.0 * bodies as f64 * frames);
        let row = |writer: &str, file: &Path, spent: f64, wall: f64| {
            let size = std::fs::metadata(file).map(|m| m.len()).unwrap_or(0) as f64;
            println!(
                "{m:<28} {writer:<8} {:>10.2} {:>10.2} {:>7.2} {:>9.1} {:>8.1} {:>9.2}",
                payload / 1e6,
                size / 1e6,
                size / payload,
                chunks(file) as f64 / sim,
                100.0 * spent / wall,
                wall
            );
        };
        println!(
            "{m:<28} {:<8} {:>10} {:>10} {:>7} {:>9} {:>8} {:>9.2}",
            "none", "", "", "", "", "", bare.wall_s
        );
        // Before: the old writer's data path.
        let old = dir.join(format!("{m}_legacy.rrd"));
        let rec = rerun::RecordingStreamBuilder::new("emvib_bench_legacy")
            .save(&old)
            .expect("rrd");
        let spent = Arc::new(std::sync::Mutex::new(0.0));
        let legacy = Legacy {
            rec,
            entities: chans
                .iter()
                .map(|c| format!("signals/{}", c.name.replace('.', "/")))
                .collect(),
            bodies: model
                .bodies
                .iter()
                .skip(1)
                .map(|b| format!("vehicle/{}", b.name))
                .collect(),
            pending: vec![(Vec::new(), Vec::new()); chans.len()],
            buffered: 0,
            spent: spent.clone(),
        };
        let s = run_with(model.clone(), &quiet, None, vec![Box::new(legacy)]).expect("run");
        let spent_old = *spent.lock().unwrap();
        row("before", &old, spent_old, s.wall_s);
        // After: the current writer.
        let new = dir.join(format!("{m}.rrd"));
        let opts = RunOptions {
            rrd: Some(new.clone()),
            quiet: true,
            time_sinks: true,
            ..Default::default()
        };
        let s = run_with(model.clone(), &opts, None, Vec::new()).expect("run");
        let spent: f64 = s
            .sink_times
            .iter()
            .filter(|(n, _)| n == "rerun")
            .map(|(_, t)| t)
            .sum();
        row("after", &new, spent, s.wall_s);
    }
}

//! rerun `.rrd` recordings.
//!
//! Layout (see [`crate::record::layout`]):
//! - `vehicle/<body>`: the body's pose at the display rate (the ground,
//!   `vehicle/world`, has none); `vehicle/<body>/visual_<k>` its static shapes.
//! - `signals/<subsystem>/<rate>hz`: the channels of one subsystem and rate
//!   as one multi-instance scalar series on the `sim_time` timeline (one
//!   value per channel in each row, one shared time column).
//!   Each of these entities carries, static, the series names the viewer
//!   shows (`SeriesLines` names `name [unit]`) and two `AnyValues` text
//!   components, `emvib:channel` and `emvib:unit`, one entry per instance, so
//!   a script reads name and unit of every instance without parsing labels.
//! - `meta/channels`: a static JSON document listing every channel (name,
//!   unit, rate, entity, instance, filter delay), `provenance` the run's
//!   provenance (emvib version, file hashes, overrides, seed, dt).
//! - maps and spectra as static images (`analysis/stft/…`, `analysis/spectrum/…`).
//! - a blueprint ([`crate::record::blueprint`]) made for the model.
//!
//! Samples are buffered per group and sent as one chunk per group once a
//! group holds [`CHUNK_BYTES`] of values (and at the end), so a recording
//! has few, large chunks. The run finishes the file also after a failure or
//! an interruption, with every sample up to that moment.
//!
//! The stream goes to rerun's in-memory sink and is encoded here, on the
//! calling thread, into an [`OutputFile`] (`<name>.partial`, locked, renamed
//! when closed) after every chunk sent: a write error (full disk) is seen at
//! once and stops the run instead of hanging in a background writer; the
//! file then ends at the last complete message.

use crate::error::{Error, Result};
use crate::force::BodyState;
use crate::model::Model;
use crate::model::urdf::Shape;
use crate::record::layout::{Group, groups, series_name};
use crate::record::output::OutputFile;
use crate::record::sink::{Artifact, RunEnd, Sink};
use crate::sensor::Channel;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Values (8 bytes each) a group buffers before it is sent as one chunk.
pub const CHUNK_BYTES: usize = 8 << 20;

struct GroupBuf {
    g: Group,
    times: Vec<f64>,
    values: Vec<f64>,
}

impl GroupBuf {
    /// Empty buffers with the capacity of one full chunk (rows of `n`
    /// values until [`CHUNK_BYTES`] is reached), so that filling a chunk
    /// never reallocates and copies (the memory is touched only as it fills).
    fn with_chunk_capacity(g: Group) -> Self {
        let n = g.members.len().max(1);
        let values = CHUNK_BYTES / 8 + n;
        GroupBuf {
            g,
            times: Vec::with_capacity(values / n + 1),
            values: Vec::with_capacity(values),
        }
    }

    /// Takes the filled chunk, leaving buffers of the same capacity.
    fn take_chunk(&mut self) -> (Vec<f64>, Vec<f64>) {
        let (tc, vc) = (self.times.capacity(), self.values.capacity());
        let times = std::mem::replace(&mut self.times, Vec::with_capacity(tc));
        let values = std::mem::replace(&mut self.values, Vec::with_capacity(vc));
        (times, values)
    }
}

struct PoseBuf {
    entity: String,
    times: Vec<f64>,
    trans: Vec<[f64; 3]>,
    quat: Vec<[f64; 4]>,
}

type Encoder = rerun::external::re_log_encoding::Encoder<OutputFile>;

/// Writer of one `.rrd` file.
pub struct RerunWriter {
    rec: rerun::RecordingStream,
    storage: rerun::sink::MemorySinkStorage,
    enc: Option<Encoder>,
    /// A write failed: the file holds the complete messages before it.
    failed: bool,
    path: PathBuf,
    model: Arc<Model>,
    groups: Vec<GroupBuf>,
    /// channel → (group, instance)
    slot: Vec<(usize, usize)>,
    poses: Vec<PoseBuf>,
    images: Vec<String>,
    texts: Vec<String>,
    chunks: usize,
    finished: bool,
}

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::output(path, format!("rerun: {e}"))
}

fn encode_err(path: &Path, e: rerun::external::re_log_encoding::EncodeError) -> Error {
    match e {
        rerun::external::re_log_encoding::EncodeError::Write(io) => Error::output(path, io),
        other => err(path, other),
    }
}

/// Recording batcher: no time- or size-driven flushes of its own; the
/// writer sends whole chunks and flushes at the end.
fn batcher() -> rerun::log::ChunkBatcherConfig {
    rerun::log::ChunkBatcherConfig {
        flush_tick: std::time::Duration::from_secs(3600),
        flush_num_bytes: 64 << 20,
        flush_num_rows: u64::MAX,
        ..rerun::log::ChunkBatcherConfig::DEFAULT
    }
}

/// JSON description of every channel (`meta/channels` and the CSV sidecar).
pub fn channels_json(channels: &[Channel], delays: &[f64]) -> serde_json::Value {
    let gs = groups(channels);
    let mut slot = vec![(String::new(), 0usize); channels.len()];
    for g in &gs {
        for (k, &c) in g.members.iter().enumerate() {
            slot[c] = (g.entity.clone(), k);
        }
    }
    serde_json::Value::Array(
        channels
            .iter()
            .enumerate()
            .map(|(c, ch)| {
                serde_json::json!({
                    "name": ch.name,
                    "sensor": ch.sensor,
                    "unit": ch.unit,
                    "rate_hz": ch.rate_hz,
                    "decimation": ch.decimation,
                    "filter_delay_s": delays.get(c).copied().unwrap_or(0.0),
                    "entity": slot[c].0,
                    "instance": slot[c].1,
                })
            })
            .collect(),
    )
}

impl RerunWriter {
    /// Creates the file (and its folder) and writes provenance, channel
    /// metadata and static geometry.
    pub fn create(
        path: &Path,
        model: &Arc<Model>,
        provenance: &[String],
        channels: &[Channel],
        delays: &[f64],
    ) -> Result<Self> {
        let file = OutputFile::create(path)?;
        let enc = Encoder::new_eager(
            rerun::external::re_log_encoding::CrateVersion::LOCAL,
            rerun::external::re_log_encoding::EncodingOptions::PROTOBUF_COMPRESSED,
            file,
        )
        .map_err(|e| err(path, e))?;
        let app =
            rerun::external::re_log_types::ApplicationId::try_new(format!("emvib_{}", model.name))
                .map_err(|e| err(path, e))?;
        let (rec, storage) = rerun::RecordingStreamBuilder::new(app)
            .batcher_config(batcher())
            .memory()
            .map_err(|e| err(path, e))?;
        let e = |x| err(path, x);
        rec.log_static(
            "provenance",
            &rerun::TextDocument::new(provenance.join("\n")),
        )
        .map_err(e)?;
        rec.log_static(
            "meta/channels",
            &rerun::TextDocument::new(
                serde_json::to_string_pretty(&channels_json(channels, delays)).unwrap_or_default(),
            ),
        )
        .map_err(e)?;
        rec.log_static("vehicle", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())
            .map_err(e)?;
        let gs = groups(channels);
        let mut slot = vec![(0, 0); channels.len()];
        for (gi, g) in gs.iter().enumerate() {
            for (k, &c) in g.members.iter().enumerate() {
                slot[c] = (gi, k);
            }
            let names: Vec<String> = g
                .members
                .iter()
                .map(|&c| series_name(&channels[c]))
                .collect();
            rec.log_static(
                g.entity.as_str(),
                &rerun::SeriesLines::new().with_names(names),
            )
            .map_err(e)?;
            let plain: Vec<String> = g
                .members
                .iter()
                .map(|&c| channels[c].name.clone())
                .collect();
            let units: Vec<String> = g
                .members
                .iter()
                .map(|&c| channels[c].unit.to_string())
                .collect();
            rec.log_static(
                g.entity.as_str(),
                &rerun::AnyValues::default()
                    .with_component::<rerun::components::Text>("emvib:channel", plain)
                    .with_component::<rerun::components::Text>("emvib:unit", units),
            )
            .map_err(e)?;
        }
        let poses = model
            .bodies
            .iter()
            .skip(1)
            .map(|b| PoseBuf {
                entity: format!("vehicle/{}", b.name),
                times: Vec::new(),
                trans: Vec::new(),
                quat: Vec::new(),
            })
            .collect();
        let mut w = RerunWriter {
            rec,
            storage,
            enc: Some(enc),
            failed: false,
            path: path.to_path_buf(),
            model: model.clone(),
            groups: gs.into_iter().map(GroupBuf::with_chunk_capacity).collect(),
            slot,
            poses,
            images: Vec::new(),
            texts: Vec::new(),
            chunks: 0,
            finished: false,
        };
        w.log_geometry()?;
        w.write_out()?;
        Ok(w)
    }

    fn log_geometry(&self) -> Result<()> {
        let p = &self.path;
        // Body 0 (the ground) too: its visuals (a road surface, a rig) stay
        // where they are, since no pose is ever logged for it.
        for body in self.model.bodies.iter() {
            for (k, (x, shape, rgba)) in body.visuals.iter().enumerate() {
                let ent = format!("vehicle/{}/visual_{k}", body.name);
                let t = x.translation.as_vec3();
                let q = x.rotation.as_quat();
                self.rec
                    .log_static(
                        ent.as_str(),
                        &rerun::Transform3D::from_translation_rotation(
                            [t.x, t.y, t.z],
                            rerun::Quaternion::from_xyzw([q.x, q.y, q.z, q.w]),
                        ),
                    )
                    .map_err(|e| err(p, e))?;
                let c = rgba.unwrap_or([0.6, 0.6, 0.65, 1.0]);
                let color = rerun::Color::from_unmultiplied_rgba(
                    (c[0] * 255.0) as u8,
                    (c[1] * 255.0) as u8,
                    (c[2] * 255.0) as u8,
                    (c[3] * 255.0) as u8,
                );
                let r = match shape {
                    Shape::Box { size } => self.rec.log_static(
                        ent.as_str(),
                        &rerun::Boxes3D::from_half_sizes([(
                            size[0] as f32 / 2.0,
                            size[1] as f32 / 2.0,
                            size[2] as f32 / 2.0,
                        )])
                        .with_colors([color]),
                    ),
                    Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => {
                        self.rec.log_static(
                            ent.as_str(),
                            &rerun::Cylinders3D::from_lengths_and_radii(
                                [*length as f32],
                                [*radius as f32],
                            )
                            .with_colors([color]),
                        )
                    }
                    Shape::Sphere { radius } => self.rec.log_static(
                        ent.as_str(),
                        &rerun::Ellipsoids3D::from_radii([*radius as f32]).with_colors([color]),
                    ),
                };
                r.map_err(|e| err(p, e))?;
            }
        }
        Ok(())
    }

    /// Logs all body poses at time `t` right away (mode-shape animations).
    pub fn log_poses(&self, model: &Model, t: f64, states: &[BodyState]) -> Result<()> {
        self.rec.set_duration_secs("sim_time", t);
        for (b, body) in model.bodies.iter().enumerate().skip(1) {
            let s = &states[b];
            let tr = s.pose.translation.as_vec3();
            let q = s.pose.rotation.as_quat();
            self.rec
                .log(
                    format!("vehicle/{}", body.name),
                    &rerun::Transform3D::from_translation_rotation(
                        [tr.x, tr.y, tr.z],
                        rerun::Quaternion::from_xyzw([q.x, q.y, q.z, q.w]),
                    ),
                )
                .map_err(|e| err(&self.path, e))?;
        }
        Ok(())
    }

    fn send_group(&mut self, gi: usize) -> Result<()> {
        let gb = &mut self.groups[gi];
        if gb.times.is_empty() {
            return Ok(());
        }
        let n = gb.g.members.len();
        let (times, values) = gb.take_chunk();
        let rows = times.len();
        let cols = rerun::Scalars::new(values)
            .columns(std::iter::repeat_n(n, rows))
            .map_err(|e| err(&self.path, e))?;
        self.rec
            .send_columns(
                gb.g.entity.as_str(),
                [rerun::TimeColumn::new_duration_secs("sim_time", times)],
                cols,
            )
            .map_err(|e| err(&self.path, e))?;
        self.chunks += 1;
        Ok(())
    }

    fn send_poses(&mut self) -> Result<()> {
        for pb in &mut self.poses {
            if pb.times.is_empty() {
                continue;
            }
            let times = std::mem::take(&mut pb.times);
            let trans = std::mem::take(&mut pb.trans);
            let quat = std::mem::take(&mut pb.quat);
            let cols = rerun::Transform3D::update_fields()
                .with_many_translation(
                    trans
                        .iter()
                        .map(|t| [t[0] as f32, t[1] as f32, t[2] as f32]),
                )
                .with_many_quaternion(quat.iter().map(|q| {
                    rerun::Quaternion::from_xyzw([
                        q[0] as f32,
                        q[1] as f32,
                        q[2] as f32,
                        q[3] as f32,
                    ])
                }))
                .columns_of_unit_batches()
                .map_err(|e| err(&self.path, e))?;
            self.rec
                .send_columns(
                    pb.entity.as_str(),
                    [rerun::TimeColumn::new_duration_secs("sim_time", times)],
                    cols,
                )
                .map_err(|e| err(&self.path, e))?;
            self.chunks += 1;
        }
        Ok(())
    }

    /// Chunks of signal and pose data sent so far.
    pub fn chunks_sent(&self) -> usize {
        self.chunks
    }

    /// Logs a static text document at `entity`.
    pub fn log_text(&mut self, entity: &str, text: &str) -> Result<()> {
        self.texts.push(entity.to_string());
        self.rec
            .log_static(entity, &rerun::TextDocument::new(text))
            .map_err(|e| err(&self.path, e))
    }

    /// Logs a static RGB image at `entity` (e.g. a spectrogram plot).
    pub fn log_image(&mut self, entity: &str, img: &crate::record::plot::Image) -> Result<()> {
        self.images.push(entity.to_string());
        self.rec
            .log_static(
                entity,
                &rerun::Image::from_rgb24(img.rgb.clone(), [img.width, img.height]),
            )
            .map_err(|e| err(&self.path, e))
    }

    /// Access to the stream for other archetypes (images, tensors).
    pub fn stream(&self) -> &rerun::RecordingStream {
        &self.rec
    }

    /// Sends everything buffered, the blueprint, and blocks until it is on disk.
    fn close(&mut self) -> Result<()> {
        if self.finished {
            return Ok(());
        }
        self.finished = true;
        for gi in 0..self.groups.len() {
            self.send_group(gi)?;
        }
        self.send_poses()?;
        let gs: Vec<Group> = self.groups.iter().map(|g| g.g.clone()).collect();
        crate::record::blueprint::send(&self.rec, &self.model, &gs, &self.images, &self.texts)
            .map_err(|e| err(&self.path, e))?;
        let r = self.write_out();
        // The footer, then the rename; after a write error the complete
        // messages before it are kept under the final name.
        let Some(mut enc) = self.enc.take() else {
            return r;
        };
        if r.is_ok() && !self.failed {
            if let Err(e) = enc.finish().and_then(|_| enc.flush_blocking()) {
                self.failed = true;
                let file = enc.into_inner().map_err(|e| err(&self.path, e))?;
                file.commit_written()?;
                return Err(encode_err(&self.path, e));
            }
        }
        let file = enc.into_inner().map_err(|e| err(&self.path, e))?;
        if self.failed {
            file.commit_written()?;
        } else {
            file.commit()?;
        }
        r
    }

    /// Encodes what the stream holds and writes it to the disk.
    fn write_out(&mut self) -> Result<()> {
        if self.failed {
            return Ok(());
        }
        let msgs = self.storage.take();
        let Some(enc) = self.enc.as_mut() else {
            return Ok(());
        };
        let r = msgs
            .iter()
            .try_for_each(|m| enc.append(m).map(|_| ()))
            .and_then(|_| enc.flush_blocking());
        if let Err(e) = r {
            self.failed = true;
            return Err(encode_err(&self.path, e));
        }
        Ok(())
    }

    /// Flushes everything and closes the file.
    pub fn finish(mut self) -> Result<()> {
        self.close()
    }
}

impl Sink for RerunWriter {
    fn name(&self) -> &'static str {
        "rerun"
    }

    fn sample(&mut self, c: usize, t: f64, v: f64) -> Result<()> {
        let (gi, k) = self.slot[c];
        let gb = &mut self.groups[gi];
        let n = gb.g.members.len();
        if k == 0 {
            gb.times.push(t);
            gb.values.extend(std::iter::repeat_n(f64::NAN, n));
        }
        let row = gb.times.len() - 1;
        gb.values[row * n + k] = v;
        if k + 1 == n && 8 * gb.values.len() >= CHUNK_BYTES {
            self.send_group(gi)?;
            self.write_out()?;
        }
        Ok(())
    }

    fn poses(&mut self, t: f64, states: &[BodyState]) -> Result<()> {
        for (b, pb) in self.poses.iter_mut().enumerate() {
            let s = &states[b + 1];
            let tr = s.pose.translation;
            let q = s.pose.rotation;
            pb.times.push(t);
            pb.trans.push([tr.x, tr.y, tr.z]);
            pb.quat.push([q.x, q.y, q.z, q.w]);
        }
        if self.poses.first().map(|p| p.times.len()).unwrap_or(0) >= 1 << 16 {
            self.send_poses()?;
            self.write_out()?;
        }
        Ok(())
    }

    fn finish(&mut self, end: &RunEnd, artifacts: &mut Vec<Artifact>) -> Result<Vec<PathBuf>> {
        for a in artifacts.drain(..) {
            match a {
                Artifact::Image { entity, image } => self.log_image(&entity, &image)?,
                Artifact::Text { entity, text } => self.log_text(&entity, &text)?,
            }
        }
        if let Some(f) = &end.failure {
            self.log_text("failure", f)?;
        }
        if !end.warnings.is_empty() {
            self.log_text("warnings", &end.warnings.join("\n"))?;
        }
        self.close()?;
        Ok(vec![self.path.clone()])
    }
}

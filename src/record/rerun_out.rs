//! rerun `.rrd` recordings.
//!
//! Entity paths mirror the model: `vehicle/<body>` carries the body's pose
//! (logged at the display rate; the ground, `vehicle/world`, has none),
//! `vehicle/<body>/visual_<k>` its static shapes;
//! every sensor channel is a scalar series at `signals/<sensor>/<component>`;
//! `provenance` is a text document (emvib version, file hashes, overrides,
//! seed, dt). One timeline, `sim_time`. Samples are buffered per channel and
//! written in chunks with a blocking flush, so an interrupted or failed run
//! leaves a valid file holding everything up to the last chunk it reached.

use crate::error::{Error, Result};
use crate::force::BodyState;
use crate::model::Model;
use crate::model::urdf::Shape;
use crate::sensor::Channel;
use std::path::{Path, PathBuf};

/// Writer of one `.rrd` file.
pub struct RerunWriter {
    rec: rerun::RecordingStream,
    path: PathBuf,
    entities: Vec<String>,
    pending: Vec<(Vec<f64>, Vec<f64>)>,
    buffered: usize,
    chunk: usize,
}

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::output(path, format!("rerun: {e}"))
}

/// Entity path of a channel: `signals/<sensor>/<component>`.
pub fn channel_entity(c: &Channel) -> String {
    let comp = c
        .name
        .strip_prefix(&c.sensor)
        .unwrap_or("")
        .trim_start_matches('.');
    if comp.is_empty() {
        format!("signals/{}", c.sensor)
    } else {
        format!("signals/{}/{}", c.sensor, comp)
    }
}

impl RerunWriter {
    /// Creates the file (and its folder) and writes provenance and static geometry.
    pub fn create(
        path: &Path,
        model: &Model,
        provenance: &[String],
        channels: &[Channel],
    ) -> Result<Self> {
        if let Some(dir) = path.parent() {
            if !dir.as_os_str().is_empty() {
                std::fs::create_dir_all(dir).map_err(|e| Error::output(dir, e))?;
            }
        }
        let app =
            rerun::external::re_log_types::ApplicationId::try_new(format!("emvib_{}", model.name))
                .map_err(|e| err(path, e))?;
        let rec = rerun::RecordingStreamBuilder::new(app)
            .save(path)
            .map_err(|e| err(path, e))?;
        rec.log_static(
            "provenance",
            &rerun::TextDocument::new(provenance.join("\n")),
        )
        .map_err(|e| err(path, e))?;
        rec.log_static("vehicle", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())
            .map_err(|e| err(path, e))?;
        let w = RerunWriter {
            rec,
            path: path.to_path_buf(),
            entities: channels.iter().map(channel_entity).collect(),
            pending: {
                // First chunk: an even share per channel (later chunks reuse
                // the size each channel had).
                let cap = 20_000 / channels.len().max(1);
                (0..channels.len())
                    .map(|_| (Vec::with_capacity(cap), Vec::with_capacity(cap)))
                    .collect()
            },
            buffered: 0,
            chunk: 20_000,
        };
        w.log_geometry(model)?;
        Ok(w)
    }

    fn log_geometry(&self, model: &Model) -> Result<()> {
        let p = &self.path;
        // Body 0 (the ground) too: its visuals (a road surface, a rig) stay
        // where they are, since no pose is ever logged for it.
        for body in model.bodies.iter() {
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

    /// Logs all body poses at time `t` (call at the display rate).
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

    /// Buffers one sample of channel `c`.
    pub fn push(&mut self, c: usize, t: f64, v: f64) -> Result<()> {
        let (ts, vs) = &mut self.pending[c];
        ts.push(t);
        vs.push(v);
        self.buffered += 1;
        if self.buffered >= self.chunk {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes buffered samples and blocks until they are on disk.
    pub fn flush(&mut self) -> Result<()> {
        for (c, (ts, vs)) in self.pending.iter_mut().enumerate() {
            if ts.is_empty() {
                continue;
            }
            // The next chunk gets buffers of this chunk's size: pushes do not
            // reallocate between flushes (the flush allocates).
            let n = ts.len();
            let times = std::mem::replace(ts, Vec::with_capacity(n));
            let vals = std::mem::replace(vs, Vec::with_capacity(n));
            let cols = rerun::Scalars::new(vals)
                .columns_of_unit_batches()
                .map_err(|e| err(&self.path, e))?;
            self.rec
                .send_columns(
                    self.entities[c].as_str(),
                    [rerun::TimeColumn::new_duration_secs("sim_time", times)],
                    cols,
                )
                .map_err(|e| err(&self.path, e))?;
        }
        self.buffered = 0;
        self.rec.flush_blocking().map_err(|e| err(&self.path, e))?;
        Ok(())
    }

    /// Logs a static text document at `entity`.
    pub fn log_text(&self, entity: &str, text: &str) -> Result<()> {
        self.rec
            .log_static(entity, &rerun::TextDocument::new(text))
            .map_err(|e| err(&self.path, e))
    }

    /// Logs a static RGB image at `entity` (e.g. a spectrogram plot).
    pub fn log_image(&self, entity: &str, img: &crate::record::plot::Image) -> Result<()> {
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

    /// Flushes everything and closes the file.
    pub fn finish(mut self) -> Result<()> {
        self.flush()?;
        Ok(())
    }
}

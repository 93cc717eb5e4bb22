//! `[analysis]` as a run's sink: keeps the channels the analyses need while
//! the run goes, computes every spectrum and map at the end (after a failure
//! or an interruption: over the record up to that moment), writes them into
//! the plots folder and publishes the images for the recording.

use super::AnalysisDesc;
use super::plan::{Plan, plan};
use super::render::{Record, render_map, render_spectrum, traces};
use crate::error::{Error, Result};
use crate::record::plot::Image;
use crate::record::sink::{Artifact, RunEnd, Sink};
use crate::sensor::Channel;
use std::path::{Path, PathBuf};

/// The sink of `[analysis]`.
pub struct AnalysisSink {
    plan: Plan,
    records: Vec<Record>,
    dir: Option<PathBuf>,
    quiet: bool,
}

impl AnalysisSink {
    /// Resolves `desc` against the run's channels (errors name `origin`).
    pub fn new(
        desc: &AnalysisDesc,
        channels: &[Channel],
        origin: &Path,
        dir: Option<PathBuf>,
        quiet: bool,
    ) -> Result<Self> {
        let plan = plan(desc, channels).map_err(|e| Error::input(origin, e))?;
        let records = channels
            .iter()
            .map(|c| Record {
                rate_hz: c.rate_hz,
                unit: c.unit,
                name: c.name.clone(),
                ..Record::default()
            })
            .collect();
        Ok(AnalysisSink {
            plan,
            records,
            dir,
            quiet,
        })
    }

    /// Writes `img` and `data` as `DIR/STEM.png` and `DIR/STEM.csv` (when
    /// there is a plots folder) and publishes the image at `entity`.
    fn emit(
        &self,
        stem: String,
        entity: String,
        (img, data): (Image, String),
        files: &mut Vec<PathBuf>,
        artifacts: &mut Vec<Artifact>,
    ) -> Result<()> {
        if let Some(d) = &self.dir {
            let p = d.join(format!("{stem}.png"));
            img.write_png(&p).map_err(|e| Error::output(&p, e))?;
            files.push(p);
            let p = d.join(format!("{stem}.csv"));
            std::fs::write(&p, data).map_err(|e| Error::output(&p, e))?;
            files.push(p);
        }
        artifacts.push(Artifact::Image { entity, image: img });
        Ok(())
    }

    fn skip(&self, message: String, artifacts: &mut Vec<Artifact>) {
        if !self.quiet {
            eprintln!("warning: analysis skipped: {message}");
        }
        artifacts.push(Artifact::Text {
            entity: "analysis/skipped".into(),
            text: message,
        });
    }
}

impl Sink for AnalysisSink {
    fn name(&self) -> &'static str {
        "analysis"
    }

    fn sample(&mut self, c: usize, t: f64, v: f64) -> Result<()> {
        if self.plan.keep[c] {
            self.records[c].t.push(t);
            self.records[c].v.push(v);
        }
        Ok(())
    }

    fn finish(&mut self, _end: &RunEnd, artifacts: &mut Vec<Artifact>) -> Result<Vec<PathBuf>> {
        let mut files = Vec::new();
        if let Some(d) = &self.dir {
            if !self.plan.spectra.is_empty() || !self.plan.maps.is_empty() {
                std::fs::create_dir_all(d).map_err(|e| Error::output(d, e))?;
            }
        }
        let tr = match traces(&self.plan.traces, &self.records) {
            Ok(t) => t,
            Err(e) => {
                self.skip(e, artifacts);
                return Ok(files);
            }
        };
        let stepwise: Vec<bool> = self.plan.traces.iter().map(|t| t.stepwise).collect();
        // Spectra, then maps: one file stem and entity kind each.
        let spectra = self.plan.spectra.iter().map(|j| {
            let r = render_spectrum(j, &self.records, &tr);
            ("spectrum", &j.name, r)
        });
        let maps = self.plan.maps.iter().map(|j| {
            let r = render_map(j, &self.records, &tr, &stepwise);
            ("stft", &j.name, r)
        });
        for (kind, name, r) in spectra.chain(maps) {
            match r {
                Ok(r) => self.emit(
                    format!("{kind}_{name}"),
                    format!("analysis/{kind}/{name}"),
                    r,
                    &mut files,
                    artifacts,
                )?,
                Err(m) => self.skip(m, artifacts),
            }
        }
        Ok(files)
    }
}

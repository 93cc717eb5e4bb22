//! Output sinks of a run: the step loop hands every decimated sensor sample
//! (on the recording time axis, delay compensated) and the body poses at the
//! display rate to each sink in [`Sinks`]; at the end every sink finishes in
//! order. A sink that computes something for the others (a map, a spectrum)
//! publishes it as an [`Artifact`]; sinks finishing later (the recording)
//! store what earlier ones published.
//!
//! Adding a sink: a file with a type implementing [`Sink`] and a
//! constructor line in [`crate::sim`]'s sink list (`build_sinks`).

use crate::error::Result;
use crate::force::BodyState;
use crate::record::plot::Image;
use std::path::PathBuf;

/// How a run ended.
#[derive(Clone, Debug)]
pub struct RunEnd {
    /// Last simulated instant [s].
    pub t: f64,
    pub interrupted: bool,
    /// The failure that stopped the run, as text.
    pub failure: Option<String>,
    /// Warnings of the run (e.g. the watchdog's repeated step check).
    pub warnings: Vec<String>,
}

/// Something a sink produced for the others.
#[derive(Clone, Debug)]
pub enum Artifact {
    /// An image to show (entity path in the recording).
    Image { entity: String, image: Image },
    /// A text note (entity path in the recording).
    Text { entity: String, text: String },
}

/// A consumer of a run's samples.
pub trait Sink {
    /// Short name (timings, messages).
    fn name(&self) -> &'static str;
    /// One sample of channel `c` at time `t` [s]. For a given output
    /// instant the channels arrive in index order.
    fn sample(&mut self, c: usize, t: f64, v: f64) -> Result<()>;
    /// Body poses at time `t` (called at the display rate).
    fn poses(&mut self, _t: f64, _states: &[BodyState]) -> Result<()> {
        Ok(())
    }
    /// End of the run: write what is left, read what earlier sinks published
    /// in `artifacts` and add one's own; returns the files written.
    fn finish(&mut self, end: &RunEnd, artifacts: &mut Vec<Artifact>) -> Result<Vec<PathBuf>>;
}

/// The sinks of one run, in finishing order.
#[derive(Default)]
pub struct Sinks {
    pub list: Vec<Box<dyn Sink>>,
    /// Time each sink calls (for benchmarks; costs two clock reads a call).
    pub timed: bool,
    /// Wall time spent in each sink [s] (with `timed`).
    pub spent: Vec<f64>,
}

impl Sinks {
    pub fn push(&mut self, s: Box<dyn Sink>) {
        self.list.push(s);
        self.spent.push(0.0);
    }

    /// (name, wall time [s]) of every sink (zeros unless `timed`).
    pub fn timings(&self) -> Vec<(String, f64)> {
        self.list
            .iter()
            .zip(&self.spent)
            .map(|(s, t)| (s.name().to_string(), *t))
            .collect()
    }

    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Sample to every sink; the first error is returned (after all sinks saw it).
    pub fn sample(&mut self, c: usize, t: f64, v: f64) -> Result<()> {
        let mut first = Ok(());
        for (k, s) in self.list.iter_mut().enumerate() {
            let t0 = self.timed.then(std::time::Instant::now);
            let r = s.sample(c, t, v);
            if let Some(t0) = t0 {
                self.spent[k] += t0.elapsed().as_secs_f64();
            }
            if let Err(e) = r {
                if first.is_ok() {
                    first = Err(e);
                }
            }
        }
        first
    }

    pub fn poses(&mut self, t: f64, states: &[BodyState]) -> Result<()> {
        for (k, s) in self.list.iter_mut().enumerate() {
            let t0 = self.timed.then(std::time::Instant::now);
            let r = s.poses(t, states);
            if let Some(t0) = t0 {
                self.spent[k] += t0.elapsed().as_secs_f64();
            }
            r?;
        }
        Ok(())
    }

    /// Finishes every sink in order; returns the files written and the
    /// artifacts nobody consumed.
    pub fn finish(&mut self, end: &RunEnd) -> Result<(Vec<PathBuf>, Vec<Artifact>)> {
        let mut files = Vec::new();
        let mut art = Vec::new();
        let mut first = None;
        for (k, s) in self.list.iter_mut().enumerate() {
            let t0 = std::time::Instant::now();
            let r = s.finish(end, &mut art);
            self.spent[k] += t0.elapsed().as_secs_f64();
            match r {
                Ok(f) => files.extend(f),
                Err(e) => {
                    first.get_or_insert(e);
                }
            }
        }
        match first {
            Some(e) => Err(e),
            None => Ok((files, art)),
        }
    }
}

//! CSV output of sensor channels.
//!
//! Each file has exactly one header row, `time_s,<name> [<unit>],…`, then
//! one row per output instant, so `numpy.genfromtxt(path, delimiter=",",
//! names=True)` and `pandas.read_csv(path)` read it as it is. Channels at
//! different rates go to separate files: the channels at the scenario's
//! `output_rate_hz` to the given path, the others to `<stem>.<rate>hz.csv`
//! beside it. Provenance (emvib version, file hashes, overrides, seed, dt),
//! the files and, per channel, unit, rate and filter go to the sidecar
//! `<stem>.meta.json`. Rows are written as they are produced and flushed in
//! blocks, so an interrupted run leaves a valid file of complete rows. Each
//! file is an [`OutputFile`]: written as `<name>.partial` under a lock and
//! renamed when closed; a failed write (full disk) cuts it back to the last
//! complete row.

use crate::error::{Error, Result};
use crate::record::output::OutputFile;
use crate::record::sink::{Artifact, RunEnd, Sink};
use crate::sensor::Channel;
use std::io::Write;
use std::path::{Path, PathBuf};

/// One CSV file: the channels of one rate.
pub struct CsvWriter {
    path: PathBuf,
    out: OutputFile,
    columns: Vec<usize>,
    row: Vec<f64>,
    filled: usize,
    rows: usize,
}

/// Header name of a channel: `name [unit]` (`[1]` for dimensionless).
pub fn header_name(c: &Channel) -> String {
    crate::record::layout::series_name(c)
}

impl CsvWriter {
    /// Creates the file with its header row `time_s,<names>`.
    /// `columns` are the channel indices this file holds, in order.
    pub fn create(path: &Path, names: &[String], columns: Vec<usize>) -> Result<Self> {
        for n in names {
            if n.contains(',') || n.contains('"') {
                return Err(Error::output(
                    path,
                    format!("channel name '{n}' holds a comma or quote; rename the sensor"),
                ));
            }
        }
        let mut out = OutputFile::create(path)?;
        let io = |e: std::io::Error| Error::output(path, e);
        write!(out, "time_s").map_err(io)?;
        for n in names {
            write!(out, ",{n}").map_err(io)?;
        }
        writeln!(out).map_err(io)?;
        out.flush_records()?;
        let n = columns.len();
        Ok(CsvWriter {
            path: path.to_path_buf(),
            out,
            columns,
            row: vec![f64::NAN; n],
            filled: 0,
            rows: 0,
        })
    }

    pub fn columns(&self) -> &[usize] {
        &self.columns
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Sets column `k` of the current row; writes the row once all are set.
    pub fn set(&mut self, k: usize, t: f64, v: f64) -> Result<()> {
        self.row[k] = v;
        self.filled += 1;
        if self.filled == self.row.len() {
            let io = |e: std::io::Error| Error::output(&self.path, e);
            write!(self.out, "{t:.9}").map_err(io)?;
            for v in &self.row {
                write!(self.out, ",{v:.10e}").map_err(io)?;
            }
            writeln!(self.out).map_err(io)?;
            self.filled = 0;
            self.rows += 1;
            if self.rows % 1000 == 0 {
                self.out.flush_records()?;
            }
        }
        Ok(())
    }

    /// Writes the last rows and renames the file to its name; after a
    /// write error, keeps the complete rows written before it.
    pub fn finish(self) -> Result<()> {
        let mut out = self.out;
        match out.flush_records() {
            Ok(()) => out.commit().map(|_| ()),
            Err(e) => {
                out.commit_written()?;
                Err(e)
            }
        }
    }
}

/// File name for channels at `rate` when the main file is `path` at `main_rate`.
pub fn path_for_rate(path: &Path, rate: f64, main_rate: f64) -> PathBuf {
    if (rate - main_rate).abs() <= 1e-9 * main_rate {
        return path.to_path_buf();
    }
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("out");
    path.with_file_name(format!("{stem}.{}hz.csv", format_rate(rate)))
}

/// The distinct output rates of `channels`, in order of first appearance
/// (one CSV file each).
pub fn rates(channels: &[Channel]) -> Vec<f64> {
    let mut rates: Vec<f64> = Vec::new();
    for c in channels {
        if !rates
            .iter()
            .any(|r| (r - c.rate_hz).abs() < 1e-9 * c.rate_hz)
        {
            rates.push(c.rate_hz);
        }
    }
    rates
}

/// Sidecar of a CSV (or any output) `path`: `<stem>.meta.json`.
pub fn meta_path(path: &Path) -> PathBuf {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("out");
    path.with_file_name(format!("{stem}.meta.json"))
}

fn format_rate(r: f64) -> String {
    if (r - r.round()).abs() < 1e-9 {
        format!("{}", r.round() as i64)
    } else {
        format!("{r}")
    }
}

/// The CSV sink of a run: one file per rate and the `.meta.json` sidecar.
pub struct CsvSink {
    files: Vec<CsvWriter>,
    /// channel → (file, column), `usize::MAX` if not written.
    slot: Vec<(usize, usize)>,
    meta_path: PathBuf,
    meta: serde_json::Value,
    done: bool,
}

impl CsvSink {
    /// Creates the files for `channels`; `meta` is the provenance object of
    /// the run (its `files` and `channels` entries are filled in here).
    pub fn create(
        path: &Path,
        channels: &[Channel],
        delays: &[f64],
        main_rate: f64,
        mut meta: serde_json::Value,
    ) -> Result<CsvSink> {
        let mut files = Vec::new();
        let mut slot = vec![(usize::MAX, 0); channels.len()];
        let mut listing = Vec::new();
        for r in rates(channels) {
            let cols: Vec<usize> = (0..channels.len())
                .filter(|&c| (channels[c].rate_hz - r).abs() < 1e-9 * r)
                .collect();
            let names: Vec<String> = cols.iter().map(|&c| header_name(&channels[c])).collect();
            let p = path_for_rate(path, r, main_rate);
            for (k, &c) in cols.iter().enumerate() {
                slot[c] = (files.len(), k);
            }
            listing.push(serde_json::json!({
                "path": p.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default(),
                "rate_hz": r,
                "columns": std::iter::once("time_s".to_string()).chain(names.iter().cloned()).collect::<Vec<_>>(),
            }));
            files.push(CsvWriter::create(&p, &names, cols)?);
        }
        if let Some(o) = meta.as_object_mut() {
            o.insert("files".into(), serde_json::Value::Array(listing));
            o.insert(
                "channels".into(),
                crate::record::rerun_out::channels_json(channels, delays),
            );
        }
        let meta_path = meta_path(path);
        write_json(&meta_path, &meta)?;
        Ok(CsvSink {
            files,
            slot,
            meta_path,
            meta,
            done: false,
        })
    }

    /// Paths of the CSV files, main rate first.
    pub fn paths(&self) -> Vec<PathBuf> {
        self.files.iter().map(|f| f.path.clone()).collect()
    }
}

fn write_json(p: &Path, v: &serde_json::Value) -> Result<()> {
    let text = serde_json::to_string_pretty(v).unwrap_or_default();
    crate::record::output::write_text(p, &(text + "\n"))
}

impl Sink for CsvSink {
    fn name(&self) -> &'static str {
        "csv"
    }

    fn sample(&mut self, c: usize, t: f64, v: f64) -> Result<()> {
        let (fi, k) = self.slot[c];
        if fi != usize::MAX {
            self.files[fi].set(k, t, v)?;
        }
        Ok(())
    }

    fn finish(&mut self, end: &RunEnd, _artifacts: &mut Vec<Artifact>) -> Result<Vec<PathBuf>> {
        if self.done {
            return Ok(Vec::new());
        }
        self.done = true;
        let mut out = Vec::new();
        // Every file is closed, also when one of them fails.
        let mut first_err = None;
        for f in self.files.drain(..) {
            out.push(f.path.clone());
            if let Err(e) = f.finish() {
                first_err.get_or_insert(e);
            }
        }
        if let Some(o) = self.meta.as_object_mut() {
            o.insert(
                "end".into(),
                serde_json::json!({
                    "t_s": end.t,
                    "interrupted": end.interrupted,
                    "failure": end.failure,
                    "warnings": end.warnings,
                }),
            );
        }
        write_json(&self.meta_path, &self.meta)?;
        out.push(self.meta_path.clone());
        match first_err {
            Some(e) => Err(e),
            None => Ok(out),
        }
    }
}

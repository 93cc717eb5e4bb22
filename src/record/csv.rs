//! CSV output of sensor channels: `#` provenance header lines, then a header
//! row `time_s,<channel>…` and one row per output sample. Rows are written as
//! they are produced and flushed in chunks, so an interrupted run leaves a
//! valid file of complete rows. The file is an [`OutputFile`]: written as
//! `<name>.partial` under a lock and renamed when closed; a failed write
//! (full disk) cuts it back to the last complete row. Channels at different rates go to separate
//! files: the default-rate file at the given path, others at `<stem>.<rate>hz.csv`.

use crate::error::{Error, Result};
use crate::record::output::OutputFile;
use std::io::Write;
use std::path::{Path, PathBuf};

pub struct CsvWriter {
    path: PathBuf,
    out: OutputFile,
    columns: Vec<usize>,
    row: Vec<f64>,
    filled: usize,
    rows: usize,
}

impl CsvWriter {
    /// Creates the file with provenance lines and a header for `names`.
    /// `columns` are the channel indices this file holds, in order.
    pub fn create(
        path: &Path,
        provenance: &[String],
        names: &[String],
        columns: Vec<usize>,
    ) -> Result<Self> {
        let mut out = OutputFile::create(path)?;
        let io = |e: std::io::Error| Error::output(path, e);
        for l in provenance {
            writeln!(out, "# {l}").map_err(io)?;
        }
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

fn format_rate(r: f64) -> String {
    if (r - r.round()).abs() < 1e-9 {
        format!("{}", r.round() as i64)
    } else {
        format!("{r}")
    }
}

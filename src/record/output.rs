//! Output files that never clobber an input or each other.
//!
//! Every command that writes files claims its paths in one [`OutputSet`]
//! first: a path that resolves (after following links; for a file that does
//! not exist yet, through its nearest existing folder) to an input file of
//! the model (the description, every `extends` base, the URDF, `.tir` and
//! road CSV files) or to another output of the same command is refused with
//! exit 2, naming both.
//!
//! Each file is then written through an [`OutputFile`]: the bytes go to
//! `<name>.partial` beside the target, which carries an exclusive advisory
//! lock (`flock`) for as long as it is open, so a second run on the same path
//! fails at once with a message naming the lock. Data reaches the disk at
//! record boundaries only ([`OutputFile::flush`] is called by the writers
//! after complete CSV rows and complete rerun messages); a write that fails
//! (full disk) truncates the partial file back to the last complete record.
//! [`OutputFile::commit`] renames the partial file to the target. An
//! interrupted run or a simulation failure commits what it has (a valid file
//! of everything so far under the final name); a write error commits the
//! truncated file too when it is still readable, and says so; only a process
//! killed outright (SIGKILL, power loss) leaves `<name>.partial` behind.

use crate::error::{Error, Result};
use crate::model::Model;
use std::io::{Seek, Write};
use std::path::{Component, Path, PathBuf};

/// Every file a model read: description, bases, URDF, element files, road CSV.
pub fn model_inputs(model: &Model) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = model
        .provenance
        .files
        .iter()
        .map(|(p, _)| PathBuf::from(p))
        .collect();
    v.push(model.path.clone());
    v.push(model.urdf.path.clone());
    if let Some(r) = &model.desc.road {
        if let crate::road::profile::RoadSpec::Csv(c) = &r.profile {
            let dir = model.path.parent().unwrap_or(Path::new("."));
            v.push(dir.join(&c.path));
        }
    }
    v
}

/// The absolute, link-free form of `p`; for a path that does not exist yet,
/// its nearest existing ancestor resolved and the rest appended (`..` and `.`
/// of the rest folded lexically).
pub fn resolve(p: &Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir()
            .unwrap_or_else(|_| PathBuf::from("."))
            .join(p)
    };
    let mut rest: Vec<std::ffi::OsString> = Vec::new();
    let mut head = abs.as_path();
    loop {
        if let Ok(c) = head.canonicalize() {
            let mut out = c;
            for seg in rest.iter().rev() {
                match Path::new(seg).components().next() {
                    Some(Component::ParentDir) => {
                        out.pop();
                    }
                    Some(Component::CurDir) => {}
                    _ => out.push(seg),
                }
            }
            return out;
        }
        match (head.parent(), head.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_os_string());
                head = parent;
            }
            (Some(parent), None) => {
                // A trailing `..`.
                rest.push("..".into());
                head = parent;
            }
            _ => return abs,
        }
    }
}

/// The paths one command reads and writes.
#[derive(Debug, Default)]
pub struct OutputSet {
    inputs: Vec<(PathBuf, PathBuf)>,
    outputs: Vec<(PathBuf, PathBuf, String)>,
}

impl OutputSet {
    /// A set guarding the given input files.
    pub fn new<P: AsRef<Path>>(inputs: &[P]) -> OutputSet {
        OutputSet {
            inputs: inputs
                .iter()
                .map(|p| (resolve(p.as_ref()), p.as_ref().to_path_buf()))
                .collect(),
            outputs: Vec::new(),
        }
    }

    /// A set guarding every input file of `model`.
    pub fn for_model(model: &Model) -> OutputSet {
        OutputSet::new(&model_inputs(model))
    }

    /// Claims `path` as the output `what` (`--csv`, `--out`, …): refused (exit 2)
    /// when it is an input or already claimed.
    pub fn claim(&mut self, path: &Path, what: &str) -> Result<()> {
        let r = resolve(path);
        if let Some(shown) = self.input_at(&r) {
            return Err(Error::input(
                path,
                format!(
                    "{what} would overwrite the input file {} read by this run; choose another output path",
                    shown.display()
                ),
            ));
        }
        for (ro, shown, w) in &self.outputs {
            if *ro == r {
                return Err(Error::input(
                    path,
                    format!(
                        "{what} is the same file as {w} ({}); give each output its own path",
                        shown.display()
                    ),
                ));
            }
        }
        self.outputs.push((r, path.to_path_buf(), what.to_string()));
        Ok(())
    }

    /// Claims every given path (`None`: not asked for).
    pub fn claim_all(&mut self, paths: &[(Option<&Path>, &str)]) -> Result<()> {
        for (p, what) in paths {
            if let Some(p) = p {
                self.claim(p, what)?;
            }
        }
        Ok(())
    }

    /// Claims a folder that will receive files (`--plots DIR`): refused when
    /// it is one of the input files.
    pub fn claim_dir(&mut self, dir: &Path, what: &str) -> Result<()> {
        match self.input_at(&resolve(dir)) {
            Some(shown) => Err(Error::input(
                dir,
                format!(
                    "{what} names the input file {}, not a folder",
                    shown.display()
                ),
            )),
            None => Ok(()),
        }
    }

    /// The input file (as given) that resolves to `r`, if any.
    fn input_at(&self, r: &Path) -> Option<&Path> {
        self.inputs
            .iter()
            .find(|(ri, _)| ri == r)
            .map(|(_, shown)| shown.as_path())
    }
}

/// `x.partial` beside `x`.
pub fn partial_path(target: &Path) -> PathBuf {
    let mut name = target
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_else(|| "output".into());
    name.push(".partial");
    target.with_file_name(name)
}

/// One output being written: a locked `<name>.partial` renamed on commit.
pub struct OutputFile {
    target: PathBuf,
    partial: PathBuf,
    file: Option<std::fs::File>,
    buf: Vec<u8>,
    /// Bytes of complete records on disk.
    good: u64,
    /// (device, inode) of the partial file, to notice its folder being removed.
    #[cfg(unix)]
    id: (u64, u64),
    /// Fault injection for tests: fail once this many bytes are on disk.
    fail_after: Option<u64>,
}

#[cfg(unix)]
fn file_id(m: &std::fs::Metadata) -> (u64, u64) {
    use std::os::unix::fs::MetadataExt;
    (m.dev(), m.ino())
}

#[cfg(unix)]
fn try_lock(f: &std::fs::File) -> std::io::Result<bool> {
    use std::os::fd::AsRawFd;
    // SAFETY: flock on a descriptor this process owns.
    let r = unsafe { libc::flock(f.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
    if r == 0 {
        return Ok(true);
    }
    let e = std::io::Error::last_os_error();
    if e.kind() == std::io::ErrorKind::WouldBlock {
        Ok(false)
    } else {
        Err(e)
    }
}

impl OutputFile {
    /// Creates the folder and the locked, empty `<target>.partial`.
    pub fn create(target: &Path) -> Result<OutputFile> {
        if let Some(d) = target.parent() {
            if !d.as_os_str().is_empty() {
                std::fs::create_dir_all(d).map_err(|e| Error::output(d, e))?;
            }
        }
        let partial = partial_path(target);
        let io = |e: std::io::Error| Error::output(&partial, e);
        for _ in 0..8 {
            let f = std::fs::OpenOptions::new()
                .create(true)
                .truncate(false)
                .write(true)
                .open(&partial)
                .map_err(io)?;
            #[cfg(unix)]
            let id = {
                if !try_lock(&f).map_err(io)? {
                    return Err(Error::input(
                        target,
                        format!(
                            "another emvib run is writing this file (it holds the lock on {}); wait for it to finish or choose another output path",
                            partial.display()
                        ),
                    ));
                }
                // The file may have been renamed to its target between our
                // open and our lock (a run that just finished): start over.
                let mine = file_id(&f.metadata().map_err(io)?);
                match std::fs::metadata(&partial) {
                    Ok(m) if file_id(&m) == mine => {}
                    _ => continue,
                }
                mine
            };
            f.set_len(0).map_err(io)?;
            return Ok(OutputFile {
                target: target.to_path_buf(),
                partial,
                file: Some(f),
                buf: Vec::with_capacity(1 << 16),
                good: 0,
                #[cfg(unix)]
                id,
                fail_after: None,
            });
        }
        Err(Error::output(
            target,
            format!("could not take the lock on {}", partial.display()),
        ))
    }

    /// The final path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The `.partial` path written until commit.
    pub fn partial(&self) -> &Path {
        &self.partial
    }

    /// Test hook: the disk is "full" once `bytes` are on it.
    pub fn fail_after(&mut self, bytes: u64) {
        self.fail_after = Some(bytes);
    }

    /// Writes the buffered bytes (complete records) to the disk; on failure
    /// the file is cut back to the last complete record.
    pub fn flush_records(&mut self) -> Result<()> {
        self.flush_io().map_err(|e| Error::output(&self.target, e))
    }

    fn flush_io(&mut self) -> std::io::Result<()> {
        let failed = |e: std::io::Error| {
            std::io::Error::new(
                e.kind(),
                format!("write failed: {e} (the complete records written before are kept)"),
            )
        };
        if !self.buf.is_empty() {
            let Some(f) = self.file.as_mut() else {
                return Err(failed(std::io::Error::other("the file is already closed")));
            };
            let n = self.buf.len() as u64;
            let r = match self.fail_after {
                Some(limit) if self.good + n > limit => {
                    let keep = (limit.saturating_sub(self.good)) as usize;
                    let _ = f.write_all(&self.buf[..keep]);
                    Err(std::io::Error::from_raw_os_error(libc::ENOSPC))
                }
                _ => f.write_all(&self.buf),
            };
            self.buf.clear();
            if let Err(e) = r {
                let _ = f.set_len(self.good);
                let _ = f.seek(std::io::SeekFrom::Start(self.good));
                return Err(failed(e));
            }
            self.good += n;
        }
        self.check_present().map_err(failed)
    }

    /// The partial file must still be where it was created (a removed output
    /// folder is otherwise noticed only at the rename).
    fn check_present(&self) -> std::io::Result<()> {
        #[cfg(unix)]
        match std::fs::metadata(&self.partial) {
            Ok(m) if file_id(&m) == self.id => Ok(()),
            _ => Err(std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!(
                    "{} was removed or replaced while being written",
                    self.partial.display()
                ),
            )),
        }
        #[cfg(not(unix))]
        Ok(())
    }

    /// Flushes and renames `<target>.partial` to the target.
    pub fn commit(mut self) -> Result<PathBuf> {
        self.flush_records()?;
        self.rename()
    }

    /// Renames what is on the disk (complete records) to the target, after a
    /// write error: the caller reports the error; the file is still valid.
    pub fn commit_written(mut self) -> Result<PathBuf> {
        self.buf.clear();
        self.rename()
    }

    fn rename(&mut self) -> Result<PathBuf> {
        if let Some(f) = self.file.as_ref() {
            let _ = f.sync_data();
        }
        std::fs::rename(&self.partial, &self.target).map_err(|e| {
            Error::output(
                &self.target,
                format!("cannot rename {} to it: {e}", self.partial.display()),
            )
        })?;
        // Closing releases the lock (after the rename, so a second run
        // waiting on the partial name cannot take over the finished file).
        self.file = None;
        Ok(self.target.clone())
    }
}

impl Write for OutputFile {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.buf.extend_from_slice(b);
        Ok(b.len())
    }

    /// Writes the buffered records to the disk (call at record boundaries).
    fn flush(&mut self) -> std::io::Result<()> {
        self.flush_io()
    }
}

/// Writes a whole text file through a locked partial file and a rename.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    let mut f = OutputFile::create(path)?;
    f.buf.extend_from_slice(text.as_bytes());
    f.commit().map(|_| ())
}

/// Writes a whole file produced by `write` (given the partial path) and renames it.
pub fn write_with(
    path: &Path,
    write: impl FnOnce(&Path) -> std::result::Result<(), String>,
) -> Result<()> {
    let f = OutputFile::create(path)?;
    write(f.partial()).map_err(|e| Error::output(path, e))?;
    f.commit_written().map(|_| ())
}

/// The image format of a plot path: `svg` or `png` by extension; any other
/// extension is refused (a PNG under a `.jpg` name helps no one).
pub fn plot_format(path: &Path, what: &str) -> Result<&'static str> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("svg") => Ok("svg"),
        Some("png") => Ok("png"),
        other => Err(Error::input(
            path,
            format!(
                "{what}: the plot format is chosen by the extension, .png or .svg (got {})",
                match other {
                    Some(e) => format!("'.{e}'"),
                    None => "none".to_string(),
                }
            ),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("emvib_output_{}_{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn resolve_folds_missing_tails() {
        let d = tmp("resolve");
        std::fs::write(d.join("a.toml"), "x").unwrap();
        let via = d.join("new/../a.toml");
        assert_eq!(resolve(&via), d.join("a.toml").canonicalize().unwrap());
        let mut s = OutputSet::new(&[d.join("a.toml")]);
        let e = s.claim(&via, "--out").unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("a.toml"), "{e}");
        s.claim(&d.join("o.csv"), "--csv").unwrap();
        let e = s.claim(&d.join("./o.csv"), "--out").unwrap_err();
        assert!(e.to_string().contains("--csv"), "{e}");
    }

    #[test]
    fn lock_refuses_a_second_writer_and_commit_renames() {
        let d = tmp("lock");
        let t = d.join("o.csv");
        let mut a = OutputFile::create(&t).unwrap();
        let e = OutputFile::create(&t).err().unwrap();
        assert!(e.to_string().contains("another emvib run"), "{e}");
        a.write_all(b"x,y\n").unwrap();
        a.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&t).unwrap(), "x,y\n");
        assert!(!partial_path(&t).exists());
        // After the first finished, a second may write.
        write_text(&t, "z\n").unwrap();
        assert_eq!(std::fs::read_to_string(&t).unwrap(), "z\n");
    }

    #[test]
    fn a_failed_write_keeps_complete_records() {
        let d = tmp("full");
        let t = d.join("o.csv");
        let mut f = OutputFile::create(&t).unwrap();
        f.fail_after(10);
        f.write_all(b"row1\n").unwrap();
        f.flush_records().unwrap();
        f.write_all(b"row2-long\n").unwrap();
        let e = f.flush_records().unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert_eq!(std::fs::read(partial_path(&t)).unwrap(), b"row1\n");
        f.commit_written().unwrap();
        assert_eq!(std::fs::read(&t).unwrap(), b"row1\n");
    }
}

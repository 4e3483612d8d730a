//! What a run leaves behind, written so that nothing is lost when it stops.
//!
//! * [`OutputDir`]: the output directory, owned by one run at a time (an
//!   exclusive lock held for the run), with the files of an earlier run in
//!   it removed first (only those a run listed in its manifest).
//! * [`CsvSeries`]: a CSV time series, flushed row by row, so a killed run
//!   leaves complete rows.
//! * [`progress_bar`]: the one progress bar of every long run.
//! * [`FrameClock`]: when a run writes its next frame.
//! * [`write_json`]: `summary.json` and friends, written to a temporary file
//!   and renamed into place.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Errors of the run output.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file or directory could not be written.
    #[error("cannot write {path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        error: std::io::Error,
    },
    /// Another run holds the directory.
    #[error("output directory {path} is in use by another run (its lock {lock} is held); wait for it or choose another --out")]
    InUse {
        /// The directory.
        path: PathBuf,
        /// The lock file.
        lock: PathBuf,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |error| OutputError::Io {
        path: path.to_path_buf(),
        error,
    }
}

/// Name of the lock file in an output directory.
pub const LOCK_FILE: &str = ".mmcl-lock";
/// Name of the manifest of the files a run wrote.
pub const MANIFEST_FILE: &str = ".mmcl-files";

/// An output directory owned by this run until dropped.
///
/// [`OutputDir::claim`] creates the directory, takes an exclusive lock on
/// its lock file (a second run into the same directory gets
/// [`OutputError::InUse`]; the lock dies with the process, so a killed run
/// never leaves the directory locked), and removes the entries the previous
/// run listed in the manifest, so no stale frame survives beside the new
/// ones. Files the user put there are never touched.
#[derive(Debug)]
pub struct OutputDir {
    path: PathBuf,
    _lock: File,
    manifest: File,
}

impl OutputDir {
    /// Claims `path` (see the type docs).
    pub fn claim(path: &Path) -> Result<Self, OutputError> {
        std::fs::create_dir_all(path).map_err(io(path))?;
        let lock_path = path.join(LOCK_FILE);
        let lock = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(io(&lock_path))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(OutputError::InUse {
                    path: path.to_path_buf(),
                    lock: lock_path,
                })
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io(&lock_path)(e)),
        }
        let manifest_path = path.join(MANIFEST_FILE);
        if let Ok(text) = std::fs::read_to_string(&manifest_path) {
            for entry in text.lines().filter(|l| is_plain_entry(l)) {
                let p = path.join(entry);
                let _ = if p.is_dir() {
                    std::fs::remove_dir_all(&p)
                } else {
                    std::fs::remove_file(&p)
                };
            }
        }
        let manifest = File::create(&manifest_path).map_err(io(&manifest_path))?;
        Ok(Self {
            path: path.to_path_buf(),
            _lock: lock,
            manifest,
        })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `name` inside the directory, listed in the manifest (a top-level file
    /// or directory name; a directory is removed whole by the next run).
    pub fn file(&mut self, name: &str) -> Result<PathBuf, OutputError> {
        debug_assert!(is_plain_entry(name), "manifest entries are plain names: {name}");
        let manifest_path = self.path.join(MANIFEST_FILE);
        writeln!(self.manifest, "{name}")
            .and_then(|_| self.manifest.flush())
            .map_err(io(&manifest_path))?;
        Ok(self.path.join(name))
    }
}

/// A manifest entry is one path component, not `.`/`..` nor hidden.
fn is_plain_entry(name: &str) -> bool {
    !name.is_empty() && !name.starts_with('.') && !name.contains('/') && !name.contains('\\')
}

/// A CSV time series: a header, then rows, each flushed to the file as it is
/// written (a run killed between rows leaves only complete rows).
pub struct CsvSeries {
    path: PathBuf,
    out: BufWriter<File>,
    columns: usize,
}

impl CsvSeries {
    /// Creates `path` with the header `columns` (names with their units).
    pub fn create<S: AsRef<str>>(path: &Path, columns: &[S]) -> Result<Self, OutputError> {
        let file = File::create(path).map_err(io(path))?;
        let mut s = Self {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
            columns: columns.len(),
        };
        let header: Vec<&str> = columns.iter().map(|c| c.as_ref()).collect();
        s.line(&header.join(","))?;
        Ok(s)
    }

    /// Number of columns.
    pub fn columns(&self) -> usize {
        self.columns
    }

    /// Appends one row of numbers (`{:e}`, round-trip exact), flushed.
    pub fn row(&mut self, values: &[f64]) -> Result<(), OutputError> {
        debug_assert_eq!(values.len(), self.columns, "{}", self.path.display());
        let cells: Vec<String> = values.iter().map(|v| format!("{v:e}")).collect();
        self.line(&cells.join(","))
    }

    /// Appends one row given as formatted cells, flushed.
    pub fn row_cells<S: AsRef<str>>(&mut self, cells: &[S]) -> Result<(), OutputError> {
        debug_assert_eq!(cells.len(), self.columns, "{}", self.path.display());
        let cells: Vec<&str> = cells.iter().map(|c| c.as_ref()).collect();
        self.line(&cells.join(","))
    }

    fn line(&mut self, text: &str) -> Result<(), OutputError> {
        writeln!(self.out, "{text}").and_then(|_| self.out.flush()).map_err(io(&self.path))
    }
}

/// The progress bar of a long run: steps done, a message (simulated time,
/// residuals), elapsed time and ETA; hidden when `enabled` is false.
pub fn progress_bar(enabled: bool, steps: u64) -> indicatif::ProgressBar {
    if !enabled {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(steps);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} step {pos}/{len} {msg} [{elapsed_precise} < {eta_precise}]")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// When a run writes output frames: every `interval_s` of simulated time
/// (infinite: never between the first and the last), on the first step whose
/// time reaches the next due time. A part in 1e9 of slack, so a frame due at
/// t does not slip a step because the summed time steps fall a rounding error
/// short of t.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameClock {
    interval_s: f64,
    next_s: f64,
}

impl FrameClock {
    /// A clock whose first frame falls due after `interval_s` (s).
    pub fn new(interval_s: f64) -> Self {
        Self {
            interval_s,
            next_s: interval_s,
        }
    }

    /// Whether a frame is due at `time_s`; if so, the next due time moves past it.
    pub fn due(&mut self, time_s: f64) -> bool {
        let reached = |next: f64| time_s >= next * (1.0 - 1e-9);
        if !reached(self.next_s) {
            return false;
        }
        while reached(self.next_s) {
            self.next_s += self.interval_s;
        }
        true
    }
}

/// Writes `value` as pretty JSON to `path`, through a temporary file renamed
/// into place (a reader never sees half a file).
pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<(), OutputError> {
    let text = serde_json::to_string_pretty(value).expect("a JSON value serialises") + "\n";
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text).map_err(io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("run-output-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_directory_has_one_owner_and_stale_files_go() {
        let d = scratch("owner");
        {
            let mut a = OutputDir::claim(&d).unwrap();
            assert!(matches!(OutputDir::claim(&d), Err(OutputError::InUse { .. })));
            std::fs::write(a.file("old.csv").unwrap(), "x").unwrap();
            std::fs::create_dir_all(a.file("vtk").unwrap()).unwrap();
            std::fs::write(d.join("vtk").join("frame_000009.vtu"), "x").unwrap();
        }
        std::fs::write(d.join("notes.txt"), "the user's").unwrap();
        let _b = OutputDir::claim(&d).unwrap();
        assert!(!d.join("old.csv").exists() && !d.join("vtk").exists());
        assert!(d.join("notes.txt").exists());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn frames_fall_due_once_per_interval() {
        let mut c = FrameClock::new(1e-12);
        let due: Vec<bool> = (1..=7).map(|k| c.due(k as f64 * 0.4e-12)).collect();
        assert_eq!(due, [false, false, true, false, true, false, false]);
        let mut never = FrameClock::new(f64::INFINITY);
        assert!(!never.due(1.0));
    }

    #[test]
    fn csv_rows_are_on_disk_at_once() {
        let d = scratch("csv");
        std::fs::create_dir_all(&d).unwrap();
        let p = d.join("t.csv");
        let mut c = CsvSeries::create(&p, &["t_s", "x_m"]).unwrap();
        c.row(&[1e-12, 0.5]).unwrap();
        // Not dropped: the row must already be in the file.
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "t_s,x_m\n1e-12,5e-1\n");
        let _ = std::fs::remove_dir_all(&d);
    }
}

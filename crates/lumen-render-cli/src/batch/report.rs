//! The batch report: one JSON line per output, written as the batch goes.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::Serialize;

/// What became of one output (one view of one model).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Rendered and written.
    Ok,
    /// Already complete from an earlier run (every file present and newer
    /// than the input).
    Skipped,
    /// Failed: see the error.
    Error,
}

/// One line of `report.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Record {
    /// The input file, as found.
    pub file: String,
    /// Its key: the path relative to its input root, which names the
    /// output directory.
    pub key: String,
    /// The view index, or `None` when the whole model failed (it could not
    /// be read).
    pub view: Option<u32>,
    /// What happened.
    pub status: Status,
    /// The error message, for [`Status::Error`].
    pub error: Option<String>,
    /// The model's triangles, when it was loaded.
    pub triangles: Option<usize>,
    /// Milliseconds spent on this output (the model's loading is counted
    /// in its first rendered view).
    pub milliseconds: f64,
    /// The files written (or found complete) for this output.
    pub outputs: Vec<String>,
    /// For `--depth png16`: the eye-space depth range `[lo, hi]` the 16-bit
    /// values span (`z = lo + (v - 1) (hi - lo) / 65534`, 0 = nothing).
    pub depth_range: Option<[f32; 2]>,
}

impl Record {
    /// The record as one JSON line (with its newline).
    #[must_use]
    pub fn to_line(&self) -> String {
        let mut s = serde_json::to_string(self).unwrap_or_else(|e| {
            format!("{{\"file\":{:?},\"status\":\"error\",\"error\":\"cannot encode the record: {e}\"}}", self.file)
        });
        s.push('\n');
        s
    }
}

/// The report file: truncated when a batch starts (it describes the last
/// run: every output of it once, as ok, skipped or error), then appended
/// one whole line per write, so a killed batch leaves only whole lines.
#[derive(Debug)]
pub struct Report {
    path: PathBuf,
    file: Option<Mutex<File>>,
}

impl Report {
    /// Creates (truncates) the report at `path`.
    ///
    /// # Errors
    /// The operating system's error.
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let file = File::create(path)?;
        Ok(Self {
            path: path.to_path_buf(),
            file: Some(Mutex::new(file)),
        })
    }

    /// A report that writes nowhere (the records are still returned).
    #[must_use]
    pub fn none() -> Self {
        Self {
            path: PathBuf::new(),
            file: None,
        }
    }

    /// Where it is written.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends `record` as one line.
    ///
    /// # Errors
    /// The operating system's error.
    pub fn write(&self, record: &Record) -> std::io::Result<()> {
        if let Some(file) = &self.file {
            let line = record.to_line();
            let mut f = file
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            f.write_all(line.as_bytes())?;
            f.flush()?;
        }
        Ok(())
    }
}

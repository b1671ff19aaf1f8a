//! Errors: one line naming the file and, where known, the line or byte
//! offset.

use std::fmt;

use lumen_math::budget::BudgetError;

/// Where in the file a problem is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum At {
    /// A 1-based line of a text file (OBJ, MTL, ASCII PLY, ASCII STL).
    Line(usize),
    /// A 0-based byte offset (binary PLY and STL, invalid UTF-8).
    Byte(u64),
}

/// A file that could not be loaded.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeshIoError {
    /// The file's name as given.
    pub file: String,
    /// Where in it, when known.
    pub at: Option<At>,
    /// What is wrong (one line).
    pub message: String,
}

impl fmt::Display for MeshIoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let msg = self.message.replace(['\n', '\r'], " ");
        match self.at {
            Some(At::Line(n)) => write!(f, "{}: line {n}: {msg}", self.file),
            Some(At::Byte(n)) => write!(f, "{}: byte {n}: {msg}", self.file),
            None => write!(f, "{}: {msg}", self.file),
        }
    }
}

impl std::error::Error for MeshIoError {}

/// An error before the file's name is attached.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Problem {
    pub at: Option<At>,
    pub message: String,
}

impl Problem {
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            at: None,
            message: message.into(),
        }
    }

    pub fn line(line: usize, message: impl Into<String>) -> Self {
        Self {
            at: Some(At::Line(line)),
            message: message.into(),
        }
    }

    pub fn byte(offset: u64, message: impl Into<String>) -> Self {
        Self {
            at: Some(At::Byte(offset)),
            message: message.into(),
        }
    }

    pub fn in_file(self, file: &str) -> MeshIoError {
        MeshIoError {
            file: file.to_owned(),
            at: self.at,
            message: self.message,
        }
    }
}

impl From<BudgetError> for Problem {
    fn from(e: BudgetError) -> Self {
        Problem::new(e.to_string())
    }
}

pub(crate) type Result<T> = std::result::Result<T, Problem>;

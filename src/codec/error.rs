//! The catalog's error and the DBC attribute it reads: a leaf shared by `compile.rs` and
//! `catalog.rs`, so that catalog calls compile and compile imports nothing of catalog back.

use std::fmt;
use std::path::{Path, PathBuf};

/// The attribute naming an ARINC word's encoding, on its `<W>_LABEL` signal.
pub const ENCODING_ATTRIBUTE: &str = "ArincEncoding";

/// A DBC problem, located: file, and where known line, message and signal.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CatalogError {
    pub file: PathBuf,
    pub line: Option<usize>,
    pub message: Option<String>,
    pub signal: Option<String>,
    pub reason: String,
}

impl fmt::Display for CatalogError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        if let Some(m) = &self.message {
            write!(f, ": message {m}")?;
        }
        if let Some(s) = &self.signal {
            write!(f, ", signal {s}")?;
        }
        write!(f, ": {}", self.reason)
    }
}

impl std::error::Error for CatalogError {}

/// A [`CatalogError`] about `file` alone (no line, message or signal yet).
pub(super) fn err(file: &Path, reason: impl Into<String>) -> CatalogError {
    CatalogError {
        file: file.to_path_buf(),
        line: None,
        message: None,
        signal: None,
        reason: reason.into(),
    }
}

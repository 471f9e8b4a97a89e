//! The repository's root, and scratch directories that remove themselves.
#![allow(dead_code)] // Each test binary uses its own subset of these helpers.

use std::path::{Path, PathBuf};

/// The repository's root (the package's manifest directory).
pub const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The repository's root as a path.
pub fn root() -> &'static Path {
    Path::new(ROOT)
}

/// A path in the repository.
pub fn repo(rel: &str) -> PathBuf {
    root().join(rel)
}

/// A scratch directory, removed (with its contents) when dropped, a failing test's too.
pub struct TempDir(PathBuf);

impl TempDir {
    /// `$TMPDIR/adins-<name>-<pid>`, emptied if it exists. Tests run in parallel threads of
    /// one process: each names its own.
    pub fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!("adins-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        TempDir(p)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }

    pub fn join(&self, rel: &str) -> PathBuf {
        self.0.join(rel)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

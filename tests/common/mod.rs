//! Shared helpers for integration tests. Each submodule documents itself; the ones every kind of
//! test needs are re-exported here: the `adins` binary run from the repository's root
//! ([`adins`], [`adins_cmd`], [`adins_stdin`]), the root itself ([`root`], [`repo`]),
//! [`TempDir`], and [`require_tool`] for a test that needs a program of the system.
#![allow(unused_imports)] // Each test binary uses its own subset of these helpers.

pub mod bin;
pub mod daemon;
pub mod fake;
pub mod fs;
pub mod tmux;
pub mod tools;
pub mod vcan;

pub use bin::{ADINS, adins, adins_cmd, adins_stdin, text};
pub use fs::{ROOT, TempDir, repo, root};
pub use tools::require_tool;

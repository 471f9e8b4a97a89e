//! Programs of the system a test runs (systemd-analyze, logrotate, man, groff, script,
//! chromium …). A check that did not run must not pass: a test whose program is missing fails,
//! naming it, unless `ADINS_SKIP_MISSING_TOOLS` says to skip, and then it says what it skipped.
//! `vcan-scripts/check-prereqs --install` (which `test-all` runs first) installs them all.
#![allow(dead_code)] // Each test binary uses its own subset of these helpers.

use std::path::{Path, PathBuf};

/// Set (to anything but empty or `0`), a missing program skips the check that needs it
/// instead of failing the test.
pub const SKIP_MISSING_TOOLS: &str = "ADINS_SKIP_MISSING_TOOLS";

/// Where `name` is on `PATH` (a name with a `/` is taken as a path), if it is.
pub fn find_tool(name: &str) -> Option<PathBuf> {
    let executable = |p: &Path| {
        use std::os::unix::fs::PermissionsExt as _;
        p.metadata()
            .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    };
    if name.contains('/') {
        return Some(PathBuf::from(name)).filter(|p| executable(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| executable(p))
}

/// Whether `ADINS_SKIP_MISSING_TOOLS` is set.
pub fn skipping_missing_tools() -> bool {
    std::env::var_os(SKIP_MISSING_TOOLS).is_some_and(|v| !v.is_empty() && v != "0")
}

/// True when `name` is installed. When it is not, the test fails here, saying how to install
/// it; with `ADINS_SKIP_MISSING_TOOLS` set it says on stderr that the check is skipped and
/// returns false instead, for the caller to skip what needs `name`.
#[track_caller]
pub fn require_tool(name: &str) -> bool {
    if find_tool(name).is_some() {
        return true;
    }
    assert!(
        skipping_missing_tools(),
        "{name} is missing: install it (vcan-scripts/check-prereqs --install) or set \
         {SKIP_MISSING_TOOLS}=1"
    );
    eprintln!(
        "SKIPPED: {name} is missing and {SKIP_MISSING_TOOLS} is set: what needs it is not checked"
    );
    false
}

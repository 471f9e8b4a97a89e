//! Running the `adins` binary cargo built for the tests, from the repository's root (where a
//! user of a checkout runs it, and where cargo runs the tests), its output captured.
#![allow(dead_code)] // Each test binary uses its own subset of these helpers.

use super::fs::ROOT;
use std::io::Write as _;
use std::process::{Command, Output, Stdio};

/// The adins binary cargo built for these tests.
pub const ADINS: &str = env!("CARGO_BIN_EXE_adins");

/// `adins` in the repository's root, for a test to add arguments, environment and stdio to.
pub fn adins_cmd() -> Command {
    let mut c = Command::new(ADINS);
    c.current_dir(ROOT);
    c
}

/// Runs `adins ARGS` to its end: exit status, stdout and stderr.
pub fn adins(args: &[&str]) -> Output {
    adins_cmd().args(args).output().expect("run adins")
}

/// Runs `adins ARGS` with `stdin` as its standard input. The input is written from another
/// thread, so a large input and output cannot fill both pipes and stall; a refused input may
/// close stdin early, so a failed write is expected and not an error.
pub fn adins_stdin(args: &[&str], stdin: &[u8]) -> Output {
    let mut child = adins_cmd()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run adins");
    let mut pipe = child.stdin.take().unwrap();
    let input = stdin.to_vec();
    let writer = std::thread::spawn(move || {
        let _ = pipe.write_all(&input);
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    out
}

/// Output bytes as text, invalid UTF-8 replaced (for messages and `contains` checks).
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

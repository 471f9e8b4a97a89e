//! The logging set-up every verb shares (`--log-format`, RUST_LOG, colour only on a terminal,
//! journald detection), checked on the binary with stderr going to a file, a pipe and a pty.
//!
//! `adins decode MISSING` is the probe: it runs on any host (no CAN), logs the set-up line at
//! debug, and fails with an error, so stderr holds both a log event and the fatal error.

mod common;

use common::{ADINS, ROOT, TempDir, adins_cmd, require_tool};
use std::fs::File;
use std::os::unix::fs::MetadataExt;
use std::process::{Command, Output, Stdio};

const MISSING: &str = "/nonexistent/adins-logging-probe.log";

/// Runs `adins ARGS` with stderr into a file; returns (status, stderr bytes).
fn run_to_file(
    name: &str,
    args: &[&str],
    env: &[(&str, &str)],
) -> (std::process::ExitStatus, Vec<u8>) {
    let dir = TempDir::new(&format!("logging-{name}"));
    let path = dir.join(name);
    let file = File::create(&path).unwrap();
    let mut cmd = adins_cmd();
    cmd.args(args)
        .env_remove("NO_COLOR")
        .env_remove("JOURNAL_STREAM")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(file);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let status = cmd.status().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    (status, bytes)
}

fn has_esc(bytes: &[u8]) -> bool {
    bytes.contains(&0x1b)
}

#[test]
fn text_logs_to_a_file_carry_no_ansi_escapes() {
    let (status, err) = run_to_file("text.err", &["decode", MISSING], &[("RUST_LOG", "debug")]);
    let text = String::from_utf8_lossy(&err);
    assert!(!status.success(), "decode of a missing file succeeded");
    // A log event really was written (else "no escapes" would prove nothing).
    assert!(
        text.contains("logging set up"),
        "no debug log line in:\n{text}"
    );
    assert!(
        text.contains(&format!("adins: cannot open {MISSING}")),
        "no fatal error line in:\n{text}"
    );
    assert!(
        !has_esc(&err),
        "ESC byte in stderr written to a file:\n{text:?}"
    );
}

#[test]
fn text_logs_are_coloured_on_a_terminal_unless_no_color() {
    // util-linux script(1) gives the child a pty as stdin/stdout/stderr.
    if !require_tool("script") {
        eprintln!("NOT CHECKED: colour on a terminal");
        return;
    }
    let pty = |no_color: bool| -> Vec<u8> {
        let inner = format!("env RUST_LOG=debug {ADINS} decode {MISSING}");
        let mut cmd = Command::new("script");
        cmd.current_dir(ROOT)
            .args(["-q", "-e", "-c", &inner, "/dev/null"])
            .env_remove("NO_COLOR")
            .env_remove("JOURNAL_STREAM")
            .stdin(Stdio::null());
        if no_color {
            cmd.env("NO_COLOR", "1");
        }
        let out = cmd.output().unwrap();
        assert!(
            !out.stdout.is_empty(),
            "script(1) captured nothing: {out:?}"
        );
        out.stdout
    };
    let coloured = pty(false);
    assert!(
        has_esc(&coloured),
        "no colour on a terminal:\n{}",
        String::from_utf8_lossy(&coloured)
    );
    let plain = pty(true);
    assert!(
        String::from_utf8_lossy(&plain).contains("logging set up"),
        "no log line under NO_COLOR"
    );
    assert!(!has_esc(&plain), "colour despite NO_COLOR=1");
}

#[test]
fn json_format_gives_one_object_per_line_including_the_fatal_error() {
    // The flag is global: accepted before or after the subcommand.
    for args in [
        ["--log-format", "json", "decode", MISSING],
        ["decode", "--log-format", "json", MISSING],
    ] {
        let (status, err) = run_to_file("json.err", &args, &[("RUST_LOG", "debug")]);
        assert!(!status.success());
        let text = String::from_utf8(err).unwrap();
        let events: Vec<serde_json::Value> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l:?}")))
            .collect();
        assert!(
            events.len() >= 2,
            "expected the set-up and error events:\n{text}"
        );
        for e in &events {
            assert!(e.is_object(), "{e}");
            for key in ["timestamp", "level", "target", "message"] {
                assert!(e.get(key).is_some(), "no {key} in {e}");
            }
        }
        let setup = &events[0];
        assert_eq!(setup["level"], "DEBUG");
        assert_eq!(setup["message"], "logging set up");
        assert_eq!(setup["format"], "Json");
        let last = events.last().unwrap();
        assert_eq!(last["level"], "ERROR", "{last}");
        assert!(
            last["message"].as_str().unwrap().contains(MISSING),
            "{last}"
        );
    }
}

#[test]
fn rust_log_still_filters() {
    let (_, err) = run_to_file("warn.err", &["decode", MISSING], &[("RUST_LOG", "warn")]);
    let text = String::from_utf8_lossy(&err);
    assert!(
        !text.contains("logging set up"),
        "debug line at RUST_LOG=warn:\n{text}"
    );
    assert!(text.contains("adins: cannot open"), "{text}");
    let (_, err) = run_to_file(
        "json-warn.err",
        &["--log-format", "json", "decode", MISSING],
        &[("RUST_LOG", "warn")],
    );
    let text = String::from_utf8(err).unwrap();
    assert_eq!(
        text.lines().count(),
        1,
        "only the error event at warn:\n{text}"
    );
}

#[test]
fn text_on_the_journal_has_priorities_and_no_timestamp() {
    // JOURNAL_STREAM naming the file stderr goes to is what systemd sets for a service whose
    // stderr is the journal; a stale value (another inode) must not change anything.
    let dir = TempDir::new("logging-journal");
    let path = dir.join("journal.err");
    let probe = |value: String| -> String {
        let file = File::create(&path).unwrap();
        let status = adins_cmd()
            .args(["decode", MISSING])
            .env("RUST_LOG", "debug")
            .env("JOURNAL_STREAM", value)
            .stdin(Stdio::null())
            .stderr(file)
            .status()
            .unwrap();
        assert!(!status.success());
        std::fs::read_to_string(&path).unwrap()
    };
    // Created (truncated) again by each probe: same inode, so the metadata stays right.
    File::create(&path).unwrap();
    let meta = std::fs::metadata(&path).unwrap();
    let ours = probe(format!("{}:{}", meta.dev(), meta.ino()));
    let lines: Vec<&str> = ours.lines().collect();
    assert_eq!(lines.len(), 2, "{ours}");
    // sd-daemon(3) priority prefixes (7 debug, 3 error) instead of a timestamp.
    assert!(
        lines[0].starts_with("<7>DEBUG ") && lines[0].contains("logging set up"),
        "{ours}"
    );
    assert!(lines[0].contains("journal=true"), "{ours}");
    assert!(
        lines[1].starts_with(&format!("<3>adins: cannot open {MISSING}")),
        "{ours}"
    );
    assert!(!has_esc(ours.as_bytes()));

    let stale = probe(format!("{}:{}", meta.dev(), meta.ino() + 1));
    let line = stale
        .lines()
        .find(|l| l.contains("logging set up"))
        .unwrap();
    assert!(
        line.as_bytes()[0].is_ascii_digit(),
        "no timestamp with a stale JOURNAL_STREAM: {line:?}"
    );
    assert!(
        !stale.contains('<'),
        "priority prefix off the journal: {stale}"
    );
}

#[test]
fn a_bad_log_format_is_refused() {
    let out: Output = adins_cmd()
        .args(["--log-format", "xml", "decode", MISSING])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("invalid value 'xml'") && err.contains("json"),
        "{err}"
    );
}

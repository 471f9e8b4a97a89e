//! packaging/: the systemd unit, its drop-ins (real time, a metrics allow-list) and the logrotate
//! snippet (its postrotate failure path played with stand-in commands).
//!
//! The unit's key lines are checked by parsing it, and its ExecStart arguments against the
//! binary's own command line; `systemd-analyze verify` checks the unit (Debian package
//! `systemd`, with `man-db` for its Documentation= pages) and `logrotate` runs the snippet. A
//! tool that is missing fails its test: nothing claims a verification that did not run
//! (`ADINS_SKIP_MISSING_TOOLS=1` skips it instead, and the test says so).

mod common;

use common::{ADINS, TempDir, repo, require_tool};
use std::process::Command;

const INSTALLED_BIN: &str = "/usr/local/bin/adins";

fn unit_text() -> String {
    std::fs::read_to_string(repo("packaging/adins.service")).unwrap()
}

/// `key=value` assignments of one section, in order (comments and blank lines skipped).
fn section(text: &str, name: &str) -> Vec<(String, String)> {
    let mut inside = false;
    let mut out = Vec::new();
    for line in text.lines().map(str::trim) {
        if line.is_empty() || line.starts_with('#') || line.starts_with(';') {
            continue;
        }
        if line.starts_with('[') {
            inside = line == format!("[{name}]");
            continue;
        }
        if inside {
            let (k, v) = line
                .split_once('=')
                .unwrap_or_else(|| panic!("not key=value: {line:?}"));
            out.push((k.to_string(), v.to_string()));
        }
    }
    out
}

fn values<'a>(sec: &'a [(String, String)], key: &str) -> Vec<&'a str> {
    sec.iter()
        .filter(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
        .collect()
}

fn one<'a>(sec: &'a [(String, String)], key: &str) -> &'a str {
    match values(sec, key).as_slice() {
        [v] => v,
        other => panic!("{key}: expected one assignment, found {other:?}"),
    }
}

#[test]
fn unit_key_lines() {
    let text = unit_text();
    let svc = section(&text, "Service");
    assert_eq!(one(&svc, "Type"), "notify");
    assert_eq!(one(&svc, "WatchdogSec"), "10s");
    assert_eq!(one(&svc, "Restart"), "on-failure");
    assert_eq!(one(&svc, "DynamicUser"), "yes");
    assert!(values(&svc, "User").is_empty(), "User= beside DynamicUser=");
    // One capability, and only for SO_RCVBUFFORCE.
    assert_eq!(one(&svc, "AmbientCapabilities"), "CAP_NET_ADMIN");
    assert_eq!(one(&svc, "CapabilityBoundingSet"), "CAP_NET_ADMIN");
    assert_eq!(one(&svc, "LogsDirectory"), "adins");
    assert_eq!(one(&svc, "RuntimeDirectory"), "adins");
    assert_eq!(one(&svc, "ConfigurationDirectory"), "adins");
    let families: Vec<&str> = one(&svc, "RestrictAddressFamilies")
        .split_whitespace()
        .collect();
    for f in ["AF_CAN", "AF_UNIX", "AF_NETLINK", "AF_INET", "AF_INET6"] {
        assert!(families.contains(&f), "{f} not allowed: {families:?}");
    }
    // The CAN interfaces are in the host's namespace: a private network would hide them.
    assert!(values(&svc, "PrivateNetwork").iter().all(|v| *v == "no"));
    assert!(values(&svc, "IPAddressDeny").is_empty());
    let exec: Vec<&str> = one(&svc, "ExecStart").split_whitespace().collect();
    assert_eq!(exec[0], INSTALLED_BIN);
    assert_eq!(exec[1], "run");
    let arg = |flag: &str| -> &str {
        let i = exec
            .iter()
            .position(|a| *a == flag)
            .unwrap_or_else(|| panic!("no {flag}"));
        exec[i + 1]
    };
    // The layout `adins config export /etc/adins` writes (config/ beside dbc/).
    assert_eq!(arg("--config"), "/etc/adins/config/gateway.toml");
    assert!(arg("--record").starts_with("/var/log/adins/"), "{exec:?}");
    assert!(arg("--status-json").starts_with("/run/adins/"), "{exec:?}");
    assert_eq!(
        section(&text, "Install"),
        [("WantedBy".to_string(), "multi-user.target".to_string())]
    );
}

#[test]
fn unit_exec_start_is_a_valid_command_line() {
    // clap stops at the first unknown argument before it looks at --help, so this fails if the
    // unit names a flag the daemon does not have.
    let text = unit_text();
    let svc = section(&text, "Service");
    let exec: Vec<&str> = one(&svc, "ExecStart").split_whitespace().collect();
    let out = Command::new(ADINS)
        .args(&exec[1..])
        .arg("--help")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "adins {:?} --help: {}",
        &exec[1..],
        String::from_utf8_lossy(&out.stderr)
    );
    let probe = Command::new(ADINS)
        .args(["run", "--no-such-flag", "--help"])
        .output()
        .unwrap();
    assert!(
        !probe.status.success(),
        "clap accepted an unknown flag before --help: the check above would prove nothing"
    );
}

#[test]
fn unit_passes_systemd_analyze_verify() {
    if !require_tool("systemd-analyze") {
        eprintln!(
            "NOT VERIFIED: packaging/adins.service was checked by parsing only (unit_key_lines)"
        );
        return;
    }
    let version = Command::new("systemd-analyze")
        .arg("--version")
        .output()
        .unwrap();
    assert!(
        version.status.success(),
        "systemd-analyze --version failed: {}",
        String::from_utf8_lossy(&version.stderr).trim()
    );
    // verify checks that ExecStart's binary exists and that the Documentation= man page is
    // installed: point the copy at the built binary, and install the generated pages under a
    // MANPATH. Everything else is the file as shipped.
    let dir = TempDir::new("pkg-verify");
    let text = unit_text();
    assert!(text.contains(&format!("ExecStart={INSTALLED_BIN} ")));
    let unit = dir.join("adins.service");
    std::fs::write(
        &unit,
        text.replace(
            &format!("ExecStart={INSTALLED_BIN} "),
            &format!("ExecStart={ADINS} "),
        ),
    )
    .unwrap();
    let man1 = dir.join("man/man1");
    std::fs::create_dir_all(&man1).unwrap();
    let st = Command::new(ADINS)
        .args(["man", "--out"])
        .arg(&man1)
        .output()
        .unwrap();
    assert!(st.status.success());
    let mut verify = Command::new("systemd-analyze");
    verify.arg("verify");
    if !require_tool("man") {
        eprintln!("Documentation=man:adins-run(1) not checked (--man=no)");
        verify.arg("--man=no");
    }
    let out = verify
        .arg(&unit)
        .env("MANPATH", dir.join("man"))
        .output()
        .unwrap();
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    // verify exits 0 on unknown keys and unparsable values, printing a warning: any output is
    // a finding.
    assert!(
        out.status.success() && said.trim().is_empty(),
        "systemd-analyze verify (status {}):\n{said}",
        out.status
    );
    eprintln!(
        "verified: systemd-analyze verify packaging/adins.service ({}) passed with no warnings",
        String::from_utf8_lossy(&version.stdout)
            .lines()
            .next()
            .unwrap_or("")
    );
}

#[test]
fn logrotate_snippet_rotates_without_creating_the_file() {
    let text = std::fs::read_to_string(repo("packaging/adins.logrotate")).unwrap();
    assert!(text.contains("/var/log/adins/*.log {"), "{text}");
    assert!(text.lines().any(|l| l.trim() == "nocreate"));
    let post: Vec<&str> = text
        .lines()
        .map(str::trim)
        .skip_while(|l| *l != "postrotate")
        .skip(1)
        .take_while(|l| *l != "endscript")
        .collect();
    assert!(
        post.iter().any(|l| l.starts_with("systemctl kill")
            && l.contains("--signal=HUP")
            && l.contains("adins.service")),
        "postrotate does not send SIGHUP: {post:?}"
    );
    if !require_tool("logrotate") {
        eprintln!("NOT RUN: packaging/adins.logrotate was checked by parsing only");
        return;
    }
    // A forced rotation of a copy pointed at a temporary directory: the record is renamed and
    // not re-created (the daemon does that on SIGHUP). The postrotate command is the shipped
    // one; with no adins.service running it fails, and `|| true` keeps that quiet.
    let dir = TempDir::new("pkg-logrotate");
    let logs = dir.join("log");
    std::fs::create_dir_all(&logs).unwrap();
    std::fs::write(logs.join("gateway.log"), "(1.000000) vcan0 123#00\n").unwrap();
    let conf = dir.join("adins");
    std::fs::write(
        &conf,
        text.replace("/var/log/adins/", &format!("{}/", logs.display())),
    )
    .unwrap();
    let out = Command::new("logrotate")
        .arg("--force")
        .arg("--state")
        .arg(dir.join("state"))
        .arg(&conf)
        .output()
        .unwrap();
    assert!(
        out.status.success() && out.stderr.is_empty(),
        "logrotate: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(logs.join("gateway.log.1").exists());
    assert!(
        !logs.join("gateway.log").exists(),
        "logrotate created the file"
    );
}

const DROP_INS: [&str; 2] = ["realtime.conf", "metrics-allow.conf"];

fn drop_in_text(name: &str) -> String {
    std::fs::read_to_string(repo(&format!("packaging/adins.service.d/{name}"))).unwrap()
}

/// The real-time drop-in sets FIFO below the threaded IRQ handlers on one CPU and lifts
/// exactly the two restrictions that forbid it inside the unit, keeping the rest of the
/// system call filter; the metrics drop-in is the shipped command with `--metrics` and an
/// allow-list after a deny-all.
#[test]
fn drop_ins_key_lines() {
    let rt = section(&drop_in_text("realtime.conf"), "Service");
    assert_eq!(one(&rt, "CPUSchedulingPolicy"), "fifo");
    let prio: u32 = one(&rt, "CPUSchedulingPriority").parse().unwrap();
    assert!((1..50).contains(&prio), "{prio}");
    assert!(!one(&rt, "CPUAffinity").is_empty());
    assert!(values(&rt, "CPUSchedulingResetOnFork").is_empty());
    assert_eq!(one(&rt, "RestrictRealtime"), "no");
    assert_eq!(
        values(&rt, "SystemCallFilter"),
        ["", "@system-service", "~@privileged"],
        "the filter is reset, then the shipped one without ~@resources"
    );
    let shipped = section(&unit_text(), "Service");
    assert!(values(&shipped, "SystemCallFilter").contains(&"~@privileged @resources"));

    let m = section(&drop_in_text("metrics-allow.conf"), "Service");
    let exec = values(&m, "ExecStart");
    assert_eq!(exec.len(), 2, "{exec:?}");
    assert_eq!(exec[0], "", "ExecStart= must be cleared first");
    assert_eq!(
        exec[1],
        format!("{} --metrics 0.0.0.0:9464", one(&shipped, "ExecStart"))
    );
    assert_eq!(one(&m, "IPAddressDeny"), "any");
    assert!(values(&m, "IPAddressAllow").contains(&"localhost"));
}

/// `systemd-analyze verify` of the shipped unit with both drop-ins beside it (as under
/// /etc/systemd/system/adins.service.d/): no warning; and a bad key in a drop-in is reported,
/// so the drop-ins were read.
#[test]
fn drop_ins_pass_systemd_analyze_verify() {
    if !require_tool("systemd-analyze") {
        eprintln!("NOT VERIFIED: packaging/adins.service.d/ checked by parsing only");
        return;
    }
    let dir = TempDir::new("pkg-drop-ins");
    let here = |t: String| {
        t.replace(
            &format!("ExecStart={INSTALLED_BIN} "),
            &format!("ExecStart={ADINS} "),
        )
    };
    let unit = dir.join("adins.service");
    std::fs::write(&unit, here(unit_text())).unwrap();
    let d = dir.join("adins.service.d");
    std::fs::create_dir_all(&d).unwrap();
    for name in DROP_INS {
        std::fs::write(d.join(name), here(drop_in_text(name))).unwrap();
    }
    let verify = || {
        let out = Command::new("systemd-analyze")
            .args(["verify", "--man=no"])
            .arg(&unit)
            .output()
            .unwrap();
        let said = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        (out.status.success(), said)
    };
    let (ok, said) = verify();
    assert!(
        ok && said.trim().is_empty(),
        "systemd-analyze verify:\n{said}"
    );
    let mut rt = here(drop_in_text("realtime.conf"));
    rt.push_str("NotAKey=1\n");
    std::fs::write(d.join("realtime.conf"), rt).unwrap();
    let (_, said) = verify();
    assert!(
        said.contains("NotAKey"),
        "the drop-ins were not read:\n{said}"
    );
}

/// When the daemon runs but the signal fails, the rotation fails and the failure is logged
/// for the journal (logger); a stopped daemon is no failure. `systemctl` and `logger` are
/// stand-ins on PATH that play each case and write down what they were asked.
#[test]
fn logrotate_postrotate_failure_reaches_the_journal() {
    if !require_tool("logrotate") {
        eprintln!("NOT RUN: the postrotate script's failure path");
        return;
    }
    let text = std::fs::read_to_string(repo("packaging/adins.logrotate")).unwrap();
    assert!(!text.contains("|| true"), "postrotate discards its failure");
    for (case, active, kill_fails) in [
        ("kill-fails", true, true),
        ("stopped", false, false),
        ("ok", true, false),
    ] {
        let dir = TempDir::new(&format!("pkg-postrotate-{case}"));
        let (logs, bin) = (dir.join("log"), dir.join("bin"));
        std::fs::create_dir_all(&logs).unwrap();
        std::fs::create_dir_all(&bin).unwrap();
        std::fs::write(logs.join("gateway.log"), "(1.000000) vcan0 123#00\n").unwrap();
        let calls = dir.join("calls");
        let stub = |name: &str, body: &str| {
            use std::os::unix::fs::PermissionsExt as _;
            let p = bin.join(name);
            std::fs::write(
                &p,
                format!(
                    "#!/bin/sh\necho \"{name} $*\" >> '{}'\n{body}\n",
                    calls.display()
                ),
            )
            .unwrap();
            std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755)).unwrap();
        };
        stub(
            "systemctl",
            &format!(
                "case \"$1\" in is-active) exit {};; kill) {} ;; esac",
                if active { 0 } else { 3 },
                if kill_fails {
                    "echo 'Failed to kill unit adins.service' >&2; exit 1"
                } else {
                    "exit 0"
                }
            ),
        );
        stub("logger", "exit 0");
        let conf = dir.join("adins");
        std::fs::write(
            &conf,
            text.replace("/var/log/adins/", &format!("{}/", logs.display())),
        )
        .unwrap();
        let path = format!("{}:/usr/sbin:/usr/bin:/sbin:/bin", bin.display());
        let out = Command::new("logrotate")
            .arg("--force")
            .arg("--state")
            .arg(dir.join("state"))
            .arg(&conf)
            .env("PATH", path)
            .output()
            .unwrap();
        let said = std::fs::read_to_string(&calls).unwrap_or_default();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(logs.join("gateway.log.1").exists(), "{case}: not rotated");
        if kill_fails {
            assert!(!out.status.success(), "{case}: logrotate passed: {err}");
            assert!(
                said.lines()
                    .any(|l| l.starts_with("logger ") && l.contains("adins.service")),
                "{case}: nothing logged: {said}"
            );
        } else {
            assert!(out.status.success() && err.is_empty(), "{case}: {err}");
            assert!(!said.contains("logger"), "{case}: {said}");
            assert_eq!(said.contains("systemctl kill"), active, "{case}: {said}");
        }
    }
}

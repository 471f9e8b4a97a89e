//! `adins completions SHELL` and `adins man [--out DIR]` produce non-empty output that names
//! every subcommand. The subcommand list is read from `adins --help`, so a new subcommand is
//! covered without touching this test.

mod common;

use common::{TempDir, adins, require_tool};
use std::process::Command;

fn stdout_of(args: &[&str]) -> String {
    let out = adins(args);
    assert!(
        out.status.success(),
        "adins {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The subcommands `adins --help` lists under "Commands:" (without clap's own `help`).
fn subcommands() -> Vec<String> {
    let help = stdout_of(&["--help"]);
    let names: Vec<String> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|n| n != "help")
        .collect();
    for expected in [
        "sim",
        "rig",
        "replay",
        "decode",
        "run",
        "completions",
        "man",
    ] {
        assert!(
            names.iter().any(|n| n == expected),
            "{expected} not in --help:\n{help}"
        );
    }
    names
}

#[test]
fn completions_name_every_subcommand_in_every_shell() {
    let subs = subcommands();
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let script = stdout_of(&["completions", shell]);
        assert!(script.len() > 500, "{shell}: only {} bytes", script.len());
        for s in &subs {
            assert!(script.contains(s.as_str()), "{shell} completions lack {s}");
        }
        // Options of subcommands are there too, not just the names.
        // (fish writes long options as `-l monte-carlo`, the others as `--monte-carlo`.)
        assert!(script.contains("monte-carlo"), "{shell}: no sim options");
        assert!(script.contains("log-format"), "{shell}: no global option");
    }
}

#[test]
fn bash_completion_script_is_valid_bash() {
    let script = stdout_of(&["completions", "bash"]);
    let dir = TempDir::new("completion");
    let path = dir.join("adins.bash");
    std::fs::write(&path, &script).unwrap();
    // Sourcing it defines the function and registers it with `complete`.
    let out = Command::new("bash")
        .arg("-c")
        .arg(format!(". {} && complete -p adins", path.display()))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("adins"));
}

#[test]
fn unknown_shell_is_refused() {
    let out = adins(&["completions", "tcsh"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("invalid value 'tcsh'"));
}

#[test]
fn man_page_names_every_subcommand() {
    let subs = subcommands();
    let page = stdout_of(&["man"]);
    assert!(
        page.starts_with(".ie") || page.contains(".TH adins 1"),
        "not roff:\n{page}"
    );
    assert!(page.contains(".TH adins 1"), "no title line");
    for s in &subs {
        assert!(
            page.contains(&format!("adins\\-{s}(1)")),
            "man page lacks {s}"
        );
    }
}

/// `--out` into a directory that does not exist yet (a fresh staging tree) creates it, and
/// `--help` says so; `--out` onto a file fails and names it.
#[test]
fn man_out_creates_the_directory() {
    let dir = TempDir::new("man-fresh");
    let deep = dir.join("share/man/man1");
    let listed = stdout_of(&["man", "--out", deep.to_str().unwrap()]);
    assert!(deep.join("adins.1").is_file(), "{listed}");
    assert!(
        listed.contains(deep.join("adins-sim.1").to_str().unwrap()),
        "{listed}"
    );
    let help = stdout_of(&["man", "--help"]);
    assert!(help.contains("created"), "{help}");
    let file = dir.join("a-file");
    std::fs::write(&file, "").unwrap();
    let out = adins(&["man", "--out", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("a-file"));
}

#[test]
fn man_out_writes_one_page_per_subcommand() {
    let dir = TempDir::new("man");
    let listed = stdout_of(&["man", "--out", dir.path().to_str().unwrap()]);
    let mut expected = vec!["adins.1".to_string()];
    expected.extend(subcommands().iter().map(|s| format!("adins-{s}.1")));
    let groff = require_tool("groff");
    for name in &expected {
        let path = dir.join(name);
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(text.contains(".SH NAME"), "{name} has no NAME section");
        assert!(
            listed.contains(path.to_str().unwrap()),
            "{name} not listed:\n{listed}"
        );
        // Rendered as a man page by groff (Debian's groff-base, which man-db needs);
        // -P-cbou: plain text, no overstrike bold, so the section title reads as "NAME".
        if groff {
            let out = Command::new("groff")
                .args(["-man", "-Tutf8", "-P-cbou"])
                .arg(&path)
                .output()
                .unwrap();
            assert!(out.status.success(), "groff failed on {name}");
            assert!(
                String::from_utf8_lossy(&out.stdout).contains("NAME"),
                "{name}"
            );
        }
    }
    let sim = std::fs::read_to_string(dir.join("adins-sim.1")).unwrap();
    assert!(
        sim.contains("monte\\-carlo"),
        "adins-sim.1 lacks its options"
    );
}

//! The navigation choices on the command line: `--help` lists every value, a bad one is refused
//! with the valid ones, and a bad configuration file is refused with its file, line, key and
//! reason and a non-zero exit.

mod common;

use common::{ROOT, TempDir, adins, repo};

fn help(sub: &str) -> String {
    let out = adins(&[sub, "--help"]);
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
}

/// The text of `--flag`'s entry in a long help (up to the next option).
fn entry<'a>(help: &'a str, flag: &str) -> &'a str {
    let start = help
        .find(&format!("      {flag} <"))
        .unwrap_or_else(|| panic!("{flag} not in help:\n{help}"));
    let rest = &help[start + flag.len() + 6..];
    let end = rest.find("\n      --").unwrap_or(rest.len());
    &rest[..end]
}

#[test]
fn help_lists_every_value_of_each_choice() {
    let sim = help("sim");
    let mode = entry(&sim, "--mode");
    assert!(
        mode.contains("- 1: flux valve")
            && mode.contains("- 2: flux valve for coarse")
            && mode.contains("- 3: flux valve fused"),
        "{mode}"
    );
    assert!(mode.contains("[default: 2]"), "{mode}");
    let model = entry(&sim, "--model");
    assert!(
        model.contains("- complete:") && model.contains("- paper:"),
        "{model}"
    );
    let angles = entry(&sim, "--air-angles");
    assert!(
        angles.contains("- measured:")
            && angles.contains("- lift-model:")
            && angles.contains("- ignored:"),
        "{angles}"
    );
    let wind = entry(&sim, "--wind-model");
    assert!(wind.contains("- I:") && wind.contains("- II:"), "{wind}");
    let rig = help("rig");
    let wind = entry(&rig, "--wind-model");
    assert!(wind.contains("- I:") && wind.contains("- II:"), "{wind}");
    assert!(wind.contains("[default: II]"), "{wind}");
}

#[test]
fn a_bad_value_is_refused_with_the_valid_ones() {
    for (sub, flag, bad, valid) in [
        ("sim", "--mode", "4", "[possible values: 1, 2, 3]"),
        (
            "sim",
            "--model",
            "simple",
            "[possible values: complete, paper]",
        ),
        ("sim", "--wind-model", "III", "[possible values: I, II]"),
        ("rig", "--wind-model", "ii", "[possible values: I, II]"),
    ] {
        let out = adins(&[sub, flag, bad]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{sub} {flag} {bad}: {err}");
        assert!(
            err.contains(&format!("invalid value '{bad}' for '{flag}")) && err.contains(valid),
            "{err}"
        );
    }
}

#[test]
fn a_bad_file_is_refused_with_file_line_key_and_reason() {
    let dir = TempDir::new("cli-choices");
    let gw = std::fs::read_to_string(repo("config/gateway.toml"))
        .unwrap()
        .replace("../dbc/", &format!("{ROOT}/dbc/"))
        .replace(
            "nav_config = \"nav.toml\"",
            &format!("nav_config = \"{ROOT}/config/nav.toml\""),
        )
        .replacen("mode = 2 ", "mode = 4 ", 1);
    let line = gw.lines().position(|l| l.starts_with("mode = ")).unwrap() + 1;
    let path = dir.join("gateway.toml");
    std::fs::write(&path, &gw).unwrap();
    let p = path.display().to_string();
    for args in [
        vec!["replay", "/dev/null", "--config", &p],
        vec!["sim", "--gateway-config", &p, "--out", "/nonexistent/never"],
    ] {
        let out = adins(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} accepted: {err}");
        let expect =
            format!("{p}:{line}: key `filter.mode`: there is no mode 4; the modes are 1, 2, 3");
        assert!(err.contains(&expect), "{args:?}: {err:?} lacks {expect:?}");
    }
}

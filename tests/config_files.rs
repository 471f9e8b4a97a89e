//! The shipped configuration files all load (one walk of `config/`, so a new file is covered
//! without touching this test); the error-source loader's errors name file, key path, line and
//! reason; the navigation choices have the same names in files, on the command line and in
//! reports.

mod common;

use adins::config::{ConfigError, ConfigSource};
use adins::engine::config::GatewayConfig;
use adins::nav::navigator::{ErrorModel, Mode};
use adins::nav::params::{ErrorSources, WindModelId};
use adins::sim::scenario_file;
use common::root;
use std::path::{Path, PathBuf};

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            files_under(&p, out);
        } else {
            out.push(p);
        }
    }
}

#[test]
fn every_shipped_configuration_file_loads() {
    let dir = root().join("config");
    let mut files = Vec::new();
    files_under(&dir, &mut files);
    files.sort();
    let mut loaded = Vec::new();
    for p in &files {
        let rel = p.strip_prefix(&dir).unwrap().display().to_string();
        let name = p.file_name().unwrap().to_string_lossy();
        let kind = if rel.starts_with("scenarios/") && name.ends_with(".toml") {
            scenario_file::load(p).map(|_| ())
        } else if (name.starts_with("gateway") || name == "standard-429.toml")
            && name.ends_with(".toml")
        {
            GatewayConfig::load(p).map(|_| ())
        } else if name.starts_with("nav") && name.ends_with(".toml") {
            ErrorSources::load(p).map(|_| ())
        } else {
            panic!("config/{rel}: no loader for this file; teach this test which one reads it")
        };
        kind.unwrap_or_else(|e| panic!("{e}"));
        loaded.push(rel);
    }
    for must in [
        "gateway.toml",
        "standard-429.toml",
        "nav.toml",
        "scenarios/fighter.toml",
        "scenarios/short.toml",
        "scenarios/vcan.toml",
    ] {
        assert!(
            loaded.iter().any(|l| l == must),
            "{must} not seen: {loaded:?}"
        );
    }
}

const NAV: &str = "nav.toml";

fn nav_text() -> String {
    std::fs::read_to_string(root().join("config/nav.toml")).unwrap()
}

fn line_starting(text: &str, start: &str) -> usize {
    text.lines()
        .position(|l| l.starts_with(start))
        .unwrap_or_else(|| panic!("no line starts with {start:?}"))
        + 1
}

#[track_caller]
fn nav_refused(from: &str, to: &str, key: &str, line_of: Option<&str>, reason: &str) {
    let good = nav_text();
    assert!(good.contains(from), "{from:?} not in nav.toml");
    nav_text_refused(good.replacen(from, to, 1), key, line_of, reason);
}

#[track_caller]
fn nav_text_refused(text: String, key: &str, line_of: Option<&str>, reason: &str) {
    let e: ConfigError = ErrorSources::from_source(&ConfigSource::new(NAV, text.as_str()))
        .expect_err("must be refused");
    let shown = e.to_string();
    eprintln!("{shown}");
    let line = line_of.map(|l| line_starting(&text, l));
    assert_eq!(
        (e.file.as_str(), e.key.as_str(), e.line),
        (NAV, key, line),
        "{shown}"
    );
    let at = match line {
        Some(l) => format!("{NAV}:{l}: key `{key}`: "),
        None => format!("{NAV}: key `{key}`: "),
    };
    assert!(
        shown.starts_with(&at),
        "{shown:?} does not start with {at:?}"
    );
    assert!(e.reason.contains(reason), "no {reason:?} in {shown}");
}

#[test]
fn nav_config_errors_name_file_key_line_and_reason() {
    // Wrong type.
    nav_refused(
        "markov_tau_s = 3600.0",
        "markov_tau_s = \"1 h\"",
        "gyro.markov_tau_s",
        Some("markov_tau_s"),
        "invalid type: string \"1 h\", expected f64",
    );
    // Unknown key (a unit suffix that is not the one expected).
    nav_refused(
        "markov_tau_s = 3600.0",
        "markov_tau_h = 1.0",
        "gyro.markov_tau_h",
        Some("markov_tau_h"),
        "unknown field `markov_tau_h`, expected one of `bias_sigma_deg_h`",
    );
    // Missing key: at its table's header.
    nav_refused(
        "markov_tau_s = 3600.0\n",
        "",
        "gyro.markov_tau_s",
        Some("[gyro]"),
        "missing field `markov_tau_s`",
    );
    // A missing table: no line to point at.
    let good = nav_text();
    nav_text_refused(
        good[..good.find("[vertical_damping]").unwrap()].to_string(),
        "vertical_damping",
        None,
        "missing field `vertical_damping`",
    );
    // Out of range, an array element by its index.
    nav_refused(
        "bias_sigma_deg_h = [0.1, 0.1, 0.2]",
        "bias_sigma_deg_h = [0.1, -0.1, 0.2]",
        "gyro.bias_sigma_deg_h[1]",
        Some("bias_sigma_deg_h"),
        "a standard deviation must be finite and ≥ 0, got -0.1",
    );
    nav_refused(
        "markov_tau_s = 3600.0",
        "markov_tau_s = -1.0",
        "gyro.markov_tau_s",
        Some("markov_tau_s"),
        "must be a positive number, got -1",
    );
    // A wrong array length is a type error of that key.
    nav_refused(
        "velocity_mps = [1.0, 1.0, 1.0]",
        "velocity_mps = [1.0, 1.0]",
        "initial_sigma.velocity_mps",
        Some("velocity_mps"),
        "invalid length 2, expected an array of length 3",
    );
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Choice<T> {
    v: T,
}

fn value<T: serde::de::DeserializeOwned>(toml_value: &str) -> T {
    let c: Choice<T> = toml::from_str(&format!("v = {toml_value}"))
        .unwrap_or_else(|e| panic!("v = {toml_value}: {e}"));
    c.v
}

/// Files (serde), the command line and reports (`name`, `Display`) use the same names.
#[test]
fn choices_have_one_name_everywhere() {
    for m in Mode::ALL {
        assert_eq!(value::<Mode>(m.name()), m);
        assert_eq!(m.to_string(), m.name());
        assert_eq!(serde_json::to_string(&m).unwrap(), m.name());
    }
    for m in ErrorModel::ALL {
        assert_eq!(value::<ErrorModel>(&format!("{:?}", m.name())), m);
        assert_eq!(m.to_string(), m.name());
    }
    for w in WindModelId::ALL {
        assert_eq!(value::<WindModelId>(&format!("{:?}", w.name())), w);
        assert_eq!(w.to_string(), w.name());
    }
}

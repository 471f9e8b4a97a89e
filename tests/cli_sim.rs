//! `adins sim` as a user runs it: outputs, and refusal of bad input without half-written files.

mod common;

use common::{TempDir, adins_cmd, repo};
use std::path::Path;

#[test]
fn short_run_writes_summary_csv_and_plots() {
    let d = TempDir::new("cli-sim-ok");
    let out = d.join("out");
    let st = adins_cmd()
        .args([
            "sim",
            "--scenario",
            "config/scenarios/short.toml",
            "--monte-carlo",
            "4",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&st.stderr);
    assert!(st.status.success(), "{stderr}");
    let stdout = String::from_utf8_lossy(&st.stdout);
    assert!(
        stdout.contains("Position error rate")
            && stdout.contains("paper")
            && stdout.contains("Observability")
            && stdout.contains("Post-flight smoother")
            && stdout.contains("NEES per epoch"),
        "{stdout}"
    );
    // Not a terminal: progress as lines, with the Monte Carlo run count and an ETA.
    assert!(
        stderr.contains("Monte Carlo run 4/4") && stderr.contains("ETA"),
        "{stderr}"
    );
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let s: serde_json::Value = serde_json::from_str(&text).unwrap();
    for k in [
        "pure_ins_nmi_per_h",
        "integrated_nmi_per_h",
        "improvement_ratio",
        "integrated_true_horizontal_error_m",
        "pure_ins_true_horizontal_error_m",
    ] {
        assert!(
            s[k]["end_of_cruise"].is_f64() && s[k]["landing"].is_f64(),
            "{k}: {}",
            s[k]
        );
    }
    assert!(
        !text.contains("closed_loop"),
        "an open/closed-neutral summary"
    );
    assert_eq!(s["loop"], "closed");
    assert_eq!(s["path"], "framed");
    assert_eq!(s["adins_version"], env!("CARGO_PKG_VERSION"));
    assert!(s["config_hash"].as_str().unwrap().starts_with("fnv1a64:"));
    // The paper's table times (from 440 s) lie beyond the 360 s scenario: empty tables here
    // (their numeric key order is checked in src/sim/report.rs).
    assert!(s["table2_attitude_sigma"].is_object() && s["table3_drift_sigma"].is_object());
    let mc = &s["monte_carlo"];
    assert_eq!(mc["runs"], 4);
    let nees = mc["nees"].as_array().unwrap();
    assert_eq!(nees[0]["states"], "all");
    for g in nees {
        assert!(g["mean"].is_f64() && g["lower"].is_f64() && g["fraction_inside"].is_f64());
    }
    assert!(mc["rms_horizontal_error_m"]["landing"].is_f64());
    assert!(mc["true_improvement_ratio"]["end_of_cruise"].is_f64());
    assert!(s["observability"]["flight"].is_array());
    assert!(s["smoother"]["states"]["epsX_deg_per_h"]["smoothed_mean_sigma"].is_f64());
    assert_eq!(s["covariance_health"]["negative_variance"], 0);
    let csv = std::fs::read_to_string(out.join("states.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("t_s,true_dVE_mpers")
            && header.contains("sigma_fvE_rad")
            && header.contains("nees_attitude")
            && header.ends_with("turning")
    );
    // 1 Hz over the 360 s scenario, t = 0 included.
    assert_eq!(lines.count(), 361);
    assert!(
        std::fs::read_to_string(out.join("smoothed.csv"))
            .unwrap()
            .lines()
            .count()
            > 30
    );
    for svg in [
        "position_error.svg",
        "attitude_sigma.svg",
        "drift_sigma.svg",
        "nees.svg",
    ] {
        let text = std::fs::read_to_string(out.join(svg)).unwrap();
        assert!(text.starts_with("<svg"), "{svg}");
        if svg != "nees.svg" {
            assert!(
                text.contains("level turn") && text.contains("paper"),
                "{svg}"
            );
        }
    }
}

/// Flag values a new user might try: refused at once with a clear error, not an abort.
#[test]
fn flag_limits_are_clear_errors() {
    for (args, expect) in [
        (&["--record-interval", "0.00001"][..], "INS interval"),
        (&["--monte-carlo", "1000000000"][..], "at most 10000"),
        (&["--smoother-interval=-1"][..], "smoother-interval"),
        (&["--mode", "4"][..], "4"),
    ] {
        let st = adins_cmd()
            .arg("sim")
            .args(args)
            .args(["--out", "/nonexistent-adins-out"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&st.stderr);
        assert!(!st.status.success(), "{args:?} accepted");
        assert!(
            st.status.code().is_some(),
            "{args:?}: killed, not an error exit"
        );
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!Path::new("/nonexistent-adins-out").exists());
    }
}

fn refused(args: &[&str], file_text: Option<(&str, &str)>, expect: &[&str]) {
    // The input files, and an output directory that must not appear.
    let dir = TempDir::new("cli-sim-refused");
    let out = dir.join("out");
    let mut cmd = adins_cmd();
    cmd.arg("sim").args(args);
    if let Some((name, text)) = file_text {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        cmd.arg(if name.ends_with("nav.toml") {
            "--nav-config"
        } else {
            "--scenario"
        })
        .arg(&p);
    }
    let st = cmd.arg("--out").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(!st.status.success(), "accepted: {err}");
    for e in expect {
        assert!(err.contains(e), "message lacks {e:?}: {err}");
    }
    assert!(!out.exists(), "wrote output despite the error");
}

#[test]
fn bad_scenarios_and_configs_are_refused_with_file_key_and_reason() {
    let good = std::fs::read_to_string(repo("config/scenarios/short.toml")).unwrap();
    // A turn with load factor below 1.
    let lf = good.replacen("load_factor = ", "load_factor = 0.5 # was ", 1);
    refused(
        &[],
        Some(("lf.toml", &lf)),
        &["lf.toml", "load_factor", "> 1"],
    );
    // A wrong unit in a key name.
    let unit = good.replacen("duration_s", "duration_min", 1);
    refused(
        &[],
        Some(("unit.toml", &unit)),
        &["unit.toml", "duration_min"],
    );
    // A missing file.
    refused(
        &["--scenario", "/nonexistent/x.toml"],
        None,
        &["/nonexistent/x.toml"],
    );
    // Error-source config: a negative correlation time and a missing section.
    let nav = std::fs::read_to_string(repo("config/nav.toml")).unwrap();
    let neg = nav.replacen("markov_tau_s = 3600.0", "markov_tau_s = -1.0", 1);
    refused(
        &[],
        Some(("neg-nav.toml", &neg)),
        &["neg-nav.toml", "gyro.markov_tau_s", "positive"],
    );
    let missing = nav.replacen("[flux_valve]", "[flux_valve_typo]", 1);
    refused(
        &[],
        Some(("miss-nav.toml", &missing)),
        &["miss-nav.toml", "flux_valve"],
    );
}

/// `--max-error-m`: a suite's pass/fail on the simulated truth. The short flight's true error
/// reaches a few hundred metres: 1 m fails (3, outputs still written), 10⁹ m passes, a negative
/// limit is a usage error (2).
#[test]
fn max_error_m_fails_with_exit_3_beyond_the_truth() {
    let run = |limit: &str, name: &str| {
        let d = TempDir::new(&format!("cli-sim-{name}"));
        let out = d.join("out");
        let st = adins_cmd()
            .args([
                "sim",
                "--scenario",
                "short",
                "--quiet",
                "--max-error-m",
                limit,
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap();
        (st, d)
    };
    let (st, d) = run("1", "max-err-fail");
    assert_eq!(
        st.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    assert!(String::from_utf8_lossy(&st.stderr).contains("--max-error-m 1 m"));
    assert!(
        d.join("out/summary.json").is_file(),
        "outputs written all the same"
    );
    let (st, _) = run("1e9", "max-err-pass");
    assert_eq!(
        st.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let (st, _) = run("-5", "max-err-usage");
    assert_eq!(
        st.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
}

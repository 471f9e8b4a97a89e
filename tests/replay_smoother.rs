//! `adins replay --smoother-interval`: the post-flight (RTS) smoother over a recorded session,
//! as a maintenance engineer uses it to calibrate the platform's drifts. A short sim flight's
//! bus log is replayed with smoothing: `smoothed.csv` holds one epoch per interval, and the
//! smoother is never less sure than the filter it runs behind.

mod common;

use common::{TempDir, adins_cmd};

#[test]
fn a_replayed_session_is_smoothed_and_the_smoother_is_surer_than_the_filter() {
    let d = TempDir::new("replay-smoother");
    let log = d.join("bus.log");
    let st = adins_cmd()
        .args(["sim", "--quiet", "--scenario", "short", "--out"])
        .arg(d.join("sim"))
        .arg("--log")
        .arg(&log)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let out = d.join("replay");
    let st = adins_cmd()
        .arg("replay")
        .arg(&log)
        .args(["--smoother-interval", "10", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let text = std::fs::read_to_string(out.join("smoothed.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // The short flight is 6 min: an epoch every 10 s.
    assert!((30..=40).contains(&rows.len()), "{} epochs", rows.len());
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    assert!(
        !header.iter().any(|h| h.starts_with("true_")),
        "a replay has no truth"
    );
    for q in [
        "epsX_radpers",
        "epsY_radpers",
        "epsZ_radpers",
        "WE_mpers",
        "WN_mpers",
    ] {
        let (s, f) = (
            col(&format!("smoothed_sigma_{q}")),
            col(&format!("filter_sigma_{q}")),
        );
        for r in &rows {
            assert!(
                r[s] > 0.0 && r[s] <= r[f] * (1.0 + 1e-9),
                "{q} at {} s: {} > {}",
                r[0],
                r[s],
                r[f]
            );
        }
        // Early in the flight the smoother knows what the whole flight taught: the wind, seen
        // from the first minutes on (the drifts hardly show in 6 min).
        if q.starts_with('W') {
            assert!(rows[1][s] < 0.9 * rows[1][f], "{q}: no gain from smoothing");
        }
    }
    let st = adins_cmd()
        .arg("replay")
        .arg(&log)
        .args(["--smoother-interval", "-1", "--out"])
        .arg(d.join("bad"))
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
}

//! The engine's timers and what they make replay reproduce: a session driven as the daemon
//! drives it (timers handled whenever the driver gets round to it, here at the end of each
//! 20 ms rig step), recorded as a candump log, replayed by `adins replay`, gives every gateway
//! frame back — status heartbeats of an INS gap and of an INS silent for good included — and
//! the same final status.

mod common_engine;

use adins::can::candump::{LogRecord, LogWriter, Timestamp};
use adins::can::frame::Frame;
use adins::engine::{Engine, Phase, RxTime};
use adins::rig::RigOptions;
use common_engine::*;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const ADINS: &str = env!("CARGO_BIN_EXE_adins");

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("adins-timers-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `(timestamp, ID#DATA)` of each candump line.
fn lines_of(text: &str) -> Vec<(String, String)> {
    text.lines()
        .filter_map(|l| {
            let mut w = l.split_whitespace();
            let t = w.next()?.to_string();
            let _iface = w.next()?;
            Some((t, w.next()?.to_string()))
        })
        .collect()
}

fn write_log(path: &Path, bus: &[(f64, Frame)]) {
    let f = std::fs::File::create(path).unwrap();
    let mut w = LogWriter::new(std::io::BufWriter::new(f));
    for (t, fr) in bus {
        w.write(&LogRecord::new(Timestamp::from_secs_f64(*t), "vcan0", *fr).unwrap())
            .unwrap();
    }
    w.flush().unwrap();
}

/// Flies the short scenario to `end` with INS frames dropped where `silent(t)`, recording the
/// bus; then the driver stops at `end + linger`.
fn session(silent: &dyn Fn(f64) -> bool, end: f64, linger: f64) -> Loop {
    let mut l = Loop::new(RigOptions::default());
    l.bus = Some(Vec::new());
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| {
        if d == Dir::ToEngine && is_ins(&f) && silent(t) {
            return;
        }
        out.at(t, f);
    };
    l.run_until(end, &mut inj, &mut |_| {});
    l.finish(&mut inj, l.rig.t() + linger);
    l
}

/// Replays the session's bus with `adins replay` and checks every gateway frame and the final
/// status against the session's. Returns the replay's status JSON.
fn replay_matches(name: &str, l: &Loop) -> Value {
    let dir = tmp_dir(name);
    let bus = l.bus.as_ref().unwrap();
    let log = dir.join("session.log");
    write_log(&log, bus);
    let out = Command::new(ADINS)
        .arg("replay")
        .arg(&log)
        .arg("--config")
        .arg(root().join("config/gateway.toml"))
        .arg("--out")
        .arg(dir.join("replay"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let catalog = &l.catalog;
    let is_gw = |f: &Frame| {
        catalog
            .lookup(f.id())
            .and_then(|m| catalog.get(m))
            .is_some_and(|d| d.transmitter.as_deref() == Some("GW"))
    };
    let mut live_log = Vec::new();
    for (t, f) in bus.iter().filter(|(_, f)| is_gw(f)) {
        let mut b = Vec::new();
        adins::can::candump::format_line(
            &mut b,
            &LogRecord::new(Timestamp::from_secs_f64(*t), "vcan0", *f).unwrap(),
            0,
        );
        live_log.extend(b);
        live_log.push(b'\n');
    }
    let live = lines_of(&String::from_utf8(live_log).unwrap());
    let again = lines_of(&std::fs::read_to_string(dir.join("replay/sent.log")).unwrap());
    let first_diff = live.iter().zip(&again).position(|(a, b)| a != b);
    assert!(
        live == again,
        "{name}: replay differs: {} vs {} frames, first difference at {first_diff:?}: {:?} vs {:?}",
        live.len(),
        again.len(),
        first_diff.map(|i| &live[i]),
        first_diff.map(|i| &again[i]),
    );
    let st: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("replay/status.json")).unwrap())
            .unwrap();
    let mine = serde_json::to_value(l.engine.status()).unwrap();
    for key in [
        "counters", "health", "phase", "resets", "fusion", "solution",
    ] {
        assert_eq!(
            st["engine"][key], mine[key],
            "{name}: final status `{key}`: replay {} vs session {}",
            st["engine"][key], mine[key]
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
    st
}

fn status_frames(l: &Loop) -> Vec<(f64, Frame)> {
    let id = id_of(&l.catalog, "GW_STATUS");
    l.bus
        .as_ref()
        .unwrap()
        .iter()
        .filter(|(_, f)| f.id() == id)
        .copied()
        .collect()
}

#[test]
fn an_ins_gap_of_one_second_replays_frame_for_frame() {
    let l = session(&|t| (100.0..101.0).contains(&t), 130.0, 0.1);
    let st = replay_matches("gap", &l);
    // The gap was seen: the silence status 0.2 s into it (from the receive clock: no INS cycle
    // moves the source clock then), and nothing else until the INS was back.
    let gap_status: Vec<f64> = status_frames(&l)
        .iter()
        .map(|(t, _)| *t)
        .filter(|t| (99.99..101.0).contains(t))
        .collect();
    assert_eq!(
        gap_status.len(),
        1,
        "status frames in the gap: {gap_status:?}"
    );
    assert!(
        (gap_status[0] - 100.2).abs() < 0.021,
        "silence reported at {}",
        gap_status[0]
    );
    assert_eq!(st["engine"]["health"]["ins_ok"], true);
    assert!(matches!(
        l.engine.phase(),
        Phase::NavCoarse | Phase::NavFine
    ));
}

#[test]
fn an_ins_silent_for_good_ends_with_the_status_the_daemon_gives() {
    // The INS stops at 60 s; air data goes on to 70 s; the driver stops at 72.5 s.
    let l = session(&|t| t >= 60.0, 70.0, 2.5);
    let st = replay_matches("silent", &l);
    assert_eq!(st["engine"]["health"]["ins_ok"], false);
    assert_eq!(st["engine"]["phase"], "FAULT");
    // The silence status at 60.2 s, then one a second on the receive clock, then the final one.
    let times: Vec<f64> = status_frames(&l)
        .iter()
        .map(|(t, _)| *t)
        .filter(|&t| t > 60.0)
        .collect();
    let expect = [
        60.2, 61.2, 62.2, 63.2, 64.2, 65.2, 66.2, 67.2, 68.2, 69.2, 70.2, 71.2, 72.2, 72.5,
    ];
    assert_eq!(times.len(), expect.len(), "{times:?}");
    for (a, b) in times.iter().zip(expect) {
        assert!((a - b).abs() < 0.021, "{times:?}");
    }
}

#[test]
fn a_clean_flight_replays_with_its_startup_and_final_status() {
    let l = session(&|_| false, 40.0, 0.0);
    replay_matches("clean", &l);
    let st = status_frames(&l);
    assert_eq!(st.first().map(|s| s.0), Some(0.0), "startup status");
}

/// The heartbeat on the receive clock before any INS cycle, its catch-up rule after a jump, and
/// deadlines that do not depend on how late the driver wakes.
#[test]
fn receive_clock_timers() {
    let cfg =
        adins::engine::config::GatewayConfig::load(&root().join("config/gateway.toml")).unwrap();
    let stamps = |e: &mut Engine| {
        let mut v = Vec::new();
        while let Some((t, _)) = e.poll_transmit() {
            v.push(t.secs());
        }
        v
    };
    let mut e = Engine::new(cfg.clone());
    assert_eq!(e.poll_timeout(), None);
    e.start(RxTime(10.0));
    assert_eq!(stamps(&mut e), vec![10.0]);
    assert_eq!(e.poll_timeout(), Some(RxTime(11.0)));
    // Woken 0.3 s late twice: the heartbeats keep their deadlines.
    e.handle_timeout(RxTime(11.3));
    e.handle_timeout(RxTime(12.3));
    assert_eq!(stamps(&mut e), vec![11.0, 12.0]);
    // 5 periods late: caught up period by period.
    e.handle_timeout(RxTime(17.5));
    assert_eq!(stamps(&mut e), vec![13.0, 14.0, 15.0, 16.0, 17.0]);
    // A jump of an hour: one status, then on the same grid after the jump.
    e.handle_timeout(RxTime(3617.5));
    assert_eq!(stamps(&mut e), vec![18.0]);
    assert_eq!(e.poll_timeout(), Some(RxTime(3618.0)));
    // Absurd and non-finite clocks do nothing silly.
    for t in [f64::NAN, f64::INFINITY, 1e300] {
        e.handle_timeout(RxTime(t));
    }
    assert!(stamps(&mut e).len() <= 2);
    e.finish(RxTime(1e300));
    assert_eq!(stamps(&mut e).len(), 1);
}

/// A log in which the INS time base goes back (the engine restarts): replay's states.csv has
/// rows for both engine sessions, the second on its own time base to the end of the log.
#[test]
fn states_csv_covers_every_engine_session() {
    let mut l = Loop::new(RigOptions::default());
    l.bus = Some(Vec::new());
    let c = l.catalog.clone();
    let ids = ["INS_TIME", "ADC_TIME", "FV_TIME"].map(|m| id_of(&c, m));
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| {
        if d == Dir::ToEngine && t >= 60.0 && ids.contains(&f.id()) {
            let m = c.get(c.lookup(f.id()).unwrap()).unwrap().name.clone();
            return out.at(t, nudge(&c, &f, &m, "TTC_SEC", -50.0));
        }
        out.at(t, f);
    };
    l.run_until(90.0, &mut inj, &mut |_| {});
    l.finish(&mut inj, l.rig.t());
    assert_eq!(l.engine.counters().restarts, 1);
    let dir = tmp_dir("sessions");
    let log = dir.join("session.log");
    write_log(&log, l.bus.as_ref().unwrap());
    let out = Command::new(ADINS)
        .arg("replay")
        .arg(&log)
        .arg("--out")
        .arg(dir.join("replay"))
        .arg("--config")
        .arg(root().join("config/gateway.toml"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let csv = std::fs::read_to_string(dir.join("replay/states.csv")).unwrap();
    let rows: Vec<(f64, u32)> = csv
        .lines()
        .skip(1)
        .map(|r| {
            let mut c = r.split(',');
            (
                c.next().unwrap().parse().unwrap(),
                c.next().unwrap().parse().unwrap(),
            )
        })
        .collect();
    let first: Vec<f64> = rows.iter().filter(|r| r.1 == 1).map(|r| r.0).collect();
    let second: Vec<f64> = rows.iter().filter(|r| r.1 == 2).map(|r| r.0).collect();
    // Session 1: 0 … 59 s; session 2 on the base 50 s back: from ≈ 10 s to ≈ 40 s.
    assert_eq!(first.len(), 60, "{first:?}");
    assert!((first[59] - 59.0).abs() < 0.05);
    assert!(second.len() >= 29, "{second:?}");
    assert!(second[0] > 9.9 && second[0] < 11.0, "{second:?}");
    assert!(*second.last().unwrap() > 38.9, "{second:?}");
    let st: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("replay/status.json")).unwrap())
            .unwrap();
    assert_eq!(st["replay"]["sessions"], 2);
    let _ = std::fs::remove_dir_all(&dir);
}

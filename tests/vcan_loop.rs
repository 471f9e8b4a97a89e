//! The gateway daemon and the simulated rig as two processes on real SocketCAN (vcan): the loop
//! closes over the bus, candump records it, `adins replay` and canplayer reproduce it, and
//! `adins decode` reads it live.

mod common;

use adins::can::candump::LogReader;
use adins::engine::config::GatewayConfig;
use adins::rig::closed_loop;
use adins::sim::flight::FlightConfig;
use adins::sim::scenario_file;
use common::daemon::*;
use common::vcan::*;
use serde_json::Value;
use std::process::Command;
use std::time::Duration;

/// `config/scenarios/vcan.toml` (90 s: alignment, a climb, a turn) at 4× real time: slow enough
/// for a daemon in a software-emulated guest (≈ 3 500 frames/s).
const SPEED: &str = "4";
const RCVBUF: &str = "16777216";
/// The rig listens this long after its last frame, then the daemon is stopped `STOP_AFTER`
/// later; it reads on for its `--rx-grace` (1 s) and sends its final status ≈ 1.7 s after the
/// INS fell silent: well inside (1.2 s, 2.2 s), the window in which it has sent its silence
/// status (0.2 s) and one heartbeat (1.2 s) and not yet the next — so two sessions stopped this
/// way send the same status frames.
const LINGER: &str = "0.2";
const STOP_AFTER: Duration = Duration::from_millis(500);
/// The gateway's heartbeat (GW_STATUS, 0x308) as candump writes its frames.
const GW_STATUS: &str = "308#";

/// The loop tests' gateway configuration on `buses`: the set in flight is resent after 2 s of
/// source time (0.5 s of wall time at 4×) — the emulated guest's daemon, rig and kernel lag by
/// up to that when the host is loaded, and a shorter timeout then resends most sets.
fn loop_config(dir: &TestDir, buses: &Buses) -> std::path::PathBuf {
    write_config(dir, buses, |t| {
        t["resets"]
            .as_table_mut()
            .expect("[resets]")
            .insert("ack_timeout_s".into(), toml::Value::Float(2.0));
    })
}

fn scenario() -> std::path::PathBuf {
    repo("config/scenarios/vcan.toml")
}

/// Lets sockets ask for deep receive queues (the kernel caps SO_RCVBUF at rmem_max), as a rig
/// integrator would on a busy HIL host.
fn allow_deep_socket_queues() {
    let p = "/proc/sys/net/core/rmem_max";
    let cur: u64 = std::fs::read_to_string(p)
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(0);
    if cur < 16_777_216 {
        std::fs::write(p, "16777216").unwrap_or_else(|e| panic!("{p}: {e}"));
    }
}

/// Runs `adins rig` on `cfg` to the end of the vcan scenario; returns its summary JSON.
fn fly_rig(cfg: &std::path::Path, dir: &TestDir, name: &str, extra: &[&str]) -> Value {
    fly_rig_at(SPEED, cfg, dir, name, extra)
}

/// [`fly_rig`] at another speed-up.
fn fly_rig_at(
    speed: &str,
    cfg: &std::path::Path,
    dir: &TestDir,
    name: &str,
    extra: &[&str],
) -> Value {
    let json = dir.join(&format!("{name}.json"));
    let mut cmd = Command::new(ADINS);
    cmd.arg("rig")
        .arg("--config")
        .arg(cfg)
        .arg("--scenario")
        .arg(scenario())
        .args(["--speed", speed, "--seed", "1"])
        .arg("--summary-json")
        .arg(&json)
        .args(extra);
    let out = run_with_timeout(&mut cmd, Duration::from_secs(240));
    assert!(
        out.status.success(),
        "adins rig failed: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap()
}

/// `adins replay LOG` into `out`; the lines of the `sent.log` it wrote.
fn replay(log: &std::path::Path, cfg: &std::path::Path, out: &std::path::Path) -> Vec<String> {
    let r = run_with_timeout(
        Command::new(ADINS)
            .arg("replay")
            .arg(log)
            .arg("--config")
            .arg(cfg)
            .arg("--out")
            .arg(out),
        Duration::from_secs(60),
    );
    assert!(
        r.status.success(),
        "adins replay {}: {}",
        log.display(),
        String::from_utf8_lossy(&r.stderr)
    );
    std::fs::read_to_string(out.join("sent.log"))
        .unwrap()
        .lines()
        .map(str::to_owned)
        .collect()
}

/// `ID#DATA` of every frame the gateway sent (DBC transmitter GW) in candump lines, status
/// heartbeats included: replay drives the engine's timers as the daemon does.
fn gateway_frames(cfg: &GatewayConfig, lines: &[String]) -> Vec<String> {
    lines
        .iter()
        .filter(|l| sender(cfg, l) == Some("GW"))
        .map(|l| l.split_whitespace().nth(2).unwrap_or_default().to_string())
        .collect()
}

/// The DBC transmitter of a candump line's frame.
fn sender<'a>(cfg: &'a GatewayConfig, line: &str) -> Option<&'a str> {
    let mut r = LogReader::new(line.as_bytes());
    let rec = r.next_record().ok()??;
    let m = cfg.catalog.lookup(rec.frame.id())?;
    cfg.catalog.messages()[m.0 as usize].transmitter.as_deref()
}

fn count_ids(lines: &[String], lo: u32, hi: u32) -> usize {
    lines
        .iter()
        .filter_map(|l| l.split_whitespace().nth(2))
        .filter_map(|f| u32::from_str_radix(f.split('#').next()?, 16).ok())
        .filter(|id| (lo..=hi).contains(id))
        .count()
}

/// The filter's horizontal 1σ at the end of the same flight, flown in process.
fn integrated_bound_m() -> f64 {
    let cfg = GatewayConfig::load(&repo("config/gateway.toml")).unwrap();
    let sc = scenario_file::load(&scenario()).unwrap();
    let r = closed_loop::fly(
        &cfg,
        &sc,
        &FlightConfig::default(),
        1,
        &mut |_, _, _| {},
        &mut |_| {},
    );
    r.flight.records.last().unwrap().sigma_horizontal_m
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn daemon_and_rig_close_the_loop_and_replays_reproduce_it() {
    allow_deep_socket_queues();
    let v = VcanIface::new("vcanloop0");
    let dir = TestDir::new("vcan-loop");
    let cfg_path = loop_config(&dir, &Buses::one(v.name()));
    let cfg = load_config(&cfg_path);
    let dump = Candump::start(v.name());
    // A deep socket queue: the software-emulated guest reads in bursts, and a replay can only
    // reproduce a session whose daemon saw every frame.
    let daemon = GatewayDaemon::spawn(&cfg_path, &dir, true, &[v.name()], &["--rcvbuf", RCVBUF]);
    let rig = fly_rig(&cfg_path, &dir, "rig", &["--linger", LINGER]);
    std::thread::sleep(STOP_AFTER);
    let st = daemon.stop(Duration::from_secs(10)).status;
    let lines = dump.stop();

    assert_no_late_frames(&st, "loop");
    // The loop closed: resets reached the INS, which acknowledged them.
    let applied = n(&rig["rig"]["resets_applied"]);
    let acked = n(&st["engine"]["resets"]["sets_acked"]);
    // A set a second over the 90 s flight after the coarse alignment: at most 88. A guest
    // starved of CPU acknowledges late and fits fewer; three quarters still close the loop.
    assert!(applied > 66, "resets applied {applied}");
    assert!(
        acked + 1 >= applied && acked <= applied,
        "acked {acked} applied {applied}"
    );
    let err = rig["rig"]["final_true_horizontal_error_m"]
        .as_f64()
        .unwrap();
    let bound = integrated_bound_m();
    assert!(
        err < 3.0 * bound,
        "true error {err:.0} m against 3σ = {:.0} m",
        3.0 * bound
    );
    eprintln!(
        "loop: {applied} resets applied, true error {err:.0} m (1σ {bound:.0} m); daemon command latency {}",
        st["driver"]["command_latency"]
    );

    // Nothing lost or unaccounted: what the rig sent is what the daemon counted.
    let sent: u64 = rig["driver"]["frames_sent"]
        .as_object()
        .unwrap()
        .values()
        .map(n)
        .sum();
    let drops = n(&st["driver"]["socket_overflow_drops"]) + n(&st["driver"]["rx_dropped"]);
    let frames_in = counter(&st, "frames_in");
    let own = counter(&st, "frames_id_conflict");
    assert_eq!(frames_accounted(&st), frames_in);
    assert_eq!(
        frames_in - own + drops,
        sent,
        "daemon saw {frames_in} ({own} its own), {drops} dropped; rig sent {sent}"
    );

    // candump saw the commands and the acknowledgements (and dropped nothing).
    assert!(
        !lines.iter().any(|l| l.contains("DROPCOUNT")),
        "candump dropped frames: {:?}",
        lines.iter().find(|l| l.contains("DROPCOUNT"))
    );
    assert!(
        count_ids(&lines, 0x080, 0x088) >= 9 * applied as usize,
        "reset frames in the recording"
    );
    let acks = lines.iter().filter(|l| l.contains(" 10E#")).count();
    assert!(acks > 1000, "INS status frames {acks}");

    // adins replay of the recording gives the daemon's frames back.
    let rec = dir.join("session.log");
    std::fs::write(&rec, lines.join("\n") + "\n").unwrap();
    let replayed = replay(&rec, &cfg_path, &dir.join("replay"));
    let live = gateway_frames(&cfg, &lines);
    let again = gateway_frames(&cfg, &replayed);
    if live != again {
        // For the post-mortem on the host (.cache/vcan/export/).
        export_artifact("loop-session.log", &std::fs::read(&rec).unwrap());
        export_artifact(
            "loop-replay-sent.log",
            &std::fs::read(dir.join("replay/sent.log")).unwrap(),
        );
        export_artifact("loop-status.json", st.to_string().as_bytes());
    }
    assert!(live.len() > 1000, "{}", live.len());
    assert!(
        live == again,
        "replay differs: {} vs {} frames, first difference at {:?}",
        live.len(),
        again.len(),
        live.iter().zip(&again).position(|(a, b)| a != b)
    );

    // The daemon's own recording (`--record`, what it received and sent) replays to the same.
    let own = dir.join("record.log");
    let own_sent = replay(&own, &cfg_path, &dir.join("replay-own"));
    let own_recorded: Vec<String> = std::fs::read_to_string(&own)
        .unwrap()
        .lines()
        .map(str::to_owned)
        .collect();
    assert!(
        gateway_frames(&cfg, &own_sent) == gateway_frames(&cfg, &own_recorded),
        "replay of the daemon's --record differs"
    );
    assert!(
        gateway_frames(&cfg, &own_recorded) == live,
        "the daemon's --record and candump disagree"
    );

    // canplayer replaying the rig's frames into a fresh daemon gives the same commands.
    let v2 = VcanIface::new("vcanloop1");
    let dir2 = TestDir::new("vcan-loop-play");
    let cfg2 = loop_config(&dir2, &Buses::one(v2.name()));
    let rig_only: Vec<&String> = lines
        .iter()
        .filter(|l| sender(&cfg, l).is_some_and(|tx| tx != "GW"))
        .collect();
    let rig_log = dir2.join("rig.log");
    std::fs::write(
        &rig_log,
        rig_only
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
            + "\n",
    )
    .unwrap();
    let dump2 = Candump::start(v2.name());
    let daemon2 = GatewayDaemon::spawn(&cfg2, &dir2, false, &[v2.name()], &["--rcvbuf", RCVBUF]);
    let map = format!("{}={}", v2.name(), v.name());
    let out = run_with_timeout(
        Command::new("canplayer").arg("-I").arg(&rig_log).arg(&map),
        Duration::from_secs(240),
    );
    assert!(
        out.status.success(),
        "canplayer: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::thread::sleep(Duration::from_secs_f64(
        STOP_AFTER.as_secs_f64() + LINGER.parse::<f64>().unwrap(),
    ));
    let st2 = daemon2.stop(Duration::from_secs(10)).status;
    // Two live sessions, not a session and its replay: each daemon's heartbeats before the
    // first frame and after the last follow its own start and stop on the wall clock (a
    // status a second while the INS is silent), and every later heartbeat counts them. The
    // commands and navigation outputs, caused by the frames alone, must be the same.
    let caused = |frames: Vec<String>| -> Vec<String> {
        frames
            .into_iter()
            .filter(|f| !f.starts_with(GW_STATUS))
            .collect()
    };
    let played = caused(gateway_frames(&cfg, &dump2.stop()));
    let live = caused(live);
    assert!(
        played == live,
        "canplayer session differs: {} vs {} frames, first difference at {:?}; daemon: {}",
        played.len(),
        live.len(),
        played.iter().zip(&live).position(|(a, b)| a != b),
        st2["engine"]["counters"]
    );
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn air_data_and_ins_on_different_buses() {
    let air = VcanIface::new("vcanloopair");
    let ins = VcanIface::new("vcanloopins");
    let dir = TestDir::new("vcan-loop-two");
    let cfg_path = loop_config(&dir, &Buses::split(air.name(), ins.name()));
    let daemon = GatewayDaemon::spawn(&cfg_path, &dir, false, &[air.name(), ins.name()], &[]);
    let rig = fly_rig(&cfg_path, &dir, "rig", &[]);
    std::thread::sleep(Duration::from_millis(300));
    let st = daemon.stop(Duration::from_secs(10)).status;
    let sent = rig["driver"]["frames_sent"].as_object().unwrap();
    assert!(
        n(&sent[air.name()]) > 8_000 && n(&sent[ins.name()]) > 60_000,
        "{sent:?}"
    );
    assert!(
        counter(&st, "adc_samples") > 1700 && counter(&st, "ins_cycles") > 4_000,
        "{}",
        st["engine"]["counters"]
    );
    assert!(
        n(&rig["rig"]["resets_applied"]) > 80,
        "{}",
        rig["rig"]["resets_applied"]
    );
    let err = rig["rig"]["final_true_horizontal_error_m"]
        .as_f64()
        .unwrap();
    assert!(err < 3.0 * integrated_bound_m(), "true error {err:.0} m");
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn adins_decode_reads_candump_live() {
    let v = VcanIface::new("vcanloopdec");
    let dir = TestDir::new("vcan-loop-decode");
    let cfg_path = loop_config(&dir, &Buses::one(v.name()));
    let before = can_receivers(v.name());
    let pipeline = format!(
        "timeout 8 candump -L {} | {} decode --format json",
        v.name(),
        ADINS
    );
    let bg = Background::spawn(
        Command::new("sh")
            .arg("-c")
            .arg(&pipeline)
            .current_dir(repo(".")),
    );
    wait_for_can_receivers(v.name(), before + 1, Duration::from_secs(10));
    let json = dir.join("short.json");
    let out = run_with_timeout(
        Command::new(ADINS)
            .arg("rig")
            .arg("--config")
            .arg(&cfg_path)
            .arg("--scenario")
            .arg(scenario())
            .args(["--speed", "2", "--duration", "2"])
            .arg("--summary-json")
            .arg(&json),
        Duration::from_secs(60),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = bg.wait(Duration::from_secs(20));
    let text = String::from_utf8_lossy(&out.stdout);
    let msgs: Vec<Value> = text
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect();
    assert!(
        msgs.len() > 1000,
        "decoded {} lines; stderr {}",
        msgs.len(),
        String::from_utf8_lossy(&out.stderr)
    );
    let tas = msgs
        .iter()
        .find(|m| m["message"] == "ADC_TAS")
        .expect("an ADC_TAS frame");
    let v = tas["signals"]["TASF_DATA"].as_f64().unwrap();
    assert!((50.0..400.0).contains(&v), "TAS {v}");
    assert!(msgs.iter().any(|m| m["message"] == "INS_TIME"));
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn rig_flat_out_drops_are_reported_not_lost() {
    let v = VcanIface::new("vcanloopload");
    let dir = TestDir::new("vcan-loop-load");
    let cfg_path = loop_config(&dir, &Buses::one(v.name()));
    // A small receive buffer so the flat-out rig can outrun the daemon.
    let daemon = GatewayDaemon::spawn(&cfg_path, &dir, false, &[v.name()], &["--rcvbuf", "4096"]);
    let json = dir.join("load.json");
    let mut cmd = Command::new(ADINS);
    cmd.arg("rig")
        .arg("--config")
        .arg(&cfg_path)
        .arg("--scenario")
        .arg(scenario())
        .args(["--speed", "0", "--duration", "60"])
        .arg("--summary-json")
        .arg(&json);
    let out = run_with_timeout(&mut cmd, Duration::from_secs(240));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::thread::sleep(Duration::from_millis(500));
    let st = daemon.stop(Duration::from_secs(10)).status;
    let rig: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let sent: u64 = rig["driver"]["frames_sent"]
        .as_object()
        .unwrap()
        .values()
        .map(n)
        .sum();
    let rig_send_errors = n(&rig["driver"]["send_errors"]);
    let drops = n(&st["driver"]["socket_overflow_drops"]) + n(&st["driver"]["rx_dropped"]);
    let seen = counter(&st, "frames_in") - counter(&st, "frames_id_conflict");
    eprintln!(
        "flat out: rig sent {sent} (send errors {rig_send_errors}) in {} s; daemon saw {seen}, reported {drops} dropped",
        rig["driver"]["wall_s"]
    );
    assert_eq!(
        seen + drops,
        sent,
        "every frame the rig put on the bus was seen or reported dropped"
    );
    assert_eq!(frames_accounted(&st), counter(&st, "frames_in"));
}

/// A replay equals a session only if the daemon took every frame in before the timers it was
/// stamped before (within `--rx-grace`); a starved guest can break that, and the daemon counts it.
fn assert_no_late_frames(st: &Value, what: &str) {
    assert_eq!(
        n(&st["driver"]["late_frames"]),
        0,
        "{what}: the daemon read frames after timers they were stamped before (a starved \
         machine; raise --rx-grace): no replay can equal this session"
    );
}

/// Reads `adins replay`'s status.json in `dir`.
fn replay_status(dir: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("status.json")).unwrap()).unwrap()
}

/// The INS pauses for 1 s, and (second session) falls silent for good while air data goes on:
/// replays of the candump beside the daemon and of its own `--record` give every frame the
/// daemon sent — the status heartbeats of the silence included — and its final status.
#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn ins_gaps_replay_frame_for_frame_with_the_daemons_final_status() {
    allow_deep_socket_queues();
    // The 1 s pause flown at 2× is 0.5 s on the bus, well past the INS's 0.2 s timeout.
    let sessions = [
        ("gap", "30:1", "45", "2"),
        ("silent", "30:inf", "40", SPEED),
    ];
    for (name, gap, duration, speed) in sessions {
        let v = VcanIface::new(&format!("vcangap{name}"));
        let dir = TestDir::new(&format!("vcan-gap-{name}"));
        let cfg_path = loop_config(&dir, &Buses::one(v.name()));
        let cfg = load_config(&cfg_path);
        let dump = Candump::start(v.name());
        let daemon =
            GatewayDaemon::spawn(&cfg_path, &dir, true, &[v.name()], &["--rcvbuf", RCVBUF]);
        fly_rig_at(
            speed,
            &cfg_path,
            &dir,
            "rig",
            &["--ins-gap", gap, "--duration", duration, "--linger", LINGER],
        );
        std::thread::sleep(STOP_AFTER);
        let st = daemon.stop(Duration::from_secs(10)).status;
        let lines = dump.stop();
        assert!(
            !lines.iter().any(|l| l.contains("DROPCOUNT")),
            "{name}: candump dropped frames"
        );
        let drops = n(&st["driver"]["socket_overflow_drops"]) + n(&st["driver"]["rx_dropped"]);
        assert_eq!(drops, 0, "{name}: the daemon dropped frames");
        let live = gateway_frames(&cfg, &lines);
        let statuses = live.iter().filter(|f| f.starts_with(GW_STATUS)).count();
        eprintln!(
            "{name}: {} gateway frames, {statuses} GW_STATUS; final phase {} ins_ok {}",
            live.len(),
            st["engine"]["phase"],
            st["engine"]["health"]["ins_ok"]
        );
        assert_no_late_frames(&st, name);
        let rec = dir.join("session.log");
        std::fs::write(&rec, lines.join("\n") + "\n").unwrap();
        for (what, log) in [("candump", rec.clone()), ("record", dir.join("record.log"))] {
            let out = dir.join(&format!("replay-{what}"));
            let again = gateway_frames(&cfg, &replay(&log, &cfg_path, &out));
            let first = live.iter().zip(&again).position(|(a, b)| a != b);
            if live != again {
                export_artifact(
                    &format!("gap-{name}-session.log"),
                    &std::fs::read(&rec).unwrap(),
                );
            }
            assert!(
                live == again,
                "{name}: replay of the {what} differs: {} vs {} frames, first difference at {first:?}",
                live.len(),
                again.len()
            );
            let rs = replay_status(&out);
            for key in ["counters", "health", "phase", "resets", "fusion"] {
                assert_eq!(
                    rs["engine"][key], st["engine"][key],
                    "{name}: final status `{key}` of the replay of the {what}"
                );
            }
        }
        // The daemon stops `STOP_AFTER` + `LINGER` after the rig's last frame, longer than the
        // INS timeout: both sessions end with the INS silent, and the daemon says so.
        assert_eq!(st["engine"]["health"]["ins_ok"], false, "{name}");
        assert_eq!(st["engine"]["phase"], "FAULT", "{name}");
        // What the heartbeats said of the INS, in order, one entry per change.
        let mut ins_ok: Vec<bool> = Vec::new();
        for f in live.iter().filter(|f| f.starts_with(GW_STATUS)) {
            let byte1 = u8::from_str_radix(&f[GW_STATUS.len() + 2..GW_STATUS.len() + 4], 16)
                .expect("GW_STATUS payload");
            let ok = byte1 & 0x40 != 0; // GWST_INS_OK, bit 14
            if ins_ok.last() != Some(&ok) {
                ins_ok.push(ok);
            }
        }
        // Silence is judged on the receive clock: a starved guest that sends late can make it
        // flap, so the gap asks only for a loss and a recovery, the silence for no recovery.
        let from = ins_ok
            .iter()
            .position(|&ok| ok)
            .expect("the INS was never fine");
        let seq = &ins_ok[from..];
        if name == "silent" {
            assert_eq!(seq, [true, false], "{name}: INS health over the session");
        } else {
            assert!(
                seq.starts_with(&[true, false, true]) && seq.last() == Some(&false),
                "{name}: INS health over the session: {seq:?}"
            );
        }
        if name == "gap" {
            assert!(counter(&st, "ins_cycles") > 2_000);
        }
    }
}

/// Standard equipment (config/standard-429.toml): no time tags, so the rig flies in real time
/// and the daemon times every sample by its kernel receive stamp; open loop. The daemon
/// navigates, sends no reset, and the replays of the candump beside it and of its record give
/// its frames back.
#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn standard_label_equipment_daemon_and_rig_in_real_time() {
    allow_deep_socket_queues();
    let v = VcanIface::new("vcanstd0");
    let dir = TestDir::new("vcan-std");
    let cfg_path = write_config_from(
        "config/standard-429.toml",
        &dir,
        &Buses::one(v.name()),
        |_| {},
    );
    let cfg = load_config(&cfg_path);
    let dump = Candump::start(v.name());
    let daemon = GatewayDaemon::spawn(&cfg_path, &dir, true, &[v.name()], &["--rcvbuf", RCVBUF]);
    let rig = fly_rig_at(
        "1",
        &cfg_path,
        &dir,
        "rig",
        &["--duration", "30", "--linger", LINGER],
    );
    std::thread::sleep(STOP_AFTER);
    let st = daemon.stop(Duration::from_secs(10)).status;
    let lines = dump.stop();
    let c = &st["engine"]["counters"];
    eprintln!("standard labels: {c}; phase {}", st["engine"]["phase"]);
    assert_eq!(frames_accounted(&st), counter(&st, "frames_in"));
    assert_eq!(counter(&st, "frames_used"), counter(&st, "frames_in"));
    assert!(counter(&st, "ins_cycles") > 1400, "{c}");
    assert!(counter(&st, "adc_samples") > 550, "{c}");
    assert_eq!(n(&st["engine"]["resets"]["sets_sent"]), 0, "open loop");
    assert_eq!(n(&rig["rig"]["resets_applied"]), 0);
    assert!(
        st["engine"]["solution"]["sigma_horizontal_m"]
            .as_f64()
            .unwrap()
            < 3000.0,
        "{}",
        st["engine"]["solution"]
    );
    let live = gateway_frames(&cfg, &lines);
    assert!(live.len() > 300, "{}", live.len());
    assert_no_late_frames(&st, "standard labels");
    let rec = dir.join("session.log");
    std::fs::write(&rec, lines.join("\n") + "\n").unwrap();
    for (what, log) in [("candump", rec.clone()), ("record", dir.join("record.log"))] {
        let again = gateway_frames(
            &cfg,
            &replay(&log, &cfg_path, &dir.join(&format!("r-{what}"))),
        );
        if live != again {
            export_artifact("std-session.log", &std::fs::read(&rec).unwrap());
        }
        assert!(
            live == again,
            "standard labels: replay of the {what} differs: {} vs {} frames, first at {:?}",
            live.len(),
            again.len(),
            live.iter().zip(&again).position(|(a, b)| a != b)
        );
    }
}

/// The rig's time tags start 10 s before their rollover at 524 288 s: the daemon unwraps them
/// and navigates on, no restart, resets applied throughout.
#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn the_time_tag_rollover_is_crossed_on_the_bus() {
    allow_deep_socket_queues();
    let v = VcanIface::new("vcanwrap0");
    let dir = TestDir::new("vcan-wrap");
    let cfg_path = loop_config(&dir, &Buses::one(v.name()));
    let daemon = GatewayDaemon::spawn(&cfg_path, &dir, false, &[v.name()], &["--rcvbuf", RCVBUF]);
    let rig = fly_rig(
        &cfg_path,
        &dir,
        "rig",
        &[
            "--tag-start",
            "524278",
            "--duration",
            "40",
            "--linger",
            LINGER,
        ],
    );
    std::thread::sleep(STOP_AFTER);
    let st = daemon.stop(Duration::from_secs(10)).status;
    let c = &st["engine"]["counters"];
    eprintln!(
        "rollover: {c}; rig applied {}",
        rig["rig"]["resets_applied"]
    );
    assert_eq!(counter(&st, "tag_wraps"), 3, "{c}");
    assert_eq!(counter(&st, "restarts"), 0, "{c}");
    assert!(st["engine"]["health"]["last_ins_t"].as_f64().unwrap() > 524_288.0 + 25.0);
    assert!(n(&rig["rig"]["resets_applied"]) > 30, "{}", rig["rig"]);
}

/// `adins report` of a daemon–rig session recorded by candump, with the rig's truth
/// (`adins rig --truth`): the truth rows match the INS cycles by source time although the log
/// is in wall time, the rig passes its `--max-error-m` bound, the gateway frames of the
/// recording match the replay's and carry a real latency (candump's kernel stamps), and the
/// page holds every plot with data. The page is exported (`.cache/vcan/export/
/// report-vcan-loop.html`) for a browser render on the host. A rig held to 1 m exits 3.
#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn report_of_a_vcan_loop_session_with_the_rigs_truth() {
    allow_deep_socket_queues();
    let v = VcanIface::new("vcanreport0");
    let dir = TestDir::new("vcan-report");
    let cfg_path = loop_config(&dir, &Buses::one(v.name()));
    let dump = Candump::start(v.name());
    let daemon = GatewayDaemon::spawn(&cfg_path, &dir, true, &[v.name()], &["--rcvbuf", RCVBUF]);
    let truth = dir.join("truth.csv");
    let bound = format!("{:.0}", 3.0 * integrated_bound_m());
    let rig = fly_rig(
        &cfg_path,
        &dir,
        "rig",
        &[
            "--linger",
            LINGER,
            "--truth",
            truth.to_str().unwrap(),
            "--max-error-m",
            &bound,
        ],
    );
    std::thread::sleep(STOP_AFTER);
    let st = daemon.stop(Duration::from_secs(10)).status;
    let lines = dump.stop();
    assert_no_late_frames(&st, "report");
    assert!(
        !lines.iter().any(|l| l.contains("DROPCOUNT")),
        "candump dropped frames"
    );
    let log = dir.join("session.log");
    std::fs::write(&log, lines.join("\n") + "\n").unwrap();

    let out = dir.join("report");
    let r = run_with_timeout(
        Command::new(ADINS)
            .arg("report")
            .arg(&log)
            .arg("--config")
            .arg(&cfg_path)
            .arg("--truth")
            .arg(&truth)
            .arg("--out")
            .arg(&out)
            .args(["--max-error-m", &bound]),
        Duration::from_secs(120),
    );
    // The page for a browser render on the host; the session itself (large) only for a
    // post-mortem of a report that did not pass.
    let mut export = vec![
        ("report-vcan-loop.html", out.join("report.html")),
        ("report-vcan-summary.json", out.join("summary.json")),
    ];
    if !r.status.success() {
        export.push(("report-vcan-session.log", log.clone()));
        export.push(("report-vcan-truth.csv", truth.clone()));
    }
    for (name, file) in export {
        if let Ok(bytes) = std::fs::read(&file) {
            export_artifact(name, &bytes);
        }
    }
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "adins report: {stderr}");
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["verdict"]["pass"], true, "{}", s["checks"]);
    let t = &s["truth"];
    let (rows, matched) = (n(&t["rows"]), n(&t["matched"]));
    assert!(matched + 1 >= rows && matched > 80, "{t}");
    let l = &s["latency"];
    assert!(n(&l["gateway_frames_in_log"]) > 1000, "{l}");
    assert_eq!(l["matched_with_replay"], l["gateway_frames_in_log"], "{l}");
    assert!(l["diverged_at"].is_null(), "{l}");
    let p50 = l["p50_s"].as_f64().unwrap();
    assert!(p50 > 0.0 && p50 < 0.5, "{l}");
    eprintln!(
        "report of the vcan loop: rig max true error {:.0} m (bound {bound} m), gateway's {:.0} m, \
         NEES mean {:.2}, latency p50 {:.3} ms p99 {:.3} ms",
        rig["rig"]["max_true_horizontal_error_m"].as_f64().unwrap(),
        t["horizontal_error_m"]["max"].as_f64().unwrap(),
        t["nees_horizontal"]["mean"].as_f64().unwrap(),
        p50 * 1e3,
        l["p99_s"].as_f64().unwrap() * 1e3
    );

    // The page: self-contained, every plot with a data series (chromium is not in the guest:
    // the browser render is the exported page's, on the host).
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let own = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    assert!(!own.contains("http://") && !own.contains("https://"));
    let plots: Vec<&str> = html
        .match_indices("<div class=\"plot\"")
        .map(|(i, _)| &html[i..i + html[i..].find('>').unwrap()])
        .collect();
    assert!(plots.len() >= 25, "{} plots", plots.len());
    for p in &plots {
        assert!(!p.contains("data-series=\"0\""), "{p}");
    }
    for id in [
        "true_horizontal_error",
        "nees",
        "latency",
        "reset_events",
        "frame_rates",
    ] {
        assert!(
            html.contains(&format!("data-plot=\"{id}\"")),
            "no plot {id}"
        );
    }

    // The rig alone, held to 1 m: its INS is off by more at once; exit 3, and it says why.
    let r = run_with_timeout(
        Command::new(ADINS)
            .arg("rig")
            .arg("--config")
            .arg(&cfg_path)
            .arg("--scenario")
            .arg(scenario())
            .args(["--speed", SPEED, "--duration", "10", "--max-error-m", "1"]),
        Duration::from_secs(60),
    );
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("beyond --max-error-m"), "{stderr}");
}

//! `adins top` as a person uses it, in a real terminal: tmux runs it (a private tmux server,
//! `tmux -L`), the test types into it with `send-keys` and reads the screen with
//! `capture-pane`. The status JSON it watches is written the way the daemon writes it
//! (`write_json_atomically`), with the engine's status after real sensor cycles (the frames a
//! rig sends, through the library's engine) and driver counters of the test's choosing, so
//! rates and ages are known; or served by the library's metrics endpoint (`top --metrics`).
//! This runs on the host (no vcan); tests/vcan_metrics.rs checks a running daemon's status
//! JSON and metrics.

mod common;

use adins::can::error_frame::{CAN_ERR_BUSOFF, ErrorReport};
use adins::driver::histogram::Latency;
use adins::driver::link::LinkStats;
use adins::driver::status::{DriverStatus, StatusFile, write_json_atomically};
use adins::engine::{Engine, RxTime};
use common::daemon::{ADINS, Cycles, TestDir, load_config, repo};
use common::tmux::{Tmux, sh_quote};
use std::path::Path;
use std::process::{Command, Stdio};

/// The engine fed a rig's cycles at 50 Hz (flux valve every 5th), as the daemon would.
struct Feed {
    engine: Engine,
    ins: Cycles,
    adc: Cycles,
    fv: Cycles,
    k: u32,
}

impl Feed {
    fn new() -> Self {
        let cfg = load_config(&repo("config/gateway.toml"));
        Feed {
            ins: Cycles::ins(&cfg),
            adc: Cycles::adc(&cfg),
            fv: Cycles::flux_valve(&cfg),
            engine: Engine::new(cfg),
            k: 0,
        }
    }

    fn cycles(&mut self, n: u32) {
        for _ in 0..n {
            let t = 1000.0 + f64::from(self.k) * 0.02;
            let mut frames = self.ins.frames(t);
            frames.extend(self.adc.frames(t));
            if self.k.is_multiple_of(5) {
                frames.extend(self.fv.frames(t));
            }
            for f in &frames {
                self.engine.on_frame(RxTime(t), f);
            }
            while self.engine.poll_transmit().is_some() {}
            self.k += 1;
        }
    }

    /// The status file a daemon would write now, snapshot `seq` taken at `taken_at`.
    fn status(&self, seq: u64, taken_at: f64, link: &LinkStats) -> StatusFile {
        let mut lat = Latency::new();
        for us in [120.0, 180.0, 240.0, 900.0] {
            lat.record(us * 1e-6);
        }
        let last = Some(taken_at - 0.02);
        StatusFile {
            engine: self.engine.status(),
            driver: DriverStatus {
                status_seq: seq,
                taken_at,
                uptime_s: 3.0,
                final_status: false,
                totals: link.counters,
                record_errors: 0,
                record_reopens: 0,
                late_frames: 0,
                latency: lat.summary(),
                command_latency: lat.summary(),
                rx_delay: Latency::new().summary(),
                engine_time: Latency::new().summary(),
                sources: adins::driver::status::source_ages(
                    taken_at,
                    adins::wire::PerSensor([last, last, Some(taken_at - 0.1)]),
                ),
                interfaces: vec![link.clone()],
            },
        }
    }
}

fn now() -> f64 {
    adins::driver::socket::realtime_now()
}

#[test]
fn top_under_tmux_shows_the_gateway_live_and_quits_on_q() {
    let dir = TestDir::new("top-tmux");
    let path = dir.join("status.json");
    let command = format!(
        "{} top --status-json {} --interval 0.2; echo \"top exited with $?\"; sleep 60",
        sh_quote(Path::new(ADINS)),
        sh_quote(&path)
    );
    let tmux = Tmux::start("top-file", &command, 120, 48);
    // No daemon yet: a clear message, retried, not a crash.
    tmux.wait_for(&["waiting for the gateway's status", "cannot read"]);
    assert_eq!(
        tmux.display("#{alternate_on}"),
        "1",
        "top uses the alternate screen"
    );

    let mut feed = Feed::new();
    let mut link = LinkStats {
        name: "rigbus0".into(),
        rx: true,
        tx: true,
        open: true,
        up: true,
        ..LinkStats::default()
    };
    feed.cycles(100);
    let t0 = now() - 1.0;
    link.counters.frames_received = 1234;
    write_json_atomically(&path, &feed.status(1, t0, &link)).unwrap();
    tmux.wait_for(&["status #1", "rigbus0"]);
    // One second later (by the snapshots' clock): 50 more cycles of each 50 Hz source, and a
    // bus-off reported on the interface.
    feed.cycles(50);
    link.counters.frames_received = 2345;
    link.counters.error_frames = 1;
    link.bus
        .on_error_frame(&ErrorReport::new(CAN_ERR_BUSOFF, [0; 8]));
    let st = feed.status(2, t0 + 1.0, &link);
    write_json_atomically(&path, &st).unwrap();
    let sol = st.engine.solution.as_ref().expect("aligned after 3 s");
    let sigma_h = format!("{:.1} m horizontal", sol.sigma_horizontal_m);
    let sets = format!("sets sent {}", st.engine.resets.sets_sent);
    let phase = st.engine.phase.name();
    let screen = tmux.wait_for(&[
        "status #2",
        phase,
        "50.0",
        "10.0",
        "0.020",
        &sigma_h,
        &sets,
        "2345",
        "bus_off",
        "p99     900 µs",
    ]);
    assert!(!screen.contains("SILENT"), "{screen}");
    assert!(st.engine.resets.sets_sent > 0, "the engine sent no reset");
    // docs/operations.md's picture of `top` comes from here (cargo test -- --nocapture).
    eprintln!("{screen}");

    // A half-written file: the last good status stays, with what went wrong.
    std::fs::write(&path, "{\"engine\": ").unwrap();
    tmux.wait_for(&[
        "not a status JSON",
        "showing the last good status",
        "status #2",
    ]);
    // The daemon gone and its file removed: said so, still running.
    std::fs::remove_file(&path).unwrap();
    tmux.wait_for(&["cannot read", "status #2"]);

    tmux.keys("q");
    tmux.wait_for(&["top exited with 0"]);
    assert_eq!(
        tmux.display("#{alternate_on}"),
        "0",
        "terminal left in the alternate screen"
    );
}

#[test]
fn top_under_tmux_watches_a_metrics_endpoint() {
    use adins::driver::metrics::{MetricsServer, Snapshot, histograms, http::Limits};
    let server = MetricsServer::start("127.0.0.1:0".parse().unwrap(), Limits::default())
        .expect("bind loopback");
    let command = format!(
        "{} top --metrics {} --interval 0.2; echo \"top exited with $?\"; sleep 60",
        sh_quote(Path::new(ADINS)),
        server.addr
    );
    let tmux = Tmux::start("top-metrics", &command, 120, 48);
    // Listening, but no snapshot yet: the endpoint's 503 is shown.
    tmux.wait_for(&["waiting for the gateway's status", "503"]);
    let mut feed = Feed::new();
    let mut link = LinkStats {
        name: "rigbus1".into(),
        rx: true,
        up: true,
        open: true,
        ..LinkStats::default()
    };
    let lat = Latency::new();
    let publish = |st: StatusFile| {
        server.publish(Snapshot {
            status: st,
            histograms: histograms([&lat, &lat, &lat, &lat]),
        })
    };
    feed.cycles(100);
    let t0 = now() - 1.0;
    publish(feed.status(1, t0, &link));
    tmux.wait_for(&["status #1", "rigbus1"]);
    feed.cycles(50);
    link.bus
        .on_error_frame(&ErrorReport::new(CAN_ERR_BUSOFF, [0; 8]));
    let st = feed.status(2, t0 + 1.0, &link);
    let phase = st.engine.phase.name();
    let sigma_h = format!(
        "{:.1} m horizontal",
        st.engine.solution.as_ref().unwrap().sigma_horizontal_m
    );
    publish(st);
    tmux.wait_for(&["status #2", phase, "50.0", "10.0", &sigma_h, "bus_off"]);
    // The gateway gone: said so, the last status kept, top still running.
    drop(server);
    tmux.wait_for(&["showing the last good status", "status #2"]);
    tmux.keys("q");
    tmux.wait_for(&["top exited with 0"]);
    assert_eq!(tmux.display("#{alternate_on}"), "0");
}

#[test]
fn top_without_a_terminal_is_a_usage_error() {
    let out = Command::new(ADINS)
        .args(["top", "--status-json", "/nonexistent/status.json"])
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("not one"), "{err}");
    for bad in [
        &["--status-json", "x", "--interval", "0"][..],
        &[],
        &["--status-json", "x", "--metrics", "9464"],
        &["--metrics", "nonsense"],
    ] {
        let out = Command::new(ADINS).arg("top").args(bad).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
    }
}

/// The health `top` shows after the INS stops: an aiding sensor that goes on sending stays
/// "ok", one that stops too is lost after its timeout on the receive clock — not frozen as the
/// last INS cycle left it (the source clock stands still with the INS).
#[test]
fn aiding_sensors_are_judged_on_the_receive_clock_while_the_ins_is_silent() {
    let mut feed = Feed::new();
    feed.cycles(100);
    let h = feed.engine.health();
    assert!(h.ok.values().all(|&ok| ok), "all alive at first: {h:?}");
    // The INS stops; the ADC goes on for 3 s at 50 Hz, the flux valve stops with the INS.
    let t0 = 1000.0 + 100.0 * 0.02;
    for k in 0..150 {
        let t = t0 + f64::from(k) * 0.02;
        for f in feed.adc.frames(t) {
            feed.engine.on_frame(RxTime(t), &f);
        }
        while feed.engine.poll_transmit().is_some() {}
    }
    let h = feed.engine.health();
    use adins::wire::Sensor;
    assert!(!h.ok[Sensor::Ins], "the INS is silent: {h:?}");
    assert!(h.ok[Sensor::Adc], "the ADC is still sending: {h:?}");
    assert!(
        !h.ok[Sensor::FluxValve],
        "the flux valve stopped 3 s ago: {h:?}"
    );
    // Then the ADC stops too: lost at the next heartbeat after its timeout.
    feed.engine.handle_timeout(RxTime(t0 + 3.0 + 2.0));
    let h = feed.engine.health();
    assert!(!h.ok[Sensor::Adc], "the ADC stopped 2 s ago: {h:?}");
}

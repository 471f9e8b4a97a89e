//! The gateway daemon (`adins run`) on real SocketCAN: heartbeat and clean shutdown, an
//! interface going down and coming back (and being deleted and re-created), garbage and error
//! frames, two buses, and a flood that overflows its socket.
//!
//! The vcan tests are ignored in a plain `cargo test` and run by `vcan-scripts/run-vcan-suite`
//! (see docs/vcan.md). Each creates its own interfaces. The one plain test checks, without CAN,
//! that the frames the others send are cycles the engine accepts.

mod common;

use adins::can::frame::Frame;
use adins::engine::Engine;
use adins::wire::Sensor;
use common::daemon::{
    Buses, Candump, Cycles, FrameSender, GatewayDaemon, TestDir, counter, frames_accounted, iface,
    load_config, n, write_config,
};
use common::vcan::{VcanIface, run_with_timeout};
use std::process::Command;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread;
use std::time::{Duration, Instant};

/// GW_STATUS (the heartbeat), ID 776 in dbc/gateway.dbc.
const GW_STATUS: &str = "308#";
const STOP: Duration = Duration::from_secs(15);

fn frames_for(cycles: &mut Cycles, n: usize, t0: f64) -> Vec<Vec<Frame>> {
    (0..n)
        .map(|k| cycles.frames(t0 + k as f64 * 0.02))
        .collect()
}

/// Sends `cycles` at 50 Hz (one cycle every 20 ms); returns the frames sent.
fn send_cycles(tx: &mut FrameSender, cycles: &[Vec<Frame>]) -> u64 {
    let start = Instant::now();
    let mut sent = 0;
    for (k, c) in cycles.iter().enumerate() {
        for f in c {
            tx.send(f)
                .unwrap_or_else(|e| panic!("send on {}: {e}", tx.name));
            sent += 1;
        }
        let due = start + Duration::from_millis(20 * (k as u64 + 1));
        thread::sleep(due.saturating_duration_since(Instant::now()));
    }
    sent
}

/// Prints the daemon's figures, so a suite run shows them (`--nocapture`).
fn report(test: &str, s: &serde_json::Value) {
    let d = &s["driver"];
    eprintln!(
        "{test}: received {} sent {} socket drops {} rx_dropped {} ts fallbacks {} uptime {:.2} s\n  latency {}\n  command latency {}\n  rx delay {}\n  engine time {}",
        d["frames_received"],
        d["frames_sent"],
        d["socket_overflow_drops"],
        d["rx_dropped"],
        d["timestamp_fallbacks"],
        d["uptime_s"].as_f64().unwrap_or(0.0),
        d["latency"],
        d["command_latency"],
        d["rx_delay"],
        d["engine_time"],
    );
}

/// Messages of source `s`'s cycle in the engine's configuration.
fn cfg_msgs(e: &Engine, s: Sensor) -> u64 {
    e.config().compiled[s].messages.len() as u64
}

#[test]
fn test_cycles_are_accepted_by_the_engine() {
    let cfg = load_config(&common::daemon::repo("config/gateway.toml"));
    let (mut ins, mut adc, mut fv) = (
        Cycles::ins(&cfg),
        Cycles::adc(&cfg),
        Cycles::flux_valve(&cfg),
    );
    let mut e = Engine::new(cfg);
    let mut out = 0;
    for k in 0..150 {
        let t = 1000.0 + f64::from(k) * 0.02;
        let mut frames = ins.frames(t);
        frames.extend(adc.frames(t));
        if k % 5 == 0 {
            frames.extend(fv.frames(t));
        }
        for f in &frames {
            e.on_frame(adins::engine::RxTime(t), f);
        }
        while e.poll_transmit().is_some() {
            out += 1;
        }
    }
    let c = e.counters();
    assert_eq!(c.samples[Sensor::Ins], 150, "{c:?}");
    assert_eq!(c.samples[Sensor::Adc], 150, "{c:?}");
    assert_eq!(c.samples[Sensor::FluxValve], 30, "{c:?}");
    let per_cycle = (ins.len() + adc.len()) as u64;
    assert_eq!(c.frames_in, 150 * per_cycle + 30 * fv.len() as u64);
    // Every frame of a cycle is used, except messages that only carry copies of fields at
    // standard resolution (INS_ATT, INS_ACC_XY): the gateway needs none of their signals.
    let cycle_messages = |s: Sensor| cfg_msgs(&e, s);
    let used_per_cycle = cycle_messages(Sensor::Ins) + cycle_messages(Sensor::Adc);
    assert_eq!(
        c.frames_used,
        150 * used_per_cycle + 30 * cycle_messages(Sensor::FluxValve),
        "{c:?}"
    );
    assert_eq!(c.frames_used + c.frames_unmapped, c.frames_in, "{c:?}");
    assert_eq!(c.outputs_saturated, 0, "{c:?}");
    assert!(out > 0, "the engine emitted nothing");
    // 20 flux-valve samples align the platform; the engine then sends reset commands.
    assert!(e.status().resets.sets_sent >= 1, "{:?}", e.status());
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn daemon_counts_ins_cycles_emits_heartbeats_and_stops_cleanly() {
    let bus = VcanIface::new("vcandmn1");
    let dir = TestDir::new("dmn-heartbeat");
    let cfg_path = write_config(&dir, &Buses::one(bus.name()), |_| {});
    let cfg = load_config(&cfg_path);
    let mut ins = Cycles::ins(&cfg);
    let cycles = frames_for(&mut ins, 150, 1000.0);
    let dump = Candump::start(bus.name());
    let mut d = GatewayDaemon::spawn(&cfg_path, &dir, true, &[bus.name()], &[]);
    let mut tx = FrameSender::open(bus.name());
    let sent = send_cycles(&mut tx, &cycles);
    d.wait_status("every INS frame counted", Duration::from_secs(10), |s| {
        counter(s, "frames_in") >= sent
    });
    assert!(d.is_running());
    let st = d.stop(STOP);
    let lines = dump.stop();
    let s = &st.status;
    report("heartbeat", s);
    // The daemon sends and receives on one socket, so its own frames do not come back to it.
    assert_eq!(counter(s, "frames_in"), sent, "{s:#}");
    assert_eq!(frames_accounted(s), counter(s, "frames_in"));
    assert_eq!(counter(s, "frames_id_conflict"), 0);
    assert_eq!(counter(s, "ins_cycles"), 150, "{s:#}");
    assert_eq!(n(&iface(s, bus.name())["frames_received"]), sent);
    // Everything the engine emitted went out, and candump saw exactly that.
    let sent_by_daemon = n(&s["driver"]["frames_sent"]);
    assert_eq!(sent_by_daemon, counter(s, "frames_out"), "{s:#}");
    assert_eq!(
        lines.len() as u64,
        sent + sent_by_daemon,
        "candump lines vs frames on the bus"
    );
    // The daemon's last word on the bus is its final status frame.
    let last = lines.last().map(String::as_str).unwrap_or("");
    assert!(
        last.contains(&format!(" {GW_STATUS}")),
        "last frame on the bus: {last:?}"
    );
    let heartbeats = lines
        .iter()
        .filter(|l| l.contains(&format!(" {GW_STATUS}")))
        .count();
    // 3 s of INS time at 1 Hz: t = 1000, 1001, 1002; then the silent INS is reported.
    assert!(
        heartbeats >= 3,
        "{heartbeats} GW_STATUS frames in:\n{}",
        lines.join("\n")
    );
    for key in [
        "frames_received",
        "frames_sent",
        "send_errors",
        "socket_overflow_drops",
        "rx_dropped",
        "timestamp_fallbacks",
        "reopens",
        "gaps",
    ] {
        assert!(s["driver"][key].is_u64(), "driver.{key} missing: {s:#}");
    }
    assert!(s["driver"]["gap_seconds"].is_f64(), "{s:#}");
    assert!(
        n(&s["driver"]["latency"]["count"]) > 0,
        "no latency measured: {s:#}"
    );
    assert!(s["driver"]["latency"]["p99_us"].as_f64().is_some());
    // The recording: every received frame marked R, every sent one T, on the bus's name.
    let rec = std::fs::read_to_string(d_record(&dir)).expect("record");
    let rx_lines = rec
        .lines()
        .filter(|l| l.ends_with(" R") && l.contains(bus.name()))
        .count() as u64;
    let tx_lines = rec
        .lines()
        .filter(|l| l.ends_with(" T") && l.contains(bus.name()))
        .count() as u64;
    assert_eq!((rx_lines, tx_lines), (sent, sent_by_daemon), "record lines");
    assert!(st.stderr.contains("gateway started"), "{}", st.stderr);
    assert!(st.stderr.contains("SIGTERM"), "{}", st.stderr);
    assert!(st.stderr.contains("final counters"), "{}", st.stderr);
}

fn d_record(dir: &TestDir) -> std::path::PathBuf {
    dir.join("record.log")
}

/// Sends INS cycles at 50 Hz until stopped, counting frames the kernel accepted and refused.
struct BackgroundSender {
    stop: Arc<AtomicBool>,
    ok: Arc<AtomicU64>,
    failed: Arc<AtomicU64>,
    handle: Option<thread::JoinHandle<()>>,
}

impl BackgroundSender {
    fn start(iface: &str, mut cycles: Cycles) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let ok = Arc::new(AtomicU64::new(0));
        let failed = Arc::new(AtomicU64::new(0));
        let (s, o, f) = (stop.clone(), ok.clone(), failed.clone());
        let name = iface.to_string();
        let handle = thread::spawn(move || {
            let mut tx = FrameSender::open(&name);
            let start = Instant::now();
            let mut k = 0u64;
            while !s.load(Ordering::Relaxed) {
                for fr in cycles.frames(1000.0 + k as f64 * 0.02) {
                    match tx.send(&fr) {
                        Ok(()) => o.fetch_add(1, Ordering::Relaxed),
                        Err(_) => f.fetch_add(1, Ordering::Relaxed),
                    };
                }
                k += 1;
                thread::sleep(
                    (start + Duration::from_millis(20 * k))
                        .saturating_duration_since(Instant::now()),
                );
            }
        });
        BackgroundSender {
            stop,
            ok,
            failed,
            handle: Some(handle),
        }
    }

    /// Stops and returns (frames sent, sends refused).
    fn stop(mut self) -> (u64, u64) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            h.join().expect("sender thread");
        }
        (
            self.ok.load(Ordering::Relaxed),
            self.failed.load(Ordering::Relaxed),
        )
    }
}

impl Drop for BackgroundSender {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn daemon_survives_its_interface_going_down_and_coming_back() {
    let bus = VcanIface::new("vcandmn2");
    let dir = TestDir::new("dmn-downup");
    let cfg_path = write_config(&dir, &Buses::one(bus.name()), |_| {});
    let cfg = load_config(&cfg_path);
    let mut d = GatewayDaemon::spawn(&cfg_path, &dir, false, &[bus.name()], &[]);
    let sender = BackgroundSender::start(bus.name(), Cycles::ins(&cfg));
    let before = counter(
        &d.wait_status("traffic before the outage", Duration::from_secs(10), |s| {
            counter(s, "ins_cycles") >= 25
        }),
        "frames_in",
    );
    bus.set_down();
    thread::sleep(Duration::from_millis(700));
    bus.set_up();
    let after = d.wait_status("traffic after the outage", Duration::from_secs(10), |s| {
        n(&s["driver"]["gaps"]) >= 1 && counter(s, "frames_in") > before + 500
    });
    assert!(d.is_running(), "the daemon exited on an interface outage");
    let (ok, refused) = sender.stop();
    // Let the last frames in flight arrive before stopping.
    d.wait_status(
        "every accepted frame counted",
        Duration::from_secs(10),
        |s| counter(s, "frames_in") >= ok,
    );
    let st = d.stop(STOP);
    let s = &st.status;
    report("down/up", s);
    // The daemon's log of the outage, for a suite run with --nocapture.
    eprintln!("down/up: daemon log:\n{}", st.stderr);
    let i = iface(s, bus.name());
    assert!(refused > 0, "the sender never saw the interface down");
    assert!(
        n(&i["outages"]) >= 1 && n(&i["recoveries"]) >= 1 && n(&i["gaps"]) >= 1,
        "{i:#}"
    );
    let gap = i["last_gap_seconds"].as_f64().expect("gap length");
    assert!((0.5..5.0).contains(&gap), "gap {gap} s for a 0.7 s outage");
    // ENETDOWN keeps the socket: nothing the kernel accepted after `up` is missed.
    assert_eq!(counter(s, "frames_in"), ok, "{s:#}");
    assert_eq!(frames_accounted(s), ok);
    assert!(counter(&after, "frames_in") > before);
    assert!(st.stderr.contains("interface failed"), "{}", st.stderr);
    assert!(
        st.stderr.contains("traffic resumed after an outage"),
        "{}",
        st.stderr
    );
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn daemon_reopens_an_interface_that_was_deleted_and_recreated() {
    recreate("vcandmn3", false);
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn daemon_reopens_an_interface_deleted_while_down() {
    // Down first: the daemon keeps its socket through ENETDOWN; the deletion then leaves that
    // socket unbound, and it must be replaced, not trusted, when the interface is back.
    recreate("vcandmn8", true);
}

fn recreate(name: &str, down_first: bool) {
    let bus = VcanIface::new(name);
    let dir = TestDir::new(name);
    let cfg_path = write_config(&dir, &Buses::one(name), |_| {});
    let cfg = load_config(&cfg_path);
    let mut d = GatewayDaemon::spawn(&cfg_path, &dir, false, &[name], &[]);
    let mut ins = Cycles::ins(&cfg);
    let mut tx = FrameSender::open(name);
    let first = send_cycles(&mut tx, &frames_for(&mut ins, 20, 1000.0));
    d.wait_status("traffic before", Duration::from_secs(10), |s| {
        counter(s, "frames_in") >= first
    });
    drop(tx);
    if down_first {
        bus.set_down();
        d.wait_status("the outage seen", Duration::from_secs(10), |s| {
            n(&iface(s, name)["outages"]) >= 1
        });
    }
    drop(bus);
    thread::sleep(Duration::from_millis(500));
    let bus = VcanIface::new(name);
    // The daemon rebinds within 200 ms of the interface being up; wait for its new socket.
    d.wait_status("a new socket", Duration::from_secs(10), |s| {
        n(&iface(s, name)["reopens"]) >= 1 && iface(s, name)["up"] == true
    });
    let mut tx = FrameSender::open(bus.name());
    let second = send_cycles(&mut tx, &frames_for(&mut ins, 20, 1001.0));
    d.wait_status("traffic after", Duration::from_secs(10), |s| {
        counter(s, "frames_in") >= first + second
    });
    let st = d.stop(STOP);
    let s = &st.status;
    report(name, s);
    assert_eq!(counter(s, "frames_in"), first + second, "{s:#}");
    let i = iface(s, name);
    assert_eq!(n(&i["reopens"]), 1, "{i:#}");
    assert!(n(&i["gaps"]) >= 1, "{i:#}");
    assert!(st.stderr.contains("interface reopened"), "{}", st.stderr);
}

fn cangen(iface: &str, args: &[&str]) {
    let out = run_with_timeout(
        Command::new("cangen").arg(iface).args(args),
        Duration::from_secs(60),
    );
    assert!(
        out.status.success(),
        "cangen {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn daemon_counts_garbage_and_error_frames_and_every_frame_is_accounted() {
    let bus = VcanIface::new("vcandmn4");
    let dir = TestDir::new("dmn-garbage");
    let cfg_path = write_config(&dir, &Buses::one(bus.name()), |_| {});
    let mut d = GatewayDaemon::spawn(&cfg_path, &dir, false, &[bus.name()], &[]);
    // Random standard and extended IDs, lengths and payloads; remote frames; FD frames.
    cangen(
        bus.name(),
        &["-g", "1", "-I", "r", "-L", "r", "-D", "r", "-n", "300"],
    );
    cangen(
        bus.name(),
        &[
            "-g", "1", "-e", "-I", "r", "-L", "r", "-D", "r", "-n", "200",
        ],
    );
    cangen(bus.name(), &["-g", "1", "-R", "-n", "50"]);
    cangen(bus.name(), &["-g", "1", "-f", "-L", "r", "-n", "50"]);
    // Error frames: CAN_ERR_FLAG in the ID (cansend takes an 8-digit 2xxxxxxx ID as one). vcan
    // carries them like any frame; receivers get them only with an error filter set.
    let mut tx = FrameSender::open(bus.name());
    for class in [0x04u32, 0x40, 0x80, 0x10, 0x20] {
        tx.send(&Frame::error(class, &[0; 8]).unwrap())
            .expect("send error frame");
        let out = run_with_timeout(
            Command::new("cansend").args([
                bus.name(),
                &format!("{:08X}#0000000000000000", 0x2000_0000 | class),
            ]),
            Duration::from_secs(10),
        );
        assert!(
            out.status.success(),
            "cansend: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let total = 300 + 200 + 50 + 50 + 10;
    let s = d.wait_status(
        "every frame counted or dropped",
        Duration::from_secs(15),
        |s| {
            counter(s, "frames_in")
                + n(&s["driver"]["socket_overflow_drops"])
                + n(&s["driver"]["rx_dropped"])
                >= total
        },
    );
    assert!(d.is_running(), "the daemon died on garbage");
    let st = d.stop(STOP);
    let s2 = &st.status;
    report("garbage", s2);
    let fin = counter(s2, "frames_in");
    let lost = n(&s2["driver"]["socket_overflow_drops"]) + n(&s2["driver"]["rx_dropped"]);
    assert_eq!(fin + lost, total, "received + dropped vs sent: {s2:#}");
    assert_eq!(frames_accounted(s2), fin, "{s2:#}");
    if lost == 0 {
        assert_eq!(counter(s2, "frames_error"), 10, "{s2:#}");
        assert_eq!(counter(s2, "frames_remote"), 50, "{s2:#}");
        assert_eq!(n(&iface(s2, bus.name())["fd_frames"]), 50);
        assert_eq!(n(&iface(s2, bus.name())["error_frames"]), 10);
    }
    assert!(counter(s2, "frames_unknown_id") > 300, "{s2:#}");
    assert!(counter(&s, "frames_in") <= fin);
    assert!(st.stderr.contains("CAN error frame"), "{}", st.stderr);
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn daemon_receives_on_two_buses() {
    let air = VcanIface::new("vcandmn5a");
    let insb = VcanIface::new("vcandmn5i");
    let dir = TestDir::new("dmn-twobus");
    let cfg_path = write_config(&dir, &Buses::split(air.name(), insb.name()), |_| {});
    let cfg = load_config(&cfg_path);
    let dump_ins = Candump::start(insb.name());
    let dump_air = Candump::start(air.name());
    let mut d = GatewayDaemon::spawn(&cfg_path, &dir, true, &[air.name(), insb.name()], &[]);
    // 3 s at 50 Hz: INS on its bus; air data at 50 Hz and the flux valve at 10 Hz on the other.
    // 20 flux-valve samples align the platform, and the gateway starts sending resets.
    let ins = frames_for(&mut Cycles::ins(&cfg), 150, 1000.0);
    let (mut adc_c, mut fv_c) = (Cycles::adc(&cfg), Cycles::flux_valve(&cfg));
    let adc: Vec<Vec<Frame>> = (0..150)
        .map(|k| {
            let t = 1000.0 + f64::from(k) * 0.02;
            let mut v = adc_c.frames(t);
            if k % 5 == 0 {
                v.extend(fv_c.frames(t));
            }
            v
        })
        .collect();
    let (ins_name, air_name) = (insb.name().to_string(), air.name().to_string());
    let t_ins = thread::spawn(move || send_cycles(&mut FrameSender::open(&ins_name), &ins));
    let t_air = thread::spawn(move || send_cycles(&mut FrameSender::open(&air_name), &adc));
    let (n_ins, n_air) = (t_ins.join().unwrap(), t_air.join().unwrap());
    d.wait_status("frames of both buses", Duration::from_secs(10), |s| {
        counter(s, "frames_in") >= n_ins + n_air
    });
    let st = d.stop(STOP);
    let (lines_ins, lines_air) = (dump_ins.stop(), dump_air.stop());
    let s = &st.status;
    report("two buses", s);
    assert_eq!(n(&iface(s, air.name())["frames_received"]), n_air, "{s:#}");
    assert_eq!(n(&iface(s, insb.name())["frames_received"]), n_ins, "{s:#}");
    assert_eq!(counter(s, "frames_in"), n_ins + n_air);
    assert_eq!(counter(s, "ins_cycles"), 150);
    assert_eq!(counter(s, "adc_samples"), 150);
    assert_eq!(counter(s, "fv_samples"), 30);
    // Reset commands went out, and their latency was measured.
    assert!(n(&s["engine"]["resets"]["sets_sent"]) >= 1, "{s:#}");
    assert!(n(&s["driver"]["command_latency"]["count"]) >= 1, "{s:#}");
    // Output only on the INS bus; the air-data bus carries only what the test sent.
    let sent = n(&s["driver"]["frames_sent"]);
    assert!(sent > 0);
    assert_eq!(n(&iface(s, insb.name())["frames_sent"]), sent);
    assert_eq!(lines_ins.len() as u64, n_ins + sent);
    assert_eq!(lines_air.len() as u64, n_air);
    let rec = std::fs::read_to_string(d_record(&dir)).expect("record");
    assert_eq!(
        rec.lines()
            .filter(|l| l.contains(&format!(" {} ", air.name())) && l.ends_with(" R"))
            .count() as u64,
        n_air
    );
    assert_eq!(
        rec.lines()
            .filter(|l| l.contains(&format!(" {} ", insb.name())) && l.ends_with(" T"))
            .count() as u64,
        sent
    );
}

/// Floods the daemon's interface with `total` frames from cangen at full speed; every frame
/// must be received or counted as dropped (SO_RXQ_OVFL / SO_MEMINFO, or rx_dropped).
fn flood(name: &str, total: u64, extra: &[&str]) {
    let bus = VcanIface::new(name);
    let dir = TestDir::new(name);
    let cfg_path = write_config(&dir, &Buses::one(bus.name()), |_| {});
    let mut d = GatewayDaemon::spawn(&cfg_path, &dir, false, &[bus.name()], extra);
    let granted = d
        .status()
        .map(|s| iface(&s, bus.name())["rcvbuf_bytes"].clone());
    eprintln!("{name}: receive buffer granted {granted:?}");
    let t0 = Instant::now();
    let count = total.to_string();
    cangen(
        bus.name(),
        &[
            "-g", "0", "-p", "10", "-I", "r", "-L", "8", "-D", "r", "-n", &count,
        ],
    );
    let flood_s = t0.elapsed().as_secs_f64();
    let s = d.wait_status("flood counted", Duration::from_secs(20), |s| {
        counter(s, "frames_in")
            + n(&s["driver"]["socket_overflow_drops"])
            + n(&s["driver"]["rx_dropped"])
            >= total
    });
    assert!(d.is_running());
    let st = d.stop(STOP);
    let s2 = &st.status;
    report(name, s2);
    let fin = counter(s2, "frames_in");
    let ovfl = n(&s2["driver"]["socket_overflow_drops"]);
    let rxd = n(&s2["driver"]["rx_dropped"]);
    eprintln!(
        "{name} {extra:?}: {total} frames in {flood_s:.2} s ({:.0} frames/s offered); received {fin}, socket drops {ovfl}, rx_dropped {rxd}",
        total as f64 / flood_s
    );
    assert_eq!(fin + ovfl + rxd, total, "{s2:#}");
    assert_eq!(frames_accounted(s2), fin);
    assert!(counter(&s, "frames_in") <= fin);
    if ovfl + rxd > 0 {
        assert!(
            st.stderr.contains("frames dropped"),
            "drops not logged:\n{}",
            st.stderr
        );
    }
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn daemon_accounts_for_every_frame_of_a_flood_into_a_tiny_socket_buffer() {
    // The kernel doubles SO_RCVBUF and raises it to its minimum: a few frames' room, so the
    // flood overflows the queue and the drop count is exercised.
    flood("vcandmn6", 20_000, &["--rcvbuf", "4096"]);
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn daemon_accounts_for_every_frame_of_a_flood_with_its_default_buffer() {
    flood("vcandmn7", 50_000, &[]);
}

#[test]
fn run_refuses_a_bad_config_naming_file_key_and_reason() {
    let dir = TestDir::new("dmn-badcfg");
    let cfg = write_config(&dir, &Buses::one("vcan0"), |t| {
        t["bus"]["rx"] = toml::Value::Array(vec![]);
    });
    let out = run_with_timeout(
        Command::new(common::daemon::ADINS)
            .args(["run", "--config"])
            .arg(&cfg),
        Duration::from_secs(30),
    );
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    let text = std::fs::read_to_string(&cfg).unwrap();
    let line = text.lines().position(|l| l.starts_with("rx = ")).unwrap() + 1;
    assert!(
        err.contains(&format!(
            "{}:{line}: key `bus.rx`: needs at least one interface",
            cfg.display()
        )),
        "{err}"
    );
}

#[test]
fn run_refuses_an_interface_that_does_not_exist() {
    let out = run_with_timeout(
        Command::new(common::daemon::ADINS)
            .args(["run", "--config"])
            .arg(common::daemon::repo("config/gateway.toml"))
            .args(["--iface", "adinsnosuch0", "--tx", "adinsnosuch0"]),
        Duration::from_secs(30),
    );
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cannot open CAN interface adinsnosuch0")
            && (err.contains("no interface of that name") || err.contains("has no SocketCAN"))
            && err.contains("vcan-scripts/"),
        "{err}"
    );
    let out = run_with_timeout(
        Command::new(common::daemon::ADINS).args(["run", "--iface", "a/b"]),
        Duration::from_secs(30),
    );
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("\"a/b\""));
}

/// logrotate's way: the record file is moved away, SIGHUP, and the daemon records on into a new
/// file by the old name — without stopping, losing nothing.
#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn sighup_reopens_the_record_file() {
    let bus = VcanIface::new("vcandmnhup");
    let dir = TestDir::new("dmn-hup");
    let cfg_path = write_config(&dir, &Buses::one(bus.name()), |_| {});
    let cfg = load_config(&cfg_path);
    let mut ins = Cycles::ins(&cfg);
    let first = frames_for(&mut ins, 50, 1000.0);
    let second = frames_for(&mut ins, 50, 1001.0);
    let mut d = GatewayDaemon::spawn(&cfg_path, &dir, true, &[bus.name()], &[]);
    let mut tx = FrameSender::open(bus.name());
    let n1 = send_cycles(&mut tx, &first);
    d.wait_status("the first frames", Duration::from_secs(10), |s| {
        counter(s, "frames_in") >= n1
    });
    let rotated = dir.join("record.log.1");
    std::fs::rename(d_record(&dir), &rotated).unwrap();
    d.signal(libc::SIGHUP);
    d.wait_status("the reopen", Duration::from_secs(10), |s| {
        n(&s["driver"]["record_reopens"]) == 1
    });
    let n2 = send_cycles(&mut tx, &second);
    d.wait_status("the second frames", Duration::from_secs(10), |s| {
        counter(s, "frames_in") >= n1 + n2
    });
    assert!(d.is_running(), "SIGHUP stopped the daemon");
    let st = d.stop(STOP);
    let rx = |p: &std::path::Path| {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .filter(|l| l.ends_with(" R"))
            .count() as u64
    };
    assert_eq!(rx(&rotated), n1, "received frames before the rotation");
    assert_eq!(rx(&d_record(&dir)), n2, "received frames after it");
    assert_eq!(n(&st.status["driver"]["record_errors"]), 0);
    assert!(st.stderr.contains("record file reopened"), "{}", st.stderr);
}

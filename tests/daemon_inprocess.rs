//! The gateway daemon (and the rig's driver) in-process on a fake bus
//! (`adins::driver::fake`): outages, reopens, drop accounting, the record's reopen, the final
//! status, late frames, two buses and a full transmit queue, on the real `serve` with the real
//! engine, without CAN in the kernel. tokio's clock is paused, so the bus's clock and the
//! daemon's timers run on one virtual time: a test of 300 s takes milliseconds, the same way
//! every time. The vcan suite (tests/vcan_*.rs) checks the same against the kernel.

mod common;

use adins::can::frame::{CanId, Frame};
use adins::driver::control::Control;
use adins::driver::daemon::{self, Daemon, DaemonSummary, ServeOptions};
use adins::driver::fake::FakeBus;
use adins::driver::link::{Link, LinkStats};
use adins::driver::rig::{self as rig_driver, RigBuses, RigDrive, RigLinks};
use adins::engine::config::GatewayConfig;
use adins::engine::{Engine, Phase};
use adins::rig::{Rig, RigOptions};
use adins::sim::scenario_file;
use adins::wire::PerSensor;
use adins::wire::Sensor;
use common::fake::{rx_and_tx, serve_options};
use common::root;
use std::collections::BTreeMap;
use std::future::Future;
use std::path::{Path, PathBuf};
use tokio::sync::mpsc;

fn config() -> GatewayConfig {
    GatewayConfig::load(&root().join("config/gateway.toml")).expect("config/gateway.toml")
}

/// A fresh directory for one test's files.
fn dir(test: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("daemon_inprocess")
        .join(test);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A frame no configured message has: the engine counts it, nothing more.
fn other(n: u8) -> Frame {
    Frame::classic(CanId::Standard(0x100), &[n, 0, 0]).unwrap()
}

/// GW_STATUS, the engine's status frame, from the configured catalog.
fn gw_status_id() -> CanId {
    let cfg = config();
    let m = cfg.catalog.message("GW_STATUS").unwrap();
    cfg.catalog.get(m).unwrap().id
}

/// The status frame's heartbeat (GWST_HEARTBEAT, bits 16..24).
fn heartbeat(f: &Frame) -> u8 {
    f.data()[2]
}

/// Runs the daemon on `links` while `script` plays the other nodes and the operator (with the
/// control channel); the daemon stops when the script sends `Control::Stop`, or else when it
/// returns. Gives the final status and what the script returned.
async fn run_daemon<T, F: Future<Output = T>>(
    links: Vec<Link>,
    o: ServeOptions,
    script: impl FnOnce(mpsc::Sender<Control>) -> F,
) -> (DaemonSummary, T) {
    let engine = Engine::new(config());
    let d = Daemon::with_links(engine, links, &o).unwrap();
    let (tx, rx) = mpsc::channel(4);
    let ctl = tx.clone();
    let (summary, out) = tokio::join!(daemon::serve(d, rx), async move {
        let out = script(ctl).await;
        // Already stopped by the script, or stopped now.
        let _ = tx.send(Control::Stop("end of the script")).await;
        out
    });
    (summary.unwrap(), out)
}

fn iface<'a>(s: &'a DaemonSummary, name: &str) -> &'a LinkStats {
    s.status
        .driver
        .interfaces
        .iter()
        .find(|l| l.name == name)
        .unwrap()
}

fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
}

/// Received (` R`) and sent (` T`) lines of a record file.
fn record_lines(p: &Path) -> (usize, usize) {
    let text = std::fs::read_to_string(p).unwrap();
    let rx = text.lines().filter(|l| l.ends_with(" R")).count();
    let tx = text.lines().filter(|l| l.ends_with(" T")).count();
    assert_eq!(rx + tx, text.lines().count(), "{text}");
    (rx, tx)
}

#[tokio::test(start_paused = true)]
async fn an_rx_interface_down_and_up_again_is_one_outage_one_recovery_and_one_gap() {
    let bus = &FakeBus::new();
    let links = rx_and_tx(bus);
    let t0 = bus.now();
    let (s, ()) = run_daemon(links, serve_options(), move |_ctl| async move {
        for k in 1..=10 {
            bus.sleep_until(t0 + 0.1 * f64::from(k)).await;
            bus.inject("can0", &other(k as u8));
        }
        bus.sleep_until(t0 + 1.05).await;
        bus.set_up("can0", false);
        bus.sleep_until(t0 + 2.0).await;
        // Down: the frame reaches no socket.
        assert_eq!(bus.inject("can0", &other(99)), 0);
        bus.sleep_until(t0 + 3.0).await;
        bus.set_up("can0", true);
        bus.sleep_until(t0 + 3.5).await;
        bus.inject("can0", &other(11));
        bus.sleep_until(t0 + 3.6).await;
        bus.inject("can0", &other(12));
        bus.sleep_until(t0 + 4.0).await;
    })
    .await;
    let l = iface(&s, "can0");
    let c = &l.counters;
    assert_eq!(c.frames_received, 12);
    assert_eq!((c.outages, c.recoveries, c.reopens), (1, 1, 0));
    assert_eq!(c.gaps, 1);
    // From the last frame before the failure (1.0) to the first after it (3.5).
    assert!((c.gap_seconds - 2.5).abs() < 1e-5, "{}", c.gap_seconds);
    assert_eq!(l.last_gap_seconds, Some(c.gap_seconds));
    assert_eq!(c.silences, 0);
    assert!(l.open && l.up);
    // ENETDOWN keeps the socket: no new one.
    assert_eq!(bus.sockets_opened("can0"), 1);
    assert_eq!(s.status.engine.counters.frames_in, 12);
    assert_eq!(s.status.driver.totals.outages, 1);
}

#[tokio::test(start_paused = true)]
async fn an_interface_deleted_and_re_created_gets_a_new_socket_counted_as_a_reopen() {
    let bus = &FakeBus::new();
    let links = rx_and_tx(bus);
    let t0 = bus.now();
    let (s, ()) = run_daemon(links, serve_options(), move |_ctl| async move {
        for k in 1..=10 {
            bus.sleep_until(t0 + 0.1 * f64::from(k)).await;
            bus.inject("can0", &other(k as u8));
        }
        bus.sleep_until(t0 + 1.05).await;
        bus.delete("can0");
        bus.sleep_until(t0 + 2.0).await;
        bus.add("can0");
        bus.sleep_until(t0 + 2.5).await;
        // The reopen check (every 200 ms) has a socket on the new interface by now.
        assert_eq!(bus.inject("can0", &other(11)), 1);
        bus.sleep_until(t0 + 3.0).await;
    })
    .await;
    let l = iface(&s, "can0");
    let c = &l.counters;
    assert_eq!(c.frames_received, 11);
    assert_eq!((c.outages, c.recoveries, c.reopens), (1, 1, 1));
    assert_eq!(c.gaps, 1);
    assert!((c.gap_seconds - 1.5).abs() < 1e-5, "{}", c.gap_seconds);
    assert!(l.open && l.up);
    assert_eq!(bus.sockets_opened("can0"), 2);
    assert_eq!(s.status.driver.totals.reopens, 1);
}

#[tokio::test(start_paused = true)]
async fn socket_overflow_and_rx_dropped_are_counted_in_the_status() {
    let dir = dir("overflow");
    let status = dir.join("status.json");
    let bus = &FakeBus::new();
    let links = rx_and_tx(bus);
    let t0 = bus.now();
    let o = ServeOptions {
        status_json: Some(status.clone()),
        ..serve_options()
    };
    let status = &status;
    let (s, ()) = run_daemon(links, o, move |_ctl| async move {
        bus.set_rx_capacity("can0", 4);
        bus.sleep_until(t0 + 0.1).await;
        // Ten frames before the daemon reads any: four fit in the queue, six are dropped.
        for k in 0..10 {
            bus.inject("can0", &other(k));
        }
        bus.sleep_until(t0 + 0.5).await;
        // The next frame carries the count (SO_RXQ_OVFL).
        bus.inject("can0", &other(10));
        bus.sleep_until(t0 + 1.5).await;
        let j = read_json(status);
        assert_eq!(j["driver"]["socket_overflow_drops"], 6, "{j:#}");
        assert_eq!(j["driver"]["interfaces"][0]["socket_overflow_drops"], 6);
        // Drops with no frame after them are read with the socket's drop count (SO_MEMINFO)
        // at the next status; the interface's rx_dropped likewise.
        bus.overflow("can0", 3);
        bus.add_rx_dropped("can0", 4);
        bus.sleep_until(t0 + 2.5).await;
        let j = read_json(status);
        assert_eq!(j["driver"]["socket_overflow_drops"], 9, "{j:#}");
        assert_eq!(j["driver"]["rx_dropped"], 4);
    })
    .await;
    let c = &iface(&s, "can0").counters;
    assert_eq!(c.frames_received, 5);
    assert_eq!(c.socket_overflow_drops, 9);
    assert_eq!(c.rx_dropped, 4);
    assert_eq!(s.status.driver.totals.socket_overflow_drops, 9);
}

#[tokio::test(start_paused = true)]
async fn control_reopen_moves_the_record_to_a_new_file_after_a_rename() {
    let dir = dir("reopen");
    let record = dir.join("gw.log");
    let rotated = dir.join("gw.log.1");
    let bus = &FakeBus::new();
    let links = rx_and_tx(bus);
    let t0 = bus.now();
    let o = ServeOptions {
        record: Some(record.clone()),
        ..serve_options()
    };
    let (record_, rotated_) = (&record, &rotated);
    let (s, ()) = run_daemon(links, o, move |ctl| async move {
        for k in 1..=5 {
            bus.sleep_until(t0 + 0.1 * f64::from(k)).await;
            bus.inject("can0", &other(k));
        }
        bus.sleep_until(t0 + 0.8).await;
        // logrotate: rename, then SIGHUP.
        std::fs::rename(record_, rotated_).unwrap();
        ctl.send(Control::Reopen).await.unwrap();
        for k in 0..3 {
            bus.sleep_until(t0 + 1.5 + 0.1 * f64::from(k)).await;
            bus.inject("can0", &other(10 + k));
        }
        bus.sleep_until(t0 + 2.5).await;
        ctl.send(Control::Stop("test")).await.unwrap();
    })
    .await;
    assert_eq!(s.status.driver.record_reopens, 1);
    assert_eq!(s.status.driver.record_errors, 0);
    // Before the reopen: five frames in, the status the daemon started with out.
    assert_eq!(record_lines(&rotated), (5, 1));
    // After it: three in; the statuses at 1 s and 2 s and the final one out.
    assert_eq!(record_lines(&record), (3, 3));
}

#[tokio::test(start_paused = true)]
async fn stop_writes_the_final_status_and_ends_the_bus_with_the_final_gw_status() {
    let dir = dir("stop");
    let status = dir.join("status.json");
    let cfg = config();
    let scenario = scenario_file::load(&root().join("config/scenarios/short.toml")).unwrap();
    let mut rig = Rig::new(&cfg, &scenario, RigOptions::default());
    let bus = &FakeBus::new();
    bus.add("can0");
    let t0 = bus.now();
    let links = vec![bus.link("can0", true, true).unwrap()];
    let o = ServeOptions {
        status_json: Some(status.clone()),
        ..serve_options()
    };
    let (s, injected) = run_daemon(links, o, move |ctl| async move {
        let n = fly(bus, &mut rig, t0, 6.0, |_| "can0", "can0").await;
        ctl.send(Control::Stop("test")).await.unwrap();
        n.values().sum::<u64>()
    })
    .await;
    let st = &s.status;
    assert!(st.driver.final_status);
    assert_eq!(st.engine.counters.frames_in, injected);
    assert_eq!(st.engine.counters.frames_accounted(), injected);
    assert!(st.engine.counters.samples[Sensor::Ins] > 0);
    assert_ne!(st.engine.phase, Phase::Init);
    // The file is the final status, the same the daemon returned.
    let j = read_json(&status);
    assert_eq!(j["driver"]["final_status"], true);
    assert_eq!(j["driver"]["status_seq"], st.driver.status_seq);
    assert_eq!(j["engine"], serde_json::to_value(&st.engine).unwrap());
    // Every frame the engine sent is on the bus, the final status frame last.
    let sent = bus.sent("can0");
    assert_eq!(sent.len() as u64, st.engine.counters.frames_out);
    assert_eq!(st.driver.totals.frames_sent, st.engine.counters.frames_out);
    let (_, last) = sent.last().unwrap();
    let gw_status = gw_status_id();
    assert_eq!(last.id(), gw_status);
    let statuses = sent.iter().filter(|(_, f)| f.id() == gw_status).count();
    assert_eq!(u64::from(heartbeat(last)), statuses as u64 % 256);
}

#[tokio::test(start_paused = true)]
async fn a_frame_stamped_before_a_timer_already_handled_is_counted_late() {
    let bus = &FakeBus::new();
    let links = rx_and_tx(bus);
    let t0 = bus.now();
    let (s, ()) = run_daemon(links, serve_options(), move |_ctl| async move {
        // The status timer at t0 + 1 is handled at t0 + 1 + grace, up to t0 + 1.
        bus.sleep_until(t0 + 1.2).await;
        bus.inject_stamped("can0", &other(1), Some(t0 + 0.9)); // late
        bus.inject_stamped("can0", &other(2), Some(t0 + 1.1)); // after the timer: in order
        bus.sleep_until(t0 + 2.5).await;
        bus.inject_stamped("can0", &other(3), Some(t0 + 1.5)); // late (timers done to t0 + 2)
        // Unstamped: stamped with the read time instead, so never late.
        bus.inject_stamped("can0", &other(4), None);
        bus.sleep_until(t0 + 3.0).await;
    })
    .await;
    assert_eq!(s.status.driver.late_frames, 2);
    assert_eq!(s.status.driver.totals.timestamp_fallbacks, 1);
    assert_eq!(s.status.engine.counters.frames_in, 4);
}

#[tokio::test(start_paused = true)]
async fn two_buses_feed_one_engine_and_only_the_tx_bus_carries_its_frames() {
    let cfg = config();
    let commands = Engine::new(cfg.clone()).command_ids();
    let scenario = scenario_file::load(&root().join("config/scenarios/short.toml")).unwrap();
    let mut rig = Rig::new(&cfg, &scenario, RigOptions::default());
    let bus = &FakeBus::new();
    bus.add("air");
    bus.add("ins");
    let t0 = bus.now();
    // Air data and flux valve on one bus, the INS (and the gateway's frames) on the other.
    let on = |d: Sensor| match d {
        Sensor::Ins => "ins",
        Sensor::Adc | Sensor::FluxValve => "air",
    };
    let links = vec![
        bus.link("air", true, false).unwrap(),
        bus.link("ins", true, true).unwrap(),
    ];
    let (s, (injected, resets_applied)) =
        run_daemon(links, serve_options(), move |_ctl| async move {
            let n = fly(bus, &mut rig, t0, 15.0, on, "ins").await;
            (n, rig.summary().resets_applied)
        })
        .await;
    let c = &s.status.engine.counters;
    assert!(Sensor::ALL.iter().all(|&s| c.samples[s] > 0), "{c:?}");
    assert_eq!(iface(&s, "air").counters.frames_received, injected["air"]);
    assert_eq!(iface(&s, "ins").counters.frames_received, injected["ins"]);
    assert_eq!(c.frames_in, injected["air"] + injected["ins"]);
    let sources = &s.status.driver.sources;
    assert!(sources.values().all(|a| a.last_rx.is_some()));
    // Everything the engine sent went out on the INS bus, reset commands among it.
    assert!(bus.sent("air").is_empty());
    let sent = bus.sent("ins");
    assert_eq!(sent.len() as u64, c.frames_out);
    assert_eq!(iface(&s, "ins").counters.frames_sent, c.frames_out);
    assert_eq!(iface(&s, "air").counters.frames_sent, 0);
    assert!(sent.iter().any(|(_, f)| commands.contains(&f.id())));
    assert!(resets_applied > 0, "the loop closed over the buses");
}

#[tokio::test(start_paused = true)]
async fn a_full_tx_queue_holds_256_frames_drops_the_rest_and_sends_them_in_order() {
    let dir = dir("tx_full");
    let status = dir.join("status.json");
    let bus = &FakeBus::new();
    let links = rx_and_tx(bus);
    let t0 = bus.now();
    let o = ServeOptions {
        status_json: Some(status.clone()),
        ..serve_options()
    };
    bus.set_tx_room("can1", Some(0));
    let status = &status;
    let (s, ()) = run_daemon(links, o, move |_ctl| async move {
        // A status frame at start and every second after: 300 by t0 + 299.05.
        bus.sleep_until(t0 + 300.5).await;
        assert!(bus.sent("can1").is_empty());
        let j = read_json(status);
        assert_eq!(j["driver"]["send_dropped"], 300 - 256, "{j:#}");
        assert_eq!(j["driver"]["frames_sent"], 0);
        bus.set_tx_room("can1", None);
        bus.sleep_until(t0 + 301.5).await;
    })
    .await;
    let c = &s.status.driver.totals;
    // Statuses 0..=300 by the time the queue drained: 256 held, 45 dropped; then 301 and the
    // final one.
    assert_eq!(c.send_dropped, 45);
    assert_eq!(c.frames_sent, 256 + 2);
    assert_eq!(c.send_errors, 0);
    // The first send, one retry per engine wake-up (300) and per 200 ms check (0.2 … 300.4 s).
    assert_eq!(c.send_busy, 1 + 300 + 1502);
    let sent = bus.sent("can1");
    assert_eq!(sent.len(), 258);
    let gw_status = gw_status_id();
    assert!(sent.iter().all(|(_, f)| f.id() == gw_status));
    // In order: heartbeats 1..=256 as the engine made them, then 302 and 303 (mod 256).
    let beats: Vec<u8> = sent.iter().map(|(_, f)| heartbeat(f)).collect();
    let want: Vec<u8> = (1..=256u32)
        .chain([302, 303])
        .map(|h| (h % 256) as u8)
        .collect();
    assert_eq!(beats, want);
    // Held frames went out when the queue drained, at the next 200 ms check.
    assert!(
        sent[..256]
            .iter()
            .all(|(t, _)| *t > t0 + 300.5 && *t < t0 + 300.7)
    );
}

#[tokio::test(start_paused = true)]
async fn the_rig_counts_sends_to_a_downed_bus_and_goes_on_when_it_is_back() {
    let cfg = config();
    let scenario = scenario_file::load(&root().join("config/scenarios/short.toml")).unwrap();
    let mut rig = Rig::new(&cfg, &scenario, RigOptions::default());
    let bus = &FakeBus::new();
    bus.add("can0");
    let t0 = bus.now();
    let links = RigLinks {
        devices: vec![bus.link("can0", false, true).unwrap()],
        commands: bus.link("can0", true, false).unwrap(),
    };
    let buses = RigBuses {
        devices: PerSensor::from_fn(|_| "can0".into()),
        commands: "can0".into(),
    };
    let drive = RigDrive {
        speed: 1.0,
        duration: Some(3.0),
        linger: 0.5,
    };
    let (_ctl, control) = mpsc::channel(4);
    let (n, ()) = tokio::join!(
        rig_driver::serve_links(&mut rig, links, &buses, &drive, control),
        async {
            // Between frames (they are due on whole milliseconds).
            bus.sleep_until(t0 + 1.0005).await;
            bus.set_up("can0", false);
            bus.sleep_until(t0 + 1.5005).await;
            bus.set_up("can0", true);
        }
    );
    let n = n.unwrap();
    let sent = bus.sent("can0");
    assert!(n.send_errors > 0, "{n:?}");
    assert_eq!(n.frames_sent["can0"], sent.len() as u64);
    assert!(
        sent.iter()
            .all(|(t, _)| *t < t0 + 1.0005 || *t > t0 + 1.5005)
    );
    assert!(
        sent.iter().any(|(t, _)| *t > t0 + 2.0),
        "sending again after up"
    );
    // The commands socket hears the devices' frames (another socket on the bus); the outage
    // cost it one failed read.
    assert_eq!(n.frames_received, sent.len() as u64);
    assert_eq!(n.receive_errors, 1);
    assert!(!n.stopped);
    assert!(n.virtual_s >= 3.0);
}

/// Plays the rig's devices on the bus from `t0` for `secs` of virtual time, each frame at
/// t0 + its time on its device's bus (`on`); the gateway's frames on `tx` go to the rig as its
/// INS hears them. Returns the frames injected per bus.
async fn fly(
    bus: &FakeBus,
    rig: &mut Rig,
    t0: f64,
    secs: f64,
    on: impl Fn(Sensor) -> &'static str,
    tx: &str,
) -> BTreeMap<&'static str, u64> {
    let mut n = BTreeMap::new();
    let mut heard = 0;
    while rig.t() < secs {
        while let Some((t, dev, f)) = rig.poll_transmit_device() {
            bus.sleep_until(t0 + t).await;
            bus.inject(on(dev), &f);
            *n.entry(on(dev)).or_default() += 1;
        }
        let sent = bus.sent(tx);
        for (_, f) in &sent[heard..] {
            rig.on_frame(f);
        }
        heard = sent.len();
        if !rig.step() {
            break;
        }
    }
    n
}

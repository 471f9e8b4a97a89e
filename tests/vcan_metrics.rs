//! `adins run --metrics`: the Prometheus endpoint of a running daemon, scraped with a plain
//! HTTP GET over TCP, against the status JSON of the same snapshot (`status_seq`); and bus
//! health: error frames injected on vcan (raw socket and `cansend`) counted by class in the
//! status JSON and the metrics, the controller state they announce followed, and `adins decode`
//! naming them in a candump log of the same bus.
//!
//! vcan carries frames with CAN_ERR_FLAG like any other (it cannot make real bus errors), so
//! the error frames here are the ones a controller driver would send, built by hand.
//!
//! The vcan tests are ignored in a plain `cargo test` and run by `vcan-scripts/run-vcan-suite`
//! (`ADINS_VCAN_FILTER=metrics` runs only these). The plain test checks that a bad `--metrics`
//! address is refused before anything opens.

mod common;

use adins::can::error_frame::{
    CAN_ERR_ACK, CAN_ERR_BUSERROR, CAN_ERR_BUSOFF, CAN_ERR_CNT, CAN_ERR_CRTL,
    CAN_ERR_CRTL_TX_PASSIVE, CAN_ERR_CRTL_TX_WARNING, CAN_ERR_PROT, CAN_ERR_RESTARTED,
};
use adins::can::frame::Frame;
use adins::driver::metrics::parse::Scrape;
use common::daemon::{
    ADINS, Buses, Cycles, FrameSender, GatewayDaemon, TestDir, counter, iface, load_config, n,
    write_config,
};
use common::vcan::{
    Background, VcanIface, can_receivers, run_with_timeout, wait_for_can_receivers,
};
use serde_json::Value;
use std::io::{Read as _, Write as _};
use std::net::{SocketAddr, TcpStream};
use std::process::{Command, Stdio};
use std::thread;
use std::time::{Duration, Instant};

const STOP: Duration = Duration::from_secs(15);

/// A loopback port nobody listens on now (the daemon binds it a moment later).
fn free_addr() -> SocketAddr {
    let l = std::net::TcpListener::bind("127.0.0.1:0").expect("bind loopback");
    l.local_addr().unwrap()
}

/// `GET /metrics` as any scraper sends it; the status code and the body.
fn get(addr: SocketAddr, path: &str) -> (u16, String) {
    let mut s = TcpStream::connect(addr).unwrap_or_else(|e| panic!("connect {addr}: {e}"));
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\nAccept: text/plain\r\n\r\n"
    )
    .unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).expect("read response");
    let text = String::from_utf8(raw).expect("UTF-8 response");
    let (head, body) = text.split_once("\r\n\r\n").expect("response head");
    let code = head
        .split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or_else(|| panic!("status line: {head}"));
    (code, body.to_string())
}

fn scrape(addr: SocketAddr) -> Scrape {
    let (code, body) = get(addr, "/metrics");
    assert_eq!(code, 200, "{body}");
    Scrape::parse(&body).unwrap_or_else(|e| panic!("{e}\n{body}"))
}

/// A scrape and the status JSON of the same snapshot: status JSON, scrape, status JSON again,
/// until all three carry one `status_seq` (the daemon writes the file and publishes the
/// metrics together, once a second).
fn same_snapshot(d: &GatewayDaemon, addr: SocketAddr) -> (Value, Scrape) {
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let a = d.status();
        let s = scrape(addr);
        let b = d.status();
        if let (Some(a), Some(b)) = (a, b) {
            let seq = n(&a["driver"]["status_seq"]);
            if seq == n(&b["driver"]["status_seq"])
                && s.get("adins_status_seq", &[]) == Some(seq as f64)
            {
                return (a, s);
            }
        }
        assert!(Instant::now() < deadline, "no scrape matched a status JSON");
        thread::sleep(Duration::from_millis(100));
    }
}

fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

/// The value of `name{labels}` equals the JSON number `want` (a JSON null, an unknown or NaN
/// value, is a missing sample or NaN).
fn check(s: &Scrape, name: &str, labels: &[(&str, &str)], want: &Value) {
    if want.is_null() {
        let got = s.get(name, labels);
        assert!(
            got.is_none_or(f64::is_nan),
            "{name}{labels:?}: {got:?} vs JSON null"
        );
        return;
    }
    let want = want
        .as_f64()
        .unwrap_or_else(|| panic!("{name}{labels:?}: JSON has {want}"));
    let got = s
        .get(name, labels)
        .unwrap_or_else(|| panic!("{name}{labels:?} missing"));
    assert!(close(got, want), "{name}{labels:?}: {got} vs JSON {want}");
}

/// Every u64 field of the JSON object `obj` but `gauges` against
/// `PREFIX_<field>_total{labels}`.
fn check_counters(
    s: &Scrape,
    prefix: &str,
    labels: &[(&str, &str)],
    obj: &Value,
    gauges: &[&str],
) -> usize {
    let mut k = 0;
    for (field, v) in obj.as_object().expect("object") {
        if v.is_u64() && !gauges.contains(&field.as_str()) {
            check(s, &format!("{prefix}_{field}_total"), labels, v);
            k += 1;
        }
    }
    k
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn metrics_endpoint_serves_the_values_of_the_status_json() {
    let bus = VcanIface::new("vcanmet1");
    let dir = TestDir::new("met-endpoint");
    let cfg_path = write_config(&dir, &Buses::one(bus.name()), |_| {});
    let cfg = load_config(&cfg_path);
    let (mut ins, mut adc, mut fv) = (
        Cycles::ins(&cfg),
        Cycles::adc(&cfg),
        Cycles::flux_valve(&cfg),
    );
    let addr = free_addr();
    let mut d = GatewayDaemon::spawn(
        &cfg_path,
        &dir,
        false,
        &[bus.name()],
        &["--metrics", &addr.to_string()],
    );
    // Wrong paths are not served; the endpoint answers from the first snapshot on.
    assert_eq!(get(addr, "/").0, 404);
    assert_eq!(get(addr, "/status.json").0, 404);
    // 4 s of a rig at 50 Hz (flux valve at 10 Hz): enough to align and send resets.
    let mut tx = FrameSender::open(bus.name());
    let start = Instant::now();
    let mut sent = 0u64;
    for k in 0..200u32 {
        let t = 1000.0 + f64::from(k) * 0.02;
        let mut frames = ins.frames(t);
        frames.extend(adc.frames(t));
        if k % 5 == 0 {
            frames.extend(fv.frames(t));
        }
        for f in &frames {
            tx.send(f).expect("send");
            sent += 1;
        }
        let due = start + Duration::from_millis(20 * (u64::from(k) + 1));
        thread::sleep(due.saturating_duration_since(Instant::now()));
    }
    d.wait_status("every frame counted", Duration::from_secs(15), |s| {
        counter(s, "frames_in") + n(&s["driver"]["socket_overflow_drops"]) >= sent
    });
    // Now quiet: a snapshot the scrape and the file agree on.
    let (j, s) = same_snapshot(&d, addr);
    let (e, dr) = (&j["engine"], &j["driver"]);
    assert!(counter(&j, "ins_cycles") > 0, "{j:#}");
    let k = check_counters(&s, "adins_engine", &[], &e["counters"], &[]);
    assert!(k >= 20, "only {k} engine counters");
    check_counters(&s, "adins_resets", &[], &e["resets"], &[]);
    assert!(n(&e["resets"]["sets_sent"]) > 0, "no reset sent: {j:#}");
    let name = bus.name();
    let l = [("iface", name)];
    let i = iface(&j, name);
    assert!(check_counters(&s, "adins_link", &l, i, &["rcvbuf_bytes"]) >= 15);
    check(&s, "adins_link_rcvbuf_bytes", &l, &i["rcvbuf_bytes"]);
    let bus_gauges = ["tx_error_counter", "rx_error_counter"];
    assert!(check_counters(&s, "adins_bus", &l, &i["bus"], &bus_gauges) >= 14);
    check(&s, "adins_link_gap_seconds_total", &l, &i["gap_seconds"]);
    check(&s, "adins_link_up", &l, &Value::from(1.0));
    check(&s, "adins_bus_state", &l, &Value::from(0.0));
    check(&s, "adins_status_time_seconds", &[], &dr["taken_at"]);
    check(&s, "adins_uptime_seconds", &[], &dr["uptime_s"]);
    check(&s, "adins_late_frames_total", &[], &dr["late_frames"]);
    check(&s, "adins_filter_updates_total", &[], &e["updates"]);
    // Phase, as a value and as the one 1 among the phase gauges.
    let phase = e["phase"].as_str().expect("phase name");
    assert_eq!(
        s.get("adins_phase_state", &[("phase", phase)]),
        Some(1.0),
        "phase {phase}"
    );
    assert_eq!(
        s.all("adins_phase_state")
            .iter()
            .map(|x| x.value)
            .sum::<f64>(),
        1.0
    );
    // Source health and ages on the receive clock.
    for (src, ok) in [
        ("ins", "ins_ok"),
        ("adc", "adc_ok"),
        ("flux_valve", "fv_ok"),
    ] {
        let want = if e["health"][ok].as_bool().unwrap() {
            1.0
        } else {
            0.0
        };
        assert_eq!(s.get("adins_source_ok", &[("source", src)]), Some(want));
        let a = &dr["sources"][src];
        check(
            &s,
            "adins_source_age_seconds",
            &[("source", src)],
            &a["age_s"],
        );
        check(
            &s,
            "adins_source_last_receive_time_seconds",
            &[("source", src)],
            &a["last_rx"],
        );
    }
    // σ of the solution.
    let sol = &e["solution"];
    assert!(sol.is_object(), "no solution: {j:#}");
    check(
        &s,
        "adins_sigma_position_meters",
        &[("axis", "horizontal")],
        &sol["sigma_horizontal_m"],
    );
    check(
        &s,
        "adins_sigma_velocity_meters_per_second",
        &[],
        &sol["sigma_velocity_mps"],
    );
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        check(
            &s,
            "adins_sigma_drift_degrees_per_hour",
            &[("axis", axis)],
            &sol["sigma_drift_deg_h"][k],
        );
    }
    // The last fusion of each measurement.
    let fusion = e["fusion"].as_object().expect("fusion");
    assert!(!fusion.is_empty(), "{j:#}");
    for (m, f) in fusion {
        let m = [("measurement", m.as_str())];
        check(&s, "adins_fusion_innovation", &m, &f["innovation"]);
        check(&s, "adins_fusion_test_ratio", &m, &f["test_ratio"]);
    }
    // Latency: the histogram's count is the status JSON's, its buckets cumulative up to it.
    let count = n(&dr["latency"]["count"]);
    assert!(count > 0, "{j:#}");
    assert_eq!(
        s.get("adins_reaction_latency_seconds_count", &[]),
        Some(count as f64)
    );
    let buckets = s.all("adins_reaction_latency_seconds_bucket");
    assert!(buckets.windows(2).all(|w| w[0].value <= w[1].value));
    assert_eq!(
        s.get("adins_reaction_latency_seconds_bucket", &[("le", "+Inf")]),
        Some(count as f64)
    );
    let p99 = dr["latency"]["p99_us"].as_f64().unwrap() / 1e6;
    check(
        &s,
        "adins_latency_seconds",
        &[("histogram", "reaction"), ("stat", "p99")],
        &Value::from(p99),
    );
    let st = d.stop(STOP);
    assert!(
        st.stderr.contains(&format!("http://{addr}/metrics")),
        "{}",
        st.stderr
    );
    // Stopped: nothing listens any more.
    assert!(
        TcpStream::connect(addr).is_err(),
        "still serving after exit"
    );
}

/// Sends `f` on the bus with the test's raw socket, or `cansend` (as an operator would).
fn inject(tx: &mut FrameSender, class: u32, data: [u8; 8], with_cansend: bool) {
    if !with_cansend {
        tx.send(&Frame::error(class, &data).unwrap())
            .expect("send error frame");
        return;
    }
    let hex: String = data.iter().map(|b| format!("{b:02X}")).collect();
    let out = run_with_timeout(
        Command::new("cansend").args([&tx.name, &format!("{:08X}#{hex}", 0x2000_0000 | class)]),
        Duration::from_secs(10),
    );
    assert!(
        out.status.success(),
        "cansend: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn metrics_and_status_count_injected_error_frames_and_decode_names_them() {
    let bus = VcanIface::new("vcanmet2");
    let dir = TestDir::new("met-errors");
    let cfg_path = write_config(&dir, &Buses::one(bus.name()), |_| {});
    let addr = free_addr();
    // candump passes error frames on only with an error filter: all classes, and data frames.
    let before = can_receivers(bus.name());
    let dump = Background::spawn(
        Command::new("candump").args(["-L", &format!("{},0:0,#FFFFFFFF", bus.name())]),
    );
    wait_for_can_receivers(bus.name(), before + 1, Duration::from_secs(10));
    let mut d = GatewayDaemon::spawn(
        &cfg_path,
        &dir,
        false,
        &[bus.name()],
        &["--metrics", &addr.to_string()],
    );
    let name = bus.name().to_string();
    let l = [("iface", name.as_str())];
    let mut tx = FrameSender::open(bus.name());
    // A controller on its way down: TX warning (with counters), TX passive (cansend), a
    // stuff error in the data field, a transmission nobody acknowledged, bus-off.
    let cnt = |tx_err: u8| [0, 0, 0, 0, 0, 0, tx_err, 3];
    let mut warn = cnt(97);
    warn[1] = CAN_ERR_CRTL_TX_WARNING;
    inject(&mut tx, CAN_ERR_CRTL | CAN_ERR_CNT, warn, false);
    let mut passive = cnt(130);
    passive[1] = CAN_ERR_CRTL_TX_PASSIVE;
    inject(&mut tx, CAN_ERR_CRTL | CAN_ERR_CNT, passive, true);
    inject(
        &mut tx,
        CAN_ERR_PROT | CAN_ERR_BUSERROR,
        [0, 0, 0x04 | 0x80, 0x0A, 0, 0, 0, 0],
        false,
    );
    inject(&mut tx, CAN_ERR_ACK, [0; 8], true);
    inject(&mut tx, CAN_ERR_BUSOFF, [0; 8], false);
    let j = d.wait_status("bus-off counted", Duration::from_secs(15), |s| {
        iface(s, &name)["bus"]["bus_offs"] == 1
    });
    let b = &iface(&j, &name)["bus"];
    assert_eq!(b["state"], "bus_off", "{b:#}");
    assert_eq!(
        (n(&b["error_warnings"]), n(&b["error_passives"])),
        (1, 1),
        "{b:#}"
    );
    assert_eq!(
        (
            n(&b["protocol_errors"]),
            n(&b["bus_errors"]),
            n(&b["no_acks"])
        ),
        (1, 1, 1),
        "{b:#}"
    );
    assert_eq!(n(&b["controller_problems"]), 2, "{b:#}");
    assert_eq!(
        (n(&b["tx_error_counter"]), n(&b["rx_error_counter"])),
        (130, 3)
    );
    assert_eq!(n(&iface(&j, &name)["error_frames"]), 5);
    let (_, s) = same_snapshot(&d, addr);
    assert_eq!(s.get("adins_bus_state", &l), Some(3.0));
    assert_eq!(
        s.get(
            "adins_bus_controller_state",
            &[("iface", &name), ("state", "bus_off")]
        ),
        Some(1.0)
    );
    assert_eq!(s.get("adins_bus_bus_offs_total", &l), Some(1.0));
    assert_eq!(s.get("adins_bus_error_passives_total", &l), Some(1.0));
    assert_eq!(s.get("adins_bus_protocol_errors_total", &l), Some(1.0));
    assert_eq!(s.get("adins_bus_no_acks_total", &l), Some(1.0));
    assert_eq!(s.get("adins_bus_tx_error_counter", &l), Some(130.0));
    assert_eq!(s.get("adins_link_error_frames_total", &l), Some(5.0));
    // The restart: error-active again.
    inject(&mut tx, CAN_ERR_RESTARTED, [0; 8], true);
    d.wait_status("restart counted", Duration::from_secs(15), |s| {
        iface(s, &name)["bus"]["restarts"] == 1
    });
    let (j, s) = same_snapshot(&d, addr);
    assert_eq!(iface(&j, &name)["bus"]["state"], "error_active");
    assert_eq!(s.get("adins_bus_state", &l), Some(0.0));
    assert_eq!(s.get("adins_bus_restarts_total", &l), Some(1.0));
    let st = d.stop(STOP);
    assert!(
        st.stderr.contains("CAN controller state"),
        "state changes logged: {}",
        st.stderr
    );
    assert!(st.stderr.contains("bus_off"), "{}", st.stderr);
    // The same frames, as candump logged them, named by `adins decode`.
    let dumped = dump.terminate(Duration::from_secs(10));
    let log: String = String::from_utf8_lossy(&dumped.stdout)
        .lines()
        .filter(|l| l.contains('#'))
        .map(|l| format!("{l}\n"))
        .collect();
    let mut child = Command::new(ADINS)
        .current_dir(common::daemon::repo("."))
        .arg("decode")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("adins decode");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(log.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for want in [
        "[error frame: controller (tx_warning), error_counters (tx 97, rx 3)]",
        "[error frame: controller (tx_passive), error_counters (tx 130, rx 3)]",
        "[error frame: protocol (stuff, tx; at data), bus_error]",
        "[error frame: no_ack]",
        "[error frame: bus_off]",
        "[error frame: restarted]",
    ] {
        assert!(text.contains(want), "{want} not in:\n{text}\nlog:\n{log}");
    }
}

#[test]
fn run_refuses_a_bad_metrics_address_with_exit_2() {
    for bad in ["nonsense", "127.0.0.1", "127.0.0.1:99999", "host name:80"] {
        let out = run_with_timeout(
            Command::new(ADINS)
                .args(["run", "--config"])
                .arg(common::daemon::repo("config/gateway.toml"))
                .args(["--metrics", bad]),
            Duration::from_secs(30),
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {err}");
        assert!(err.contains("--metrics"), "{bad}: {err}");
    }
}

#[test]
#[ignore = "needs vcan: run by vcan-scripts/run-vcan-suite"]
fn metrics_port_in_use_is_refused_at_start() {
    let bus = VcanIface::new("vcanmet3");
    let dir = TestDir::new("met-busy");
    let cfg_path = write_config(&dir, &Buses::one(bus.name()), |_| {});
    let taken = std::net::TcpListener::bind("127.0.0.1:0").expect("bind loopback");
    let addr = taken.local_addr().unwrap().to_string();
    let out = run_with_timeout(
        Command::new(ADINS)
            .args(["run", "--config"])
            .arg(&cfg_path)
            .args(["--metrics", &addr]),
        Duration::from_secs(30),
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!("--metrics {addr}: cannot listen")),
        "{err}"
    );
}

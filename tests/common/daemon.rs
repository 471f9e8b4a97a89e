//! Helpers for tests that run the gateway daemon (`adins run`) on vcan interfaces; reusable by
//! the closed-loop daemon + rig tests.
//!
//! - [`TestDir`]: the shared [`TempDir`](super::fs::TempDir), a scratch directory removed on drop.
//! - [`Buses`] and [`write_config`]: a copy of `config/gateway.toml` with its `[bus]` section
//!   set to given interfaces (DBC and nav paths made absolute so the copy works anywhere).
//! - [`GatewayDaemon`]: spawns `adins run` with `--status-json` (and optionally `--record`),
//!   waits until its sockets are bound, reads the status JSON, stops it with SIGTERM.
//! - [`Cycles`]: time-tagged sensor cycles (INS, ADC, flux valve) built with the library's
//!   rig's device writer from the mapping the config names, exactly as a rig would send them.
//! - [`FrameSender`]: a blocking raw CAN socket that sends our `Frame`s (also error frames).
//! - [`Candump`]: `candump -L` on an interface, started only once it listens.
#![allow(dead_code, unused_imports)] // Each test binary uses its own subset of these helpers.

use super::vcan::{Background, can_receivers, wait_until};
use adins::can::frame::Frame;
use adins::engine::config::GatewayConfig;
use adins::rig::devices::DeviceFrames;
use adins::wire::Sensor;
use serde_json::Value;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

// The shared helpers, under the names the daemon's tests import them by.
pub use super::bin::ADINS;
pub use super::fs::{TempDir as TestDir, repo};

/// The `[bus]` section of a gateway config.
#[derive(Debug, Clone)]
pub struct Buses {
    pub rx: Vec<String>,
    pub tx: String,
    pub ins: String,
    pub adc: String,
    pub flux_valve: String,
}

impl Buses {
    /// Everything on one interface.
    pub fn one(name: &str) -> Self {
        Buses {
            rx: vec![name.into()],
            tx: name.into(),
            ins: name.into(),
            adc: name.into(),
            flux_valve: name.into(),
        }
    }

    /// Air data and flux valve on `air`, the INS (and the gateway's output) on `ins`.
    pub fn split(air: &str, ins: &str) -> Self {
        Buses {
            rx: vec![air.into(), ins.into()],
            tx: ins.into(),
            ins: ins.into(),
            adc: air.into(),
            flux_valve: air.into(),
        }
    }
}

/// Writes `config/gateway.toml` with `[bus]` replaced by `buses` (and `edit` applied to the TOML
/// table, for tests that change other keys) as `dir/gateway.toml`; returns its path.
pub fn write_config(dir: &TestDir, buses: &Buses, edit: impl FnOnce(&mut toml::Table)) -> PathBuf {
    write_config_from("config/gateway.toml", dir, buses, edit)
}

/// [`write_config`] from another shipped gateway configuration (`config/standard-429.toml`).
pub fn write_config_from(
    base: &str,
    dir: &TestDir,
    buses: &Buses,
    edit: impl FnOnce(&mut toml::Table),
) -> PathBuf {
    let src = repo(base);
    let text = std::fs::read_to_string(&src).unwrap_or_else(|e| panic!("{}: {e}", src.display()));
    let mut t: toml::Table = text
        .parse()
        .unwrap_or_else(|e| panic!("{}: {e}", src.display()));
    let base = src.parent().expect("config dir");
    let abs = |v: &toml::Value| {
        toml::Value::String(
            base.join(v.as_str().expect("path string"))
                .display()
                .to_string(),
        )
    };
    let dbc: Vec<toml::Value> = t["dbc"]
        .as_array()
        .expect("dbc list")
        .iter()
        .map(abs)
        .collect();
    t.insert("dbc".into(), toml::Value::Array(dbc));
    let nav = abs(&t["nav_config"]);
    t.insert("nav_config".into(), nav);
    let mut bus = toml::Table::new();
    bus.insert(
        "rx".into(),
        toml::Value::Array(
            buses
                .rx
                .iter()
                .map(|s| toml::Value::String(s.clone()))
                .collect(),
        ),
    );
    for (k, v) in [
        ("tx", &buses.tx),
        ("ins", &buses.ins),
        ("adc", &buses.adc),
        ("flux_valve", &buses.flux_valve),
    ] {
        bus.insert(k.into(), toml::Value::String(v.clone()));
    }
    t.insert("bus".into(), toml::Value::Table(bus));
    edit(&mut t);
    let out = dir.join("gateway.toml");
    std::fs::write(&out, toml::to_string(&t).expect("serialize config"))
        .unwrap_or_else(|e| panic!("{}: {e}", out.display()));
    out
}

/// A running `adins run`.
/// `adins run --rx-grace` of every daemon the tests start (s).
pub const RX_GRACE: &str = "1.0";

pub struct GatewayDaemon {
    bg: Background,
    pub status_path: PathBuf,
    pub record_path: Option<PathBuf>,
}

/// What a stopped daemon left: its exit status and logs, and the final status JSON.
pub struct Stopped {
    pub output: Output,
    pub stderr: String,
    pub status: Value,
}

impl GatewayDaemon {
    /// Starts `adins run --config CONFIG --status-json DIR/status.json [--record DIR/record.log]
    /// EXTRA...` with `RUST_LOG=debug`, and waits (up to 20 s) until it has written its first
    /// status JSON and every interface in `listen_on` has gained a CAN receiver: from then on no
    /// frame sent to it is missed.
    pub fn spawn(
        config: &Path,
        dir: &TestDir,
        record: bool,
        listen_on: &[&str],
        extra: &[&str],
    ) -> Self {
        let status_path = dir.join("status.json");
        let _ = std::fs::remove_file(&status_path);
        let record_path = record.then(|| dir.join("record.log"));
        let before: Vec<usize> = listen_on.iter().map(|i| can_receivers(i)).collect();
        let mut cmd = Command::new(ADINS);
        cmd.arg("run")
            .arg("--config")
            .arg(config)
            .arg("--status-json")
            .arg(&status_path);
        if let Some(r) = &record_path {
            cmd.arg("--record").arg(r);
        }
        // The emulated guest's kernel delivers frames up to ~0.6 s after stamping them when
        // loaded: wait that long before acting on a deadline (see `adins run --rx-grace`).
        cmd.args(["--rx-grace", RX_GRACE])
            .args(extra)
            .env("RUST_LOG", "debug");
        let mut bg = Background::spawn(&mut cmd);
        let deadline = std::time::Instant::now() + Duration::from_secs(20);
        loop {
            let ready = status_path.exists()
                && listen_on
                    .iter()
                    .zip(&before)
                    .all(|(i, n)| can_receivers(i) > *n);
            if ready {
                break;
            }
            if !bg.is_running() || std::time::Instant::now() > deadline {
                let out = bg.wait(Duration::from_secs(5));
                panic!(
                    "adins run did not get ready ({}):\nstdout:\n{}\nstderr:\n{}",
                    out.status,
                    String::from_utf8_lossy(&out.stdout),
                    String::from_utf8_lossy(&out.stderr)
                );
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        GatewayDaemon {
            bg,
            status_path,
            record_path,
        }
    }

    pub fn is_running(&mut self) -> bool {
        self.bg.is_running()
    }

    /// Sends the daemon a signal (e.g. `libc::SIGHUP`, as logrotate does).
    pub fn signal(&self, sig: i32) {
        // SAFETY: kill(2) on a child we started and have not reaped; no memory is involved.
        let rc = unsafe { libc::kill(self.bg.id() as i32, sig) };
        assert_eq!(rc, 0, "kill: {}", std::io::Error::last_os_error());
    }

    /// The status JSON as last written (every second), if it is there and parses.
    pub fn status(&self) -> Option<Value> {
        let text = std::fs::read_to_string(&self.status_path).ok()?;
        serde_json::from_str(&text).ok()
    }

    /// Waits until the status JSON satisfies `cond`; fails naming `what`, with the last status.
    pub fn wait_status(
        &mut self,
        what: &str,
        timeout: Duration,
        mut cond: impl FnMut(&Value) -> bool,
    ) -> Value {
        let mut last = None;
        let deadline = std::time::Instant::now() + timeout;
        loop {
            if let Some(v) = self.status() {
                if cond(&v) {
                    return v;
                }
                last = Some(v);
            }
            assert!(
                self.bg.is_running(),
                "adins run exited while waiting for {what}"
            );
            assert!(
                std::time::Instant::now() < deadline,
                "timed out after {timeout:?} waiting for {what}; last status: {last:#?}"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// SIGTERM, wait up to `timeout`, check the daemon exited 0, read the final status JSON
    /// (which must say so).
    pub fn stop(self, timeout: Duration) -> Stopped {
        let status_path = self.status_path.clone();
        let output = self.bg.terminate(timeout);
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        assert!(output.status.success(), "exit {}:\n{stderr}", output.status);
        let text = std::fs::read_to_string(&status_path)
            .unwrap_or_else(|e| panic!("{}: {e}\nstderr:\n{stderr}", status_path.display()));
        let status: Value =
            serde_json::from_str(&text).unwrap_or_else(|e| panic!("status JSON: {e}: {text}"));
        assert_eq!(
            status["driver"]["final_status"],
            Value::Bool(true),
            "status JSON is not the final one\nstderr:\n{stderr}"
        );
        Stopped {
            output,
            stderr,
            status,
        }
    }
}

/// A JSON number as u64 (0 if missing: the assertion that uses it then fails visibly).
pub fn n(v: &Value) -> u64 {
    v.as_u64()
        .unwrap_or_else(|| panic!("not an unsigned number: {v}"))
}

/// The engine counter `name` of a status JSON.
pub fn counter(status: &Value, name: &str) -> u64 {
    n(&status["engine"]["counters"][name])
}

/// Sum of the engine's per-reason frame counters (`Counters::frames_accounted`), from JSON:
/// every `frames_*` counter except `frames_in` and `frames_out`, so a reason the engine adds
/// later is included without editing this.
pub fn frames_accounted(status: &Value) -> u64 {
    status["engine"]["counters"]
        .as_object()
        .expect("engine.counters")
        .iter()
        .filter(|(k, _)| k.starts_with("frames_") && *k != "frames_in" && *k != "frames_out")
        .map(|(_, v)| n(v))
        .sum()
}

/// The driver counters of interface `name`.
pub fn iface<'a>(status: &'a Value, name: &str) -> &'a Value {
    status["driver"]["interfaces"]
        .as_array()
        .expect("interfaces")
        .iter()
        .find(|i| i["name"] == name)
        .unwrap_or_else(|| panic!("no interface {name} in {status:#}"))
}

/// Loads the catalog a config names (for building frames).
pub fn load_config(path: &Path) -> GatewayConfig {
    GatewayConfig::load(path).unwrap_or_else(|e| panic!("{e}"))
}

/// One sensor source's cycle as the config maps it, built by the rig's own device writer
/// (time tag first, every mapped field set, copies included), with chosen fields at fixed SI
/// values and the rest zero.
pub struct Cycles {
    catalog: adins::codec::catalog::Catalog,
    device: DeviceFrames,
    len: usize,
}

impl Cycles {
    /// Source `src` of `cfg` with `fields` (field index, SI value) set.
    pub fn new(cfg: &GatewayConfig, src: Sensor, fields: &[(usize, f64)]) -> Self {
        let c = &cfg.catalog;
        let mut device = DeviceFrames::new(c, &cfg.compiled[src], 0.0);
        for &(i, v) in fields {
            device.set(i, v);
        }
        let mut len = 0;
        device.clone().publish(c, 0.0, &mut |_| len += 1);
        Cycles {
            catalog: c.clone(),
            device,
            len,
        }
    }

    /// The INS at rest: level, north, 1000 m, 1 g up, navigating.
    pub fn ins(cfg: &GatewayConfig) -> Self {
        use adins::wire::fields::ins::*;
        let mut c = Self::new(
            cfg,
            Sensor::Ins,
            &[
                (LAT, 35f64.to_radians()),
                (LON, 109f64.to_radians()),
                (ALT, 1000.0),
                (F_UP, 9.80665),
            ],
        );
        c.device.set_count(MODE, 2);
        c.device.set_count(VALID, 1);
        c
    }

    /// The air data computer's cycle: 200 m/s true airspeed at 1000 m, 15 °C.
    pub fn adc(cfg: &GatewayConfig) -> Self {
        use adins::wire::fields::adc::*;
        Self::new(
            cfg,
            Sensor::Adc,
            &[(TAS, 200.0), (BARO_ALT, 1000.0), (SAT, 288.15)],
        )
    }

    /// The flux valve's cycle: magnetic heading 0 (the INS of [`Cycles::ins`] heads north, so
    /// with the configured declination the coarse alignment is a small azimuth reset).
    pub fn flux_valve(cfg: &GatewayConfig) -> Self {
        Self::new(cfg, Sensor::FluxValve, &[])
    }

    /// Frames of one cycle with time tag `t` (s).
    pub fn frames(&mut self, t: f64) -> Vec<Frame> {
        let mut v = Vec::with_capacity(self.len);
        self.device.publish(&self.catalog, t, &mut |f| v.push(f));
        v
    }

    /// Frames per cycle.
    pub fn len(&self) -> usize {
        self.len
    }
}

/// A blocking raw CAN socket that sends our frames as the kernel's bytes.
pub struct FrameSender {
    sock: socketcan::CanFdSocket,
    pub name: String,
}

impl FrameSender {
    pub fn open(iface: &str) -> Self {
        use socketcan::Socket as _;
        let sock =
            socketcan::CanFdSocket::open(iface).unwrap_or_else(|e| panic!("open {iface}: {e}"));
        FrameSender {
            sock,
            name: iface.to_string(),
        }
    }

    pub fn send(&mut self, f: &Frame) -> std::io::Result<()> {
        let mut buf = [0u8; adins::driver::socket::CANFD_MTU];
        let len = adins::driver::socket::encode(f, &mut buf);
        self.sock.write_all(&buf[..len])
    }
}

/// `candump -L IFACE`, running until [`Candump::stop`].
pub struct Candump {
    bg: Background,
    iface: String,
}

/// candump's receive buffer: 8 MiB (candump asks with SO_RCVBUFFORCE, so root gets it), room for
/// some 20 000 frames while a slow guest does not schedule it.
const CANDUMP_RCVBUF: &str = "8388608";

impl Candump {
    /// Starts `candump -L -d -r 8MiB IFACE` and waits until its socket is bound.
    pub fn start(iface: &str) -> Self {
        let before = can_receivers(iface);
        let bg = Background::spawn(Command::new("candump").args([
            "-L",
            "-d",
            "-r",
            CANDUMP_RCVBUF,
            iface,
        ]));
        wait_until(
            &format!("candump listening on {iface}"),
            Duration::from_secs(10),
            || can_receivers(iface) > before,
        );
        Candump {
            bg,
            iface: iface.to_string(),
        }
    }

    /// Stops it (SIGTERM) and returns its frame lines. Fails if candump reported dropping frames
    /// (`DROPCOUNT:` lines, from `-d`): a recording with holes would make the test's comparison
    /// fail for a reason that is not the one under test.
    pub fn stop(self) -> Vec<String> {
        let out = self.bg.terminate(Duration::from_secs(10));
        let text = String::from_utf8_lossy(&out.stdout);
        let drops: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with("DROPCOUNT"))
            .collect();
        assert!(
            drops.is_empty(),
            "candump on {} dropped frames (the machine was too slow for the recording): {drops:?}",
            self.iface
        );
        text.lines().map(str::to_owned).collect()
    }
}

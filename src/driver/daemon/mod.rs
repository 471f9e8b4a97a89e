//! The gateway daemon: the sans-IO [`Engine`] between SocketCAN interfaces.
//!
//! One task does everything, on a current-thread runtime: it polls every receiving socket in
//! turn (round robin, at most `BUDGET` frames per wake-up so timers and control messages are
//! never starved), hands each frame to the engine with its kernel receive stamp and sends the
//! engine's frames at once. There is no channel hop between receive and send, and nothing on
//! that path allocates: frames are fixed-size values, the record writer reuses its line buffer,
//! latency goes into fixed histograms.
//!
//! Time: the engine's receive clock is CLOCK_REALTIME (the kernel's receive stamps). The kernel
//! stamps a frame when it arrives but the daemon can read it only after the kernel's receive
//! processing, which lags on a loaded host; so the daemon handles a deadline of
//! [`Engine::poll_timeout`] only `rx_grace` after it, once every frame stamped before it has had
//! time to be read (with [`Engine::handle_timeout`] at its clock minus the grace). A frame that
//! still comes stamped before a deadline already handled is counted as late: only then can a
//! replay of the session's log differ from what the daemon did.
//!
//! Interfaces that fail (down, deleted) are closed and reopened every 200 ms once they are up
//! again ([`super::link`]). The daemon never exits because of a bus: only a [`Control::Stop`]
//! (SIGINT/SIGTERM from the command line) stops it, after the engine's final status frame, a
//! flushed record and the final status JSON.
//!
//! [`Daemon::open`] opens SocketCAN interfaces by name; [`Daemon::with_links`] takes links its
//! caller made (a test's fake bus, [`super::fake`]), whose clock is then the daemon's.
//!
//! Here: the daemon and its select loop ([`serve`]); `rx.rs`: receiving (round robin), the
//! engine's frames and timers, the send queue and the interface checks; `publish.rs`: the
//! status snapshot (status JSON, metrics), the status log lines and the final status.

mod publish;
mod rx;

use super::control::{Control, ControlRx};
use super::histogram::Latency;
use super::link::Link;
use super::metrics::{MetricsServer, http};
use super::notify;
use super::record::Recorder;
use super::status::StatusFile;
use crate::can::frame::{CanId, Frame};
use crate::engine::drive;
use crate::engine::{Engine, RxTime};
use crate::wire::PerSensor;
use anyhow::{Result, bail};
use std::collections::VecDeque;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;
use tokio::time::{Instant, MissedTickBehavior};
use tracing::{debug, info, warn};

/// Retry period of a failed interface.
const REOPEN: Duration = Duration::from_millis(200);
/// Period of drop checks, record flushes and status JSON.
const STATUS: Duration = Duration::from_secs(1);
/// Frames waiting for a full tx queue to drain; beyond this they are dropped and counted.
const PENDING_MAX: usize = 256;
/// Longest sleep when the engine has no deadline (it will have one after the first frame).
const IDLE: Duration = Duration::from_secs(3600);
/// Most interfaces: a round of receives keeps one bit per link in a u64.
const MAX_LINKS: usize = 63;

/// What the daemon is asked to do.
#[derive(Debug, Clone)]
pub struct DaemonOptions {
    /// Interfaces to receive on.
    pub rx: Vec<String>,
    /// Interface to send on.
    pub tx: String,
    /// Receive buffer per socket (bytes), or the system default.
    pub rcvbuf: Option<usize>,
    pub serve: ServeOptions,
}

/// What the daemon does besides its interfaces.
#[derive(Debug, Clone)]
pub struct ServeOptions {
    pub record: Option<PathBuf>,
    pub status_json: Option<PathBuf>,
    /// How long after a receive-clock deadline the daemon waits for frames stamped before it.
    pub rx_grace: Duration,
    /// Serve the status as Prometheus metrics on this address (`--metrics`).
    pub metrics: Option<SocketAddr>,
}

/// What the daemon leaves behind.
#[derive(Debug, Clone)]
pub struct DaemonSummary {
    pub status: StatusFile,
}

pub struct Daemon {
    engine: Engine,
    links: Vec<Link>,
    tx: usize,
    /// Next link to poll first, so one flooded interface cannot starve the others.
    rr: usize,
    /// Frames waiting for the tx queue: the frame, its engine stamp, its trigger's stamp.
    pending: VecDeque<(Frame, f64, Option<f64>)>,
    record: Option<Recorder>,
    latency: Latency,
    command_latency: Latency,
    rx_delay: Latency,
    engine_time: Latency,
    command_ids: Vec<CanId>,
    started: f64,
    /// The engine's output of its last call, being dispatched.
    emitted: rx::Emitted,
    status_json: Option<PathBuf>,
    status_json_errors: u64,
    metrics: Option<MetricsServer>,
    /// Status snapshots taken so far (`status_seq`).
    status_seq: u64,
    /// Receive stamp of the last accepted INS cycle, air data and flux valve sample.
    last_sample_rx: PerSensor<Option<f64>>,
    /// Socket drops already warned about.
    ovfl_logged: u64,
    rx_grace: f64,
    /// The receive time the engine's timers have been handled up to.
    timers_done: f64,
    /// Frames stamped before `timers_done` when read: their order against a timer may differ
    /// from a replay's.
    late_frames: u64,
}

impl Daemon {
    /// Opens every interface (SocketCAN) and the record file.
    pub fn open(engine: Engine, o: &DaemonOptions) -> Result<Self> {
        let mut names: Vec<String> = Vec::new();
        for n in o.rx.iter().chain(std::iter::once(&o.tx)) {
            if !names.contains(n) {
                names.push(n.clone());
            }
        }
        if names.len() > MAX_LINKS {
            bail!(
                "{} interfaces: at most {MAX_LINKS} are supported",
                names.len()
            );
        }
        let mut links = Vec::with_capacity(names.len());
        for n in &names {
            links.push(Link::open(n, o.rx.contains(n), *n == o.tx, o.rcvbuf)?);
        }
        Self::with_links(engine, links, &o.serve)
    }

    /// The daemon on `links` (each says whether it receives; exactly one is sent on), and
    /// opens the record file. The links' receive clock is the daemon's.
    pub fn with_links(engine: Engine, links: Vec<Link>, o: &ServeOptions) -> Result<Self> {
        if links.is_empty() || links.len() > MAX_LINKS {
            bail!("{} interfaces: 1 to {MAX_LINKS} are supported", links.len());
        }
        let senders = links.iter().filter(|l| l.stats.tx).count();
        if senders != 1 {
            bail!("{senders} interfaces to send on: the daemon sends on exactly one");
        }
        for l in &links {
            if let Some(b) = l.stats.rcvbuf_bytes {
                info!(iface = %l.name, rcvbuf_bytes = b, "receive buffer");
            }
            if !l.socket.is_up().unwrap_or(false) {
                warn!(iface = %l.name, "interface is down; waiting for it to come up");
            }
        }
        let tx = links.iter().position(|l| l.stats.tx).unwrap_or(0);
        let metrics = match o.metrics {
            Some(addr) => Some(MetricsServer::start(addr, http::Limits::default())?),
            None => None,
        };
        let record = match &o.record {
            Some(p) => Some(Recorder::create(
                p,
                links.iter().map(|l| l.name.len()).max().unwrap_or(0),
            )?),
            None => None,
        };
        Ok(Daemon {
            command_ids: engine.command_ids(),
            emitted: rx::Emitted::new(),
            engine,
            tx,
            rr: 0,
            pending: VecDeque::with_capacity(PENDING_MAX),
            record,
            latency: Latency::new(),
            command_latency: Latency::new(),
            rx_delay: Latency::new(),
            engine_time: Latency::new(),
            started: links[tx].now(),
            status_json: o.status_json.clone(),
            status_json_errors: 0,
            metrics,
            status_seq: 0,
            last_sample_rx: PerSensor::default(),
            ovfl_logged: 0,
            rx_grace: o.rx_grace.as_secs_f64(),
            timers_done: f64::NEG_INFINITY,
            late_frames: 0,
            links,
        })
    }

    /// Now on the receive clock (CLOCK_REALTIME with SocketCAN), which every link shares.
    fn now(&self) -> f64 {
        self.links[self.tx].now()
    }

    /// The engine's next deadline, plus the grace, as a tokio instant.
    fn deadline(&self) -> Instant {
        let now = Instant::now();
        match self.engine.poll_timeout() {
            Some(t) => {
                let wait = (t.secs() + self.rx_grace - self.now()).clamp(0.0, IDLE.as_secs_f64());
                now + Duration::from_secs_f64(wait)
            }
            None => now + IDLE,
        }
    }
}

enum Event {
    Watchdog,
    Stop(&'static str),
    Reopen,
    Timeout,
    CheckLinks,
    Status,
    Rx,
}

/// Runs the daemon until `control` says stop (or closes); returns the final status.
pub async fn serve(mut d: Daemon, mut control: ControlRx) -> Result<DaemonSummary> {
    let now = RxTime(d.now());
    let Ok(()) = drive::start(&mut d.engine, now, &mut d.emitted);
    d.dispatch(None);
    let start = Instant::now();
    let mut reopen = tokio::time::interval_at(start + REOPEN, REOPEN);
    let mut status = tokio::time::interval_at(start + STATUS, STATUS);
    for i in [&mut reopen, &mut status] {
        i.set_missed_tick_behavior(MissedTickBehavior::Skip);
    }
    let sleep = tokio::time::sleep_until(d.deadline());
    tokio::pin!(sleep);
    // systemd's watchdog (Type=notify units): a keep-alive at half its timeout, from this loop,
    // so that a hung loop is what stops the pings.
    let watchdog = notify::watchdog_interval();
    let mut keepalive = tokio::time::interval(watchdog.map_or(IDLE, |w| w / 2));
    keepalive.set_missed_tick_behavior(MissedTickBehavior::Skip);
    let mut n_status = 0u64;
    d.publish(false);
    if let Err(e) = notify::ready() {
        warn!("cannot notify the service manager: {e}");
    }
    loop {
        sleep.as_mut().reset(d.deadline());
        // Every branch only produces an event; the daemon is touched after the futures are gone.
        let ev = tokio::select! {
            biased;
            c = control.recv() => match c {
                Some(Control::Stop(why)) => Event::Stop(why),
                None => Event::Stop("control channel closed"),
                Some(Control::Reopen) => Event::Reopen,
            },
            _ = keepalive.tick(), if watchdog.is_some() => Event::Watchdog,
            () = &mut sleep => Event::Timeout,
            _ = reopen.tick() => Event::CheckLinks,
            _ = status.tick() => Event::Status,
            () = std::future::poll_fn(|cx| d.poll_rx(cx)) => Event::Rx,
        };
        match ev {
            Event::Watchdog => {
                if let Err(e) = notify::watchdog() {
                    debug!("watchdog notification failed: {e}");
                }
            }
            Event::Stop(why) => {
                info!("{why}: shutting down");
                let _ = notify::stopping();
                break;
            }
            Event::Reopen => {
                if let Some(r) = d.record.as_mut() {
                    r.reopen();
                }
            }
            Event::Timeout => d.on_timeout(),
            Event::CheckLinks => d.reopen(),
            Event::Status => {
                n_status += 1;
                d.status_tick(n_status);
            }
            Event::Rx => {}
        }
    }
    // Frames already stamped may still be on their way through the kernel: take them in for
    // the grace before the last word.
    let until = Instant::now() + Duration::from_secs_f64(d.rx_grace);
    loop {
        tokio::select! {
            _ = tokio::time::sleep_until(until) => break,
            () = std::future::poll_fn(|cx| d.poll_rx(cx)) => {}
        }
    }
    Ok(DaemonSummary {
        status: d.shutdown(),
    })
}

//! The gateway daemon: the sans-IO [`Engine`] between SocketCAN interfaces.
//!
//! One task does everything, on a current-thread runtime: it polls every receiving socket in
//! turn (round robin, at most [`BUDGET`] frames per wake-up so timers and control messages are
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

use super::control::{Control, ControlRx};
use super::histogram::Latency;
use super::link::{Link, LinkCounters};
use super::metrics::{self, MetricsServer, Snapshot, http};
use super::notify;
use super::record::Recorder;
use super::socket;
use super::status::{DriverStatus, SourceAges, StatusFile, write_json_atomically};
use crate::can::candump::{Direction, Timestamp};
use crate::can::frame::{CanId, Frame};
use crate::engine::{Engine, Phase, RxTime};
use anyhow::{Result, bail};
use std::collections::VecDeque;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::task::{Context, Poll};
use std::time::Duration;
use tokio::time::{Instant, MissedTickBehavior};
use tracing::{debug, info, warn};

/// Retry period of a failed interface.
const REOPEN: Duration = Duration::from_millis(200);
/// Period of drop checks, record flushes and status JSON.
const STATUS: Duration = Duration::from_secs(1);
/// Status log lines: at debug this often, at info every `INFO_EVERY`.
const DEBUG_EVERY: u64 = 2;
const INFO_EVERY: u64 = 10;
/// Most frames handled per wake-up before timers and control messages get their turn.
const BUDGET: usize = 256;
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
    phase: Phase,
    status_json: Option<PathBuf>,
    status_json_errors: u64,
    metrics: Option<MetricsServer>,
    /// Status snapshots taken so far (`status_seq`).
    status_seq: u64,
    /// Receive stamp of the last accepted INS cycle, air data and flux valve sample.
    last_sample_rx: [Option<f64>; 3],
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
            phase: engine.phase(),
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
            last_sample_rx: [None; 3],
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

    fn poll_rx(&mut self, cx: &mut Context<'_>) -> Poll<()> {
        self.rx_round(Some(cx))
    }

    /// One round of [`Self::poll_rx`]: through tokio's readiness with `cx`, or straight from the
    /// sockets without it. tokio learns of new frames only when its reactor runs, which a
    /// loop that is behind may not let it do for a while; the timers must not wait for it.
    fn rx_round(&mut self, mut cx: Option<&mut Context<'_>>) -> Poll<()> {
        let n = self.links.len();
        // Bit i set: link i has nothing more now (its waker is registered) or does not receive.
        let all = (1u64 << n) - 1;
        let mut exhausted = 0u64;
        let mut handled = 0;
        // Round robin, one frame per link per turn, until every link is drained or the budget
        // is spent; the first link polled rotates between calls.
        let mut i = self.rr % n;
        while handled < BUDGET && exhausted != all {
            if exhausted & (1 << i) == 0 {
                let l = &mut self.links[i];
                let polled = match cx.as_deref_mut() {
                    _ if !(l.receive && l.socket.is_open()) => None,
                    Some(cx) => Some(l.socket.poll_recv(cx)),
                    None => match l.socket.try_recv() {
                        Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => Some(Poll::Pending),
                        r => Some(Poll::Ready(r)),
                    },
                };
                match polled {
                    None | Some(Poll::Pending) => exhausted |= 1 << i,
                    Some(Poll::Ready(Ok(Ok(r)))) => {
                        self.on_received(i, r);
                        handled += 1;
                    }
                    Some(Poll::Ready(Ok(Err(e)))) => {
                        let now = self.now();
                        let l = &mut self.links[i];
                        l.stats.counters.bad_reads += 1;
                        if l.may_warn(now) {
                            warn!(iface = %l.name, "unreadable frame: {e}");
                        }
                        handled += 1;
                    }
                    Some(Poll::Ready(Err(e))) => {
                        self.links[i].failed(&e, REOPEN.as_millis());
                        exhausted |= 1 << i;
                        handled += 1;
                    }
                }
            }
            i = (i + 1) % n;
        }
        self.rr = (self.rr + 1) % n;
        if handled > 0 {
            Poll::Ready(())
        } else {
            Poll::Pending
        }
    }

    /// Reads what is already queued on the sockets, without waiting.
    fn read_queued(&mut self) {
        while self.rx_round(None).is_ready() {}
    }

    fn on_received(&mut self, i: usize, r: socket::Received) {
        let t = self.links[i].received(&r);
        let iface = self.links[i].iface;
        let start = self.now();
        if r.kernel_time.is_some() {
            self.rx_delay.record(start - t);
        }
        if let Some(rec) = self.record.as_mut() {
            rec.write(t, iface, &r.frame, Direction::Rx);
        }
        let before = self.engine.counters();
        // The engine sees the time the record (and a candump beside it) keeps: µs, so a replay
        // of either gives the engine the same times.
        let t_log = Timestamp::from_secs_f64(t).as_secs_f64();
        if t_log < self.timers_done {
            self.late_frames += 1;
            if self.late_frames.is_power_of_two() {
                warn!(
                    late_by_s = format_args!("{:.3}", self.timers_done - t_log),
                    count = self.late_frames,
                    "a frame came after a timer it was stamped before (raise --rx-grace)"
                );
            }
        }
        self.engine.on_frame(RxTime(t_log), &r.frame);
        let after = self.engine.counters();
        if after.frames_out != before.frames_out {
            self.engine_time.record(self.now() - start);
        }
        for (last, (a, b)) in self.last_sample_rx.iter_mut().zip([
            (after.ins_cycles, before.ins_cycles),
            (after.adc_samples, before.adc_samples),
            (after.fv_samples, before.fv_samples),
        ]) {
            if a != b {
                *last = Some(t);
            }
        }
        self.drain(Some(t));
    }

    /// The engine's deadline (plus the grace) passed: frames already queued first, then the
    /// timers up to the grace before now.
    fn on_timeout(&mut self) {
        self.read_queued();
        let upto = self.now() - self.rx_grace;
        self.engine.handle_timeout(RxTime(upto));
        self.timers_done = self.timers_done.max(upto);
        self.drain(None);
    }

    /// Sends everything the engine has; `trigger` is the receive stamp of the frame that made
    /// the engine emit them (none for timers).
    fn drain(&mut self, trigger: Option<f64>) {
        self.flush_pending();
        while let Some((t, f)) = self.engine.poll_transmit() {
            if self.pending.is_empty() {
                self.send(f, t.secs(), trigger);
            } else {
                self.queue(f, t.secs(), trigger);
            }
        }
        let phase = self.engine.phase();
        if phase != self.phase {
            if phase == Phase::Fault {
                warn!(from = %self.phase, "engine phase FAULT");
            } else {
                info!(from = %self.phase, to = %phase, "engine phase");
            }
            self.phase = phase;
        }
    }

    fn queue(&mut self, f: Frame, stamp: f64, trigger: Option<f64>) {
        if self.pending.len() >= PENDING_MAX {
            self.links[self.tx].stats.counters.send_dropped += 1;
        } else {
            self.pending.push_back((f, stamp, trigger));
        }
    }

    fn flush_pending(&mut self) {
        while let Some((f, stamp, trigger)) = self.pending.pop_front() {
            if !self.send(f, stamp, trigger) {
                break;
            }
        }
    }

    /// One send; false when the queue was full and the frame went (back) to `pending`.
    /// `stamp` is the engine's stamp (the receive time of what caused the frame): the record
    /// keeps it rather than the send time, so that the record is the engine's own view and its
    /// replay drives the engine's clock as the daemon did (a daemon lagging behind its sockets
    /// sends a frame after wall times its later input frames were stamped before).
    fn send(&mut self, f: Frame, stamp: f64, trigger: Option<f64>) -> bool {
        let tx = self.tx;
        let l = &mut self.links[tx];
        let Some(result) = l.try_send(&f) else {
            l.stats.counters.send_dropped += 1;
            return true;
        };
        match result {
            Ok(()) => {
                let now = l.now();
                l.stats.counters.frames_sent += 1;
                let iface = l.iface;
                if let Some(t) = trigger {
                    self.latency.record(now - t);
                    if self.command_ids.contains(&f.id()) {
                        self.command_latency.record(now - t);
                    }
                }
                if let Some(rec) = self.record.as_mut() {
                    rec.write(stamp, iface, &f, Direction::Tx);
                }
                true
            }
            Err(e) if socket::is_busy(&e) => {
                l.stats.counters.send_busy += 1;
                if self.pending.len() >= PENDING_MAX {
                    l.stats.counters.send_dropped += 1;
                } else {
                    self.pending.push_front((f, stamp, trigger));
                }
                false
            }
            Err(e) => {
                l.stats.counters.send_errors += 1;
                if socket::is_link_down(&e) {
                    l.failed(&e, REOPEN.as_millis());
                } else {
                    let now = l.now();
                    if l.may_warn(now) {
                        warn!(iface = %l.name, "send failed: {e}");
                    }
                }
                true
            }
        }
    }

    /// Every 200 ms: working interfaces are checked for a pending socket error or having been
    /// set down; failed interfaces that are up again get a socket and are marked up.
    fn reopen(&mut self) {
        for l in &mut self.links {
            if let Some(e) = l.pending_failure() {
                l.failed(&e, REOPEN.as_millis());
            }
        }
        for l in &mut self.links {
            l.try_recover();
        }
        self.flush_pending();
    }

    /// Reads every socket's and interface's drop counters, and warns about new drops (at most
    /// once per call, which is once a second).
    fn refresh_drops(&mut self) {
        for l in &mut self.links {
            let new_rx = l.refresh_drops();
            if new_rx > 0 {
                warn!(iface = %l.name, rx_dropped = new_rx, total = l.stats.counters.rx_dropped, "frames dropped by the kernel before any socket (interface rx_dropped)");
            }
        }
        let ovfl: u64 = self
            .links
            .iter()
            .map(|l| l.stats.counters.socket_overflow_drops)
            .sum();
        if ovfl > self.ovfl_logged {
            warn!(
                dropped = ovfl - self.ovfl_logged,
                total = ovfl,
                "frames dropped at the daemon's full socket queue (SO_RXQ_OVFL)"
            );
            self.ovfl_logged = ovfl;
        }
    }

    /// Once a second: drop counters, record flush, status JSON, logs.
    fn status_tick(&mut self, n: u64) {
        let now = self.now();
        self.refresh_drops();
        if let Some(rec) = self.record.as_mut() {
            rec.flush();
        }
        self.publish(false);
        let c = self.engine.counters();
        let totals = self.totals();
        let line = || {
            format!(
                "frames in {} (used {}, unknown {}, malformed {}, error {}), out {}, ins cycles {}, adc {}, fv {}, socket drops {}, rx_dropped {}, phase {}",
                c.frames_in,
                c.frames_used,
                c.frames_unknown_id,
                c.frames_malformed,
                c.frames_error,
                c.frames_out,
                c.ins_cycles,
                c.adc_samples,
                c.fv_samples,
                totals.socket_overflow_drops,
                totals.rx_dropped,
                self.engine.phase()
            )
        };
        let summary = format!(
            "{}; INS {}, ADC {}, FV {}; {} frames in, {} out",
            self.engine.phase(),
            if self.engine.health().ins_ok {
                "ok"
            } else {
                "silent"
            },
            if self.engine.health().adc_ok {
                "ok"
            } else {
                "silent"
            },
            if self.engine.health().fv_ok {
                "ok"
            } else {
                "silent"
            },
            c.frames_in,
            c.frames_out
        );
        if let Err(e) = notify::status(&summary) {
            debug!("status notification failed: {e}");
        }
        if n.is_multiple_of(INFO_EVERY) {
            info!(t = format_args!("{now:.3}"), "status: {}", line());
        } else if n.is_multiple_of(DEBUG_EVERY) {
            debug!(t = format_args!("{now:.3}"), "status: {}", line());
        }
    }

    fn totals(&self) -> LinkCounters {
        let mut t = LinkCounters::default();
        for l in &self.links {
            t += &l.stats.counters;
        }
        t
    }

    fn driver_status(&self, final_status: bool) -> DriverStatus {
        let now = self.now();
        DriverStatus {
            status_seq: self.status_seq,
            taken_at: now,
            uptime_s: now - self.started,
            final_status,
            totals: self.totals(),
            record_errors: self.record.as_ref().map_or(0, |r| r.errors),
            record_reopens: self.record.as_ref().map_or(0, |r| r.reopens),
            late_frames: self.late_frames,
            latency: self.latency.summary(),
            command_latency: self.command_latency.summary(),
            rx_delay: self.rx_delay.summary(),
            engine_time: self.engine_time.summary(),
            sources: SourceAges::at(now, self.last_sample_rx),
            interfaces: self.links.iter().map(|l| l.stats.clone()).collect(),
        }
    }

    /// The next status snapshot (one more `status_seq`).
    pub fn take_status(&mut self, final_status: bool) -> StatusFile {
        self.status_seq += 1;
        StatusFile {
            engine: self.engine.status(),
            driver: self.driver_status(final_status),
        }
    }

    /// Takes a status snapshot and hands it out: the status JSON, the metrics endpoint.
    fn publish(&mut self, final_status: bool) -> StatusFile {
        let st = self.take_status(final_status);
        self.write_status(&st);
        if let Some(m) = &self.metrics {
            m.publish(Snapshot {
                status: st.clone(),
                histograms: metrics::histograms([
                    &self.latency,
                    &self.command_latency,
                    &self.rx_delay,
                    &self.engine_time,
                ]),
            });
        }
        st
    }

    fn write_status(&mut self, st: &StatusFile) {
        let final_status = st.driver.final_status;
        let Some(path) = self.status_json.clone() else {
            return;
        };
        if let Err(e) = write_json_atomically(&path, st) {
            self.status_json_errors += 1;
            // Once, and at shutdown: a full disk must not flood the log every second.
            if self.status_json_errors == 1 || final_status {
                warn!(path = %path.display(), "cannot write status JSON: {e:#}");
            }
        }
    }

    fn shutdown(&mut self) -> StatusFile {
        // Time up to now first (a silent INS is flagged), then the status frame as the last word.
        self.read_queued();
        self.engine.finish(RxTime(self.now()));
        self.drain(None);
        self.refresh_drops();
        if let Some(rec) = self.record.as_mut() {
            rec.flush();
        }
        let st = self.publish(true);
        let (c, d) = (&st.engine.counters, &st.driver);
        info!(
            frames_in = c.frames_in,
            frames_accounted = c.frames_accounted(),
            frames_out = c.frames_out,
            received = d.totals.frames_received,
            sent = d.totals.frames_sent,
            send_errors = d.totals.send_errors,
            socket_overflow_drops = d.totals.socket_overflow_drops,
            rx_dropped = d.totals.rx_dropped,
            timestamp_fallbacks = d.totals.timestamp_fallbacks,
            reopens = d.totals.reopens,
            gaps = d.totals.gaps,
            latency_p50_us = ?d.latency.p50_us,
            latency_p99_us = ?d.latency.p99_us,
            "final counters"
        );
        st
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
    d.engine.start(RxTime(d.now()));
    d.drain(None);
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

//! One CAN interface of a driver (the daemon's, the rig's): its socket, its counters, and its
//! outage state machine.
//!
//! An interface that fails (set down, deleted) is marked down; `ENETDOWN` keeps the socket (it
//! works again once the interface is up, and frames arriving right after `up` are not missed),
//! anything else closes it. Every 200 ms the daemon checks working interfaces for a pending
//! error and failed ones for being up again (reopening a closed socket). The outage's gap is the
//! time without data: from the last frame before the failure to the first after it.
//!
//! The socket is a [`LinkSocket`]: the kernel's ([`Link::open`]) or a test's
//! ([`super::fake::FakeBus`]), given to [`Link::new`].

use super::bus_health::BusHealth;
use super::link_socket::{KernelSocket, LinkSocket, Recv};
use super::socket::{self, LinkOptions, Received};
use crate::can::candump::Iface;
use crate::can::error_frame::{BusState, ErrorReport};
use crate::can::frame::Frame;
use anyhow::{Context as _, Result, bail};
use serde::Serialize;
use tracing::{info, warn};

/// A silence longer than this on a receiving interface is logged when traffic resumes.
const SILENCE_S: f64 = 1.0;

/// The counters of one interface; the daemon's totals are their sum.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct LinkCounters {
    pub frames_received: u64,
    pub error_frames: u64,
    pub fd_frames: u64,
    /// Reads that were not a frame (wrong size, truncated): never handed to the engine.
    pub bad_reads: u64,
    pub frames_sent: u64,
    /// Sends that failed (link down, other errors); the frame is lost.
    pub send_errors: u64,
    /// Sends that found the queue full and were queued for retry.
    pub send_busy: u64,
    /// Frames lost because the retry queue was full or the link was down with no socket.
    pub send_dropped: u64,
    /// Frames the kernel dropped at this daemon's full socket queue (SO_RXQ_OVFL), summed over
    /// every socket opened on the interface.
    pub socket_overflow_drops: u64,
    /// Growth of the interface's rx_dropped counter since the daemon started: frames dropped
    /// before any socket (input backlog), whoever they were for.
    pub rx_dropped: u64,
    /// Frames without a kernel receive stamp, stamped with the read time instead.
    pub timestamp_fallbacks: u64,
    /// Times the interface failed (read/send error meaning down or gone).
    pub outages: u64,
    /// Outages that ended (the interface was back up).
    pub recoveries: u64,
    /// New sockets opened after the old one had to be closed (interface deleted and re-created).
    pub reopens: u64,
    /// Outages ended by traffic (rx) or by the interface coming back (tx only), and their total
    /// length: from the last frame before the failure (or the failure, if none had arrived) to
    /// the first frame after it.
    pub gaps: u64,
    pub gap_seconds: f64,
    /// Silences longer than 1 s without a failure, ended by traffic.
    pub silences: u64,
}

impl std::ops::AddAssign<&LinkCounters> for LinkCounters {
    fn add_assign(&mut self, o: &LinkCounters) {
        self.frames_received += o.frames_received;
        self.error_frames += o.error_frames;
        self.fd_frames += o.fd_frames;
        self.bad_reads += o.bad_reads;
        self.frames_sent += o.frames_sent;
        self.send_errors += o.send_errors;
        self.send_busy += o.send_busy;
        self.send_dropped += o.send_dropped;
        self.socket_overflow_drops += o.socket_overflow_drops;
        self.rx_dropped += o.rx_dropped;
        self.timestamp_fallbacks += o.timestamp_fallbacks;
        self.outages += o.outages;
        self.recoveries += o.recoveries;
        self.reopens += o.reopens;
        self.gaps += o.gaps;
        self.gap_seconds += o.gap_seconds;
        self.silences += o.silences;
    }
}

/// One interface, as the status JSON shows it.
#[derive(Debug, Clone, Default, Serialize)]
pub struct LinkStats {
    pub name: String,
    pub rx: bool,
    pub tx: bool,
    /// Whether a socket is open on it now (false after it was closed, until reopened).
    pub open: bool,
    /// False from a failure until the interface is back.
    pub up: bool,
    /// Receive buffer the kernel granted (receiving interfaces).
    pub rcvbuf_bytes: Option<usize>,
    #[serde(flatten)]
    pub counters: LinkCounters,
    pub last_gap_seconds: Option<f64>,
    /// What the error frames received on it said (receiving interfaces).
    pub bus: BusHealth,
}

pub struct Link {
    pub name: String,
    pub iface: Iface,
    pub socket: Box<dyn LinkSocket>,
    /// False from a failure until the interface is seen up again (or traffic arrives).
    pub up: bool,
    /// Whether the driver reads this interface (else it only sends).
    pub receive: bool,
    /// When the current outage began (failure time, realtime s).
    down_since: Option<f64>,
    last_frame_t: Option<f64>,
    /// SO_RXQ_OVFL of the current socket (cumulative per socket).
    ovfl_current: u32,
    /// rx_dropped when last read (to notice a re-created interface, whose counter restarts).
    rx_dropped_last: Option<u64>,
    last_warn: f64,
    pub stats: LinkStats,
}

impl Link {
    /// Opens a SocketCAN socket on interface `name`.
    pub fn open(name: &str, rx: bool, tx: bool, rcvbuf: Option<usize>) -> Result<Self> {
        Iface::new(name).map_err(|e| anyhow::anyhow!("interface {name:?}: {e}"))?;
        if name.is_empty() || name.contains(['/', ' ']) {
            bail!("interface {name:?}: not a network interface name");
        }
        let opts = LinkOptions {
            receive: rx,
            rcvbuf,
        };
        let sock = KernelSocket::open(name, opts)
            .with_context(|| format!("cannot open CAN interface {name}"))?;
        Self::new(Box::new(sock), rx, tx)
    }

    /// The link over `socket`, which receives (`rx`: it was opened to) and/or is sent on
    /// (`tx`).
    pub fn new(socket: Box<dyn LinkSocket>, rx: bool, tx: bool) -> Result<Self> {
        let name = socket.name().to_string();
        let iface = Iface::new(&name).map_err(|e| anyhow::anyhow!("interface {name:?}: {e}"))?;
        let rx_dropped_last = socket.rx_dropped().ok();
        let rcvbuf_bytes = if rx { socket.rcvbuf().ok() } else { None };
        let open = socket.is_open();
        Ok(Link {
            name: name.clone(),
            iface,
            socket,
            up: true,
            receive: rx,
            down_since: None,
            last_frame_t: None,
            ovfl_current: 0,
            rx_dropped_last,
            last_warn: f64::NEG_INFINITY,
            stats: LinkStats {
                name,
                rx,
                tx,
                open,
                up: true,
                rcvbuf_bytes,
                ..LinkStats::default()
            },
        })
    }

    /// Takes the current socket's cumulative drop count (from SO_RXQ_OVFL or SO_MEMINFO).
    fn add_drops(&mut self, cumulative: u32) {
        if cumulative > self.ovfl_current {
            let new = cumulative - self.ovfl_current;
            self.stats.counters.socket_overflow_drops += u64::from(new);
            self.ovfl_current = cumulative;
        }
    }

    /// Closes the socket, keeping the drops it counted; the next one starts at 0.
    fn close(&mut self) {
        // A closed socket has no drop count (an error): nothing to add then.
        if let Ok(d) = self.socket.drops() {
            self.add_drops(d);
        }
        self.socket.close();
        self.ovfl_current = 0;
        self.stats.open = false;
    }

    /// True at most once a second per interface: keeps a flood of bad frames from flooding logs.
    pub fn may_warn(&mut self, now: f64) -> bool {
        if now - self.last_warn >= 1.0 {
            self.last_warn = now;
            true
        } else {
            false
        }
    }

    /// A frame read from the socket: its receive time (kernel stamp, or now), with the
    /// interface's counters and outage state brought up to date.
    pub fn received(&mut self, r: &Received) -> f64 {
        let c = &mut self.stats.counters;
        let t = match r.kernel_time {
            Some(t) => t,
            None => {
                c.timestamp_fallbacks += 1;
                self.socket.now()
            }
        };
        c.frames_received += 1;
        let f = r.frame;
        if f.is_fd() {
            c.fd_frames += 1;
        }
        if let Some(d) = r.drops {
            self.add_drops(d);
        }
        if let Some(report) = ErrorReport::of(&f) {
            self.stats.counters.error_frames += 1;
            let changed = self.stats.bus.on_error_frame(&report);
            let state = self.stats.bus.state;
            // Bus-off is always logged (a controller needs 256 errors and a restart between
            // two); other changes and frames at most once a second, as a marginal bus can
            // flap between warning and active at the rate of its traffic.
            if let Some(before) = changed
                && (state == BusState::BusOff || self.may_warn(t))
            {
                if state > before {
                    warn!(iface = %self.name, from = %before, to = %state, "CAN controller state: {report}");
                } else {
                    info!(iface = %self.name, from = %before, to = %state, "CAN controller state: {report}");
                }
            } else if changed.is_none() && self.may_warn(t) {
                warn!(iface = %self.name, %state, "CAN error frame: {report}");
            }
        }
        if !self.up {
            self.recovered(t);
        }
        let c = &mut self.stats.counters;
        if let Some(since) = self.down_since.take() {
            // The gap is the time without data: from the last frame before the failure (or
            // the failure itself, if nothing had arrived yet) to this one.
            let gap = (t - self.last_frame_t.unwrap_or(since)).max(0.0);
            c.gaps += 1;
            c.gap_seconds += gap;
            self.stats.last_gap_seconds = Some(gap);
            warn!(iface = %self.name, gap_s = format_args!("{gap:.3}"), "traffic resumed after an outage");
        } else if let Some(last) = self.last_frame_t
            && t - last > SILENCE_S
        {
            c.silences += 1;
            warn!(iface = %self.name, silence_s = format_args!("{:.3}", t - last), "traffic resumed after a silence");
        }
        self.last_frame_t = Some(t);
        t
    }

    /// The interface works again (up with a socket, or traffic arrived).
    fn recovered(&mut self, now: f64) {
        if self.up {
            return;
        }
        self.up = true;
        self.stats.up = true;
        self.stats.counters.recoveries += 1;
        self.stats.bus.restarted();
        let down = self.down_since.map_or(0.0, |d| (now - d).max(0.0));
        info!(iface = %self.name, down_s = format_args!("{down:.3}"), "interface is back");
        if !self.receive
            && let Some(since) = self.down_since.take()
        {
            // A send-only link has no traffic to wait for: its gap ends here.
            let gap = (now - since).max(0.0);
            self.stats.counters.gaps += 1;
            self.stats.counters.gap_seconds += gap;
            self.stats.last_gap_seconds = Some(gap);
        }
    }

    /// A read or send failed with `e`.
    pub fn failed(&mut self, e: &std::io::Error, retry_ms: u128) {
        let now = self.socket.now();
        let keep = socket::is_net_down(e);
        if !keep {
            self.close();
        }
        if !self.up {
            return;
        }
        self.up = false;
        self.stats.up = false;
        self.stats.counters.outages += 1;
        self.down_since.get_or_insert(now);
        warn!(
            iface = %self.name,
            at = format_args!("{now:.6}"),
            socket = if keep { "kept" } else { "closed" },
            "interface failed: {e}; checking every {retry_ms} ms for it to come back"
        );
    }

    /// A working interface's pending socket error, or its being set down, as a failure.
    pub fn pending_failure(&self) -> Option<std::io::Error> {
        let s = Some(&self.socket).filter(|s| self.up && s.is_open())?;
        match s.take_error() {
            Ok(Some(e)) | Err(e) => Some(e),
            Ok(None) if !s.is_up().unwrap_or(false) => {
                Some(std::io::Error::from_raw_os_error(nix::libc::ENETDOWN))
            }
            Ok(None) => None,
        }
    }

    /// A failed interface that is up again gets a socket (if its was closed) and is marked up.
    pub fn try_recover(&mut self) {
        if self.up && self.socket.is_open() {
            return;
        }
        // Binding to a downed interface succeeds and then hears nothing: wait for IFF_UP.
        if !self.socket.is_up().unwrap_or(false) {
            return;
        }
        let now = self.socket.now();
        // A socket kept through ENETDOWN is useless if the interface was deleted meanwhile
        // (unbound, ENODEV pending): replace it.
        let open = self.socket.is_open();
        let stale = match open.then(|| self.socket.take_error()) {
            Some(Ok(Some(e)) | Err(e)) if !socket::is_net_down(&e) => Some(e),
            _ => None,
        };
        if let Some(e) = stale {
            self.close();
            info!(iface = %self.name, "socket closed: {e}");
        }
        if !self.socket.is_open() {
            match self.socket.reopen() {
                Ok(()) => {
                    self.stats.open = true;
                    self.stats.counters.reopens += 1;
                    info!(iface = %self.name, "interface reopened (new socket)");
                }
                Err(e) => {
                    if self.may_warn(now) {
                        warn!(iface = %self.name, "reopen failed: {e}");
                    }
                    return;
                }
            }
        }
        self.recovered(now);
    }

    /// Reads the socket's drop count (SO_MEMINFO) and the interface's rx_dropped; the number
    /// of frames newly dropped before any socket.
    pub fn refresh_drops(&mut self) -> u64 {
        if let Ok(d) = self.socket.drops() {
            self.add_drops(d);
        }
        let before = self.stats.counters.rx_dropped;
        if let Ok(cur) = self.socket.rx_dropped() {
            let last = self.rx_dropped_last.unwrap_or(cur);
            // A re-created interface restarts its counter: count from its new zero.
            self.stats.counters.rx_dropped += if cur >= last { cur - last } else { cur };
            self.rx_dropped_last = Some(cur);
        }
        self.stats.counters.rx_dropped - before
    }

    /// One send on this interface; `None` without a socket.
    pub fn try_send(&mut self, f: &Frame) -> Option<std::io::Result<()>> {
        self.socket.try_send(f)
    }

    /// One send, waiting while the queue is full (the rig, which paces itself by its bus);
    /// `None` without a socket.
    pub async fn send(&mut self, f: &Frame) -> Option<std::io::Result<()>> {
        std::future::poll_fn(|cx| self.socket.poll_send(cx, f)).await
    }

    /// The next frame read, as it came from the socket (the caller keeps the books); pending
    /// for ever without a socket.
    pub async fn recv(&mut self) -> Recv {
        std::future::poll_fn(|cx| self.socket.poll_recv(cx)).await
    }

    /// Now on the receive clock of this interface's stamps.
    pub fn now(&self) -> f64 {
        self.socket.now()
    }
}

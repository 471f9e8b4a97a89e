//! The daemon's receive side and what follows from each frame: the sockets polled round robin,
//! each frame through the engine at its receive stamp, the engine's timers after the grace, its
//! frames sent at once or queued while the tx queue is full, and the 200 ms interface checks.

use super::{Daemon, PENDING_MAX, REOPEN};
use crate::can::candump::Direction;
use crate::can::frame::Frame;
use crate::driver::socket;
use crate::engine::drive::{self, OwnFrames, Sink};
use crate::engine::{Event, Phase, RxTime};
use std::convert::Infallible;
use std::task::{Context, Poll};
use tracing::{info, warn};

/// Most frames handled per wake-up before timers and control messages get their turn.
const BUDGET: usize = 256;

impl Daemon {
    pub(super) fn poll_rx(&mut self, cx: &mut Context<'_>) -> Poll<()> {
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
    pub(super) fn read_queued(&mut self) {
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
        // The engine sees the time the record (and a candump beside it) keeps: µs, so a replay
        // of either gives the engine the same times.
        let rx = drive::rx_time(t);
        let t_log = rx.secs();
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
        let Ok(_) = drive::frame(
            &mut self.engine,
            rx,
            &r.frame,
            OwnFrames::Feed,
            &mut self.emitted,
        );
        if !self.emitted.frames.is_empty() {
            self.engine_time.record(self.now() - start);
        }
        self.dispatch(Some(t));
    }

    /// The engine's deadline (plus the grace) passed: frames already queued first, then the
    /// timers up to the grace before now.
    pub(super) fn on_timeout(&mut self) {
        self.read_queued();
        let upto = self.now() - self.rx_grace;
        let Ok(()) = drive::timeout(&mut self.engine, RxTime(upto), &mut self.emitted);
        self.timers_done = self.timers_done.max(upto);
        self.dispatch(None);
    }

    /// Sends what the engine's last call produced and acts on what it reported; `trigger` is
    /// the receive stamp of the frame that caused it (none for timers).
    pub(super) fn dispatch(&mut self, trigger: Option<f64>) {
        self.flush_pending();
        // Taken out and put back: the buffers keep their capacity, nothing is allocated.
        let mut e = std::mem::take(&mut self.emitted);
        for (t, f) in e.frames.drain(..) {
            if self.pending.is_empty() {
                self.send(f, t.secs(), trigger);
            } else {
                self.queue(f, t.secs(), trigger);
            }
        }
        for ev in e.events.drain(..) {
            match ev {
                Event::Sample { sensor, rx } => {
                    self.last_sample_rx[sensor] = Some(trigger.unwrap_or(rx.secs()));
                }
                Event::Phase {
                    from,
                    to: Phase::Fault,
                } => warn!(%from, "engine phase FAULT"),
                Event::Phase { from, to } => info!(%from, %to, "engine phase"),
                Event::Command { .. } => {}
            }
        }
        self.emitted = e;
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
    pub(super) fn reopen(&mut self) {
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
}

/// What one engine call produced, for [`Daemon::dispatch`]: allocated once, with room for all
/// the engine can hold ([`crate::engine::outputs::OUTBOX`] frames, [`crate::engine::event::CAPACITY`]
/// events).
#[derive(Debug, Default)]
pub(super) struct Emitted {
    pub frames: Vec<(RxTime, Frame)>,
    pub events: Vec<Event>,
}

impl Emitted {
    pub fn new() -> Self {
        Self {
            frames: Vec::with_capacity(crate::engine::outputs::OUTBOX),
            events: Vec::with_capacity(crate::engine::event::CAPACITY),
        }
    }
}

impl Sink for Emitted {
    type Error = Infallible;
    fn transmit(&mut self, t: RxTime, f: &Frame) -> Result<(), Infallible> {
        self.frames.push((t, *f));
        Ok(())
    }
    fn event(&mut self, e: Event) -> Result<(), Infallible> {
        self.events.push(e);
        Ok(())
    }
}

//! An in-memory CAN bus for host tests: [`LinkSocket`]s a driver takes as it takes SocketCAN
//! ones, and a handle ([`FakeBus`]) the test keeps to play the kernel and the other nodes —
//! inject frames with their stamps, read what was sent, set an interface down, up, deleted or
//! re-created, fill the transmit queue, drop frames at a full receive queue.
//!
//! It behaves as the kernel does on vcan where the drivers depend on it (see
//! [`super::socket`]): a downed interface fails a socket's next read (or its pending error)
//! once with `ENETDOWN` and every send with `ENETDOWN`, and the same socket works again after
//! `up`; a deleted interface leaves `ENODEV` pending and its sockets deaf, even after it is
//! re-created; a frame sent reaches every other receiving socket on the interface, not the
//! sender's own; the drop count (`SO_RXQ_OVFL`) is per socket, cumulative, and rides on the
//! frames queued after a drop.
//!
//! Time: the bus's clock is tokio's, read as seconds from an epoch, so a test on a paused
//! runtime (`#[tokio::test(start_paused = true)]`) runs the daemon's timers and its receive
//! clock on one virtual time, deterministically and without waiting. Create the bus inside the
//! runtime.

use super::link::Link;
use super::link_socket::{LinkSocket, Recv};
use super::socket::{LinkOptions, Received};
use crate::can::frame::Frame;
use std::collections::{BTreeMap, VecDeque};
use std::io;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::task::{Context, Poll, Waker};
use std::time::Duration;
use tokio::time::Instant;

/// Where the bus's clock starts: a CLOCK_REALTIME of 2023, as a host's would be.
pub const EPOCH: f64 = 1_700_000_000.0;
/// The clock reads this far past tokio's instant: a host's clock is always a little past the
/// instant a timer woke a task for, and without it a wake-up exactly on a deadline could
/// compare a rounding error short of it, so a daemon would wake again at once, for ever, on a
/// paused clock that only moves when every task waits.
const CLOCK_LEAD: f64 = 1e-6;
/// What a receiving socket queues by default before it drops (a large queue: tests that want
/// overflow set their own).
const RX_CAPACITY: usize = 1 << 16;
/// The receive buffer the kernel grants by default (net.core.rmem_default on Linux 6.1).
const RCVBUF_DEFAULT: usize = 212_992;

/// The bus: interfaces, their sockets and the clock, shared by the test and the sockets.
#[derive(Clone)]
pub struct FakeBus {
    shared: Arc<Mutex<Shared>>,
}

struct Shared {
    epoch: f64,
    start: Instant,
    ifaces: BTreeMap<String, Iface>,
    sockets: BTreeMap<u64, Sock>,
    next_socket: u64,
}

struct Iface {
    exists: bool,
    up: bool,
    /// One more each time the interface is created: sockets of an older one are deaf.
    generation: u64,
    rx_dropped: u64,
    /// Frames the transmit queue still takes (`None`: any number).
    tx_room: Option<usize>,
    tx_waiters: Vec<Waker>,
    sent: Vec<(f64, Frame)>,
    rx_capacity: usize,
    sockets_opened: u64,
}

struct Sock {
    iface: String,
    generation: u64,
    receive: bool,
    rcvbuf: usize,
    queue: VecDeque<Received>,
    /// Frames dropped at this socket's full queue (`SO_RXQ_OVFL`, cumulative).
    drops: u32,
    /// The pending socket error (`SO_ERROR`), as an errno.
    error: Option<i32>,
    waker: Option<Waker>,
}

fn errno(code: i32) -> io::Error {
    io::Error::from_raw_os_error(code)
}

/// A stamp as the kernel gives it: whole microseconds, truncated.
fn kernel_stamp(t: f64) -> f64 {
    let s = t.floor();
    s + ((t - s) * 1e6).floor() * 1e-6
}

impl Shared {
    fn now(&self) -> f64 {
        self.epoch + self.start.elapsed().as_secs_f64() + CLOCK_LEAD
    }

    fn iface(&mut self, name: &str) -> &mut Iface {
        self.ifaces
            .get_mut(name)
            .unwrap_or_else(|| panic!("fake bus: no interface {name:?} (FakeBus::add it first)"))
    }

    /// Queues `frame` on every receiving socket of `name` but `except`; the wakers to wake.
    fn deliver(
        &mut self,
        name: &str,
        frame: &Frame,
        stamp: Option<f64>,
        except: Option<u64>,
    ) -> Vec<Waker> {
        let Some(i) = self.ifaces.get(name) else {
            return Vec::new();
        };
        if !(i.exists && i.up) {
            return Vec::new();
        }
        let (generation, capacity) = (i.generation, i.rx_capacity);
        let mut wake = Vec::new();
        for (id, s) in &mut self.sockets {
            if s.iface != name || s.generation != generation || !s.receive || Some(*id) == except {
                continue;
            }
            if s.queue.len() >= capacity {
                s.drops = s.drops.saturating_add(1);
                continue;
            }
            s.queue.push_back(Received {
                frame: *frame,
                kernel_time: stamp,
                drops: (s.drops > 0).then_some(s.drops),
            });
            wake.extend(s.waker.take());
        }
        wake
    }

    /// Sets `error` pending on every socket of the current `name`; the wakers to wake.
    fn fail_sockets(&mut self, name: &str, error: i32) -> Vec<Waker> {
        let generation = self.iface(name).generation;
        let mut wake = Vec::new();
        for s in self.sockets.values_mut() {
            if s.iface == name && s.generation == generation {
                s.error = Some(error);
                wake.extend(s.waker.take());
            }
        }
        wake
    }
}

fn wake_all(w: Vec<Waker>) {
    for w in w {
        w.wake();
    }
}

impl FakeBus {
    /// A bus with no interfaces, its clock at [`EPOCH`] now.
    pub fn new() -> Self {
        Self::starting_at(EPOCH)
    }

    /// A bus whose clock reads `epoch` (seconds) now.
    pub fn starting_at(epoch: f64) -> Self {
        FakeBus {
            shared: Arc::new(Mutex::new(Shared {
                epoch,
                start: Instant::now(),
                ifaces: BTreeMap::new(),
                sockets: BTreeMap::new(),
                next_socket: 0,
            })),
        }
    }

    fn lock(&self) -> MutexGuard<'_, Shared> {
        self.shared.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Now on the bus's clock (the receive stamps' and the drivers'), in seconds.
    pub fn now(&self) -> f64 {
        self.lock().now()
    }

    /// The tokio instant at which the bus's clock reads `t`.
    pub fn instant(&self, t: f64) -> Instant {
        let sh = self.lock();
        sh.start + Duration::from_secs_f64((t - sh.epoch - CLOCK_LEAD).max(0.0))
    }

    /// Waits until the bus's clock reads `t`.
    pub async fn sleep_until(&self, t: f64) {
        tokio::time::sleep_until(self.instant(t)).await;
    }

    /// Creates interface `name`, up (`ip link add … && ip link set … up`). An interface that
    /// was deleted is created anew: its old sockets stay deaf, its `rx_dropped` restarts at 0.
    pub fn add(&self, name: &str) {
        let mut sh = self.lock();
        let i = sh.ifaces.entry(name.to_string()).or_insert(Iface {
            exists: false,
            up: false,
            generation: 0,
            rx_dropped: 0,
            tx_room: None,
            tx_waiters: Vec::new(),
            sent: Vec::new(),
            rx_capacity: RX_CAPACITY,
            sockets_opened: 0,
        });
        if !i.exists {
            i.exists = true;
            i.up = true;
            i.generation += 1;
            i.rx_dropped = 0;
        }
    }

    /// Deletes interface `name` (`ip link del`): `ENODEV` pending on its sockets, which hear
    /// nothing more.
    pub fn delete(&self, name: &str) {
        let mut sh = self.lock();
        let wake = sh.fail_sockets(name, nix::libc::ENODEV);
        let i = sh.iface(name);
        i.exists = false;
        i.up = false;
        let tx = std::mem::take(&mut i.tx_waiters);
        drop(sh);
        wake_all(wake);
        wake_all(tx);
    }

    /// Sets interface `name` down (`ENETDOWN` pending on its sockets, sends fail) or up again.
    pub fn set_up(&self, name: &str, up: bool) {
        let mut sh = self.lock();
        let was = sh.iface(name).up;
        let wake = if was && !up {
            sh.fail_sockets(name, nix::libc::ENETDOWN)
        } else {
            Vec::new()
        };
        let i = sh.iface(name);
        i.up = up && i.exists;
        let tx = std::mem::take(&mut i.tx_waiters);
        drop(sh);
        wake_all(wake);
        wake_all(tx);
    }

    /// Another node sends `frame` on `name`, stamped now (whole µs) by the kernel. Returns the
    /// number of sockets that queued it.
    pub fn inject(&self, name: &str, frame: &Frame) -> usize {
        let now = kernel_stamp(self.now());
        self.inject_stamped(name, frame, Some(now))
    }

    /// Another node sends `frame` on `name`, with this kernel stamp (`None`: unstamped, as the
    /// first frames after stamping is switched on may be).
    pub fn inject_stamped(&self, name: &str, frame: &Frame, stamp: Option<f64>) -> usize {
        let mut sh = self.lock();
        sh.iface(name);
        let wake = sh.deliver(name, frame, stamp, None);
        drop(sh);
        let n = wake.len();
        wake_all(wake);
        n
    }

    /// Every frame sent on `name` so far, with the bus's time of the send.
    pub fn sent(&self, name: &str) -> Vec<(f64, Frame)> {
        self.lock().iface(name).sent.clone()
    }

    /// Lets the transmit queue of `name` take `room` more frames (`Some(0)`: full — a send
    /// fails with `ENOBUFS`, a waiting send waits), or any number (`None`).
    pub fn set_tx_room(&self, name: &str, room: Option<usize>) {
        let mut sh = self.lock();
        let i = sh.iface(name);
        i.tx_room = room;
        let tx = std::mem::take(&mut i.tx_waiters);
        drop(sh);
        wake_all(tx);
    }

    /// The receive queue of each socket on `name` holds at most `frames`; the kernel drops the
    /// rest and counts them (`SO_RXQ_OVFL`).
    pub fn set_rx_capacity(&self, name: &str, frames: usize) {
        self.lock().iface(name).rx_capacity = frames;
    }

    /// The kernel dropped `n` frames at every receiving socket's full queue on `name`.
    pub fn overflow(&self, name: &str, n: u32) {
        let mut sh = self.lock();
        let generation = sh.iface(name).generation;
        for s in sh.sockets.values_mut() {
            if s.iface == name && s.generation == generation && s.receive {
                s.drops = s.drops.saturating_add(n);
            }
        }
    }

    /// The kernel dropped `n` frames on `name` before any socket (its `rx_dropped`).
    pub fn add_rx_dropped(&self, name: &str, n: u64) {
        self.lock().iface(name).rx_dropped += n;
    }

    /// Sockets opened on `name` so far (the first, and every reopen).
    pub fn sockets_opened(&self, name: &str) -> u64 {
        self.lock().iface(name).sockets_opened
    }

    /// A socket on `name` (which must exist: `ENODEV` otherwise).
    pub fn socket(&self, name: &str, opts: LinkOptions) -> io::Result<FakeSocket> {
        let mut s = FakeSocket {
            bus: self.clone(),
            name: name.to_string(),
            opts,
            id: None,
        };
        s.reopen()?;
        Ok(s)
    }

    /// A driver's link on `name`: receiving (`rx`) and/or sent on (`tx`).
    pub fn link(&self, name: &str, rx: bool, tx: bool) -> anyhow::Result<Link> {
        let opts = LinkOptions {
            receive: rx,
            rcvbuf: None,
        };
        Link::new(Box::new(self.socket(name, opts)?), rx, tx)
    }
}

impl Default for FakeBus {
    fn default() -> Self {
        Self::new()
    }
}

/// A socket on a [`FakeBus`] interface.
pub struct FakeSocket {
    bus: FakeBus,
    name: String,
    opts: LinkOptions,
    id: Option<u64>,
}

impl FakeSocket {
    fn closed() -> io::Error {
        io::Error::new(io::ErrorKind::NotConnected, "socket closed")
    }

    /// One read: the pending error first, as the kernel reports it, then the queue.
    fn recv_now(&self, waker: Option<&Waker>) -> Option<Recv> {
        let mut sh = self.bus.lock();
        let s = sh.sockets.get_mut(&self.id?)?;
        if let Some(e) = s.error.take() {
            return Some(Err(errno(e)));
        }
        if let Some(r) = s.queue.pop_front() {
            return Some(Ok(Ok(r)));
        }
        if let Some(w) = waker {
            s.waker = Some(w.clone());
        }
        None
    }

    /// One send; `Err(None)` when the queue is full, with `waker` registered for room.
    fn send_now(&self, frame: &Frame, waker: Option<&Waker>) -> Option<Result<(), Option<i32>>> {
        let mut sh = self.bus.lock();
        let id = self.id?;
        let generation = sh.sockets.get(&id)?.generation;
        let now = sh.now();
        let i = sh.iface(&self.name);
        if !i.exists || i.generation != generation {
            // Unbound: the interface it was bound to is gone.
            return Some(Err(Some(nix::libc::ENXIO)));
        }
        if !i.up {
            return Some(Err(Some(nix::libc::ENETDOWN)));
        }
        match &mut i.tx_room {
            Some(0) => {
                if let Some(w) = waker {
                    i.tx_waiters.push(w.clone());
                }
                return Some(Err(None));
            }
            Some(n) => *n -= 1,
            None => {}
        }
        i.sent.push((now, *frame));
        let wake = sh.deliver(&self.name, frame, Some(kernel_stamp(now)), Some(id));
        drop(sh);
        wake_all(wake);
        Some(Ok(()))
    }
}

impl Drop for FakeSocket {
    fn drop(&mut self) {
        self.close();
    }
}

impl LinkSocket for FakeSocket {
    fn name(&self) -> &str {
        &self.name
    }

    fn is_open(&self) -> bool {
        self.id.is_some()
    }

    fn poll_recv(&mut self, cx: &mut Context<'_>) -> Poll<Recv> {
        match self.recv_now(Some(cx.waker())) {
            Some(r) => Poll::Ready(r),
            None => Poll::Pending,
        }
    }

    fn try_recv(&mut self) -> Recv {
        self.recv_now(None)
            .unwrap_or_else(|| Err(io::ErrorKind::WouldBlock.into()))
    }

    fn try_send(&mut self, frame: &Frame) -> Option<io::Result<()>> {
        Some(match self.send_now(frame, None)? {
            Ok(()) => Ok(()),
            Err(e) => Err(errno(e.unwrap_or(nix::libc::ENOBUFS))),
        })
    }

    fn poll_send(&mut self, cx: &mut Context<'_>, frame: &Frame) -> Poll<Option<io::Result<()>>> {
        match self.send_now(frame, Some(cx.waker())) {
            None => Poll::Ready(None),
            Some(Ok(())) => Poll::Ready(Some(Ok(()))),
            Some(Err(Some(e))) => Poll::Ready(Some(Err(errno(e)))),
            Some(Err(None)) => Poll::Pending,
        }
    }

    fn take_error(&self) -> io::Result<Option<io::Error>> {
        let Some(id) = self.id else {
            return Ok(None);
        };
        let mut sh = self.bus.lock();
        Ok(sh
            .sockets
            .get_mut(&id)
            .and_then(|s| s.error.take())
            .map(errno))
    }

    fn drops(&self) -> io::Result<u32> {
        let id = self.id.ok_or_else(Self::closed)?;
        let sh = self.bus.lock();
        sh.sockets
            .get(&id)
            .map(|s| s.drops)
            .ok_or_else(Self::closed)
    }

    fn rcvbuf(&self) -> io::Result<usize> {
        let id = self.id.ok_or_else(Self::closed)?;
        let sh = self.bus.lock();
        sh.sockets
            .get(&id)
            .map(|s| s.rcvbuf)
            .ok_or_else(Self::closed)
    }

    fn close(&mut self) {
        if let Some(id) = self.id.take() {
            self.bus.lock().sockets.remove(&id);
        }
    }

    fn reopen(&mut self) -> io::Result<()> {
        self.close();
        let mut sh = self.bus.lock();
        let generation = match sh.ifaces.get_mut(&self.name) {
            Some(i) if i.exists => {
                i.sockets_opened += 1;
                i.generation
            }
            _ => {
                let e = errno(nix::libc::ENODEV);
                return Err(io::Error::new(e.kind(), format!("{}: {e}", self.name)));
            }
        };
        let id = sh.next_socket;
        sh.next_socket += 1;
        sh.sockets.insert(
            id,
            Sock {
                iface: self.name.clone(),
                generation,
                receive: self.opts.receive,
                // The kernel doubles what is asked for.
                rcvbuf: self.opts.rcvbuf.map_or(RCVBUF_DEFAULT, |b| 2 * b),
                queue: VecDeque::new(),
                drops: 0,
                error: None,
                waker: None,
            },
        );
        self.id = Some(id);
        Ok(())
    }

    fn is_up(&self) -> io::Result<bool> {
        let sh = self.bus.lock();
        Ok(sh.ifaces.get(&self.name).is_some_and(|i| i.exists && i.up))
    }

    fn rx_dropped(&self) -> io::Result<u64> {
        let sh = self.bus.lock();
        match sh.ifaces.get(&self.name) {
            Some(i) if i.exists => Ok(i.rx_dropped),
            _ => Err(io::ErrorKind::NotFound.into()),
        }
    }

    fn now(&self) -> f64 {
        self.bus.now()
    }
}

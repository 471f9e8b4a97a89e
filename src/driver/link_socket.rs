//! What a [`Link`](super::link::Link) needs of one interface's socket, as a trait: the kernel's
//! SocketCAN socket ([`KernelSocket`]) in the product, an in-memory bus
//! ([`super::fake::FakeBus`]) in host tests, so the daemon and the rig run in-process without
//! CAN in the kernel (as mini-redis's server takes its listener from its caller).
//!
//! The trait is the interface, not only its socket: the socket may be closed and opened again
//! (an interface deleted and re-created needs a new one), and the interface's own state (up,
//! `rx_dropped`) and the clock its receive stamps are on come through it too.

use super::socket::{self, CanLink, LinkOptions, RawFrameError, Received};
use crate::can::frame::Frame;
use std::io;
use std::task::{Context, Poll};

/// A received frame, or why a read was not one (the outer error is the socket's).
pub type Recv = io::Result<Result<Received, RawFrameError>>;

/// One CAN interface and the socket a driver holds on it (or does not, after closing it).
pub trait LinkSocket: Send {
    /// The interface's name.
    fn name(&self) -> &str;
    /// Whether a socket is open.
    fn is_open(&self) -> bool;
    /// Receives one frame, registering `cx` for readiness when none is queued. `Pending`
    /// (without a wake-up to come) when no socket is open.
    fn poll_recv(&mut self, cx: &mut Context<'_>) -> Poll<Recv>;
    /// Receives one frame if one is queued, without waiting: `Err(WouldBlock)` otherwise, and
    /// when no socket is open.
    fn try_recv(&mut self) -> Recv;
    /// Sends one frame without waiting; `None` when no socket is open. A full queue is an error
    /// [`socket::is_busy`] recognises.
    fn try_send(&mut self, frame: &Frame) -> Option<io::Result<()>>;
    /// Sends one frame, waiting (with `cx`) while the queue is full; `None` when no socket is
    /// open.
    fn poll_send(&mut self, cx: &mut Context<'_>, frame: &Frame) -> Poll<Option<io::Result<()>>>;
    /// The socket's pending error, cleared by reading it (how the kernel reports an interface
    /// set down or deleted); `Ok(None)` when no socket is open.
    fn take_error(&self) -> io::Result<Option<io::Error>>;
    /// The socket's cumulative drop count (the number `SO_RXQ_OVFL` reports); an error when no
    /// socket is open.
    fn drops(&self) -> io::Result<u32>;
    /// The receive buffer granted, in bytes; an error when no socket is open.
    fn rcvbuf(&self) -> io::Result<usize>;
    /// Closes the socket (its drop count goes with it).
    fn close(&mut self);
    /// Opens a new socket on the interface (replacing any open one).
    fn reopen(&mut self) -> io::Result<()>;
    /// Whether the interface exists and is administratively up.
    fn is_up(&self) -> io::Result<bool>;
    /// The interface's `rx_dropped` counter: frames dropped before any socket saw them. It
    /// restarts at 0 when the interface is re-created.
    fn rx_dropped(&self) -> io::Result<u64>;
    /// Now on the clock of the receive stamps (CLOCK_REALTIME for the kernel), in seconds. The
    /// links of one driver share it; the driver's own clock is this one.
    fn now(&self) -> f64;
}

/// A SocketCAN socket on a named interface, reopened by name.
#[derive(Debug)]
pub struct KernelSocket {
    name: String,
    opts: LinkOptions,
    sock: Option<CanLink>,
}

impl KernelSocket {
    /// Opens a socket on interface `name` ([`CanLink::open`]).
    pub fn open(name: &str, opts: LinkOptions) -> io::Result<Self> {
        Ok(KernelSocket {
            name: name.to_string(),
            opts,
            sock: Some(CanLink::open(name, opts)?),
        })
    }

    fn closed() -> io::Error {
        io::Error::new(io::ErrorKind::NotConnected, "socket closed")
    }
}

impl LinkSocket for KernelSocket {
    fn name(&self) -> &str {
        &self.name
    }

    fn is_open(&self) -> bool {
        self.sock.is_some()
    }

    fn poll_recv(&mut self, cx: &mut Context<'_>) -> Poll<Recv> {
        match &self.sock {
            Some(s) => s.poll_recv(cx),
            None => Poll::Pending,
        }
    }

    fn try_recv(&mut self) -> Recv {
        match &self.sock {
            Some(s) => s.try_recv(),
            None => Err(io::ErrorKind::WouldBlock.into()),
        }
    }

    fn try_send(&mut self, frame: &Frame) -> Option<io::Result<()>> {
        self.sock.as_ref().map(|s| s.try_send(frame))
    }

    fn poll_send(&mut self, cx: &mut Context<'_>, frame: &Frame) -> Poll<Option<io::Result<()>>> {
        match &self.sock {
            Some(s) => s.poll_send(cx, frame).map(Some),
            None => Poll::Ready(None),
        }
    }

    fn take_error(&self) -> io::Result<Option<io::Error>> {
        match &self.sock {
            Some(s) => s.take_error(),
            None => Ok(None),
        }
    }

    fn drops(&self) -> io::Result<u32> {
        self.sock.as_ref().ok_or_else(Self::closed)?.drops()
    }

    fn rcvbuf(&self) -> io::Result<usize> {
        self.sock.as_ref().ok_or_else(Self::closed)?.rcvbuf()
    }

    fn close(&mut self) {
        self.sock = None;
    }

    fn reopen(&mut self) -> io::Result<()> {
        self.sock = Some(CanLink::open(&self.name, self.opts)?);
        Ok(())
    }

    fn is_up(&self) -> io::Result<bool> {
        socket::is_up(&self.name)
    }

    fn rx_dropped(&self) -> io::Result<u64> {
        socket::rx_dropped(&self.name)
    }

    fn now(&self) -> f64 {
        socket::realtime_now()
    }
}

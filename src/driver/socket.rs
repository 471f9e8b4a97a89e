//! SocketCAN transport for tokio: our [`Frame`] in and out of a raw CAN socket, with the kernel's
//! receive timestamp and the socket's drop count.
//!
//! socketcan 4 opens and configures the socket; receiving is our own `recvmsg` (through nix)
//! because one call must return the frame, its `SCM_TIMESTAMPING` software stamp and the
//! `SO_RXQ_OVFL` drop counter together, and socketcan parses only the stamps. Frames are
//! converted from and to the kernel's `can_frame`/`canfd_frame` bytes here, without heap.
//!
//! What the kernel does (seen on vcan, Linux 6.1; see docs/vcan.md):
//! - Receive stamps are CLOCK_REALTIME arrival times. Stamping is switched on lazily after the
//!   first socket asks, so the first frames after [`CanLink::open`] may carry none: such a frame
//!   comes back with `kernel_time: None`, and the caller decides (the daemon uses the read time
//!   and counts it).
//! - `SO_RXQ_OVFL` is a cumulative count per socket of frames dropped at its full receive queue,
//!   delivered only with frames queued after a drop. Drops before any socket (the kernel's input
//!   backlog) are in the interface's `rx_dropped` ([`rx_dropped`]).
//! - On `ip link set down`, a bound socket's next read fails once with `ENETDOWN` and writes
//!   fail with `ENETDOWN`; binding to a downed interface succeeds. After `up` the same socket
//!   works again; a deleted and re-created interface needs a new socket.

use crate::can::frame::{
    CAN_ERR_FLAG, CAN_ERR_MASK, CAN_MAX_DLEN, CANFD_MAX_DLEN, CanId, Frame, FrameKind,
};
use nix::sys::socket::{ControlMessageOwned, MsgFlags, recvmsg};
use socketcan::{CanFdSocket, Socket, SocketOptions};
use std::io::{self, IoSliceMut, Write};
use std::os::fd::AsRawFd;
use std::task::{Context, Poll, ready};
use std::time::{SystemTime, UNIX_EPOCH};
use tokio::io::unix::AsyncFd;

/// `sizeof(struct can_frame)`: what a read of a classic frame returns.
pub const CAN_MTU: usize = 16;
/// `sizeof(struct canfd_frame)`.
pub const CANFD_MTU: usize = 72;

const CAN_EFF_FLAG: u32 = 0x8000_0000;
const CAN_RTR_FLAG: u32 = 0x4000_0000;
const CAN_EFF_MASK: u32 = 0x1FFF_FFFF;
const CAN_SFF_MASK: u32 = 0x7FF;
/// Valid CAN FD payload lengths; the kernel never delivers others, but a read is not trusted.
const FD_LENGTHS: [usize; 16] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64];

/// One received frame and what the kernel said about it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Received {
    pub frame: Frame,
    /// Kernel software receive stamp (CLOCK_REALTIME, s since the epoch, whole µs as candump has
    /// it), if the frame had one.
    pub kernel_time: Option<f64>,
    /// The socket's cumulative `SO_RXQ_OVFL` drop count, when the kernel sent it with this frame.
    pub drops: Option<u32>,
}

/// Why bytes read from a CAN socket are not a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum RawFrameError {
    #[error("read of {0} bytes is neither a CAN ({CAN_MTU}) nor a CAN FD ({CANFD_MTU}) frame")]
    Size(usize),
    #[error("frame truncated by the kernel (MSG_TRUNC)")]
    Truncated,
}

/// Options of [`CanLink::open`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LinkOptions {
    /// Receive frames (with stamps, drop counts and error frames). A send-only link installs a
    /// drop-all filter instead, so frames nobody reads never fill its queue.
    pub receive: bool,
    /// Receive buffer to ask for, in bytes (`SO_RCVBUFFORCE` where permitted, else
    /// `SO_RCVBUF`, which the kernel caps at `net.core.rmem_max`), or the system default.
    pub rcvbuf: Option<usize>,
}

impl Default for LinkOptions {
    fn default() -> Self {
        LinkOptions {
            receive: true,
            rcvbuf: None,
        }
    }
}

/// A raw CAN socket bound to one interface, registered with tokio. Classic and FD frames are
/// received; error frames too (every error class is enabled).
#[derive(Debug)]
pub struct CanLink {
    fd: AsyncFd<CanFdSocket>,
    name: String,
}

/// Control-message space for one `SCM_TIMESTAMPING` (3 timespecs) and one `SO_RXQ_OVFL` (u32),
/// with room to spare; aligned like `struct cmsghdr` as the kernel writes it in place.
#[repr(C, align(8))]
struct CmsgBuf([u8; 256]);

impl CanLink {
    /// Opens a socket on interface `name`, enables FD frames, error frames, software receive
    /// stamps and `SO_RXQ_OVFL` (when receiving), and makes it non-blocking.
    pub fn open(name: &str, opts: LinkOptions) -> io::Result<Self> {
        let sock = CanFdSocket::open(name).map_err(|e| {
            // The two failures a new rig meets first, with what to do about them.
            use nix::errno::Errno;
            let hint = match e.raw_os_error().map(Errno::from_raw) {
                Some(Errno::ENODEV) => {
                    "; there is no interface of that name (`ip link show`; a virtual bus: \
                     `sudo ./vcan-scripts/setup-vcan`, or `sudo modprobe vcan && sudo ip link add \
                     NAME type vcan && sudo ip link set NAME up`)"
                }
                Some(Errno::EAFNOSUPPORT) => {
                    "; this kernel has no SocketCAN (`sudo modprobe can can-raw`; without CAN \
                     modules at all, `./vcan-scripts/run-vcan-suite` runs the tests in a QEMU guest)"
                }
                _ => "",
            };
            io::Error::new(e.kind(), format!("{name}: {e}{hint}"))
        })?;
        let ctx = |what: &str| {
            let what = what.to_string();
            move |e: io::Error| io::Error::new(e.kind(), format!("{name}: {what}: {e}"))
        };
        if opts.receive {
            use socketcan::timestamp::{SOF_TIMESTAMPING_RX_SOFTWARE, SOF_TIMESTAMPING_SOFTWARE};
            // Asked for at open, before traffic: the kernel enables stamping lazily.
            sock.set_timestamping(SOF_TIMESTAMPING_RX_SOFTWARE | SOF_TIMESTAMPING_SOFTWARE)
                .map_err(ctx("SO_TIMESTAMPING"))?;
            sock.set_socket_option_int(libc_consts::SOL_SOCKET, libc_consts::SO_RXQ_OVFL, 1)
                .map_err(ctx("SO_RXQ_OVFL"))?;
            sock.set_error_filter_accept_all()
                .map_err(ctx("CAN_RAW_ERR_FILTER"))?;
            if let Some(bytes) = opts.rcvbuf {
                let v = i32::try_from(bytes).unwrap_or(i32::MAX);
                // SO_RCVBUFFORCE may exceed net.core.rmem_max but needs CAP_NET_ADMIN; without
                // it the plain option gives what the system allows.
                let forced = sock.set_socket_option_int(libc_consts::SOL_SOCKET, SO_RCVBUFFORCE, v);
                if forced.is_err() {
                    sock.set_socket_option_int(libc_consts::SOL_SOCKET, libc_consts::SO_RCVBUF, v)
                        .map_err(ctx("SO_RCVBUF"))?;
                }
            }
        } else {
            sock.set_filter_drop_all().map_err(ctx("CAN_RAW_FILTER"))?;
            sock.set_error_filter_drop_all()
                .map_err(ctx("CAN_RAW_ERR_FILTER"))?;
        }
        sock.set_nonblocking(true).map_err(ctx("O_NONBLOCK"))?;
        // SAFETY: `CanFdSocket` owns its descriptor (a socket2::Socket) and closes it only when
        // dropped, which the AsyncFd does after deregistering; `as_raw_fd` always returns that
        // same descriptor, and this module never swaps the socket out (no `get_mut`).
        let fd =
            unsafe { AsyncFd::register(sock) }.map_err(|e| ctx("register with tokio")(e.into()))?;
        Ok(CanLink {
            fd,
            name: name.to_string(),
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// Receives one frame, waiting for readiness through tokio.
    pub fn poll_recv(
        &self,
        cx: &mut Context<'_>,
    ) -> Poll<io::Result<Result<Received, RawFrameError>>> {
        loop {
            let mut guard = ready!(self.fd.poll_read_ready(cx))?;
            match guard.try_io(|inner| recv_one(inner.get_ref().as_raw_fd())) {
                Ok(r) => return Poll::Ready(r),
                // WouldBlock: readiness was stale and is now cleared; wait again.
                Err(_would_block) => continue,
            }
        }
    }

    /// Receives one frame.
    pub async fn recv(&self) -> io::Result<Result<Received, RawFrameError>> {
        std::future::poll_fn(|cx| self.poll_recv(cx)).await
    }

    /// Receives one frame if one is queued, without waiting: `Err(WouldBlock)` otherwise.
    pub fn try_recv(&self) -> io::Result<Result<Received, RawFrameError>> {
        recv_one(self.fd.get_ref().as_raw_fd())
    }

    /// The socket's drop count (`sk_drops`, the number `SO_RXQ_OVFL` reports) read with
    /// `SO_MEMINFO`: unlike the control message it needs no frame after the drops to be seen.
    pub fn drops(&self) -> io::Result<u32> {
        let mut buf = [0u8; 4 * SK_MEMINFO_VARS];
        let n = self.fd.get_ref().get_socket_option_bytes(
            libc_consts::SOL_SOCKET,
            SO_MEMINFO,
            &mut buf,
        )?;
        let at = 4 * SK_MEMINFO_DROPS;
        if n < at + 4 {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!("{}: SO_MEMINFO returned {n} bytes", self.name),
            ));
        }
        Ok(u32::from_ne_bytes([
            buf[at],
            buf[at + 1],
            buf[at + 2],
            buf[at + 3],
        ]))
    }

    /// The receive buffer the kernel granted (`SO_RCVBUF`: twice what was asked for, within the
    /// system's limits), in bytes.
    pub fn rcvbuf(&self) -> io::Result<usize> {
        let v = self
            .fd
            .get_ref()
            .get_socket_option_int(libc_consts::SOL_SOCKET, libc_consts::SO_RCVBUF)?;
        Ok(usize::try_from(v).unwrap_or(0))
    }

    /// The socket's pending error (`SO_ERROR`), cleared by reading it. The kernel reports an
    /// interface set down (`ENETDOWN`) or deleted (`ENODEV`) this way; epoll signals it as
    /// EPOLLERR, which does not wake a tokio reader waiting for readability, so the daemon
    /// polls this.
    pub fn take_error(&self) -> io::Result<Option<io::Error>> {
        self.fd.get_ref().as_raw_socket().take_error()
    }

    /// Sends one frame without waiting. A full queue is `WouldBlock` (socket buffer) or
    /// `ENOBUFS` (device queue, as real CAN drivers report it); see [`is_busy`].
    pub fn try_send(&self, frame: &Frame) -> io::Result<()> {
        let mut buf = [0u8; CANFD_MTU];
        let n = encode(frame, &mut buf);
        let written = self.fd.get_ref().as_raw_socket().write(&buf[..n])?;
        if written != n {
            // A raw CAN socket writes a whole frame or fails; anything else is a kernel surprise.
            return Err(io::Error::other(format!(
                "{}: short write of {written}/{n} bytes",
                self.name
            )));
        }
        Ok(())
    }

    /// Sends one frame, waiting through tokio (with `cx`) for the socket to become writable
    /// when its buffer is full.
    pub fn poll_send(&self, cx: &mut Context<'_>, frame: &Frame) -> Poll<io::Result<()>> {
        loop {
            let mut guard = ready!(self.fd.poll_write_ready(cx))?;
            match guard.try_io(|_| self.try_send(frame)) {
                Ok(r) => return Poll::Ready(r),
                // WouldBlock: readiness was stale and is now cleared; wait again.
                Err(_would_block) => continue,
            }
        }
    }

    /// Sends one frame, waiting for the socket to become writable when its buffer is full.
    pub async fn send(&self, frame: &Frame) -> io::Result<()> {
        std::future::poll_fn(|cx| self.poll_send(cx, frame)).await
    }
}

/// True for the errors that mean "queue full, try later" rather than a broken link.
pub fn is_busy(e: &io::Error) -> bool {
    e.kind() == io::ErrorKind::WouldBlock
        || e.raw_os_error() == Some(nix::errno::Errno::ENOBUFS as i32)
}

/// True for `ENETDOWN`: the interface is set down; a socket bound to it works again after `up`.
pub fn is_net_down(e: &io::Error) -> bool {
    e.raw_os_error() == Some(nix::errno::Errno::ENETDOWN as i32)
}

/// True for the errors of a link that went away (interface down, deleted, unbound).
pub fn is_link_down(e: &io::Error) -> bool {
    use nix::errno::Errno;
    matches!(e.raw_os_error(), Some(c) if [Errno::ENETDOWN, Errno::ENODEV, Errno::ENXIO, Errno::ENETUNREACH].iter().any(|x| *x as i32 == c))
}

/// The socket constants socketcan's option setters take (libc values, via nix's re-export).
mod libc_consts {
    pub use nix::libc::{SO_RCVBUF, SO_RXQ_OVFL, SOL_SOCKET};
}

/// `SO_MEMINFO` (asm-generic value, which every architecture below uses; libc lacks it) and the
/// layout of its answer: `SK_MEMINFO_VARS` u32s, drops at index 8.
#[cfg(any(
    target_arch = "x86_64",
    target_arch = "x86",
    target_arch = "aarch64",
    target_arch = "arm",
    target_arch = "riscv64"
))]
const SO_MEMINFO: i32 = 55;
/// `SO_RCVBUFFORCE`, asm-generic value (libc has it only for Android).
#[cfg(any(
    target_arch = "x86_64",
    target_arch = "x86",
    target_arch = "aarch64",
    target_arch = "arm",
    target_arch = "riscv64"
))]
const SO_RCVBUFFORCE: i32 = 33;
#[cfg(not(any(
    target_arch = "x86_64",
    target_arch = "x86",
    target_arch = "aarch64",
    target_arch = "arm",
    target_arch = "riscv64"
)))]
compile_error!("SO_MEMINFO: check its value in the kernel's asm/socket.h for this architecture");
const SK_MEMINFO_VARS: usize = 9;
const SK_MEMINFO_DROPS: usize = 8;

/// One `recvmsg` on a non-blocking CAN socket.
fn recv_one(fd: std::os::fd::RawFd) -> io::Result<Result<Received, RawFrameError>> {
    let mut buf = [0u8; CANFD_MTU];
    let mut cmsg = CmsgBuf([0; 256]);
    let (bytes, truncated, stamp, drops) = {
        let mut iov = [IoSliceMut::new(&mut buf)];
        let msg = recvmsg::<()>(fd, &mut iov, Some(&mut cmsg.0), MsgFlags::MSG_DONTWAIT)
            .map_err(io::Error::from)?;
        let mut stamp = None;
        let mut drops = None;
        // A truncated control area (cmsgs() fails) only loses the stamp and drop count.
        if let Ok(it) = msg.cmsgs() {
            for c in it {
                match c {
                    ControlMessageOwned::ScmTimestampsns(ts) => {
                        let (s, ns) = (ts.system.tv_sec(), ts.system.tv_nsec());
                        // An all-zero software stamp means the frame was not stamped.
                        // Whole microseconds, truncated as the kernel's timeval (SO_TIMESTAMP,
                        // candump's) truncates: a candump beside the daemon, its record and the
                        // engine then hold the same time for every frame.
                        if s > 0 || ns > 0 {
                            stamp = Some(s as f64 + (ns / 1000) as f64 * 1e-6);
                        }
                    }
                    ControlMessageOwned::RxqOvfl(n) => drops = Some(n),
                    _ => {}
                }
            }
        }
        (
            msg.bytes,
            msg.flags.contains(MsgFlags::MSG_TRUNC),
            stamp,
            drops,
        )
    };
    if truncated {
        return Ok(Err(RawFrameError::Truncated));
    }
    Ok(decode(&buf[..bytes.min(CANFD_MTU)]).map(|frame| Received {
        frame,
        kernel_time: stamp,
        drops,
    }))
}

fn can_id(raw: u32) -> CanId {
    if raw & CAN_EFF_FLAG != 0 {
        CanId::Extended(raw & CAN_EFF_MASK)
    } else {
        CanId::Standard((raw & CAN_SFF_MASK) as u16)
    }
}

/// A frame from the bytes of a `struct can_frame` (16) or `struct canfd_frame` (72), as read
/// from a raw socket. Lengths the kernel would never produce are clamped, not trusted.
pub fn decode(b: &[u8]) -> Result<Frame, RawFrameError> {
    let raw = match b.len() {
        CAN_MTU | CANFD_MTU => u32::from_ne_bytes([b[0], b[1], b[2], b[3]]),
        n => return Err(RawFrameError::Size(n)),
    };
    if b.len() == CANFD_MTU {
        let len = usize::from(b[4]).min(CANFD_MAX_DLEN);
        let len = FD_LENGTHS
            .iter()
            .copied()
            .find(|&l| l >= len)
            .unwrap_or(CANFD_MAX_DLEN);
        // fd() only fails on a payload beyond 64 bytes, which `len` cannot be.
        return Ok(Frame::fd(can_id(raw), b[5], &b[8..8 + len]).unwrap_or(Frame::EMPTY));
    }
    let len = usize::from(b[4]).min(CAN_MAX_DLEN);
    let data = &b[8..8 + len];
    if raw & CAN_ERR_FLAG != 0 {
        // The class is masked to CAN_ERR_MASK and the payload is ≤ 8 bytes: cannot fail.
        return Ok(Frame::error(raw & CAN_ERR_MASK, data).unwrap_or(Frame::EMPTY));
    }
    let len8 = b[7];
    let f = if raw & CAN_RTR_FLAG != 0 {
        Frame::remote(can_id(raw), len as u8)
    } else {
        Frame::classic(can_id(raw), data)
    };
    // Both constructors accept any id and ≤ 8 bytes.
    let f = f.unwrap_or(Frame::EMPTY);
    // A raw DLC of 9..15 is carried only on an 8-byte frame; anything else is ignored.
    Ok(if len == CAN_MAX_DLEN && (9..=15).contains(&len8) {
        f.with_len8_dlc(len8).unwrap_or(f)
    } else {
        f
    })
}

/// Writes `frame` as kernel bytes into `buf`; returns the length to send (16 or 72).
pub fn encode(frame: &Frame, buf: &mut [u8; CANFD_MTU]) -> usize {
    *buf = [0; CANFD_MTU];
    let mut raw = match frame.id() {
        CanId::Standard(id) => u32::from(id) & CAN_SFF_MASK,
        CanId::Extended(id) => (id & CAN_EFF_MASK) | CAN_EFF_FLAG,
    };
    let n = match frame.kind() {
        FrameKind::Fd { flags } => {
            buf[5] = flags;
            CANFD_MTU
        }
        FrameKind::Classic { len8_dlc } => {
            buf[7] = len8_dlc;
            CAN_MTU
        }
        FrameKind::Remote { len8_dlc } => {
            raw |= CAN_RTR_FLAG;
            buf[7] = len8_dlc;
            CAN_MTU
        }
        FrameKind::Error => {
            raw = (frame.id().raw() & CAN_ERR_MASK) | CAN_ERR_FLAG;
            CAN_MTU
        }
    };
    buf[..4].copy_from_slice(&raw.to_ne_bytes());
    buf[4] = frame.len() as u8;
    let data = frame.data();
    buf[8..8 + data.len()].copy_from_slice(data);
    n
}

/// Now on CLOCK_REALTIME, the clock of kernel receive stamps, in seconds since the epoch.
pub fn realtime_now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

/// The interface's `rx_dropped` counter (`/sys/class/net/NAME/statistics/rx_dropped`): frames
/// the kernel dropped before any socket saw them.
pub fn rx_dropped(name: &str) -> io::Result<u64> {
    let path = format!("/sys/class/net/{name}/statistics/rx_dropped");
    let text = std::fs::read_to_string(&path)?;
    text.trim()
        .parse()
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, format!("{path}: {e}")))
}

/// Whether the interface exists and is administratively up (`IFF_UP` in
/// `/sys/class/net/NAME/flags`). `Ok(false)` when it does not exist.
pub fn is_up(name: &str) -> io::Result<bool> {
    let path = format!("/sys/class/net/{name}/flags");
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(e),
    };
    let flags = u32::from_str_radix(text.trim().trim_start_matches("0x"), 16)
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, format!("{path}: {e}")))?;
    Ok(flags & 1 != 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip(f: Frame) {
        let mut buf = [0u8; CANFD_MTU];
        let n = encode(&f, &mut buf);
        assert_eq!(decode(&buf[..n]), Ok(f), "{f:?}");
    }

    #[test]
    fn frames_round_trip_through_kernel_bytes() {
        round_trip(Frame::classic(CanId::Standard(0x123), &[1, 2, 3]).unwrap());
        round_trip(Frame::classic(CanId::Standard(0x7FF), &[]).unwrap());
        round_trip(Frame::classic(CanId::Extended(0x1FFF_FFFF), &[0xFF; 8]).unwrap());
        round_trip(
            Frame::classic(CanId::Standard(1), &[0; 8])
                .unwrap()
                .with_len8_dlc(12)
                .unwrap(),
        );
        round_trip(Frame::remote(CanId::Standard(0x321), 4).unwrap());
        round_trip(Frame::remote(CanId::Extended(0x1234), 0).unwrap());
        round_trip(Frame::error(0x80, &[0, 0, 0, 0, 0, 0, 0, 0]).unwrap());
        round_trip(Frame::fd(CanId::Extended(0x42), 0x05, &[7; 64]).unwrap());
        round_trip(Frame::fd(CanId::Standard(0x42), 0x04, &[7; 12]).unwrap());
    }

    #[test]
    fn kernel_layout_is_can_frame() {
        let mut buf = [0u8; CANFD_MTU];
        let f = Frame::classic(CanId::Extended(0x1ABC), &[0xAA, 0xBB]).unwrap();
        assert_eq!(encode(&f, &mut buf), CAN_MTU);
        assert_eq!(
            u32::from_ne_bytes(buf[..4].try_into().unwrap()),
            0x8000_1ABC
        );
        assert_eq!(buf[4], 2);
        assert_eq!(&buf[8..10], &[0xAA, 0xBB]);
        let e = Frame::error(0x04, &[0; 8]).unwrap();
        encode(&e, &mut buf);
        assert_eq!(
            u32::from_ne_bytes(buf[..4].try_into().unwrap()),
            0x2000_0004
        );
    }

    #[test]
    fn hostile_bytes_never_panic() {
        assert_eq!(decode(&[0; 3]), Err(RawFrameError::Size(3)));
        // DLC 200 on a classic frame and 255 on an FD frame are clamped.
        let mut b = [0xFFu8; CANFD_MTU];
        let f = decode(&b[..CAN_MTU]).unwrap();
        assert!(f.is_error() && f.len() == 8);
        b[0..4].copy_from_slice(&0x8000_0001u32.to_ne_bytes());
        let f = decode(&b).unwrap();
        assert!(f.is_fd() && f.len() == 64);
        b[4] = 9; // not an FD length: rounded up to 12
        assert_eq!(decode(&b).unwrap().len(), 12);
        let mut c = [0u8; CAN_MTU];
        c[0..4].copy_from_slice(&(0x4000_0123u32).to_ne_bytes());
        c[4] = 200;
        let f = decode(&c).unwrap();
        assert!(f.is_remote() && f.len() == 8);
    }
}

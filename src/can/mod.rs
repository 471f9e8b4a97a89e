//! CAN frames, candump `-L` logs and SocketCAN error frames: data and Read/Write only; the
//! sockets that carry them are in `driver/socket.rs`.

pub mod candump;
pub mod error_frame;
pub mod frame;

pub use candump::{Iface, LineError, LogReader, LogRecord, LogWriter, Timestamp};
pub use frame::{CanId, Frame, FrameError, FrameKind};

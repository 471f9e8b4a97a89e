//! What one log line holds, in fixed-size storage.

use std::fmt;

use super::error::ParseError;
use crate::can::frame::Frame;

/// A log timestamp; `digits` (6 or 9 in can-utils logs) is kept so a rewrite is identical.
/// `digits` 0 marks a line that had no time at all (candump screen output without `-t`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Timestamp {
    pub secs: u64,
    pub nanos: u32,
    pub digits: u8,
}

impl Timestamp {
    pub fn from_micros(us: u64) -> Self {
        Timestamp {
            secs: us / 1_000_000,
            nanos: (us % 1_000_000) as u32 * 1000,
            digits: 6,
        }
    }

    /// Seconds rounded to the microsecond (negative times clamp to 0), as candump writes them.
    pub fn from_secs_f64(t: f64) -> Self {
        Self::from_micros((t.max(0.0) * 1e6).round() as u64)
    }

    pub fn as_secs_f64(self) -> f64 {
        self.secs as f64 + f64::from(self.nanos) * 1e-9
    }
}

/// candump `-x`: whether the frame was received or sent by this host.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    Rx,
    Tx,
}

/// A SocketCAN interface name, stored inline: Linux limits them to 15 bytes (IFNAMSIZ), so
/// a record needs no heap and no borrow of the line it came from.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Iface {
    len: u8,
    bytes: [u8; 15],
}

impl Iface {
    pub fn new(name: &str) -> Result<Self, ParseError> {
        Self::from_bytes(name.as_bytes())
    }

    pub(super) fn from_bytes(b: &[u8]) -> Result<Self, ParseError> {
        if b.len() > 15 {
            return Err(ParseError::IfaceLong(b.len()));
        }
        std::str::from_utf8(b).map_err(|_| ParseError::IfaceUtf8)?;
        let mut bytes = [0u8; 15];
        bytes[..b.len()].copy_from_slice(b);
        Ok(Iface {
            len: b.len() as u8,
            bytes,
        })
    }

    /// Overwrites in place, skipping the copy when the name is unchanged (the usual case in
    /// a log, and a store-forwarding stall avoided on the hot path).
    pub(super) fn set(&mut self, b: &[u8]) -> Result<(), ParseError> {
        // A byte loop: names are a few bytes and a memcmp call costs more than the compare.
        if b.len() == usize::from(self.len) && b.iter().zip(&self.bytes).all(|(x, y)| x == y) {
            return Ok(());
        }
        *self = Self::from_bytes(b)?;
        Ok(())
    }

    /// The name's bytes (UTF-8, validated at construction), without checking them again:
    /// for writers that copy the name on every line.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes[..usize::from(self.len)]
    }

    pub fn as_str(&self) -> &str {
        // Validated at construction; the fallback is unreachable but keeps this total.
        std::str::from_utf8(&self.bytes[..usize::from(self.len)]).unwrap_or("")
    }
}

impl fmt::Debug for Iface {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}", self.as_str())
    }
}

impl fmt::Display for Iface {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogRecord {
    pub time: Timestamp,
    pub iface: Iface,
    pub frame: Frame,
    pub direction: Option<Direction>,
}

impl LogRecord {
    /// A record for the writer; fails only on an interface name longer than 15 bytes.
    pub fn new(time: Timestamp, iface: &str, frame: Frame) -> Result<Self, ParseError> {
        Ok(LogRecord {
            time,
            iface: Iface::new(iface)?,
            frame,
            direction: None,
        })
    }
}

pub(super) const EMPTY_RECORD: LogRecord = LogRecord {
    time: Timestamp {
        secs: 0,
        nanos: 0,
        digits: 6,
    },
    iface: Iface {
        len: 0,
        bytes: [0; 15],
    },
    frame: Frame::EMPTY,
    direction: None,
};

//! candump's screen output (what `candump vcan0` prints without `-L`), read as well as the log
//! format:
//!
//! ```text
//!   vcan0  123   [4]  DE AD BE EF                        no time
//!  (1436509052.249713)  vcan0  123   [4]  DE AD BE EF    -ta (absolute), -tz (from zero), -td (delta: read as printed)
//!   vcan0  RX - -  123   [4]  DE AD BE EF                -x: direction and FD flags (B, E)
//!   vcan0  12345678  [12]  00 11 … BB                    CAN FD: two-digit length
//!   vcan0  123   [4]  remote request
//!   vcan0  20000080   [8]  00 00 00 00 00 00 00 00   ERRORFRAME
//!   vcan0  123   [2]  41 42                 'AB'         -a: the ASCII column is ignored
//! ```
//!
//! Views that do not carry the bytes in this form (`-tA` date times, `-b` binary, `-S`
//! swapped bytes, `-8` raw DLC) are refused with [`ParseError::Unsupported`], which the reader
//! turns into one error that ends the read, with a hint to record with `candump -L`.

use super::error::ParseError;
use super::lex::{nibble, parse_time};
use super::record::{Direction, LogRecord, Timestamp};
use crate::can::frame::{
    CAN_ERR_FLAG, CAN_ERR_MASK, CAN_MAX_DLEN, CANFD_BRS, CANFD_ESI, CANFD_FDF, CanId, EFF_MAX,
    FrameKind, SFF_MAX,
};

/// A line without a timestamp: no time at all (`digits` 0), not time zero.
pub const NO_TIME: Timestamp = Timestamp {
    secs: 0,
    nanos: 0,
    digits: 0,
};

/// Whether a line that is not a `-L` line has candump's `[len]` column, i.e. is meant to be
/// screen output (so its errors are about that format).
pub(super) fn looks_plain(line: &[u8]) -> bool {
    let mut rest = line;
    while let Some(at) = memchr::memchr(b'[', rest) {
        let tail = &rest[at + 1..];
        let digits = tail
            .iter()
            .take_while(|b| b.is_ascii_alphanumeric())
            .count();
        if (1..=2).contains(&digits) && tail.get(digits) == Some(&b']') {
            return true;
        }
        rest = tail;
    }
    false
}

fn hex_value(tok: &[u8]) -> Option<u32> {
    tok.iter().try_fold(0u32, |acc, &b| {
        Some(acc.wrapping_shl(4) | u32::from(nibble(b)?))
    })
}

const FD_LENGTHS: [usize; 16] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64];

/// Parses one screen-output line into `rec`.
pub(super) fn parse_plain_into(line: &[u8], rec: &mut LogRecord) -> Result<(), ParseError> {
    let mut toks = line
        .split(|b| b.is_ascii_whitespace())
        .filter(|t| !t.is_empty());
    let mut tok = toks.next().ok_or(ParseError::NoIface)?;
    let mut time = NO_TIME;
    if tok.first() == Some(&b'(') {
        if tok.iter().any(|&b| b == b'-' || b == b':') || tok == b"(" {
            return Err(ParseError::Unsupported("date timestamps (-tA)"));
        }
        let (t, end) = parse_time(tok)?;
        if end != tok.len() {
            return Err(ParseError::Timestamp("text after ')'"));
        }
        time = t;
        tok = toks.next().ok_or(ParseError::NoIface)?;
    }
    rec.iface.set(tok)?;
    tok = toks.next().ok_or(ParseError::NoHash)?;
    let mut direction = None;
    let mut fd_flags = 0u8;
    if tok == b"RX" || tok == b"TX" {
        direction = Some(if tok == b"RX" {
            Direction::Rx
        } else {
            Direction::Tx
        });
        for (bit, letter) in [(CANFD_BRS, b'B'), (CANFD_ESI, b'E')] {
            match toks.next() {
                Some([b'-']) => {}
                Some([c]) if *c == letter => fd_flags |= bit,
                _ => return Err(ParseError::Unsupported("unknown -x flag column")),
            }
        }
        tok = toks.next().ok_or(ParseError::NoHash)?;
    }
    let raw = hex_value(tok).ok_or_else(|| {
        ParseError::IdHex(
            tok.iter()
                .find(|b| nibble(**b).is_none())
                .map_or('?', |&b| b as char),
        )
    })?;
    let (id, error) = match tok.len() {
        3 if raw > SFF_MAX => return Err(ParseError::SffRange(raw)),
        3 => (CanId::Standard(raw as u16), false),
        8 if raw & CAN_ERR_FLAG != 0 && raw & !(CAN_ERR_FLAG | CAN_ERR_MASK) == 0 => {
            (CanId::Extended(raw & CAN_ERR_MASK), true)
        }
        8 if raw > EFF_MAX => return Err(ParseError::EffRange(raw)),
        8 => (CanId::Extended(raw), false),
        n => return Err(ParseError::IdDigits(n)),
    };
    let len_tok = toks.next().ok_or(ParseError::PlainLength)?;
    let (len, fd) = match len_tok {
        [b'[', d, b']'] if d.is_ascii_digit() => (usize::from(d - b'0'), false),
        [b'[', a, b, b']'] if a.is_ascii_digit() && b.is_ascii_digit() => {
            (usize::from(a - b'0') * 10 + usize::from(b - b'0'), true)
        }
        [b'[', d, b']'] if d.is_ascii_hexdigit() => {
            return Err(ParseError::Unsupported("raw DLC view (-8)"));
        }
        _ => return Err(ParseError::PlainLength),
    };
    if (!fd && len > CAN_MAX_DLEN) || (fd && !FD_LENGTHS.contains(&len)) {
        return Err(ParseError::PlainLength);
    }
    let kind = match (fd, error) {
        (true, true) => return Err(ParseError::ErrorKind),
        (true, false) => FrameKind::Fd {
            flags: fd_flags | CANFD_FDF,
        },
        (false, true) => FrameKind::Error,
        (false, false) => FrameKind::Classic { len8_dlc: 0 },
    };
    let mut next = toks.next();
    if next == Some(b"remote") {
        if error || fd || toks.next() != Some(b"request") {
            return Err(ParseError::ErrorKind);
        }
        rec.frame.reset(id, FrameKind::Remote { len8_dlc: 0 });
        rec.frame.set_len(len);
        next = toks.next();
    } else {
        rec.frame.reset(id, kind);
        let payload = rec.frame.payload_mut();
        for (i, slot) in payload.iter_mut().take(len).enumerate() {
            let b = next.ok_or(ParseError::PlainBytes { want: len, got: i })?;
            *slot = match b {
                [h, l] => match (nibble(*h), nibble(*l)) {
                    (Some(h), Some(l)) => (h << 4) | l,
                    _ => return Err(ParseError::DataHex(*h as char)),
                },
                _ if b.len() == 8 && b.iter().all(|c| *c == b'0' || *c == b'1') => {
                    return Err(ParseError::Unsupported("binary view (-b)"));
                }
                _ if b.contains(&b'`') => {
                    return Err(ParseError::Unsupported("swapped byte view (-S)"));
                }
                _ => return Err(ParseError::PlainBytes { want: len, got: i }),
            };
            next = toks.next();
        }
        rec.frame.set_len(len);
    }
    match next {
        None => {}
        Some(b"ERRORFRAME") if error => {}
        // The -a ASCII column; it may hold spaces, so nothing after it is read.
        Some(t) if t.first() == Some(&b'\'') => {}
        Some(t) if t.contains(&b'`') => {
            return Err(ParseError::Unsupported("swapped byte view (-S)"));
        }
        Some(t) => {
            return Err(ParseError::Trailing(
                String::from_utf8_lossy(t).into_owned(),
            ));
        }
    }
    rec.time = time;
    rec.direction = direction;
    Ok(())
}

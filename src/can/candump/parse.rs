//! The candump line grammar (can-utils `parse_canframe`, strict), parsed in one pass.

use super::error::ParseError;
use super::lex::{HEX, nibble, parse_time};
use super::plain::{looks_plain, parse_plain_into};
use super::record::{Direction, EMPTY_RECORD, LogRecord};
use crate::can::frame::{
    CAN_ERR_FLAG, CAN_ERR_MASK, CAN_MAX_DLEN, CANFD_MAX_DLEN, CanId, EFF_MAX, Frame, FrameKind,
    SFF_MAX,
};

/// What a line held.
#[derive(Debug, PartialEq)]
pub enum Line {
    Frame(LogRecord),
    /// Not a frame and not meant to be one: blank, comment, `DROPCOUNT:` notice.
    Skipped,
}

fn shown(b: u8) -> char {
    if b.is_ascii_graphic() { b as char } else { '?' }
}

fn is_notice(line: &[u8]) -> bool {
    // candump writes `DROPCOUNT: dropped …`; treat any leading `WORD:` the same way.
    let word = line.iter().take_while(|b| b.is_ascii_uppercase()).count();
    word > 0 && line.get(word) == Some(&b':')
}

/// Parses one line (without its newline; a trailing `\r` is tolerated).
pub fn parse_line(line: &[u8]) -> Result<Line, ParseError> {
    let mut rec = EMPTY_RECORD;
    Ok(match parse_line_into(line, &mut rec)? {
        true => Line::Frame(rec),
        false => Line::Skipped,
    })
}

/// Parses one line into `rec` in place (one pass, no allocation on the success path);
/// `Ok(false)` for a line that is not meant to be a frame. On error `rec` is unspecified.
pub fn parse_line_into(line: &[u8], rec: &mut LogRecord) -> Result<bool, ParseError> {
    let line = match line {
        [rest @ .., b'\r'] => rest,
        l => l,
    };
    if line.first() != Some(&b'(') {
        let t = line.trim_ascii();
        if t.is_empty() || t[0] == b'#' || t[0] == b';' || is_notice(t) {
            return Ok(false);
        }
        if looks_plain(t) {
            return parse_plain_into(t, rec).map(|()| true);
        }
        // candump -e explains an error frame on tab-indented lines after it.
        if line[0] == b'\t' {
            return Ok(false);
        }
        if t[0] != b'(' {
            return Err(ParseError::Timestamp(
                "line must start with '(seconds.fraction)' (candump -L) or be candump screen output",
            ));
        }
        return parse_line_into(t, rec);
    }
    match parse_log_line(line, rec) {
        Err(_) if looks_plain(line) => parse_plain_into(line, rec).map(|()| true),
        r => r,
    }
}

/// The `-L` grammar: `(secs.frac) iface frame [R|T]`.
fn parse_log_line(line: &[u8], rec: &mut LogRecord) -> Result<bool, ParseError> {
    let (time, mut i) = parse_time(line)?;
    let n = line.len();
    while i < n && line[i] == b' ' {
        i += 1;
    }
    let iface_start = i;
    while i < n && line[i] != b' ' {
        i += 1;
    }
    if i == iface_start {
        return Err(ParseError::NoIface);
    }
    rec.iface.set(&line[iface_start..i])?;
    while i < n && line[i] == b' ' {
        i += 1;
    }
    // The frame runs to the end of the line unless a direction suffix follows; only a
    // failing parse looks for stray text after a space.
    let (body, direction) = match line[i..].trim_ascii_end() {
        [f @ .., b' ', b'R'] => (f.trim_ascii_end(), Some(Direction::Rx)),
        [f @ .., b' ', b'T'] => (f.trim_ascii_end(), Some(Direction::Tx)),
        f => (f, None),
    };
    if body.is_empty() {
        return Err(ParseError::NoHash);
    }
    if let Err(e) = parse_frame_into(body, &mut rec.frame) {
        return Err(match memchr::memchr(b' ', body) {
            Some(k) => match parse_frame_into(&body[..k], &mut rec.frame) {
                Ok(()) => trailing(body[k..].trim_ascii()),
                Err(e) => e,
            },
            None => e,
        });
    }
    rec.time = time;
    rec.direction = direction;
    Ok(true)
}

/// Parses the `<id>#<data>` part, following can-utils' `parse_canframe` grammar but strict:
/// out-of-range IDs, odd digits and over-long payloads are errors, not silently truncated.
pub fn parse_frame(s: &[u8]) -> Result<Frame, ParseError> {
    let mut f = Frame::EMPTY;
    parse_frame_into(s, &mut f)?;
    Ok(f)
}

/// [`parse_frame`] writing into an existing frame, so the reader never moves one around.
pub fn parse_frame_into(s: &[u8], out: &mut Frame) -> Result<(), ParseError> {
    let mut i = 0;
    let mut id = 0u32;
    while i < s.len() && s[i] != b'#' {
        let v = HEX[usize::from(s[i])];
        if v > 0x0F {
            return Err(ParseError::IdHex(shown(s[i])));
        }
        id = id.wrapping_shl(4) | u32::from(v);
        i += 1;
    }
    if i == s.len() {
        return Err(ParseError::NoHash);
    }
    let body = &s[i + 1..];
    let error_frame = match i {
        3 if id > SFF_MAX => return Err(ParseError::SffRange(id)),
        3 => false,
        8 if id & CAN_ERR_FLAG != 0 && id & !(CAN_ERR_FLAG | CAN_ERR_MASK) == 0 => true,
        8 if id > EFF_MAX => return Err(ParseError::EffRange(id)),
        8 => false,
        n => return Err(ParseError::IdDigits(n)),
    };
    let can_id = if i == 3 {
        CanId::Standard(id as u16)
    } else {
        CanId::Extended(id & CAN_ERR_MASK)
    };
    match body.first() {
        Some(b'R' | b'r') => {
            if error_frame {
                return Err(ParseError::ErrorKind);
            }
            *out = parse_remote(can_id, &body[1..])?;
            Ok(())
        }
        Some(b'#') => {
            if error_frame {
                return Err(ParseError::ErrorKind);
            }
            let &f = body.get(1).ok_or(ParseError::FdFlags(' '))?;
            let flags = nibble(f).ok_or(ParseError::FdFlags(shown(f)))?;
            out.reset(can_id, FrameKind::Fd { flags });
            let (len, rest) = parse_hex(&body[2..], out.payload_mut(), CANFD_MAX_DLEN)?;
            if !rest.is_empty() {
                return Err(trailing(rest));
            }
            out.set_len(len);
            Ok(())
        }
        _ => {
            let kind = if error_frame {
                FrameKind::Error
            } else {
                FrameKind::Classic { len8_dlc: 0 }
            };
            out.reset(can_id, kind);
            let (len, rest) = parse_hex(body, out.payload_mut(), CAN_MAX_DLEN)?;
            out.set_len(len);
            match parse_len8_dlc(rest, len)? {
                None => Ok(()),
                Some(_) if error_frame => Err(ParseError::ErrorKind),
                Some(d) => {
                    *out = out.with_len8_dlc(d).unwrap_or(*out);
                    Ok(())
                }
            }
        }
    }
}

fn trailing(rest: &[u8]) -> ParseError {
    ParseError::Trailing(String::from_utf8_lossy(rest).into_owned())
}

fn parse_remote(id: CanId, s: &[u8]) -> Result<Frame, ParseError> {
    let mut f = Frame::clamped(id, FrameKind::Remote { len8_dlc: 0 }, &[]);
    let Some(&l) = s.first() else {
        return Ok(f);
    };
    let len = nibble(l)
        .filter(|&n| usize::from(n) <= CAN_MAX_DLEN)
        .ok_or(ParseError::RtrLen(shown(l)))?;
    // A remote frame carries only a requested length; `set_len` keeps it for the writer.
    f.set_len(usize::from(len));
    match parse_len8_dlc(&s[1..], usize::from(len))? {
        Some(d) => Ok(f.with_len8_dlc(d).unwrap_or(f)),
        None => Ok(f),
    }
}

fn parse_len8_dlc(rest: &[u8], len: usize) -> Result<Option<u8>, ParseError> {
    match rest {
        [] => Ok(None),
        [b'_', d] => match nibble(*d) {
            Some(n) if n >= 9 && len == CAN_MAX_DLEN => Ok(Some(n)),
            _ => Err(ParseError::Len8Dlc(shown(*d))),
        },
        [b'_', ..] => Err(ParseError::Len8Dlc(rest.get(1).map_or(' ', |&b| shown(b)))),
        _ => Err(trailing(rest)),
    }
}

/// Reads hex byte pairs (optionally `.`-separated) until the end or a `_`; returns the count
/// and what is left.
#[inline]
fn parse_hex<'a>(
    s: &'a [u8],
    out: &mut [u8; CANFD_MAX_DLEN],
    max: usize,
) -> Result<(usize, &'a [u8]), ParseError> {
    // Common case first: nothing but hex pairs to the end. Invalid digits are only noticed
    // after the loop (any table miss sets a high bit), then the careful path below says why.
    if s.len().is_multiple_of(2) && s.len() / 2 <= max {
        let mut bad = 0u8;
        for (o, pair) in out.iter_mut().zip(s.chunks_exact(2)) {
            let (hi, lo) = (HEX[usize::from(pair[0])], HEX[usize::from(pair[1])]);
            bad |= hi | lo;
            *o = (hi << 4) | (lo & 0x0F);
        }
        if bad <= 0x0F {
            return Ok((s.len() / 2, &s[s.len()..]));
        }
    }
    let mut i = 0;
    let mut n = 0;
    while let Some(&c) = s.get(i) {
        let hi = HEX[usize::from(c)];
        if hi > 0x0F {
            match c {
                b'.' => {
                    i += 1;
                    continue;
                }
                b'_' => break,
                _ => return Err(ParseError::DataHex(shown(c))),
            }
        }
        let &c2 = s.get(i + 1).ok_or(ParseError::OddHex)?;
        let lo = HEX[usize::from(c2)];
        if lo > 0x0F {
            return Err(if c2 == b'.' || c2 == b'_' {
                ParseError::OddHex
            } else {
                ParseError::DataHex(shown(c2))
            });
        }
        if n >= max {
            return Err(if max == CAN_MAX_DLEN {
                ParseError::ClassicTooLong
            } else {
                ParseError::FdTooLong
            });
        }
        out[n & (CANFD_MAX_DLEN - 1)] = (hi << 4) | lo;
        n += 1;
        i += 2;
    }
    Ok((n, &s[i..]))
}

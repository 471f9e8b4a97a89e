//! The lexing both line grammars share (`-L` logs and screen output): hex digits, decimal
//! digits and the `(seconds.fraction)` timestamp. A leaf, so that `parse.rs` and `plain.rs`
//! take it without importing each other.

use super::error::ParseError;
use super::record::Timestamp;

/// Each byte's hex value; 0xFF for a byte that is not a hex digit.
pub(super) const HEX: [u8; 256] = {
    let mut t = [0xFFu8; 256];
    let mut i = 0;
    while i < 10 {
        t[b'0' as usize + i] = i as u8;
        i += 1;
    }
    let mut i = 0;
    while i < 6 {
        t[b'A' as usize + i] = 10 + i as u8;
        t[b'a' as usize + i] = 10 + i as u8;
        i += 1;
    }
    t
};

pub(super) fn nibble(b: u8) -> Option<u8> {
    let v = HEX[usize::from(b)];
    (v != 0xFF).then_some(v)
}

/// Eight ASCII digits (first digit in the low byte) to their value, or `None` if any byte
/// is not a digit. SWAR: timestamps are most of a log line's digits.
#[inline]
fn swar8(chunk: u64) -> Option<u64> {
    const ZEROS: u64 = 0x3030_3030_3030_3030;
    const HIGH: u64 = 0xF0F0_F0F0_F0F0_F0F0;
    let v = chunk.wrapping_sub(ZEROS);
    if chunk & HIGH != ZEROS || v.wrapping_add(0x0606_0606_0606_0606) & HIGH != 0 {
        return None;
    }
    let v = v.wrapping_mul(10).wrapping_add(v >> 8);
    let lo = (v & 0x0000_00FF_0000_00FF).wrapping_mul(100 + (1_000_000 << 32));
    let hi = ((v >> 16) & 0x0000_00FF_0000_00FF).wrapping_mul(1 + (10_000 << 32));
    Some(lo.wrapping_add(hi) >> 32)
}

/// Reads up to `max` decimal digits from `s[i..]`: (value, digits read).
#[inline]
fn read_digits(s: &[u8], mut i: usize, max: usize) -> (u64, usize) {
    let start = i;
    let mut v: u64 = 0;
    while i - start + 8 <= max {
        let Some(chunk) = s.get(i..i + 8).and_then(|c| c.first_chunk::<8>()) else {
            break;
        };
        let Some(d) = swar8(u64::from_le_bytes(*chunk)) else {
            break;
        };
        v = v.wrapping_mul(100_000_000).wrapping_add(d);
        i += 8;
    }
    while i - start < max {
        let Some(d) = s.get(i).map(|b| b.wrapping_sub(b'0')).filter(|&d| d <= 9) else {
            break;
        };
        v = v.wrapping_mul(10).wrapping_add(u64::from(d));
        i += 1;
    }
    (v, i - start)
}

/// `(seconds.fraction)` at the start of `s`; returns the index after `)`.
pub(super) fn parse_time(s: &[u8]) -> Result<(Timestamp, usize), ParseError> {
    // One digit more than allowed is read so that too many digits are an error.
    let (secs, n_secs) = read_digits(s, 1, 20);
    if !(1..=19).contains(&n_secs) {
        return Err(ParseError::Timestamp(
            "seconds must be 1..=19 decimal digits",
        ));
    }
    let mut i = 1 + n_secs;
    if s.get(i) != Some(&b'.') {
        return Err(ParseError::Timestamp("missing '.' in the timestamp"));
    }
    i += 1;
    let (frac, digits) = read_digits(s, i, 10);
    if !(1..=9).contains(&digits) {
        return Err(ParseError::Timestamp(
            "fraction must be 1..=9 decimal digits",
        ));
    }
    i += digits;
    if s.get(i) != Some(&b')') {
        return Err(ParseError::Timestamp("missing ')'"));
    }
    const SCALE: [u32; 10] = [
        1_000_000_000,
        100_000_000,
        10_000_000,
        1_000_000,
        100_000,
        10_000,
        1_000,
        100,
        10,
        1,
    ];
    let time = Timestamp {
        secs,
        nanos: frac as u32 * SCALE[digits],
        digits: digits as u8,
    };
    Ok((time, i + 1))
}

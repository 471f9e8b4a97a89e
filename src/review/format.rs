//! Appending numbers, times and hex to the output buffer without the `fmt` machinery (`adins
//! decode`'s output, the report's CSV files): the decode itself runs at over 10 M frames/s, so
//! formatting is what sets the speed.

use crate::can::candump::Timestamp;

/// A physical value: integers as integers (`250`, not `250.0`), others in the shortest form
/// that reads back to the same f64 (`35.021324157714844`, `3.0279625207185745e-6`). The
/// caller handles non-finite values (JSON `null`, an empty CSV field, a skipped text line).
#[inline]
pub fn push_f64(out: &mut Vec<u8>, v: f64) {
    // An integral f64 below 2^53 is exactly an i64. (`as` saturates, and the round trip
    // check replaces `trunc`, a libm call on baseline x86-64.)
    let i = v as i64;
    if i as f64 == v && v.abs() < 9.0e15 {
        push_i64(out, i);
    } else {
        out.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
    }
}

/// 0..=999 as text, padded to 4 bytes, with the length in the last byte.
const SMALL: [[u8; 4]; 1000] = {
    let mut t = [[0u8; 4]; 1000];
    let mut i = 0;
    while i < 1000 {
        let (h, d, u) = ((i / 100) as u8, ((i / 10) % 10) as u8, (i % 10) as u8);
        t[i] = if i >= 100 {
            [b'0' + h, b'0' + d, b'0' + u, 3]
        } else if i >= 10 {
            [b'0' + d, b'0' + u, 0, 2]
        } else {
            [b'0' + u, 0, 0, 1]
        };
        i += 1;
    }
    t
};

/// Appends a fixed-size block then drops its padding: a constant-length copy the compiler
/// inlines, where a short variable-length one would be a `memcpy` call.
#[inline(always)]
pub fn push_padded<const N: usize>(out: &mut Vec<u8>, block: &[u8; N], len: usize) {
    out.extend_from_slice(block);
    out.truncate(out.len() - (N - len.min(N)));
}

#[inline]
pub fn push_u64(out: &mut Vec<u8>, v: u64) {
    if v < 1000 {
        let e = &SMALL[v as usize];
        push_padded(out, e, usize::from(e[3]));
    } else {
        out.extend_from_slice(itoa::Buffer::new().format(v).as_bytes());
    }
}

#[inline]
pub fn push_i64(out: &mut Vec<u8>, v: i64) {
    if v < 0 {
        out.push(b'-');
    }
    push_u64(out, v.unsigned_abs());
}

/// `secs.fraction` with exactly the fraction digits of the input (6 or 9 for can-utils), so
/// nanosecond logs keep their resolution; `pad` gives candump's 10-digit seconds. Returns false
/// (and writes nothing) for a line that had no time.
#[inline]
pub fn push_time(out: &mut Vec<u8>, t: Timestamp, pad: bool) -> bool {
    if t.digits == 0 {
        return false;
    }
    if pad && t.secs < 1_000_000_000 {
        let mut digits = [b'0'; 10];
        let mut s = t.secs;
        for d in digits.iter_mut().rev() {
            *d = b'0' + (s % 10) as u8;
            s /= 10;
        }
        out.extend_from_slice(&digits);
    } else {
        push_u64(out, t.secs);
    }
    out.push(b'.');
    let n = usize::from(t.digits.min(9));
    let mut frac = t.nanos / 10u32.pow(9 - n as u32);
    let mut digits = [b'0'; 9];
    for d in digits[..n].iter_mut().rev() {
        *d = b'0' + (frac % 10) as u8;
        frac /= 10;
    }
    out.extend_from_slice(&digits[..n]);
    true
}

const HEX: &[u8; 16] = b"0123456789ABCDEF";

/// Upper-case hex pairs, no separator.
#[inline]
pub fn push_hex_bytes(out: &mut Vec<u8>, data: &[u8]) {
    for &b in data {
        out.push(HEX[usize::from(b >> 4)]);
        out.push(HEX[usize::from(b & 0xF)]);
    }
}

/// `value` as `digits` upper-case hex digits.
pub fn push_hex(out: &mut Vec<u8>, value: u32, digits: u32) {
    for i in (0..digits).rev() {
        out.push(HEX[((value >> (4 * i)) & 0xF) as usize]);
    }
}

/// An ARINC label as its three octal digits.
#[inline]
pub fn push_octal3(out: &mut Vec<u8>, label: u8) {
    out.extend_from_slice(&[
        b'0' + (label >> 6),
        b'0' + ((label >> 3) & 7),
        b'0' + (label & 7),
    ]);
}

/// A JSON string literal of UTF-8 bytes.
pub fn push_json_str(out: &mut Vec<u8>, s: impl AsRef<[u8]>) {
    out.push(b'"');
    for &b in s.as_ref() {
        match b {
            b'"' => out.extend_from_slice(b"\\\""),
            b'\\' => out.extend_from_slice(b"\\\\"),
            b if b < 0x20 => {
                out.extend_from_slice(b"\\u00");
                push_hex(out, u32::from(b), 2);
            }
            b => out.push(b),
        }
    }
    out.push(b'"');
}

/// A CSV field, quoted only when it must be (RFC 4180).
pub fn push_csv_field(out: &mut Vec<u8>, s: &str) {
    if !s.bytes().any(|b| matches!(b, b',' | b'"' | b'\n' | b'\r')) {
        out.extend_from_slice(s.as_bytes());
        return;
    }
    out.push(b'"');
    for &b in s.as_bytes() {
        if b == b'"' {
            out.push(b'"');
        }
        out.push(b);
    }
    out.push(b'"');
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(v: f64) -> String {
        let mut o = Vec::new();
        push_f64(&mut o, v);
        String::from_utf8(o).unwrap()
    }

    #[test]
    fn numbers_read_back_exactly() {
        assert_eq!(f(250.0), "250");
        assert_eq!(f(-11.25), "-11.25");
        assert_eq!(f(-0.0), "0");
        assert_eq!(
            (f(7.0), f(42.0), f(-999.0), f(1000.0)),
            ("7".into(), "42".into(), "-999".into(), "1000".into())
        );
        assert_eq!(f(-9.2e18), "-9.2e+18");
        for v in [
            35.021324157714844,
            3.0279625207185745e-6,
            1e300,
            -2.5e-300,
            9.5e15,
        ] {
            assert_eq!(f(v).parse::<f64>().unwrap(), v, "{}", f(v));
        }
    }

    #[test]
    fn times_keep_their_digits() {
        let mut o = Vec::new();
        let t = Timestamp {
            secs: 1,
            nanos: 249_713_123,
            digits: 9,
        };
        assert!(push_time(&mut o, t, true));
        o.push(b' ');
        push_time(&mut o, Timestamp { digits: 6, ..t }, false);
        o.push(b' ');
        push_time(&mut o, Timestamp { digits: 3, ..t }, false);
        assert_eq!(o, b"0000000001.249713123 1.249713 1.249");
        assert!(!push_time(&mut o, Timestamp { digits: 0, ..t }, true));
    }

    #[test]
    fn strings_are_escaped() {
        let mut o = Vec::new();
        push_json_str(&mut o, "a\"b\\\u{1}");
        push_csv_field(&mut o, "x, \"y\"");
        push_octal3(&mut o, 0o310);
        assert_eq!(o, b"\"a\\\"b\\\\\\u0001\"\"x, \"\"y\"\"\"310");
    }
}

/// Bytes known before the first frame (a JSON key, a unit), stored in 16-byte blocks so that
/// appending them is a few constant-size copies.
#[derive(Clone, Debug, Default)]
pub struct Frag {
    blocks: Box<[[u8; 16]]>,
    len: usize,
}

impl Frag {
    pub fn new(s: impl AsRef<[u8]>) -> Self {
        let s = s.as_ref();
        let blocks = s
            .chunks(16)
            .map(|c| {
                let mut b = [0u8; 16];
                b[..c.len()].copy_from_slice(c);
                b
            })
            .collect();
        Frag {
            blocks,
            len: s.len(),
        }
    }
}

#[inline]
pub fn push_frag(out: &mut Vec<u8>, f: &Frag) {
    for b in f.blocks.iter() {
        out.extend_from_slice(b);
    }
    out.truncate(out.len() - (f.blocks.len() * 16 - f.len));
}

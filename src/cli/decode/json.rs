//! `--format json`: one object per frame and line.
//!
//! `{"t":1436509052.249713123,"iface":"vcan0","direction":"rx","id":257,"extended":false,
//! "message":"INS_LAT","signals":{"LAT_LABEL":19,…},"words":[{"word":"LAT","label":"310",
//! "sdi":null,"ssm":"normal","parity":true,"label_ok":true},…],"data":"13EE…","errors":[]}`
//!
//! `t` is written with exactly the fraction digits of the log (6 or 9), `null` for screen
//! output without times; `direction` is candump `-x`'s R/T (`null` without `-x`); `sdi` is
//! `null` for words that have none (the 20-bit 310/311).
//!
//! An error frame also gets `"error_frame":{"classes":["controller","error_counters"],
//! "unknown_classes":0,"state":"error_warning","lost_arbitration_bit":null,
//! "controller":["tx_warning"],"protocol":[],"protocol_location":null,"canh":null,"canl":null,
//! "tx_errors":97,"rx_errors":3}` (the kernel's classes and details, [`ErrorReport`]).

use super::plan::{Errors, View};
use crate::can::candump::Direction;
use crate::can::error_frame::ErrorReport;
use crate::review::format::{
    push_f64, push_frag, push_hex_bytes, push_json_str, push_octal3, push_time, push_u64,
};

pub fn write(out: &mut Vec<u8>, v: &View<'_>, slots: &[f64], errs: &Errors) {
    let frame = &v.rec.frame;
    out.extend_from_slice(b"{\"t\":");
    if !push_time(out, v.rec.time, false) {
        out.extend_from_slice(b"null");
    }
    out.extend_from_slice(b",\"iface\":");
    push_json_str(out, v.rec.iface.as_bytes());
    out.extend_from_slice(match v.rec.direction {
        Some(Direction::Rx) => b",\"direction\":\"rx\",\"id\":",
        Some(Direction::Tx) => b",\"direction\":\"tx\",\"id\":",
        None => b",\"direction\":null,\"id\":",
    });
    push_u64(out, u64::from(frame.id().raw()));
    out.extend_from_slice(if frame.id().is_extended() && !frame.is_error() {
        b",\"extended\":true"
    } else {
        b",\"extended\":false"
    });
    match v.msg {
        Some((_, p)) => push_frag(out, &p.json_head),
        None => out.extend_from_slice(b",\"message\":null,\"signals\":{"),
    }
    if let (Some((m, p)), Some(r)) = (v.msg, v.report.as_ref()) {
        for (s, &x) in p.sigs.iter().zip(slots) {
            push_frag(out, &s.json_key);
            if x.is_finite() {
                push_f64(out, x);
            } else {
                out.extend_from_slice(b"null");
            }
        }
        out.extend_from_slice(b"},\"words\":[");
        for (st, wp) in r.statuses(m, frame.data()).zip(&p.words) {
            push_frag(out, &wp.json_head);
            push_octal3(out, st.label);
            if wp.has_sdi {
                out.extend_from_slice(b"\",\"sdi\":");
                out.push(b'0' + st.sdi);
            } else {
                out.extend_from_slice(b"\",\"sdi\":null");
            }
            let k = usize::from(st.ssm.bits()) << 2
                | usize::from(st.parity_ok) << 1
                | usize::from(st.label_ok);
            push_frag(out, &wp.json_tail[k]);
        }
        out.extend_from_slice(b"],\"data\":\"");
    } else {
        out.extend_from_slice(b"},\"words\":[],\"data\":\"");
    }
    push_hex_bytes(out, frame.data());
    out.extend_from_slice(b"\",\"errors\":[");
    for (i, e) in errs.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        push_json_str(out, e);
    }
    out.push(b']');
    if let Some(r) = ErrorReport::of(frame) {
        push_error_frame(out, &r);
    }
    out.extend_from_slice(b"}\n");
}

/// `,"error_frame":{…}`: the error frame's classes and details by the kernel's names.
fn push_error_frame(out: &mut Vec<u8>, r: &ErrorReport) {
    fn names<'a>(out: &mut Vec<u8>, key: &str, it: impl Iterator<Item = &'a str>) {
        out.extend_from_slice(key.as_bytes());
        out.push(b'[');
        for (i, n) in it.enumerate() {
            if i > 0 {
                out.push(b',');
            }
            push_json_str(out, n);
        }
        out.push(b']');
    }
    fn opt_str(out: &mut Vec<u8>, key: &str, v: Option<&str>) {
        out.extend_from_slice(key.as_bytes());
        match v {
            Some(s) => push_json_str(out, s),
            None => out.extend_from_slice(b"null"),
        }
    }
    fn opt_u64(out: &mut Vec<u8>, key: &str, v: Option<u8>) {
        out.extend_from_slice(key.as_bytes());
        match v {
            Some(n) => push_u64(out, n.into()),
            None => out.extend_from_slice(b"null"),
        }
    }
    names(out, ",\"error_frame\":{\"classes\":", r.classes());
    let unknown = r.unknown_classes();
    out.extend_from_slice(b",\"unknown_classes\":");
    push_u64(out, unknown.into());
    opt_str(out, ",\"state\":", r.state().map(|s| s.name()));
    opt_u64(out, ",\"lost_arbitration_bit\":", r.lost_arbitration_bit());
    names(out, ",\"controller\":", r.controller());
    names(out, ",\"protocol\":", r.protocol());
    let code;
    let at = match r.protocol_location() {
        Some(Ok(n)) => Some(n),
        Some(Err(c)) => {
            code = format!("0x{c:02X}");
            Some(code.as_str())
        }
        None => None,
    };
    opt_str(out, ",\"protocol_location\":", at);
    let (h, l) = r.transceiver();
    opt_str(out, ",\"canh\":", h);
    opt_str(out, ",\"canl\":", l);
    let c = r.error_counters();
    opt_u64(out, ",\"tx_errors\":", c.map(|c| c.0));
    opt_u64(out, ",\"rx_errors\":", c.map(|c| c.1));
    out.push(b'}');
}

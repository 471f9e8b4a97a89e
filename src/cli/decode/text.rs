//! `--format text`: the frame as candump `-L` writes it, its message, then one line per ARINC
//! word (label, SDI, SSM, parity) and per signal; or, with `--single-line`, everything on the
//! frame's line like `cantools decode --single-line`, ARINC bookkeeping left to the error list:
//!
//! ```text
//! (1765584000.123456) vcan0 280#...  FV_HDG
//!     word A MHDG: label 320 SDI 0 SSM normal parity ok
//!     MHDG_DATA = -11.25 deg
//! (1765584000.123456) vcan0 280#...  FV_HDG(MHDG_DATA: -11.25 deg, MHDGF_DATA: 0.0123 deg)
//! ```

use super::plan::{Errors, View};
use crate::can::candump::{Direction, format_frame};
use crate::codec::MessageDef;
use crate::review::format::{push_f64, push_frag, push_octal3, push_time};

/// `(secs.frac) iface ID#DATA[ R|T]`, as candump -L writes it (no time for screen output
/// that had none).
pub fn push_record(out: &mut Vec<u8>, v: &View<'_>) {
    out.push(b'(');
    if push_time(out, v.rec.time, true) {
        out.extend_from_slice(b") ");
    } else {
        out.pop();
    }
    out.extend_from_slice(v.rec.iface.as_bytes());
    out.push(b' ');
    format_frame(out, &v.rec.frame);
    match v.rec.direction {
        Some(Direction::Rx) => out.extend_from_slice(b" R"),
        Some(Direction::Tx) => out.extend_from_slice(b" T"),
        None => {}
    }
}

fn push_errors(out: &mut Vec<u8>, errs: &Errors) {
    for e in errs.iter() {
        out.extend_from_slice(b"  [");
        out.extend_from_slice(e.as_bytes());
        out.push(b']');
    }
}

/// A value-table entry the plan did not tabulate (tables spanning over 1024 raw values).
fn wide_choice(m: &MessageDef, slot: usize, x: f64) -> Option<&str> {
    let s = m.signals.get(slot)?;
    let (first, last) = (s.choices.first()?.0, s.choices.last()?.0);
    if last - first < 1024 || x as i64 as f64 != x {
        return None;
    }
    s.choice(x as i64)
}

pub fn write(out: &mut Vec<u8>, v: &View<'_>, slots: &[f64], errs: &Errors) {
    push_record(out, v);
    match v.msg {
        Some((_, p)) => push_frag(out, &p.text_name),
        None => out.extend_from_slice(b" ?"),
    }
    push_errors(out, errs);
    out.push(b'\n');
    let (Some((m, p)), Some(r)) = (v.msg, v.report.as_ref()) else {
        return;
    };
    for (st, wp) in r.statuses(m, v.rec.frame.data()).zip(&p.words) {
        push_frag(out, &wp.text_head);
        push_octal3(out, st.label);
        if wp.has_sdi {
            out.extend_from_slice(b" SDI ");
            out.push(b'0' + st.sdi);
        }
        let k = usize::from(st.ssm.bits()) << 1 | usize::from(st.parity_ok);
        push_frag(out, &wp.text_tail[k]);
    }
    for (i, (s, &x)) in p.sigs.iter().zip(slots).enumerate() {
        if !x.is_finite() {
            continue;
        }
        push_frag(out, &s.text_key);
        push_f64(out, x);
        push_frag(out, &s.unit);
        match s.choice(x) {
            Some((quoted, _)) => push_frag(out, quoted),
            None => {
                if let Some(c) = wide_choice(m, i, x) {
                    out.extend_from_slice(b" \"");
                    out.extend_from_slice(c.as_bytes());
                    out.push(b'"');
                }
            }
        }
        out.push(b'\n');
    }
}

pub fn write_single_line(out: &mut Vec<u8>, v: &View<'_>, slots: &[f64], errs: &Errors) {
    push_record(out, v);
    match (v.msg, v.report.as_ref()) {
        (Some((m, p)), Some(_)) => {
            push_frag(out, &p.text_name);
            out.push(b'(');
            let mut first = true;
            for (i, s) in p.value_sigs() {
                let x = slots[i];
                if !x.is_finite() {
                    continue;
                }
                if !first {
                    out.extend_from_slice(b", ");
                }
                first = false;
                push_frag(out, &s.line_key);
                match (s.choice(x), wide_choice(m, i, x)) {
                    (Some((_, bare)), _) => push_frag(out, bare),
                    (None, Some(c)) => out.extend_from_slice(c.as_bytes()),
                    (None, None) => {
                        push_f64(out, x);
                        push_frag(out, &s.unit);
                    }
                }
            }
            out.push(b')');
        }
        (Some((_, p)), None) => push_frag(out, &p.text_name),
        (None, _) => out.extend_from_slice(b" ?"),
    }
    push_errors(out, errs);
    out.push(b'\n');
}

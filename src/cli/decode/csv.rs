//! `--format csv`: one row per frame.
//!
//! Columns: `time` (the log's own digits), `iface`, `direction` (R/T from candump `-x`, else
//! empty), `id` (hex, `0x101`), `message`, `errors` (parity, label, SSM and decode problems,
//! `; `-separated), then one column per value signal of every selected message, named
//! `MESSAGE.SIGNAL[unit]`, in DBC units. A row fills only its own message's columns; select
//! messages with `--message`/`--id` for a compact table. ARINC label, SDI, SSM and parity
//! signals are left out: their problems are in `errors`.

use super::plan::{Errors, Plan, View};
use crate::can::candump::Direction;
use crate::can::frame::CanId;
use crate::codec::Catalog;
use crate::review::format::{push_csv_field, push_f64, push_hex, push_time};

const COMMAS: [u8; 256] = [b','; 256];

fn push_commas(out: &mut Vec<u8>, mut n: usize) {
    while n > 0 {
        let k = n.min(COMMAS.len());
        out.extend_from_slice(&COMMAS[..k]);
        n -= k;
    }
}

pub fn header(out: &mut Vec<u8>, catalog: &Catalog, plan: &Plan) {
    out.extend_from_slice(b"time,iface,direction,id,message,errors");
    for (m, p) in catalog.messages().iter().zip(&plan.msgs) {
        if !p.selected {
            continue;
        }
        for (i, s) in p.value_sigs() {
            out.push(b',');
            let unit = &m.signals[i].unit;
            let col = if unit.is_empty() {
                format!("{}.{}", p.name, s.name)
            } else {
                format!("{}.{}[{unit}]", p.name, s.name)
            };
            push_csv_field(out, &col);
        }
    }
    out.push(b'\n');
}

pub fn write(out: &mut Vec<u8>, v: &View<'_>, slots: &[f64], errs: &Errors, plan: &Plan) {
    push_time(out, v.rec.time, false);
    out.push(b',');
    push_csv_field(out, v.rec.iface.as_str());
    out.extend_from_slice(match v.rec.direction {
        Some(Direction::Rx) => b",R,0x",
        Some(Direction::Tx) => b",T,0x",
        None => b",,0x",
    });
    match v.rec.frame.id() {
        CanId::Standard(id) => push_hex(out, u32::from(id), 3),
        CanId::Extended(id) => push_hex(out, id, 8),
    }
    out.push(b',');
    if let Some((_, p)) = v.msg {
        out.extend_from_slice(p.name.as_bytes());
    }
    out.push(b',');
    if !errs.is_empty() {
        let joined: Vec<&str> = errs.iter().collect();
        push_csv_field(out, &joined.join("; "));
    }
    match (v.msg, v.report.as_ref()) {
        (Some((_, p)), Some(_)) if p.selected => {
            push_commas(out, p.csv_first);
            let mut n = 0;
            for (i, _) in p.value_sigs() {
                out.push(b',');
                if slots[i].is_finite() {
                    push_f64(out, slots[i]);
                }
                n += 1;
            }
            push_commas(out, plan.csv_width - p.csv_first - n);
        }
        _ => push_commas(out, plan.csv_width),
    }
    out.push(b'\n');
}

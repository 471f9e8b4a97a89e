//! The gateway's commands as the simulated INS reads them, by the configuration's
//! `[commands.*]` mapping: reset components with their set's sequence number, and the
//! absolute drift compensation.

use crate::can::frame::Frame;
use crate::codec::catalog::{Catalog, MsgIndex};
use crate::wire::output::reset;
use crate::wire::{CompiledGroup, Term};

/// What one frame of the commands carried.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CommandFrame {
    /// Reset components in this frame (bit i: component i), their values (SI), and the set's
    /// sequence number.
    pub reset_bits: u16,
    pub reset: [f64; reset::COMPONENTS],
    pub seq: Option<u16>,
    /// Drift compensation axes in this frame (bit i: axis i) and their values (rad/s).
    pub drift_bits: u8,
    pub drift: [f64; 3],
}

/// Per message: the (field, term) pairs it carries.
#[derive(Debug, Clone)]
struct Routes {
    by_message: Vec<(MsgIndex, Vec<(usize, Term)>)>,
}

impl Routes {
    fn new(g: &CompiledGroup) -> Self {
        let mut by_message: Vec<(MsgIndex, Vec<(usize, Term)>)> = Vec::new();
        for (f, terms) in g.fields.iter().enumerate() {
            for t in terms {
                match by_message.iter_mut().find(|(m, _)| *m == t.message) {
                    Some((_, v)) => v.push((f, *t)),
                    None => by_message.push((t.message, vec![(f, *t)])),
                }
            }
        }
        Self { by_message }
    }

    fn get(&self, m: MsgIndex) -> Option<&[(usize, Term)]> {
        self.by_message
            .iter()
            .find(|(k, _)| *k == m)
            .map(|(_, v)| v.as_slice())
    }
}

#[derive(Debug, Clone)]
pub struct CommandReader {
    reset: Routes,
    drift: Routes,
    slots: Vec<f64>,
}

impl CommandReader {
    pub fn new(catalog: &Catalog, commands: &[CompiledGroup; 2]) -> Self {
        Self {
            reset: Routes::new(&commands[0]),
            drift: Routes::new(&commands[1]),
            slots: vec![0.0; catalog.max_signals()],
        }
    }

    /// The commands a frame carries, if it is one of them and every word of it is usable.
    pub fn read(&mut self, catalog: &Catalog, frame: &Frame) -> Option<CommandFrame> {
        let report = catalog.decode(frame, &mut self.slots).ok()?;
        if !report.all_usable() {
            return None;
        }
        let m = MsgIndex(report.message);
        let mut c = CommandFrame::default();
        let mut any = false;
        if let Some(terms) = self.reset.get(m) {
            any = true;
            for (f, t) in terms {
                let v = t.si(self.slots[t.slot]);
                if *f == reset::SEQUENCE {
                    c.seq = Some(v.round() as u16);
                } else {
                    c.reset_bits |= 1 << f;
                    c.reset[*f] += v;
                }
            }
        }
        if let Some(terms) = self.drift.get(m) {
            any = true;
            for (f, t) in terms {
                c.drift_bits |= 1 << f;
                c.drift[*f] += t.si(self.slots[t.slot]);
            }
        }
        any.then_some(c)
    }
}

//! The simulated devices as the gateway configuration maps them: each source's fields (and
//! their copies at standard resolution) written into the source's frames — its time tag first
//! (rolling over at the tag's range), its cycle's end message last — so the rig publishes
//! exactly what a gateway reads, however the configuration maps it.
//!
//! Every message goes out at its own period, as a real device's labels do: the source's
//! `cycle_ms`, else its DBC cycle time (`GenMsgCycleTime`). The fastest messages, those without
//! a period and the cycle's end message go out with every sample; a slower one at its period.

use crate::can::frame::Frame;
use crate::codec::catalog::Catalog;
use crate::wire::{CompiledSource, GroupWriter};

/// One device's frames.
#[derive(Debug, Clone)]
pub struct DeviceFrames {
    writer: GroupWriter,
    /// The extra field index of the time tag, and its range.
    time: Option<(usize, Option<f64>)>,
    /// Offset of the device's tag from virtual time (s): where its clock started.
    tag_start: f64,
    /// Per frame: its period (s) if it goes out slower than every sample, and when it is due.
    period: Vec<Option<f64>>,
    next_due: Vec<f64>,
}

impl DeviceFrames {
    pub fn new(catalog: &Catalog, src: &CompiledSource, tag_start: f64) -> Self {
        let mut order = src.messages.clone();
        if let Some(e) = src.end {
            // The end message closes the gateway's cycle: it goes last.
            let m = order.remove(e);
            order.push(m);
        }
        let extra: Vec<&[crate::wire::Term]> = if src.time.is_empty() {
            Vec::new()
        } else {
            vec![&src.time]
        };
        let writer =
            GroupWriter::with_order(catalog, &src.fields, Some(&src.copies), &order, &extra);
        let n = src.fields.fields.len();
        let end = src.end.map(|e| src.messages[e]);
        let periods: Vec<Option<f64>> = writer
            .messages()
            .map(|m| src.period_of(catalog, m))
            .collect();
        let fastest = periods
            .iter()
            .flatten()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let period: Vec<Option<f64>> = writer
            .messages()
            .zip(periods)
            .map(|(m, p)| p.filter(|&p| Some(m) != end && p > fastest + 1e-9))
            .collect();
        Self {
            next_due: vec![f64::NEG_INFINITY; period.len()],
            period,
            writer,
            time: (!src.time.is_empty()).then_some((n, src.time_wrap_s)),
            tag_start,
        }
    }

    /// Whether field `i` is mapped.
    pub fn has(&self, i: usize) -> bool {
        self.writer.has(i)
    }

    pub fn set(&mut self, i: usize, si: f64) {
        if self.writer.has(i) {
            self.writer.set(i, si);
        }
    }

    pub fn set_count(&mut self, i: usize, n: u64) {
        if self.writer.has(i) {
            self.writer.set_count(i, n);
        }
    }

    /// Every frame of a sample at virtual time `t`, in order, to `out`.
    pub fn publish(&mut self, catalog: &Catalog, t: f64, out: &mut impl FnMut(Frame)) {
        if let Some((k, wrap)) = self.time {
            let tag = t + self.tag_start;
            let tag = match wrap {
                Some(w) => tag.rem_euclid(w),
                None => tag,
            };
            self.writer.set(k, tag);
        }
        for m in 0..self.writer.len() {
            if let Some(p) = self.period[m] {
                // A little slack: sample times are sums of the sample interval.
                if t + 1e-6 < self.next_due[m] {
                    continue;
                }
                let due = self.next_due[m] + p;
                self.next_due[m] = if due + 1e-6 < t { t + p } else { due };
                if !self.next_due[m].is_finite() {
                    self.next_due[m] = t + p;
                }
            }
            if let Some(f) = self.writer.frame(catalog, m) {
                out(f);
            }
        }
    }

    /// Values clamped to their signal's range so far.
    pub fn saturated(&self) -> u64 {
        self.writer.saturated
    }
}

//! Sensor assembly: a source's messages, as they arrive, become one time-stamped sample.
//!
//! How a cycle is delimited depends on the source (see [`CompiledSource`]):
//! - with a time message: a cycle opens at it and is complete when every message the source
//!   maps has arrived; a new time message before that closes the old cycle as incomplete. With
//!   `clock.source = "time_tag"` the tag (unwrapped across its rollover) is the cycle's time,
//!   else the time message's receive time.
//! - with an `end` message: a cycle is complete when the end message arrives; fields of
//!   messages that did not come in this cycle (slower labels) are held from their last value,
//!   and are unusable until they have come once and once their message is older than the
//!   source's timeout. A source whose messages come at different periods and that configures
//!   no `end` ends its cycle at its fastest mandatory message
//!   ([`CompiledSource::fastest_mandatory`]), so every sample of it is used.
//! - otherwise: a cycle opens at the first message of a new round (a message already seen
//!   opens the next) and is complete when every message has arrived.
//!
//! With `period_s`, a cycle also ends at the first frame that long after it began. Without a
//! time tag a cycle's time is the receive time of its first frame. Words with bad parity, a
//! wrong label or a non-normal SSM mark the fields they carry as unusable.

use crate::codec::message::DecodeReport;
use crate::wire::{CompiledSource, Term};

/// Most fields a source maps.
pub const MAX_FIELDS: usize = 32;

/// What one message did to its source's cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// Stored; the cycle is still filling.
    Stored,
    /// A cycle is complete: its time, and the fields that were unusable (or not mapped);
    /// the field values (SI) are in [`Assembler::values`] until the next completion.
    Complete { t: f64, unusable: u32, parity: u32 },
    /// A message outside any open cycle (before the first time tag), dropped.
    Orphan,
    /// A message the open cycle already has (a repeat), dropped: its terms were taken once.
    Duplicate,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AssemblyCounters {
    pub incomplete_cycles: u64,
    pub orphans: u64,
    pub duplicates: u64,
    /// Times the time tag rolled over and was unwrapped.
    pub tag_wraps: u64,
}

/// Where a term of a message goes.
#[derive(Debug, Clone, Copy)]
struct Fill {
    term: u16,
    slot: u16,
    word: Option<u8>,
}

#[derive(Debug, Clone)]
pub struct Assembler {
    time_terms: Vec<Term>,
    use_tag: bool,
    /// Fill lists per message position.
    fills: Vec<Vec<Fill>>,
    /// Terms of each field (indices into the term tables), and each term's conversion.
    field_terms: Vec<Vec<u16>>,
    terms: Vec<Term>,
    /// Last decoded value (DBC units) of each term, and whether its word was usable / had good
    /// parity.
    term_val: Vec<f64>,
    term_bad: Vec<bool>,
    term_parity: Vec<bool>,
    /// Message position of each term.
    term_msg: Vec<u8>,
    need: u32,
    seen: u32,
    /// Messages ever seen (for held fields).
    ever: u32,
    /// Per message position, the time of the cycle it last came in; a held field whose message
    /// is older than `stale_s` is unusable.
    msg_t: Vec<f64>,
    stale_s: f64,
    open: bool,
    t: f64,
    time_bad: bool,
    end: Option<usize>,
    period: Option<f64>,
    wrap: Option<f64>,
    epoch: f64,
    last_tag: Option<f64>,
    /// The last completed cycle's field values (SI).
    values: [f64; MAX_FIELDS],
    pub counters: AssemblyCounters,
}

impl Assembler {
    pub fn new(src: &CompiledSource) -> Self {
        let mut fills: Vec<Vec<Fill>> = vec![Vec::new(); src.messages.len()];
        let mut field_terms = Vec::new();
        let mut terms = Vec::new();
        let mut term_msg = Vec::new();
        for f in src.fields.fields.iter().take(MAX_FIELDS) {
            let mut ids = Vec::new();
            for t in f {
                let Some(pos) = src.messages.iter().position(|m| *m == t.message) else {
                    continue;
                };
                let id = terms.len() as u16;
                fills[pos].push(Fill {
                    term: id,
                    slot: t.slot as u16,
                    word: t.word.map(|w| w as u8),
                });
                terms.push(*t);
                term_msg.push(pos as u8);
                ids.push(id);
            }
            field_terms.push(ids);
        }
        let n = terms.len();
        Self {
            time_terms: src.time.clone(),
            use_tag: src.use_tag,
            fills,
            field_terms,
            terms,
            term_val: vec![0.0; n],
            term_bad: vec![true; n],
            term_parity: vec![false; n],
            term_msg,
            need: (((1u64 << src.messages.len()) - 1) & u64::from(u32::MAX)) as u32,
            seen: 0,
            ever: 0,
            msg_t: vec![f64::NEG_INFINITY; src.messages.len()],
            stale_s: src.timeout_s,
            open: false,
            t: 0.0,
            time_bad: false,
            end: src.end,
            period: src.period_s,
            wrap: src.time_wrap_s,
            epoch: 0.0,
            last_tag: None,
            values: [0.0; MAX_FIELDS],
            counters: AssemblyCounters::default(),
        }
    }

    fn open_cycle(&mut self, t: f64) {
        if self.open && self.end.is_none() && self.seen != self.need {
            self.counters.incomplete_cycles += 1;
        }
        self.open = true;
        self.seen = 0;
        self.t = t;
        self.time_bad = false;
    }

    /// The tag, unwrapped across its rollover: a tag more than half the range below the last
    /// one has wrapped.
    fn unwrap(&mut self, raw: f64) -> f64 {
        if let (Some(w), Some(last)) = (self.wrap, self.last_tag)
            && raw + self.epoch < last - w / 2.0
        {
            self.epoch += w;
            self.counters.tag_wraps += 1;
        }
        let t = raw + self.epoch;
        self.last_tag = Some(t);
        t
    }

    /// The completed cycle's values.
    fn complete(&mut self) -> Step {
        self.open = false;
        let values = &mut self.values;
        let mut unusable = 0u32;
        let mut parity = 0u32;
        for (f, ids) in self.field_terms.iter().enumerate() {
            if ids.is_empty() {
                unusable |= 1 << f;
                continue;
            }
            let mut v = 0.0;
            for &i in ids {
                let i = usize::from(i);
                v += self.terms[i].si(self.term_val[i]);
                let pos = usize::from(self.term_msg[i]);
                let never = self.ever & (1 << pos) == 0;
                let stale = self.seen & (1 << pos) == 0 && self.t - self.msg_t[pos] > self.stale_s;
                if self.term_bad[i] || never || stale {
                    unusable |= 1 << f;
                }
                if self.term_parity[i] {
                    parity |= 1 << f;
                }
            }
            values[f] = v;
        }
        if self.time_bad {
            // A cycle whose time tag is unusable cannot be placed in time: every field is void.
            unusable = u32::MAX;
        }
        Step::Complete {
            t: self.t,
            unusable,
            parity,
        }
    }

    /// The field values (SI) of the last completed cycle, in the source's field order.
    pub fn values(&self) -> &[f64; MAX_FIELDS] {
        &self.values
    }

    /// One decoded message at position `pos` of the source's message list.
    pub fn on_message(
        &mut self,
        pos: usize,
        slots: &[f64],
        report: &DecodeReport,
        t_rx: f64,
    ) -> Step {
        let bit = 1u32 << pos;
        let has_time = !self.time_terms.is_empty();
        let mut closed = None;
        if has_time && pos == 0 {
            let usable = self
                .time_terms
                .iter()
                .all(|t| t.word.is_none_or(|w| report.word_usable(w)));
            if self.use_tag {
                let raw: f64 = self.time_terms.iter().map(|t| t.si(slots[t.slot])).sum();
                let bad = !usable || !raw.is_finite();
                let tag = if bad { raw } else { self.unwrap(raw) };
                self.open_cycle(tag);
                self.time_bad = bad;
            } else {
                self.open_cycle(t_rx);
            }
        } else if !has_time {
            if self.open
                && self
                    .period
                    .is_some_and(|p| t_rx - self.t >= p && self.seen != 0)
            {
                closed = Some(self.complete());
            }
            let repeat = self.end.is_none() && self.seen & bit != 0;
            if !self.open || repeat {
                self.open_cycle(t_rx);
            }
        }
        if !self.open {
            self.counters.orphans += 1;
            return Step::Orphan;
        }
        if self.seen & bit != 0 {
            // Fields are sums of terms (coarse + fine): a repeat must not be taken again.
            self.counters.duplicates += 1;
            return closed.unwrap_or(Step::Duplicate);
        }
        for fill in &self.fills[pos] {
            let i = usize::from(fill.term);
            self.term_val[i] = slots[usize::from(fill.slot)];
            let (bad, par) = match fill.word {
                Some(w) => {
                    let w = usize::from(w);
                    (!report.word_usable(w), report.parity_bad & (1 << w) != 0)
                }
                None => (false, false),
            };
            self.term_bad[i] = bad;
            self.term_parity[i] = par;
        }
        self.seen |= bit;
        self.ever |= bit;
        self.msg_t[pos] = self.t;
        if let Some(c) = closed {
            return c;
        }
        let done = match self.end {
            Some(e) => pos == e,
            None => self.seen == self.need,
        };
        if done { self.complete() } else { Step::Stored }
    }
}

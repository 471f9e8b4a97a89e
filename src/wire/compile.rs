//! Field maps compiled against the catalog: each field's signals resolved to slots and ARINC
//! words, their units checked against the field's quantity and converted to SI.

use super::fields::{Combine, Need};
use super::group::Group;
use crate::codec::catalog::{Catalog, MsgIndex};
use crate::codec::units::{Conversion, conversion};
use crate::config::Invalid;
use std::collections::BTreeMap;

/// One signal term of a field: where it is and how to convert it to SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    pub message: MsgIndex,
    pub slot: usize,
    /// Index of the ARINC word carrying the signal in its message (for parity/SSM status).
    pub word: Option<usize>,
    pub conv: Conversion,
}

impl Term {
    /// The SI value of the signal's decoded (DBC-unit) value.
    #[inline]
    pub fn si(&self, v: f64) -> f64 {
        self.conv.to_si(v)
    }
}

/// A group's fields resolved: the terms of each field in the group's order (empty when the
/// field is not mapped), and every message the mapped fields use, in first-use order.
#[derive(Debug, Clone, PartialEq)]
pub struct CompiledGroup {
    pub group: Group,
    pub fields: Vec<Vec<Term>>,
    pub messages: Vec<MsgIndex>,
}

impl CompiledGroup {
    pub fn mapped(&self, field: usize) -> bool {
        self.fields.get(field).is_some_and(|t| !t.is_empty())
    }

    /// Bit set of the mapped fields.
    pub fn mapped_bits(&self) -> u32 {
        self.fields
            .iter()
            .enumerate()
            .filter(|(_, t)| !t.is_empty())
            .fold(0, |b, (i, _)| b | (1 << i))
    }

    /// Whether any field is mapped.
    pub fn is_empty(&self) -> bool {
        self.messages.is_empty()
    }
}

/// A source's cycle: its fields, its time tag, how a cycle ends, and the signals that repeat a
/// field at another resolution (sent by devices, not needed by the gateway).
#[derive(Debug, Clone, PartialEq)]
pub struct CompiledSource {
    pub fields: CompiledGroup,
    pub timeout_s: f64,
    /// Signals whose sum is the time tag; their message opens a cycle.
    pub time: Vec<Term>,
    /// The tag is the sample time (`clock.source = "time_tag"`); else the receive time of the
    /// cycle's first frame is.
    pub use_tag: bool,
    /// The tag's range (s): it wraps to 0 past this; the receiver unwraps it.
    pub time_wrap_s: Option<f64>,
    /// Every message the cycle needs (the time message first if any).
    pub messages: Vec<MsgIndex>,
    /// Position in `messages` of the message that ends a cycle; fields of messages that came
    /// earlier (or in an earlier cycle) are held.
    pub end: Option<usize>,
    /// A cycle also ends at the first frame this long after it began (s).
    pub period_s: Option<f64>,
    /// Per field, signals that carry the same value on their own.
    pub copies: Vec<Vec<Term>>,
    /// The device's transmit periods (s) where the configuration overrides the DBC's
    /// `GenMsgCycleTime` (`[SOURCE] cycle_ms`).
    pub cycle_overrides: Vec<(MsgIndex, f64)>,
    /// No `end` was configured but the messages come at different periods: `end` is the
    /// fastest mandatory message, so every sample of it completes a cycle (slower fields held)
    /// instead of every slower message leaving cycles incomplete.
    pub end_implied: bool,
}

impl CompiledSource {
    pub fn group(&self) -> Group {
        self.fields.group
    }

    /// The period (s) at which the device sends message `m`: the configuration's `cycle_ms`,
    /// else the DBC's `GenMsgCycleTime` (none when absent or 0, event-driven).
    pub fn period_of(&self, catalog: &Catalog, m: MsgIndex) -> Option<f64> {
        if let Some(&(_, p)) = self.cycle_overrides.iter().find(|(o, _)| *o == m) {
            return Some(p);
        }
        catalog
            .get(m)
            .and_then(|d| d.cycle_time_ms)
            .filter(|&ms| ms > 0)
            .map(|ms| ms as f64 / 1000.0)
    }

    /// Whether the cycle's messages come at different periods (those whose period is known).
    pub fn mixed_rates(&self, catalog: &Catalog) -> bool {
        let mut p = self
            .messages
            .iter()
            .filter_map(|&m| self.period_of(catalog, m));
        let first = p.next();
        p.any(|q| first.is_some_and(|f| (q - f).abs() > 1e-9))
    }

    /// The position in `messages` of the fastest message carrying a mandatory field (or the
    /// time tag); among equals the last listed, as a device sends its cycle in order. None if
    /// one of them has no known period.
    pub fn fastest_mandatory(&self, catalog: &Catalog) -> Option<usize> {
        let specs = self.fields.group.specs();
        let mandatory = |m: MsgIndex| {
            self.time.first().is_some_and(|t| t.message == m)
                || specs.iter().zip(&self.fields.fields).any(|(s, terms)| {
                    s.need == Need::Always && terms.iter().any(|t| t.message == m)
                })
        };
        let mut best: Option<(usize, f64)> = None;
        for (pos, &m) in self.messages.iter().enumerate() {
            if !mandatory(m) {
                continue;
            }
            let p = self.period_of(catalog, m)?;
            if best.is_none_or(|(_, b)| p <= b + 1e-9) {
                best = Some((pos, p));
            }
        }
        best.map(|(pos, _)| pos)
    }
}

/// Resolves `MESSAGE.SIGNAL` for `key`, checking its unit against `quantity`.
pub fn term(
    catalog: &Catalog,
    key: &str,
    field: &super::fields::FieldSpec,
    name: &str,
) -> Result<Term, Invalid> {
    let (msg, sig) = name
        .split_once('.')
        .ok_or_else(|| Invalid::new(key, format!("{name:?} is not MESSAGE.SIGNAL")))?;
    let r = catalog
        .signal(msg, sig)
        .map_err(|e| Invalid::new(key, e.to_string()))?;
    let def = catalog
        .get(r.message)
        .ok_or_else(|| Invalid::new(key, format!("{msg} vanished from the catalog")))?;
    let sd = &def.signals[r.slot];
    let conv = conversion(&sd.unit).ok_or_else(|| {
        Invalid::new(
            key,
            format!(
                "signal {name} has unit {:?}, which adins does not know; {} is {} ({})",
                sd.unit,
                field.name,
                field.quantity,
                field.quantity.units()
            ),
        )
    })?;
    if conv.quantity != field.quantity {
        return Err(Invalid::new(
            key,
            format!(
                "signal {name} has unit {:?} ({}), but {} ({}) is {}: expected {}",
                sd.unit,
                conv.quantity,
                field.name,
                field.doc,
                field.quantity,
                field.quantity.units()
            ),
        ));
    }
    Ok(Term {
        message: r.message,
        slot: r.slot,
        word: def.word_of(r.slot),
        conv,
    })
}

/// Which fields a table must map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Required {
    /// As each field's [`Need`] says, the loop closed or not.
    ByNeed { feedback: bool },
    /// None (tables of extras, like a source's copies).
    Nothing,
}

/// Compiles one group's `field → [MESSAGE.SIGNAL, …]` table at config key `key`.
pub fn group(
    catalog: &Catalog,
    g: Group,
    key: &str,
    map: &BTreeMap<String, Vec<String>>,
    required: Required,
) -> Result<CompiledGroup, Invalid> {
    let specs = g.specs();
    for k in map.keys() {
        if g.index(k).is_none() {
            let names: Vec<&str> = specs.iter().map(|s| s.name).collect();
            return Err(Invalid::new(
                format!("{key}.{k}"),
                format!("unknown field `{k}`, expected one of: {}", names.join(", ")),
            ));
        }
    }
    let mut fields = Vec::with_capacity(specs.len());
    let mut messages: Vec<MsgIndex> = Vec::new();
    for spec in specs {
        let k = format!("{key}.{}", spec.name);
        let needed = match (required, spec.need) {
            (Required::Nothing, _) | (_, Need::Optional) => false,
            (_, Need::Always) => true,
            (Required::ByNeed { feedback }, Need::Feedback) => feedback,
        };
        let terms = match map.get(spec.name) {
            None if needed => {
                let why = if spec.need == Need::Feedback {
                    "missing field: needed when filter.feedback = true"
                } else {
                    "missing field: every field of this table must be mapped to a DBC signal"
                };
                return Err(Invalid::new(k, format!("{why} ({})", spec.doc)));
            }
            None => Vec::new(),
            Some(names) if names.is_empty() => {
                return Err(Invalid::new(k, "needs at least one signal"));
            }
            Some(names) => names
                .iter()
                .map(|n| term(catalog, &k, spec, n))
                .collect::<Result<Vec<_>, _>>()?,
        };
        if spec.combine == Combine::Sum
            && terms.len() > 1
            && terms.iter().any(|t| t.conv.offset != 0.0)
        {
            return Err(Invalid::new(
                k,
                "a unit with an offset (degC) cannot be one term of a sum",
            ));
        }
        for t in &terms {
            if !messages.contains(&t.message) {
                messages.push(t.message);
            }
        }
        // One signal is one quantity: mapped twice, a field would read another's value (or sum
        // its own twice).
        for (i, t) in terms.iter().enumerate() {
            let same = |u: &Term| u.message == t.message && u.slot == t.slot;
            let other = if terms[..i].iter().any(same) {
                Some(spec.name)
            } else {
                fields
                    .iter()
                    .position(|f: &Vec<Term>| f.iter().any(same))
                    .map(|j| specs[j].name)
            };
            if let Some(other) = other {
                let signal = &map[spec.name][i];
                return Err(Invalid::new(
                    k,
                    format!("signal {signal} is already mapped to {key}.{other}"),
                ));
            }
        }
        fields.push(terms);
    }
    Ok(CompiledGroup {
        group: g,
        fields,
        messages,
    })
}

/// A time tag's wrap: the range of its coarsest signal (raw range × factor, in SI).
pub fn time_wrap(catalog: &Catalog, time: &[Term]) -> Option<f64> {
    time.iter()
        .filter_map(|t| {
            let def = catalog.get(t.message)?;
            let c = def.signals[t.slot].codec;
            let (lo, hi) = c.raw_limits();
            Some((hi - lo + 1.0) * c.factor * t.conv.scale)
        })
        .fold(None, |m: Option<f64>, w| Some(m.map_or(w, |m| m.max(w))))
}

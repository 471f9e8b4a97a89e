//! What is known before the first line: for every catalog message, whether the filters select
//! it and the output fragments of its name, signals and words, built once so that a frame's
//! output is mostly copies of ready bytes.

use std::fmt::Write as _;

use super::filter::Filter;
use crate::can::candump::LogRecord;
use crate::can::error_frame::ErrorReport;
use crate::can::frame::FrameKind;
use crate::codec::arinc429::Ssm;
use crate::codec::{Catalog, DecodeError, DecodeReport, MessageDef};
use crate::review::format::Frag;

pub const WORD_LETTERS: &[u8; 16] = b"ABCDEFGHIJKLMNOP";

pub struct SigPlan {
    pub name: String,
    /// `"NAME":`, with the separating comma for all but the first signal.
    pub json_key: Frag,
    /// `    NAME = ` (text) and `NAME: ` (single line).
    pub text_key: Frag,
    pub line_key: Frag,
    /// ` deg` (with its space), or nothing.
    pub unit: Frag,
    /// An ARINC word's label, SDI, SSM or parity: covered by the word statuses.
    pub overhead: bool,
    /// Value-table texts by raw value from `choice_lo`: ` "NAV"` (text) and `NAV` (single
    /// line).
    choice_lo: i64,
    choice_tab: Vec<Option<(Frag, Frag)>>,
}

/// Value tables wider than this are not tabulated (looked up in the catalog instead).
const CHOICE_SPAN: i64 = 1024;

impl SigPlan {
    /// The value-table entry for a decoded value, if it is an integer with an entry.
    #[inline]
    pub fn choice(&self, x: f64) -> Option<&(Frag, Frag)> {
        if self.choice_tab.is_empty() {
            return None;
        }
        let i = x as i64;
        if i as f64 != x {
            return None;
        }
        self.choice_tab
            .get(usize::try_from(i - self.choice_lo).ok()?)?
            .as_ref()
    }
}

pub struct WordPlan {
    pub letter: u8,
    /// `    word A NAME: label `
    pub text_head: Frag,
    /// 20-bit BNR words (310/311) run their data into bits 9–10: no SDI to show.
    pub has_sdi: bool,
    /// `{"word":"NAME","label":"`, with the separating comma for all but the first word.
    pub json_head: Frag,
    /// `,"ssm":"normal","parity":true,"label_ok":true}` by `ssm bits << 2 | parity << 1 |
    /// label_ok`, and ` SSM normal parity ok` + newline by `ssm bits << 1 | parity`.
    pub json_tail: [Frag; 16],
    pub text_tail: [Frag; 8],
}

pub struct MsgPlan {
    pub selected: bool,
    pub name: String,
    /// ` NAME` (text, with its space) and `,"message":"NAME","signals":{` (JSON).
    pub text_name: Frag,
    pub json_head: Frag,
    pub sigs: Vec<SigPlan>,
    pub words: Vec<WordPlan>,
    /// Per-frame CSV: the first value column of this message, after the fixed columns.
    pub csv_first: usize,
}

pub struct Plan {
    pub msgs: Vec<MsgPlan>,
    pub filter: Filter,
    /// Per-frame CSV: how many value columns follow the fixed ones.
    pub csv_width: usize,
}

fn unit_suffix(unit: &str) -> Frag {
    if unit.is_empty() {
        Frag::default()
    } else {
        Frag::new(format!(" {unit}"))
    }
}

fn choice_table(choices: &[(i64, String)]) -> (i64, Vec<Option<(Frag, Frag)>>) {
    let (Some(lo), Some(hi)) = (choices.first(), choices.last()) else {
        return (0, Vec::new());
    };
    let (lo, hi) = (lo.0, hi.0);
    if hi - lo >= CHOICE_SPAN {
        return (0, Vec::new());
    }
    let mut tab = vec![None; (hi - lo + 1) as usize];
    for (raw, text) in choices {
        tab[(raw - lo) as usize] = Some((Frag::new(format!(" \"{text}\"")), Frag::new(text)));
    }
    (lo, tab)
}

fn json_name(s: &str) -> String {
    let mut v = Vec::new();
    crate::review::format::push_json_str(&mut v, s);
    String::from_utf8(v).unwrap_or_default()
}

impl MsgPlan {
    fn new(m: &MessageDef, selected: bool) -> Self {
        let mut overhead = vec![false; m.signals.len()];
        for w in &m.words {
            let par = format!("{}_PAR", w.name);
            for slot in [Some(w.label_slot), w.ssm_slot, w.sdi_slot]
                .into_iter()
                .flatten()
                .chain(
                    m.signals
                        .iter()
                        .position(|s| s.name == par)
                        .map(|i| i as u16),
                )
            {
                if let Some(o) = overhead.get_mut(usize::from(slot)) {
                    *o = true;
                }
            }
        }
        let sigs = m
            .signals
            .iter()
            .zip(overhead)
            .enumerate()
            .map(|(i, (s, overhead))| {
                let (choice_lo, choice_tab) = choice_table(&s.choices);
                SigPlan {
                    name: s.name.clone(),
                    json_key: Frag::new(format!(
                        "{}{}:",
                        if i > 0 { "," } else { "" },
                        json_name(&s.name)
                    )),
                    text_key: Frag::new(format!("    {} = ", s.name)),
                    line_key: Frag::new(format!("{}: ", s.name)),
                    unit: unit_suffix(&s.unit),
                    overhead,
                    choice_lo,
                    choice_tab,
                }
            })
            .collect();
        let words = m
            .words
            .iter()
            .enumerate()
            .map(|(i, w)| WordPlan {
                letter: WORD_LETTERS[i % 16],
                text_head: Frag::new(format!(
                    "    word {} {}: label ",
                    char::from(WORD_LETTERS[i % 16]),
                    w.name
                )),
                has_sdi: w.sdi_slot.is_some(),
                json_tail: std::array::from_fn(|k| {
                    let ssm = Ssm::from_bits(w.encoding, (k >> 2) as u8).name();
                    Frag::new(format!(
                        ",\"ssm\":\"{ssm}\",\"parity\":{},\"label_ok\":{}}}",
                        k & 2 != 0,
                        k & 1 != 0
                    ))
                }),
                text_tail: std::array::from_fn(|k| {
                    let ssm = Ssm::from_bits(w.encoding, (k >> 1) as u8).name();
                    let parity = if k & 1 != 0 { "ok" } else { "ERROR" };
                    Frag::new(format!(" SSM {ssm} parity {parity}\n"))
                }),
                json_head: Frag::new(format!(
                    "{}{{\"word\":{},\"label\":\"",
                    if i > 0 { "," } else { "" },
                    json_name(&w.name)
                )),
            })
            .collect();
        MsgPlan {
            selected,
            name: m.name.clone(),
            text_name: Frag::new(format!(" {}", m.name)),
            json_head: Frag::new(format!(
                ",\"message\":{},\"signals\":{{",
                json_name(&m.name)
            )),
            sigs,
            words,
            csv_first: 0,
        }
    }

    /// The signals a table shows: values, not ARINC bookkeeping.
    pub fn value_sigs(&self) -> impl Iterator<Item = (usize, &SigPlan)> {
        self.sigs.iter().enumerate().filter(|(_, s)| !s.overhead)
    }
}

impl Plan {
    /// Fails when a `--message` pattern matches no message of the catalog (a typo would
    /// otherwise look like an empty log).
    pub fn new(catalog: &Catalog, filter: Filter) -> Result<Self, String> {
        for g in &filter.messages {
            if !catalog
                .messages()
                .iter()
                .any(|m| super::filter::glob_match(g, &m.name))
            {
                return Err(format!(
                    "--message {g:?} matches no message of the DBC catalog"
                ));
            }
        }
        let mut msgs: Vec<MsgPlan> = catalog
            .messages()
            .iter()
            .map(|m| MsgPlan::new(m, filter.selects_message(m.id.raw(), &m.name)))
            .collect();
        let mut col = 0;
        for m in msgs.iter_mut().filter(|m| m.selected) {
            m.csv_first = col;
            col += m.value_sigs().count();
        }
        Ok(Plan {
            msgs,
            filter,
            csv_width: col,
        })
    }
}

/// One frame as the formatters see it.
pub struct View<'a> {
    pub rec: &'a LogRecord,
    /// The catalog message of the frame's ID, decoded or not.
    pub msg: Option<(&'a MessageDef, &'a MsgPlan)>,
    /// Set when the values in the slots are this frame's.
    pub report: Option<DecodeReport>,
}

/// Why a frame is not (entirely) good, as short texts, kept in one reused buffer.
#[derive(Default)]
pub struct Errors {
    text: String,
    ends: Vec<usize>,
}

impl Errors {
    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    pub fn iter(&self) -> impl Iterator<Item = &str> {
        let mut start = 0;
        self.ends.iter().map(move |&e| {
            let s = &self.text[start..e];
            start = e;
            s
        })
    }

    fn push(&mut self, args: std::fmt::Arguments<'_>) {
        let _ = self.text.write_fmt(args);
        self.ends.push(self.text.len());
    }

    /// Fills the list for one frame; a good frame costs two comparisons.
    pub fn collect(&mut self, v: &View<'_>, decoded: &Result<DecodeReport, DecodeError>) {
        self.text.clear();
        self.ends.clear();
        match decoded {
            Ok(r) if r.all_usable() => {}
            Ok(r) => {
                let Some((m, p)) = v.msg else { return };
                let data = v.rec.frame.data();
                for ((def, st), wp) in m.words.iter().zip(r.statuses(m, data)).zip(&p.words) {
                    let w = char::from(wp.letter);
                    if !st.parity_ok {
                        self.push(format_args!(
                            "word {w} (label {:03o}): parity error",
                            st.label
                        ));
                    }
                    if !st.label_ok {
                        match def.label {
                            Some(l) => self.push(format_args!(
                                "word {w}: label {:03o}, expected {l:03o}",
                                st.label
                            )),
                            None => self.push(format_args!("word {w}: label {:03o}", st.label)),
                        }
                    }
                    if !st.ssm.is_valid_data() {
                        self.push(format_args!(
                            "word {w} (label {:03o}): SSM {}",
                            st.label, st.ssm
                        ));
                    }
                }
            }
            Err(DecodeError::UnknownId(id)) => self.push(format_args!("unknown ID {id}")),
            Err(DecodeError::NotData) => match v.rec.frame.kind() {
                FrameKind::Error => match ErrorReport::of(&v.rec.frame) {
                    Some(r) => self.push(format_args!("error frame: {r}")),
                    None => self.push(format_args!("error frame")),
                },
                _ => self.push(format_args!("remote frame")),
            },
            Err(e) => self.push(format_args!("{e}")),
        }
    }
}

//! DBC text to compiled messages: layouts, multiplexing, ARINC words, located errors.

use std::path::Path;

use can_dbc::{
    AttributeValue, ByteOrder, Dbc, MessageId, MultiplexIndicator, SignalExtendedValueType,
    ValueType,
};

use super::arinc429::Encoding;
use super::error::{CatalogError, ENCODING_ATTRIBUTE, err};

/// The attribute giving a message's transmission period in ms.
pub const CYCLE_TIME_ATTRIBUTE: &str = "GenMsgCycleTime";
use super::message::{MessageDef, MuxRole, SignalDef, WordDef};
use super::signal::{SignalCodec, ValueKind};
use crate::can::frame::{CANFD_MAX_DLEN, CanId, SFF_MAX};

/// Locates a can-dbc error: pest errors carry a line; value errors name the text, found by
/// search.
pub(super) fn parse_error(file: &Path, text: &str, e: &can_dbc::DbcError) -> CatalogError {
    let shown = e.to_string();
    let line = match e {
        can_dbc::DbcError::Pest(_) => pest_line(&shown),
        can_dbc::DbcError::InvalidFloat(s)
        | can_dbc::DbcError::InvalidInt(s)
        | can_dbc::DbcError::InvalidUint(s)
        | can_dbc::DbcError::InvalidNumericValue(s)
        | can_dbc::DbcError::UnknownMultiplexIndicator(s) => find_line(text, s),
        can_dbc::DbcError::MessageIdOutOfRange(id) => find_line(text, &id.to_string()),
        _ => None,
    };
    let reason = match e {
        // Pest's own rendering repeats the line; keep its first and last lines only.
        can_dbc::DbcError::Pest(_) => {
            let last = shown
                .lines()
                .last()
                .unwrap_or("")
                .trim_start_matches([' ', '=']);
            format!("DBC syntax error: {last}")
        }
        _ => format!("DBC error: {shown}"),
    };
    CatalogError {
        line,
        ..err(file, reason)
    }
}

fn pest_line(shown: &str) -> Option<usize> {
    let at = shown.find("--> ")? + 4;
    let rest = &shown[at..];
    let end = rest.find(':')?;
    rest[..end].trim().parse().ok()
}

fn find_line(text: &str, needle: &str) -> Option<usize> {
    text.lines().position(|l| l.contains(needle)).map(|i| i + 1)
}

fn line_of(text: &str, prefix: &str, name: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let l = l.trim_start();
            l.starts_with(prefix)
                && l.split_whitespace()
                    .any(|w| w.trim_end_matches(':') == name)
        })
        .map(|i| i + 1)
}

fn num(v: &can_dbc::NumericValue) -> f64 {
    match *v {
        can_dbc::NumericValue::Uint(u) => u as f64,
        can_dbc::NumericValue::Int(i) => i as f64,
        can_dbc::NumericValue::Double(d) => d,
    }
}

pub(super) fn compile_message(
    file: &Path,
    index: usize,
    dbc: &Dbc,
    m: &can_dbc::Message,
    text: &str,
) -> Result<MessageDef, CatalogError> {
    let here = |signal: Option<&str>, reason: String| CatalogError {
        file: file.to_path_buf(),
        line: signal
            .and_then(|s| line_of(text, "SG_", s))
            .or_else(|| line_of(text, "BO_", &m.name)),
        message: Some(m.name.clone()),
        signal: signal.map(str::to_string),
        reason,
    };
    let id = match m.id {
        MessageId::Standard(id) if u32::from(id) <= SFF_MAX => CanId::Standard(id),
        MessageId::Extended(id) if id <= crate::can::frame::EFF_MAX => CanId::Extended(id),
        other => return Err(here(None, format!("CAN ID {other:?} out of range"))),
    };
    if m.size > CANFD_MAX_DLEN as u64 {
        return Err(here(None, format!("size {} bytes exceeds 64", m.size)));
    }
    let mut signals = Vec::with_capacity(m.signals.len());
    let mut mux_slot = None;
    for s in &m.signals {
        let kind = match dbc.extended_value_type_for_signal(m.id, &s.name) {
            Some(SignalExtendedValueType::IEEEfloat32Bit) => ValueKind::F32,
            Some(SignalExtendedValueType::IEEEdouble64bit) => ValueKind::F64,
            _ if s.value_type == ValueType::Signed => ValueKind::Signed,
            _ => ValueKind::Unsigned,
        };
        let codec = SignalCodec::new(
            s.start_bit,
            s.size,
            s.byte_order == ByteOrder::BigEndian,
            kind,
            s.factor,
            s.offset,
            m.size,
        )
        .map_err(|e| here(Some(&s.name), e.to_string()))?;
        let mux = match s.multiplexer_indicator {
            MultiplexIndicator::Plain => MuxRole::Plain,
            MultiplexIndicator::Multiplexor => {
                if mux_slot.is_some() {
                    return Err(here(Some(&s.name), "second multiplexor in message".into()));
                }
                mux_slot = Some(signals.len() as u16);
                MuxRole::Multiplexor
            }
            MultiplexIndicator::MultiplexedSignal(v) => MuxRole::When(v),
            MultiplexIndicator::MultiplexorAndMultiplexedSignal(_) => {
                return Err(here(
                    Some(&s.name),
                    "extended (nested) multiplexing is not supported".into(),
                ));
            }
        };
        let mut choices: Vec<(i64, String)> = dbc
            .value_descriptions_for_signal(m.id, &s.name)
            .unwrap_or(&[])
            .iter()
            .map(|d| (d.id, d.description.clone()))
            .collect();
        choices.sort_by_key(|c| c.0);
        signals.push(SignalDef {
            name: s.name.clone(),
            unit: s.unit.clone(),
            codec,
            mux,
            min: num(&s.min),
            max: num(&s.max),
            choices,
        });
    }
    if signals.iter().any(|s| matches!(s.mux, MuxRole::When(_))) && mux_slot.is_none() {
        return Err(here(
            None,
            "multiplexed signals without a multiplexor".into(),
        ));
    }
    let words = compile_words(dbc, m, &signals).map_err(|(sig, r)| here(Some(&sig), r))?;
    let codecs: Vec<SignalCodec> = signals.iter().map(|s| s.codec).collect();
    let fast = match codecs
        .iter()
        .map(SignalCodec::fast)
        .collect::<Option<Vec<_>>>()
    {
        // Words past byte 8 are read from the slice, not the cached 8-byte view.
        Some(f) if mux_slot.is_none() && m.size <= 8 => f,
        _ => Vec::new(),
    };
    // GenMsgCycleTime (ms): the period a transmitter sends the message at; 0 or absent means
    // not cyclic (event-driven).
    let cycle_time_ms = match dbc.message_attribute(m.id, CYCLE_TIME_ATTRIBUTE) {
        Some(can_dbc::AttributeValue::Uint(v)) => Some(*v),
        Some(can_dbc::AttributeValue::Int(v)) => u64::try_from(*v).ok(),
        Some(can_dbc::AttributeValue::Double(v)) if *v >= 0.0 => Some(*v as u64),
        _ => None,
    }
    .filter(|&v| v > 0);
    Ok(MessageDef {
        codecs,
        fast,
        index: 0,
        cycle_time_ms,
        name: m.name.clone(),
        id,
        size: m.size as usize,
        transmitter: m.transmitter.clone(),
        signals,
        words,
        mux_slot,
        file: index,
    })
}

fn compile_words(
    dbc: &Dbc,
    m: &can_dbc::Message,
    signals: &[SignalDef],
) -> Result<Vec<WordDef>, (String, String)> {
    let mut words = Vec::new();
    for (slot, s) in m.signals.iter().enumerate() {
        let Some(prefix) = s.name.strip_suffix("_LABEL") else {
            continue;
        };
        let arinc = s.size == 8
            && s.start_bit % 32 == 0
            && s.byte_order == ByteOrder::LittleEndian
            && s.start_bit / 8 + 4 <= m.size;
        if !arinc {
            continue;
        }
        let encoding = match dbc.signal_attribute(m.id, &s.name, ENCODING_ATTRIBUTE) {
            None => Encoding::Bnr,
            Some(AttributeValue::Uint(0) | AttributeValue::Int(0)) => Encoding::Bnr,
            Some(AttributeValue::Uint(1) | AttributeValue::Int(1)) => Encoding::Bcd,
            Some(AttributeValue::Uint(2) | AttributeValue::Int(2)) => Encoding::Discrete,
            Some(AttributeValue::String(v)) if v == "BNR" => Encoding::Bnr,
            Some(AttributeValue::String(v)) if v == "BCD" => Encoding::Bcd,
            Some(AttributeValue::String(v)) if v == "DIS" => Encoding::Discrete,
            Some(other) => {
                return Err((
                    s.name.clone(),
                    format!("{ENCODING_ATTRIBUTE} {other:?} is not BNR, BCD or DIS"),
                ));
            }
        };
        let label = match signals[slot].choices.as_slice() {
            [] => None,
            [(raw, text)] => {
                let octal = u8::from_str_radix(text.trim(), 8).map_err(|_| {
                    (
                        s.name.clone(),
                        format!("label value table entry \"{text}\" is not an octal label"),
                    )
                })?;
                if i64::from(octal.reverse_bits()) != *raw {
                    return Err((
                        s.name.clone(),
                        format!(
                            "label {octal:03o} must be raw {} on the wire (bit-reversed), table says {raw}",
                            octal.reverse_bits()
                        ),
                    ));
                }
                Some(octal)
            }
            _ => {
                return Err((
                    s.name.clone(),
                    "label value table must have exactly one entry".into(),
                ));
            }
        };
        let find = |suffix: &str| {
            let name = format!("{prefix}_{suffix}");
            m.signals
                .iter()
                .position(|x| x.name == name)
                .map(|i| i as u16)
        };
        words.push(WordDef {
            name: prefix.to_string(),
            byte_offset: (s.start_bit / 8) as u8,
            label,
            encoding,
            label_slot: slot as u16,
            label_wire: label.map_or(u32::MAX, |l| u32::from(l.reverse_bits())),
            ssm_slot: find("SSM"),
            sdi_slot: find("SDI"),
        });
    }
    words.sort_by_key(|w| w.byte_offset);
    Ok(words)
}
